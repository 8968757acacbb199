"""Frames per minute of ``gmds sequence`` on Dask: 1 and 2 workers, chained or independent.

Usage::

    .venv/bin/python benchmarks/sequence_scale.py [--frames 60] [--samples 40] [--levels 3] [--iterations 100]

The sequence is generated, never stored in the repository: the ICT face blended from
``../shared/data/faces/generic_neutral_mesh.obj`` to ``jawOpen.obj`` by linear vertex
interpolation in ``--frames`` steps, written to a temporary folder. The reference is the
neutral face with a cylindrical projection for texture coordinates. Every frame has the
reference's vertex order, so the ground truth is the identity: the error of a frame is
the mean Euclidean distance between the image of each frame vertex and the same vertex of
the reference, over the square root of the reference's area.

Runs, each on a fresh local cluster and a fresh output folder (no geodesic cache, so
every run computes its own rows): independent frames and the chain (frame t seeded by frame
t-1) on 1 and 2 workers. Prints wall time, frames per minute, the peak resident memory of
each worker process, the mean and worst frame error, and the load average before and after
each run (the machine may be shared).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from gmds_core import GMDSOptions, TriMesh, load_correspondence, projection_uv, read_mesh, write_mesh
from gmds_core.sequence.dask_cluster import dask_client
from gmds_core.sequence.distributed import SequenceSettings, frame_jobs, run_sequence

FACES = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "faces"


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def make_sequence(folder: Path, n: int) -> tuple[TriMesh, list[Path]]:
    """The textured reference and ``n`` blended frames written to ``folder``."""
    neutral = read_mesh(FACES / "generic_neutral_mesh.obj")
    jaw = read_mesh(FACES / "jawOpen.obj")
    uv, face_uv = projection_uv(neutral, "cylindrical")
    reference = TriMesh(neutral.vertices, neutral.faces, uv, face_uv, None, "neutral")
    paths = []
    for i, lam in enumerate(np.linspace(0.0, 1.0, n)):
        frame = TriMesh((1 - lam) * neutral.vertices + lam * jaw.vertices, neutral.faces, name=f"frame-{i:03d}")
        paths.append(folder / f"frame-{i:03d}.obj")
        write_mesh(frame, paths[-1])
    return reference, paths


def frame_error(reference: TriMesh, frame_path: Path, map_path: Path) -> float:
    """Mean distance from the identity, relative to sqrt(area of the reference)."""
    dense = load_correspondence(map_path).dense
    images = dense.to_cartesian(reference)
    return float(np.linalg.norm(images - reference.vertices, axis=1).mean() / np.sqrt(reference.area))


def run(reference, frames, options, workers: int, chain: bool, out: Path) -> dict:
    out.mkdir()
    jobs = frame_jobs(frames, out)
    settings = SequenceSettings(options, chain=chain)
    with dask_client(workers) as client:
        start = time.perf_counter()
        outcomes = list(run_sequence(reference, jobs, settings, client))
        wall = time.perf_counter() - start
        peaks = sorted(client.run(_peak_rss_mib).values())
    failed = [o.error for o in outcomes if o.error]
    errors = [frame_error(reference, j.path, j.map_path) for j in jobs if j.done]
    return {"workers": workers, "chain": chain, "wall": wall, "fpm": 60 * len(frames) / wall,
            "peaks": peaks, "mean": float(np.mean(errors)), "worst": float(np.max(errors)),
            "failed": failed}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--samples", type=int, default=40)
    parser.add_argument("--levels", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=100, help="iterations per level")
    args = parser.parse_args()
    options = GMDSOptions(n_samples=args.samples, levels=args.levels, max_iterations=args.iterations)
    begun = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "frames").mkdir()
        reference, frames = make_sequence(tmp / "frames", args.frames)
        print(f"{len(frames)} frames of {reference.n_vertices} vertices, N = {args.samples}, "
              f"{args.levels} levels, {args.iterations} iterations per level; started "
              f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}")
        print("| workers, mode | frames | wall (s) | frames/min | peak RSS per worker (MiB) | mean error "
              "| worst error | load average before, after |")
        print("|---|---|---|---|---|---|---|---|")
        for i, (workers, chain) in enumerate([(1, False), (2, False), (1, True), (2, True)]):
            before = os.getloadavg()[0]
            r = run(reference, frames, options, workers, chain, tmp / f"out{i}")
            mode = "chain" if chain else "independent"
            peaks = ", ".join(f"{p:.0f}" for p in r["peaks"])
            print(f"| {workers}, {mode} | {len(frames)} | {r['wall']:.1f} | {r['fpm']:.2f} | {peaks} | "
                  f"{r['mean']:.4f} | {r['worst']:.4f} | {before:.2f}, {os.getloadavg()[0]:.2f} |", flush=True)
            for message in r["failed"]:
                print(f"  failed: {message}")
    print(f"whole benchmark: {time.perf_counter() - begun:.0f} s")


if __name__ == "__main__":
    main()
