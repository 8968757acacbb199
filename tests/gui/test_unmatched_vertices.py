"""A result onto a target with parts missing: the source vertices with no image are grey, counted and
inspected as such, after a run and from a session; a result without them looks as before."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import pyvista as pv
from PySide6.QtCore import QPoint

from app.files.session import write_session
from app.views.palette import NO_IMAGE_RGB, SURFACE_RGB
from app.views.texture_view import BLANK_ROWS, GENERATED_SIZE
from gmds_core import Correspondence, SurfacePoints
from gmds_core.solver.quality import MatchQuality

from .conftest import click_vertex, frontal_vertex, non_background, run_and_wait

#: the correspondence modes whose source colours the grey covers
MODES = ("shape", "patches", "dense", "distortion", "error", "texture")


def forearm(window) -> np.ndarray:
    """(M_s,) bool: the source's right forearm and hand (x > 0.5), as if the target scan had lost them."""
    return window.document.mesh("source").vertices[:, 0] > 0.5


def missing_forearm_result(window) -> Correspondence:
    """The identity map of the pair (one vertex order), its right forearm and hand flagged unmatched."""
    source, target = window.document.mesh("source"), window.document.mesh("target")
    unmatched = forearm(window)
    samples = np.flatnonzero(~unmatched)[::40][:30]
    return Correspondence(
        source_vertices=samples,
        target_points=SurfacePoints.from_vertices(target, samples),
        stress=0.01,
        distortion=0.02,
        weights=np.ones((len(samples), len(samples))),
        dense=SurfacePoints.from_vertices(target, np.arange(source.n_vertices)),
        quality=MatchQuality(0.05, 0.5, ()),
        unmatched=unmatched,
    )


def run_returning(qtbot, window, monkeypatch, corr: Correspondence) -> None:
    """Press Run with a solver that returns ``corr`` (the viewer's job, analysis and outcome are real)."""
    def iter_match(problem, options, **oracles):
        yield from ()
        return corr

    monkeypatch.setattr("app.jobs.solve_job.iter_match", iter_match)
    assert run_and_wait(qtbot, window) == "finished", window.last_error
    assert window.document.result is corr and window.document.analysis is not None


def source_legend(window) -> str:
    """The source view's legend line ("" when it has none)."""
    actor = window.views["source"].plotter.actors.get("legend")
    return "" if actor is None else actor.GetText(0)


def test_a_run_onto_a_target_with_parts_missing_greys_and_counts_what_has_no_image(qtbot, window, monkeypatch):
    doc, view = window.document, window.views["source"]
    corr = missing_forearm_result(window)
    unmatched = corr.unmatched
    count = int(unmatched.sum())
    share = f"{100 * count / len(unmatched):.1f} %"
    run_returning(qtbot, window, monkeypatch, corr)
    sentence = f"{share} of the source ({count} vertices) has no image on the target"
    # said where the match's figures and doubts are, in the log and in the status bar
    assert sentence in window.accuracy.quality.text() and "shown grey" in window.accuracy.quality.text()
    assert "relative distortion 0.0500" in window.accuracy.quality.text()
    assert sentence in window.progress.log_text()
    assert sentence in window.statusBar().currentMessage()
    assert source_legend(window) == f"grey: no image on the target ({count} vertices, {share})"

    # every mode: the unmatched vertices grey, the matched ones and the target as without flags
    shown = {}
    for mode in MODES:
        window.set_colour_mode(mode)
        shown[mode] = (view.colours(), window.views["target"].colours())
        assert np.all(shown[mode][0][unmatched] == NO_IMAGE_RGB), mode
    # the texture: the faces with no image at any corner sample a white band, so the grey shows there
    source = doc.mesh("source")
    _uv, (_width, height) = view.drawn_texture()
    assert height == GENERATED_SIZE + 2 * BLANK_ROWS
    textured = pv.wrap(view.plotter.actors["textured"].GetMapper().GetInput())
    corners = np.asarray(textured.faces).reshape(-1, 4)[:, 1:][unmatched[source.faces].all(axis=1)]
    assert len(corners) > 20
    v = np.asarray(textured.active_texture_coordinates)[corners][..., 1] * height
    assert np.all((v < BLANK_ROWS) | (v > height - BLANK_ROWS))
    assert np.all(np.asarray(textured.point_data["rgb"])[corners] == NO_IMAGE_RGB)
    window.set_colour_mode("shape")
    shape_shot = view.screenshot()
    doc.set_result(replace(corr, unmatched=None), doc.analysis)
    assert window.accuracy.quality.text() == "relative distortion 0.0500, orientation agreement +0.50"
    assert source_legend(window) == ""
    for mode in MODES:
        window.set_colour_mode(mode)
        source_rgb, target_rgb = view.colours(), window.views["target"].colours()
        np.testing.assert_array_equal(shown[mode][0][~unmatched], source_rgb[~unmatched], err_msg=mode)
        np.testing.assert_array_equal(shown[mode][1], target_rgb, err_msg=mode)
        assert not np.any(np.all(source_rgb[unmatched] == NO_IMAGE_RGB, axis=1)), mode
    window.set_colour_mode("texture")
    assert view.drawn_texture()[1][1] == GENERATED_SIZE  # the image as it is
    window.set_colour_mode("shape")
    assert np.all(view.colours() == SURFACE_RGB)
    # the grey is drawn: the surface's pixels that change are the forearm's (with the triangles that
    # shade from it to the arm), and darker
    plain_shot = view.screenshot()
    on_surface = non_background(shape_shot) & non_background(plain_shot)  # (the legend is on the background)
    changed = on_surface & (np.abs(shape_shot.astype(int) - plain_shot).sum(axis=2) > 40)
    assert changed.sum() > 50
    greyed = np.unique(source.faces[unmatched[source.faces].any(axis=1)])
    leftmost = min(view.display_position(p).x() for p in source.vertices[greyed])
    assert np.flatnonzero(changed.any(axis=0)).min() >= leftmost - 3
    assert shape_shot[changed].mean() < plain_shot[changed].mean() - 30


def test_hovering_an_unmatched_vertex_marks_no_image(qtbot, window, monkeypatch):
    doc = window.document
    run_returning(qtbot, window, monkeypatch, missing_forearm_result(window))
    source = doc.mesh("source")
    unmatched = doc.result.unmatched
    hand = frontal_vertex(window, "source", [0.75, 1.36, 0.2])
    assert unmatched[hand]
    assert window.colours.image_of("source", hand) is None
    # a target vertex of the lost forearm goes back to a source vertex that has an image
    back = window.colours.image_of("target", hand)
    assert not unmatched[int(np.argmin(np.linalg.norm(source.vertices - back, axis=1)))]
    view = window.views["source"]
    where = view.display_position(source.vertices[hand])
    qtbot.mouseMove(view.plotter.interactor, where)
    nudge = iter(range(1000))

    def says_no_image():  # a move can come while the view still draws: move again by a pixel
        if "has no image on the target" in window.statusBar().currentMessage():
            return True
        qtbot.mouseMove(view.plotter.interactor, where + QPoint(next(nudge) % 2, 0))
        return False

    qtbot.waitUntil(says_no_image, timeout=5000)
    # the mark is drawn by the same hover, which a busy machine can deliver after the message
    qtbot.waitUntil(lambda: view.has_overlay("hover"), timeout=5000)
    assert not window.views["target"].has_overlay("hover")
    hovered = view.overlay_positions("hover")[0]
    assert unmatched[int(np.argmin(np.linalg.norm(source.vertices - hovered, axis=1)))]


def test_inspecting_an_unmatched_vertex_says_it_has_no_image(qtbot, window, monkeypatch):
    doc, inspector = window.document, window.inspector
    run_returning(qtbot, window, monkeypatch, missing_forearm_result(window))
    source, target = doc.mesh("source"), doc.mesh("target")
    unmatched = doc.result.unmatched
    window.set_tool("navigate")
    window.actions["inspect_go"].trigger()
    qtbot.waitUntil(inspector.panel.isVisible, timeout=3000)
    # a click on the lost hand: no image, nothing marked on the target
    hand = frontal_vertex(window, "source", [0.75, 1.36, 0.2])
    click_vertex(qtbot, window, "source", hand)
    qtbot.waitUntil(lambda: inspector.inspected is not None, timeout=3000)
    role, clicked = inspector.inspected
    assert role == "source" and unmatched[clicked]
    shown = inspector.inspection
    assert shown.unmatched and shown.image is None
    text = inspector.panel.text()
    assert ("image on the target: none, it has no image on the target (the target has parts missing there; "
            "shown grey)") in text
    assert "error: none, it has no image" in text and "distortion: none, it has no image" in text
    assert "face" not in text
    assert window.views["source"].has_overlay("inspect") and not window.views["target"].has_overlay("inspect")
    assert "no image on the target" in window.statusBar().currentMessage()

    # a matched vertex still shows and marks its image
    chest = frontal_vertex(window, "source", source.vertices.mean(axis=0) + [0.0, 0.3, 0.0])
    assert inspector.inspect("source", chest)
    assert not inspector.inspection.unmatched and inspector.inspection.image is not None
    marked = window.views["target"].overlay_positions("inspect")[0]
    np.testing.assert_allclose(marked, target.vertices[chest], atol=1e-9)
    assert "has no image" not in inspector.panel.text()
    # a target vertex of the lost hand goes back onto a source triangle that has an image
    assert inspector.inspect("target", hand)
    image = inspector.inspection.image
    assert not unmatched[source.faces[image.face]].any()
    # a result without flags: the hand has its image again
    doc.set_result(replace(doc.result, unmatched=None), doc.analysis)
    assert inspector.inspect("source", clicked)
    assert inspector.inspection.image is not None and not inspector.inspection.unmatched
    np.testing.assert_allclose(inspector.inspection.image.position, target.vertices[clicked], atol=1e-9)


def test_a_session_keeps_what_has_no_image(qtbot, window, tmp_path):
    doc = window.document
    corr = missing_forearm_result(window)
    doc.set_result(corr)
    assert np.all(window.views["source"].colours()[corr.unmatched] == NO_IMAGE_RGB)  # shown before its analysis
    assert window.save_session(tmp_path / "scan.gmds")
    doc.set_result(None)
    assert np.all(window.views["source"].colours() == SURFACE_RGB)
    with qtbot.waitSignal(window.job_ended, timeout=60000):  # the views of the loaded result are recomputed
        assert window.open_session(tmp_path / "scan.gmds")
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=60000)
    np.testing.assert_array_equal(doc.result.unmatched, corr.unmatched)
    count = int(corr.unmatched.sum())
    assert f"({count} vertices) has no image on the target" in window.accuracy.quality.text()
    assert "the session's result: " in window.progress.log_text()
    window.set_colour_mode("patches")
    rgb = window.views["source"].colours()
    assert np.all(rgb[corr.unmatched] == NO_IMAGE_RGB)
    assert len(np.unique(rgb[~corr.unmatched], axis=0)) >= 20  # the matched part keeps its patch colours

    # flags of another source are refused with the reason (without a dense map the core cannot tell)
    other = replace(window.current_session(), result=replace(corr, dense=None, unmatched=corr.unmatched[:-5]))
    write_session(tmp_path / "other.gmds", other)
    assert not window.open_session(tmp_path / "other.gmds")
    n = doc.mesh("source").n_vertices
    assert window.error_box.windowTitle() == "The session does not fit its meshes"
    assert f"flags {n - 5} source vertices as matched or not, but the source has {n}" in window.last_error


def test_ground_truth_errors_leave_out_the_vertices_with_no_image(qtbot, window, monkeypatch, tmp_path):
    from app.panels.truth_dialog import VTS

    doc = window.document
    n = doc.mesh("source").n_vertices
    ids = np.arange(0, n, 9)  # template points at every 9th vertex (the pair has one vertex order)
    for name in ("figure_a", "figure_b"):
        (tmp_path / f"{name}.vts").write_text("".join(f"{i + 1}\n" for i in ids))
    monkeypatch.setattr("app.panels.truth_dialog.QFileDialog.getOpenFileName",
                        lambda *args: (str(tmp_path / "figure_a.vts"), VTS))
    window.actions["truth_file"].trigger()
    assert len(doc.truth) == len(ids)
    corr = missing_forearm_result(window)
    lost = corr.unmatched
    images = np.arange(n)
    images[lost] = int(np.argmin(doc.mesh("target").vertices[:, 0]))  # pressed onto the far hand
    corr = replace(corr, dense=SurfacePoints.from_vertices(doc.mesh("target"), images))
    run_returning(qtbot, window, monkeypatch, corr)

    left_out = int(lost[ids].sum())
    assert left_out > 5
    analysis = doc.analysis
    assert not analysis.errors_at_samples and len(analysis.errors) == len(ids) - left_out
    assert analysis.error_report.mean == pytest.approx(0, abs=1e-9)  # the kept points are exact
    assert analysis.error_report.left_unmatched == left_out
    summary = window.accuracy.summary.text()
    assert f"errors at {len(ids) - left_out} template points (dense map)" in summary
    assert f"true pairs left out, their source vertex reported without an image: {left_out}" in summary
    # the error view: the true images of the pairs left out have no error to show (grey)
    window.set_colour_mode("error")
    target_rgb = window.views["target"].colours()
    assert np.all(target_rgb[ids[lost[ids]]] == 128)
    assert not np.all(target_rgb[ids[~lost[ids]]] == 128, axis=1).any()
    # without the flags the same map is scored at every template point, the forearm's far off
    run_returning(qtbot, window, monkeypatch, replace(corr, unmatched=None))
    errors = doc.analysis.errors
    assert len(errors) == len(ids) and np.all(errors[lost[ids]] > 0.5) and np.all(errors[~lost[ids]] < 1e-9)
    assert "left out" not in window.accuracy.summary.text()
