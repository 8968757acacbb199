"""Clicks in navigate mode: a left press and release in one place on a view, as a vertex pick.

The views leave the left button to the camera in navigate mode; this filter watches those
events without taking them, so a drag still turns the camera and a click (no move between
press and release) also reports the vertex under the pointer.
"""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, QPointF, Qt, Signal

from .mesh_view import MeshView

__all__ = ["CLICK_SLOP", "ClickPick"]

#: a press and release this many logical pixels apart (or closer) are a click
CLICK_SLOP = 3.0


class ClickPick(QObject):
    """Reports left clicks on the surface of views whose left button turns the camera.

    Parameters
    ----------
    views : dict of str to MeshView

    Signals
    -------
    clicked(str, int)
        Role and vertex under a left click (not while a tool takes the left button).
    """

    clicked = Signal(str, int)

    def __init__(self, views: dict[str, MeshView]) -> None:
        super().__init__()
        self._views = {view.plotter.interactor: view for view in views.values()}
        self._pressed: QPointF | None = None
        for widget in self._views:
            widget.installEventFilter(self)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt API)
        """Remember a left press; a release near it is a click. Never takes the event."""
        view = self._views.get(watched)
        if view is None or view.capture_left:
            return False
        kind = event.type()
        if kind == QEvent.Type.MouseButtonPress and event.button() == Qt.MouseButton.LeftButton:
            self._pressed = event.position()
        elif kind == QEvent.Type.MouseButtonRelease and event.button() == Qt.MouseButton.LeftButton:
            pressed, self._pressed = self._pressed, None
            moved = None if pressed is None else event.position() - pressed
            if moved is not None and max(abs(moved.x()), abs(moved.y())) <= CLICK_SLOP:
                hit = view.pick(event.position().x(), event.position().y())
                if hit is not None:
                    self.clicked.emit(view.role, hit[0])
        return False

    def detach(self) -> None:
        """Stop watching the views (before their render windows close)."""
        for widget in self._views:
            widget.removeEventFilter(self)
