"""Where the points start: the automatic coarse search and eq. (6) for new points."""

from __future__ import annotations

import numpy as np

from ..geodesics.interpolation import vertex_point_distances
from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray

__all__ = ["coarse_assignments", "distance_quantiles", "interpolate_points", "turn_disagreement"]

QUANTILES = np.linspace(0.05, 0.95, 10)


def distance_quantiles(rows: FloatArray, vertex_areas: FloatArray, scale: float) -> FloatArray:
    """Isometry-invariant descriptor: quantiles of the area-weighted geodesic distance distribution.

    Parameters
    ----------
    rows : (k, M) float
        Distances from k points to all vertices.
    vertex_areas : (M,) float
    scale : float
        Length that makes the descriptor unitless (square root of the area).

    Returns
    -------
    (k, len(QUANTILES)) float
    """
    order = np.argsort(rows, axis=1)
    cdf = np.cumsum(vertex_areas[order], axis=1)
    cdf /= cdf[:, -1:]
    out = np.empty((len(rows), len(QUANTILES)))
    for i in range(len(rows)):
        pos = np.searchsorted(cdf[i], QUANTILES)
        out[i] = rows[i, order[i, np.minimum(pos, rows.shape[1] - 1)]]
    return out / scale


def coarse_assignments(
    source_distances: FloatArray,
    candidate_distances: FloatArray,
    descriptor_cost: FloatArray,
    *,
    candidates_per_point: int = 12,
    beam: int = 4000,
    keep: int | None = 8,
    source_weights: FloatArray | None = None,
    turns: tuple[FloatArray, FloatArray] | None = None,
    turn_cost: float = 0.0,
) -> tuple[IndexArray, FloatArray]:
    """Assignments of k source points to target candidates with the least distortion.

    A beam search over the points in order: each partial assignment is extended
    by the ``candidates_per_point`` candidates whose descriptors are closest,
    scored by the squared distortion of all pairs so far, and the ``beam`` best
    partial assignments survive. With the default sizes this is exhaustive for
    the first three or four points and a very wide branch-and-bound afterwards.

    Parameters
    ----------
    source_distances : (k, k) float
        Geodesic distances between the source points.
    candidate_distances : (m, m) float
        Geodesic distances between the target candidates.
    descriptor_cost : (k, m) float
        Dissimilarity of each source point to each candidate (same units as
        squared distance residuals after weighting).
    candidates_per_point : int
    beam : int
    keep : int or None
        How many complete assignments to return (None: every one the beam kept).
    source_weights : (k, k) float, optional
        Pair weights (zero drops a pair).
    turns : ((k, k, k), (m, m, m)) float, optional
        Signed sines between the geodesic directions towards the points, seen at each source
        point, and towards the candidates, seen at each candidate
        (:func:`~gmds_core.solver.orientation.vertex_turns`): each new point then costs
        ``turn_cost`` times the share of its turning sense the extension reverses
        (:func:`turn_disagreement`), so assignments that keep the orientation come first.
    turn_cost : float

    Returns
    -------
    assignments : (keep, k) int
        Candidate index per source point, best first; all distinct within a row.
    costs : (keep,) float
    """
    k, m = descriptor_cost.shape
    w = np.ones((k, k)) if source_weights is None else source_weights
    options = np.argsort(descriptor_cost, axis=1)[:, : min(candidates_per_point, m)]
    partial = options[0][:, None]
    cost = descriptor_cost[0, options[0]]
    for i in range(1, k):
        cand = options[i]
        ext = np.repeat(partial, len(cand), axis=0)
        new = np.tile(cand, len(partial))
        c = np.repeat(cost, len(cand)) + descriptor_cost[i, new]
        residual = source_distances[i, :i][None, :] - candidate_distances[new[:, None], ext]
        c = c + np.sum(w[i, :i][None, :] * residual**2, axis=1)
        if turns is not None and i >= 2:
            c = c + turn_cost * turn_disagreement(turns[0][i, :i, :i], turns[1], new, ext)
        distinct = np.all(ext != new[:, None], axis=1)
        c = np.where(distinct, c, np.inf)
        order = np.argsort(c)[:beam]
        order = order[np.isfinite(c[order])]
        partial = np.concatenate([ext[order], new[order, None]], axis=1)
        cost = c[order]
    return partial[:keep], cost[:keep]


def turn_disagreement(source_sines: FloatArray, target_sines: FloatArray, new: IndexArray, ext: IndexArray) -> FloatArray:
    """Share of the turning sense at a new point that each extension of a partial assignment reverses.

    Parameters
    ----------
    source_sines : (i, i) float
        ``[j, l]``: signed sine from the geodesic direction towards earlier point j to that
        towards l, at the new point (:func:`~gmds_core.solver.orientation.vertex_turns`).
    target_sines : (m, m, m) float
        The same at candidate c between candidates a and b, ``[c, a, b]``.
    new : (n,) int
        The new point's candidate in each extension.
    ext : (n, i) int
        The earlier points' candidates in each extension.

    Returns
    -------
    (n,) float
        In [0, 1]: the reversed pairs' share of the summed ``|sine|`` (near-collinear pairs barely count).
    """
    j, l = np.triu_indices(len(source_sines), 1)
    sines = source_sines[j, l]
    reversed_ = target_sines[new[:, None], ext[:, j], ext[:, l]] * sines[None, :] < 0
    return (reversed_ * np.abs(sines)).sum(axis=1) / max(float(np.abs(sines).sum()), 1e-300)


def interpolate_points(
    target_oracle: GeodesicOracle,
    embedded: SurfacePoints,
    source_to_embedded: FloatArray,
    *,
    neighbours: int = 10,
    candidate_vertices: IndexArray | None = None,
    chunk: int = 64,
) -> SurfacePoints:
    """Eq. (6): start each new point where its distances to the embedded points fit best.

    Parameters
    ----------
    target_oracle : GeodesicOracle
    embedded : SurfacePoints
        The n points already embedded on the target.
    source_to_embedded : (k, n) float
        Source geodesic distances from each new sample to the embedded samples.
    neighbours : int
        Size of the neighbourhood N(s_i): the nearest embedded samples on the source.
    candidate_vertices : (c,) int, optional
        Target vertices searched; all of them when omitted.
    chunk : int
        New points handled per vectorized block.

    Returns
    -------
    SurfacePoints
        k points, each on a target vertex.
    """
    k, n = source_to_embedded.shape
    nn = min(neighbours, n)
    nbrs = np.argsort(source_to_embedded, axis=1)[:, :nn]
    # distances from the embedded points that are some new point's neighbours only: one new point
    # at a time (a region put back point by point) needs 10 of a level's 200
    used, where = np.unique(nbrs, return_inverse=True)
    d_q = vertex_point_distances(target_oracle, embedded.subset(used), candidate_vertices)  # (u, c)
    source_to_embedded, nbrs = source_to_embedded[:, used], where.reshape(nbrs.shape)
    best = np.empty(k, dtype=np.int64)
    for start in range(0, k, chunk):
        sl = slice(start, start + chunk)
        idx = nbrs[sl]
        ds = np.take_along_axis(source_to_embedded[sl], idx, axis=1)  # (b, nn)
        cost = np.sum((d_q[idx] - ds[:, :, None]) ** 2, axis=1)  # (b, c)
        best[sl] = np.argmin(cost, axis=1)
    vertices = best if candidate_vertices is None else np.asarray(candidate_vertices)[best]
    return SurfacePoints.from_vertices(target_oracle.mesh, vertices)
