"""GMDS against pyFM's WKS + ZoomOut on 20k-80k vertex pairs: seconds, peak memory and error (issue 16).

Usage::

    .venv/bin/python benchmarks/large_scans.py [--only PAIR ...] [--points 500] [--only-gmds]
        [--option NAME=VALUE ...] [--out docs/large_scans_benchmark.md]

The pairs are shared meshes Loop-subdivided (``trimesh.remesh.subdivide_loop``: every triangle
into four, the old vertices smoothed in place and the new ones after them, so the ground truth
of the old vertices carries over): horse and cat reference -> pose 01 once (33,705 and 28,826
vertices), the neutral face -> mouthSmile_L once (37,280), faust_r lines 10 and 20 once (about
20,000) and twice (about 80,000), and the native camel reference -> pose 01 (21,887).

Each method runs in a process of its own (``spawn``), so that its peak resident memory
(``ru_maxrss``) is its own: GMDS is ``gmds_core.match(source, target, options, dense=True)`` with
default options unless overridden, ZoomOut is benchmarks/faust_r.py's ``run_zoomout`` (its README
settings). Seconds are the wall time of the whole match in that process after the meshes were
built. Both maps are scored on one target oracle at ``--points`` true pairs drawn with a seeded
generator (every true pair would need a fast-marching row per pair on the full target: 5,000 rows
of an 80,000-vertex mesh take longer than both matches). The Markdown table is rewritten
atomically after every pair.
"""

from __future__ import annotations

import argparse
import multiprocessing
import resource
import shlex
import sys
import time
import warnings
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import trimesh

from gmds_core import GeodesicOracle, GMDSOptions, SurfacePoints, TriMesh, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.io.ground_truth import GroundTruth
from gmds_core.solver.evaluation import evaluate_truth

sys.path.insert(0, str(Path(__file__).resolve().parent))
from faust_r import DATA, Outcome, Pair, cells, face_pairs, faust_pairs, first_line, parse_options, run_gmds, run_zoomout  # noqa: E402


@dataclass(frozen=True)
class LargePair:
    """A pair of the shared data and how many times both meshes are Loop-subdivided."""

    name: str
    pair: Pair
    subdivisions: int


def large_pairs() -> list[LargePair]:
    """The benchmark's pairs, smallest first."""
    sumner = DATA / "sumner"
    by_line = {p.line: p for p in faust_pairs(0, [10, 20])}
    face = next(p for p in face_pairs() if p.target.stem == "mouthSmile_L")
    camel = Pair("sumner camel", sumner / "camel-poses/camel-reference.obj", sumner / "camel-poses/camel-01.obj",
                 "identity", sumner / "symmetry/camel.sym")
    out = [LargePair(f"faust_r line {k} x1", by_line[k], 1) for k in (10, 20)]
    out.append(LargePair("camel (native)", camel, 0))
    for kind in ("cat", "horse"):
        out.append(LargePair(f"{kind} x1", Pair(f"sumner {kind}", sumner / f"{kind}-poses/{kind}-reference.obj",
                                                sumner / f"{kind}-poses/{kind}-01.obj", "identity",
                                                sumner / f"symmetry/{kind}.sym"), 1))
    out.append(LargePair("face mouthSmile_L x1", face, 1))
    out += [LargePair(f"faust_r line {k} x2", by_line[k], 2) for k in (10, 20)]
    return out


def read_pair(large: LargePair) -> tuple[TriMesh, TriMesh, GroundTruth]:
    """Both meshes, subdivided, and the pair's ground truth (read on the meshes as shipped: the
    old vertices keep their indices)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # faust_r: vertices at one position; camel: non-manifold edges
        source, target = read_mesh(large.pair.source), read_mesh(large.pair.target)
    truth = large.pair.read_truth(source, target)
    if large.subdivisions:
        source, target = (TriMesh(*trimesh.remesh.subdivide_loop(m.vertices, m.faces, iterations=large.subdivisions),
                                  name=m.name) for m in (source, target))
    return source, target, truth


def scored(truth: GroundTruth, points: int) -> GroundTruth:
    """``points`` of the true pairs, drawn with a seeded generator (all when fewer)."""
    if len(truth) <= points:
        return truth
    keep = np.sort(np.random.default_rng(0).choice(len(truth), points, replace=False))
    mirror = None if truth.target_mirror is None else truth.target_mirror[keep]
    return GroundTruth(truth.source_vertices[keep], truth.target_vertices[keep], mirror, truth.description)


def _method_process(method: str, arrays, options: GMDSOptions, answer) -> None:
    """Run one method in this process; send back its map, seconds and peak RSS (or the failure)."""
    source, target = (TriMesh(v, f) for v, f in arrays)
    try:
        dense, seconds = run_gmds(source, target, options) if method == "GMDS" else run_zoomout(source, target)
        answer.send(("ok", dense.faces, dense.bary, seconds, _peak_rss_gib()))
    except Exception as exc:  # a failed method is a result
        answer.send(("failed", first_line(exc), _peak_rss_gib()))


def _peak_rss_gib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def run_method(method: str, source: TriMesh, target: TriMesh, options: GMDSOptions) -> tuple:
    """One method in a fresh process; its answer."""
    context = multiprocessing.get_context("spawn")
    receive, send = context.Pipe(duplex=False)
    arrays = ((source.vertices, source.faces), (target.vertices, target.faces))
    process = context.Process(target=_method_process, args=(method, arrays, options, send))
    start = time.perf_counter()
    process.start()
    send.close()
    try:
        answer = receive.recv()
    except EOFError:  # killed (out of memory) before answering
        answer = ("failed", f"the process ended with code {process.exitcode}", float("nan"))
    process.join()
    return answer, time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", action="append", metavar="NAME", help="run only the pairs whose name contains NAME")
    parser.add_argument("--points", type=int, default=500, help="true pairs scored per pair (default 500)")
    parser.add_argument("--only-gmds", action="store_true", help="run GMDS alone (no pyFM)")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="override a GMDSOptions field, e.g. --option coarse_mesh_vertices=0")
    parser.add_argument("--out", default="docs/large_scans_benchmark.md")
    args = parser.parse_args(argv)
    options = parse_options(args.option)
    pairs = [p for p in large_pairs() if not args.only or any(name in p.name for name in args.only)]
    if not pairs:
        raise SystemExit(f"--only {args.only}: no pair matches; the pairs are {[p.name for p in large_pairs()]}")
    methods = ["GMDS"] if args.only_gmds else ["GMDS", "ZoomOut"]
    command = shlex.join(getattr(sys, "orig_argv", sys.argv))
    rows = []
    for large in pairs:
        source, target, truth = read_pair(large)
        truth = scored(truth, args.points)
        answers = {m: run_method(m, source, target, options)[0] for m in methods}
        oracle = GeodesicOracle(target)
        outcomes = {}
        for method, answer in answers.items():
            if answer[0] == "ok":
                _, faces, bary, seconds, peak = answer
                report = evaluate_truth(oracle, truth, SurfacePoints(faces, bary))
                outcomes[method] = (report, seconds, peak, "")
            else:
                outcomes[method] = (None, float("nan"), answer[2], answer[1])
        rows.append((large, source.n_vertices, target.n_vertices, outcomes))
        text = "  ".join(_progress(m, o) for m, o in outcomes.items())
        print(f"{large.name:24s} {source.n_vertices:6d} -> {target.n_vertices:6d}  {text}", flush=True)
        write_table(rows, methods, Path(args.out), command, options, args.points)
    print(f"written to {args.out}", flush=True)
    return 0


def _progress(method: str, outcome) -> str:
    report, seconds, peak, failure = outcome
    if report is None:
        return f"{method} failed ({failure}), peak {peak:.2f} GiB"
    return (f"{method} direct {report.mean:.4f} symmetric {report.symmetric_mean:.4f}"
            f"{' MIRRORED' if report.flipped else ''} {seconds:.1f} s peak {peak:.2f} GiB")


def write_table(rows, methods: list[str], out: Path, command: str, options: GMDSOptions, points: int) -> None:
    """The Markdown report, written atomically."""
    overridden = {f.name: getattr(options, f.name) for f in fields(GMDSOptions)
                  if getattr(options, f.name) != getattr(GMDSOptions(), f.name)}
    head = " | ".join(f"{m} {c}" for m in methods for c in ("direct", "symmetric", "mirrored", "s", "peak GiB"))
    lines = [
        "# Large pairs: GMDS against WKS + ZoomOut (pyFM)",
        "",
        f"Command: `{command}`",
        "",
        f"GMDS options: {overridden if overridden else 'default'}. Each method in a process of its own; seconds "
        "are the whole match with the map of every source vertex, peak GiB the process's peak resident memory "
        f"(Python and the libraries included). Errors as in docs/faust_r_benchmark.md, at {points} true pairs "
        "drawn with a seeded generator.",
        "",
        f"| pair | vertices | {head} |" + (" GMDS / ZoomOut time |" if len(methods) == 2 else ""),
        "|---|---|" + "---|" * (5 * len(methods) + (len(methods) == 2)),
    ]
    for large, n_source, n_target, outcomes in rows:
        values = []
        for m in methods:
            report, seconds, peak, failure = outcomes[m]
            values += cells(Outcome(report, seconds, failure)) + [f"{peak:.2f}"]
        ratio = ""
        if len(methods) == 2 and all(outcomes[m][0] is not None for m in methods):
            ratio = f" {outcomes['GMDS'][1] / outcomes['ZoomOut'][1]:.2f} |"
        lines.append(f"| {large.name} | {n_source:,} -> {n_target:,} | " + " | ".join(values) + " |" + ratio)
    out.parent.mkdir(parents=True, exist_ok=True)
    replace_file(out, ("\n".join(lines) + "\n").encode())


if __name__ == "__main__":
    sys.exit(main())
