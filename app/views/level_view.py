"""Multiresolution view (Fig. 11): per level, source samples, their start and result on the target.

Styles: source samples white spheres, initialization green spheres, optimized result blue
crosses. During a run the current level's samples and moving points are drawn live.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QCheckBox, QLabel, QSlider, QVBoxLayout, QWidget

from gmds_core import LevelRecord

from ..model.document import Document
from .mesh_view import MeshView
from .palette import INITIAL_RGB, RESULT_RGB, SAMPLE_RGB

__all__ = ["CROSS_SIZE", "SAMPLE_SIZE", "LevelPanel"]

#: half arm of the result crosses, as a share of the mesh diagonal
CROSS_SIZE = 0.022
#: diameter in pixels of the sample and initialization spheres
SAMPLE_SIZE = 15


class LevelPanel(QWidget):
    """A level slider with the level's point count and stress, drawing the level on both views.

    Parameters
    ----------
    document : Document
    views : dict of str -> MeshView
    """

    def __init__(self, document: Document, views: dict[str, MeshView], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._doc, self._views = document, views
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(1, 1)
        self.slider.setEnabled(False)
        self.slider.setTickPosition(QSlider.TickPosition.TicksBelow)
        self.slider.setToolTip("Resolution level (PgUp / PgDown)")
        self.show_box = QCheckBox("Show levels on the views")
        self.show_box.setChecked(True)
        self.label = QLabel("no result yet")
        self.label.setWordWrap(True)
        self.label.setMinimumHeight(4 * self.label.fontMetrics().height())
        legend = QLabel(
            "<span style='color:#fff'>&#9679; source samples</span> &nbsp; "
            "<span style='color:#1ad933'>&#9679; initialization</span> &nbsp; "
            "<span style='color:#4d7dff'>&#10010; optimized</span>"
        )
        legend.setStyleSheet("background: #262a33; padding: 4px;")
        layout = QVBoxLayout(self)
        for widget in (self.show_box, self.slider, self.label, legend):
            layout.addWidget(widget)
        layout.addStretch(1)
        self.slider.valueChanged.connect(self.redraw)
        self.show_box.toggled.connect(self.redraw)
        document.result_changed.connect(self._on_result_changed)
        document.live_changed.connect(self._on_live)
        document.mesh_changed.connect(lambda _role: self.redraw())

    @property
    def levels(self) -> tuple[LevelRecord, ...]:
        """Levels of the current result."""
        result = self._doc.result
        return result.levels if result is not None else ()

    def level(self) -> int:
        """Selected level (1-based)."""
        return self.slider.value()

    def set_level(self, level: int) -> None:
        """Select a level (clamped)."""
        self.slider.setValue(max(self.slider.minimum(), min(level, self.slider.maximum())))

    def step(self, delta: int) -> None:
        """Select the previous (-1) or next (+1) level."""
        self.set_level(self.level() + delta)

    def _on_result_changed(self) -> None:
        count = len(self.levels)
        self.slider.blockSignals(True)
        self.slider.setRange(1, max(count, 1))
        self.slider.setValue(max(count, 1))
        self.slider.blockSignals(False)
        self.slider.setEnabled(count > 1)
        self.redraw()

    def _clear(self) -> None:
        for view, name in (
            (self._views["source"], "samples"),
            (self._views["target"], "initial"),
            (self._views["target"], "result"),
        ):
            view.remove_overlay(name, render=False)

    def redraw(self) -> None:
        """Draw the selected level (or nothing) on both views."""
        source, target = self._doc.mesh("source"), self._doc.mesh("target")
        levels = self.levels
        if not levels or source is None or target is None:
            self.label.setText(
                "no result yet: press Run (F5)" if self._doc.live is None else self.label.text()
            )
            if self._doc.live is None:
                self._clear()
                for view in self._views.values():
                    view.render()
            return
        record = levels[self.level() - 1]
        partial = " (cancelled run: last state)" if self._doc.result_partial else ""
        self.label.setText(
            f"level {self.level()} of {len(levels)}{partial}: {len(record.source_vertices)} points, "
            f"stress {record.stress:.4g}, distortion {record.distortion:.4g}, "
            f"{record.iterations} iterations"
        )
        if not self.show_box.isChecked():
            self._clear()
        else:
            src_view, tgt_view = self._views["source"], self._views["target"]
            src_view.set_overlay(
                "samples", source.vertices[record.source_vertices], SAMPLE_RGB, size=SAMPLE_SIZE, render=False
            )
            tgt_view.set_overlay(
                "initial", record.initial.to_cartesian(target), INITIAL_RGB, size=SAMPLE_SIZE, render=False
            )
            tgt_view.set_overlay(
                "result",
                record.final.to_cartesian(target),
                RESULT_RGB,
                style="crosses",
                size=CROSS_SIZE,
                render=False,
            )
        for view in self._views.values():
            view.render()

    def _on_live(self) -> None:
        report = self._doc.live
        source, target = self._doc.mesh("source"), self._doc.mesh("target")
        if report is None or report.points is None or source is None or target is None:
            return
        self.label.setText(
            f"running: {report.stage} level {report.level} of {report.n_levels}, {report.n_points} points, "
            f"iteration {report.iteration}, stress {report.stress:.4g}"
        )
        self._views["target"].remove_overlay("initial", render=False)
        self._views["source"].set_overlay(
            "samples", source.vertices[report.source_vertices], SAMPLE_RGB, size=SAMPLE_SIZE
        )
        self._views["target"].set_overlay(
            "result", report.points.to_cartesian(target), RESULT_RGB, style="crosses", size=CROSS_SIZE
        )
