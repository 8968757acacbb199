"""Does a map keep the surface's orientation, or is it a mirror image?

Geodesic distances cannot tell a shape from its mirror image, so an intrinsic match of a
left/right symmetric shape can come out flipped. A flip reverses the turning sense at every
point: seen from the outward normal, the geodesic directions towards two neighbours turn
one way on the source and the other way on a mirrored target. The directions are the
gradients of the neighbours' distance fields on the point's triangle, so the test holds for
sparse samples on bent limbs, where straight chords between points would not.
"""

from __future__ import annotations

import numpy as np

from ..geodesics.interpolation import vertex_point_distances
from ..geodesics.oracle import GeodesicOracle
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray

__all__ = ["agreement_share", "orientation_agreement", "point_orientation", "vertex_turns"]


def _turns(mesh: TriMesh, faces: IndexArray, corner_distances: FloatArray, j: IndexArray, k: IndexArray):
    """Signed sine of the angle from the direction of neighbour j to that of k, at each point.

    ``corner_distances[i, n, c]``: distance from neighbour n to corner c of point i's face.
    """
    grads = mesh.barycentric_gradients[faces]  # (N, 3 corners, 3 xyz)
    rows = np.arange(len(faces))
    g_j = np.einsum("nc,ncx->nx", corner_distances[rows, j], grads)
    g_k = np.einsum("nc,ncx->nx", corner_distances[rows, k], grads)
    return signed_sine(g_j, g_k, mesh.face_normals[faces] * mesh.orientation_signs[faces, None])


def vertex_turns(mesh: TriMesh, vertices: IndexArray, rows: FloatArray) -> FloatArray:
    """Signed sines between the geodesic directions towards points, seen at some vertices.

    Parameters
    ----------
    mesh : TriMesh
    vertices : (n,) int
        Where the directions are seen.
    rows : (p, M) float
        Distances from p points to every vertex.

    Returns
    -------
    (n, p, p) float
        ``[v, a, b]``: sine of the angle turning the direction towards point a into that towards
        b at vertex ``vertices[v]``, about its outward normal (as :func:`point_orientation`).
    """
    face = mesh.vertex_incident_face[0][vertices]
    grads = mesh.barycentric_gradients[face]  # (n, 3 corners, 3 xyz)
    normals = mesh.face_normals[face] * mesh.orientation_signs[face, None]
    directions = np.einsum("pnc,ncx->npx", rows[:, mesh.faces[face]], grads)  # (n, p, 3)
    p = len(rows)
    return np.stack([signed_sine(np.repeat(g, p, axis=0), np.tile(g, (p, 1)), np.tile(n, (p * p, 1))).reshape(p, p)
                     for g, n in zip(directions, normals)])


def signed_sine(a: FloatArray, b: FloatArray, normals: FloatArray) -> FloatArray:
    """(n,) float: sine of the angle turning ``a`` into ``b`` about ``normals``, all (n, 3); 0 where one is 0."""
    cross = np.einsum("nx,nx->n", np.cross(a, b), normals)
    norms = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    return np.divide(cross, norms, out=np.zeros_like(cross), where=norms > 0)


def point_orientation(
    source: TriMesh,
    source_vertices: IndexArray,
    source_rows: FloatArray,
    target_oracle: GeodesicOracle,
    target_points: SurfacePoints,
    neighbours: int = 4,
) -> tuple[FloatArray, FloatArray]:
    """Agreement of the turning sense at each source sample and its image.

    Parameters
    ----------
    source : TriMesh
    source_vertices : (N,) int
        Source samples, N >= 3.
    source_rows : (N, M_s) float
        Geodesic distances from each sample to every source vertex.
    target_oracle : GeodesicOracle
        Target distances (rows of the images' corners are computed if missing).
    target_points : SurfacePoints
        The N images on the target.
    neighbours : int
        Nearest samples (on the source) whose pairs are compared at each point.

    Returns
    -------
    agreement : (N,) float
        Sum over the point's pairs of neighbours of ``|turn_s| sign(turn_s) sign(turn_t)``.
    weight : (N,) float
        Sum of ``|turn_s|``: ``agreement / weight`` is in [-1, 1], close to 1 where the map keeps
        the orientation and to -1 where it mirrors.
    """
    n = len(source_vertices)
    agreement, weight = np.zeros(n), np.zeros(n)
    if n < 3:
        return agreement, weight
    target = target_oracle.mesh
    d = source_rows[:, source_vertices] + np.diag(np.full(n, np.inf))
    nearest = np.argsort(d, axis=1)[:, : min(neighbours, n - 1)]

    face_s = source.vertex_incident_face[0][source_vertices]
    corners_s = source.faces[face_s]  # (N, 3)
    dist_s = np.transpose(source_rows[:, corners_s], (1, 0, 2))  # (N points, N neighbours, 3)
    corners_t = target.faces[target_points.faces]
    dist_t = vertex_point_distances(target_oracle, target_points, corners_t.ravel())  # (N, 3N)
    dist_t = np.transpose(dist_t.reshape(n, n, 3), (1, 0, 2))

    for a in range(nearest.shape[1]):
        for b in range(a + 1, nearest.shape[1]):
            j, k = nearest[:, a], nearest[:, b]
            turn_s = _turns(source, face_s, dist_s, j, k)
            turn_t = _turns(target, target_points.faces, dist_t, j, k)
            agreement += np.abs(turn_s) * np.sign(turn_s) * np.sign(turn_t)
            weight += np.abs(turn_s)
    return agreement, weight


def orientation_agreement(
    source: TriMesh,
    source_vertices: IndexArray,
    source_rows: FloatArray,
    target_oracle: GeodesicOracle,
    target_points: SurfacePoints,
    neighbours: int = 4,
) -> float:
    """Weighted agreement of the turning sense between source samples and their images.

    Parameters are those of :func:`point_orientation`.

    Returns
    -------
    float
        In [-1, 1]: close to 1 for an orientation-preserving map, close to -1 for a mirror
        image. Faces listed against the orientation of most of their piece are counted
        turned round (:attr:`TriMesh.orientation_signs`), so a few of them do not matter;
        meaningless on a non-orientable surface. Each pair of
        neighbours counts by how far from collinear its directions are on the source.
    """
    return agreement_share(*point_orientation(source, source_vertices, source_rows, target_oracle, target_points,
                                              neighbours))


def agreement_share(agreement: FloatArray, weight: FloatArray) -> float:
    """In [-1, 1]: the summed agreement of some points of :func:`point_orientation` over their
    summed weight (0 without weight)."""
    total = float(weight.sum())
    return float(agreement.sum()) / total if total > 0 else 0.0
