"""Texture images as arrays: read, write (atomically), sample at UVs, resample into another UV layout.

Images are (H, W, 3) float arrays in [0, 1], row 0 at the top. Texture coordinates follow
the OBJ convention: u to the right, v upwards, (0, 0) the bottom-left corner of the image.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import BoolArray, FloatArray, IndexArray

__all__ = [
    "bake_texture",
    "read_texture",
    "resample_texture",
    "sample_texture",
    "vertex_texture_colors",
    "write_texture",
]


def read_texture(path: str | os.PathLike) -> FloatArray:
    """(H, W, 3) float in [0, 1]: an image file (PNG, JPEG, ...) as RGB.

    Raises
    ------
    GMDSError
        When the file is missing or not an image.
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if not path.is_file():
        raise GMDSError(f"{path}: no such texture image")
    try:
        with Image.open(path) as image:
            rgb = np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
    except (UnidentifiedImageError, OSError) as exc:
        raise GMDSError(f"{path}: not a readable image ({exc})") from None
    return rgb


def write_texture(image: FloatArray, path: str | os.PathLike) -> None:
    """Write an (H, W, 3) float image in [0, 1] as PNG, replacing ``path`` atomically."""
    from PIL import Image

    path = Path(path)
    if not path.parent.is_dir():
        raise GMDSError(f"{path}: the destination folder does not exist")
    data = np.clip(np.rint(np.asarray(image, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(data, "RGB").save(buffer, format="PNG")
    replace_file(path, buffer.getvalue())


def sample_texture(image: FloatArray, uv: FloatArray) -> FloatArray:
    """Bilinear colour lookup; texture coordinates outside [0, 1] wrap around (repeat).

    Parameters
    ----------
    image : (H, W, C) float
    uv : (N, 2) float

    Returns
    -------
    (N, C) float
    """
    h, w = image.shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    x = np.mod(uv[:, 0], 1.0) * w - 0.5
    y = (1.0 - np.mod(uv[:, 1], 1.0)) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0 = x0.astype(np.int64)
    y0 = y0.astype(np.int64)
    xa, xb = np.mod(x0, w), np.mod(x0 + 1, w)
    ya, yb = np.clip(y0, 0, h - 1), np.clip(y0 + 1, 0, h - 1)
    top = (1 - fx) * image[ya, xa] + fx * image[ya, xb]
    bottom = (1 - fx) * image[yb, xa] + fx * image[yb, xb]
    return (1 - fy) * top + fy * bottom


def _texel_coverage(uv: FloatArray, face_uv: IndexArray, size: int) -> tuple[IndexArray, IndexArray, FloatArray]:
    """Texel centres inside the UV triangles: texel index, face, barycentric coordinates."""
    tri = uv[face_uv] * size  # (F, 3, 2) in texel units, v upwards
    lo = np.clip(np.floor(tri.min(axis=1) - 0.5), 0, size - 1).astype(np.int64)
    hi = np.clip(np.ceil(tri.max(axis=1) - 0.5), 0, size - 1).astype(np.int64)
    nx, ny = hi[:, 0] - lo[:, 0] + 1, hi[:, 1] - lo[:, 1] + 1
    count = nx * ny
    face = np.repeat(np.arange(len(tri)), count)
    local = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    px = lo[face, 0] + local % nx[face]
    py = lo[face, 1] + local // nx[face]
    p = np.column_stack([px, py]) + 0.5
    a, b, c = tri[face, 0], tri[face, 1], tri[face, 2]
    v0, v1, v2 = b - a, c - a, p - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    safe = np.where(det == 0, 1.0, det)
    l1 = (v2[:, 0] * v1[:, 1] - v2[:, 1] * v1[:, 0]) / safe
    l2 = (v0[:, 0] * v2[:, 1] - v0[:, 1] * v2[:, 0]) / safe
    bary = np.column_stack([1 - l1 - l2, l1, l2])
    inside = (det != 0) & (bary.min(axis=1) >= -1e-9)
    texel = (size - 1 - py) * size + px  # image row 0 is v = 1
    return texel[inside], face[inside], bary[inside]


def bake_texture(
    mesh: TriMesh,
    corner_values: FloatArray,
    size: int = 512,
    background: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Rasterize per-corner values into an image in the mesh's own UV layout.

    Every texel whose centre lies in a UV triangle of ``mesh`` gets the barycentric
    blend of that triangle's three corner values. With ``corner_values`` the UVs of a
    second texture carried onto the corners, sampling that texture at the result
    re-expresses it in this mesh's layout (see :func:`resample_texture`).

    Parameters
    ----------
    mesh : TriMesh
        With ``uv`` and ``face_uv``; F faces.
    corner_values : (F, 3, k) float
        A value per face corner.
    size : int
        Width and height of the image.
    background : (k,) float, optional
        Value of texels no triangle covers (zeros if omitted).

    Returns
    -------
    values : (size, size, k) float
    covered : (size, size) bool
    """
    if not mesh.has_uv:
        raise GMDSError(f"{mesh.name} has no texture coordinates to bake into")
    corner_values = np.asarray(corner_values, dtype=np.float64)
    k = corner_values.shape[2]
    texel, face, bary = _texel_coverage(mesh.uv, mesh.face_uv, size)
    out = np.zeros((size * size, k)) if background is None else np.tile(np.asarray(background, float), (size * size, 1))
    out[texel] = np.einsum("ni,nik->nk", bary, corner_values[face])
    covered = np.zeros(size * size, dtype=bool)
    covered[texel] = True
    return out.reshape(size, size, k), covered.reshape(size, size)


def resample_texture(
    layout: TriMesh, carried: TriMesh, image: FloatArray, size: int = 512
) -> tuple[FloatArray, BoolArray]:
    """Re-express a texture image in another UV layout of the same triangles.

    Parameters
    ----------
    layout : TriMesh
        F faces with the UV layout of the result.
    carried : TriMesh
        The same F faces with UVs into ``image`` (for instance the output of
        :func:`~gmds_core.calculus.texture_transfer.transfer_texture`).
    image : (H, W, 3) float
        The texture ``carried``'s UVs refer to.
    size : int
        Width and height of the result.

    Returns
    -------
    resampled : (size, size, 3) float
        ``image`` seen through ``layout``'s UVs; black where no triangle covers a texel.
    covered : (size, size) bool
    """
    if not carried.has_uv or carried.n_faces != layout.n_faces:
        raise GMDSError("the carried mesh needs texture coordinates on the same faces as the layout")
    uv_image, covered = bake_texture(layout, carried.uv[carried.face_uv], size)
    flat = sample_texture(image, uv_image.reshape(-1, 2)).reshape(size, size, -1)
    return np.where(covered[:, :, None], flat, 0.0), covered


def vertex_texture_colors(mesh: TriMesh, image: FloatArray) -> FloatArray:
    """Per-vertex colours of a textured mesh: the texture sampled at each face corner, averaged.

    A display of vertex colours shows a texture only down to the vertex spacing; averaging
    the colours of a vertex's corners (not their UVs) keeps seam vertices from taking the
    colour of a point between two charts.

    Parameters
    ----------
    mesh : TriMesh
        M vertices, with ``uv`` and ``face_uv``.
    image : (H, W, 3) float in [0, 1]

    Returns
    -------
    (M, 3) float in [0, 1]
    """
    if not mesh.has_uv:
        raise GMDSError(f"{mesh.name} has no texture coordinates to sample the image at")
    corner_rgb = sample_texture(np.asarray(image, dtype=np.float64), mesh.uv[mesh.face_uv.ravel()])
    total = np.zeros((mesh.n_vertices, corner_rgb.shape[1]))
    np.add.at(total, mesh.faces.ravel(), corner_rgb)
    count = np.bincount(mesh.faces.ravel(), minlength=mesh.n_vertices)[:, None]
    return np.clip(np.divide(total, count, out=np.zeros_like(total), where=count > 0), 0.0, 1.0)
