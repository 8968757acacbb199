"""How a sequence runs on Dask (workers, scheduler, chain, output folder) and its per-frame progress."""

from __future__ import annotations

import os
from pathlib import Path

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QToolButton,
    QWidget,
)

from gmds_core.sequence.distributed import SequenceProgress

from ..jobs.sequence_job import SequenceRun

__all__ = ["SequenceRunForm"]


class SequenceRunForm(QWidget):
    """Workers (1..cores) or a scheduler address, chain or independent, the output folder; progress.

    Signals
    -------
    paint_requested()
        "Paint a sequence…": the caller asks for the folder of frames.
    cancel_requested()
    output_folder_requested()
        "…" beside the output folder: the caller asks for a folder and calls :meth:`set_output`.
    """

    paint_requested = Signal()
    cancel_requested = Signal()
    output_folder_requested = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        cores = os.cpu_count() or 1
        self.workers = QSpinBox()
        self.workers.setRange(1, cores)
        self.workers.setValue(cores)
        self.workers.setSuffix(" local workers")
        self.workers.setToolTip("worker processes of the local Dask cluster started for the run")
        self.scheduler = QLineEdit()
        self.scheduler.setPlaceholderText("local cluster; or a running one: tcp://host:8786")
        self.scheduler.textChanged.connect(lambda text: self.workers.setEnabled(not text.strip()))
        self.chain = QCheckBox("chain the frames in order")
        self.chain.setToolTip("on: each frame starts from the previous frame's result, one after the other; "
                              "off: independent frames, all in parallel")
        self.output = QLineEdit()
        self.output.setPlaceholderText("beside the frames: <frames folder>-painted")
        self.output.setToolTip("each frame's map and textured OBJ; frames found there are not painted again")
        browse = QToolButton()
        browse.setText("…")
        browse.setToolTip("choose the output folder")
        out_row = QHBoxLayout()
        out_row.setContentsMargins(0, 0, 0, 0)
        out_row.addWidget(self.output, 1)
        out_row.addWidget(browse)
        self.bar = QProgressBar()
        self.bar.setRange(0, 1)
        self.bar.setValue(0)
        self.bar.setFormat("no run")
        self.failures = QLabel("")
        self.failures.setWordWrap(True)
        self.paint_button = QPushButton("Paint a sequence…")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        buttons = QHBoxLayout()
        buttons.setContentsMargins(0, 0, 0, 0)
        buttons.addWidget(self.paint_button)
        buttons.addWidget(self.cancel_button)
        form = QFormLayout(self)
        form.setContentsMargins(0, 0, 0, 0)
        form.addRow("cluster", self.workers)
        form.addRow("scheduler", self.scheduler)
        form.addRow("", self.chain)
        form.addRow("output", out_row)
        form.addRow("frames", self.bar)
        form.addRow("", self.failures)
        form.addRow(buttons)
        self.paint_button.clicked.connect(self.paint_requested)
        self.cancel_button.clicked.connect(self.cancel_requested)
        browse.clicked.connect(self.output_folder_requested)

    def settings(self) -> SequenceRun:
        """The run the form describes."""
        scheduler = self.scheduler.text().strip() or None
        out = self.output.text().strip()
        return SequenceRun(self.workers.value(), scheduler, self.chain.isChecked(), Path(out) if out else None)

    def set_output(self, folder: str | Path) -> None:
        """Show ``folder`` as the output folder."""
        self.output.setText(str(folder))

    def set_running(self, running: bool) -> None:
        """Enable Cancel while a sequence runs, Paint otherwise."""
        self.cancel_button.setEnabled(running)
        self.paint_button.setEnabled(not running)

    def show_starting(self, n_frames: int, where: str) -> None:
        """A run starts: the bar at 0 of ``n_frames``."""
        self.bar.setRange(0, max(n_frames, 1))
        self.bar.setValue(0)
        self.bar.setFormat(f"starting {where}")
        self.failures.setText("")

    def show_progress(self, progress: SequenceProgress) -> None:
        """Frames done / total, and the failed frames by name with their messages."""
        self.bar.setRange(0, max(progress.n_frames, 1))
        self.bar.setValue(progress.n_done)
        failed = progress.failed
        text = f"{progress.n_done}/{progress.n_frames} frames"
        if failed:
            text += f" · {len(failed)} failed"
        self.bar.setFormat(text)
        self.failures.setText("\n".join(f"failed: {o.error}" for o in failed))

    def show_ended(self, outcome: str) -> None:
        """The run ended (``finished``, ``cancelled`` or ``failed``): said in the bar."""
        self.bar.setFormat(f"{self.bar.format()} · {outcome}")

    @property
    def bar_text(self) -> str:
        """What the bar says (its format with the numbers filled in)."""
        return self.bar.text()
