"""File dialogs that start in the folder last used in one (kept with the recent files)."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtWidgets import QFileDialog, QWidget

from ..files.recent_files import RecentFiles

__all__ = ["ask_folder", "ask_open_path", "ask_open_paths", "ask_save_path"]


def ask_open_path(parent: QWidget, recent: RecentFiles, title: str, filters: str) -> str:
    """A file to open ("" if the user cancels)."""
    path, _ = QFileDialog.getOpenFileName(parent, title, str(recent.folder()), filters)
    if path:
        recent.remember_folder(Path(path).parent)
    return path


def ask_open_paths(parent: QWidget, recent: RecentFiles, title: str, filters: str) -> list[str]:
    """Files to open (empty if the user cancels)."""
    paths, _ = QFileDialog.getOpenFileNames(parent, title, str(recent.folder()), filters)
    if paths:
        recent.remember_folder(Path(paths[0]).parent)
    return paths


def ask_save_path(parent: QWidget, recent: RecentFiles, title: str, name: str, filters: str) -> tuple[str, str]:
    """A file to write, proposed as ``name`` in the last folder, and the filter chosen ("" if cancelled)."""
    path, chosen = QFileDialog.getSaveFileName(parent, title, str(recent.folder() / name), filters)
    if path:
        recent.remember_folder(Path(path).parent)
    return path, chosen


def ask_folder(parent: QWidget, recent: RecentFiles, title: str) -> str:
    """A folder to write into ("" if cancelled); the next dialog starts inside it."""
    folder = QFileDialog.getExistingDirectory(parent, title, str(recent.folder()))
    if folder:
        recent.remember_folder(folder)
    return folder
