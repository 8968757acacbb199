"""The window's help: the shortcuts (read from the menus) and mouse bindings, and the About box."""

from __future__ import annotations

from PySide6.QtWidgets import QMenu, QMessageBox

from ..panels.help_dialog import ShortcutsDialog

__all__ = ["HelpCommands"]


class HelpCommands:
    """Part of :class:`~app.window.main_window.MainWindow`: the Help menu's dialogs."""

    def shortcut_groups(self) -> list[tuple[str, list[tuple[str, str]]]]:
        """(menu title, [(action text, keys)]) for every menu, in menu order, submenus included."""
        groups = []

        def rows_of(menu: QMenu) -> list[tuple[str, str]]:
            rows = []
            for action in menu.actions():
                if action.menu() is not None:
                    rows += rows_of(action.menu())
                keys = ", ".join(s.toString() for s in action.shortcuts())
                if keys:
                    rows.append((action.text().replace("&", ""), keys))
            return rows

        for action in self.menuBar().actions():
            if action.menu() is not None:
                groups.append((action.text().replace("&", ""), rows_of(action.menu())))
        return groups

    def _show_shortcuts(self) -> None:
        box = ShortcutsDialog(self.shortcut_groups(), self)
        box.show()
        self._help_box = box

    def _show_about(self) -> None:
        QMessageBox.about(
            self,
            "About",
            "GMDS viewer: Bronstein, Bronstein & Kimmel, "
            "Calculus of Nonrigid Surfaces for Geometry and Texture Manipulation (TVCG 2007).",
        )
