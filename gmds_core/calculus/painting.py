"""A mesh made ready to lend a texture: its own, a generated one, an image, or coordinate colours.

The one painter of the command line (``--generate``, ``--texture``) and of the viewer's texture
menu: a mesh without texture coordinates gets a projection onto its principal axes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import FloatArray
from .generated_textures import GENERATED_TEXTURES, coordinate_colors, generated_texture, projection_uv

__all__ = ["PAINT_KINDS", "PaintedMesh", "paint_mesh"]

#: what a mesh can be painted with: its own texture, a generated image, an image given, vertex colours
PAINT_KINDS = ("own",) + GENERATED_TEXTURES + ("image", "coords")


@dataclass(frozen=True, eq=False)
class PaintedMesh:
    """A mesh ready to lend a texture.

    Attributes
    ----------
    mesh : TriMesh
        With texture coordinates (its own or projected); as given for coordinate colours.
    image : (H, W, 3) float or None
        The image lent: generated, given, or (for ``"own"``) the one the caller passed; None
        for coordinate colours and for the mesh's own texture kept as its file.
    colors : (M, 3) float or None
        Coordinate colours in [0, 1] (``"coords"`` only).
    """

    mesh: TriMesh
    image: FloatArray | None
    colors: FloatArray | None


def paint_mesh(mesh: TriMesh, kind: str, projection: str = "cylindrical", image: FloatArray | None = None,
               size: int = 1024) -> PaintedMesh:
    """Paint ``mesh`` with ``kind`` (one of :data:`PAINT_KINDS`).

    Parameters
    ----------
    mesh : TriMesh
    kind : str
        ``"own"`` (its texture coordinates and, if given, ``image``), ``"grid"`` or ``"checker"``
        (a generated ``size`` x ``size`` image), ``"image"`` (``image``, required), ``"coords"``.
    projection : str
        How texture coordinates are made for a mesh without them (``"planar"``, ``"cylindrical"``).
    image : (H, W, 3) float, optional
    size : int

    Raises
    ------
    GMDSError
        ``"own"`` for a mesh without texture coordinates, ``"image"`` without an image, or an
        unknown kind.
    """
    if kind == "coords":
        return PaintedMesh(mesh, None, coordinate_colors(mesh))
    if kind == "own":
        if not mesh.has_uv:
            raise GMDSError(f"{mesh.name} has no texture coordinates of its own")
        return PaintedMesh(mesh, image, None)
    if kind not in GENERATED_TEXTURES + ("image",):
        raise GMDSError(f"unknown texture {kind!r}: use one of {', '.join(PAINT_KINDS)}")
    if kind == "image" and image is None:
        raise GMDSError("painting with an image needs the image")
    if not mesh.has_uv:
        uv, face_uv = projection_uv(mesh, projection)
        mesh = replace(mesh, uv=uv, face_uv=face_uv, texture_path=None)
    return PaintedMesh(mesh, image if kind == "image" else generated_texture(kind, size), None)
