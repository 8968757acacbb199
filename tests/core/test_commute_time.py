"""Commute-time distances and the embedding stress: analytic spectra, invariances, gradients."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GMDSOptions, match
from gmds_core.errors import GMDSError
from gmds_core.geodesics.interpolation import pair_distances
from gmds_core.geodesics.oracle import GeodesicOracle
from gmds_core.mesh import TriMesh
from gmds_core.shapes import humanoid, sphere_geodesic
from gmds_core.solver.embedding_stress import CombinedObjective, EmbeddingStress
from gmds_core.solver.gmds import GMDSProblem, iter_match
from gmds_core.solver.objective import EmbeddingObjective
from gmds_core.spectral.laplacian import (
    commute_time_embedding,
    compute_laplacian_eigenpairs,
    laplacian_eigenpairs,
    prefetch_eigenpairs,
)
from gmds_core.surface_points import SurfacePoints
from gmds_core.surface_walk import walk


@pytest.fixture(scope="module")
def figure_pair():
    return humanoid(0.0, resolution=2), humanoid(1.0, resolution=2)


def _distances(e: np.ndarray) -> np.ndarray:
    """Reference distances, by broadcasting rather than the Gram matrix that the code uses."""
    return np.linalg.norm(e[:, None, :] - e[None, :, :], axis=2)


def test_sphere_spectrum_is_l_times_l_plus_one(sphere):
    values, vectors = laplacian_eigenpairs(sphere, 25)
    expected = np.repeat([l * (l + 1) for l in range(5)], [2 * l + 1 for l in range(5)])
    assert values[0] == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(values[1:], expected[1:], rtol=0.01)
    gram = vectors.T @ (sphere.vertex_areas[:, None] * vectors)
    np.testing.assert_allclose(gram, np.eye(25), atol=1e-8)


def test_commute_time_distances_ignore_rigid_motion_and_scale(sphere, rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = TriMesh(2.5 * sphere.vertices @ q.T + [1.0, -2.0, 0.5], sphere.faces)
    ids = rng.choice(sphere.n_vertices, 40, replace=False)
    a = _distances(commute_time_embedding(sphere, 24)[ids])
    b = _distances(commute_time_embedding(moved, 24)[ids])
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-9)


def test_commute_time_distance_on_the_sphere_matches_the_legendre_series(sphere, rng):
    """Full bands l = 1..4 (24 modes): d^2 = sum_l (2l+1)/A * 2 (1 - P_l(cos t)) / (l (l+1))."""
    from scipy.special import eval_legendre

    ids = rng.choice(sphere.n_vertices, 60, replace=False)
    xyz = sphere.vertices[ids]
    cos_t = np.clip((xyz / np.linalg.norm(xyz, axis=1, keepdims=True)) @ (xyz / np.linalg.norm(xyz, axis=1, keepdims=True)).T, -1, 1)
    expected_sq = sum(
        (2 * l + 1) / sphere.area * 2.0 * (1.0 - eval_legendre(l, cos_t)) / (l * (l + 1)) for l in range(1, 5)
    )
    d = _distances(commute_time_embedding(sphere, 24)[ids])
    iu = np.triu_indices(len(ids), 1)
    np.testing.assert_allclose(d[iu], np.sqrt(expected_sq[iu]), rtol=0.02)


def test_embedding_is_cached_per_mesh(sphere):
    assert commute_time_embedding(sphere, 10) is commute_time_embedding(sphere, 10)
    assert commute_time_embedding(sphere, 10).shape == (sphere.n_vertices, 10)


def test_a_smaller_count_is_the_leading_part_of_the_largest_solve():
    mesh = humanoid(0.3, resolution=2)  # a new mesh: nothing cached yet, and the sparse solver's size
    prefetch_eigenpairs(mesh, [12, 40])
    values, vectors = laplacian_eigenpairs(mesh, 12)
    assert np.shares_memory(vectors, laplacian_eigenpairs(mesh, 40)[1])
    direct_values, direct_vectors = compute_laplacian_eigenpairs(mesh, 12)
    np.testing.assert_allclose(values, direct_values, rtol=1e-6, atol=1e-9)
    # the same eigenfunctions up to sign: mass inner products of +-1 on the diagonal
    overlap = direct_vectors.T @ (mesh.vertex_areas[:, None] * vectors)
    np.testing.assert_allclose(np.abs(np.diag(overlap)), 1.0, atol=1e-5)


def test_too_many_modes_are_refused():
    tiny = TriMesh(np.eye(3), np.array([[0, 1, 2]]), name="tiny.obj")
    with pytest.raises(GMDSError, match="tiny.obj"):
        laplacian_eigenpairs(tiny, 5)


def _random_points(mesh, rng, n):
    return SurfacePoints(rng.choice(mesh.n_faces, n, replace=False), rng.dirichlet([2, 2, 2], n))


def _tangent(mesh, pts, rng):
    d = rng.normal(size=(len(pts), 3))
    nrm = mesh.face_normals[pts.faces]
    return d - np.sum(d * nrm, axis=1, keepdims=True) * nrm


def _directional_fd(objective, mesh, pts, d, h=1e-6):
    up = objective(walk(mesh, pts, h * d)[0], False).value
    down = objective(walk(mesh, pts, -h * d)[0], False).value
    return (up - down) / (2 * h)


def test_embedding_stress_gradient_matches_finite_differences(sphere, rng):
    coords = commute_time_embedding(sphere, 24)
    pts = _random_points(sphere, rng, 12)
    source = 1.1 * _distances(np.einsum("na,nak->nk", pts.bary, coords[sphere.faces[pts.faces]]))
    w = rng.random((12, 12)) + 0.5
    stress = EmbeddingStress(GeodesicOracle(sphere, "fmm"), coords, source, w + w.T)
    evaluation = stress(pts)
    d = _tangent(sphere, pts, rng)
    assert _directional_fd(stress, sphere, pts, d) == pytest.approx(np.sum(evaluation.gradient * d), rel=1e-4)


def test_embedding_stress_is_zero_at_its_own_distances(sphere, rng):
    coords = commute_time_embedding(sphere, 24)
    pts = _random_points(sphere, rng, 10)
    own = _distances(np.einsum("na,nak->nk", pts.bary, coords[sphere.faces[pts.faces]]))
    evaluation = EmbeddingStress(GeodesicOracle(sphere, "fmm"), coords, own)(pts)
    assert evaluation.value == pytest.approx(0.0, abs=1e-20)
    np.testing.assert_allclose(evaluation.gradient, 0.0, atol=1e-9)


def test_row_terms_give_the_change_of_one_point(sphere, rng):
    coords = commute_time_embedding(sphere, 24)
    oracle = GeodesicOracle(sphere, "fmm")
    pts = _random_points(sphere, rng, 9)
    source = rng.random((9, 9)) * 0.5
    source = source + source.T
    np.fill_diagonal(source, 0.0)
    stress = EmbeddingStress(oracle, coords, source)
    moved_faces, moved_bary = pts.faces.copy(), pts.bary.copy()
    other = _random_points(sphere, rng, 1)
    moved_faces[4], moved_bary[4] = other.faces[0], other.bary[0]
    moved = SurfacePoints(moved_faces, moved_bary)
    before, _ = stress.row_terms(4, pts.subset(slice(4, 5)), pts)
    after, grad = stress.row_terms(4, other, pts)
    assert after - before == pytest.approx(stress(moved, False).value - stress(pts, False).value, rel=1e-9)
    d = _tangent(sphere, other, rng)
    h = 1e-6
    fd = (stress.row_terms(4, walk(sphere, other, h * d)[0], pts)[0] - stress.row_terms(4, walk(sphere, other, -h * d)[0], pts)[0]) / (2 * h)
    assert fd == pytest.approx(float(grad @ d[0]), rel=1e-4)


def test_combined_objective_adds_gradients_and_keeps_the_geodesic_distortion(sphere, rng):
    oracle = GeodesicOracle(sphere, "fmm")
    coords = commute_time_embedding(sphere, 24)
    pts = _random_points(sphere, rng, 12)
    xyz = pts.to_cartesian(sphere)
    geodesic = EmbeddingObjective(oracle, 1.1 * sphere_geodesic(xyz, xyz))
    embedding = EmbeddingStress(oracle, coords, 0.9 * _distances(np.einsum("na,nak->nk", pts.bary, coords[sphere.faces[pts.faces]])))
    combined = CombinedObjective(geodesic, embedding, 2.5)
    c, g, e = combined(pts), geodesic(pts), embedding(pts)
    assert c.value == pytest.approx(g.value + 2.5 * e.value)
    assert c.distortion == g.distortion
    d = _tangent(sphere, pts, rng)
    assert _directional_fd(combined, sphere, pts, d) == pytest.approx(np.sum(c.gradient * d), rel=1e-3)


def test_match_reports_the_geodesic_stress_with_or_without_the_commute_term(figure_pair):
    source, target = figure_pair
    with_term = match(source, target, n_samples=40, levels=3)
    assert with_term.stress == pytest.approx(with_term.levels[-1].stress)
    pts = with_term.target_points
    oracle = GeodesicOracle(target, "fmm")
    d_q = pair_distances(oracle, pts).distances
    # source lengths in target units (the solver scales them by the size ratio)
    d_s = GeodesicOracle(source, "fmm").pairwise(with_term.source_vertices) * np.sqrt(target.area / source.area)
    # the last level's weights are (d / mean d)^-locality; its stress is the weighted mean residual
    w = (np.maximum(d_s, 1e-12) / d_s[d_s > 0].mean()) ** -GMDSOptions().locality
    np.fill_diagonal(w, 0.0)
    iu = np.triu_indices(len(d_s), 1)
    expected = np.sum(w[iu] * (d_s - d_q)[iu] ** 2) / np.sum(w[iu])
    assert with_term.stress == pytest.approx(expected, rel=1e-6)


def test_commute_term_is_skipped_with_a_mask_or_when_turned_off(figure_pair):
    source, target = figure_pair
    mask = np.zeros(source.n_vertices, bool)
    mask[:20] = True

    def messages(problem, **options):
        steps = iter_match(problem, GMDSOptions(n_samples=30, levels=2, **options))
        seen = []
        try:
            while True:
                seen.append(next(steps).message)
        except StopIteration:
            return seen

    laplacian = "commute-time distances of the samples"
    assert laplacian in messages(GMDSProblem(source, target))
    assert laplacian not in messages(GMDSProblem(source, target, source_mask=mask))
    assert laplacian not in messages(GMDSProblem(source, target), commute_weight=0.0, commute_weight_coarse=0.0)


@pytest.mark.parametrize("kwargs", [{"commute_weight": -1.0}, {"commute_weight_coarse": -0.5}, {"commute_modes": 0}])
def test_bad_commute_options_are_refused(kwargs):
    with pytest.raises(GMDSError, match="commute"):
        GMDSOptions(**kwargs)


def test_commute_weight_runs_geometrically_from_coarse_to_fine_and_switches_off_and_on():
    options = GMDSOptions(commute_weight=0.3, commute_weight_coarse=5.0)
    assert options.commute_weight_at(0.0) == pytest.approx(5.0)
    assert options.commute_weight_at(1.0) == pytest.approx(0.3)
    assert options.commute_weight_at(0.5) == pytest.approx(np.sqrt(5.0 * 0.3))
    off = options.with_commute_time(False)
    assert not off.uses_commute_time and off.commute_weight_at(0.5) == 0.0
    assert off.with_commute_time(True) == GMDSOptions()
    custom = GMDSOptions(commute_weight=0.0, commute_weight_coarse=2.0)
    assert custom.with_commute_time(True) is custom and custom.commute_weight_at(0.5) == pytest.approx(1.0)
