"""Undoable edits of seeds and mask, as snapshots (QUndoStack commands)."""

from __future__ import annotations

import numpy as np
from PySide6.QtGui import QUndoCommand

from .document import Document
from .seeds import SeedPairs

__all__ = ["EnsembleEdit", "MaskEdit", "SeedEdit"]


class SeedEdit(QUndoCommand):
    """Replace the seed pairs; undo restores the previous ones.

    Parameters
    ----------
    document : Document
    before, after : SeedPairs
    text : str
        Shown in the Edit menu ("Undo add seed 3").
    """

    def __init__(self, document: Document, before: SeedPairs, after: SeedPairs, text: str) -> None:
        super().__init__(text)
        self._document, self._before, self._after = document, before, after

    def redo(self) -> None:  # also runs when the command is pushed
        self._document.set_seeds(self._after)

    def undo(self) -> None:
        self._document.set_seeds(self._before)


class MaskEdit(QUndoCommand):
    """Replace the mask (a brush stroke, fill, clear or load); undo restores it.

    Parameters
    ----------
    document : Document
    before, after : (M_s,) bool
    text : str
    """

    def __init__(self, document: Document, before: np.ndarray, after: np.ndarray, text: str) -> None:
        super().__init__(text)
        self._document = document
        self._before, self._after = np.array(before, dtype=bool), np.array(after, dtype=bool)

    def redo(self) -> None:
        if not np.array_equal(self._document.mask, self._after):  # a stroke is already painted
            self._document.set_mask(self._after)

    def undo(self) -> None:
        self._document.set_mask(self._before)


class EnsembleEdit(QUndoCommand):
    """Replace the ensemble's entries (add, remove, clear); undo restores them.

    Parameters
    ----------
    shapes : EnsembleShapes
    before, after : tuple of (str, (M, 3) float)
    text : str
    """

    def __init__(self, shapes, before, after, text: str) -> None:
        super().__init__(text)
        self._shapes, self._before, self._after = shapes, tuple(before), tuple(after)

    def redo(self) -> None:
        self._shapes.set_entries(self._after)

    def undo(self) -> None:
        self._shapes.set_entries(self._before)
