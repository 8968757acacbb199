"""Where the superimposed view puts the target over the source, and the lines linking matched points.

Pure numerics on gmds_core values (no Qt). The target is either moved so that its bounding
box centre is the source's (``"centres"``) or rigidly aligned to the source through the map
(``"rigid"``: weighted Kabsch over the dense map, as the blend of eq. 8 aligns it, or over
the samples without one); then it is shifted by the user's offset.
"""

from __future__ import annotations

import numpy as np

from gmds_core import Correspondence, GMDSError, SurfacePoints, TriMesh, carry_values
from gmds_core.calculus.rigid_alignment import fit_rigid

__all__ = ["ALIGNMENTS", "MAX_LINES", "link_segments", "placed_target"]

#: how the target is placed before the offset, and the panel's names
ALIGNMENTS = {"centres": "centres matched", "rigid": "rigidly aligned through the map"}
#: at most this many link lines (evenly spread over the samples)
MAX_LINES = 200


def _centre(vertices: np.ndarray) -> np.ndarray:
    return 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))


def placed_target(
    source: TriMesh,
    target: TriMesh,
    alignment: str,
    offset: np.ndarray,
    result: Correspondence | None = None,
    dense: SurfacePoints | None = None,
) -> np.ndarray:
    """(M_t, 3) float: the target's vertices where the superimposed view draws them.

    Parameters
    ----------
    source, target : TriMesh
    alignment : {"centres", "rigid"}
        See :data:`ALIGNMENTS`.
    offset : (3,) float
        Added last, in world units.
    result : Correspondence, optional
        Its samples and their images align rigidly when there is no dense map.
    dense : SurfacePoints, optional
        Image of every source vertex (M_s points on the target).

    Raises
    ------
    GMDSError
        A rigid alignment without a result, or an unknown alignment.
    """
    if alignment not in ALIGNMENTS:
        raise GMDSError(f"unknown alignment {alignment!r}: one of {', '.join(ALIGNMENTS)}")
    offset = np.asarray(offset, dtype=np.float64).reshape(3)
    if alignment == "centres":
        return target.vertices - _centre(target.vertices) + _centre(source.vertices) + offset
    if dense is not None:
        moving, fixed, weights = dense.to_cartesian(target), source.vertices, source.vertex_areas + 1e-300
    elif result is not None:
        samples = np.asarray(result.source_vertices)
        moving, fixed, weights = result.target_points.to_cartesian(target), source.vertices[samples], None
    else:
        raise GMDSError("a rigid alignment goes through the map: press Run (F5) first")
    return fit_rigid(moving, fixed, weights).apply(target.vertices) + offset


def link_segments(
    source: TriMesh,
    target: TriMesh,
    placed: np.ndarray,
    result: Correspondence,
    max_lines: int = MAX_LINES,
) -> tuple[np.ndarray, np.ndarray]:
    """The lines from source samples to their images on the placed target.

    Parameters
    ----------
    source, target : TriMesh
    placed : (M_t, 3) float
        The target's vertices as drawn (:func:`placed_target`).
    result : Correspondence
        N samples and their images.
    max_lines : int
        With more samples, this many, evenly spread over the sample order.

    Returns
    -------
    starts, ends : (L, 3) float
        ``L = min(N, max_lines)``; the sample positions and their images.
    """
    samples = np.asarray(result.source_vertices)
    chosen = np.arange(len(samples))
    if len(samples) > max_lines:
        chosen = np.unique(np.linspace(0, len(samples) - 1, max_lines).round().astype(np.int64))
    ends = carry_values(target, result.target_points.subset(chosen), placed)
    return np.array(source.vertices[samples[chosen]], dtype=np.float64), np.asarray(ends, dtype=np.float64)
