"""The spectral refinement of the dense map (gmds_core/refine.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, match, read_mesh
from gmds_core.spectral import refine
from gmds_core.mesh import TriMesh
from gmds_core.shapes import humanoid
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.decimated import decimated_copy
from gmds_core.solver.partial import crop
from gmds_core.spectral.laplacian import laplacian_eigenpairs, resolution_mismatch
from gmds_core.spectral.refine import (
    SPECTRUM_WINDOW,
    RefineOptions,
    _clamped_triangle_coordinates,
    agreeing_modes,
    basis_sizes,
    iter_refine,
    nearest_rows,
    refine_map,
    spectral_bases,
)
from gmds_core.surface_points import SurfacePoints

from ..conftest import DATA, faust_mesh, needs_data


@pytest.fixture(scope="module")
def figure_pair():
    return humanoid(0.0, resolution=2), humanoid(0.6, resolution=2)


def _shifted_by_rings(mesh, rings: int, rng) -> np.ndarray:
    """Each vertex moved to a random vertex up to ``rings`` edges away: a noisy identity map."""
    adjacency = mesh.vertex_adjacency.tolil().rows
    out = np.arange(mesh.n_vertices)
    for _ in range(rings):
        out = np.array([rng.choice(adjacency[v] + [v]) for v in out])
    return out


def test_clamped_triangle_coordinates_are_the_nearest_point_of_the_triangle(rng):
    e1, e2 = rng.normal(size=(200, 5)), rng.normal(size=(200, 5))
    r = 2.0 * rng.normal(size=(200, 5))
    bary = _clamped_triangle_coordinates(e1, e2, r)
    assert np.all(bary >= -1e-12) and np.allclose(bary.sum(axis=1), 1.0)
    found = np.sum((bary[:, 1:2] * e1 + bary[:, 2:3] * e2 - r) ** 2, axis=1)
    # brute force over a fine grid of the triangle
    u, v = np.meshgrid(np.linspace(0, 1, 81), np.linspace(0, 1, 81))
    keep = (u + v) <= 1
    u, v = u[keep], v[keep]
    grid = u[None, :, None] * e1[:, None, :] + v[None, :, None] * e2[:, None, :]
    best = np.min(np.sum((grid - r[:, None, :]) ** 2, axis=2), axis=1)
    assert np.all(found <= best + 1e-9)


@pytest.mark.parametrize("brute_force_pairs", [10**8, 0])
def test_nearest_rows_is_the_exact_nearest_neighbour(rng, monkeypatch, brute_force_pairs):
    monkeypatch.setattr(refine, "BRUTE_FORCE_PAIRS", brute_force_pairs)  # both the products and the k-d tree
    monkeypatch.setattr(refine, "BRUTE_FORCE_BLOCK", 1000)  # several blocks of queries
    rows, queries = rng.normal(size=(300, 30)), rng.normal(size=(250, 30))
    expected = np.argmin(np.linalg.norm(queries[:, None, :] - rows[None, :, :], axis=2), axis=1)
    np.testing.assert_array_equal(nearest_rows(queries, rows), expected)


def test_a_noisy_identity_is_pulled_back_to_the_identity(figure_pair, rng):
    """Source and target the same figure: three rings of noise, refined, end within a ring."""
    mesh = figure_pair[0]
    noisy = SurfacePoints.from_vertices(mesh, _shifted_by_rings(mesh, 3, rng))
    oracle = GeodesicOracle(mesh, "fmm")
    truth = np.arange(mesh.n_vertices)
    before = geodesic_errors(oracle, noisy, truth).mean()
    refined = refine_map(mesh, mesh, noisy, RefineOptions(last_modes=60))
    after = geodesic_errors(oracle, refined, truth).mean()
    assert before > 0.02
    assert after < 0.25 * before
    assert after < 0.5 * mesh.mean_edge_length / np.sqrt(mesh.area)


@pytest.mark.parametrize("share", [0.3, 0.5])
def test_a_search_over_the_whole_target_brings_back_images_sent_far_away(figure_pair, rng, share):
    """A share of the vertices sent to random vertices: the descent from where they are leaves a
    fifth to two fifths of them over a tenth of the figure away (measured 0.16 and 0.29 mean);
    searched over the whole target up to 30 modes, the map is the identity again."""
    mesh = figure_pair[0]
    start = np.arange(mesh.n_vertices)
    far = rng.random(mesh.n_vertices) < share
    start[far] = rng.integers(0, mesh.n_vertices, int(far.sum()))
    points = SurfacePoints.from_vertices(mesh, start)
    oracle = GeodesicOracle(mesh, "fmm")
    truth = np.arange(mesh.n_vertices)
    descended = geodesic_errors(oracle, refine_map(mesh, mesh, points, RefineOptions(last_modes=60)), truth)
    searched = geodesic_errors(oracle, refine_map(mesh, mesh, points, RefineOptions(last_modes=60, global_modes=30)),
                               truth)
    assert np.mean(descended > 0.1) > 0.15
    assert searched.max() < 1e-9


def test_a_figure_without_its_legs_is_refined_onto_the_whole_figure_with_a_map_reaching_further(figure_pair, rng):
    """The figure without the lowest 35 % of its vertices (0.69 of its area) onto the whole figure in
    another pose, the true map moved three rings at random (0.047): square functional maps leave it
    at 0.023, maps reaching 1 / 0.69 as far into the target's basis at 0.0106 (measured; 0.0103-0.0106
    over four random seeds)."""
    whole, target = figure_pair
    height = whole.vertices[:, 1]
    part, truth = crop(whole, height < np.quantile(height, 0.35))
    share = part.area / whole.area
    assert 0.6 < share < 0.75
    start = SurfacePoints.from_vertices(target, _shifted_by_rings(target, 3, rng)[truth])
    oracle = GeodesicOracle(target, "fmm")
    before = geodesic_errors(oracle, start, truth).mean()
    square = geodesic_errors(oracle, refine_map(part, target, start, RefineOptions(last_modes=60)), truth).mean()
    reaching = geodesic_errors(oracle, refine_map(part, target, start, RefineOptions(last_modes=60),
                                                  source_share=share), truth).mean()
    assert reaching < 0.6 * square
    assert reaching < 0.3 * before


def test_refinement_improves_a_match_between_two_poses(figure_pair):
    source, target = figure_pair
    corr = match(source, target, n_samples=80, levels=5, dense=True, refine=False)
    oracle = GeodesicOracle(target, "fmm")
    truth = np.arange(source.n_vertices)
    before = geodesic_errors(oracle, corr.dense, truth).mean()
    after = geodesic_errors(oracle, refine_map(source, target, corr.dense), truth).mean()
    assert after < 0.8 * before


def test_masked_vertices_keep_their_images_and_steps_are_reported(figure_pair, rng):
    mesh = figure_pair[0]
    noisy = SurfacePoints.from_vertices(mesh, _shifted_by_rings(mesh, 2, rng))
    mask = mesh.vertices[:, 1] > np.quantile(mesh.vertices[:, 1], 0.97)  # the tips of the raised hands
    steps = iter_refine(mesh, mesh, noisy, RefineOptions(first_modes=10, last_modes=30, step=10), source_mask=mask)
    reports = []
    while True:
        try:
            reports.append(next(steps))
        except StopIteration as done:
            refined = done.value
            break
    assert [r.modes for r in reports] == [10, 20, 30]
    assert np.array_equal(refined.faces[mask], noisy.faces[mask])
    assert np.array_equal(refined.bary[mask], noisy.bary[mask])
    assert np.any(refined.faces[~mask] != noisy.faces[~mask])


@pytest.mark.parametrize("share", [0.1, 0.5])
def test_a_mask_holds_its_images_and_the_rest_is_refined_over_every_mode(figure_pair, rng, share):
    """The head (top tenth) or the whole upper half masked: the masked images are held, the rest
    is pulled back to the identity over the whole basis (fitted on the rest alone, the modes living
    under the mask are not seen and their coefficients blow up)."""
    mesh = figure_pair[0]
    noisy = SurfacePoints.from_vertices(mesh, _shifted_by_rings(mesh, 3, rng))
    mask = mesh.vertices[:, 1] > np.quantile(mesh.vertices[:, 1], 1 - share)
    oracle = GeodesicOracle(mesh, "fmm")
    truth = np.arange(mesh.n_vertices)
    steps = iter_refine(mesh, mesh, noisy, RefineOptions(first_modes=5, last_modes=60, step=5), source_mask=mask)
    reports = []
    with pytest.raises(StopIteration) as done:
        while True:
            reports.append(next(steps))
    refined = done.value.value
    assert [r.modes for r in reports] == basis_sizes(5, 60, 5)
    assert np.array_equal(refined.faces[mask], noisy.faces[mask])
    assert np.array_equal(refined.bary[mask], noisy.bary[mask])
    before = geodesic_errors(oracle, noisy.subset(np.flatnonzero(~mask)), truth[~mask]).mean()
    after = geodesic_errors(oracle, refined.subset(np.flatnonzero(~mask)), truth[~mask]).mean()
    assert after < 0.35 * before, (before, after)


def test_the_basis_stops_where_the_two_spectra_part():
    """Weyl's law for both up to mode 60, then the target's eigenvalues grow 20 % faster."""
    modes = np.arange(150, dtype=float)
    weyl = 4 * np.pi * modes
    assert agreeing_modes(weyl, weyl * 1.01, 20, 150) == 150  # one percent apart everywhere: they agree
    parted = weyl * np.where(modes < 60, 1.0, 1.2)
    assert agreeing_modes(weyl, parted, 20, 150) == pytest.approx(60, abs=SPECTRUM_WINDOW // 2 + 1)
    assert agreeing_modes(weyl, weyl * 1.5, 20, 150) == 20  # never below the first size


@needs_data
def test_a_coarser_copy_of_a_scan_keeps_the_whole_basis():
    """tr_reg_002 against its own copy at 1,000 of its 5,000 vertices: one surface, other resolutions."""
    scan = faust_mesh("tr_reg_002")
    copy = decimated_copy(scan, 1000).coarse
    values_s, values_t = (laplacian_eigenpairs(mesh, 150)[0] * mesh.area for mesh in (copy, scan))
    # the coarser mesh's eigenvalues drift as k / n: compared as of one resolution they part early
    assert agreeing_modes(values_s, values_t, 20, 150) < 100
    assert agreeing_modes(values_s, values_t, 20, 150, resolution_mismatch(copy, scan)) == 150
    assert resolution_mismatch(scan, scan) == 0.0


def _on_vertices(points: SurfacePoints) -> np.ndarray:
    """(n,) bool: which points sit on a corner of their triangle."""
    return np.isclose(points.bary.max(axis=1), 1.0)


def test_the_kept_map_is_on_vertices_between_meshes_of_one_resolution_and_inside_triangles_onto_coarser_ones(
        figure_pair, rng):
    """Between meshes of one resolution the spectral coordinates cannot place an image inside a
    triangle better than at its corner (refined from the truth: faces 0.0029 -> 0.0024 at
    mouthSmile_L); a target of a sixth of the source's vertices has its corners too far apart."""
    source, target = figure_pair
    noisy = SurfacePoints.from_vertices(target, _shifted_by_rings(target, 1, rng))
    options = RefineOptions(last_modes=40)
    refined = refine_map(source, target, noisy, options)
    assert not np.all(_on_vertices(refined))  # the choices between maps see the sub-vertex images
    kept = refine.vertex_images(source, target, refined)
    assert np.all(_on_vertices(kept)) and np.array_equal(kept.nearest_vertices(target), refined.nearest_vertices(target))
    assert np.all(_on_vertices(match(source, target, n_samples=80, levels=5, dense=True).dense))
    coarse = decimated_copy(target, target.n_vertices // 6).coarse
    assert refine.coarser_target(source, coarse) and not refine.coarser_target(coarse, source)
    nearest = cKDTree(coarse.vertices).query(target.vertices[noisy.nearest_vertices(target)])[1]
    onto_coarse = refine_map(source, coarse, SurfacePoints.from_vertices(coarse, nearest), options)
    assert refine.vertex_images(source, coarse, onto_coarse) is onto_coarse
    assert np.mean(~_on_vertices(onto_coarse)) > 0.5


def test_a_scaled_copy_has_the_same_spectrum_and_the_whole_basis(figure_pair):
    source = figure_pair[0]
    scaled = TriMesh(source.vertices * 1000.0, source.faces, name="scaled")
    values_s = laplacian_eigenpairs(source, 60)[0] * source.area
    values_t = laplacian_eigenpairs(scaled, 60)[0] * scaled.area
    assert agreeing_modes(values_s, values_t, 10, 60) == 60


def test_the_map_must_have_one_point_per_source_vertex(figure_pair):
    source, target = figure_pair
    with pytest.raises(ValueError, match="points but"):
        refine_map(source, target, SurfacePoints.from_vertices(target, np.arange(10)))


@needs_data
@pytest.mark.slow
def test_refined_map_on_an_independently_meshed_faust_r_pair():
    """tr_reg_020 -> tr_reg_024 (two poses of one person, own triangulations): measured 0.0191
    direct error at the template points unrefined, 0.0170 refined (docs/accuracy.md). GMDS's
    unrefined map of the earlier coarse search had the same error and refined to 0.0150; the
    whole match, refined as it goes, gives 0.0155."""
    folder = DATA / "faust_r"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # both files have vertices at one position
        source, target = read_mesh(folder / "meshes/tr_reg_020.off"), read_mesh(folder / "meshes/tr_reg_024.off")
    template_s = np.loadtxt(folder / "corres/tr_reg_020.vts", dtype=np.int64) - 1
    template_t = np.loadtxt(folder / "corres/tr_reg_024.vts", dtype=np.int64) - 1
    corr = match(source, target, dense=True, refine=False)
    oracle = GeodesicOracle(target, "fmm")
    before = geodesic_errors(oracle, corr.dense.subset(template_s), template_t).mean()
    refined = refine_map(source, target, corr.dense)
    after = geodesic_errors(oracle, refined.subset(template_s), template_t).mean()
    assert after < 0.0175
    assert after < before - 0.001
