"""Read a triangle-mesh file: pick the reader by extension, then apply the repair policy.

Binary STL is read through trimesh (``trimesh.load(..., file_type="stl", process=False,
maintain_order=True, force="mesh")``): it gives the triangle soup in file order, which is all
an STL holds, and its own length check is the one this module made (84 + 50 bytes per
triangle). The other formats keep their own readers, because trimesh 5.2.5 reads them
unfaithfully (measured cases in the docstrings of :mod:`.mesh_obj`, :mod:`.mesh_off` and
:mod:`.mesh_ply`). ASCII STL keeps its reader too: trimesh parses the text after each
``vertex`` with ``np.fromstring``, so a line with two numbers followed by one with four
shifts every coordinate after it without an error (measured: the third corner became
(5, 1, 0)), and a file without ``endsolid`` comes back empty.
"""

from __future__ import annotations

import io
import os
import struct
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh

from ..errors import MeshError, MeshWarning
from ..mesh import TriMesh
from ..typed import FloatArray
from .mesh_obj import _read_obj
from .mesh_off import _read_off
from .mesh_ply import _read_ply
from .mesh_raw import _error, _RawMesh
from .mesh_repair import _checked_mesh

READ_FORMATS = (".obj", ".off", ".ply", ".stl")
"""File extensions :func:`read_mesh` understands (compared case-insensitively)."""


def _read_stl(path: Path, data: bytes) -> _RawMesh:
    """Read a binary (through trimesh) or ASCII STL file and merge exactly-equal corners.

    STL stores each triangle with its own three corners (a "soup"), so there is no vertex
    order to keep: vertices are numbered in order of first appearance after merging
    corners with equal coordinates.
    """
    n_binary = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
    if len(data) == 84 + 50 * n_binary:
        try:
            soup_mesh = trimesh.load(io.BytesIO(data), file_type="stl", process=False,
                                     maintain_order=True, force="mesh")
        except Exception as exc:  # noqa: BLE001 (trimesh raises many kinds; name the file)
            raise _error(path, f"cannot be parsed as binary STL ({type(exc).__name__}: {exc})",
                         "The file is truncated or corrupted; re-export it") from None
        soup = np.asarray(soup_mesh.vertices, dtype=np.float64)[soup_mesh.faces.ravel()]
    elif data.lstrip()[:5].lower() == b"solid":
        soup = _ascii_stl_corners(path, data)
    else:
        raise _error(path, "is neither a binary STL (size does not match its triangle count) "
                     "nor an ASCII STL (no 'solid' header)",
                     "The file is truncated or corrupted; re-export it")
    if len(soup) == 0:
        return _RawMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return _RawMesh(*_merge_equal_corners(soup))


def _ascii_stl_corners(path: Path, data: bytes) -> FloatArray:
    """(3F, 3) float: the three numbers after every ``vertex`` keyword of an ASCII STL."""
    tokens = data.split()
    at = [i for i, t in enumerate(tokens) if t.lower() == b"vertex"]
    try:
        soup = np.array([tokens[i + 1:i + 4] for i in at], dtype=np.float64).reshape(-1, 3)
    except ValueError:
        raise _error(path, "an ASCII STL 'vertex' line does not hold three numbers",
                     "The file is truncated or corrupted; re-export it") from None
    if len(soup) % 3:
        raise _error(path, f"the ASCII STL has {len(soup)} vertex lines, not a multiple "
                     "of 3", "The file is truncated or corrupted; re-export it")
    return soup


def _merge_equal_corners(soup: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Vertices (M, 3) in order of first appearance and faces (F, 3) of a (3F, 3) soup.

    The same result as ``np.unique(soup, axis=0)`` ranked by first index, without its slow
    row sort: a stable lexsort puts the first corner of each group of equal rows first.
    """
    order = np.lexsort(soup.T[::-1])
    ordered = soup[order]
    starts = np.ones(len(soup), dtype=bool)
    starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    group = np.empty(len(soup), dtype=np.int64)
    group[order] = np.cumsum(starts) - 1
    first = order[starts]  # first corner of each group, in sorted order
    by_appearance = np.argsort(first, kind="stable")
    rank = np.empty(len(first), dtype=np.int64)
    rank[by_appearance] = np.arange(len(first))
    return soup[first[by_appearance]], rank[group].reshape(-1, 3)


_READERS: dict[str, Callable[[Path, bytes], _RawMesh]] = {
    ".obj": _read_obj, ".off": _read_off, ".ply": _read_ply, ".stl": _read_stl,
}


def read_mesh(path: str | os.PathLike, *, largest_component: bool = False,
              repair: bool = True) -> TriMesh:
    """Read a triangle mesh, keeping the file's vertex order, and check it.

    Parameters
    ----------
    path : str or path-like
        An ``.obj``, ``.off``, ``.ply`` or ``.stl`` file (extension case-insensitive).
    largest_component : bool
        If the surface has several connected components, keep only the one with the most
        faces instead of failing. Vertices are then renumbered (ids no longer match the file).
    repair : bool
        Drop degenerate faces, keep unreferenced vertices and accept non-manifold edges,
        each with a :class:`MeshWarning`. If False, these raise :class:`MeshError`.

    Returns
    -------
    TriMesh
        ``vertices`` (M, 3) in file order, ``faces`` (F, 3); for OBJ with texture
        coordinates also ``uv`` (K, 2) and ``face_uv`` (F, 3) exactly as the ``vt`` indices
        of the file, and ``texture_path`` (absolute) from the MTL's ``map_Kd`` when it
        exists (without an MTL, an image named like the OBJ next to it).

    Raises
    ------
    MeshError
        If the file is missing, unreadable, empty, of unknown type, has no faces, has NaN or
        infinite coordinates or out-of-range indices, or has several components (unless
        ``largest_component``); with ``repair=False`` also for the problems listed above.

    Warns
    -----
    MeshWarning
        For every repair or accepted defect, and when polygons were split into triangles.

    Notes
    -----
    STL stores unconnected triangles; corners with exactly equal coordinates are merged and
    numbered in order of first appearance (STL has no vertex order to keep).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        raise _error(path, f"unknown mesh file type {path.suffix or '(no extension)'!r}",
                     f"Use one of {', '.join(READ_FORMATS)}")
    if not path.exists():
        raise _error(path, "file not found", "Check the path and the current folder")
    if path.is_dir():
        raise _error(path, "is a folder, not a mesh file", "Give the path of the mesh file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _error(path, f"cannot be read ({exc.strerror or exc})",
                     "Check the file's permissions") from None
    if not data.strip():
        raise _error(path, "file is empty", "Re-export the mesh; the file holds no data")
    try:
        raw = _READERS[suffix](path, data)
    except MeshError:
        raise
    except (ValueError, OverflowError, IndexError, KeyError, struct.error, MemoryError) as exc:
        # a corruption no specific check caught: still a MeshError that names the file
        raise _error(path, f"cannot be parsed as {suffix[1:].upper()} ({type(exc).__name__}: {exc})",
                     "The file is corrupted or not what its extension says; re-export it") from None
    mesh, notes = _checked_mesh(raw, path, largest_component=largest_component, repair=repair)
    for note in notes:
        warnings.warn(note, MeshWarning, stacklevel=2)
    return mesh
