"""Autosave: the session written every few seconds while it has unsaved changes.

The autosave is an ordinary session file (:func:`app.session.write_session`, atomic) in a
per-user folder. A normal close removes it; one found at start means the last run was
killed, and the viewer offers to recover it.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from PySide6.QtCore import QObject, QSettings, QStandardPaths, QTimer, Signal

from gmds_core import GMDSError

from .session import SESSION_SUFFIX, Session, write_session

__all__ = ["AUTOSAVE_NAME", "Autosave", "autosave_folder"]

AUTOSAVE_NAME = f"autosave{SESSION_SUFFIX}"
#: default interval between two autosaves
INTERVAL_MS = 30000


def autosave_folder(settings: QSettings | None) -> Path:
    """The autosave folder: the ``autosave/folder`` setting, else the per-user app-data folder."""
    if settings is not None and settings.value("autosave/folder"):
        return Path(str(settings.value("autosave/folder")))
    location = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(location or Path.home() / ".gmds-viewer")


class Autosave(QObject):
    """Writes the session to ``folder/autosave.gmds`` every ``interval_ms`` while it is unsaved.

    Parameters
    ----------
    folder : path-like
    session : callable
        Returns the current :class:`~app.session.Session`.
    unsaved : callable
        Returns whether there are changes since the last save or open.
    interval_ms : int
    parent : QObject, optional

    Signals
    -------
    written(str)
        The autosave path, after each write.
    failed(str)
        The error text of a failed write (the next tick tries again).
    """

    written = Signal(str)
    failed = Signal(str)

    def __init__(
        self,
        folder: str | Path,
        session: Callable[[], Session],
        unsaved: Callable[[], bool],
        interval_ms: int = INTERVAL_MS,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(parent)
        self.path = Path(folder) / AUTOSAVE_NAME
        self._session, self._unsaved = session, unsaved
        self._wrote = False
        self.timer = QTimer(self)
        self.timer.setInterval(interval_ms)
        self.timer.timeout.connect(self.tick)
        self.timer.start()

    def exists(self) -> bool:
        """Whether an autosave file is there (left by a killed run, or this one)."""
        return self.path.is_file()

    def tick(self) -> bool:
        """Write the autosave if there are unsaved changes; True if written."""
        if not self._unsaved():
            return False
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            write_session(self.path, self._session())
        except (OSError, GMDSError) as exc:
            self.failed.emit(f"{self.path}: {exc}")
            return False
        self._wrote = True
        self.written.emit(str(self.path))
        return True

    def remove(self, only_own: bool = True) -> None:
        """Delete the autosave (by default only if this window wrote it); stop the timer."""
        self.timer.stop()
        if self._wrote or not only_own:
            self.path.unlink(missing_ok=True)
        self._wrote = False
