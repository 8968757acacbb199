"""The ``gmds`` command: match, evaluate, the demo that the main job runs, and the calculus commands."""

from __future__ import annotations

import argparse
import sys

from ..errors import GMDSError
from .average import add_average_command
from .blend import add_blend_command
from .demo import add_demo_command
from .evaluate import add_evaluate_command
from .match import add_match_command
from .sequence import add_sequence_command
from .texture import add_texture_command

__all__ = ["build_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line ``gmds: error: ...`` and exit code 2."""

    def error(self, message: str):
        self.exit(2, f"gmds: error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``gmds``."""
    parser = _Parser(prog="gmds", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in (add_match_command, add_evaluate_command, add_demo_command, add_texture_command,
                add_blend_command, add_average_command, add_sequence_command):
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except GMDSError as exc:
        print(f"gmds: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a disk full or a folder that vanished while writing
        where = f" {exc.filename}" if exc.filename else ""
        print(f"gmds: error: cannot read or write{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("gmds: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
