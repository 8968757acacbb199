"""The Ground Truth from File dialogs: a vertex map (0- or 1-based) or the template points of both meshes.

For template points (``.vts``, one file a mesh) the user picks the source's file; the target's
is taken from beside it when it is named after the target mesh (``tr_reg_001.off`` ->
``tr_reg_001.vts``), else a second dialog asks for it. The target's mirrored template points
(``TARGET.sym.vts``) are used when they lie beside its ``.vts``. What was inferred is logged.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from PySide6.QtWidgets import QFileDialog, QWidget

from ..model.truth_spec import TruthSpec, mirror_partner, template_partner

__all__ = ["TRUTH_FILTERS", "ask_truth_spec"]

MAP_0 = "Vertex map, 0-based: line i = target vertex of source vertex i (*.map *.txt)"
MAP_1 = "Vertex map, 1-based (*.map *.txt)"
VTS = "Template points of the source, 1-based (*.vts)"
ALL = "All files (*)"
TRUTH_FILTERS = ";;".join((MAP_0, MAP_1, VTS, ALL))


def ask_truth_spec(
    parent: QWidget,
    source_mesh: Path | None,
    target_mesh: Path | None,
    log: Callable[[str], None],
) -> TruthSpec | None:
    """Ask for a ground-truth file (and the target's ``.vts`` when needed).

    Parameters
    ----------
    parent : QWidget
    source_mesh, target_mesh : Path or None
        The open meshes' files (the target's name finds its ``.vts``).
    log : callable
        Receives a line for every file taken without asking.

    Returns
    -------
    TruthSpec or None
        None when the user cancelled.
    """
    folder = str(source_mesh.parent) if source_mesh is not None else ""
    path, chosen = QFileDialog.getOpenFileName(parent, "Ground truth from file", folder, TRUTH_FILTERS)
    if not path:
        return None
    if not path.lower().endswith(".vts"):
        return TruthSpec.vertex_map(path, one_based=chosen == MAP_1)
    target_vts = template_partner(path, target_mesh)
    if target_vts is not None:
        log(f"ground truth: the target's template points {target_vts} (named after {target_mesh.name})")
    else:
        picked, _ = QFileDialog.getOpenFileName(
            parent, "Template points of the target (.vts)", str(Path(path).parent), "Template points (*.vts);;" + ALL
        )
        if not picked:
            return None
        target_vts = Path(picked)
    mirror = mirror_partner(target_vts)
    if mirror is not None:
        log(f"ground truth: mirrored template points {mirror}")
    return TruthSpec.template(path, target_vts, mirror)
