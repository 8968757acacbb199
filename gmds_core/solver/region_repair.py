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

A region can also settle turned over while the stress stays low: on a body without its head
the trunk came out front onto back between limbs that were right (faust_r 040 -> 047: the
turning sense agreed at the limbs' points and disagreed at the trunk's, 0.097 error), or the
limbs turned round a right trunk. :func:`reseat_turned_regions` puts the regions whose turning
sense disagrees with the others' back the same way, together, and keeps the placement that
agrees best when its objective stays near the level's.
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
from .orientation import agreement_share

__all__ = ["RepairOutcome", "outlying_regions", "region_labels", "repair_regions", "reseat_turned_regions",
           "turned_regions"]

#: a turned region's new placement is kept when it raises the level's orientation agreement by
#: at least this much and its objective is at most TURN_SLACK times the level's (faust_r 040 ->
#: 047 without its head: -0.43 -> +0.57 at 1.05 times the objective; the 40 faust_r, 20 sumner
#: and 7 face pairs of docs/faust_r_benchmark.md keep their maps within 0.0007)
TURN_GAIN = 0.2
TURN_SLACK = 1.25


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


def turned_regions(agreement: FloatArray, weight: FloatArray, labels: IndexArray) -> IndexArray:
    """Regions whose turning sense disagrees with the map's elsewhere.

    Parameters
    ----------
    agreement, weight : (N,) float
        :func:`~gmds_core.solver.orientation.point_orientation` of the level's points.
    labels : (N,) int
        Region of each point.

    Returns
    -------
    (k,) int
        The regions of negative agreement when at least one other region's is positive (none
        otherwise: a map turned over as a whole is a mirror image, not a region to re-seat).
    """
    regions = np.unique(labels)
    agreements = np.array([agreement_share(agreement[labels == r], weight[labels == r]) for r in regions])
    if not np.any(agreements > 0):
        return np.empty(0, dtype=np.int64)
    return regions[agreements < 0]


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
    kind: str = "outlying"

    def summary(self) -> str:
        """One line for a progress log; regions are named by their coarse sample, 1-based."""
        if not self.outlying:
            return f"no {self.kind} region"
        names = lambda regions: ", ".join(str(r + 1) for r in regions) or "none"
        return f"{self.kind} regions (coarse samples) {names(self.outlying)}; re-seated {names(self.reseated)}"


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
        best_value, best = current, None
        tried = _places(oracle, points, region, rest, source_distances, placement_weights, candidates, starts)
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


def reseat_turned_regions(
    objective,
    points: SurfacePoints,
    source_distances: FloatArray,
    placement_weights: FloatArray,
    n_regions: int,
    candidates: IndexArray,
    optimize: Callable[[object, SurfacePoints], Generator[StepReport, None, SurfacePoints]],
    orientation: Callable[[SurfacePoints], tuple[FloatArray, FloatArray]],
    *,
    starts: int = 4,
    neighbours: int = 10,
    on_start: Callable[[int, int, int], None] | None = None,
) -> Generator[StepReport, None, RepairOutcome]:
    """Re-seat the regions turned over against the rest of a level's embedding (see the module notes).

    The turned regions (:func:`turned_regions`) are taken out together and put back from a few
    starts, the largest one's coarse sample on the candidates that fit its distances to the
    other regions best, the rest by eq. (6) as :func:`repair_regions` does. Of the optimized
    placements the one whose turning sense agrees best is kept, when it agrees
    :data:`TURN_GAIN` better than the level did at at most :data:`TURN_SLACK` times its objective.

    Parameters
    ----------
    objective, points, source_distances, placement_weights, n_regions, candidates, optimize,
    starts, neighbours, on_start
        As for :func:`repair_regions`.
    orientation : callable
        ``orientation(points)``: (agreement, weight) of each point,
        :func:`~gmds_core.solver.orientation.point_orientation`.

    Returns
    -------
    RepairOutcome
        ``outlying`` lists the turned regions.
    """
    labels = region_labels(source_distances, n_regions)
    agreement, weight = orientation(points)
    turned = turned_regions(agreement, weight, labels)
    if len(turned) == 0:
        return RepairOutcome(points, (), (), "turned")
    anchor = int(turned[np.argmax([np.sum(labels == r) for r in turned])])
    inside = np.isin(labels, turned)
    members = np.concatenate([[anchor], np.flatnonzero(inside & (np.arange(len(labels)) != anchor))])
    rest = np.flatnonzero(~inside)
    limit = TURN_SLACK * objective(points, gradient=False).value
    best, best_agreement = None, agreement_share(agreement, weight) + TURN_GAIN
    tried = _places(objective.oracle, points, anchor, rest, source_distances, placement_weights, candidates, starts)
    for k, vertex in enumerate(tried):
        if on_start is not None:
            on_start(anchor, k + 1, len(tried))
        start = _reseat(objective.oracle, points, members, vertex, source_distances, neighbours)
        trial = yield from optimize(objective, start)
        score = agreement_share(*orientation(trial))
        if score >= best_agreement and objective(trial, gradient=False).value <= limit:
            best, best_agreement = trial, score
    names = tuple(int(r) for r in turned)
    return RepairOutcome(points if best is None else best, names, () if best is None else names, "turned")


def _places(oracle, points, region, rest, source_distances, placement_weights, candidates, starts) -> IndexArray:
    """The ``starts`` candidates that fit the distances of region's coarse sample to the ``rest`` points best."""
    to_rest = vertex_point_distances(oracle, points.subset(rest), candidates)  # (|rest|, C)
    residual = to_rest - source_distances[region, rest][:, None]
    fit = np.sum(placement_weights[region, rest][:, None] * residual**2, axis=0)
    return candidates[np.argsort(fit)[:starts]]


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
