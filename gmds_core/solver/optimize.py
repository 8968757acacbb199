"""Descent on the surface: Armijo line search, steepest descent, conjugate gradients, block coordinates.

Each optimizer is a generator: every iteration yields a :class:`StepReport` (a progress
report and a cancel point) and the generator returns the final points.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from ..surface_points import SurfacePoints
from ..surface_walk import feasible_directions, walk
from .objective import EmbeddingObjective, Evaluation

__all__ = ["OPTIMIZERS", "StepReport", "minimize"]

OPTIMIZERS = ("cg", "steepest", "block")


@dataclass(frozen=True)
class StepReport:
    """One accepted iteration.

    Attributes
    ----------
    iteration : int
    value : float
        Objective after the step.
    distortion : float
        Objective in distance units.
    step : float
        Length of the longest displacement of the step.
    points : SurfacePoints
    """

    iteration: int
    value: float
    distortion: float
    step: float
    points: SurfacePoints


def _armijo(objective, points, current: Evaluation, direction, alpha, gamma, beta, max_halvings=30):
    """Largest ``alpha * beta**k`` giving sufficient decrease along ``direction``.

    Returns the step, the trial points, the transported direction, their evaluation
    and ``k`` (0 when the first trial was accepted).
    """
    slope = float(np.sum(direction * current.gradient))
    for halvings in range(max_halvings):
        trial, transported = walk(objective.oracle.mesh, points, alpha * direction)
        evaluation = objective(trial, gradient=False)
        if current.value - evaluation.value >= -gamma * alpha * slope:
            return alpha, trial, transported / alpha, evaluation, halvings
        alpha *= beta
    return 0.0, points, direction, current, max_halvings


def minimize(
    objective: EmbeddingObjective,
    points: SurfacePoints,
    *,
    method: str = "cg",
    max_iterations: int = 100,
    tolerance: float = 1e-5,
    gamma: float = 0.3,
    beta: float = 0.5,
    initial_step: float | None = None,
) -> Generator[StepReport, None, SurfacePoints]:
    """Minimize the objective over points that move on the target surface.

    Parameters
    ----------
    objective : EmbeddingObjective
    points : SurfacePoints
        Start configuration (N points on the target).
    method : {"cg", "steepest", "block"}
        Polak-Ribiere conjugate gradients (directions carried along the walk),
        steepest descent, or block-coordinate descent (one point at a time).
    max_iterations : int
        Iterations (block: sweeps over all points).
    tolerance : float
        Stop when the relative decrease stays below it for three iterations.
    gamma, beta : float
        Armijo sufficient-decrease and backtracking factors (0.3 and 0.5 in the paper).
    initial_step : float, optional
        Length of the first trial displacement of the largest-gradient point;
        5 % of the mean source distance when omitted. Later line searches start
        from twice the last accepted step when that one was accepted at its first
        trial, else from the last accepted step.

    Yields
    ------
    StepReport

    Returns
    -------
    SurfacePoints
        The final points.
    """
    if method not in OPTIMIZERS:
        raise ValueError(f"unknown optimizer {method!r}: choose one of {', '.join(OPTIMIZERS)}")
    if max_iterations <= 0:
        return points
    if method == "block":
        return (yield from _block_coordinate(objective, points, max_iterations, tolerance, gamma, beta, initial_step))
    n = len(points)
    if initial_step is None:
        initial_step = 0.05 * float(objective.source_distances.sum() / max(n * (n - 1), 1))
    points = points.off_corners()
    current = objective(points)
    direction = -current.gradient
    gnorm = np.linalg.norm(current.gradient, axis=1).max()
    alpha = initial_step / max(gnorm, 1e-300)
    slow, grow = 0, True
    mesh = objective.oracle.mesh
    for iteration in range(1, max_iterations + 1):
        direction = feasible_directions(mesh, points, direction)
        if float(np.sum(direction * current.gradient)) >= 0:
            direction = feasible_directions(mesh, points, -current.gradient)
        # try a longer step only after the last one was accepted at once: every rejected
        # trial costs geodesic rows at points far off (two thirds of all rows otherwise)
        alpha, trial, transported, evaluation, halvings = _armijo(
            objective, points, current, direction, alpha / beta if grow else alpha, gamma, beta
        )
        grow = halvings == 0
        if alpha == 0.0:
            steepest = feasible_directions(mesh, points, -current.gradient)
            if method == "cg" and np.any(direction != steepest):
                direction = steepest  # restart once from steepest descent
                alpha = initial_step / max(np.linalg.norm(direction, axis=1).max(), 1e-300)
                continue
            break
        step = alpha * float(np.linalg.norm(direction, axis=1).max())
        new = objective(trial)
        if method == "cg":
            normals = mesh.face_normals[trial.faces]
            g_old = current.gradient - np.sum(current.gradient * normals, axis=1, keepdims=True) * normals
            pr = float(np.sum(new.gradient * (new.gradient - g_old))) / max(
                float(np.sum(current.gradient**2)), 1e-300
            )
            direction = -new.gradient + max(pr, 0.0) * transported
        else:
            direction = -new.gradient
        decrease = (current.value - new.value) / max(abs(current.value), 1e-300)
        points, current = trial, new
        yield StepReport(iteration, current.value, current.distortion, step, points)
        slow = slow + 1 if decrease < tolerance else 0
        if slow >= 3 or current.value <= 0:
            break
    return points


def _block_coordinate(objective, points, max_sweeps, tolerance, gamma, beta, initial_step):
    n = len(points)
    if initial_step is None:
        initial_step = 0.05 * float(objective.source_distances.sum() / max(n * (n - 1), 1))
    mesh = objective.oracle.mesh
    points = points.off_corners()
    faces, bary = points.faces.copy(), points.bary.copy()
    value = objective(points, gradient=False).value
    steps = np.full(n, initial_step)
    for sweep in range(1, max_sweeps + 1):
        longest = 0.0
        for i in range(n):
            current = SurfacePoints(faces, bary)
            me = current.subset(slice(i, i + 1))
            v0, g = objective.row_terms(i, me, current)
            gn = float(np.linalg.norm(g))
            if gn == 0:
                continue
            alpha = steps[i] / gn / beta
            for _ in range(30):
                trial, _ = walk(mesh, me, -alpha * g[None, :])
                v1, _ = objective.row_terms(i, trial, current)
                if v0 - v1 >= gamma * alpha * gn * gn:
                    faces[i], bary[i] = trial.faces[0], trial.bary[0]
                    steps[i] = alpha * gn
                    longest = max(longest, steps[i])
                    break
                alpha *= beta
        points = SurfacePoints(faces, bary)
        new = objective(points, gradient=False)
        decrease = (value - new.value) / max(abs(value), 1e-300)
        value = new.value
        yield StepReport(sweep, new.value, new.distortion, longest, points)
        if decrease < tolerance or longest == 0.0:
            break
    return points
