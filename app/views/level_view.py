"""Multiresolution view (Fig. 11): per level, source samples, their start and result on the target.

Styles: source samples white spheres, initialization green spheres, optimized result blue
crosses. During a run the current level's samples and moving points are drawn live. Each kind
has its own toggle and all share a size; once a run is done the initialization spheres (which
would hide the crosses) are off and the markers drawn smaller, so the colour modes show through.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QCheckBox, QHBoxLayout, QLabel, QSlider, QVBoxLayout, QWidget

from gmds_core import LevelRecord

from ..model.document import Document
from .mesh_view import MeshView
from .palette import INITIAL_RGB, RESULT_RGB, SAMPLE_RGB

__all__ = ["CROSS_SIZE", "MARKER_KINDS", "RESULT_MARKER_SCALE", "SAMPLE_SIZE", "LevelPanel"]

#: half arm of the result crosses, as a share of the mesh diagonal
CROSS_SIZE = 0.022
#: diameter in pixels of the sample and initialization spheres
SAMPLE_SIZE = 15
#: the overlays of a level: (name, view, symbol, what they are, colour as HTML)
MARKER_KINDS = (
    ("samples", "source", "&#9679;", "source samples", "#fff"),
    ("initial", "target", "&#9679;", "initialization", "#1ad933"),
    ("result", "target", "&#10010;", "optimized", "#4d7dff"),
)
#: marker size (per cent of the sizes above) once a run is done: quieter than while it runs
RESULT_MARKER_SCALE = 60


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
        # one toggle a marker kind, in its colour: the legend is the switch
        self.kind_boxes: dict[str, QCheckBox] = {}
        legend = QWidget()
        row = QHBoxLayout(legend)
        row.setContentsMargins(4, 2, 4, 2)
        for name, _view, symbol, words, colour in MARKER_KINDS:
            box = QCheckBox()
            box.setChecked(True)
            box.setToolTip(f"show the markers of the {words}")
            row.addWidget(box)
            label = QLabel(f"<span style='color:{colour}'>{symbol} {words}</span>")
            label.setStyleSheet("background: #262a33; padding: 2px 4px;")  # the views' background
            row.addWidget(label)
            self.kind_boxes[name] = box
            box.toggled.connect(self._on_marker_choice)
        row.addStretch(1)
        self.size_slider = QSlider(Qt.Orientation.Horizontal)
        self.size_slider.setRange(20, 200)
        self.size_slider.setValue(100)
        self.size_slider.setToolTip("Marker size (per cent)")
        size_row = QHBoxLayout()
        size_row.addWidget(QLabel("marker size"))
        size_row.addWidget(self.size_slider, 1)
        layout = QVBoxLayout(self)
        for widget in (self.show_box, self.slider, self.label, legend):
            layout.addWidget(widget)
        layout.addLayout(size_row)
        layout.addStretch(1)
        self.slider.valueChanged.connect(self.redraw)
        self.show_box.toggled.connect(self.redraw)
        self.size_slider.valueChanged.connect(self._on_marker_choice)
        self._markers_chosen = False  # the user's marker choice outlives runs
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

    def shown(self, kind: str) -> bool:
        """Whether the markers of ``kind`` (a name of :data:`MARKER_KINDS`) are drawn."""
        return self.show_box.isChecked() and self.kind_boxes[kind].isChecked()

    def _scale(self) -> float:
        return self.size_slider.value() / 100.0

    def _on_marker_choice(self) -> None:
        self._markers_chosen = True
        self.redraw()

    def _on_result_changed(self) -> None:
        if self._doc.result is not None and not self._doc.result_partial and not self._markers_chosen:
            # a finished run: quieter markers, without the starts that hide the result's crosses
            for widget in (self.kind_boxes["initial"], self.size_slider):
                widget.blockSignals(True)
            self.kind_boxes["initial"].setChecked(False)
            self.size_slider.setValue(RESULT_MARKER_SCALE)
            for widget in (self.kind_boxes["initial"], self.size_slider):
                widget.blockSignals(False)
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
        scale = self._scale()
        markers = {
            "samples": (source.vertices[record.source_vertices], SAMPLE_RGB, "spheres", SAMPLE_SIZE * scale),
            "initial": (record.initial.to_cartesian(target), INITIAL_RGB, "spheres", SAMPLE_SIZE * scale),
            "result": (record.final.to_cartesian(target), RESULT_RGB, "crosses", CROSS_SIZE * scale),
        }
        for name, role, *_legend in MARKER_KINDS:
            view = self._views[role]
            if self.shown(name):
                positions, colour, style, size = markers[name]
                view.set_overlay(name, positions, colour, style=style, size=size, render=False)
            else:
                view.remove_overlay(name, render=False)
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
        scale = self._scale()
        if self.shown("samples"):
            self._views["source"].set_overlay(
                "samples", source.vertices[report.source_vertices], SAMPLE_RGB, size=SAMPLE_SIZE * scale
            )
        if self.shown("result"):
            self._views["target"].set_overlay(
                "result", report.points.to_cartesian(target), RESULT_RGB, style="crosses", size=CROSS_SIZE * scale
            )
