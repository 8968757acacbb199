"""Command line of the viewer: ``python run_app.py [--source A] [--target B] ...``."""

from __future__ import annotations

import argparse

__all__ = ["build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the scripted start."""
    parser = argparse.ArgumentParser(
        prog="run_app.py",
        description="Interactive GMDS viewer. With no mesh arguments it opens the generated demo pair.",
    )
    parser.add_argument("--source", help="source mesh (.obj .off .ply .stl)")
    parser.add_argument("--target", help="target mesh")
    parser.add_argument("--seeds", help="seed pairs as SRC_IDS:TGT_IDS, e.g. 12,40,77:3,99,150")
    parser.add_argument("--mask", help="source mask: vertex ids one a line, or a .npy bool array")
    parser.add_argument("--session", help="open a saved session (.gmds)")
    parser.add_argument("--gt", help="ground truth: 'identity' or a vertex map (.map, .txt): line i = 0-based "
                        "target vertex of source vertex i (template points: Solve > Ground Truth from File)")
    parser.add_argument("--samples", type=int, help="samples at the finest level")
    parser.add_argument("--levels", type=int, help="multiresolution levels")
    parser.add_argument(
        "--colour",
        choices=("shape", "patches", "dense", "distortion", "error", "texture"),
        help="colour mode to show",
    )
    parser.add_argument(
        "--texture",
        choices=("own", "grid", "checker", "coords"),
        help="after the run, carry this texture of the target onto the source (both views show it)",
    )
    parser.add_argument(
        "--blend",
        type=float,
        metavar="LAMBDA",
        help="after the run, show the blend (eq. 8) at this lambda (-1..2)",
    )
    parser.add_argument(
        "--level", type=int, help="multiresolution level to show after the run (1 = coarsest), with every marker kind"
    )
    parser.add_argument("--run", action="store_true", help="start the solver at once")
    parser.add_argument("--screenshot", metavar="PNG", help="save a screenshot when ready (after --run ends)")
    parser.add_argument(
        "--quit-when-done",
        action="store_true",
        help="quit once the run and the screenshot are done (exit code 1 on any error)",
    )
    parser.add_argument("--assets", default="assets", help="folder of the generated demo pair")
    parser.add_argument("--size", default="1500x900", help="window size WxH")
    return parser
