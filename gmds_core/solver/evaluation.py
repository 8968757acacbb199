"""Accuracy of a correspondence against ground truth (Kim et al. 2011 protocol).

:func:`evaluate_map` scores mapped points against their true vertices; :func:`evaluate_truth`
picks the points a :class:`~gmds_core.io.ground_truth.GroundTruth` speaks about from a result
(its dense map, or its samples) and scores them the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import GMDSError
from ..geodesics.interpolation import corner_spread
from ..geodesics.oracle import GeodesicOracle
from ..io.ground_truth import GroundTruth
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray, IndexArray

__all__ = ["ErrorReport", "geodesic_errors", "evaluate_map", "evaluate_truth"]

THRESHOLDS = (0.05, 0.1, 0.25)

#: bytes of true-vertex rows :func:`geodesic_errors` keeps in the oracle's cache; more are streamed
CACHED_TRUTH_ROWS_LIMIT = 256 * 1024**2


def geodesic_errors(oracle: GeodesicOracle, points: SurfacePoints, truth: IndexArray) -> FloatArray:
    """Geodesic distance on the target from each mapped point to its true vertex.

    Parameters
    ----------
    oracle : GeodesicOracle
        Target distances (rows of the true vertices are computed).
    points : SurfacePoints
        N mapped points.
    truth : (N,) int
        True target vertex of each point.

    Returns
    -------
    (N,) float
        Normalized by the square root of the target's area.
    """
    mesh = oracle.mesh
    truth = np.asarray(truth, dtype=np.int64)
    corners = mesh.faces[points.faces]  # (N, 3)
    vals = np.empty(corners.shape)
    # rows of the true vertices: cached when they are few (repeated evaluations stay fast),
    # else a block at a time, since a dense map has one per source vertex (4 M_s M_t bytes)
    order = np.argsort(truth, kind="stable")
    unique, first = np.unique(truth[order], return_index=True)
    if 4 * len(unique) * mesh.n_vertices <= CACHED_TRUTH_ROWS_LIMIT:
        oracle.slots(unique)
    groups = np.split(order, first[1:])
    for start, rows in oracle.row_blocks(unique):
        for row, members in zip(rows, groups[start : start + len(rows)]):
            vals[members] = row[corners[members]]
    c, _ = corner_spread(mesh, points)
    d = np.sqrt(np.maximum(np.sum(points.bary * vals**2, axis=1) - c, 0.0))
    return d / np.sqrt(mesh.area)


@dataclass(frozen=True)
class ErrorReport:
    """Summary of the errors of one map.

    Attributes
    ----------
    mean : float
        Mean normalized geodesic error of the map as it is.
    shares : dict
        Share of points with error below each threshold.
    mirror_mean : float or None
        Mean error against the left/right mirrored truth.
    mirrored_points : int
        Points closer to their mirror image than to their true image (by more than 0.02).
    flipped : bool
        The whole map is nearer the mirrored truth.
    errors : (N,) float
        Error of each point against its true vertex.
    symmetric_mean : float or None
        Mean over the points of the smaller of the errors to the true and to the mirrored
        vertex (the literature's symmetric error), when a mirror is known.
    source_vertices : (N,) int or None
        The source vertex of each point, when known (:func:`evaluate_truth` sets it).
    left_unmatched : int
        True pairs left out because the map gives their source vertex no image (a target with
        parts missing): the truth has an image for each, so each is a vertex wrongly flagged.
    """

    mean: float
    shares: dict
    mirror_mean: float | None
    mirrored_points: int
    flipped: bool
    errors: FloatArray
    symmetric_mean: float | None = None
    source_vertices: IndexArray | None = None
    left_unmatched: int = 0

    @property
    def best_mean(self) -> float:
        """Mean error counting a whole-shape flip as its mirror error."""
        return self.mirror_mean if self.flipped else self.mean

    def lines(self) -> list[str]:
        """Human-readable summary."""
        out = [f"mean geodesic error / sqrt(area): {self.mean:.4f}"]
        out += [f"share of points under {t:g}: {s:.3f}" for t, s in self.shares.items()]
        if self.mirror_mean is not None:
            out.append(f"mean error against the mirrored truth: {self.mirror_mean:.4f}")
            if self.symmetric_mean is not None:
                out.append(f"symmetric mean error (nearer of the true and mirrored vertex): {self.symmetric_mean:.4f}")
            out.append(f"points mapped to their left/right mirror image: {self.mirrored_points}")
            out.append("whole map flipped left/right: " + ("yes" if self.flipped else "no"))
        if self.left_unmatched:
            out.append(f"true pairs left out, their source vertex reported without an image: {self.left_unmatched:,}")
        return out


def evaluate_map(
    oracle: GeodesicOracle,
    points: SurfacePoints,
    truth: IndexArray,
    symmetry: IndexArray | None = None,
    mirror_truth: IndexArray | None = None,
) -> ErrorReport:
    """Errors of mapped points against true vertices, and against their mirror images.

    Parameters
    ----------
    oracle : GeodesicOracle
        Target distances.
    points : SurfacePoints
        N mapped points.
    truth : (N,) int
        True target vertices.
    symmetry : (M_t,) int, optional
        Left/right mirror vertex of every target vertex.
    mirror_truth : (N,) int, optional
        The mirrored true vertex of each point (instead of ``symmetry``, e.g. from a ``.sym.vts``).

    Returns
    -------
    ErrorReport
    """
    truth = np.asarray(truth, dtype=np.int64)
    if symmetry is not None and mirror_truth is not None:
        raise GMDSError("give the mirror either as a symmetry map of the target or per point, not both")
    if symmetry is not None:
        mirror_truth = np.asarray(symmetry)[truth]
    errors = geodesic_errors(oracle, points, truth)
    shares = {t: float(np.mean(errors < t)) for t in THRESHOLDS}
    mirror_mean, mirrored, flipped, symmetric = None, 0, False, None
    if mirror_truth is not None:
        mirror = geodesic_errors(oracle, points, mirror_truth)
        mirror_mean = float(mirror.mean())
        mirrored = int(np.sum(mirror + 0.02 < errors))
        flipped = mirror_mean < float(errors.mean())
        symmetric = float(np.minimum(errors, mirror).mean())
    return ErrorReport(float(errors.mean()), shares, mirror_mean, mirrored, flipped, errors, symmetric)


def _positions(wanted: IndexArray, among: IndexArray) -> IndexArray:
    """Index in ``among`` of each wanted vertex (its first occurrence), -1 where it is missing."""
    order = np.argsort(among, kind="stable")
    sorted_among = among[order]
    pos = np.searchsorted(sorted_among, wanted)
    pos = np.minimum(pos, max(len(among) - 1, 0))
    found = (sorted_among[pos] == wanted) if len(among) else np.zeros(len(wanted), dtype=bool)
    return np.where(found, order[pos], -1)


def evaluate_truth(
    oracle: GeodesicOracle,
    truth: GroundTruth,
    dense: SurfacePoints | None = None,
    samples: IndexArray | None = None,
    sample_points: SurfacePoints | None = None,
    unmatched: BoolArray | None = None,
) -> ErrorReport:
    """Score a map against a :class:`~gmds_core.io.ground_truth.GroundTruth`.

    With a dense map the points are the images of the truth's source vertices (every vertex of
    a vertex map, or the template points). Without one, they are the samples: at every sample
    when the truth covers them all (a vertex map), or at the truth's source vertices when all of
    them are samples.

    Parameters
    ----------
    oracle : GeodesicOracle
        Distances on the target.
    truth : GroundTruth
        K true pairs, with mirrors if known.
    dense : SurfacePoints, optional
        Image of every source vertex (``corr.dense``).
    samples : (N,) int, optional
        Source samples (``corr.source_vertices``), used when there is no dense map.
    sample_points : SurfacePoints, optional
        Their images (``corr.target_points``).
    unmatched : (M_s,) bool, optional
        Source vertices the map gives no image (``corr.unmatched``): with a dense map their true
        pairs are left out of the errors and counted in ``left_unmatched`` (the samples always have
        an image: they are where the target's samples landed).

    Returns
    -------
    ErrorReport
        ``source_vertices`` says which source vertex each error belongs to; ``symmetric_mean``
        is set when the truth has mirrors.

    Raises
    ------
    GMDSError
        When the result maps neither every source vertex the truth needs nor has it as samples:
        match with ``--dense`` (``dense=True``) to map every source vertex.
    """
    if len(truth) == 0:
        raise GMDSError(f"{truth.description}: the ground truth has no points to score")
    if dense is not None and truth.source_vertices.max() >= len(dense):
        raise GMDSError(f"{truth.description} refers to source vertex {int(truth.source_vertices.max())}, but the "
                        f"dense map has {len(dense)} points: was the result matched from another source?")
    left_out = 0
    if unmatched is not None and dense is not None:
        unmatched = np.asarray(unmatched, dtype=bool)
        if len(unmatched) != len(dense):
            raise GMDSError(f"{len(unmatched)} unmatched flags for a dense map of {len(dense)} points: "
                            "give one flag per source vertex")
        flagged = unmatched[truth.source_vertices]
        left_out = int(flagged.sum())
        if left_out == len(truth):
            raise GMDSError(f"{truth.description}: the map gives none of its {len(truth):,} source vertices an image "
                            "on the target, so there is nothing to score")
        truth = truth.subset(~flagged)
    report = _evaluate_pairs(oracle, truth, dense, samples, sample_points)
    return replace(report, left_unmatched=left_out)


def _evaluate_pairs(oracle, truth, dense, samples, sample_points) -> ErrorReport:
    """:func:`evaluate_truth` of a truth whose every source vertex has an image."""
    sv, tv, mirror = truth.source_vertices, truth.target_vertices, truth.target_mirror
    if dense is not None:
        report = evaluate_map(oracle, dense.subset(sv), tv, mirror_truth=mirror)
        return replace(report, source_vertices=sv)
    if samples is None or sample_points is None:
        raise GMDSError("give the dense map or the samples and their images to score a map")
    samples = np.asarray(samples, dtype=np.int64)
    if len(samples) != len(sample_points):
        raise GMDSError(f"{len(samples)} samples but {len(sample_points)} mapped points")
    at_truth = _positions(samples, sv)  # the truth entry of every sample
    if (at_truth >= 0).all():
        report = evaluate_map(oracle, sample_points, tv[at_truth],
                              mirror_truth=None if mirror is None else mirror[at_truth])
        return replace(report, source_vertices=samples)
    at_sample = _positions(sv, samples)  # the sample of every truth entry
    if (at_sample >= 0).all():
        report = evaluate_map(oracle, sample_points.subset(at_sample), tv, mirror_truth=mirror)
        return replace(report, source_vertices=sv)
    missing = int(np.sum(at_sample < 0))
    raise GMDSError(
        f"{truth.description}: {missing:,} of its {len(sv):,} source vertices are not among the {len(samples)} "
        "matched samples and the result has no dense map; match with --dense (dense=True) to map every "
        "source vertex"
    )
