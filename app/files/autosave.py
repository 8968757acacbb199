"""Autosave: the session written every few seconds while it has unsaved changes.

The autosave is an ordinary session file (:func:`app.session.write_session`, atomic) in a
per-user folder, one per window (``autosave-<id>.gmds``), held by a lock file while its window
lives, so two viewers open at once never write over each other's recovery. A normal close
removes it; one whose lock is free at start was left by a viewer that was killed, and the
viewer offers to recover it.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from pathlib import Path

from PySide6.QtCore import QLockFile, QObject, QSettings, QStandardPaths, QTimer, Signal

from gmds_core import GMDSError

from .session import SESSION_SUFFIX, Session, write_session

__all__ = ["AUTOSAVE_NAME", "Autosave", "autosave_folder", "left_autosaves"]

#: the one autosave of viewers before there was one a window (still recovered)
AUTOSAVE_NAME = f"autosave{SESSION_SUFFIX}"
#: one window's autosave: ``autosave-<id>.gmds``, locked by ``autosave-<id>.lock``
PATTERN = f"autosave-*{SESSION_SUFFIX}"
#: default interval between two autosaves
INTERVAL_MS = 30000


def autosave_folder(settings: QSettings | None) -> Path:
    """The autosave folder: the ``autosave/folder`` setting, else the per-user app-data folder."""
    if settings is not None and settings.value("autosave/folder"):
        return Path(str(settings.value("autosave/folder")))
    location = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(location or Path.home() / ".gmds-viewer")


def _lock_of(path: Path) -> QLockFile:
    lock = QLockFile(str(path.with_suffix(".lock")))
    lock.setStaleLockTime(0)  # stale only when its process is gone: a window may live for days
    return lock


def left_autosaves(folder: str | Path) -> list[Path]:
    """Autosaves in ``folder`` that no living window holds (their viewer was killed), newest first."""
    folder = Path(folder)
    found = [p for p in folder.glob(PATTERN) if p.is_file()]
    free = []
    for path in found:
        lock = _lock_of(path)
        if lock.tryLock(0):  # no holder, or a stale lock of a process that is gone
            lock.unlock()
            free.append(path)
    legacy = folder / AUTOSAVE_NAME
    if legacy.is_file():
        free.append(legacy)
    return sorted(free, key=lambda p: p.stat().st_mtime, reverse=True)


class Autosave(QObject):
    """Writes the session to this window's ``folder/autosave-<id>.gmds`` every ``interval_ms`` while it is unsaved.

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
        self.folder = Path(folder)
        self.path = self.folder / f"autosave-{uuid.uuid4().hex[:12]}{SESSION_SUFFIX}"
        #: held while the window lives: a killed window's autosave is the one whose lock is free
        self.lock = _lock_of(self.path)
        self._session, self._unsaved = session, unsaved
        self.timer = QTimer(self)
        self.timer.setInterval(interval_ms)
        self.timer.timeout.connect(self.tick)
        self.timer.start()

    def left(self) -> list[Path]:
        """Autosaves of killed viewers in this folder (:func:`left_autosaves`), newest first."""
        return [p for p in left_autosaves(self.folder) if p != self.path]

    def tick(self) -> bool:
        """Write the autosave if there are unsaved changes; True if written."""
        if not self._unsaved():
            return False
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if not self.lock.isLocked() and not self.lock.tryLock(0):
                raise OSError(f"cannot take the lock {self.path.with_suffix('.lock')}")
            write_session(self.path, self._session())
        except (OSError, GMDSError) as exc:
            self.failed.emit(f"{self.path}: {exc}")
            return False
        self.written.emit(str(self.path))
        return True

    def remove(self) -> None:
        """Delete this window's autosave, stop the timer and free the lock (a normal close)."""
        self.timer.stop()
        self.path.unlink(missing_ok=True)
        if self.lock.isLocked():
            self.lock.unlock()
