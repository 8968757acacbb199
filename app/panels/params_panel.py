"""The parameters of a run: samples, levels, p, optimizer, iterations, geodesic method, commute
term, basin escapes."""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QCheckBox, QComboBox, QFormLayout, QSpinBox, QWidget

from gmds_core import GMDSError, GMDSOptions

__all__ = ["ParametersPanel"]

OPTIMIZER_NAMES = {"cg": "conjugate gradients", "steepest": "steepest descent", "block": "block coordinates"}
GEODESIC_NAMES = {"fmm": "fast marching", "heat": "heat method"}


class ParametersPanel(QWidget):
    """A form for the main :class:`GMDSOptions` fields; the others keep their values.

    Signals
    -------
    changed()
        A field was edited (by the user or by :meth:`set_options`).
    """

    changed = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._base = GMDSOptions()
        self.samples = QSpinBox()
        self.samples.setRange(3, 100000)
        self.samples.setToolTip("Source samples N at the finest level")
        self.levels = QSpinBox()
        self.levels.setRange(1, 20)
        self.levels.setToolTip("Multiresolution levels R (Fig. 11)")
        self.p = QComboBox()
        self.p.setEditable(True)
        self.p.addItems(["2", "1", "inf"])
        self.p.setToolTip("Stress exponent p >= 1; 'inf' minimizes the largest distortion (eq. 3)")
        self.optimizer = QComboBox()
        for key, name in OPTIMIZER_NAMES.items():
            self.optimizer.addItem(name, key)
        self.iterations = QSpinBox()
        self.iterations.setRange(0, 100000)
        self.iterations.setToolTip("Optimizer iterations per level")
        self.geodesics = QComboBox()
        for key, name in GEODESIC_NAMES.items():
            self.geodesics.addItem(name, key)
        self.commute = QCheckBox("add commute-time stress")
        self.commute.setToolTip(
            "Add the stress of commute-time distances, which poses distort less than long geodesics "
            "(off: the paper's geodesic stress alone; never used with a lip mask)"
        )
        self.escapes = QCheckBox("re-seat regions, re-align layout")
        self.escapes.setToolTip(
            "After the first level of 48 points, put back regions that carry several times the median "
            "stress and re-align the layout in the commute-time coordinates; each is kept only where the "
            "stress falls (automatic mode only, the re-alignment with the commute-time stress only)"
        )
        self.refine = QCheckBox("refine the map of every vertex")
        self.refine.setToolTip(
            "After GMDS, refine the dense map in the Laplacian eigenbases (ZoomOut-style spectral "
            "upsampling; on vertices unless the target is coarser); masked vertices keep their eq. (6) images"
        )
        form = QFormLayout(self)
        form.addRow("Samples", self.samples)
        form.addRow("Levels", self.levels)
        form.addRow("Stress p", self.p)
        form.addRow("Optimizer", self.optimizer)
        form.addRow("Iterations / level", self.iterations)
        form.addRow("Geodesics", self.geodesics)
        form.addRow("Global layout", self.commute)
        form.addRow("Basin escapes", self.escapes)
        form.addRow("Dense map", self.refine)
        for spin in (self.samples, self.levels, self.iterations):
            spin.valueChanged.connect(self.changed)
        for combo in (self.optimizer, self.geodesics):
            combo.currentIndexChanged.connect(self.changed)
        self.p.currentTextChanged.connect(self.changed)
        for box in (self.commute, self.escapes, self.refine):
            box.toggled.connect(self.changed)
        self.set_options(self._base)

    def set_options(self, options: GMDSOptions) -> None:
        """Show these options in the form."""
        self._base = options
        self.samples.setValue(options.n_samples)
        self.levels.setValue(options.levels)
        self.p.setCurrentText("inf" if options.p == float("inf") else f"{options.p:g}")
        self.optimizer.setCurrentIndex(self.optimizer.findData(options.optimizer))
        self.iterations.setValue(options.max_iterations)
        self.geodesics.setCurrentIndex(self.geodesics.findData(options.geodesics))
        self.commute.setChecked(options.uses_commute_time)
        self.escapes.setChecked(options.uses_basin_escapes)
        self.refine.setChecked(options.refine)

    def options(self) -> GMDSOptions:
        """The options in the form.

        Raises
        ------
        GMDSError
            When p is not a number or a combination is invalid (message from the core).
        """
        text = self.p.currentText().strip().lower()
        try:
            p = float("inf") if text in ("inf", "infinity", "∞") else float(text)
        except ValueError:
            raise GMDSError(f"stress p must be a number >= 1 or 'inf', got {text!r}") from None
        return replace(
            self._base.with_commute_time(self.commute.isChecked()).with_basin_escapes(self.escapes.isChecked()),
            n_samples=self.samples.value(),
            levels=self.levels.value(),
            p=p,
            optimizer=self.optimizer.currentData(),
            max_iterations=self.iterations.value(),
            geodesics=self.geodesics.currentData(),
            dense=True,  # the views show the map of every vertex: the solver computes (and refines) it
            refine=self.refine.isChecked(),
        )
