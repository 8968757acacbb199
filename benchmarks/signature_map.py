"""The signatures' map alone (the rival of GMDS's finished map) on faust_r, under several settings.

Usage::

    .venv/bin/python benchmarks/signature_map.py [--faust 40 | --pairs 155,0] [--widths 0.07,0.143]
        [--global-modes 0,60] [--out docs/signature_map_benchmark.md]

For every pair of faust_r/pairs.txt (spread evenly, as benchmarks/faust_r.py) and every band width
(``FunctionalMapOptions.energy_width``) the orientation-aware functional map is fitted once, and its
point map is refined (``iter_refine``) with each ``global_modes`` (basis sizes up to which every
image is searched over the whole target; 0: descent from the start). Each refined map is scored by
its direct error at the template points (``.vts``, scored as benchmarks/faust_r.py does); the
seconds are those of the refinement alone, with one BLAS thread. A map under
benchmarks/faust_r.py's ``WRONG`` is counted right.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from gmds_core import GeodesicOracle, SurfacePoints, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.generators import drain
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.spectral.functional_map import FunctionalMapOptions, oriented_functional_map, point_map
from gmds_core.spectral.laplacian import prefetch_eigenpairs
from gmds_core.spectral.refine import RefineOptions, iter_refine, spectral_bases

sys.path.insert(0, str(Path(__file__).resolve().parent))
from faust_r import WRONG, faust_pairs  # noqa: E402


def numbers(text: str, kind=float) -> list:
    """A comma-separated list of numbers."""
    return [kind(item) for item in text.split(",") if item.strip()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--faust", type=int, default=40, metavar="N", help="N faust_r pairs spread evenly")
    parser.add_argument("--pairs", help="comma-separated line indices of faust_r/pairs.txt (instead of --faust)")
    parser.add_argument("--widths", default="0.07", help="comma-separated band widths (fractions of the log range)")
    parser.add_argument("--global-modes", default="60", help="comma-separated global_modes of the refinement")
    parser.add_argument("--out", default="docs/signature_map_benchmark.md")
    args = parser.parse_args(argv)
    widths, globals_ = numbers(args.widths), numbers(args.global_modes, int)
    settings = [(w, g) for w in widths for g in globals_]
    pairs = faust_pairs(args.faust, numbers(args.pairs, int) if args.pairs else None)
    command = ".venv/bin/python benchmarks/signature_map.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    head = ["pair"] + [f"width {w:g}, global {g}" for w, g in settings]
    rows, errors, seconds = [], np.zeros((len(pairs), len(settings))), np.zeros((len(pairs), len(settings)))
    with threadpool_limits(1), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the faust_r files have vertices at one position
        for p, pair in enumerate(pairs):
            source, target = read_mesh(pair.source), read_mesh(pair.target)
            truth = pair.read_truth(source, target)
            oracle = GeodesicOracle(target, "fmm")
            for mesh in (source, target):  # computed once, outside the timed refinements
                prefetch_eigenpairs(mesh, [RefineOptions().last_modes, FunctionalMapOptions().signature_modes])
            for w in widths:
                options = replace(FunctionalMapOptions(), energy_width=w)
                c = oriented_functional_map(source, target, options)
                phi_s, phi_t = spectral_bases(source, target, options.signature_modes)
                start = SurfacePoints.from_vertices(target, point_map(c, phi_s, phi_t))
                for g in globals_:
                    s = settings.index((w, g))
                    begun = time.perf_counter()
                    mapped = drain(iter_refine(source, target, start, RefineOptions(global_modes=g)))
                    seconds[p, s] = time.perf_counter() - begun
                    errors[p, s] = evaluate_truth(oracle, truth, mapped).mean
            rows.append([f"{pair.label} {pair.source.stem} -> {pair.target.stem}"]
                        + [f"{e:.4f} ({t:.1f} s)" for e, t in zip(errors[p], seconds[p])])
            print(" | ".join(rows[-1]), flush=True)
            done = errors[:p + 1]
            lines = [
                "# The signatures' map alone on faust_r", "",
                f"Command: `{command}`", "",
                "Direct error at the template points over sqrt(area) of the refined map, and the "
                "refinement's seconds (one BLAS thread); see the script's docstring.", "",
                "| " + " | ".join(head) + " |", "|" + "---|" * len(head),
                *("| " + " | ".join(row) + " |" for row in rows), "",
                "| setting | pairs | mean direct | right (< %g) | mean seconds |" % WRONG, "|---|---|---|---|---|",
                *(f"| width {w:g}, global {g} | {len(done)} | {done[:, s].mean():.4f} | "
                  f"{int(np.sum(done[:, s] < WRONG))} | {seconds[:p + 1, s].mean():.2f} |"
                  for s, (w, g) in enumerate(settings)), "",
            ]
            replace_file(Path(args.out), "\n".join(lines).encode())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
