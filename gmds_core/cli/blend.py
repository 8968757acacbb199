"""``gmds blend SOURCE TARGET -o OUT.obj``: interpolate, exaggerate or morph through the map (eq. 8)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..calculus.blending import blend_pair
from ..errors import GMDSError
from .calculus_io import add_map_option, dense_map_of, numbered, obj_output, write_result
from .solving import add_solver_options, read_input

__all__ = ["add_blend_command"]


def _lambdas(args) -> list[float]:
    if args.morph is not None:
        if args.morph < 2:
            raise GMDSError(f"--morph {args.morph}: a morph needs at least 2 frames")
        return np.linspace(0.0, 1.0, args.morph).tolist()
    try:
        values = [float(v) for v in args.lam.split(",") if v.strip()]
    except ValueError:
        raise GMDSError(f"--lambda {args.lam!r}: give numbers separated by commas, e.g. 0,0.5,1.5") from None
    if not values or not np.all(np.isfinite(values)):
        raise GMDSError(f"--lambda {args.lam!r}: give at least one finite number")
    return values


def _cmd_blend(args) -> int:
    from tqdm import tqdm

    out = obj_output(args.output)
    lambdas = _lambdas(args)
    source, target = read_input(args.source, args), read_input(args.target, args)
    blend = blend_pair(source, target, dense_map_of(source, target, args), align=not args.no_align)
    paths = [out] if len(lambdas) == 1 else [numbered(out, i, len(lambdas)) for i in range(len(lambdas))]
    for lam, path in tqdm(list(zip(lambdas, paths)), file=sys.stderr, desc="writing", disable=None):
        write_result(blend.mesh(lam), path, image=blend.image(lam))
    shown = ", ".join(f"{v:g}" for v in lambdas)
    print(f"blended {source.name} -> {target.name} at lambda {shown}; written to "
          f"{paths[0]}" + (f" .. {paths[-1].name}" if len(paths) > 1 else ""))
    return 0


def add_blend_command(sub: argparse._SubParsersAction) -> None:
    """Register ``blend`` on a subparsers object."""
    b = sub.add_parser("blend", help="interpolate (0..1), exaggerate (>1) or morph SOURCE towards TARGET (eq. 8)")
    b.add_argument("source")
    b.add_argument("target")
    b.add_argument("-o", "--output", required=True, help="result .obj (numbered -0, -1, ... for several lambdas)")
    how = b.add_mutually_exclusive_group()
    how.add_argument("--lambda", dest="lam", default="0.5", help="lambda values, comma separated (default 0.5)")
    how.add_argument("--morph", type=int, help="write this many frames with lambda from 0 to 1")
    add_map_option(b, "SOURCE -> TARGET")
    b.add_argument("--no-align", action="store_true", help="skip the rigid alignment of TARGET to SOURCE")
    add_solver_options(b, "matching (when no --map is given)")
    b.set_defaults(run=_cmd_blend)
