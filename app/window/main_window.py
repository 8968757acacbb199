"""The main window: two linked views, docks, menus, toolbar and status bar, and the wiring between them.

Its commands live in parts of their own (:mod:`.file_commands`, :mod:`.session_commands`,
:mod:`.export_commands`, :mod:`.help_commands`); its menus are the data of :mod:`.menus`;
each background job applies its own outcome (see :mod:`app.jobs`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtCore import QCoreApplication, QSettings, Qt, Signal
from PySide6.QtGui import QAction, QActionGroup, QKeySequence, QUndoStack
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDialog,
    QDockWidget,
    QDoubleSpinBox,
    QLabel,
    QMainWindow,
    QMenu,
    QMessageBox,
    QPushButton,
    QSlider,
    QSplitter,
    QToolBar,
    QVBoxLayout,
    QWidget,
)

from gmds_core import GMDSError

from ..files.autosave import INTERVAL_MS, Autosave, autosave_folder
from ..files.recent_files import RecentFiles
from ..jobs.analysis_job import AnalysisJob
from ..jobs.job_runner import JobRunner
from ..jobs.oracle_cache import OracleCache
from ..jobs.solve_job import SolveJob
from ..model.document import ROLES, Document
from ..model.truth_spec import TruthSpec
from ..model.unsaved import ChangeTracker
from ..panels.accuracy_panel import AccuracyPanel
from ..panels.params_panel import ParametersPanel
from ..panels.progress_panel import ProgressPanel
from ..panels.truth_dialog import ask_truth_spec
from ..tools.mask_brush import MaskBrush
from ..tools.pointer_routing import PointerRouting
from ..tools.seed_tool import SeedTool
from ..views.camera_link import CameraLink
from ..views.correspondence_view import COLOUR_MODES, CorrespondenceView
from ..views.level_view import LevelPanel
from ..views.mesh_view import MeshView
from .calculus_actions import CALCULUS_ACTIONS, Calculus
from .export_commands import ExportCommands
from .file_commands import FileCommands
from .help_commands import HelpCommands
from .inspect_actions import INSPECT_ACTIONS, Inspector
from .menus import (
    DOCKS,
    RECENT,
    TOOLS,
    WINDOW_EXTRA_ACTIONS,
    WINDOW_MENUS,
    add_actions,
    fill_menu,
    refresh_enabled,
)
from .session_commands import SessionCommands
from .window_title import WindowTitle

__all__ = ["TOOLS", "MainWindow"]

#: status-bar hint of each tool
TOOL_HINTS = {
    "navigate": "left drag rotates, right drag zooms, middle drag pans; hover to see a point's image",
    "seeds": "click a source point, then its match on the target; drag a seed to move it",
    "paint": "left drag paints the lip mask on the source ([ and ] resize the brush)",
    "erase": "left drag erases the mask on the source",
}


class MainWindow(FileCommands, SessionCommands, ExportCommands, HelpCommands, QMainWindow):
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
    session_path : Path or None
        The session file Ctrl+S writes (None: it asks).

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
        self._help_box: QDialog | None = None
        self._last_outcome = "finished"
        self._closed = False
        self.prompt_on_close = True
        self.tool = "navigate"
        self.actions: dict[str, QAction] = {}
        self.action_groups: dict[str, QActionGroup] = {}

        self.params = ParametersPanel()
        self.progress = ProgressPanel()
        self.level_panel = LevelPanel(self.document, self.views)
        self.accuracy = AccuracyPanel(self.document)
        self.calculus = Calculus(self)
        self.inspector = Inspector(self, settings)
        self.run_button = QPushButton("Run (F5)")
        self.cancel_button = QPushButton("Cancel (Shift+F5)")
        self.docks = self._build_docks()
        self._build_actions()
        self.recent_menu = QMenu("Recent &Files", self)
        self._build_menus()
        self.inspector.place_in_file_menu()
        self.brush_slider = QSlider(Qt.Orientation.Horizontal)
        self.mode_combo = QComboBox()
        #: top of the colour bar of the distortion and error modes (fixed, so results compare by colour)
        self.range_box = QDoubleSpinBox()
        self.link_box = QCheckBox("link cameras")
        self._build_toolbar()
        self.status_meshes, self.status_edits, self.status_tool = QLabel(), QLabel(), QLabel()
        self._build_status_bar()
        self.pointer = PointerRouting(
            self.views, self.seed_tool, self.mask_brush, self.colours, self.document
        )
        self._connect()
        self.camera_link.set_linked(True)
        self.set_tool("navigate")
        self.changes = ChangeTracker(self)
        self.title = WindowTitle(self)
        self.autosave = Autosave(
            autosave_dir if autosave_dir is not None else autosave_folder(settings),
            self.current_session,
            self.changes.unsaved,
            autosave_interval_ms,
            self,
        )
        self.autosave.failed.connect(lambda text: self.progress.log(f"autosave failed: {text}"))

    # ------------------------------------------------------------- building
    def _build_docks(self) -> dict[str, QDockWidget]:
        run_box = QWidget()
        layout = QVBoxLayout(run_box)
        layout.addWidget(self.params)
        self.cancel_button.setEnabled(False)
        layout.addWidget(self.run_button)
        layout.addWidget(self.cancel_button)
        layout.addStretch(1)
        area = Qt.DockWidgetArea
        panels = [
            ("Parameters", run_box, area.LeftDockWidgetArea),
            ("Multiresolution levels", self.level_panel, area.LeftDockWidgetArea),
            ("Accuracy", self.accuracy, area.LeftDockWidgetArea),
            ("Progress and log", self.progress, area.BottomDockWidgetArea),
        ] + self.calculus.docks() + self.inspector.docks()
        docks = {}
        for title, widget, where in panels:
            dock = QDockWidget(title, self)
            dock.setObjectName(title)
            dock.setWidget(widget)
            self.addDockWidget(where, dock)
            docks[title] = dock
        # the left column's panels share one place as tabs: stacked they made the window 1,028 px tall,
        # and the calculus panels on the right left each view about 370 px of a 1,366 px screen
        left = [docks[title] for title in ("Parameters", "Multiresolution levels", "Accuracy")]
        calculus = [docks[title] for title, _w, _a in self.calculus.docks()]
        for dock in left[1:] + calculus:
            self.tabifyDockWidget(left[0], dock)
        left[0].raise_()
        for dock in calculus:  # shown on first use (Calculus menu, View > Panels)
            dock.hide()
        self.progress.setMinimumHeight(170)
        return docks

    def _menu_rows(self) -> dict[str, tuple]:
        menus = {**WINDOW_MENUS, "&Calculus": CALCULUS_ACTIONS}
        return {**{k: v for k, v in menus.items() if k != "&Help"}, "&Inspect": INSPECT_ACTIONS, "&Help": menus["&Help"]}

    def _build_actions(self) -> None:
        undo = self.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcuts([QKeySequence("Ctrl+Z")])
        redo = self.undo_stack.createRedoAction(self, "&Redo")
        redo.setShortcuts([QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")])
        made = {"undo": undo, "redo": redo}
        owners = {"&Calculus": self.calculus, "&Inspect": self.inspector}
        add_actions(self, self, WINDOW_EXTRA_ACTIONS, self.actions, self.action_groups)
        for title, rows in self._menu_rows().items():
            add_actions(self, owners.get(title, self), rows, self.actions, self.action_groups, made)
        self.level_panel.show_box.toggled.connect(self.actions["show_levels"].setChecked)
        self.calculus.connect_actions()
        self.inspector.connect_actions()
        for name in ("show_levels", "mode_shape", "truth_none"):
            self.actions[name].setChecked(True)

    def _build_menus(self) -> None:
        def add_docks(menu: QMenu) -> None:
            panels = menu.addMenu("Panels")
            for dock in self.docks.values():
                panels.addAction(dock.toggleViewAction())

        special = {RECENT: lambda menu: menu.addMenu(self.recent_menu), DOCKS: add_docks}
        for title, rows in self._menu_rows().items():
            fill_menu(self.menuBar().addMenu(title), rows, self.actions, special)
        self._fill_recent_menu()

    def _build_toolbar(self) -> None:
        tools = QToolBar("Tools")
        tools.setObjectName("tools")
        self.addToolBar(tools)
        for name in TOOLS:
            tools.addAction(self.actions[f"tool_{name}"])
        tools.addSeparator()
        tools.addWidget(QLabel(" brush "))
        self.brush_slider.setRange(5, 200)  # thousandths of the mesh diagonal
        self.brush_slider.setValue(round(self.mask_brush.radius_fraction * 1000))
        self.brush_slider.setFixedWidth(110)
        self.brush_slider.setToolTip("Brush radius ([ and ])")
        self.brush_slider.valueChanged.connect(lambda v: self.set_brush_radius(v / 1000))
        tools.addWidget(self.brush_slider)
        tools.addAction(self.actions["fill_mask"])
        tools.addAction(self.actions["clear_mask"])
        # the essential actions on the first row, always in sight (not in an overflow menu)
        run = QToolBar("Run")
        run.setObjectName("run")
        self.addToolBar(run)
        for name in ("run", "cancel", "undo", "redo"):
            run.addAction(self.actions[name])
        self.addToolBarBreak()
        view = QToolBar("View")
        view.setObjectName("view")
        self.addToolBar(view)
        view.addWidget(QLabel(" colour by "))
        for mode, text in COLOUR_MODES.items():
            self.mode_combo.addItem(text, mode)
        self.mode_combo.currentIndexChanged.connect(
            lambda i: self.set_colour_mode(self.mode_combo.itemData(i))
        )
        view.addWidget(self.mode_combo)
        self.range_box.setRange(0.001, 1.0)
        self.range_box.setDecimals(3)
        self.range_box.setSingleStep(0.01)
        self.range_box.setValue(self.colours.ranges["error"])  # what the scalar modes start with
        self.range_box.setPrefix("0 .. ")
        self.range_box.setToolTip("Colour bar range of the distortion and error modes (over sqrt(area))")
        self.range_box.setEnabled(False)
        self.range_box.valueChanged.connect(self._on_range_changed)
        view.addWidget(self.range_box)
        self.link_box.setChecked(True)
        self.link_box.toggled.connect(self.camera_link.set_linked)
        self.link_box.toggled.connect(self.actions["link_cameras"].setChecked)
        self.actions["link_cameras"].setChecked(True)
        self.actions["link_cameras"].toggled.connect(self.link_box.setChecked)
        view.addWidget(self.link_box)
        self.addToolBar(self.calculus.toolbar())

    def _build_status_bar(self) -> None:
        for label in (self.status_meshes, self.status_edits, self.status_tool):
            self.statusBar().addPermanentWidget(label)
        self._update_status()

    def _connect(self) -> None:
        doc = self.document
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
        refresh_enabled(self, self.actions)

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
        self.show_message(TOOL_HINTS[tool])
        self._update_status()

    def set_brush_radius(self, fraction: float) -> None:
        """Brush radius as a share of the source's diagonal (clamped to 0.5 %..20 %)."""
        self.mask_brush.radius_fraction = float(np.clip(fraction, 0.005, 0.2))
        self.brush_slider.blockSignals(True)
        self.brush_slider.setValue(round(self.mask_brush.radius_fraction * 1000))
        self.brush_slider.blockSignals(False)
        self.show_message(f"brush radius {100 * self.mask_brush.radius_fraction:.1f} % of the diagonal")

    def _scale_brush(self, factor: float) -> None:
        self.set_brush_radius(self.mask_brush.radius_fraction * factor)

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
        shown = (self.document.result, self.document.analysis, self.document.result_partial)
        job = SolveJob(problem, options, self.oracles, self.document.truth, restore=shown)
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
        refresh_enabled(self, self.actions)
        self.cancel_button.setEnabled(True)
        options = self.document.options
        self.progress.start(options.max_iterations, job.label, options.probe_levels)
        job.on_started(self)

    def _on_progress(self, reports) -> None:
        self.progress.add_reports(reports)
        if self.runner.job is not None:
            self.runner.job.on_reports(self, reports)

    def _on_job_finished(self, job) -> None:
        self.progress.finish("done")
        self._last_outcome = "finished"
        job.on_finished(self)

    def _on_job_cancelled(self, job) -> None:
        self.progress.finish("cancelled")
        self.progress.log(f"{job.label} cancelled; the last good state is kept")
        self._last_outcome = "cancelled"
        job.on_stopped(self, "cancelled")

    def _on_job_failed(self, job, exc, details: str) -> None:
        self.progress.finish("failed")
        text = str(exc) if isinstance(exc, GMDSError) else f"{type(exc).__name__}: {exc}"
        self.show_error("The solver stopped with an error", text, details)
        self._last_outcome = "failed"
        job.on_stopped(self, "failed")

    def _on_idle(self) -> None:
        refresh_enabled(self, self.actions)
        self.cancel_button.setEnabled(False)
        self.job_ended.emit(self._last_outcome)

    # ----------------------------------------------------------- view modes
    def _on_range_changed(self, top: float) -> None:
        if self.colours.mode in self.colours.ranges:
            self.colours.set_range(self.colours.mode, top)

    def set_colour_mode(self, mode: str) -> None:
        """Colour both surfaces by shape, patches, dense map, distortion or error."""
        self.colours.set_mode(mode)
        self.range_box.setEnabled(mode in self.colours.ranges)
        if mode in self.colours.ranges:
            self.range_box.blockSignals(True)
            self.range_box.setValue(self.colours.ranges[mode])
            self.range_box.blockSignals(False)
        self.calculus.blend.redraw()
        self.actions[f"mode_{mode}"].setChecked(True)
        index = self.mode_combo.findData(mode)
        if self.mode_combo.currentIndex() != index:
            self.mode_combo.setCurrentIndex(index)

    def _show_mesh(self, role: str) -> None:
        mesh = self.document.mesh(role)
        self.views[role].set_mesh(mesh, f"{role}: {mesh.name} ({mesh.n_vertices} vertices)" if mesh else role)

    def show_dock(self, title: str) -> None:
        """Show a dock in front of its tabs; a tab of the left column keeps the column's width.

        Shown again, a tab makes Qt widen its column to all the tab titles side by side (five
        tabs of the left column took 1,020 of 1,366 px, leaving each view 168 px).
        """
        dock = self.docks[title]
        left = self.dockWidgetArea(dock) == Qt.DockWidgetArea.LeftDockWidgetArea
        column = [d.width() for d in self.docks.values()
                  if d.isVisible() and d is not dock and self.dockWidgetArea(d) == Qt.DockWidgetArea.LeftDockWidgetArea]
        dock.show()
        dock.raise_()
        if left and column:
            QCoreApplication.processEvents()
            width = max(max(column), dock.widget().minimumSizeHint().width())
            self.resizeDocks([dock], [width], Qt.Orientation.Horizontal)

    def _on_mesh_changed(self, role: str) -> None:
        self.undo_stack.clear()  # the old edits refer to the old mesh
        self.progress.clear_run()  # the last run's curve and "done (7.0 s)" were of the old pair
        self.camera_link.reset()
        self._update_status()

    # --------------------------------------------------------------- events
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
        self.inspector.close_plotters()
        for view in (*self.views.values(), self.calculus.sequence.view):
            view.close_plotter()
        super().closeEvent(event)
