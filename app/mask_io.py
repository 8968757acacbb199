"""Lip-exclusion mask files: 0-based vertex ids one a line, or a ``.npy`` boolean array.

The formats are those ``gmds match --mask-source`` reads. Writes are atomic.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from gmds_core import GMDSError

from gmds_core.atomic import atomic_write

__all__ = ["read_mask", "write_mask"]


def read_mask(path: str | os.PathLike, n_vertices: int) -> np.ndarray:
    """Read a mask file for a source of ``n_vertices`` vertices.

    Parameters
    ----------
    path : path-like
        ``.npy``: a boolean array of shape (n_vertices,); anything else: text with one
        0-based vertex id a line (empty file: empty mask).
    n_vertices : int

    Returns
    -------
    (n_vertices,) bool

    Raises
    ------
    GMDSError
        Missing file, wrong format, wrong size or out-of-range ids, with the path named.
    """
    p = Path(path)
    if not p.is_file():
        raise GMDSError(f"{p}: no such mask file")
    if p.suffix.lower() == ".npy":
        try:
            mask = np.load(p, allow_pickle=False)
        except Exception as exc:
            raise GMDSError(f"{p}: not a .npy array ({exc})") from None
        if mask.dtype != bool or mask.shape != (n_vertices,):
            raise GMDSError(
                f"{p}: expected a boolean array of shape ({n_vertices},), got {mask.dtype} {mask.shape}"
            )
        return mask.copy()
    try:
        text = p.read_text()
        ids = np.array([int(tok) for tok in text.split()], dtype=np.int64)
    except (ValueError, UnicodeDecodeError):
        raise GMDSError(
            f"{p}: a mask file holds 0-based vertex ids, one a line (or is a .npy bool array)"
        ) from None
    bad = ids[(ids < 0) | (ids >= n_vertices)]
    if len(bad):
        raise GMDSError(
            f"{p}: vertex id {int(bad[0])} is out of range (the source has {n_vertices} vertices)"
        )
    mask = np.zeros(n_vertices, dtype=bool)
    mask[ids] = True
    return mask


def write_mask(path: str | os.PathLike, mask: np.ndarray) -> None:
    """Write a mask atomically: ``.npy`` as a bool array, anything else as vertex ids.

    Parameters
    ----------
    path : path-like
    mask : (M,) bool
    """
    p = Path(path)
    mask = np.asarray(mask, dtype=bool)
    with atomic_write(p) as fh:
        if p.suffix.lower() == ".npy":
            np.save(fh, mask)
        else:
            fh.write("".join(f"{i}\n" for i in np.flatnonzero(mask)).encode())
