"""The Inspect menu: a vertex inspector, the superimposed view, one view's screenshot at a size, camera bookmarks.

What users of MeshLab, polyscope and napari expect: go to a vertex by id (or click one)
and read where the map sends it and how good that is; both surfaces in one view with
lines between matched points; a view rendered at a chosen resolution; named cameras to
come back to. The panels ask and show; this controller checks the requests, computes with
:mod:`app.model.vertex_inspection`, marks the views and keeps the bookmarks in the
window's settings.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, QSettings, Qt
from PySide6.QtWidgets import QInputDialog

from gmds_core import GMDSError

from ..files.exporting import write_png
from ..model.camera_bookmarks import CameraBookmarks
from ..model.unmatched import NO_IMAGE_REASON
from ..model.vertex_inspection import OTHER, VertexInspection, inspect_vertex, parse_vertex_id
from ..panels.bookmark_panel import BookmarkPanel
from ..panels.inspect_panel import InspectPanel
from ..panels.overlay_panel import OverlayPanel
from ..panels.screenshot_dialog import MAX_SIDE, MIN_SIDE, ask_view_screenshot
from ..views.camera_poses import apply_pose, camera_pose
from ..views.click_pick import ClickPick
from .file_dialogs import ask_save_path
from .menus import SEPARATOR, ActionSpec

__all__ = ["BOOKMARKS_KEY", "INSPECT_ACTIONS", "Inspector"]

#: where the camera bookmarks live in the window's settings (JSON text)
BOOKMARKS_KEY = "camera_bookmarks"
#: the inspected vertex's marker (cyan: apart from the magenta hover mark and the seed colours)
INSPECT_RGB = (0.0, 0.9, 0.9)
INSPECT_DOCK, OVERLAY_DOCK, BOOKMARK_DOCK = "Vertex inspector", "Superimposed view", "Camera bookmarks"
#: the Inspect menu, in order; handlers are attributes of :class:`Inspector`
INSPECT_ACTIONS: tuple[ActionSpec | str, ...] = (
    ActionSpec("inspect_go", "&Go to Vertex…", "ask_vertex", ("Ctrl+G",),
               tip="type a source or target vertex id and read its image, error and distortion"),
    ActionSpec("inspect_hovered", "&Inspect Hovered Vertex", "inspect_hovered", ("I",)),
    ActionSpec("inspect_clear", "&Clear the Inspected Vertex", "clear", ("Ctrl+Shift+I",)),
    SEPARATOR,
    ActionSpec("show_superimposed", "Show &Superimposed View", "set_superimposed_shown", ("Ctrl+Shift+V",),
               checkable=True, tip="source and target overlaid in one view, with lines between matched points"),
    ActionSpec("link_lines", "&Link Lines in the Superimposed View", "overlay.lines_box.setChecked",
               ("Ctrl+Shift+L",), checkable=True),
    SEPARATOR,
    ActionSpec("save_bookmark", "Save Camera &Bookmark…", "ask_bookmark_name", ("Ctrl+Shift+B",)),
    ActionSpec("show_bookmarks", "Camera Bookmarks…", "show_bookmarks", ("Ctrl+Alt+B",)),
    SEPARATOR,
    ActionSpec("export_view_screenshot", "Export &View Screenshot…", "ask_view_screenshot", ("Shift+F12",),
               tip="render the source, target or superimposed view at a chosen width and height"),
)


class Inspector(QObject):
    """Panels and actions of the Inspect menu, on top of a :class:`MainWindow`.

    Parameters
    ----------
    window : MainWindow
    settings : QSettings
        Where the camera bookmarks are kept.
    """

    def __init__(self, window, settings: QSettings) -> None:
        super().__init__(window)
        self.w = window
        self._settings = settings
        self.panel = InspectPanel()
        self.overlay = OverlayPanel(window.document)
        self.bookmark_panel = BookmarkPanel()
        self.bookmarks = CameraBookmarks.from_json(settings.value(BOOKMARKS_KEY, "", type=str))
        self.bookmark_panel.set_names(self.bookmarks.names())
        #: the vertex shown (role, id), re-inspected when the result or its analysis changes
        self.inspected: tuple[str, int] | None = None
        self.inspection: VertexInspection | None = None
        self._hovered: tuple[str, int] | None = None
        self.clicks = ClickPick(window.views)
        self.clicks.clicked.connect(self._on_clicked)
        for view in window.views.values():
            view.hovered.connect(self._on_hovered)
        self.panel.go_requested.connect(self.inspect)
        self.overlay.message.connect(window.show_message)
        self.bookmark_panel.save_requested.connect(self.save_bookmark)
        self.bookmark_panel.restore_requested.connect(self.restore_bookmark)
        self.bookmark_panel.remove_requested.connect(self.remove_bookmark)
        window.document.mesh_changed.connect(lambda _role: self.clear())
        window.document.result_changed.connect(self._on_result_changed)

    # ------------------------------------------------------------- building
    def docks(self) -> list[tuple[str, object, Qt.DockWidgetArea]]:
        """(title, widget, area) of the Inspect docks: the panels are tabs of the left column, the view on the right."""
        area = Qt.DockWidgetArea
        return [(INSPECT_DOCK, self.panel, area.LeftDockWidgetArea), (OVERLAY_DOCK, self.overlay, area.RightDockWidgetArea),
                (BOOKMARK_DOCK, self.bookmark_panel, area.LeftDockWidgetArea)]

    def connect_actions(self) -> None:
        """Once the window has made the docks and the :data:`INSPECT_ACTIONS`: tabs, checks and links."""
        docks = [self.w.docks[title] for title, _w, _a in self.docks()]
        for title in (INSPECT_DOCK, BOOKMARK_DOCK):
            self.w.tabifyDockWidget(self.w.docks["Parameters"], self.w.docks[title])
        for dock in docks:  # shown on first use, like the calculus docks
            dock.hide()
        shown = self.w.docks[OVERLAY_DOCK].toggleViewAction()
        shown.toggled.connect(self.w.actions["show_superimposed"].setChecked)
        self.w.actions["link_lines"].setChecked(self.overlay.lines_box.isChecked())
        self.overlay.lines_box.toggled.connect(self.w.actions["link_lines"].setChecked)

    def place_in_file_menu(self) -> None:
        """Put Export View Screenshot in the File menu too, after Save Screenshot."""
        screenshot = self.w.actions["screenshot"]
        for menu_action in self.w.menuBar().actions():
            menu = menu_action.menu()
            entries = menu.actions() if menu is not None else []
            if screenshot in entries:
                after = entries.index(screenshot) + 1
                before = entries[after] if after < len(entries) else None
                menu.insertAction(before, self.w.actions["export_view_screenshot"])
                return

    def show_dock(self, title: str) -> None:
        """Show one of the Inspect docks in front of its tabs."""
        self.w.show_dock(title)

    # -------------------------------------------------------------- inspect
    def ask_vertex(self) -> None:
        """Show the inspector with its id box ready for typing."""
        self.show_dock(INSPECT_DOCK)
        self.panel.id_edit.setFocus()
        self.panel.id_edit.selectAll()

    def inspect(self, role: str, vertex: int | str) -> bool:
        """Inspect a vertex of ``"source"`` or ``"target"`` (an id or its typed text).

        The inspector shows its position, its image through the dense map, its error and
        distortion; both views mark the vertex and its image (a source vertex with no image on
        the target is marked on the source alone, and the texts say so). An id out of range is
        refused with a message naming the valid range; False then.
        """
        doc = self.w.document
        try:
            if role not in OTHER:
                raise GMDSError(f"inspect a source or target vertex, not a {role!r} one")
            vertex = parse_vertex_id(vertex, role, doc.mesh(role))
            if doc.mesh(OTHER[role]) is None:
                raise GMDSError(f"open a {OTHER[role]} mesh too: the inspector reads the map between both")
        except GMDSError as exc:
            self.show_dock(INSPECT_DOCK)
            self.panel.show_refusal(str(exc))
            self.w.show_message(str(exc))
            return False
        self.inspected = (role, vertex)
        self.panel.set_request(role, vertex)
        self._show(centre=self.panel.centre_box.isChecked())
        self.show_dock(INSPECT_DOCK)
        image = self.inspection.image
        if self.inspection.unmatched:
            where = f": no image on the {OTHER[role]}, {NO_IMAGE_REASON}"
        elif image is None:
            where = ""
        else:
            where = f" -> {OTHER[role]} face {image.face}, nearest vertex {image.nearest_vertex}"
        self.w.show_message(f"inspecting {role} vertex {vertex}{where}")
        return True

    def _show(self, centre: bool = False) -> None:
        """Inspect :attr:`inspected` again with the current result and mark it."""
        doc = self.w.document
        role, vertex = self.inspected
        self.inspection = inspect_vertex(role, vertex, doc.mesh("source"), doc.mesh("target"),
                                         doc.result, doc.analysis)
        self.panel.show_inspection(self.inspection)
        views = self.w.views
        views[role].set_overlay("inspect", self.inspection.position[None], INSPECT_RGB, size=22)
        image = self.inspection.image
        if image is None:
            views[OTHER[role]].remove_overlay("inspect")
        else:
            views[OTHER[role]].set_overlay("inspect", image.position[None], INSPECT_RGB, size=22)
        if centre:
            self._centre(views[role], self.inspection.position)
            if image is not None and not self.w.camera_link.linked:
                self._centre(views[OTHER[role]], image.position)

    @staticmethod
    def _centre(view, point: np.ndarray) -> None:
        """Turn nothing, move the camera so that it looks at ``point`` (same direction and distance)."""
        camera = view.plotter.renderer.GetActiveCamera()
        shift = np.asarray(point) - np.asarray(camera.GetFocalPoint())
        camera.SetFocalPoint(*point)
        camera.SetPosition(*(np.asarray(camera.GetPosition()) + shift))
        view.plotter.renderer.ResetCameraClippingRange()
        view.render()

    def clear(self) -> None:
        """Forget the inspected vertex and remove its marks."""
        self.inspected = self.inspection = None
        self.panel.show_inspection(None)
        for view in self.w.views.values():
            if view.has_overlay("inspect"):
                view.remove_overlay("inspect")

    def inspect_hovered(self) -> bool:
        """Inspect the vertex under the mouse (the one whose image the hover marks)."""
        if self._hovered is None:
            self.w.show_message("inspect: hover a vertex of either view first")
            return False
        return self.inspect(*self._hovered)

    def _on_hovered(self, role: str, vertex: int, _position) -> None:
        self._hovered = None if vertex < 0 else (role, vertex)

    def _on_clicked(self, role: str, vertex: int) -> None:
        """A click in navigate mode inspects the vertex while the inspector is shown and follows clicks."""
        if self.w.tool == "navigate" and self.panel.follow_box.isChecked() and self.panel.isVisible():
            self.inspect(role, vertex)

    def _on_result_changed(self) -> None:
        if self.inspected is not None and all(self.w.document.mesh(r) is not None for r in OTHER):
            self._show()

    # ---------------------------------------------------------- superimposed
    def set_superimposed_shown(self, shown: bool) -> None:
        """Show (and draw) or hide the superimposed view; shown, it takes about half the window's width."""
        dock = self.w.docks[OVERLAY_DOCK]
        if not shown:
            dock.hide()
            return
        self.show_dock(OVERLAY_DOCK)
        self.w.resizeDocks([dock], [max(400, self.w.width() // 3)], Qt.Orientation.Horizontal)
        self.overlay.refresh()

    # ------------------------------------------------------------ screenshot
    def shot_views(self) -> dict[str, object]:
        """The views a screenshot can be taken of, by name, and their plotters."""
        return {**{role: view.plotter for role, view in self.w.views.items()}, "superimposed": self.overlay.view.plotter}

    def plotter_of(self, view: str):
        """The plotter of a view name (the superimposed view is shown and drawn first).

        Raises
        ------
        GMDSError
            An unknown view name.
        """
        plotters = self.shot_views()
        if view not in plotters:
            raise GMDSError(f"no view {view!r}: one of {', '.join(plotters)}")
        if view == "superimposed" and not self.overlay.isVisible():
            self.set_superimposed_shown(True)
        return plotters[view]

    def save_view_screenshot(self, view: str, width: int, height: int, path: str | Path) -> bool:
        """Render one view (``"source"``, ``"target"``, ``"superimposed"``) at ``width`` x ``height``; write a PNG.

        The render window takes that size for the shot only (the camera keeps its view angle,
        so another aspect ratio shows more or less at the sides), then the view is redrawn.
        """
        failure = "Cannot save the view screenshot"
        if not (MIN_SIDE <= width <= MAX_SIDE and MIN_SIDE <= height <= MAX_SIDE):
            self.w.show_error(failure, f"{width} x {height} pixels: each side must be from {MIN_SIDE} to {MAX_SIDE}")
            return False
        try:
            plotter = self.plotter_of(view)
            image = np.asarray(plotter.screenshot(window_size=(int(width), int(height)), return_img=True))
            plotter.render()
            if image.shape[:2] != (height, width):
                raise GMDSError(f"the renderer gave {image.shape[1]} x {image.shape[0]} pixels, "
                                f"not the {width} x {height} asked")
            write_png(path, image[:, :, :3])
        except (OSError, GMDSError) as exc:
            self.w.show_error(failure, f"{path}: {exc}")
            return False
        self.w.progress.log(f"{view} view at {width} x {height} pixels written to {path}")
        return True

    def ask_view_screenshot(self) -> None:
        """Ask the view, the size and the file, then write the screenshot."""
        width, height = self.w.views["source"].plotter.window_size
        chosen = ask_view_screenshot(self.w, list(self.shot_views()), (2 * width, 2 * height))
        if chosen is None:
            return
        view, width, height = chosen
        path, _ = ask_save_path(self.w, self.w.recent, "Export view screenshot", f"gmds_{view}.png", "PNG (*.png)")
        if path:
            self.save_view_screenshot(view, width, height, path if path.lower().endswith(".png") else path + ".png")

    # ------------------------------------------------------------- bookmarks
    def show_bookmarks(self) -> None:
        """Show the camera bookmarks' panel."""
        self.show_dock(BOOKMARK_DOCK)

    def ask_bookmark_name(self) -> None:
        """Ask a name and save the current cameras under it."""
        proposed = f"view {len(self.bookmarks.names()) + 1}"
        name, ok = QInputDialog.getText(self.w, "Save camera bookmark", "Name:", text=proposed)
        if ok:
            self.save_bookmark(name)

    def save_bookmark(self, name: str) -> bool:
        """Keep the cameras of the source, target and superimposed views under ``name``."""
        poses = {view: camera_pose(plotter) for view, plotter in self.shot_views().items()}
        try:
            self.bookmarks.save(name, poses)
        except ValueError as exc:
            self.w.show_message(f"camera bookmark: {exc}")
            return False
        self._store_bookmarks(name.strip())
        self.w.show_message(f"camera bookmark {name.strip()!r} saved")
        return True

    def restore_bookmark(self, name: str) -> bool:
        """Put the views' cameras back where bookmark ``name`` has them."""
        if name not in self.bookmarks.names():
            self.w.show_message(f"no camera bookmark {name!r}")
            return False
        poses = self.bookmarks.poses(name)
        linked = self.w.camera_link.linked
        for view, plotter in self.shot_views().items():
            if view in poses and not (linked and view == "target"):  # linked: one camera, set once
                apply_pose(plotter, poses[view])
        if linked:
            self.w.views["target"].render()
        self.w.show_message(f"camera bookmark {name!r} restored")
        return True

    def add_bookmarks(self, text: str) -> None:
        """Take the bookmarks of a session (JSON text; a name already kept takes the session's cameras)."""
        for name in (loaded := CameraBookmarks.from_json(text)).names():
            self.bookmarks.save(name, loaded.poses(name))
        if loaded.names():
            self._store_bookmarks(None)

    def remove_bookmark(self, name: str) -> None:
        """Forget a bookmark."""
        self.bookmarks.remove(name)
        self._store_bookmarks(None)

    def _store_bookmarks(self, selected: str | None) -> None:
        self._settings.setValue(BOOKMARKS_KEY, self.bookmarks.to_json())
        self._settings.sync()
        self.bookmark_panel.set_names(self.bookmarks.names(), selected)

    # ---------------------------------------------------------------- close
    def close_plotters(self) -> None:
        """Stop watching the views' clicks and release the superimposed view's render window."""
        self.clicks.detach()
        self.overlay.view.close_plotter()
