"""Unitless quality figures, the doubt flag, and matches of shapes of different size."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, match, read_mesh
from gmds_core.geodesics.oracle import GeodesicOracle as Oracle
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.mesh import TriMesh
from gmds_core.shapes import humanoid
from gmds_core.solver.correspondence import load_correspondence
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.orientation import orientation_agreement
from gmds_core.solver.quality import DOUBTFUL_ORIENTATION, assess_match
from gmds_core.surface_points import SurfacePoints

from ..conftest import DATA, needs_data

SMALL = dict(n_samples=60, levels=5, dense=True)


@pytest.fixture(scope="module")
def poses():
    return humanoid(0.0, resolution=2), humanoid(0.6, resolution=2)


@pytest.fixture(scope="module")
def base_match(poses):
    return match(*poses, **SMALL)


def _scaled(mesh: TriMesh, factor: float) -> TriMesh:
    return TriMesh(mesh.vertices * factor, mesh.faces, name=f"{mesh.name} x{factor:g}")


@pytest.mark.parametrize(("scale_source", "scale_target"), [(1000.0, 1.0), (1.0, 1000.0), (0.001, 1.0)])
def test_a_pair_in_other_units_gives_the_same_map(poses, base_match, scale_source, scale_target):
    source, target = _scaled(poses[0], scale_source), _scaled(poses[1], scale_target)
    corr = match(source, target, **SMALL)
    assert np.array_equal(corr.source_vertices, base_match.source_vertices)
    same = corr.dense.nearest_vertices(target) == base_match.dense.nearest_vertices(poses[1])
    assert same.mean() > 0.99
    assert corr.quality.relative_distortion == pytest.approx(base_match.quality.relative_distortion, rel=0.01)


def test_a_smaller_body_matches_a_larger_one_without_rescaling(poses, base_match):
    """A child-sized copy (0.6 of the size) of the rest pose onto the adult in the other pose."""
    target = poses[1]
    oracle = GeodesicOracle(target, "fmm")
    truth = np.arange(target.n_vertices)
    small = match(_scaled(poses[0], 0.6), target, **SMALL)
    error = geodesic_errors(oracle, small.dense, truth).mean()
    assert error < 1.1 * geodesic_errors(oracle, base_match.dense, truth).mean() + 1e-3
    assert error < 0.01


def test_a_right_map_is_not_doubtful_and_its_figures_are_saved(base_match, tmp_path):
    quality = base_match.quality
    assert not quality.doubtful
    assert 0 < quality.relative_distortion < 0.05
    assert quality.orientation > 0.5
    base_match.save(tmp_path / "m.npz")
    loaded = load_correspondence(tmp_path / "m.npz").quality
    assert loaded == quality


def test_a_mirrored_map_is_doubtful_and_says_what_to_try(poses):
    """The true map of the two poses followed by the left/right reflection of the target."""
    source, target = poses
    reflected = target.vertices * np.array([-1.0, 1.0, 1.0])
    mirror = cKDTree(target.vertices).query(reflected)[1]  # target vertex -> its mirror image
    source_oracle, target_oracle = Oracle(source, "fmm"), Oracle(target, "fmm")
    samples = farthest_point_sampling(source_oracle, 60, rng=np.random.default_rng(0))
    rows = source_oracle.rows(samples)
    d_source = rows[:, samples]
    weights = np.ones_like(d_source)
    right = SurfacePoints.from_vertices(target, samples)
    wrong = SurfacePoints.from_vertices(target, mirror[samples])
    for points, doubtful in ((right, False), (wrong, True)):
        orientation = orientation_agreement(source, samples, rows, target_oracle, points)
        quality = assess_match(d_source, weights, target_oracle, points, orientation)
        assert quality.doubtful is doubtful
        assert (orientation < DOUBTFUL_ORIENTATION) is doubtful
    assert any("mirror image" in d and "seed" in d for d in quality.doubts)
    assert "DOUBTFUL" in quality.summary()


@needs_data
@pytest.mark.slow
def test_seeds_on_the_mirror_images_give_a_map_flagged_doubtful():
    """Seeds clicked on the wrong side do not pin the map: it settles the right way round, and
    is flagged for not keeping the seeds, with what to check."""
    folder = DATA / "sumner"
    source = read_mesh(folder / "cat-poses/cat-reference.obj")
    target = read_mesh(folder / "cat-poses/cat-02.obj")
    mirror = np.loadtxt(folder / "symmetry/cat.sym", dtype=np.int64)
    seeds = np.array([4853, 7205, 4260, 5991])  # the pairs of issue 13, item 5
    corr = match(source, target, n_samples=100, levels=6, seeds=(seeds, mirror[seeds]))
    assert corr.quality.doubtful
    assert any("seeds" in doubt and "left and right" in doubt for doubt in corr.quality.doubts)
    right = match(source, target, n_samples=100, levels=6, seeds=(seeds, seeds))
    assert not right.quality.doubtful
