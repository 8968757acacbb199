"""``gmds transfer-texture TEXTURED OTHER -o OUT.obj``: carry a texture through the map (Section 5)."""

from __future__ import annotations

import argparse

from ..calculus.texture_transfer import transfer_colors, transfer_texture
from .calculus_io import add_map_option, add_texture_options, dense_map_of, obj_output, paint, write_result
from .solving import add_solver_options, read_input

__all__ = ["add_texture_command"]


def _cmd_transfer_texture(args) -> int:
    out = obj_output(args.output)
    textured, image, colors = paint(read_input(args.textured, args), args.generate, args.projection, args.texture)
    other = read_input(args.other, args)
    dense = dense_map_of(other, textured, args)
    if args.reference_output:
        write_result(textured, obj_output(args.reference_output), image, colors)
    if colors is not None:
        write_result(other, out, colors=transfer_colors(other, textured, dense, colors))
    else:
        write_result(transfer_texture(other, textured, dense), out, image=image)
    print(f"texture of {textured.name} carried onto {other.name} ({other.n_vertices} vertices), written to {out}")
    return 0


def add_texture_command(sub: argparse._SubParsersAction) -> None:
    """Register ``transfer-texture`` on a subparsers object."""
    t = sub.add_parser("transfer-texture", help="carry the texture of TEXTURED onto OTHER through the map")
    t.add_argument("textured")
    t.add_argument("other")
    t.add_argument("-o", "--output", required=True, help="OTHER with the carried texture (.obj)")
    add_map_option(t, "OTHER -> TEXTURED")
    t.add_argument("--reference-output", help="also write TEXTURED with its (generated) texture here (.obj)")
    add_texture_options(t)
    add_solver_options(t, "matching (when no --map is given)")
    t.set_defaults(run=_cmd_transfer_texture)
