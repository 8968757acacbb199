"""Dense map: every source vertex to a target surface point, from the embedded samples (eq. 6)."""

from __future__ import annotations

import numpy as np

from .distance_interpolation import vertex_point_distances
from .geodesics import GeodesicOracle
from .surface_points import SurfacePoints
from .typed import FloatArray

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
    so the cost grows like M_s times the cell size rather than M_s times M_t.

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
    best = np.empty(m_s, dtype=np.int64)
    for j in range(n):
        members = np.flatnonzero(cell == j)
        if len(members) == 0:
            continue
        radius = radius_factor * source_rows[j, members].max() + margin
        cand = np.flatnonzero(d_q[j] <= radius)
        if len(cand) == 0:
            cand = np.array([int(np.argmin(d_q[j]))])
        idx = nbrs[members]  # (b, k)
        ds = np.take_along_axis(source_rows[:, members].T, idx, axis=1)  # (b, k)
        near = d_q[:, cand]  # (N, c)
        cost = np.zeros((len(members), len(cand)))
        for t in range(k):  # summed neighbour by neighbour: (b, c) at a time, never (b, k, c)
            cost += (near[idx[:, t]] - ds[:, t, None]) ** 2
        best[members] = cand[np.argmin(cost, axis=1)]
    return SurfacePoints.from_vertices(target_oracle.mesh, best)
