"""The F1 help: every shortcut grouped by menu, and the mouse bindings, in a scrolling box that fits a laptop screen."""

from __future__ import annotations

from html import escape

from PySide6.QtWidgets import QDialog, QDialogButtonBox, QTextBrowser, QVBoxLayout, QWidget

__all__ = ["MOUSE_BINDINGS", "ShortcutsDialog", "help_html"]

#: (where, what the mouse does) for the views and their tools
MOUSE_BINDINGS = (
    ("Left drag", "rotate the view (both views turn together while the cameras are linked, L)"),
    ("Middle drag or Shift + left drag", "pan"),
    ("Wheel or right drag", "zoom"),
    ("Hover", "after a run: the point under the mouse and its image on the other view (magenta)"),
    ("Seed pairs tool (S): left click", "a source point, then its match on the target; drag a seed to move it"),
    ("Seed pairs tool: Esc", "forget a source click that waits for its target"),
    ("Paint / erase mask (B / E): left drag", "paint or erase the mask on the source view; [ and ] size the brush"),
)


def help_html(groups: list[tuple[str, list[tuple[str, str]]]]) -> str:
    """The help text: one table of shortcuts per menu, then the mouse bindings.

    Parameters
    ----------
    groups : list of (menu title, [(action text, keys)])
    """
    parts = []
    for title, rows in groups:
        if not rows:
            continue
        parts.append(f"<h3>{escape(title)}</h3><table cellspacing='0' cellpadding='2'>")
        parts += [f"<tr><td width='70%'>{escape(text)}</td><td><b>{escape(keys)}</b></td></tr>" for text, keys in rows]
        parts.append("</table>")
    parts.append("<h3>Mouse</h3><table cellspacing='0' cellpadding='2'>")
    parts += [f"<tr><td width='45%'><b>{escape(where)}</b></td><td>{escape(what)}</td></tr>"
              for where, what in MOUSE_BINDINGS]
    parts.append("</table>")
    return "".join(parts)


class ShortcutsDialog(QDialog):
    """A non-modal, resizable box of :func:`help_html` that scrolls instead of growing past the screen."""

    def __init__(self, groups: list[tuple[str, list[tuple[str, str]]]], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle("Keyboard shortcuts and mouse")
        self.text = QTextBrowser()
        self.text.setHtml(help_html(groups))
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Close)
        buttons.rejected.connect(self.close)
        layout = QVBoxLayout(self)
        layout.addWidget(self.text)
        layout.addWidget(buttons)
        self.resize(560, 600)
        self.setModal(False)
