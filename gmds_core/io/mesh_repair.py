"""The repair policy of :func:`~.mesh_read.read_mesh` (the table in :mod:`.mesh_io`).

A parse result (:class:`RawMesh`) is refused, repaired or accepted with a warning, one
defect at a time; the defects that ``repair=True`` accepts unchanged and ``repair=False``
refuses are the rows of :data:`ACCEPTED_DEFECTS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..mesh import TriMesh
from ..typed import BoolArray
from .mesh_checks import (
    _INWARD,
    _ORIENTATION_ADVICE,
    _bowtie_vertices,
    _degenerate_faces,
    _describe_bowties,
    _describe_components,
    _describe_degenerate,
    _describe_duplicates,
    _describe_misoriented,
    _describe_nonfinite,
    _describe_nonmanifold,
    _describe_unreferenced,
    _duplicate_vertices,
    _face_components,
    _keep_faces,
    _misoriented_edge_count,
    _nonfinite_vertices,
    _nonmanifold_edge_count,
    _points_inward,
    _size_problem,
    _unreferenced_vertices,
)
from .mesh_raw import _error, _RawMesh


@dataclass(frozen=True)
class AcceptedDefect:
    """A defect kept as it is by ``repair=True`` (with a warning), refused by ``repair=False``.

    Attributes
    ----------
    problem : callable
        ``problem(mesh) -> str or None``: the defect in words, None if the mesh has none.
    advice : str
        What to do, in the :class:`MeshError` of ``repair=False``.
    accepted : callable
        ``accepted(problem) -> str``: what was done, appended to the warning.
    """

    problem: Callable[[TriMesh], str | None]
    advice: str
    accepted: Callable[[str], str]


def _unreferenced_problem(mesh: TriMesh) -> str | None:
    unused = _unreferenced_vertices(mesh)
    return _describe_unreferenced(unused) if len(unused) else None


def _nonmanifold_problem(mesh: TriMesh) -> str | None:
    count = _nonmanifold_edge_count(mesh)
    return _describe_nonmanifold(count) if count else None


def _bowtie_problem(mesh: TriMesh) -> str | None:
    bowties = _bowtie_vertices(mesh)
    return _describe_bowties(bowties) if len(bowties) else None


def _duplicates_problem(mesh: TriMesh) -> str | None:
    duplicates = _duplicate_vertices(mesh)
    return _describe_duplicates(duplicates, mesh) if len(duplicates) else None


def _duplicates_accepted(problem: str) -> str:
    if "cut open" in problem:
        return ("kept so vertex ids match the file, but geodesics go around the cut: weld them "
                "in a mesh editor if it is not meant to be there")
    return "kept as they are (geodesics are not affected)"


ACCEPTED_DEFECTS = (
    AcceptedDefect(_unreferenced_problem, "Remove them, or read with repair=True to keep them",
                   lambda problem: "kept so vertex ids match the file"),
    AcceptedDefect(_nonmanifold_problem, "Repair them in a mesh editor, or read with repair=True "
                   "to accept them",
                   lambda problem: "accepted as they are, results near them may be less accurate"),
    AcceptedDefect(_bowtie_problem, "Split each into one vertex a fan, or delete the smaller fan, in a mesh "
                   "editor (MeshLab: Repair non Manifold Vertices by splitting), or read with repair=True to accept "
                   "them", lambda problem: "accepted as they are: the map may jump between the fans there"),
    AcceptedDefect(_duplicates_problem, "Weld them (merge by distance) in a mesh editor, or read "
                   "with repair=True to accept them", _duplicates_accepted),
)
"""Checked in this order, after degenerate faces are dropped and components handled."""


def _checked_mesh(raw: _RawMesh, path: Path, *, largest_component: bool, repair: bool
                  ) -> tuple[TriMesh, list[str]]:
    """Apply the module's policy to a parse result: the mesh and the warnings to emit."""
    notes = list(raw.notes)
    if len(raw.vertices) == 0:
        raise _error(path, "has no vertices", "The file is empty or not a mesh; re-export it")
    if len(raw.faces) == 0:
        raise _error(path, f"has {len(raw.vertices)} vertices but no faces (a point cloud)",
                     "A surface mesh is needed; reconstruct a surface from the points first")
    bad = _nonfinite_vertices(raw.vertices)
    if len(bad):
        raise _error(path, _describe_nonfinite(bad), "Fix or remove these vertices and re-export")
    size = _size_problem(raw.vertices)
    if size:
        raise _error(path, size, "Rescale the mesh (for example to a size near 1) and re-export it; "
                     "the result maps vertex ids, so it holds for the original too")
    if raw.faces.min() < 0 or raw.faces.max() >= len(raw.vertices):
        raise _error(path, f"face indices out of range (the file has {len(raw.vertices)} "
                     f"vertices, indices span {raw.faces.min()}..{raw.faces.max()} 0-based)",
                     "The file is truncated or its faces are wrong; re-export it")
    if raw.n_polygons_split:
        sizes = ", ".join(f"{n} with {k} corners" for k, n in sorted(raw.n_polygons_split.items()))
        notes.append(f"{path}: triangulated {sum(raw.n_polygons_split.values())} non-triangle "
                     f"faces ({sizes}) into triangle fans; there are now {len(raw.faces)} faces")
    mesh = TriMesh(raw.vertices, raw.faces, raw.uv, raw.face_uv, raw.texture_path, path.name)

    degenerate = _degenerate_faces(mesh)
    if degenerate.any():
        problem = _describe_degenerate(mesh, degenerate)
        if not repair:
            raise _error(path, problem, "Remove them, or read with repair=True to drop them")
        if degenerate.all():
            raise _error(path, "all faces are degenerate (zero area or repeated vertex)",
                         "The mesh has no usable surface; re-export it")
        mesh = _keep_faces(mesh, ~degenerate)
        notes.append(f"{path}: dropped {problem}; vertex ids are unchanged")

    face_component, n_faces, n_vertices = _face_components(mesh)
    if len(n_faces) > 1:
        problem = _describe_components(n_faces, n_vertices)
        if not largest_component:
            raise _error(path, problem, "Pass largest_component=True (command line: "
                         "--largest-component) to keep only the largest one, or split the file")
        mesh = _largest_component(mesh, face_component == 0)
        notes.append(f"{path}: {problem}; kept only the largest, so vertex ids were renumbered "
                     "and no longer match the file")

    for defect in ACCEPTED_DEFECTS:
        problem = defect.problem(mesh)
        if problem is None:
            continue
        if not repair:
            raise _error(path, problem, defect.advice)
        notes.append(f"{path}: {problem}; {defect.accepted(problem)}")

    n_misoriented = _misoriented_edge_count(mesh)
    if n_misoriented:
        notes.append(f"{path}: {_describe_misoriented(n_misoriented)}{_ORIENTATION_ADVICE}")
    elif _points_inward(mesh):
        notes.append(f"{path}: {_INWARD}{_ORIENTATION_ADVICE}")
    return mesh, notes


def _largest_component(mesh: TriMesh, keep: BoolArray) -> TriMesh:
    """The faces where ``keep`` is True, with vertices (and UVs) renumbered compactly."""
    faces = mesh.faces[keep]
    vertex_ids, new_faces = np.unique(faces, return_inverse=True)
    uv = face_uv = None
    if mesh.has_uv:
        uv_ids, new_face_uv = np.unique(mesh.face_uv[keep], return_inverse=True)
        uv, face_uv = mesh.uv[uv_ids], new_face_uv.reshape(-1, 3)
    return TriMesh(mesh.vertices[vertex_ids], new_faces.reshape(-1, 3), uv, face_uv,
                   mesh.texture_path, mesh.name)
