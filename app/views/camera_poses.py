"""Reading and setting a view's camera as a :class:`~app.model.camera_bookmarks.CameraPose`."""

from __future__ import annotations

from ..model.camera_bookmarks import CameraPose

__all__ = ["apply_pose", "camera_pose"]


def camera_pose(plotter) -> CameraPose:
    """The pose of a plotter's active camera (position, focal point, view up, view angle)."""
    camera = plotter.renderer.GetActiveCamera()
    return CameraPose(tuple(camera.GetPosition()), tuple(camera.GetFocalPoint()),
                      tuple(camera.GetViewUp()), float(camera.GetViewAngle()))


def apply_pose(plotter, pose: CameraPose) -> None:
    """Put a plotter's active camera at a pose and redraw (the clipping range follows)."""
    camera = plotter.renderer.GetActiveCamera()
    camera.SetPosition(*pose.position)
    camera.SetFocalPoint(*pose.focal_point)
    camera.SetViewUp(*pose.view_up)
    camera.SetViewAngle(pose.view_angle)
    camera.OrthogonalizeViewUp()
    plotter.renderer.ResetCameraClippingRange()
    plotter.render()
