"""What users write by hand: vertex id files, lip masks and seed pairs, read with clear messages.

One reader for the command line and the viewer, so both accept the same files and say the
same things about bad ones.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ..atomic import atomic_write
from ..errors import GMDSError

__all__ = ["parse_seeds", "read_mask", "read_vertex_ids", "write_mask"]


def parse_seeds(text: str, label: str = "--seeds") -> tuple[np.ndarray, np.ndarray]:
    """Seed pairs written as source ids, a colon, target ids (``12,40,77:3,99,150``).

    Parameters
    ----------
    text : str
    label : str
        How the messages name the input.

    Returns
    -------
    source, target : (k,) int
    """
    try:
        left, right = text.split(":")
        src = np.array([int(v) for v in left.split(",") if v.strip()], dtype=np.int64)
        tgt = np.array([int(v) for v in right.split(",") if v.strip()], dtype=np.int64)
    except ValueError:
        raise GMDSError(f"{label} {text!r}: write source ids, a colon, target ids, e.g. 12,40,77:3,99,150") from None
    if len(src) != len(tgt):
        raise GMDSError(f"{label} {text!r}: {len(src)} source ids but {len(tgt)} target ids")
    return src, tgt


def read_vertex_ids(path: str | os.PathLike, what: str, n_vertices: int, mesh_name: str,
                    allow_empty: bool = False) -> np.ndarray:
    """0-based vertex ids, one a line, each checked against ``n_vertices``.

    Parameters
    ----------
    path : path-like
    what : str
        What the file is, for the messages ("mask", "ground-truth", ...).
    n_vertices : int
    mesh_name : str
        The mesh the ids belong to, for the messages.
    allow_empty : bool
        Accept a file with no ids (an empty mask).

    Returns
    -------
    (k,) int

    Raises
    ------
    GMDSError
        When the file is missing, empty (unless allowed), not whole numbers, or an id is out of range.
    """
    p = Path(path)
    if not p.is_file():
        raise GMDSError(f"{p}: no such {what} file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # numpy's "input contained no data"
            ids = np.loadtxt(p, dtype=np.int64, ndmin=1)
    except (ValueError, OverflowError):
        raise GMDSError(f"{p}: a {what} file holds 0-based vertex ids (whole numbers), one a line") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GMDSError(f"{p}: cannot read the {what} file ({exc})") from None
    if ids.ndim != 1 or (len(ids) == 0 and not allow_empty):
        raise GMDSError(f"{p}: the {what} file holds no vertex ids (one 0-based id a line)")
    bad = ids[(ids < 0) | (ids >= n_vertices)]
    if len(bad):
        raise GMDSError(f"{p}: vertex id {int(bad[0])} is out of range ({mesh_name} has {n_vertices} vertices, "
                        f"ids 0..{n_vertices - 1})")
    return ids


def read_mask(path: str | os.PathLike, n_vertices: int, allow_empty: bool = False) -> np.ndarray:
    """A source mask: a ``.npy`` boolean array, or a text file of 0-based vertex ids.

    Parameters
    ----------
    path : path-like
    n_vertices : int
    allow_empty : bool
        Accept a text file with no ids (the viewer saves an erased mask that way).

    Returns
    -------
    (n_vertices,) bool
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
            raise GMDSError(f"{p}: expected a boolean array of shape ({n_vertices},), got {mask.dtype} {mask.shape}")
        return mask
    ids = read_vertex_ids(p, "mask", n_vertices, "the source", allow_empty=allow_empty)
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
