"""``gmds match SOURCE TARGET -o RESULT.npz``: the correspondence, with its doubts on stderr."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from ..errors import GMDSError
from ..io.vertex_files import parse_seeds, read_mask
from ..solver.gmds import GMDSProblem
from ..solver.options import MASK_CRITERIA
from .solving import add_solver_options, options_from_args, read_input, run_match

__all__ = ["add_match_command"]


def check_output(path: str | Path) -> Path:
    """The output path, refused before any work if it cannot be written.

    A match can run for minutes; failing to save it afterwards would lose it.
    """
    p = Path(path)
    if p.is_dir():
        raise GMDSError(f"-o {p}: is a folder; give a file name, e.g. {p / 'result.npz'}")
    folder = p.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent  # save() creates the missing folders below the first existing one
    try:
        if not folder.is_dir():
            raise NotADirectoryError
        with tempfile.TemporaryFile(dir=folder):  # the same kind of file atomic_write makes
            pass
    except OSError:
        raise GMDSError(f"-o {p}: cannot write into {folder}; choose another place") from None
    return p


def _cmd_match(args) -> int:
    check_output(args.output)
    source, target = read_input(args.source, args), read_input(args.target, args)
    seeds = parse_seeds(args.seeds) if args.seeds else (None, None)
    mask = read_mask(args.mask_source, source.n_vertices) if args.mask_source else None
    options = options_from_args(args, dense=args.dense, mask_criterion=args.mask_criterion)
    start = time.perf_counter()
    corr = run_match(GMDSProblem(source, target, mask, *seeds), options, sys.stderr)
    corr.save(args.output)
    quality = corr.quality
    print(
        f"matched {len(corr.source_vertices)} samples in {time.perf_counter() - start:.1f} s, "
        f"relative distortion {quality.relative_distortion:.4f}, orientation agreement {quality.orientation:+.2f}, "
        f"written to {args.output}"
    )
    if corr.unmatched is not None:
        print(f"{int(corr.unmatched.sum())} of {len(corr.unmatched)} source vertices "
              f"({100 * float(corr.unmatched.mean()):.1f} %) have no image: {target.name} has parts missing "
              "there (saved as 'unmatched'; paint them out with --mask-source to match as given)")
    for doubt in quality.doubts:
        print(f"gmds: warning: the map is doubtful: {doubt}", file=sys.stderr)
    return 0


def add_match_command(sub: argparse._SubParsersAction) -> None:
    """Register ``match`` on a subparsers object."""
    m = sub.add_parser("match", help="embed a farthest-point sample of SOURCE into TARGET")
    m.add_argument("source")
    m.add_argument("target")
    m.add_argument("-o", "--output", required=True, help="result .npz")
    m.add_argument("--dense", action="store_true", help="also map every source vertex")
    m.add_argument("--seeds", help="seed pairs as SRC_IDS:TGT_IDS, e.g. 12,40,77:3,99,150")
    m.add_argument("--mask-source", help="removed source region: vertex ids (one a line) or a .npy bool array")
    m.add_argument("--mask-criterion", choices=MASK_CRITERIA, default="full")
    add_solver_options(m)
    m.set_defaults(run=_cmd_match)
