"""Move surface points along tangent directions, unfolding the path across triangle edges.

Section 3.1 of the paper: a point moves on a straight line inside its triangle; at an
edge the next triangle is unfolded about the shared edge into the current plane and the
line goes on, until the path has the asked length. At a boundary edge the point slides
along the edge with the tangential part of its direction. Points never leave the surface.
"""

from __future__ import annotations

import numpy as np

from .mesh import TriMesh
from .surface_points import SurfacePoints
from .typed import FloatArray

__all__ = ["walk"]

MAX_CROSSINGS = 200


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross product of (n, 3) arrays (numpy's cross costs more than the walk step)."""
    return np.stack(
        [a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
         a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]],
        axis=1,
    )


def _project_to_plane(vectors: FloatArray, normals: FloatArray) -> FloatArray:
    return vectors - np.sum(vectors * normals, axis=1, keepdims=True) * normals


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
    faces = points.faces.copy()
    u = points.bary.copy()
    normals = mesh.face_normals
    vec = _project_to_plane(np.asarray(displacement, dtype=np.float64), normals[faces])
    length = np.linalg.norm(vec, axis=1)
    remaining = length.copy()
    direction = np.divide(vec, length[:, None], out=np.zeros_like(vec), where=length[:, None] > 0)
    active = remaining > 0
    nbr_face, nbr_corner = mesh.face_adjacency
    tiny_rate = 1e-10 / max(mesh.mean_edge_length, 1e-300)
    slid = np.zeros(len(faces), dtype=bool)  # the last crossing was a slide along a boundary edge

    for _ in range(MAX_CROSSINGS):
        idx = np.flatnonzero(active)
        if len(idx) == 0:
            break
        f = faces[idx]
        rate = np.einsum("kax,kx->ka", mesh.barycentric_gradients[f], direction[idx])
        ui = u[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(rate < -tiny_rate, ui / -rate, np.inf)
        edge = np.argmin(tau, axis=1)
        tmin = tau[np.arange(len(idx)), edge]
        rem = remaining[idx]
        arrive = tmin >= rem
        step = np.where(arrive, rem, tmin)
        ui = ui + step[:, None] * rate
        cross = ~arrive
        ui[np.flatnonzero(cross), edge[cross]] = 0.0
        ui = np.clip(ui, 0.0, None)
        ui /= ui.sum(axis=1, keepdims=True)
        u[idx] = ui
        remaining[idx] = rem - step
        active[idx[arrive]] = False
        if not cross.any():
            break

        c = idx[cross]
        ce = edge[cross]
        cf = faces[c]
        nf = nbr_face[cf, ce]
        corner_a = (ce + 1) % 3
        corner_b = (ce + 2) % 3
        va = mesh.faces[cf, corner_a]
        vb = mesh.faces[cf, corner_b]
        e = mesh.vertices[vb] - mesh.vertices[va]
        e /= np.linalg.norm(e, axis=1, keepdims=True)
        d_old = direction[c]
        along = np.sum(d_old * e, axis=1)

        boundary = nf < 0
        if boundary.any():
            b = c[boundary]
            slide = along[boundary]
            new_dir = slide[:, None] * e[boundary]
            keep = np.abs(slide) > 1e-6
            # in a boundary corner the slide along one edge runs straight into the other:
            # two boundary crossings without moving in between mean the point is stuck
            keep &= ~(slid[b] & (step[cross][boundary] <= 0))
            direction[b] = np.divide(
                new_dir, np.abs(slide)[:, None], out=np.zeros_like(new_dir), where=keep[:, None]
            )
            remaining[b] *= np.abs(slide)
            active[b[~keep]] = False
            slid[b] = True

        inner = ~boundary
        if inner.any():
            k = c[inner]
            slid[k] = False
            f_old, f_new = cf[inner], nf[inner]
            va_i, vb_i = va[inner], vb[inner]
            e_i, along_i = e[inner], along[inner]
            # barycentric coordinates of the crossing point in the new face
            u_old = u[k]
            ua = u_old[np.arange(len(k)), corner_a[inner]]
            ub = u_old[np.arange(len(k)), corner_b[inner]]
            new_faces = mesh.faces[f_new]
            u_new = np.zeros((len(k), 3))
            u_new[new_faces == va_i[:, None]] = ua
            u_new[new_faces == vb_i[:, None]] = ub
            # unfold: keep the component along the edge, turn the across-edge part
            n_old, n_new = normals[f_old], normals[f_new]
            across_old = _cross(e_i, n_old)
            flip = np.sum(across_old * direction[k], axis=1) < 0
            across_old[flip] *= -1
            across_new = _cross(e_i, n_new)
            opposite = mesh.vertices[new_faces[np.arange(len(k)), nbr_corner[f_old, edge[cross][inner]]]]
            away = np.sum(across_new * (opposite - mesh.vertices[va_i]), axis=1) < 0
            across_new[away] *= -1
            across_part = np.sum(direction[k] * across_old, axis=1)
            d_new = along_i[:, None] * e_i + across_part[:, None] * across_new
            d_new /= np.maximum(np.linalg.norm(d_new, axis=1, keepdims=True), 1e-300)
            faces[k] = f_new
            u[k] = u_new
            direction[k] = d_new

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
