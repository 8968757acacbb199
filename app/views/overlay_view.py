"""The superimposed view: source and target in one 3D view, each in its own colour, and link lines.

Where the target goes and which points the lines join are computed by
:mod:`app.model.superimposition`; this view only draws them. Each mesh's actor is added
again only when its faces change; a new placement moves the points in place.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pyvista as pv
from PySide6.QtWidgets import QWidget

from gmds_core import TriMesh

from .mesh_view import MeshView
from .polydata import mesh_polydata, vertex_normals

__all__ = ["LINK_RGB", "SOURCE_RGB", "TARGET_RGB", "OverlayView"]

#: the source in blue, the target in orange, the links in yellow (told apart on the dark background)
SOURCE_RGB = (0.45, 0.65, 1.0)
TARGET_RGB = (1.0, 0.62, 0.3)
LINK_RGB = (1.0, 0.95, 0.2)


class OverlayView(MeshView):
    """A :class:`MeshView` that draws both meshes and the lines between matched points.

    It shows no mesh of its own (nothing to pick or hover); its plotter, redraw, screenshot,
    closing and key handling are the mesh view's.

    Parameters
    ----------
    parent : QWidget, optional
    """

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__("superimposed", parent)
        self.hover_enabled = False
        self._polys: dict[str, pv.PolyData | None] = {"source": None, "target": None}
        self._meshes: dict[str, TriMesh | None] = {"source": None, "target": None}
        self.setMinimumSize(200, 160)

    def show_meshes(
        self, source: TriMesh | None, target: TriMesh | None, placed: np.ndarray | None, refit: bool = False
    ) -> None:
        """Draw the source where it is and the target at ``placed``.

        Parameters
        ----------
        source, target : TriMesh or None
        placed : (M_t, 3) float or None
            The target's vertices as drawn; None draws it where it is.
        refit : bool
            Fit both in the view, looking the same way; a new pair is always seen from the front.
        """
        changed = source is not self._meshes["source"] or target is not self._meshes["target"]
        for role, mesh, colour in (("source", source, SOURCE_RGB), ("target", target, TARGET_RGB)):
            vertices = None if mesh is None else mesh.vertices if role == "source" or placed is None else placed
            self._draw(role, mesh, vertices, colour)
        if changed:  # a new pair: from the front (+z towards the viewer, y up), as the side-by-side views
            self.plotter.view_xy(render=False)
        if changed or refit:
            self.plotter.reset_camera(render=False)
        title = " + ".join(f"{m.name} ({role})" for role, m in self._meshes.items() if m is not None)
        self.set_text("title", title, "upper_left", 11)
        self.render()

    def _draw(self, role: str, mesh: TriMesh | None, vertices: np.ndarray | None, colour) -> None:
        old = self._meshes[role]
        if mesh is None:
            self.plotter.remove_actor(role, render=False)
            self._polys[role], self._meshes[role] = None, None
            return
        if old is not mesh or self._polys[role] is None:
            poly = mesh_polydata(mesh)
            actor = self.plotter.add_mesh(poly, color=colour, name=role, reset_camera=False, render=False,
                                          specular=0.2, specular_power=20, pickable=False)
            actor.prop.interpolation = "gouraud"
            self._polys[role], self._meshes[role] = poly, mesh
        poly = self._polys[role]
        poly.points = np.array(vertices, dtype=np.float64)
        poly.point_data["Normals"][:] = vertex_normals(replace(mesh, vertices=np.array(poly.points)))
        poly.GetPointData().GetArray("Normals").Modified()

    def set_links(self, starts: np.ndarray | None, ends: np.ndarray | None) -> None:
        """Draw one line from each start to its end; None (or no lines) removes them.

        Parameters
        ----------
        starts, ends : (L, 3) float
        """
        self.plotter.remove_actor("links", render=False)
        if starts is not None and len(starts):
            n = len(starts)
            points = np.empty((2 * n, 3))
            points[0::2], points[1::2] = starts, ends
            cells = np.column_stack([np.full(n, 2), np.arange(0, 2 * n, 2), np.arange(1, 2 * n, 2)]).ravel()
            self.plotter.add_mesh(pv.PolyData(points, lines=cells), color=LINK_RGB, line_width=2,
                                  lighting=False, name="links", reset_camera=False, render=False, pickable=False)
        self.render()

    def link_count(self) -> int:
        """Number of line cells the links actor draws (0 without one)."""
        actor = self.plotter.actors.get("links")
        return 0 if actor is None else int(actor.GetMapper().GetInput().GetNumberOfLines())

    def drawn_points(self, role: str) -> np.ndarray:
        """(M, 3) float: a copy of the vertices drawn for ``"source"`` or ``"target"`` (empty without)."""
        actor = self.plotter.actors.get(role)
        if actor is None:
            return np.zeros((0, 3))
        return np.array(actor.GetMapper().GetInput().GetPoints().GetData())

