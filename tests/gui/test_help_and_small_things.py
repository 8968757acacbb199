"""Help and small things (issue 15, item 9): the F1 box, Escape, missed clicks, Ctrl+E, dialog folders, title, Locate."""

from __future__ import annotations

import shutil

import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtWidgets import QApplication, QFileDialog

from .conftest import click_vertex, frontal_vertex, run_and_wait


def test_the_help_box_groups_every_shortcut_fits_the_screen_and_scrolls(qtbot, window):
    window.actions["shortcuts"].trigger()
    box = window._help_box
    qtbot.waitUntil(box.isVisible)
    assert box.height() <= 700 and box.width() <= 1000  # a 1366 x 768 laptop shows it whole
    text = box.text.toPlainText()
    for heading in ("File", "Edit", "Solve", "View", "Calculus", "Mouse"):
        assert heading in text
    for shown in ("F5", "Ctrl+Z", "Esc", "Left drag", "Hover"):
        assert shown in text
    # every action with a shortcut is listed
    listed = sum(1 for action in window.actions.values() if action.shortcuts())
    assert sum(len(rows) for _title, rows in window.shortcut_groups()) >= listed
    assert box.text.verticalScrollBar().maximum() > 0  # longer than the box: it scrolls


def test_escape_cancels_a_waiting_seed_click(qtbot, window):
    window.set_tool("seeds")
    doc = window.document
    click_vertex(qtbot, window, "source", frontal_vertex(window, "source", doc.mesh("source").vertices.mean(axis=0)))
    assert doc.pending_source is not None
    window.activateWindow()
    qtbot.keyClick(window.views["source"].plotter.interactor, Qt.Key.Key_Escape)
    assert doc.pending_source is None
    assert "cancelled" in window.statusBar().currentMessage()
    assert not window.views["source"].has_overlay("seed_pending")


def test_a_click_off_the_surface_says_so(qtbot, window):
    window.set_tool("seeds")
    widget = window.views["source"].plotter.interactor
    qtbot.mouseClick(widget, Qt.MouseButton.LeftButton, pos=QPoint(3, widget.height() - 3))  # a corner: background
    assert window.document.pending_source is None
    assert "missed the source surface" in window.statusBar().currentMessage()
    window.set_tool("paint")
    qtbot.mouseClick(widget, Qt.MouseButton.LeftButton, pos=QPoint(3, widget.height() - 3))
    assert "missed the source surface" in window.statusBar().currentMessage()


def test_export_without_a_result_says_why_before_any_dialog(window, monkeypatch):
    asked = []
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: asked.append(a) or ("", ""))
    window.actions["export"].trigger()
    assert not asked
    assert "run the solver first" in window.last_error


def test_file_dialogs_start_in_the_folder_last_used(window, monkeypatch, tmp_path, pair_files):
    folders = []
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    mesh = elsewhere / "figure_a.obj"
    shutil.copy(pair_files[0], mesh)

    def fake_open(parent, title, folder, filters):
        folders.append(folder)
        return str(mesh), ""

    monkeypatch.setattr(QFileDialog, "getOpenFileName", fake_open)
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda parent, title, proposed, filters: (folders.append(proposed), ("", ""))[1])
    window.actions["open_source"].trigger()
    assert window.document.path("source") == mesh
    window.actions["load_mask"].trigger()
    window.actions["save_mask"].trigger()
    assert folders[1] == str(elsewhere)
    assert folders[2] == str(elsewhere / "mask.txt")


def test_the_title_names_the_session_and_marks_unsaved_changes(qtbot, window, tmp_path):
    QApplication.processEvents()
    assert "figure_a.obj -> figure_b.obj" in window.windowTitle() and "GMDS viewer" in window.windowTitle()
    assert window.isWindowModified()  # the fixture changed the parameters after opening the pair
    path = tmp_path / "work.gmds"
    assert window.save_session(path)
    assert window.windowTitle().startswith("work.gmds") and not window.isWindowModified()
    doc = window.document
    doc.set_seeds(doc.seeds.added(10, 10))
    qtbot.waitUntil(window.isWindowModified)
    assert window.save_session(path) and not window.isWindowModified()
    window.params.samples.setValue(window.params.samples.value() + 5)
    qtbot.waitUntil(window.isWindowModified)


@pytest.mark.parametrize("found", [True, False])
def test_a_session_whose_mesh_moved_offers_to_locate_it(qtbot, window, tmp_path, pair_files, found):
    work = tmp_path / "work"
    work.mkdir()
    source = work / "figure_a.obj"
    shutil.copy(pair_files[0], source)
    assert window.open_mesh("source", source)
    path = tmp_path / "work.gmds"
    assert window.save_session(path)
    moved = tmp_path / "moved"
    moved.mkdir()
    shutil.move(source, moved / "figure_a.obj")
    asked = []

    def locate(role, missing):
        asked.append((role, missing))
        return moved / "figure_a.obj" if found else None

    window.locate_mesh = locate
    opened = window.open_session(path)
    assert opened is found, window.last_error
    assert asked == [("source", source)]
    if found:
        assert window.document.path("source") == moved / "figure_a.obj"
        assert window.isWindowModified()  # the file still names the old place
        assert window.save_session(path)
        window.locate_mesh = lambda role, missing: pytest.fail("asked again")
        assert window.open_session(path)
    else:
        assert "figure_a.obj it refers to is missing" in window.last_error and "Locate" in window.last_error


def test_a_colour_mode_chosen_before_the_run_says_what_it_shows_after_it(qtbot, window):
    window.set_colour_mode("patches")
    assert "run the solver first" in window.statusBar().currentMessage()
    run_and_wait(qtbot, window)
    qtbot.waitUntil(lambda: window.document.analysis is not None, timeout=30000)
    message = window.statusBar().currentMessage()
    assert "run the solver first" not in message and "computing" not in message
    assert f"{len(window.document.result.source_vertices)} patches" in message
