"""Large meshes matched on decimated copies (gmds_core/solver/decimated.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, GMDSOptions, GMDSProblem, TriMesh, iter_match, read_mesh
from gmds_core.errors import GMDSError
from gmds_core.io.ground_truth import GroundTruth, read_template_truth
from gmds_core.shapes import icosphere, midpoint_subdivide
from gmds_core.solver.decimated import _carried_dense, coarse_problem, decimated_copy, needs_decimation
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.spectral.refine import nearest_on_fans
from gmds_core.surface_points import SurfacePoints

from ..conftest import DATA, needs_data, run_steps


def _loop_subdivided(mesh: TriMesh, iterations: int = 1) -> TriMesh:
    """Loop subdivision: the old vertices keep their indices (smoothed), the new ones come after."""
    vertices, faces = trimesh.remesh.subdivide_loop(mesh.vertices, mesh.faces, iterations=iterations)
    return TriMesh(vertices, faces, name=mesh.name)


def _subdivided_faust_pair(line: int) -> tuple[TriMesh, TriMesh, GroundTruth]:
    """A faust_r pair (a line of pairs.txt) Loop-subdivided once, with its template points and their mirrors."""
    folder = DATA / "faust_r"
    pair = (folder / "pairs.txt").read_text().split("\n")[line].split()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the scans have vertices at one position
        source, target = (_loop_subdivided(read_mesh(folder / f"meshes/{name}.off")) for name in pair)
    corres = folder / "corres"
    return source, target, read_template_truth(corres / f"{pair[0]}.vts", corres / f"{pair[1]}.vts", source, target,
                                               corres / f"{pair[1]}.sym.vts")


@pytest.fixture(scope="module")
def sphere_copy():
    return decimated_copy(icosphere(5), 1000)  # 10,242 vertices to about 1,000


def test_a_sphere_is_decimated_to_about_the_size_asked_with_well_shaped_triangles(sphere_copy):
    coarse = sphere_copy.coarse
    assert 900 <= coarse.n_vertices <= 1100
    edges = np.unique(np.sort(coarse.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    assert coarse.n_vertices - len(edges) + coarse.n_faces == 2  # still one closed sphere
    assert np.allclose(np.linalg.norm(coarse.vertices, axis=1), 1.0, atol=0.01)
    corners = coarse.vertices[coarse.faces]
    edges = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2)
    double_area = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    assert (double_area / edges.max(axis=1) ** 2).min() > 0.2  # 0.87 for an equilateral triangle
    assert coarse.area == pytest.approx(sphere_copy.full.area, rel=0.01)


def test_the_copy_and_the_full_mesh_are_linked_by_nearest_vertices(sphere_copy):
    full, coarse = sphere_copy.full, sphere_copy.coarse
    to_full = sphere_copy.to_full
    assert to_full.shape == (coarse.n_vertices,) and len(np.unique(to_full)) == coarse.n_vertices
    spacing = np.sqrt(full.area / full.n_vertices)
    assert np.linalg.norm(full.vertices[to_full] - coarse.vertices, axis=1).max() < spacing
    assert np.array_equal(sphere_copy.to_coarse(to_full), np.arange(coarse.n_vertices))


def test_points_of_the_copy_are_lifted_onto_the_full_surface(sphere_copy, rng):
    coarse, full = sphere_copy.coarse, sphere_copy.full
    faces = rng.integers(coarse.n_faces, size=200)
    bary = rng.dirichlet(np.ones(3), size=200)
    on_copy = SurfacePoints(faces, bary)
    lifted = sphere_copy.lift(on_copy)
    assert np.all(lifted.faces < full.n_faces) and np.allclose(lifted.bary.sum(axis=1), 1.0)
    positions = lifted.to_cartesian(full)
    assert np.allclose(np.linalg.norm(positions, axis=1), 1.0, atol=0.002)  # on the full surface
    assert np.linalg.norm(positions - on_copy.to_cartesian(coarse), axis=1).max() < 0.01  # and at the same place


def test_a_carried_image_stays_on_the_sheet_of_its_heaviest_corner(rng):
    """A thin lens (two sheets 0.06 apart, the copy's edges 0.08): where a copy triangle's corners map
    to both sheets, the position between their images lies inside the lens, and its closest point in
    space may be on the other sheet (100 of 5,726 vertices before the search over the surface)."""
    sphere = icosphere(5)
    lens = TriMesh(sphere.vertices * np.array([1.0, 1.0, 0.03]), sphere.faces)
    copy = decimated_copy(lens, 1000)
    coarse = copy.coarse
    v = coarse.vertices
    across = rng.random(len(v)) < 0.4  # these copy vertices map to the other sheet
    mirrored = cKDTree(v).query(v * [1, 1, -1])[1]
    dense = SurfacePoints.from_vertices(coarse, np.where(across, mirrored, np.arange(len(v))))

    carried = _carried_dense(copy, copy, dense).to_cartesian(lens)
    on_copy = nearest_on_fans(coarse, v, lens.vertices, cKDTree(v).query(lens.vertices)[1])
    images = dense.to_cartesian(coarse)[coarse.faces[on_copy.faces]]
    heaviest = images[np.arange(len(images)), on_copy.bary.argmax(axis=1)]
    inner = np.linalg.norm(lens.vertices[:, :2], axis=1) < 0.9  # the sheets meet at the rim
    assert inner.sum() > 5000
    assert np.array_equal(np.sign(carried[inner, 2]), np.sign(heaviest[inner, 2]))


def test_a_small_mesh_is_its_own_copy():
    mesh = icosphere(3)  # 642 vertices
    copy = decimated_copy(mesh, 500)
    assert copy.coarse is mesh and np.array_equal(copy.to_full, np.arange(mesh.n_vertices))
    assert not needs_decimation(GMDSProblem(mesh, mesh), GMDSOptions(coarse_mesh_vertices=500))
    assert needs_decimation(GMDSProblem(mesh, icosphere(4)), GMDSOptions(coarse_mesh_vertices=500))
    assert not needs_decimation(GMDSProblem(mesh, icosphere(4)), GMDSOptions(coarse_mesh_vertices=0))


def test_a_copy_of_too_few_vertices_is_refused():
    with pytest.raises(GMDSError, match="coarse_mesh_vertices must be 0 .off. or at least 500"):
        GMDSOptions(coarse_mesh_vertices=100)


def test_a_mesh_split_at_its_edge_midpoints_keeps_its_full_resolution():
    """Every new vertex lies in an old triangle's plane, where no quadric error guides the
    decimation: a sphere of 642 vertices split to 2,562 and decimated to 1,000 is left with
    triangles of no area, and the mesh is matched as it is."""
    sphere = icosphere(3)
    mesh = TriMesh(*midpoint_subdivide(sphere.vertices, sphere.faces))
    assert decimated_copy(mesh, 1000).coarse is mesh


def test_the_problem_on_the_copies_carries_seeds_and_mask(sphere_copy):
    full = sphere_copy.full
    mask = full.vertices[:, 2] > 0.5
    assert not mask[sphere_copy.to_full[[0, 2, 3]]].any()
    seeds = sphere_copy.to_full[[0, 2, 3]]
    problem = coarse_problem(GMDSProblem(full, full, mask, seeds, seeds), sphere_copy, sphere_copy)
    assert problem.source is sphere_copy.coarse and problem.target is sphere_copy.coarse
    assert np.array_equal(problem.seed_source, [0, 2, 3]) and np.array_equal(problem.seed_target, [0, 2, 3])
    height = sphere_copy.coarse.vertices[:, 2]
    clear = np.abs(height - 0.5) > np.sqrt(full.area / full.n_vertices)  # off the mask's rim
    assert np.array_equal(problem.source_mask[clear], height[clear] > 0.5)


@needs_data
@pytest.mark.slow
def test_a_subdivided_faust_r_pair_is_matched_on_copies_and_mapped_at_every_full_vertex():
    """faust_r line 10 (tr_reg_005 -> tr_reg_025, own triangulations) Loop-subdivided to about
    20,000 vertices and matched on copies of 3,000: measured 0.0128 direct error at the 5,000
    template points, as on the native meshes (0.0128; docs/benchmarks.md)."""
    source, target, truth = _subdivided_faust_pair(10)
    options = GMDSOptions(coarse_mesh_vertices=3000, dense=True)
    reports, corr = run_steps(iter_match(GMDSProblem(source, target), options))

    assert "decimating" in reports[0].message
    with_samples = [r for r in reports if r.source_vertices is not None]
    assert with_samples and all(r.source_vertices.max() < source.n_vertices for r in with_samples)
    assert all(r.points.faces.max() < target.n_faces for r in reports if r.points is not None)
    assert corr.source_vertices.max() < source.n_vertices and corr.target_points.faces.max() < target.n_faces
    assert all(level.final.faces.max() < target.n_faces for level in corr.levels)
    assert len(corr.dense) == source.n_vertices and np.isfinite(corr.dense.bary).all()
    report = evaluate_truth(GeodesicOracle(target), truth, corr.dense)
    assert report.mean < 0.016 and not report.flipped


@needs_data
@pytest.mark.slow
def test_a_subdivided_pair_whose_map_turned_over_comes_out_right():
    """faust_r line 20 (tr_reg_020 -> tr_reg_024) Loop-subdivided to about 20,000 vertices, default
    copies of 6,000: the best hypothesis finished turned over (orientation -0.52) and the next
    one finished turned front onto back, which the retries kept (0.61 direct, 0.089 symmetric).
    Compared by their finished scores, the best hypothesis finished without the spectral
    re-alignment won (0.0138 at 300 template points; 0.0150 on the native meshes); then the
    regions turned against the rest were put back at the repair level (0.0133). Since the coarse
    search keeps the turning sense and hands over distinct layouts, none is re-seated: 0.0143."""
    source, target, truth = _subdivided_faust_pair(20)
    keep = np.sort(np.random.default_rng(0).choice(len(truth), 300, replace=False))
    truth = GroundTruth(truth.source_vertices[keep], truth.target_vertices[keep], truth.target_mirror[keep])
    _, corr = run_steps(iter_match(GMDSProblem(source, target), GMDSOptions(dense=True)))
    report = evaluate_truth(GeodesicOracle(target), truth, corr.dense)
    assert not report.flipped
    assert report.mean < 0.016


def test_the_copies_map_keeps_its_images_inside_triangles_for_the_finer_full_target():
    """On copies the kept map of every vertex is not put on the copy's vertices: it is carried to a
    finer full target (faust_r line 10 Loop-subdivided, 20k vertices: 0.0130 -> 0.0124 direct;
    the face mouthSmile_L subdivided 0.0042 -> 0.0037; docs/benchmarks.md)."""
    from gmds_core.shapes import humanoid
    from gmds_core.solver.gmds import _at_its_size

    problem = GMDSProblem(humanoid(0.0, resolution=2), humanoid(0.4, resolution=2))
    options = GMDSOptions(n_samples=60, levels=3, dense=True)
    _, on_vertices = run_steps(_at_its_size(problem, options, None, None))
    _, inside = run_steps(_at_its_size(problem, options, None, None, on_vertices=False))
    assert np.allclose(on_vertices.dense.bary.max(axis=1), 1.0)
    assert np.mean(inside.dense.bary.max(axis=1) < 0.99) > 0.5
    assert np.array_equal(on_vertices.dense.nearest_vertices(problem.target),
                          inside.dense.nearest_vertices(problem.target))
