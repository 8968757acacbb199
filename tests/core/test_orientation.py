"""Orientation agreement tells a map from its mirror image."""

from __future__ import annotations

import numpy as np

from gmds_core import GeodesicOracle, SurfacePoints
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.mesh import TriMesh
from gmds_core.solver.orientation import orientation_agreement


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


def test_orientation_signs_turn_round_the_faces_listed_against_their_neighbours(sphere, cylinder):
    assert (sphere.orientation_signs == 1).all() and (cylinder.orientation_signs == 1).all()
    faces = sphere.faces.copy()
    wrong = np.random.default_rng(3).choice(len(faces), 40, replace=False)
    faces[wrong] = faces[wrong, ::-1]
    signs = TriMesh(sphere.vertices, faces).orientation_signs
    assert np.array_equal(np.flatnonzero(signs < 0), np.sort(wrong))
    # every face reversed: the majority, now pointing inwards, still decides
    assert np.array_equal(TriMesh(sphere.vertices, faces[:, ::-1].copy()).orientation_signs, signs)


def test_a_few_faces_listed_the_wrong_way_do_not_change_the_verdict(sphere):
    faces = sphere.faces.copy()
    faces[:60] = faces[:60, ::-1]
    mixed = TriMesh(sphere.vertices, faces)
    oracle = GeodesicOracle(sphere)
    samples = farthest_point_sampling(oracle, 20, rng=np.random.default_rng(0))
    image = SurfacePoints.from_vertices(sphere, samples)
    clean = orientation_agreement(sphere, samples, oracle.rows(samples), oracle, image)
    assert clean > 0.9
    assert orientation_agreement(mixed, samples, oracle.rows(samples), GeodesicOracle(mixed), image) == clean
