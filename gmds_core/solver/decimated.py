"""Large meshes matched on decimated copies; the map then carried to every vertex of the full meshes.

A fast-marching row costs in proportion to the mesh, and GMDS asks for a few thousand rows
(the corners of every triangle its points visit, for every hypothesis of the automatic start),
so a 34k-vertex pair spent most of its time and memory on rows (211 of 416 s of the horse split
once, under load), and the Laplacian modes of the refinement grow as fast. The layout of a few
hundred samples does not need the full resolution: the whole match, refinement included, runs
on copies of both meshes decimated to about
:attr:`~gmds_core.solver.options.GMDSOptions.coarse_mesh_vertices` vertices (quadric error
decimation), and its map is carried to the full surfaces: each full source vertex to the closest
point of the source copy, its image interpolated from that triangle's corners' images, then
placed on the nearest point of the full target found over the surface from the heaviest corner's
image. Seeds and masks are carried to the copies
through the nearest vertices; the reports of the solve are carried back as they come, so a
viewer shows them on the meshes it has.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, replace
from functools import cached_property

import fast_simplification
import numpy as np
from scipy.spatial import cKDTree

from ..generators import relay
from ..mesh import TriMesh
from ..spectral.refine import nearest_on_fans, nearest_rows_near, two_rings
from ..surface_points import SurfacePoints
from ..typed import IndexArray
from .correspondence import Correspondence, LevelRecord
from .options import GMDSOptions
from .problem import GMDSProblem, IterationReport

__all__ = ["DecimatedCopy", "coarse_problem", "decimated_copy", "iter_on_decimated_copies", "needs_decimation"]

#: a mesh is decimated when it has more than this many times the vertices asked for the copies
DECIMATE_RATIO = 2
#: fast-simplification's ``agg`` (see :func:`decimated_copy`)
DECIMATION_AGGRESSIVENESS = 3
#: a triangle of the copy under this fraction of the mean area is degenerate: the mesh is matched as it is
DEGENERATE_AREA = 1e-8


def needs_decimation(problem: GMDSProblem, options: GMDSOptions) -> bool:
    """Whether either mesh is large enough to be matched on a decimated copy."""
    limit = DECIMATE_RATIO * options.coarse_mesh_vertices
    return options.coarse_mesh_vertices > 0 and max(problem.source.n_vertices, problem.target.n_vertices) > limit


@dataclass(frozen=True, eq=False)
class DecimatedCopy:
    """A mesh and its decimated copy (or the mesh itself, when small enough).

    Attributes
    ----------
    full : TriMesh
    coarse : TriMesh
    """

    full: TriMesh
    coarse: TriMesh

    @cached_property
    def to_full(self) -> IndexArray:
        """(m,) int: the full vertex nearest each vertex of the copy."""
        if self.coarse is self.full:
            return np.arange(self.full.n_vertices)
        return self._full_tree.query(self.coarse.vertices)[1].astype(np.int64)

    @cached_property
    def _full_tree(self) -> cKDTree:
        return cKDTree(self.full.vertices)

    def to_coarse(self, vertices: IndexArray) -> IndexArray:
        """(k,) int: the vertex of the copy nearest each given full vertex."""
        if self.coarse is self.full:
            return np.asarray(vertices, dtype=np.int64)
        return cKDTree(self.coarse.vertices).query(self.full.vertices[vertices])[1].astype(np.int64)

    def lift(self, points: SurfacePoints) -> SurfacePoints:
        """Points of the copy as the closest points of the full surface."""
        if self.coarse is self.full:
            return points
        return self.closest_full_points(points.to_cartesian(self.coarse))

    def closest_full_points(self, positions) -> SurfacePoints:
        """(n, 3) positions near the surface as its closest points, searched around the nearest vertex."""
        return nearest_on_fans(self.full, self.full.vertices, positions, self._full_tree.query(positions)[1])


def decimated_copy(mesh: TriMesh, vertices: int) -> DecimatedCopy:
    """``mesh`` with a copy of about ``vertices`` vertices; the mesh itself when it has at most twice
    that, or when the decimation leaves a triangle with no area.

    Quadric error decimation (fast-simplification, as pyvista's ``decimate``) keeps the shape with
    few, well-shaped triangles: aggressiveness 3 of its 1-10 left no triangle under 0.05 of its longest
    edge on Loop-subdivided horse, faust_r and face meshes and on the camel, where the default 7 left
    1-17. Flat regions have no quadric error to guide it: on meshes split at their edges' midpoints
    (every new vertex in the plane of an old triangle) it left 78-493 triangles of no area, on which
    the Laplacian and fast marching are undefined.
    """
    if mesh.n_vertices <= DECIMATE_RATIO * vertices:
        return DecimatedCopy(mesh, mesh)
    points, faces = fast_simplification.simplify(np.array(mesh.vertices, dtype=np.float64),  # writable copies
                                                 np.array(mesh.faces, dtype=np.int64),
                                                 target_count=round(vertices * mesh.n_faces / mesh.n_vertices),
                                                 agg=DECIMATION_AGGRESSIVENESS)
    corners = points[faces]
    area = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    if np.any(area <= DEGENERATE_AREA * area.mean()):
        return DecimatedCopy(mesh, mesh)
    return DecimatedCopy(mesh, TriMesh(points, faces, name=f"{mesh.name} (decimated to {len(points)} vertices)"))


def iter_on_decimated_copies(
    problem: GMDSProblem,
    options: GMDSOptions,
    solve: Callable[[GMDSProblem, GMDSOptions], Generator[IterationReport, None, Correspondence]],
) -> Generator[IterationReport, None, Correspondence]:
    """Match decimated copies with ``solve`` and carry the result to the full meshes.

    Parameters
    ----------
    problem : GMDSProblem
        The full meshes, with their seeds and mask.
    options : GMDSOptions
    solve : callable
        The match itself, ``solve(problem, options)``, a generator of reports returning a
        :class:`Correspondence` on the meshes it is given.

    Yields
    ------
    IterationReport
        The solve's reports, with their samples and points on the full meshes.

    Returns
    -------
    Correspondence
        On the full meshes.
    """
    size = options.coarse_mesh_vertices
    yield IterationReport("geodesics", message=f"decimating meshes of over {DECIMATE_RATIO * size:,} vertices "
                                               f"to about {size:,}")
    source, target = decimated_copy(problem.source, size), decimated_copy(problem.target, size)
    full_size = replace(options, coarse_mesh_vertices=0)
    if source.coarse is source.full and target.coarse is target.full:
        yield IterationReport("geodesics", message="the decimation left triangles of no area (flat regions): "
                                                   "matching the meshes as they are")
        return (yield from solve(problem, full_size))
    result = yield from relay(solve(coarse_problem(problem, source, target), full_size),
                              lambda report: _lifted_report(report, source, target))
    dense = None
    if result.dense is not None:
        n_levels = len(result.levels)
        yield IterationReport("dense", n_levels, n_levels, n_points=problem.source.n_vertices,
                              message="carrying the map to every vertex of the full meshes")
        dense = _carried_dense(source, target, result.dense)
    return replace(
        result,
        source_vertices=source.to_full[result.source_vertices],
        target_points=target.lift(result.target_points),
        levels=tuple(_lifted_record(record, source, target) for record in result.levels),
        dense=dense,
    )


def coarse_problem(problem: GMDSProblem, source: DecimatedCopy, target: DecimatedCopy) -> GMDSProblem:
    """The problem on the copies: each seed on the copy's vertex nearest it, a copy's vertex masked
    where its nearest full vertex is."""
    mask = None if problem.source_mask is None else problem.source_mask[source.to_full]
    seeds = (None, None) if problem.seed_source is None else \
        (source.to_coarse(problem.seed_source), target.to_coarse(problem.seed_target))
    return GMDSProblem(source.coarse, target.coarse, mask, *seeds)


def _carried_dense(source: DecimatedCopy, target: DecimatedCopy, dense: SurfacePoints) -> SurfacePoints:
    """The image on the full target of every full source vertex, from the copies' map ``dense``.

    Each full source vertex is read at the closest point of the source copy; its image is
    interpolated in space from the images of that triangle's corners and placed on the nearest
    point of the full target, searched by a descent over the surface from the image of the corner
    with the largest weight. Where the corners' images span a thin part (a leg, a tail) the
    interpolated position falls inside it, and its closest point in space may be on the far side
    or on a part nearby: cat-reference -> cat-01 Loop-subdivided to 28,822 vertices (copies of
    6,000), 0.0248 -> 0.0196 direct error with the search (native meshes 0.0195).
    """
    coarse = source.coarse
    on_copy = nearest_on_fans(coarse, coarse.vertices, source.full.vertices,
                              cKDTree(coarse.vertices).query(source.full.vertices)[1])
    images = dense.to_cartesian(target.coarse)[coarse.faces[on_copy.faces]]  # (M_s, 3 corners, 3)
    positions = np.einsum("ni,nik->nk", on_copy.bary, images)
    heaviest = images[np.arange(len(images)), on_copy.bary.argmax(axis=1)]
    full = target.full
    near = nearest_rows_near(positions, full.vertices, two_rings(full), target._full_tree.query(heaviest)[1])
    return nearest_on_fans(full, full.vertices, positions, near)


def _lifted_report(report: IterationReport, source: DecimatedCopy, target: DecimatedCopy) -> IterationReport:
    """The report with its samples and points on the full meshes."""
    changes = {}
    if report.source_vertices is not None:
        changes["source_vertices"] = source.to_full[report.source_vertices]
    if report.points is not None:
        changes["points"] = target.lift(report.points)
    if report.stage == "refine" and report.n_points == source.coarse.n_vertices:
        changes["n_points"] = source.full.n_vertices
    return replace(report, **changes) if changes else report


def _lifted_record(record: LevelRecord, source: DecimatedCopy, target: DecimatedCopy) -> LevelRecord:
    """A level's record on the full meshes."""
    return replace(record, source_vertices=source.to_full[record.source_vertices],
                   initial=target.lift(record.initial), final=target.lift(record.final))

