"""Generalized stress and its gradient: analytic values and finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core.geodesics.oracle import GeodesicOracle
from gmds_core.shapes import sphere_geodesic
from gmds_core.solver.objective import EmbeddingObjective
from gmds_core.solver.stress import stress_and_derivative
from gmds_core.surface_points import SurfacePoints
from gmds_core.surface_walk import walk


def _sym(rng, n, scale=1.0):
    a = scale * rng.random((n, n))
    a = a + a.T
    np.fill_diagonal(a, 0)
    return a


def test_stress_value_for_p2_is_mean_squared_residual(rng):
    ds, dq = _sym(rng, 6), _sym(rng, 6)
    w = np.ones((6, 6)) - np.eye(6)
    value, _, distortion = stress_and_derivative(ds, dq, w, 2.0, 0.0)
    iu = np.triu_indices(6, 1)
    assert value == pytest.approx(np.mean((ds - dq)[iu] ** 2))
    assert distortion == pytest.approx(np.sqrt(value))


def test_zero_weights_drop_pairs(rng):
    ds, dq = _sym(rng, 5), _sym(rng, 5)
    w = np.ones((5, 5)) - np.eye(5)
    w[0, 1] = w[1, 0] = 0
    dq2 = dq.copy()
    dq2[0, 1] = dq2[1, 0] = 100.0
    assert stress_and_derivative(ds, dq, w, 2, 0)[0] == pytest.approx(stress_and_derivative(ds, dq2, w, 2, 0)[0])


def test_all_zero_weights_are_refused(rng):
    with pytest.raises(ValueError, match="zero weight"):
        stress_and_derivative(_sym(rng, 4), _sym(rng, 4), np.zeros((4, 4)), 2, 0)


@pytest.mark.parametrize("p", [1.0, 1.5, 2.0, 3.0, np.inf])
def test_stress_derivative_matches_finite_differences(rng, p):
    ds, dq = _sym(rng, 7), _sym(rng, 7)
    w = _sym(rng, 7)
    _, der, _ = stress_and_derivative(ds, dq, w, p, 0.05)
    i, j, h = 2, 5, 1e-6
    bump = np.zeros_like(dq)
    bump[i, j] = bump[j, i] = h
    up = stress_and_derivative(ds, dq + bump, w, p, 0.05)[0]
    down = stress_and_derivative(ds, dq - bump, w, p, 0.05)[0]
    assert (up - down) / (2 * h) == pytest.approx(der[i, j], rel=1e-4, abs=1e-9)


def test_infinity_reports_the_max_distortion(rng):
    ds, dq = _sym(rng, 6), _sym(rng, 6)
    w = np.ones((6, 6)) - np.eye(6)
    value, _, worst = stress_and_derivative(ds, dq, w, np.inf, 1e-4)
    assert worst == pytest.approx(np.abs(ds - dq).max())
    assert value == pytest.approx(worst, abs=1e-3)


@pytest.mark.parametrize("p", [1.0, 2.0, np.inf])
def test_objective_gradient_matches_finite_differences(sphere, rng, p):
    oracle = GeodesicOracle(sphere, "fmm")
    n = 15
    pts = SurfacePoints(rng.choice(sphere.n_faces, n, replace=False), rng.dirichlet([2, 2, 2], n))
    xyz = pts.to_cartesian(sphere)
    objective = EmbeddingObjective(oracle, 1.1 * sphere_geodesic(xyz, xyz), p=p)
    grad = objective(pts).gradient
    d = rng.normal(size=(n, 3))
    nrm = sphere.face_normals[pts.faces]
    d -= np.sum(d * nrm, axis=1, keepdims=True) * nrm
    h = 1e-6
    fd = (objective(walk(sphere, pts, h * d)[0], False).value - objective(walk(sphere, pts, -h * d)[0], False).value) / (2 * h)
    assert fd == pytest.approx(np.sum(grad * d), rel=1e-3)
