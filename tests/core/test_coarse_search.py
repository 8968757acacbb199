"""The coarse search keeps the turning sense and hands over distinct layouts."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GeodesicOracle, SurfacePoints, match
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.solver.coarse_starts import distinct_layouts
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.initialization import coarse_assignments, turn_disagreement
from gmds_core.solver.orientation import orientation_agreement, vertex_turns

from ..conftest import faust_mesh, faust_template, needs_data


def test_vertex_turns_are_the_sines_between_the_tangent_directions_on_a_sphere(sphere):
    oracle = GeodesicOracle(sphere, "fmm")
    points = farthest_point_sampling(oracle, 12, rng=np.random.default_rng(1))
    sines = vertex_turns(sphere, points, oracle.rows(points))
    assert sines.shape == (12, 12, 12)
    x = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    checked = 0
    for v, p in enumerate(points):
        # on the unit sphere the geodesic towards q starts along q's tangent part at p
        tangent = x[points] - np.outer(x[points] @ x[p], x[p])
        tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
        exact = np.cross(tangent[:, None], tangent[None, :]) @ x[p]
        clear = (np.abs(exact) > 0.3) & (np.arange(12)[:, None] != v) & (np.arange(12)[None, :] != v)
        assert np.all(np.sign(sines[v][clear]) == np.sign(exact[clear]))
        assert np.allclose(sines[v][clear], exact[clear], atol=0.15)
        checked += clear.sum()
    assert checked > 300
    assert np.allclose(sines, -np.transpose(sines, (0, 2, 1)))


def test_turn_disagreement_is_the_share_of_the_sines_reversed():
    source = np.array([[0.0, 0.5, -0.1], [-0.5, 0.0, 0.2], [0.1, -0.2, 0.0]])  # pairs (0,1) 0.5, (0,2) -0.1, (1,2) 0.2
    target = np.zeros((4, 4, 4))
    target[3, 0, 1], target[3, 0, 2], target[3, 1, 2] = 0.9, 0.4, -0.3  # at candidate 3: the last two reversed
    target[2, 0, 1], target[2, 0, 2], target[2, 1, 2] = -0.9, 0.4, 0.3  # at candidate 2: the first
    share = turn_disagreement(source, target, np.array([3, 2]), np.array([[0, 1, 2], [0, 1, 3]]))
    assert share[0] == pytest.approx(0.3 / 0.8)
    # the second extension puts the earlier points on candidates 0, 1, 3: pairs (0,1), (0,3), (1,3) at candidate 2
    assert share[1] == pytest.approx(0.5 / 0.8)


def test_the_coarse_search_keeps_the_turning_sense(sphere):
    """On a sphere onto itself every rotation and reflection fits the distances alike; with the
    turning sense the best assignments are rotations."""
    oracle = GeodesicOracle(sphere, "fmm")
    candidates = farthest_point_sampling(oracle, 64, rng=np.random.default_rng(2))
    coarse = candidates[:6]
    d_candidates, d_coarse = oracle.pairwise(candidates), oracle.pairwise(coarse)
    flat = np.zeros((6, 64))

    def agreements(turns, cost):
        found, _ = coarse_assignments(d_coarse, d_candidates, flat, candidates_per_point=64, keep=40,
                                      turns=turns, turn_cost=cost)
        return np.array([orientation_agreement(sphere, coarse, oracle.rows(coarse), oracle,
                                               SurfacePoints.from_vertices(sphere, candidates[a])) for a in found])

    plain = agreements(None, 0.0)
    assert np.min(plain) < -0.5 < 0.5 < np.max(plain)  # both senses among the best without it
    turns = (vertex_turns(sphere, coarse, oracle.rows(coarse)), vertex_turns(sphere, candidates, oracle.rows(candidates)))
    assert np.all(agreements(turns, 1.0) > 0.5)


def test_distinct_layouts_leave_out_assignments_that_only_move_points_nearby():
    line = np.arange(10.0)
    d = np.abs(line[:, None] - line[None, :])
    found = distinct_layouts(np.array([[0, 5], [1, 5], [0, 6], [9, 5], [0, 9], [8, 4]]), d, reach=2.0, count=3)
    assert found.tolist() == [[0, 5], [9, 5], [0, 9]]
    assert distinct_layouts(np.array([[0, 5]]), d, reach=2.0, count=3).tolist() == [[0, 5]]


@needs_data
@pytest.mark.slow
def test_a_body_whose_navel_fits_the_lower_back_is_not_turned_front_onto_back():
    """faust_r 031 -> 041 (pairs.txt line 87): its best assignments put the navel on the lower back,
    and the body came out turned front onto back (0.516); kept the right way round: 0.0119."""
    source, target = faust_mesh("tr_reg_031"), faust_mesh("tr_reg_041")
    corr = match(source, target, dense=True)
    errors = geodesic_errors(GeodesicOracle(target, "fmm"), corr.dense.subset(faust_template("tr_reg_031")),
                             faust_template("tr_reg_041"))
    assert errors.mean() < 0.014
