"""The window on an ordinary laptop screen (1366 x 768): it fits, and the essential actions show."""

from __future__ import annotations

from PySide6.QtWidgets import QToolBar

LAPTOP = (1366, 768)
#: a window manager's title bar and a panel at the screen's edge
FRAME = 60


def test_the_window_fits_a_1366_x_768_screen_with_run_cancel_and_undo_in_sight(qtbot, window):
    hint = window.minimumSizeHint()
    assert hint.width() <= LAPTOP[0] and hint.height() <= LAPTOP[1] - FRAME
    window.resize(LAPTOP[0], LAPTOP[1] - FRAME)
    qtbot.waitUntil(lambda: window.height() <= LAPTOP[1] - FRAME, timeout=5000)
    for name in ("run", "cancel", "undo", "redo", "tool_navigate", "fill_mask"):
        bars = [bar for bar in window.findChildren(QToolBar) if bar.widgetForAction(window.actions[name]) is not None]
        assert bars, name
        button = bars[0].widgetForAction(window.actions[name])
        assert button.isVisible(), f"{name} went behind the toolbar's overflow"  # hidden there
    for name in ("link_box", "mode_combo", "range_box"):
        assert getattr(window, name).isVisible(), name
    # the left column's panels share one place as tabs
    tabbed = window.tabifiedDockWidgets(window.docks["Parameters"])
    assert {dock.windowTitle() for dock in tabbed} == {"Multiresolution levels", "Accuracy"}


def test_the_calculus_and_inspect_panels_open_as_tabs_and_leave_the_views_their_width(qtbot, window):
    window.resize(LAPTOP[0], LAPTOP[1] - FRAME)
    qtbot.waitUntil(lambda: window.width() <= LAPTOP[0], timeout=5000)
    before = {role: view.width() for role, view in window.views.items()}
    window.calculus.raise_panel(window.calculus.blend)
    window.inspector.show_dock("Vertex inspector")
    qtbot.wait(100)
    tabbed = {dock.windowTitle() for dock in window.tabifiedDockWidgets(window.docks["Parameters"])}
    assert {"Blend (eq. 8)", "Vertex inspector"} <= tabbed  # (hidden docks are not listed)
    for role, view in window.views.items():
        assert view.width() >= 0.95 * before[role], (role, view.width(), before[role])
