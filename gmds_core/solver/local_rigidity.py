"""How rigidly a map carries small pieces of the source: an extrinsic check of a layout.

Geodesics and the wave kernel signature are intrinsic, and a person is nearly an intrinsic
isometry of itself turned round the vertical axis (front onto back and left onto right at once):
faust_r 016 -> 032's turned map kept geodesics better than the right one (relative distortion
0.0325 against 0.0389) and its signature gap was only 6 % higher. What the turn does not keep is
the shape of small pieces in space: a disc of the chest lands on the back, the toes on the heels,
the face on the back of the head. Between poses of one body such a disc, away from the joints, only
moves rigidly. So each geodesic disc of the source around a sample is fitted onto its images by a
rotation and a uniform scale, and the median share of the disc's spread the fit leaves unexplained
is the figure: 0.020 for that pair's right map against 0.031 turned (discs of 0.08 sqrt(area)).
It is unitless and scale-free, and the median leaves out the discs over joints, which bend either
way. It only compares maps of one pair: across pairs it follows how much the bodies bend (0.08 on
the sumner cats' right maps, 0.02-0.03 on faust_r). Sources with parts missing do not use it: on
the 60 cut faust_r sources of benchmarks/partial_scans.py it turned three wrong maps right and
three right maps wrong (docs/accuracy.md).
"""

from __future__ import annotations

import numpy as np

from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray

__all__ = ["PATCH_RADIUS", "SourcePatches", "rigid_misfit"]

#: geodesic radius of the source discs, over the square root of the source's area (about 10 cm on
#: a person): wide enough to hold the curvature that tells the chest from the back, small enough
#: that most discs lie on one limb
PATCH_RADIUS = 0.08
#: fewest vertices of a disc that is fitted
MIN_PATCH_VERTICES = 6
#: the figure's floor: fits left with less than this share unexplained are not told apart (the
#: faces' expressions, one triangulation, measured 0.003-0.01)
MISFIT_FLOOR = 1e-3


class SourcePatches:
    """Geodesic discs of the source around its samples, as one flat index array.

    Parameters
    ----------
    source : TriMesh
    source_rows : (N, M_s) float
        Source geodesic distances from the samples to every vertex, in source units.
    excluded : (M_s,) bool, optional
        Vertices left out of every disc (a painted mask: their images are held, not fitted).
    radius : float
        Disc radius over the square root of the source's area.
    """

    def __init__(self, source: TriMesh, source_rows: FloatArray, excluded: BoolArray | None = None,
                 radius: float = PATCH_RADIUS) -> None:
        inside = np.asarray(source_rows) < radius * np.sqrt(source.area)
        if excluded is not None:
            inside &= ~np.asarray(excluded, dtype=bool)[None, :]
        inside = inside[inside.sum(axis=1) >= MIN_PATCH_VERTICES]
        patch, self.vertices = np.nonzero(inside)  # row-major: each disc's vertices together
        self.starts = np.flatnonzero(np.r_[True, patch[1:] != patch[:-1]]) if len(patch) else np.empty(0, np.int64)
        self.positions = source.vertices[self.vertices]

    def __len__(self) -> int:
        return len(self.starts)


def rigid_misfit(patches: SourcePatches, target: TriMesh, dense: SurfacePoints) -> float:
    """Median share of each source disc's spread that its best rotation and scale onto its images leave.

    Parameters
    ----------
    patches : SourcePatches
    target : TriMesh
    dense : SurfacePoints
        The image of every source vertex.

    Returns
    -------
    float
        In [:data:`MISFIT_FLOOR`, 1]: low for a map that moves small pieces of the surface rigidly;
        1 without a disc to fit.
    """
    if len(patches) == 0:
        return 1.0
    a = _centred(patches.positions, patches.starts)
    b = _centred(dense.subset(patches.vertices).to_cartesian(target), patches.starts)
    cross = np.add.reduceat(a[:, :, None] * b[:, None, :], patches.starts, axis=0)  # (P, 3, 3)
    u, singular, vt = np.linalg.svd(cross)
    singular[:, -1] *= np.sign(np.linalg.det(u @ vt))  # a rotation, not a reflection
    spread_a = np.add.reduceat(np.sum(a * a, axis=1), patches.starts)
    spread_b = np.add.reduceat(np.sum(b * b, axis=1), patches.starts)
    explained = singular.sum(axis=1) ** 2 / np.maximum(spread_a * spread_b, 1e-300)
    return float(np.clip(np.median(1.0 - explained), MISFIT_FLOOR, 1.0))


def _centred(points: FloatArray, starts: np.ndarray) -> FloatArray:
    """Points less the mean of their disc (discs given by their first rows)."""
    counts = np.diff(np.r_[starts, len(points)])
    means = np.add.reduceat(points, starts, axis=0) / counts[:, None]
    return points - np.repeat(means, counts, axis=0)
