"""Closed-form rigid alignment of corresponding point sets (weighted Kabsch / Horn).

Section 5 of the paper: before interpolating the extrinsic geometry of two surfaces, align
them rigidly; with the correspondence known this has a closed-form solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GMDSError
from ..typed import FloatArray

__all__ = ["RigidTransform", "fit_rigid"]


@dataclass(frozen=True)
class RigidTransform:
    """``x -> scale * R x + t``, a proper rotation (det R = +1) and a translation.

    Attributes
    ----------
    rotation : (3, 3) float
    translation : (3,) float
    scale : float
        1 for a rigid motion; another value only when a similarity was asked for.
    """

    rotation: FloatArray
    translation: FloatArray
    scale: float = 1.0

    def __post_init__(self) -> None:
        r = np.array(self.rotation, dtype=np.float64).reshape(3, 3)
        t = np.array(self.translation, dtype=np.float64).reshape(3)
        r.setflags(write=False)
        t.setflags(write=False)
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "translation", t)

    @classmethod
    def identity(cls) -> RigidTransform:
        """The transform that leaves every point where it is."""
        return cls(np.eye(3), np.zeros(3))

    def apply(self, points: FloatArray) -> FloatArray:
        """(N, 3) float: the transformed points."""
        return self.scale * np.asarray(points, dtype=np.float64) @ self.rotation.T + self.translation

    def inverse(self) -> RigidTransform:
        """The transform that undoes this one."""
        r_inv = self.rotation.T
        return RigidTransform(r_inv, -(r_inv @ self.translation) / self.scale, 1.0 / self.scale)


def fit_rigid(
    moving: FloatArray,
    fixed: FloatArray,
    weights: FloatArray | None = None,
    *,
    allow_scale: bool = False,
) -> RigidTransform:
    """The rotation and translation that best carry ``moving`` onto ``fixed``.

    Minimizes ``sum_i w_i |s R moving_i + t - fixed_i|^2`` in closed form: the SVD of the
    weighted cross-covariance (Kabsch; Horn's quaternion method gives the same optimum).
    The sign of the smallest singular direction is flipped when needed so that R is a
    rotation and never a reflection.

    Parameters
    ----------
    moving, fixed : (N, 3) float
        Corresponding points; N >= 3 and not all on one line.
    weights : (N,) float, optional
        Non-negative weight of each pair (e.g. vertex areas); equal weights if omitted.
    allow_scale : bool
        Also fit a uniform scale s (Umeyama); otherwise s = 1.

    Returns
    -------
    RigidTransform

    Raises
    ------
    GMDSError
        When the shapes differ, weights are negative or all zero, or the points are
        collinear (the rotation about their line is then undetermined).
    """
    a = np.asarray(moving, dtype=np.float64)
    b = np.asarray(fixed, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape != b.shape:
        raise GMDSError(f"rigid alignment needs two (N, 3) arrays of the same shape, got {a.shape} and {b.shape}")
    w = np.ones(len(a)) if weights is None else np.asarray(weights, dtype=np.float64).reshape(-1)
    if len(w) != len(a):
        raise GMDSError(f"{len(w)} weights for {len(a)} point pairs")
    if np.any(w < 0) or not np.isfinite(w).all() or w.sum() <= 0:
        raise GMDSError("alignment weights must be finite, non-negative and not all zero")
    w = w / w.sum()
    ca, cb = w @ a, w @ b
    a0, b0 = a - ca, b - cb
    cov = (a0 * w[:, None]).T @ b0  # (3, 3): sum_i w_i a_i b_i^T
    u, sing, vt = np.linalg.svd(cov)
    if sing[1] <= 1e-12 * max(sing[0], 1e-300):
        raise GMDSError("the points to align are (nearly) collinear: their rotation is undetermined")
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    fix = np.diag([1.0, 1.0, d])  # reflection guard
    rotation = vt.T @ fix @ u.T
    scale = 1.0
    if allow_scale:
        spread = float(w @ np.sum(a0**2, axis=1))
        scale = float(np.sum(sing * np.diag(fix)) / spread)
    return RigidTransform(rotation, cb - scale * rotation @ ca, scale)
