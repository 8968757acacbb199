"""Texture transfer through a dense map: alpha_S = alpha_Q o phi (Section 6.1 of the paper).

The dense map phi sends every vertex of S to a point of Q (a triangle and barycentric
coordinates). Attributes of Q (positions, per-vertex colours, texture coordinates) are
evaluated at those points and become attributes of S's vertices.
"""

from __future__ import annotations

from itertools import product

import numpy as np

from ..errors import GMDSError
from ..map_inversion import check_dense_map
from ..mesh import TriMesh
from ..surface_points import SurfacePoints, carry_values
from ..typed import FloatArray, IndexArray

__all__ = [
    "carry_uv",
    "carry_values",
    "transfer_colors",
    "transfer_texture",
    "transfer_uv",
]

_MAX_CHARTS = 4  # texture charts considered per mapped point (a seam vertex rarely joins more)


def carry_uv(target: TriMesh, points: SurfacePoints) -> FloatArray:
    """(N, 2) float: the texture coordinates of surface points, in the chart of their triangle."""
    if not target.has_uv:
        raise GMDSError(f"{target.name} has no texture coordinates to carry")
    return np.einsum("ni,nij->nj", points.bary, target.uv[target.face_uv[points.faces]])


def _vertex_charts(target: TriMesh) -> FloatArray:
    """(M_t, C, 2) float: the distinct UVs of every target vertex (NaN padded), C <= _MAX_CHARTS."""
    corner_v = target.faces.ravel()
    corner_uv = target.uv[target.face_uv.ravel()]
    table = np.unique(np.column_stack([corner_v, corner_uv]), axis=0)  # sorted by vertex
    vertex = table[:, 0].astype(np.int64)
    first = np.searchsorted(vertex, vertex, side="left")
    slot = np.arange(len(vertex)) - first
    keep = slot < _MAX_CHARTS
    width = int(slot[keep].max()) + 1 if len(slot) else 1
    charts = np.full((target.n_vertices, width, 2), np.nan)
    charts[vertex[keep], slot[keep]] = table[keep, 1:]
    return charts


def _point_charts(target: TriMesh, points: SurfacePoints, tol: float = 1e-9) -> FloatArray:
    """(N, C, 2) float: UV candidates of each point; the first is its own triangle's chart.

    A point inside a triangle has one chart. A point on a vertex that lies on a UV seam
    can be read in every chart that vertex belongs to.
    """
    own = carry_uv(target, points)
    charts = _vertex_charts(target)
    corner = np.argmax(points.bary, axis=1)
    on_vertex = points.bary[np.arange(len(points)), corner] >= 1.0 - tol
    vertex = target.faces[points.faces, corner]
    extra = np.where(on_vertex[:, None, None], charts[vertex], np.nan)
    return np.concatenate([own[:, None, :], extra], axis=1)


def transfer_uv(source: TriMesh, target: TriMesh, dense: SurfacePoints) -> tuple[FloatArray, IndexArray]:
    """Texture coordinates for ``source`` read from ``target`` at the mapped points.

    Each source triangle takes, for its three corners, the combination of texture
    charts with the shortest UV perimeter: a triangle whose corners land on both sides
    of a target seam then lies in one chart instead of stretching across the image.

    Parameters
    ----------
    source : TriMesh
        M_s vertices, F_s faces.
    target : TriMesh
        With ``uv`` and ``face_uv``.
    dense : SurfacePoints
        Image on ``target`` of every source vertex (M_s points).

    Returns
    -------
    uv : (K, 2) float
        Distinct texture coordinates.
    face_uv : (F_s, 3) int
        Index into ``uv`` of each source face corner.
    """
    check_dense_map(source, target, dense)
    if not target.has_uv:
        raise GMDSError(f"{target.name} has no texture coordinates to transfer")
    cand = _point_charts(target, dense)  # (M_s, C, 2)
    n_c = cand.shape[1]
    corners = cand[source.faces]  # (F_s, 3, C, 2)
    best_cost = np.full(source.n_faces, np.inf)
    best = np.zeros((source.n_faces, 3), dtype=np.int64)
    for combo in product(range(n_c), repeat=3):  # combo (0, 0, 0) first: own charts win ties
        uv = corners[:, [0, 1, 2], list(combo)]  # (F_s, 3, 2)
        cost = np.linalg.norm(uv - np.roll(uv, 1, axis=1), axis=2).sum(axis=1)
        better = cost < best_cost - 1e-12  # NaN (missing chart) is never better
        best_cost[better] = cost[better]
        best[better] = combo
    chosen = corners[np.arange(source.n_faces)[:, None], np.arange(3)[None, :], best]  # (F_s, 3, 2)
    uv, inverse = np.unique(chosen.reshape(-1, 2), axis=0, return_inverse=True)
    return uv, inverse.reshape(-1, 3)


def transfer_texture(source: TriMesh, target: TriMesh, dense: SurfacePoints) -> TriMesh:
    """``source`` with the texture of ``target`` carried through the dense map.

    Parameters
    ----------
    source : TriMesh
        The mesh to texture (its vertices and faces are kept in their order).
    target : TriMesh
        A textured mesh (``uv``, ``face_uv``, and usually ``texture_path``).
    dense : SurfacePoints
        Image on ``target`` of every source vertex.

    Returns
    -------
    TriMesh
        Same vertices and faces as ``source``, with ``uv``, ``face_uv`` and the
        target's ``texture_path``.
    """
    uv, face_uv = transfer_uv(source, target, dense)
    return TriMesh(source.vertices, source.faces, uv, face_uv, target.texture_path, source.name)


def transfer_colors(source: TriMesh, target: TriMesh, dense: SurfacePoints, colors: FloatArray) -> FloatArray:
    """(M_s, k) float: per-vertex colours of ``target`` carried to the source vertices.

    Parameters
    ----------
    source, target : TriMesh
    dense : SurfacePoints
        Image on ``target`` of every source vertex.
    colors : (M_t, k) float
        Colour of every target vertex (any channels, e.g. RGB in [0, 1]).
    """
    check_dense_map(source, target, dense)
    return carry_values(target, dense, colors)
