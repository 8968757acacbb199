"""Partial sources onto whole targets: GMDS against pyFM's WKS + ZoomOut on cut meshes (issue 18).

Usage::

    .venv/bin/python benchmarks/partial_scans.py [--faust 20] [--sumner] [--cuts hand,legs_knee,...]
        [--only-gmds] [--cut-target] [--option NAME=VALUE ...] [--out docs/partial_scans_benchmark.md]

Every source of the pairs (faust_r/pairs.txt, spread evenly; with ``--sumner`` also the cat and
horse reference onto each pose) is cut, then matched onto its whole target by both methods
(``gmds_core.match`` with the map of every vertex, and benchmarks/faust_r.py's ``run_zoomout``);
the errors are scored at the true pairs whose source vertex is left, as in
docs/faust_r_benchmark.md. With ``--cut-target`` the roles turn: the pair's whole target scan is
matched onto the pair's source scan cut, the errors are scored at the true pairs whose target
vertex is left, and the table says which share of the others GMDS reports unmatched.

The cuts are geodesic balls of the source, sized in units of its length L (the geodesic
distance between the two farthest of its extremities):

- ``hand``: within 0.15 L of a hand's tip (the hand and wrist);
- ``arm``: within 0.3 L of a hand's tip (hand and forearm);
- ``legs_knee``: within 0.28 L of either foot's tip (both legs below the knees);
- ``legs_thigh``: within 0.4 L of either foot (both legs from mid-thigh);
- ``head``: within 0.15 L of the top of the head (cut at the neck);
- ``hole``: within 0.05 L of the point of the torso farthest from every extremity (a hole inside).

The extremities are found on the first scan of faust_r (farthest point sampling from its most
central vertex: two hands, the head, two feet, told apart by height) and carried to every scan by
the template points (``.vts``), so a cut removes the same part of every person. The sumner
animals get ``limb`` (within 0.15 L of the first extremity found on each reference: a foot or the
tail or the head, the same on every pose through the identity) and ``hole``. A cut keeps the
largest connected piece (``gmds_core.solver.partial.crop``). The Markdown table is rewritten
atomically after every match.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from gmds_core import GeodesicOracle, GMDSOptions, SurfacePoints, TriMesh, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.io.ground_truth import GroundTruth
from gmds_core.solver.evaluation import evaluate_truth
from gmds_core.solver.partial import crop

sys.path.insert(0, str(Path(__file__).resolve().parent))
from faust_r import (  # noqa: E402
    DATA,
    WRONG,
    Outcome,
    Pair,
    cells,
    faust_pairs,
    first_line,
    parse_options,
    run_zoomout,
    timed_match,
)

HUMAN_CUTS = {"hand": ("hand", 0.15), "arm": ("hand", 0.3), "legs_knee": ("feet", 0.28),
              "legs_thigh": ("feet", 0.40), "head": ("head", 0.15), "hole": ("torso", 0.05)}
ANIMAL_CUTS = {"limb": ("first", 0.15), "hole": ("torso", 0.05)}


def _read(path: Path) -> TriMesh:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # faust_r scans have vertices at one position
        return read_mesh(path)


def _extremities(mesh: TriMesh, oracle: GeodesicOracle) -> tuple[np.ndarray, int]:
    """Five extremities (farthest points from the most central vertex) and the torso vertex
    farthest from all of them."""
    centre = int(np.argmin(np.linalg.norm(mesh.vertices - mesh.vertices.mean(axis=0), axis=1)))
    ends = farthest_point_sampling(oracle, 6, first=np.array([centre]))[1:]
    torso = int(np.argmax(oracle.distance_to_set(ends)))
    return ends, torso


def human_landmarks() -> dict[str, np.ndarray]:
    """Template point ids of the faust_r landmarks: ``hand`` (one), ``feet`` (two), ``head``, ``torso``."""
    folder = DATA / "faust_r"
    mesh = _read(folder / "meshes/tr_reg_000.off")
    template = np.loadtxt(folder / "corres/tr_reg_000.vts", dtype=np.int64) - 1
    ends, torso = _extremities(mesh, GeodesicOracle(mesh))
    height = mesh.vertices[ends, 1]  # faust_r scans stand along +y
    order = np.argsort(height)

    def point(vertex: int) -> int:
        return int(np.argmin(np.linalg.norm(mesh.vertices[template] - mesh.vertices[vertex], axis=1)))

    feet, head, hands = order[:2], order[-1], order[2:4]
    return {"feet": np.array([point(ends[k]) for k in feet]), "head": np.array([point(ends[head])]),
            "hand": np.array([point(ends[hands[0]])]), "torso": np.array([point(torso)])}


@dataclass(frozen=True)
class CutPair:
    """One pair and one cut of its source."""

    pair: Pair
    cut: str


def cut_source(source: TriMesh, centres: np.ndarray, fraction: float) -> tuple[TriMesh, np.ndarray]:
    """The source without its geodesic ball of ``fraction`` L around ``centres``; the kept vertices' ids."""
    oracle = GeodesicOracle(source)
    ends, _ = _extremities(source, oracle)
    length = float(oracle.rows(ends)[:, ends].max())
    removed = oracle.distance_to_set(centres) < fraction * length
    return crop(source, removed)


def cut_truth(truth: GroundTruth, kept: np.ndarray, n_source: int) -> GroundTruth:
    """The true pairs whose source vertex is left, on the cut source's vertex ids."""
    new_id = np.full(n_source, -1)
    new_id[kept] = np.arange(len(kept))
    left = new_id[truth.source_vertices] >= 0
    mirror = None if truth.target_mirror is None else truth.target_mirror[left]
    return GroundTruth(new_id[truth.source_vertices[left]], truth.target_vertices[left], mirror,
                       f"{truth.description} (cut)")


def centres_of(cut: CutPair, source: TriMesh, landmarks: dict[str, np.ndarray]) -> np.ndarray:
    """The source vertices the cut's ball is centred on."""
    kind = (HUMAN_CUTS if cut.pair.truth == "vts" else ANIMAL_CUTS)[cut.cut][0]
    if cut.pair.truth == "vts":
        template = np.loadtxt(cut.pair.source.parent.parent / f"corres/{cut.pair.source.stem}.vts", dtype=np.int64) - 1
        return template[landmarks[kind]]
    ends, torso = _extremities(source, GeodesicOracle(source))
    return np.array([torso]) if kind == "torso" else ends[:1]


def cut_target_truth(truth: GroundTruth, kept: np.ndarray, n_target: int) -> GroundTruth:
    """The true pairs whose target vertex is left, on the cut target's vertex ids (a mirror image
    that was cut away is replaced by the true image)."""
    new_id = np.full(n_target, -1)
    new_id[kept] = np.arange(len(kept))
    left = new_id[truth.target_vertices] >= 0
    target = new_id[truth.target_vertices[left]]
    mirror = None
    if truth.target_mirror is not None:
        mirror = new_id[truth.target_mirror[left]]
        mirror = np.where(mirror >= 0, mirror, target)
    return GroundTruth(truth.source_vertices[left], target, mirror, f"{truth.description} (cut target)")


def run(cut: CutPair, options: GMDSOptions, peer: bool, landmarks, cut_target: bool = False
        ) -> tuple[float, dict[str, Outcome], str]:
    """Cut the pair's source scan, run both methods, score them.

    With ``cut_target`` the cut scan is the target and the pair's whole target scan the source.

    Returns
    -------
    removed : float
        The removed share of the cut scan's area.
    outcomes : dict of Outcome
    flagged : str
        With ``cut_target``: the shares of the true pairs whose image was cut away, and of the
        others, that GMDS reports unmatched ("" otherwise).
    """
    scan, whole = _read(cut.pair.source), _read(cut.pair.target)
    fraction = (HUMAN_CUTS if cut.pair.truth == "vts" else ANIMAL_CUTS)[cut.cut][1]
    cropped, kept = cut_source(scan, centres_of(cut, scan, landmarks), fraction)
    removed = 1.0 - cropped.area / scan.area
    if cut_target:
        turned = replace(cut.pair, source=cut.pair.target, target=cut.pair.source)
        full_truth = turned.read_truth(whole, scan)
        truth = cut_target_truth(full_truth, kept, scan.n_vertices)
        source, target = whole, cropped
    else:
        truth = cut_truth(cut.pair.read_truth(scan, whole), kept, scan.n_vertices)
        source, target = cropped, whole
    kept_by_gmds = {}

    def gmds():  # run_gmds, keeping the unmatched vertices
        corr, seconds = timed_match(source, target, options)
        kept_by_gmds["unmatched"] = corr.unmatched
        return corr.dense, seconds

    runners = {"GMDS": gmds}
    if peer:
        runners["ZoomOut"] = lambda: run_zoomout(source, target)
    outcomes, maps = {}, {}
    for method, runner in runners.items():
        start = time.perf_counter()
        try:
            with threadpool_limits(limits=1, user_api="blas"):
                maps[method], seconds = runner()
            outcomes[method] = Outcome(None, seconds)
        except Exception as exc:  # a failed method is a result
            outcomes[method] = Outcome(None, time.perf_counter() - start, first_line(exc))
    oracle = GeodesicOracle(target)
    for method, dense in maps.items():
        outcomes[method] = Outcome(evaluate_truth(oracle, truth, SurfacePoints(dense.faces, dense.bary)),
                                   outcomes[method].seconds)
    flagged = ""
    if cut_target and kept_by_gmds.get("unmatched") is not None:
        unmatched = kept_by_gmds["unmatched"]
        gone = ~np.isin(full_truth.target_vertices, kept)
        flagged = (f"{np.mean(unmatched[full_truth.source_vertices[gone]]):.2f} / "
                   f"{np.mean(unmatched[truth.source_vertices]):.3f}")
    return removed, outcomes, flagged


def summary(rows, methods: list[str]) -> list[str]:
    """Per cut and method: mean direct, mean symmetric, worst symmetric, mirrors, wrong, failed."""
    lines = [f"| cut | method | matches | failed | mean direct | mean symmetric | worst symmetric | mirrored | "
             f"symmetric > {WRONG} |", "|---|---|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(row[0].cut for row in rows):
        for method in methods:
            done = [row[2][method] for row in rows if row[0].cut == name]
            ok = [o.report for o in done if o.report is not None]
            if not ok:
                lines.append(f"| {name} | {method} | {len(done)} | {len(done)} | | | | | |")
                continue
            sym = np.array([r.symmetric_mean for r in ok])
            lines.append(f"| {name} | {method} | {len(done)} | {len(done) - len(ok)} | "
                         f"{np.mean([r.mean for r in ok]):.4f} | {sym.mean():.4f} | {sym.max():.4f} | "
                         f"{sum(r.flipped for r in ok)} | {int(np.sum(sym > WRONG))} |")
    return lines


def write_table(rows, methods: list[str], out: Path, command: str, cut_target: bool = False) -> None:
    """The Markdown report, written atomically."""
    head = " | ".join(f"{m} {c}" for m in methods for c in ("direct", "symmetric", "mirrored", "s"))
    if cut_target:
        title = "# Whole sources onto targets with parts missing: GMDS against WKS + ZoomOut (pyFM)"
        what = ("The pair's target scan whole, matched onto the pair's source scan cut (benchmarks/partial_scans.py's "
                "docstring); errors at the true pairs whose target vertex is left, over the square root of the cut "
                "scan's area. *Flagged*: the share of the true pairs whose image was cut away that GMDS reports "
                "unmatched, and of the others.")
        head += " | GMDS flagged (cut away / kept)"
    else:
        title = "# Partial sources onto whole targets: GMDS against WKS + ZoomOut (pyFM)"
        what = ("Each source cut (benchmarks/partial_scans.py's docstring), matched onto the whole target; errors at "
                "the true pairs whose source vertex is left, over the square root of the target's area.")
    columns = 4 * len(methods) + cut_target
    lines = [title, "", f"Command: `{command}`", "", what, "",
             f"| set | cut scan | whole scan | cut | area removed | {head} |", "|---|---|---|---|---|" + "---|" * columns]
    for cut, removed, outcomes, flagged in rows:
        values = [c for m in methods for c in cells(outcomes.get(m))] + ([flagged] if cut_target else [])
        lines.append(f"| {cut.pair.label} | {cut.pair.source.stem} | {cut.pair.target.stem} | {cut.cut} | "
                     f"{100 * removed:.0f} % | " + " | ".join(values) + " |")
    lines += ["", "## Summary", ""] + summary(rows, methods)
    out.parent.mkdir(parents=True, exist_ok=True)
    replace_file(out, ("\n".join(lines) + "\n").encode())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--faust", type=int, default=20, metavar="N", help="N faust_r pairs spread evenly (0: none)")
    parser.add_argument("--sumner", action="store_true", help="also the cat and horse reference onto each pose")
    parser.add_argument("--cuts", help=f"comma-separated cuts (default all): {', '.join(HUMAN_CUTS)}; "
                                       f"the animals: {', '.join(ANIMAL_CUTS)}")
    parser.add_argument("--only-gmds", action="store_true", help="run GMDS alone (no pyFM)")
    parser.add_argument("--cut-target", action="store_true",
                        help="cut the target instead: the whole scan is matched onto the cut one")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="override a GMDSOptions field")
    parser.add_argument("--out", default="docs/partial_scans_benchmark.md")
    args = parser.parse_args(argv)
    options = parse_options(args.option)
    chosen = None if not args.cuts else [c.strip() for c in args.cuts.split(",")]
    unknown = set(chosen or ()) - set(HUMAN_CUTS) - set(ANIMAL_CUTS)
    if unknown:
        raise SystemExit(f"--cuts: unknown {sorted(unknown)}; choose from {sorted(set(HUMAN_CUTS) | set(ANIMAL_CUTS))}")
    cuts = [CutPair(p, c) for c in HUMAN_CUTS if chosen is None or c in chosen for p in faust_pairs(args.faust, None)]
    if args.sumner:
        sumner = DATA / "sumner"
        animals = [Pair(f"sumner {kind}", sumner / f"{kind}-poses/{kind}-reference.obj",
                        sumner / f"{kind}-poses/{kind}-{k:02d}.obj", "identity", sumner / f"symmetry/{kind}.sym")
                   for kind, poses in (("cat", 9), ("horse", 10)) for k in range(1, poses + 1)]
        cuts += [CutPair(p, c) for c in ANIMAL_CUTS if chosen is None or c in chosen for p in animals]
    landmarks = human_landmarks() if any(c.pair.truth == "vts" for c in cuts) else {}
    methods = ["GMDS"] if args.only_gmds else ["GMDS", "ZoomOut"]
    command = shlex.join(getattr(sys, "orig_argv", sys.argv))
    rows = []
    for cut in cuts:
        removed, outcomes, flagged = run(cut, options, not args.only_gmds, landmarks, args.cut_target)
        rows.append((cut, removed, outcomes, flagged))
        text = "  ".join(f"{m} {' / '.join(cells(outcomes[m])[:2])} {cells(outcomes[m])[3]} s" for m in methods)
        print(f"{cut.pair.label:18s} {cut.pair.source.stem:15s} -> {cut.pair.target.stem:14s} {cut.cut:10s} "
              f"{100 * removed:3.0f} %  {text}" + (f"  flagged {flagged}" if flagged else ""), flush=True)
        write_table(rows, methods, Path(args.out), command, args.cut_target)
    print(f"written to {args.out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
