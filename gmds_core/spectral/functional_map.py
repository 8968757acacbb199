"""An orientation-aware functional map from wave kernel signatures: a second, independent start.

Geodesic distances cannot tell a body from its mirror image (left onto right), nor, on
limbs and a trunk that are nearly round tubes, its front from its back: GMDS settles into
either from a start that was right (faust_r 072 -> 073: right at 20 samples, front onto back
at 50). Such a map reverses the surface's orientation, which intrinsic stress cannot see.
The functional map of Ren et al. (2018) sees it: besides carrying the signatures and
commuting with the Laplacians and with multiplication by each signature, the map must
commute with each signature's *rotated gradient* ``n x grad f``, which a mirror turns round.
Each term is divided by its mean over random orthogonal maps, so that no term dominates
through its units; the energy, quadratic in the ``(k, k)`` matrix ``C``, is minimized by one
linear solve, then every source vertex goes to the target vertex nearest in the spectral
coordinates.

Convention (that of :mod:`~gmds_core.spectral.refine`): ``phi_s @ C ~ phi_t[image]`` for unit-area
eigenfunctions, so ``C`` carries functions from the target to the source.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray
from .laplacian import laplacian_eigenpairs
from .refine import nearest_rows, spectral_bases
from .signatures import SIGNATURE_MODES, signature_modes, wave_kernel_signature

__all__ = ["FunctionalMapOptions", "oriented_functional_map", "point_map"]


@dataclass(frozen=True)
class FunctionalMapOptions:
    """Settings of the signature-driven functional map.

    Attributes
    ----------
    modes : int
        Size ``k`` of the functional map.
    signature_modes : int
        Eigenpairs the signatures are computed from, at most
        (:func:`~gmds_core.spectral.signatures.signature_modes`).
    energies : int
        Wave kernel energies: one descriptor each.
    energy_width : float
        Width of each energy's band, as a fraction of the log-eigenvalue range
        (:func:`~gmds_core.spectral.signatures.wave_kernel_signature`). Narrow bands tell more
        places apart. On 40 faust_r pairs, the map refined (global search to 60 modes) was right
        (direct error under 0.04) on 38 with 0.07 against 31 with seven energy steps (0.143),
        mean 0.024 against 0.062 (002 -> 007 0.222 -> 0.022, 001 -> 021 0.294 -> 0.016,
        042 -> 069 0.059 -> 0.021); 0.05 was right on 34 (benchmarks/signature_map.py).
    w_descriptors, w_laplacian, w_multiplication, w_orientation : float
        Weights of the four terms, each term divided by its mean over random orthogonal maps.
    """

    modes: int = 30
    signature_modes: int = SIGNATURE_MODES
    energies: int = 50
    energy_width: float = 0.07
    w_descriptors: float = 1.0
    w_laplacian: float = 0.1
    w_multiplication: float = 1.0
    w_orientation: float = 1.0


class _Operators:
    """One mesh's terms of the energy in its reduced basis: descriptors, eigenvalues, operators."""

    def __init__(self, mesh: TriMesh, phi: FloatArray, values: FloatArray, signatures: FloatArray) -> None:
        mass = mesh.vertex_areas / mesh.area  # unit-area mass: phi.T @ (mass * phi) = I
        norms = np.sqrt(mass @ signatures**2)
        f = signatures / np.where(norms > 0, norms, 1.0)  # (M, d), unit norm a column
        weighted = phi.T * mass  # (k, M)
        self.descriptors = weighted @ f  # (k, d)
        self.values = values * mesh.area  # eigenvalues of the unit-area surface
        self.multiplication = _weighted_products(phi, phi, mass[:, None] * f)  # (d, k, k)
        grads = mesh.barycentric_gradients * np.sqrt(mesh.area)  # (F, 3 corners, 3): unit-area lengths
        normals = mesh.face_normals * mesh.orientation_signs[:, None]
        corners = mesh.faces
        grad_phi = np.einsum("fck,fcx->fxk", phi[corners], grads)  # (F, 3, k)
        grad_f = np.einsum("fcd,fcx->fdx", f[corners], grads)  # (F, d, 3)
        rotated = np.cross(normals[:, None, :], grad_f)  # (F, d, 3): n x grad f
        face_weight = mesh.face_areas / mesh.area
        face_phi = phi[corners].mean(axis=1) * face_weight[:, None]  # (F, k)
        # O_d[k, l] = sum over faces of face_phi_k (n x grad f_d) . grad phi_l
        self.orientation = sum(_weighted_products(face_phi, grad_phi[:, x, :], rotated[:, :, x]) for x in range(3))


def _weighted_products(left: FloatArray, right: FloatArray, weights: FloatArray, block: int = 8192) -> FloatArray:
    """(d, k, l) float: ``sum_n weights[n, d] left[n, k] right[n, l]``, as matrix products over blocks of rows."""
    k, l = left.shape[1], right.shape[1]
    out = np.zeros((weights.shape[1], k * l))
    for start in range(0, len(left), block):
        rows = slice(start, start + block)
        out += weights[rows].T @ (left[rows, :, None] * right[rows, None, :]).reshape(-1, k * l)
    return out.reshape(-1, k, l)


def oriented_functional_map(source: TriMesh, target: TriMesh,
                            options: FunctionalMapOptions | None = None) -> FloatArray:
    """The orientation-preserving functional map that best carries the signatures.

    Parameters
    ----------
    source, target : TriMesh
    options : FunctionalMapOptions, optional

    Returns
    -------
    (k, k) float
        ``C`` with ``phi_s[:, :k] @ C ~ phi_t[image, :k]`` (unit-area eigenfunctions).
    """
    options = options or FunctionalMapOptions()
    modes = signature_modes(source, target, options.signature_modes)
    k = min(options.modes, modes)
    phi_s, phi_t = spectral_bases(source, target, modes)
    ops_s, ops_t = (
        _Operators(mesh, phi[:, :k], laplacian_eigenpairs(mesh, modes)[0][:k],
                   np.exp(wave_kernel_signature(mesh, modes, options.energies, options.energy_width)))
        for mesh, phi in ((source, phi_s), (target, phi_t))
    )
    lap = (ops_s.values[:, None] - ops_t.values[None, :]) ** 2
    w_d, w_l, w_m, w_o = np.array([options.w_descriptors, options.w_laplacian, options.w_multiplication,
                                   options.w_orientation]) / _random_map_energies(ops_s, ops_t, lap)
    # every term is quadratic in C: the minimum solves one (k^2, k^2) linear system
    b = ops_t.descriptors
    hessian = w_d * np.kron(np.eye(k), b @ b.T) + np.diag(w_l * lap.ravel())
    hessian += w_m * _commuting_normal_matrix(ops_t.multiplication, ops_s.multiplication)
    hessian += w_o * _commuting_normal_matrix(ops_t.orientation, ops_s.orientation)
    rhs = w_d * (ops_s.descriptors @ b.T).ravel()
    return np.linalg.solve(hessian, rhs).reshape(k, k)


def _commuting_normal_matrix(x: FloatArray, y: FloatArray) -> FloatArray:
    """(k^2, k^2) float ``H``: ``sum_d ||C x_d - y_d C||^2 = vec(C)^T H vec(C)`` (row-major vec).

    With ``vec(C x) = (I kron x^T) vec(C)`` and ``vec(y C) = (y kron I) vec(C)``.
    """
    d, k, _ = x.shape
    eye = np.eye(k)
    cross = (y.reshape(d, k * k).T @ x.reshape(d, k * k)).reshape(k, k, k, k)  # [a, b, c, e] = sum y_ab x_ce
    cross = cross.transpose(0, 2, 1, 3).reshape(k * k, k * k)  # (y kron x)[(a, c), (b, e)]
    return (np.kron(eye, np.einsum("dij,dlj->il", x, x)) + np.kron(np.einsum("dji,djl->il", y, y), eye)
            - cross - cross.T)


def _random_map_energies(ops_s: _Operators, ops_t: _Operators, lap: FloatArray) -> FloatArray:
    """(4,) float: each term's mean over random orthogonal maps, the unit it is measured in.

    Over Haar-random orthogonal ``C``: ``E ||C B - A||^2 = ||A||^2 + ||B||^2``,
    ``E sum lap C^2 = sum lap / k`` and ``E ||C X - Y C||^2 = ||X||^2 + ||Y||^2 - 2 tr X tr Y / k``.
    """
    k = len(lap)

    def commuting(x, y):
        return np.sum(x**2) + np.sum(y**2) - 2 * np.sum(np.trace(x, axis1=1, axis2=2) * np.trace(y, axis1=1, axis2=2)) / k

    means = np.array([
        np.sum(ops_s.descriptors**2) + np.sum(ops_t.descriptors**2),
        lap.sum() / k,
        commuting(ops_t.multiplication, ops_s.multiplication),
        commuting(ops_t.orientation, ops_s.orientation),
    ])
    return np.maximum(means, 1e-300)


def point_map(c: FloatArray, phi_s: FloatArray, phi_t: FloatArray) -> IndexArray:
    """(M_s,) int: each source vertex to the target vertex nearest in the spectral coordinates.

    Parameters
    ----------
    c : (k, k) float
        Functional map with ``phi_s @ c ~ phi_t[image]``.
    phi_s, phi_t : (M_s, >= k), (M_t, >= k) float
        Unit-area eigenfunctions.
    """
    k = len(c)
    return nearest_rows(phi_s[:, :k], phi_t[:, :k] @ c.T)
