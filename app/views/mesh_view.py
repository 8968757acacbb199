"""One 3D view of one mesh (source or target): surface colours, overlays, picking.

The surface actor is added once per mesh; colours change in place (``set_colours``), and
overlays of a fixed size move in place, so strokes and live updates never re-add actors.
Left-button events are taken from VTK while a tool is active (``capture_left``) and turned
into surface picks: the eye ray through the pixel against a static cell locator, then the
nearest corner of the hit triangle.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pyvista as pv
from PySide6.QtCore import QEvent, QObject, QPoint, Qt, Signal
from PySide6.QtWidgets import QVBoxLayout, QWidget
from pyvistaqt import QtInteractor
from scipy.spatial import cKDTree
from vtkmodules.vtkCommonCore import mutable
from vtkmodules.vtkCommonDataModel import vtkStaticCellLocator

from gmds_core import TriMesh

from .palette import BACKGROUND
from .polydata import cross_segments, mesh_polydata, textured_polydata, vertex_normals

__all__ = ["OVERLAY_LIFT", "MeshView", "Overlay"]

#: markers float this share of the mesh diagonal above the surface
OVERLAY_LIFT = 0.006


class Overlay:
    """A set of markers drawn over the surface in one style.

    Parameters
    ----------
    style : {"spheres", "crosses"}
        Screen-sized spheres, or three-axis line crosses of ``size`` world units.
    size : float
        Sphere diameter in pixels, or cross half-length in world units.
    """

    def __init__(self, style: str, size: float) -> None:
        self.style = style
        self.size = size
        self.poly: pv.PolyData | None = None
        self.count = -1
        self.centres = np.zeros((0, 3))  # on the surface, before lifting


class MeshView(QWidget):
    """A QtInteractor showing one mesh with colours and overlays.

    Parameters
    ----------
    role : {"source", "target"}

    Signals
    -------
    pressed(str, int, object)
        Role, vertex and (3,) position of a left press on the surface (tool mode only).
    dragged(str, int, object)
        The same while the left button moves over the surface (tool mode only).
    released(str)
        Left button released (tool mode only).
    missed(str)
        Role of a left press off the surface (tool mode only).
    hovered(str, int, object)
        Vertex (-1 off the surface) and position under a moving mouse with no button down.
    """

    pressed = Signal(str, int, object)
    dragged = Signal(str, int, object)
    released = Signal(str)
    missed = Signal(str)
    hovered = Signal(str, int, object)

    def __init__(self, role: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.role = role
        # no multisampling: with software OpenGL (llvmpipe, as under Xvfb) 4x MSAA makes a frame of a
        # 22k-vertex mesh take 190 ms instead of 40 ms; FXAA costs 80 ms
        self.plotter = QtInteractor(self, auto_update=False, multi_samples=0)
        self.plotter.set_background(BACKGROUND)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plotter.interactor)
        self.capture_left = False
        self.hover_enabled = True
        self.mesh: TriMesh | None = None
        self.poly: pv.PolyData | None = None
        self._rgb: np.ndarray | None = None
        self._surface = None
        #: the surface split along its UV seams while a texture image is drawn, and each point's vertex
        self._textured: pv.PolyData | None = None
        self._corner_vertex: np.ndarray | None = None
        self._tree: cKDTree | None = None
        self._locator = vtkStaticCellLocator()
        self._left_down = False
        self._last_hover = -2
        self._overlays: dict[str, Overlay] = {}
        self._title = ""
        self.plotter.interactor.installEventFilter(self)

    # ---------------------------------------------------------------- mesh
    @property
    def scale(self) -> float:
        """Length of the mesh's bounding-box diagonal (1 without a mesh)."""
        if self.mesh is None:
            return 1.0
        v = self.mesh.vertices
        return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0))) or 1.0

    def set_mesh(self, mesh: TriMesh | None, title: str = "") -> None:
        """Show a new mesh (or none); overlays are removed."""
        for name in list(self._overlays):
            self.remove_overlay(name)
        self.plotter.remove_actor("surface", render=False)
        self.plotter.remove_actor("textured", render=False)
        self._textured = self._corner_vertex = None
        self.mesh, self.poly, self._rgb, self._surface, self._tree = mesh, None, None, None, None
        self._title = title
        if mesh is not None:
            self.poly = mesh_polydata(mesh)
            self._surface = self.plotter.add_mesh(
                self.poly,
                scalars="rgb",
                rgb=True,
                name="surface",
                show_scalar_bar=False,
                reset_camera=False,
                render=False,
                specular=0.15,
                specular_power=20,
            )
            # pyvista draws facets flat unless asked; the vertex normals are there for smooth shading
            self._surface.prop.interpolation = "gouraud"
            self._rgb = self.poly.point_data["rgb"]  # a view on the VTK array: writes go straight in
            self._tree = cKDTree(mesh.vertices)
            self._locator.SetDataSet(self.poly)
            self._locator.BuildLocator()
            self.plotter.reset_camera(render=False)
        self.set_text("title", title, "upper_left", 11)
        self.render()

    def set_colours(self, rgb: np.ndarray, ids: np.ndarray | None = None) -> None:
        """Recolour the surface in place.

        Parameters
        ----------
        rgb : (M, 3) uint8, or (k, 3) with ``ids``
        ids : (k,) int, optional
            Only these vertices change.
        """
        if self._rgb is None:
            return
        if ids is None:
            self._rgb[:] = rgb
        else:
            self._rgb[ids] = rgb
        self.poly.GetPointData().GetArray("rgb").Modified()
        if self._textured is not None:  # the colours tint the image (white leaves it as it is)
            self._textured.point_data["rgb"][:] = self._rgb[self._corner_vertex]
            self._textured.GetPointData().GetArray("rgb").Modified()
        self.render()

    def set_texture(self, mesh: TriMesh | None, image: np.ndarray | None = None) -> None:
        """Draw the surface with a texture image through ``mesh``'s UVs; None goes back to vertex colours.

        The surface colours (:meth:`set_colours`) multiply the image, so white shows it as it is
        and a tint (the mask) stays visible; picking is unchanged.

        Parameters
        ----------
        mesh : TriMesh or None
            The shown mesh's vertices and faces with ``uv`` and ``face_uv`` (its own or carried ones).
        image : (H, W, 3) float in [0, 1] or uint8
        """
        if mesh is None and self._textured is None:
            return  # vertex colours already: no redraw
        self.plotter.remove_actor("textured", render=False)
        self._textured = self._corner_vertex = None
        if self._surface is not None:
            self._surface.SetVisibility(True)
        if mesh is None or self.mesh is None:
            self.render()
            return
        if (mesh.n_vertices, mesh.n_faces) != (self.mesh.n_vertices, self.mesh.n_faces):
            raise ValueError(f"a texture on {mesh.n_vertices} vertices and {mesh.n_faces} faces for a view of "
                             f"{self.mesh.n_vertices} and {self.mesh.n_faces}")
        pixels = np.asarray(image)
        if pixels.dtype != np.uint8:
            pixels = np.clip(np.rint(pixels * 255.0), 0, 255).astype(np.uint8)
        self._textured, self._corner_vertex = textured_polydata(mesh, self.positions())
        self._textured.point_data["rgb"][:] = self._rgb[self._corner_vertex]
        actor = self.plotter.add_mesh(
            self._textured, texture=pv.Texture(pixels), scalars="rgb", rgb=True, name="textured",
            pickable=False, show_scalar_bar=False, reset_camera=False, render=False, specular=0.15, specular_power=20,
        )
        actor.prop.interpolation = "gouraud"
        self._surface.SetVisibility(False)
        self.render()

    def drawn_texture(self) -> tuple[np.ndarray, tuple[int, int]] | None:
        """What the textured surface draws: its texture coordinates (K, 2) and the image's (width, height).

        None while the surface shows vertex colours.
        """
        actor = self.plotter.actors.get("textured")
        if actor is None or self._textured is None:
            return None
        width, height = actor.texture.dimensions[:2]
        return np.array(self._textured.active_texture_coordinates), (width, height)

    def set_positions(self, vertices: np.ndarray | None = None, title: str | None = None) -> None:
        """Move the surface's vertices in place (a blend, an ensemble shape); None restores the mesh.

        Parameters
        ----------
        vertices : (M, 3) float, optional
            New positions of the shown mesh's vertices (same order); picking follows them.
        title : str, optional
            Replaces the view's title line.
        """
        if self.poly is None:
            return
        shown = self.mesh.vertices if vertices is None else np.asarray(vertices, dtype=np.float64)
        if shown.shape != (self.mesh.n_vertices, 3):
            raise ValueError(f"{shown.shape} positions for a mesh of {self.mesh.n_vertices} vertices")
        # a fresh array: the polydata's first points share memory with the (read-only) mesh
        self.poly.points = np.array(shown, dtype=np.float64)
        self.poly.point_data["Normals"][:] = vertex_normals(replace(self.mesh, vertices=shown))
        self.poly.GetPointData().GetArray("Normals").Modified()
        if self._textured is not None:
            self._textured.points = self.poly.points[self._corner_vertex]
            self._textured.point_data["Normals"][:] = self.poly.point_data["Normals"][self._corner_vertex]
            self._textured.GetPointData().GetArray("Normals").Modified()
        self._tree = cKDTree(shown)
        self._locator.SetDataSet(self.poly)
        self._locator.BuildLocator()
        if title is not None:
            self.set_text("title", title, "upper_left", 11)
        self.render()

    def positions(self) -> np.ndarray:
        """(M, 3) float: a copy of the vertex positions the surface actor draws now."""
        if self._surface is None:
            return np.zeros((0, 3))
        return np.array(self._surface.GetMapper().GetInput().GetPoints().GetData())

    def colours(self) -> np.ndarray:
        """(M, 3) uint8: a copy of the current surface colours."""
        return np.array(self._rgb) if self._rgb is not None else np.zeros((0, 3), np.uint8)

    def render(self) -> None:
        """Redraw now."""
        self.plotter.render()

    # ------------------------------------------------------------- overlays
    def set_overlay(
        self,
        name: str,
        positions: np.ndarray,
        colours,
        style: str = "spheres",
        size: float = 12.0,
        labels: list[str] | None = None,
        render: bool = True,
    ) -> None:
        """Draw (or move) a set of markers.

        Parameters
        ----------
        name : str
            Overlays of the same name replace each other; same count and style move in place.
        positions : (n, 3) float
        colours : (3,) float in [0, 1] for all, or (n, 3) uint8 per marker
        style : {"spheres", "crosses"}
        size : float
            Pixels for spheres; for crosses a fraction of the mesh diagonal.
        labels : list of str, optional
            Text drawn beside each marker (seed numbers).
        """
        centres = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        if len(centres) == 0:
            self.remove_overlay(name, render=render)
            return
        positions = self._lifted(centres)
        per_point = np.ndim(colours) == 2
        overlay = self._overlays.get(name)
        in_place = (
            overlay is not None
            and overlay.style == style
            and overlay.count == len(positions)
            and overlay.poly is not None
            and labels is None
        )
        if in_place:
            if style == "spheres":
                overlay.poly.points = positions
                if size != overlay.size:  # a new marker size
                    self.plotter.actors[name].GetProperty().SetPointSize(size)
                    overlay.size = size
            else:
                overlay.poly.points = cross_segments(positions, size * self.scale).points
            if per_point:
                overlay.poly.point_data["rgb"] = np.repeat(colours, 6 if style == "crosses" else 1, axis=0)
        else:
            overlay = Overlay(style, size)
            if style == "spheres":
                poly = pv.PolyData(positions)
                kwargs = dict(style="points", point_size=size, render_points_as_spheres=True)
            else:
                poly = cross_segments(positions, size * self.scale)
                kwargs = dict(line_width=5, lighting=False)
            if per_point:
                poly.point_data["rgb"] = np.repeat(colours, 6 if style == "crosses" else 1, axis=0)
                kwargs.update(scalars="rgb", rgb=True, show_scalar_bar=False)
            else:
                kwargs.update(color=colours)
            self.plotter.add_mesh(poly, name=name, reset_camera=False, render=False, pickable=False, **kwargs)
            overlay.poly, overlay.count = poly, len(positions)
            self._overlays[name] = overlay
            self.plotter.remove_actor(name + "_labels", render=False)
            if labels is not None:
                lifted = positions + 0.01 * self.scale
                self.plotter.add_point_labels(
                    lifted,
                    labels,
                    name=name + "_labels",
                    font_size=14,
                    bold=True,
                    text_color="white",
                    shape_color="black",
                    shape_opacity=0.55,
                    show_points=False,
                    always_visible=True,
                    reset_camera=False,
                    render=False,
                )
        overlay.centres = centres
        if render:
            self.render()

    def _lifted(self, positions: np.ndarray) -> np.ndarray:
        """Markers moved off the surface along the nearest vertex normal, so they are not half hidden."""
        if self._tree is None or len(positions) == 0:
            return positions
        _, nearest = self._tree.query(positions)
        normals = np.asarray(self.poly.point_data["Normals"])[nearest]
        return positions + OVERLAY_LIFT * self.scale * normals

    def remove_overlay(self, name: str, render: bool = True) -> None:
        """Remove an overlay (no error if absent)."""
        self._overlays.pop(name, None)
        self.plotter.remove_actor(name, render=False)
        self.plotter.remove_actor(name + "_labels", render=False)
        if render:
            self.render()

    def set_overlays_visible(self, visible: bool) -> None:
        """Show or hide every overlay (markers of the mesh's own positions, off a moved shape)."""
        for name in self._overlays:
            for actor_name in (name, name + "_labels"):
                actor = self.plotter.actors.get(actor_name)
                if actor is not None:
                    actor.SetVisibility(visible)
        self.render()

    def has_overlay(self, name: str) -> bool:
        """Whether an overlay of that name is shown."""
        return name in self._overlays

    def overlay_positions(self, name: str) -> np.ndarray:
        """(n, 3) float: marker centres of an overlay on the surface (empty if absent)."""
        overlay = self._overlays.get(name)
        if overlay is None or overlay.poly is None:
            return np.zeros((0, 3))
        return overlay.centres.copy()

    def set_colour_bar(self, title: str | None, cmap: str = "YlOrRd", vmin: float = 0.0, vmax: float = 1.0) -> None:
        """A vertical colour bar at the right of the view for ``vmin .. vmax`` in ``cmap``; None removes it."""
        self.plotter.remove_actor("colour_bar", render=False)
        if title is None:
            return
        from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor

        table = pv.LookupTable(cmap=cmap)
        table.scalar_range = (vmin, vmax)
        bar = vtkScalarBarActor()
        bar.SetLookupTable(table)
        bar.SetTitle(title)
        bar.SetNumberOfLabels(5)
        bar.SetLabelFormat("%.3g")
        bar.SetVerticalTitleSeparation(8)  # the title clear of the top label
        bar.SetMaximumWidthInPixels(70)
        bar.GetPositionCoordinate().SetValue(0.88, 0.1)
        bar.SetWidth(0.1)
        bar.SetHeight(0.6)
        for text in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
            text.SetColor(1.0, 1.0, 1.0)
            text.SetFontSize(12)
            text.ItalicOff()
            text.ShadowOff()
        self.plotter.add_actor(bar, name="colour_bar", reset_camera=False, render=False)

    def colour_bar_range(self) -> tuple[float, float] | None:
        """The range of the colour bar shown, or None."""
        bar = self.plotter.actors.get("colour_bar")
        return None if bar is None else tuple(bar.GetLookupTable().GetRange())

    def set_text(self, name: str, text: str, position: str = "lower_left", size: int = 10) -> None:
        """A line of text in a corner of the view (empty text removes it)."""
        self.plotter.remove_actor(name, render=False)
        if text:
            self.plotter.add_text(
                text, position=position, font_size=size, color="white", name=name, render=False
            )

    # --------------------------------------------------------------- picking
    def pick(self, x: float, y: float) -> tuple[int, np.ndarray] | None:
        """The mesh vertex under a widget position.

        Parameters
        ----------
        x, y : float
            Widget coordinates in logical pixels (Qt convention, y down).

        Returns
        -------
        (vertex, position) or None
            Nearest corner of the first triangle along the eye ray, and the hit point (3,).
            The static cell locator answers in O(log F), about 0.1 ms on 44k faces.
        """
        if self.mesh is None:
            return None
        ratio = self.plotter.interactor.devicePixelRatioF()
        height = self.plotter.interactor.height()
        renderer = self.plotter.renderer
        ends = []
        for depth in (0.0, 1.0):  # the eye ray through the pixel, from the near to the far plane
            renderer.SetDisplayPoint(x * ratio, (height - y - 1) * ratio, depth)
            renderer.DisplayToWorld()
            world = renderer.GetWorldPoint()
            ends.append([world[i] / world[3] for i in range(3)])
        t, position, pcoords = mutable(0.0), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        sub_id, cell = mutable(0), mutable(-1)
        hit = self._locator.IntersectWithLine(ends[0], ends[1], 0.0, t, position, pcoords, sub_id, cell)
        if not hit or int(cell) < 0:
            return None
        position = np.array(position)
        corners = self.mesh.faces[int(cell)]
        nearest = corners[np.argmin(np.linalg.norm(self.mesh.vertices[corners] - position, axis=1))]
        return int(nearest), position

    def vertices_within(self, position: np.ndarray, radius: float) -> np.ndarray:
        """(k,) int: vertices within ``radius`` (world units) of a point."""
        if self._tree is None:
            return np.zeros(0, dtype=np.int64)
        return np.asarray(self._tree.query_ball_point(position, radius), dtype=np.int64)

    def display_position(self, world: np.ndarray) -> QPoint:
        """Widget position (logical pixels) where a world point is drawn."""
        renderer = self.plotter.renderer
        renderer.SetWorldPoint(*np.asarray(world, dtype=float), 1.0)
        renderer.WorldToDisplay()
        dx, dy, _ = renderer.GetDisplayPoint()
        ratio = self.plotter.interactor.devicePixelRatioF()
        height = self.plotter.interactor.height()
        return QPoint(round(dx / ratio), round(height - 1 - dy / ratio))

    def screenshot(self) -> np.ndarray:
        """(H, W, 3) uint8 image of the view as drawn now."""
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(return_img=True))

    def close_plotter(self) -> None:
        """Release the VTK render window (call when the window closes)."""
        self.plotter.interactor.removeEventFilter(self)
        self.plotter.close()

    # ----------------------------------------------------------------- events
    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt API)
        """Turn left-button events into picks while a tool is active; report hovering."""
        kind = event.type()
        if kind in (QEvent.Type.KeyPress, QEvent.Type.KeyRelease):
            # keys that no menu shortcut took: keep them from VTK, whose defaults ('q', 'e')
            # would close the render window
            return True
        if kind == QEvent.Type.MouseButtonPress and event.button() == Qt.MouseButton.LeftButton:
            if not self.capture_left:
                return False
            self._left_down = True
            hit = self.pick(event.position().x(), event.position().y())
            if hit is None:
                self.missed.emit(self.role)
            else:
                self.pressed.emit(self.role, hit[0], hit[1])
            return True
        if kind == QEvent.Type.MouseMove:
            x, y = event.position().x(), event.position().y()
            if self._left_down and self.capture_left:
                hit = self.pick(x, y)
                if hit is not None:
                    self.dragged.emit(self.role, hit[0], hit[1])
                return True
            if event.buttons() == Qt.MouseButton.NoButton and self.hover_enabled:
                hit = self.pick(x, y)
                vertex = -1 if hit is None else hit[0]
                if vertex != self._last_hover:
                    self._last_hover = vertex
                    self.hovered.emit(self.role, vertex, None if hit is None else hit[1])
            return False
        if kind == QEvent.Type.MouseButtonRelease and event.button() == Qt.MouseButton.LeftButton:
            if not (self.capture_left and self._left_down):
                return False
            self._left_down = False
            self.released.emit(self.role)
            return True
        return False
