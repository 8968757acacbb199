"""Geodesic oracle against analytic distances on a plane, a sphere and a cylinder."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core.errors import GMDSError
from gmds_core.geodesics.fast_marching import FastMarchingSolver
from gmds_core.geodesics.oracle import GeodesicOracle, geodesic_matrix
from gmds_core.shapes import cylinder_geodesic, sphere_geodesic


def _relative_error(computed, exact):
    far = exact > 0.1 * exact.max()
    return float(np.mean(np.abs(computed[far] - exact[far]) / exact[far]))


# measured: fmm 0.26 %, heat 0.91 %, pp3d 1.15 %
@pytest.mark.parametrize(("method", "bound"), [("fmm", 0.004), ("heat", 0.015), ("pp3d", 0.02)])
def test_sphere_matches_great_circle(sphere, method, bound):
    oracle = GeodesicOracle(sphere, method)
    sources = np.arange(0, sphere.n_vertices, 211)
    exact = sphere_geodesic(sphere.vertices[sources], sphere.vertices)
    assert _relative_error(oracle.rows(sources), exact) < bound


# measured: fmm 0.06 %, heat 1.55 %, pp3d 1.93 %
@pytest.mark.parametrize(("method", "bound"), [("fmm", 0.002), ("heat", 0.025), ("pp3d", 0.03)])
def test_plane_matches_euclidean(plane, method, bound):
    oracle = GeodesicOracle(plane, method)
    sources = np.array([0, 820, 1599])
    exact = np.linalg.norm(plane.vertices[sources][:, None] - plane.vertices[None], axis=2)
    assert _relative_error(oracle.rows(sources), exact) < bound


# measured: fmm 0.02 %, heat 1.57 %, pp3d 1.33 %
@pytest.mark.parametrize(("method", "bound"), [("fmm", 0.001), ("heat", 0.025), ("pp3d", 0.02)])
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


@pytest.mark.parametrize("method", ["heat", "fmm"])
def test_distance_to_set_is_min_of_rows(sphere, method):
    oracle = GeodesicOracle(sphere, method)
    ids = np.array([3, 700, 1500])
    np.testing.assert_allclose(oracle.distance_to_set(ids), oracle.rows(ids).min(axis=0), atol=1e-6)


def _plane_with_fin():
    """The square [0, 1] x [-1, 1] with a unit fin standing on its line y = 0: edges of 3 faces."""
    from gmds_core.mesh import TriMesh
    from gmds_core.shapes import plane_grid

    base = plane_grid(11, 21, width=1.0, height=2.0)
    base_xyz = base.vertices - [0.0, 1.0, 0.0]
    fin = plane_grid(11, 11)
    fin_xyz = fin.vertices[:, [0, 2, 1]]  # into the plane y = 0, z up
    ids = np.arange(fin.n_vertices) + base.n_vertices - 11
    ids[:11] = 10 * 11 + np.arange(11)  # the fin's foot is the base's middle row
    keep = np.arange(11, fin.n_vertices)
    vertices = np.vstack([base_xyz, fin_xyz[keep]])
    return TriMesh(vertices, np.vstack([base.faces, ids[fin.faces]]), name="fin")


def test_fast_marching_handles_non_manifold_edges():
    mesh = _plane_with_fin()
    assert np.any(mesh.edge_face_counts[1] == 3)
    oracle = GeodesicOracle(mesh, "fmm")
    tip = mesh.n_vertices - 6  # x = 0.5 at the top of the fin
    on_base = 15 * 11 + 5  # x = 0.5, y = 0.5
    np.testing.assert_allclose(mesh.vertices[[tip, on_base]], [[0.5, 0.0, 1.0], [0.5, 0.5, 0.0]], atol=1e-12)
    assert oracle.rows([tip])[0, on_base] == pytest.approx(1.5, rel=2e-3)


def test_potpourri3d_falls_back_to_heat_on_non_manifold_edges():
    from gmds_core.errors import MeshWarning

    with pytest.warns(MeshWarning, match="non-manifold"):
        oracle = GeodesicOracle(_plane_with_fin(), "pp3d")
    assert oracle.method == "heat"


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


def test_speculative_rows_fill_idle_threads_with_true_neighbour_rows(sphere, monkeypatch):
    oracle = GeodesicOracle(sphere, "fmm")
    monkeypatch.setattr(oracle, "_threads", 2)
    slot = oracle.slots(np.array([7]), speculate=True)
    cached = np.flatnonzero(oracle.cached(np.arange(sphere.n_vertices)))
    assert len(cached) == 2 and 7 in cached
    (neighbour,) = cached[cached != 7]
    assert sphere.vertex_adjacency[7, neighbour] > 0
    fresh = GeodesicOracle(sphere, "fmm")
    np.testing.assert_array_equal(oracle.store[slot[0]], fresh.rows([7])[0].astype(np.float32))
    np.testing.assert_array_equal(oracle.rows([neighbour]), fresh.rows([neighbour]))
    assert oracle.rows_computed == 2  # the neighbour's row was not computed again
    far = int(np.argmax(fresh.rows([7])[0]))
    oracle.slots(np.array([far]))
    assert oracle.rows_computed == 3  # no speculation unless asked


class _HeldRows:
    """Fast-marching rows that wait for ``release`` (module level, so the oracle still pickles)."""

    computing = release = None

    def __init__(self, mesh):
        self.solver = FastMarchingSolver(mesh)

    def __call__(self, batch):
        _HeldRows.computing.set()
        _HeldRows.release.wait(10)
        return self.solver.distances(batch)


def test_an_oracle_pickled_while_another_thread_adds_rows_is_whole(sphere):
    """A Dask worker may send the reference's oracle to a peer while a task adds rows to it:
    the copy waits for the batch being stored and holds every row it names."""
    import pickle
    import threading

    oracle = GeodesicOracle(sphere, "fmm")
    oracle.rows(np.arange(10))
    _HeldRows.computing, _HeldRows.release = threading.Event(), threading.Event()
    oracle._compute = _HeldRows(sphere)
    adder = threading.Thread(target=oracle.rows, args=(np.arange(10, 40),))
    adder.start()
    assert _HeldRows.computing.wait(10)
    copies = []
    pickler = threading.Thread(target=lambda: copies.append(pickle.dumps(oracle)))
    pickler.start()
    pickler.join(0.3)
    assert pickler.is_alive()  # waits for the batch being computed
    _HeldRows.release.set()
    adder.join(10)
    pickler.join(10)
    copy = pickle.loads(copies[0])
    assert copy._count == 40 and np.all(copy._slot[np.arange(40)] >= 0)
    np.testing.assert_array_equal(copy.rows(np.arange(40)), oracle.rows(np.arange(40)))
    assert copy.rows(np.arange(40, 45)).shape == (5, sphere.n_vertices)  # the copy grows on its own
