"""Painting many meshes from one reference: the generator, its cancel point, and the inverted map."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import (
    GMDSError,
    GMDSOptions,
    SurfacePoints,
    TriMesh,
    frames_in_folder,
    invert_dense_map,
    iter_texture_propagation,
    projection_uv,
    propagate_texture,
    write_mesh,
)
from gmds_core.map_inversion import closest_points_on_triangles
from gmds_core.shapes import humanoid, plane_grid

SMALL = GMDSOptions(n_samples=30, levels=2, hypotheses=2)


@pytest.fixture(scope="module")
def reference():
    mesh = humanoid(0.0, resolution=1)
    uv, face_uv = projection_uv(mesh, "cylindrical")
    return TriMesh(mesh.vertices, mesh.faces, uv, face_uv, None, "reference")


def test_closest_points_on_triangles():
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]] * 3, dtype=float)
    pts = np.array([[0.25, 0.25, 2.0], [2.0, -1.0, 0.0], [-1.0, -1.0, 0.0]])
    bary, d2 = closest_points_on_triangles(pts, tri)
    assert np.allclose(bary, [[0.5, 0.25, 0.25], [0, 1, 0], [1, 0, 0]])
    assert np.allclose(d2, [4.0, 2.0, 2.0])
    collapsed = np.zeros((1, 3, 3))
    bary, d2 = closest_points_on_triangles(np.array([[0.0, 0.0, 1.0]]), collapsed)
    assert np.isclose(d2[0], 1.0) and np.isclose(bary.sum(), 1.0)


def test_inverted_map_sends_each_target_vertex_to_the_same_place():
    # a fine jittered square mapped exactly onto a coarse one: the inverse of a coarse
    # vertex must be the fine surface point at the same position
    fine = plane_grid(9, 9, jitter=0.3, rng=np.random.default_rng(2))
    coarse = plane_grid(4, 4)
    tri = coarse.corners
    faces, barys = [], []
    for p in fine.vertices:
        bary, d2 = closest_points_on_triangles(np.repeat(p[None], coarse.n_faces, 0), tri)
        f = int(np.argmin(d2))
        faces.append(f)
        barys.append(bary[f])
    dense = SurfacePoints(np.array(faces), np.array(barys))
    back = invert_dense_map(fine, coarse, dense)
    assert len(back) == coarse.n_vertices
    assert np.allclose(back.to_cartesian(fine), coarse.vertices, atol=1e-9)


def test_poses_are_painted_frame_by_frame_and_the_generator_can_be_cancelled(reference):
    frames = [humanoid(0.0, resolution=1), humanoid(1.0, resolution=1)]
    steps = iter_texture_propagation(reference, frames, SMALL)
    first = next(steps)
    assert first.frame == 0 and first.n_frames == 2 and first.done is None
    steps.close()  # cancel: nothing more runs, nothing is raised
    with pytest.raises(StopIteration):
        next(steps)

    seen, done = [], []
    steps = iter_texture_propagation(reference, frames, SMALL)
    while True:
        try:
            report = next(steps)
        except StopIteration as finished:
            painted = finished.value
            break
        seen.append(report.frame)
        if report.done is not None:
            done.append(report.done.index)
    assert done == [0, 1] and seen == sorted(seen)
    rest = painted[0]
    assert np.array_equal(rest.mesh.vertices, frames[0].vertices)
    assert np.array_equal(rest.mesh.faces, frames[0].faces)
    # the rest pose is the reference itself: most vertices land on themselves and keep their UVs
    hit = rest.frame_to_reference.nearest_vertices(reference) == np.arange(reference.n_vertices)
    assert hit.mean() > 0.8
    carried = rest.mesh.uv[rest.mesh.face_uv]
    same_face = hit[reference.faces].all(axis=1)
    assert np.allclose(carried[same_face], reference.uv[reference.face_uv][same_face])


def test_with_a_mask_the_reference_is_the_source_and_colours_come_back_through_the_inverse(reference):
    frame = humanoid(0.5, resolution=1)
    mask = np.zeros(reference.n_vertices, dtype=bool)
    mask[reference.vertices[:, 1] > 1.6] = True  # leave the head out
    colors = reference.vertices.copy()
    (painted,) = propagate_texture(reference, [frame], SMALL, reference_mask=mask, reference_colors=colors)
    assert painted.correspondence.dense is not None
    assert len(painted.correspondence.source_vertices) == SMALL.n_samples
    assert painted.colors.shape == (frame.n_vertices, 3)
    # colours are reference positions: away from the bent limbs they stay close to the frame's own
    still = np.abs(frame.vertices - reference.vertices).max(axis=1) < 1e-9
    err = np.linalg.norm(painted.colors[still] - frame.vertices[still], axis=1)
    assert np.median(err) < 0.1


def test_frames_in_folder_natural_order_and_errors(tmp_path, reference):
    for name in ("f10.obj", "f2.obj", "f1.off", "notes.txt"):
        path = tmp_path / name
        if name.endswith(".txt"):
            path.write_text("x")
        else:
            write_mesh(reference, path)
    assert [p.name for p in frames_in_folder(tmp_path)] == ["f1.off", "f2.obj", "f10.obj"]
    assert [p.name for p in frames_in_folder(tmp_path, exclude=[tmp_path / "f2.obj"])] == ["f1.off", "f10.obj"]
    with pytest.raises(GMDSError, match="no such folder"):
        frames_in_folder(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(GMDSError, match="no mesh files"):
        frames_in_folder(tmp_path / "empty")
    bare = TriMesh(reference.vertices, reference.faces)
    with pytest.raises(GMDSError, match="neither texture coordinates nor colours"):
        next(iter_texture_propagation(bare, [reference]))
