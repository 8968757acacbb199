"""Odd solver inputs: each a GMDSError that says what to do, or a sensible result."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

from gmds_core import GeodesicOracle, GMDSError, GMDSProblem, evaluate_map, match
from gmds_core.geodesics import oracle
from gmds_core.solver import evaluation
from gmds_core.errors import MeshWarning
from gmds_core.io.mesh_io import read_mesh
from gmds_core.mesh import TriMesh
from gmds_core.shapes import icosphere

from .conftest import TINY, obj_text, write


def identity_error(corr, target):
    return evaluate_map(GeodesicOracle(target), corr.target_points, corr.source_vertices).mean


@pytest.fixture(scope="module")
def unscaled(figures):
    return match(*figures, **TINY)


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_matching_is_scale_invariant(figures, scale):
    """With the hypotheses ranked by distortion; the signature check can pick another of two near-tied
    hypotheses of this small figure at 1e-6 (tests/core/test_quality_and_scale.py checks it at 1000)."""
    unscaled = match(*figures, **TINY, signature_probe=0)
    source, target = (replace(m, vertices=m.vertices * scale) for m in figures)
    corr = match(source, target, **TINY, signature_probe=0)
    assert np.array_equal(corr.source_vertices, unscaled.source_vertices)
    # the same places (a point on an edge may be listed in either triangle)
    gap = np.linalg.norm(corr.target_positions(target) / scale - unscaled.target_positions(figures[1]), axis=1)
    assert gap.max() < 0.05 * figures[1].mean_edge_length  # 2 % of an edge measured at 1e6
    assert corr.distortion / scale == pytest.approx(unscaled.distortion, rel=1e-3)


def test_identical_meshes_give_the_identity(figures):
    source = figures[0]
    corr = match(source, source, **TINY)  # the same object as source and target
    assert identity_error(corr, source) < 0.01


def test_a_sphere_against_a_figure_gives_a_finite_result(figures):
    corr = match(icosphere(2), figures[0], **TINY)
    assert np.isfinite(corr.distortion) and np.isfinite(corr.target_points.bary).all()
    assert corr.target_points.faces.max() < figures[0].n_faces


def test_zero_iterations_keep_the_start(figures):
    corr = match(*figures, **{**TINY, "max_iterations": 0})
    assert all(level.iterations == 0 for level in corr.levels)
    assert np.isfinite(corr.distortion)


def test_one_triangle_against_itself_maps_corners_to_corners():
    triangle = TriMesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    corr = match(triangle, triangle, n_samples=3, levels=1, hypotheses=2)
    assert np.isclose(corr.target_points.bary.max(axis=1), 1).all()  # on corners


def test_inconsistently_oriented_source_still_matches(tmp_path, figures, unscaled):
    source, target = figures
    faces = source.faces.copy()
    faces[:20] = faces[:20, ::-1]
    path = write(tmp_path, "mixed.obj", obj_text(source.vertices, faces))
    with pytest.warns(MeshWarning, match="opposite orientation"):
        mixed = read_mesh(path)
    corr = match(mixed, target, **TINY)
    assert identity_error(corr, target) < identity_error(unscaled, target) + 0.02


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(n_samples=347), "only 346 vertices"),
        (dict(seeds=([1, 2, 3], [4, 5, 400])), "out of range for humanoid"),
        (dict(seeds=([1.5, 2, 3], [4, 5, 6])), "whole vertex ids"),
        (dict(source_mask=np.ones(346, dtype=bool)), "removes every source vertex"),
        (dict(source_mask=~np.isin(np.arange(346), [0, 100, 200])), "leaves no whole triangle"),
        (dict(max_iterations=-1), "max_iterations"),
    ],
)
def test_bad_solver_inputs_are_refused(figures, kwargs, message):
    with pytest.raises(GMDSError, match=message):
        match(*figures, **{**TINY, **kwargs})


def test_seeds_meant_for_a_larger_mesh_are_refused(figures):
    big = icosphere(3)  # 642 vertices: ids valid there but not on the 346-vertex figure
    with pytest.raises(GMDSError, match="out of range"):
        GMDSProblem(big, figures[0], seed_source=[10, 500, 600], seed_target=[10, 500, 600])


def test_the_row_cache_refuses_with_a_message_instead_of_exhausting_memory(figures, monkeypatch):
    monkeypatch.setattr(oracle, "ROW_STORE_LIMIT", 4 * 346 * 10)  # ten rows
    with pytest.raises(GMDSError, match=r"caching \d+ distance rows of 346 vertices.*fewer samples"):
        match(*figures, **TINY)


def test_evaluation_of_many_true_vertices_streams_rows(figures, monkeypatch):
    target = figures[1]
    rng = np.random.default_rng(0)
    truth = rng.integers(0, target.n_vertices, 300)
    from gmds_core import SurfacePoints

    points = SurfacePoints.from_vertices(target, rng.integers(0, target.n_vertices, 300))
    cached = evaluation.geodesic_errors(GeodesicOracle(target), points, truth)
    monkeypatch.setattr(evaluation, "CACHED_TRUTH_ROWS_LIMIT", 0)
    oracle = GeodesicOracle(target)
    streamed = evaluation.geodesic_errors(oracle, points, truth)
    assert oracle.rows_computed == 0
    np.testing.assert_array_equal(streamed, cached)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert evaluation.geodesic_errors(oracle, points, truth[::-1])[::-1] is not None


def test_one_level_with_more_samples_than_coarse_points(figures):
    corr = match(*figures, **{**TINY, "levels": 1, "max_iterations": 5})
    assert [len(level.source_vertices) for level in corr.levels] == [8, 24]
