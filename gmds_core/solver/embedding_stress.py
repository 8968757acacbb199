"""Stress of distances measured in a vertex embedding of the target, and its sum with GMDS.

A point on a triangle has the barycentric mix of its corners' embedding coordinates, so
its distances to other points and their gradients are closed-form; no geodesic rows are
needed. GMDS adds this stress on commute-time coordinates
(:mod:`~gmds_core.spectral.laplacian`) to the geodesic stress, to keep the global layout where
a pose distorts long geodesics.
"""

from __future__ import annotations

import numpy as np

from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray
from .objective import EmbeddingObjective, Evaluation

__all__ = ["CombinedObjective", "EmbeddingStress", "embedding_distances"]


def embedding_distances(coordinates: FloatArray) -> FloatArray:
    """Euclidean distances between the rows of ``coordinates``, (N, k) -> (N, N), zero diagonal."""
    sq = np.einsum("nk,nk->n", coordinates, coordinates)
    d = np.sqrt(np.maximum(sq[:, None] + sq[None, :] - 2.0 * coordinates @ coordinates.T, 0.0))
    np.fill_diagonal(d, 0.0)
    return d


class EmbeddingStress:
    """Weighted stress ``sum w_ij (d_ij - |E(q_i) - E(q_j)|)^2 / sum w_ij`` over pairs i < j.

    Parameters
    ----------
    oracle : GeodesicOracle
        Target geodesics; only its mesh is used (the optimizer walks on it).
    coordinates : (M, k) float
        Embedding of the target vertices, linear on each triangle.
    source_distances : (N, N) float
        Symmetric distances between the source samples in the same kind of embedding.
    weights : (N, N) float, optional
        Symmetric pair weights; all ones when omitted.
    """

    def __init__(
        self,
        oracle: GeodesicOracle,
        coordinates: FloatArray,
        source_distances: FloatArray,
        weights: FloatArray | None = None,
    ) -> None:
        n = len(source_distances)
        self.oracle = oracle
        self.coordinates = np.asarray(coordinates, dtype=np.float64)
        self.source_distances = np.asarray(source_distances, dtype=np.float64)
        w = np.ones((n, n)) if weights is None else np.array(weights, dtype=np.float64)
        np.fill_diagonal(w, 0.0)
        self.weights = w
        self._total = 0.5 * float(w.sum())

    def _embed(self, points: SurfacePoints) -> tuple[FloatArray, FloatArray]:
        corners = self.coordinates[self.oracle.mesh.faces[points.faces]]  # (n, 3, k)
        return np.einsum("na,nak->nk", points.bary, corners), corners

    def _tangent(self, points: SurfacePoints, corners: FloatArray, d_embedded: FloatArray) -> FloatArray:
        """Tangent gradient from derivatives with respect to each point's embedding, (n, k) -> (n, 3)."""
        d_bary = np.einsum("nk,nak->na", d_embedded, corners)
        return np.einsum("na,nax->nx", d_bary, self.oracle.mesh.barycentric_gradients[points.faces])

    def __call__(self, points: SurfacePoints, gradient: bool = True) -> Evaluation:
        """Evaluate the stress (and its tangent gradient, (N, 3)) at ``points``."""
        e, corners = self._embed(points)
        d = embedding_distances(e)
        r = self.source_distances - d
        value = 0.5 * float(np.sum(self.weights * r * r)) / self._total
        grad = None
        if gradient:
            c = -2.0 * self.weights * r / np.maximum(d, 1e-12) / self._total
            np.fill_diagonal(c, 0.0)
            grad = self._tangent(points, corners, c.sum(axis=1)[:, None] * e - c @ e)
        return Evaluation(value, float(np.sqrt(value)), grad, d)

    def point_terms(self, points: SurfacePoints) -> FloatArray:
        """Each point's share of the stress (its pair terms; they add up to twice the value), (N,)."""
        r = self.source_distances - embedding_distances(self._embed(points)[0])
        return np.sum(self.weights * r * r, axis=1) / self._total

    def row_terms(self, index: int, point: SurfacePoints, points: SurfacePoints) -> tuple[float, FloatArray]:
        """Terms of the pairs of point ``index`` at position ``point``, and their gradient (3,)."""
        e_all, _ = self._embed(points)
        e, corners = self._embed(point)
        diff = e - e_all  # (N, k)
        d = np.linalg.norm(diff, axis=1)
        w = self.weights[index].copy()
        w[index] = 0.0
        r = self.source_distances[index] - d
        value = float(np.sum(w * r * r)) / self._total
        c = -2.0 * w * r / np.maximum(d, 1e-12) / self._total
        return value, self._tangent(point, corners, (c @ diff)[None, :])[0]


class CombinedObjective:
    """``geodesic + scale * embedding``: the GMDS stress plus an embedding stress.

    Parameters
    ----------
    geodesic : EmbeddingObjective
    embedding : EmbeddingStress
        Over the same points and pairs.
    scale : float
        Factor of the embedding stress, in geodesic stress units.

    Notes
    -----
    The evaluation's ``distortion`` and ``target_distances`` are the geodesic ones, so
    ranking and reports keep their meaning; only ``value`` and ``gradient`` combine.
    """

    def __init__(self, geodesic: EmbeddingObjective, embedding: EmbeddingStress, scale: float) -> None:
        self.geodesic, self.embedding, self.scale = geodesic, embedding, float(scale)
        self.oracle = geodesic.oracle
        self.source_distances = geodesic.source_distances

    def __call__(self, points: SurfacePoints, gradient: bool = True) -> Evaluation:
        g = self.geodesic(points, gradient)
        e = self.embedding(points, gradient)
        grad = g.gradient + self.scale * e.gradient if gradient else None
        return Evaluation(g.value + self.scale * e.value, g.distortion, grad, g.target_distances)

    def point_terms(self, points: SurfacePoints) -> FloatArray:
        """Each point's share of the combined objective, (N,) float."""
        return self.geodesic.point_terms(points) + self.scale * self.embedding.point_terms(points)

    def row_terms(self, index: int, point: SurfacePoints, points: SurfacePoints) -> tuple[float, FloatArray]:
        """Block-coordinate terms of one point: the two objectives' terms, combined."""
        vg, gg = self.geodesic.row_terms(index, point, points)
        ve, ge = self.embedding.row_terms(index, point, points)
        return vg + self.scale * ve, gg + self.scale * ge
