"""One textured reference onto many meshes: body painting (6.1) and virtual makeup (6.2).

Every frame (a pose, or a frame of a 3D video) is matched to the reference and receives
the reference's texture through the map. Without a mask each frame is the source of its
match (phi: frame -> reference, alpha_frame = alpha_ref o phi, as in Section 6.1). With a
mask (the lips, Section 6.2) the cropped reference is the source, embedded into each frame,
and the texture is carried back through the inverted dense map.

:func:`iter_texture_propagation` (one :func:`iter_paint_frame` per frame) is a generator: each yield reports progress and is a
cancel point (``close()`` stops the work).
"""

from __future__ import annotations

import os
import re
from collections.abc import Generator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..calculus.texture_transfer import transfer_colors, transfer_texture
from ..errors import GMDSError
from ..generators import drain, relay
from ..geodesics.oracle import GeodesicOracle
from ..io.mesh_io import READ_FORMATS, read_mesh
from ..map_inversion import invert_dense_map
from ..mesh import TriMesh
from ..solver.correspondence import Correspondence
from ..solver.gmds import GMDSOptions, GMDSProblem, IterationReport, iter_match
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray, IndexArray

__all__ = [
    "PaintedFrame",
    "SequenceReport",
    "frames_in_folder",
    "iter_paint_frame",
    "iter_texture_propagation",
    "paint_through",
    "propagate_texture",
]


@dataclass(frozen=True, eq=False)
class PaintedFrame:
    """One frame with the reference's texture.

    Attributes
    ----------
    index : int
        Position in the sequence (0-based).
    mesh : TriMesh
        The frame, its vertices in their order, with UVs (and the reference's
        ``texture_path``) when the reference has UVs.
    colors : (M, k) float or None
        Reference colours carried onto the frame's vertices, when given.
    correspondence : Correspondence
        The match (frame -> reference, or reference -> frame with a mask).
    frame_to_reference : SurfacePoints
        Image on the reference of every frame vertex.
    """

    index: int
    mesh: TriMesh
    colors: FloatArray | None
    correspondence: Correspondence
    frame_to_reference: SurfacePoints


@dataclass(frozen=True)
class SequenceReport:
    """Progress of a sequence: which frame, and the solver's report within it.

    Attributes
    ----------
    frame : int
        Frame being matched (0-based).
    n_frames : int
    name : str
        The frame's name.
    step : IterationReport or None
        Solver progress; None in the report that delivers a finished frame.
    done : PaintedFrame or None
        The finished frame, once.
    """

    frame: int
    n_frames: int
    name: str
    step: IterationReport | None = None
    done: PaintedFrame | None = None


def _natural_key(path: Path) -> list:
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path.name)]


def frames_in_folder(folder: str | os.PathLike, *, exclude: Sequence[str | os.PathLike] = ()) -> list[Path]:
    """The mesh files of a folder in natural order (frame2 before frame10).

    Parameters
    ----------
    folder : path
    exclude : paths
        Files to leave out (e.g. the reference itself when it sits in the folder).

    Raises
    ------
    GMDSError
        When the folder does not exist or holds no mesh file.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise GMDSError(f"{folder}: no such folder of frames")
    skip = {Path(p).resolve() for p in exclude}
    files = [
        p for p in folder.iterdir()
        if p.is_file() and p.suffix.lower() in READ_FORMATS and p.resolve() not in skip
    ]
    if not files:
        raise GMDSError(f"{folder}: no mesh files ({', '.join(READ_FORMATS)}) in this folder")
    return sorted(files, key=_natural_key)


def iter_texture_propagation(
    reference: TriMesh,
    frames: Sequence[TriMesh | str | os.PathLike],
    options: GMDSOptions | None = None,
    *,
    reference_mask: BoolArray | None = None,
    reference_colors: FloatArray | None = None,
    largest_component: bool = False,
) -> Generator[SequenceReport, None, list[PaintedFrame]]:
    """Match every frame to the reference and carry its texture onto it.

    Parameters
    ----------
    reference : TriMesh
        The textured reference (UVs, and usually a texture image), M_r vertices.
    frames : sequence of TriMesh or paths
        Meshes to paint; paths are read one at a time, when their turn comes.
    options : GMDSOptions, optional
        Solver settings; ``dense`` is always switched on.
    reference_mask : (M_r,) bool, optional
        Region of the reference to leave out of the match (the lips of an open mouth).
        With a mask the reference is the source of every match.
    reference_colors : (M_r, k) float, optional
        Per-vertex colours to carry as well (or instead, for a reference without UVs).
    largest_component : bool
        Passed to :func:`read_mesh` for frames given as paths.

    Yields
    ------
    SequenceReport
        Solver progress, then one report with ``done`` set per finished frame.

    Returns
    -------
    list of PaintedFrame
    """
    if not reference.has_uv and reference_colors is None:
        raise GMDSError(f"{reference.name} has neither texture coordinates nor colours to carry")
    if reference_colors is not None and len(reference_colors) != reference.n_vertices:
        raise GMDSError(f"{len(reference_colors)} colours for the {reference.n_vertices} reference vertices")
    if len(frames) == 0:
        raise GMDSError("no frames to paint")
    options = replace(options or GMDSOptions(), dense=True)
    results: list[PaintedFrame] = []
    for index, item in enumerate(frames):
        frame = item if isinstance(item, TriMesh) else read_mesh(item, largest_component=largest_component)
        steps = iter_paint_frame(reference, frame, options, index=index, reference_mask=reference_mask,
                                 reference_colors=reference_colors)
        try:
            done = yield from relay(steps, lambda step: SequenceReport(index, len(frames), frame.name, step))
        finally:
            steps.close()
        results.append(done)
        yield SequenceReport(index, len(frames), frame.name, None, done)
    return results


def iter_paint_frame(
    reference: TriMesh,
    frame: TriMesh,
    options: GMDSOptions,
    *,
    index: int = 0,
    reference_mask: BoolArray | None = None,
    reference_colors: FloatArray | None = None,
    reference_oracle: GeodesicOracle | None = None,
    frame_oracle: GeodesicOracle | None = None,
    seeds: tuple[IndexArray, IndexArray] | None = None,
) -> Generator[IterationReport, None, PaintedFrame]:
    """Match one frame to the reference and carry the texture (one step of the sequence).

    Parameters
    ----------
    reference, frame : TriMesh
    options : GMDSOptions
        Used as given (``dense`` must be on).
    index : int
        The frame's position, stored in the result.
    reference_mask, reference_colors
        As in :func:`iter_texture_propagation`.
    reference_oracle, frame_oracle : GeodesicOracle, optional
        Geodesic rows computed before (shipped to a worker, or read from a cache);
        ``reference_oracle.mesh`` must be ``reference`` to be used.
    seeds : (ids, ids), optional
        Seed pairs (>= 3) in the match's own direction: (frame, reference) vertex ids
        without a mask, (reference, frame) with one.

    Yields
    ------
    IterationReport

    Returns
    -------
    PaintedFrame
    """
    seed_s, seed_t = seeds if seeds is not None else (None, None)
    if reference_mask is None:
        problem = GMDSProblem(frame, reference, None, seed_s, seed_t)
        oracles = {"source_oracle": frame_oracle, "target_oracle": reference_oracle}
    else:
        problem = GMDSProblem(reference, frame, np.asarray(reference_mask, dtype=bool), seed_s, seed_t)
        oracles = {"source_oracle": reference_oracle, "target_oracle": frame_oracle}
    corr = yield from iter_match(problem, options, **oracles)
    return paint_through(reference, frame, corr, index=index, reference_mask=reference_mask,
                         reference_colors=reference_colors)


def paint_through(
    reference: TriMesh,
    frame: TriMesh,
    correspondence: Correspondence,
    *,
    index: int = 0,
    reference_mask: BoolArray | None = None,
    reference_colors: FloatArray | None = None,
) -> PaintedFrame:
    """Carry the reference's texture onto a frame through a match computed before.

    Used at the end of :func:`iter_paint_frame`, and to show a frame painted earlier from
    its saved correspondence (a resumed sequence).

    Parameters
    ----------
    reference : TriMesh
        M_r vertices, with UVs or with ``reference_colors``.
    frame : TriMesh
        M vertices.
    correspondence : Correspondence
        With a dense map: frame -> reference without a mask, reference -> frame with one.
    index : int
    reference_mask : (M_r,) bool, optional
        Given when the match was made with the mask (the reference was the source).
    reference_colors : (M_r, k) float, optional

    Returns
    -------
    PaintedFrame

    Raises
    ------
    GMDSError
        When the correspondence has no dense map, or its dense map does not fit the meshes.
    """
    dense = correspondence.dense
    source, target = (frame, reference) if reference_mask is None else (reference, frame)
    if dense is None:
        raise GMDSError(f"the match of {frame.name} has no dense map to carry the texture through")
    if len(dense) != source.n_vertices or (len(dense) and dense.faces.max() >= target.n_faces):
        raise GMDSError(f"the dense map ({len(dense)} points) does not go from {source.name} "
                        f"({source.n_vertices} vertices) into {target.name} ({target.n_faces} faces)")
    if reference_mask is None:
        to_reference = dense
    else:
        to_reference = invert_dense_map(reference, frame, dense)
    painted = transfer_texture(frame, reference, to_reference) if reference.has_uv else frame
    colors = None
    if reference_colors is not None:
        colors = transfer_colors(frame, reference, to_reference, reference_colors)
    return PaintedFrame(index, painted, colors, correspondence, to_reference)


def propagate_texture(
    reference: TriMesh,
    frames: Sequence[TriMesh | str | os.PathLike],
    options: GMDSOptions | None = None,
    **kwargs,
) -> list[PaintedFrame]:
    """Run :func:`iter_texture_propagation` to the end (body painting of several poses in one call)."""
    return drain(iter_texture_propagation(reference, frames, options, **kwargs))
