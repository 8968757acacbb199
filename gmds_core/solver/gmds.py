"""Generalized MDS: embed a farthest-point sample of the source into the target surface.

``iter_match`` is the solver as a generator (each yield a progress report and a cancel
point, the return value the :class:`Correspondence`); ``match`` runs it to the end.
"""

from __future__ import annotations

import os
from collections.abc import Generator
from dataclasses import replace

import numpy as np
from threadpoolctl import threadpool_limits

from ..background import BackgroundRun, run_in_background
from ..errors import GMDSError
from ..generators import drain, relay
from ..geodesics.oracle import GeodesicOracle
from ..geodesics.sampling import farthest_point_sampling, level_sizes
from ..mesh import TriMesh
from ..spectral.laplacian import commute_time_embedding, prefetch_eigenpairs
from ..spectral.refine import RefineOptions, iter_refine, vertex_images
from ..spectral.signatures import signature_modes
from ..surface_points import SurfacePoints
from ..typed import BoolArray, IndexArray
from .coarse_starts import MIN_SOURCE_SHARE, automatic_starts
from .correspondence import Correspondence, LevelRecord
from .decimated import iter_on_decimated_copies, needs_decimation
from .dense_map import dense_map
from .embedding_stress import embedding_distances
from .initialization import interpolate_points
from .levels import LevelSolver
from .options import GMDSOptions
from .orientation import orientation_agreement
from .partial import away_from_cuts, boundary_weights, coarse_away_from_cuts, consistency_weights, covered_share, crop
from .partial_target import iter_onto_partial_target
from .problem import GMDSProblem, IterationReport
from .quality import ADVICE, DOUBTFUL_ORIENTATION, SEED_SLACK, assess_match
from .second_start import MapScore, better_layout, better_map, iter_signature_map, preference_keys, score_map
from .signature_check import SignatureCheck

__all__ = ["GMDSOptions", "GMDSProblem", "IterationReport", "iter_match", "match"]

def _reusable(oracle: GeodesicOracle | None, mesh: TriMesh, method: str) -> GeodesicOracle:
    if oracle is not None and oracle.mesh is mesh and oracle.method == method:
        return oracle
    return GeodesicOracle(mesh, method)


def _source_setup(problem: GMDSProblem, options: GMDSOptions, rng, full: GeodesicOracle):
    """Samples on the (cropped) source, their distances and the pair weights.

    The samples are those of the automatic match, seeds or not: seeds choose between starts.
    """
    n = options.n_samples
    source = problem.source
    if problem.source_mask is None:
        if n > source.n_vertices:
            raise GMDSError(f"{n} samples asked but {source.name} has only {source.n_vertices} vertices")
        samples = farthest_point_sampling(full, n, rng=rng)
        if problem.partial_source:
            samples = coarse_away_from_cuts(full, samples, min(options.coarse_points, n))
        return full, samples, full.pairwise(samples), np.ones((n, n))
    cropped, ids = crop(source, problem.source_mask)
    if n > cropped.n_vertices:
        raise GMDSError(f"{n} samples asked but only {cropped.n_vertices} source vertices are outside the mask")
    local = GeodesicOracle(cropped, options.geodesics)
    to_local = -np.ones(source.n_vertices, dtype=np.int64)
    to_local[ids] = np.arange(len(ids))
    if problem.seed_source is not None and np.any(to_local[problem.seed_source] < 0):
        raise GMDSError("a seed lies on a piece the mask cuts off: move it to the main part")
    local_samples = farthest_point_sampling(local, n, rng=rng)
    samples = ids[local_samples]
    d_cropped = local.pairwise(local_samples)
    if options.mask_criterion == "full":
        d_full = full.pairwise(samples)
        tol = 0.03 * d_full + 2.0 * source.mean_edge_length
        weights = consistency_weights(d_full, d_cropped, tol)
    else:
        touching = np.unique(source.faces[problem.source_mask[source.faces].any(axis=1)])
        rim = to_local[touching]
        weights = boundary_weights(local, local_samples, rim[rim >= 0])
    return full, samples, d_cropped, weights


def iter_match(
    problem: GMDSProblem,
    options: GMDSOptions | None = None,
    *,
    source_oracle: GeodesicOracle | None = None,
    target_oracle: GeodesicOracle | None = None,
) -> Generator[IterationReport, None, Correspondence]:
    """Run GMDS, yielding a report after every iteration.

    Parameters
    ----------
    problem : GMDSProblem
    options : GMDSOptions, optional
    source_oracle, target_oracle : GeodesicOracle, optional
        Reuse cached rows between runs on the same meshes (ignored when built for
        another mesh or geodesic method).

    Yields
    ------
    IterationReport
        Progress; stopping the iteration (``close()``) cancels the match.

    Returns
    -------
    Correspondence
        With ``unmatched`` set when the target has parts missing (more boundary loops than the
        source, and no source mask): then the target is matched into the source and the map
        turned round.

    Notes
    -----
    While the solver runs, BLAS keeps one thread: the fast marching has its own two, and
    OpenBLAS threads spinning after each small matrix product slowed it by 1.5 s of a
    12 s horse match on two cores (the Laplacian eigen-solve, one large
    computation before any fast marching, takes every core).
    """
    options = options or GMDSOptions()
    with threadpool_limits(limits=1, user_api="blas"):
        if problem.partial_target and problem.source_mask is None:
            # matched the other way round (:mod:`~gmds_core.solver.partial_target`): the oracles swap too
            return (yield from iter_onto_partial_target(
                problem, options, lambda p, o: _sized(p, o, target_oracle, source_oracle)))
        return (yield from _sized(problem, options, source_oracle, target_oracle))


def _sized(problem, options, source_oracle, target_oracle):
    """The match, on decimated copies when the meshes are large."""
    if needs_decimation(problem, options):
        # the copies' map keeps its images inside triangles: the full target is finer than the copy
        return (yield from iter_on_decimated_copies(problem, options,
                                                    lambda p, o: _at_its_size(p, o, None, None, on_vertices=False)))
    return (yield from _at_its_size(problem, options, source_oracle, target_oracle))


#: a partial source is matched again while its map covers a share of the target this far from the one assumed
SHARE_TOLERANCE = 0.03
#: times at most (each match stretches the source less than the one before)
MAX_RESIZES = 2


def _at_its_size(problem, options, source_oracle, target_oracle, on_vertices: bool = True):
    """The match; a source with parts missing matched again at the share of the target its map covers.

    Its area overstates how much of the target it is (:func:`~gmds_core.solver.partial.covered_share`):
    faust_r with the legs cut below the knees, 10 pairs with the signatures in the coarse search,
    6 right at the area's size, 8 at the true share (docs/accuracy.md). ``on_vertices``: the kept map
    of every vertex on the target's vertices (:func:`~gmds_core.spectral.refine.vertex_images`).
    """
    source_oracle = _reusable(source_oracle, problem.source, options.geodesics)
    target_oracle = _reusable(target_oracle, problem.target, options.geodesics)
    share, reused = 1.0, {}  # what does not depend on the size, kept between the matches
    try:
        corr = yield from _solve(problem, options, source_oracle, target_oracle, share, reused, on_vertices)
        if not problem.partial_source or problem.source_mask is not None:
            return corr
        for _ in range(MAX_RESIZES):
            images = corr.dense if corr.dense is not None else dense_map(
                source_oracle.rows(corr.source_vertices) * _size_ratio(problem, share),
                target_oracle, corr.target_points, neighbours=options.neighbours)
            covered = max(covered_share(problem.target, images), MIN_SOURCE_SHARE)
            if abs(covered - share) < SHARE_TOLERANCE:
                break
            share = covered
            yield IterationReport("initialization", message=f"the source covers {share:.0%} of the target: "
                                  "matched again at that size")
            corr = yield from _solve(problem, options, source_oracle, target_oracle, share, reused, on_vertices)
        return (yield from _refined_as_a_part(problem, options, source_oracle, target_oracle, share, corr,
                                              on_vertices))
    finally:  # a cancelled match stops the work it left in the background
        if isinstance(reused.get("signature_map"), BackgroundRun):
            reused["signature_map"].cancel()


def _refined_as_a_part(problem: GMDSProblem, options: GMDSOptions, source_oracle: GeodesicOracle,
                       target_oracle: GeodesicOracle, source_share: float, corr: Correspondence, on_vertices: bool):
    """The kept map of a source with parts missing refined again, as a part of the target.

    From eq. (6) of the kept samples (matched at ``source_share``), with functional maps reaching
    1 / share into the target's basis, the share the kept map covers
    (:func:`~gmds_core.spectral.refine.iter_refine`'s ``source_share``). Only the kept map: the
    layouts and sizes are chosen on the square maps' refinements, as before, because maps reaching
    further refined turned layouts as much as right ones (faust_r 020 -> 024 without the legs
    below the knees: the right map's score 0.0606 against the turned one's 0.0586).
    """
    if corr.dense is None or not options.refine:
        return corr
    share = max(covered_share(problem.target, corr.dense), MIN_SOURCE_SHARE)
    start = dense_map(source_oracle.rows(corr.source_vertices) * _size_ratio(problem, source_share), target_oracle,
                      corr.target_points, neighbours=options.neighbours)
    n = problem.source.n_vertices
    refined = yield from relay(iter_refine(problem.source, problem.target, start, source_share=share),
                               lambda step: IterationReport(
                                   "refine", len(corr.levels), len(corr.levels), step.modes, n_points=n,
                                   message=f"refining the map as {share:.0%} of the target: "
                                           f"{step.modes} of {step.last_modes} modes, {step.changed} vertices moved"))
    return replace(corr, dense=vertex_images(problem.source, problem.target, refined) if on_vertices else refined)


def _size_ratio(problem: GMDSProblem, source_share: float) -> float:
    """Source lengths in target units (a child matches an adult, millimetres match metres): the
    square root of the target's area, ``source_share`` of it for a source with parts missing,
    over the source's."""
    return float(np.sqrt(problem.target.area * source_share / problem.source.area))


def _solve(problem, options, source_oracle, target_oracle, source_share: float, reused: dict, on_vertices: bool):
    """The body of :func:`iter_match`; ``source_share``: the share of the whole source's area the source has.

    ``reused``: the signatures' map, stored there by the first match of a source and taken by the next
    (it does not depend on the source's size).
    """
    rng = np.random.default_rng(options.seed)
    target = problem.target
    partial = problem.partial_source
    yield IterationReport("geodesics", message=f"preparing geodesics on {problem.source.name}")
    source_oracle = _reusable(source_oracle, problem.source, options.geodesics)
    source_oracle, samples, d_raw, weights = _source_setup(problem, options, rng, source_oracle)
    size_ratio = _size_ratio(problem, source_share)
    d_source = d_raw * size_ratio
    yield IterationReport("sampling", n_points=len(samples), message=f"{len(samples)} source samples")
    target_oracle = _reusable(target_oracle, target, options.geodesics)

    seeded = problem.seed_source is not None
    coarse = min(options.coarse_points, len(samples))
    sizes = level_sizes(len(samples), options.levels, coarse)
    if sizes[0] > coarse:  # levels=1: the start still fixes only the coarse points, then eq. (6) adds the rest
        sizes = [coarse] + sizes
    n_levels = len(sizes)
    source_rows = source_oracle.rows(samples)  # (N, M_s), cached already by sampling, in source units
    # one eigen-solve per mesh for all that use the Laplacian modes: smaller counts are its leading part
    commute_time = problem.source_mask is None and options.uses_commute_time
    counts = [options.commute_modes + 1] if commute_time else []
    counts += [signature_modes(problem.source, target)] if options.signature_probe > 0 else []
    counts += [RefineOptions().last_modes] if options.dense and options.refine else []
    if counts:
        yield IterationReport("geodesics", message="Laplacian modes of both meshes")
        # the eigen-solver's orthogonalizations are large matrix products: every core helps
        # (1.19 s -> 0.83 s for 150 modes of two faust_r meshes on two cores)
        with threadpool_limits(limits=os.cpu_count() or 1, user_api="blas"):
            for mesh in (problem.source, target):
                prefetch_eigenpairs(mesh, counts)
    signatures = options.signature_probe > 0 and \
        min(problem.source.n_vertices, target.n_vertices) > SignatureCheck.MIN_VERTICES
    rival = options.dense and options.refine and problem.source_mask is None
    if signatures and options.second_start and rival and "signature_map" not in reused:
        # the rival of GMDS's finished map (below): nothing needs it before, so it is computed beside the levels
        yield IterationReport("initialization", message="a map from the signatures alone, in the background")
        reused["signature_map"] = run_in_background(iter_signature_map(problem.source, target))
    commute = None
    if commute_time:
        yield IterationReport("geodesics", message="commute-time distances of the samples")
        source_coordinates = commute_time_embedding(problem.source, options.commute_modes)[samples]
        target_coordinates = commute_time_embedding(target, options.commute_modes)
        commute = (target_coordinates, embedding_distances(source_coordinates), source_coordinates)

    # -- coarsest level: the best of several hypotheses (automatic ones, and one from the seeds)
    candidates = farthest_point_sampling(target_oracle, min(options.target_candidates, target.n_vertices), rng=rng)
    levels = LevelSolver(problem, options, target_oracle, samples, d_source, weights, sizes, coarse, commute, candidates,
                         source_rows)
    starts = list(
        automatic_starts(source_oracle, target_oracle, candidates, samples[:coarse], d_raw[:coarse, :coarse],
                         weights[:coarse, :coarse], options, partial, source_share)
    )
    check = signature_map = None
    if signatures:
        yield IterationReport("initialization", 1, n_levels, message="wave kernel signatures of both meshes")
        # probed where the map is asked for: outside the mask
        kept = np.flatnonzero(~problem.source_mask) if problem.source_mask is not None \
            else np.arange(problem.source.n_vertices)
        if partial:  # a cut changes the signatures near it
            away = np.flatnonzero(away_from_cuts(source_oracle))
            kept = away if len(away) >= options.signature_probe else kept
        check = SignatureCheck(problem.source, target,
                               rng.choice(kept, min(options.signature_probe, len(kept)), replace=False))
    if check is not None and options.second_start and (rival or problem.source_mask is not None):
        # the signatures' own map (:mod:`~gmds_core.solver.second_start`): without a mask, the rival of
        # the finished map; with one (where it cannot be a rival: it would pull the masked
        # vertices), one more coarse start. As a start on faust_r it displaced right GMDS
        # hypotheses (006 -> 032: 0.026 -> 0.168; 40 pairs: mean 0.0206 -> 0.0228); on the faces
        # with a 1.5 cm lip band it was the only right start (0.19 -> 0.008)
        if "signature_map" not in reused:
            yield IterationReport("initialization", 1, n_levels, message="a map from the signatures alone")
            reused["signature_map"] = yield from levels.refining(iter_signature_map(problem.source, target),
                                                                 "the signatures' map", "initialization", 1)
        signature_map = reused["signature_map"]
        if problem.source_mask is not None:
            starts.append(signature_map.subset(samples[:coarse]))
    if seeded:
        # one more start built from the seeds: eq. (6) places the coarse points against them
        seed_rows = source_oracle.rows(problem.seed_source) * size_ratio  # (k, M_s)
        starts.append(interpolate_points(target_oracle, SurfacePoints.from_vertices(target, problem.seed_target),
                                         seed_rows[:, samples[:coarse]].T, neighbours=options.neighbours))
    yield IterationReport("initialization", 1, n_levels, n_points=coarse,
                          message=f"{len(starts)} coarse hypotheses" + (" (the last from the seeds)" if seeded else ""))
    trials, offsets, agreements, scores = [], [], [], []
    for index, start in enumerate(starts, 1):
        trial = yield from levels.probe(start, (index, len(starts)))
        last = trial[-1]
        n = len(last.source_vertices)
        if check is None:
            agreement, score = orientation_agreement(
                problem.source, last.source_vertices, source_rows[:n], target_oracle, last.final,
            ), last.distortion
        else:
            score, agreement = check.gap(source_rows[:n] * size_ratio, target_oracle, last.final)
        offsets.append(levels.seed_offset(dense_map(source_rows[:n, problem.seed_source] * size_ratio, target_oracle,
                                             last.final)) if seeded else 0.0)
        trials.append(trial)
        agreements.append(agreement)
        scores.append(score)
    # the seeds first: hypotheses that put them where the user said, give or take a click's
    # slack; among those an automatic one before the seeds' own start (exact seeds then give
    # the automatic map whenever it agrees with them); then the orientation, then the score
    keys = preference_keys(offsets, agreements, scores, SEED_SLACK, prefer_orientation=options.prefer_orientation,
                           held_back=[seeded and index == len(starts) - 1 for index in range(len(starts))])
    ranked = sorted(zip(keys, trials), key=lambda item: item[0])
    ranked = [item for item in ranked if not item[0][0]]  # retries only among maps that keep the seeds
    records = list(ranked[0][1])

    def finish(records: list[LevelRecord], solver: LevelSolver = levels):
        """The levels after the probed ones; returns the records and the final orientation agreement."""
        records = yield from solver.finish(records)
        return records, orientation_agreement(problem.source, samples, source_rows, target_oracle, records[-1].final)

    records, orientation = yield from finish(records)
    # the probed ranking misled once, it may again: finished layouts compared (:func:`_best_of_layouts`)
    turned_over = options.prefer_orientation and orientation < DOUBTFUL_ORIENTATION
    # turned over at the end though not at 20 points: the next hypotheses finished, the best-oriented kept
    for _, other in ranked[1 : 1 + options.retries] if options.prefer_orientation else ():
        if orientation >= DOUBTFUL_ORIENTATION:
            break
        yield IterationReport("repair", len(other), n_levels, n_points=len(other[-1].source_vertices),
                              message=f"the map turns the surface over (orientation agreement {orientation:+.2f}): "
                                      "finishing the next hypothesis")
        retried, agreement = yield from finish(list(other))
        if agreement > orientation:
            records, orientation = retried, agreement

    def dense_of(final: LevelRecord):
        """The map of every source vertex from the final samples, refined."""
        dense = dense_map(source_rows * size_ratio, target_oracle, final.final, neighbours=options.neighbours)
        if not options.refine:
            return dense
        return (yield from levels.refining(iter_refine(problem.source, target, dense, source_mask=problem.source_mask),
                                           "refining the dense map"))

    dense, runner_up = None, float("inf")
    if options.dense:
        yield IterationReport("dense", n_levels, n_levels, message="mapping every source vertex")
        dense = yield from dense_of(records[-1])
        if (partial or turned_over) and options.refine and check is not None:
            why = "a source with parts missing" if partial else "the first map turned the surface over"
            records, orientation, dense, runner_up = yield from _best_of_layouts(
                levels, check, ranked, finish, dense_of, (records, orientation, dense), why)
    final = records[-1]
    if dense is not None and rival and signature_map is not None:
        if isinstance(signature_map, BackgroundRun):
            signature_map = yield from signature_map.result(IterationReport(
                "refine", n_levels, n_levels, message="waiting for the signatures' map"))
        gmds_dense = dense
        dense, records, orientation = yield from _second_start(levels, check, source_rows, dense_of, dense,
                                                                records, orientation, signature_map)
        final = records[-1]
        if dense is not gmds_dense:
            runner_up = float("inf")  # the layouts compared are not the map kept
    if options.refine and dense is not None and on_vertices:
        dense = vertex_images(problem.source, target, dense, problem.source_mask)  # chosen on sub-vertex images
    kept_seeds = 0.0
    if seeded:
        seed_images = dense.subset(problem.seed_source) if dense is not None else dense_map(
            source_rows[:, problem.seed_source] * size_ratio, target_oracle, final.final)
        kept_seeds = levels.seed_offset(seed_images)
    quality = assess_match(d_source, weights, target_oracle, final.final, orientation, kept_seeds)
    if runner_up < NEAR_TIE:
        quality = replace(quality, doubts=quality.doubts + (
            f"Another layout of this source fits nearly as well (its score {runner_up:.2f} "
            f"times this one's): the map may be turned front onto back or left onto right; {ADVICE}.",))
    return Correspondence(
        source_vertices=samples,
        target_points=final.final,
        stress=final.stress,
        distortion=final.distortion,
        weights=weights,
        levels=tuple(records),
        dense=dense,
        quality=quality,
    )


#: a hypothesis of another layout within this share of the best probed score is finished too
RIVAL_MARGIN = 0.25
#: layouts apart: their images of the probed samples a mean of this share of sqrt(area) apart
LAYOUT_APART = 0.1
#: a finished layout within this ratio of the kept one's score makes the match doubtful (faust_r
#: without a hand: wrong 040 -> 047 1.05; right 006 -> 032 1.07; right 002 -> 007, 020 -> 024,
#: 062 -> 066 1.8-2.8)
NEAR_TIE = 1.1


def _best_of_layouts(levels: LevelSolver, check: SignatureCheck, ranked, finish, dense_of, first, why: str):
    """The best finished map of several layouts and finishes (a source with parts missing, or a map turned over).

    The probed ranking and the spectral re-alignment choose early, at 20-50 points, between
    layouts that only the finished maps tell apart: a body turned front onto back with left and
    right swapped keeps the turning sense and nearly the probed score, and the re-alignment,
    kept for its lower stress at 50 points, turned right layouts over on some pairs and
    mended them on others (faust_r without a hand: 006 -> 032 0.50 with it, 0.029 without;
    002 -> 007 the right layout 0.0265 with it, 0.0217 score without). So the best hypothesis
    and up to ``retries`` probed rivals of other layouts (:func:`_distinct_rivals`) are each
    finished with and without the re-alignment, and of the finished maps of different layouts
    the one kept by the rule of :func:`~gmds_core.solver.second_start.preference_keys`, scored
    by signature gap x distortion over the orientation agreement. A whole source comes here when
    its first finished map turned the surface over: the retries keep the best orientation, which
    is not enough (faust_r 020 -> 024 Loop-subdivided: the retried map turned front onto back,
    0.61; the best hypothesis finished without the re-alignment, 0.014, is kept here; the seven
    of 40 faust_r pairs that come here keep the map they had).

    Parameters
    ----------
    levels : LevelSolver
    check : SignatureCheck
    ranked : list of (sort key, probed records), best first
    finish : callable
        ``finish(records, solver)``, a generator returning the finished records and orientation.
    dense_of : callable
        A generator returning the refined map of every vertex of a final record.
    first : (records, orientation, dense)
        The best hypothesis, finished as usual.
    why : str
        Why the layouts are compared, for the reports.

    Returns
    -------
    (records, orientation, dense, runner_up)
        The kept map, and the ratio of the best other finished layout's score to its score
        (inf without one).
    """
    target_oracle, n_levels = levels.target_oracle, levels.n_levels
    plain = levels.without_realignment()
    finished = [first]
    for index, trial in enumerate([ranked[0][1]] + _distinct_rivals(ranked, target_oracle, levels.options.retries)):
        for solver in (levels, plain) if plain is not None else (levels,):
            if index == 0 and solver is levels:
                continue  # that is ``first``
            yield IterationReport("repair", len(trial), n_levels, n_points=len(trial[-1].source_vertices),
                                  message=f"{why}: finishing another layout "
                                          + ("without the re-alignment" if solver is plain else "too"))
            records, orientation = yield from finish(list(trial), solver)
            if all(_layouts_apart(target_oracle, f[0][-1].final, records[-1].final) for f in finished):
                finished.append((records, orientation, (yield from dense_of(records[-1]))))
    if len(finished) == 1:
        return (*first, float("inf"))
    scores = [_map_score(levels, check, f[2]) for f in finished]
    # the turning sense weighs in: a body turned front onto back with left and right swapped
    # keeps it less well than the right map (faust_r without a hand, agreement of the maps of
    # every vertex: +0.36 against +0.59, +0.39 / +0.74, +0.43 / +0.49), while its signature gap
    # x distortion came within 10 % of the right map's or under it
    weighed = [m.product / max(m.orientation, 1e-3) for m in scores]
    keys = preference_keys([m.seed_offset for m in scores], [m.orientation for m in scores], weighed, SEED_SLACK)
    kept = min(range(len(keys)), key=keys.__getitem__)
    yield IterationReport("repair", n_levels, n_levels, message=(
        f"kept layout {kept + 1} of {len(finished)} finished (signature gap x distortion x rigid misfit / orientation "
        + ", ".join(f"{w:.3g}" for w in weighed) + ")"))
    runners_up = [k[-1] for i, k in enumerate(keys) if i != kept and k[:-1] == keys[kept][:-1]]
    return (*finished[kept], min(runners_up, default=float("inf")) / max(keys[kept][-1], 1e-300))


def _distinct_rivals(ranked, target_oracle: GeodesicOracle, count: int) -> list:
    """Up to ``count`` probed hypotheses of other layouts scoring within :data:`RIVAL_MARGIN`, best first.

    ``ranked``: (sort key, records) pairs, best first, the key ending with the probed score.
    Each rival's layout is apart from the best's and from the rivals' before it.
    """
    best_key, best = ranked[0]
    # the probed turning sense is no test here: at 50 points the right layout had settled
    # turned over (faust_r 020 -> 024 without a hand: agreement -0.45; finished +0.82, 0.0156)
    chosen = [best]
    for key, trial in ranked[1:]:
        if len(chosen) > count:
            break
        if key[:2] == best_key[:2] and key[-1] <= best_key[-1] * (1.0 + RIVAL_MARGIN) and all(
                _layouts_apart(target_oracle, c[-1].final, trial[-1].final) for c in chosen):
            chosen.append(trial)
    return chosen[1:]


def _layouts_apart(target_oracle: GeodesicOracle, first: SurfacePoints, second: SurfacePoints) -> bool:
    """Whether two placements of the same samples lie a mean of :data:`LAYOUT_APART` sqrt(area) apart."""
    target = target_oracle.mesh
    a, b = first.nearest_vertices(target), second.nearest_vertices(target)
    return float(np.mean(target_oracle.rows(a)[np.arange(len(a)), b])) > LAYOUT_APART * np.sqrt(target.area)


def _map_score(levels: LevelSolver, check: SignatureCheck, dense: SurfacePoints) -> MapScore:
    """:func:`~gmds_core.solver.second_start.score_map` of a map of every vertex, with its seeds' offset."""
    problem = levels.problem
    offset = levels.seed_offset(dense.subset(problem.seed_source)) if problem.seed_source is not None else 0.0
    return score_map(check, levels.d_source, levels.weights, levels.target_oracle, levels.samples, dense, offset,
                     levels.patches)


def _second_start(levels: LevelSolver, check: SignatureCheck, source_rows, dense_of, dense: SurfacePoints,
                  records: list[LevelRecord], orientation: float, other: SurfacePoints):
    """The signatures' map against GMDS's (:mod:`~gmds_core.solver.second_start`); the kept map, records, orientation.

    ``source_rows`` (N, M_s): source distances from the samples, in source units; ``dense_of``: a
    generator returning the refined map of every vertex of a final record.
    """
    problem, target_oracle, samples = levels.problem, levels.target_oracle, levels.samples
    n_levels, final = levels.n_levels, records[-1]
    scores = [_map_score(levels, check, dense), _map_score(levels, check, other)]
    kept = better_layout(scores, SEED_SLACK)
    yield IterationReport("refine", n_levels, n_levels, message=(
        f"kept the {('GMDS', 'signatures')[kept]} map (signature gap {scores[0].gap:.4f} against "
        f"{scores[1].gap:.4f}, distortion {scores[0].distortion:.4f} against {scores[1].distortion:.4f}, "
        f"orientation {scores[0].orientation:+.2f} against {scores[1].orientation:+.2f})"))
    if kept == 0 and not _layouts_apart(target_oracle, final.final, other.subset(samples)):
        return dense, records, orientation
    n = len(samples)
    objective, geodesic = levels.objectives(n_levels, other.subset(samples), n)

    def polish():
        """The last level's descent and region repair from the signatures' map's samples; the record."""
        polished = yield from levels.optimize(n_levels, other.subset(samples), n, "repair")
        return (yield from levels.repair(n_levels, polished, objective, geodesic))
    if kept == 0:
        # GMDS may have turned the body round (a near isometry, its distortion under the truth's)
        # where the signatures' map, rough in places, has the layout: polished, and finished from its
        # coarse samples, each won where the other did not (docs/accuracy.md)
        polished = yield from polish()
        finished = yield from levels.finish((yield from levels.probe(other.subset(samples[:levels.sizes[0]]))))
        candidates = [records[:-1] + [polished], finished]
        maps = [dense, (yield from dense_of(polished)), (yield from dense_of(finished[-1]))]
        best = better_layout([scores[0]] + [_map_score(levels, check, m) for m in maps[1:]], SEED_SLACK)
        if best == 0:
            return dense, records, orientation
        yield IterationReport("refine", n_levels, n_levels, message="kept the signatures' map "
                              + ("polished", "finished")[best - 1] + " by GMDS: a layout GMDS's hypotheses missed")
        chosen = candidates[best - 1]
        return maps[best], chosen, orientation_agreement(problem.source, samples, source_rows, target_oracle,
                                                         chosen[-1].final)
    # the signatures' map has the layout GMDS missed, not always GMDS's fit: a hand can sit on
    # the other hand (faust_r 065 -> 068: 0.047); polished, kept if it scores better (0.012)
    polished = yield from polish()
    polished_dense = yield from dense_of(polished)
    polished_score = _map_score(levels, check, polished_dense)
    if better_map([scores[1], polished_score], SEED_SLACK) == 1:
        yield IterationReport("refine", n_levels, n_levels, message=(
            "kept the signatures' map polished by GMDS (signature gap x distortion x rigid misfit "
            f"{polished_score.product:.5f})"))
        other, final = polished_dense, polished
    else:
        final = levels.replaced(final, other.subset(samples), geodesic)
    return other, records[:-1] + [final], orientation_agreement(problem.source, samples, source_rows, target_oracle,
                                                                 final.final)


def match(
    source: TriMesh,
    target: TriMesh,
    options: GMDSOptions | None = None,
    *,
    source_mask: BoolArray | None = None,
    seeds: tuple[IndexArray, IndexArray] | None = None,
    **option_overrides,
) -> Correspondence:
    """Find the minimum-distortion correspondence from ``source`` into ``target``.

    Parameters
    ----------
    source, target : TriMesh
    options : GMDSOptions, optional
    source_mask : (M_s,) bool, optional
        Removed source region (Section 4).
    seeds : (source_ids, target_ids), optional
    **option_overrides
        Fields of :class:`GMDSOptions`, e.g. ``n_samples=100``.

    Returns
    -------
    Correspondence

    Examples
    --------
    >>> corr = match(read_mesh("a.off"), read_mesh("b.off"), n_samples=100)  # doctest: +SKIP
    """
    options = replace(options or GMDSOptions(), **option_overrides)
    seed_s, seed_t = seeds if seeds is not None else (None, None)
    return drain(iter_match(GMDSProblem(source, target, source_mask, seed_s, seed_t), options))
