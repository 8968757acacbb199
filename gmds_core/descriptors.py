"""Wave kernel signature (Aubry et al. 2011): a point descriptor from the Laplacian eigenpairs.

Geodesic distances cannot tell the front of a body from its back any better than its left
from its right: a person is nearly symmetric both ways, so a map turned round the vertical axis
(front to back and left to right at once) keeps the geodesics and the orientation of the
surface. What tells them apart is local shape, which the eigenfunctions see: toes against
heels, the nose against the back of the head. The signature is used to choose between
hypotheses of equal stress, never as a term of the stress itself (as a data term it pulled
points to look-alike places, see docs/accuracy.md).
"""

from __future__ import annotations

import numpy as np

from .commute_time import laplacian_eigenpairs
from .mesh import TriMesh
from .surface_points import SurfacePoints
from .texture_transfer import carry_values
from .typed import FloatArray

__all__ = ["signature_gap", "wave_kernel_signature"]


def wave_kernel_signature(mesh: TriMesh, modes: int = 120, energies: int = 32) -> FloatArray:
    """Wave kernel signature of every vertex, scale-free.

    Parameters
    ----------
    mesh : TriMesh
    modes : int
        Laplacian eigenpairs used (the constant one included).
    energies : int
        Log-energies sampled, spread evenly between the logs of the second and the last
        eigenvalue of the area-normalized surface.

    Returns
    -------
    (M, energies) float
        ``sum_k phi_k(x)^2 exp(-(e - log lambda_k)^2 / 2 sigma^2)``, each column divided by its
        sum over k of the Gaussian weights; eigenvalues and eigenfunctions are taken on the
        surface scaled to unit area, so a uniformly scaled copy has the same signature.
    """
    modes = min(modes, mesh.n_vertices - 1)
    values, vectors = laplacian_eigenpairs(mesh, modes)
    values, vectors = values[1:] * mesh.area, vectors[:, 1:] ** 2 * mesh.area
    log_values = np.log(np.maximum(values, 1e-12))
    e = np.linspace(log_values[0], log_values[-1], energies)
    sigma = 7.0 * (e[1] - e[0]) if energies > 1 else 1.0
    weights = np.exp(-((e[None, :] - log_values[:, None]) ** 2) / (2 * sigma**2))  # (k, energies)
    return (vectors @ weights) / weights.sum(axis=0)


def signature_gap(source_signatures: FloatArray, target_signatures: FloatArray, target: TriMesh,
                  record) -> float:
    """Mean squared gap of the log signatures between a level's samples and their images.

    Parameters
    ----------
    source_signatures : (N, e) float
        Signatures of the source samples (at least the level's, in sample order).
    target_signatures : (M_t, e) float
        Signatures of every target vertex.
    target : TriMesh
    record : LevelRecord
        The level: its ``final`` points are the images of the first ``len(final)`` samples.

    Returns
    -------
    float
    """
    points: SurfacePoints = record.final
    source = np.log(np.maximum(source_signatures[: len(points)], 1e-300))
    image = np.log(np.maximum(carry_values(target, points, target_signatures), 1e-300))
    return float(np.mean(np.sum((source - image) ** 2, axis=1)))
