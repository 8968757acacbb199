"""The automatic coarse hypotheses: target candidates for the coarse source points.

A beam search (:func:`~gmds_core.solver.initialization.coarse_assignments`) fits the coarse
points' geodesic distances to those between target candidates (farthest points: the
extremities first), guided by a descriptor of each point; every hypothesis comes with its
image under the source's symmetry, and for a source with parts missing under the target's.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..geodesics.oracle import GeodesicOracle
from ..mesh import TriMesh
from ..spectral.signatures import signature_modes, wave_kernel_signature
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray
from .initialization import coarse_assignments, distance_quantiles
from .options import GMDSOptions
from .orientation import vertex_turns

__all__ = ["automatic_starts", "candidate_symmetry"]


def automatic_starts(source_oracle: GeodesicOracle, target_oracle: GeodesicOracle, candidates: IndexArray,
                     coarse_ids: IndexArray, d_coarse: FloatArray, w_coarse: FloatArray, options: GMDSOptions,
                     partial: bool = False, source_share: float = 1.0):
    """Coarse target positions from a descriptor-guided search over target extremities.

    Parameters
    ----------
    source_oracle, target_oracle : GeodesicOracle
    candidates : (m,) int
        Target vertices the coarse points may go to, farthest points first.
    coarse_ids : (k,) int
        The coarse source points.
    d_coarse, w_coarse : (k, k) float
        Their geodesic distances (source units) and pair weights.
    options : GMDSOptions
        ``hypotheses`` of them are made.
    partial : bool
        The source has parts missing (:attr:`~gmds_core.solver.problem.GMDSProblem.partial_source`).
    source_share : float
        Share of the whole source's area the source has (1 unless a part is missing): lengths
        are compared at the whole source's size.

    Yields
    ------
    SurfacePoints
        (k,) target images of the coarse points, one hypothesis each.

    Notes
    -----
    The search weighs the turning sense and its hypotheses are of distinct layouts
    (:func:`distinct_layouts`). A source with parts missing gets the hypotheses of the search's
    best assignments without either first, then :data:`PARTIAL_EXTRA` of those. Either set alone
    loses right maps the other has: on the 60 faust_r cuts of docs/partial_scans_gmds_only.md
    the first set alone gave a mean direct error of 0.090, both 0.083 (right now: 006 -> 032
    without the legs below the knees 0.685 -> 0.044, 028 -> 038 from mid-thigh 0.459 -> 0.043,
    002 -> 007 without the head 0.607 -> 0.032; turned now: 040 -> 047 without a hand 0.099 ->
    0.477, 010 -> 070 below the knees 0.026 -> 0.478, 016 -> 066 from mid-thigh 0.042 -> 0.406).
    """
    source, target = source_oracle.mesh, target_oracle.mesh
    d_candidates = target_oracle.pairwise(candidates)
    scale_s, scale_t = np.sqrt(source.area / source_share), np.sqrt(target.area)
    desc_s = distance_quantiles(source_oracle.rows(coarse_ids), source.vertex_areas, scale_s)
    desc_t = distance_quantiles(target_oracle.rows(candidates), target.vertex_areas, scale_t)
    k = len(coarse_ids)
    # squared descriptor gap, in the same squared-length units as the pair residuals
    d_scaled = d_candidates * (scale_s / scale_t)
    descriptor_cost = k * scale_s**2 * np.mean((desc_s[:, None, :] - desc_t[None, :, :]) ** 2, axis=2)
    weight = signature_weight(source_share) if partial else 0.0
    if weight > 0:
        signature = _signature_cost(source, target, coarse_ids, candidates, float(np.median(descriptor_cost)))
        descriptor_cost = (1.0 - weight) * descriptor_cost + weight * signature
    # the turning sense weighs in: without it the best assignments of faust_r 031 -> 041 all put
    # the navel on the lower back with the hands and feet right (a mirror image the probing
    # rejects), and their left/right images turned the body front onto back
    turns = (vertex_turns(source, coarse_ids, source_oracle.rows(coarse_ids)),
             vertex_turns(target, candidates, target_oracle.rows(candidates)))
    assignments, _ = coarse_assignments(d_coarse, d_scaled, descriptor_cost, source_weights=w_coarse, keep=None,
                                        turns=turns, turn_cost=TURN_COST * k * scale_s**2)
    sense_kept = distinct_layouts(assignments, d_scaled, LAYOUT_REACH * scale_s, options.hypotheses, LAYOUT_VARIANTS)
    # the coarse points' best self-map other than the identity (on a body: left and right swapped);
    # each hypothesis comes with its image under it, so both turning senses are always tried
    # (on faust_r 054 -> 056 all 16 hypotheses of the search were mirror images)
    self_maps, _ = coarse_assignments(
        d_coarse, d_coarse, k * scale_s**2 * np.mean((desc_s[:, None, :] - desc_s[None, :, :]) ** 2, axis=2),
        source_weights=w_coarse, keep=2,
    )
    swap = next((a for a in self_maps if np.any(a != np.arange(k))), None)
    # with a part of the source missing (a hand cut off) its self-map is no longer its symmetry,
    # the whole target's still is: each hypothesis also comes with its images' mirror images
    # (faust_r 002 -> 007 without a hand: all 16 hypotheses were turned front onto back without)
    mirror = candidate_symmetry(d_scaled, desc_t, scale_s) if partial else None
    chosen: list[np.ndarray] = []

    def add_all(assignments: IndexArray, count: int) -> None:
        """Each assignment's candidates and their images, until ``count`` hypotheses are chosen; one that
        differs from a chosen one in one point only is left out (the optimization sorts it out)."""
        for a in assignments:
            for verts in [candidates[a]] + ([] if swap is None else [candidates[a][swap]]) \
                    + ([] if mirror is None else [candidates[mirror[a]]]):
                if len(chosen) < count and not any(np.sum(c != verts) < 2 for c in chosen):
                    chosen.append(verts)
            if len(chosen) == count:
                return

    if partial:
        plain, _ = coarse_assignments(d_coarse, d_scaled, descriptor_cost, source_weights=w_coarse,
                                      keep=max(4 * options.hypotheses, 8))
        add_all(plain, options.hypotheses)
    add_all(sense_kept, len(chosen) + (PARTIAL_EXTRA if partial else options.hypotheses))
    for verts in chosen:
        yield SurfacePoints.from_vertices(target, verts)


#: hypotheses of the sense-keeping search added to a source with parts missing
PARTIAL_EXTRA = 8
#: a coarse point's cost for reversing the whole turning sense, in k squared sqrt(area)s (the best
#: assignments of faust_r cost 0.013-0.03 of it)
TURN_COST = 0.01
#: assignments of distinct layouts have a point this share of sqrt(area) apart (the coarse
#: candidates are about 0.09 apart; a navel and the lower back 0.25-0.35)
LAYOUT_REACH = 0.2
#: assignments kept of each layout (faust_r 006 -> 032, its hands side by side, the best of the right
#: layout with a hand on the neighbouring candidate: 0.093 with one of each layout, 0.027 with two)
LAYOUT_VARIANTS = 2


def distinct_layouts(assignments: IndexArray, d_candidates: FloatArray, reach: float, count: int,
                     variants: int = 1) -> IndexArray:
    """The best assignments of distinct layouts: a layout's first assignment has a point ``reach``
    away from its place in every better one.

    The search's best assignments are mostly one layout with a point or two moved to a neighbouring
    candidate: the hypotheses from the 8 best of faust_r 016 -> 020 were all the body turned front
    onto back or reflected, and the match 0.566; from distinct layouts, 0.027.

    Parameters
    ----------
    assignments : (n, k) int
        Candidate index of each coarse point, best first.
    d_candidates : (m, m) float
        Distances between the candidates.
    reach : float
    count : int
        Most assignments returned.
    variants : int
        Most assignments of one layout; each differs from every one before it in two points or more.

    Returns
    -------
    (c, k) int
        c <= count rows of ``assignments``, in their order.
    """
    chosen: list[IndexArray] = []
    layouts: list[int] = []  # of each chosen assignment
    for a in assignments:
        same = [layouts[i] for i, b in enumerate(chosen) if np.max(d_candidates[a, b]) <= reach]
        if not same:
            layouts.append(max(layouts, default=-1) + 1)
        elif layouts.count(same[0]) < variants and np.all([np.sum(a != b) >= 2 for b in chosen]):
            layouts.append(same[0])
        else:
            continue
        chosen.append(a)
        if len(chosen) == count:
            break
    return np.array(chosen, dtype=np.int64).reshape(len(chosen), assignments.shape[1])


def candidate_symmetry(d_candidates: np.ndarray, descriptors: np.ndarray, scale: float,
                       landmarks: int = 6) -> np.ndarray:
    """Each target candidate's image under the target's best self-map that is not near the identity.

    The self-map is the best permutation of the first ``landmarks`` candidates (farthest points:
    the extremities) that moves at least half of them, over every permutation; each candidate
    then goes to the candidate whose distances to the landmarks' images fit its own distances
    to the landmarks. On 8 faust_r targets the image is 0.04-0.08 sqrt(area) from the true
    mirror point (the candidates are about 0.09 apart). A search over more landmarks found only
    the identity with neighbours swapped: a posed body's farthest points beyond its extremities
    are not in mirror pairs.

    Parameters
    ----------
    d_candidates : (m, m) float
        Geodesic distances between the candidates, farthest points first.
    descriptors : (m, q) float
        Their :func:`distance_quantiles`.
    scale : float
        Length of the descriptor cost's units (as in the coarse search).

    Returns
    -------
    (m,) int
        Candidate index of each candidate's mirror image.
    """
    k = min(landmarks, len(d_candidates))
    perms = np.array(list(itertools.permutations(range(k))))
    perms = perms[np.sum(perms != np.arange(k), axis=1) >= (k + 1) // 2]
    near = d_candidates[:k, :k]
    gap = np.mean((descriptors[:k, None, :] - descriptors[None, :k, :]) ** 2, axis=2)
    distortion = np.sum((near[None] - near[perms[:, :, None], perms[:, None, :]]) ** 2, axis=(1, 2)) / 2
    cost = distortion + k * scale**2 * gap[np.arange(k), perms].sum(axis=1)
    swap = perms[np.argmin(cost)]
    misfit = d_candidates[:, None, :k] - d_candidates[None, :, swap]  # (v, u, j): d(v, l_j) - d(u, l_swap(j))
    return np.argmin(np.sum(misfit**2, axis=2), axis=1)


#: the least share of the whole source a source with parts missing is taken to be (cuts of up to a third are expected)
MIN_SOURCE_SHARE = 0.5


def signature_weight(source_share: float) -> float:
    """Weight of the signature gap in the coarse descriptor of a source with ``source_share`` of its area.

    The distance quantiles lose the distances to the missing part, as much as is missing; so the
    signature weighs from nothing for a whole source to everything at :data:`MIN_SOURCE_SHARE`.
    """
    return float(np.clip((1.0 - source_share) / (1.0 - MIN_SOURCE_SHARE), 0.0, 1.0))


def _signature_cost(source: TriMesh, target: TriMesh, coarse_ids: IndexArray, candidates: IndexArray,
                    unit: float) -> FloatArray:
    """(k, m) float: the wave kernel signature gap of each coarse point and candidate, of median ``unit``.

    A part of the descriptor of a source with parts missing (:func:`signature_weight`): the
    distance quantiles count distances to the whole surface, which a large missing part shortens
    (a head's to legs cut below the knees), while the signature is local; but it is the head's
    signature that tells a body's front from its back. On faust_r without the lower legs the
    candidate nearest the true image of the head and the hands ranked 1st, 0th and 5th of 100 by
    the signature, 20th, 8th and 22nd by the quantiles; without the head, 002 -> 007 was turned
    front onto back by the signature alone (0.607), right by the quantiles or half each (0.034,
    0.032); without a hand, 062 -> 066 (a target cut, matched the other way round) was turned
    by half each and right by the quantiles.
    """
    modes = signature_modes(source, target)
    gap = np.mean((wave_kernel_signature(source, modes)[coarse_ids][:, None, :]
                   - wave_kernel_signature(target, modes)[candidates][None, :, :]) ** 2, axis=2)
    return gap * (unit / max(float(np.median(gap)), 1e-300))
