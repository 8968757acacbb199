"""The solver: identity on a shape against itself, known pose pairs, seeds, masks, cancel, repeatability."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, GMDSError, GMDSOptions, GMDSProblem, evaluate_map, iter_match, match
from gmds_core.geodesics.interpolation import vertex_point_distances
from gmds_core.geodesics.sampling import farthest_point_sampling, level_sizes
from gmds_core.shapes import humanoid
from gmds_core.solver.gmds import SEED_SLACK
from gmds_core.solver.objective import EmbeddingObjective
from gmds_core.solver.optimize import minimize

from ..conftest import DATA, needs_data

FAST = dict(n_samples=40, levels=3, max_iterations=40)


@pytest.fixture(scope="module")
def figure_pair():
    return humanoid(0.0, resolution=2), humanoid(1.0, resolution=2)


def test_level_sizes_are_nested_and_geometric():
    assert level_sizes(200, 6, 8) == [8, 15, 29, 55, 105, 200]
    assert level_sizes(10, 4, 20) == [10]


def test_farthest_point_sampling_spreads_points(sphere):
    oracle = GeodesicOracle(sphere, "fmm")
    s = farthest_point_sampling(oracle, 12, rng=np.random.default_rng(0))
    d = oracle.pairwise(s)
    np.fill_diagonal(d, np.inf)
    assert len(set(s.tolist())) == 12
    assert d.min() > 0.8  # 12 points on a unit sphere: icosahedron spacing 1.1
    prefix = farthest_point_sampling(oracle, 5, rng=np.random.default_rng(0))
    np.testing.assert_array_equal(s[:5], prefix)


def test_farthest_point_sampling_starts_from_given_points(sphere):
    s = farthest_point_sampling(GeodesicOracle(sphere, "fmm"), 6, first=np.array([7, 99]))
    assert s[:2].tolist() == [7, 99]


def test_shape_against_itself_gives_identity(figure_pair):
    source, _ = figure_pair
    corr = match(source, source, **FAST)
    report = evaluate_map(GeodesicOracle(source, "fmm"), corr.target_points, corr.source_vertices)
    assert corr.distortion < 0.01 * np.sqrt(source.area)
    assert report.mean < 0.02


def test_bent_figure_is_matched(figure_pair):
    source, target = figure_pair
    corr = match(source, target, n_samples=60, levels=4)
    report = evaluate_map(GeodesicOracle(target, "fmm"), corr.target_points, corr.source_vertices)
    assert report.mean < 0.05
    assert [len(lv.source_vertices) for lv in corr.levels][-1] == 60


def test_optimizer_decreases_stress_monotonically(figure_pair):
    source, target = figure_pair
    src = GeodesicOracle(source, "fmm")
    samples = farthest_point_sampling(src, 20)
    from gmds_core import SurfacePoints

    start = SurfacePoints.from_vertices(target, (samples + 7) % target.n_vertices)
    objective = EmbeddingObjective(GeodesicOracle(target, "fmm"), src.pairwise(samples))
    for method in ("cg", "steepest", "block"):
        values = [r.value for r in minimize(objective, start, method=method, max_iterations=15)]
        assert len(values) > 3
        assert all(b <= a + 1e-15 for a, b in zip(values, values[1:]))


def test_generator_yields_reports_and_cancels(figure_pair):
    source, target = figure_pair
    steps = iter_match(GMDSProblem(source, target), GMDSOptions(**FAST))
    reports = []
    for report in steps:  # up to the first few optimizer iterations
        reports.append(report)
        if sum(r.points is not None for r in reports) == 3:
            break
    assert reports[0].stage == "geodesics"
    optimizing = [r for r in reports if r.points is not None]
    assert len(optimizing) == 3 and all(np.isfinite(r.stress) for r in optimizing)
    steps.close()  # cancel between two iterations
    with pytest.raises(StopIteration):
        next(steps)


def test_seeds_that_agree_with_the_automatic_map_change_nothing(figure_pair):
    """Exact seeds never make the map worse: the automatic start keeps them, so it is kept."""
    source, target = figure_pair
    ids = np.array([10, 500, 900, 1200])
    automatic = match(source, target, **FAST)
    seeded = match(source, target, seeds=(ids, ids), **FAST)
    np.testing.assert_array_equal(seeded.source_vertices, automatic.source_vertices)
    np.testing.assert_array_equal(seeded.target_points.faces, automatic.target_points.faces)
    np.testing.assert_allclose(seeded.target_points.bary, automatic.target_points.bary)


def test_seeds_choose_the_start_that_keeps_them(figure_pair):
    """Seeds on the mirror images (the figure is left/right symmetric) are the user's word: the
    map follows them, where the automatic map puts those vertices on the other side. Since the
    coarse search keeps the turning sense, which a mirror image reverses, one of the four ends
    0.31 of sqrt(area) from its click (the others 0.09, 0.00, 0.02): the match says so."""
    source, target = figure_pair
    _, mirror = cKDTree(target.vertices).query(target.vertices * [-1.0, 1.0, 1.0])
    ids = np.array([10, 500, 900, 1200])
    oracle = GeodesicOracle(target, "fmm")
    scale = np.sqrt(target.area)

    def seed_offsets(corr):
        return np.diag(vertex_point_distances(oracle, corr.dense.subset(ids), mirror[ids])) / scale

    automatic = match(source, target, dense=True, **FAST)
    seeded = match(source, target, seeds=(ids, mirror[ids]), dense=True, **FAST)
    assert seed_offsets(automatic).mean() > 0.2
    assert np.sum(seed_offsets(seeded) < SEED_SLACK) >= 3
    if seed_offsets(seeded).mean() > SEED_SLACK:
        assert any("check the seeds" in doubt for doubt in seeded.quality.doubts)


def test_given_oracles_are_reused(figure_pair):
    source, target = figure_pair
    src, tgt = GeodesicOracle(source, "fmm"), GeodesicOracle(target, "fmm")
    steps = iter_match(GMDSProblem(source, target), GMDSOptions(**FAST), source_oracle=src, target_oracle=tgt)
    for _ in steps:
        pass
    assert src.rows_computed >= FAST["n_samples"] and tgt.rows_computed > 0


def test_runs_repeat_with_the_same_seed(figure_pair):
    source, target = figure_pair
    a = match(source, target, **FAST, seed=3)
    b = match(source, target, **FAST, seed=3)
    np.testing.assert_array_equal(a.source_vertices, b.source_vertices)
    np.testing.assert_allclose(a.target_points.bary, b.target_points.bary)


def test_mask_weights_drop_geodesics_through_the_hole(figure_pair):
    source, target = figure_pair
    head = source.vertices[:, 1] > np.percentile(source.vertices[:, 1], 97)
    corr = match(source, target, source_mask=head, **FAST)
    assert not np.any(head[corr.source_vertices])
    w = corr.weights
    np.testing.assert_array_equal(w, w.T)
    assert np.all(np.diag(w) == 0) and set(np.unique(w)) <= {0.0, 1.0}


def test_dense_map_covers_every_source_vertex(figure_pair):
    source, target = figure_pair
    corr = match(source, target, dense=True, n_samples=60, levels=4)
    assert len(corr.dense) == source.n_vertices
    oracle = GeodesicOracle(target, "fmm")
    dense = evaluate_map(oracle, corr.dense, np.arange(source.n_vertices))
    at_samples = evaluate_map(oracle, corr.target_points, corr.source_vertices)
    assert dense.mean < 0.05
    assert dense.mean < at_samples.mean + 0.02


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(seeds=(np.array([1, 2]), np.array([3]))), "one target per source"),
        (dict(seeds=(np.array([1, 2, 10**7]), np.array([3, 4, 5]))), "out of range"),
        (dict(seeds=(np.array([1, 2]), np.array([3, 4]))), "at least 3 pairs"),
        (dict(source_mask=np.ones(5, dtype=bool)), "entries"),
        (dict(n_samples=10**6), "vertices"),
    ],
)
def test_bad_inputs_are_refused_with_a_message(figure_pair, kwargs, message):
    source, target = figure_pair
    with pytest.raises(GMDSError, match=message):
        match(source, target, **{**FAST, **kwargs})


def test_bad_options_are_refused():
    with pytest.raises(GMDSError, match="p must be"):
        GMDSOptions(p=0.5)
    with pytest.raises(GMDSError, match="optimizer"):
        GMDSOptions(optimizer="newton")
    with pytest.raises(GMDSError, match="repair_ratio"):
        GMDSOptions(repair_ratio=0.5)
    with pytest.raises(GMDSError, match="realign_points"):
        GMDSOptions(realign_points=-1)


@needs_data
@pytest.mark.slow
def test_real_horse_pose_within_bar_and_not_mirrored():
    from gmds_core import read_mesh

    # horse-01 came out as its mirror image before the orientation check
    source = read_mesh(DATA / "sumner/horse-poses/horse-reference.obj")
    target = read_mesh(DATA / "sumner/horse-poses/horse-01.obj")
    corr = match(source, target, n_samples=100, levels=5)
    sym = np.loadtxt(DATA / "sumner/symmetry/horse.sym", dtype=np.int64)
    report = evaluate_map(GeodesicOracle(target, "fmm"), corr.target_points, corr.source_vertices, sym)
    assert not report.flipped
    assert report.mean < 0.05
