"""The layout rules the import contracts cannot state: no import cycle, no module over 600 lines,
and every attribute of a viewer object made in its ``__init__``.

The layers themselves are import-linter contracts in pyproject.toml (``lint-imports``, run by
scripts/run_tests.sh before the tests).
"""

from __future__ import annotations

import ast
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 600


def _cycles(graph, modules: set[str]) -> list[list[str]]:
    """Strongly connected groups of more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, groups = {}, {}, set(), [], []
    for root in sorted(modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root) & modules)))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    group = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        group.append(member)
                        if member == node:
                            break
                    if len(group) > 1:
                        groups.append(sorted(group))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph.find_modules_directly_imported_by(child) & modules))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return groups


@pytest.mark.parametrize("package", ["gmds_core", "app"])
def test_no_import_cycle(package):
    graph = grimp.build_graph(package)
    # a package's __init__ re-exporting its modules is not a cycle of the design
    modules = {m for m in graph.modules if m.startswith(package) and not _is_package(m)}
    assert _cycles(graph, modules) == []


def _is_package(module: str) -> bool:
    return (ROOT / module.replace(".", "/") / "__init__.py").exists()


@pytest.mark.parametrize("package", ["gmds_core", "app"])
def test_no_module_over_600_lines(package):
    long = {str(p.relative_to(ROOT)): n for p in (ROOT / package).rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}, f"split these modules by responsibility: {long}"


def _attributes_set_outside_init(tree: ast.Module) -> dict[str, dict[str, str]]:
    """{class: {attribute: method}} for ``self.x = ...`` first made outside ``__init__``."""
    found = {}
    for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
        methods = [n for n in cls.body if isinstance(n, ast.FunctionDef)]
        if not any(m.name == "__init__" for m in methods):
            continue  # dataclasses and plain namespaces
        in_init, elsewhere = set(), {}
        for method in methods:
            for node in ast.walk(method):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target] \
                    if isinstance(node, ast.AnnAssign) else []
                for target in (t for top in targets for t in ast.walk(top)):
                    if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name) \
                            and target.value.id == "self":
                        (in_init.add(target.attr) if method.name == "__init__"
                         else elsewhere.setdefault(target.attr, method.name))
        declared = {t.id for n in cls.body if isinstance(n, (ast.Assign, ast.AnnAssign))
                    for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
        late = {a: m for a, m in elsewhere.items() if a not in in_init and a not in declared}
        if late:
            found[cls.name] = late
    return found


def test_viewer_objects_make_every_attribute_in_init():
    late = {str(p.relative_to(ROOT)): found for p in (ROOT / "app").rglob("*.py")
            if (found := _attributes_set_outside_init(ast.parse(p.read_text(encoding="utf-8"))))}
    assert late == {}, f"create these attributes in __init__: {late}"
