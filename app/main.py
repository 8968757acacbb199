"""Start the viewer: parse the scripted-start options, open the window, apply them."""

from __future__ import annotations

import os
import sys
from dataclasses import replace

os.environ.setdefault("QT_API", "pyside6")  # pyvistaqt goes through qtpy

__all__ = ["main"]

#: colour modes whose colours a scripted screenshot shows without the level markers over them
SURFACE_MODES = ("dense", "distortion", "error", "texture")


class ScriptedStart:
    """Applies the command line to a window and, with ``--quit-when-done``, ends the app."""

    def __init__(self, window, args, app) -> None:
        self.window, self.args, self.app = window, args, app
        self.exit_code = 0

    def fail(self, text: str) -> None:
        print(f"run_app: error: {text}", file=sys.stderr)
        self.exit_code = 1

    def apply(self) -> None:
        """Open what the options name; start the run or the screenshot."""
        from gmds_core import GMDSError

        from .files.mask_io import read_mask
        from .model.seeds import parse_seed_pairs

        w, args = self.window, self.args
        ok = True
        if args.quit_when_done:
            w.prompt_on_close = False  # a scripted run ends without questions
        scripted = args.session or args.source or args.target or args.quit_when_done
        if not scripted and w.offer_recovery():  # the last run was killed: its autosave instead of the demo
            self.finish()
            return
        if args.session:
            ok = w.open_session(args.session)
        elif args.source or args.target:
            if not (args.source and args.target):
                self.fail("give both --source and --target (or neither, for the demo pair)")
                ok = False
            else:
                ok = w.open_pair(args.source, args.target)
        else:
            ok = w.open_demo()
        if ok and args.gt:
            ok = w.set_truth(args.gt)
        try:
            if ok and args.seeds:
                w.document.set_seeds(parse_seed_pairs(args.seeds))
            if ok and args.mask:
                w.mask_brush.load(read_mask(args.mask, w.document.mesh("source").n_vertices), args.mask)
            if ok and (args.samples or args.levels):
                options = w.params.options()
                options = replace(
                    options, n_samples=args.samples or options.n_samples, levels=args.levels or options.levels
                )
                w.params.set_options(options)
        except GMDSError as exc:
            w.show_error("Bad command-line option", str(exc))
            ok = False
        if args.colour:
            w.set_colour_mode(args.colour)
        if not ok:
            self.fail(w.last_error or "could not start")
            self.finish()
            return
        if args.run:
            w.job_ended.connect(self._on_job_ended)
            if not w.run():
                self.fail(w.last_error)
                self.finish()
        else:
            self.finish()

    def _on_job_ended(self, outcome: str) -> None:
        if self.window.runner.busy:  # the analysis of a loaded result may follow
            return
        if outcome == "failed":
            self.fail(self.window.last_error or "the solver failed")
        self.finish()

    def finish(self) -> None:
        """Screenshot, then quit if asked."""
        from PySide6.QtCore import QTimer

        def done() -> None:
            if self.args.level:  # a level asked for is shown whole: its tab in front, every marker kind on
                self.window.show_dock("Multiresolution levels")
                for box in self.window.level_panel.kind_boxes.values():
                    box.setChecked(True)
                self.window.level_panel.set_level(self.args.level)
            if self.args.texture and not self.window.calculus.show_texture(self.args.texture):
                self.fail(self.window.last_error)
            if (self.args.texture or self.args.colour in SURFACE_MODES) and not self.args.level:
                self.window.level_panel.show_box.setChecked(False)  # the surface's colours, not markers over them
            if self.args.blend is not None and self.window.calculus.set_blend_shown(True):
                self.window.calculus.blend.set_lambda(self.args.blend)
            elif self.args.blend is not None:
                self.fail(self.window.last_error)
            if self.args.screenshot and not self.window.save_screenshot(self.args.screenshot):
                self.fail(self.window.last_error)
            if self.args.quit_when_done:
                self.window.close()
                self.app.exit(self.exit_code)

        QTimer.singleShot(200, done)  # let the views draw once more


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``run_app.py``; returns the exit code."""
    from .cli import build_parser

    args = build_parser().parse_args(argv)
    from PySide6.QtWidgets import QApplication

    from .window.main_window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("GMDS viewer")
    window = MainWindow(assets=args.assets)
    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        print(f"run_app: error: --size {args.size!r}: write WIDTHxHEIGHT, e.g. 1500x900", file=sys.stderr)
        return 2
    window.resize(width, height)
    window.show()
    start = ScriptedStart(window, args, app)
    from PySide6.QtCore import QTimer

    QTimer.singleShot(0, start.apply)
    code = app.exec()
    return start.exit_code or code
