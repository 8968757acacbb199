"""Dense map: every source vertex to a target surface point, from the embedded samples (eq. 6)."""

from __future__ import annotations

import numba
import numpy as np

from ..geodesics.interpolation import vertex_point_distances
from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray

__all__ = ["dense_map"]


def dense_map(
    source_rows: FloatArray,
    target_oracle: GeodesicOracle,
    embedded: SurfacePoints,
    *,
    neighbours: int = 10,
    radius_factor: float = 2.0,
) -> SurfacePoints:
    """Map every source vertex through eq. (6) against the N embedded samples.

    Each source vertex v goes to the target vertex q minimizing
    ``sum_j (d_Q(q, q'_j) - d_S(v, s_j))^2`` over its ``neighbours`` nearest samples.
    The search for the vertices of one sample's Voronoi cell is limited to target
    vertices within ``radius_factor`` times the cell's radius of that sample's image,
    so the cost grows like M_s times the cell size rather than M_s times M_t. Compiled: the
    same map as the numpy loop over cells it replaced, in half the time on faust_r pairs.

    Parameters
    ----------
    source_rows : (N, M_s) float
        Source geodesic distances from the samples to every source vertex.
    target_oracle : GeodesicOracle
        Target rows (the corners of the embedded points are already cached).
    embedded : SurfacePoints
        The samples' images on the target.
    neighbours : int
    radius_factor : float

    Returns
    -------
    SurfacePoints
        M_s points, one per source vertex, in source vertex order.
    """
    n, m_s = source_rows.shape
    d_q = vertex_point_distances(target_oracle, embedded)  # (N, M_t)
    k = min(neighbours, n)
    nbrs = np.argpartition(source_rows, k - 1, axis=0)[:k].T  # (M_s, k)
    cell = np.argmin(source_rows, axis=0)
    margin = 2.0 * target_oracle.mesh.mean_edge_length
    radius = np.full(n, -np.inf)
    np.maximum.at(radius, cell, source_rows[cell, np.arange(m_s)])
    radius = radius_factor * radius + margin
    # the candidates of each cell: target vertices within its radius of the sample's image
    offsets, candidates = [0], []
    for j in range(n):
        cand = np.flatnonzero(d_q[j] <= radius[j]) if np.isfinite(radius[j]) else np.empty(0, np.int64)
        if len(cand) == 0:
            cand = np.array([int(np.argmin(d_q[j]))])
        candidates.append(cand)
        offsets.append(offsets[-1] + len(cand))
    d_s = np.take_along_axis(source_rows, nbrs.T, axis=0).T  # (M_s, k): distances to those samples
    best = _best_candidates(np.ascontiguousarray(d_q.T, dtype=np.float64), np.ascontiguousarray(d_s, dtype=np.float64),
                            np.ascontiguousarray(nbrs, dtype=np.int64), cell.astype(np.int64),
                            np.asarray(offsets, dtype=np.int64), np.concatenate(candidates).astype(np.int64))
    return SurfacePoints.from_vertices(target_oracle.mesh, best)


@numba.njit(parallel=True, cache=True, nogil=True)
def _best_candidates(d_qt, d_s, nbrs, cell, offsets, candidates):  # pragma: no cover - compiled
    """For each source vertex, the candidate of its cell with the least eq. (6) cost.

    ``d_qt`` (M_t, N): target distances to the images; ``d_s`` (M_s, k): source distances to the
    ``nbrs`` (M_s, k) samples nearest each source vertex. Ties go to the first candidate.
    """
    m_s, k = nbrs.shape
    best = np.empty(m_s, dtype=np.int64)
    for v in numba.prange(m_s):
        j = cell[v]
        lowest = np.inf
        pick = candidates[offsets[j]]
        for slot in range(offsets[j], offsets[j + 1]):
            q = candidates[slot]
            cost = 0.0
            for t in range(k):
                r = d_qt[q, nbrs[v, t]] - d_s[v, t]
                cost += r * r
            if cost < lowest:
                lowest, pick = cost, q
        best[v] = pick
    return best
