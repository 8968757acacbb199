"""The multiresolution levels of one match (Section 3.3): objectives, descents, extensions, escapes.

A :class:`LevelSolver` holds what every level of one match shares (the samples, their source
distances and weights, the level sizes, the target's geodesic oracle, the commute-time
coordinates) and runs the steps the solver combines: the objective of a level, its descent,
the extension of a level's points to the next level's samples by eq. (6), and the basin
escapes (region re-seating, spectral re-alignment) at the levels where they run. Its methods
that do long work are generators of :class:`IterationReport` returning their result.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Generator
from functools import cached_property

import numpy as np

from ..generators import relay
from ..geodesics.interpolation import vertex_point_distances
from ..geodesics.oracle import GeodesicOracle
from ..spectral.alignment import spectral_realignment
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray
from .correspondence import LevelRecord
from .embedding_stress import CombinedObjective, EmbeddingStress
from .initialization import interpolate_points
from .local_rigidity import SourcePatches
from .objective import EmbeddingObjective
from .optimize import minimize
from .options import GMDSOptions
from .problem import GMDSProblem, IterationReport
from .orientation import point_orientation
from .region_repair import repair_regions, reseat_turned_regions

__all__ = ["LevelSolver"]

Reports = Generator[IterationReport, None, LevelRecord]


class LevelSolver:
    """The levels of one match.

    Parameters
    ----------
    problem : GMDSProblem
    options : GMDSOptions
    target_oracle : GeodesicOracle
    samples : (N,) int
        Source samples in farthest-point order (a level of size n uses the first n).
    d_source : (N, N) float
        Their source geodesic distances, in target units.
    weights : (N, N) float
        Pair weights of the mask (ones without one).
    sizes : list of int
        Samples at each level, ascending.
    coarse : int
        Coarse points: the samples each hypothesis of the automatic start places.
    commute : (target coordinates (M_t, k), source distances (N, N), source coordinates (N, k)) or None
        The commute-time embedding, when the objective uses it.
    candidates : (C,) int
        Target vertices the region repair may re-seat a coarse sample at.
    source_rows : (N, M_s) float
        Source geodesic distances from each sample to every source vertex, in source units (the
        turning sense of the turned-region repair, the discs of :attr:`patches`).
    """

    def __init__(self, problem: GMDSProblem, options: GMDSOptions, target_oracle: GeodesicOracle,
                 samples: IndexArray, d_source: FloatArray, weights: FloatArray, sizes: list[int], coarse: int,
                 commute: tuple[FloatArray, FloatArray, FloatArray] | None, candidates: IndexArray,
                 source_rows: FloatArray) -> None:
        self.problem, self.options, self.target_oracle = problem, options, target_oracle
        self.samples, self.d_source, self.weights, self.source_rows = samples, d_source, weights, source_rows
        self.sizes, self.n_levels = sizes, len(sizes)
        self.coarse = coarse
        self.commute, self.candidates = commute, candidates
        #: levels run on every hypothesis before one is chosen
        self.probe_levels = min(options.probe_levels, self.n_levels)
        # basin escapes of the automatic mode; one that falls on a probed level runs on the kept hypothesis
        repair_at = _first_level(sizes, options.repair_points if options.repair_ratio > 0 else 0)
        realign_at = _first_level(sizes, options.realign_points if commute is not None else 0)
        self.repair_at, self.realign_at = (None if at is None else max(at, self.probe_levels)
                                           for at in (repair_at, realign_at))

    @cached_property
    def patches(self) -> SourcePatches | None:
        """Source discs around the samples, for the rigid misfit of finished maps; built when a map is
        first scored. None for a source with parts missing (docs/accuracy.md, "Layouts chosen by how
        rigidly they move small pieces")."""
        if self.problem.partial_source:
            return None
        return SourcePatches(self.problem.source, self.source_rows, self.problem.source_mask)

    def _fraction(self, level: int) -> float:
        return (level - 1) / max(self.n_levels - 1, 1)

    def pair_weights(self, level: int, size: int) -> FloatArray:
        """(size, size) float: weights of the geodesic stress at a level, mask weights times the locality ramp."""
        d = self.d_source[:size, :size]
        w = self.weights[:size, :size]
        fraction = self._fraction(level)
        if self.options.locality > 0 and fraction > 0:
            w = w * (np.maximum(d, 1e-12) / d[d > 0].mean()) ** -(self.options.locality * fraction)
        return w

    def objectives(self, level: int, start: SurfacePoints, size: int):
        """(objective minimized, geodesic stress) of a level: the second alone without the commute-time term."""
        geodesic = EmbeddingObjective(self.target_oracle, self.d_source[:size, :size], self.pair_weights(level, size),
                                      self.options.p)
        mu = self.options.commute_weight_at(self._fraction(level))
        if self.commute is None or mu <= 0:
            return geodesic, geodesic
        coordinates, d_commute, _ = self.commute
        dc = d_commute[:size, :size]
        # weights (d / mean d)^-1: relative residuals, so short pairs count as much as long ones
        embedding = EmbeddingStress(self.target_oracle, coordinates, dc,
                                    (np.maximum(dc, 1e-12) / dc[dc > 0].mean()) ** -1)
        off = start.off_corners()  # where the optimizer starts
        g0 = geodesic(off, gradient=False).value
        e0 = embedding(off, gradient=False).value
        scale = mu * g0 / e0 if e0 > 0 else mu
        return CombinedObjective(geodesic, embedding, scale), geodesic

    def descend(self, objective, start: SurfacePoints, level: int, size: int, label: str,
                message: Callable[[], str] = lambda: "", hypothesis: tuple[int, int] = (0, 0)):
        """:func:`minimize` with each step reported; returns (points, iterations, last step).

        ``hypothesis`` (k, n): the reports say they are of the k-th of n coarse hypotheses.
        """
        options = self.options
        steps = minimize(objective, start, method=options.optimizer, max_iterations=options.max_iterations,
                         tolerance=options.tolerance, gamma=options.gamma, beta=options.beta)
        last = [None]

        def reported(step):
            last[0] = step
            return IterationReport(label, level, self.n_levels, step.iteration, step.value, step.distortion,
                                   step.step, size, self.samples[:size], step.points, message(), *hypothesis)

        points = yield from relay(steps, reported)
        return points, 0 if last[0] is None else last[0].iteration, last[0]

    def optimize(self, level: int, start: SurfacePoints, size: int, label: str,
                 hypothesis: tuple[int, int] = (0, 0)) -> Reports:
        """One level's descent from ``start``; its record."""
        objective, geodesic = self.objectives(level, start, size)
        points, iterations, last = yield from self.descend(objective, start, level, size, label,
                                                           hypothesis=hypothesis)
        # the record keeps the paper's stress (eq. 7), without the commute-time term
        final = geodesic(points, gradient=False) if last is None or objective is not geodesic else last
        return LevelRecord(self.samples[:size], start, points, final.value, final.distortion, iterations)

    def extend(self, record: LevelRecord, size: int) -> SurfacePoints:
        """A level's points and, by eq. (6) against them, the images of the next samples up to ``size``."""
        n_old = len(record.source_vertices)
        new = interpolate_points(self.target_oracle, record.final, self.d_source[n_old:size, :n_old],
                                 neighbours=self.options.neighbours)
        return record.final.concat(new)

    def replaced(self, record: LevelRecord, points: SurfacePoints, geodesic) -> LevelRecord:
        """The level's record with other final points (and their geodesic stress)."""
        final = geodesic(points, gradient=False)
        return LevelRecord(record.source_vertices, record.initial, points, final.value, final.distortion,
                           record.iterations)

    def repair(self, level: int, record: LevelRecord, objective, geodesic, turned: bool = False) -> Reports:
        """:func:`~gmds_core.solver.region_repair.repair_regions` on a level (with ``turned``,
        :func:`~gmds_core.solver.region_repair.reseat_turned_regions`); the record, updated."""
        size = len(record.source_vertices)
        message = [""]

        def announce(region, start, of):
            message[0] = f"re-seating the region of coarse sample {region + 1}: start {start} of {of}"

        def trial_run(objective, start):
            points, _, _ = yield from self.descend(objective, start, level, size, "repair", lambda: message[0])
            return points

        options = self.options
        common = (objective, record.final, self.d_source[:size, :size], self.pair_weights(level, size), self.coarse,
                  self.candidates, trial_run)
        if turned:
            samples, rows = self.samples[:size], self.source_rows[:size]
            outcome = yield from reseat_turned_regions(
                *common, lambda points: point_orientation(self.problem.source, samples, rows, self.target_oracle,
                                                          points),
                starts=options.repair_starts, neighbours=options.neighbours, on_start=announce)
        else:
            outcome = yield from repair_regions(*common, ratio=options.repair_ratio, starts=options.repair_starts,
                                                neighbours=options.neighbours, on_start=announce)
        yield IterationReport("repair", level, self.n_levels, n_points=size, message=outcome.summary())
        return self.replaced(record, outcome.points, geodesic) if outcome.reseated else record

    def realign(self, level: int, record: LevelRecord, objective, geodesic) -> Reports:
        """:func:`~gmds_core.spectral.alignment.spectral_realignment` on a level; the record, updated."""
        size = len(record.source_vertices)
        target_coordinates, _, source_coordinates = self.commute
        target = self.target_oracle.mesh
        vertices = spectral_realignment(source_coordinates[:size], target_coordinates, target, record.final)
        start = SurfacePoints.from_vertices(target, vertices)
        trial, _, _ = yield from self.descend(objective, start, level, size, "repair", lambda: "spectral re-alignment")
        kept = objective(trial, gradient=False).value < objective(record.final, gradient=False).value
        yield IterationReport("repair", level, self.n_levels, n_points=size, message="spectral re-alignment "
                              + ("kept: lower stress" if kept else "dropped: higher stress"))
        return self.replaced(record, trial, geodesic) if kept else record

    def without_realignment(self) -> LevelSolver | None:
        """The same solver with the spectral re-alignment off; None when it runs at no level."""
        if self.realign_at is None:
            return None
        plain = copy.copy(self)
        plain.realign_at = None
        return plain

    def escape(self, level: int, record: LevelRecord) -> Reports:
        """The basin escapes that run at ``level`` (none at most levels); the record, updated."""
        if level not in (self.repair_at, self.realign_at):
            return record
        # the level's own objective: built as optimize built it (same start, same scale)
        objective, geodesic = self.objectives(level, record.initial, len(record.source_vertices))
        if level == self.repair_at:
            record = yield from self.repair(level, record, objective, geodesic)
        if level == self.realign_at:
            record = yield from self.realign(level, record, objective, geodesic)
        if level == self.repair_at and self.options.prefer_orientation:
            record = yield from self.repair(level, record, objective, geodesic, turned=True)
        return record

    def probe(self, start: SurfacePoints, hypothesis: tuple[int, int] = (0, 0)
              ) -> Generator[IterationReport, None, list[LevelRecord]]:
        """The probed levels of one coarse hypothesis (the k-th of n); their records."""
        trial = [(yield from self.optimize(1, start, self.sizes[0], "initialization", hypothesis))]
        for level in range(2, self.probe_levels + 1):
            size = self.sizes[level - 1]
            trial.append((yield from self.optimize(level, self.extend(trial[-1], size), size, "initialization",
                                                   hypothesis)))
        return trial

    def finish(self, records: list[LevelRecord]) -> Generator[IterationReport, None, list[LevelRecord]]:
        """The levels after the probed ones (with their escapes); all the records."""
        records = list(records)
        records[-1] = yield from self.escape(len(records), records[-1])
        for level in range(len(records) + 1, self.n_levels + 1):
            size = self.sizes[level - 1]
            records.append((yield from self.optimize(level, self.extend(records[-1], size), size, "optimize")))
            records[-1] = yield from self.escape(level, records[-1])
        return records

    def seed_offset(self, images: SurfacePoints) -> float:
        """Mean distance of the seeds' images from their targets, over the square root of the target's area."""
        apart = vertex_point_distances(self.target_oracle, images, self.problem.seed_target)
        return float(np.mean(np.diag(apart)) / np.sqrt(self.target_oracle.mesh.area))

    def refining(self, steps, what: str, stage: str = "refine", level: int | None = None):
        """Refinement steps (:class:`~gmds_core.spectral.refine.RefineReport`) as reports; the refined map."""
        level = self.n_levels if level is None else level
        n = self.problem.source.n_vertices
        return (yield from relay(steps, lambda step: IterationReport(
            stage, level, self.n_levels, step.modes, n_points=n,
            message=f"{what}: {step.modes} of {step.last_modes} modes, {step.changed} vertices moved")))


def _first_level(sizes: list[int], points: int) -> int | None:
    """The first level (1-based, after the coarsest) with at least ``points`` points; None for 0 or none."""
    if points <= 0:
        return None
    return next((level for level, size in enumerate(sizes, 1) if level > 1 and size >= points), None)
