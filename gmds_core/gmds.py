"""Generalized MDS: embed a farthest-point sample of the source into the target surface.

``iter_match`` is the solver as a generator (each yield a progress report and a cancel
point, the return value the :class:`Correspondence`); ``match`` runs it to the end.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field, replace

import numpy as np
from threadpoolctl import threadpool_limits

from .commute_time import commute_time_embedding, prefetch_eigenpairs
from .correspondence import Correspondence, LevelRecord
from .dense_map import dense_map
from .distance_interpolation import vertex_point_distances
from .descriptors import SIGNATURE_MODES, SignatureCheck
from .embedding_stress import CombinedObjective, EmbeddingStress, embedding_distances
from .errors import GMDSError
from .generators import run_to_end
from .geodesics import GEODESIC_METHODS, GeodesicOracle
from .initialization import coarse_assignments, distance_quantiles, interpolate_points
from .mesh import TriMesh
from .objective import EmbeddingObjective
from .optimize import OPTIMIZERS, minimize
from .orientation import orientation_agreement
from .partial import boundary_weights, consistency_weights, crop
from .quality import DOUBTFUL_ORIENTATION, SEED_SLACK, assess_match
from .refine import RefineOptions, iter_refine
from .region_repair import repair_regions
from .spectral_alignment import spectral_realignment
from .sampling import farthest_point_sampling, level_sizes
from .second_start import better_map, iter_signature_map, preference_keys, score_map
from .surface_points import SurfacePoints
from .typed import BoolArray, IndexArray

__all__ = ["GMDSOptions", "GMDSProblem", "IterationReport", "iter_match", "match"]

MASK_CRITERIA = ("full", "boundary")


@dataclass(frozen=True)
class GMDSOptions:
    """Settings of a match.

    Attributes
    ----------
    n_samples : int
        Source samples N at the finest level.
    levels : int
        Multiresolution levels R. Eight (growth about 1.6 a level) rather than six:
        on the faces, neutral to browInnerUp_L and eyeBlink_L fell from 0.025 to 0.001
        mean error, as eq. (6) starts each level closer to its minimum.
    p : float
        Stress exponent (``float("inf")`` for the max distortion of eq. 3).
    optimizer : {"cg", "steepest", "block"}
    max_iterations : int
        Iterations per level.
    tolerance : float
        Relative stress decrease below which a level stops.
    geodesics : {"fmm", "heat", "pp3d"}
    coarse_points : int
        Points of the coarsest level when no seeds are given.
    target_candidates : int
        Farthest-point candidates on the target searched by the automatic start (128: with
        64 the right assignment was missing among the hypotheses of faust_r 036 -> 039 and
        027 -> 077).
    hypotheses : int
        Best coarse assignments refined over ``probe_levels`` levels before one is kept; each
        comes with its image under the coarse points' own symmetry (left and right swapped),
        so both turning senses are tried.
    probe_levels : int
        Levels each hypothesis is refined over before they are ranked: those that keep the
        orientation at least half as well as the best one first, then by the signature gap
        (``signature_probe``) or the distortion. When the finished map still comes out
        mirrored, see ``retries``.
    retries : int
        When the finished map turns the surface over (orientation agreement under
        :data:`~gmds_core.quality.DOUBTFUL_ORIENTATION`), up to this many next hypotheses are
        finished as well (with seeds, among those that keep them); the one keeping the
        orientation best is kept.
    signature_probe : int
        Source vertices at which the coarse hypotheses are compared by the wave kernel
        signature (:class:`~gmds_core.descriptors.SignatureCheck`): among those of one
        orientation, the one whose spread and sharpened map carries local shape best is kept,
        not the least distorted; 0 ranks by distortion. A body turned front to back keeps
        its geodesics (faust_r 002 -> 007: distortion 0.0178 turned, 0.0204 right).
    prefer_orientation : bool
        Keep an orientation-preserving hypothesis over a mirrored one (see
        :mod:`~gmds_core.orientation`); needs consistently oriented faces on both meshes.
        Turn it off to match a shape to its mirror image.
    neighbours : int
        Size of the neighbourhood in eq. (6).
    locality : float
        Exponent q of the pair weights ``(d_S / mean d_S) ** -q`` at the finest level,
        reached linearly from 0 at the coarsest. Coarse levels fit all distances
        alike, which fixes the global layout; fine levels trust short geodesics
        more, which are the most accurately computed and the most nearly
        preserved by real deformations (the error floor on the sumner cat falls
        from 0.037 with q = 0 to 0.019 with q = 3; on the automatic match of the cat
        poses 3 to 5 lowers the mean error from 0.044 to 0.040 on cat-04).
    commute_weight, commute_weight_coarse : float
        Weight of the commute-time stress (:mod:`~gmds_core.commute_time`) added to the
        geodesic stress at the finest and at the coarsest level (geometric in between;
        0 and 0 give the paper's objective alone). It is scaled at the start of each level
        to that fraction of the geodesic stress. With few points the fit is ruled by long
        geodesics, which a pose distorts most (12 % on the sumner cats); commute-time
        distances change 4 % and fix the global layout, the local geodesic stress then the
        detail. On the six sumner pairs over 0.03 with geodesics alone (cat-01, 04, 05, 07,
        horse-07, 09) the mean error fell from 0.036 to 0.028, see docs/accuracy.md. Not used
        with a source mask: cropping changes diffusion everywhere, not only at the cut.
    commute_modes : int
        Laplacian eigenpairs of the commute-time distance.
    repair_ratio : float
        After the first level with at least ``repair_points`` points, a region (the samples
        nearest one coarse sample) whose points carry over this many times the median
        region's share of the stress is re-seated from ``repair_starts`` starts, and kept
        where the objective falls (:mod:`~gmds_core.region_repair`); 0 turns it off. With
        seeds too: they choose the start, they do not pin the coarse points. It turns the horse heads the right way round: horse-03, 07 and 09 from 0.028,
        0.026 and 0.031 to 0.023, 0.017 and 0.021.
    repair_points, repair_starts : int
    realign_points : int
        After the first level with at least this many points (after the repair when both
        fall there), the layout is also re-aligned in the commute-time coordinates
        (:mod:`~gmds_core.spectral_alignment`), optimized from there and kept where the
        objective falls; 0 turns it off. Automatic mode with the commute-time stress only.
        It undoes slow drifts of the whole layout, which the local fine levels do not see:
        cat-07 0.031 -> 0.028 (0.027 at 80 points, which costs 1-3 s more on the horse with
        6 levels, where that level has 105 points; 0.3-0.7 s at 48).
    mask_criterion : {"full", "boundary"}
        How a source mask becomes pair weights: compare geodesics on the cropped and
        the full surface, or (when only the cropped one is trusted) the boundary test.
    dense : bool
        Also map every source vertex.
    refine : bool
        Refine the map of every source vertex in the Laplacian eigenbases after eq. (6)
        (:mod:`~gmds_core.refine`, ZoomOut-style spectral upsampling from the GMDS map);
        only with ``dense``.
    second_start : bool
        Also build a map of every vertex from the wave kernel signatures alone (an
        orientation-aware functional map, :mod:`~gmds_core.second_start`). With ``dense`` and
        ``refine`` and no mask, the finished map and that one are weighed and the better kept:
        GMDS's stress cannot tell a body from its mirror image or its front from its back; on
        faust_r it settled into one of them on 9 of 40 pairs, and this kept the right map on
        each of them. With a mask, it is one more coarse hypothesis instead.
    seed : int
        Seed of the random generator (start of the farthest point sampling).
    gamma, beta : float
        Armijo parameters.
    """

    n_samples: int = 200
    levels: int = 8
    p: float = 2.0
    optimizer: str = "cg"
    max_iterations: int = 100
    tolerance: float = 1e-4
    geodesics: str = "fmm"
    coarse_points: int = 8
    target_candidates: int = 128
    hypotheses: int = 16
    probe_levels: int = 3
    signature_probe: int = 1000
    retries: int = 2
    prefer_orientation: bool = True
    neighbours: int = 10
    locality: float = 5.0
    commute_weight: float = 0.3
    commute_weight_coarse: float = 5.0
    commute_modes: int = 50
    repair_ratio: float = 3.0
    repair_points: int = 48
    repair_starts: int = 4
    realign_points: int = 48
    mask_criterion: str = "full"
    dense: bool = False
    refine: bool = True
    second_start: bool = True
    seed: int = 0
    gamma: float = 0.3
    beta: float = 0.5

    def __post_init__(self) -> None:
        checks = [
            (self.n_samples >= 3, f"n_samples must be at least 3, got {self.n_samples}"),
            (self.levels >= 1, f"levels must be at least 1, got {self.levels}"),
            (self.p >= 1, f"p must be >= 1 (or inf), got {self.p}"),
            (self.optimizer in OPTIMIZERS, f"optimizer must be one of {', '.join(OPTIMIZERS)}"),
            (self.max_iterations >= 0, "max_iterations must be >= 0"),
            (self.geodesics in GEODESIC_METHODS, f"geodesics must be one of {', '.join(GEODESIC_METHODS)}"),
            (self.coarse_points >= 3, "coarse_points must be at least 3"),
            (self.mask_criterion in MASK_CRITERIA, f"mask_criterion must be one of {', '.join(MASK_CRITERIA)}"),
            (0 < self.gamma < 1 and 0 < self.beta < 1, "gamma and beta must lie in (0, 1)"),
            (self.hypotheses >= 1, "hypotheses must be at least 1"),
            (self.probe_levels >= 1, "probe_levels must be at least 1"),
            (self.locality >= 0, "locality must be >= 0"),
            (self.commute_weight >= 0 and self.commute_weight_coarse >= 0, "commute-time weights must be >= 0"),
            (self.commute_modes >= 1, "commute_modes must be at least 1"),
            (self.repair_ratio == 0 or self.repair_ratio > 1, "repair_ratio must be 0 (off) or over 1"),
            (self.repair_points >= 1 and self.repair_starts >= 1, "repair_points and repair_starts must be at least 1"),
            (self.realign_points >= 0, "realign_points must be >= 0 (0 turns the re-alignment off)"),
            (not (self.optimizer == "block" and np.isinf(self.p)),
             "the block-coordinate optimizer needs a finite p: the max does not split by point"),
        ]
        for ok, message in checks:
            if not ok:
                raise GMDSError(message)

    @property
    def uses_commute_time(self) -> bool:
        """Whether the commute-time stress is added at some level."""
        return max(self.commute_weight, self.commute_weight_coarse) > 0

    def with_commute_time(self, on: bool) -> GMDSOptions:
        """These options with the commute-time stress off (both weights 0), or on: kept as they
        are when already on, else the default weights."""
        if on == self.uses_commute_time:
            return self
        weights = GMDSOptions() if on else GMDSOptions(commute_weight=0.0, commute_weight_coarse=0.0)
        return replace(self, commute_weight=weights.commute_weight, commute_weight_coarse=weights.commute_weight_coarse)

    @property
    def uses_basin_escapes(self) -> bool:
        """Whether the region re-seating or the spectral re-alignment runs (automatic mode)."""
        return self.repair_ratio > 0 or self.realign_points > 0

    def with_basin_escapes(self, on: bool) -> GMDSOptions:
        """These options with both basin escapes off, or on: kept as they are when already on,
        else the defaults."""
        if on == self.uses_basin_escapes:
            return self
        source = GMDSOptions() if on else GMDSOptions(repair_ratio=0.0, realign_points=0)
        return replace(self, repair_ratio=source.repair_ratio, realign_points=source.realign_points)

    def commute_weight_at(self, fraction: float) -> float:
        """Weight of the commute-time stress at ``fraction`` of the way from the coarsest level (0)
        to the finest (1): geometric between the two weights, linear when one of them is 0."""
        fine, coarse = self.commute_weight, self.commute_weight_coarse
        if fine > 0 and coarse > 0:
            return coarse ** (1 - fraction) * fine**fraction
        return coarse + (fine - coarse) * fraction


def _vertex_ids(values, what: str) -> IndexArray:
    """(k,) int64 from whole numbers; fractional, non-finite or non-numeric ids are refused."""
    array = np.asarray(values).ravel()
    if array.dtype.kind in "iu":
        return array.astype(np.int64)
    if array.dtype.kind != "f" or not np.all(np.isfinite(array)) or np.any(array != np.round(array)):
        raise GMDSError(f"{what} must be whole vertex ids, got {array[:5].tolist()}")
    return array.astype(np.int64)


@dataclass(frozen=True, eq=False)
class GMDSProblem:
    """What to match: an immutable snapshot, so edits in a GUI cannot race a running solve.

    Attributes
    ----------
    source, target : TriMesh
    source_mask : (M_s,) bool or None
        True on the source vertices of a removed region (the lips).
    seed_source, seed_target : (k,) int or None
        Seed pairs, ``seed_source[i]`` about on ``seed_target[i]`` (a user's clicks, a few per
        cent off). They choose the start: the automatic hypotheses are searched as without
        seeds, one more is placed from the seeds (eq. 6), and the map kept is one that puts the
        seeds' images within :data:`SEED_SLACK` of their targets, an automatic one when any does.
        The seeds do not pin the map: it settles where the surfaces fit.
    """

    source: TriMesh
    target: TriMesh
    source_mask: BoolArray | None = None
    seed_source: IndexArray | None = None
    seed_target: IndexArray | None = None

    def __post_init__(self) -> None:
        if (self.seed_source is None) != (self.seed_target is None):
            raise GMDSError("seeds come in pairs: give source and target ids together")
        if self.seed_source is not None:
            s = _vertex_ids(self.seed_source, "source seeds")
            t = _vertex_ids(self.seed_target, "target seeds")
            if len(s) != len(t):
                raise GMDSError(f"{len(s)} source seeds but {len(t)} target seeds: give one target per source")
            if len(s) == 0:
                s = t = None
            elif len(s) < 3:
                raise GMDSError(
                    f"{len(s)} seed pair{'s' if len(s) > 1 else ''} cannot fix a start: "
                    "give at least 3 pairs, or none for the automatic start"
                )
            else:
                for ids, mesh in ((s, self.source), (t, self.target)):
                    bad = ids[(ids < 0) | (ids >= mesh.n_vertices)]
                    if len(bad):
                        raise GMDSError(
                            f"seed vertex {int(bad[0])} is out of range for {mesh.name} "
                            f"({mesh.n_vertices} vertices, ids 0..{mesh.n_vertices - 1})"
                        )
                if len(np.unique(s)) != len(s):
                    raise GMDSError("a source vertex is seeded twice: each seed needs its own source vertex")
            object.__setattr__(self, "seed_source", s)
            object.__setattr__(self, "seed_target", t)
        if self.source_mask is not None:
            mask = np.asarray(self.source_mask, dtype=bool).ravel()
            if mask.shape != (self.source.n_vertices,):
                raise GMDSError(
                    f"the mask has {mask.size} entries but the source has {self.source.n_vertices} vertices"
                )
            if mask.all():
                raise GMDSError("the mask removes every source vertex: paint a smaller region")
            if mask[self.source.faces].any(axis=1).all():
                raise GMDSError(
                    f"the mask leaves no whole triangle of {self.source.name} "
                    f"({int(mask.sum())} of {self.source.n_vertices} vertices removed): paint a smaller region"
                )
            if not mask.any():
                mask = None
            elif self.seed_source is not None and mask[self.seed_source].any():
                raise GMDSError("a seed lies inside the mask: move it out or erase the mask there")
            object.__setattr__(self, "source_mask", mask)


@dataclass(frozen=True)
class IterationReport:
    """Progress of a running match.

    Attributes
    ----------
    stage : str
        ``"geodesics"``, ``"sampling"``, ``"initialization"``, ``"optimize"``, ``"repair"``
        (trials of :mod:`~gmds_core.region_repair` and :mod:`~gmds_core.spectral_alignment`),
        ``"dense"``, ``"refine"`` (:mod:`~gmds_core.refine`; ``iteration`` is the basis size).
    level : int
        Current level (1-based; 0 before the first).
    n_levels : int
    iteration : int
        Iteration within the level.
    stress : float
    distortion : float
    step : float
        Longest displacement of the last step.
    n_points : int
    source_vertices : (n,) int or None
        Source samples of the current level.
    points : SurfacePoints or None
        Their current images on the target.
    message : str
    """

    stage: str
    level: int = 0
    n_levels: int = 0
    iteration: int = 0
    stress: float = float("nan")
    distortion: float = float("nan")
    step: float = 0.0
    n_points: int = 0
    source_vertices: IndexArray | None = None
    points: SurfacePoints | None = field(default=None, repr=False)
    message: str = ""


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

    Notes
    -----
    While the solver runs, BLAS keeps one thread: the fast marching has its own two, and
    OpenBLAS threads spinning after each small matrix product slowed it by 1.5 s of a
    12 s horse match on two cores.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return (yield from _solve(problem, options or GMDSOptions(), source_oracle, target_oracle))


def _solve(problem, options, source_oracle, target_oracle):
    """The body of :func:`iter_match`."""
    rng = np.random.default_rng(options.seed)
    target = problem.target
    yield IterationReport("geodesics", message=f"preparing geodesics on {problem.source.name}")
    source_oracle = _reusable(source_oracle, problem.source, options.geodesics)
    source_oracle, samples, d_raw, weights = _source_setup(problem, options, rng, source_oracle)
    # source lengths in target units: a child matches an adult, millimetres match metres
    size_ratio = np.sqrt(target.area / problem.source.area)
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
    counts = [options.commute_modes + 1] if problem.source_mask is None and options.uses_commute_time else []
    counts += [SIGNATURE_MODES] if options.signature_probe > 0 else []
    counts += [RefineOptions().last_modes] if options.dense and options.refine else []
    if counts:
        yield IterationReport("geodesics", message="Laplacian modes of both meshes")
        for mesh in (problem.source, target):
            prefetch_eigenpairs(mesh, counts)
    commute = None
    if problem.source_mask is None and options.uses_commute_time:
        yield IterationReport("geodesics", message="commute-time distances of the samples")
        source_coordinates = commute_time_embedding(problem.source, options.commute_modes)[samples]
        target_coordinates = commute_time_embedding(target, options.commute_modes)
        commute = (target_coordinates, embedding_distances(source_coordinates), source_coordinates)

    def objective_weights(level, size):
        """Pair weights of the geodesic stress at a level: mask weights times the locality ramp."""
        d = d_source[:size, :size]
        fraction = (level - 1) / max(n_levels - 1, 1)
        w = weights[:size, :size]
        if options.locality > 0 and fraction > 0:
            w = w * (np.maximum(d, 1e-12) / d[d > 0].mean()) ** -(options.locality * fraction)
        return w

    def level_objective(level, start_points, size):
        """The geodesic stress of the level, with the commute-time stress added when asked."""
        fraction = (level - 1) / max(n_levels - 1, 1)
        geodesic = EmbeddingObjective(target_oracle, d_source[:size, :size], objective_weights(level, size), options.p)
        mu = options.commute_weight_at(fraction)
        if commute is None or mu <= 0:
            return geodesic, geodesic
        coordinates, d_commute, _ = commute
        dc = d_commute[:size, :size]
        # weights (d / mean d)^-1: relative residuals, so short pairs count as much as long ones
        embedding = EmbeddingStress(target_oracle, coordinates, dc, (np.maximum(dc, 1e-12) / dc[dc > 0].mean()) ** -1)
        start = start_points.off_corners()  # where the optimizer starts
        g0 = geodesic(start, gradient=False).value
        e0 = embedding(start, gradient=False).value
        scale = mu * g0 / e0 if e0 > 0 else mu
        return CombinedObjective(geodesic, embedding, scale), geodesic

    def descend(objective, start_points, level, size, label, message=lambda: ""):
        """:func:`minimize` with each step reported; returns (points, iterations, last step)."""
        steps = minimize(
            objective,
            start_points,
            method=options.optimizer,
            max_iterations=options.max_iterations,
            tolerance=options.tolerance,
            gamma=options.gamma,
            beta=options.beta,
        )
        iterations, last = 0, None
        while True:
            try:
                report = next(steps)
            except StopIteration as done:
                return done.value, iterations, last
            iterations, last = report.iteration, report
            yield IterationReport(
                label, level, n_levels, report.iteration, report.value, report.distortion,
                report.step, size, samples[:size], report.points, message(),
            )

    def optimize_level(level, start_points, size, label):
        objective, geodesic = level_objective(level, start_points, size)
        points, iterations, last = yield from descend(objective, start_points, level, size, label)
        # the record keeps the paper's stress (eq. 7), without the commute-time term
        final = geodesic(points, gradient=False) if last is None or objective is not geodesic else last
        return LevelRecord(samples[:size], start_points, points, final.value, final.distortion, iterations)

    def extend(record: LevelRecord, size: int) -> SurfacePoints:
        n_old = len(record.source_vertices)
        new = interpolate_points(
            target_oracle,
            record.final,
            d_source[n_old:size, :n_old],
            neighbours=options.neighbours,
        )
        return record.final.concat(new)

    def repair_level_regions(level: int, record: LevelRecord, objective, geodesic):
        """:func:`~gmds_core.region_repair.repair_regions` on a level; the record, updated."""
        size = len(record.source_vertices)
        message = [""]

        def announce(region, start, of):
            message[0] = f"re-seating the region of coarse sample {region + 1}: start {start} of {of}"

        def trial_run(objective, start):
            points, _, _ = yield from descend(objective, start, level, size, "repair", lambda: message[0])
            return points

        outcome = yield from repair_regions(
            objective, record.final, d_source[:size, :size], objective_weights(level, size), coarse,
            candidates, trial_run, ratio=options.repair_ratio, starts=options.repair_starts,
            neighbours=options.neighbours, on_start=announce,
        )
        yield IterationReport("repair", level, n_levels, n_points=size, message=outcome.summary())
        return replaced(record, outcome.points, geodesic) if outcome.reseated else record

    def realign_level(level: int, record: LevelRecord, objective, geodesic):
        """:func:`~gmds_core.spectral_alignment.spectral_realignment` on a level; the record, updated."""
        size = len(record.source_vertices)
        target_coordinates, _, source_coordinates = commute
        vertices = spectral_realignment(source_coordinates[:size], target_coordinates, target, record.final)
        start = SurfacePoints.from_vertices(target, vertices)
        trial, _, _ = yield from descend(objective, start, level, size, "repair", lambda: "spectral re-alignment")
        kept = objective(trial, gradient=False).value < objective(record.final, gradient=False).value
        yield IterationReport("repair", level, n_levels, n_points=size,
                              message="spectral re-alignment " + ("kept: lower stress" if kept else "dropped: higher stress"))
        return replaced(record, trial, geodesic) if kept else record

    def replaced(record: LevelRecord, points: SurfacePoints, geodesic) -> LevelRecord:
        """The level's record with other final points (and their geodesic stress)."""
        final = geodesic(points, gradient=False)
        return LevelRecord(record.source_vertices, record.initial, points, final.value, final.distortion,
                           record.iterations)

    def seed_offset(images: SurfacePoints) -> float:
        """Mean distance of the seeds' images from their targets, over the square root of the target's area."""
        apart = vertex_point_distances(target_oracle, images, problem.seed_target)
        return float(np.mean(np.diag(apart)) / np.sqrt(target.area))

    def refining(steps, what: str, stage: str = "refine", level: int = n_levels):
        """Refinement steps as reports; returns the refined map."""
        while True:
            try:
                step = next(steps)
            except StopIteration as done:
                return done.value
            yield IterationReport(stage, level, n_levels, step.modes, n_points=problem.source.n_vertices,
                                  message=f"{what}: {step.modes} of {step.last_modes} modes, {step.changed} vertices moved")

    def second_start(dense: SurfacePoints, final: LevelRecord, orientation: float, other: SurfacePoints):
        """The signatures' map against GMDS's (:mod:`~gmds_core.second_start`); the kept map, record, orientation."""
        def score(m: SurfacePoints):
            return score_map(check, d_source, weights, target_oracle, samples, m,
                             seed_offset(m.subset(problem.seed_source)) if seeded else 0.0)

        scores = [score(dense), score(other)]
        kept = better_map(scores, SEED_SLACK)
        yield IterationReport("refine", n_levels, n_levels, message=(
            f"kept the {('GMDS', 'signatures')[kept]} map (signature gap x distortion "
            f"{scores[0].gap * scores[0].distortion:.4f} against {scores[1].gap * scores[1].distortion:.4f}, "
            f"orientation {scores[0].orientation:+.2f} against {scores[1].orientation:+.2f})"))
        if kept == 0:
            return dense, final, orientation
        # the signatures' map has the layout GMDS missed, not always GMDS's fit: a hand can sit on
        # the other hand (faust_r 065 -> 068: 0.047). The last level's descent and region repair
        # from its samples, then the map of every vertex again, kept if it scores better (0.012)
        n = len(samples)
        objective, geodesic = level_objective(n_levels, other.subset(samples), n)
        polished = yield from optimize_level(n_levels, other.subset(samples), n, "repair")
        polished = yield from repair_level_regions(n_levels, polished, objective, geodesic)
        polished_dense = dense_map(source_rows * size_ratio, target_oracle, polished.final,
                                   neighbours=options.neighbours)
        polished_dense = yield from refining(iter_refine(problem.source, target, polished_dense),
                                             "refining the polished signatures' map")
        polished_score = score(polished_dense)
        if better_map([scores[1], polished_score], SEED_SLACK) == 1:
            yield IterationReport("refine", n_levels, n_levels, message=(
                "kept the signatures' map polished by GMDS (signature gap x distortion "
                f"{polished_score.gap * polished_score.distortion:.4f})"))
            other, final = polished_dense, polished
        else:
            final = replaced(final, other.subset(samples), geodesic)
        return other, final, orientation_agreement(problem.source, samples, source_rows, target_oracle, final.final)

    # -- coarsest level: the best of several hypotheses (automatic ones, and one from the seeds)
    candidates = farthest_point_sampling(target_oracle, min(options.target_candidates, target.n_vertices), rng=rng)
    starts = list(
        _automatic_starts(source_oracle, target_oracle, candidates, samples[:coarse], d_raw[:coarse, :coarse],
                          weights[:coarse, :coarse], options)
    )
    check = signature_map = None
    if options.signature_probe > 0 and min(problem.source.n_vertices, target.n_vertices) > SignatureCheck.MIN_VERTICES:
        yield IterationReport("initialization", 1, n_levels, message="wave kernel signatures of both meshes")
        # probed where the map is asked for: outside the mask
        kept = np.flatnonzero(~problem.source_mask) if problem.source_mask is not None \
            else np.arange(problem.source.n_vertices)
        check = SignatureCheck(problem.source, target,
                               rng.choice(kept, min(options.signature_probe, len(kept)), replace=False))
    rival = options.dense and options.refine and problem.source_mask is None
    if check is not None and options.second_start and (rival or problem.source_mask is not None):
        # the signatures' own map (:mod:`~gmds_core.second_start`): without a mask, the rival of
        # the finished map; with one (where it cannot be a rival: it would pull the masked
        # vertices), one more coarse start. As a start on faust_r it displaced right GMDS
        # hypotheses (006 -> 032: 0.026 -> 0.168; 40 pairs: mean 0.0206 -> 0.0228); on the faces
        # with a 1.5 cm lip band it was the only right start (0.19 -> 0.008)
        yield IterationReport("initialization", 1, n_levels, message="a map from the signatures alone")
        signature_map = yield from refining(iter_signature_map(problem.source, target), "the signatures' map",
                                            "initialization", 1)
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
    probe_levels = min(options.probe_levels, n_levels)
    for start in starts:
        trial = [(yield from optimize_level(1, start, sizes[0], "initialization"))]
        for level in range(2, probe_levels + 1):
            size = sizes[level - 1]
            trial.append((yield from optimize_level(level, extend(trial[-1], size), size, "initialization")))
        last = trial[-1]
        n = len(last.source_vertices)
        if check is None:
            agreement, score = orientation_agreement(
                problem.source, last.source_vertices, source_rows[:n], target_oracle, last.final,
            ), last.distortion
        else:
            score, agreement = check.gap(source_rows[:n] * size_ratio, target_oracle, last.final)
        offsets.append(seed_offset(dense_map(source_rows[:n, problem.seed_source] * size_ratio, target_oracle,
                                             last.final)) if seeded else 0.0)
        trials.append(trial)
        agreements.append(agreement)
        scores.append(score)
    # the seeds first: hypotheses that put them where the user said, give or take a click's
    # slack; among those an automatic one before the seeds' own start (exact seeds then give
    # the automatic map whenever it agrees with them); then the orientation, then the score
    keys = preference_keys(offsets, agreements, scores, SEED_SLACK, prefer_orientation=options.prefer_orientation,
                           held_back=[seeded and index == len(starts) - 1 for index in range(len(starts))])
    ranked = list(zip(keys, trials))
    ranked.sort(key=lambda item: item[0])
    ranked = [item for item in ranked if not item[0][0]]  # retries only among maps that keep the seeds
    records = list(ranked[0][1])
    # basin escapes of the automatic mode; one that falls on a probed level runs on the kept hypothesis
    repair_at = _first_level(sizes, options.repair_points if options.repair_ratio > 0 else 0)
    realign_at = _first_level(sizes, options.realign_points if commute is not None else 0)
    repair_at, realign_at = (None if at is None else max(at, len(records))
                             for at in (repair_at, realign_at))

    def escape(level: int, record: LevelRecord):
        if level not in (repair_at, realign_at):
            return record
        # the level's own objective: built as optimize_level built it (same start, same scale)
        objective, geodesic = level_objective(level, record.initial, len(record.source_vertices))
        if level == repair_at:
            record = yield from repair_level_regions(level, record, objective, geodesic)
        if level == realign_at:
            record = yield from realign_level(level, record, objective, geodesic)
        return record

    def finish(records: list[LevelRecord]):
        """The levels after the probed ones; returns the records and the final orientation agreement."""
        records[-1] = yield from escape(len(records), records[-1])
        for level in range(len(records) + 1, n_levels + 1):
            size = sizes[level - 1]
            records.append((yield from optimize_level(level, extend(records[-1], size), size, "optimize")))
            records[-1] = yield from escape(level, records[-1])
        agreement = orientation_agreement(problem.source, samples, source_rows, target_oracle, records[-1].final)
        return records, agreement

    records, orientation = yield from finish(records)
    # mirrored in whole or in part at the end although the hypothesis kept the orientation at 20
    # points: the next hypotheses are finished too, and the one keeping the orientation best is kept
    for rank, other in ranked[1 : 1 + options.retries] if options.prefer_orientation else ():
        if orientation >= DOUBTFUL_ORIENTATION:
            break
        yield IterationReport("repair", len(other), n_levels, n_points=len(other[-1].source_vertices),
                              message=f"the map turns the surface over (orientation agreement {orientation:+.2f}): "
                                      "finishing the next hypothesis")
        retried, agreement = yield from finish(list(other))
        if agreement > orientation:
            records, orientation = retried, agreement
    final = records[-1]
    dense = None
    if options.dense:
        yield IterationReport("dense", n_levels, n_levels, message="mapping every source vertex")
        dense = dense_map(source_rows * size_ratio, target_oracle, final.final, neighbours=options.neighbours)
        if options.refine:
            unrefined = dense
            dense = yield from refining(iter_refine(problem.source, target, dense, source_mask=problem.source_mask),
                                        "refining the dense map")
            if problem.source_mask is not None and check is not None:
                # a mask shortens the basis (refine.seen_modes), and a short basis can be coarser than
                # eq. (6) (mouthPucker, 1.5 cm band: 0.0007 unrefined, 0.0052 refined over fewer modes)
                scores = [score_map(check, d_source, weights, target_oracle, samples, m) for m in (unrefined, dense)]
                if better_map(scores, SEED_SLACK) == 0:
                    dense = unrefined
                yield IterationReport("refine", n_levels, n_levels, message="kept the {} map (signature gap x "
                                      "distortion {:.4f} against {:.4f} refined)".format(
                                          "unrefined" if dense is unrefined else "refined",
                                          scores[0].gap * scores[0].distortion, scores[1].gap * scores[1].distortion))
        if rival and signature_map is not None:
            dense, final, orientation = yield from second_start(dense, final, orientation, signature_map)
            records[-1] = final
    kept_seeds = 0.0
    if seeded:
        seed_images = dense.subset(problem.seed_source) if dense is not None else dense_map(
            source_rows[:, problem.seed_source] * size_ratio, target_oracle, final.final)
        kept_seeds = seed_offset(seed_images)
    return Correspondence(
        source_vertices=samples,
        target_points=final.final,
        stress=final.stress,
        distortion=final.distortion,
        weights=weights,
        levels=tuple(records),
        dense=dense,
        quality=assess_match(d_source, weights, target_oracle, final.final, orientation, kept_seeds),
    )


def _first_level(sizes: list[int], points: int) -> int | None:
    """The first level (1-based, after the coarsest) with at least ``points`` points; None for 0 or none."""
    if points <= 0:
        return None
    return next((level for level, size in enumerate(sizes, 1) if level > 1 and size >= points), None)


def _automatic_starts(source_oracle, target_oracle, candidates, coarse_ids, d_coarse, w_coarse, options):
    """Coarse target positions from a descriptor-guided search over target extremities (``candidates``)."""
    source, target = source_oracle.mesh, target_oracle.mesh
    d_candidates = target_oracle.pairwise(candidates)
    scale_s, scale_t = np.sqrt(source.area), np.sqrt(target.area)
    desc_s = distance_quantiles(source_oracle.rows(coarse_ids), source.vertex_areas, scale_s)
    desc_t = distance_quantiles(target_oracle.rows(candidates), target.vertex_areas, scale_t)
    k = len(coarse_ids)
    # squared descriptor gap, in the same squared-length units as the pair residuals
    descriptor_cost = k * scale_s**2 * np.mean((desc_s[:, None, :] - desc_t[None, :, :]) ** 2, axis=2)
    assignments, _ = coarse_assignments(
        d_coarse, d_candidates * (scale_s / scale_t), descriptor_cost,
        source_weights=w_coarse, keep=max(4 * options.hypotheses, 8),
    )
    # the coarse points' best self-map other than the identity (on a body: left and right swapped);
    # each hypothesis comes with its image under it, so both turning senses are always tried
    # (on faust_r 054 -> 056 all 16 hypotheses of the search were mirror images)
    self_maps, _ = coarse_assignments(
        d_coarse, d_coarse, k * scale_s**2 * np.mean((desc_s[:, None, :] - desc_s[None, :, :]) ** 2, axis=2),
        source_weights=w_coarse, keep=2,
    )
    swap = next((a for a in self_maps if np.any(a != np.arange(k))), None)
    chosen: list[np.ndarray] = []

    def add(verts) -> None:
        if len(chosen) < options.hypotheses and not any(np.sum(c != verts) < 2 for c in chosen):
            chosen.append(verts)  # one differing in one point only is left out: the optimization sorts it out

    for a in assignments:
        add(candidates[a])
        if swap is not None:
            add(candidates[a][swap])
        if len(chosen) == options.hypotheses:
            break
    for verts in chosen:
        yield SurfacePoints.from_vertices(target, verts)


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
    return run_to_end(iter_match(GMDSProblem(source, target, source_mask, seed_s, seed_t), options))
