"""Accuracy of a correspondence against ground truth (Kim et al. 2011 protocol)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .distance_interpolation import corner_spread
from .geodesics import GeodesicOracle
from .surface_points import SurfacePoints
from .typed import FloatArray, IndexArray

__all__ = ["ErrorReport", "geodesic_errors", "evaluate_map"]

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
    """

    mean: float
    shares: dict
    mirror_mean: float | None
    mirrored_points: int
    flipped: bool
    errors: FloatArray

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
            out.append(f"points mapped to their left/right mirror image: {self.mirrored_points}")
            out.append("whole map flipped left/right: " + ("yes" if self.flipped else "no"))
        return out


def evaluate_map(
    oracle: GeodesicOracle,
    points: SurfacePoints,
    truth: IndexArray,
    symmetry: IndexArray | None = None,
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

    Returns
    -------
    ErrorReport
    """
    errors = geodesic_errors(oracle, points, truth)
    shares = {t: float(np.mean(errors < t)) for t in THRESHOLDS}
    mirror_mean, mirrored, flipped = None, 0, False
    if symmetry is not None:
        mirror = geodesic_errors(oracle, points, np.asarray(symmetry)[truth])
        mirror_mean = float(mirror.mean())
        mirrored = int(np.sum(mirror + 0.02 < errors))
        flipped = mirror_mean < float(errors.mean())
    return ErrorReport(float(errors.mean()), shares, mirror_mean, mirrored, flipped, errors)
