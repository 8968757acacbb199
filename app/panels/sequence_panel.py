"""Playback of a painted sequence (body painting, virtual makeup): its own view, a frame slider, play.

Frames are the reference's texture carried onto every frame (``SequenceJob``, on Dask); the
panel shows one at a time in a view of its own, so the source and target views stay as they
are. Frames that share one face list move in place; others replace the actor. Below the
playback, :class:`SequenceRunForm` chooses the cluster and shows the per-frame progress.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import QGridLayout, QLabel, QPushButton, QSlider, QSpinBox, QVBoxLayout, QWidget

from gmds_core.io.texture_images import vertex_texture_colors
from gmds_core.sequence.local import PaintedFrame

from ..views.mesh_view import MeshView
from ..views.palette import to_rgb8
from .sequence_run_form import SequenceRunForm

__all__ = ["SequencePanel"]


class SequencePanel(QWidget):
    """A view, a frame slider, play/pause, the run form and the export buttons of a painted sequence.

    Signals
    -------
    paint_requested(), cancel_requested(), output_folder_requested()
        Forwarded from :attr:`run_form`.
    export_frames_requested(), export_gif_requested()
    """

    paint_requested = Signal()
    cancel_requested = Signal()
    output_folder_requested = Signal()
    export_frames_requested = Signal()
    export_gif_requested = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.view = MeshView("sequence", self)
        self.view.hover_enabled = False
        self.view.setMinimumHeight(220)
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(0, 0)
        self.slider.setToolTip("frame (Alt+Left / Alt+Right)")
        self.label = QLabel("no sequence: Calculus > Paint a Sequence…")
        self.label.setWordWrap(True)  # the left column stays narrow
        self.play_button = QPushButton("Play (P)")
        self.play_button.setCheckable(True)
        self.fps = QSpinBox()
        self.fps.setRange(1, 60)
        self.fps.setValue(5)
        self.fps.setSuffix(" frames/s")
        self.run_form = SequenceRunForm()
        export_frames = QPushButton("Export frames (OBJ)…")
        export_gif = QPushButton("Export animation (GIF)…")
        grid = QGridLayout()
        grid.addWidget(self.slider, 0, 0, 1, 3)
        grid.addWidget(self.play_button, 1, 0)
        grid.addWidget(self.fps, 1, 1)
        grid.addWidget(self.label, 1, 2)
        grid.addWidget(export_frames, 2, 0)
        grid.addWidget(export_gif, 2, 1, 1, 2)
        layout = QVBoxLayout(self)
        layout.addWidget(self.view, 1)
        layout.addLayout(grid)
        layout.addWidget(self.run_form)
        self.frames: list[PaintedFrame] = []
        self.image: np.ndarray | None = None
        self._rgb: list[np.ndarray] = []
        self._shown: int | None = None
        self.timer = QTimer(self)
        self.timer.timeout.connect(self._advance)
        self.slider.valueChanged.connect(self.show_frame)
        self.play_button.toggled.connect(self.set_playing)
        self.fps.valueChanged.connect(lambda v: self.timer.setInterval(round(1000 / v)))
        self.run_form.paint_requested.connect(self.paint_requested)
        self.run_form.cancel_requested.connect(self.cancel_requested)
        self.run_form.output_folder_requested.connect(self.output_folder_requested)
        export_frames.clicked.connect(self.export_frames_requested)
        export_gif.clicked.connect(self.export_gif_requested)

    def set_frames(self, frames: list[PaintedFrame], image: np.ndarray | None) -> None:
        """Hold a painted sequence and show its first frame.

        Parameters
        ----------
        frames : list of PaintedFrame
            With UVs into ``image``, or per-vertex colours.
        image : (H, W, 3) float or None
            The reference's texture image (None for coordinate colours).
        """
        self.set_playing(False)
        self.frames, self.image = list(frames), image
        self._rgb = [
            to_rgb8(f.colors if f.colors is not None else vertex_texture_colors(f.mesh, image))
            for f in frames
        ]
        self._shown = None
        self.slider.blockSignals(True)
        self.slider.setRange(0, max(len(frames) - 1, 0))
        self.slider.setValue(0)
        self.slider.blockSignals(False)
        if frames:
            self.show_frame(0)
        else:
            self.view.set_mesh(None)
            self.label.setText("no frames")

    def frame_colours(self, index: int) -> np.ndarray:
        """(M, 3) uint8: the colours of one frame."""
        return self._rgb[index]

    def show_frame(self, index: int) -> None:
        """Draw frame ``index``."""
        if not self.frames:
            return
        index = int(np.clip(index, 0, len(self.frames) - 1))
        frame = self.frames[index]
        title = f"frame {index + 1}/{len(self.frames)}: {frame.mesh.name}"
        previous = self.frames[self._shown].mesh if self._shown is not None else None
        if previous is not None and np.array_equal(previous.faces, frame.mesh.faces):
            self.view.set_positions(frame.mesh.vertices, title)
            self.view.mesh = frame.mesh
        else:
            self.view.set_mesh(frame.mesh, title)
        self.view.set_colours(self._rgb[index])
        self._shown = index
        if self.slider.value() != index:
            self.slider.blockSignals(True)
            self.slider.setValue(index)
            self.slider.blockSignals(False)
        self.label.setText(title)

    def step(self, delta: int) -> None:
        """Show the frame ``delta`` away, wrapping around."""
        if self.frames:
            self.show_frame((self.slider.value() + delta) % len(self.frames))

    def set_playing(self, playing: bool) -> None:
        """Start or stop the playback."""
        playing = bool(playing) and len(self.frames) > 1
        if playing:
            self.timer.start(round(1000 / self.fps.value()))
        else:
            self.timer.stop()
        self.play_button.blockSignals(True)
        self.play_button.setChecked(playing)
        self.play_button.setText("Pause (P)" if playing else "Play (P)")
        self.play_button.blockSignals(False)

    @property
    def playing(self) -> bool:
        """Whether the playback runs."""
        return self.timer.isActive()

    def _advance(self) -> None:
        self.step(+1)
