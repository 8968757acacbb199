"""Progress of a run (bar by level and iteration, live stress plot) and the log."""

from __future__ import annotations

import time

from PySide6.QtWidgets import QHBoxLayout, QLabel, QPlainTextEdit, QProgressBar, QVBoxLayout, QWidget

from gmds_core import IterationReport

from ..views.stress_plot import StressPlot

__all__ = ["ProgressPanel", "progress_fraction"]


def progress_fraction(report: IterationReport, max_iterations: int, probe_levels: int = 3) -> float:
    """Share of the run done, counting levels equally and iterations within a level.

    While the automatic start probes its coarse hypotheses (each over the first ``probe_levels``
    levels) those levels' share is split between the hypotheses, so the bar never goes back
    from one hypothesis to the next.

    Parameters
    ----------
    report : IterationReport
    max_iterations : int
        Iteration budget of one level.
    probe_levels : int
        Levels each hypothesis is probed over (``GMDSOptions.probe_levels``).

    Returns
    -------
    float in [0, 1]
    """
    if report.n_levels <= 0 or report.level <= 0:
        return 0.0
    if report.stage == "dense" or report.stage == "analysis":
        return 1.0
    iterating = report.stage == "optimize" or report.n_hypotheses > 0
    within = min(report.iteration / max(max_iterations, 1), 1.0) if iterating else 0.0
    if report.n_hypotheses > 0:
        probed = max(1, min(probe_levels, report.n_levels))
        share = min((report.level - 1 + within) / probed, 1.0)
        return (report.hypothesis - 1 + share) / report.n_hypotheses * probed / report.n_levels
    return min((report.level - 1 + within) / report.n_levels, 1.0)


class ProgressPanel(QWidget):
    """A progress bar, the stage, a live stress plot and a log."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.bar = QProgressBar()
        self.bar.setRange(0, 1000)
        self.bar.setFormat("idle")
        self.bar.setTextVisible(True)
        self.stage = QLabel("")
        self.plot = StressPlot()
        self.log_view = QPlainTextEdit()
        self.log_view.setReadOnly(True)
        self.log_view.setMaximumBlockCount(5000)
        left = QVBoxLayout()
        left.addWidget(self.bar)
        left.addWidget(self.stage)
        left.addWidget(self.log_view, 1)
        layout = QHBoxLayout(self)
        layout.addLayout(left, 3)
        layout.addWidget(self.plot, 2)
        self._max_iterations = 100
        self._probe_levels = 3
        self._started = 0.0
        self._last_message = ""

    def log(self, text: str) -> None:
        """Append a time-stamped line to the log."""
        self.log_view.appendPlainText(f"{time.strftime('%H:%M:%S')}  {text}")

    def log_text(self) -> str:
        """Everything logged so far."""
        return self.log_view.toPlainText()

    def start(self, max_iterations: int, what: str, probe_levels: int = 3) -> None:
        """A job starts (``max_iterations`` a level, hypotheses probed over ``probe_levels`` levels)."""
        self._max_iterations = max_iterations
        self._probe_levels = probe_levels
        self._last_message = ""
        self._started = time.perf_counter()
        self.bar.setValue(0)
        self.bar.setFormat(f"{what}: starting")
        if what == "solve":
            self.plot.reset()

    def add_reports(self, reports: list[IterationReport]) -> None:
        """Show progress reports (all go to the plot, the last to the bar)."""
        for report in reports:
            self.plot.add_report(report)
            if report.message and report.message != self._last_message:  # a trial's steps share one
                self.log(report.message)
            self._last_message = report.message
        report = reports[-1]
        self.bar.setValue(round(1000 * progress_fraction(report, self._max_iterations, self._probe_levels)))
        if report.n_hypotheses:
            self.bar.setFormat(f"hypothesis {report.hypothesis} of {report.n_hypotheses} · level {report.level}"
                               f"/{report.n_levels} · iteration {report.iteration} · %p%")
        elif report.n_levels:
            self.bar.setFormat(f"level {report.level}/{report.n_levels} · iteration {report.iteration} · %p%")
        else:
            self.bar.setFormat(report.stage)
        text = report.stage
        if report.stage in ("initialization", "optimize"):
            text += f": {report.n_points} points, stress {report.stress:.4g}, step {report.step:.3g}"
        elif report.message:
            text += f": {report.message}"
        self.stage.setText(text)

    def clear_run(self) -> None:
        """Forget the last run's display (its bar, stage and stress curve); the log stays."""
        self.plot.reset()
        self.bar.setValue(0)
        self.bar.setFormat("idle")
        self.stage.setText("")

    def finish(self, outcome: str) -> None:
        """A job ended (``outcome`` shown in the bar)."""
        seconds = time.perf_counter() - self._started
        self.bar.setFormat(f"{outcome} ({seconds:.1f} s)")
        if outcome == "done":
            self.bar.setValue(1000)
