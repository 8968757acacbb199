"""Geodesic distance between arbitrary surface points, interpolated from vertex rows.

For q' = (t, u) and q'' = (t', w) (see ../shared/docs/geodesic_interpolation.md):

    d(q', q'')^2 = u^T D2 w - c_t(u) - c_t'(w),   c_t(u) = sum_{i<j} u_i u_j l_ij^2

where D2 holds squared geodesic distances between the corners of t and t'. The
formula is exact for a planar point-source distance field and reproduces the
vertex distances at the corners. D2 is symmetrized from the rows of both sides.
Pairs whose triangles share a vertex use the straight-line distance, where the
far-field model does not hold; at that range chord and geodesic agree to second
order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray, IndexArray
from .oracle import GeodesicOracle

__all__ = [
    "CornerBlockCache",
    "PairDistances",
    "corner_spread",
    "pair_distances",
    "vertex_point_distances",
]

_EPS = 1e-12


def corner_spread(mesh: TriMesh, points: SurfacePoints) -> tuple[FloatArray, FloatArray]:
    """Spread of the triangle corners around each point and its gradient.

    Parameters
    ----------
    mesh : TriMesh
    points : SurfacePoints
        N points.

    Returns
    -------
    spread : (N,) float
        ``c_t(u) = sum_{i<j} u_i u_j l_ij^2 = sum_i u_i |x_i - p|^2``.
    gradient : (N, 3) float
        Partial derivatives with respect to ``u``.
    """
    u = points.bary
    sq = mesh.edge_lengths_sq[points.faces]  # column k: edge opposite corner k
    spread = u[:, 1] * u[:, 2] * sq[:, 0] + u[:, 2] * u[:, 0] * sq[:, 1] + u[:, 0] * u[:, 1] * sq[:, 2]
    grad = np.stack(
        [
            u[:, 2] * sq[:, 1] + u[:, 1] * sq[:, 2],
            u[:, 2] * sq[:, 0] + u[:, 0] * sq[:, 2],
            u[:, 1] * sq[:, 0] + u[:, 0] * sq[:, 1],
        ],
        axis=1,
    )
    return spread, grad


@dataclass(frozen=True)
class PairDistances:
    """Interpolated distances between two point sets and what their gradients need.

    Attributes
    ----------
    distances : (Na, Nb) float
    d_sq_du : (Na, 3, Nb) float
        Partial derivative of ``distances**2`` with respect to the barycentric
        coordinates of the points of set a (far pairs only).
    near : (Na, Nb) bool
        Pairs evaluated as straight-line distances.
    chord : (Na, Nb, 3) float or None
        ``p_a - p_b`` for the near pairs' gradient (zero elsewhere).
    """

    distances: FloatArray
    d_sq_du: FloatArray
    near: BoolArray
    chord: FloatArray

    def gradient_a(self, mesh: TriMesh, points_a: SurfacePoints, weights: FloatArray) -> FloatArray:
        """Tangent gradient at each point of set a of ``sum_ab weights_ab * d_ab``.

        Parameters
        ----------
        mesh : TriMesh
        points_a : SurfacePoints
            The Na points of set a.
        weights : (Na, Nb) float
            Derivative of the objective with respect to each distance.

        Returns
        -------
        (Na, 3) float
            Vectors in the plane of each point's triangle.
        """
        return _gradient(
            self.distances, self.d_sq_du, self.near, self.chord, np.ascontiguousarray(weights, np.float64),
            mesh.barycentric_gradients[points_a.faces], mesh.face_normals[points_a.faces],
        )


def pair_distances(
    oracle: GeodesicOracle,
    points_a: SurfacePoints,
    points_b: SurfacePoints | None = None,
    *,
    cache: CornerBlockCache | None = None,
) -> PairDistances:
    """Interpolated geodesic distances between two sets of surface points.

    Parameters
    ----------
    oracle : GeodesicOracle
        Distance rows of the mesh; rows of all corners involved are computed if missing.
    points_a : SurfacePoints
        Na points.
    points_b : SurfacePoints, optional
        Nb points; defaults to ``points_a`` (then the diagonal is zero).
    cache : CornerBlockCache, optional
        Keeps the corner distances of the last call (one set only), so that only the
        points that changed triangle since then are read from the rows again.

    Returns
    -------
    PairDistances
    """
    mesh = oracle.mesh
    same = points_b is None
    points_b = points_a if same else points_b
    corners_a = mesh.faces[points_a.faces]
    corners_b = mesh.faces[points_b.faces]
    if same:
        sq = (cache or CornerBlockCache())(oracle, corners_a)
    else:
        slots_a, slots_b = oracle.slots(corners_a), oracle.slots(corners_b)
        store = oracle.store  # taken after slots(): computing rows may reallocate it
        sq = 0.5 * (_corner_block(store, slots_a, corners_b) + _corner_block(store, slots_b, corners_a).T)
    spread_a, grad_spread_a = corner_spread(mesh, points_a)
    spread_b = spread_a if same else corner_spread(mesh, points_b)[0]
    pos_a = points_a.to_cartesian(mesh)
    pos_b = pos_a if same else points_b.to_cartesian(mesh)
    distances, d_sq_du, near, chord = _interpolate(
        sq, corners_a, points_a.bary, spread_a, grad_spread_a, pos_a,
        corners_b, points_b.bary, spread_b, pos_b, same,
    )
    return PairDistances(distances, d_sq_du, near, chord)


class CornerBlockCache:
    """Symmetrized squared distances between the corners of one set of points, kept between calls.

    Reading the (3N, 3N) block from the rows is memory-bound; between two steps of an
    optimization most points stay in their triangle, and only the rows and columns of
    the others are read again.
    """

    def __init__(self) -> None:
        self._corners = np.empty(0, np.int64)
        self._block = np.empty((0, 0))

    def __call__(self, oracle: GeodesicOracle, corners: IndexArray) -> FloatArray:
        """(3N, 3N) block for the (N, 3) corner vertex ids."""
        flat = np.ascontiguousarray(corners, dtype=np.int64).ravel()
        slots = oracle.slots(flat, speculate=True)
        store = oracle.store  # taken after slots(): computing rows may reallocate it
        if flat.shape != self._corners.shape:
            self._block = np.empty((flat.size, flat.size))
            changed = np.arange(flat.size)
        else:
            changed = np.flatnonzero(flat != self._corners)
        _update_block(self._block, store, slots, flat, changed)
        self._corners = flat
        return self._block


@njit(cache=True)
def _corner_block(store, slots, corners):
    """Squared distances from the corners with rows ``slots`` to the vertices ``corners``.

    Rows are walked one at a time, so each row's columns are read while it is in cache.
    """
    flat_slots = slots.ravel()
    flat_corners = corners.ravel()
    block = np.empty((flat_slots.size, flat_corners.size))
    for r in range(flat_slots.size):
        row = store[flat_slots[r]]
        for c in range(flat_corners.size):
            x = float(row[flat_corners[c]])
            block[r, c] = x * x
    return block


@njit(cache=True)
def _update_block(block, store, slots, corners, changed):
    for c in changed:
        row = store[slots[c]]
        for r in range(corners.size):
            x = float(row[corners[r]])
            y = float(store[slots[r], corners[c]])
            block[c, r] = block[r, c] = 0.5 * (x * x + y * y)


@njit(cache=True)
def _interpolate(sq, corners_a, u, spread_a, grad_spread_a, pos_a, corners_b, w, spread_b, pos_b, same):
    na, nb = len(u), len(w)
    distances = np.zeros((na, nb))
    d_sq_du = np.zeros((na, 3, nb))
    near = np.zeros((na, nb), np.bool_)
    chord = np.zeros((na, nb, 3))
    t = np.empty(3)
    for i in range(na):
        for j in range(nb):
            if same and i == j:
                near[i, j] = True
                continue
            shares = False
            for a in range(3):
                acc = 0.0
                for b in range(3):
                    shares = shares or corners_a[i, a] == corners_b[j, b]
                    acc += sq[3 * i + a, 3 * j + b] * w[j, b]
                t[a] = acc
                d_sq_du[i, a, j] = acc - grad_spread_a[i, a]
            if shares:
                near[i, j] = True
                d_sq = 0.0
                for k in range(3):
                    chord[i, j, k] = pos_a[i, k] - pos_b[j, k]
                    d_sq += chord[i, j, k] ** 2
            else:
                d_sq = u[i, 0] * t[0] + u[i, 1] * t[1] + u[i, 2] * t[2] - spread_a[i] - spread_b[j]
            distances[i, j] = np.sqrt(max(d_sq, 0.0))
    return distances, d_sq_du, near, chord


@njit(cache=True)
def _gradient(distances, d_sq_du, near, chord, weights, bary_grads, normals):
    na, nb = distances.shape
    g = np.zeros((na, 3))
    du = np.empty(3)
    for i in range(na):
        du[:] = 0.0
        g_near = np.zeros(3)
        for j in range(nb):
            if weights[i, j] == 0.0:
                continue
            d = max(distances[i, j], _EPS)
            if near[i, j]:
                for k in range(3):
                    g_near[k] += weights[i, j] / d * chord[i, j, k]
            else:
                c = weights[i, j] / (2.0 * d)
                for a in range(3):
                    du[a] += c * d_sq_du[i, a, j]
        normal_part = g_near[0] * normals[i, 0] + g_near[1] * normals[i, 1] + g_near[2] * normals[i, 2]
        for k in range(3):
            g[i, k] = (du[0] * bary_grads[i, 0, k] + du[1] * bary_grads[i, 1, k] + du[2] * bary_grads[i, 2, k]
                       + g_near[k] - normal_part * normals[i, k])
    return g


def vertex_point_distances(
    oracle: GeodesicOracle, points: SurfacePoints, vertex_ids=None
) -> FloatArray:
    """Distances from mesh vertices to surface points, from the points' corner rows.

    Parameters
    ----------
    oracle : GeodesicOracle
    points : SurfacePoints
        N points.
    vertex_ids : (k,) int, optional
        Vertices to evaluate at; defaults to all M vertices.

    Returns
    -------
    (N, k) float
    """
    mesh = oracle.mesh
    corners = mesh.faces[points.faces]  # (N, 3)
    slots = oracle.slots(corners)
    rows = oracle.store[slots.ravel()]
    if vertex_ids is not None:
        rows = rows[:, vertex_ids]
    rows = rows.astype(np.float64).reshape(len(points), 3, -1)
    c, _ = corner_spread(mesh, points)
    d_sq = np.einsum("na,nak->nk", points.bary, rows**2) - c[:, None]
    return np.sqrt(np.maximum(d_sq, 0.0))
