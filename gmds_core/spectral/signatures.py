"""Wave kernel signature (Aubry et al. 2011): a scale-free descriptor of local shape at every vertex."""

from __future__ import annotations

import numpy as np

from ..mesh import TriMesh
from ..typed import FloatArray
from .laplacian import laplacian_eigenpairs, resolution_mismatch

__all__ = ["SIGNATURE_MODES", "signature_modes", "wave_kernel_signature"]

#: Laplacian eigenpairs the wave kernel signatures are computed from, at most
SIGNATURE_MODES = 120
#: bound on k times the pair's :func:`~gmds_core.spectral.laplacian.resolution_mismatch` for its k signature modes
RESOLUTION_MISMATCH = 0.015
#: signature modes, at least (fewer only on meshes with fewer vertices)
MIN_SIGNATURE_MODES = 30


def signature_modes(source: TriMesh, target: TriMesh, cap: int = SIGNATURE_MODES) -> int:
    """Eigenpairs the signatures of a pair are computed from: those both meshes resolve alike.

    The relative error of the k-th eigenvalue of a mesh of n vertices grows as k / n, and the
    signatures of the two meshes of a pair differ by the difference of their errors: a scan
    against its own copy at 2,000 of its 5,000 vertices had a signature gap of 0.18 with 120 modes
    (a body turned round: 1.7), 0.07 with 50. So ``k (1/n_coarser - 1/n_finer)`` is held under
    :data:`RESOLUTION_MISMATCH` (50 modes for that copy); meshes of one resolution, a source with
    a part cut off included, keep ``cap``.
    """
    mismatch = resolution_mismatch(source, target)
    resolved = RESOLUTION_MISMATCH / mismatch if mismatch > 0 else np.inf
    return min(round(min(cap, max(MIN_SIGNATURE_MODES, resolved))), source.n_vertices - 1, target.n_vertices - 1)


def wave_kernel_signature(mesh: TriMesh, modes: int = SIGNATURE_MODES, energies: int = 32,
                          width: float | None = None) -> FloatArray:
    """Logarithm of the wave kernel signature of every vertex, scale-free.

    Parameters
    ----------
    mesh : TriMesh
    modes : int
        Laplacian eigenpairs used (the constant one included).
    energies : int
        Log-energies sampled evenly between the logs of the second and the last eigenvalue.
    width : float, optional
        Standard deviation of each energy's Gaussian band, as a fraction of that log range;
        by default seven energy steps (``7 / (energies - 1)``).

    Returns
    -------
    (M, energies) float
        ``log sum_k phi_k(x)^2 exp(-(e - log lambda_k)^2 / 2 sigma^2)``, each column divided by
        its sum over k of the Gaussian weights, on the surface scaled to unit area (a uniformly
        scaled copy has the same signature).
    """
    modes = min(modes, mesh.n_vertices - 1)
    values, vectors = laplacian_eigenpairs(mesh, modes)
    values, vectors = values[1:] * mesh.area, vectors[:, 1:] ** 2 * mesh.area
    log_values = np.log(np.maximum(values, 1e-12))
    e = np.linspace(log_values[0], log_values[-1], energies)
    if width is not None:
        sigma = width * (log_values[-1] - log_values[0])
    else:
        sigma = 7.0 * (e[1] - e[0]) if energies > 1 else 1.0
    weights = np.exp(-((e[None, :] - log_values[:, None]) ** 2) / (2 * sigma**2))  # (k, energies)
    # a floor keeps the logs finite where every mode vanishes
    return np.log(np.maximum((vectors @ weights) / weights.sum(axis=0), 1e-12))
