"""Do seeds and masks help, and never hurt? The automatic match against seeded and masked ones.

Usage::

    .venv/bin/python benchmarks/seeds_and_masks.py [--seeds] [--masks] [--out docs/seeds_and_masks.md]

*Seeds*: on sumner and faust_r pairs, four seed pairs on far-apart source vertices (farthest
points among those with a known truth), their targets exact or moved by 1 % or 5 % of the
square root of the target's area (to a random vertex at that geodesic distance from the true
one, as a user's click would be off), against the automatic match of the same pair.

*Seeds against a wrong map*: the same on pairs that GMDS alone gets wrong (front onto back, or a
mirror image), with the signatures' map turned off (``second_start=False``), so that only the
seeds can put the map right.

*Masks*: the neutral face onto each mouth expression, with no mask and with bands of several
widths around the mouth (``rim_band``: 0.3 cm is a thin band of the lips, 2.5 cm the lips and
more than a centimetre of skin), as a user would paint them.

Every match is ``gmds_core.match(..., dense=True)`` with the default options, scored by the
direct error of its map of every vertex (geodesic distance to the true image over the square
root of the target's area) at 1,000 random source vertices with a known truth (for the masks,
outside the widest mask, so that every row is scored at the same points).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from gmds_core import GeodesicOracle, TriMesh, match, read_mesh
from gmds_core.atomic import replace_file
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.solver.evaluation import geodesic_errors
from gmds_core.solver.partial import rim_band

sys.path.insert(0, str(Path(__file__).resolve().parent))
from face_data import FACES  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
SEED_OFFSETS = (0.0, 0.01, 0.05)
MASK_RADII = (0.3, 0.8, 1.5, 2.5)
MOUTH_EXPRESSIONS = ("jawOpen", "mouthPucker", "mouthSmile_L", "mouthSmile_R")
SCORED = 1000


def _read(path: Path) -> TriMesh:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the faust_r scans have vertices at one position
        return read_mesh(path)


def seed_pairs():
    """(label, source, target, truth source ids, truth target ids) of the seed benchmark."""
    sumner = DATA / "sumner"
    for kind, pose in (("cat", 1), ("cat", 4), ("horse", 3)):
        source = _read(sumner / f"{kind}-poses/{kind}-reference.obj")
        target = _read(sumner / f"{kind}-poses/{kind}-{pose:02d}.obj")
        ids = np.arange(source.n_vertices)
        yield f"{kind}-reference -> {kind}-{pose:02d}", source, target, ids, ids
    faust = DATA / "faust_r"
    listed = [line.split() for line in (faust / "pairs.txt").read_text().splitlines() if line.strip()]
    for line in (0, 5, 45, 100):
        a, b = listed[line]
        yield (f"faust_r {a} -> {b}", _read(faust / f"meshes/{a}.off"), _read(faust / f"meshes/{b}.off"),
               np.loadtxt(faust / f"corres/{a}.vts", dtype=np.int64) - 1,
               np.loadtxt(faust / f"corres/{b}.vts", dtype=np.int64) - 1)


def moved_seeds(oracle: GeodesicOracle, truth: np.ndarray, offset: float, rng) -> np.ndarray:
    """Each true target vertex moved to a random vertex about ``offset`` sqrt(area) away."""
    if offset == 0:
        return truth.copy()
    wanted = offset * np.sqrt(oracle.mesh.area)
    out = []
    for row in oracle.rows(truth):
        near = np.flatnonzero(np.abs(row - wanted) <= 0.1 * wanted + oracle.mesh.mean_edge_length)
        out.append(rng.choice(near) if len(near) else int(np.argmin(np.abs(row - wanted))))
    return np.array(out, dtype=np.int64)


def wrong_pairs():
    """faust_r pairs GMDS alone maps wrong (measured: 072 -> 073 front onto back, 001 -> 009 mirrored)."""
    faust = DATA / "faust_r"
    for a, b in (("tr_reg_072", "tr_reg_073"), ("tr_reg_001", "tr_reg_009")):
        yield (f"faust_r {a} -> {b}, GMDS alone", _read(faust / f"meshes/{a}.off"), _read(faust / f"meshes/{b}.off"),
               np.loadtxt(faust / f"corres/{a}.vts", dtype=np.int64) - 1,
               np.loadtxt(faust / f"corres/{b}.vts", dtype=np.int64) - 1)


def run_seeds(lines: list[str], pairs, title: str, **options) -> list[tuple[str, float, float]]:
    """The seed rows; returns (pair, ratio of exact, ratio of 5 %) to the automatic error."""
    lines += [f"## {title}", "",
              "| pair | automatic | exact seeds | 1 % off | 5 % off | s (automatic) |", "|---|---|---|---|---|---|"]
    summary = []
    for label, source, target, truth_s, truth_t in pairs:
        rng = np.random.default_rng(0)
        oracle_s, oracle_t = GeodesicOracle(source, "fmm"), GeodesicOracle(target, "fmm")
        scored = rng.choice(len(truth_s), min(SCORED, len(truth_s)), replace=False)
        # four far-apart source vertices with a known truth: farthest points, snapped to the truth's
        far = farthest_point_sampling(oracle_s, 4, rng=rng)
        pick = np.array([int(np.argmin(oracle_s.rows(np.array([v]))[0][truth_s])) for v in far])
        seeds_s = truth_s[pick]

        def error(corr) -> float:
            return float(geodesic_errors(oracle_t, corr.dense.subset(truth_s[scored]), truth_t[scored]).mean())

        start = time.perf_counter()
        automatic = error(match(source, target, dense=True, **options))
        seconds = time.perf_counter() - start
        seeded = [error(match(source, target, dense=True, **options,
                              seeds=(seeds_s, moved_seeds(oracle_t, truth_t[pick], offset, rng))))
                  for offset in SEED_OFFSETS]
        lines.append(f"| {label} | {automatic:.4f} | " + " | ".join(f"{e:.4f}" for e in seeded) + f" | {seconds:.1f} |")
        print(lines[-1], flush=True)
        summary.append((label, seeded[0] / automatic, seeded[-1] / automatic))
    worst_exact = max(s[1] for s in summary)
    worst_far = max(s[2] for s in summary)
    lines += ["", f"Highest ratio to the automatic error: exact seeds {worst_exact:.3f}, 5 % off {worst_far:.3f} "
              "(issue 13's targets where the automatic map is right: at most 1 and 1.1).", ""]
    return summary


def run_masks(lines: list[str]) -> None:
    """The mask rows."""
    neutral = _read(FACES / "generic_neutral_mesh.obj")
    landmarks = np.loadtxt(FACES / "landmarks.txt", dtype=np.int64)
    mouth = neutral.vertices[landmarks[60:68]].mean(axis=0)
    masks = [rim_band(neutral, mouth, r) for r in MASK_RADII]
    outside = np.flatnonzero(~masks[-1])
    scored = np.random.default_rng(0).choice(outside, min(SCORED, len(outside)), replace=False)
    lines += ["## Masks", "", "| expression | no mask | " + " | ".join(
        f"band {r} cm ({int(m.sum())} vertices)" for r, m in zip(MASK_RADII, masks)) + " |",
              "|---|---|" + "---|" * len(masks)]
    worst = 0.0
    for name in MOUTH_EXPRESSIONS:
        target = _read(FACES / f"{name}.obj")
        oracle = GeodesicOracle(target, "fmm")

        def error(corr) -> float:
            return float(geodesic_errors(oracle, corr.dense.subset(scored), scored).mean())

        plain = error(match(neutral, target, dense=True))
        masked = [error(match(neutral, target, dense=True, source_mask=m)) for m in masks]
        worst = max(worst, max(masked) / plain)
        lines.append(f"| {name} | {plain:.4f} | " + " | ".join(f"{e:.4f}" for e in masked) + " |")
        print(lines[-1], flush=True)
    lines += ["", f"Worst ratio of a masked error to the unmasked one: {worst:.3f} (target: at most 1).", ""]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", action="store_true", help="only the seed benchmark")
    parser.add_argument("--masks", action="store_true", help="only the mask benchmark")
    parser.add_argument("--out", type=Path, help="write the Markdown tables here")
    args = parser.parse_args(argv)
    both = not (args.seeds or args.masks)
    lines = ["# Seeds and masks against the automatic match", "",
             "Command: `.venv/bin/python " + " ".join(["benchmarks/seeds_and_masks.py", *sys.argv[1:]]) + "`", "",
             __doc__.split("\n\n", 3)[3].strip(), ""]
    if args.seeds or both:
        run_seeds(lines, seed_pairs(), "Seeds")
        run_seeds(lines, wrong_pairs(), "Seeds against a wrong map", second_start=False)
    if args.masks or both:
        run_masks(lines)
    if args.out:
        replace_file(args.out, "\n".join(lines).encode())
    else:
        print("\n".join(lines))


if __name__ == "__main__":
    main()
