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

from .geodesics import GeodesicOracle
from .mesh import TriMesh
from .surface_points import SurfacePoints
from .typed import BoolArray, FloatArray

__all__ = [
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


def _shares_vertex(mesh: TriMesh, a: SurfacePoints, b: SurfacePoints) -> BoolArray:
    fa = mesh.faces[a.faces]
    fb = mesh.faces[b.faces]
    return np.any(fa[:, None, :, None] == fb[None, :, None, :], axis=(2, 3))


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
        d = np.maximum(self.distances, _EPS)
        far_w = np.where(self.near, 0.0, weights / (2.0 * d))
        du = np.einsum("iaj,ij->ia", self.d_sq_du, far_w)
        grads = mesh.barycentric_gradients[points_a.faces]  # (Na, 3 corners, 3 xyz)
        g = np.einsum("ia,iax->ix", du, grads)
        if self.near.any():
            near_w = np.where(self.near, weights / d, 0.0)
            g_near = np.einsum("ij,ijx->ix", near_w, self.chord)
            n = mesh.face_normals[points_a.faces]
            g_near -= np.sum(g_near * n, axis=1, keepdims=True) * n
            g += g_near
        return g


def pair_distances(
    oracle: GeodesicOracle,
    points_a: SurfacePoints,
    points_b: SurfacePoints | None = None,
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

    Returns
    -------
    PairDistances
    """
    mesh = oracle.mesh
    same = points_b is None
    points_b = points_a if same else points_b
    corners_a = mesh.faces[points_a.faces].ravel()
    corners_b = mesh.faces[points_b.faces].ravel()
    slots_a = oracle.slots(corners_a)
    slots_b = slots_a if same else oracle.slots(corners_b)
    store = oracle.store  # taken after slots(): computing rows may reallocate it
    x_ab = store[slots_a][:, corners_b].astype(np.float64) ** 2  # rows of a's corners
    if same:
        sq = 0.5 * (x_ab + x_ab.T)
    else:
        x_ba = store[slots_b][:, corners_a].astype(np.float64) ** 2
        sq = 0.5 * (x_ab + x_ba.T)
    na, nb = len(points_a), len(points_b)
    sq = sq.reshape(na, 3, nb, 3)
    u, w = points_a.bary, points_b.bary
    t = np.einsum("iajb,jb->iaj", sq, w)  # (Na, 3, Nb)
    c_a, grad_c_a = corner_spread(mesh, points_a)
    c_b = c_a if same else corner_spread(mesh, points_b)[0]
    d_sq = np.einsum("ia,iaj->ij", u, t) - c_a[:, None] - c_b[None, :]
    d_sq_du = t - grad_c_a[:, :, None]

    near = _shares_vertex(mesh, points_a, points_b)
    chord = np.zeros((na, nb, 3))
    if near.any():
        pa = points_a.to_cartesian(mesh)
        pb = pa if same else points_b.to_cartesian(mesh)
        ii, jj = np.nonzero(near)
        chord[ii, jj] = pa[ii] - pb[jj]
        d_sq[ii, jj] = np.sum(chord[ii, jj] ** 2, axis=1)
    distances = np.sqrt(np.maximum(d_sq, 0.0))
    if same:
        np.fill_diagonal(distances, 0.0)
        np.fill_diagonal(near, True)
    return PairDistances(distances, d_sq_du, near, chord)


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
