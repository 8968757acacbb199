"""Weighted generalized stress (eqs. 2, 3, 7 of the paper) as a function of distance residuals."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..typed import FloatArray

__all__ = ["residual_terms", "stress_and_derivative"]


def stress_and_derivative(
    source_distances: FloatArray,
    target_distances: FloatArray,
    weights: FloatArray,
    p: float,
    smoothing: float,
) -> tuple[float, FloatArray, float]:
    """Stress over the pairs i < j and its derivative with respect to the target distances.

    Parameters
    ----------
    source_distances : (N, N) float
        Symmetric ``d_S(s_i, s_j)``.
    target_distances : (N, N) float
        Symmetric ``d_Q(q_i, q_j)``.
    weights : (N, N) float
        Symmetric pair weights ``w_ij`` with zero diagonal (0 drops a pair, Section 4).
    p : float
        Exponent, ``1 <= p``; ``numpy.inf`` for the distortion of eq. (3).
    smoothing : float
        Length scale that makes the objective differentiable: for ``p = 1`` the
        residual magnitude is ``sqrt(r^2 + s^2) - s``; for ``p = inf`` the max is
        a log-sum-exp with temperature ``s``. Ignored for ``p > 1``.

    Returns
    -------
    objective : float
        ``sum_{i<j} w_ij |r_ij|^p / sum_{i<j} w_ij`` (eq. 7 to the p-th power, per pair),
        or its smooth max for ``p = inf``.
    derivative : (N, N) float
        Symmetric ``d objective / d target_distances[i, j]`` counting each pair once:
        the gradient at point i is ``sum_j derivative[i, j] * grad_i d_ij``.
    distortion : float
        Objective in distance units: ``objective ** (1/p)`` (the RMS residual for
        p = 2), and the true weighted max residual for ``p = inf``.
    """
    r = source_distances - target_distances
    total = 0.5 * float(weights.sum())
    if total <= 0:
        raise ValueError("every pair has zero weight: nothing to match (is the mask too large?)")
    if np.isinf(p):
        mag = np.abs(r)
        active = weights > 0
        worst = float(mag[active].max())
        s = max(smoothing, 1e-12)
        expo = np.where(active, np.exp((mag - worst) / s), 0.0)
        z = 0.5 * float(expo.sum())
        objective = worst + s * np.log(z)
        return objective, -np.sign(r) * expo / z, worst
    objective, derivative = _finite_p(source_distances, target_distances, weights, float(p), smoothing, total)
    return objective, derivative, objective ** (1.0 / p)


@njit(cache=True)
def _term(r, p, s):  # pragma: no cover - compiled
    """One residual's term ``|r|^p`` (``sqrt(r^2 + s^2) - s`` at p = 1) and its derivative in r."""
    if p == 2.0:
        return r * r, 2.0 * r
    if p == 1.0:
        root = np.sqrt(r * r + s * s)
        return root - s, r / root
    return abs(r) ** p, p * abs(r) ** (p - 1.0) * np.sign(r)


@njit(cache=True)
def _terms(r, p, s):  # pragma: no cover - compiled
    flat = r.ravel()
    mag, dmag = np.empty(flat.size), np.empty(flat.size)
    for k in range(flat.size):
        mag[k], dmag[k] = _term(flat[k], p, s)
    return mag.reshape(r.shape), dmag.reshape(r.shape)


def residual_terms(residuals: FloatArray, p: float, smoothing: float) -> tuple[FloatArray, FloatArray]:
    """Each residual's stress term and its derivative, for a finite ``p >= 1``.

    Parameters
    ----------
    residuals : (...) float
        ``d_S - d_Q`` of some pairs.
    p : float
    smoothing : float
        As for :func:`stress_and_derivative` (used at p = 1 only).

    Returns
    -------
    terms, derivatives : (...) float
        ``|r|^p`` (``sqrt(r^2 + s^2) - s`` at p = 1) and its derivative with respect to r.
    """
    return _terms(np.ascontiguousarray(residuals, dtype=np.float64), float(p), max(smoothing, 1e-12))


@njit(cache=True)
def _finite_p(source_distances, target_distances, weights, p, smoothing, total):  # pragma: no cover - compiled
    n, m = source_distances.shape
    derivative = np.empty((n, m))
    s = max(smoothing, 1e-12)
    acc = 0.0
    for i in range(n):
        for j in range(m):
            w = weights[i, j]
            mag, dmag = _term(source_distances[i, j] - target_distances[i, j], p, s)
            acc += w * mag
            derivative[i, j] = -w * dmag / total
    return 0.5 * acc / total, derivative
