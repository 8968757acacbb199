"""Live stress against iteration, one dashed line at the start of every level."""

from __future__ import annotations

from PySide6.QtWidgets import QWidget

from gmds_core import IterationReport

from .line_plot import LinePlot

__all__ = ["StressPlot"]


class StressPlot(LinePlot):
    """Accumulates the stress of every optimizer report of a run.

    Markers: ``h1``, ``h2``, ... where each coarse hypothesis of the automatic start begins, then
    ``L4``, ``L5``, ... at each level after the probed ones.
    """

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(
            "stress during the run", "iteration (all levels)", "stress (log)", log_y=True, parent=parent
        )
        self._count = 0
        self._level = None

    def reset(self) -> None:
        """Start a new run."""
        self.clear()
        self._count, self._level = 0, None

    def add_report(self, report: IterationReport) -> None:
        """Plot one report (non-optimizer stages are ignored)."""
        if report.stage not in ("initialization", "optimize") or report.points is None:
            return  # stage announcements carry no stress
        # a marker at the start of each probed hypothesis, then of each later level
        key = ("h", report.hypothesis) if report.n_hypotheses else (report.stage, report.level)
        if key != self._level:
            self._level = key
            self.add_marker(self._count, f"h{report.hypothesis}" if report.n_hypotheses else f"L{report.level}")
        self._count += 1
        self.append(self._count, report.stress)
