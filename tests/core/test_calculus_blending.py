"""Eq. (8): blends give back their inputs at lambda 0 and 1, are linear in lambda, align rigidly first."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gmds_core import (
    GMDSError,
    SurfacePoints,
    TriMesh,
    blend_pair,
    checkerboard,
    insert_frames,
    write_texture,
)
from gmds_core.shapes import humanoid


@pytest.fixture(scope="module")
def poses():
    return humanoid(0.0, resolution=1), humanoid(1.0, resolution=1)


def identity_map(mesh):
    return SurfacePoints.from_vertices(mesh, np.arange(mesh.n_vertices))


def test_lambda_zero_and_one_give_back_the_inputs(poses):
    rest, bent = poses
    blend = blend_pair(rest, bent, identity_map(bent), align=False)
    assert np.array_equal(blend.vertices(0.0), rest.vertices)
    assert np.allclose(blend.vertices(1.0), bent.vertices, atol=1e-14)
    assert np.allclose(blend.vertices(0.25), 0.75 * rest.vertices + 0.25 * bent.vertices)
    # lambda > 1 exaggerates: the displacement grows linearly
    assert np.allclose(blend.vertices(2.0) - rest.vertices, 2 * (bent.vertices - rest.vertices))
    assert np.array_equal(blend.mesh(0.5).faces, rest.faces)


def test_a_rigid_motion_of_the_target_is_removed_before_blending(poses):
    rest, bent = poses
    r = Rotation.from_rotvec([0.3, 1.2, -0.4]).as_matrix()
    t = np.array([4.0, -1.0, 2.0])
    moved = TriMesh(bent.vertices @ r.T + t, bent.faces)
    blend = blend_pair(rest, moved, identity_map(moved))
    plain = blend_pair(rest, bent, identity_map(bent))
    for lam in (0.0, 0.5, 1.0, 1.5):
        assert np.allclose(blend.vertices(lam), plain.vertices(lam), atol=1e-9)
    # between two copies of one shape the alignment is exactly the inverse motion
    copy = blend_pair(rest, TriMesh(rest.vertices @ r.T + t, rest.faces), identity_map(rest))
    assert np.allclose(copy.alignment.rotation, r.T, atol=1e-12)
    assert np.allclose(copy.alignment.apply(rest.vertices @ r.T + t), rest.vertices, atol=1e-10)
    assert np.allclose(copy.vertices(1.0), rest.vertices, atol=1e-10)


def test_colours_and_images_blend_and_stay_in_range(poses, tmp_path):
    rest, bent = poses
    c0, c1 = np.zeros((rest.n_vertices, 3)), np.ones((bent.n_vertices, 3))
    blend = blend_pair(rest, bent, identity_map(bent), source_colors=c0, target_colors=c1)
    assert np.allclose(blend.colors(0.25), 0.25)
    assert np.allclose(blend.colors(3.0), 1.0)  # clipped
    uv = rest.vertices[:, :2] - rest.vertices[:, :2].min(axis=0)
    uv /= uv.max()
    write_texture(checkerboard(32, 4), tmp_path / "a.png")
    write_texture(np.full((32, 32, 3), 0.5), tmp_path / "b.png")
    a = TriMesh(rest.vertices, rest.faces, uv, rest.faces, str(tmp_path / "a.png"))
    b = TriMesh(bent.vertices, bent.faces, uv, bent.faces, str(tmp_path / "b.png"))
    textured = blend_pair(a, b, identity_map(b))
    board = checkerboard(32, 4)
    assert np.allclose(textured.image(0.0), board, atol=0.5 / 255)
    covered = np.any(textured.end_image != textured.start_image, axis=2)
    assert covered.any()
    assert np.allclose(textured.image(1.0)[covered], 0.5, atol=0.5 / 255)


def test_insert_frames_puts_k_frames_between_each_two(poses):
    rest, bent = poses
    frames = [rest, bent, rest]
    maps = [identity_map(bent), identity_map(rest)]
    out = insert_frames(frames, maps, 3)
    assert len(out) == 2 * 4 + 1
    assert out[0] is rest and out[4] is bent and out[8] is rest
    assert np.allclose(out[2].vertices, 0.5 * (rest.vertices + bent.vertices))
    assert np.allclose(out[5].vertices, 0.75 * bent.vertices + 0.25 * rest.vertices)
    with pytest.raises(GMDSError, match="maps"):
        insert_frames(frames, maps[:1], 2)
    with pytest.raises(GMDSError, match=">= 0"):
        insert_frames(frames, maps, -1)


def test_blend_rejects_bad_input(poses):
    rest, bent = poses
    with pytest.raises(GMDSError, match="finite"):
        blend_pair(rest, bent, identity_map(bent)).vertices(float("nan"))
    with pytest.raises(GMDSError, match="both meshes"):
        blend_pair(rest, bent, identity_map(bent), source_colors=np.zeros((rest.n_vertices, 3)))
