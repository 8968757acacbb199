"""Texture transfer: values and UVs carried through a map, generated textures, image sampling, OBJ export."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import (
    GMDSError,
    SurfacePoints,
    TriMesh,
    carry_uv,
    carry_values,
    checkerboard,
    coordinate_colors,
    numbered_grid,
    projection_uv,
    read_mesh,
    read_texture,
    resample_texture,
    sample_texture,
    transfer_colors,
    transfer_texture,
    write_textured_obj,
)
from gmds_core.io.texture_images import bake_texture
from gmds_core.shapes import humanoid, plane_grid


@pytest.fixture(scope="module")
def figure():
    mesh = humanoid(0.0, resolution=2)
    uv, face_uv = projection_uv(mesh, "cylindrical")
    return TriMesh(mesh.vertices, mesh.faces, uv, face_uv, None, "figure")


@pytest.fixture(scope="module")
def flat():
    """A jittered unit square whose UVs are its x, y coordinates."""
    mesh = plane_grid(12, 12, jitter=0.2, rng=np.random.default_rng(3))
    return TriMesh(mesh.vertices, mesh.faces, mesh.vertices[:, :2], mesh.faces, None, "flat")


def test_carried_values_are_barycentric_interpolation(flat, rng):
    faces = rng.integers(0, flat.n_faces, 50)
    bary = rng.dirichlet(np.ones(3), 50)
    points = SurfacePoints(faces, bary)
    xyz = carry_values(flat, points, flat.vertices)
    assert np.allclose(xyz, points.to_cartesian(flat))
    # UVs equal to x, y: the carried UV of any point is its position
    assert np.allclose(carry_uv(flat, points), xyz[:, :2])


def test_identity_map_carries_uvs_and_colours_unchanged(flat):
    dense = SurfacePoints.from_vertices(flat, np.arange(flat.n_vertices))
    painted = transfer_texture(flat, flat, dense)
    assert np.allclose(painted.uv[painted.face_uv], flat.uv[flat.face_uv])
    colors = coordinate_colors(flat)
    assert np.allclose(transfer_colors(flat, flat, dense, colors), colors)


def test_seam_corners_are_read_in_one_chart(figure):
    # every vertex mapped onto itself through an arbitrary incident triangle: at the
    # cylindrical cut that triangle may lie in the other chart, yet each source triangle
    # must get back its own compact UVs, not ones spanning the whole image
    assert len(np.unique(figure.face_uv)) > figure.n_vertices  # the projection has a seam
    dense = SurfacePoints.from_vertices(figure, np.arange(figure.n_vertices))
    naive = carry_uv(figure, dense)[figure.faces]  # one UV per vertex, whatever its chart
    assert not np.allclose(naive, figure.uv[figure.face_uv])
    painted = transfer_texture(figure, figure, dense)
    assert np.allclose(painted.uv[painted.face_uv], figure.uv[figure.face_uv])


def test_cylindrical_projection_has_no_triangle_across_the_image(figure):
    spans = np.ptp(figure.uv[figure.face_uv][:, :, 0], axis=1)
    assert spans.max() <= 2 / 3  # cut open at the largest gap: at most two thirds of a turn
    assert np.percentile(spans, 99) < 0.2  # only the few triangles around the axis are wide
    assert figure.uv[:, 1].min() == 0.0 and figure.uv[:, 1].max() == 1.0


def test_planar_projection_fits_the_unit_square(figure):
    uv, face_uv = projection_uv(figure, "planar")
    assert uv.min() >= 0.0 and uv.max() <= 1.0
    assert np.array_equal(face_uv, figure.faces)


def test_map_of_the_wrong_size_is_refused(figure, flat):
    dense = SurfacePoints.from_vertices(flat, np.arange(10))
    with pytest.raises(GMDSError, match="computed for another source"):
        transfer_texture(flat, flat, dense)
    with pytest.raises(GMDSError, match="dense=True"):
        transfer_texture(flat, flat, None)
    bare = TriMesh(flat.vertices, flat.faces)
    with pytest.raises(GMDSError, match="no texture coordinates"):
        transfer_texture(flat, bare, SurfacePoints.from_vertices(bare, np.arange(bare.n_vertices)))


def test_generated_images():
    board = checkerboard(64, cells=4)
    assert board.shape == (64, 64, 3)
    assert np.array_equal(board[0, 0], board[16, 16]) and not np.array_equal(board[0, 0], board[0, 16])
    grid = numbered_grid(200, cells=5)
    assert grid.shape == (200, 200, 3) and 0.0 <= grid.min() and grid.max() <= 1.0
    # digits are drawn: a cell holds more than its background colour and its outline
    cell = grid[45:75, 45:75].reshape(-1, 3)
    assert len(np.unique(cell, axis=0)) > 3
    with pytest.raises(GMDSError):
        numbered_grid(20, cells=10)


def test_sample_texture_is_bilinear():
    image = np.zeros((2, 2, 3))
    image[0, 0] = 1.0  # top-left texel: u in [0, 0.5], v in [0.5, 1]
    centres = np.array([[0.25, 0.75], [0.75, 0.75], [0.25, 0.25]])
    assert np.allclose(sample_texture(image, centres)[:, 0], [1.0, 0.0, 0.0])
    assert np.isclose(sample_texture(image, np.array([[0.5, 0.75]]))[0, 0], 0.5)


def test_bake_then_resample_reproduces_the_image(flat):
    uv_image, covered = bake_texture(flat, flat.uv[flat.face_uv], size=32)
    assert covered.all()
    x = (np.arange(32) + 0.5) / 32
    assert np.allclose(uv_image[:, :, 0], x[None, :])
    assert np.allclose(uv_image[:, :, 1], x[::-1, None])
    image = numbered_grid(32 * 8, cells=4)[::8, ::8]
    again, _ = resample_texture(flat, flat, image, size=32)
    assert np.allclose(again, image, atol=1e-9)


def test_textured_obj_reloads_with_the_same_uvs(figure, tmp_path):
    image = checkerboard(64, 8)
    path = tmp_path / "painted.obj"
    write_textured_obj(figure, path, image=image)
    back = read_mesh(path)
    assert np.array_equal(back.vertices, figure.vertices)
    assert np.array_equal(back.faces, figure.faces)
    assert np.array_equal(back.uv[back.face_uv], figure.uv[figure.face_uv])
    assert back.texture_path is not None
    assert np.allclose(read_texture(back.texture_path), image, atol=0.5 / 255)
    assert (tmp_path / "painted.mtl").read_text().strip().endswith("map_Kd painted_texture.png")


def test_vertex_colours_are_written_on_the_vertex_lines(flat, tmp_path):
    colors = coordinate_colors(flat)
    path = tmp_path / "coloured.obj"
    write_textured_obj(TriMesh(flat.vertices, flat.faces), path, vertex_colors=colors)
    rows = [line.split()[1:] for line in path.read_text().splitlines() if line.startswith("v ")]
    values = np.array(rows, dtype=float)
    assert values.shape == (flat.n_vertices, 6)
    assert np.allclose(values[:, :3], flat.vertices)
    assert np.allclose(values[:, 3:], colors, atol=1e-5)
    assert np.array_equal(read_mesh(path).faces, flat.faces)
    with pytest.raises(GMDSError, match="vertex colours"):
        write_textured_obj(flat, tmp_path / "x.obj", vertex_colors=colors[:3])
    with pytest.raises(GMDSError, match=".obj"):
        write_textured_obj(flat, tmp_path / "x.ply", image=checkerboard(8, 2))
