"""Ensembles: the average of one shape is that shape, caricature and PCA against analytic answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gmds_core import GMDSError, SurfacePoints, build_ensemble, corresponding_positions
from gmds_core.shapes import humanoid


@pytest.fixture(scope="module")
def figure():
    return humanoid(0.0, resolution=1)


def test_average_of_one_shape_is_that_shape(figure):
    ensemble = build_ensemble(figure, [figure.vertices])
    assert np.allclose(ensemble.average(), figure.vertices, atol=1e-12)
    assert np.array_equal(ensemble.average_mesh().faces, figure.faces)


def test_rigidly_moved_copies_average_to_the_shape(figure):
    copies = [figure.vertices @ Rotation.from_rotvec(v).as_matrix().T + t
              for v, t in (([0.2, 0.0, 0.0], [1, 0, 0]), ([0.0, -0.5, 0.3], [0, 2, 0]), ([0, 0, 0], [0, 0, 0]))]
    ensemble = build_ensemble(figure, copies)
    assert np.allclose(ensemble.average(), figure.vertices, atol=1e-9)
    assert np.allclose(ensemble.pca().std, 0.0, atol=1e-9)


def test_average_caricature_and_pca_of_a_one_parameter_family(figure):
    # shapes x + a_i * d for a fixed displacement d with no rigid-motion part
    w = figure.vertex_areas
    x = figure.vertices - w @ figure.vertices / w.sum()
    d = np.zeros_like(x)
    d[:, 1] = np.sin(3 * x[:, 0]) * 0.02
    d -= w @ d / w.sum()
    # remove the infinitesimal rotation in d (area-weighted least squares): what is left
    # is a pure deformation that no rigid alignment can undo, so x + a d stays put
    cross = np.stack([np.cross(np.eye(3)[k], x) for k in range(3)], axis=2)  # (M, 3, 3): e_k x x
    a_mat = np.einsum("m,mik,mil->kl", w, cross, cross)
    omega = np.linalg.solve(a_mat, np.einsum("m,mik,mi->k", w, cross, d))
    d -= cross @ omega
    amounts = np.array([-1.0, 0.0, 1.0, 2.0])
    shapes = [figure.vertices + a * d for a in amounts]
    ensemble = build_ensemble(figure, shapes, iterations=10)
    mean_shape = figure.vertices + amounts.mean() * d
    assert np.allclose(ensemble.average(), mean_shape, atol=2e-4)
    avg = ensemble.average()
    q = shapes[3]
    assert np.allclose(ensemble.caricature(q, 0.0), avg)
    assert np.allclose(ensemble.caricature(q, 1.0), q, atol=2e-4)
    assert np.allclose(ensemble.caricature(q, 2.0) - avg, 2 * (q - avg), atol=4e-4)
    basis = ensemble.pca(2)
    direction = (d / np.linalg.norm(d)).reshape(-1)
    assert abs(basis.components[0].reshape(-1) @ direction) > 0.999
    assert basis.explained[0] > 0.999
    assert np.isclose(basis.std[0], np.linalg.norm(d) * amounts.std(ddof=1), rtol=1e-2)
    c = basis.coefficients(q)
    assert np.allclose(basis.synthesize(c[:1]), q, atol=5e-4)


def test_positions_through_a_dense_map(figure):
    dense = SurfacePoints.from_vertices(figure, np.arange(figure.n_vertices))
    assert np.allclose(corresponding_positions(figure, figure, dense), figure.vertices)


def test_bad_ensembles_are_named(figure):
    with pytest.raises(GMDSError, match="at least one shape"):
        build_ensemble(figure, [])
    with pytest.raises(GMDSError, match="dense=True"):
        build_ensemble(figure, [figure.vertices[:10]])
    with pytest.raises(GMDSError, match="components"):
        build_ensemble(figure, [figure.vertices]).pca(3)
