"""Export of a correspondence (npz, CSV) and of screenshots."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PIL import Image

from gmds_core import Correspondence, TriMesh
from gmds_core.atomic import atomic_write

__all__ = ["write_correspondence", "write_csv", "write_png"]


def write_csv(path: str | os.PathLike, corr: Correspondence, source: TriMesh, target: TriMesh) -> None:
    """One row per sample: source vertex and position, target face, barycentrics, position.

    Parameters
    ----------
    path : path-like
    corr : Correspondence
    source, target : TriMesh
    """
    src = source.vertices[corr.source_vertices]
    tgt = corr.target_positions(target)
    nearest = corr.target_points.nearest_vertices(target)
    lines = [
        "source_vertex,source_x,source_y,source_z,target_face,b0,b1,b2,"
        "target_x,target_y,target_z,target_nearest_vertex"
    ]
    for i, v in enumerate(corr.source_vertices):
        b = corr.target_points.bary[i]
        lines.append(
            f"{v},{src[i, 0]:.9g},{src[i, 1]:.9g},{src[i, 2]:.9g},{corr.target_points.faces[i]},"
            f"{b[0]:.9g},{b[1]:.9g},{b[2]:.9g},{tgt[i, 0]:.9g},{tgt[i, 1]:.9g},{tgt[i, 2]:.9g},{nearest[i]}"
        )
    with atomic_write(path) as fh:
        fh.write(("\n".join(lines) + "\n").encode())


def write_correspondence(
    path: str | os.PathLike, corr: Correspondence, source: TriMesh, target: TriMesh
) -> None:
    """CSV for a ``.csv`` path, else the core's ``.npz`` (``Correspondence.save``)."""
    if Path(path).suffix.lower() == ".csv":
        write_csv(path, corr, source, target)
    else:
        corr.save(path)


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as PNG, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as fh:
        Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(fh, format="PNG")
