"""The superimposed view's panel: the view, how the target is placed, and the link-lines switch.

Keeps the view in step with the document while it is shown: a new mesh, result or analysis,
or a changed placement, redraws it (the placement and the lines come from
:mod:`app.model.superimposition`).
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Signal
from PySide6.QtWidgets import QCheckBox, QComboBox, QDoubleSpinBox, QHBoxLayout, QLabel, QVBoxLayout, QWidget

from gmds_core import GMDSError

from ..model.document import Document
from ..model.superimposition import ALIGNMENTS, MAX_LINES, link_segments, placed_target
from ..views.overlay_view import OverlayView

__all__ = ["AXES", "OverlayPanel"]

#: directions of the offset
AXES = {"x": 0, "y": 1, "z": 2}
#: the offset starts at none: the target right over the source
DEFAULT_OFFSET = 0.0


class OverlayPanel(QWidget):
    """A superimposed view of the document's source and target.

    Parameters
    ----------
    document : Document

    Signals
    -------
    message(str)
        Why the chosen placement could not be used.
    """

    message = Signal(str)

    def __init__(self, document: Document) -> None:
        super().__init__()
        self._doc = document
        self.view = OverlayView(self)
        self.align_combo = QComboBox()
        for key, text in ALIGNMENTS.items():
            self.align_combo.addItem(text, key)
        self.offset_spin = QDoubleSpinBox()
        self.offset_spin.setRange(-3.0, 3.0)
        self.offset_spin.setSingleStep(0.05)
        self.offset_spin.setDecimals(2)
        self.offset_spin.setValue(DEFAULT_OFFSET)
        self.offset_spin.setSuffix(" x diagonal")
        self.offset_spin.setToolTip("shift of the target, as a share of the source's bounding-box diagonal")
        self.axis_combo = QComboBox()
        for axis in AXES:
            self.axis_combo.addItem(axis, axis)
        self.lines_box = QCheckBox(f"link lines (samples to their images, at most {MAX_LINES})")
        self.lines_box.setChecked(True)
        self.note = QLabel("")
        self.note.setWordWrap(True)
        row = QHBoxLayout()
        row.addWidget(self.align_combo, 1)
        row.addWidget(QLabel(" offset "))
        row.addWidget(self.offset_spin)
        row.addWidget(self.axis_combo)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.view, 1)
        layout.addLayout(row)
        layout.addWidget(self.lines_box)
        layout.addWidget(self.note)
        self.align_combo.currentIndexChanged.connect(lambda _i: self.refresh(refit=True))
        self.offset_spin.valueChanged.connect(lambda _v: self.refresh(refit=True))
        self.axis_combo.currentIndexChanged.connect(lambda _i: self.refresh(refit=True))
        self.lines_box.toggled.connect(lambda _on: self.refresh())
        document.mesh_changed.connect(lambda _role: self._refresh_if_shown())
        document.result_changed.connect(self._refresh_if_shown)

    def set_placement(self, alignment: str, offset: float, axis: str = "x") -> None:
        """Choose how the target is placed: an :data:`ALIGNMENTS` key, then a shift along an axis."""
        if alignment not in ALIGNMENTS or axis not in AXES:
            raise ValueError(f"alignment one of {', '.join(ALIGNMENTS)} and axis one of x, y, z, "
                             f"not {alignment!r} and {axis!r}")
        for widget in (self.align_combo, self.offset_spin, self.axis_combo):
            widget.blockSignals(True)
        self.align_combo.setCurrentIndex(self.align_combo.findData(alignment))
        self.offset_spin.setValue(offset)
        self.axis_combo.setCurrentIndex(self.axis_combo.findData(axis))
        for widget in (self.align_combo, self.offset_spin, self.axis_combo):
            widget.blockSignals(False)
        self.refresh(refit=True)

    def offset(self) -> np.ndarray:
        """(3,) float: the target's shift in world units."""
        source = self._doc.mesh("source")
        diagonal = 1.0 if source is None else float(np.linalg.norm(np.ptp(source.vertices, axis=0))) or 1.0
        shift = np.zeros(3)
        shift[AXES[self.axis_combo.currentData()]] = self.offset_spin.value() * diagonal
        return shift

    def _refresh_if_shown(self) -> None:
        if self.isVisible():
            self.refresh()

    def refresh(self, refit: bool = False) -> None:
        """Redraw both meshes at their placement and the link lines (``refit``: fit them in the view)."""
        doc = self._doc
        source, target, result, analysis = doc.mesh("source"), doc.mesh("target"), doc.result, doc.analysis
        if source is None or target is None:
            self.view.show_meshes(source, target, None)
            self.view.set_links(None, None)
            self.note.setText("open a source and a target mesh")
            return
        alignment = self.align_combo.currentData()
        dense = None if analysis is None else analysis.dense
        try:
            placed = placed_target(source, target, alignment, self.offset(), result, dense)
            note = f"target {ALIGNMENTS[alignment]}"
        except GMDSError as exc:
            placed = placed_target(source, target, "centres", self.offset())
            note = f"centres matched: {exc}"
            self.message.emit(f"superimposed view: {exc}")
        self.view.show_meshes(source, target, placed, refit)
        if self.lines_box.isChecked() and result is not None:
            starts, ends = link_segments(source, target, placed, result)
            self.view.set_links(starts, ends)
            note += f"; {len(starts)} link lines"
        else:
            self.view.set_links(None, None)
            if self.lines_box.isChecked():
                note += "; link lines once there is a result (F5)"
        self.note.setText(note)

    def showEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """Draw the current state when the panel comes into sight."""
        super().showEvent(event)
        self.refresh()
