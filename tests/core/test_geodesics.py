"""Geodesic oracle against analytic distances on a plane, a sphere and a cylinder."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core.errors import GMDSError
from gmds_core.geodesics import GeodesicOracle, geodesic_matrix
from gmds_core.shapes import cylinder_geodesic, sphere_geodesic


def _relative_error(computed, exact):
    far = exact > 0.1 * exact.max()
    return float(np.mean(np.abs(computed[far] - exact[far]) / exact[far]))


@pytest.mark.parametrize(("method", "bound"), [("heat", 0.02), ("fmm", 0.02)])
def test_sphere_matches_great_circle(sphere, method, bound):
    oracle = GeodesicOracle(sphere, method)
    sources = np.arange(0, sphere.n_vertices, 211)
    exact = sphere_geodesic(sphere.vertices[sources], sphere.vertices)
    assert _relative_error(oracle.rows(sources), exact) < bound


@pytest.mark.parametrize(("method", "bound"), [("heat", 0.03), ("fmm", 0.03)])
def test_plane_matches_euclidean(plane, method, bound):
    oracle = GeodesicOracle(plane, method)
    sources = np.array([0, 820, 1599])
    exact = np.linalg.norm(plane.vertices[sources][:, None] - plane.vertices[None], axis=2)
    assert _relative_error(oracle.rows(sources), exact) < bound


@pytest.mark.parametrize(("method", "bound"), [("heat", 0.03), ("fmm", 0.03)])
def test_cylinder_matches_unrolled_distance(cylinder, method, bound):
    oracle = GeodesicOracle(cylinder, method)
    sources = np.array([5, 1000, 2000])
    exact = cylinder_geodesic(cylinder.vertices[sources], cylinder.vertices)
    assert _relative_error(oracle.rows(sources), exact) < bound


def test_rows_are_cached_and_grow(sphere):
    oracle = GeodesicOracle(sphere, "heat")
    first = oracle.rows(np.arange(100))
    assert oracle.rows_computed == 100
    again = oracle.rows(np.arange(50, 150))
    assert oracle.rows_computed == 150
    np.testing.assert_allclose(first[50:], again[:50])
    assert oracle.nbytes == 150 * sphere.n_vertices * 4


def test_pairwise_is_symmetric_with_zero_diagonal(sphere):
    d = GeodesicOracle(sphere, "fmm").pairwise(np.array([1, 50, 300, 900]))
    np.testing.assert_allclose(d, d.T)
    assert np.all(np.diag(d) == 0)


def test_distance_to_set_is_min_of_rows(sphere):
    oracle = GeodesicOracle(sphere, "heat")
    ids = np.array([3, 700, 1500])
    np.testing.assert_allclose(oracle.distance_to_set(ids), oracle.rows(ids).min(axis=0), atol=1e-6)


def test_full_matrix_for_small_meshes(sphere):
    from gmds_core.shapes import icosphere

    small = icosphere(2)
    d = geodesic_matrix(small, method="fmm")
    assert d.shape == (small.n_vertices, small.n_vertices)
    np.testing.assert_allclose(d, d.T)


def test_unknown_method_is_refused(sphere):
    with pytest.raises(GMDSError, match="unknown geodesic method"):
        GeodesicOracle(sphere, "dijkstra")


def test_fast_marching_rows_are_lipschitz(sphere):
    """Rows from neighbouring sources differ by at most their distance: smooth stress gradients."""
    oracle = GeodesicOracle(sphere, "fmm")
    edges, _ = sphere.edge_face_counts
    e = edges[::97]
    a, b = oracle.rows(e[:, 0]), oracle.rows(e[:, 1])
    length = np.linalg.norm(sphere.vertices[e[:, 0]] - sphere.vertices[e[:, 1]], axis=1)
    assert np.max(np.abs(a - b) / length[:, None]) < 1.0 + 1e-3
