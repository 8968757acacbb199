"""Texture colours per vertex (what the viewer shows of a texture)."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GMDSError, TriMesh
from gmds_core.calculus.generated_textures import checkerboard, projection_uv
from gmds_core.io.texture_images import vertex_texture_colors


def test_a_uniform_image_colours_every_vertex_alike(plane):
    uv, face_uv = projection_uv(plane, "planar")
    mesh = TriMesh(plane.vertices, plane.faces, uv, face_uv, None, "plane")
    colours = vertex_texture_colors(mesh, np.full((8, 8, 3), 0.25))
    assert colours.shape == (plane.n_vertices, 3)
    assert np.allclose(colours, 0.25)


def test_a_checkerboard_gives_both_of_its_colours(plane):
    uv, face_uv = projection_uv(plane, "planar")
    mesh = TriMesh(plane.vertices, plane.faces, uv, face_uv, None, "plane")
    colours = vertex_texture_colors(mesh, checkerboard(64, 4, colors=((1, 1, 1), (0, 0, 0))))
    assert (colours.min(axis=1) > 0.9).mean() > 0.2
    assert (colours.max(axis=1) < 0.1).mean() > 0.2


def test_a_mesh_without_uvs_is_refused(plane):
    with pytest.raises(GMDSError, match="no texture coordinates"):
        vertex_texture_colors(plane, np.zeros((4, 4, 3)))
