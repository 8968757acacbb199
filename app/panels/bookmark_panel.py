"""The camera bookmarks' panel: a name to save the current cameras under, and the list to restore from."""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QHBoxLayout, QLineEdit, QListWidget, QPushButton, QVBoxLayout, QWidget

__all__ = ["BookmarkPanel"]


class BookmarkPanel(QWidget):
    """Name box, Save, the list of bookmarks, Restore and Delete.

    Signals
    -------
    save_requested(str)
        The typed name (Return in the name box, or Save).
    restore_requested(str)
        The selected bookmark (Restore, or a double click).
    remove_requested(str)
    """

    save_requested = Signal(str)
    restore_requested = Signal(str)
    remove_requested = Signal(str)

    def __init__(self) -> None:
        super().__init__()
        self.name_edit = QLineEdit()
        self.name_edit.setPlaceholderText("bookmark name")
        self.save_button = QPushButton("Save cameras")
        self.list = QListWidget()
        self.restore_button = QPushButton("Restore")
        self.remove_button = QPushButton("Delete")
        top = QHBoxLayout()
        top.addWidget(self.name_edit, 1)
        top.addWidget(self.save_button)
        bottom = QHBoxLayout()
        bottom.addWidget(self.restore_button)
        bottom.addWidget(self.remove_button)
        layout = QVBoxLayout(self)
        layout.addLayout(top)
        layout.addWidget(self.list, 1)
        layout.addLayout(bottom)
        self.name_edit.returnPressed.connect(self._save)
        self.save_button.clicked.connect(self._save)
        self.restore_button.clicked.connect(lambda: self._emit_selected(self.restore_requested))
        self.remove_button.clicked.connect(lambda: self._emit_selected(self.remove_requested))
        self.list.itemDoubleClicked.connect(lambda item: self.restore_requested.emit(item.text()))

    def _save(self) -> None:
        self.save_requested.emit(self.name_edit.text())

    def _emit_selected(self, signal) -> None:
        name = self.selected()
        if name is not None:
            signal.emit(name)

    def selected(self) -> str | None:
        """The selected bookmark's name, or None."""
        item = self.list.currentItem()
        return None if item is None else item.text()

    def set_names(self, names: list[str], selected: str | None = None) -> None:
        """Show these bookmarks, selecting one of them."""
        self.list.clear()
        self.list.addItems(names)
        if selected in names:
            self.list.setCurrentRow(names.index(selected))

    def names(self) -> list[str]:
        """The names listed, in order."""
        return [self.list.item(i).text() for i in range(self.list.count())]
