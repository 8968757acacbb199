"""A whole source onto a target with parts missing (issue 18, item 3): matched the other way round,
the map turned round, the source's part the target lacks reported unmatched."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GeodesicOracle, GMDSOptions, GMDSProblem, iter_match
from gmds_core.io.ground_truth import GroundTruth
from gmds_core.map_inversion import invert_with_gaps
from gmds_core.shapes import plane_grid
from gmds_core.solver.correspondence import Correspondence, load_correspondence
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.solver.partial import crop
from gmds_core.surface_points import SurfacePoints

from ..conftest import faust_mesh, faust_template, needs_data, run_steps
from .test_partial_scans import HAND


def test_a_target_is_partial_when_it_has_more_boundary_loops_than_the_source(sphere, cylinder):
    assert GMDSProblem(sphere, cylinder).partial_target
    assert not GMDSProblem(cylinder, sphere).partial_target
    assert not GMDSProblem(cylinder, cylinder).partial_target


def test_the_gap_of_a_vertex_is_its_distance_to_the_pushed_source():
    """The unit square laid on the left half of a 2 x 1 rectangle (both grids of spacing 0.1): the
    rectangle's vertices at x <= 1 go back to the square's point under them, gap 0; the others
    are x - 1 from the pushed square's right edge."""
    square, rectangle = plane_grid(11, 11), plane_grid(21, 11, width=2.0)
    i, j = np.meshgrid(np.arange(11), np.arange(11))
    dense = SurfacePoints.from_vertices(rectangle, (j * 21 + i).ravel())  # square vertex j * 11 + i
    back, gaps = invert_with_gaps(square, rectangle, dense)
    x = rectangle.vertices[:, 0]
    np.testing.assert_allclose(gaps, np.maximum(x - 1.0, 0.0), atol=1e-12)
    covered = x <= 1.0 + 1e-12
    np.testing.assert_allclose(back.to_cartesian(square)[covered], rectangle.vertices[covered], atol=1e-12)


def test_the_unmatched_vertices_survive_saving(tmp_path):
    mesh = plane_grid(4, 4)
    unmatched = np.arange(16) % 3 == 0
    dense = SurfacePoints.from_vertices(mesh, np.arange(16))
    corr = Correspondence(np.arange(3), dense.subset(np.arange(3)), 0.0, 0.0, np.ones((3, 3)), dense=dense,
                          unmatched=unmatched)
    corr.save(tmp_path / "m.npz")
    assert np.array_equal(load_correspondence(tmp_path / "m.npz").unmatched, unmatched)
    corr = Correspondence(np.arange(3), dense.subset(np.arange(3)), 0.0, 0.0, np.ones((3, 3)), dense=dense)
    corr.save(tmp_path / "whole.npz")
    assert load_correspondence(tmp_path / "whole.npz").unmatched is None


@needs_data
@pytest.mark.slow
def test_a_whole_scan_onto_a_scan_without_a_hand_maps_what_the_target_has_and_flags_the_hand():
    """tr_reg_066 whole onto tr_reg_062 without its hand and wrist (within 0.185 of the hand's tip,
    3 % of the area): matched as given the hand was pressed onto the cut and the body turned
    round (0.40 direct error); matched the other way round and turned back, measured 0.0299 at the
    template points the cut target keeps, 73 % of the template points whose image was cut away
    reported unmatched and 0.9 % of the others."""
    whole, scan = faust_mesh("tr_reg_066"), faust_mesh("tr_reg_062")
    template_w, template_s = faust_template("tr_reg_066"), faust_template("tr_reg_062")
    hand = GeodesicOracle(scan).distance_to_set(template_s[[HAND]])
    cut, kept = crop(scan, hand < 0.1851)
    new_id = np.full(scan.n_vertices, -1)
    new_id[kept] = np.arange(len(kept))
    left = new_id[template_s] >= 0
    reports, corr = run_steps(iter_match(GMDSProblem(whole, cut), GMDSOptions(dense=True)))
    assert "has parts missing" in reports[0].message
    assert all(r.points is None and r.source_vertices is None for r in reports)  # they lie on the other meshes
    assert corr.source_vertices.max() < whole.n_vertices and corr.target_points.faces.max() < cut.n_faces
    assert len(corr.dense) == whole.n_vertices and corr.unmatched.shape == (whole.n_vertices,)
    report = evaluate_truth(GeodesicOracle(cut), GroundTruth(template_w[left], new_id[template_s[left]]), corr.dense)
    assert report.mean < 0.035
    assert np.mean(corr.unmatched[template_w[~left]]) > 0.6
    assert np.mean(corr.unmatched[template_w[left]]) < 0.02
