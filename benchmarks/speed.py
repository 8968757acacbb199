"""Speed and memory of the core on ../shared/data.

Usage::

    .venv/bin/python benchmarks/speed.py [--skip-camel]

Prints: time per geodesic row for each method; stress plus gradient time for N = 100
points (median of 200 calls, steady and with every point on a new triangle); a whole
automatic match (N = 200, 6 levels; with and without the commute-time stress, and at the
default 8 levels) of two horse poses including geodesics and Laplacian modes; and the
21,887-vertex camel pair with the peak resident memory of the process and the bytes of
cached distance rows (no M x M matrix is ever built).
"""

from __future__ import annotations

import argparse
import resource
import time
import warnings
from pathlib import Path

import numpy as np

from gmds_core import GeodesicOracle, GMDSOptions, SurfacePoints, farthest_point_sampling, match, read_mesh
from gmds_core.solver.objective import EmbeddingObjective

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "sumner"


def stress_timing(n: int = 100) -> tuple[float, float]:
    """Median seconds of one stress + gradient evaluation, steady and after every point moved.

    Inside the optimizer most points stay in their triangle from one evaluation to the
    next (measured on the horse: 3-13 % of the points change triangle, median), and the
    corner distances of the others are kept; the second figure has every point on a new
    triangle at every call (rows cached), the worst case.
    """
    source = read_mesh(DATA / "horse-poses/horse-reference.obj")
    target = read_mesh(DATA / "horse-poses/horse-01.obj")
    src = GeodesicOracle(source, "fmm")
    samples = farthest_point_sampling(src, n)
    objective = EmbeddingObjective(GeodesicOracle(target, "fmm"), src.pairwise(samples))
    points = SurfacePoints.from_vertices(target, samples).off_corners()
    across = target.face_adjacency[0][points.faces]  # (n, 3) faces across the edges
    moved = SurfacePoints(np.max(across, axis=1), np.full((n, 3), 1 / 3))
    objective(points), objective(moved)  # rows of every corner computed once

    def median_time(configurations):
        times = []
        for k in range(200):
            pts = configurations[k % len(configurations)]
            start = time.perf_counter()
            objective(pts)
            times.append(time.perf_counter() - start)
        return float(np.median(times))

    return median_time([points]), median_time([points, moved])


def row_timing(n_rows: int = 200) -> dict[str, float]:
    """Seconds per geodesic row on the horse for each method, measured in one run."""
    mesh = read_mesh(DATA / "horse-poses/horse-01.obj")
    sources = np.linspace(0, mesh.n_vertices - 1, n_rows).astype(np.int64)
    out = {}
    for method in ("fmm", "pp3d", "heat"):
        oracle = GeodesicOracle(mesh, method)
        oracle.rows(sources[:2])  # compile / factorize outside the timing
        start = time.perf_counter()
        oracle.rows(sources[2:])
        out[method] = (time.perf_counter() - start) / (n_rows - 2)
    return out


def timed_match(source_path, target_path, **options):
    """Wall-clock and CPU seconds of one automatic match (the CPU figure adds both threads)."""
    source, target = read_mesh(source_path), read_mesh(target_path)
    start, cpu = time.perf_counter(), time.process_time()
    corr = match(source, target, **options)
    return time.perf_counter() - start, time.process_time() - cpu, corr, source, target


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--skip-camel", action="store_true")
    parser.add_argument("--only-camel", action="store_true")
    args = parser.parse_args()
    warnings.simplefilter("ignore")  # the camel's non-manifold edges are known
    if not args.only_camel:
        rows = row_timing()
        print("geodesic row on the horse (8,431 vertices): " + ", ".join(
            f"{method} {1000 * seconds:.2f} ms" for method, seconds in rows.items()))
        steady, moved = stress_timing()
        print(f"stress + gradient, N = 100: {1000 * steady:.2f} ms steady, {1000 * moved:.2f} ms with every "
              "point on a new triangle (medians of 200)")
        horse = DATA / "horse-poses/horse-reference.obj", DATA / "horse-poses/horse-01.obj"
        paper_only = {"commute_weight": 0.0, "commute_weight_coarse": 0.0}
        for levels, extra, label in ((6, {}, "defaults"), (6, paper_only, "geodesic stress only"),
                                     (GMDSOptions().levels, {}, "defaults")):
            seconds, cpu, corr, source, _ = timed_match(*horse, n_samples=200, levels=levels, **extra)
            print(f"horse-reference -> horse-01 ({source.n_vertices} vertices), N = 200, {levels} levels, {label}: "
                  f"{seconds:.1f} s wall, {cpu:.1f} s CPU")
    if not args.skip_camel:
        seconds, _, corr, source, target = timed_match(DATA / "camel-poses/camel-reference.obj",
                                                       DATA / "camel-poses/camel-01.obj")
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        full = 4 * target.n_vertices**2 / 1024**3
        print(f"camel-reference -> camel-01 ({source.n_vertices} vertices): {seconds:.1f} s, "
              f"peak RSS {peak:.0f} MiB (a full float32 distance matrix would be {full:.1f} GiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
