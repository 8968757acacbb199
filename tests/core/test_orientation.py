"""Orientation agreement tells a map from its mirror image."""

from __future__ import annotations

import numpy as np

from gmds_core import GeodesicOracle, SurfacePoints
from gmds_core.mesh import TriMesh
from gmds_core.orientation import orientation_agreement
from gmds_core.sampling import farthest_point_sampling


def test_identity_keeps_and_mirror_reverses_orientation(sphere):
    samples = farthest_point_sampling(GeodesicOracle(sphere, "fmm"), 40, rng=np.random.default_rng(0))
    d = GeodesicOracle(sphere, "fmm").pairwise(samples)
    # reflected through x = 0 with the faces reversed, so the normals still point outwards
    mirror = TriMesh(sphere.vertices * [-1.0, 1.0, 1.0], sphere.faces[:, ::-1].copy(), name="mirror")
    assert np.all(np.sum(mirror.face_normals * mirror.vertices[mirror.faces].mean(axis=1), axis=1) > 0)

    same = orientation_agreement(sphere, samples, d, sphere, SurfacePoints.from_vertices(sphere, samples))
    flipped = orientation_agreement(sphere, samples, d, mirror, SurfacePoints.from_vertices(mirror, samples))
    assert same == 1.0
    assert flipped == -1.0


def test_too_few_points_give_no_verdict(sphere):
    ids = np.array([0, 5])
    d = GeodesicOracle(sphere, "fmm").pairwise(ids)
    assert orientation_agreement(sphere, ids, d, sphere, SurfacePoints.from_vertices(sphere, ids)) == 0.0
