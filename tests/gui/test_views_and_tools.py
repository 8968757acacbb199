"""The window shows geometry; seeds by clicks; mask painting; undo/redo; shortcuts; drag and drop."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QMimeData, QPoint, QPointF, Qt, QUrl
from PySide6.QtGui import QDropEvent

from app.views.palette import SURFACE_RGB, distinct_colours

from .conftest import click_vertex, colour_share, drag_on, frontal_vertex, non_background_share


def test_both_views_show_their_mesh(window):
    for role, view in window.views.items():
        image = view.screenshot()
        share = non_background_share(image)
        assert 0.05 < share < 0.9, f"{role} view shows {share:.1%} geometry"
        assert view.colours().shape == (window.document.mesh(role).n_vertices, 3)
        assert np.all(view.colours() == SURFACE_RGB)


def test_seed_pairs_by_clicking_source_then_target(qtbot, window):
    window.set_tool("seeds")
    doc = window.document
    chest = doc.mesh("source").vertices[:, :].mean(axis=0)
    sv = frontal_vertex(window, "source", chest)
    click_vertex(qtbot, window, "source", sv)
    assert doc.pending_source is not None
    picked = doc.mesh("source").vertices[doc.pending_source]
    assert np.linalg.norm(picked - doc.mesh("source").vertices[sv]) < 0.03  # the pick hit the vertex
    assert len(doc.seeds) == 0
    tv = frontal_vertex(window, "target", doc.mesh("target").vertices.mean(axis=0))
    click_vertex(qtbot, window, "target", tv)
    assert len(doc.seeds) == 1 and doc.pending_source is None
    assert doc.seeds.pairs[0][0] == picked_id(doc, picked)
    # one colour per pair on both views, with a number label
    colour = distinct_colours(1)[0]
    for role in ("source", "target"):
        assert window.views[role].has_overlay("seeds")
        assert colour_share(window.views[role].screenshot(), colour, tolerance=90) > 0.0003, role

    # a second pair, then drag the first target seed elsewhere
    head = doc.mesh("source").vertices[np.argmax(doc.mesh("source").vertices[:, 1])] - [0, 0.1, 0]
    click_vertex(qtbot, window, "source", frontal_vertex(window, "source", head))
    click_vertex(qtbot, window, "target", frontal_vertex(window, "target", head))
    assert len(doc.seeds) == 2
    before = doc.seeds.pairs[0][1]
    start = doc.mesh("target").vertices[before]
    goal = frontal_vertex(window, "target", start + [0.12, -0.1, 0])
    drag_on(qtbot, window, "target", [start, start + [0.06, -0.05, 0], doc.mesh("target").vertices[goal]])
    moved = doc.seeds.pairs[0][1]
    assert moved != before
    assert window.undo_stack.undoText() == "move seed 1"
    window.actions["undo"].trigger()
    assert doc.seeds.pairs[0][1] == before
    window.actions["redo"].trigger()
    assert doc.seeds.pairs[0][1] == moved

    # select by clicking on a seed, delete it, undo brings it back; clear all
    click_vertex(qtbot, window, "source", doc.seeds.pairs[1][0])
    assert doc.selected_seed == 1
    qtbot.keyClick(window, Qt.Key.Key_Delete)
    assert len(doc.seeds) == 1
    qtbot.keyClick(window, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    assert len(doc.seeds) == 2
    window.actions["clear_seeds"].trigger()
    assert len(doc.seeds) == 0 and not window.views["source"].has_overlay("seeds")
    window.actions["undo"].trigger()
    assert len(doc.seeds) == 2


def picked_id(doc, position) -> int:
    return int(np.argmin(np.linalg.norm(doc.mesh("source").vertices - position, axis=1)))


def test_mask_brush_paints_erases_fills_and_undoes(qtbot, window, tmp_path):
    doc = window.document
    source = doc.mesh("source")
    qtbot.keyClick(window, Qt.Key.Key_B)  # paint tool by its shortcut
    assert window.tool == "paint"
    window.set_brush_radius(0.03)
    centre = source.vertices.mean(axis=0)
    stroke = [
        source.vertices[frontal_vertex(window, "source", centre + [dx, 0.05, 0])]
        for dx in np.linspace(-0.1, 0.1, 6)
    ]
    drag_on(qtbot, window, "source", stroke)
    painted = int(doc.mask.sum())
    assert painted > 10
    assert window.undo_stack.count() == 1  # a whole stroke is one undo step
    # the painted region is tinted red on the source view and its colours changed in place
    image = window.views["source"].screenshot()
    assert colour_share(image, (220, 40, 40), tolerance=150) > 0.001
    rgb = window.views["source"].colours()
    assert np.all(rgb[doc.mask][:, 0] > rgb[doc.mask][:, 1] + 60)

    window.set_tool("erase")
    drag_on(qtbot, window, "source", stroke[:2])
    erased = int(doc.mask.sum())
    assert erased < painted
    window.actions["undo"].trigger()
    assert int(doc.mask.sum()) == painted
    window.actions["redo"].trigger()
    assert int(doc.mask.sum()) == erased

    # save and load both mask formats
    for name in ("lips.txt", "lips.npy"):
        assert window.save_mask(tmp_path / name)
        window.actions["clear_mask"].trigger()
        assert doc.mask.sum() == 0
        assert window.load_mask(tmp_path / name)
        assert int(doc.mask.sum()) == erased
    (tmp_path / "bad.txt").write_text("12\nlips\n")
    assert not window.load_mask(tmp_path / "bad.txt")
    assert "vertex ids" in window.last_error

    # fill: a band painted around the arm encloses the hand, which fill masks too
    x = source.vertices[:, 0]
    band = (x > 0.55) & (x < 0.6)
    window.mask_brush.load(band, "band")
    window.actions["fill_mask"].trigger()
    assert doc.mask[x > 0.6].all() and not doc.mask[x < 0.5].any()
    window.actions["undo"].trigger()
    assert np.array_equal(doc.mask, band)


def test_keyboard_shortcuts_reach_actions_from_the_views(qtbot, window):
    view = window.views["source"].plotter.interactor
    view.setFocus()
    for key, tool in ((Qt.Key.Key_S, "seeds"), (Qt.Key.Key_E, "erase"), (Qt.Key.Key_N, "navigate")):
        qtbot.keyClick(view, key)
        assert window.tool == tool
    qtbot.keyClick(view, Qt.Key.Key_2)
    assert window.colours.mode == "patches"
    qtbot.keyClick(view, Qt.Key.Key_L)
    assert not window.camera_link.linked
    qtbot.keyClick(view, Qt.Key.Key_Q)  # VTK's own 'q' would close the render window
    assert window.views["source"].screenshot().mean() > 0
    every = [a for a in window.actions.values() if a.shortcuts()]
    assert len(every) >= 35


def test_camera_link_moves_both_views(qtbot, window):
    src, tgt = (window.views[r].plotter for r in ("source", "target"))
    assert src.renderer.GetActiveCamera() is tgt.renderer.GetActiveCamera()
    before = window.views["target"].screenshot()
    src.camera.azimuth = 60
    src.render()
    qtbot.wait(150)  # the following view is redrawn at most every FOLLOW_MS
    assert np.abs(window.views["target"].screenshot().astype(int) - before).mean() > 1  # target redrawn
    window.camera_link.set_linked(False)
    assert src.renderer.GetActiveCamera() is not tgt.renderer.GetActiveCamera()


def test_open_by_drop_and_recent_files(qtbot, window, pair_files, tmp_path):
    doc = window.document
    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(pair_files[1])), QUrl.fromLocalFile(str(pair_files[0]))])
    event = QDropEvent(
        QPointF(700, 400),
        Qt.DropAction.CopyAction,
        mime,
        Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
    )
    window.dropEvent(event)
    assert doc.path("source") == pair_files[1].resolve() and doc.path("target") == pair_files[0].resolve()
    target_view = window.views["target"]
    centre = target_view.mapTo(window, target_view.rect().center())
    window.drop_files([pair_files[1]], QPoint(centre))
    assert doc.path("target") == pair_files[1].resolve()
    kinds = [kind for kind, _ in window.recent.entries()]
    assert kinds[:3] == ["target", "target", "source"]
    assert window.recent_menu.actions()[0].text().startswith("target: figure_b.obj")
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    assert not window.open_mesh("source", bad)
    assert "broken.obj" in window.last_error
    assert window.error_box.isVisible()
    assert doc.path("source") == pair_files[1].resolve()  # the old mesh stays


def test_opening_meshes_of_another_size_recolours_the_views(window, tmp_path):
    # the colour view used to write the new mesh's colours into the old view's array (a
    # broadcast error in the slot) because it heard of the new mesh before the view did
    from gmds_core import write_mesh
    from gmds_core.shapes import humanoid

    small = tmp_path / "small.obj"
    write_mesh(humanoid(0.5, resolution=1), small)
    assert window.open_pair(small, small)
    n = window.document.mesh("source").n_vertices
    for role, view in window.views.items():
        assert view.colours().shape == (n, 3)
        assert non_background_share(view.screenshot()) > 0.01
