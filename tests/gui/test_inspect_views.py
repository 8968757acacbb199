"""The superimposed view with link lines, one view's screenshot at a chosen size, camera bookmarks."""

from __future__ import annotations

import numpy as np
from PIL import Image
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFileDialog

from app.model.camera_bookmarks import CameraBookmarks
from app.views.overlay_view import SOURCE_RGB, TARGET_RGB
from app.window.inspect_actions import BOOKMARKS_KEY

from .conftest import non_background_share, run_and_wait


def hue_share(image: np.ndarray, rgb) -> float:
    """Share of pixels whose colour points the way ``rgb`` does (a lit or shaded surface of that colour)."""
    pixels = image.astype(float).reshape(-1, 3)
    ref = np.asarray(rgb, dtype=float) - np.mean(rgb)
    centred = pixels - pixels.mean(axis=1, keepdims=True)
    norms = np.linalg.norm(centred, axis=1) * np.linalg.norm(ref)
    cosine = np.divide(centred @ ref, norms, out=np.zeros(len(pixels)), where=norms > 20)
    return float(np.mean(cosine > 0.95))


def test_superimposed_view_draws_both_meshes_and_link_lines(qtbot, window, tmp_path):
    doc, overlay = window.document, window.inspector.overlay
    assert run_and_wait(qtbot, window) == "finished"
    qtbot.waitUntil(lambda: doc.analysis is not None, timeout=30000)
    window.actions["show_superimposed"].trigger()
    assert window.actions["show_superimposed"].isChecked()
    qtbot.waitUntil(overlay.view.isVisible, timeout=3000)
    source, target, result = doc.mesh("source"), doc.mesh("target"), doc.result
    n = len(result.source_vertices)
    assert overlay.view.link_count() == n
    np.testing.assert_allclose(overlay.view.drawn_points("source"), source.vertices)
    # centres matched, then shifted by half the source's diagonal along x
    diagonal = np.linalg.norm(np.ptp(source.vertices, axis=0))
    overlay.set_placement("centres", 0.5, "x")
    drawn = overlay.view.drawn_points("target")
    centre = 0.5 * (drawn.min(axis=0) + drawn.max(axis=0))
    np.testing.assert_allclose(centre, 0.5 * (source.vertices.min(0) + source.vertices.max(0))
                               + [0.5 * diagonal, 0, 0], atol=1e-9)
    # every line joins a sample to its image on the drawn target
    links = overlay.view.plotter.actors["links"].GetMapper().GetInput()
    ends = np.array(links.GetPoints().GetData()).reshape(n, 2, 3)
    np.testing.assert_allclose(ends[:, 0], source.vertices[result.source_vertices])
    images = result.target_points.to_cartesian(target) + (drawn - target.vertices)[0]
    np.testing.assert_allclose(ends[:, 1], images, atol=1e-9)
    shot = overlay.view.screenshot()
    Image.fromarray(shot).save(tmp_path / "superimposed.png")
    assert non_background_share(shot) > 0.1
    assert hue_share(shot, np.array(SOURCE_RGB) * 255) > 0.02
    assert hue_share(shot, np.array(TARGET_RGB) * 255) > 0.02
    # rigidly aligned through the dense map: the target lands closer to the source than shifted
    overlay.set_placement("rigid", 0.0)
    aligned = overlay.view.drawn_points("target")
    gap = np.linalg.norm(analysis_images(doc, aligned) - source.vertices, axis=1).mean()
    assert gap < 0.1 * diagonal
    # the menu toggle of the lines
    window.actions["link_lines"].trigger()
    assert not overlay.lines_box.isChecked() and overlay.view.link_count() == 0
    window.actions["link_lines"].trigger()
    assert overlay.view.link_count() == n
    window.actions["show_superimposed"].trigger()
    assert not window.docks["Superimposed view"].isVisible()


def analysis_images(doc, placed: np.ndarray) -> np.ndarray:
    """(M_s, 3): each source vertex's dense image on the target drawn at ``placed``."""
    dense = doc.analysis.dense
    return np.einsum("nk,nkd->nd", dense.bary, placed[doc.mesh("target").faces[dense.faces]])


def test_view_screenshot_has_the_size_asked(qtbot, window, tmp_path, monkeypatch):
    inspector = window.inspector
    for view, size in (("target", (1234, 567)), ("superimposed", (4096, 300)), ("source", (320, 2000))):
        path = tmp_path / f"{view}.png"
        assert inspector.save_view_screenshot(view, *size, path), window.last_error
        with Image.open(path) as image:
            assert image.size == size
            assert non_background_share(np.asarray(image.convert("RGB"))) > 0.01
    # the view's own widget keeps its size
    assert window.views["target"].screenshot().shape[:2] != (567, 1234)
    assert not inspector.save_view_screenshot("source", 5000, 100, tmp_path / "big.png")
    assert "16 to 4096" in window.error_box.text()
    # the menu action asks the view and size, then the file (File and Inspect menus)
    file_menu = next(a.menu() for a in window.menuBar().actions() if a.text() == "&File")
    assert window.actions["export_view_screenshot"] in file_menu.actions()
    monkeypatch.setattr("app.window.inspect_actions.ask_view_screenshot",
                        lambda parent, views, size: ("target", 640, 480))
    chosen = tmp_path / "asked"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *args, **kw: (str(chosen), "PNG (*.png)"))
    window.actions["export_view_screenshot"].trigger()
    with Image.open(tmp_path / "asked.png") as image:
        assert image.size == (640, 480)


def camera_position(window, role: str) -> np.ndarray:
    return np.array(window.views[role].plotter.renderer.GetActiveCamera().GetPosition())


def test_camera_bookmarks_restore_the_cameras_and_are_kept(qtbot, window):
    inspector, panel = window.inspector, window.inspector.bookmark_panel
    window.actions["show_bookmarks"].trigger()
    qtbot.waitUntil(panel.isVisible, timeout=3000)
    src = window.views["source"].plotter
    src.camera.azimuth = 25
    src.render()
    front = camera_position(window, "source")
    qtbot.keyClicks(panel.name_edit, "three quarter")
    qtbot.keyClick(panel.name_edit, Qt.Key.Key_Return)
    assert panel.names() == ["three quarter"]
    src.camera.azimuth = 90
    src.camera.elevation = 30
    src.render()
    assert np.linalg.norm(camera_position(window, "source") - front) > 0.1
    panel.list.setCurrentRow(0)
    panel.restore_button.click()
    np.testing.assert_allclose(camera_position(window, "source"), front, atol=1e-9)
    np.testing.assert_allclose(camera_position(window, "target"), front, atol=1e-9)  # linked
    # unlinked, each view gets its own camera back
    window.camera_link.set_linked(False)
    target_before = camera_position(window, "target")
    assert inspector.save_bookmark("apart")
    window.views["target"].plotter.camera.azimuth = 70
    window.views["target"].render()
    assert inspector.restore_bookmark("apart")
    np.testing.assert_allclose(camera_position(window, "target"), target_before, atol=1e-9)
    # kept in the window's settings (a new window reads them); damaged text reads as none
    stored = CameraBookmarks.from_json(inspector._settings.value(BOOKMARKS_KEY, "", type=str))
    assert stored.names() == ["three quarter", "apart"]
    np.testing.assert_allclose(stored.poses("three quarter")["source"].position, front)
    assert CameraBookmarks.from_json("{not json").names() == []
    panel.list.setCurrentRow(1)
    panel.remove_button.click()
    assert panel.names() == ["three quarter"]
    assert not inspector.restore_bookmark("apart")


def test_camera_bookmarks_go_with_the_session(qtbot, window, tmp_path):
    inspector = window.inspector
    window.views["source"].plotter.camera.azimuth = 40
    window.views["source"].render()
    front = camera_position(window, "source")
    assert inspector.save_bookmark("for the paper")
    path = tmp_path / "work.gmds"
    assert window.save_session(path)
    inspector.remove_bookmark("for the paper")
    assert inspector.bookmarks.names() == []
    assert window.open_session(path)
    assert "for the paper" in inspector.bookmark_panel.names()
    window.views["source"].plotter.camera.azimuth = 90
    assert inspector.restore_bookmark("for the paper")
    np.testing.assert_allclose(camera_position(window, "source"), front, atol=1e-9)
