"""A whole source onto a target with parts missing: the target matched into the source, the map inverted.

GMDS embeds a surface into one that contains it (Section 4 of the paper): a scan without a hand
fits inside a whole body, a whole body does not fit inside the scan, and matched that way its
hand is pressed onto the target's cut. So a whole source onto a target with more boundary loops
is matched the other way round, the target as a source with parts missing
(:attr:`~gmds_core.solver.problem.GMDSProblem.partial_source`), and that map is inverted through
the pushed target (:func:`~gmds_core.map_inversion.invert_with_gaps`): a source vertex the pushed
target covers gets the point of the target above it; one farther than :data:`UNMATCHED_EDGES`
edge lengths from it lies where the target has nothing, and is reported unmatched.

faust_r, whole scans onto scans without a hand (3-4 % of the area), 4 pairs: 0.061, 0.021, 0.40
and 0.042 direct error matched as given, 0.030, 0.016, 0.030 and 0.012 this way; of the template
points whose true image was cut away, 86-100 % are reported unmatched, of the others 0.3-2.2 %.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import replace

import numpy as np

from ..generators import relay
from ..map_inversion import invert_with_gaps
from ..surface_points import SurfacePoints
from .correspondence import Correspondence
from .options import GMDSOptions
from .problem import GMDSProblem, IterationReport

__all__ = ["UNMATCHED_EDGES", "iter_onto_partial_target", "swapped"]

#: a source vertex farther than this many mean edge lengths (of the coarser mesh) from the pushed
#: target has no image. Under the pushed target the gap is a triangle's chord height, well under
#: an edge; beyond its rim it grows with the distance from the rim. On the faust_r hand cuts a
#: gap of 0.36 edges flagged 2.4-5.9 % of the kept template points, 0.7 edges 0.3-2.2 %, 1.4 edges
#: 0-0.2 % (and 54-100 % of the cut ones).
UNMATCHED_EDGES = 1.0


def swapped(problem: GMDSProblem) -> GMDSProblem:
    """The target matched into the source, with the seeds' pairs turned round."""
    return GMDSProblem(problem.target, problem.source, None, problem.seed_target, problem.seed_source)


def iter_onto_partial_target(
    problem: GMDSProblem,
    options: GMDSOptions,
    solve: Callable[[GMDSProblem, GMDSOptions], Generator[IterationReport, None, Correspondence]],
) -> Generator[IterationReport, None, Correspondence]:
    """Match ``problem`` (a whole source, a target with parts missing) through the swapped match.

    Parameters
    ----------
    problem : GMDSProblem
        Without a source mask (a painted mask keeps the match as given).
    options : GMDSOptions
    solve : callable
        ``solve(problem, options)``: the match, a generator of reports returning a Correspondence.

    Yields
    ------
    IterationReport
        The swapped match's reports, without their samples and points (they lie on the other
        meshes), each message saying which way the match runs.

    Returns
    -------
    Correspondence
        Samples and their images as the swapped match found them, turned round; with
        ``options.dense`` the inverted map of every source vertex; ``unmatched`` always.
    """
    source, target = problem.source, problem.target
    yield IterationReport("geodesics", message=(
        f"{target.name} has parts missing ({target.n_boundary_loops} boundary loops, {source.name} "
        f"{source.n_boundary_loops}): matching it into {source.name}, then turning the map round"))
    inner = yield from relay(solve(swapped(problem), replace(options, dense=True)), _without_points)
    dense, gaps = invert_with_gaps(target, source, inner.dense)
    unmatched = gaps > UNMATCHED_EDGES * max(source.mean_edge_length, target.mean_edge_length)
    share = float(np.mean(unmatched))
    yield IterationReport("dense", message=f"{int(unmatched.sum())} source vertices ({100 * share:.1f} %) "
                                           "have no image on the target")
    return Correspondence(
        source_vertices=inner.target_points.nearest_vertices(source),
        target_points=SurfacePoints.from_vertices(target, inner.source_vertices),
        stress=inner.stress,
        distortion=inner.distortion,
        weights=inner.weights,
        dense=dense if options.dense else None,
        quality=inner.quality,
        unmatched=unmatched,
    )


def _without_points(report: IterationReport) -> IterationReport:
    return replace(report, source_vertices=None, points=None,
                   message=f"(target into source) {report.message}" if report.message else "")
