"""The spectral refinement started from the ground truth: how close to the truth its fixed point is.

Usage::

    .venv/bin/python benchmarks/refinement_floor.py [--faust 40] [--sizes 150/3,110/5]
        [--out docs/refinement_floor.md]

For each faust_r pair (pairs.txt, spread evenly as in benchmarks/faust_r.py) the true map of every
source vertex (the true image of its nearest template point) is refined by
``gmds_core.spectral.refine.refine_map`` with each ``last_modes/step`` setting (the rest of
:class:`~gmds_core.spectral.refine.RefineOptions` default), and both maps are scored by the
project's evaluator at the template points, as in docs/faust_r_benchmark.md. A refinement whose
fixed point is the truth would keep the start's error; the error it ends with is what the
refinement itself costs, which a better start cannot take away.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree
from threadpoolctl import threadpool_limits

from gmds_core import GeodesicOracle, SurfacePoints, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.spectral.refine import RefineOptions, refine_map

sys.path.insert(0, str(Path(__file__).resolve().parent))
from faust_r import faust_pairs  # noqa: E402


def true_map(source, target, truth) -> SurfacePoints:
    """The image of every source vertex: the true image of the template point nearest it."""
    _, nearest = cKDTree(source.vertices[truth.source_vertices]).query(source.vertices)
    return SurfacePoints.from_vertices(target, truth.target_vertices[nearest])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--faust", type=int, default=40, help="faust_r pairs, spread over pairs.txt")
    parser.add_argument("--sizes", default="150/3", help="last_modes/step settings, comma-separated")
    parser.add_argument("--out", type=Path, default=None, help="Markdown table to write")
    args = parser.parse_args(argv)
    settings = [tuple(int(x) for x in item.split("/")) for item in args.sizes.split(",")]
    header = ["pair", "start direct"] + [f"refined {m}/{s} direct" for m, s in settings] + ["seconds"]
    rows, errors = [], []
    for pair in faust_pairs(args.faust, None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # faust_r scans have vertices at one position
            source, target = read_mesh(pair.source), read_mesh(pair.target)
        truth = pair.read_truth(source, target)
        oracle = GeodesicOracle(target)
        start = true_map(source, target, truth)
        found = [evaluate_truth(oracle, truth, start).mean]
        began = time.perf_counter()
        for modes, step in settings:
            with threadpool_limits(limits=1, user_api="blas"):
                refined = refine_map(source, target, start, RefineOptions(last_modes=modes, step=step))
            found.append(evaluate_truth(oracle, truth, refined).mean)
        errors.append(found)
        rows.append([f"{pair.source.stem} -> {pair.target.stem} (line {pair.line})"]
                    + [f"{e:.4f}" for e in found] + [f"{time.perf_counter() - began:.1f}"])
        print(" | ".join(rows[-1]), flush=True)
    means = np.mean(errors, axis=0)
    summary = "Mean direct error: start {}; ".format(f"{means[0]:.4f}") + ", ".join(
        f"refined {m}/{s} {e:.4f}" for (m, s), e in zip(settings, means[1:]))
    print(summary)
    if args.out is not None:
        command = "`.venv/bin/python benchmarks/refinement_floor.py " + shlex.join(argv or sys.argv[1:]) + "`"
        lines = ["# The spectral refinement started from the ground truth", "", f"Command: {command}", "",
                 __doc__.split("\n\n")[3].strip(), "",
                 "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        lines += ["", summary + ".", ""]
        replace_file(args.out, "\n".join(lines).encode())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
