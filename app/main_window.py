"""The main window: two linked views, docks, menus, shortcuts, and the wiring between them."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from PySide6.QtCore import QCoreApplication, QSettings, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QActionGroup, QImage, QKeySequence, QUndoStack
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPushButton,
    QSlider,
    QSplitter,
    QToolBar,
    QVBoxLayout,
    QWidget,
)

from gmds_core import GMDSError, read_mesh
from gmds_core.shapes.demo_pair import ensure_demo_pair

from .accuracy_panel import AccuracyPanel
from .autosave import INTERVAL_MS, Autosave, autosave_folder
from .calculus_actions import CALCULUS_MENU, Calculus
from .camera_link import CameraLink
from .correspondence_view import COLOUR_MODES, CorrespondenceView
from .document import ROLES, Document
from .exporting import write_correspondence, write_png
from .jobs import AnalysisJob, OracleCache, SolveJob
from .level_view import LevelPanel
from .mask_brush import MaskBrush
from .mask_io import read_mask, write_mask
from .mesh_view import MeshView
from .params_panel import ParametersPanel
from .progress_panel import ProgressPanel
from .recent_files import RecentFiles
from .seed_tool import SeedTool
from .session import SESSION_SUFFIX, Session, read_session, write_session
from .solver_worker import JobRunner
from .truth_dialog import ask_truth_spec
from .truth_spec import TruthSpec
from .unsaved import ChangeTracker

__all__ = ["TOOLS", "MainWindow"]

MESH_FILTER = "Meshes (*.obj *.off *.ply *.stl);;All files (*)"
MASK_FILTER = "Mask files (*.txt *.npy);;All files (*)"
SESSION_FILTER = f"Sessions (*{SESSION_SUFFIX});;All files (*)"
#: tools and their menu names; "navigate" leaves the left button to the camera
TOOLS = {"navigate": "Navigate", "seeds": "Seed pairs", "paint": "Paint mask", "erase": "Erase mask"}


class MainWindow(QMainWindow):
    """The viewer.

    Parameters
    ----------
    settings : QSettings, optional
        Where the recent-files list lives (tests pass a temporary one); its
        ``autosave/folder`` value, if set, is where the autosave goes.
    assets : path-like
        Folder of the generated demo pair.
    autosave_dir : path-like, optional
        Folder of the autosave (default: the setting, else the per-user app-data folder).
    autosave_interval_ms : int
        Time between two autosaves while there are unsaved changes.

    Attributes
    ----------
    prompt_on_close : bool
        Ask Save / Discard / Cancel when closing with unsaved changes (a scripted
        ``--quit-when-done`` start turns it off).

    Signals
    -------
    job_ended(str)
        ``"finished"``, ``"cancelled"`` or ``"failed"`` after any background job, once idle.
    """

    job_ended = Signal(str)

    def __init__(
        self,
        settings: QSettings | None = None,
        assets: str | Path = "assets",
        autosave_dir: str | Path | None = None,
        autosave_interval_ms: int = INTERVAL_MS,
    ) -> None:
        super().__init__()
        self.setWindowTitle("GMDS viewer — correspondence between nonrigid surfaces")
        self.resize(1500, 900)
        self.setAcceptDrops(True)
        self.assets = Path(assets)
        self.document = Document(self)
        self.undo_stack = QUndoStack(self)
        self.views = {role: MeshView(role, self) for role in ROLES}
        # first of all listeners: the colour, level and calculus views draw on the new mesh
        self.document.mesh_changed.connect(self._show_mesh)
        splitter = QSplitter(Qt.Orientation.Horizontal)
        for role in ROLES:
            splitter.addWidget(self.views[role])
        self.setCentralWidget(splitter)
        self.camera_link = CameraLink(self.views["source"], self.views["target"])
        self.seed_tool = SeedTool(self.document, self.undo_stack, self.views)
        self.mask_brush = MaskBrush(self.document, self.undo_stack, self.views["source"])
        self.colours = CorrespondenceView(self.document, self.views)
        self.runner = JobRunner(self)
        self.oracles = OracleCache()
        settings = settings or QSettings("gmds", "viewer")
        self.recent = RecentFiles(settings)
        self.session_path: Path | None = None
        self.last_error: str | None = None
        self._error_box: QMessageBox | None = None
        self._previous_result = None
        self.tool = "navigate"
        self.actions: dict[str, QAction] = {}

        self.params = ParametersPanel()
        self.progress = ProgressPanel()
        self.level_panel = LevelPanel(self.document, self.views)
        self.accuracy = AccuracyPanel(self.document)
        self.calculus = Calculus(self)
        self._build_docks()
        self._build_actions()
        self._build_menus_and_toolbar()
        self._build_status_bar()
        self._connect()
        self.camera_link.set_linked(True)
        self.set_tool("navigate")
        self.prompt_on_close = True
        self._closed = False
        self.changes = ChangeTracker(self)
        self.autosave = Autosave(
            autosave_dir if autosave_dir is not None else autosave_folder(settings),
            self.current_session,
            self.changes.unsaved,
            autosave_interval_ms,
            self,
        )
        self.autosave.failed.connect(lambda text: self.progress.log(f"autosave failed: {text}"))

    # ------------------------------------------------------------- building
    def _build_docks(self) -> None:
        run_box = QWidget()
        layout = QVBoxLayout(run_box)
        layout.addWidget(self.params)
        self.run_button = QPushButton("Run (F5)")
        self.cancel_button = QPushButton("Cancel (Shift+F5)")
        self.cancel_button.setEnabled(False)
        layout.addWidget(self.run_button)
        layout.addWidget(self.cancel_button)
        layout.addStretch(1)
        docks = [
            ("Parameters", run_box, Qt.DockWidgetArea.LeftDockWidgetArea),
            ("Multiresolution levels", self.level_panel, Qt.DockWidgetArea.LeftDockWidgetArea),
            ("Accuracy", self.accuracy, Qt.DockWidgetArea.LeftDockWidgetArea),
            ("Progress and log", self.progress, Qt.DockWidgetArea.BottomDockWidgetArea),
        ] + self.calculus.docks()
        self.docks = {}
        for title, widget, area in docks:
            dock = QDockWidget(title, self)
            dock.setObjectName(title)
            dock.setWidget(widget)
            self.addDockWidget(area, dock)
            self.docks[title] = dock
        calculus = [self.docks[title] for title, _w, _a in self.calculus.docks()]
        for dock in calculus[1:]:
            self.tabifyDockWidget(calculus[0], dock)
        for dock in calculus:  # shown on first use (Calculus menu, View > Panels): the views keep their width
            dock.hide()
        self.progress.setMinimumHeight(170)

    def _action(
        self, name: str, text: str, slot, shortcuts=(), checkable: bool = False, tip: str = ""
    ) -> QAction:
        action = QAction(text, self)
        action.setObjectName(name)
        if shortcuts:
            action.setShortcuts([QKeySequence(s) for s in shortcuts])
            action.setShortcutContext(Qt.ShortcutContext.WindowShortcut)
        action.setCheckable(checkable)
        if tip:
            action.setStatusTip(tip)
        action.triggered.connect(slot)
        self.addAction(action)  # shortcuts work even while a view has the focus
        self.actions[name] = action
        return action

    def _build_actions(self) -> None:
        a = self._action
        a("open_source", "Open &Source Mesh…", lambda: self._ask_open_mesh("source"), ["Ctrl+O"])
        a("open_target", "Open &Target Mesh…", lambda: self._ask_open_mesh("target"), ["Ctrl+Shift+O"])
        a("open_demo", "Open &Demo Pair", self.open_demo, ["Ctrl+D"])
        a("open_session", "Open Sess&ion…", self._ask_open_session, ["Ctrl+Alt+O"])
        a("save_session", "Save Session", self._save_session_here, ["Ctrl+S"])
        a("save_session_as", "Save Session &As…", self._ask_save_session, ["Ctrl+Shift+S"])
        a("export", "&Export Correspondence (npz/CSV)…", self._ask_export, ["Ctrl+E"])
        a("screenshot", "Save Screens&hot…", self._ask_screenshot, ["F12"])
        a("clear_recent", "Clear Recent Files", self.recent.clear)
        a("quit", "&Quit", self.close, ["Ctrl+Q"])

        undo = self.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcuts([QKeySequence("Ctrl+Z")])
        redo = self.undo_stack.createRedoAction(self, "&Redo")
        redo.setShortcuts([QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")])
        for name, action in (("undo", undo), ("redo", redo)):
            self.addAction(action)
            self.actions[name] = action
        a("delete_seed", "&Delete Selected Seed", self.seed_tool.delete_selected, ["Delete", "Backspace"])
        a("clear_seeds", "C&lear All Seeds", self.seed_tool.clear, ["Ctrl+Shift+Delete"])
        a("fill_mask", "&Fill Mask (enclosed regions)", self.mask_brush.fill, ["Ctrl+Shift+F"])
        a("clear_mask", "Clear &Mask", self.mask_brush.clear, ["Ctrl+Shift+M"])
        a("load_mask", "Load Mask…", self._ask_load_mask, ["Ctrl+M"])
        a("save_mask", "Save Mask…", self._ask_save_mask, ["Ctrl+Alt+M"])
        a(
            "brush_bigger",
            "Bigger Brush",
            lambda: self.set_brush_radius(self.mask_brush.radius_fraction * 1.25),
            ["]"],
        )
        a(
            "brush_smaller",
            "Smaller Brush",
            lambda: self.set_brush_radius(self.mask_brush.radius_fraction / 1.25),
            ["["],
        )

        self.tool_group = QActionGroup(self)
        for name, key in zip(TOOLS, ("N", "S", "B", "E"), strict=True):
            action = a(
                f"tool_{name}", TOOLS[name], lambda _c=False, n=name: self.set_tool(n), [key], checkable=True
            )
            self.tool_group.addAction(action)

        a("run", "&Run", self.run, ["F5", "Ctrl+R"])
        a("cancel", "&Cancel", self.cancel, ["Shift+F5", "Ctrl+."])
        a("analyse", "Recompute &Views of the Result", self.analyse_result, ["Ctrl+Shift+R"])
        a("truth_none", "No Ground Truth", lambda: self.set_truth(None), checkable=True)
        a(
            "truth_identity",
            "Ground Truth: Identity (same vertex order)",
            lambda: self.set_truth("identity"),
            ["Ctrl+I"],
            checkable=True,
        )
        a("truth_file", "Ground Truth from File…", self._ask_truth_file, ["Ctrl+Shift+G"], checkable=True)
        self.truth_group = QActionGroup(self)
        for name in ("truth_none", "truth_identity", "truth_file"):
            self.truth_group.addAction(self.actions[name])

        self.mode_group = QActionGroup(self)
        for number, (mode, text) in enumerate(COLOUR_MODES.items(), start=1):
            action = a(
                f"mode_{mode}",
                text,
                lambda _c=False, m=mode: self.set_colour_mode(m),
                [str(number)],
                checkable=True,
            )
            self.mode_group.addAction(action)
        a("link_cameras", "&Link Cameras", self.camera_link.set_linked, ["L"], checkable=True)
        a("reset_cameras", "Reset Cameras", self.camera_link.reset, ["R", "Home"])
        a(
            "show_levels",
            "Show Levels on the Views",
            lambda checked: self.level_panel.show_box.setChecked(checked),
            ["V"],
            checkable=True,
        )
        self.level_panel.show_box.toggled.connect(
            lambda checked: self.actions["show_levels"].setChecked(checked)
        )
        a("prev_level", "Previous Level", lambda: self.level_panel.step(-1), ["PgUp", ","])
        a("next_level", "Next Level", lambda: self.level_panel.step(+1), ["PgDown", "."])
        self.calculus.build_actions()
        a("shortcuts", "&Keyboard Shortcuts", self._show_shortcuts, ["F1"])
        a("about", "&About", self._show_about)
        self.actions["show_levels"].setChecked(True)
        self.actions["mode_shape"].setChecked(True)
        self.actions["truth_none"].setChecked(True)

    def _build_menus_and_toolbar(self) -> None:
        bar = self.menuBar()
        menus = {
            "&File": [
                "open_source",
                "open_target",
                "open_demo",
                "-",
                "recent",
                "-",
                "open_session",
                "save_session",
                "save_session_as",
                "-",
                "export",
                "screenshot",
                "-",
                "quit",
            ],
            "&Edit": [
                "undo",
                "redo",
                "-",
                "delete_seed",
                "clear_seeds",
                "-",
                "fill_mask",
                "clear_mask",
                "load_mask",
                "save_mask",
                "brush_bigger",
                "brush_smaller",
            ],
            "&Tools": [f"tool_{name}" for name in TOOLS],
            "&Solve": ["run", "cancel", "analyse", "-", "truth_none", "truth_identity", "truth_file"],
            "&View": [f"mode_{mode}" for mode in COLOUR_MODES]
            + [
                "-",
                "link_cameras",
                "reset_cameras",
                "-",
                "show_levels",
                "prev_level",
                "next_level",
                "-",
                "docks",
            ],
            "&Calculus": list(CALCULUS_MENU),
            "&Help": ["shortcuts", "about"],
        }
        for title, names in menus.items():
            menu = bar.addMenu(title)
            for name in names:
                if name == "-":
                    menu.addSeparator()
                elif name == "recent":
                    self.recent_menu = menu.addMenu("Recent &Files")
                    self._fill_recent_menu()
                elif name == "docks":
                    panels = menu.addMenu("Panels")
                    for dock in self.docks.values():
                        panels.addAction(dock.toggleViewAction())
                else:
                    menu.addAction(self.actions[name])

        tools = QToolBar("Tools")
        tools.setObjectName("tools")
        self.addToolBar(tools)
        for name in TOOLS:
            tools.addAction(self.actions[f"tool_{name}"])
        tools.addSeparator()
        tools.addWidget(QLabel(" brush "))
        self.brush_slider = QSlider(Qt.Orientation.Horizontal)
        self.brush_slider.setRange(5, 200)  # thousandths of the mesh diagonal
        self.brush_slider.setValue(round(self.mask_brush.radius_fraction * 1000))
        self.brush_slider.setFixedWidth(110)
        self.brush_slider.setToolTip("Brush radius ([ and ])")
        self.brush_slider.valueChanged.connect(lambda v: self.set_brush_radius(v / 1000))
        tools.addWidget(self.brush_slider)
        tools.addAction(self.actions["fill_mask"])
        tools.addAction(self.actions["clear_mask"])
        tools.addSeparator()
        tools.addWidget(QLabel(" colour by "))
        self.mode_combo = QComboBox()
        for mode, text in COLOUR_MODES.items():
            self.mode_combo.addItem(text, mode)
        self.mode_combo.currentIndexChanged.connect(
            lambda i: self.set_colour_mode(self.mode_combo.itemData(i))
        )
        tools.addWidget(self.mode_combo)
        self.link_box = QCheckBox("link cameras")
        self.link_box.setChecked(True)
        self.link_box.toggled.connect(self.camera_link.set_linked)
        self.link_box.toggled.connect(self.actions["link_cameras"].setChecked)
        self.actions["link_cameras"].setChecked(True)
        self.actions["link_cameras"].toggled.connect(self.link_box.setChecked)
        tools.addWidget(self.link_box)
        tools.addSeparator()
        tools.addAction(self.actions["run"])
        tools.addAction(self.actions["cancel"])
        tools.addAction(self.actions["undo"])
        tools.addAction(self.actions["redo"])
        self.addToolBar(self.calculus.toolbar())

    def _build_status_bar(self) -> None:
        self.status_meshes = QLabel()
        self.status_edits = QLabel()
        self.status_tool = QLabel()
        for label in (self.status_meshes, self.status_edits, self.status_tool):
            self.statusBar().addPermanentWidget(label)
        self._update_status()

    def _connect(self) -> None:
        doc = self.document
        for view in self.views.values():
            view.pressed.connect(self._on_pressed)
            view.dragged.connect(self._on_dragged)
            view.released.connect(self._on_released)
            view.hovered.connect(self._on_hovered)
        doc.mesh_changed.connect(self._on_mesh_changed)
        doc.seeds_changed.connect(self._update_status)
        doc.mask_changed.connect(lambda _ids: self._update_status())
        doc.truth_changed.connect(self._on_truth_changed)
        for source in (self.seed_tool, self.mask_brush, self.colours):
            source.message.connect(self.show_message)
        self.run_button.clicked.connect(self.run)
        self.cancel_button.clicked.connect(self.cancel)
        self.recent.changed.connect(self._fill_recent_menu)
        self.runner.started.connect(self._on_job_started)
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_job_finished)
        self.runner.cancelled.connect(self._on_job_cancelled)
        self.runner.failed.connect(self._on_job_failed)
        self.runner.idle.connect(self._on_idle)
        self.actions["cancel"].setEnabled(False)

    # --------------------------------------------------------------- status
    def show_message(self, text: str) -> None:
        """A transient status-bar message."""
        self.statusBar().showMessage(text, 8000)

    def _update_status(self) -> None:
        parts = []
        for role in ROLES:
            mesh = self.document.mesh(role)
            parts.append(f"{role}: {mesh.name} ({mesh.n_vertices} v)" if mesh else f"{role}: none")
        self.status_meshes.setText("  |  ".join(parts))
        mask = self.document.mask
        masked = int(mask.sum()) if mask is not None else 0
        pending = " (+1 waiting for its target)" if self.document.pending_source is not None else ""
        self.status_edits.setText(f"  seeds: {len(self.document.seeds)}{pending}  mask: {masked} v")
        self.status_tool.setText(f"  tool: {TOOLS[self.tool]}")

    def show_error(self, title: str, text: str, details: str = "") -> None:
        """A readable, non-blocking error dialog; the text is also logged."""
        self.last_error = text
        self.progress.log(f"error: {text}")
        box = QMessageBox(QMessageBox.Icon.Warning, title, text, QMessageBox.StandardButton.Ok, self)
        if details:
            box.setDetailedText(details)
        box.setModal(False)
        box.show()
        if self._error_box is not None:
            self._error_box.close()
        self._error_box = box

    @property
    def error_box(self) -> QMessageBox | None:
        """The last error dialog shown (tests read and close it)."""
        return self._error_box

    # ---------------------------------------------------------------- files
    def open_mesh(self, role: str, path: str | Path) -> bool:
        """Read a mesh into a role; a bad file shows a dialog and leaves the view as it was."""
        path = Path(path)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                mesh = read_mesh(path)
        except (GMDSError, OSError) as exc:
            self.show_error("Cannot open mesh", str(exc))
            return False
        for warning in caught:
            self.progress.log(f"warning: {warning.message}")
        if self.runner.busy:
            self.runner.drop_queued()
            self.runner.cancel()
        was_saved = not self.changes.unsaved()
        self.document.set_mesh(role, mesh, path)
        if was_saved:  # a mesh opened into a saved state (its guessed truth, empty seeds) is no change
            self.changes.mark_saved()
        self.recent.add(role, path)
        self.progress.log(f"{role}: {path} ({mesh.n_vertices} vertices, {mesh.n_faces} faces)")
        return True

    def open_pair(self, source: str | Path, target: str | Path) -> bool:
        """Open a source and a target mesh."""
        return self.open_mesh("source", source) and self.open_mesh("target", target)

    def open_demo(self) -> bool:
        """Open the generated demo pair (written into ``assets/`` if missing)."""
        try:
            source, target = ensure_demo_pair(self.assets)
        except OSError as exc:
            self.show_error("Cannot write the demo pair", f"{self.assets}: {exc}")
            return False
        return self.open_pair(source, target)

    def _ask_open_mesh(self, role: str) -> None:
        path, _ = QFileDialog.getOpenFileName(self, f"Open {role} mesh", "", MESH_FILTER)
        if path:
            self.open_mesh(role, path)

    def _fill_recent_menu(self) -> None:
        self.recent_menu.clear()
        entries = self.recent.entries()
        for kind, path in entries:
            action = self.recent_menu.addAction(f"{kind}: {path.name}  —  {path.parent}")
            action.triggered.connect(lambda _c=False, k=kind, p=path: self.open_recent(k, p))
        if not entries:
            self.recent_menu.addAction("(none)").setEnabled(False)
        self.recent_menu.addSeparator()
        self.recent_menu.addAction(self.actions["clear_recent"])

    def open_recent(self, kind: str, path: Path) -> bool:
        """Open an entry of the recent-files list."""
        return self.open_session(path) if kind == "session" else self.open_mesh(kind, path)

    def dragEnterEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """Accept dragged files."""
        if event.mimeData().hasUrls():
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """Dropped files: a session opens; two meshes become source and target; one mesh goes to
        the view it was dropped on."""
        paths = [Path(url.toLocalFile()) for url in event.mimeData().urls() if url.isLocalFile()]
        if not paths:
            return
        event.acceptProposedAction()
        self.drop_files(paths, event.position().toPoint())

    def drop_files(self, paths: list[Path], position=None) -> None:
        """Open dropped files (``position`` in window coordinates picks the view for one mesh)."""
        sessions = [p for p in paths if p.suffix == SESSION_SUFFIX]
        if sessions:
            self.open_session(sessions[0])
        elif len(paths) >= 2:
            self.open_pair(paths[0], paths[1])
        else:
            role = "target" if self.document.mesh("source") is not None else "source"
            if position is not None:
                for name, view in self.views.items():
                    if view.geometry().contains(view.parentWidget().mapFrom(self, position)):
                        role = name
            self.open_mesh(role, paths[0])

    # ---------------------------------------------------------------- tools
    def set_tool(self, tool: str) -> None:
        """Activate a tool: navigate, seeds, paint or erase."""
        self.tool = tool
        self.actions[f"tool_{tool}"].setChecked(True)
        self.seed_tool.active = tool == "seeds"
        self.mask_brush.mode = tool if tool in ("paint", "erase") else None
        self.views["source"].capture_left = tool != "navigate"
        self.views["target"].capture_left = tool == "seeds"
        if self.mask_brush.mode is None:
            self.views["source"].remove_overlay("brush")
        hints = {
            "navigate": "left drag rotates, right drag zooms, middle drag pans; hover to see a point's image",
            "seeds": "click a source point, then its match on the target; drag a seed to move it",
            "paint": "left drag paints the lip mask on the source ([ and ] resize the brush)",
            "erase": "left drag erases the mask on the source",
        }
        self.show_message(hints[tool])
        self._update_status()

    def set_brush_radius(self, fraction: float) -> None:
        """Brush radius as a share of the source's diagonal (clamped to 0.5 %..20 %)."""
        self.mask_brush.radius_fraction = float(np.clip(fraction, 0.005, 0.2))
        self.brush_slider.blockSignals(True)
        self.brush_slider.setValue(round(self.mask_brush.radius_fraction * 1000))
        self.brush_slider.blockSignals(False)
        self.show_message(f"brush radius {100 * self.mask_brush.radius_fraction:.1f} % of the diagonal")

    def _on_pressed(self, role: str, vertex: int, position) -> None:
        self.seed_tool.on_pressed(role, vertex, position)
        self.mask_brush.on_pressed(role, vertex, position)

    def _on_dragged(self, role: str, vertex: int, position) -> None:
        self.seed_tool.on_dragged(role, vertex, position)
        self.mask_brush.on_dragged(role, vertex, position)

    def _on_released(self, role: str) -> None:
        self.seed_tool.on_released(role)
        self.mask_brush.on_released(role)

    def _on_hovered(self, role: str, vertex: int, position) -> None:
        if self.mask_brush.mode is not None:
            self.mask_brush.show_cursor(role, vertex, position)
        elif self.document.analysis is not None:
            self.colours.on_hovered(role, vertex, position)

    # ------------------------------------------------------------------ mask
    def load_mask(self, path: str | Path) -> bool:
        """Read a mask file into the source mask (one undo step)."""
        source = self.document.mesh("source")
        if source is None:
            self.show_error("Cannot load mask", "open a source mesh first")
            return False
        try:
            mask = read_mask(path, source.n_vertices)
        except GMDSError as exc:
            self.show_error("Cannot load mask", str(exc))
            return False
        self.mask_brush.load(mask, Path(path).name)
        return True

    def save_mask(self, path: str | Path) -> bool:
        """Write the source mask (ids one a line, or .npy)."""
        if self.document.mask is None:
            self.show_error("Cannot save mask", "open a source mesh first")
            return False
        try:
            write_mask(path, self.document.mask)
        except OSError as exc:
            self.show_error("Cannot save mask", f"{path}: {exc}")
            return False
        self.progress.log(f"mask of {int(self.document.mask.sum())} vertices written to {path}")
        return True

    def _ask_load_mask(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Load mask", "", MASK_FILTER)
        if path:
            self.load_mask(path)

    def _ask_save_mask(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save mask", "mask.txt", MASK_FILTER)
        if path:
            self.save_mask(path)

    # ----------------------------------------------------------------- truth
    def set_truth(self, spec: TruthSpec | str | None) -> bool:
        """Use a ground truth (a :class:`TruthSpec`, ``"identity"``, a vertex map's path) or none."""
        try:
            self.document.set_truth(spec)
        except GMDSError as exc:
            self.show_error("Cannot use this ground truth", str(exc))
            self._on_truth_changed()
            return False
        return True

    def _ask_truth_file(self) -> None:
        doc = self.document
        spec = ask_truth_spec(self, doc.path("source"), doc.path("target"), self.progress.log)
        if spec is not None:
            self.set_truth(spec)
        else:
            self._on_truth_changed()

    def _on_truth_changed(self) -> None:
        spec = self.document.truth_spec
        name = "truth_none" if spec is None else "truth_identity" if spec.kind == "identity" else "truth_file"
        self.actions[name].setChecked(True)
        if spec is not None:
            self.progress.log(f"ground truth: {spec}")
        result, analysis = self.document.result, self.document.analysis
        if result is not None and analysis is not None and analysis.truth is not self.document.truth:
            self.analyse_result()

    # ----------------------------------------------------------------- solve
    def run(self) -> bool:
        """Start a solve with the current seeds, mask and parameters; False if the input is invalid."""
        try:
            options = self.params.options()
            problem = self.document.problem()
        except GMDSError as exc:
            self.show_error("Cannot run", str(exc))
            return False
        self.document.set_options(options)
        self._previous_result = (self.document.result, self.document.analysis, self.document.result_partial)
        job = SolveJob(problem, options, self.oracles, self.document.truth)
        self.oracles.forget((problem.source, problem.target))
        self.runner.start(job)
        return True

    def analyse_result(self) -> None:
        """Recompute patches, dense map, distortion and error of the current result."""
        result = self.document.result
        if result is None:
            self.show_message("no result to analyse: press Run (F5)")
            return
        meshes = (self.document.mesh("source"), self.document.mesh("target"))
        self.document.set_analysis(result, None)
        self.runner.start(
            AnalysisJob(result, meshes, self.document.options, self.oracles, self.document.truth)
        )

    def cancel(self) -> None:
        """Stop the running job at its next iteration."""
        self.runner.drop_queued()
        self.runner.cancel()
        if self.runner.busy:
            self.progress.log("cancelling at the next iteration")

    def _on_job_started(self, job) -> None:
        self.actions["cancel"].setEnabled(True)
        self.cancel_button.setEnabled(True)
        self.progress.start(self.document.options.max_iterations, job.kind)
        if job.kind == "solve":
            self.document.set_result(None)
            self.progress.log(
                f"run: {self.document.options.n_samples} samples, {self.document.options.levels} levels, "
                f"{len(self.document.seeds)} seed pairs, "
                f"{int(self.document.mask.sum()) if self.document.mask is not None else 0} masked vertices"
            )

    def _on_progress(self, reports) -> None:
        self.progress.add_reports(reports)
        latest = reports[-1]
        if latest.points is not None and self.runner.job is not None and self.runner.job.kind == "solve":
            self.document.set_live(latest)

    def _on_job_finished(self, job) -> None:
        self.progress.finish("done")
        self._last_outcome = "finished"
        if job.kind == "sequence":
            self.calculus.sequence_ended(job, "finished")
            return
        if job.kind == "solve":
            corr = job.correspondence
            self.document.set_result(corr, job.analysis)
            self.progress.log(
                f"done: {len(corr.source_vertices)} points, stress {corr.stress:.4g}, "
                f"distortion {corr.distortion:.4g}, {len(corr.levels)} levels"
            )
            if corr.quality is not None:
                self.progress.log(corr.quality.summary())
                if corr.quality.doubtful:
                    self.show_message("The map is doubtful: see the Accuracy panel")
        else:
            self.document.set_analysis(job.correspondence, job.analysis)
            self.progress.log("views of the result recomputed")
        report = job.analysis.error_report if job.analysis is not None else None
        if report is not None:
            self.progress.log("; ".join(report.lines()[:2]))
        self._last_outcome = "finished"

    def _keep_last_good_state(self, job) -> None:
        if job.kind != "solve":
            return
        if job.correspondence is not None:
            self.document.set_result(job.correspondence, None)
        elif job.partial() is not None:
            self.document.set_result(job.partial(), None, partial=True)
        elif self._previous_result is not None:
            self.document.set_result(*self._previous_result)

    def _on_job_cancelled(self, job) -> None:
        self.progress.finish("cancelled")
        self.progress.log(f"{job.kind} cancelled; the last good state is kept")
        self._keep_last_good_state(job)
        self._last_outcome = "cancelled"
        if job.kind == "sequence":
            self.calculus.sequence_ended(job, "cancelled")

    def _on_job_failed(self, job, exc, details: str) -> None:
        self.progress.finish("failed")
        self._keep_last_good_state(job)
        text = str(exc) if isinstance(exc, GMDSError) else f"{type(exc).__name__}: {exc}"
        self.show_error("The solver stopped with an error", text, details)
        self._last_outcome = "failed"
        if job.kind == "sequence":
            self.calculus.sequence_ended(job, "failed")

    def _on_idle(self) -> None:
        self.actions["cancel"].setEnabled(False)
        self.cancel_button.setEnabled(False)
        self.job_ended.emit(getattr(self, "_last_outcome", "finished"))

    # ----------------------------------------------------------- view modes
    def set_colour_mode(self, mode: str) -> None:
        """Colour both surfaces by shape, patches, dense map, distortion or error."""
        self.colours.set_mode(mode)
        self.calculus.blend.redraw()
        self.actions[f"mode_{mode}"].setChecked(True)
        index = self.mode_combo.findData(mode)
        if self.mode_combo.currentIndex() != index:
            self.mode_combo.setCurrentIndex(index)

    def _show_mesh(self, role: str) -> None:
        mesh = self.document.mesh(role)
        self.views[role].set_mesh(mesh, f"{role}: {mesh.name} ({mesh.n_vertices} vertices)" if mesh else role)

    def _on_mesh_changed(self, role: str) -> None:
        self.undo_stack.clear()  # the old edits refer to the old mesh
        self.camera_link.reset()
        self._update_status()

    # -------------------------------------------------------------- sessions
    def current_session(self) -> Session:
        """The document as a :class:`Session`."""
        doc = self.document
        try:
            options = self.params.options()
        except GMDSError:
            options = doc.options
        return Session(
            source_path=doc.path("source"),
            target_path=doc.path("target"),
            seeds=doc.seeds,
            mask=None if doc.mask is None else np.array(doc.mask),
            options=options,
            result=doc.result,
            truth=None if doc.truth_spec is None else doc.truth_spec.to_meta(),
            colour_mode=self.colours.mode,
        )

    def save_session(self, path: str | Path) -> bool:
        """Write the session file atomically."""
        path = Path(path)
        try:
            write_session(path, self.current_session())
        except (OSError, GMDSError) as exc:
            self.show_error("Cannot save the session", f"{path}: {exc}")
            return False
        self.session_path = path
        self.changes.mark_saved()
        self.recent.add("session", path)
        self.progress.log(f"session saved to {path}")
        self.show_message(f"session saved to {path}")
        return True

    def open_session(self, path: str | Path, recovered: bool = False) -> bool:
        """Read a session: meshes, seeds, mask, parameters and result.

        With ``recovered`` (an autosave), the state counts as unsaved and the file is neither
        the session to save into nor a recent file.
        """
        path = Path(path)
        try:
            session = read_session(path)
            meshes = {}
            for role, mesh_path in (("source", session.source_path), ("target", session.target_path)):
                if mesh_path is not None:
                    with warnings.catch_warnings(record=True):
                        warnings.simplefilter("always")
                        meshes[role] = (read_mesh(mesh_path), mesh_path)
        except GMDSError as exc:
            self.show_error("Cannot open the session", str(exc))
            return False
        self.runner.drop_queued()
        self.runner.cancel()
        for role, (mesh, mesh_path) in meshes.items():
            self.document.set_mesh(role, mesh, mesh_path)
        try:
            if session.mask is not None:
                self.document.set_mask(session.mask)
            self.document.set_seeds(session.seeds)
            if session.truth is not None:
                self.document.set_truth(session.truth)
            if session.result is not None:
                self._check_result_fits(session.result)
        except GMDSError as exc:
            self.show_error("The session does not fit its meshes", f"{path}: {exc}")
            return False
        self.params.set_options(session.options)
        self.document.set_options(session.options)
        self.set_colour_mode(session.colour_mode if session.colour_mode in COLOUR_MODES else "shape")
        if session.result is not None:
            self.document.set_result(session.result)
        if recovered:
            self.session_path = None
            self.changes.mark_unsaved()
            self.progress.log(f"autosaved session {path} recovered")
        else:
            self.session_path = path
            self.changes.mark_saved()
            self.recent.add("session", path)
            self.progress.log(f"session {path} opened")
        if session.result is not None:
            self.analyse_result()
        return True

    def ask_save_changes(self) -> str:
        """Ask what to do with unsaved changes: ``"save"``, ``"discard"`` or ``"cancel"``."""
        buttons = QMessageBox.StandardButton
        answer = QMessageBox.question(
            self,
            "Unsaved changes",
            "The session has unsaved changes (seeds, mask, parameters or result). Save them?",
            buttons.Save | buttons.Discard | buttons.Cancel,
            buttons.Save,
        )
        return {buttons.Save: "save", buttons.Discard: "discard"}.get(answer, "cancel")

    def ask_recover(self, path: Path) -> bool:
        """Ask whether to open the autosave a killed run left behind."""
        buttons = QMessageBox.StandardButton
        answer = QMessageBox.question(
            self,
            "Recover the last session?",
            f"The viewer did not close normally last time. Open the autosaved session?\n{path}",
            buttons.Open | buttons.Discard,
            buttons.Open,
        )
        return answer == buttons.Open

    def offer_recovery(self) -> bool:
        """If an autosave is left from a killed run, offer to open it; True if it was opened.

        A declined autosave is deleted; one that cannot be read is left in place (named in
        the error dialog).
        """
        path = self.autosave.path
        if not self.autosave.exists():
            return False
        if not self.ask_recover(path):
            path.unlink(missing_ok=True)
            return False
        return self.open_session(path, recovered=True)

    def _check_result_fits(self, corr) -> None:
        source, target = self.document.mesh("source"), self.document.mesh("target")
        if (
            corr.source_vertices.max() >= source.n_vertices
            or corr.target_points.faces.max() >= target.n_faces
        ):
            raise GMDSError("its result refers to vertices or faces the meshes do not have")

    def _save_session_here(self) -> None:
        if self.session_path is None:
            self._ask_save_session()
        else:
            self.save_session(self.session_path)

    def _ask_save_session(self) -> None:
        path, _ = QFileDialog.getSaveFileName(
            self, "Save session", f"session{SESSION_SUFFIX}", SESSION_FILTER
        )
        if path:
            self.save_session(path if path.endswith(SESSION_SUFFIX) else path + SESSION_SUFFIX)

    def _ask_open_session(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Open session", "", SESSION_FILTER)
        if path:
            self.open_session(path)

    # --------------------------------------------------------------- export
    def export_correspondence(self, path: str | Path) -> bool:
        """Write the result as the core's npz, or as CSV for a ``.csv`` path."""
        corr = self.document.result
        if corr is None:
            self.show_error("Nothing to export", "run the solver first (F5)")
            return False
        try:
            write_correspondence(path, corr, self.document.mesh("source"), self.document.mesh("target"))
        except (OSError, GMDSError) as exc:
            self.show_error("Cannot export", f"{path}: {exc}")
            return False
        self.progress.log(f"correspondence written to {path}")
        return True

    def _ask_export(self) -> None:
        path, _ = QFileDialog.getSaveFileName(
            self, "Export correspondence", "correspondence.npz", "NumPy archive (*.npz);;CSV (*.csv)"
        )
        if path:
            self.export_correspondence(path)

    def grab_image(self) -> np.ndarray:
        """(H, W, 3) uint8: the whole window, with both 3D views pasted in."""
        image = self.grab().toImage().convertToFormat(QImage.Format.Format_RGB888)
        width, height = image.width(), image.height()
        stride = image.bytesPerLine()
        pixels = np.frombuffer(image.constBits(), dtype=np.uint8, count=stride * height)
        out = pixels.reshape(height, stride)[:, : 3 * width].reshape(height, width, 3).copy()
        ratio = self.devicePixelRatioF()
        for view in self.views.values():
            shot = view.screenshot()
            corner = view.plotter.interactor.mapTo(self, view.plotter.interactor.rect().topLeft())
            y0, x0 = round(corner.y() * ratio), round(corner.x() * ratio)
            h = min(shot.shape[0], height - y0)
            w = min(shot.shape[1], width - x0)
            out[y0 : y0 + h, x0 : x0 + w] = shot[:h, :w]
        return out

    def save_screenshot(self, path: str | Path) -> bool:
        """Write the window (with both views) as PNG."""
        try:
            write_png(path, self.grab_image())
        except OSError as exc:
            self.show_error("Cannot save the screenshot", f"{path}: {exc}")
            return False
        self.progress.log(f"screenshot written to {path}")
        return True

    def _ask_screenshot(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "gmds.png", "PNG (*.png)")
        if path:
            self.save_screenshot(path)

    # ------------------------------------------------------------------ help
    def _show_shortcuts(self) -> None:
        rows = []
        for action in self.actions.values():
            keys = ", ".join(s.toString() for s in action.shortcuts())
            if keys:
                rows.append(f"<tr><td>{action.text().replace('&', '')}</td><td><b>{keys}</b></td></tr>")
        box = QMessageBox(
            QMessageBox.Icon.Information,
            "Keyboard shortcuts",
            "<table>" + "".join(rows) + "</table>",
            QMessageBox.StandardButton.Ok,
            self,
        )
        box.setModal(False)
        box.show()
        self._help_box = box

    def _show_about(self) -> None:
        QMessageBox.about(
            self,
            "About",
            "GMDS viewer: Bronstein, Bronstein & Kimmel, "
            "Calculus of Nonrigid Surfaces for Geometry and Texture Manipulation (TVCG 2007).",
        )

    def showEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """On the first show, give the calculus docks a narrow column (the views get the rest)."""
        super().showEvent(event)
        if not getattr(self, "_docks_sized", False):
            self._docks_sized = True
            first = self.docks[self.calculus.docks()[0][0]]
            # after the first layout pass, or the docks' size hints win again
            QTimer.singleShot(0, lambda: self.resizeDocks([first], [340], Qt.Orientation.Horizontal))

    def closeEvent(self, event) -> None:  # noqa: N802 (Qt API)
        """Ask about unsaved changes, stop the worker, remove the autosave, release the render windows."""
        if not self._closed and self.prompt_on_close and self.changes.unsaved():
            answer = self.ask_save_changes()
            if answer == "save":
                self._save_session_here()
            if answer == "cancel" or (answer == "save" and self.changes.unsaved()):
                event.ignore()  # cancelled, or the save failed or was cancelled: keep the window
                return
        self._closed = True
        if self.runner.shutdown(60000):
            # deliver the ended job's last reports and ending now, while the views still exist
            QCoreApplication.sendPostedEvents(self.runner)
        else:
            self.progress.log("the worker did not stop in time")
        self.autosave.remove()
        self.calculus.sequence.set_playing(False)
        for view in (*self.views.values(), self.calculus.sequence.view):
            view.close_plotter()
        super().closeEvent(event)
