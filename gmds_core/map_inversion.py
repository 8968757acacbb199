"""The inverse of a dense map: every target vertex back to a point of the source.

The dense map phi sends the source vertices onto the target; the source triangles with
their corners moved there (the *pushed* source) cover the target. A target vertex is
sent to the closest point of the pushed source, read in the source triangle it lies in.
This is how Section 6.4 of the paper uses phi^{-1}, and how a texture is carried from a
(cropped) source reference onto a frame (Section 6.2).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .errors import GMDSError
from .mesh import TriMesh
from .surface_points import SurfacePoints
from .typed import FloatArray

__all__ = ["check_dense_map", "closest_points_on_triangles", "invert_dense_map", "invert_with_gaps"]


def check_dense_map(source: TriMesh, target: TriMesh, dense: SurfacePoints | None) -> SurfacePoints:
    """Stop a map that does not send every source vertex onto the target.

    Parameters
    ----------
    source, target : TriMesh
    dense : SurfacePoints or None
        ``source.n_vertices`` points on ``target``.

    Returns
    -------
    SurfacePoints
        ``dense`` itself.

    Raises
    ------
    GMDSError
        When the map is missing (match with ``dense=True``), has the wrong length, or
        refers to triangles the target does not have.
    """
    if dense is None:
        raise GMDSError("the correspondence has no dense map: match with dense=True (command line: --dense)")
    if len(dense) != source.n_vertices:
        raise GMDSError(
            f"the dense map has {len(dense)} points but {source.name} has {source.n_vertices} vertices: "
            "it was computed for another source mesh"
        )
    if len(dense) and (dense.faces.min() < 0 or dense.faces.max() >= target.n_faces):
        raise GMDSError(
            f"the dense map refers to triangle {int(dense.faces.max())} but {target.name} has "
            f"{target.n_faces}: it was computed for another target mesh"
        )
    return dense


def closest_points_on_triangles(points: FloatArray, triangles: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Closest point of each triangle to each point (Ericson, Real-Time Collision Detection 5.1.5).

    Parameters
    ----------
    points : (N, 3) float
    triangles : (N, 3, 3) float
        One triangle (three corners) per point; degenerate triangles are allowed.

    Returns
    -------
    bary : (N, 3) float
        Barycentric coordinates of the closest point.
    distance_sq : (N,) float
    """
    p = np.asarray(points, dtype=np.float64)
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    ab, ac, ap = b - a, c - a, p - a
    d00, d01, d11 = (ab * ab).sum(1), (ab * ac).sum(1), (ac * ac).sum(1)
    d20, d21 = (ap * ab).sum(1), (ap * ac).sum(1)
    det = d00 * d11 - d01 * d01
    ok = det > 1e-14 * np.maximum(d00 * d11, 1e-300)
    safe = np.where(ok, det, 1.0)
    v = (d11 * d20 - d01 * d21) / safe
    w = (d00 * d21 - d01 * d20) / safe
    inside = ok & (v >= 0) & (w >= 0) & (v + w <= 1)
    bary = np.column_stack([1 - v - w, v, w])
    best_d = np.where(inside, np.sum((p - (a + v[:, None] * ab + w[:, None] * ac)) ** 2, 1), np.inf)
    best = np.where(inside[:, None], bary, 0.0)
    # outside (or degenerate): the closest point lies on one of the three edges
    for i, j in ((0, 1), (1, 2), (2, 0)):
        e0, e1 = triangles[:, i], triangles[:, j]
        edge = e1 - e0
        length_sq = (edge * edge).sum(1)
        t = np.clip(((p - e0) * edge).sum(1) / np.where(length_sq > 0, length_sq, 1.0), 0.0, 1.0)
        d = np.sum((p - (e0 + t[:, None] * edge)) ** 2, 1)
        closer = ~inside & (d < best_d)
        edge_bary = np.zeros_like(bary)
        edge_bary[:, i], edge_bary[:, j] = 1 - t, t
        best = np.where(closer[:, None], edge_bary, best)
        best_d = np.where(closer, d, best_d)
    return best, best_d


def invert_dense_map(source: TriMesh, target: TriMesh, dense: SurfacePoints, *, candidates: int = 24) -> SurfacePoints:
    """Map every target vertex back onto the source through the pushed source surface.

    :func:`invert_with_gaps` without the gaps (same parameters).

    Returns
    -------
    SurfacePoints
        M_t points on ``source``, one per target vertex, in target vertex order.
    """
    return invert_with_gaps(source, target, dense, candidates=candidates)[0]


def invert_with_gaps(source: TriMesh, target: TriMesh, dense: SurfacePoints, *,
                     candidates: int = 24) -> tuple[SurfacePoints, FloatArray]:
    """Every target vertex back onto the source, and how far it lies from the pushed source.

    Where the source covers the target the gap is the chord of a triangle, well under an edge
    length; where the source has a part missing, the target's vertices there are as far from the
    pushed source as from its rim.

    Parameters
    ----------
    source : TriMesh
        M_s vertices, F_s faces.
    target : TriMesh
        M_t vertices.
    dense : SurfacePoints
        Image on ``target`` of every source vertex.
    candidates : int
        Pushed triangles (nearest by centroid) tested for each target vertex.

    Returns
    -------
    points : SurfacePoints
        M_t points on ``source``, one per target vertex, in target vertex order.
    gaps : (M_t,) float
        Distance in space from each target vertex to the closest point of the pushed source.
    """
    check_dense_map(source, target, dense)
    pushed = dense.to_cartesian(target)[source.faces]  # (F_s, 3, 3)
    # faces of the source that the map collapsed to a point or a segment still count
    tree = cKDTree(pushed.mean(axis=1))
    k = min(candidates, source.n_faces)
    _, near = tree.query(target.vertices, k=k)
    near = near.reshape(target.n_vertices, k)
    m = target.n_vertices
    best_face = near[:, 0].copy()
    best_bary = np.full((m, 3), 1 / 3)
    best_d = np.full(m, np.inf)
    for j in range(k):
        bary, d = closest_points_on_triangles(target.vertices, pushed[near[:, j]])
        closer = d < best_d
        best_face[closer], best_bary[closer], best_d[closer] = near[closer, j], bary[closer], d[closer]
    return SurfacePoints(best_face, best_bary), np.sqrt(best_d)
