"""``gmds demo``: match the generated demo pair in ``assets/`` and report its accuracy."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..geodesics.oracle import GeodesicOracle
from ..io.mesh_io import read_mesh
from ..shapes.demo_pair import ensure_demo_pair
from ..solver.evaluation import evaluate_map
from ..solver.gmds import GMDSOptions, GMDSProblem
from .solving import run_match

__all__ = ["add_demo_command"]


def _cmd_demo(args) -> int:
    folder = Path(args.assets)
    src_path, tgt_path = ensure_demo_pair(folder)
    source, target = read_mesh(src_path), read_mesh(tgt_path)
    print(f"demo pair: {src_path} ({source.n_vertices} vertices) -> {tgt_path}")
    options = GMDSOptions(n_samples=args.samples, levels=args.levels)
    start = time.perf_counter()
    corr = run_match(GMDSProblem(source, target), options, sys.stderr)
    out = folder / "demo_result.npz"
    corr.save(out)
    report = evaluate_map(GeodesicOracle(target, options.geodesics), corr.target_points, corr.source_vertices)
    print(f"matched {len(corr.source_vertices)} samples in {time.perf_counter() - start:.1f} s -> {out}")
    print("\n".join(report.lines()))
    return 0


def add_demo_command(sub: argparse._SubParsersAction) -> None:
    """Register ``demo`` on a subparsers object."""
    d = sub.add_parser("demo", help="match the generated demo pair in assets/ and report its accuracy")
    d.add_argument("--assets", default="assets")
    d.add_argument("--samples", type=int, default=200)
    d.add_argument("--levels", type=int, default=6)
    d.set_defaults(run=_cmd_demo)
