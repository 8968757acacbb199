"""Pair weights for partial embedding (Section 4): drop geodesics that a removed region makes inconsistent."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..errors import GMDSError
from ..geodesics.oracle import GeodesicOracle
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray, IndexArray

__all__ = ["away_from_cuts", "boundary_weights", "coarse_away_from_cuts", "consistency_weights", "covered_share",
           "crop", "rim_band"]


def crop(mesh: TriMesh, removed: BoolArray) -> tuple[TriMesh, IndexArray]:
    """The surface S' left when the masked vertices (and their faces) are removed.

    Parameters
    ----------
    mesh : TriMesh
    removed : (M,) bool
        True for the vertices of the removed region (for example the lips).

    Returns
    -------
    cropped : TriMesh
        Largest connected piece of what is left.
    original_ids : (M',) int
        Index in ``mesh`` of each vertex of ``cropped``.
    """
    removed = np.asarray(removed, dtype=bool)
    if removed.shape != (mesh.n_vertices,):
        raise ValueError(
            f"the mask has {removed.size} entries but {mesh.name} has {mesh.n_vertices} vertices"
        )
    sub, ids = mesh.submesh(~removed)
    if sub.n_faces == 0:
        raise ValueError("the mask leaves no triangle of the surface: paint a smaller region")
    count, labels = sub.components
    if count > 1:
        largest = np.argmax(np.bincount(labels))
        sub2, ids2 = sub.submesh(labels == largest)
        return sub2, ids[ids2]
    return sub, ids


def consistency_weights(
    full_distances: FloatArray, cropped_distances: FloatArray, tolerance: float
) -> FloatArray:
    """Weights that are zero for pairs whose geodesic on S' differs from that on S.

    Parameters
    ----------
    full_distances : (N, N) float
        ``d_S(s_i, s_j)`` on the whole surface.
    cropped_distances : (N, N) float
        ``d_S'(s_i, s_j)`` on the cropped surface.
    tolerance : float
        Largest difference still called consistent (numerical error of the solver).

    Returns
    -------
    (N, N) float
        Symmetric 0/1 weights with zero diagonal.
    """
    w = (np.abs(cropped_distances - full_distances) <= tolerance).astype(np.float64)
    w = np.minimum(w, w.T)
    np.fill_diagonal(w, 0.0)
    return w


def boundary_weights(
    oracle: GeodesicOracle, samples: IndexArray, boundary: IndexArray
) -> FloatArray:
    """Weights that drop pairs whose geodesic may run along the boundary of S'.

    The criterion of Section 4 when only S' is known: a pair is dropped when
    ``d(s_i, boundary) + d(s_j, boundary) < d(s_i, s_j)``.

    Parameters
    ----------
    oracle : GeodesicOracle
        Distances on the cropped surface S'.
    samples : (N,) int
        Sample vertices on S'.
    boundary : (B,) int
        Vertices of the boundary that may cut geodesics (the rim of the removed region).

    Returns
    -------
    (N, N) float
    """
    to_boundary = oracle.distance_to_set(boundary)[samples]
    d = oracle.pairwise(samples)
    w = (to_boundary[:, None] + to_boundary[None, :] >= d).astype(np.float64)
    np.fill_diagonal(w, 0.0)
    return w


def rim_band(mesh: TriMesh, near: FloatArray, radius: float) -> BoolArray:
    """A mask of the vertices within ``radius`` of the boundary loop nearest a point.

    For a face scanned with an open mouth, the loop nearest the inner lips is the mouth's
    rim and the band around it masks the lips (Section 4, Fig. 6).

    Parameters
    ----------
    mesh : TriMesh
        With at least one boundary loop.
    near : (3,) float
        A point near the wanted loop (for example the mean of the inner-lip landmarks).
    radius : float
        Band half-width, in the mesh's units (Euclidean distance to the loop's vertices).

    Returns
    -------
    (M,) bool
    """
    verts, label = mesh.boundary_loops
    if len(verts) == 0:
        raise GMDSError(f"{mesh.name} is closed: it has no boundary loop to mask around")
    nearest = np.argmin(np.linalg.norm(mesh.vertices[verts] - np.asarray(near, dtype=np.float64), axis=1))
    loop = verts[label == label[nearest]]
    distance, _ = cKDTree(mesh.vertices[loop]).query(mesh.vertices)
    return distance <= radius


def coarse_away_from_cuts(oracle: GeodesicOracle, samples: IndexArray, coarse: int) -> IndexArray:
    """The samples reordered so that the first ``coarse`` lie away from the boundary.

    On a scan with a part cut off, the end of the cut (a forearm without its hand) is one of the
    farthest points, and the coarse search matches farthest points to the target's extremities:
    it put the forearm's end on the hand's tip, a hand's length off, and every hypothesis went
    wrong from there. Points within a loop's diameter (its length over pi) of a boundary loop
    are left to the later levels, which place them by their distances to the rest (eq. 6).

    Parameters
    ----------
    oracle : GeodesicOracle
        Distances on the source.
    samples : (N,) int
        Farthest-point samples, in their order.
    coarse : int
        How many come first.

    Returns
    -------
    (N,) int
        The same samples: the first ``coarse`` of those away from the boundary, then the others
        in their order.
    """
    if oracle.mesh.n_boundary_loops == 0:
        return samples
    far = np.flatnonzero(away_from_cuts(oracle)[samples])[:coarse]
    if len(far) < coarse:
        return samples
    first = np.zeros(len(samples), dtype=bool)
    first[far] = True
    return np.concatenate([samples[first], samples[~first]])


#: a target vertex is covered by a map when an image lies within this many mean target edges
COVER_REACH = 2.0


def covered_share(target: TriMesh, images: SurfacePoints) -> float:
    """Share of the target's area that the images of a source's vertices cover.

    A source with a part missing (legs cut at the knees) is smaller than the whole target, and
    by how much is not known from the source alone: its area over the target's overstates its
    size (by 12 % in length with a fifth of the area gone), and the map stretched it over the
    target. The area its map covers tells the share that is there. On 6 faust_r pairs with the
    legs cut below the knees (true shares 0.78-0.80) the true maps covered 0.79-0.83 of their
    targets, the maps matched at the overstated size 0.79-0.89 (within 1, 1.5 and 2.5 mean edges:
    0.63-0.68, 0.74-0.78 and 0.80-0.84 for the true maps).

    Parameters
    ----------
    target : TriMesh
    images : SurfacePoints
        (M_s,) image of every source vertex.

    Returns
    -------
    float
        Area of the target vertices within :data:`COVER_REACH` mean edges of an image, over the
        target's area.
    """
    gap, _ = cKDTree(images.to_cartesian(target)).query(target.vertices)
    return float(target.vertex_areas[gap <= COVER_REACH * target.mean_edge_length].sum() / target.area)


def away_from_cuts(oracle: GeodesicOracle) -> BoolArray:
    """(M,) bool: the vertices farther from every boundary loop than its diameter (its length over pi).

    What a cut changes most lies near it: the farthest points (a forearm's end where the hand
    was) and the local shape the wave kernel signature sees.
    """
    mesh = oracle.mesh
    verts, loop = mesh.boundary_loops
    far = np.ones(mesh.n_vertices, dtype=bool)
    for label, diameter in enumerate(mesh.boundary_loop_lengths / np.pi):
        far &= oracle.distance_to_set(verts[loop == label]) >= diameter
    return far
