"""The ``gmds`` command: match, evaluate, the demo that the main job runs, and the calculus commands."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from .calculus_commands import add_calculus_commands
from .correspondence import load_correspondence
from .errors import GMDSError
from .evaluation import evaluate_map, evaluate_truth
from .geodesics import GEODESIC_METHODS, GeodesicOracle
from .gmds import GMDSOptions, GMDSProblem, iter_match
from .ground_truth import GroundTruth, read_ground_truth, read_symmetry, read_template_truth
from .optimize import OPTIMIZERS
from .vertex_files import parse_seeds, read_mask

__all__ = ["main"]


def _check_output(path: str | Path) -> Path:
    """The output path, refused before any work if it cannot be written.

    A match can run for minutes; failing to save it afterwards would lose it.
    """
    p = Path(path)
    if p.is_dir():
        raise GMDSError(f"-o {p}: is a folder; give a file name, e.g. {p / 'result.npz'}")
    folder = p.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent  # save() creates the missing folders below the first existing one
    try:
        if not folder.is_dir():
            raise NotADirectoryError
        with tempfile.TemporaryFile(dir=folder):  # the same kind of file atomic_write makes
            pass
    except OSError:
        raise GMDSError(f"-o {p}: cannot write into {folder}; choose another place") from None
    return p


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


def _run_match(problem, options, stream):
    """Run the solver with a progress bar; returns the correspondence."""
    from tqdm import tqdm

    steps = iter_match(problem, options)
    bar = tqdm(total=None, file=stream, unit="it", dynamic_ncols=True, disable=None)
    try:
        while True:
            try:
                report = next(steps)
            except StopIteration as done:
                return done.value
            bar.update(1)
            if report.stage in ("optimize", "initialization") and report.n_points:
                bar.set_description(f"level {report.level}/{report.n_levels} ({report.n_points} pts)")
                bar.set_postfix_str(f"distortion {report.distortion:.4g}")
            else:
                bar.set_description(report.message or report.stage)
    finally:
        bar.close()


def _cmd_match(args) -> int:
    from .mesh_io import read_mesh

    _check_output(args.output)
    source = read_mesh(args.source, largest_component=args.largest_component)
    target = read_mesh(args.target, largest_component=args.largest_component)
    seeds = parse_seeds(args.seeds) if args.seeds else (None, None)
    mask = read_mask(args.mask_source, source.n_vertices) if args.mask_source else None
    options = GMDSOptions(
        n_samples=args.samples, levels=args.levels, p=args.p, optimizer=args.optimizer,
        max_iterations=args.iterations, geodesics=args.geodesics, dense=args.dense, refine=not args.no_refine,
        seed=args.seed,
        mask_criterion=args.mask_criterion,
    ).with_commute_time(not args.geodesic_stress_only).with_basin_escapes(not args.no_basin_escapes)
    problem = GMDSProblem(source, target, mask, *seeds)
    start = time.perf_counter()
    corr = _run_match(problem, options, sys.stderr)
    corr.save(args.output)
    quality = corr.quality
    print(
        f"matched {len(corr.source_vertices)} samples in {time.perf_counter() - start:.1f} s, "
        f"relative distortion {quality.relative_distortion:.4f}, orientation agreement {quality.orientation:+.2f}, "
        f"written to {args.output}"
    )
    for doubt in quality.doubts:
        print(f"gmds: warning: the map is doubtful: {doubt}", file=sys.stderr)
    return 0


def _cmd_evaluate(args) -> int:
    from .mesh_io import read_mesh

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
    report = evaluate_truth(oracle, truth, dense, corr.source_vertices, corr.target_points)
    where = "source vertices through the dense map" if dense is not None else "samples"
    print(f"ground truth: {truth.description}")
    print(f"{len(report.errors)} points scored ({where})")
    print("\n".join(report.lines()))
    return 0


def _cmd_demo(args) -> int:
    from .demo import ensure_demo_pair
    from .mesh_io import read_mesh

    folder = Path(args.assets)
    src_path, tgt_path = ensure_demo_pair(folder)
    source, target = read_mesh(src_path), read_mesh(tgt_path)
    print(f"demo pair: {src_path} ({source.n_vertices} vertices) -> {tgt_path}")
    options = GMDSOptions(n_samples=args.samples, levels=args.levels)
    start = time.perf_counter()
    corr = _run_match(GMDSProblem(source, target), options, sys.stderr)
    out = folder / "demo_result.npz"
    corr.save(out)
    report = evaluate_map(GeodesicOracle(target, options.geodesics), corr.target_points, corr.source_vertices)
    print(f"matched {len(corr.source_vertices)} samples in {time.perf_counter() - start:.1f} s -> {out}")
    print("\n".join(report.lines()))
    return 0


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line ``gmds: error: ...`` and exit code 2."""

    def error(self, message: str):
        self.exit(2, f"gmds: error: {self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``gmds``."""
    parser = _Parser(prog="gmds", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    m = sub.add_parser("match", help="embed a farthest-point sample of SOURCE into TARGET")
    m.add_argument("source")
    m.add_argument("target")
    m.add_argument("-o", "--output", required=True, help="result .npz")
    m.add_argument("--samples", type=int, default=200)
    m.add_argument("--levels", type=int, default=GMDSOptions.levels)
    m.add_argument("--p", type=float, default=2.0, help="stress exponent; 'inf' for the max distortion")
    m.add_argument("--optimizer", choices=OPTIMIZERS, default="cg")
    m.add_argument("--iterations", type=int, default=100, help="iterations per level")
    m.add_argument("--seeds", help="seed pairs as SRC_IDS:TGT_IDS, e.g. 12,40,77:3,99,150")
    m.add_argument("--mask-source", help="removed source region: vertex ids (one a line) or a .npy bool array")
    m.add_argument("--mask-criterion", choices=("full", "boundary"), default="full")
    m.add_argument("--geodesics", choices=GEODESIC_METHODS, default="fmm")
    m.add_argument("--dense", action="store_true", help="also map every source vertex")
    m.add_argument("--geodesic-stress-only", action="store_true",
                   help="the paper's objective alone, without the commute-time stress")
    m.add_argument("--no-basin-escapes", action="store_true",
                   help="skip the region re-seating and the spectral re-alignment (automatic mode)")
    m.add_argument("--no-refine", action="store_true",
                   help="with --dense: keep the eq. (6) map of every vertex, without the spectral refinement")
    m.add_argument("--seed", type=int, default=0, help="random seed")
    m.add_argument("--largest-component", action="store_true", help="keep only the largest connected piece")
    m.set_defaults(run=_cmd_match)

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

    d = sub.add_parser("demo", help="match the generated demo pair in assets/ and report its accuracy")
    d.add_argument("--assets", default="assets")
    d.add_argument("--samples", type=int, default=200)
    d.add_argument("--levels", type=int, default=6)
    d.set_defaults(run=_cmd_demo)

    add_calculus_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except GMDSError as exc:
        print(f"gmds: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a disk full or a folder that vanished while writing
        where = f" {exc.filename}" if exc.filename else ""
        print(f"gmds: error: cannot read or write{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("gmds: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
