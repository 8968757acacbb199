"""``gmds evaluate RESULT SOURCE TARGET``: the geodesic error of a result against ground truth."""

from __future__ import annotations

import argparse

from ..errors import GMDSError
from ..geodesics.oracle import GEODESIC_METHODS, GeodesicOracle
from ..io.ground_truth import GroundTruth, read_ground_truth, read_symmetry, read_template_truth
from ..io.mesh_io import read_mesh
from ..solver.correspondence import load_correspondence
from ..solver.evaluation import evaluate_truth

__all__ = ["add_evaluate_command"]


def _read_truth(args, source, target) -> GroundTruth:
    """The ground truth the evaluate flags name, with its mirrors when a symmetry is given."""
    if args.gt_sym and not args.gt_vts:
        raise GMDSError("--gt-sym gives the target's mirrored template points: use it with --gt-vts")
    if args.gt_sym and args.symmetry:
        raise GMDSError("give the mirror once: --gt-sym TARGET.sym.vts (template points) or --symmetry FILE.sym")
    if args.gt_vts:
        if args.one_based:
            raise GMDSError("--one-based is for --gt FILE; .vts files are always read as 1-based")
        truth = read_template_truth(*args.gt_vts, source, target, args.gt_sym)
    else:
        truth = read_ground_truth(args.gt or "identity", source, target, args.one_based)
    if args.symmetry:
        truth = truth.with_symmetry(read_symmetry(args.symmetry, target), f"{truth.description}, {args.symmetry}")
    return truth


def _cmd_evaluate(args) -> int:
    corr = load_correspondence(args.result)
    source = read_mesh(args.source)
    target = read_mesh(args.target)
    if corr.source_vertices.max() >= source.n_vertices:
        raise GMDSError(f"{args.result} refers to source vertices beyond {source.name}'s {source.n_vertices}")
    if corr.target_points.faces.max() >= target.n_faces:
        raise GMDSError(f"{args.result} refers to target faces beyond {target.name}'s {target.n_faces}: "
                        "was it matched into another target?")
    dense = corr.dense
    if dense is not None and len(dense) != source.n_vertices:
        raise GMDSError(f"{args.result}: its dense map has {len(dense)} points but {source.name} has "
                        f"{source.n_vertices} vertices: was it matched from another source?")
    if dense is not None and len(dense) and dense.faces.max() >= target.n_faces:
        raise GMDSError(f"{args.result}: its dense map refers to target faces beyond {target.name}'s "
                        f"{target.n_faces}: was it matched into another target?")
    truth = _read_truth(args, source, target)
    oracle = GeodesicOracle(target, args.geodesics)
    report = evaluate_truth(oracle, truth, dense, corr.source_vertices, corr.target_points, unmatched=corr.unmatched)
    where = "source vertices through the dense map" if dense is not None else "samples"
    print(f"ground truth: {truth.description}")
    print(f"{len(report.errors)} points scored ({where})")
    print("\n".join(report.lines()))
    return 0


def add_evaluate_command(sub: argparse._SubParsersAction) -> None:
    """Register ``evaluate`` on a subparsers object."""
    e = sub.add_parser("evaluate", help="geodesic error of a result against ground truth")
    e.add_argument("result")
    e.add_argument("source")
    e.add_argument("target")
    truth = e.add_mutually_exclusive_group()
    truth.add_argument("--gt", metavar="identity|FILE",
                       help="'identity' (the default) or a vertex map (.map, .txt): line i = target vertex of "
                            "source vertex i, 0-based unless --one-based")
    truth.add_argument("--gt-vts", nargs=2, metavar=("SOURCE.vts", "TARGET.vts"),
                       help="template points (1-based): line k of each = the mesh's vertex at template point k")
    e.add_argument("--one-based", action="store_true", help="the --gt file's ids count from 1")
    e.add_argument("--gt-sym", metavar="TARGET.sym.vts", help="with --gt-vts: the target's mirrored template points")
    e.add_argument("--symmetry", metavar="FILE.sym",
                   help="file: line i = left/right mirror vertex of target vertex i (0-based)")
    e.add_argument("--geodesics", choices=GEODESIC_METHODS, default="fmm")
    e.set_defaults(run=_cmd_evaluate)
