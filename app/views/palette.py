"""Colours of the viewer: one distinct colour per seed pair or sample, colour maps for scalars."""

from __future__ import annotations

import colorsys

import numpy as np

__all__ = [
    "BACKGROUND",
    "HOVER_RGB",
    "INITIAL_RGB",
    "MASK_RGB",
    "NO_IMAGE_RGB",
    "RESULT_RGB",
    "SAMPLE_RGB",
    "SURFACE_RGB",
    "coordinate_colours",
    "distinct_colours",
    "scalar_colours",
    "to_rgb8",
]

#: view background (dark, so white sample glyphs and pale patches stand out)
BACKGROUND = "#262a33"
#: plain surface colour (uint8 RGB)
SURFACE_RGB = np.array([200, 190, 170], dtype=np.uint8)
#: tint of the masked (lip) region
MASK_RGB = np.array([220, 40, 40], dtype=np.uint8)
#: source vertices with no image on the target (parts missing there): a cool dark grey, apart from the
#: plain surface, the grey of a scalar with no value (128) and the background
NO_IMAGE_RGB = np.array([96, 100, 110], dtype=np.uint8)
#: Fig. 11 styles: source samples white, initialization green, optimized result blue
SAMPLE_RGB = (1.0, 1.0, 1.0)
INITIAL_RGB = (0.1, 0.85, 0.2)
RESULT_RGB = (0.2, 0.45, 1.0)
HOVER_RGB = (1.0, 0.0, 1.0)


def to_rgb8(colours: np.ndarray) -> np.ndarray:
    """(M, 3) uint8 from colours in [0, 1]."""
    return np.clip(np.rint(np.asarray(colours) * 255.0), 0, 255).astype(np.uint8)


def distinct_colours(n: int) -> np.ndarray:
    """Colours that neighbours in index order can tell apart.

    Parameters
    ----------
    n : int

    Returns
    -------
    (n, 3) uint8
        Hues stepped by the golden angle, saturation and value alternating in three bands.
    """
    out = np.empty((n, 3), dtype=np.uint8)
    for i in range(n):
        hue = (i * 0.618033988749895) % 1.0
        sat = (0.85, 0.55, 0.7)[i % 3]
        val = (0.95, 0.8, 0.65)[(i // 3) % 3]
        out[i] = np.round(np.array(colorsys.hsv_to_rgb(hue, sat, val)) * 255)
    return out


def scalar_colours(
    values: np.ndarray, vmin: float | None = None, vmax: float | None = None, cmap: str = "viridis"
) -> tuple[np.ndarray, float, float]:
    """Map scalars to colours.

    Parameters
    ----------
    values : (n,) float
        NaN entries come out grey.
    vmin, vmax : float, optional
        Range; the finite minimum and maximum by default.
    cmap : str
        Matplotlib colour map name.

    Returns
    -------
    rgb : (n, 3) uint8
    vmin, vmax : float
        The range used.
    """
    from matplotlib import colormaps

    values = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(values)
    if vmin is None:
        vmin = float(values[finite].min()) if finite.any() else 0.0
    if vmax is None:
        vmax = float(values[finite].max()) if finite.any() else 1.0
    span = vmax - vmin if vmax > vmin else 1.0
    t = np.clip((np.where(finite, values, vmin) - vmin) / span, 0.0, 1.0)
    rgb = (colormaps[cmap](t)[:, :3] * 255).round().astype(np.uint8)
    rgb[~finite] = 128
    return rgb, vmin, vmax


def coordinate_colours(vertices: np.ndarray) -> np.ndarray:
    """Colour each vertex by its position in the bounding box, with stripes for detail.

    Parameters
    ----------
    vertices : (M, 3) float

    Returns
    -------
    (M, 3) uint8
        Red, green, blue follow x, y, z; a soft banding along the longest axis makes
        the carried colours easy to follow across a dense map.
    """
    v = np.asarray(vertices, dtype=np.float64)
    lo, hi = v.min(axis=0), v.max(axis=0)
    t = (v - lo) / np.where(hi > lo, hi - lo, 1.0)
    axis = int(np.argmax(hi - lo))
    bands = 0.8 + 0.2 * np.cos(2 * np.pi * 8 * t[:, axis])
    rgb = (0.15 + 0.85 * t) * bands[:, None]
    return (np.clip(rgb, 0, 1) * 255).round().astype(np.uint8)
