"""The job that recomputes the views of an existing correspondence."""

from __future__ import annotations

from collections.abc import Generator

from gmds_core import Correspondence, GMDSOptions, IterationReport, TriMesh
from gmds_core.io.ground_truth import GroundTruth

from ..model.analysis import Analysis, analyse
from .oracle_cache import OracleCache, oracle_reports

__all__ = ["AnalysisJob"]


class AnalysisJob:
    """Compute the views of an existing correspondence (after a cancel or a loaded session).

    Attributes
    ----------
    correspondence : Correspondence
    analysis : Analysis or None
        Set when the job has finished.
    """

    label = "analysis"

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
        oracles = yield from oracle_reports(self._cache, self._meshes, self._options.geodesics)
        self.analysis = yield from analyse(
            self.correspondence, *oracles, self._truth, self._options.neighbours
        )
        return self

    # ------------------------------------------- outcome (GUI thread, see app.jobs)
    def on_started(self, window) -> None:
        """Nothing to prepare: the window cleared the old views when it queued the job."""

    def on_reports(self, window, reports: list[IterationReport]) -> None:
        """The reports carry no state of the views."""

    def on_finished(self, window) -> None:
        """Give the views to the document and log the error against the ground truth."""
        window.document.set_analysis(self.correspondence, self.analysis)
        window.progress.log("views of the result recomputed")
        log_error_report(window, self.analysis)

    def on_stopped(self, window, outcome: str) -> None:
        """A stopped analysis leaves the result without views (press Ctrl+Shift+R again)."""


def log_error_report(window, analysis: Analysis | None) -> None:
    """Log the first two lines of the error against the ground truth, if there is one."""
    report = analysis.error_report if analysis is not None else None
    if report is not None:
        window.progress.log("; ".join(report.lines()[:2]))
