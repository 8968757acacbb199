"""Geodesic rows cached on disk by mesh content, so a rerun never recomputes them.

A mesh is named by the SHA-1 of its vertex and face bytes (and the geodesic method), so
the same frame read from two paths, or in two runs, shares one cache file
``<cache_dir>/<sha1>-<method>.npz`` holding the vertex ids and their float32 rows. Files are
replaced atomically; an unreadable or mismatched file is ignored (and rewritten), never
trusted.
"""

from __future__ import annotations

import hashlib
import io
import os
import zipfile
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..mesh import TriMesh
from ..typed import IndexArray
from .oracle import GeodesicOracle

__all__ = ["CachedOracle", "cache_path", "load_oracle", "mesh_key", "save_oracle"]


def mesh_key(mesh: TriMesh) -> str:
    """SHA-1 hex digest of the mesh's vertices (float64) and faces (int64)."""
    h = hashlib.sha1()
    for array in (np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                  np.ascontiguousarray(mesh.faces, dtype=np.int64)):
        h.update(str(array.shape).encode())
        h.update(array.tobytes())
    return h.hexdigest()


def cache_path(mesh: TriMesh, method: str, cache_dir: str | os.PathLike) -> Path:
    """Where the rows of ``mesh`` computed with ``method`` are kept."""
    return Path(cache_dir) / f"{mesh_key(mesh)}-{method}.npz"


class CachedOracle(GeodesicOracle):
    """A :class:`GeodesicOracle` that can be filled with rows computed earlier.

    Parameters
    ----------
    mesh : TriMesh
    method : str
    """

    def preload(self, vertex_ids: IndexArray, rows: np.ndarray) -> None:
        """Take rows computed before (same mesh, same method) instead of computing them.

        Parameters
        ----------
        vertex_ids : (k,) int
        rows : (k, M) float32
        """
        ids = np.asarray(vertex_ids, dtype=np.int64)
        with self._lock:
            fresh = self._slot[ids] < 0
            ids, rows = ids[fresh], np.asarray(rows, dtype=np.float32)[fresh]
            first, need = self._count, self._count + len(ids)
            if need > len(self._store):
                grown = np.empty((max(need, 2 * len(self._store)), self.mesh.n_vertices), np.float32)
                grown[:first] = self._store[:first]
                self._store = grown
            self._store[first:need] = rows
            self._count = need
            self._slot[ids] = np.arange(first, need)

    def vertex_ids(self) -> IndexArray:
        """(R,) int: the vertices whose rows are held, in :attr:`store` order."""
        held = np.flatnonzero(self._slot >= 0)
        return held[np.argsort(self._slot[held])]


def load_oracle(mesh: TriMesh, method: str, cache_dir: str | os.PathLike | None) -> CachedOracle:
    """An oracle for ``mesh`` holding every row cached for it (none without a cache folder).

    Parameters
    ----------
    mesh : TriMesh
    method : str
        Geodesic method (rows of different methods are kept apart).
    cache_dir : path or None

    Returns
    -------
    CachedOracle
    """
    oracle = CachedOracle(mesh, method)
    if cache_dir is None:
        return oracle
    path = cache_path(mesh, method, cache_dir)
    try:
        with np.load(path, allow_pickle=False) as data:
            ids, rows = data["vertex_ids"], data["rows"]
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return oracle  # no cache yet, or a damaged file: computed again and rewritten
    m = mesh.n_vertices
    if rows.ndim == 2 and rows.shape == (len(ids), m) and (len(ids) == 0 or 0 <= ids.min() <= ids.max() < m):
        oracle.preload(ids, rows)
    return oracle


def save_oracle(oracle: CachedOracle, cache_dir: str | os.PathLike | None) -> None:
    """Write the oracle's rows to its cache file, atomically (nothing without a cache folder)."""
    if cache_dir is None or oracle._count == 0:
        return
    Path(cache_dir).mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    with oracle._lock:
        np.savez(buffer, vertex_ids=oracle.vertex_ids(), rows=oracle.store)
    replace_file(cache_path(oracle.mesh, oracle.method, cache_dir), buffer.getvalue())
