"""The viewer's model: meshes, seeds, mask, parameters, result; views observe its signals.

State is private; ``set_*`` methods validate, store, then emit a signal saying what changed,
and views pull the new value. It holds gmds_core values, never VTK actors.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, Signal

from gmds_core import Correspondence, GMDSError, GMDSOptions, GMDSProblem, IterationReport, TriMesh
from gmds_core.io.ground_truth import GroundTruth, read_ground_truth, read_template_truth

from .analysis import Analysis
from .seeds import SeedPairs
from .truth_spec import TruthSpec

__all__ = ["ROLES", "Document", "read_truth"]

ROLES = ("source", "target")
#: fewer seed pairs cannot place a start of their own (eq. 6 needs three distances to fix a point)
MIN_SEEDS = 3


def read_truth(spec: TruthSpec | str | dict, source: TriMesh, target: TriMesh) -> GroundTruth:
    """Read a ground-truth choice with the core readers (:mod:`gmds_core.io.ground_truth`).

    Parameters
    ----------
    spec : TruthSpec, str or dict
        A :class:`~app.truth_spec.TruthSpec`, ``"identity"``, a vertex map's path, or a
        session's stored choice.

    Returns
    -------
    GroundTruth

    Raises
    ------
    GMDSError
        Identity for meshes of different vertex counts, or a file that is missing or bad
        (the message names it).
    """
    spec = TruthSpec.parse(spec)
    if spec.kind == "vts":
        return read_template_truth(*spec.paths[:2], source, target, spec.paths[2] if len(spec.paths) == 3 else None)
    return read_ground_truth(spec.paths[0] if spec.paths else "identity", source, target, spec.one_based)


class Document(QObject):
    """Everything the user works on.

    Signals
    -------
    mesh_changed(str)
        Role whose mesh was replaced (seeds, mask, result are cleared as they refer to it).
    seeds_changed()
        Seed pairs, the pending source seed or the selected pair changed.
    mask_changed(object)
        Changed vertex ids ((k,) int) or None when the whole mask changed.
    options_changed()
    result_changed()
        The correspondence (and its analysis) changed or was cleared.
    live_changed()
        A new progress report of a running solve.
    truth_changed()
    """

    mesh_changed = Signal(str)
    seeds_changed = Signal()
    mask_changed = Signal(object)
    options_changed = Signal()
    result_changed = Signal()
    live_changed = Signal()
    truth_changed = Signal()

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._meshes: dict[str, TriMesh | None] = dict.fromkeys(ROLES)
        self._paths: dict[str, Path | None] = dict.fromkeys(ROLES)
        self._seeds = SeedPairs()
        self._pending_source: int | None = None
        self._selected: int | None = None
        self._mask: np.ndarray | None = None
        self._options = GMDSOptions()
        self._result: Correspondence | None = None
        self._analysis: Analysis | None = None
        self._result_partial = False
        self._live: IterationReport | None = None
        self._truth: GroundTruth | None = None
        self._truth_spec: TruthSpec | None = None

    # ---------------------------------------------------------------- meshes
    def mesh(self, role: str) -> TriMesh | None:
        """The mesh of ``"source"`` or ``"target"``."""
        return self._meshes[role]

    def path(self, role: str) -> Path | None:
        """File the mesh of a role was read from."""
        return self._paths[role]

    def set_mesh(self, role: str, mesh: TriMesh, path: str | Path | None = None) -> None:
        """Replace a mesh; seeds, the result and (for the source) the mask are void afterwards."""
        self._meshes[role] = mesh
        self._paths[role] = Path(path).resolve() if path else None
        self._seeds, self._pending_source, self._selected = SeedPairs(), None, None
        if role == "source":
            self._mask = np.zeros(mesh.n_vertices, dtype=bool)
        self._clear_result()
        self._truth, self._truth_spec = None, None
        self.mesh_changed.emit(role)
        self.seeds_changed.emit()
        if role == "source":
            self.mask_changed.emit(None)
        self._guess_truth()
        self.result_changed.emit()

    def _guess_truth(self) -> None:
        source, target = self._meshes["source"], self._meshes["target"]
        if (source is not None and target is not None and source.n_vertices == target.n_vertices
                and np.array_equal(source.faces, target.faces)):
            self.set_truth("identity")  # one face list: poses of one mesh, so vertex i is vertex i
        else:
            self.truth_changed.emit()

    # ------------------------------------------------------------------ seeds
    @property
    def seeds(self) -> SeedPairs:
        """The committed seed pairs."""
        return self._seeds

    @property
    def pending_source(self) -> int | None:
        """A source vertex clicked and waiting for its target, or None."""
        return self._pending_source

    @property
    def selected_seed(self) -> int | None:
        """Index of the selected seed pair, or None."""
        return self._selected

    def set_seeds(self, seeds: SeedPairs) -> None:
        """Replace all seed pairs (undo commands call this)."""
        for role in ROLES:
            mesh = self._meshes[role]
            ids = seeds.of_role(role)
            if len(ids) and (mesh is None or ids.min() < 0 or ids.max() >= mesh.n_vertices):
                raise GMDSError(f"a {role} seed lies outside the {role} mesh")
        self._seeds = seeds
        if self._selected is not None and self._selected >= len(seeds):
            self._selected = None
        self.seeds_changed.emit()

    def set_pending_source(self, vertex: int | None) -> None:
        """Remember (or forget) a source click that waits for its target click."""
        self._pending_source = None if vertex is None else int(vertex)
        self.seeds_changed.emit()

    def select_seed(self, index: int | None) -> None:
        """Select a seed pair (or none)."""
        self._selected = index
        self.seeds_changed.emit()

    # ------------------------------------------------------------------- mask
    @property
    def mask(self) -> np.ndarray | None:
        """(M_s,) bool, read-only view: True on the excluded (lip) region."""
        if self._mask is None:
            return None
        view = self._mask.view()
        view.setflags(write=False)
        return view

    def set_mask(self, mask: np.ndarray) -> None:
        """Replace the whole mask."""
        source = self._meshes["source"]
        mask = np.asarray(mask, dtype=bool)
        if source is None or mask.shape != (source.n_vertices,):
            raise GMDSError(
                f"the mask has {mask.size} entries but the source has "
                f"{0 if source is None else source.n_vertices} vertices"
            )
        self._mask = mask.copy()
        self.mask_changed.emit(None)

    def paint_mask(self, vertex_ids: np.ndarray, value: bool) -> np.ndarray:
        """Set the mask on some vertices (a brush dab); returns the ids that changed."""
        ids = np.asarray(vertex_ids, dtype=np.int64)
        changed = ids[self._mask[ids] != value]
        if len(changed):
            self._mask[changed] = value
            self.mask_changed.emit(changed)
        return changed

    # ---------------------------------------------------------------- options
    @property
    def options(self) -> GMDSOptions:
        """Parameters of the next run."""
        return self._options

    def set_options(self, options: GMDSOptions) -> None:
        """Replace the parameters."""
        self._options = options
        self.options_changed.emit()

    # ----------------------------------------------------------------- result
    @property
    def result(self) -> Correspondence | None:
        """The last correspondence, or None."""
        return self._result

    @property
    def analysis(self) -> Analysis | None:
        """Patches, dense map, distortion and error of the result (None while computing)."""
        return self._analysis

    @property
    def result_partial(self) -> bool:
        """Whether the result is the last state of a cancelled run."""
        return self._result_partial

    @property
    def live(self) -> IterationReport | None:
        """The latest report of a running solve."""
        return self._live

    def set_result(
        self, corr: Correspondence | None, analysis: Analysis | None = None, partial: bool = False
    ) -> None:
        """Store a correspondence (and its analysis when known)."""
        self._result, self._analysis, self._result_partial = corr, analysis, partial
        self._live = None
        self.result_changed.emit()

    def set_analysis(self, corr: Correspondence, analysis: Analysis) -> None:
        """Attach an analysis, if it still belongs to the current result."""
        if corr is self._result:
            self._analysis = analysis
            self.result_changed.emit()

    def set_live(self, report: IterationReport | None) -> None:
        """Show a progress report of a running solve."""
        self._live = report
        self.live_changed.emit()

    def _clear_result(self) -> None:
        self._result, self._analysis, self._live, self._result_partial = None, None, None, False

    # ----------------------------------------------------------------- truth
    @property
    def truth(self) -> GroundTruth | None:
        """The ground truth read from :attr:`truth_spec`, or None."""
        return self._truth

    @property
    def truth_spec(self) -> TruthSpec | None:
        """The ground-truth choice (identity, a vertex map, template points), or None."""
        return self._truth_spec

    def set_truth(self, spec: TruthSpec | str | dict | None) -> None:
        """Use a ground truth (a :class:`TruthSpec`, ``"identity"`` or a vertex map's path), or none."""
        if spec is None:
            self._truth, self._truth_spec = None, None
        else:
            source, target = self._meshes["source"], self._meshes["target"]
            if source is None or target is None:
                raise GMDSError("open both meshes before choosing a ground truth")
            spec = TruthSpec.parse(spec)
            self._truth, self._truth_spec = read_truth(spec, source, target), spec
        self.truth_changed.emit()

    # ---------------------------------------------------------------- problem
    def problem(self) -> GMDSProblem:
        """An immutable snapshot of what to match (validated by the core)."""
        source, target = self._meshes["source"], self._meshes["target"]
        if source is None or target is None:
            raise GMDSError("open a source and a target mesh first (File > Open)")
        if 0 < len(self._seeds) < MIN_SEEDS:
            raise GMDSError(
                f"{len(self._seeds)} seed pair(s): a start is placed from the seeds by their distances, "
                f"so give at least {MIN_SEEDS} pairs (or none for the automatic start)"
            )
        seeds = (self._seeds.source, self._seeds.target) if len(self._seeds) else (None, None)
        mask = self._mask.copy() if self._mask is not None and self._mask.any() else None
        return GMDSProblem(source, target, mask, *seeds)
