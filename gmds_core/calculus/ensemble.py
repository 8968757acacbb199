"""An ensemble of corresponding shapes: its average, caricatures against it, and its PCA basis.

Section 5 of the paper: with correspondences between faces S_1..S_N, the average face is
their mean; a face Q exaggerated against it, ``avg + lambda (Q - avg)``, is a caricature for
lambda > 1 (the paper prints ``lambda Q - (1 - lambda) avg``; the sign is a typo, since
lambda = 1 must give Q back); PCA of the ensemble gives a linear basis of "archetypes".
Every shape is given as positions on the reference's vertices, rigidly aligned by
generalized Procrustes before any of this.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import GMDSError
from ..map_inversion import check_dense_map
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import FloatArray
from .rigid_alignment import fit_rigid

__all__ = ["Ensemble", "ShapeBasis", "build_ensemble", "corresponding_positions"]


def corresponding_positions(reference: TriMesh, shape: TriMesh, dense: SurfacePoints) -> FloatArray:
    """(M, 3) float: ``shape``'s surface at the image of each reference vertex.

    Parameters
    ----------
    reference : TriMesh
        M vertices.
    shape : TriMesh
    dense : SurfacePoints
        Image on ``shape`` of every reference vertex.
    """
    check_dense_map(reference, shape, dense)
    return dense.to_cartesian(shape)


@dataclass(frozen=True, eq=False)
class ShapeBasis:
    """A PCA basis of an ensemble.

    Attributes
    ----------
    mean : (M, 3) float
    components : (k, M, 3) float
        Orthonormal directions (as flattened 3M vectors), largest variance first.
    std : (k,) float
        Standard deviation of the ensemble along each component.
    explained : (k,) float
        Share of the total variance along each component.
    """

    mean: FloatArray
    components: FloatArray
    std: FloatArray
    explained: FloatArray

    def synthesize(self, coefficients: Sequence[float]) -> FloatArray:
        """(M, 3) float: ``mean + sum_i c_i std_i component_i`` (c in standard deviations)."""
        c = np.asarray(coefficients, dtype=np.float64).reshape(-1)
        if len(c) > len(self.std):
            raise GMDSError(f"{len(c)} coefficients for a basis of {len(self.std)} components")
        return self.mean + np.tensordot(c * self.std[: len(c)], self.components[: len(c)], axes=1)

    def coefficients(self, positions: FloatArray) -> FloatArray:
        """(k,) float: coordinates of a shape (M, 3) in the basis, in standard deviations."""
        d = (np.asarray(positions, dtype=np.float64) - self.mean).reshape(-1)
        flat = self.components.reshape(len(self.std), -1)
        return (flat @ d) / np.where(self.std > 0, self.std, 1.0)


@dataclass(frozen=True, eq=False)
class Ensemble:
    """Shapes on the vertices of one reference mesh, rigidly aligned to each other.

    Attributes
    ----------
    reference : TriMesh
        M vertices; its faces (and UVs) are those of every shape made from the ensemble.
    shapes : (n, M, 3) float
        Aligned positions of the n shapes.
    """

    reference: TriMesh
    shapes: FloatArray

    def average(self) -> FloatArray:
        """(M, 3) float: the mean shape (the paper's "androgenus" for faces)."""
        return self.shapes.mean(axis=0)

    def average_mesh(self) -> TriMesh:
        """The average as a mesh with the reference's faces."""
        return replace(self.reference, vertices=self.average(), name="ensemble average")

    def caricature(self, positions: FloatArray, amount: float) -> FloatArray:
        """(M, 3) float: ``avg + amount (Q - avg)`` with Q first aligned to the average.

        ``amount`` 0 gives the average, 1 the shape itself, above 1 a caricature.
        """
        q = np.asarray(positions, dtype=np.float64)
        if q.shape != self.shapes.shape[1:]:
            raise GMDSError(f"the shape has {q.shape} positions; the ensemble needs {self.shapes.shape[1:]}")
        if not np.isfinite(amount):
            raise GMDSError(f"the caricature amount must be a finite number, got {amount}")
        avg = self.average()
        q = fit_rigid(q, avg, self._weights).apply(q)
        return avg + amount * (q - avg)

    def pca(self, n_components: int | None = None) -> ShapeBasis:
        """The principal components of the aligned shapes (at most n - 1 carry variance)."""
        n = len(self.shapes)
        k = n if n_components is None else int(n_components)
        if not 1 <= k <= n:
            raise GMDSError(f"an ensemble of {n} shapes has 1 to {n} components, {k} asked")
        mean = self.average()
        centred = (self.shapes - mean).reshape(n, -1)
        _, sing, vt = np.linalg.svd(centred, full_matrices=False)
        var = sing**2 / max(n - 1, 1)
        total = var.sum()
        explained = var / total if total > 0 else np.zeros_like(var)
        return ShapeBasis(mean, vt[:k].reshape(k, -1, 3), np.sqrt(var[:k]), explained[:k])

    @property
    def _weights(self) -> FloatArray:
        return self.reference.vertex_areas


def build_ensemble(reference: TriMesh, shapes: Sequence[FloatArray], *, iterations: int = 5) -> Ensemble:
    """Align shapes given on the reference's vertices by generalized Procrustes.

    Every shape is first aligned to the reference; then, ``iterations`` times, the mean
    is aligned to the reference (so the ensemble stays in the reference's frame) and
    every shape is aligned to the mean. Weights are the reference's vertex areas.

    Parameters
    ----------
    reference : TriMesh
        M vertices.
    shapes : sequence of (M, 3) float
        Positions of each shape on the reference's vertices (same vertex order, or
        :func:`corresponding_positions` through a dense map).
    iterations : int

    Returns
    -------
    Ensemble
    """
    if len(shapes) == 0:
        raise GMDSError("an ensemble needs at least one shape")
    arrays = [np.asarray(s, dtype=np.float64) for s in shapes]
    for i, s in enumerate(arrays):
        if s.shape != (reference.n_vertices, 3):
            raise GMDSError(
                f"shape {i} has positions of shape {s.shape}; the reference {reference.name} "
                f"needs ({reference.n_vertices}, 3): match it to the reference with dense=True"
            )
    w = reference.vertex_areas
    aligned = np.stack([fit_rigid(s, reference.vertices, w).apply(s) for s in arrays])
    for _ in range(iterations if len(aligned) > 1 else 0):
        mean = aligned.mean(axis=0)
        mean = fit_rigid(mean, reference.vertices, w).apply(mean)
        aligned = np.stack([fit_rigid(s, mean, w).apply(s) for s in aligned])
    return Ensemble(reference, aligned)
