"""Seed pairs by clicking: source then target; drag to move, click to select; numbered glyphs."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoStack

from ..model.document import Document
from ..model.undo_commands import SeedEdit
from ..views.mesh_view import MeshView
from ..views.palette import distinct_colours

__all__ = ["SeedTool"]

#: a press within this share of the mesh diagonal of a seed grabs it
GRAB_RADIUS = 0.03


class SeedTool(QObject):
    """Turns picks on the two views into seed edits, and draws the seeds on both views.

    Parameters
    ----------
    document : Document
    undo_stack : QUndoStack
    views : dict of str -> MeshView
        ``"source"`` and ``"target"``.

    Signals
    -------
    message(str)
        A hint for the status bar.
    """

    message = Signal(str)

    def __init__(self, document: Document, undo_stack: QUndoStack, views: dict[str, MeshView]) -> None:
        super().__init__()
        self._doc, self._undo, self._views = document, undo_stack, views
        self._drag: tuple | None = None  # (pair index, role, seeds before the drag)
        self.active = False
        document.seeds_changed.connect(self.redraw)

    # -------------------------------------------------------------- picking
    def on_pressed(self, role: str, vertex: int, position: np.ndarray) -> None:
        """A left press on ``role``'s surface."""
        if not self.active:
            return
        grabbed = self._seed_near(role, position)
        if grabbed is not None:
            self._doc.select_seed(grabbed)
            self._drag = (grabbed, role, self._doc.seeds)
            self.message.emit(f"seed {grabbed + 1} selected: drag to move it, Delete removes it")
            return
        self._drag = None
        if role == "source":
            self._doc.select_seed(None)
            self._doc.set_pending_source(vertex)
            self.message.emit(f"source vertex {vertex}: now click its match on the target")
        elif self._doc.pending_source is None:
            self.message.emit("click the source point first, then its match on the target")
        else:
            before = self._doc.seeds
            after = before.added(self._doc.pending_source, vertex)
            self._doc.set_pending_source(None)
            self._undo.push(SeedEdit(self._doc, before, after, f"add seed {len(after)}"))
            self._doc.select_seed(len(after) - 1)
            self.message.emit(f"seed {len(after)}: source {after.pairs[-1][0]} -> target {vertex}")

    def on_dragged(self, role: str, vertex: int, position: np.ndarray) -> None:
        """The left button moves over ``role``'s surface."""
        if not self.active or self._drag is None or self._drag[1] != role:
            return
        index = self._drag[0]
        if self._doc.seeds.of_role(role)[index] != vertex:
            self._doc.set_seeds(self._doc.seeds.moved(index, role, vertex))  # live; one undo step on release

    def on_released(self, role: str) -> None:
        """The left button is released."""
        if self._drag is None:
            return
        index, drag_role, before = self._drag
        self._drag = None
        after = self._doc.seeds
        if after != before:
            self._undo.push(SeedEdit(self._doc, before, after, f"move seed {index + 1}"))
            self.message.emit(
                f"seed {index + 1} moved to {drag_role} vertex {after.of_role(drag_role)[index]}"
            )

    def _seed_near(self, role: str, position: np.ndarray) -> int | None:
        ids = self._doc.seeds.of_role(role)
        mesh = self._doc.mesh(role)
        if not len(ids) or mesh is None:
            return None
        gaps = np.linalg.norm(mesh.vertices[ids] - position, axis=1)
        best = int(np.argmin(gaps))
        return best if gaps[best] < GRAB_RADIUS * self._views[role].scale else None

    # --------------------------------------------------------------- edits
    def delete_selected(self) -> bool:
        """Remove the selected pair (or the pending source click); False if nothing was selected."""
        if self._doc.pending_source is not None:
            self._doc.set_pending_source(None)
            return True
        index = self._doc.selected_seed
        if index is None:
            return False
        before = self._doc.seeds
        self._doc.select_seed(None)
        self._undo.push(SeedEdit(self._doc, before, before.removed(index), f"delete seed {index + 1}"))
        return True

    def cancel(self) -> bool:
        """Escape: forget the source click waiting for its target, or drop the selection; False if neither."""
        if self._doc.pending_source is not None:
            self._doc.set_pending_source(None)
            self.message.emit("seed cancelled: click a source point to start another")
            return True
        if self._doc.selected_seed is not None:
            self._doc.select_seed(None)
            return True
        return False

    def on_missed(self, role: str) -> None:
        """A left press off the surface while the tool is active."""
        if self.active:
            self.message.emit(f"missed the {role} surface: click on the mesh itself")

    def clear(self) -> None:
        """Remove every seed pair (one undo step)."""
        self._doc.set_pending_source(None)
        before = self._doc.seeds
        if len(before):
            self._doc.select_seed(None)
            self._undo.push(SeedEdit(self._doc, before, type(before)(), "clear seeds"))

    # ---------------------------------------------------------------- draw
    def redraw(self) -> None:
        """Draw every pair as numbered glyphs of one colour on both views."""
        seeds = self._doc.seeds
        colours = distinct_colours(max(len(seeds), 1))[: len(seeds)]
        labels = [str(k + 1) for k in range(len(seeds))]
        for role, view in self._views.items():
            mesh = self._doc.mesh(role)
            if mesh is None:
                continue
            ids = seeds.of_role(role)
            view.set_overlay("seeds", mesh.vertices[ids], colours, size=20, labels=labels, render=False)
            selected = self._doc.selected_seed
            if selected is not None and selected < len(ids):
                # the selected pair: drawn larger in its own colour
                view.set_overlay(
                    "seed_selected",
                    mesh.vertices[ids[selected]][None],
                    colours[selected][None],
                    size=30,
                    render=False,
                )
            else:
                view.remove_overlay("seed_selected", render=False)
            pending = self._doc.pending_source
            if role == "source" and pending is not None:
                view.set_overlay(
                    "seed_pending",
                    mesh.vertices[pending][None],
                    (1.0, 0.85, 0.0),
                    size=20,
                    labels=[f"{len(seeds) + 1}?"],
                    render=False,
                )
            else:
                view.remove_overlay("seed_pending", render=False)
            view.render()
