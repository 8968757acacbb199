"""Background jobs as generators: each yield is a progress report and a cancel point."""

from __future__ import annotations

import warnings
from collections.abc import Generator

import numpy as np

from gmds_core import (
    Correspondence,
    GeodesicOracle,
    GMDSOptions,
    GMDSProblem,
    IterationReport,
    LevelRecord,
    TriMesh,
    iter_match,
)
from gmds_core.io.ground_truth import GroundTruth

from .analysis import Analysis, analyse

__all__ = ["AnalysisJob", "OracleCache", "SolveJob"]


class OracleCache:
    """Geodesic oracles by mesh and method, reused across runs (their rows stay cached).

    Only the running job touches it (one job at a time), from the worker thread.
    """

    def __init__(self) -> None:
        self._oracles: dict[tuple[int, str], tuple[TriMesh, GeodesicOracle]] = {}

    def get(self, mesh: TriMesh, method: str) -> tuple[GeodesicOracle, list[str]]:
        """The oracle of a mesh, and the warnings its creation gave (e.g. a method fallback)."""
        key = (id(mesh), method)
        if key in self._oracles and self._oracles[key][0] is mesh:
            return self._oracles[key][1], []
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            oracle = GeodesicOracle(mesh, method)
        self._oracles = {k: v for k, v in self._oracles.items() if v[0] is not mesh or k[1] != method}
        self._oracles[key] = (mesh, oracle)
        return oracle, [str(w.message) for w in caught]

    def forget(self, keep: tuple[TriMesh | None, ...]) -> None:
        """Drop the oracles of meshes no longer shown."""
        self._oracles = {k: v for k, v in self._oracles.items() if any(v[0] is m for m in keep)}


def _oracle_reports(cache: OracleCache, meshes: tuple[TriMesh, TriMesh], method: str):
    """Get both oracles, yielding a report for every warning; returns them."""
    oracles = []
    for mesh in meshes:
        oracle, notes = cache.get(mesh, method)
        for note in notes:
            yield IterationReport("geodesics", message=f"warning: {note}")
        oracles.append(oracle)
    return tuple(oracles)


class AnalysisJob:
    """Compute the views of an existing correspondence (after a cancel or a loaded session).

    Attributes
    ----------
    correspondence : Correspondence
    analysis : Analysis or None
        Set when the job has finished.
    """

    kind = "analysis"

    def __init__(
        self,
        correspondence: Correspondence,
        meshes: tuple[TriMesh, TriMesh],
        options: GMDSOptions,
        oracles: OracleCache,
        truth: GroundTruth | None,
    ) -> None:
        self.correspondence = correspondence
        self.analysis: Analysis | None = None
        self._meshes, self._options, self._cache, self._truth = meshes, options, oracles, truth

    def steps(self) -> Generator[IterationReport, None, AnalysisJob]:
        """The job's generator; returns the job itself."""
        oracles = yield from _oracle_reports(self._cache, self._meshes, self._options.geodesics)
        self.analysis = yield from analyse(
            self.correspondence, *oracles, self._truth, self._options.neighbours
        )
        return self


class SolveJob:
    """A GMDS run followed by the analysis of its result.

    Attributes
    ----------
    problem : GMDSProblem
    options : GMDSOptions
    correspondence : Correspondence or None
        Set once the solver has returned (a cancel during the analysis keeps it).
    analysis : Analysis or None
    last_report : IterationReport or None
        The last report that carried points, repair trials left out (the last good state if
        the run stops).
    """

    kind = "solve"

    def __init__(
        self, problem: GMDSProblem, options: GMDSOptions, oracles: OracleCache, truth: GroundTruth | None
    ) -> None:
        self.problem = problem
        self.options = options
        self.correspondence: Correspondence | None = None
        self.analysis: Analysis | None = None
        self.last_report: IterationReport | None = None
        self._level_start: IterationReport | None = None
        self._cache, self._truth = oracles, truth

    def steps(self) -> Generator[IterationReport, None, SolveJob]:
        """The job's generator; returns the job itself."""
        meshes = (self.problem.source, self.problem.target)
        oracles = yield from _oracle_reports(self._cache, meshes, self.options.geodesics)
        solver = iter_match(self.problem, self.options, target_oracle=oracles[1])
        try:
            while True:
                try:
                    report = next(solver)
                except StopIteration as finished:
                    self.correspondence = finished.value
                    break
                if report.points is not None and report.stage != "repair":  # a repair trial may be worse
                    last = self.last_report
                    if last is None or (last.stage, last.level) != (report.stage, report.level):
                        self._level_start = report
                    self.last_report = report
                yield report
        finally:
            solver.close()  # a cancel (GeneratorExit here) closes the core's generator too
        self.analysis = yield from analyse(
            self.correspondence, *oracles, self._truth, self.options.neighbours
        )
        return self

    def partial(self) -> Correspondence | None:
        """The last good state of a stopped run, as a one-level correspondence (None before any)."""
        report = self.last_report
        if report is None:
            return None
        n = len(report.source_vertices)
        start = self._level_start.points if self._level_start is not None else report.points
        record = LevelRecord(
            np.asarray(report.source_vertices),
            start,
            report.points,
            report.stress,
            report.distortion,
            report.iteration,
        )
        return Correspondence(
            source_vertices=np.asarray(report.source_vertices, dtype=np.int64),
            target_points=report.points,
            stress=report.stress,
            distortion=report.distortion,
            weights=np.ones((n, n)),
            levels=(record,),
        )
