"""The Export View Screenshot dialog: which view, and the image's width and height in pixels."""

from __future__ import annotations

from PySide6.QtWidgets import QComboBox, QDialog, QDialogButtonBox, QFormLayout, QSpinBox, QWidget

__all__ = ["MAX_SIDE", "MIN_SIDE", "ask_view_screenshot"]

#: the image's sides lie in this range of pixels
MIN_SIDE, MAX_SIDE = 16, 4096


def ask_view_screenshot(
    parent: QWidget, views: list[str], size: tuple[int, int], view: str | None = None
) -> tuple[str, int, int] | None:
    """Ask which view to render and at what size.

    Parameters
    ----------
    parent : QWidget
    views : list of str
        The views to choose from (``"source"``, ``"target"``, ``"superimposed"``).
    size : (int, int)
        Width and height offered first.
    view : str, optional
        The view offered first.

    Returns
    -------
    (view, width, height) or None
        None when the user cancelled.
    """
    dialog = QDialog(parent)
    dialog.setWindowTitle("Export view screenshot")
    combo = QComboBox()
    combo.addItems(views)
    if view in views:
        combo.setCurrentIndex(views.index(view))
    sides = []
    for value in size:
        spin = QSpinBox()
        spin.setRange(MIN_SIDE, MAX_SIDE)
        spin.setValue(min(max(int(value), MIN_SIDE), MAX_SIDE))
        spin.setSuffix(" px")
        sides.append(spin)
    buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel)
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    form = QFormLayout(dialog)
    form.addRow("view", combo)
    form.addRow("width", sides[0])
    form.addRow("height", sides[1])
    form.addRow(buttons)
    if dialog.exec() != QDialog.DialogCode.Accepted:
        return None
    return combo.currentText(), sides[0].value(), sides[1].value()
