"""What the calculus commands share: the dense map (from ``--map`` or a run), textures, output files."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..calculus.generated_textures import GENERATED_TEXTURES, PROJECTIONS
from ..calculus.painting import paint_mesh
from ..errors import GMDSError
from ..io.mesh_io import write_mesh
from ..io.obj_export import write_textured_obj
from ..io.texture_images import read_texture
from ..mesh import TriMesh
from ..solver.correspondence import load_correspondence
from ..solver.gmds import GMDSProblem
from ..surface_points import SurfacePoints
from ..typed import FloatArray
from .solving import options_from_args, run_match

__all__ = ["add_map_option", "add_texture_options", "dense_map_of", "numbered", "obj_output", "paint", "write_result"]


def add_map_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--map``: a dense correspondence computed before (``what`` names its direction)."""
    parser.add_argument("--map", help=f"dense correspondence {what} from `gmds match {what.replace(' -> ', ' ')} --dense`")


def add_texture_options(parser: argparse.ArgumentParser) -> None:
    """Where the carried texture comes from: a generated one, an image, or the mesh's own."""
    parser.add_argument("--generate", choices=GENERATED_TEXTURES + ("coords",),
                        help="paint the textured mesh with a generated texture (coords: vertex colours)")
    parser.add_argument("--texture", help="texture image for the textured mesh (replaces its own)")
    parser.add_argument("--projection", choices=PROJECTIONS, default="cylindrical",
                        help="how to make texture coordinates for a mesh that has none")


def dense_map_of(source: TriMesh, target: TriMesh, args: argparse.Namespace) -> SurfacePoints:
    """The dense map source -> target: from ``--map``, or computed with a progress bar."""
    if getattr(args, "map", None):
        corr = load_correspondence(args.map)
        if corr.dense is None:
            raise GMDSError(f"{args.map} has no dense map: write it with `gmds match {source.name} "
                            f"{target.name} --dense`")
        if len(corr.dense) != source.n_vertices or corr.dense.faces.max() >= target.n_faces:
            raise GMDSError(f"{args.map}: its dense map does not go from {source.name} "
                            f"({source.n_vertices} vertices) into {target.name}")
        return corr.dense
    return run_match(GMDSProblem(source, target), options_from_args(args, dense=True), sys.stderr).dense


def paint(mesh: TriMesh, generate: str | None, projection: str, texture: str | None
          ) -> tuple[TriMesh, FloatArray | None, FloatArray | None]:
    """The mesh ready to lend its texture: (mesh with UVs, image to write, vertex colours)."""
    kind = "coords" if generate == "coords" else "image" if texture else generate or "own"
    if kind == "own" and not mesh.has_uv:
        raise GMDSError(f"{mesh.name} has no texture coordinates: pass --generate "
                        f"{'|'.join(GENERATED_TEXTURES)}|coords or --texture IMAGE")
    painted = paint_mesh(mesh, kind, projection, read_texture(texture) if kind == "image" else None)
    return painted.mesh, painted.image, painted.colors


def write_result(mesh: TriMesh, path: Path, image=None, colors=None) -> None:
    """A result mesh: a textured OBJ (with its .mtl and .png) when it has an image or colours."""
    if image is not None or colors is not None:
        write_textured_obj(mesh, path, image=image, vertex_colors=colors)
    else:
        write_mesh(mesh, path)


def numbered(path: Path, index: int, count: int) -> Path:
    """``path`` with ``-index`` before its suffix, zero-padded for ``count`` files."""
    return path.with_name(f"{path.stem}-{index:0{len(str(count - 1))}d}{path.suffix}")


def obj_output(text: str) -> Path:
    """An output ``.obj`` path, refused before any work if it cannot be written."""
    path = Path(text)
    if path.suffix.lower() != ".obj":
        raise GMDSError(f"{path}: the output is written as .obj (with .mtl and .png beside it)")
    if not path.parent.is_dir():
        raise GMDSError(f"{path}: the destination folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise GMDSError(f"{path}: cannot write into {path.parent}; choose another place")
    return path
