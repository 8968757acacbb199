"""A global re-alignment of a level's embedding in the commute-time coordinates.

The fine levels weight short geodesics most, so a slow drift of the whole layout (every
region of the sumner cat off by 0.01-0.02 where the same objective started from the truth
stays there) costs them almost nothing and nothing undoes it. The Laplacian embeddings of two
near-isometric poses differ by a nearly orthogonal map, which the current correspondence
estimates: fitted on the lowest few coordinates first and on more after every nearest-vertex
step (as ZoomOut does with its functional map), it carries the samples to a layout that
the low frequencies agree on. GMDS optimizes the level from there, and keeps the result only
where its objective is lower.
"""

from __future__ import annotations

import numpy as np

from ..mesh import TriMesh
from ..surface_points import SurfacePoints, carry_values
from ..typed import FloatArray, IndexArray

__all__ = ["spectral_realignment"]


def spectral_realignment(
    source_coordinates: FloatArray,
    target_coordinates: FloatArray,
    target: TriMesh,
    points: SurfacePoints,
    first_modes: int = 4,
) -> IndexArray:
    """Target vertices for the samples after an orthogonal fit of growing size in the embedding.

    Parameters
    ----------
    source_coordinates : (n, k) float
        Embedding of the n source samples (lowest modes first).
    target_coordinates : (M, k) float
        Embedding of the target vertices, in the same modes.
    target : TriMesh
    points : SurfacePoints
        Current images of the samples on the target (n).
    first_modes : int
        Size of the first fit; it grows by one up to ``min(k, n // 2)`` (at least two
        samples a fitted mode, so the fit cannot simply reproduce the current map).

    Returns
    -------
    (n,) int
        For each sample, the target vertex nearest to its fitted embedding.
    """
    n, k = source_coordinates.shape
    last = max(min(k, n // 2), 1)
    images = carry_values(target, points, target_coordinates)  # (n, k)
    squared = np.cumsum(target_coordinates**2, axis=1)  # (M, k): |t|^2 over the first modes
    for modes in range(min(first_modes, last), last + 1):
        u, _, vt = np.linalg.svd(source_coordinates[:, :modes].T @ images[:, :modes])
        fitted = source_coordinates[:, :modes] @ (u @ vt)  # (n, modes)
        # nearest vertex in the first `modes` coordinates: |t|^2 - 2 t.f (|f|^2 is constant per sample)
        gap = squared[:, modes - 1][None, :] - 2.0 * fitted @ target_coordinates[:, :modes].T
        vertices = np.argmin(gap, axis=1)
        images = target_coordinates[vertices]
    return vertices
