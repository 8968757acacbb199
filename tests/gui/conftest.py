"""Fixtures of the viewer tests: a real MainWindow on a small humanoid pair, under Xvfb.

pytest-xvfb starts the virtual display (settings in pyproject.toml); Qt's offscreen platform
would not render VTK. Without a display every GUI test is skipped with the reason.
"""

from __future__ import annotations

import gc
import os
import shutil

import numpy as np
import pytest

os.environ.setdefault("QT_API", "pyside6")

def pytest_configure(config):
    from PySide6.QtCore import QStandardPaths

    # windows made without an autosave folder setting never touch the user's data
    QStandardPaths.setTestModeEnabled(True)


HAS_DISPLAY = bool(os.environ.get("DISPLAY")) or shutil.which("Xvfb") is not None


def pytest_collection_modifyitems(config, items):
    here = os.path.dirname(__file__)
    for item in items:
        if str(item.fspath).startswith(here):
            item.add_marker(pytest.mark.gui)
            if not HAS_DISPLAY and "qtbot" in getattr(item, "fixturenames", ()):
                item.add_marker(
                    pytest.mark.skip(reason="no display and no Xvfb (scripts/setup.sh installs it)")
                )


@pytest.fixture(scope="session")
def pair_files(tmp_path_factory):
    """A small humanoid in two poses (1,378 vertices, same vertex order) as OBJ files."""
    from gmds_core import write_mesh
    from gmds_core.shapes import humanoid

    folder = tmp_path_factory.mktemp("pair")
    source, target = folder / "figure_a.obj", folder / "figure_b.obj"
    write_mesh(humanoid(0.0, resolution=2), source)
    write_mesh(humanoid(1.0, resolution=2), target)
    return source, target


@pytest.fixture
def window(qtbot, tmp_path, pair_files):
    """The main window with the small pair open and fast solver settings."""
    from dataclasses import replace

    from PySide6.QtCore import QSettings

    from app.window.main_window import MainWindow

    settings = QSettings(str(tmp_path / "settings.ini"), QSettings.Format.IniFormat)
    settings.setValue("autosave/folder", str(tmp_path / "autosave"))
    win = MainWindow(settings=settings, assets=tmp_path / "assets")
    win.ask_save_changes = lambda: "discard"  # closing at teardown never waits for a dialog
    qtbot.addWidget(win)
    win.resize(1400, 850)
    with qtbot.waitExposed(win):
        win.show()
    win.activateWindow()  # menu shortcuts need the active window (no window manager under Xvfb)
    qtbot.waitUntil(win.isActiveWindow, timeout=5000)
    assert win.open_pair(*pair_files)
    win.params.set_options(replace(win.params.options(), n_samples=30, levels=3, max_iterations=25))
    yield win
    win.runner.cancel()
    win.runner.wait(20000)
    # free the closed window's plotters here, on the GUI thread: collected later by a solver
    # thread, their VTK teardown deadlocked with a render of the next test's window
    win.close()
    gc.collect()


def non_background(image: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels that differ from the view background colour (the drawn surface)."""
    from app.views.palette import BACKGROUND

    bg = np.array([int(BACKGROUND[i : i + 2], 16) for i in (1, 3, 5)])
    return np.abs(image.astype(int) - bg).sum(axis=2) > 30


def non_background_share(image: np.ndarray) -> float:
    """Share of pixels that differ from the view background colour."""
    return float(np.mean(non_background(image)))


def colour_share(image: np.ndarray, rgb, tolerance: int = 40) -> float:
    """Share of pixels within ``tolerance`` (sum of channel differences) of a colour."""
    rgb = np.asarray(rgb, dtype=float)
    if rgb.max() <= 1.0:
        rgb = rgb * 255
    return float(np.mean(np.abs(image.astype(int) - rgb).sum(axis=2) < tolerance))


def frontal_vertex(window, role: str, near) -> int:
    """A vertex facing the camera close to a point (so a click at its position hits it)."""
    from app.views.polydata import vertex_normals

    mesh = window.document.mesh(role)
    facing = vertex_normals(mesh)[:, 2] > 0.7
    ids = np.flatnonzero(facing)
    return int(ids[np.argmin(np.linalg.norm(mesh.vertices[ids] - np.asarray(near), axis=1))])


def click_vertex(qtbot, window, role: str, vertex: int) -> None:
    """A real left click on the view where the vertex is drawn."""
    from PySide6.QtCore import Qt

    view = window.views[role]
    pos = view.display_position(window.document.mesh(role).vertices[vertex])
    qtbot.mouseClick(view.plotter.interactor, Qt.MouseButton.LeftButton, pos=pos)


def drag_on(qtbot, window, role: str, points) -> None:
    """Press at the first world point, move through the others, release at the last."""
    from PySide6.QtCore import QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    view = window.views[role]
    widget = view.plotter.interactor
    screen = [view.display_position(p) for p in points]
    qtbot.mousePress(widget, Qt.MouseButton.LeftButton, pos=screen[0])
    for pos in screen[1:]:
        event = QMouseEvent(
            QMouseEvent.Type.MouseMove,
            QPointF(pos),
            QPointF(widget.mapToGlobal(pos)),
            Qt.MouseButton.NoButton,
            Qt.MouseButton.LeftButton,
            Qt.KeyboardModifier.NoModifier,
        )
        QApplication.sendEvent(widget, event)
    qtbot.mouseRelease(widget, Qt.MouseButton.LeftButton, pos=screen[-1])


def run_and_wait(qtbot, window, timeout: int = 90000) -> str:
    """Press Run and wait until every background job has ended; returns the outcome."""
    with qtbot.waitSignal(window.job_ended, timeout=timeout) as blocker:
        assert window.run()
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=timeout)
    return blocker.args[0]
