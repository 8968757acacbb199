"""Lip-exclusion mask files: 0-based vertex ids one a line, or a ``.npy`` boolean array.

The readers are the core's (the formats ``gmds match --mask-source`` reads); the viewer also
accepts an empty id file, which is how it saves an erased mask. Writes are atomic.
"""

from __future__ import annotations

import os

import numpy as np

from gmds_core.io.vertex_files import read_mask as _read_mask
from gmds_core.io.vertex_files import write_mask

__all__ = ["read_mask", "write_mask"]


def read_mask(path: str | os.PathLike, n_vertices: int) -> np.ndarray:
    """Read a mask file for a source of ``n_vertices`` vertices (an empty id file is an empty mask).

    Returns
    -------
    (n_vertices,) bool

    Raises
    ------
    GMDSError
        Missing file, wrong format, wrong size or out-of-range ids, with the path named.
    """
    return _read_mask(path, n_vertices, allow_empty=True)
