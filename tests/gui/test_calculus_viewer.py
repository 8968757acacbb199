"""The calculus of surfaces in the real window: the lambda blend, texture transfer, GIF and OBJ export."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from gmds_core import read_mesh
from gmds_core.calculus.blending import blend_pair
from gmds_core.calculus.ensemble import corresponding_positions

from .conftest import non_background_share, run_and_wait


def checker_shares(image: np.ndarray) -> tuple[float, float]:
    """Shares of pale grey (the lit white squares) and of blue pixels (the blue squares)."""
    rgb = image.astype(int)
    pale = (rgb.min(axis=2) > 140) & (np.ptp(rgb, axis=2) < 40)
    blue = rgb[:, :, 2] > rgb[:, :, 0] + 50
    return float(pale.mean()), float(blue.mean())


def changed_share(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels that differ between two screenshots."""
    return float((np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 30).mean())


def test_blend_texture_and_exports_after_a_run(qtbot, window, tmp_path):
    w, calc = window, window.calculus
    assert run_and_wait(qtbot, w) == "finished"
    qtbot.waitUntil(lambda: w.document.analysis is not None, timeout=30000)
    w.level_panel.show_box.setChecked(False)
    source, target = w.document.mesh("source"), w.document.mesh("target")
    dense = w.document.analysis.dense

    # the lambda slider drives eq. (8) live on the source view
    expected = blend_pair(source, target, dense)
    w.actions["show_blend"].trigger()
    assert calc.blend.show_box.isChecked()
    view = w.views["source"]
    shots = {}
    for lam in (0.0, 1.0, 1.5):
        calc.blend.slider.setValue(round(lam * 100))  # what a drag of the slider does
        assert calc.blend.lam == pytest.approx(lam)
        assert np.allclose(view.positions(), expected.vertices(lam), atol=1e-6)
        shots[lam] = view.screenshot()
    assert np.array_equal(
        source.vertices, read_mesh(w.document.path("source")).vertices
    )  # the mesh is untouched
    assert changed_share(shots[0.0], shots[1.5]) > 0.01
    assert changed_share(shots[1.0], shots[1.5]) > 0.005
    w.actions["lambda_down"].trigger()
    assert calc.blend.lam == pytest.approx(1.4) and calc.blend.spin.value() == pytest.approx(1.4)

    # the morph animation and the blended mesh
    calc.blend.frames.setValue(5)
    gif = tmp_path / "morph.gif"
    assert calc.export_morph_gif(gif)
    with Image.open(gif) as image:
        assert image.n_frames == 5
    assert calc.blend.lam == pytest.approx(1.4)  # recording puts the slider back
    obj = tmp_path / "blend.obj"
    assert calc.export_blend_mesh(obj)
    assert np.allclose(read_mesh(obj).vertices, expected.vertices(1.4), atol=1e-6)
    w.actions["show_blend"].trigger()  # off: the source mesh comes back
    assert np.allclose(view.positions(), source.vertices)

    # texture transfer: a checkerboard of the target carried onto the source, on both views
    w.actions["texture_checker"].trigger()
    assert w.colours.mode == "texture"
    for role in ("source", "target"):
        shot = w.views[role].screenshot()
        drawn = non_background_share(shot)
        assert drawn > 0.05, role
        pale, blue = checker_shares(shot)
        assert pale > 0.15 * drawn and blue > 0.15 * drawn, (role, pale, blue, drawn)
    pair = calc.texture.pair()
    assert pair.source.mesh.n_vertices == source.n_vertices and pair.source.mesh.has_uv
    out = tmp_path / "painted.obj"
    assert calc.export_textured("source", out)
    reloaded = read_mesh(out)
    assert (tmp_path / "painted_texture.png").is_file()
    assert np.allclose(
        reloaded.uv[reloaded.face_uv], pair.source.mesh.uv[pair.source.mesh.face_uv], atol=1e-6
    )

    # the blend carries the texture colours too
    calc.set_blend_shown(True)
    calc.blend.set_lambda(1.0)
    assert np.allclose(w.views["source"].colours(), np.rint(calc.blend.blend().colors(1.0) * 255), atol=1)

    # the target joins the ensemble through the map (one undo step)
    assert calc.add_target_to_ensemble()
    assert np.allclose(calc.shapes.entries[0][1], corresponding_positions(source, target, dense))
    w.undo_stack.undo()
    assert calc.shapes.entries == ()


def test_calculus_actions_without_a_dense_map_explain_themselves(qtbot, window):
    assert not window.calculus.set_blend_shown(True)
    assert "Run" in window.error_box.text()
    assert not window.actions["show_blend"].isChecked()
    assert not window.calculus.show_texture("grid")
    assert "dense map" in window.error_box.text()
    assert not window.calculus.add_target_to_ensemble()


def test_every_calculus_action_has_a_unique_shortcut_and_a_menu(window):
    from app.window.calculus_actions import CALCULUS_MENU

    keys = [s.toString() for a in window.actions.values() for s in a.shortcuts()]
    assert len(keys) == len(set(keys)), sorted(k for k in keys if keys.count(k) > 1)
    menu = next(m for m in window.menuBar().actions() if m.text() == "&Calculus").menu()
    in_menu = {a.objectName() for a in menu.actions()}
    for name in CALCULUS_MENU:
        if name != "-":
            assert name in in_menu and window.actions[name].shortcuts(), name
