"""Textured OBJ export: OBJ + MTL + PNG from an image array, or an OBJ with vertex colours.

:func:`gmds_core.io.mesh_io.write_mesh` writes OBJ with UVs and a material for an image that
already exists on disk; this module adds images held in memory (generated or blended
textures) and per-vertex colours (``v x y z r g b``, read by MeshLab, Blender and others).
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import FloatArray
from .mesh_io import write_mesh
from .texture_images import write_texture

__all__ = ["texture_image_path", "write_textured_obj"]


def texture_image_path(obj_path: str | os.PathLike) -> Path:
    """Where :func:`write_textured_obj` puts the image of ``obj_path``: ``<stem>_texture.png``."""
    obj_path = Path(obj_path)
    return obj_path.with_name(f"{obj_path.stem}_texture.png")


def write_textured_obj(
    mesh: TriMesh,
    path: str | os.PathLike,
    *,
    image: FloatArray | None = None,
    vertex_colors: FloatArray | None = None,
) -> None:
    """Write ``mesh`` as an OBJ that common viewers open with its texture.

    Parameters
    ----------
    mesh : TriMesh
        M vertices; with ``uv``/``face_uv`` for a texture image.
    path : str or path-like
        Destination ``.obj``; its folder must exist. Every file is replaced atomically.
    image : (H, W, 3) float in [0, 1], optional
        Texture image for the mesh's UVs, written as ``<stem>_texture.png`` beside the
        OBJ together with ``<stem>.mtl``. Without it the mesh's own ``texture_path`` (if
        any) is referenced or copied as :func:`~gmds_core.io.mesh_io.write_mesh` does.
    vertex_colors : (M, 3) float in [0, 1], optional
        Colour of each vertex, written on the ``v`` lines.

    Raises
    ------
    GMDSError
        For a path that is not ``.obj``, an image without UVs, or colours of the wrong shape.
    """
    path = Path(path)
    if path.suffix.lower() != ".obj":
        raise GMDSError(f"{path}: a textured mesh is written as .obj (with .mtl and .png beside it)")
    if not path.parent.is_dir():
        raise GMDSError(f"{path}: the destination folder does not exist")
    if image is not None:
        if not mesh.has_uv:
            raise GMDSError(f"{mesh.name} has no texture coordinates for the image")
        image_path = texture_image_path(path)
        write_texture(image, image_path)
        mesh = replace(mesh, texture_path=str(image_path))
    if vertex_colors is None:
        write_mesh(mesh, path)
        return
    colors = np.asarray(vertex_colors, dtype=np.float64)
    if colors.shape != (mesh.n_vertices, 3):
        raise GMDSError(f"vertex colours must be ({mesh.n_vertices}, 3), got {colors.shape}")
    # write_mesh writes the material and faces; the v lines are then redone with colours
    write_mesh(mesh, path)
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    coloured = iter(
        "v " + " ".join(map(repr, p)) + " " + " ".join(f"{c:.6g}" for c in rgb) + "\n"
        for p, rgb in zip(mesh.vertices.tolist(), np.clip(colors, 0, 1).tolist())
    )
    text = "".join(next(coloured) if line.startswith("v ") else line for line in lines)
    replace_file(path, text.encode("utf-8"))

