"""Move surface points along tangent directions, unfolding the path across triangle edges.

Section 3.1 of the paper: a point moves on a straight line inside its triangle; at an
edge the next triangle is unfolded about the shared edge into the current plane and the
line goes on, until the path has the asked length. At a boundary edge the point slides
along the edge with the tangential part of its direction. Points never leave the surface.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .mesh import TriMesh
from .surface_points import SurfacePoints
from .typed import FloatArray

__all__ = ["walk"]

MAX_CROSSINGS = 200


@njit(cache=True, nogil=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, nogil=True)
def _walk(faces, bary, direction, remaining, mesh_faces, vertices, normals, bary_grads,
          nbr_face, nbr_corner, tiny_rate):
    """Walk every point in place: ``faces`` (N,), ``bary`` (N, 3), unit ``direction`` (N, 3)."""
    rate = np.empty(3)
    e = np.empty(3)
    across_old = np.empty(3)
    across_new = np.empty(3)
    for i in range(len(faces)):
        f = faces[i]
        rem = remaining[i]
        slid = False  # the last crossing was a slide along a boundary edge
        u = bary[i]
        d = direction[i]
        for _ in range(MAX_CROSSINGS):
            if rem <= 0.0:
                break
            edge, tmin = -1, np.inf
            for a in range(3):
                rate[a] = _dot(bary_grads[f, a], d)
                if rate[a] < -tiny_rate and u[a] / -rate[a] < tmin:
                    edge, tmin = a, u[a] / -rate[a]
            arrive = tmin >= rem
            step = rem if arrive else tmin
            for a in range(3):
                u[a] = max(u[a] + step * rate[a], 0.0)
            if not arrive:
                u[edge] = 0.0
            total = u[0] + u[1] + u[2]
            for a in range(3):
                u[a] /= total
            rem -= step
            if arrive:
                break
            corner_a, corner_b = (edge + 1) % 3, (edge + 2) % 3
            va, vb = mesh_faces[f, corner_a], mesh_faces[f, corner_b]
            for x in range(3):
                e[x] = vertices[vb, x] - vertices[va, x]
            norm = np.sqrt(_dot(e, e))
            for x in range(3):
                e[x] /= norm
            along = _dot(d, e)
            nf = nbr_face[f, edge]
            if nf < 0:
                # in a boundary corner the slide along one edge runs straight into the other:
                # two boundary crossings without moving in between mean the point is stuck
                if abs(along) <= 1e-6 or (slid and step <= 0.0):
                    rem = 0.0
                    d[:] = 0.0
                else:
                    d[:] = e * np.sign(along)
                    rem *= abs(along)
                slid = True
                continue
            slid = False
            # barycentric coordinates of the crossing point in the new face
            ua, ub = u[corner_a], u[corner_b]
            for a in range(3):
                w = mesh_faces[nf, a]
                u[a] = ua if w == va else (ub if w == vb else 0.0)
            # unfold: keep the component along the edge, turn the across-edge part
            _cross_into(e, normals[f], across_old)
            if _dot(across_old, d) < 0:
                across_old *= -1.0
            _cross_into(e, normals[nf], across_new)
            o = mesh_faces[nf, nbr_corner[f, edge]]
            away = 0.0
            for x in range(3):
                away += across_new[x] * (vertices[o, x] - vertices[va, x])
            if away < 0:
                across_new *= -1.0
            part = _dot(d, across_old)
            for x in range(3):
                d[x] = along * e[x] + part * across_new[x]
            norm = max(np.sqrt(_dot(d, d)), 1e-300)
            for x in range(3):
                d[x] /= norm
            f = nf
        faces[i] = f


@njit(cache=True, nogil=True, inline="always")
def _cross_into(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


def walk(
    mesh: TriMesh, points: SurfacePoints, displacement: FloatArray
) -> tuple[SurfacePoints, FloatArray]:
    """Walk each point along its displacement vector, on the surface.

    Parameters
    ----------
    mesh : TriMesh
    points : SurfacePoints
        N start points.
    displacement : (N, 3) float
        Tangent vector per point (its component along the face normal is dropped);
        its length is the length of the path.

    Returns
    -------
    points : SurfacePoints
        End points.
    transported : (N, 3) float
        The displacement carried along the path into the end triangle's plane
        (same length), for conjugate-gradient directions.
    """
    faces = points.faces.astype(np.int64)
    u = points.bary.astype(np.float64)
    normals = mesh.face_normals
    vec = np.asarray(displacement, dtype=np.float64)
    n = normals[faces]
    vec = vec - np.sum(vec * n, axis=1, keepdims=True) * n
    length = np.linalg.norm(vec, axis=1)
    direction = np.divide(vec, length[:, None], out=np.zeros_like(vec), where=length[:, None] > 0)
    nbr_face, nbr_corner = mesh.face_adjacency
    _walk(faces, u, direction, length.copy(), mesh.faces, mesh.vertices, normals,
          mesh.barycentric_gradients, nbr_face, nbr_corner, 1e-10 / max(mesh.mean_edge_length, 1e-300))
    return SurfacePoints(faces, u), direction * length[:, None]


def feasible_directions(mesh: TriMesh, points: SurfacePoints, vectors: FloatArray) -> FloatArray:
    """Drop the part of each tangent vector that would push a point off a boundary edge.

    A point that lies on a boundary edge (its barycentric coordinate opposite the edge is
    zero) can only slide along the edge or move inwards; a descent step that points
    outwards would be cut short by the walk, and the line search would then expect a
    decrease the step cannot give.

    Parameters
    ----------
    mesh : TriMesh
    points : SurfacePoints
        N points.
    vectors : (N, 3) float
        Tangent vectors in each point's triangle plane.

    Returns
    -------
    (N, 3) float
        The vectors projected onto the directions the points can move in.
    """
    out = np.array(vectors, dtype=np.float64)
    nbr_face, _ = mesh.face_adjacency
    on_edge = (points.bary <= 1e-12) & (nbr_face[points.faces] < 0)  # (N, 3) corner opposite the edge
    for i, k in zip(*np.nonzero(on_edge)):
        inward = mesh.barycentric_gradients[points.faces[i], k]  # points into the triangle
        along = float(out[i] @ inward)
        if along < 0:
            out[i] -= along / float(inward @ inward) * inward
    return out
