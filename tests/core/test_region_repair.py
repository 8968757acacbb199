"""Re-seating regions embedded in a wrong basin: point shares, outlier test, repair on meshes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, evaluate_map, read_mesh
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.shapes import humanoid
from gmds_core.solver.embedding_stress import CombinedObjective, EmbeddingStress, embedding_distances
from gmds_core.solver.gmds import GMDSOptions
from gmds_core.solver.initialization import interpolate_points
from gmds_core.solver.objective import EmbeddingObjective
from gmds_core.solver.optimize import minimize
from gmds_core.solver.orientation import point_orientation
from gmds_core.solver.region_repair import (
    outlying_regions,
    region_labels,
    repair_regions,
    reseat_turned_regions,
    turned_regions,
)
from gmds_core.spectral.laplacian import commute_time_embedding
from gmds_core.surface_points import SurfacePoints

from ..conftest import DATA, needs_data, sumner_match


@pytest.fixture(scope="module")
def figure():
    """A figure, its bent pose (same vertex order: the truth is the identity) and 40 samples."""
    source, target = humanoid(0.0, resolution=2), humanoid(1.0, resolution=2)
    source_oracle, target_oracle = GeodesicOracle(source, "fmm"), GeodesicOracle(target, "fmm")
    samples = farthest_point_sampling(source_oracle, 40, rng=np.random.default_rng(0))
    return source, target, target_oracle, samples, source_oracle.pairwise(samples)


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_point_shares_add_up_to_twice_the_stress(figure, p):
    _, target, oracle, samples, d = figure
    points = SurfacePoints.from_vertices(target, samples).off_corners(0.3)
    objective = EmbeddingObjective(oracle, d, (d + d.mean()) ** -1, p)
    terms = objective.point_terms(points)
    assert terms.shape == (len(samples),)
    np.testing.assert_allclose(terms.sum(), 2 * objective(points, gradient=False).value, rtol=1e-10)
    # each share is what block-coordinate descent sees for that point
    for i in (0, 17):
        np.testing.assert_allclose(terms[i], objective.row_terms(i, points.subset(slice(i, i + 1)), points)[0],
                                   rtol=1e-6)


def test_point_shares_of_the_embedding_and_the_combined_stress(figure):
    source, target, oracle, samples, d = figure
    points = SurfacePoints.from_vertices(target, samples).off_corners(0.3)
    d_commute = embedding_distances(commute_time_embedding(source, 20)[samples])
    embedding = EmbeddingStress(oracle, commute_time_embedding(target, 20), d_commute)
    np.testing.assert_allclose(embedding.point_terms(points).sum(), 2 * embedding(points, gradient=False).value,
                               rtol=1e-10)
    combined = CombinedObjective(EmbeddingObjective(oracle, d), embedding, 0.7)
    np.testing.assert_allclose(combined.point_terms(points).sum(), 2 * combined(points, gradient=False).value,
                               rtol=1e-10)


def test_regions_and_outliers():
    d = np.array([[0, 5, 1, 4, 2], [5, 0, 4, 1, 3], [1, 4, 0, 3, 1], [4, 1, 3, 0, 2], [2, 3, 1, 2, 0]], float)
    labels = region_labels(d, 2)
    assert labels.tolist() == [0, 1, 0, 1, 0]
    three = np.array([0, 0, 1, 1, 2, 2])
    assert outlying_regions(np.array([1.0, 1.0, 9.0, 7.0, 1.2, 0.8]), three, 3.0).tolist() == [1]
    five = np.array([0, 0, 1, 1, 2, 2, 3, 4])
    assert outlying_regions(np.array([1.0, 1.0, 9.0, 7.0, 30.0, 20.0, 1.0, 1.2]), five, 3.0).tolist() == [2, 1]
    assert outlying_regions(np.array([1.0, 1.0, 2.0, 2.0, 1.5, 1.5]), three, 3.0).size == 0
    assert outlying_regions(np.zeros(6), three, 3.0).size == 0


def test_options_switch_both_escapes():
    off = GMDSOptions().with_basin_escapes(False)
    assert not off.uses_basin_escapes and (off.repair_ratio, off.realign_points) == (0.0, 0)
    assert off.with_basin_escapes(True) == GMDSOptions()
    custom = GMDSOptions(repair_ratio=5.0)
    assert custom.with_basin_escapes(True) is custom


def _optimizer(objective, start):
    return minimize(objective, start, max_iterations=60, tolerance=1e-5)


def test_a_region_put_on_the_wrong_limb_is_reseated(figure):
    _, target, oracle, samples, d = figure
    objective = EmbeddingObjective(oracle, d)
    truth = SurfacePoints.from_vertices(target, samples)
    labels = region_labels(d, 8)
    # move the region of the coarse sample farthest from sample 0 onto another region's place
    region = int(np.argmax(d[0, 1:8])) + 1
    members = np.flatnonzero(labels == region)
    elsewhere = np.flatnonzero(labels == (region + 3) % 8)
    wrong = samples.copy()
    wrong[members] = samples[np.resize(elsewhere, len(members))]
    start = SurfacePoints.from_vertices(target, wrong)
    broken = _run(_optimizer(objective, start))
    before = evaluate_map(oracle, broken, samples).mean
    candidates = farthest_point_sampling(oracle, 64, rng=np.random.default_rng(1))
    outcome = _run(repair_regions(objective, broken, d, np.ones_like(d), 8, candidates, _optimizer))
    repaired = outcome.points
    assert region in outcome.outlying
    assert region in outcome.reseated
    assert objective(repaired, gradient=False).value < objective(broken, gradient=False).value
    after = evaluate_map(oracle, repaired, samples).mean
    assert after < 0.5 * before
    assert after < 0.03
    # from the optimized truth the bend makes regions outlying too; what the repair promises is a
    # stress no higher, and (the bend is far from isometric) an error that stays small
    optimized = _run(_optimizer(objective, truth))
    kept = _run(repair_regions(objective, optimized, d, np.ones_like(d), 8, candidates, _optimizer)).points
    assert objective(kept, gradient=False).value <= objective(optimized, gradient=False).value
    assert evaluate_map(oracle, kept, samples).mean < 0.02


def test_turned_regions_are_those_against_the_rest():
    labels = np.array([0, 0, 1, 1, 2, 2])
    weight = np.ones(6)
    assert turned_regions(np.array([1.0, 0.5, -1.0, 0.2, 0.9, 1.0]), weight, labels).tolist() == [1]  # -0.4
    assert turned_regions(np.array([1.0, 0.5, 0.1, 0.2, 0.9, 1.0]), weight, labels).size == 0
    # turned over as a whole: a mirror image, no region to re-seat
    assert turned_regions(-np.ones(6), weight, labels).size == 0
    # the agreement of a region is weighted: one point of weight 3 at -1 outweighs one at +1
    assert turned_regions(np.array([1.0, 1.0, -3.0, 1.0, 1.0, 1.0]), np.array([1, 1, 3, 1, 1, 1.0]),
                          labels).tolist() == [1]


def test_a_trunk_turned_front_onto_back_is_put_back():
    """The figure onto itself with the samples of its trunk region on their front-back mirror images
    (z -> -z): optimized, the trunk stays turned (agreement 0.32, error 0.034); re-seated, the
    map is the identity again (agreement 0.81, error 1e-6, as from the truth)."""
    figure = humanoid(0.0, resolution=2)
    oracle = GeodesicOracle(figure, "fmm")
    samples = farthest_point_sampling(oracle, 60, rng=np.random.default_rng(0))
    d, rows = oracle.pairwise(samples), oracle.rows(samples)
    labels = region_labels(d, 8)
    trunk = int(np.argmin(np.linalg.norm(figure.vertices[samples[:8]] - figure.vertices.mean(axis=0), axis=1)))
    mirror = cKDTree(figure.vertices).query(figure.vertices * np.array([1.0, 1.0, -1.0]))[1]
    turned = samples.copy()
    turned[labels == trunk] = mirror[samples[labels == trunk]]
    objective = EmbeddingObjective(oracle, d)
    broken = _run(_optimizer(objective, SurfacePoints.from_vertices(figure, turned).off_corners()))

    def orientation(points):
        return point_orientation(figure, samples, rows, oracle, points)

    agreement, weight = orientation(broken)
    assert agreement.sum() / weight.sum() < 0.4
    assert turned_regions(agreement, weight, labels).tolist() == [trunk]
    assert evaluate_map(oracle, broken, samples).mean > 0.02
    candidates = farthest_point_sampling(oracle, 64, rng=np.random.default_rng(1))
    outcome = _run(reseat_turned_regions(objective, broken, d, np.ones_like(d), 8, candidates, _optimizer,
                                         orientation))
    assert outcome.outlying == outcome.reseated == (trunk,)
    assert evaluate_map(oracle, outcome.points, samples).mean < 1e-3
    agreement, weight = orientation(outcome.points)
    assert agreement.sum() / weight.sum() > 0.75
    assert outcome.summary() == f"turned regions (coarse samples) {trunk + 1}; re-seated {trunk + 1}"
    # from the truth nothing is turned and nothing moves
    kept = _run(reseat_turned_regions(objective, SurfacePoints.from_vertices(figure, samples), d, np.ones_like(d), 8,
                                      candidates, _optimizer, orientation))
    assert kept.outlying == () and kept.summary() == "no turned region"


def _run(steps):
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return done.value


@needs_data
@pytest.mark.slow
def test_horse_head_turned_round():
    """horse-09: the coarse levels embed the head back to front (error 0.24 at the nose)."""
    corr, oracle, messages = sumner_match("horse", 9)
    assert any("re-seated 1" in m for m in messages), messages
    errors = evaluate_map(oracle, corr.target_points, corr.source_vertices).errors
    source = GeodesicOracle(read_mesh(DATA / "sumner/horse-poses/horse-reference.obj"), "fmm")
    to_coarse = source.rows(corr.source_vertices[:8])[:, corr.source_vertices].T  # (N, 8)
    head = region_labels(to_coarse, 8) == 0  # the samples nearest the nose tip
    assert errors[head].mean() < 0.05  # 0.11 back to front
    assert errors.mean() < 0.025


def test_eq6_start_fits_each_new_point_to_its_nearest_embedded_ones(figure):
    """Eq. (6) (:func:`interpolate_points`), one new point at a time as a re-seated region is put
    back, and all at once, against the cost over every target vertex written out."""
    _, target, oracle, samples, d = figure
    embedded, new = np.arange(30), np.arange(30, 40)
    placed = SurfacePoints.from_vertices(target, samples[embedded])  # the truth is the identity
    rows = oracle.rows(samples[embedded])  # (30, M): distances from the embedded points (on vertices)
    expected = []
    for i in new:
        nearest = np.argsort(d[i, embedded])[:10]
        cost = np.sum((rows[nearest] - d[i, embedded][nearest][:, None]) ** 2, axis=0)
        expected.append(int(np.argmin(cost)))
    one_by_one = [int(interpolate_points(oracle, placed, d[i : i + 1, embedded]).nearest_vertices(target)[0])
                  for i in new]
    together = interpolate_points(oracle, placed, d[np.ix_(new, embedded)]).nearest_vertices(target)
    assert one_by_one == expected
    assert together.tolist() == expected
    # and the fit lands near each sample's true image
    edge = target.mean_edge_length
    errors = [oracle.rows([v])[0][s] for v, s in zip(expected, samples[new])]
    assert max(errors) < 3 * edge, errors
