"""The job of a GMDS run followed by the analysis of its result."""

from __future__ import annotations

from collections.abc import Generator

import numpy as np

from gmds_core import (
    Correspondence,
    GMDSOptions,
    GMDSProblem,
    IterationReport,
    LevelRecord,
    iter_match,
)
from gmds_core.generators import relay
from gmds_core.io.ground_truth import GroundTruth

from ..model.analysis import Analysis, analyse
from ..model.unmatched import unmatched_summary, unmatched_vertices
from .analysis_job import log_error_report
from .oracle_cache import OracleCache, oracle_reports

__all__ = ["SolveJob"]


class SolveJob:
    """A GMDS run followed by the analysis of its result.

    Parameters
    ----------
    problem : GMDSProblem
    options : GMDSOptions
    oracles : OracleCache
    truth : GroundTruth or None
    restore : tuple, optional
        The document's ``(result, analysis, partial)`` before the run, shown again if the run
        stops before it has any state of its own.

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

    label = "solve"

    def __init__(
        self,
        problem: GMDSProblem,
        options: GMDSOptions,
        oracles: OracleCache,
        truth: GroundTruth | None,
        restore: tuple | None = None,
    ) -> None:
        self.problem = problem
        self.options = options
        self.correspondence: Correspondence | None = None
        self.analysis: Analysis | None = None
        self.last_report: IterationReport | None = None
        self._level_start: IterationReport | None = None
        self._cache, self._truth, self._restore = oracles, truth, restore

    def steps(self) -> Generator[IterationReport, None, SolveJob]:
        """The job's generator; returns the job itself."""
        meshes = (self.problem.source, self.problem.target)
        oracles = yield from oracle_reports(self._cache, meshes, self.options.geodesics)
        solver = iter_match(self.problem, self.options, target_oracle=oracles[1])
        try:
            self.correspondence = yield from relay(solver, self._keep_state)
        finally:
            solver.close()  # a cancel (GeneratorExit here) closes the core's generator too
        self.analysis = yield from analyse(
            self.correspondence, *oracles, self._truth, self.options.neighbours
        )
        return self

    def _keep_state(self, report: IterationReport) -> IterationReport:
        """Remember the last report with points (and its level's first); pass it on."""
        if report.points is not None and report.stage != "repair":  # a repair trial may be worse
            last = self.last_report
            if last is None or (last.stage, last.level) != (report.stage, report.level):
                self._level_start = report
            self.last_report = report
        return report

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

    # ------------------------------------------- outcome (GUI thread, see app.jobs)
    def on_started(self, window) -> None:
        """Clear the old result and log what runs."""
        doc = window.document
        doc.set_result(None)
        window.progress.log(
            f"run: {doc.options.n_samples} samples, {doc.options.levels} levels, "
            f"{len(doc.seeds)} seed pairs, "
            f"{int(doc.mask.sum()) if doc.mask is not None else 0} masked vertices"
        )

    def on_reports(self, window, reports: list[IterationReport]) -> None:
        """Show the latest points on the views while the run goes on."""
        latest = reports[-1]
        if latest.points is not None:
            window.document.set_live(latest)

    def on_finished(self, window) -> None:
        """Give the result and its views to the document; log its quality, what has no image, and its error."""
        corr = self.correspondence
        window.document.set_result(corr, self.analysis)
        window.progress.log(
            f"done: {len(corr.source_vertices)} points, stress {corr.stress:.4g}, "
            f"distortion {corr.distortion:.4g}, {len(corr.levels)} levels"
        )
        said = []
        if corr.quality is not None:
            window.progress.log(corr.quality.summary())
            if corr.quality.doubtful:
                said.append("The map is doubtful: see the Accuracy panel")
        no_image = unmatched_summary(unmatched_vertices(corr, self.problem.source.n_vertices))
        if no_image:
            window.progress.log(no_image)
            said.append(no_image)
        if said:
            window.show_message("; ".join(said))
        log_error_report(window, self.analysis)

    def on_stopped(self, window, outcome: str) -> None:
        """Keep the last good state: the solver's result, else the last iterate, else what was shown."""
        doc = window.document
        if self.correspondence is not None:
            doc.set_result(self.correspondence, None)
        elif self.partial() is not None:
            doc.set_result(self.partial(), None, partial=True)
        elif self._restore is not None:
            doc.set_result(*self._restore)
