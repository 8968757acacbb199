"""Texture transfer in the viewer: the target's texture carried onto the source through the dense map.

The texture lent is the target's own (UVs and image), a generated numbered grid or
checkerboard (on the target's UVs, or a projection when it has none), or coordinate colours.
Both views draw it as a texture: the image through each mesh's UVs (the target's, and on the
source the UVs carried through the dense map, as the exported OBJ has them), so a numbered
grid stays readable to the cell. Coordinate colours have no image and stay vertex colours.
Pure numerics here are cheap (a few hundred ms at 20k vertices) and run on the GUI thread;
the dense map itself comes from the worker's analysis. Source faces with no image on a target
that has parts missing can be drawn without the image (:func:`without_image`), so the view's
grey shows there instead of the texture the map smeared from the target's nearest place.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from PySide6.QtCore import QObject, Signal

from gmds_core import GMDSError, SurfacePoints, TriMesh
from gmds_core.calculus.painting import paint_mesh
from gmds_core.calculus.texture_transfer import transfer_colors, transfer_texture
from gmds_core.io.texture_images import read_texture, vertex_texture_colors

from ..model.document import Document

__all__ = [
    "GENERATED_SIZE",
    "TEXTURE_KINDS",
    "Painted",
    "TextureView",
    "TexturedPair",
    "carry_texture",
    "paint",
    "without_image",
]

#: texture choices and their menu names
TEXTURE_KINDS = {
    "own": "Target's Own Texture",
    "grid": "Numbered Grid",
    "checker": "Checkerboard",
    "coords": "Coordinate Colours",
}
#: width and height of generated images (a 10 x 10 grid keeps its numbers readable)
GENERATED_SIZE = 512
#: rows of white added above and below an image for faces drawn without it (wide enough that
#: filtering at the band's middle reads no image pixel)
BLANK_ROWS = 8


@dataclass(frozen=True, eq=False)
class Painted:
    """A mesh ready to lend a texture.

    Attributes
    ----------
    mesh : TriMesh
        With UVs (its own or projected), or the mesh as given for coordinate colours.
    image : (H, W, 3) float or None
        The texture image; None for coordinate colours.
    colours : (M, 3) float in [0, 1]
        What the view shows: the image sampled at the vertices, or the coordinate colours.
    """

    mesh: TriMesh
    image: np.ndarray | None
    colours: np.ndarray


def paint(mesh: TriMesh, kind: str, projection: str = "cylindrical") -> Painted:
    """Give a mesh the texture ``kind`` (a key of :data:`TEXTURE_KINDS`).

    Raises
    ------
    GMDSError
        ``"own"`` for a mesh without UVs or without an image.
    """
    if kind not in TEXTURE_KINDS:
        raise GMDSError(f"unknown texture {kind!r}: use one of {', '.join(TEXTURE_KINDS)}")
    if kind == "own" and (not mesh.has_uv or mesh.texture_path is None):
        raise GMDSError(
            f"{mesh.name} has no texture of its own (no UVs or no image): choose a numbered grid, "
            "a checkerboard or coordinate colours"
        )
    painted = paint_mesh(mesh, kind, projection, read_texture(mesh.texture_path) if kind == "own" else None,
                         GENERATED_SIZE)
    if painted.colors is not None:
        return Painted(painted.mesh, None, painted.colors)
    return Painted(painted.mesh, painted.image, vertex_texture_colors(painted.mesh, painted.image))


@dataclass(frozen=True, eq=False)
class TexturedPair:
    """The target's texture and its copy on the source.

    Attributes
    ----------
    kind : str
    target : Painted
    source : Painted
        The source with UVs carried through the map (same image), or carried colours.
    """

    kind: str
    target: Painted
    source: Painted


def carry_texture(source: TriMesh, target: TriMesh, dense: SurfacePoints, kind: str) -> TexturedPair:
    """alpha_S = alpha_Q o phi: paint the target with ``kind`` and carry it onto the source.

    Parameters
    ----------
    source : TriMesh
        M_s vertices.
    target : TriMesh
    dense : SurfacePoints
        Image on ``target`` of every source vertex.
    kind : str
    """
    lent = paint(target, kind)
    if lent.image is None:
        carried = Painted(source, None, transfer_colors(source, target, dense, lent.colours))
    else:
        mesh = transfer_texture(source, lent.mesh, dense)
        carried = Painted(mesh, lent.image, vertex_texture_colors(mesh, lent.image))
    return TexturedPair(kind, lent, carried)


def without_image(painted: Painted, faces: np.ndarray) -> Painted:
    """The painted mesh with some faces drawn white, whatever the image (the view's colours then show).

    The image gets :data:`BLANK_ROWS` white rows above and below; the v coordinates are squeezed
    into the original rows (u is kept, so a texture that wraps around in u still does) and the
    chosen faces' corners sample the middle of a white band (either band: both ends are white,
    whichever way up the image is drawn).

    Parameters
    ----------
    painted : Painted
        With an image and v coordinates in [0, 1] (one tiled in v is returned as it is).
    faces : (F,) bool
        The faces to draw without the image.

    Returns
    -------
    Painted
        Same colours; ``mesh`` with one more UV, ``image`` (H + 2 BLANK_ROWS, W, 3) uint8.
    """
    mesh, faces = painted.mesh, np.asarray(faces, dtype=bool)
    if painted.image is None or not faces.any() or np.any((mesh.uv[:, 1] < 0) | (mesh.uv[:, 1] > 1)):
        return painted
    image = np.asarray(painted.image)
    if image.dtype != np.uint8:
        image = np.clip(np.rint(image * 255.0), 0, 255).astype(np.uint8)
    rows = image.shape[0]
    band = np.full((BLANK_ROWS, image.shape[1], 3), 255, dtype=np.uint8)
    padded = np.concatenate([band, image, band])
    uv = np.array(mesh.uv, dtype=np.float64)
    uv[:, 1] = (BLANK_ROWS + uv[:, 1] * rows) / len(padded)
    uv = np.vstack([uv, [0.5, 0.5 * BLANK_ROWS / len(padded)]])
    face_uv = np.array(mesh.face_uv)
    face_uv[faces] = len(uv) - 1
    return Painted(replace(mesh, uv=uv, face_uv=face_uv), padded, painted.colours)


class TextureView(QObject):
    """The texture chosen for the pair, carried through the current dense map on demand.

    Parameters
    ----------
    document : Document

    Signals
    -------
    changed()
        The texture choice changed.
    """

    changed = Signal()

    def __init__(self, document: Document) -> None:
        super().__init__()
        self._doc = document
        self.kind = "grid"
        self._cache: tuple[tuple, TexturedPair] | None = None

    def set_kind(self, kind: str) -> None:
        """Choose the texture (a key of :data:`TEXTURE_KINDS`)."""
        if kind not in TEXTURE_KINDS:
            raise ValueError(f"unknown texture {kind!r}")
        self.kind = kind
        self.changed.emit()

    def dense(self) -> SurfacePoints | None:
        """The dense map source -> target of the current result, or None."""
        analysis = self._doc.analysis
        return analysis.dense if analysis is not None else None

    def pair(self) -> TexturedPair:
        """The textured pair for the current meshes, map and choice (cached).

        Raises
        ------
        GMDSError
            Without meshes or a dense map, or when the chosen texture cannot be had.
        """
        source, target, dense = self._doc.mesh("source"), self._doc.mesh("target"), self.dense()
        if source is None or target is None:
            raise GMDSError("open a source and a target mesh first (File > Open)")
        if dense is None:
            raise GMDSError(
                "texture transfer needs the dense map of a result: press Run (F5) and wait for it"
            )
        key = (self.kind, id(source), id(target), id(dense))
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, carry_texture(source, target, dense, self.kind))
        return self._cache[1]

    def shown(self) -> tuple[dict[str, Painted], str]:
        """What both views draw in the "texture" colour mode, and a legend line."""
        pair = self.pair()
        legend = f"{TEXTURE_KINDS[pair.kind].lower()} of the target carried to the source"
        return {"source": pair.source, "target": pair.target}, legend
