"""Accuracy of fully automatic GMDS on ../shared/data, written as a Markdown table.

Usage::

    .venv/bin/python benchmarks/accuracy.py [--out docs/accuracy.md] [--only cat horse faces extra]

Every pair is matched with the default options (N = 200 samples, 8 levels, no seeds) and
evaluated at the samples: mean geodesic error over the square root of the target's area,
against the ground truth and against its left/right mirror image.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from gmds_core import GeodesicOracle, GMDSOptions, evaluate_map, match, read_mesh
from gmds_core.atomic import replace_file

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def pairs(groups):
    sumner = DATA / "sumner"
    faces = DATA / "faces"
    if "cat" in groups:
        for k in range(1, 10):
            yield "cat", sumner / "cat-poses/cat-reference.obj", sumner / f"cat-poses/cat-{k:02d}.obj", "identity", sumner / "symmetry/cat.sym"
    if "horse" in groups:
        for k in range(1, 11):
            yield "horse", sumner / "horse-poses/horse-reference.obj", sumner / f"horse-poses/horse-{k:02d}.obj", "identity", sumner / "symmetry/horse.sym"
    if "faces" in groups:
        for name in ("browInnerUp_L", "cheekPuff_L", "eyeBlink_L", "jawOpen", "mouthPucker", "mouthSmile_L", "mouthSmile_R"):
            yield "faces", faces / "generic_neutral_mesh.obj", faces / f"{name}.obj", "identity", faces / "symmetry.sym"
    if "extra" in groups:
        yield "lion-cat (non-isometric)", sumner / "lion-poses/lion-reference.obj", sumner / "cat-poses/cat-reference.obj", sumner / "correspondence/lion2cat.txt", sumner / "symmetry/cat.sym"
        for name in ("identity000", "identity001"):
            yield "face identity (non-isometric)", faces / "generic_neutral_mesh.obj", faces / f"{name}.obj", "identity", faces / "symmetry.sym"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="docs/accuracy.md")
    parser.add_argument("--only", nargs="*", default=["cat", "horse", "faces", "extra"])
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="override a GMDSOptions field, e.g. --option locality=3")
    args = parser.parse_args(argv)
    overrides = {}
    for item in args.option:
        name, _, value = item.partition("=")
        default = getattr(GMDSOptions(), name)
        overrides[name] = value.lower() in ("1", "true", "yes") if isinstance(default, bool) else type(default)(value)
    options = GMDSOptions(**overrides)
    rows = []
    for group, src_path, tgt_path, gt, sym_path in pairs(args.only):
        source, target = read_mesh(src_path), read_mesh(tgt_path)
        start = time.perf_counter()
        corr = match(source, target, options)
        seconds = time.perf_counter() - start
        truth = corr.source_vertices if gt == "identity" else np.loadtxt(gt, dtype=np.int64)[corr.source_vertices]
        symmetry = np.loadtxt(sym_path, dtype=np.int64)
        report = evaluate_map(GeodesicOracle(target, options.geodesics), corr.target_points, truth, symmetry)
        row = (group, src_path.stem, tgt_path.stem, report, seconds)
        rows.append(row)
        print(f"{group:28s} {src_path.stem:22s} {tgt_path.stem:18s} error {report.mean:.4f} mirror {report.mirror_mean:.4f} "
              f"flipped {report.flipped} reported {report.best_mean:.4f} ({seconds:.1f} s)", flush=True)
    write_table(rows, Path(args.out), " ".join(sys.argv))
    return 0


def write_table(rows, out: Path, command: str) -> None:
    lines = [
        "# Accuracy on ../shared/data",
        "",
        f"Command: `{command}` (defaults unless overridden: N = {GMDSOptions().n_samples} samples, "
        f"{GMDSOptions().levels} levels, p = 2, CG, fast-marching "
        f"geodesics, commute-time stress from {GMDSOptions().commute_weight_coarse:g} to {GMDSOptions().commute_weight:g} "
        f"times the geodesic stress ({GMDSOptions().commute_modes} modes), outlying regions re-seated and the layout "
        f"re-aligned after the first levels of at least {GMDSOptions().repair_points} and "
        f"{GMDSOptions().realign_points} points, no seeds, fully automatic).",
        "",
        "Error: mean geodesic distance on the target between the image of each sample and its true image,",
        "divided by the square root of the target's area. *Reported* counts a whole-shape left/right flip",
        "as its mirror error (intrinsic methods cannot tell left from right).",
        "",
        "| group | source | target | error | mirror error | flipped | reported | < 0.05 | < 0.1 | time (s) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for group, src, tgt, r, seconds in rows:
        lines.append(
            f"| {group} | {src} | {tgt} | {r.mean:.4f} | {r.mirror_mean:.4f} | {'yes' if r.flipped else 'no'} | "
            f"{r.best_mean:.4f} | {r.shares[0.05]:.2f} | {r.shares[0.1]:.2f} | {seconds:.1f} |"
        )
    iso = [r for g, _, _, r, _ in rows if "non-isometric" not in g]
    if iso:
        worst = max(r.best_mean for r in iso)
        lines += ["", f"Isometric pairs: {len(iso)}, worst reported error {worst:.4f}, "
                  f"flipped {sum(r.flipped for r in iso)}, at most 0.03: {sum(r.best_mean <= 0.03 for r in iso)}."]
    out.parent.mkdir(parents=True, exist_ok=True)
    replace_file(out, ("\n".join(lines) + "\n").encode())


if __name__ == "__main__":
    sys.exit(main())
