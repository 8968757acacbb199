"""The demo pair shown on a fresh machine: the synthetic figure in two poses."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .mesh import TriMesh
from .shapes import humanoid

__all__ = ["DEMO_SOURCE", "DEMO_TARGET", "ensure_demo_pair", "write_demo_pair"]

DEMO_SOURCE = "demo_source.obj"
DEMO_TARGET = "demo_target.obj"


def _write_obj(mesh: TriMesh, path: Path) -> None:
    """Write ``v`` and ``f`` lines (1-based) to ``path`` atomically.

    The text goes to a temporary file in the same folder, which then
    replaces ``path`` in one step, so a reader never sees half a file.
    """
    lines = [f"# {mesh.name}: {mesh.n_vertices} vertices, {mesh.n_faces} faces\n"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in mesh.vertices]
    lines += [f"f {a} {b} {c}\n" for a, b, c in (mesh.faces + 1)]
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="ascii", newline="\n") as handle:
            handle.writelines(lines)
        os.chmod(tmp, 0o644)  # mkstemp makes the file private; this one is for sharing
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_demo_pair(folder: str | os.PathLike) -> tuple[Path, Path]:
    """Write the figure at pose 0 and at pose 1 as OBJ files into ``folder``.

    Parameters
    ----------
    folder : path-like
        Destination; created if missing.

    Returns
    -------
    source, target : Path
        ``folder/demo_source.obj`` (:func:`gmds_core.shapes.humanoid` at
        pose 0) and ``folder/demo_target.obj`` (pose 1). Both have the same
        faces and vertex order, so the true correspondence is the identity.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    source, target = folder / DEMO_SOURCE, folder / DEMO_TARGET
    _write_obj(humanoid(pose=0.0), source)
    _write_obj(humanoid(pose=1.0), target)
    return source, target


def ensure_demo_pair(folder: str | os.PathLike) -> tuple[Path, Path]:
    """The demo pair in ``folder``, written only if a file of it is missing.

    Parameters
    ----------
    folder : path-like
        Where the pair lives; created if missing.

    Returns
    -------
    source, target : Path
        As for :func:`write_demo_pair`. Existing files are left untouched;
        if either is missing both are written, so the pair stays consistent.
    """
    folder = Path(folder)
    source, target = folder / DEMO_SOURCE, folder / DEMO_TARGET
    if source.is_file() and target.is_file():
        return source, target
    return write_demo_pair(folder)
