"""GMDS against pyFM's WKS + ZoomOut on FAUST_r (and optionally the sumner and face sets).

Usage::

    .venv/bin/python benchmarks/faust_r.py [--faust 40 | --pairs 0,20,40] [--sumner] [--faces]
        [--only-gmds | --no-peer] [--option NAME=VALUE ...] [--source-share 0.4]
        [--target-share 0.4] [--out docs/faust_r_benchmark.md]

In one process, for every pair: our automatic match ``gmds_core.match(source, target, dense=True)``
(default options unless overridden) and pyFM (PyPI ``pyfmaps``, ``pip install -e ".[bench]"``)
with its README settings: WKS descriptors, a 30 x 30 functional map refined by ZoomOut to 110 x 110,
and the point-to-point map of every source vertex. Both maps are scored by
:func:`gmds_core.solver.evaluation.evaluate_truth` at the same points: the 5,000 template points of
FAUST_r (``.vts``, the literature's protocol), every source vertex on the sumner and face pairs
(identity truth, or lion2cat.txt), with the left/right mirror from ``.sym.vts`` or the ``.sym``
maps. Seconds are the wall time of the whole match after the meshes were read (geodesics,
eigenpairs, descriptors included), not of the scoring.

With ``--source-share`` each source is first decimated to that share of its vertices (quadric
error decimation, :func:`gmds_core.solver.decimated.decimated_copy`): a pair of other resolutions
and triangulations, as scans meshed apart come; each true pair's source vertex becomes the copy's
vertex nearest it, so the errors include the copy's own offset from the scan (under half an edge
of the copy). ``--target-share`` decimates the targets instead (or as well): the true images and
their mirrors become the copy's nearest vertices.

A method that fails on a pair (pyFM assumes closed manifold meshes) is recorded as failed with the
first line of its exception. On a busy machine OpenBLAS's spinning threads can slow pyFM's
eigen-solves many times over (measured here: 200 eigenpairs of a 5k mesh took 20 s with 2 BLAS threads
while another process ran, 1.3 s with one); ``--blas-threads 1`` limits both methods alike (GMDS keeps
BLAS to one thread during its solve anyway), and the table records the setting. One line a pair is printed as it goes; the Markdown table is rewritten
(atomically) after every pair, so a stopped run keeps the pairs done.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from dataclasses import dataclass, fields, replace
from importlib import metadata
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from gmds_core import Correspondence, GeodesicOracle, GMDSOptions, SurfacePoints, TriMesh, match, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.io.ground_truth import (
    GroundTruth,
    identity_truth,
    read_symmetry,
    read_template_truth,
    read_vertex_map,
)
from gmds_core.solver.decimated import DecimatedCopy, decimated_copy
from gmds_core.solver.evaluation import ErrorReport, evaluate_truth

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
FACE_EXPRESSIONS = ("browInnerUp_L", "cheekPuff_L", "eyeBlink_L", "jawOpen", "mouthPucker", "mouthSmile_L",
                    "mouthSmile_R")
#: a pair whose symmetric error is above this counts as wrong in the summary
WRONG = 0.04
METHODS = ("GMDS", "ZoomOut")


@dataclass(frozen=True)
class Pair:
    """One match to run: the meshes' files and how to read its ground truth."""

    group: str
    source: Path
    target: Path
    truth: str  # "vts", "identity" or a vertex map's path
    symmetry: Path | None = None  # a per-vertex .sym of the target
    line: int | None = None  # the pair's line in faust_r/pairs.txt

    @property
    def label(self) -> str:
        """The set, with the pairs.txt line for faust_r."""
        return self.group if self.line is None else f"{self.group} (line {self.line})"

    def read_truth(self, source: TriMesh, target: TriMesh) -> GroundTruth:
        """The pair's GroundTruth, with mirrors."""
        if self.truth == "vts":
            corres = self.source.parent.parent / "corres"
            s, t = self.source.stem, self.target.stem
            return read_template_truth(corres / f"{s}.vts", corres / f"{t}.vts", source, target,
                                       corres / f"{t}.sym.vts")
        truth = identity_truth(source, target) if self.truth == "identity" else \
            read_vertex_map(self.truth, source, target)
        return truth.with_symmetry(read_symmetry(self.symmetry, target)) if self.symmetry else truth


@dataclass(frozen=True)
class Outcome:
    """One method on one pair: its scores, or why it failed."""

    report: ErrorReport | None
    seconds: float
    failure: str = ""


def faust_pairs(count: int, lines: list[int] | None) -> list[Pair]:
    """Pairs of faust_r/pairs.txt: the given line indices, or ``count`` spread evenly over the list."""
    folder = DATA / "faust_r"
    listed = (folder / "pairs.txt").read_text().split("\n")
    listed = [line.split() for line in listed if line.strip()]
    if lines is None:
        step = max(len(listed) // count, 1) if count else 0
        lines = [k * step for k in range(count)] if count else []
    bad = [k for k in lines if not 0 <= k < len(listed)]
    if bad:
        raise SystemExit(f"--pairs: line {bad[0]} is not in {folder / 'pairs.txt'} (lines 0..{len(listed) - 1})")
    return [Pair("faust_r", folder / f"meshes/{listed[k][0]}.off", folder / f"meshes/{listed[k][1]}.off", "vts", line=k)
            for k in lines]


def sumner_pairs() -> list[Pair]:
    """Cat and horse reference to every pose (identity truth), and lion to cat (lion2cat.txt)."""
    sumner = DATA / "sumner"
    out = []
    for kind, poses in (("cat", 9), ("horse", 10)):
        for k in range(1, poses + 1):
            out.append(Pair(f"sumner {kind}", sumner / f"{kind}-poses/{kind}-reference.obj",
                            sumner / f"{kind}-poses/{kind}-{k:02d}.obj", "identity", sumner / f"symmetry/{kind}.sym"))
    out.append(Pair("sumner lion-cat", sumner / "lion-poses/lion-reference.obj", sumner / "cat-poses/cat-reference.obj",
                    str(sumner / "correspondence/lion2cat.txt"), sumner / "symmetry/cat.sym"))
    return out


def face_pairs() -> list[Pair]:
    """The neutral face to each expression (identity truth, faces/symmetry.sym)."""
    faces = DATA / "faces"
    return [Pair("faces", faces / "generic_neutral_mesh.obj", faces / f"{name}.obj", "identity", faces / "symmetry.sym")
            for name in FACE_EXPRESSIONS]


def parse_options(items: list[str]) -> GMDSOptions:
    """GMDSOptions with ``NAME=VALUE`` overrides, each converted to the field's type."""
    names = {f.name for f in fields(GMDSOptions)}
    overrides = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or name not in names:
            raise SystemExit(f"--option {item!r}: write NAME=VALUE with NAME a GMDSOptions field "
                             f"({', '.join(sorted(names))})")
        default = getattr(GMDSOptions(), name)
        if isinstance(default, bool):
            overrides[name] = value.lower() in ("1", "true", "yes")
        else:
            overrides[name] = type(default)(value)
    return GMDSOptions(**overrides)


def first_line(exc: BaseException) -> str:
    """``Type: the first line of the message``."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def timed_match(source: TriMesh, target: TriMesh, options: GMDSOptions) -> tuple[Correspondence, float]:
    """Our automatic match with the map of every vertex; the correspondence and the wall time."""
    start = time.perf_counter()
    corr = match(source, target, options, dense=True)
    return corr, time.perf_counter() - start


def run_gmds(source: TriMesh, target: TriMesh, options: GMDSOptions) -> tuple[SurfacePoints, float]:
    """Our automatic match; the dense map and the wall time."""
    corr, seconds = timed_match(source, target, options)
    return corr.dense, seconds


def run_zoomout(source: TriMesh, target: TriMesh) -> tuple[SurfacePoints, float]:
    """pyFM's WKS + ZoomOut with its README settings; the vertex map of every source vertex and the wall time."""
    from pyFM.functional import FunctionalMapping
    from pyFM.mesh import TriMesh as FMesh

    start = time.perf_counter()
    mesh_source = FMesh(np.array(source.vertices), np.array(source.faces), area_normalize=True, center=True)
    mesh_target = FMesh(np.array(target.vertices), np.array(target.faces), area_normalize=True, center=True)
    mesh_source.process(k=200)
    mesh_target.process(k=200)
    model = FunctionalMapping(mesh_target, mesh_source)  # maps named _21: source -> target
    model.preprocess(k_process=200, descr_type="WKS", subsample_step=2)
    model.fit(K=30, w_descr=1, w_lap=0.1, w_dcomm=1, w_orient=1)
    fm = model.zoomout_refine(nit=16, step=5)  # 30 -> 110
    p2p = np.asarray(model.get_p2p(fm), dtype=np.int64)  # p2p[i]: the target vertex of source vertex i
    seconds = time.perf_counter() - start
    if p2p.shape != (source.n_vertices,):
        raise RuntimeError(f"pyFM returned a map of shape {p2p.shape}, expected ({source.n_vertices},)")
    return SurfacePoints.from_vertices(target, p2p), seconds


def decimated(mesh: TriMesh, share: float, flag: str) -> DecimatedCopy:
    """``mesh`` decimated to ``share`` of its vertices (``flag`` names the option in the message)."""
    copy = decimated_copy(mesh, round(share * mesh.n_vertices))
    if copy.coarse is mesh:  # main() keeps the share under decimated_copy's ratio: triangles of no area
        raise SystemExit(f"{flag} {share}: decimating {mesh.name} left triangles of no area; try another share")
    return copy


def decimated_source(source: TriMesh, truth: GroundTruth, share: float) -> tuple[TriMesh, GroundTruth]:
    """The source decimated to ``share`` of its vertices, and the truth on the copy's nearest vertices."""
    copy = decimated(source, share, "--source-share")
    return copy.coarse, replace(truth, source_vertices=copy.to_coarse(truth.source_vertices),
                                description=f"{truth.description} (source decimated)")


def decimated_target(target: TriMesh, truth: GroundTruth, share: float) -> tuple[TriMesh, GroundTruth]:
    """The target decimated to ``share`` of its vertices, the true images (and mirrors) on its nearest vertices."""
    copy = decimated(target, share, "--target-share")
    mirror = None if truth.target_mirror is None else copy.to_coarse(truth.target_mirror)
    return copy.coarse, replace(truth, target_vertices=copy.to_coarse(truth.target_vertices), target_mirror=mirror,
                                description=f"{truth.description} (target decimated)")


def run_pair(pair: Pair, options: GMDSOptions, peer: bool, blas_threads: int | None,
             source_share: float | None = None, target_share: float | None = None) -> dict[str, Outcome]:
    """Both methods on one pair, scored on one target oracle (built after the timed matches)."""
    source, target = read_mesh(pair.source), read_mesh(pair.target)
    truth = pair.read_truth(source, target)
    if source_share is not None:
        source, truth = decimated_source(source, truth, source_share)
    if target_share is not None:
        target, truth = decimated_target(target, truth, target_share)
    runners = {"GMDS": lambda: run_gmds(source, target, options)}
    if peer:
        runners["ZoomOut"] = lambda: run_zoomout(source, target)
    maps, outcomes = {}, {}
    for method, runner in runners.items():
        start = time.perf_counter()
        try:
            with threadpool_limits(limits=blas_threads, user_api="blas"):
                maps[method], seconds = runner()
        except Exception as exc:  # a failed method is a result, not the end of the run
            outcomes[method] = Outcome(None, time.perf_counter() - start, first_line(exc))
            continue
        outcomes[method] = Outcome(None, seconds)
    oracle = GeodesicOracle(target)
    for method, dense in maps.items():
        report = evaluate_truth(oracle, truth, dense)
        outcomes[method] = Outcome(report, outcomes[method].seconds)
    return outcomes


def cells(outcome: Outcome | None) -> list[str]:
    """direct, symmetric, mirrored, seconds of one method on one pair."""
    if outcome is None:
        return ["", "", "", ""]
    if outcome.report is None:
        return [f"failed: {outcome.failure.replace('|', '/')}", "", "", f"{outcome.seconds:.1f}"]
    r = outcome.report
    return [f"{r.mean:.4f}", f"{r.symmetric_mean:.4f}", "yes" if r.flipped else "no", f"{outcome.seconds:.1f}"]


def progress(method: str, outcome: Outcome) -> str:
    """One method's part of a pair's printed line."""
    if outcome.report is None:
        return f"{method} failed after {outcome.seconds:.1f} s ({outcome.failure})"
    r = outcome.report
    return (f"{method} direct {r.mean:.4f} symmetric {r.symmetric_mean:.4f}"
            f"{' MIRRORED' if r.flipped else ''} {outcome.seconds:.1f} s")


def summary(rows: list[tuple[Pair, dict[str, Outcome]]], methods: list[str]) -> list[str]:
    """Per group and method: mean direct, mean symmetric, worst symmetric, mirrors, wrong pairs, seconds."""
    lines = ["| set | method | pairs | failed | mean direct | mean symmetric | worst symmetric | mirrored | "
             f"symmetric > {WRONG} | mean seconds |", "|---|---|---|---|---|---|---|---|---|---|"]
    groups = list(dict.fromkeys(p.group for p, _ in rows))
    for group in groups:
        for method in methods:
            done = [o[method] for p, o in rows if p.group == group and method in o]
            ok = [o.report for o in done if o.report is not None]
            failed = len(done) - len(ok)
            if not ok:
                lines.append(f"| {group} | {method} | {len(done)} | {failed} | | | | | | |")
                continue
            sym = np.array([r.symmetric_mean for r in ok])
            lines.append(
                f"| {group} | {method} | {len(done)} | {failed} | {np.mean([r.mean for r in ok]):.4f} | "
                f"{sym.mean():.4f} | {sym.max():.4f} | {sum(r.flipped for r in ok)} | {int(np.sum(sym > WRONG))} | "
                f"{np.mean([o.seconds for o in done if o.report is not None]):.1f} |"
            )
    return lines


def blas_setting(blas_threads: int | None) -> str:
    """How many BLAS threads the methods may use, for the report."""
    default = max((pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"), default=1)
    return f"{blas_threads} (--blas-threads)" if blas_threads else f"the library default ({default})"


def write_table(rows, methods: list[str], out: Path, command: str, options: GMDSOptions, blas: str,
                source_share: float | None = None, target_share: float | None = None) -> None:
    """The Markdown report, written atomically."""
    try:
        peer = f"pyfmaps {metadata.version('pyfmaps')}"
    except metadata.PackageNotFoundError:
        peer = "pyfmaps not installed"
    overridden = {f.name: getattr(options, f.name) for f in fields(GMDSOptions)
                  if getattr(options, f.name) != getattr(GMDSOptions(), f.name)}
    head = " | ".join(f"{m} {c}" for m in methods for c in ("direct", "symmetric", "mirrored", "s"))
    lines = [
        "# GMDS against WKS + ZoomOut (pyFM)",
        "",
        f"Command: `{command}`",
        "",
        f"GMDS: `gmds_core.match(source, target, dense=True)`, options "
        f"{overridden if overridden else 'default'}. ZoomOut: {peer}, `TriMesh(V, F, area_normalize=True, "
        "center=True)`, `process(k=200)`, WKS with `preprocess(k_process=200, subsample_step=2)`, "
        "`fit(K=30, w_descr=1, w_lap=0.1, w_dcomm=1, w_orient=1)`, `zoomout_refine(nit=16, step=5)` (30 -> 110), "
        f"`get_p2p`. One process on {os.cpu_count()} cores; BLAS threads: {blas}.",
        "",
        *([f"Every source decimated to {source_share:g} of its vertices before both matches (--source-share); "
           "each true pair's source vertex is the copy's vertex nearest it.", ""] if source_share else []),
        *([f"Every target decimated to {target_share:g} of its vertices before both matches (--target-share); "
           "each true image (and its mirror) is the copy's vertex nearest it.", ""] if target_share else []),
        "Errors: geodesic distance on the target from each mapped point to its true image over the square root of "
        "the target's area, averaged over the 5,000 template points (faust_r, `.vts`) or over every source vertex "
        "(sumner, faces; both methods through their map of every source vertex). *Symmetric*: per point the "
        "smaller of the errors to the true and to the left/right mirrored image. *Mirrored*: the whole map is "
        "nearer the mirrored truth. Seconds: wall time of the whole match after reading the meshes (geodesics, "
        "eigenpairs, descriptors included; the first GMDS pair may include compiling its kernels).",
        "",
        f"| set | source | target | {head} |",
        "|---|---|---|" + "---|" * (4 * len(methods)),
    ]
    for pair, outcomes in rows:
        values = [c for m in methods for c in cells(outcomes.get(m))]
        lines.append(f"| {pair.label} | {pair.source.stem} | {pair.target.stem} | " + " | ".join(values) + " |")
    lines += ["", "## Summary", ""] + summary(rows, methods)
    out.parent.mkdir(parents=True, exist_ok=True)
    replace_file(out, ("\n".join(lines) + "\n").encode())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--faust", type=int, default=40, metavar="N",
                        help="N pairs spread evenly over faust_r/pairs.txt (every len//N-th line; 0: none)")
    parser.add_argument("--pairs", help="explicit pairs.txt line indices (0-based), e.g. 0,20,40 (instead of --faust)")
    parser.add_argument("--sumner", action="store_true", help="also the sumner cat and horse poses and lion -> cat")
    parser.add_argument("--faces", action="store_true", help="also the neutral face to each expression")
    parser.add_argument("--only-gmds", "--no-peer", dest="only_gmds", action="store_true",
                        help="run GMDS alone (no pyFM)")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="override a GMDSOptions field, e.g. --option n_samples=300")
    parser.add_argument("--blas-threads", type=int, metavar="N",
                        help="limit BLAS to N threads for both methods (default: the library's own)")
    parser.add_argument("--source-share", type=float, metavar="S",
                        help="decimate every source to this share of its vertices (0 < S < 0.5) before matching")
    parser.add_argument("--target-share", type=float, metavar="S",
                        help="decimate every target to this share of its vertices (0 < S < 0.5) before matching")
    parser.add_argument("--out", default="docs/faust_r_benchmark.md")
    args = parser.parse_args(argv)
    for flag, share in (("--source-share", args.source_share), ("--target-share", args.target_share)):
        if share is not None and not 0 < share < 0.5:
            raise SystemExit(f"{flag} {share}: give a share between 0 and 0.5, e.g. 0.4")
    options = parse_options(args.option)
    if not args.only_gmds:
        try:
            import pyFM  # noqa: F401
        except ImportError:
            raise SystemExit('pyFM is not installed: pip install -e ".[bench]", or pass --only-gmds') from None
    lines = None
    if args.pairs:
        try:
            lines = [int(v) for v in args.pairs.split(",") if v.strip()]
        except ValueError:
            raise SystemExit(f"--pairs {args.pairs!r}: give line indices separated by commas, e.g. 0,20,40") from None
    pairs = faust_pairs(args.faust, lines)
    if args.sumner:
        pairs += sumner_pairs()
    if args.faces:
        pairs += face_pairs()
    methods = ["GMDS"] if args.only_gmds else list(METHODS)
    command = shlex.join(getattr(sys, "orig_argv", sys.argv))
    out, rows = Path(args.out), []
    blas = blas_setting(args.blas_threads)
    for pair in pairs:
        outcomes = run_pair(pair, options, not args.only_gmds, args.blas_threads, args.source_share,
                            args.target_share)
        rows.append((pair, outcomes))
        text = "  ".join(progress(m, outcomes[m]) for m in methods)
        print(f"{pair.label:18s} {pair.source.stem:22s} -> {pair.target.stem:14s} {text}", flush=True)
        write_table(rows, methods, out, command, options, blas, args.source_share, args.target_share)
    print(f"written to {out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
