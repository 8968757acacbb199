"""The GMDS objective: generalized stress of surface points on the target, with gradient."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geodesics.interpolation import CornerBlockCache, pair_distances
from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray
from .stress import residual_terms, stress_and_derivative

__all__ = ["EmbeddingObjective", "Evaluation"]


@dataclass(frozen=True)
class Evaluation:
    """Objective value at a configuration of points.

    Attributes
    ----------
    value : float
        The (smoothed) stress that is minimized.
    distortion : float
        The stress in distance units (RMS residual for p = 2, max for p = inf).
    gradient : (N, 3) float or None
        Tangent gradient at each point.
    target_distances : (N, N) float
    """

    value: float
    distortion: float
    gradient: FloatArray | None
    target_distances: FloatArray


class EmbeddingObjective:
    """Weighted generalized stress of N target points against source distances.

    Parameters
    ----------
    oracle : GeodesicOracle
        Geodesic rows of the target mesh.
    source_distances : (N, N) float
        Symmetric geodesic distances between the source samples.
    weights : (N, N) float, optional
        Symmetric pair weights (Section 4); all ones when omitted.
    p : float
        Stress exponent (``numpy.inf`` for the max distortion).
    smoothing : float, optional
        Smoothing length for p = 1 and p = inf; 1 % of the mean source distance
        when omitted.
    """

    def __init__(
        self,
        oracle: GeodesicOracle,
        source_distances: FloatArray,
        weights: FloatArray | None = None,
        p: float = 2.0,
        smoothing: float | None = None,
    ) -> None:
        n = len(source_distances)
        self.oracle = oracle
        self.source_distances = np.asarray(source_distances, dtype=np.float64)
        w = np.ones((n, n)) if weights is None else np.array(weights, dtype=np.float64)
        np.fill_diagonal(w, 0.0)
        self.weights = w
        self.p = float(p)
        mean = float(self.source_distances.sum() / max(n * (n - 1), 1))
        self.smoothing = 0.01 * mean if smoothing is None else float(smoothing)
        self._corner_cache = CornerBlockCache()

    def __call__(self, points: SurfacePoints, gradient: bool = True) -> Evaluation:
        """Evaluate the stress (and its gradient) at ``points``."""
        pairs = pair_distances(self.oracle, points, cache=self._corner_cache)
        value, derivative, distortion = stress_and_derivative(
            self.source_distances, pairs.distances, self.weights, self.p, self.smoothing
        )
        grad = pairs.gradient_a(self.oracle.mesh, points, derivative) if gradient else None
        return Evaluation(value, distortion, grad, pairs.distances)

    def point_terms(self, points: SurfacePoints) -> FloatArray:
        """Each point's share of the stress: the sum of its pair terms, (N,) float.

        Normalised like the objective, so the shares add up to twice its value (every
        pair has two ends). For p = inf the terms are the squared residuals, which rank
        the points as well and do not depend on the smoothing.
        """
        r = self.source_distances - self(points, gradient=False).target_distances
        mag, _ = residual_terms(r, 2.0 if np.isinf(self.p) else self.p, self.smoothing)
        return np.sum(self.weights * mag, axis=1) / (0.5 * float(self.weights.sum()))

    def row_terms(self, index: int, point: SurfacePoints, points: SurfacePoints):
        """Stress terms of the pairs of one point, for block-coordinate descent.

        Parameters
        ----------
        index : int
            Which point moves.
        point : SurfacePoints
            Its candidate position (one point).
        points : SurfacePoints
            All N points (entry ``index`` is ignored).

        Returns
        -------
        value : float
            Sum of the moving point's pair terms (normalised like the full objective).
        gradient : (3,) float
            Tangent gradient of that sum at ``point``.
        """
        pairs = pair_distances(self.oracle, point, points)
        w = self.weights[index : index + 1].copy()
        w[0, index] = 0.0
        d_s = self.source_distances[index : index + 1]
        r = d_s - pairs.distances
        total = 0.5 * float(self.weights.sum())
        mag, dmag = residual_terms(r, self.p, self.smoothing)
        value = float(np.sum(w * mag)) / total
        grad = pairs.gradient_a(self.oracle.mesh, point, -w * dmag / total)
        return value, grad[0]
