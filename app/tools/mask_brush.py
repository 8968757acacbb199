"""The lip-exclusion mask brush (Section 4, Fig. 6): paint and erase a source region."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoStack
from scipy.sparse.csgraph import connected_components

from ..model.document import Document
from ..model.undo_commands import MaskEdit
from ..views.mesh_view import MeshView

__all__ = ["MaskBrush", "filled_mask"]

#: dots of the brush outline drawn under the mouse
RING_POINTS = 48


def filled_mask(faces: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The mask with every enclosed unmasked region filled in.

    Parameters
    ----------
    faces : (F, 3) int
    mask : (M,) bool

    Returns
    -------
    (M,) bool
        Unmasked vertices outside the largest unmasked connected region become masked, so
        painting a ring around the lips and filling masks the lips inside it.
    """
    mask = np.asarray(mask, dtype=bool)
    keep = ~mask[faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)].any(axis=1)  # edges between free vertices
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)[keep]
    m = len(mask)
    graph = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    free = ~mask
    if not free.any():
        return mask.copy()
    sizes = np.bincount(label[free], minlength=label.max() + 1)
    return mask | (label != np.argmax(sizes))


class MaskBrush(QObject):
    """Paint (or erase) the source mask with a spherical brush; one undo step per stroke.

    Parameters
    ----------
    document : Document
    undo_stack : QUndoStack
    source_view : MeshView

    Attributes
    ----------
    mode : {"paint", "erase"} or None
        None while another tool is active.
    radius_fraction : float
        Brush radius as a share of the source's bounding-box diagonal.

    Signals
    -------
    message(str)
    """

    message = Signal(str)

    def __init__(self, document: Document, undo_stack: QUndoStack, source_view: MeshView) -> None:
        super().__init__()
        self._doc, self._undo, self._view = document, undo_stack, source_view
        self.mode: str | None = None
        self.radius_fraction = 0.04
        self._before: np.ndarray | None = None

    @property
    def radius(self) -> float:
        """Brush radius in world units."""
        return self.radius_fraction * self._view.scale

    def on_pressed(self, role: str, vertex: int, position: np.ndarray) -> None:
        """Start a stroke."""
        if self.mode is not None and role != "source":
            self.message.emit("the mask is painted on the source (left) view")
        if self.mode is None or role != "source" or self._doc.mask is None:
            return
        self._before = np.array(self._doc.mask)
        self._dab(position)

    def on_missed(self, role: str) -> None:
        """A left press off the surface while painting or erasing."""
        if self.mode is not None:
            self.message.emit(f"missed the {role} surface: press on the mesh itself to {self.mode}")

    def on_dragged(self, role: str, vertex: int, position: np.ndarray) -> None:
        """Continue a stroke."""
        if self._before is not None and role == "source":
            self._dab(position)
        self.show_cursor(role, vertex, position)

    def on_released(self, role: str) -> None:
        """End a stroke: one undo step for all of it."""
        if self._before is None:
            return
        before, self._before = self._before, None
        after = np.array(self._doc.mask)
        changed = int(np.sum(before != after))
        if changed:
            verb = "paint" if self.mode == "paint" else "erase"
            self._undo.push(MaskEdit(self._doc, before, after, f"{verb} mask"))
            self.message.emit(f"mask: {verb} {changed} vertices, {int(after.sum())} masked in all")

    def _dab(self, position: np.ndarray) -> None:
        ids = self._view.vertices_within(position, self.radius)
        self._doc.paint_mask(ids, self.mode == "paint")

    def show_cursor(self, role: str, vertex: int, position) -> None:
        """Draw the brush outline under the mouse in paint/erase mode."""
        if self.mode is None or role != "source" or position is None or vertex < 0:
            self._view.remove_overlay("brush", render=self.mode is not None)
            return
        normal = np.asarray(self._view.poly.point_data["Normals"][vertex], dtype=np.float64)
        helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
        u = np.cross(normal, helper)
        u /= np.linalg.norm(u) or 1.0
        v = np.cross(normal, u)
        angle = np.linspace(0.0, 2 * np.pi, RING_POINTS, endpoint=False)[:, None]
        ring = position + self.radius * (np.cos(angle) * u + np.sin(angle) * v) + 0.01 * self.radius * normal
        colour = (1.0, 0.9, 0.2) if self.mode == "paint" else (0.4, 0.9, 1.0)
        self._view.set_overlay("brush", ring, colour, size=5)  # same count: moves in place

    # ------------------------------------------------------------ whole mask
    def _replace(self, after: np.ndarray, text: str) -> None:
        before = np.array(self._doc.mask)
        if not np.array_equal(before, after):
            self._undo.push(MaskEdit(self._doc, before, after, text))
        self.message.emit(f"mask: {int(after.sum())} vertices masked")

    def fill(self) -> None:
        """Fill every region the painted mask encloses."""
        if self._doc.mask is not None:
            self._replace(filled_mask(self._doc.mesh("source").faces, self._doc.mask), "fill mask")

    def clear(self) -> None:
        """Unmask everything."""
        if self._doc.mask is not None:
            self._replace(np.zeros_like(self._doc.mask), "clear mask")

    def load(self, mask: np.ndarray, name: str) -> None:
        """Replace the mask by one read from a file (one undo step)."""
        self._replace(np.asarray(mask, dtype=bool), f"load mask {name}")
