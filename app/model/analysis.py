"""What the correspondence views show, computed off the GUI thread from a result.

Pure numerics on gmds_core values (no Qt): Voronoi patches on both surfaces, the dense
map, per-point distortion and, with ground truth, per-point geodesic error.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from gmds_core import Correspondence, ErrorReport, GeodesicOracle, IterationReport, SurfacePoints
from gmds_core.geodesics.interpolation import pair_distances, vertex_point_distances
from gmds_core.io.ground_truth import GroundTruth
from gmds_core.solver.dense_map import dense_map
from gmds_core.solver.evaluation import evaluate_truth

__all__ = ["Analysis", "ERROR_CURVE_MAX", "analyse", "error_curve", "per_point_distortion"]

#: the error curve runs over thresholds t in [0, ERROR_CURVE_MAX] (units of sqrt(target area))
ERROR_CURVE_MAX = 0.25


@dataclass(frozen=True)
class Analysis:
    """Derived views of one correspondence of N samples.

    Attributes
    ----------
    source_labels : (M_s,) int
        Index (0..N-1) of the geodesically nearest sample of every source vertex.
    target_labels : (M_t,) int
        Index of the geodesically nearest embedded point of every target vertex.
    dense : SurfacePoints
        Image of every source vertex on the target (M_s points).
    distortion : (N,) float
        Per-point RMS residual ``|d_S - d_Q|`` over the point's weighted pairs, divided by
        the square root of the target's area.
    errors : (K,) float or None
        Geodesic error against ground truth / sqrt(target area): of each of the N samples when
        the truth covers them (a vertex map, the identity), else of each of the truth's K
        points (template points) through the dense map.
    error_report : ErrorReport or None
        Its ``source_vertices`` name the source vertex of each error.
    truth : GroundTruth or None
        The ground truth the errors were computed against.
    errors_at_samples : bool
        Whether ``errors`` belong to the samples (else to the truth's points).
    """

    source_labels: np.ndarray
    target_labels: np.ndarray
    dense: SurfacePoints
    distortion: np.ndarray
    errors: np.ndarray | None = None
    error_report: ErrorReport | None = None
    truth: GroundTruth | None = None
    errors_at_samples: bool = True


def per_point_distortion(
    source_distances: np.ndarray, target_distances: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """RMS pair residual of each point.

    Parameters
    ----------
    source_distances, target_distances, weights : (N, N) float

    Returns
    -------
    (N,) float
        ``sqrt(sum_j w_ij r_ij^2 / sum_j w_ij)`` with ``r = d_S - d_Q``; NaN for a point with no weight.
    """
    w = np.array(weights, dtype=np.float64)
    np.fill_diagonal(w, 0.0)
    total = w.sum(axis=1)
    sq = (w * (source_distances - target_distances) ** 2).sum(axis=1)
    return np.sqrt(np.divide(sq, total, out=np.full(len(w), np.nan), where=total > 0))


def error_curve(errors: np.ndarray, n: int = 101) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative error curve: share of points with error below t.

    Parameters
    ----------
    errors : (N,) float
    n : int
        Number of thresholds.

    Returns
    -------
    thresholds, shares : (n,) float
        ``thresholds`` spans [0, ERROR_CURVE_MAX].
    """
    t = np.linspace(0.0, ERROR_CURVE_MAX, n)
    errors = np.sort(np.asarray(errors, dtype=np.float64))
    return t, np.searchsorted(errors, t, side="right") / max(len(errors), 1)


def analyse(
    corr: Correspondence,
    source_oracle: GeodesicOracle,
    target_oracle: GeodesicOracle,
    truth: GroundTruth | None = None,
    neighbours: int = 10,
) -> Generator[IterationReport, None, Analysis]:
    """Compute the :class:`Analysis` of a correspondence, yielding between stages.

    Parameters
    ----------
    corr : Correspondence
    source_oracle, target_oracle : GeodesicOracle
        Oracles of the source and target meshes (their caches are reused and grown).
    truth : GroundTruth, optional
        Scored at the samples when it covers them all, else at its own points through the
        dense map.
    neighbours : int
        Neighbourhood of eq. (6) when the dense map has to be computed here.

    Yields
    ------
    IterationReport
        ``stage="analysis"`` with a message; closing the generator cancels.
    """
    samples = np.asarray(corr.source_vertices, dtype=np.int64)
    points = corr.target_points
    n = len(samples)
    yield IterationReport("analysis", n_points=n, message=f"source geodesics from {n} samples")
    source_rows = source_oracle.rows(samples)  # (N, M_s)
    source_labels = np.argmin(source_rows, axis=0)
    yield IterationReport("analysis", n_points=n, message="target patches around the embedded points")
    target_labels = np.argmin(vertex_point_distances(target_oracle, points), axis=0)
    yield IterationReport("analysis", n_points=n, message="per-point distortion")
    # source lengths in target units, as the solver has them
    size_ratio = np.sqrt(target_oracle.mesh.area / source_oracle.mesh.area)
    d_s = source_rows[:, samples] * size_ratio
    d_s = 0.5 * (d_s + d_s.T)
    d_q = pair_distances(target_oracle, points).distances
    weights = corr.weights if np.shape(corr.weights) == (n, n) else np.ones((n, n))
    distortion = per_point_distortion(d_s, d_q, weights) / np.sqrt(target_oracle.mesh.area)
    dense = corr.dense
    if dense is None:
        yield IterationReport("analysis", n_points=n, message="dense map of every source vertex")
        dense = dense_map(source_rows * size_ratio, target_oracle, points, neighbours=neighbours)
    errors = report = None
    at_samples = True
    if truth is not None:
        yield IterationReport("analysis", n_points=n, message="geodesic error against ground truth")
        at_samples = truth.covers(samples)
        # a source vertex the map gives no image (a target with parts missing) has no error to show
        if at_samples:
            report = evaluate_truth(target_oracle, truth, None, samples, points)
        else:
            report = evaluate_truth(target_oracle, truth, dense, unmatched=corr.unmatched)
            if corr.unmatched is not None:  # the truth as scored: the views colour its pairs by the errors
                truth = truth.subset(~np.asarray(corr.unmatched, dtype=bool)[truth.source_vertices])
        errors = report.errors
    return Analysis(source_labels, target_labels, dense, distortion, errors, report, truth, at_samples)
