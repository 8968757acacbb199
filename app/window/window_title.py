"""The window's title: what is open (the session's file, else the meshes) and a mark for unsaved changes."""

from __future__ import annotations

from PySide6.QtCore import QTimer

__all__ = ["APP_NAME", "WindowTitle"]

APP_NAME = "GMDS viewer"


class WindowTitle:
    """Keeps the title in step: ``session.gmds[*] — GMDS viewer``, ``[*]`` shown while there are unsaved changes.

    Parameters
    ----------
    window : MainWindow
        Read for its document, session path and change tracker; refreshed after every edit signal
        (and by the session commands after a save or an open).
    """

    def __init__(self, window) -> None:
        self._window = window
        doc = window.document
        for signal in (doc.mesh_changed, doc.seeds_changed, doc.mask_changed, doc.result_changed,
                       doc.truth_changed, window.params.changed):
            # once the edit is over: opening a mesh marks the state saved after the signal
            signal.connect(lambda *_args: QTimer.singleShot(0, self.refresh))
        self.refresh()

    def text(self) -> str:
        """The title, with Qt's ``[*]`` placeholder for the unsaved mark."""
        window = self._window
        if window.session_path is not None:
            name = window.session_path.name
        else:
            meshes = [window.document.mesh(role) for role in ("source", "target")]
            name = " -> ".join(m.name for m in meshes if m is not None) or "no meshes"
        return f"{name}[*] — {APP_NAME}"

    def refresh(self) -> None:
        """Set the title and the unsaved mark from the window's state."""
        self._window.setWindowTitle(self.text())
        self._window.setWindowModified(self._window.changes.unsaved())
