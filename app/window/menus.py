"""Menu actions declared as data: one :class:`ActionSpec` a row, made into ``QAction`` by one function.

The window's menus are :data:`WINDOW_MENUS`; the Calculus controller declares its own rows
the same way. A handler is named by its attribute path from the object that owns the rows
(``"seed_tool.delete_selected"`` on the window), so a table holds no code.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import attrgetter

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QActionGroup, QKeySequence
from PySide6.QtWidgets import QMainWindow, QMenu

from ..views.correspondence_view import COLOUR_MODES

__all__ = [
    "DOCKS",
    "RECENT",
    "SEPARATOR",
    "TOOLS",
    "WINDOW_EXTRA_ACTIONS",
    "WINDOW_MENUS",
    "ActionSpec",
    "add_actions",
    "fill_menu",
    "refresh_enabled",
]

#: tools and their menu names; "navigate" leaves the left button to the camera
TOOLS = {"navigate": "Navigate", "seeds": "Seed pairs", "paint": "Paint mask", "erase": "Erase mask"}
#: menu rows that are not actions: a separator, the recent-files submenu, the dock toggles
SEPARATOR, RECENT, DOCKS = "-", "recent", "docks"


@dataclass(frozen=True)
class ActionSpec:
    """One menu action.

    Attributes
    ----------
    name : str
        Key in ``window.actions`` (and the action's object name).
    text : str
        Menu text (``&`` marks the mnemonic).
    handler : str
        Attribute path, from the owner of the row, of what the action calls.
    shortcuts : tuple of str
    args : tuple or None
        Arguments of the handler; None calls it with the checked state (checkable actions) or
        as the ``triggered`` signal calls a slot.
    checkable : bool
    group : str or None
        Name of the exclusive group the action is in (one checked at a time).
    enabled_when : str or None
        Attribute path, from the owner, of a bool saying whether the action is enabled
        (read by :func:`refresh_enabled`); None for always.
    tip : str
        Status-bar tip.
    """

    name: str
    text: str
    handler: str
    shortcuts: tuple[str, ...] = ()
    args: tuple | None = None
    checkable: bool = False
    group: str | None = None
    enabled_when: str | None = None
    tip: str = ""


def add_actions(
    window: QMainWindow,
    owner: object,
    rows,
    actions: dict[str, QAction],
    groups: dict[str, QActionGroup],
    made_elsewhere: dict[str, QAction] | None = None,
) -> None:
    """Create the actions of the :class:`ActionSpec` rows on ``window``, in order.

    Parameters
    ----------
    window : QMainWindow
        Holds the actions, so their shortcuts work while a view has the focus.
    owner : object
        What the rows' handler and enabled-when paths start from.
    rows : iterable of ActionSpec or str
    actions : dict of str to QAction
        Filled with the new actions by name.
    groups : dict of str to QActionGroup
        Exclusive groups by name, created when first named.
    made_elsewhere : dict of str to QAction, optional
        Actions of str rows made by someone else (the undo stack's), added to ``window`` and
        ``actions`` in their row's place; other str rows are skipped.
    """
    for spec in rows:
        if not isinstance(spec, ActionSpec):
            if made_elsewhere and spec in made_elsewhere:
                window.addAction(made_elsewhere[spec])
                actions[spec] = made_elsewhere[spec]
            continue
        action = QAction(spec.text, window)
        action.setObjectName(spec.name)
        if spec.shortcuts:
            action.setShortcuts([QKeySequence(s) for s in spec.shortcuts])
            action.setShortcutContext(Qt.ShortcutContext.WindowShortcut)
        action.setCheckable(spec.checkable)
        if spec.tip:
            action.setStatusTip(spec.tip)
        handler = attrgetter(spec.handler)(owner)
        if spec.args is not None:
            action.triggered.connect(lambda _checked=False, h=handler, a=spec.args: h(*a))
        elif spec.checkable:  # the checked state, even to a Qt method (a bound C++ slot gets no argument)
            action.triggered.connect(lambda checked, h=handler: h(checked))
        else:
            action.triggered.connect(handler)
        if spec.group is not None:
            if spec.group not in groups:
                groups[spec.group] = QActionGroup(window)
            groups[spec.group].addAction(action)
        if spec.enabled_when is not None:
            action.setProperty("enabled_when", spec.enabled_when)
        window.addAction(action)
        actions[spec.name] = action


def refresh_enabled(owner: object, actions: dict[str, QAction]) -> None:
    """Enable or disable every action that has an enabled-when path, from ``owner``'s state."""
    for action in actions.values():
        path = action.property("enabled_when")
        if path:
            action.setEnabled(bool(attrgetter(path)(owner)))


def fill_menu(menu: QMenu, rows, actions: dict[str, QAction], special: dict[str, object]) -> None:
    """Add the rows to a menu: actions by name, separators, and the special rows (a callable each)."""
    for row in rows:
        name = row.name if isinstance(row, ActionSpec) else row
        if name == SEPARATOR:
            menu.addSeparator()
        elif name in special:
            special[name](menu)
        else:
            menu.addAction(actions[name])


def _colour_modes() -> tuple[ActionSpec, ...]:
    return tuple(
        ActionSpec(f"mode_{mode}", text, "set_colour_mode", (str(number),), (mode,), True, "colour_mode")
        for number, (mode, text) in enumerate(COLOUR_MODES.items(), start=1)
    )


#: the window's menus, in order; a str row is a separator, a special row, or an action made elsewhere
WINDOW_MENUS: dict[str, tuple[ActionSpec | str, ...]] = {
    "&File": (
        ActionSpec("open_source", "Open &Source Mesh…", "_ask_open_mesh", ("Ctrl+O",), ("source",)),
        ActionSpec("open_target", "Open &Target Mesh…", "_ask_open_mesh", ("Ctrl+Shift+O",), ("target",)),
        ActionSpec("open_demo", "Open &Demo Pair", "open_demo", ("Ctrl+D",)),
        SEPARATOR,
        RECENT,
        SEPARATOR,
        ActionSpec("open_session", "Open Sess&ion…", "_ask_open_session", ("Ctrl+Alt+O",)),
        ActionSpec("save_session", "Save Session", "_save_session_here", ("Ctrl+S",)),
        ActionSpec("save_session_as", "Save Session &As…", "_ask_save_session", ("Ctrl+Shift+S",)),
        SEPARATOR,
        ActionSpec("export", "&Export Correspondence (npz/CSV)…", "_ask_export", ("Ctrl+E",)),
        ActionSpec("screenshot", "Save Screens&hot…", "_ask_screenshot", ("F12",)),
        SEPARATOR,
        ActionSpec("quit", "&Quit", "close", ("Ctrl+Q",)),
    ),
    "&Edit": (
        "undo",
        "redo",
        SEPARATOR,
        ActionSpec(
            "delete_seed", "&Delete Selected Seed", "seed_tool.delete_selected", ("Delete", "Backspace")
        ),
        ActionSpec("clear_seeds", "C&lear All Seeds", "seed_tool.clear", ("Ctrl+Shift+Delete",)),
        ActionSpec("cancel_seed", "Cancel the Waiting Seed Click", "seed_tool.cancel", ("Esc",),
                   tip="Forget a source click that waits for its target (or drop the selected seed)"),
        SEPARATOR,
        ActionSpec("fill_mask", "&Fill Mask (enclosed regions)", "mask_brush.fill", ("Ctrl+Shift+F",)),
        ActionSpec("clear_mask", "Clear &Mask", "mask_brush.clear", ("Ctrl+Shift+M",)),
        ActionSpec("load_mask", "Load Mask…", "_ask_load_mask", ("Ctrl+M",)),
        ActionSpec("save_mask", "Save Mask…", "_ask_save_mask", ("Ctrl+Alt+M",)),
        ActionSpec("brush_bigger", "Bigger Brush", "_scale_brush", ("]",), (1.25,)),
        ActionSpec("brush_smaller", "Smaller Brush", "_scale_brush", ("[",), (1 / 1.25,)),
    ),
    "&Tools": tuple(
        ActionSpec(f"tool_{name}", text, "set_tool", (key,), (name,), True, "tool")
        for (name, text), key in zip(TOOLS.items(), ("N", "S", "B", "E"), strict=True)
    ),
    "&Solve": (
        ActionSpec("run", "&Run", "run", ("F5", "Ctrl+R")),
        ActionSpec("cancel", "&Cancel", "cancel", ("Shift+F5", "Ctrl+."), enabled_when="runner.busy"),
        ActionSpec("analyse", "Recompute &Views of the Result", "analyse_result", ("Ctrl+Shift+R",)),
        SEPARATOR,
        ActionSpec("truth_none", "No Ground Truth", "set_truth", (), (None,), True, "truth"),
        ActionSpec(
            "truth_identity",
            "Ground Truth: Identity (same vertex order)",
            "set_truth",
            ("Ctrl+I",),
            ("identity",),
            True,
            "truth",
        ),
        ActionSpec(
            "truth_file", "Ground Truth from File…", "_ask_truth_file", ("Ctrl+Shift+G",), (), True, "truth"
        ),
    ),
    "&View": _colour_modes()
    + (
        SEPARATOR,
        ActionSpec("link_cameras", "&Link Cameras", "camera_link.set_linked", ("L",), checkable=True),
        ActionSpec("reset_cameras", "Reset Cameras", "camera_link.reset", ("R", "Home")),
        SEPARATOR,
        ActionSpec(
            "show_levels",
            "Show Levels on the Views",
            "level_panel.show_box.setChecked",
            ("V",),
            checkable=True,
        ),
        ActionSpec("prev_level", "Previous Level", "level_panel.step", ("PgUp", ","), (-1,)),
        ActionSpec("next_level", "Next Level", "level_panel.step", ("PgDown", "."), (+1,)),
        SEPARATOR,
        DOCKS,
    ),
    "&Calculus": (),  # filled with the Calculus controller's rows
    "&Help": (
        ActionSpec("shortcuts", "&Keyboard Shortcuts", "_show_shortcuts", ("F1",)),
        ActionSpec("about", "&About", "_show_about"),
    ),
}
#: actions in no menu (the recent-files submenu shows it below its entries)
WINDOW_EXTRA_ACTIONS = (ActionSpec("clear_recent", "Clear Recent Files", "recent.clear"),)
