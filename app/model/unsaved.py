"""Unsaved changes: a snapshot of what a session holds, compared with the one at the last save."""

from __future__ import annotations

import numpy as np

from gmds_core import GMDSError

__all__ = ["ChangeTracker"]


class ChangeTracker:
    """Whether seeds, mask, parameters, ground truth or result differ from the last save or open.

    Opening a mesh alone is no change (its empty seeds and mask match an empty session).

    Parameters
    ----------
    window : MainWindow
        Read for its document and parameter form.
    """

    def __init__(self, window) -> None:
        self._window = window
        self._clean = self._snapshot()

    def _snapshot(self) -> tuple[tuple, object]:
        """The comparable state and the result object (compared by identity, it holds arrays)."""
        doc = self._window.document
        try:
            options = self._window.params.options()
        except GMDSError:
            options = ("invalid", self._window.params.p.currentText())
        mask = doc.mask
        masked = () if mask is None else tuple(np.flatnonzero(mask).tolist())
        return (doc.seeds.pairs, masked, options, doc.truth_spec), doc.result

    def mark_saved(self) -> None:
        """The current state is the saved one (after a save or an open)."""
        self._clean = self._snapshot()

    def mark_unsaved(self) -> None:
        """The current state is not saved anywhere (after recovering an autosave)."""
        self._clean = None

    def unsaved(self) -> bool:
        """Whether there are changes since the last save or open."""
        if self._clean is None:
            return True
        state, result = self._snapshot()
        return state != self._clean[0] or result is not self._clean[1]
