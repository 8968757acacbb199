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
from gmds_core.solver.coarse_starts import MIN_SOURCE_SHARE, candidate_symmetry, signature_weight
from gmds_core.solver.initialization import distance_quantiles
from gmds_core.solver.partial import COVER_REACH, coarse_away_from_cuts, covered_share, crop
from gmds_core.surface_points import SurfacePoints

from ..conftest import faust_mesh, faust_template, needs_data

#: the template points at a hand's tip and at the feet (found as benchmarks/partial_scans.py finds them on tr_reg_000)
HAND = 1
FEET = [326, 4958]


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


def test_a_half_sphere_mapped_onto_itself_covers_half_the_whole_sphere(sphere):
    """Up to the reach around the images: a band of COVER_REACH mean edges (and one more for the
    vertices' cells) along the half's rim."""
    half, kept = crop(sphere, sphere.vertices[:, 2] < 0.0)
    share = covered_share(sphere, SurfacePoints.from_vertices(sphere, kept))
    band = half.boundary_loop_lengths.sum() * (COVER_REACH + 1) * sphere.mean_edge_length
    assert half.area / sphere.area < share < (half.area + band) / sphere.area
    everywhere = SurfacePoints.from_vertices(sphere, np.arange(sphere.n_vertices))
    assert covered_share(sphere, everywhere) == pytest.approx(1.0)


def test_the_signature_weighs_in_the_coarse_search_as_much_of_the_source_as_is_missing():
    assert signature_weight(1.0) == 0.0  # a whole source: the distance quantiles alone
    assert signature_weight(MIN_SOURCE_SHARE) == 1.0 and signature_weight(0.2) == 1.0
    assert signature_weight(0.8) == pytest.approx(0.2 / (1.0 - MIN_SOURCE_SHARE))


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
    return _cut_and_matched(source_name, target_name, [HAND], radius, (0.02, 0.06))


def _cut_and_matched(source_name: str, target_name: str, centres: list[int], radius: float,
                     removed_share: tuple[float, float]):
    """The source scan without what lies within ``radius`` of its ``centres`` (template points),
    its removed share of the area checked, matched onto the whole target: the match and its error."""
    source, target = faust_mesh(source_name), faust_mesh(target_name)
    template_s, template_t = faust_template(source_name), faust_template(target_name)
    near = GeodesicOracle(source).distance_to_set(template_s[centres])
    cut, kept = crop(source, near < radius)
    assert removed_share[0] < 1.0 - cut.area / source.area < removed_share[1]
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
    direct, 0.096 symmetric); measured now 0.0241 direct (whole source: 0.0220; 0.0263 before the
    kept map was refined as a part of the target), no doubt."""
    corr, report = _without_a_hand("tr_reg_002", "tr_reg_007", 0.1877)
    assert not report.flipped
    assert report.mean < 0.03
    assert not corr.quality.doubtful


@needs_data
@pytest.mark.slow
def test_a_wrong_match_of_a_scan_without_its_legs_from_mid_thigh_is_doubtful():
    """tr_reg_040 without a third of its area (within 0.4 L of the feet: more than the third
    issue 18 asks for) onto tr_reg_047 is wrong (0.54 direct), and its geodesics disagree by 0.13
    of the shape's size: the match says so. (tr_reg_040 without a hand, the wrong match this test
    was on, came out right, 0.024, with the signatures in its coarse search.)"""
    corr, report = _cut_and_matched("tr_reg_040", "tr_reg_047", FEET, 0.4833, (0.3, 0.4))
    assert report.mean > 0.1  # when this pair comes out right, find another wrong one for this test
    assert corr.quality.doubtful
    assert any("disagree" in doubt for doubt in corr.quality.doubts)


@needs_data
@pytest.mark.slow
def test_a_scan_with_the_legs_cut_below_the_knees_matches_the_right_way_up():
    """tr_reg_020 without a fifth of its area (within 0.28 L of the feet) onto tr_reg_024.
    With the distance quantiles alone as the coarse descriptor and the source at its area's
    size every hypothesis put the hands on the feet (0.659 direct); matched again at the share
    its map covers, the signature weighed in by the missing share, probed away from the cut, 0.0296;
    the kept map refined as a part of the target, 0.0234."""
    corr, report = _cut_and_matched("tr_reg_020", "tr_reg_024", FEET, 0.3564, (0.18, 0.25))
    assert not report.flipped
    assert report.mean < 0.03
