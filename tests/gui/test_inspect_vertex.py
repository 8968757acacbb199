"""The vertex inspector in the real window: typed ids, refused ids, clicks, the hovered vertex, scores."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt

from .conftest import click_vertex, frontal_vertex, run_and_wait


def type_vertex(qtbot, window, role: str, text: str) -> None:
    """Choose the mesh and type an id into the inspector, then Return."""
    panel = window.inspector.panel
    window.actions["inspect_go"].trigger()
    panel.role_combo.setCurrentIndex(panel.role_combo.findData(role))
    panel.id_edit.clear()
    qtbot.keyClicks(panel.id_edit, text)
    qtbot.keyClick(panel.id_edit, Qt.Key.Key_Return)


def test_a_typed_vertex_shows_its_image_error_and_distortion(qtbot, window):
    doc, inspector = window.document, window.inspector
    assert run_and_wait(qtbot, window) == "finished"
    analysis, result = doc.analysis, doc.result
    assert analysis is not None and analysis.errors is not None and analysis.errors_at_samples  # identity truth
    source, target = doc.mesh("source"), doc.mesh("target")
    sample_index = 4
    vertex = int(result.source_vertices[sample_index])
    type_vertex(qtbot, window, "source", str(vertex))
    assert window.docks["Vertex inspector"].isVisible()
    shown = inspector.inspection
    expected = analysis.dense.to_cartesian(target)[vertex]
    assert inspector.inspected == ("source", vertex)
    np.testing.assert_allclose(shown.position, source.vertices[vertex])
    np.testing.assert_allclose(shown.image.position, expected, atol=1e-12)
    assert shown.image.face == analysis.dense.faces[vertex]
    np.testing.assert_allclose(shown.image.bary, analysis.dense.bary[vertex])
    assert shown.image.nearest_vertex in target.faces[shown.image.face]
    assert shown.error == analysis.errors[sample_index]
    assert shown.distortion == analysis.distortion[sample_index]
    text = inspector.panel.text()
    assert f"({expected[0]:.4f}, {expected[1]:.4f}, {expected[2]:.4f})" in text
    assert f"error: {analysis.errors[sample_index]:.4f}" in text and "at this sample" in text
    assert f"true target vertex: {vertex}," in text  # the identity truth names it
    # both views mark the vertex and its image
    np.testing.assert_allclose(window.views["source"].overlay_positions("inspect")[0], source.vertices[vertex])
    np.testing.assert_allclose(window.views["target"].overlay_positions("inspect")[0], expected)
    # centred on it: the camera looks at the vertex
    camera = window.views["source"].plotter.renderer.GetActiveCamera()
    np.testing.assert_allclose(camera.GetFocalPoint(), source.vertices[vertex], atol=1e-9)

    # a vertex that is no sample shows its patch's sample's scores, and says so
    others = np.setdiff1d(np.arange(source.n_vertices), result.source_vertices)
    other = int(others[len(others) // 2])
    assert inspector.inspect("source", other)
    patch = int(analysis.source_labels[other])
    assert inspector.inspection.error == analysis.errors[patch]
    assert f"patch's sample #{patch}" in inspector.panel.text()

    # a target vertex goes back to the closest point of the pushed source
    target_vertex = frontal_vertex(window, "target", target.vertices.mean(axis=0))
    assert inspector.inspect("target", target_vertex)
    image = inspector.inspection.image
    pushed = analysis.dense.to_cartesian(target)
    landed = image.bary @ pushed[source.faces[image.face]]
    gap = np.linalg.norm(landed - target.vertices[target_vertex])
    assert gap <= np.linalg.norm(pushed - target.vertices[target_vertex], axis=1).min() + 1e-12
    np.testing.assert_allclose(image.position, image.bary @ source.vertices[source.faces[image.face]])
    assert "of source vertex" in inspector.panel.text()

    # without ground truth the error line says so, once the analysis is redone
    window.actions["truth_none"].trigger()
    qtbot.waitUntil(lambda: doc.analysis is not None and doc.analysis.truth is None, timeout=60000)
    qtbot.waitUntil(lambda: "error: no ground truth" in inspector.panel.text(), timeout=5000)
    assert inspector.inspection.error is None


def test_an_id_out_of_range_is_refused_with_the_valid_range(qtbot, window):
    inspector = window.inspector
    n = window.document.mesh("target").n_vertices
    type_vertex(qtbot, window, "source", "7")
    assert inspector.inspected == ("source", 7)
    assert "no analysed result" in inspector.panel.text()  # before any run
    type_vertex(qtbot, window, "target", str(n))
    refusal = inspector.panel.status.text()
    assert f"vertex {n} is out of range" in refusal and f"ids 0 to {n - 1}" in refusal
    assert inspector.inspected == ("source", 7)  # the last good vertex stays
    assert f"ids 0 to {n - 1}" in window.statusBar().currentMessage()
    type_vertex(qtbot, window, "source", "-3")
    assert "out of range" in inspector.panel.status.text()
    type_vertex(qtbot, window, "source", "abc")
    assert "not a vertex id" in inspector.panel.status.text()
    type_vertex(qtbot, window, "source", "12")
    assert inspector.inspected == ("source", 12) and inspector.panel.status.text() == ""
    window.actions["inspect_clear"].trigger()
    assert inspector.inspected is None and not window.views["source"].has_overlay("inspect")


def test_a_click_or_the_hovered_vertex_fills_the_inspector(qtbot, window):
    inspector, source = window.inspector, window.document.mesh("source")
    assert run_and_wait(qtbot, window) == "finished"
    window.set_tool("navigate")
    window.actions["inspect_go"].trigger()
    qtbot.waitUntil(inspector.panel.isVisible, timeout=3000)
    vertex = frontal_vertex(window, "source", source.vertices.mean(axis=0) + [0.0, 0.3, 0.0])
    click_vertex(qtbot, window, "source", vertex)
    qtbot.waitUntil(lambda: inspector.inspected is not None, timeout=3000)
    role, clicked = inspector.inspected
    assert role == "source"
    assert np.linalg.norm(source.vertices[clicked] - source.vertices[vertex]) < 0.02
    # the hovered vertex (whose image the hover marks) by the I key
    target = window.document.mesh("target")
    other = frontal_vertex(window, "target", target.vertices.mean(axis=0) - [0.0, 0.3, 0.0])
    view = window.views["target"]
    qtbot.wait(200)  # the linked camera follows the centred one within 60 ms
    view.render()
    qtbot.mouseMove(view.plotter.interactor, view.display_position(target.vertices[other]))
    qtbot.waitUntil(lambda: view.has_overlay("hover"), timeout=3000)
    qtbot.keyClick(view.plotter.interactor, Qt.Key.Key_I)
    role, hovered = inspector.inspected
    assert role == "target"
    assert np.linalg.norm(target.vertices[hovered] - target.vertices[other]) < 0.02
