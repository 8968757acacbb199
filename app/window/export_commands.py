"""The window's exports: the correspondence (npz, CSV) and screenshots with both views."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtGui import QImage

from gmds_core import GMDSError

from ..files.exporting import EXPORT_FORMATS, write_correspondence, write_png
from .file_dialogs import ask_save_path

__all__ = ["ExportCommands"]


class ExportCommands:
    """Part of :class:`~app.window.main_window.MainWindow`: what the window writes and shows about itself."""

    def export_correspondence(self, path: str | Path, kind: str | None = None) -> bool:
        """Write the result (:data:`~app.files.exporting.EXPORT_FORMATS`; by default from the suffix).

        The map of every source vertex the views were computed from goes with it (in the npz, or
        as the per-vertex CSV and the vertex map).
        """
        corr = self.document.result
        if corr is None:
            self.show_error("Nothing to export", "run the solver first (F5)")
            return False
        analysis = self.document.analysis
        try:
            write_correspondence(path, corr, self.document.mesh("source"), self.document.mesh("target"),
                                 dense=analysis.dense if analysis is not None else None, kind=kind)
        except (OSError, GMDSError) as exc:
            self.show_error("Cannot export", f"{path}: {exc}")
            return False
        self.progress.log(f"correspondence written to {path}")
        return True

    def _ask_export(self) -> None:
        if self.document.result is None:  # say so before asking where to write nothing
            self.show_error("Nothing to export", "run the solver first (F5)")
            return
        path, chosen = ask_save_path(self, self.recent, "Export correspondence", "correspondence.npz",
                                     ";;".join(EXPORT_FORMATS))
        if path:
            self.export_correspondence(path, EXPORT_FORMATS.get(chosen))

    def grab_image(self) -> np.ndarray:
        """(H, W, 3) uint8: the whole window, with both 3D views pasted in."""
        image = self.grab().toImage().convertToFormat(QImage.Format.Format_RGB888)
        width, height = image.width(), image.height()
        stride = image.bytesPerLine()
        pixels = np.frombuffer(image.constBits(), dtype=np.uint8, count=stride * height)
        out = pixels.reshape(height, stride)[:, : 3 * width].reshape(height, width, 3).copy()
        ratio = self.devicePixelRatioF()
        for view in self.views.values():
            shot = view.screenshot()
            corner = view.plotter.interactor.mapTo(self, view.plotter.interactor.rect().topLeft())
            y0, x0 = round(corner.y() * ratio), round(corner.x() * ratio)
            h = min(shot.shape[0], height - y0)
            w = min(shot.shape[1], width - x0)
            out[y0 : y0 + h, x0 : x0 + w] = shot[:h, :w]
        return out

    def save_screenshot(self, path: str | Path) -> bool:
        """Write the window (with both views) as PNG."""
        try:
            write_png(path, self.grab_image())
        except OSError as exc:
            self.show_error("Cannot save the screenshot", f"{path}: {exc}")
            return False
        self.progress.log(f"screenshot written to {path}")
        return True

    def _ask_screenshot(self) -> None:
        path, _ = ask_save_path(self, self.recent, "Save screenshot", "gmds.png", "PNG (*.png)")
        if path:
            self.save_screenshot(path)
