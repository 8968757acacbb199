"""The ensemble the user collects: named shapes on the source's vertices (Section 5).

Every entry is (name, (M_s, 3) positions): the source itself, the target carried onto the
source's vertices through the dense map, or a mesh file in the source's vertex order. The
core aligns them (generalized Procrustes) and gives the average, caricatures and the PCA
basis; both are rebuilt only when the entries change.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Signal

from gmds_core import GMDSError, TriMesh
from gmds_core.calculus.ensemble import Ensemble, ShapeBasis, build_ensemble

__all__ = ["EnsembleShapes"]


class EnsembleShapes(QObject):
    """Entries of the ensemble, with its aligned form and PCA basis on demand.

    Signals
    -------
    changed()
        Entries were added, removed or replaced.
    """

    changed = Signal()

    def __init__(self) -> None:
        super().__init__()
        self._reference: TriMesh | None = None
        self._entries: tuple[tuple[str, np.ndarray], ...] = ()
        self._ensemble: Ensemble | None = None
        self._basis: ShapeBasis | None = None

    @property
    def reference(self) -> TriMesh | None:
        """The mesh whose vertices every shape lives on (the source)."""
        return self._reference

    @property
    def entries(self) -> tuple[tuple[str, np.ndarray], ...]:
        """(name, (M, 3) float) of every shape, in the order added."""
        return self._entries

    def names(self) -> list[str]:
        """The shapes' names."""
        return [name for name, _ in self._entries]

    def set_reference(self, reference: TriMesh | None) -> None:
        """Start over on a new reference (its old shapes do not fit it)."""
        self._reference = reference
        self.set_entries(())

    def set_entries(self, entries) -> None:
        """Replace all entries (undo commands call this)."""
        entries = tuple((str(name), np.asarray(p, dtype=np.float64)) for name, p in entries)
        for name, positions in entries:
            if self._reference is None or positions.shape != (self._reference.n_vertices, 3):
                raise GMDSError(f"{name}: its positions do not fit the reference's vertices")
        self._entries = entries
        self._ensemble = self._basis = None
        self.changed.emit()

    def with_added(self, name: str, positions: np.ndarray) -> tuple[tuple[str, np.ndarray], ...]:
        """The entries plus one shape, checked against the reference (not applied).

        Raises
        ------
        GMDSError
            Without a reference or with positions of the wrong shape.
        """
        if self._reference is None:
            raise GMDSError("open a source mesh first: the ensemble lives on its vertices")
        positions = np.asarray(positions, dtype=np.float64)
        if positions.shape != (self._reference.n_vertices, 3):
            raise GMDSError(
                f"{name} has {len(positions)} vertices but the source {self._reference.name} has "
                f"{self._reference.n_vertices}: open it as the target, run (F5), then add the target "
                "through the map"
            )
        taken = set(self.names())
        unique, k = name, 2
        while unique in taken:
            unique, k = f"{name} ({k})", k + 1
        return self._entries + ((unique, positions),)

    def ensemble(self) -> Ensemble:
        """The aligned ensemble (built once per change).

        Raises
        ------
        GMDSError
            With no shapes.
        """
        if not self._entries:
            raise GMDSError("the ensemble is empty: add shapes first")
        if self._ensemble is None:
            self._ensemble = build_ensemble(self._reference, [p for _, p in self._entries])
        return self._ensemble

    def basis(self) -> ShapeBasis:
        """The PCA basis of the ensemble (all components)."""
        if self._basis is None:
            self._basis = self.ensemble().pca()
        return self._basis
