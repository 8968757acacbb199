"""Linking the cameras of the two views: one shared vtkCamera; a render that moved it redraws the other.

Only renders after which the camera's modification time has changed are followed, so
recolouring one view (a brush dab) does not redraw the other.
"""

from __future__ import annotations

from vtkmodules.vtkRenderingCore import vtkCamera

from .mesh_view import MeshView

__all__ = ["CameraLink"]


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
            camera = other.plotter.renderer.GetActiveCamera()
            if self._busy or camera.GetMTime() == self._seen:
                return
            self._busy = True  # the other view's own EndEvent must not bounce back
            try:
                other.plotter.render()
            finally:
                self._busy = False
                self._seen = camera.GetMTime()

        return follow

    def reset(self) -> None:
        """Look at the meshes from the front (+z towards the viewer, y up) and fit them."""
        for view in self._views:
            view.plotter.view_xy(render=False)
            view.plotter.reset_camera(render=False)
            if self.linked:
                break
        for view in self._views:
            view.render()
