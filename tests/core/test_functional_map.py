"""The orientation-aware functional map (gmds_core/functional_map.py) and the second start built on it."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GeodesicOracle, GMDSOptions, TriMesh
from gmds_core.generators import drain
from gmds_core.solver.decimated import decimated_copy
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.gmds import GMDSProblem, iter_match
from gmds_core.solver.second_start import MapScore, better_layout, better_map, iter_signature_map
from gmds_core.spectral.functional_map import _commuting_normal_matrix, _weighted_products

from ..conftest import faust_mesh, faust_template, needs_data, run_steps


def test_commuting_normal_matrix_is_the_commutator_energy(rng):
    x, y, c = rng.normal(size=(4, 6, 6)), rng.normal(size=(4, 6, 6)), rng.normal(size=(6, 6))
    direct = sum(np.sum((c @ x[d] - y[d] @ c) ** 2) for d in range(4))
    assert c.ravel() @ _commuting_normal_matrix(x, y) @ c.ravel() == pytest.approx(direct, rel=1e-12)


def test_weighted_products_are_the_sum_they_stand_for_across_blocks(rng):
    left, right, weights = rng.normal(size=(50, 4)), rng.normal(size=(50, 3)), rng.normal(size=(50, 2))
    expected = np.einsum("nd,nk,nl->dkl", weights, left, right)
    assert np.allclose(_weighted_products(left, right, weights, block=7), expected)


def test_a_right_map_beats_a_mirror_image_and_then_the_lower_gap_times_distortion_wins():
    right = MapScore(gap=0.3, orientation=0.6, distortion=0.05)
    mirrored = MapScore(gap=0.1, orientation=-0.5, distortion=0.04)  # looks better but turns the surface over
    front_to_back = MapScore(gap=0.3, orientation=0.6, distortion=0.07)
    limbs_swapped = MapScore(gap=0.2, orientation=0.55, distortion=0.12)
    assert better_map([mirrored, right]) == 1
    assert better_map([right, front_to_back]) == 0
    assert better_map([limbs_swapped, right]) == 1
    assert better_map([right, MapScore(0.29, 0.25, 0.05)]) == 0  # under half the best orientation


def test_between_layouts_a_turned_map_loses_though_gmds_lowered_its_distortion():
    """Scores measured on faust_r pairs: 026 -> 050 with the source at 2,000 vertices, GMDS's map
    turned round (0.531 off) with the lower distortion against the right signatures' map (0.0295);
    019 -> 048 with a hole, GMDS right (0.020) against a signatures' map 0.19 off."""
    turned = MapScore(gap=0.4383, orientation=0.47, distortion=0.0433)
    right = MapScore(gap=0.4261, orientation=0.62, distortion=0.0471)
    assert better_map([turned, right]) == 0  # the product alone keeps the turned map
    assert better_layout([turned, right]) == 1
    gmds_right = MapScore(gap=0.5025, orientation=0.58, distortion=0.0884)
    off = MapScore(gap=0.4911, orientation=0.39, distortion=0.1003)
    assert better_layout([gmds_right, off]) == 0
    limbs_swapped = MapScore(gap=0.40, orientation=0.6, distortion=0.0433 * 2.0)
    assert better_layout([turned, limbs_swapped]) == 0
    assert better_layout([right, MapScore(0.2, 0.2, 0.04)]) == 0  # the orientation rule comes first


@needs_data
def test_the_signatures_map_onto_a_mirror_image_swaps_left_and_right():
    """A body and its mirror image: the identity keeps every distance and every signature, but
    turns the surface over; the orientation term must choose the left/right swap instead
    (measured 0.025 from the swapped truth, 0.46 from the identity)."""
    body = faust_mesh("tr_reg_072")
    mirror = TriMesh(body.vertices * [-1.0, 1.0, 1.0], body.faces[:, ::-1], name="mirror image")
    mapped = drain(iter_signature_map(body, mirror))
    oracle = GeodesicOracle(mirror, "fmm")
    template = faust_template("tr_reg_072")
    assert geodesic_errors(oracle, mapped.subset(template), faust_template("tr_reg_072", mirrored=True)).mean() < 0.035
    assert geodesic_errors(oracle, mapped.subset(template), template).mean() > 0.3


@needs_data
def test_the_signatures_map_of_two_people_puts_every_limb_right():
    """faust_r 002 -> 007 (two people, own triangulations): with bands of seven energy steps
    (0.143 of the log range) and the descent, the signatures' map was 0.227 direct error at the
    template points; with bands of 0.07 and the search over the whole target to 60 modes, 0.0218
    (GMDS 0.0220, ZoomOut 0.0216)."""
    source, target = faust_mesh("tr_reg_002"), faust_mesh("tr_reg_007")
    mapped = drain(iter_signature_map(source, target))
    errors = geodesic_errors(GeodesicOracle(target, "fmm"), mapped.subset(faust_template("tr_reg_002")),
                             faust_template("tr_reg_007"))
    assert errors.mean() < 0.025


@needs_data
@pytest.mark.slow
def test_a_match_that_gmds_alone_turned_front_to_back_comes_out_right_both_ways():
    """faust_r 072 -> 073: GMDS alone (``second_start=False``) ended with the front on the back
    (0.486 direct error at the template points) until the regions turned against the rest were
    re-seated; now it ends at 0.0200. With the signatures' map as a start and as a rival,
    measured 0.0199."""
    source, target = faust_mesh("tr_reg_072"), faust_mesh("tr_reg_073")
    oracle = GeodesicOracle(target, "fmm")
    template_s, template_t = faust_template("tr_reg_072"), faust_template("tr_reg_073")

    def error(corr):
        return geodesic_errors(oracle, corr.dense.subset(template_s), template_t).mean()

    messages = []
    steps = iter_match(GMDSProblem(source, target), GMDSOptions(dense=True))
    while True:
        try:
            messages.append(next(steps).message)
        except StopIteration as done:
            corr = done.value
            break
    assert any(m.startswith("kept the") for m in messages)  # the two maps were weighed
    assert error(corr) < 0.023
    assert corr.quality.orientation > 0.5 and not corr.quality.doubtful
    alone = iter_match(GMDSProblem(source, target), GMDSOptions(dense=True, second_start=False))
    assert error(drain(alone)) < 0.023


@needs_data
@pytest.mark.slow
def test_a_body_gmds_turned_round_onto_a_coarser_scan_comes_out_right():
    """faust_r 026 -> 050 with the target decimated to 2,000 vertices: GMDS finished the body
    turned round (0.531 direct error at the template points, a lower distortion than the truth's)
    and outscored the signatures' map as it came (0.045, partly wrong); that map finished through
    every level as a hypothesis of its own scored better than both, 0.0252. Since the coarse
    search keeps the turning sense, GMDS's own map is right and kept: measured 0.0253."""
    source, scan = faust_mesh("tr_reg_026"), faust_mesh("tr_reg_050")
    copy = decimated_copy(scan, 2000)
    target = copy.coarse
    oracle = GeodesicOracle(target, "fmm")
    _, corr = run_steps(iter_match(GMDSProblem(source, target), GMDSOptions(dense=True)))
    errors = geodesic_errors(oracle, corr.dense.subset(faust_template("tr_reg_026")),
                             copy.to_coarse(faust_template("tr_reg_050")))
    assert errors.mean() < 0.03
