"""Orientation agreement tells a map from its mirror image."""

from __future__ import annotations

import numpy as np

from gmds_core import GeodesicOracle, SurfacePoints
from gmds_core.mesh import TriMesh
from gmds_core.orientation import orientation_agreement
from gmds_core.sampling import farthest_point_sampling


def test_identity_keeps_and_mirror_reverses_orientation(sphere):
    oracle = GeodesicOracle(sphere, "fmm")
    samples = farthest_point_sampling(oracle, 40, rng=np.random.default_rng(0))
    rows = oracle.rows(samples)
    # reflected through x = 0 with the faces reversed, so the normals still point outwards
    mirror = TriMesh(sphere.vertices * [-1.0, 1.0, 1.0], sphere.faces[:, ::-1].copy(), name="mirror")
    assert np.all(np.sum(mirror.face_normals * mirror.vertices[mirror.faces].mean(axis=1), axis=1) > 0)

    same = orientation_agreement(sphere, samples, rows, oracle, SurfacePoints.from_vertices(sphere, samples))
    flipped = orientation_agreement(sphere, samples, rows, GeodesicOracle(mirror, "fmm"),
                                    SurfacePoints.from_vertices(mirror, samples))
    assert same > 0.99
    assert flipped < -0.99


def test_too_few_points_give_no_verdict(sphere):
    ids = np.array([0, 5])
    oracle = GeodesicOracle(sphere, "fmm")
    assert orientation_agreement(sphere, ids, oracle.rows(ids), oracle, SurfacePoints.from_vertices(sphere, ids)) == 0.0
