"""The window's file commands: meshes (menus, recent files, drops) and masks."""

from __future__ import annotations

import warnings
from pathlib import Path

from gmds_core import GMDSError, read_mesh
from gmds_core.shapes.demo_pair import ensure_demo_pair

from ..files.mask_io import read_mask, write_mask
from ..files.session import SESSION_SUFFIX
from .file_dialogs import ask_open_path, ask_save_path

__all__ = ["MASK_FILTER", "MESH_FILTER", "FileCommands"]

MESH_FILTER = "Meshes (*.obj *.off *.ply *.stl);;All files (*)"
MASK_FILTER = "Mask files (*.txt *.npy);;All files (*)"


class FileCommands:
    """Part of :class:`~app.window.main_window.MainWindow`: meshes and masks from and to files.

    A file that cannot be read or written shows an error dialog and leaves the document as it was.
    """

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
        path = ask_open_path(self, self.recent, f"Open {role} mesh", MESH_FILTER)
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
        path = ask_open_path(self, self.recent, "Load mask", MASK_FILTER)
        if path:
            self.load_mask(path)

    def _ask_save_mask(self) -> None:
        path, _ = ask_save_path(self, self.recent, "Save mask", "mask.txt", MASK_FILTER)
        if path:
            self.save_mask(path)
