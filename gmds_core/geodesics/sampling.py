"""Geodesic farthest point sampling and the nested multiresolution hierarchy (Section 3.3)."""

from __future__ import annotations

import numpy as np

from ..typed import IndexArray
from .oracle import GeodesicOracle

__all__ = ["farthest_point_sampling", "level_sizes"]


def farthest_point_sampling(
    oracle: GeodesicOracle,
    n: int,
    *,
    first: IndexArray | None = None,
    allowed: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
) -> IndexArray:
    """Greedy geodesic farthest point sampling.

    Parameters
    ----------
    oracle : GeodesicOracle
        Distances of the mesh to sample; each chosen vertex's row is cached.
    n : int
        Number of samples.
    first : (k,) int, optional
        Vertices that start the sequence (seeds). Without them the first sample is
        the vertex farthest from a random vertex drawn with ``rng``, so it lies at an
        extremity of the shape.
    allowed : (M,) bool, optional
        Vertices that may be chosen (for example outside a mask).
    rng : numpy.random.Generator, optional
        Source of the random start; ``default_rng(0)`` when omitted.

    Returns
    -------
    (n,) int
        The sequence ``s_1, s_2, ...``: every prefix is a farthest point sample, so the
        first ``N_r`` entries form level r of the hierarchy ``S_1 in S_2 in ... in S_R``.
    """
    m = oracle.mesh.n_vertices
    allowed = np.ones(m, dtype=bool) if allowed is None else np.asarray(allowed, dtype=bool)
    n_allowed = int(allowed.sum())
    if n > n_allowed:
        raise ValueError(f"cannot take {n} samples from {n_allowed} vertices")
    rng = np.random.default_rng(0) if rng is None else rng
    chosen = [] if first is None else [int(v) for v in np.asarray(first).ravel()]
    if not chosen:
        start = int(rng.choice(np.flatnonzero(allowed)))
        d = np.where(allowed, oracle.rows([start])[0], -np.inf)
        chosen = [int(np.argmax(d))]
    nearest = np.min(oracle.rows(chosen), axis=0)
    nearest[~allowed] = -np.inf
    nearest[chosen] = -np.inf
    while len(chosen) < n:
        v = int(np.argmax(nearest))
        chosen.append(v)
        nearest = np.minimum(nearest, oracle.rows([v])[0])
        nearest[v] = -np.inf
    return np.asarray(chosen[:n], dtype=np.int64)


def level_sizes(n_samples: int, levels: int, coarsest: int) -> list[int]:
    """Point counts of a geometric multiresolution hierarchy.

    Parameters
    ----------
    n_samples : int
        Points at the finest level.
    levels : int
        Number of levels R.
    coarsest : int
        Points at the coarsest level.

    Returns
    -------
    list of int
        Strictly increasing counts ending with ``n_samples`` (fewer than R entries
        when the levels would repeat a size).
    """
    coarsest = min(coarsest, n_samples)
    if levels <= 1 or coarsest >= n_samples:
        return [n_samples]
    ratios = np.linspace(0.0, 1.0, levels)
    sizes = np.round(coarsest * (n_samples / coarsest) ** ratios).astype(int)
    out: list[int] = []
    for s in sizes:
        if not out or s > out[-1]:
            out.append(int(s))
    out[-1] = n_samples
    return out
