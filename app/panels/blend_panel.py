"""The lambda slider of eq. (8): the source view shows the blend of source and target, live.

``s_lambda = (1 - lambda) s + lambda phi(s)`` after the target is rigidly aligned to the
source through the dense map; lambda runs from -1 to 2 (beyond 1 it exaggerates the change).
The blend is prepared once per result (``blend_pair``); moving the slider only evaluates
``Blend.vertices(lam)`` and moves the view's vertices in place. With a texture chosen, the
colours blend too: the source's own texture (or the carried one) towards the target's.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QPushButton,
    QSlider,
    QSpinBox,
    QWidget,
)

from gmds_core import GMDSError
from gmds_core.calculus.blending import Blend, blend_pair
from gmds_core.io.texture_images import read_texture, vertex_texture_colors

from ..model.document import Document
from ..views.palette import to_rgb8
from ..views.shape_display import ShapeDisplay
from ..views.texture_view import TextureView

__all__ = ["LAMBDA_RANGE", "BlendPanel"]

#: the slider's range; it moves in steps of 0.01
LAMBDA_RANGE = (-1.0, 2.0)
OWNER = "blend"


class BlendPanel(QWidget):
    """Slider, spin box and options of the blend; the morph GIF frame range.

    Parameters
    ----------
    document : Document
    display : ShapeDisplay
    texture : TextureView
    colours_on : callable () -> bool
        Whether the texture colour mode is on (then colours blend too).

    Signals
    -------
    message(str)
    export_mesh_requested(), export_gif_requested()
    """

    message = Signal(str)
    export_mesh_requested = Signal()
    export_gif_requested = Signal()

    def __init__(self, document: Document, display: ShapeDisplay, texture: TextureView, colours_on) -> None:
        super().__init__()
        self._doc, self._display, self._texture, self._colours_on = document, display, texture, colours_on
        self._blend: tuple[tuple, Blend] | None = None
        self.show_box = QCheckBox("show the blend on the source view")
        self.align_box = QCheckBox("align rigidly first")
        self.align_box.setChecked(True)
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(round(LAMBDA_RANGE[0] * 100), round(LAMBDA_RANGE[1] * 100))
        self.slider.setToolTip("lambda: 0 the source, 1 the target, > 1 exaggerates (Ctrl+Left/Right)")
        self.spin = QDoubleSpinBox()
        self.spin.setRange(*LAMBDA_RANGE)
        self.spin.setSingleStep(0.05)
        self.spin.setDecimals(2)
        row = QHBoxLayout()
        row.addWidget(self.slider, 1)
        row.addWidget(self.spin)
        self.frames = QSpinBox()
        self.frames.setRange(2, 200)
        self.frames.setValue(11)
        self.frames.setToolTip("frames of the morph animation, lambda from 'from' to 'to'")
        self.gif_from = QDoubleSpinBox()
        self.gif_to = QDoubleSpinBox()
        for box, value in ((self.gif_from, 0.0), (self.gif_to, 1.0)):
            box.setRange(*LAMBDA_RANGE)
            box.setSingleStep(0.1)
            box.setValue(value)
        gif_row = QHBoxLayout()
        for w in (self.gif_from, self.gif_to, self.frames):
            gif_row.addWidget(w)
        self.export_mesh_button = QPushButton("Export blended mesh (OBJ)…")
        self.export_gif_button = QPushButton("Export morph (GIF)…")
        form = QFormLayout(self)
        form.addRow(self.show_box)
        form.addRow("lambda", row)
        form.addRow(self.align_box)
        form.addRow("GIF from, to, frames", gif_row)
        form.addRow(self.export_mesh_button)
        form.addRow(self.export_gif_button)
        self.slider.valueChanged.connect(lambda v: self.set_lambda(v / 100))
        self.spin.valueChanged.connect(self.set_lambda)
        self.show_box.toggled.connect(self._on_show_toggled)
        self.align_box.toggled.connect(lambda _c: self.redraw())
        self.export_mesh_button.clicked.connect(self.export_mesh_requested)
        self.export_gif_button.clicked.connect(self.export_gif_requested)
        display.owner_changed.connect(self._on_owner_changed)
        document.result_changed.connect(self.redraw)
        texture.changed.connect(self.redraw)
        self.lam = 0.0

    # ---------------------------------------------------------------- blend
    def blend(self) -> Blend:
        """The blend of the current pair through the current dense map (prepared once, cached).

        Raises
        ------
        GMDSError
            Without meshes or a dense map.
        """
        source, target, dense = self._doc.mesh("source"), self._doc.mesh("target"), self._texture.dense()
        if source is None or target is None:
            raise GMDSError("open a source and a target mesh first (File > Open)")
        if dense is None:
            raise GMDSError("the blend needs the dense map of a result: press Run (F5) and wait for it")
        textured = self._colours_on()
        key = (id(source), id(target), id(dense), self.align_box.isChecked(), textured and self._texture.kind)
        if self._blend is None or self._blend[0] != key:
            colours = self._end_colours(textured)
            # without texture paths: the live blend needs no image resampling (views show vertex colours)
            blend = blend_pair(
                replace(source, texture_path=None),
                replace(target, texture_path=None),
                dense,
                align=self.align_box.isChecked(),
                source_colors=None if colours is None else colours[0],
                target_colors=None if colours is None else colours[1],
            )
            self._blend = (key, blend)
        return self._blend[1]

    def _end_colours(self, textured: bool) -> tuple[np.ndarray, np.ndarray] | None:
        """Start colours (the source's own texture, else the carried one) and the target's."""
        if not textured:
            return None
        pair = self._texture.pair()
        source = self._doc.mesh("source")
        start = pair.source.colours
        if pair.kind == "own" and source.has_uv and source.texture_path is not None:
            start = vertex_texture_colors(source, read_texture(source.texture_path))
        return start, pair.target.colours

    def set_lambda(self, lam: float) -> None:
        """Move the slider to ``lam`` and, when the blend is shown, redraw at once."""
        lam = float(np.clip(lam, *LAMBDA_RANGE))
        self.lam = lam
        for widget, value in ((self.slider, round(lam * 100)), (self.spin, lam)):
            widget.blockSignals(True)
            widget.setValue(value)
            widget.blockSignals(False)
        self.redraw()

    def step(self, delta: float) -> None:
        """Change lambda by ``delta`` (and show the blend)."""
        self.show_box.setChecked(True)
        self.set_lambda(self.lam + delta)

    def set_shown(self, shown: bool) -> None:
        """Show the blend on the source view (or give the view back)."""
        self.show_box.setChecked(shown)

    def _on_show_toggled(self, shown: bool) -> None:
        if shown:
            self.redraw()
        else:
            self._display.release(OWNER)

    def _on_owner_changed(self, owner: str) -> None:
        if owner != OWNER and self.show_box.isChecked():
            self.show_box.blockSignals(True)
            self.show_box.setChecked(False)
            self.show_box.blockSignals(False)

    def redraw(self) -> None:
        """Draw the blend at the current lambda, if it is shown."""
        if not self.show_box.isChecked():
            return
        try:
            blend = self.blend()
        except GMDSError as exc:
            self.message.emit(f"blend: {exc}")
            self.show_box.setChecked(False)
            return
        colours = blend.colors(self.lam)
        self._display.show(
            OWNER,
            blend.vertices(self.lam),
            f"blend, lambda = {self.lam:.2f}",
            None if colours is None else to_rgb8(colours),
        )

    def morph_lambdas(self) -> np.ndarray:
        """(n,) float: the lambdas of the morph animation."""
        return np.linspace(self.gif_from.value(), self.gif_to.value(), self.frames.value())
