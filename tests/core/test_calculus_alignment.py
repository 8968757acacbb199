"""Closed-form rigid alignment: known rotations and translations are recovered exactly."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gmds_core import GMDSError, RigidTransform, fit_rigid


@pytest.fixture
def cloud(rng):
    return rng.normal(size=(60, 3)) * [3.0, 2.0, 1.0]


def test_recovers_known_rotation_and_translation(cloud, rng):
    r = Rotation.from_rotvec([0.4, -1.1, 2.0]).as_matrix()
    t = np.array([1.5, -2.0, 0.25])
    moved = cloud @ r.T + t
    fit = fit_rigid(cloud, moved, weights=rng.uniform(0.5, 2.0, len(cloud)))
    assert np.allclose(fit.rotation, r, atol=1e-12)
    assert np.allclose(fit.translation, t, atol=1e-12)
    assert fit.scale == 1.0
    assert np.allclose(fit.apply(cloud), moved, atol=1e-12)
    assert np.allclose(fit.inverse().apply(moved), cloud, atol=1e-12)


def test_noisy_pairs_give_the_weighted_least_squares_rotation(cloud, rng):
    r = Rotation.from_rotvec([0.0, 0.0, 0.7]).as_matrix()
    moved = cloud @ r.T + rng.normal(scale=1e-3, size=cloud.shape)
    fit = fit_rigid(cloud, moved)
    angle = np.degrees(Rotation.from_matrix(fit.rotation @ r.T).magnitude())
    assert angle < 0.05


def test_a_mirror_image_gives_a_rotation_not_a_reflection(cloud):
    mirrored = cloud * [-1.0, 1.0, 1.0]
    fit = fit_rigid(cloud, mirrored)
    assert np.isclose(np.linalg.det(fit.rotation), 1.0)
    assert np.allclose(fit.rotation @ fit.rotation.T, np.eye(3), atol=1e-12)


def test_scale_is_fitted_only_when_asked(cloud):
    r = Rotation.from_rotvec([1.0, 0.2, 0.1]).as_matrix()
    moved = 2.5 * cloud @ r.T
    similarity = fit_rigid(cloud, moved, allow_scale=True)
    assert np.isclose(similarity.scale, 2.5)
    assert np.allclose(similarity.apply(cloud), moved, atol=1e-10)
    assert np.allclose(fit_rigid(cloud, moved).rotation, r, atol=1e-10)


def test_identity_transform():
    pts = np.arange(12.0).reshape(4, 3)
    assert np.array_equal(RigidTransform.identity().apply(pts), pts)


@pytest.mark.parametrize(
    ("moving", "fixed", "weights", "message"),
    [
        (np.zeros((5, 3)), np.zeros((4, 3)), None, "same shape"),
        (np.arange(15.0).reshape(5, 3), np.arange(15.0).reshape(5, 3), -np.ones(5), "non-negative"),
        (np.outer(np.arange(5.0), [1, 2, 3]), np.outer(np.arange(5.0), [1, 2, 3]), None, "collinear"),
    ],
)
def test_bad_input_is_named(moving, fixed, weights, message):
    with pytest.raises(GMDSError, match=message):
        fit_rigid(moving, fixed, weights)
