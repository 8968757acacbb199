"""Does a map keep the surface's orientation, or is it a mirror image?

Geodesic distances cannot tell a shape from its mirror image, so an intrinsic match of a
left/right symmetric shape can come out flipped. A flip reverses the turning sense of every
small triangle of points, which the outward normals of consistently oriented meshes show.
"""

from __future__ import annotations

import numpy as np

from .mesh import TriMesh
from .surface_points import SurfacePoints
from .typed import FloatArray, IndexArray

__all__ = ["orientation_agreement"]


def _vertex_normals(mesh: TriMesh) -> FloatArray:
    normals = np.zeros((mesh.n_vertices, 3))
    weighted = mesh.face_normals * mesh.face_areas[:, None]
    for corner in range(3):
        np.add.at(normals, mesh.faces[:, corner], weighted)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def orientation_agreement(
    source: TriMesh,
    source_vertices: IndexArray,
    source_distances: FloatArray,
    target: TriMesh,
    target_points: SurfacePoints,
) -> float:
    """Mean agreement of the turning sense of each point and its two nearest neighbours.

    Parameters
    ----------
    source : TriMesh
    source_vertices : (N,) int
        Source samples, N >= 3.
    source_distances : (N, N) float
        Their geodesic distances (neighbours are taken on the source).
    target : TriMesh
    target_points : SurfacePoints
        Their N images on the target.

    Returns
    -------
    float
        In [-1, 1]: close to 1 for an orientation-preserving map, close to -1 for a mirror
        image; meaningless when a mesh's faces are not consistently oriented.
    """
    n = len(source_vertices)
    if n < 3:
        return 0.0
    d = source_distances + np.diag(np.full(n, np.inf))
    nearest = np.argsort(d, axis=1)[:, :2]
    i, j, k = np.arange(n), nearest[:, 0], nearest[:, 1]

    xs = source.vertices[source_vertices]
    ns = _vertex_normals(source)[source_vertices]
    turn_s = np.einsum("nx,nx->n", np.cross(xs[j] - xs[i], xs[k] - xs[i]), ns)

    xt = target_points.to_cartesian(target)
    nt = target.face_normals[target_points.faces]
    turn_t = np.einsum("nx,nx->n", np.cross(xt[j] - xt[i], xt[k] - xt[i]), nt)
    return float(np.mean(np.sign(turn_s) * np.sign(turn_t)))
