"""The ensemble panel (Section 5): collect shapes, show their average, a caricature, PCA shapes.

Shapes are drawn on the source view (they live on its vertices): the average, one shape
exaggerated against the average by the caricature amount (0 the average, 1 the shape, > 1 a
caricature), or the average moved along the first principal components by the PCA sliders
(in standard deviations of the ensemble).
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QComboBox,
    QFormLayout,
    QGridLayout,
    QLabel,
    QListWidget,
    QPushButton,
    QSlider,
    QWidget,
)

from gmds_core import GMDSError

from ..model.ensemble_shapes import EnsembleShapes
from ..views.shape_display import ShapeDisplay

__all__ = ["PCA_SLIDERS", "SHOW_MODES", "EnsemblePanel"]

#: principal components that get a slider
PCA_SLIDERS = 3
#: what the panel can draw on the source view
SHOW_MODES = {
    "none": "nothing (the source)",
    "average": "average",
    "caricature": "caricature",
    "pca": "PCA shape",
}
OWNER = "ensemble"


def _slider(lo: int, hi: int, value: int, tip: str) -> QSlider:
    slider = QSlider(Qt.Orientation.Horizontal)
    slider.setRange(lo, hi)
    slider.setValue(value)
    slider.setToolTip(tip)
    return slider


class EnsemblePanel(QWidget):
    """List of shapes, add/remove buttons, what to show, caricature amount and PCA sliders.

    Parameters
    ----------
    shapes : EnsembleShapes
    display : ShapeDisplay

    Signals
    -------
    add_target_requested(), add_source_requested(), add_files_requested(), remove_requested(),
    clear_requested(), export_requested()
        The buttons; the window turns them into undoable edits or file dialogs.
    message(str)
    """

    add_target_requested = Signal()
    add_source_requested = Signal()
    add_files_requested = Signal()
    remove_requested = Signal()
    clear_requested = Signal()
    export_requested = Signal()
    message = Signal(str)

    def __init__(self, shapes: EnsembleShapes, display: ShapeDisplay) -> None:
        super().__init__()
        self.shapes, self._display = shapes, display
        self.list = QListWidget()
        self.list.setMaximumHeight(110)
        buttons = QGridLayout()
        for i, (text, signal) in enumerate(
            (
                ("Add target (through the map)", self.add_target_requested),
                ("Add source", self.add_source_requested),
                ("Add meshes…", self.add_files_requested),
                ("Remove selected", self.remove_requested),
                ("Clear", self.clear_requested),
                ("Export shown shape (OBJ)…", self.export_requested),
            )
        ):
            button = QPushButton(text)
            button.clicked.connect(signal)
            buttons.addWidget(button, i // 2, i % 2)
        self.show_combo = QComboBox()
        for key, text in SHOW_MODES.items():
            self.show_combo.addItem(text, key)
        self.caricature_of = QComboBox()
        self.caricature_of.setToolTip("the shape to exaggerate against the average")
        self.amount = _slider(0, 300, 150, "caricature amount: 0 the average, 1 the shape, > 1 exaggerated")
        self.amount_label = QLabel()
        self.pca_sliders = [
            _slider(-300, 300, 0, f"component {i + 1}, in standard deviations") for i in range(PCA_SLIDERS)
        ]
        self.pca_labels = [QLabel() for _ in range(PCA_SLIDERS)]
        form = QFormLayout(self)
        form.addRow(self.list)
        form.addRow(buttons)
        form.addRow("show", self.show_combo)
        form.addRow("caricature of", self.caricature_of)
        form.addRow(self.amount_label, self.amount)
        for label, slider in zip(self.pca_labels, self.pca_sliders, strict=True):
            form.addRow(label, slider)
        self.show_combo.currentIndexChanged.connect(lambda _i: self.redraw())
        self.caricature_of.currentIndexChanged.connect(lambda _i: self._show_mode("caricature"))
        self.amount.valueChanged.connect(lambda _v: self._show_mode("caricature"))
        for slider in self.pca_sliders:
            slider.valueChanged.connect(lambda _v: self._show_mode("pca"))
        shapes.changed.connect(self._on_shapes_changed)
        display.owner_changed.connect(self._on_owner_changed)
        self._on_shapes_changed()

    # --------------------------------------------------------------- state
    @property
    def mode(self) -> str:
        """What is shown: a key of :data:`SHOW_MODES`."""
        return self.show_combo.currentData()

    def set_mode(self, mode: str) -> None:
        """Show the average, a caricature, a PCA shape, or nothing."""
        self.show_combo.setCurrentIndex(self.show_combo.findData(mode))
        self.redraw()

    def set_amount(self, amount: float) -> None:
        """Caricature amount (0..3) and show the caricature."""
        self.amount.setValue(round(amount * 100))
        self._show_mode("caricature")

    def set_pca(self, component: int, value: float) -> None:
        """Coefficient of one component, in standard deviations (-3..3), and show the PCA shape."""
        self.pca_sliders[component].setValue(round(value * 100))
        self._show_mode("pca")

    def pca_coefficients(self) -> np.ndarray:
        """(PCA_SLIDERS,) float: the sliders in standard deviations."""
        return np.array([s.value() / 100 for s in self.pca_sliders])

    def selected_index(self) -> int | None:
        """The selected entry of the list, or None."""
        row = self.list.currentRow()
        return row if row >= 0 else None

    # -------------------------------------------------------------- shapes
    def shown_positions(self) -> tuple[np.ndarray, str]:
        """The (M, 3) positions the current mode draws, and their title.

        Raises
        ------
        GMDSError
            With an empty ensemble, or with the mode "none".
        """
        ensemble = self.shapes.ensemble()
        mode = self.mode
        if mode == "average":
            return ensemble.average(), f"average of {len(ensemble.shapes)} shapes"
        if mode == "caricature":
            index = max(self.caricature_of.currentIndex(), 0)
            name, positions = self.shapes.entries[index]
            amount = self.amount.value() / 100
            return ensemble.caricature(positions, amount), f"caricature of {name}, amount {amount:.2f}"
        if mode == "pca":
            basis = self.shapes.basis()
            c = self.pca_coefficients()[: len(basis.std)]
            shown = ", ".join(f"{v:+.2f}" for v in c)
            return basis.synthesize(c), f"average + PCA ({shown}) std"
        raise GMDSError("choose what to show: the average, a caricature or a PCA shape")

    def redraw(self) -> None:
        """Draw the current mode's shape on the source view (or give the view back)."""
        self.amount_label.setText(f"amount {self.amount.value() / 100:.2f}")
        if self.mode == "none" or not self.shapes.entries:
            self._display.release(OWNER)
            return
        try:
            positions, title = self.shown_positions()
        except GMDSError as exc:
            self.message.emit(f"ensemble: {exc}")
            return
        self._display.show(OWNER, positions, title)

    def _show_mode(self, mode: str) -> None:
        if self.mode != mode:
            self.show_combo.blockSignals(True)
            self.show_combo.setCurrentIndex(self.show_combo.findData(mode))
            self.show_combo.blockSignals(False)
        self.redraw()

    def _on_shapes_changed(self) -> None:
        names = self.shapes.names()
        self.list.clear()
        self.list.addItems(names)
        self.caricature_of.blockSignals(True)
        current = self.caricature_of.currentIndex()
        self.caricature_of.clear()
        self.caricature_of.addItems(names)
        self.caricature_of.setCurrentIndex(min(max(current, 0), len(names) - 1) if names else -1)
        self.caricature_of.blockSignals(False)
        std = self.shapes.basis().std if names else np.zeros(0)
        explained = self.shapes.basis().explained if names else np.zeros(0)
        for i, (label, slider) in enumerate(zip(self.pca_labels, self.pca_sliders, strict=True)):
            usable = bool(i < len(std) and std[i] > 1e-12)
            slider.setEnabled(usable)
            label.setText(f"PC {i + 1} ({explained[i]:.0%})" if usable else f"PC {i + 1} (none)")
        if self._display.owner == OWNER or self.mode != "none":
            self.redraw()

    def _on_owner_changed(self, owner: str) -> None:
        if owner != OWNER and self.mode != "none":
            self.show_combo.blockSignals(True)
            self.show_combo.setCurrentIndex(self.show_combo.findData("none"))
            self.show_combo.blockSignals(False)
