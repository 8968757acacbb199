"""Re-seat whole regions that the coarse levels put in a wrong basin.

A horse's neck is 20-40 % shorter in the sumner poses than in the reference, so with the
eight coarse points the stress prefers the nose on the poll: the head is embedded back to
front, and descent at the finer levels moves no region as a whole. Once a level has a few
points on every region, such a region stands out: its points carry many times the stress of
the others (13 times on horse-09, at most twice on a right map). Each such region (the
samples nearest one coarse sample) is taken out and put back from a few starts: its coarse
sample on one of the target candidates that fit its distances to the other points best,
the rest of the region by eq. (6) one point after another, so each new point sees the ones
already back. The level is optimized from every start, and the best result replaces the
level only when its objective is lower.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Generator

import numpy as np

from ..geodesics.interpolation import vertex_point_distances
from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray
from .initialization import interpolate_points
from .optimize import StepReport

__all__ = ["RepairOutcome", "outlying_regions", "region_labels", "repair_regions"]


def region_labels(source_distances: FloatArray, n_regions: int) -> IndexArray:
    """Region of each sample: its nearest one among the first ``n_regions`` samples.

    Parameters
    ----------
    source_distances : (N, N) float
        Geodesic distances between the source samples, in farthest-point order.
    n_regions : int

    Returns
    -------
    (N,) int
        Sample ``k < n_regions`` is in region ``k``.
    """
    return np.argmin(source_distances[:, :n_regions], axis=1)


def outlying_regions(point_terms: FloatArray, labels: IndexArray, ratio: float) -> IndexArray:
    """Regions whose mean per-point stress is over ``ratio`` times the median region's, worst first.

    Parameters
    ----------
    point_terms : (N,) float
        Each point's share of the objective.
    labels : (N,) int
        Region of each point.
    ratio : float

    Returns
    -------
    (k,) int
    """
    regions = np.unique(labels)
    means = np.array([point_terms[labels == r].mean() for r in regions])
    median = float(np.median(means))
    if median <= 0:
        return np.empty(0, dtype=np.int64)
    bad = np.flatnonzero(means > ratio * median)
    return regions[bad[np.argsort(-means[bad])]]


@dataclass(frozen=True)
class RepairOutcome:
    """What :func:`repair_regions` did.

    Attributes
    ----------
    points : SurfacePoints
        The level's points, with every re-seated region in its new place.
    outlying : tuple of int
        Regions over the ratio, worst first.
    reseated : tuple of int
        Those whose new placement lowered the objective and was kept.
    """

    points: SurfacePoints
    outlying: tuple[int, ...]
    reseated: tuple[int, ...]

    def summary(self) -> str:
        """One line for a progress log; regions are named by their coarse sample, 1-based."""
        if not self.outlying:
            return "no outlying region"
        names = lambda regions: ", ".join(str(r + 1) for r in regions) or "none"
        return f"outlying regions (coarse samples) {names(self.outlying)}; re-seated {names(self.reseated)}"


def repair_regions(
    objective,
    points: SurfacePoints,
    source_distances: FloatArray,
    placement_weights: FloatArray,
    n_regions: int,
    candidates: IndexArray,
    optimize: Callable[[object, SurfacePoints], Generator[StepReport, None, SurfacePoints]],
    *,
    ratio: float = 3.0,
    starts: int = 4,
    neighbours: int = 10,
    on_start: Callable[[int, int, int], None] | None = None,
) -> Generator[StepReport, None, RepairOutcome]:
    """Re-seat the outlying regions of a level's embedding (see the module notes).

    Parameters
    ----------
    objective : EmbeddingObjective or CombinedObjective
        The level's objective over the N points; it needs ``point_terms`` and ``oracle``.
    points : SurfacePoints
        The level's optimized points on the target (N).
    source_distances : (N, N) float
        Source geodesic distances between the level's samples.
    placement_weights : (N, N) float
        Pair weights that rank the candidate places of a region's coarse sample.
    n_regions : int
        The coarse samples that define the regions (the first ones).
    candidates : (C,) int
        Target vertices a coarse sample may be put on (spread over the surface).
    optimize : callable
        ``optimize(objective, start)``: a generator of step reports that returns the
        optimized points; the repair yields its reports, so a caller can cancel.
    ratio : float
        A region is outlying when its mean point share is over ``ratio`` times the median.
    starts : int
        Candidate places tried for each outlying region.
    neighbours : int
        Neighbourhood of eq. (6).
    on_start : callable, optional
        ``on_start(region, start, of)`` before each start, for progress messages.

    Returns
    -------
    RepairOutcome
    """
    oracle: GeodesicOracle = objective.oracle
    labels = region_labels(source_distances, n_regions)
    outlying = tuple(int(r) for r in outlying_regions(objective.point_terms(points), labels, ratio))
    current = objective(points, gradient=False).value
    reseated = []
    for region in outlying:
        members = np.flatnonzero(labels == region)
        rest = np.flatnonzero(labels != region)
        # distances of the region's coarse sample to the other points, at each candidate
        to_rest = vertex_point_distances(oracle, points.subset(rest), candidates)  # (|rest|, C)
        residual = to_rest - source_distances[region, rest][:, None]
        fit = np.sum(placement_weights[region, rest][:, None] * residual**2, axis=0)
        best_value, best = current, None
        tried = candidates[np.argsort(fit)[:starts]]
        for k, vertex in enumerate(tried):
            if on_start is not None:
                on_start(region, k + 1, len(tried))
            start = _reseat(oracle, points, members, vertex, source_distances, neighbours)
            trial = yield from optimize(objective, start)
            value = objective(trial, gradient=False).value
            if value < best_value:
                best_value, best = value, trial
        if best is not None:
            points, current = best, best_value
            reseated.append(region)
    return RepairOutcome(points, outlying, tuple(reseated))


def _reseat(oracle, points, members, vertex, source_distances, neighbours) -> SurfacePoints:
    """The points with region ``members`` (its coarse sample first) put back from ``vertex``."""
    faces, bary = points.faces.copy(), points.bary.copy()
    placed = SurfacePoints.from_vertices(oracle.mesh, np.array([vertex]))
    faces[members[0]], bary[members[0]] = placed.faces[0], placed.bary[0]
    embedded = np.setdiff1d(np.arange(len(points)), members[1:])
    for i in members[1:]:
        new = interpolate_points(
            oracle, SurfacePoints(faces[embedded], bary[embedded]), source_distances[i : i + 1, embedded],
            neighbours=neighbours,
        )
        faces[i], bary[i] = new.faces[0], new.bary[0]
        embedded = np.sort(np.append(embedded, i))
    return SurfacePoints(faces, bary).off_corners()
