"""Linking the cameras of the two views: one shared vtkCamera; a render that moved it redraws the other.

Only renders after which the camera's modification time has changed are followed, so
recolouring one view (a brush dab) does not redraw the other. The other view is redrawn at
most every ``FOLLOW_MS`` while the camera moves, so the view being turned keeps its own
frame rate on slow (software) OpenGL.
"""

from __future__ import annotations

from PySide6.QtCore import QTimer
from vtkmodules.vtkRenderingCore import vtkCamera

from .mesh_view import MeshView

__all__ = ["FOLLOW_MS", "CameraLink"]

#: shortest interval between two redraws of the following view
FOLLOW_MS = 60


class CameraLink:
    """Share (or unshare) the camera of two views.

    Parameters
    ----------
    first, second : MeshView
    """

    def __init__(self, first: MeshView, second: MeshView) -> None:
        self._views = (first, second)
        self.linked = False
        self._busy = False
        self._observers = []
        self._seen = -1
        self._pending: MeshView | None = None
        self._timer = QTimer()
        self._timer.setSingleShot(True)
        self._timer.setInterval(FOLLOW_MS)
        self._timer.timeout.connect(self._follow_now)

    def set_linked(self, linked: bool) -> None:
        """Link or unlink; unlinking gives the second view a copy of the shared camera."""
        first, second = self._views
        if linked == self.linked:
            return
        self.linked = linked
        if linked:
            second.plotter.renderer.SetActiveCamera(first.plotter.renderer.GetActiveCamera())
            for this, other in ((first, second), (second, first)):
                window = this.plotter.render_window
                self._observers.append((window, window.AddObserver("EndEvent", self._follower(other))))
            second.render()
        else:
            for window, tag in self._observers:
                window.RemoveObserver(tag)
            self._observers.clear()
            camera = vtkCamera()
            camera.DeepCopy(first.plotter.renderer.GetActiveCamera())
            second.plotter.renderer.SetActiveCamera(camera)
            second.render()

    def _follower(self, other: MeshView):
        def follow(_obj, _event) -> None:
            if self._busy or other.plotter.renderer.GetActiveCamera().GetMTime() == self._seen:
                return
            self._pending = other
            if not self._timer.isActive():
                self._timer.start()

        return follow

    def _follow_now(self) -> None:
        """Redraw the view that follows the camera (the last one asked for)."""
        other, self._pending = self._pending, None
        if other is None or not self.linked:
            return
        camera = other.plotter.renderer.GetActiveCamera()
        self._busy = True  # the other view's own EndEvent must not bounce back
        try:
            other.plotter.render()
        finally:
            self._busy = False
            self._seen = camera.GetMTime()

    def flush(self) -> None:
        """Redraw a following view now rather than at the next timer tick."""
        if self._timer.isActive():
            self._timer.stop()
            self._follow_now()

    def reset(self) -> None:
        """Look at the meshes from the front (+z towards the viewer, y up) and fit them."""
        for view in self._views:
            view.plotter.view_xy(render=False)
            view.plotter.reset_camera(render=False)
            if self.linked:
                break
        for view in self._views:
            view.render()
