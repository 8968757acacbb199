"""The recent-files list, kept in QSettings as ``role|path`` entries, and the folder file dialogs start in."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QObject, QSettings, Signal

__all__ = ["RecentFiles"]

KEY = "recent_files"
#: the folder of the file last opened or saved through a dialog
FOLDER_KEY = "dialogs/last_folder"


class RecentFiles(QObject):
    """Most recent first, at most ``limit`` entries; each is (kind, path).

    Parameters
    ----------
    settings : QSettings
    limit : int

    Signals
    -------
    changed()
    """

    changed = Signal()

    def __init__(self, settings: QSettings, limit: int = 10) -> None:
        super().__init__()
        self._settings, self._limit = settings, limit

    def entries(self) -> list[tuple[str, Path]]:
        """(kind, path) pairs, kind one of ``"source"``, ``"target"``, ``"session"``."""
        raw = self._settings.value(KEY, [])
        if isinstance(raw, str):  # QSettings returns a lone entry as a string
            raw = [raw]
        out = []
        for item in raw or []:
            kind, _, path = str(item).partition("|")
            if kind in ("source", "target", "session") and path:
                out.append((kind, Path(path)))
        return out

    def add(self, kind: str, path: str | Path) -> None:
        """Put an entry first (removing an older copy)."""
        path = Path(path).resolve()
        kept = [(k, p) for k, p in self.entries() if (k, p) != (kind, path)]
        kept.insert(0, (kind, path))
        self._settings.setValue(KEY, [f"{k}|{p}" for k, p in kept[: self._limit]])
        self._settings.sync()
        self.changed.emit()

    def folder(self) -> Path:
        """Where file dialogs start: the folder last used in one (the working folder at first)."""
        folder = Path(str(self._settings.value(FOLDER_KEY, "") or "."))
        return folder if folder.is_dir() else Path(".")

    def remember_folder(self, folder: str | Path) -> None:
        """A file or folder was chosen in a dialog: the next dialog starts in ``folder``."""
        self._settings.setValue(FOLDER_KEY, str(Path(folder).resolve()))
        self._settings.sync()

    def clear(self) -> None:
        """Forget every entry."""
        self._settings.setValue(KEY, [])
        self.changed.emit()
