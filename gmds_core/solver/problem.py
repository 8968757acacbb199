"""What a match is asked (:class:`GMDSProblem`) and what it reports as it runs (:class:`IterationReport`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import GMDSError
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import BoolArray, IndexArray

__all__ = ["GMDSProblem", "IterationReport"]


def _vertex_ids(values, what: str) -> IndexArray:
    """(k,) int64 from whole numbers; fractional, non-finite or non-numeric ids are refused."""
    array = np.asarray(values).ravel()
    if array.dtype.kind in "iu":
        return array.astype(np.int64)
    if array.dtype.kind != "f" or not np.all(np.isfinite(array)) or np.any(array != np.round(array)):
        raise GMDSError(f"{what} must be whole vertex ids, got {array[:5].tolist()}")
    return array.astype(np.int64)


@dataclass(frozen=True, eq=False)
class GMDSProblem:
    """What to match: an immutable snapshot, so edits in a GUI cannot race a running solve.

    Attributes
    ----------
    source, target : TriMesh
    source_mask : (M_s,) bool or None
        True on the source vertices of a removed region (the lips).
    seed_source, seed_target : (k,) int or None
        Seed pairs, ``seed_source[i]`` about on ``seed_target[i]`` (a user's clicks, a few per
        cent off). They choose the start: the automatic hypotheses are searched as without
        seeds, one more is placed from the seeds (eq. 6), and the map kept is one that puts the
        seeds' images within :data:`~gmds_core.solver.quality.SEED_SLACK` of their targets, an automatic one when any does.
        The seeds do not pin the map: it settles where the surfaces fit.
    """

    source: TriMesh
    target: TriMesh
    source_mask: BoolArray | None = None
    seed_source: IndexArray | None = None
    seed_target: IndexArray | None = None

    @property
    def partial_source(self) -> bool:
        """Whether the source has parts missing: more boundary loops than the target (a scan
        with a hand out of view, legs cut by the frame, a hole)."""
        return self.source.n_boundary_loops > self.target.n_boundary_loops

    @property
    def partial_target(self) -> bool:
        """Whether the target has parts missing: more boundary loops than the source."""
        return self.target.n_boundary_loops > self.source.n_boundary_loops

    def __post_init__(self) -> None:
        if (self.seed_source is None) != (self.seed_target is None):
            raise GMDSError("seeds come in pairs: give source and target ids together")
        if self.seed_source is not None:
            s = _vertex_ids(self.seed_source, "source seeds")
            t = _vertex_ids(self.seed_target, "target seeds")
            if len(s) != len(t):
                raise GMDSError(f"{len(s)} source seeds but {len(t)} target seeds: give one target per source")
            if len(s) == 0:
                s = t = None
            elif len(s) < 3:
                raise GMDSError(
                    f"{len(s)} seed pair{'s' if len(s) > 1 else ''} cannot fix a start: "
                    "give at least 3 pairs, or none for the automatic start"
                )
            else:
                for ids, mesh in ((s, self.source), (t, self.target)):
                    bad = ids[(ids < 0) | (ids >= mesh.n_vertices)]
                    if len(bad):
                        raise GMDSError(
                            f"seed vertex {int(bad[0])} is out of range for {mesh.name} "
                            f"({mesh.n_vertices} vertices, ids 0..{mesh.n_vertices - 1})"
                        )
                if len(np.unique(s)) != len(s):
                    raise GMDSError("a source vertex is seeded twice: each seed needs its own source vertex")
            object.__setattr__(self, "seed_source", s)
            object.__setattr__(self, "seed_target", t)
        if self.source_mask is not None:
            mask = np.asarray(self.source_mask, dtype=bool).ravel()
            if mask.shape != (self.source.n_vertices,):
                raise GMDSError(
                    f"the mask has {mask.size} entries but the source has {self.source.n_vertices} vertices"
                )
            if mask.all():
                raise GMDSError("the mask removes every source vertex: paint a smaller region")
            if mask[self.source.faces].any(axis=1).all():
                raise GMDSError(
                    f"the mask leaves no whole triangle of {self.source.name} "
                    f"({int(mask.sum())} of {self.source.n_vertices} vertices removed): paint a smaller region"
                )
            if not mask.any():
                mask = None
            elif self.seed_source is not None and mask[self.seed_source].any():
                raise GMDSError("a seed lies inside the mask: move it out or erase the mask there")
            object.__setattr__(self, "source_mask", mask)


@dataclass(frozen=True)
class IterationReport:
    """Progress of a running match.

    Attributes
    ----------
    stage : str
        ``"geodesics"``, ``"sampling"``, ``"initialization"``, ``"optimize"``, ``"repair"``
        (trials of :mod:`~gmds_core.solver.region_repair` and :mod:`~gmds_core.spectral.alignment`),
        ``"dense"``, ``"refine"`` (:mod:`~gmds_core.spectral.refine`; ``iteration`` is the basis size).
    level : int
        Current level (1-based; 0 before the first).
    n_levels : int
    iteration : int
        Iteration within the level.
    stress : float
    distortion : float
    step : float
        Longest displacement of the last step.
    n_points : int
    source_vertices : (n,) int or None
        Source samples of the current level.
    points : SurfacePoints or None
        Their current images on the target.
    message : str
    hypothesis, n_hypotheses : int
        While the automatic start probes its coarse hypotheses: which one (1-based) of how many;
        0 otherwise.
    """

    stage: str
    level: int = 0
    n_levels: int = 0
    iteration: int = 0
    stress: float = float("nan")
    distortion: float = float("nan")
    step: float = 0.0
    n_points: int = 0
    source_vertices: IndexArray | None = None
    points: SurfacePoints | None = field(default=None, repr=False)
    message: str = ""
    hypothesis: int = 0
    n_hypotheses: int = 0
