"""Peak memory of a whole match on a large pair (issue 5: a 60,000-vertex pair must not exhaust memory).

Usage::

    .venv/bin/python benchmarks/memory.py [--samples 200] [--levels 6] [--no-dense]

The pair is the sumner horse (reference and pose 01, 8,431 vertices each) Loop-subdivided
twice (every triangle into four, the old vertices smoothed in place, twice), which gives
134,782 vertices per mesh, the same connectivity on both so that vertex i of one is vertex i
of the other. ``--midpoints`` measures the earlier pair instead: the camel (21,887 vertices,
non-manifold, which Loop's rule refuses) with every triangle split at its edge midpoints, 87,548
vertices; every new vertex lies in an old triangle's plane, the mesh cannot be decimated, and
the match runs at full resolution (about 23 min). The script runs
``gmds_core.match`` (automatic start, ``--dense`` by default) and then the evaluation
against the identity ground truth, and prints the peak resident memory of the process
(``ru_maxrss``), the bytes of cached distance rows on each mesh and what an (M, M)
float32 matrix would have needed. It writes no files.
"""

from __future__ import annotations

import argparse
import resource
import time
import warnings
from pathlib import Path

import numpy as np
import trimesh

from gmds_core import GeodesicOracle, GMDSOptions, GMDSProblem, TriMesh, evaluate_map, iter_match, read_mesh
from gmds_core.errors import MeshWarning
from gmds_core.shapes import midpoint_subdivide

SUMNER = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "sumner"


def subdivided(mesh: TriMesh, midpoints: bool) -> TriMesh:
    """The mesh split at its edge midpoints once, or Loop-subdivided twice (new vertices after the old ones)."""
    if midpoints:
        vertices, faces = midpoint_subdivide(mesh.vertices, mesh.faces)
    else:
        vertices, faces = trimesh.remesh.subdivide_loop(mesh.vertices, mesh.faces, iterations=2)
    return TriMesh(vertices, faces, name=f"{mesh.name} (subdivided)")


def peak_rss_gib() -> float:
    """Peak resident memory of this process so far, in GiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--levels", type=int, default=6)
    parser.add_argument("--no-dense", action="store_true", help="skip the dense map of every source vertex")
    parser.add_argument("--midpoints", action="store_true", help="the camel split at its edge midpoints instead")
    args = parser.parse_args()

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # the camel has non-manifold edges
        kind = "camel" if args.midpoints else "horse"
        source = subdivided(read_mesh(SUMNER / f"{kind}-poses/{kind}-reference.obj"), args.midpoints)
        target = subdivided(read_mesh(SUMNER / f"{kind}-poses/{kind}-01.obj"), args.midpoints)
    m = source.n_vertices
    print(f"pair: {source.n_vertices} and {target.n_vertices} vertices; an (M, M) float32 "
          f"matrix would need {4 * m * m / 1024**3:.1f} GiB; peak RSS after loading {peak_rss_gib():.2f} GiB")
    options = GMDSOptions(n_samples=args.samples, levels=args.levels, dense=not args.no_dense)
    source_oracle, target_oracle = GeodesicOracle(source), GeodesicOracle(target)
    start = time.perf_counter()
    steps = iter_match(GMDSProblem(source, target), options, source_oracle=source_oracle,
                       target_oracle=target_oracle)
    while True:
        try:
            next(steps)
        except StopIteration as done:
            corr = done.value
            break
    seconds = time.perf_counter() - start
    # rows the match cached on the full meshes (none when it ran on decimated copies)
    cached = (f"source {source_oracle.rows_computed} ({source_oracle.nbytes / 1024**2:.0f} MiB), "
              f"target {target_oracle.rows_computed} ({target_oracle.nbytes / 1024**2:.0f} MiB)")
    report = evaluate_map(target_oracle, corr.target_points, corr.source_vertices)
    print(f"match: N = {args.samples}, {args.levels} levels, dense = {not args.no_dense}: {seconds:.0f} s, "
          f"mean error at the samples {report.mean:.4f}")
    print(f"cached rows of the full meshes: {cached}")
    if corr.dense is not None:
        scored = np.random.default_rng(0).choice(source.n_vertices, 500, replace=False)
        dense = evaluate_map(target_oracle, corr.dense.subset(scored), scored)
        print(f"dense map: {len(corr.dense)} points, all finite: {bool(np.isfinite(corr.dense.bary).all())}, "
              f"mean error at 500 random vertices {dense.mean:.4f}")
    print(f"peak RSS: {peak_rss_gib():.2f} GiB")


if __name__ == "__main__":
    main()
