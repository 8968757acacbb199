"""The coarse hypotheses: a point that fits two places far apart is tried in both."""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist

from gmds_core import GeodesicOracle, match
from gmds_core.solver.coarse_starts import candidate_spacing, moved_variants
from gmds_core.solver.evaluation import geodesic_errors

from ..conftest import faust_mesh, faust_template, needs_data


def test_a_point_on_the_back_goes_to_the_front_its_distances_fit_as_well():
    # four extremities in a plane and a point in front of it; the candidates also have its mirror
    # image behind the plane, which fits its distances to the extremities exactly as well
    extremities = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]])
    source = np.vstack([extremities, [0, 0, 0.5]])
    candidates = np.vstack([extremities, [0, 0, 0.5], [0, 0, -0.5], [2, 2, 0], [0.5, 0.5, 0]])
    d_coarse, d_candidates = cdist(source, source), cdist(candidates, candidates)
    on_the_back = np.array([0, 1, 2, 3, 5])
    variants = moved_variants(on_the_back, d_coarse, d_candidates, np.zeros((5, len(candidates))), np.ones((5, 5)),
                              reach=0.5, count=1)
    assert len(variants) == 1
    assert variants[0].tolist() == [0, 1, 2, 3, 4]  # the point in front, the extremities where they were


def test_no_point_moves_closer_than_the_reach_or_onto_another_points_candidate():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(30, 3))
    d = cdist(points, points)
    assignment = np.arange(6)
    reach = 2.0 * candidate_spacing(d)
    for variant in moved_variants(assignment, d[:6, :6], d, np.zeros((6, 30)), np.ones((6, 6)), reach, count=6):
        moved = np.flatnonzero(variant != assignment)
        assert len(moved) == 1
        assert d[assignment[moved[0]], variant[moved[0]]] > reach
        assert variant[moved[0]] not in assignment


def test_candidate_spacing_is_the_median_nearest_neighbour_distance():
    line = np.arange(5.0)[:, None] * np.array([[1.0, 0, 0]])
    line[4, 0] = 10.0  # nearest gaps 1, 1, 1, 1, 7: median 1
    assert candidate_spacing(cdist(line, line)) == 1.0


@needs_data
def test_two_people_with_their_hands_on_the_hips_are_not_turned_front_onto_back():
    """faust_r 031 -> 041 (line 87 of pairs.txt): every assignment the coarse search kept put the
    navel on the lower back, and the body came out turned (0.516 direct, 0.098 from the mirrored
    truth); with the navel moved to its other place the map is right, measured 0.0125 (ZoomOut 0.123)."""
    source, target = faust_mesh("tr_reg_031"), faust_mesh("tr_reg_041")
    corr = match(source, target, dense=True)
    errors = geodesic_errors(GeodesicOracle(target, "fmm"), corr.dense.subset(faust_template("tr_reg_031")),
                             faust_template("tr_reg_041"))
    assert errors.mean() < 0.016
