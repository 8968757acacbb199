"""Geodesic distance oracle: rows of vertex-to-all distances, computed on demand and cached."""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Callable

import numba
import numpy as np

from ..errors import GMDSError, MeshWarning
from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray
from .fast_marching import FastMarchingSolver
from .heat_method import HeatMethodSolver

__all__ = ["GEODESIC_METHODS", "GeodesicOracle", "geodesic_matrix"]

GEODESIC_METHODS = ("fmm", "heat", "pp3d")

#: bytes a full (M, M) float32 matrix may take before ``full_matrix`` refuses
FULL_MATRIX_LIMIT = 2 * 1024**3

#: bytes the cached rows of one oracle may take before it refuses to cache more: half the
#: machine's memory (a match of two 87,585-vertex camels caches 2.8 GiB of rows, docs/robustness.md)
ROW_STORE_LIMIT = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2


def _fast_marching(mesh: TriMesh) -> Callable[[IndexArray], FloatArray]:
    import potpourri3d as pp3d

    solver = pp3d.MeshFastMarchingDistanceSolver(mesh.vertices, mesh.faces)

    def rows(sources: IndexArray) -> FloatArray:
        return np.stack(
            [np.ravel(solver.compute_distance([[(int(s), [])]])) for s in sources]
        )

    return rows


class GeodesicOracle:
    """Geodesic distances from vertices of one mesh, by rows, cached.

    A row is the distance from one vertex to all M vertices. Rows are computed
    in batches the first time they are asked for and kept in a growing float32
    store, so a 50,000-vertex mesh never needs an (M, M) matrix: memory is
    ``4 M`` bytes per cached row.

    Rows are added under a lock, so another thread may read or pickle the oracle while
    one computes rows (a Dask worker sends its copy to a peer while a task uses it): it
    waits for the batch being stored and never sees a slot without its row.

    Parameters
    ----------
    mesh : TriMesh
    method : {"fmm", "heat", "pp3d"}
        ``"fmm"``: own fast marching (:mod:`~gmds_core.geodesics.fast_marching`, compiled,
        sources of a batch in parallel): about 1.5 ms a row on the 8,431-vertex
        horse with two threads; mean relative error 0.26 % on a 2,562-vertex sphere,
        0.06 % on a jittered plane, 0.02 % on a cylinder (tests/core/test_geodesics.py);
        handles non-manifold edges. ``"heat"``: own batched multi-scale heat method,
        0.9 % / 1.6 % / 1.6 % on the same shapes, about 9 ms a row on the horse; its
        rows are rough in the source (see :class:`~gmds_core.geodesics.heat_method.HeatMethodSolver`),
        which slows the optimization. ``"pp3d"``: potpourri3d's fast marching, 1.2 % /
        1.9 % / 1.3 %, about 10 ms a row; it refuses non-manifold meshes, for which
        the heat method is used with a warning.
    """

    def __init__(self, mesh: TriMesh, method: str = "fmm") -> None:
        if method not in GEODESIC_METHODS:
            raise GMDSError(
                f"unknown geodesic method {method!r}: choose one of {', '.join(GEODESIC_METHODS)}"
            )
        if method == "pp3d" and np.any(mesh.edge_face_counts[1] > 2):
            warnings.warn(
                f"{mesh.name}: potpourri3d cannot handle non-manifold edges; using the heat method "
                "(the default 'fmm' handles them)",
                MeshWarning,
                stacklevel=2,
            )
            method = "heat"
        self.mesh = mesh
        self.method = method
        self._threads = 1
        if method == "fmm":
            self._compute = FastMarchingSolver(mesh).distances
            self._threads = numba.get_num_threads()
        elif method == "heat":
            self._compute = HeatMethodSolver(mesh).distances
        else:
            self._compute = _fast_marching(mesh)
        m = mesh.n_vertices
        self._slot = -np.ones(m, dtype=np.int64)
        self._store = np.empty((min(64, m), m), dtype=np.float32)
        self._count = 0
        self.rows_computed = 0
        self._lock = threading.RLock()

    def __getstate__(self) -> dict:
        with self._lock:
            state = dict(self.__dict__)
            state["_store"] = self._store[: self._count].copy()
            state["_slot"] = self._slot.copy()
        del state["_lock"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.RLock()

    # ------------------------------------------------------------- storage
    @property
    def store(self) -> np.ndarray:
        """(R, M) float32 view of the cached rows, indexed by :meth:`slots`."""
        return self._store[: self._count]

    @property
    def nbytes(self) -> int:
        """Bytes held by cached rows."""
        return self._count * self.mesh.n_vertices * 4

    def cached(self, vertex_ids: IndexArray) -> np.ndarray:
        """(k,) bool: which of the vertices already have their row."""
        return self._slot[np.asarray(vertex_ids, dtype=np.int64)] >= 0

    def slots(self, vertex_ids: IndexArray, speculate: bool = False) -> IndexArray:
        """Row indices into :attr:`store` for these vertices, computing missing rows.

        Parameters
        ----------
        vertex_ids : (...) int
        speculate : bool
            Fill idle fast-marching threads with rows of the missing vertices'
            neighbours (for points moving on the surface, which ask for them next).

        Returns
        -------
        (...) int
            Same shape as ``vertex_ids``.
        """
        ids = np.asarray(vertex_ids, dtype=np.int64)
        slots = self._slot[ids]
        if np.all(slots >= 0):
            return slots
        with self._lock:  # another thread may have added them meanwhile
            missing = np.unique(ids[self._slot[ids] < 0])
            if len(missing):
                self._add(self._padded(missing) if speculate else missing)
        return self._slot[ids]

    def _padded(self, missing: IndexArray) -> IndexArray:
        """``missing`` and, up to a multiple of the thread count, uncached neighbours.

        Fast marching runs the sources of a batch on parallel threads, so a batch of
        one row costs about as much as two: the spare thread computes the row of a
        neighbour, which a moving point is likely to ask for next (on the horse match,
        2,950 rows computed with padding against 2,942 without, in 351 batches
        instead of 436).
        """
        spare = -len(missing) % self._threads
        if spare == 0 or len(missing) > 64:
            return missing
        ptr, nbrs = self.mesh.vertex_adjacency.indptr, self.mesh.vertex_adjacency.indices
        near = np.unique(np.concatenate([nbrs[ptr[v] : ptr[v + 1]] for v in missing]))
        near = near[(self._slot[near] < 0) & ~np.isin(near, missing)]
        return np.concatenate([missing, near[:spare]])

    def _add(self, vertex_ids: IndexArray) -> None:
        need = self._count + len(vertex_ids)
        m = self.mesh.n_vertices
        most_rows = max(ROW_STORE_LIMIT // (4 * m), 1)
        if need > most_rows:
            raise GMDSError(
                f"{self.mesh.name}: caching {need} distance rows of {m} vertices needs "
                f"{4 * need * m / 1024**2:,.0f} MiB, above the {ROW_STORE_LIMIT / 1024**2:,.0f} MiB limit; "
                "ask for fewer samples or points, or use a coarser mesh"
            )
        if need > len(self._store):
            grown = np.empty((min(max(need, 2 * len(self._store)), most_rows), m), np.float32)
            grown[: self._count] = self._store[: self._count]
            self._store = grown
        for start in range(0, len(vertex_ids), 256):
            batch = vertex_ids[start : start + 256]
            first = self._count
            self._store[first : first + len(batch)] = self._compute(batch)
            self._count = first + len(batch)  # before the slots: a reader never indexes past the store
            self._slot[batch] = np.arange(first, first + len(batch))
        self.rows_computed += len(vertex_ids)

    # ---------------------------------------------------------------- views
    def rows(self, vertex_ids: IndexArray) -> FloatArray:
        """Distances from each vertex to all vertices.

        Parameters
        ----------
        vertex_ids : (k,) int

        Returns
        -------
        (k, M) float
        """
        slots = self.slots(vertex_ids)  # before reading the store, which may grow
        return self.store[slots].astype(np.float64)

    def pairwise(self, vertex_ids: IndexArray) -> FloatArray:
        """Symmetrized distances between the given vertices.

        Parameters
        ----------
        vertex_ids : (k,) int

        Returns
        -------
        (k, k) float
            Symmetric, zero diagonal.
        """
        ids = np.asarray(vertex_ids, dtype=np.int64)
        slots = self.slots(ids)
        d = self.store[slots][:, ids].astype(np.float64)
        d = 0.5 * (d + d.T)
        np.fill_diagonal(d, 0.0)
        return d

    def row_blocks(self, vertex_ids: IndexArray, block: int = 256):
        """Distance rows of many vertices, block by block, without caching the new ones.

        Parameters
        ----------
        vertex_ids : (k,) int
        block : int
            Rows computed at a time (memory ``4 * block * M`` bytes).

        Yields
        ------
        start : int
            Position in ``vertex_ids`` of the block's first vertex.
        rows : (b, M) float32
        """
        ids = np.asarray(vertex_ids, dtype=np.int64)
        for start in range(0, len(ids), block):
            chunk = ids[start : start + block]
            if self.cached(chunk).all():
                yield start, self.store[self._slot[chunk]]
            else:
                yield start, np.asarray(self._compute(chunk), dtype=np.float32)

    def distance_to_set(self, vertex_set: IndexArray) -> FloatArray:
        """Distance from every vertex to the nearest vertex of a set.

        Parameters
        ----------
        vertex_set : (s,) int

        Returns
        -------
        (M,) float
        """
        vertex_set = np.unique(np.asarray(vertex_set, dtype=np.int64))
        nearest = np.full(self.mesh.n_vertices, np.inf)
        for start in range(0, len(vertex_set), 256):
            chunk = self._compute(vertex_set[start : start + 256])  # not cached: used once
            np.minimum(nearest, chunk.min(axis=0), out=nearest)
        return nearest

    def full_matrix(self) -> FloatArray:
        """All-pairs (M, M) distances, for small meshes only.

        Raises
        ------
        GMDSError
            When the matrix would take more than 2 GiB; use :meth:`rows` instead.
        """
        m = self.mesh.n_vertices
        if 4 * m * m > FULL_MATRIX_LIMIT:
            raise GMDSError(
                f"{self.mesh.name}: a full geodesic matrix of {m} vertices needs "
                f"{4 * m * m / 1024**3:.1f} GiB; ask for rows of the vertices you need instead"
            )
        return self.pairwise(np.arange(m))


def geodesic_matrix(mesh: TriMesh, vertex_ids: IndexArray | None = None, method: str = "fmm"):
    """One-off symmetric geodesic distance matrix between vertices.

    Parameters
    ----------
    mesh : TriMesh
    vertex_ids : (k,) int, optional
        Defaults to all vertices (small meshes only).
    method : {"heat", "fmm"}

    Returns
    -------
    (k, k) float
    """
    oracle = GeodesicOracle(mesh, method)
    if vertex_ids is None:
        return oracle.full_matrix()
    return oracle.pairwise(vertex_ids)
