"""The window's help: the keyboard shortcuts (read from the actions) and the About box."""

from __future__ import annotations

from PySide6.QtWidgets import QMessageBox

__all__ = ["HelpCommands"]


class HelpCommands:
    """Part of :class:`~app.window.main_window.MainWindow`: the Help menu's dialogs."""

    def _show_shortcuts(self) -> None:
        rows = []
        for action in self.actions.values():
            keys = ", ".join(s.toString() for s in action.shortcuts())
            if keys:
                rows.append(f"<tr><td>{action.text().replace('&', '')}</td><td><b>{keys}</b></td></tr>")
        box = QMessageBox(
            QMessageBox.Icon.Information,
            "Keyboard shortcuts",
            "<table>" + "".join(rows) + "</table>",
            QMessageBox.StandardButton.Ok,
            self,
        )
        box.setModal(False)
        box.show()
        self._help_box = box

    def _show_about(self) -> None:
        QMessageBox.about(
            self,
            "About",
            "GMDS viewer: Bronstein, Bronstein & Kimmel, "
            "Calculus of Nonrigid Surfaces for Geometry and Texture Manipulation (TVCG 2007).",
        )
