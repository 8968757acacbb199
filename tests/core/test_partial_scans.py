"""A source with a part missing onto a whole target (issue 18): the target's own symmetry among the
coarse hypotheses, and a rival layout finished and compared."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GeodesicOracle, GMDSProblem, match
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.io.ground_truth import GroundTruth
from gmds_core.shapes import icosphere, open_cylinder
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.solver.gmds import candidate_symmetry
from gmds_core.solver.initialization import distance_quantiles
from gmds_core.solver.partial import coarse_away_from_cuts, crop

from ..conftest import faust_mesh, faust_template, needs_data

#: the template point at a hand's tip (found as benchmarks/partial_scans.py finds it on tr_reg_000)
HAND = 1


def test_a_source_is_partial_when_it_has_more_boundary_loops_than_the_target(sphere, cylinder):
    assert GMDSProblem(cylinder, sphere).partial_source
    assert not GMDSProblem(sphere, sphere).partial_source
    assert not GMDSProblem(cylinder, cylinder).partial_source  # open alike (two face scans): no parts missing
    assert not GMDSProblem(sphere, cylinder).partial_source  # the target is the partial one


def test_the_boundary_loops_of_a_tube_are_as_long_as_its_rims(cylinder):
    """Two rims of a 64-gon of radius 1: 128 sin(pi / 64) each."""
    assert np.allclose(cylinder.boundary_loop_lengths, 128 * np.sin(np.pi / 64))
    assert len(icosphere(2).boundary_loop_lengths) == 0


def test_the_coarse_samples_are_taken_away_from_the_cut():
    """On a tube of radius 1 and height 10 the farthest points lie on its two rims; the coarse
    ones must lie farther than a rim's diameter (its length over pi: 2) from both."""
    cylinder = open_cylinder(48, 81, radius=1.0, height=10.0)
    oracle = GeodesicOracle(cylinder)
    samples = farthest_point_sampling(oracle, 60, first=np.array([0]))
    to_rim = oracle.distance_to_set(cylinder.boundary_loops[0])
    assert np.sum(to_rim[samples[:4]] < 1e-9) >= 2  # farthest points: on the rims
    reordered = coarse_away_from_cuts(oracle, samples, 4)
    assert sorted(reordered.tolist()) == sorted(samples.tolist())
    assert np.all(to_rim[reordered[:4]] >= 2.0 - 0.1)  # a polygon's rim is a little under 2 pi
    kept_order = [s for s in samples if s not in reordered[:4]]
    assert reordered[4:].tolist() == kept_order


def test_samples_stay_in_order_without_points_away_from_the_cut(sphere, cylinder):
    """A closed surface, and a tube of height 3 whose points all lie within 2 of a rim."""
    for mesh in (sphere, cylinder):
        oracle = GeodesicOracle(mesh)
        samples = farthest_point_sampling(oracle, 20, first=np.array([0]))
        assert np.array_equal(coarse_away_from_cuts(oracle, samples, 8), samples)


@needs_data
def test_the_candidates_of_a_whole_body_go_near_their_mirror_points():
    """Measured 0.04-0.08 sqrt(area) from the true mirror point on 8 faust_r targets (the
    candidates are about 0.09 apart); the identity is about 0.5 from it."""
    body = faust_mesh("tr_reg_007")
    oracle = GeodesicOracle(body)
    candidates = farthest_point_sampling(oracle, 128, rng=np.random.default_rng(0))
    descriptors = distance_quantiles(oracle.rows(candidates), body.vertex_areas, np.sqrt(body.area))
    mirror = candidate_symmetry(oracle.pairwise(candidates), descriptors, np.sqrt(body.area))
    assert mirror.shape == (128,)
    template, mirrored = faust_template("tr_reg_007"), faust_template("tr_reg_007", mirrored=True)
    nearest = np.argmin(np.linalg.norm(body.vertices[candidates][:, None] - body.vertices[template][None], axis=2),
                        axis=1)
    true_mirror = mirrored[nearest]
    rows = oracle.rows(true_mirror)
    error = rows[np.arange(128), candidates[mirror]] / np.sqrt(body.area)
    identity = rows[np.arange(128), candidates] / np.sqrt(body.area)
    assert np.mean(error) < 0.12
    assert np.mean(identity) > 0.4


def _without_a_hand(source_name: str, target_name: str, radius: float):
    """The source scan without its hand and wrist (within ``radius`` of the hand's tip: 0.15 of
    the distance between its farthest extremities, as benchmarks/partial_scans.py cuts it),
    matched onto the whole target: the match and its error."""
    source, target = faust_mesh(source_name), faust_mesh(target_name)
    template_s, template_t = faust_template(source_name), faust_template(target_name)
    hand = GeodesicOracle(source).distance_to_set(template_s[[HAND]])
    cut, kept = crop(source, hand < radius)
    assert 0.02 < 1.0 - cut.area / source.area < 0.06
    new_id = np.full(source.n_vertices, -1)
    new_id[kept] = np.arange(len(kept))
    left = new_id[template_s] >= 0
    truth = GroundTruth(new_id[template_s[left]], template_t[left], faust_template(target_name, True)[left], "cut")
    corr = match(cut, target, dense=True)
    return corr, evaluate_truth(GeodesicOracle(target), truth, corr.dense)


@needs_data
@pytest.mark.slow
def test_a_scan_without_a_hand_matches_its_whole_target_without_turning_round():
    """tr_reg_002 without a hand onto tr_reg_007. Before the target's symmetry joined the
    hypotheses, all 16 turned the body front onto back with left and right swapped (0.506
    direct, 0.096 symmetric); measured now 0.0263 direct (whole source: 0.0220), the next
    finished layout scoring 1.8 times worse: no doubt."""
    corr, report = _without_a_hand("tr_reg_002", "tr_reg_007", 0.1877)
    assert not report.flipped
    assert report.mean < 0.04
    assert not corr.quality.doubtful


@needs_data
@pytest.mark.slow
def test_a_wrong_match_of_a_scan_without_a_hand_is_doubtful():
    """tr_reg_040 without a hand onto tr_reg_047 is still turned round (0.48 direct); another
    finished layout scored 1.05 times the kept one, and the match says so."""
    corr, report = _without_a_hand("tr_reg_040", "tr_reg_047", 0.1812)
    assert report.mean > 0.1  # when this pair comes out right, find another wrong one for this test
    assert any("fits nearly as well" in doubt for doubt in corr.quality.doubts)
