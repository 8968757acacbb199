"""Read and write triangle-mesh files (OBJ, OFF, PLY, STL), checking them on the way in.

The vertex order of the file is kept exactly (correspondence ground truth is "vertex i of one
file is vertex i of another") and every problem is reported with the file name, the line where
known, and a suggestion. Binary STL is read through trimesh; OBJ, OFF, PLY and ASCII STL keep
their own readers, because trimesh reads them unfaithfully (the measured cases are in the
docstrings of :mod:`.mesh_read`, :mod:`.mesh_obj`, :mod:`.mesh_off` and :mod:`.mesh_ply`).

This module is the public facade. The work is done in :mod:`.mesh_read` (choosing the reader),
:mod:`.mesh_obj`, :mod:`.mesh_off`, :mod:`.mesh_ply` (the readers), :mod:`.mesh_checks` (the
defect checks and their descriptions), :mod:`.mesh_repair` (the policy below) and
:mod:`.mesh_write` (the writers).

Policy of :func:`read_mesh` (``repair=True``, the default):

=================================  ==========================================================
problem                            what happens
=================================  ==========================================================
missing / unreadable / empty file  :class:`MeshError`
unknown extension                  :class:`MeshError`
no faces (a point cloud)           :class:`MeshError`
NaN or infinite coordinates        :class:`MeshError`
size outside MESH_SIZE_RANGE       :class:`MeshError` (coordinates above 1e15 in magnitude,
                                   or the whole mesh less than 1e-8 across)
face index out of range, OBJ 0     :class:`MeshError`
quads and larger polygons          split into triangle fans, :class:`MeshWarning` with counts
repeated-index / zero-area faces   dropped (vertex order untouched), :class:`MeshWarning`
unreferenced vertices              kept so vertex ids stay valid, :class:`MeshWarning`
non-manifold edges                 accepted as they are, :class:`MeshWarning`
duplicate vertices (same position) kept (ids match the file), :class:`MeshWarning`
inconsistent face orientation      accepted, :class:`MeshWarning` (also in ``repair=False``)
closed surface oriented inward     accepted, :class:`MeshWarning` (also in ``repair=False``)
several connected components       :class:`MeshError`, unless ``largest_component=True``:
                                   then only the largest is kept (ids change), warning
=================================  ==========================================================

With ``repair=False`` the degenerate-face, unreferenced-vertex, non-manifold and
duplicate-vertex cases raise :class:`MeshError` instead. Polygon triangulation is a conversion, not a repair, and happens
in both modes. ``largest_component=True`` is an explicit request and is honoured in both modes.
"""

from __future__ import annotations

from .mesh_checks import MESH_SIZE_RANGE, check_mesh, mesh_summary
from .mesh_obj import IMAGE_SUFFIXES
from .mesh_read import _READERS, READ_FORMATS, read_mesh
from .mesh_write import WRITE_FORMATS, write_mesh

__all__ = [
    "IMAGE_SUFFIXES",
    "MESH_SIZE_RANGE",
    "READ_FORMATS",
    "WRITE_FORMATS",
    "_READERS",
    "check_mesh",
    "mesh_summary",
    "read_mesh",
    "write_mesh",
]
