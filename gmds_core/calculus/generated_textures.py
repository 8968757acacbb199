"""Textures that make a map easy to read, for meshes that have none.

Images (numbered grid, checkerboard) are (H, W, 3) float arrays in [0, 1]; texture
coordinates for an untextured mesh come from a planar or cylindrical projection onto its
principal axes; coordinate colours paint each vertex by its position.
"""

from __future__ import annotations

import colorsys

import numpy as np

from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray

__all__ = [
    "GENERATED_TEXTURES",
    "PROJECTIONS",
    "checkerboard",
    "coordinate_colors",
    "generated_texture",
    "numbered_grid",
    "principal_frame",
    "projection_uv",
]

GENERATED_TEXTURES = ("grid", "checker")
PROJECTIONS = ("planar", "cylindrical")


def checkerboard(size: int = 512, cells: int = 8, colors=((0.95, 0.95, 0.95), (0.15, 0.35, 0.75))) -> FloatArray:
    """(size, size, 3) float: a ``cells`` x ``cells`` checkerboard of two colours."""
    if size < cells or cells < 1:
        raise GMDSError(f"a checkerboard needs 1 <= cells <= size, got cells={cells}, size={size}")
    index = (np.arange(size) * cells) // size
    odd = (index[:, None] + index[None, :]) % 2
    palette = np.asarray(colors, dtype=np.float64)
    return palette[odd]


def numbered_grid(size: int = 1024, cells: int = 10) -> FloatArray:
    """(size, size, 3) float: a grid of coloured cells, each with its number written on it.

    Cell (row r, column c), counted from the top-left, shows the number ``r * cells + c``;
    its hue changes along the row and its brightness down the column, so a transferred
    copy shows where each region went and whether it was mirrored.
    """
    from PIL import Image, ImageDraw, ImageFont

    if cells < 1 or size < 8 * cells:
        raise GMDSError(f"a numbered grid needs cells >= 1 and at least 8 pixels a cell, got {cells} in {size}")
    image = Image.new("RGB", (size, size))
    draw = ImageDraw.Draw(image)
    step = size / cells
    font = ImageFont.load_default(size=max(8, int(step * 0.45)))
    for r in range(cells):
        for c in range(cells):
            hue = c / cells
            value = 0.95 - 0.5 * r / max(cells - 1, 1)
            rgb = tuple(int(255 * x) for x in colorsys.hsv_to_rgb(hue, 0.55, value))
            box = (round(c * step), round(r * step), round((c + 1) * step) - 1, round((r + 1) * step) - 1)
            draw.rectangle(box, fill=rgb, outline=(20, 20, 20), width=max(1, size // 400))
            centre = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
            draw.text(centre, str(r * cells + c), fill=(0, 0, 0), font=font, anchor="mm")
    return np.asarray(image, dtype=np.float64) / 255.0


def generated_texture(kind: str, size: int = 1024) -> FloatArray:
    """(size, size, 3) float: the generated image called ``kind`` (one of GENERATED_TEXTURES)."""
    if kind == "grid":
        return numbered_grid(size)
    if kind == "checker":
        return checkerboard(size)
    raise GMDSError(f"unknown generated texture {kind!r}: use one of {', '.join(GENERATED_TEXTURES)}")


def principal_frame(mesh: TriMesh) -> tuple[FloatArray, FloatArray]:
    """Area-weighted centroid and principal axes (rows, longest first) of a mesh.

    Each axis is oriented so that the surface's third moment along it is positive,
    which makes the frame the same for a shape and a rigidly moved copy of it.

    Returns
    -------
    centre : (3,) float
    axes : (3, 3) float
        Orthonormal rows, a right-handed frame.
    """
    w = mesh.vertex_areas / mesh.area
    centre = w @ mesh.vertices
    x = mesh.vertices - centre
    cov = (x * w[:, None]).T @ x
    _, vecs = np.linalg.eigh(cov)
    axes = vecs[:, ::-1].T.copy()
    for i in range(2):
        if w @ (x @ axes[i]) ** 3 < 0:
            axes[i] = -axes[i]
    axes[2] = np.cross(axes[0], axes[1])
    return centre, axes


def projection_uv(mesh: TriMesh, kind: str = "planar") -> tuple[FloatArray, IndexArray]:
    """Texture coordinates for a mesh without any, by projection onto its principal axes.

    Parameters
    ----------
    mesh : TriMesh
        M vertices, F faces.
    kind : {"planar", "cylindrical"}
        ``planar``: the plane of the two longest axes, scaled into [0, 1] keeping the
        aspect ratio (front and back get the same texture). ``cylindrical``: u is the
        angle about the longest axis, v the position along it, growing towards the side of the
        axis' largest coordinate (up, for a scan upright along y or z); triangles across the cut
        at angle pi get u beyond 1 (the texture repeats there), so no triangle spans
        more than two thirds of the image (only triangles around the axis come close).

    Returns
    -------
    uv : (K, 2) float
    face_uv : (F, 3) int
    """
    centre, axes = principal_frame(mesh)
    local = (mesh.vertices - centre) @ axes.T
    if kind == "planar":
        flat = local[:, :2]
        lo, hi = flat.min(axis=0), flat.max(axis=0)
        extent = float(np.max(hi - lo)) or 1.0
        uv = (flat - (lo + hi) / 2) / extent + 0.5
        return uv, mesh.faces.copy()
    if kind == "cylindrical":
        if axes[0][np.argmax(np.abs(axes[0]))] < 0:
            # a half turn about the second axis: v grows towards the file's up (+y or +z for an
            # upright scan), so a numbered grid reads upright; a turn keeps it unmirrored
            local[:, [0, 2]] *= -1
        along = local[:, 0]
        span = float(along.max() - along.min()) or 1.0
        u = (np.arctan2(local[:, 2], local[:, 1]) / (2 * np.pi)) + 0.5
        v = (along - along.min()) / span
        corner_u = _unwrapped(u[mesh.faces])
        corners = np.stack([corner_u, v[mesh.faces]], axis=2).reshape(-1, 2)
        uv, inverse = np.unique(corners, axis=0, return_inverse=True)
        return uv, inverse.reshape(-1, 3)
    raise GMDSError(f"unknown projection {kind!r}: use one of {', '.join(PROJECTIONS)}")


def _unwrapped(corner_u: FloatArray) -> FloatArray:
    """(F, 3) angles in turns, each triangle cut open at its largest gap on the circle."""
    order = np.argsort(corner_u, axis=1)
    u = np.take_along_axis(corner_u, order, axis=1)
    gaps = np.column_stack([u[:, 1] - u[:, 0], u[:, 2] - u[:, 1], 1.0 - (u[:, 2] - u[:, 0])])
    cut = np.argmax(gaps, axis=1)  # 2: no shift; 0: lift the smallest; 1: lift the two smallest
    lift = np.arange(3)[None, :] <= cut[:, None]
    u = np.where(lift & (cut[:, None] < 2), u + 1.0, u)
    out = np.empty_like(u)
    np.put_along_axis(out, order, u, axis=1)
    return out


def coordinate_colors(mesh: TriMesh) -> FloatArray:
    """(M, 3) float in [0, 1]: each vertex coloured by its position along the principal axes."""
    centre, axes = principal_frame(mesh)
    local = (mesh.vertices - centre) @ axes.T
    lo, hi = local.min(axis=0), local.max(axis=0)
    return (local - lo) / np.where(hi > lo, hi - lo, 1.0)
