"""Fast marching geodesic distances on triangle meshes, compiled with numba.

Each vertex is frozen once, in order of distance, and its triangles update their other
corners from the two frozen corners by unfolding: the virtual point source that has the two
corner distances is placed in the triangle's plane and the distance is the straight line from
it, when that line enters through the opposite edge; otherwise along an edge (Kimmel and
Sethian's update with the obtuse case handled by the edge path). Sources of one batch run in
parallel threads, outside the GIL.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray

__all__ = ["FastMarchingSolver"]

_FAR, _TRIAL, _FROZEN = 0, 1, 2


@njit(cache=True, nogil=True, inline="always")
def _sift_up(heap, pos, key, i):
    v = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        u = heap[parent]
        if key[u] <= key[v]:
            break
        heap[i] = u
        pos[u] = i
        i = parent
    heap[i] = v
    pos[v] = i


@njit(cache=True, nogil=True, inline="always")
def _sift_down(heap, pos, key, i, size):
    v = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and key[heap[child + 1]] < key[heap[child]]:
            child += 1
        u = heap[child]
        if key[v] <= key[u]:
            break
        heap[i] = u
        pos[u] = i
        i = child
    heap[i] = v
    pos[v] = i


@njit(cache=True, nogil=True)
def _triangle_update(ua, ub, la, lb, c):
    """Distance at corner W of triangle (W, A, B) from frozen values at A and B.

    ``la = |WA|``, ``lb = |WB|``, ``c = |AB|``.
    """
    edge_path = min(ua + la, ub + lb)
    if c <= 0.0:
        return edge_path
    # A at the origin, B on the positive x axis, W above it, the source below
    wx = (la * la - lb * lb + c * c) / (2.0 * c)
    wy2 = la * la - wx * wx
    sx = (ua * ua - ub * ub + c * c) / (2.0 * c)
    sy2 = ua * ua - sx * sx
    if wy2 <= 0.0 or sy2 < 0.0:
        return edge_path
    wy = np.sqrt(wy2)
    sy = -np.sqrt(sy2)
    cross = sx + (wx - sx) * (-sy) / (wy - sy)
    if cross < 0.0 or cross > c:
        return edge_path
    direct = np.sqrt((wx - sx) ** 2 + (wy - sy) ** 2)
    return min(direct, edge_path)


@njit(cache=True, nogil=True)
def _march(source, faces, lengths, vf_ptr, vf_idx, dist):
    """Fill ``dist`` (M,) with distances from vertex ``source``.

    One source only: an update from two corners reached by different fronts would place
    the virtual source nowhere real.
    """
    m = dist.shape[0]
    state = np.zeros(m, np.int8)
    heap = np.empty(m, np.int64)
    pos = np.full(m, -1, np.int64)
    dist[:] = np.inf
    dist[source] = 0.0
    state[source] = _TRIAL
    heap[0] = source
    pos[source] = 0
    size = 1
    while size > 0:
        v = heap[0]
        size -= 1
        if size > 0:
            heap[0] = heap[size]
            pos[heap[0]] = 0
            _sift_down(heap, pos, dist, 0, size)
        state[v] = _FROZEN
        for k in range(vf_ptr[v], vf_ptr[v + 1]):
            f = vf_idx[k]
            for corner in range(3):
                w = faces[f, corner]
                if state[w] == _FROZEN:
                    continue
                a = faces[f, (corner + 1) % 3]
                b = faces[f, (corner + 2) % 3]
                lb = lengths[f, (corner + 1) % 3]  # |WB| is opposite corner A
                la = lengths[f, (corner + 2) % 3]  # |WA| is opposite corner B
                if state[a] == _FROZEN and state[b] == _FROZEN:
                    cand = _triangle_update(dist[a], dist[b], la, lb, lengths[f, corner])
                elif state[a] == _FROZEN:
                    cand = dist[a] + la
                else:
                    cand = dist[b] + lb
                if cand < dist[w]:
                    dist[w] = cand
                    if state[w] == _FAR:
                        state[w] = _TRIAL
                        heap[size] = w
                        size += 1
                        _sift_up(heap, pos, dist, size - 1)
                    else:
                        _sift_up(heap, pos, dist, pos[w])


@njit(cache=True, parallel=True, nogil=True)
def _rows(sources, faces, lengths, vf_ptr, vf_idx, out):
    m = out.shape[1]
    for i in prange(sources.shape[0]):
        dist = np.empty(m, np.float64)
        _march(sources[i], faces, lengths, vf_ptr, vf_idx, dist)
        for j in range(m):
            out[i, j] = dist[j]


class FastMarchingSolver:
    """Fast marching from vertex sources on one mesh.

    Works on any triangle mesh, non-manifold edges included. Rows are consistent
    between neighbouring sources (1-Lipschitz up to rounding), which the stress
    gradient needs. Measured accuracy: see ``tests/core/test_geodesics.py`` and
    :class:`~gmds_core.geodesics.oracle.GeodesicOracle`.

    Parameters
    ----------
    mesh : TriMesh
    """

    def __init__(self, mesh: TriMesh) -> None:
        self.mesh = mesh
        self._faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
        self._lengths = np.ascontiguousarray(np.sqrt(mesh.edge_lengths_sq), dtype=np.float64)
        self._vf_ptr, self._vf_idx = mesh.vertex_faces

    def distances(self, sources: IndexArray, dtype=np.float32) -> FloatArray:
        """One row per source vertex.

        Parameters
        ----------
        sources : (k,) int
        dtype : numpy dtype, optional

        Returns
        -------
        (k, M) float
        """
        sources = np.ascontiguousarray(sources, dtype=np.int64)
        out = np.empty((len(sources), self.mesh.n_vertices), dtype=dtype)
        if len(sources):
            _rows(sources, self._faces, self._lengths, self._vf_ptr, self._vf_idx, out)
        return out
