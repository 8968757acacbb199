"""Which made shape the source view shows: the mesh itself, a blend, or an ensemble shape.

A blend and an ensemble shape all live on the source's vertices, so they are drawn by moving
the source view's vertices in place. One owner at a time: the panel that showed last; when it
lets go, the source mesh and the colour mode's colours come back.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Signal

from ..model.document import Document
from .correspondence_view import CorrespondenceView, tinted
from .mesh_view import MeshView

__all__ = ["ShapeDisplay"]


class ShapeDisplay(QObject):
    """Shows shapes made on the source's vertices in the source view.

    Parameters
    ----------
    document : Document
    view : MeshView
        The source view.
    colours : CorrespondenceView
        Restores the colour mode's colours when no made shape is shown.

    Signals
    -------
    owner_changed(str)
        The owner that now shows its shape ("" for none).
    """

    owner_changed = Signal(str)

    def __init__(self, document: Document, view: MeshView, colours: CorrespondenceView) -> None:
        super().__init__()
        self._doc, self.view, self._colours = document, view, colours
        self.owner = ""
        document.mesh_changed.connect(self._on_mesh_changed)

    def show(self, owner: str, vertices: np.ndarray, title: str, rgb: np.ndarray | None = None) -> None:
        """Draw ``vertices`` (M_s, 3) on the source view, with ``rgb`` (M_s, 3) uint8 if given."""
        self.view.set_positions(vertices, title)
        self.view.set_overlays_visible(False)  # seeds and levels sit on the source's own positions
        if rgb is not None:
            self.view.set_texture(None)  # a blend's colours are its own, per vertex
            self.view.set_colours(tinted(rgb, self._doc.mask))
        if owner != self.owner:
            self.owner = owner
            self.owner_changed.emit(owner)

    def release(self, owner: str) -> None:
        """Give the view back to the source mesh, if ``owner`` holds it."""
        if owner != self.owner:
            return
        self.owner = ""
        mesh = self._doc.mesh("source")
        if mesh is not None:
            self.view.set_positions(None, f"source: {mesh.name} ({mesh.n_vertices} vertices)")
            self.view.set_overlays_visible(True)
            self._colours.refresh()
        self.owner_changed.emit("")

    def _on_mesh_changed(self, role: str) -> None:
        if role == "source" and self.owner:
            self.owner = ""  # the view already shows the new mesh
            self.owner_changed.emit("")
