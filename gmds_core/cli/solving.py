"""What every ``gmds`` command that runs the solver shares: its flags, the options they give, the run.

``match``, ``transfer-texture``, ``blend``, ``average`` and ``sequence`` all take the same solver
flags from :func:`add_solver_options` and turn them into :class:`GMDSOptions` with
:func:`options_from_args`, so a flag added here reaches every command.
"""

from __future__ import annotations

import argparse
from typing import TextIO

from ..generators import drain
from ..geodesics.oracle import GEODESIC_METHODS
from ..io.mesh_io import read_mesh
from ..mesh import TriMesh
from ..solver.correspondence import Correspondence
from ..solver.gmds import GMDSOptions, GMDSProblem, iter_match
from ..solver.optimize import OPTIMIZERS

__all__ = ["add_solver_options", "options_from_args", "read_input", "run_match"]


def add_solver_options(parser: argparse.ArgumentParser, title: str = "matching") -> None:
    """The solver's flags, as one argument group of ``parser``."""
    g = parser.add_argument_group(title)
    g.add_argument("--samples", type=int, default=GMDSOptions.n_samples)
    g.add_argument("--levels", type=int, default=GMDSOptions.levels)
    g.add_argument("--p", type=float, default=GMDSOptions.p, help="stress exponent; 'inf' for the max distortion")
    g.add_argument("--optimizer", choices=OPTIMIZERS, default=GMDSOptions.optimizer)
    g.add_argument("--iterations", type=int, default=GMDSOptions.max_iterations, help="iterations per level")
    g.add_argument("--geodesics", choices=GEODESIC_METHODS, default=GMDSOptions.geodesics)
    g.add_argument("--geodesic-stress-only", action="store_true",
                   help="the paper's objective alone, without the commute-time stress")
    g.add_argument("--no-basin-escapes", action="store_true",
                   help="skip the region re-seating and the spectral re-alignment (automatic mode)")
    g.add_argument("--no-refine", action="store_true",
                   help="keep the eq. (6) map of every vertex, without the spectral refinement")
    g.add_argument("--coarse-vertices", type=int, default=GMDSOptions.coarse_mesh_vertices, metavar="N",
                   help="match meshes of over 2N vertices on decimated copies of about N vertices and carry the "
                        "map to every full vertex (0: always at full resolution)")
    g.add_argument("--seed", type=int, default=GMDSOptions.seed, help="random seed")
    g.add_argument("--largest-component", action="store_true", help="keep only the largest connected piece")


def options_from_args(args: argparse.Namespace, *, dense: bool, **fields) -> GMDSOptions:
    """:class:`GMDSOptions` from the flags of :func:`add_solver_options` (``fields`` set others)."""
    return GMDSOptions(
        n_samples=args.samples, levels=args.levels, p=args.p, optimizer=args.optimizer,
        max_iterations=args.iterations, geodesics=args.geodesics, dense=dense, refine=not args.no_refine,
        coarse_mesh_vertices=args.coarse_vertices, seed=args.seed, **fields,
    ).with_commute_time(not args.geodesic_stress_only).with_basin_escapes(not args.no_basin_escapes)


def read_input(path: str, args: argparse.Namespace) -> TriMesh:
    """A mesh named on the command line, cut to its largest piece when ``--largest-component`` asks."""
    return read_mesh(path, largest_component=args.largest_component)


def run_match(problem: GMDSProblem, options: GMDSOptions, stream: TextIO) -> Correspondence:
    """Run the solver with a progress bar on ``stream``; the correspondence."""
    from tqdm import tqdm

    bar = tqdm(total=None, file=stream, unit="it", dynamic_ncols=True, disable=None)

    def show(report) -> None:
        bar.update(1)
        if report.stage in ("optimize", "initialization") and report.n_points:
            bar.set_description(f"level {report.level}/{report.n_levels} ({report.n_points} pts)")
            bar.set_postfix_str(f"distortion {report.distortion:.4g}")
        else:
            bar.set_description(report.message or report.stage)

    try:
        return drain(iter_match(problem, options), show)
    finally:
        bar.close()
