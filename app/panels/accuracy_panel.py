"""Accuracy against ground truth: the cumulative error curve and its summary; the result's own figures,
doubts, and how much of the source has no image on a target with parts missing."""

from __future__ import annotations

import html

from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget

from ..model.analysis import ERROR_CURVE_MAX, error_curve
from ..model.document import Document
from ..model.unmatched import unmatched_summary, unmatched_vertices
from ..views.line_plot import LinePlot
from ..views.palette import NO_IMAGE_RGB

__all__ = ["AccuracyPanel"]


class AccuracyPanel(QWidget):
    """Share of points with geodesic error below t, for t in [0, 0.25] (Kim et al. 2011)."""

    def __init__(self, document: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._doc = document
        self.plot = LinePlot("error curve", "geodesic error / sqrt(area)", "share of points")
        self.plot.x_range = (0.0, ERROR_CURVE_MAX)
        self.plot.y_range = (0.0, 1.0)
        self.plot.colour.setRgb(255, 170, 60)
        self.summary = QLabel("no ground truth")
        self.summary.setWordWrap(True)
        self.quality = QLabel("")
        self.quality.setWordWrap(True)
        self.quality.setToolTip(
            "Figures of the result that need no ground truth: the RMS pair residual over the square root "
            "of the target's area, and whether the map keeps the surface's orientation (+1) or mirrors it "
            "(-1); on a target with parts missing, the share of the source with no image there (grey on the "
            "source view)"
        )
        layout = QVBoxLayout(self)
        layout.addWidget(self.quality)
        layout.addWidget(self.summary)
        layout.addWidget(self.plot, 1)
        document.result_changed.connect(self.refresh)
        document.truth_changed.connect(self.refresh)

    def refresh(self) -> None:
        """Show the current result's errors, if there is a ground truth."""
        analysis, spec = self._doc.analysis, self._doc.truth_spec
        self._show_quality()
        if spec is None:
            self.summary.setText("no ground truth (Solve > Ground truth)")
            self.plot.clear()
        elif analysis is None or analysis.errors is None:
            self.summary.setText(f"ground truth: {spec}; run the solver to see the errors")
            self.plot.clear()
        else:
            report = analysis.error_report
            n = len(analysis.errors)
            where = f"at the {n} samples" if analysis.errors_at_samples else f"at {n} template points (dense map)"
            self.summary.setText(f"ground truth: {spec}, errors {where}\n" + "\n".join(report.lines()))
            self.plot.set_data(*error_curve(analysis.errors))

    def _show_quality(self) -> None:
        """The result's unitless figures, its doubts in red, and the share of the source with no image."""
        result = self._doc.result
        quality = None if result is None else result.quality
        lines = []
        if quality is not None:
            lines.append(f"relative distortion {quality.relative_distortion:.4f}, "
                         f"orientation agreement {quality.orientation:+.2f}")
            if quality.doubtful:
                doubts = "<br>".join(html.escape(d) for d in quality.doubts)
                lines.append(f"<span style='color:#e04040'><b>Doubtful map:</b> {doubts}</span>")
        source = self._doc.mesh("source")
        no_image = "" if source is None else unmatched_summary(unmatched_vertices(result, source.n_vertices))
        if no_image:
            swatch = "#" + "".join(f"{c:02x}" for c in NO_IMAGE_RGB)  # the grey of the source view
            lines.append(f"<span style='color:{swatch}'>&#9632;</span> <b>No image:</b> {html.escape(no_image)}")
        self.quality.setText("<br>".join(lines))
