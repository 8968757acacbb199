"""Surface points, the walk across triangles and the interpolated point-to-point distance."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core.geodesics.interpolation import pair_distances, vertex_point_distances
from gmds_core.geodesics.oracle import GeodesicOracle
from gmds_core.shapes import sphere_geodesic
from gmds_core.surface_points import SurfacePoints
from gmds_core.surface_walk import feasible_directions, walk


def _random_points(mesh, n, rng):
    return SurfacePoints(rng.choice(mesh.n_faces, n, replace=False), rng.dirichlet([2, 2, 2], n))


def _tangent(mesh, points, rng, length):
    d = rng.normal(size=(len(points), 3))
    n = mesh.face_normals[points.faces]
    d -= np.sum(d * n, axis=1, keepdims=True) * n
    return length * d / np.linalg.norm(d, axis=1, keepdims=True)


def test_vertex_round_trip(sphere):
    ids = np.array([0, 17, 2000])
    p = SurfacePoints.from_vertices(sphere, ids)
    np.testing.assert_allclose(p.to_cartesian(sphere), sphere.vertices[ids])
    np.testing.assert_array_equal(p.nearest_vertices(sphere), ids)


def test_walk_on_plane_is_straight(plane, rng):
    start = SurfacePoints.from_vertices(plane, np.array([820]))
    end, transported = walk(plane, start, np.array([[0.3, 0.1, 0.0]]))
    np.testing.assert_allclose(end.to_cartesian(plane) - start.to_cartesian(plane), [[0.3, 0.1, 0.0]], atol=1e-9)
    np.testing.assert_allclose(transported, [[0.3, 0.1, 0.0]], atol=1e-9)


def test_walk_on_sphere_follows_great_circles(sphere, rng):
    start = _random_points(sphere, 30, rng)
    end, _ = walk(sphere, start, _tangent(sphere, start, rng, 0.8))
    travelled = np.diag(sphere_geodesic(start.to_cartesian(sphere), end.to_cartesian(sphere)))
    np.testing.assert_allclose(travelled, 0.8, rtol=0.01)


def test_walk_stays_on_surface_at_boundary(plane, rng):
    start = _random_points(plane, 50, rng)
    end, _ = walk(plane, start, _tangent(plane, start, rng, 5.0))  # far beyond the 1 x 1 square
    xyz = end.to_cartesian(plane)
    assert np.all(xyz[:, :2] >= -1e-9) and np.all(xyz[:, :2] <= 1 + 1e-9)
    assert np.all(end.bary >= 0) and np.allclose(end.bary.sum(axis=1), 1)


def test_interpolation_reproduces_vertex_rows(sphere):
    oracle = GeodesicOracle(sphere, "fmm")
    ids = np.array([5, 400, 1300, 2500])
    pts = SurfacePoints.from_vertices(sphere, ids)
    d = pair_distances(oracle, pts).distances
    np.testing.assert_allclose(d, oracle.pairwise(ids), atol=1e-4)  # squares are symmetrized
    np.testing.assert_allclose(vertex_point_distances(oracle, pts), oracle.rows(ids), atol=1e-5)


def _bilinear(oracle, points):
    """TOSCA's older scheme, d ~ sum_ik u_i w_k D_ik, kept here as the reference to beat."""
    corners = oracle.mesh.faces[points.faces].ravel()
    d = oracle.pairwise(corners).reshape(len(points), 3, len(points), 3)
    return np.einsum("ia,iajb,jb->ij", points.bary, d, points.bary)


def test_quadratic_interpolation_beats_bilinear_on_plane_and_holds_on_sphere(sphere, plane, rng):
    # exact in the plane up to the vertex distances' error; on the sphere the vertex error dominates
    for mesh, exact_fn in ((plane, None), (sphere, sphere_geodesic)):
        oracle = GeodesicOracle(mesh, "fmm")
        pts = _random_points(mesh, 40, rng)
        xyz = pts.to_cartesian(mesh)
        exact = exact_fn(xyz, xyz) if exact_fn else np.linalg.norm(xyz[:, None] - xyz[None], axis=2)
        off = ~np.eye(len(pts), dtype=bool)
        quad = np.abs(pair_distances(oracle, pts).distances - exact)[off].mean()
        bilin = np.abs(_bilinear(oracle, pts) - exact)[off].mean()
        assert quad / exact[off].mean() < 0.01
        if exact_fn is None:
            assert quad < 0.7 * bilin
        else:
            assert quad < 1.15 * bilin


def test_interpolated_gradient_matches_finite_differences(sphere, rng):
    oracle = GeodesicOracle(sphere, "fmm")
    pts = _random_points(sphere, 12, rng)
    pairs = pair_distances(oracle, pts)
    weights = rng.normal(size=(12, 12))
    weights = weights + weights.T
    np.fill_diagonal(weights, 0)
    grad = pairs.gradient_a(sphere, pts, weights)
    direction = _tangent(sphere, pts, rng, 1.0)
    h = 1e-6

    def f(p):
        return 0.5 * np.sum(weights * pair_distances(oracle, p).distances)

    fd = (f(walk(sphere, pts, h * direction)[0]) - f(walk(sphere, pts, -h * direction)[0])) / (2 * h)
    assert fd == pytest.approx(np.sum(grad * direction), rel=1e-4)


def test_directions_off_a_boundary_edge_are_made_to_slide_along_it(plane):
    # a point in the middle of a boundary edge on y = 0 of the unit square
    nbr_face, _ = plane.face_adjacency
    face, k = next((f, k) for f in range(plane.n_faces) for k in range(3)
                   if nbr_face[f, k] < 0 and np.allclose(plane.vertices[np.delete(plane.faces[f], k), 1], 0.0))
    bary = np.full(3, 0.5)
    bary[k] = 0.0
    point = SurfacePoints(np.array([face]), bary[None, :])
    outward_and_along = np.array([[0.3, -1.0, 0.0]])
    inward = np.array([[0.3, 1.0, 0.0]])
    np.testing.assert_allclose(feasible_directions(plane, point, outward_and_along), [[0.3, 0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(feasible_directions(plane, point, inward), inward)
    moved, _ = walk(plane, point, feasible_directions(plane, point, outward_and_along))
    assert moved.to_cartesian(plane)[0, 1] == pytest.approx(0.0, abs=1e-12)
