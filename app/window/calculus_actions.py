"""The Calculus menu (Sections 5-6 of the paper): texture transfer, blend, ensemble, sequence.

Builds the panels, their docks, actions and shortcuts, and turns the panels' requests into
file dialogs, undoable ensemble edits, background sequence jobs and exports. A sequence job
reports its progress and end here; everything else is wired in this file.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
from PySide6.QtCore import QObject, Qt
from PySide6.QtWidgets import QComboBox, QLabel, QToolBar

from gmds_core import GMDSError, read_mesh
from gmds_core.calculus.ensemble import corresponding_positions
from gmds_core.io.obj_export import write_textured_obj
from gmds_core.sequence.local import frames_in_folder

from ..files.animation_export import write_gif
from ..jobs.sequence_job import SequenceJob, SequenceRun
from ..model.ensemble_shapes import EnsembleShapes
from ..model.undo_commands import EnsembleEdit
from ..panels.blend_panel import BlendPanel
from ..panels.ensemble_panel import EnsemblePanel
from ..panels.sequence_panel import SequencePanel
from ..views.shape_display import ShapeDisplay
from ..views.texture_view import TEXTURE_KINDS, TextureView, paint
from .file_dialogs import ask_folder, ask_open_paths, ask_save_path
from .menus import SEPARATOR, ActionSpec

__all__ = ["CALCULUS_ACTIONS", "CALCULUS_MENU", "Calculus"]

OBJ_FILTER = "Wavefront OBJ (*.obj)"
GIF_FILTER = "Animated GIF (*.gif)"
#: the Calculus menu, in order; handlers are attributes of :class:`Calculus`
CALCULUS_ACTIONS: tuple[ActionSpec | str, ...] = tuple(
    ActionSpec(
        f"texture_{kind}",
        f"Texture: {text}",
        "show_texture",
        (f"Ctrl+Alt+{number}",),
        (kind,),
        True,
        "texture",
        tip="carry this texture of the target onto the source through the dense map",
    )
    for number, (kind, text) in enumerate(TEXTURE_KINDS.items(), start=1)
) + (
    ActionSpec(
        "export_textured_source",
        "Export Textured Source (OBJ)…",
        "_ask_export_textured_source",
        ("Ctrl+Shift+T",),
    ),
    ActionSpec(
        "export_textured_target",
        "Export Textured Target (OBJ)…",
        "_ask_export_textured_target",
        ("Ctrl+Alt+T",),
    ),
    SEPARATOR,
    ActionSpec(
        "show_blend", "Show &Blend on the Source View", "set_blend_shown", ("Ctrl+B",), checkable=True
    ),
    ActionSpec("lambda_up", "Lambda + 0.1", "_step_lambda", ("Ctrl+Right",), (+0.1,)),
    ActionSpec("lambda_down", "Lambda − 0.1", "_step_lambda", ("Ctrl+Left",), (-0.1,)),
    ActionSpec("export_blend_mesh", "Export Blended Mesh (OBJ)…", "_ask_export_blend_mesh", ("Ctrl+Alt+E",)),
    ActionSpec("export_morph_gif", "Export Morph Animation (GIF)…", "_ask_export_morph_gif", ("Ctrl+Alt+G",)),
    SEPARATOR,
    ActionSpec(
        "ensemble_add_target",
        "Ensemble: Add Target (through the map)",
        "add_target_to_ensemble",
        ("Ctrl+Shift+A",),
    ),
    ActionSpec("ensemble_add_source", "Ensemble: Add Source", "add_source_to_ensemble", ("Ctrl+Alt+A",)),
    ActionSpec("ensemble_add_files", "Ensemble: Add Meshes…", "_ask_add_files", ("Ctrl+Alt+F",)),
    ActionSpec(
        "ensemble_remove", "Ensemble: Remove Selected", "remove_from_ensemble", ("Ctrl+Alt+Backspace",)
    ),
    ActionSpec("ensemble_clear", "Ensemble: Clear", "clear_ensemble", ("Ctrl+Alt+K",)),
    ActionSpec(
        "ensemble_average", "Ensemble: Show Average", "show_ensemble", ("Ctrl+Shift+U",), ("average",)
    ),
    ActionSpec(
        "ensemble_caricature",
        "Ensemble: Show Caricature",
        "show_ensemble",
        ("Ctrl+Shift+K",),
        ("caricature",),
    ),
    ActionSpec(
        "ensemble_export",
        "Ensemble: Export Shown Shape (OBJ)…",
        "_ask_export_ensemble_shape",
        ("Ctrl+Alt+X",),
    ),
    SEPARATOR,
    ActionSpec(
        "sequence_paint",
        "&Paint a Sequence (folder of frames)…",
        "_ask_paint_sequence",
        ("Ctrl+Shift+P",),
    ),
    ActionSpec("sequence_play", "Play / Pause the Sequence", "_toggle_playing", ("P",)),
    ActionSpec("sequence_prev", "Previous Frame", "sequence.step", ("Alt+Left",), (-1,)),
    ActionSpec("sequence_next", "Next Frame", "sequence.step", ("Alt+Right",), (+1,)),
    ActionSpec(
        "sequence_export_frames", "Export Sequence Frames (OBJ)…", "_ask_export_frames", ("Ctrl+Alt+S",)
    ),
    ActionSpec(
        "sequence_export_gif",
        "Export Sequence Animation (GIF)…",
        "_ask_export_sequence_gif",
        ("Ctrl+Alt+V",),
    ),
)
#: the names in the Calculus menu ("-" separates)
CALCULUS_MENU = [row if isinstance(row, str) else row.name for row in CALCULUS_ACTIONS]


class Calculus(QObject):
    """Panels and actions of the calculus of surfaces, on top of a :class:`MainWindow`.

    Parameters
    ----------
    window : MainWindow
    """

    def __init__(self, window) -> None:
        super().__init__(window)
        self.w = window
        doc = window.document
        self.texture = TextureView(doc)
        window.colours.texture = self.texture
        self.display = ShapeDisplay(doc, window.views["source"], window.colours)
        self.blend = BlendPanel(doc, self.display, self.texture, lambda: window.colours.mode == "texture")
        self.shapes = EnsembleShapes()
        self.ensemble = EnsemblePanel(self.shapes, self.display)
        self.sequence = SequencePanel()
        self.sequence_image: np.ndarray | None = None
        #: the texture choice of the toolbar (:meth:`toolbar` places it)
        self.texture_combo = QComboBox()
        for kind, text in TEXTURE_KINDS.items():
            self.texture_combo.addItem(text, kind)
        self.texture_combo.setCurrentIndex(self.texture_combo.findData(self.texture.kind))
        self.texture_combo.activated.connect(lambda i: self.show_texture(self.texture_combo.itemData(i)))
        doc.mesh_changed.connect(self._on_mesh_changed)
        for panel in (self.blend, self.ensemble):
            panel.message.connect(window.show_message)
        self.blend.export_mesh_requested.connect(self._ask_export_blend_mesh)
        self.blend.export_gif_requested.connect(self._ask_export_morph_gif)
        self.ensemble.add_target_requested.connect(self.add_target_to_ensemble)
        self.ensemble.add_source_requested.connect(self.add_source_to_ensemble)
        self.ensemble.add_files_requested.connect(self._ask_add_files)
        self.ensemble.remove_requested.connect(self.remove_from_ensemble)
        self.ensemble.clear_requested.connect(self.clear_ensemble)
        self.ensemble.export_requested.connect(self._ask_export_ensemble_shape)
        self.sequence.paint_requested.connect(self._ask_paint_sequence)
        self.sequence.cancel_requested.connect(window.cancel)
        self.sequence.output_folder_requested.connect(self._ask_sequence_output)
        window.runner.idle.connect(self._on_runner_idle)
        self.sequence.export_frames_requested.connect(self._ask_export_frames)
        self.sequence.export_gif_requested.connect(self._ask_export_sequence_gif)

    # ------------------------------------------------------------- building
    def docks(self) -> list[tuple[str, object, Qt.DockWidgetArea]]:
        """(title, widget, area) of the calculus docks (tabs of the left column, beside the parameters)."""
        left = Qt.DockWidgetArea.LeftDockWidgetArea
        return [
            ("Blend (eq. 8)", self.blend, left),
            ("Ensemble: average, caricature, PCA", self.ensemble, left),
            ("Sequence: body painting, makeup", self.sequence, left),
        ]

    def connect_actions(self) -> None:
        """Once the window has made the :data:`CALCULUS_ACTIONS`: their initial checks and links."""
        self.w.actions[f"texture_{self.texture.kind}"].setChecked(True)
        self.blend.show_box.toggled.connect(self.w.actions["show_blend"].setChecked)

    def _toggle_playing(self) -> None:
        self.sequence.set_playing(not self.sequence.playing)

    def toolbar(self) -> QToolBar:
        """A toolbar with the texture choice and the blend switch."""
        bar = QToolBar("Calculus")
        bar.setObjectName("calculus")
        bar.addWidget(QLabel(" texture "))
        bar.addWidget(self.texture_combo)
        bar.addAction(self.w.actions["mode_texture"])
        bar.addAction(self.w.actions["show_blend"])
        return bar

    def raise_panel(self, panel) -> None:
        """Bring a calculus dock to the front of its tabs (and draw it, for recording)."""
        from PySide6.QtWidgets import QApplication

        for title, widget, _area in self.docks():
            if widget is panel:
                self.w.show_dock(title)
        QApplication.processEvents()

    # -------------------------------------------------------------- texture
    def show_texture(self, kind: str) -> bool:
        """Carry texture ``kind`` of the target onto the source and show it on both views."""
        self.texture.set_kind(kind)
        self.w.actions[f"texture_{kind}"].setChecked(True)
        self.texture_combo.setCurrentIndex(self.texture_combo.findData(kind))
        try:
            pair = self.texture.pair()
        except GMDSError as exc:
            self.w.show_error("Cannot transfer the texture", str(exc))
            return False
        self.w.set_colour_mode("texture")
        self.blend.redraw()
        self.w.progress.log(
            f"texture: {TEXTURE_KINDS[kind].lower()} of {pair.target.mesh.name} carried onto "
            f"{pair.source.mesh.name} through the dense map"
        )
        return True

    def export_textured(self, role: str, path: str | Path) -> bool:
        """Write the source (with the carried texture) or the target (with its texture) as OBJ."""

        def write() -> str:
            pair = self.texture.pair()
            painted = pair.source if role == "source" else pair.target
            if painted.image is None:
                write_textured_obj(painted.mesh, path, vertex_colors=painted.colours)
            else:
                write_textured_obj(painted.mesh, path, image=painted.image)
            return f"textured {role} written to {path}"

        return self._export(f"Cannot export the textured {role}", path, write)

    def _export(self, failure: str, path: str | Path, write: Callable[[], str]) -> bool:
        """Run ``write`` (which returns the log line); an error is shown under ``failure``."""
        try:
            done = write()
        except (GMDSError, OSError) as exc:
            self.w.show_error(failure, f"{path}: {exc}")
            return False
        self.w.progress.log(done)
        return True

    def _ask_export_textured_source(self) -> None:
        self._ask_save(
            "Export textured source",
            "source_textured.obj",
            OBJ_FILTER,
            lambda p: self.export_textured("source", p),
        )

    def _ask_export_textured_target(self) -> None:
        self._ask_save(
            "Export textured target",
            "target_textured.obj",
            OBJ_FILTER,
            lambda p: self.export_textured("target", p),
        )

    # ---------------------------------------------------------------- blend
    def set_blend_shown(self, shown: bool) -> bool:
        """Show the blend on the source view; without a dense map a dialog says why not."""
        if shown:
            try:
                self.blend.blend()
            except GMDSError as exc:
                self.w.actions["show_blend"].setChecked(False)
                self.w.show_error("Cannot blend", str(exc))
                return False
        if shown:
            self.raise_panel(self.blend)
        self.blend.set_shown(shown)
        return True

    def _step_lambda(self, delta: float) -> None:
        if self.set_blend_shown(True):
            self.blend.step(delta)

    def export_blend_mesh(self, path: str | Path) -> bool:
        """Write the blend at the current lambda (source faces and UVs; blended colours if any)."""

        def write() -> str:
            blend = self.blend.blend()
            mesh = replace(
                blend.mesh(self.blend.lam), texture_path=self.w.document.mesh("source").texture_path
            )
            write_textured_obj(mesh, path, vertex_colors=blend.colors(self.blend.lam))
            return f"blend at lambda {self.blend.lam:.2f} written to {path}"

        return self._export("Cannot export the blend", path, write)

    def export_morph_gif(self, path: str | Path, duration_ms: int = 100) -> bool:
        """Record the source view at every lambda of the morph range and write a GIF."""
        try:
            self.blend.blend()
        except GMDSError as exc:
            self.w.show_error("Cannot record the morph", str(exc))
            return False
        was_shown, lam = self.blend.show_box.isChecked(), self.blend.lam
        self.blend.set_shown(True)
        frames = []
        for value in self.blend.morph_lambdas():
            self.blend.set_lambda(value)
            frames.append(self.w.views["source"].screenshot())
        self.blend.set_lambda(lam)
        self.blend.set_shown(was_shown)
        return self._write_gif(path, frames, duration_ms, "morph")

    def _write_gif(self, path, frames, duration_ms: int, what: str) -> bool:
        def write() -> str:
            write_gif(path, frames, duration_ms)
            return f"{what} animation of {len(frames)} frames written to {path}"

        return self._export(f"Cannot write the {what} animation", path, write)

    def _ask_export_blend_mesh(self) -> None:
        self._ask_save(
            "Export blended mesh", f"blend_{self.blend.lam:.2f}.obj", OBJ_FILTER, self.export_blend_mesh
        )

    def _ask_export_morph_gif(self) -> None:
        self._ask_save("Export morph animation", "morph.gif", GIF_FILTER, self.export_morph_gif)

    # ------------------------------------------------------------- ensemble
    def _edit_ensemble(self, after, text: str) -> None:
        self.w.undo_stack.push(EnsembleEdit(self.shapes, self.shapes.entries, after, text))
        self.w.progress.log(f"ensemble: {text} ({len(self.shapes.entries)} shapes)")

    def add_to_ensemble(self, name: str, positions: np.ndarray) -> bool:
        """Add one shape on the source's vertices (an undoable edit)."""
        try:
            after = self.shapes.with_added(name, positions)
        except GMDSError as exc:
            self.w.show_error("Cannot add the shape", str(exc))
            return False
        self.raise_panel(self.ensemble)
        self._edit_ensemble(after, f"add {after[-1][0]} to the ensemble")
        return True

    def add_target_to_ensemble(self) -> bool:
        """Add the target, carried onto the source's vertices through the dense map."""
        source, target, dense = (
            self.w.document.mesh("source"),
            self.w.document.mesh("target"),
            self.texture.dense(),
        )
        if source is None or target is None or dense is None:
            self.w.show_error(
                "Cannot add the target", "it is added through the dense map: press Run (F5) first"
            )
            return False
        return self.add_to_ensemble(target.name, corresponding_positions(source, target, dense))

    def add_source_to_ensemble(self) -> bool:
        """Add the source itself."""
        source = self.w.document.mesh("source")
        if source is None:
            self.w.show_error("Cannot add the source", "open a source mesh first")
            return False
        return self.add_to_ensemble(source.name, source.vertices)

    def add_files_to_ensemble(self, paths) -> int:
        """Add meshes in the source's vertex order; returns how many were added."""
        added = 0
        for path in paths:
            try:
                with warnings.catch_warnings(record=True):
                    warnings.simplefilter("always")
                    mesh = read_mesh(path)
            except (GMDSError, OSError) as exc:
                self.w.show_error("Cannot read the mesh", str(exc))
                continue
            added += self.add_to_ensemble(mesh.name, mesh.vertices)
        return added

    def remove_from_ensemble(self) -> None:
        """Remove the selected shape."""
        index = self.ensemble.selected_index()
        if index is None:
            self.w.show_message("ensemble: select a shape in the list first")
            return
        entries = self.shapes.entries
        self._edit_ensemble(
            entries[:index] + entries[index + 1 :], f"remove {entries[index][0]} from the ensemble"
        )

    def clear_ensemble(self) -> None:
        """Remove every shape (undoable)."""
        if self.shapes.entries:
            self._edit_ensemble((), "clear the ensemble")

    def show_ensemble(self, mode: str) -> bool:
        """Draw the ensemble's average, caricature or PCA shape on the source view."""
        if not self.shapes.entries:
            self.w.show_error("The ensemble is empty", "add shapes first (Calculus > Ensemble: Add …)")
            return False
        self.raise_panel(self.ensemble)
        self.ensemble.set_mode(mode)
        return True

    def export_ensemble_shape(self, path: str | Path) -> bool:
        """Write the shape the ensemble panel shows, on the source's faces."""

        def write() -> str:
            positions, title = self.ensemble.shown_positions()
            write_textured_obj(replace(self.shapes.reference, vertices=positions, name=title), path)
            return f"{title} written to {path}"

        return self._export("Cannot export the ensemble shape", path, write)

    def _ask_add_files(self) -> None:
        paths = ask_open_paths(
            self.w, self.w.recent, "Add meshes in the source's vertex order", "Meshes (*.obj *.off *.ply *.stl)"
        )
        if paths:
            self.add_files_to_ensemble(paths)

    def _ask_export_ensemble_shape(self) -> None:
        self._ask_save(
            "Export ensemble shape",
            f"ensemble_{self.ensemble.mode}.obj",
            OBJ_FILTER,
            self.export_ensemble_shape,
        )

    # ------------------------------------------------------------- sequence
    def paint_sequence(self, frames, run: SequenceRun | None = None) -> bool:
        """Start painting frames (a folder, or a list of mesh files) with the source's texture, on Dask.

        The source is the reference (it carries the lip mask); its texture is the chosen one.
        ``run`` (default: the sequence panel's choices) says which cluster, chain or
        independent, and the output folder, where each frame is written when done; frames
        already there are kept and not painted again.
        """
        doc = self.w.document
        try:
            source = doc.mesh("source")
            if source is None:
                raise GMDSError("open the textured reference as the source mesh first")
            if isinstance(frames, (str, Path)):
                frames = frames_in_folder(frames, exclude=[p for p in (doc.path("source"),) if p])
            frames = [Path(p) for p in frames]
            if not frames:
                raise GMDSError("no frames to paint")
            reference = paint(source, self.texture.kind)
            options = self.w.params.options()
            run = run or self.sequence.run_form.settings()
            job = SequenceJob(reference, frames, options, doc.mask, run)
        except GMDSError as exc:
            self.w.show_error("Cannot paint the sequence", str(exc))
            return False
        if self.w.runner.busy:
            self.w.show_error(
                "Cannot paint the sequence", "a job is running: wait for it or cancel it (Shift+F5)"
            )
            return False
        self.sequence_image = reference.image
        self.sequence.run_form.show_starting(len(frames), run.where())
        self.sequence.run_form.set_running(True)
        self.w.runner.start(job)
        self.w.progress.log(
            f"sequence: painting {len(frames)} frames with the "
            f"{TEXTURE_KINDS[self.texture.kind].lower()} of {source.name} on {run.where()}"
            f"{', chained' if run.chain else ''}, into {job.out_dir}"
        )
        return True

    def sequence_progressed(self, job: SequenceJob) -> None:
        """Show a running sequence's frames done so far."""
        if job.progress is not None:
            self.sequence.run_form.show_progress(job.progress)

    def _on_runner_idle(self) -> None:
        self.sequence.run_form.set_running(False)

    def sequence_ended(self, job, outcome: str) -> None:
        """Show the frames done (this run's and earlier runs' in the output folder), and the failures."""
        form = self.sequence.run_form
        if job.progress is not None:
            form.show_progress(job.progress)
        form.show_ended(outcome)
        if job.painted:
            self.raise_panel(self.sequence)
            self.sequence.set_frames(job.painted, self.sequence_image)
        for note in job.notes:
            self.w.progress.log(f"sequence: {note}")
        failed = job.progress.failed if job.progress is not None else ()
        self.w.progress.log(
            f"sequence {outcome}: {len(job.painted)} of {len(job.frames)} frames painted in {job.out_dir}"
            + (f"; {len(failed)} failed: {', '.join(o.name for o in failed)}" if failed else "")
        )

    def export_frames(self, folder: str | Path) -> int:
        """Write every painted frame as a textured OBJ into ``folder``; returns the count."""
        folder = Path(folder)
        if not self.sequence.frames:
            self.w.show_error("Nothing to export", "paint a sequence first (Calculus > Paint a Sequence)")
            return 0
        digits = len(str(len(self.sequence.frames) - 1))
        try:
            folder.mkdir(parents=True, exist_ok=True)
            for frame in self.sequence.frames:
                path = folder / f"{frame.index:0{digits}d}_{Path(frame.mesh.name).stem}.obj"
                if self.sequence_image is None:
                    write_textured_obj(frame.mesh, path, vertex_colors=frame.colors)
                else:
                    write_textured_obj(frame.mesh, path, image=self.sequence_image)
        except (GMDSError, OSError) as exc:
            self.w.show_error("Cannot export the frames", f"{folder}: {exc}")
            return 0
        self.w.progress.log(f"{len(self.sequence.frames)} painted frames written to {folder}")
        return len(self.sequence.frames)

    def export_sequence_gif(self, path: str | Path) -> bool:
        """Record the sequence view at every frame and write a GIF (one frame per painted frame)."""
        seq = self.sequence
        if not seq.frames:
            self.w.show_error("Nothing to record", "paint a sequence first (Calculus > Paint a Sequence)")
            return False
        self.raise_panel(seq)
        playing, shown = seq.playing, seq.slider.value()
        seq.set_playing(False)
        frames = []
        for i in range(len(seq.frames)):
            seq.show_frame(i)
            frames.append(seq.view.screenshot())
        seq.show_frame(shown)
        seq.set_playing(playing)
        return self._write_gif(path, frames, round(1000 / seq.fps.value()), "sequence")

    def _ask_paint_sequence(self) -> None:
        folder = ask_folder(self.w, self.w.recent, "Folder of frames to paint with the source's texture")
        if folder:
            self.paint_sequence(folder)

    def _ask_sequence_output(self) -> None:
        folder = ask_folder(self.w, self.w.recent, "Folder for the frames' maps and textured OBJs")
        if folder:
            self.sequence.run_form.set_output(folder)

    def _ask_export_frames(self) -> None:
        folder = ask_folder(self.w, self.w.recent, "Folder for the painted frames")
        if folder:
            self.export_frames(folder)

    def _ask_export_sequence_gif(self) -> None:
        self._ask_save("Export sequence animation", "sequence.gif", GIF_FILTER, self.export_sequence_gif)

    # ---------------------------------------------------------------- misc
    def _ask_save(self, title: str, name: str, filters: str, write) -> None:
        path, _ = ask_save_path(self.w, self.w.recent, title, name, filters)
        if path:
            suffix = ".gif" if filters == GIF_FILTER else ".obj"
            write(path if path.lower().endswith(suffix) else path + suffix)

    def _on_mesh_changed(self, role: str) -> None:
        if role == "source":
            lost = len(self.shapes.entries)
            self.shapes.set_reference(self.w.document.mesh("source"))
            if lost:
                self.w.progress.log(
                    f"ensemble: {lost} shapes dropped (they lived on the previous source's vertices)"
                )
        self.blend.set_shown(False)
