"""Wave kernel signatures and the check of coarse hypotheses (gmds_core/descriptors.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core.geodesics.oracle import GeodesicOracle
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.mesh import TriMesh, vertex_normals
from gmds_core.shapes import humanoid, icosphere
from gmds_core.solver.decimated import decimated_copy
from gmds_core.solver.signature_check import SignatureCheck
from gmds_core.spectral.signatures import SIGNATURE_MODES, signature_modes, wave_kernel_signature
from gmds_core.surface_points import SurfacePoints

from ..conftest import faust_mesh, needs_data


@pytest.fixture(scope="module")
def poses():
    return humanoid(0.0, resolution=2), humanoid(0.6, resolution=2)


def test_signatures_do_not_change_with_the_size_of_the_mesh(poses):
    mesh = poses[0]
    scaled = TriMesh(mesh.vertices * 250.0, mesh.faces)
    assert np.allclose(wave_kernel_signature(mesh, 40), wave_kernel_signature(scaled, 40), atol=1e-6)


@needs_data
def test_a_coarser_copy_of_a_scan_keeps_its_signatures_with_the_modes_it_resolves():
    """A faust_r scan against its own copy at 2,000 of its 5,000 vertices, through the nearest vertex."""
    scan = faust_mesh("tr_reg_002")
    copy = decimated_copy(scan, 2000).coarse
    tree = cKDTree(scan.vertices)
    right = tree.query(copy.vertices)[1]
    middle = scan.vertices.mean(axis=0)
    turned = tree.query((copy.vertices - middle) * np.array([-1.0, 1.0, -1.0]) + middle)[1]  # front onto back
    modes = signature_modes(copy, scan)
    assert signature_modes(scan, scan) == SIGNATURE_MODES and modes < SIGNATURE_MODES / 2

    def gap(modes, image):
        difference = wave_kernel_signature(copy, modes) - wave_kernel_signature(scan, modes)[image]
        return np.average(np.sum(difference**2, axis=1), weights=copy.vertex_areas)

    # with every mode of the finer scan the copy looks unlike itself (measured 0.18, the turned body 1.7)
    assert gap(modes, right) < 0.5 * gap(SIGNATURE_MODES, right)
    assert gap(modes, right) < 0.05 * gap(modes, turned)


def test_vertex_normals_point_outwards_on_a_sphere():
    sphere = icosphere(3)
    normals = vertex_normals(sphere, outward=True)
    radial = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    assert np.all(np.einsum("nx,nx->n", normals, radial) > 0.99)


def _maps(source, target):
    """The true map of 20 samples, its left/right mirror and its turn about the vertical axis."""
    oracle = GeodesicOracle(source, "fmm")
    samples = farthest_point_sampling(oracle, 20, rng=np.random.default_rng(0))
    tree = cKDTree(target.vertices)
    mirror = tree.query(target.vertices * np.array([-1.0, 1.0, 1.0]))[1]  # x -> -x
    turned = tree.query(target.vertices * np.array([-1.0, 1.0, -1.0]))[1]  # front onto back as well
    maps = {name: SurfacePoints.from_vertices(target, ids[samples])
            for name, ids in (("right", np.arange(target.n_vertices)), ("mirror", mirror), ("turned", turned))}
    return oracle.rows(samples), maps


def test_the_check_sees_a_mirror_image_and_a_turned_body(poses):
    """The rest pose onto itself: the figure is nearly symmetric left/right and front/back."""
    source = target = poses[0]
    rows, maps = _maps(source, target)
    check = SignatureCheck(source, target, np.random.default_rng(1).choice(source.n_vertices, 600, replace=False))
    oracle = GeodesicOracle(target, "fmm")
    scores = {name: check.gap(rows * np.sqrt(target.area / source.area), oracle, points)
              for name, points in maps.items()}
    (right_gap, right_turn), (_, mirror_turn), (turned_gap, turned_turn) = (
        scores[k] for k in ("right", "mirror", "turned"))
    assert right_turn > 0.5 and mirror_turn < -0.3
    assert turned_turn > 0.1  # a turn keeps the orientation (less sharply: the figure is not quite symmetric) ...
    assert right_gap < 0.9 * turned_gap  # ... but not the local shape (the nose goes to the back)
