"""A transferred texture is drawn as a texture (carried UVs and the image), not as vertex colours (issue 15, item 4)."""

from __future__ import annotations

import numpy as np
import pyvista as pv

from app.views.texture_view import GENERATED_SIZE
from gmds_core.io.texture_images import vertex_texture_colors

from .conftest import non_background, non_background_share, run_and_wait


def detail(image: np.ndarray) -> float:
    """Mean absolute difference of neighbouring pixels' brightness (sharp grid lines and digits score high)."""
    grey = image.astype(float).mean(axis=2)
    return float(np.abs(np.diff(grey, axis=0)).mean() + np.abs(np.diff(grey, axis=1)).mean())


def corner_uvs(poly) -> np.ndarray:
    """(F, 3, 2) float: the texture coordinates a drawn polydata gives each face corner."""
    poly = pv.wrap(poly)
    faces = np.asarray(poly.faces).reshape(-1, 4)[:, 1:]
    return np.asarray(poly.active_texture_coordinates)[faces]


def test_a_numbered_grid_is_drawn_through_the_carried_uvs(qtbot, window):
    w = window
    assert run_and_wait(qtbot, w) == "finished"
    qtbot.waitUntil(lambda: w.document.analysis is not None, timeout=30000)
    w.level_panel.show_box.setChecked(False)
    assert w.calculus.show_texture("grid")
    pair = w.calculus.texture.pair()

    for role, painted in (("source", pair.source), ("target", pair.target)):
        view = w.views[role]
        drawn = view.drawn_texture()
        assert drawn is not None, role
        uv, size = drawn
        assert size == (GENERATED_SIZE, GENERATED_SIZE)
        # every face corner samples the image where the mesh's own (on the source: carried) UVs say
        textured = view.plotter.actors["textured"].GetMapper().GetInput()
        assert np.allclose(corner_uvs(textured), painted.mesh.uv[painted.mesh.face_uv], atol=1e-6)
        assert not view.plotter.actors["surface"].GetVisibility()
        assert non_background_share(view.screenshot()) > 0.05

    # the image is sharper than the same texture averaged per vertex: lines and digits survive
    view = w.views["source"]
    sharp = view.screenshot()
    view.set_texture(None)
    view.set_colours(np.rint(vertex_texture_colors(pair.source.mesh, pair.source.image) * 255).astype(np.uint8))
    blurred = view.screenshot()
    assert detail(sharp) > 1.3 * detail(blurred), (detail(sharp), detail(blurred))
    w.colours.refresh()
    assert view.drawn_texture() is not None

    # the mask still shows over the texture: the masked half turns red
    def redness(image):
        """Mean of red over green and blue on the drawn surface."""
        rgb = image.astype(float)[non_background(image)]
        return float(np.mean(rgb[:, 0] - 0.5 * (rgb[:, 1] + rgb[:, 2])))

    before = redness(view.screenshot())
    mask = np.zeros(w.document.mesh("source").n_vertices, dtype=bool)
    mask[: len(mask) // 2] = True
    w.document.set_mask(mask)
    assert view.drawn_texture() is not None
    assert redness(view.screenshot()) > before + 20, before

    # another colour mode gives the vertex colours back; coordinate colours have no image to draw
    w.set_colour_mode("patches")
    assert w.views["source"].drawn_texture() is None and w.views["source"].plotter.actors["surface"].GetVisibility()
    assert w.calculus.show_texture("coords")
    assert w.views["target"].drawn_texture() is None
