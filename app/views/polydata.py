"""Pure converters from gmds_core values to pyvista data sets for display."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pyvista as pv

from gmds_core import TriMesh
from gmds_core.mesh import vertex_normals as core_vertex_normals

__all__ = ["cross_segments", "mesh_polydata", "textured_polydata", "vertex_normals"]


def vertex_normals(mesh: TriMesh) -> np.ndarray:
    """(M, 3) float32 area-weighted unit vertex normals (:func:`gmds_core.mesh.vertex_normals`) for VTK."""
    return core_vertex_normals(mesh).astype(np.float32)


def mesh_polydata(mesh: TriMesh) -> pv.PolyData:
    """The mesh as PolyData with vertex order and face order kept, normals and an ``rgb`` array.

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    pyvista.PolyData
        Point ``i`` is vertex ``i`` and cell ``f`` is face ``f`` (pickers rely on this);
        point arrays ``Normals`` (M, 3) float32 and ``rgb`` (M, 3) uint8.
    """
    cells = np.hstack([np.full((mesh.n_faces, 1), 3, dtype=np.int64), mesh.faces]).ravel()
    poly = pv.PolyData(np.asarray(mesh.vertices, dtype=np.float64), cells)
    poly.point_data["Normals"] = vertex_normals(mesh)
    poly.GetPointData().SetActiveNormals("Normals")
    poly.point_data["rgb"] = np.zeros((mesh.n_vertices, 3), dtype=np.uint8)
    return poly


def textured_polydata(mesh: TriMesh, positions: np.ndarray | None = None) -> tuple[pv.PolyData, np.ndarray]:
    """The mesh split along its UV seams, with texture coordinates, for drawing a texture image.

    A vertex with several UVs (on a seam of the atlas) becomes one point per UV, so every
    triangle samples the image from its own chart.

    Parameters
    ----------
    mesh : TriMesh
        With ``uv`` and ``face_uv``.
    positions : (M, 3) float, optional
        Vertex positions to draw instead of the mesh's (a blend on the same vertices).

    Returns
    -------
    poly : pyvista.PolyData
        K points, cell ``f`` is face ``f``; texture coordinates (K, 2), point arrays ``Normals``
        (K, 3) float32 and ``rgb`` (K, 3) uint8 (white: the image unchanged).
    corner_vertex : (K,) int
        The mesh vertex of each point.
    """
    if not mesh.has_uv:
        raise ValueError(f"{mesh.name} has no texture coordinates to draw a texture with")
    corners = np.column_stack([mesh.faces.ravel(), mesh.face_uv.ravel()])
    pairs, inverse = np.unique(corners, axis=0, return_inverse=True)
    corner_vertex = pairs[:, 0]
    shown = mesh.vertices if positions is None else positions
    cells = np.hstack([np.full((mesh.n_faces, 1), 3, dtype=np.int64), inverse.reshape(-1, 3)]).ravel()
    poly = pv.PolyData(np.asarray(shown, dtype=np.float64)[corner_vertex], cells)
    poly.active_texture_coordinates = np.asarray(mesh.uv, dtype=np.float32)[pairs[:, 1]]
    poly.point_data["Normals"] = vertex_normals(mesh if positions is None else replace(mesh, vertices=shown))[corner_vertex]
    poly.GetPointData().SetActiveNormals("Normals")
    poly.point_data["rgb"] = np.full((len(pairs), 3), 255, dtype=np.uint8)
    return poly, corner_vertex


def cross_segments(centres: np.ndarray, size: float) -> pv.PolyData:
    """Three-axis crosses (line segments) around points, for the optimized-result style.

    Parameters
    ----------
    centres : (n, 3) float
    size : float
        Half length of each arm.

    Returns
    -------
    pyvista.PolyData
        ``6 n`` points and ``3 n`` line cells.
    """
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    n = len(centres)
    arms = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float) * size
    points = (centres[:, None, :] + arms[None]).reshape(-1, 3)
    ids = np.arange(6 * n).reshape(-1, 2)
    lines = np.hstack([np.full((len(ids), 1), 2), ids]).ravel()
    return pv.PolyData(points, lines=lines) if n else pv.PolyData()
