"""The rigid misfit of small source discs: an extrinsic check that tells a turned body from a right one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from gmds_core import GeodesicOracle, SurfacePoints, TriMesh, match
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.local_rigidity import MISFIT_FLOOR, SourcePatches, rigid_misfit

from ..conftest import faust_mesh, faust_template, needs_data


def _patches(mesh: TriMesh, n: int = 60, excluded=None) -> SourcePatches:
    oracle = GeodesicOracle(mesh)
    samples = farthest_point_sampling(oracle, n, rng=np.random.default_rng(0))
    return SourcePatches(mesh, oracle.rows(samples), excluded)


def test_a_rotated_scaled_and_moved_copy_is_fitted_exactly(cylinder):
    moved = TriMesh(3.0 * Rotation.from_euler("xyz", [0.3, -1.1, 2.0]).apply(np.array(cylinder.vertices)) + [5.0, -2.0, 1.0],
                    cylinder.faces)
    identity = SurfacePoints.from_vertices(moved, np.arange(moved.n_vertices))
    patches = _patches(cylinder)
    assert len(patches) == 60
    assert rigid_misfit(patches, moved, identity) == MISFIT_FLOOR


def test_images_scrambled_inside_their_discs_are_not_rigid(cylinder, rng):
    patches = _patches(cylinder)
    scrambled = SurfacePoints.from_vertices(cylinder, rng.permutation(cylinder.n_vertices))
    assert rigid_misfit(patches, cylinder, scrambled) > 0.5


def test_masked_vertices_stay_out_of_the_discs(cylinder):
    excluded = cylinder.vertices[:, 2] > np.median(cylinder.vertices[:, 2])
    patches = _patches(cylinder, excluded=excluded)
    assert len(patches) > 0 and not excluded[patches.vertices].any()


@needs_data
def test_the_true_map_of_a_body_is_more_rigid_than_its_mirror_image():
    """faust_r 016 -> 032: the truth at the template points against the left/right mirrored truth
    (``.sym.vts``): a rotation cannot turn a curved disc into its mirror image."""
    source, target = faust_mesh("tr_reg_016"), faust_mesh("tr_reg_032")
    template_s, template_t = faust_template("tr_reg_016"), faust_template("tr_reg_032")
    mirrored_t = faust_template("tr_reg_032", mirrored=True)
    nearest = cKDTree(source.vertices[template_s]).query(source.vertices)[1]
    patches = _patches(source, 200)
    right = rigid_misfit(patches, target, SurfacePoints.from_vertices(target, template_t[nearest]))
    mirror = rigid_misfit(patches, target, SurfacePoints.from_vertices(target, mirrored_t[nearest]))
    assert mirror > 3 * right  # measured 0.27 against 0.071 (the truth steps from template point to point)


@needs_data
@pytest.mark.slow
def test_a_body_the_geodesics_would_turn_round_is_kept_the_right_way_round():
    """faust_r 016 -> 032 (pairs.txt line 179): the finished turned map kept geodesics better than
    the right one (relative distortion 0.0325 against 0.0389) and won on signature gap x distortion
    (0.5364 off); its discs' rigid misfit is 0.031 against 0.020, and the right map is kept: 0.0260."""
    source, target = faust_mesh("tr_reg_016"), faust_mesh("tr_reg_032")
    corr = match(source, target, dense=True)
    errors = geodesic_errors(GeodesicOracle(target, "fmm"), corr.dense.subset(faust_template("tr_reg_016")),
                             faust_template("tr_reg_032"))
    assert errors.mean() < 0.03
