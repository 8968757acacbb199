"""The window's session commands: open, save (atomically), the unsaved-changes question, recovery."""

from __future__ import annotations

import warnings
from datetime import datetime
from pathlib import Path

import numpy as np
from PySide6.QtWidgets import QMessageBox

from gmds_core import GMDSError, read_mesh

from ..files.session import SESSION_SUFFIX, Session, read_session, write_session
from ..model.unmatched import unmatched_summary, unmatched_vertices
from ..views.correspondence_view import COLOUR_MODES
from .file_commands import MESH_FILTER
from .file_dialogs import ask_open_path, ask_save_path

__all__ = ["SESSION_FILTER", "SessionCommands"]

SESSION_FILTER = f"Sessions (*{SESSION_SUFFIX});;All files (*)"


class SessionCommands:
    """Part of :class:`~app.window.main_window.MainWindow`: sessions in and out.

    Uses the window's document, parameters, colours, runner, changes, recent files, autosave,
    progress log and error dialog; ``session_path`` is the file Ctrl+S writes (None: ask).
    """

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
            camera_bookmarks=self.inspector.bookmarks.to_json(),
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
        self.title.refresh()
        return True

    def open_session(self, path: str | Path, recovered: bool = False) -> bool:
        """Read a session: meshes, seeds, mask, parameters and result.

        With ``recovered`` (an autosave), the state counts as unsaved and the file is neither
        the session to save into nor a recent file.
        """
        path = Path(path)
        located = []

        def locate(role: str, missing: Path) -> Path | None:
            found = self.locate_mesh(role, missing)
            if found is not None:
                located.append(f"{role} mesh found at {found} (the session said {missing})")
            return found

        try:
            session = read_session(path, locate)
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
        self.inspector.add_bookmarks(session.camera_bookmarks)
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
        if located:  # the file still names the old place until it is saved again
            self.changes.mark_unsaved()
        for line in located:
            self.progress.log(f"{line}: save the session (Ctrl+S) to keep the new place")
        no_image = unmatched_summary(self.colours.unmatched())
        if no_image:
            self.progress.log(f"the session's result: {no_image}")
            self.show_message(no_image)
        self.title.refresh()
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

    def locate_mesh(self, role: str, missing: Path) -> Path | None:
        """Ask where a session's mesh went (it is not at ``missing``); None if the user gives up."""
        box = QMessageBox(QMessageBox.Icon.Warning, "Mesh not found",
                          f"The session's {role} mesh is not where it was:\n{missing}\n\nLocate it?",
                          QMessageBox.StandardButton.Cancel, self)
        locate = box.addButton("Locate…", QMessageBox.ButtonRole.AcceptRole)
        box.exec()
        if box.clickedButton() is not locate:
            return None
        path = ask_open_path(self, self.recent, f"Where is {missing.name}? ({role} mesh)", MESH_FILTER)
        return Path(path) if path else None

    def ask_recover(self, path: Path) -> bool:
        """Ask whether to open an autosave a killed viewer left behind."""
        buttons = QMessageBox.StandardButton
        saved = datetime.fromtimestamp(path.stat().st_mtime).strftime("%Y-%m-%d %H:%M")
        answer = QMessageBox.question(
            self,
            "Recover a session?",
            f"A viewer did not close normally. Open the session it autosaved at {saved}?\n{path}",
            buttons.Open | buttons.Discard,
            buttons.Open,
        )
        return answer == buttons.Open

    def offer_recovery(self) -> bool:
        """Offer the autosaves that killed viewers left, newest first; True if one was opened.

        Each window has its own autosave, so two viewers killed together leave two. A declined
        one is deleted; the first accepted one is opened, and those not yet asked about stay for
        the next start. One that cannot be read is left in place (named in the error dialog).
        """
        left = self.autosave.left()
        for index, path in enumerate(left):
            if not self.ask_recover(path):
                path.unlink(missing_ok=True)
                continue
            if not self.open_session(path, recovered=True):
                return False
            if self.autosave.tick():  # the recovered state is this window's autosave now
                path.unlink(missing_ok=True)
            if index + 1 < len(left):
                self.progress.log(f"{len(left) - index - 1} more autosaved session(s) left: offered at the next start")
            return True
        return False

    def _check_result_fits(self, corr) -> None:
        source, target = self.document.mesh("source"), self.document.mesh("target")
        if (
            corr.source_vertices.max() >= source.n_vertices
            or corr.target_points.faces.max() >= target.n_faces
        ):
            raise GMDSError("its result refers to vertices or faces the meshes do not have")
        unmatched_vertices(corr, source.n_vertices)  # flags of another source are refused

    def _save_session_here(self) -> None:
        if self.session_path is None:
            self._ask_save_session()
        else:
            self.save_session(self.session_path)

    def _ask_save_session(self) -> None:
        path, _ = ask_save_path(self, self.recent, "Save session", f"session{SESSION_SUFFIX}", SESSION_FILTER)
        if path:
            self.save_session(path if path.endswith(SESSION_SUFFIX) else path + SESSION_SUFFIX)

    def _ask_open_session(self) -> None:
        path = ask_open_path(self, self.recent, "Open session", SESSION_FILTER)
        if path:
            self.open_session(path)
