"""Export of a correspondence and of screenshots.

A correspondence goes out as the core's ``.npz`` (samples, levels and, when the viewer has it,
the map of every source vertex), as CSV (one row per sample, or one per source vertex), or as a
vertex map (``.map``: line i is the target vertex nearest the image of source vertex i, 0-based,
the format ``gmds evaluate --gt`` and Ground Truth from File read). Source vertices with no image
on a target with parts missing are -1 in the vertex map and ``has_image`` 0 in the CSV.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np
from PIL import Image

from gmds_core import Correspondence, GMDSError, SurfacePoints, TriMesh
from gmds_core.atomic import atomic_write

__all__ = ["EXPORT_FORMATS", "write_correspondence", "write_csv", "write_dense_csv", "write_png", "write_vertex_map"]

#: (file-dialog filter, what is written) of every export of a correspondence
EXPORT_FORMATS = {
    "NumPy archive: samples and the map of every vertex (*.npz)": "npz",
    "CSV, one row per sample (*.csv)": "csv",
    "CSV, one row per source vertex (*.csv)": "dense-csv",
    "Vertex map: target vertex of every source vertex, 0-based (*.map)": "map",
}


def _csv_rows(vertices, source: TriMesh, target: TriMesh, points: SurfacePoints,
              unmatched: np.ndarray | None = None) -> list[str]:
    """``source_vertex, source xyz, target_face, b0-b2, target xyz, target_nearest_vertex`` rows,
    and ``has_image`` (1 or 0) when some vertices have no image (``unmatched``, one flag a row)."""
    src = source.vertices[vertices]
    tgt = points.to_cartesian(target)
    nearest = points.nearest_vertices(target)
    lines = [
        "source_vertex,source_x,source_y,source_z,target_face,b0,b1,b2,"
        "target_x,target_y,target_z,target_nearest_vertex" + (",has_image" if unmatched is not None else "")
    ]
    for i, v in enumerate(vertices):
        b = points.bary[i]
        lines.append(
            f"{v},{src[i, 0]:.9g},{src[i, 1]:.9g},{src[i, 2]:.9g},{points.faces[i]},"
            f"{b[0]:.9g},{b[1]:.9g},{b[2]:.9g},{tgt[i, 0]:.9g},{tgt[i, 1]:.9g},{tgt[i, 2]:.9g},{nearest[i]}"
            + ("" if unmatched is None else f",{0 if unmatched[i] else 1}")
        )
    return lines


def _write_lines(path: str | os.PathLike, lines: list[str]) -> None:
    with atomic_write(path) as fh:
        fh.write(("\n".join(lines) + "\n").encode())


def write_csv(path: str | os.PathLike, corr: Correspondence, source: TriMesh, target: TriMesh) -> None:
    """One row per sample: source vertex and position, target face, barycentrics, position, nearest vertex."""
    _write_lines(path, _csv_rows(corr.source_vertices, source, target, corr.target_points))


def write_dense_csv(path: str | os.PathLike, dense: SurfacePoints, source: TriMesh, target: TriMesh,
                    unmatched: np.ndarray | None = None) -> None:
    """One row per source vertex, in vertex order, with the columns of :func:`write_csv` (and
    ``has_image`` 0 for the ``unmatched`` vertices, (M_s,) bool, when given)."""
    _write_lines(path, _csv_rows(np.arange(source.n_vertices), source, target, dense, unmatched))


def write_vertex_map(path: str | os.PathLike, dense: SurfacePoints, target: TriMesh,
                     unmatched: np.ndarray | None = None) -> None:
    """Line i: the target vertex nearest the image of source vertex i (0-based), -1 for the
    ``unmatched`` vertices ((M_s,) bool, when given: no image on the target)."""
    ids = dense.nearest_vertices(target)
    if unmatched is not None:
        ids = np.where(unmatched, -1, ids)
    _write_lines(path, [str(v) for v in ids])


def write_correspondence(
    path: str | os.PathLike, corr: Correspondence, source: TriMesh, target: TriMesh,
    dense: SurfacePoints | None = None, kind: str | None = None,
) -> None:
    """Write ``corr`` as ``kind`` (a value of :data:`EXPORT_FORMATS`; by default from the suffix).

    Parameters
    ----------
    path : path-like
    corr : Correspondence
    source, target : TriMesh
    dense : SurfacePoints, optional
        The map of every source vertex, when ``corr`` has none of its own (the viewer's analysis).
    kind : str, optional
        ``"npz"``, ``"csv"``, ``"dense-csv"`` or ``"map"``; ``.csv`` means per sample, ``.map`` a
        vertex map, anything else the npz.

    Raises
    ------
    GMDSError
        A per-vertex format without a map of every vertex.
    """
    dense = corr.dense if corr.dense is not None else dense
    suffix = Path(path).suffix.lower()
    kind = kind or {".csv": "csv", ".map": "map"}.get(suffix, "npz")
    if kind in ("dense-csv", "map") and dense is None:
        raise GMDSError("the map of every source vertex is not computed yet: wait for the views of the result")
    if kind == "csv":
        write_csv(path, corr, source, target)
    elif kind == "dense-csv":
        write_dense_csv(path, dense, source, target, corr.unmatched)
    elif kind == "map":
        write_vertex_map(path, dense, target, corr.unmatched)
    else:
        (corr if corr.dense is not None or dense is None else replace(corr, dense=dense)).save(path)


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as PNG, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as fh:
        Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(fh, format="PNG")
