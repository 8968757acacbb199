"""Write triangle meshes as OBJ (with UVs, material and texture), OFF or binary PLY."""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..errors import MeshWarning
from ..mesh import TriMesh
from .mesh_raw import _error

WRITE_FORMATS = (".obj", ".off", ".ply")
"""File extensions :func:`write_mesh` can write (STL cannot keep vertex order)."""


def write_mesh(mesh: TriMesh, path: str | os.PathLike) -> None:
    """Write a mesh as OBJ, OFF or PLY (by extension), replacing the file atomically.

    Parameters
    ----------
    mesh : TriMesh
        M vertices, F faces; for OBJ also its UVs (``vt`` and ``f v/vt``) and texture.
    path : str or path-like
        Destination; its folder must exist.

    Notes
    -----
    Each file is written to a temporary file in the destination folder and then moved over
    the destination with :func:`os.replace`, so a reader never sees a half-written file.
    Coordinates are written with full precision (shortest round-trip text for OBJ/OFF,
    float64 for binary little-endian PLY), so reading the file back gives the same numbers.

    For OBJ with a ``texture_path``, a material file ``<name>.mtl`` is written next to it
    with ``map_Kd`` naming the image. An image already in the destination folder is
    referenced; otherwise it is copied there under its own name (or as
    ``<name>_texture<ext>`` if a different file of that name is already there). A missing
    image gives a :class:`MeshWarning` and the OBJ is written without a material.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in WRITE_FORMATS:
        raise _error(path, f"cannot write mesh file type {path.suffix or '(no extension)'!r}",
                     f"Use one of {', '.join(WRITE_FORMATS)} (STL cannot keep vertex order)")
    if not path.parent.is_dir():
        raise _error(path, "the destination folder does not exist", "Create it first")
    if suffix == ".obj":
        _write_obj(mesh, path)
    elif suffix == ".off":
        replace_file(path, _off_text(mesh).encode())
    else:
        replace_file(path, _ply_bytes(mesh))


def _rows(prefix: str, values: Iterable[Iterable[object]]) -> str:
    """Lines ``prefix a b c`` using Python's shortest round-trip formatting."""
    return "".join(prefix + " ".join(map(repr, row)) + "\n" for row in values)


def _write_obj(mesh: TriMesh, path: Path) -> None:
    header = f"# {mesh.n_vertices} vertices, {mesh.n_faces} triangles, written by gmds_core\n"
    material = _write_texture_material(mesh, path) if mesh.texture_path else None
    if material:
        header += f"mtllib {material}\nusemtl material_0\n"
    text = [header, _rows("v ", mesh.vertices.tolist())]
    if mesh.has_uv:
        text.append(_rows("vt ", mesh.uv.tolist()))
        corners = np.stack([mesh.faces + 1, mesh.face_uv + 1], axis=2).reshape(-1, 6).tolist()
        text.append("".join("f %d/%d %d/%d %d/%d\n" % tuple(c) for c in corners))
    else:
        text.append("".join("f %d %d %d\n" % tuple(f) for f in (mesh.faces + 1).tolist()))
    replace_file(path, "".join(text).encode())


def _write_texture_material(mesh: TriMesh, obj_path: Path) -> str | None:
    """Write ``<name>.mtl`` (and copy the image if needed); return the MTL's file name."""
    image = Path(mesh.texture_path)
    if not image.is_file():
        warnings.warn(f"{obj_path}: texture image {image} not found; the OBJ is written "
                      "without a material", MeshWarning, stacklevel=4)
        return None
    folder = obj_path.parent
    target = folder / image.name
    if target.exists() and not target.samefile(image) and target.read_bytes() != image.read_bytes():
        target = folder / f"{obj_path.stem}_texture{image.suffix}"
    if not (target.exists() and target.samefile(image)):
        replace_file(target, image.read_bytes())
    mtl = obj_path.with_suffix(".mtl")
    replace_file(mtl, f"# written by gmds_core\nnewmtl material_0\nKa 1 1 1\nKd 1 1 1\n"
                       f"Ks 0 0 0\nmap_Kd {target.name}\n".encode())
    return mtl.name


def _off_text(mesh: TriMesh) -> str:
    return (f"OFF\n{mesh.n_vertices} {mesh.n_faces} 0\n" + _rows("", mesh.vertices.tolist())
            + _rows("3 ", mesh.faces.tolist()))


def _ply_bytes(mesh: TriMesh) -> bytes:
    header = (f"ply\nformat binary_little_endian 1.0\ncomment written by gmds_core\n"
              f"element vertex {mesh.n_vertices}\nproperty double x\nproperty double y\n"
              f"property double z\nelement face {mesh.n_faces}\n"
              f"property list uchar int vertex_indices\nend_header\n")
    faces = np.empty(mesh.n_faces, dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"] = 3
    faces["v"] = mesh.faces
    return header.encode() + mesh.vertices.astype("<f8").tobytes() + faces.tobytes()
