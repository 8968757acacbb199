"""Analytic meshes, their distance helpers, the demo figure and the demo pair files."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from gmds_core.mesh import TriMesh
from gmds_core.shapes import (
    cylinder_geodesic,
    humanoid,
    icosphere,
    open_cylinder,
    plane_grid,
    sphere_geodesic,
    torus,
)
from gmds_core.shapes.demo_pair import ensure_demo_pair, write_demo_pair


def signed_volume(mesh: TriMesh) -> float:
    v, f = mesh.vertices, mesh.faces
    return float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0)


def consistently_oriented(mesh: TriMesh) -> bool:
    """Every directed edge is used once: neighbouring faces agree on orientation."""
    f = mesh.faces
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    return len(np.unique(directed, axis=0)) == len(directed)


def min_angle_degrees(mesh: TriMesh) -> float:
    c = mesh.corners
    u = c[:, [1, 2, 0]] - c
    w = c[:, [2, 0, 1]] - c
    cos = np.einsum("fij,fij->fi", u, w) / (np.linalg.norm(u, axis=2) * np.linalg.norm(w, axis=2))
    return float(np.degrees(np.arccos(np.clip(cos, -1, 1))).min())


@pytest.fixture(scope="module")
def poses() -> tuple[TriMesh, TriMesh]:
    return humanoid(pose=0.0), humanoid(pose=1.0)


# ----------------------------------------------------------------- plane
def test_plane_grid_counts_and_orientation():
    m = plane_grid(5, 4, width=2.0, height=3.0)
    assert m.n_vertices == 20
    assert m.n_faces == 2 * 4 * 3
    assert np.all(m.vertices[:, 2] == 0.0)
    assert np.allclose(m.face_normals, [0.0, 0.0, 1.0])
    assert m.area == pytest.approx(6.0)
    assert m.n_boundary_loops == 1
    assert m.euler_characteristic == 1


def test_plane_grid_uses_both_diagonals():
    m = plane_grid(4, 4)
    # a face's longest edge is its cell diagonal; both directions must occur
    c = m.corners
    longest = np.argmax(m.edge_lengths_sq, axis=1)
    a = c[np.arange(m.n_faces), (longest + 1) % 3]
    b = c[np.arange(m.n_faces), (longest + 2) % 3]
    slope = np.sign((b[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))
    assert set(slope.tolist()) == {-1.0, 1.0}


def test_plane_grid_jitter_moves_only_interior_and_is_reproducible():
    flat = plane_grid(6, 5)
    j1 = plane_grid(6, 5, jitter=0.3, rng=np.random.default_rng(7))
    j2 = plane_grid(6, 5, jitter=0.3, rng=np.random.default_rng(7))
    assert np.array_equal(j1.vertices, j2.vertices)
    default_a, default_b = plane_grid(6, 5, jitter=0.3), plane_grid(6, 5, jitter=0.3)
    assert np.array_equal(default_a.vertices, default_b.vertices)
    moved = np.any(j1.vertices != flat.vertices, axis=1)
    interior = np.setdiff1d(np.arange(30), flat.boundary_vertices)
    assert np.array_equal(np.flatnonzero(moved), interior)
    assert np.all(j1.vertices[:, 2] == 0.0)
    assert np.allclose(j1.face_normals, [0.0, 0.0, 1.0])  # nothing folded
    assert j1.area == pytest.approx(1.0)


# ---------------------------------------------------------------- sphere
@pytest.mark.parametrize(("subdivisions", "count"), [(0, 12), (3, 642), (4, 2562)])
def test_icosphere_counts_and_radius(subdivisions, count):
    m = icosphere(subdivisions, radius=2.5)
    assert m.n_vertices == count
    assert m.n_faces == 20 * 4**subdivisions
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 2.5)
    assert m.n_boundary_loops == 0
    assert m.euler_characteristic == 2
    assert consistently_oriented(m)
    assert signed_volume(m) > 0


def test_icosphere_5_has_10242_vertices():
    assert icosphere(5).n_vertices == 10242


def test_sphere_geodesic_hand_cases():
    a = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 3.0]])
    b = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [-1.0, 0.0, 0.0]])
    d = sphere_geodesic(a, b, radius=2.0)
    assert d.shape == (2, 3)
    assert np.allclose(d, [[0.0, np.pi, 2 * np.pi], [np.pi, np.pi, np.pi]])
    # one point against one point, a small angle
    small = sphere_geodesic([1.0, 0.0, 0.0], [np.cos(1e-6), np.sin(1e-6), 0.0])
    assert small.shape == (1, 1)
    assert small[0, 0] == pytest.approx(1e-6, rel=1e-6)


def test_sphere_geodesic_is_longer_than_mesh_edges():
    m = icosphere(2)
    edges, _ = m.edge_face_counts
    chord = np.linalg.norm(m.vertices[edges[:, 0]] - m.vertices[edges[:, 1]], axis=1)
    arc = np.array([sphere_geodesic(m.vertices[i], m.vertices[j])[0, 0] for i, j in edges[:20]])
    assert np.all(arc >= chord[:20]) and np.allclose(arc, chord[:20], rtol=0.01)


# -------------------------------------------------------------- cylinder
def test_open_cylinder_topology_and_shape():
    m = open_cylinder(24, 10, radius=0.5, height=3.0)
    assert m.n_vertices == 240
    assert m.n_faces == 2 * 24 * 9
    assert m.n_boundary_loops == 2
    assert m.euler_characteristic == 0
    assert m.components[0] == 1
    assert np.allclose(np.linalg.norm(m.vertices[:, :2], axis=1), 0.5)
    assert m.vertices[:, 2].min() == pytest.approx(-1.5)
    assert m.vertices[:, 2].max() == pytest.approx(1.5)
    assert consistently_oriented(m)
    radial = m.corners.mean(axis=1) * [1.0, 1.0, 0.0]
    assert np.all(np.einsum("ij,ij->i", m.face_normals, radial) > 0)  # outward

    # rings turned by half a step: with matching spacing the triangles are near-equilateral
    assert min_angle_degrees(open_cylinder(24, 10, radius=1.0, height=2.0)) > 55


def test_cylinder_geodesic_hand_cases():
    r = 2.0
    a = np.array([[r, 0.0, 0.0]])
    b = np.array(
        [
            [r, 0.0, 0.0],  # same point
            [-r, 0.0, 0.0],  # half way round
            [0.0, r, 1.5],  # quarter turn and up
            [r * np.cos(0.3), -r * np.sin(0.3), 0.0],  # small angle the other way
        ]
    )
    d = cylinder_geodesic(a, b, radius=r)
    assert d.shape == (1, 4)
    assert np.allclose(d[0], [0.0, np.pi * r, np.hypot(np.pi * r / 2, 1.5), 0.3 * r])
    # wrapped angle: 350 degrees apart is 10 degrees
    p = [[np.cos(np.radians(5)), np.sin(np.radians(5)), 0.0]]
    q = [[np.cos(np.radians(355)), np.sin(np.radians(355)), 0.0]]
    assert cylinder_geodesic(p, q, radius=1.0)[0, 0] == pytest.approx(np.radians(10))


# ----------------------------------------------------------------- torus
def test_torus_topology():
    m = torus(32, 12, R=1.0, r=0.3)
    assert m.n_vertices == 32 * 12
    assert m.n_faces == 2 * 32 * 12
    assert m.euler_characteristic == 0
    assert m.n_boundary_loops == 0
    assert m.components[0] == 1
    assert consistently_oriented(m)
    fine = torus(96, 36, R=1.0, r=0.3)
    assert signed_volume(fine) == pytest.approx(2 * np.pi**2 * 1.0 * 0.3**2, rel=0.01)


# -------------------------------------------------------------- humanoid
def test_humanoid_is_a_closed_genus_zero_surface(poses):
    for m in poses:
        assert 3000 <= m.n_vertices <= 6000
        assert m.components[0] == 1
        assert m.n_boundary_loops == 0
        assert m.euler_characteristic == 2
        _, counts = m.edge_face_counts
        assert np.all(counts == 2)  # manifold
        assert m.face_areas.min() > 1e-3 * m.face_areas.mean()  # no degenerate triangle
        assert consistently_oriented(m)
        assert signed_volume(m) > 0  # normals point outward


def test_humanoid_poses_share_connectivity_and_differ_in_vertices(poses):
    rest, bent = poses
    assert np.array_equal(rest.faces, bent.faces)
    assert rest.n_vertices == bent.n_vertices
    assert not np.allclose(rest.vertices, bent.vertices)
    diag = np.linalg.norm(rest.vertices.max(axis=0) - rest.vertices.min(axis=0))
    assert np.linalg.norm(bent.vertices - rest.vertices, axis=1).max() > 0.1 * diag
    # deterministic
    assert np.array_equal(humanoid(pose=1.0).vertices, bent.vertices)


def test_humanoid_bending_is_nearly_isometric(poses):
    rest, bent = poses
    before = np.sqrt(rest.edge_lengths_sq)
    after = np.sqrt(bent.edge_lengths_sq)
    change = np.abs(after - before) / before
    assert change.mean() < 0.1
    assert change.max() < 1.0  # no edge collapses or doubles
    assert bent.area == pytest.approx(rest.area, rel=0.05)
    # the bend does not fold the surface: neighbouring normals stay close
    neighbour, _ = bent.face_adjacency
    n = bent.face_normals
    assert np.einsum("ij,ij->i", np.repeat(n, 3, axis=0), n[neighbour.ravel()]).min() > 0.5


def test_humanoid_looks_like_a_figure(poses):
    rest, _ = poses
    lo, hi = rest.vertices.min(axis=0), rest.vertices.max(axis=0)
    span, height, depth = hi - lo
    assert 1.7 < height < 2.0  # y up
    assert 1.3 < span < height  # arms stretched out sideways
    assert depth < 0.5 * span
    assert lo[1] == pytest.approx(0.0, abs=0.02)  # standing on y = 0


def test_humanoid_has_no_mirror_symmetry(poses):
    rest, _ = poses
    tree = cKDTree(rest.vertices)
    for axis in (0, 2):  # left/right and front/back
        mirrored = rest.vertices.copy()
        mirrored[:, axis] *= -1
        gap, _ = tree.query(mirrored)
        assert gap.max() > 0.02


def test_humanoid_intermediate_pose_and_resolution():
    half = humanoid(pose=0.5, resolution=2)
    assert half.n_vertices == 1378
    assert half.euler_characteristic == 2
    assert half.face_areas.min() > 0
    with pytest.raises(ValueError):
        humanoid(pose=1.5)


# ------------------------------------------------------------- demo pair
def test_demo_pair_round_trips_through_trimesh(tmp_path, poses):
    folder = tmp_path / "new" / "assets"
    source, target = write_demo_pair(folder)
    assert (source.name, target.name) == ("demo_source.obj", "demo_target.obj")
    assert sorted(p.name for p in folder.iterdir()) == ["demo_source.obj", "demo_target.obj"]
    for path, expected in zip((source, target), poses):
        loaded = trimesh.load(path, process=False, maintain_order=True)
        assert len(loaded.vertices) == expected.n_vertices
        assert np.array_equal(np.asarray(loaded.faces), expected.faces)
        assert np.allclose(loaded.vertices, expected.vertices, atol=1e-6)


def test_ensure_demo_pair_writes_only_when_missing(tmp_path):
    source, target = ensure_demo_pair(tmp_path)
    assert source.is_file() and target.is_file()
    source.write_text("kept\n")
    assert ensure_demo_pair(tmp_path) == (source, target)
    assert source.read_text() == "kept\n"
    target.unlink()
    ensure_demo_pair(tmp_path)
    assert target.is_file() and source.read_text() != "kept\n"
