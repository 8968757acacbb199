"""Refinement of the dense map in the Laplacian eigenbases (spectral upsampling).

GMDS fixes the layout with a few hundred samples; every other vertex comes from eq. (6)
interpolation, snapped to a vertex. The map of every vertex is refined here in the manner of
ZoomOut (Melzi et al. 2019): the current point map gives a functional map between the
first k eigenfunctions of the two surfaces, the functional map gives a new point map (each
source vertex to the target vertex nearest in the spectral coordinates), and k grows a few
modes at a time, so the low frequencies, which GMDS already has right, anchor the high ones.
The nearest vertex is searched by descent from the current image, which only moves locally:
small steps of k keep each move short enough for it (see :class:`RefineOptions`).
The last point map is made sub-vertex: each source vertex goes to the nearest point of the
target's triangles around its vertex in the spectral coordinates (kept onto a coarser target
only, :func:`vertex_images`).

Masked source vertices (a painted lip region) keep the map they came with: their images are
fixed data of the fit, weighted :data:`MASKED_WEIGHT` of the others', and never searched.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import numba
import numpy as np
from scipy.spatial import cKDTree

from ..generators import drain
from ..mesh import TriMesh
from ..surface_points import SurfacePoints, carry_values
from ..typed import BoolArray, FloatArray
from .laplacian import laplacian_eigenpairs, resolution_mismatch

__all__ = ["RefineOptions", "RefineReport", "coarser_target", "iter_refine", "nearest_on_fans", "nearest_rows",
           "refine_map", "vertex_images"]

#: fewest fitted source (and target) vertices per eigenfunction of the basis
MIN_VERTICES_PER_MODE = 5
#: weight in the fit of a masked vertex (its image held as it came) against an unmasked one.
#: Fitted on the unmasked vertices alone, the modes that live mostly under the mask are not
#: seen: over 120 modes the smallest eigenvalue of their Gram matrix is 0.001 outside a 2.5 cm
#: lip band, their coefficients grow without bound, and the map went from 0.0013 to 0.0147.
#: With the masked vertices at this weight the Gram matrix is at least this times the identity.
#: neutral -> jawOpen at 1,000 vertices outside the widest band: unmasked 0.0065; bands of 0.3,
#: 0.8, 1.5 and 2.5 cm 0.0058, 0.0051, 0.0081, 0.0104 fitted outside the mask over the modes it
#: still tells apart, 0.0065 each fitted everywhere with the masked images held.
MASKED_WEIGHT = 0.25
#: modes over which the two unit-area spectra are compared (a running median), and the median of
#: ``|log(lambda_k(source) / lambda_k(target))|`` above which the bases no longer correspond
SPECTRUM_WINDOW = 30
SPECTRUM_TOLERANCE = 0.06
#: between meshes of other resolutions the tolerance at mode k grows by this times k times their
#: :func:`~gmds_core.spectral.laplacian.resolution_mismatch`: a faust_r scan and its own copy at
#: 1,000 or 2,000 vertices part by a median log ratio of 1.2-1.4 times that at modes 30-150
RESOLUTION_DRIFT = 1.5
#: a target whose unit-area edges are this many times the source's keeps sub-vertex images
#: (:func:`vertex_images`): a source of about twice its vertices or more
COARSER_EDGES = 1.4
#: query-row pairs up to which :func:`nearest_rows` compares all of them (about 10k x 10k)
BRUTE_FORCE_PAIRS = 10**8
#: the smallest share of the target a source is taken for (:func:`iter_refine`)
MIN_SHARE = 0.25
#: distances held at once by :func:`nearest_rows` (8 MB)
BRUTE_FORCE_BLOCK = 10**6


@dataclass(frozen=True)
class RefineOptions:
    """Settings of the spectral refinement.

    Attributes
    ----------
    first_modes, last_modes, step : int
        The basis grows from ``first_modes`` to ``last_modes`` eigenfunctions, ``step`` at a time
        (at most one mode per :data:`MIN_VERTICES_PER_MODE` vertices). Measured from the unrefined
        GMDS maps, mean direct error: 9 faust_r pairs (template points) 0.0183 with 120 modes in
        steps of 5, 0.0178 in steps of 2, 0.0172 with 150 in steps of 3 (and 200 in steps of 2);
        on 5 of them an exhaustive search at 120 / 5 gave what the descent gives at 120 / 2
        (0.0171), four times slower. 9 sumner cat poses (every vertex) 0.0202 -> 0.0171, 3 horse
        poses 0.0164 -> 0.0151 (120 / 5 against 150 / 3).
    orthogonal : bool
        Project each functional map on the orthogonal matrices (isometries keep the bases'
        inner products). Off by default: on faust_r pairs the plain least-squares map of
        ZoomOut ended lower (062 -> 066: 0.0144 against 0.0247).
    sub_vertex : bool
        Place the final images inside triangles instead of on vertices (:func:`vertex_images`
        takes them back to vertices between meshes of one resolution).
    global_modes : int
        Up to this basis size each image is searched over the whole target, not by descent from
        where it is: for a start that is wrong in places by more than a limb's width (the point
        map of a functional map), which the descent would keep (see
        :func:`~gmds_core.solver.second_start.iter_signature_map`). 0: descent from the start.
    """

    first_modes: int = 20
    last_modes: int = 150
    step: int = 3
    orthogonal: bool = False
    sub_vertex: bool = True
    global_modes: int = 0


@dataclass(frozen=True)
class RefineReport:
    """One step of the refinement: the basis size and how many vertices changed image."""

    modes: int
    last_modes: int
    changed: int


@numba.njit(parallel=True, cache=True, nogil=True)
def _descend_to_nearest(queries, rows, offsets, neighbours, start, max_moves):  # pragma: no cover - compiled
    """For each query, walk from its start vertex to the neighbour nearest to it while that helps."""
    n, k = queries.shape
    out = np.empty(n, dtype=np.int64)
    for i in numba.prange(n):
        v = start[i]
        best = 0.0
        for c in range(k):
            best += (queries[i, c] - rows[v, c]) ** 2
        for _ in range(max_moves):
            next_v = v
            for slot in range(offsets[v], offsets[v + 1]):
                u = neighbours[slot]
                d = 0.0
                for c in range(k):
                    d += (queries[i, c] - rows[u, c]) ** 2
                    if d >= best:
                        break
                if d < best:
                    best, next_v = d, u
            if next_v == v:
                break
            v = next_v
        out[i] = v
    return out


def nearest_rows_near(queries: FloatArray, rows: FloatArray, rings: tuple[np.ndarray, np.ndarray],
                      start: np.ndarray, max_moves: int = 64) -> np.ndarray:
    """(n,) int: for each query a vertex of ``mesh`` whose row is nearest, searched near ``start``.

    A descent over the two-ring of each vertex: from the current image, move to the neighbour
    whose row is nearer the query until none is. The cost is a few dozen rows a query
    instead of all M (a brute-force search over 5,000 vertices took 0.12 s a step, and 60k
    vertices would take minutes), and a map that GMDS already has in the right place only
    needs local moves.
    """
    offsets, neighbours = rings
    return _descend_to_nearest(np.ascontiguousarray(queries), np.ascontiguousarray(rows), offsets, neighbours,
                               np.asarray(start, dtype=np.int64), max_moves)


def nearest_rows(queries: FloatArray, rows: FloatArray) -> np.ndarray:
    """(n,) int: for each query the index of the nearest row, searched over all rows.

    Brute force through matrix products, a block of queries at a time: in the 30 spectral
    coordinates of a functional map on 5k-vertex meshes it took 0.2 s against 0.7 s for a
    k-d tree (whose pruning fails in that many dimensions). Past ``BRUTE_FORCE_PAIRS``
    query-row pairs the k-d tree is used, whose cost grows more slowly. The products are in
    single precision, half the time of double (8,400 x 8,400 rows of 40 coordinates, one
    thread: 0.18-0.23 s against 0.35-0.44 s) with the same nearest rows on random data.
    """
    if len(queries) * len(rows) > BRUTE_FORCE_PAIRS:
        return cKDTree(np.asarray(rows, dtype=float)).query(np.asarray(queries, dtype=float))[1].astype(np.int64)
    queries, rows = np.ascontiguousarray(queries, dtype=np.float32), np.ascontiguousarray(rows, dtype=np.float32)
    norms = np.einsum("ij,ij->i", rows, rows)
    out = np.empty(len(queries), dtype=np.int64)
    block = max(1, BRUTE_FORCE_BLOCK // max(len(rows), 1))
    for start in range(0, len(queries), block):
        products = queries[start:start + block] @ rows.T
        products *= -2.0
        products += norms
        out[start:start + block] = np.argmin(products, axis=1)
    return out


def two_rings(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray]:
    """The vertices within two edges of each vertex, as compressed lists (offsets, neighbours)."""
    adjacency = (mesh.vertex_adjacency > 0).astype(np.int32)
    rings = (adjacency + adjacency @ adjacency).tocsr()
    rings.setdiag(0)
    rings.eliminate_zeros()
    return rings.indptr.astype(np.int64), rings.indices.astype(np.int64)


def _functional_map(weighted: FloatArray, gram: FloatArray, images: FloatArray, k: int, orthogonal: bool
                    ) -> FloatArray:
    """(k, k_t) map C with ``phi_s[:, :k] @ C ~ images`` (n, k_t) in the source's mass inner product.

    ``weighted`` is ``(phi_s * mass).T`` and ``gram`` is ``weighted @ phi_s``, both for at least
    k modes: the leading blocks of the largest basis serve every smaller one.
    """
    c = np.linalg.solve(gram[:k, :k], weighted[:k] @ images)
    if orthogonal:
        u, _, vt = np.linalg.svd(c, full_matrices=False)
        c = u @ vt
    return c


def spectral_bases(source: TriMesh, target: TriMesh, modes: int, modes_t: int | None = None
                   ) -> tuple[FloatArray, FloatArray]:
    """The first ``modes`` eigenfunctions of both meshes (``modes_t`` of the target's if given),
    scaled to unit-area surfaces.

    A millimetre mesh and a metre mesh get the same coordinates, and the transpose of a
    functional map undoes it as for two surfaces of one size. The eigenpairs are cached per mesh.

    Returns
    -------
    phi_s : (M_s, modes) float
    phi_t : (M_t, modes or modes_t) float
    """
    phi_s = laplacian_eigenpairs(source, modes)[1] * np.sqrt(source.area)
    phi_t = laplacian_eigenpairs(target, modes if modes_t is None else modes_t)[1] * np.sqrt(target.area)
    return phi_s, phi_t


def zoomout(
    phi_s: FloatArray,
    mass_s: FloatArray,
    phi_t: FloatArray,
    rings: tuple[np.ndarray, np.ndarray],
    images: FloatArray,
    vertices: np.ndarray,
    sizes: list[int],
    orthogonal: bool = False,
    moving: BoolArray | None = None,
    global_modes: int = 0,
    target_per_source: float = 1.0,
) -> Generator[RefineReport, None, tuple[np.ndarray, FloatArray]]:
    """ZoomOut steps for some source vertices; a generator, one report per basis size.

    Parameters
    ----------
    phi_s : (n, k) float
        Source eigenfunctions at the n refined source vertices.
    mass_s : (n,) float
        Their areas (weights of the fit).
    phi_t : (M_t, k) float
        Target eigenfunctions.
    rings : (offsets, neighbours)
        :func:`two_rings` of the target.
    images : (n, k) float
        Target eigenfunctions at the current images.
    vertices : (n,) int
        Current target vertices of the images (where each search starts).
    sizes : list of int
        Basis sizes, ascending.
    orthogonal : bool
    moving : (n,) bool, optional
        The vertices whose image is searched; the others' images stay as given (all move by default).
    global_modes : int
        Basis sizes up to which the search is over every target vertex (:attr:`RefineOptions.global_modes`).
    target_per_source : float
        Target modes for each source mode (up to the k of ``phi_t``): 1 / share for a source that
        is a part of the target (:func:`iter_refine`).

    Returns
    -------
    vertices : (n,) int
        The last point map (the given vertices where not ``moving``).
    c : (k_last, k_t) float
        The last functional map.
    """
    c = None
    weighted = np.ascontiguousarray(phi_s[:, :sizes[-1]].T * mass_s)  # (k, n)
    gram = weighted @ phi_s[:, :sizes[-1]]
    moving = np.ones(len(vertices), dtype=bool) if moving is None else np.asarray(moving, dtype=bool)
    vertices, images = np.array(vertices), np.array(images)
    for k in sizes:
        k_t = min(int(round(k * target_per_source)), phi_t.shape[1])
        c = _functional_map(weighted, gram, images[:, :k_t], k, orthogonal)
        # ZoomOut's point map: each source vertex to the nearest target vertex once the target's
        # coordinates are carried into the source basis (for an orthogonal C, the same as carrying
        # the source's into the target basis)
        carried = phi_t[:, :k_t] @ c.T
        if k <= global_modes:
            nearest = nearest_rows(phi_s[moving, :k], carried)
        else:
            nearest = nearest_rows_near(phi_s[moving, :k], carried, rings, vertices[moving])
        changed = int(np.sum(nearest != vertices[moving]))
        vertices[moving], images[moving] = nearest, phi_t[nearest]
        yield RefineReport(k, sizes[-1], changed)
    return vertices, c


def agreeing_modes(values_s: FloatArray, values_t: FloatArray, first: int, last: int, mismatch: float = 0.0) -> int:
    """The basis size up to which the two surfaces' spectra agree.

    Isometric surfaces of one area have one spectrum; where two surfaces differ in shape their
    eigenvalues part as the frequency grows, and the higher eigenfunctions no longer correspond
    (each is a standing wave of its own surface). Measured over 30-mode windows from mode 20
    (median of ``|log|`` of the ratio of the unit-area eigenvalues): at most 0.027 on the sumner
    poses and the faces, up to 0.041 between two faust_r people of different build, and 0.087
    from lion to cat, whose first window over :data:`SPECTRUM_TOLERANCE` starts at mode 52.
    lion -> cat refined over 60 modes: 0.0221 error, over 150: 0.0259. Meshes of other
    resolutions part too, the coarser one's eigenvalues off by about k / n: the tolerance grows by
    :data:`RESOLUTION_DRIFT` k ``mismatch`` (faust_r sources at 1,000 vertices stopped at 32-71 modes
    without it).

    Parameters
    ----------
    values_s, values_t : (>= last,) float
        Ascending eigenvalues of the unit-area surfaces (``lambda * area``).
    first, last : int
        The smallest and the largest basis size asked for.
    mismatch : float
        The meshes' :func:`~gmds_core.spectral.laplacian.resolution_mismatch`.

    Returns
    -------
    int
        ``last``, or the first mode of the first window where the spectra part (at least ``first``).
    """
    ratio = np.abs(np.log(np.maximum(values_s[1:last], 1e-12) / np.maximum(values_t[1:last], 1e-12)))
    for start in range(max(first - 1, 0), len(ratio) - SPECTRUM_WINDOW + 1):  # ratio[i] is mode i + 1
        middle = start + 1 + SPECTRUM_WINDOW / 2
        if np.median(ratio[start:start + SPECTRUM_WINDOW]) > SPECTRUM_TOLERANCE + RESOLUTION_DRIFT * middle * mismatch:
            return max(first, start + 1)
    return last


def basis_sizes(first: int, last: int, step: int) -> list[int]:
    """``first, first + step, ...`` up to and including ``last``."""
    sizes = list(range(min(first, last), last + 1, max(step, 1)))
    return sizes if sizes[-1] == last else sizes + [last]


def iter_refine(
    source: TriMesh,
    target: TriMesh,
    points: SurfacePoints,
    options: RefineOptions | None = None,
    *,
    source_mask: BoolArray | None = None,
    source_share: float = 1.0,
) -> Generator[RefineReport, None, SurfacePoints]:
    """Refine the image of every source vertex; a generator, one report per basis size.

    Parameters
    ----------
    source, target : TriMesh
    points : SurfacePoints
        The map to refine: ``source.n_vertices`` points on the target, in source vertex order.
    options : RefineOptions, optional
    source_mask : (M_s,) bool, optional
        Vertices that keep their image (held in the fit at :data:`MASKED_WEIGHT`).
    source_share : float
        Share of the target's area the source is (1 unless the source is a part of it): a part
        of a surface has its k-th eigenfunction at the frequency of the whole's k / share-th
        (Weyl's law), so its functional maps reach that far into the target's basis, and its basis
        stops at share x the modes of the target's (the same frequency). Square maps pulled
        the maps of sources without a third of their area away from the truth: the figure without
        its legs of tests/core/test_refine.py 0.047 -> 0.023 square, 0.0106 so; faust_r 020 -> 024
        without the legs from mid-thigh, eq. (6) of GMDS's samples 0.012 -> 0.039 square, 0.029 so
        (still above eq. (6)'s own there).

    Yields
    ------
    RefineReport

    Returns
    -------
    SurfacePoints
        The refined image of every source vertex.
    """
    options = options or RefineOptions()
    if len(points) != source.n_vertices:
        raise ValueError(f"the map has {len(points)} points but {source.name} has {source.n_vertices} vertices")
    fitted = np.ones(source.n_vertices, dtype=bool) if source_mask is None else ~np.asarray(source_mask, bool)
    # at least MIN_VERTICES_PER_MODE vertices a mode: more modes than that fit the noise of the map
    last = max(min(options.last_modes, source.n_vertices // MIN_VERTICES_PER_MODE,
                   target.n_vertices // MIN_VERTICES_PER_MODE), 2)
    # no higher than where the two spectra part: there the bases no longer correspond
    last = agreeing_modes(laplacian_eigenpairs(source, last)[0] * source.area,
                          laplacian_eigenpairs(target, last)[0] * target.area, options.first_modes, last,
                          resolution_mismatch(source, target))
    # a part's modes up to the whole's frequency of ``last`` (Weyl's law: its k-th is the whole's k / share-th)
    share = min(max(source_share, MIN_SHARE), 1.0)
    last_s = max(int(round(last * share)), min(options.first_modes, last))
    phi_s, phi_t = spectral_bases(source, target, last_s, last)
    sizes = basis_sizes(options.first_modes, last_s, options.step)
    weights = source.vertex_areas * np.where(fitted, 1.0, MASKED_WEIGHT)
    images = carry_values(target, points, phi_t)  # (M_s, k): target modes at each image
    vertices, c = yield from zoomout(phi_s, weights, phi_t, two_rings(target), images,
                                     points.nearest_vertices(target), sizes, options.orthogonal, moving=fitted,
                                     global_modes=options.global_modes, target_per_source=1.0 / share)
    refined = SurfacePoints.from_vertices(target, vertices)
    if options.sub_vertex:
        refined = nearest_on_fans(target, phi_t[:, :c.shape[1]] @ c.T, phi_s, vertices)
    return refined.where(fitted, points)


def coarser_target(source: TriMesh, target: TriMesh) -> bool:
    """Whether the target's edges are :data:`COARSER_EDGES` times the source's or longer (on unit-area surfaces)."""
    return target.mean_edge_length / np.sqrt(target.area) >= COARSER_EDGES * source.mean_edge_length / np.sqrt(source.area)


def vertex_images(source: TriMesh, target: TriMesh, points: SurfacePoints, held: BoolArray | None = None
                  ) -> SurfacePoints:
    """A refined map of every vertex on the target's vertices (each image's nearest corner, but where
    ``held``: masked vertices keep the images they came with), unless the target is the coarser mesh
    (:func:`coarser_target`), whose triangles hold several images each.

    Between meshes of one resolution the spectral coordinates place an image inside a triangle no
    better than at its corner, often worse. Refined from the ground truth (sub-vertex, on vertices,
    at the sub-vertex point's nearest corner): faces 0.0029 / 0.0023 / 0.0024 at mouthSmile_L,
    0.0007 / 0.0004 / 0.0005 at browInnerUp_L; sumner cat-06 0.0131 / 0.0124 / 0.0124, horse-01
    0.0142 / 0.0136 / 0.0137; faust_r 002 -> 007 0.0211 / 0.0215 / 0.0214, 053 -> 063 0.0118 /
    0.0116 / 0.0114. The choices between maps are made before, on their sub-vertex images.
    """
    if coarser_target(source, target):
        return points
    snapped = SurfacePoints.from_vertices(target, points.nearest_vertices(target))
    return snapped if held is None else points.where(held, snapped)


def nearest_on_fans(target: TriMesh, phi_t: FloatArray, query: FloatArray, vertices) -> SurfacePoints:
    """For each query, the nearest point of the triangles around its vertex, in the given coordinates.

    Each triangle is the affine image of its corners' coordinates (spectral coordinates here; the
    positions, for the closest point in space); the nearest point of a triangle to a query is
    the clamped least-squares solution over its two edge vectors.

    Parameters
    ----------
    target : TriMesh
    phi_t : (M_t, k) float
        Coordinates of the target's vertices.
    query : (n, k) float
    vertices : (n,) int
        The target vertex whose fan is searched for each query.
    """
    offsets, face_of = target.vertex_faces  # faces around each vertex, compressed
    faces, bary = _nearest_on_fans(np.ascontiguousarray(phi_t), np.ascontiguousarray(query),
                                   np.asarray(vertices, dtype=np.int64), offsets, face_of, target.faces)
    return SurfacePoints(faces, bary)


@numba.njit(parallel=True, cache=True, nogil=True)
def _nearest_on_fans(rows, query, vertices, offsets, face_of, faces):  # pragma: no cover - compiled
    """(face, barycentric coordinates) of each query's nearest point on the fan of its vertex."""
    n, k = query.shape
    best_face = np.empty(n, dtype=np.int64)
    best_bary = np.zeros((n, 3))
    e1, e2, r = np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
    for i in numba.prange(n):
        v = vertices[i]
        best = np.inf
        for slot in range(offsets[v], offsets[v + 1]):
            f = face_of[slot]
            c0, c1, c2 = faces[f, 0], faces[f, 1], faces[f, 2]
            for x in range(k):
                e1[i, x] = rows[c1, x] - rows[c0, x]
                e2[i, x] = rows[c2, x] - rows[c0, x]
                r[i, x] = query[i, x] - rows[c0, x]
            b0, b1, b2 = _triangle_coordinates(e1[i], e2[i], r[i])
            d = 0.0
            for x in range(k):
                gap = r[i, x] - b1 * e1[i, x] - b2 * e2[i, x]
                d += gap * gap
            if d < best:
                best, best_face[i] = d, f
                best_bary[i, 0], best_bary[i, 1], best_bary[i, 2] = b0, b1, b2
    return best_face, best_bary


@numba.njit(cache=True)
def _triangle_coordinates(e1, e2, r):  # pragma: no cover - compiled
    """Barycentric coordinates of the nearest point of the triangle (p0, p0 + e1, p0 + e2) to p0 + r."""
    a, b, c, d, e = np.dot(e1, e1), np.dot(e1, e2), np.dot(e2, e2), np.dot(e1, r), np.dot(e2, r)
    det = max(a * c - b * b, 1e-300)
    u, v = (c * d - b * e) / det, (a * e - b * d) / det
    if u >= 0 and v >= 0 and u + v <= 1:
        return 1.0 - u - v, u, v
    # outside: the nearest point lies on one of the three edges (p0-p1, p0-p2, p1-p2)
    best, which, best_lam = np.inf, 0, 0.0
    for edge in range(3):
        s = e1 if edge == 0 else e2 if edge == 1 else e2 - e1
        base = r if edge < 2 else r - e1
        lam = min(max(np.dot(s, base) / max(np.dot(s, s), 1e-300), 0.0), 1.0)
        gap = base - lam * s
        dist = np.dot(gap, gap)
        if dist < best:
            best, which, best_lam = dist, edge, lam
    if which == 0:
        return 1.0 - best_lam, best_lam, 0.0
    if which == 1:
        return 1.0 - best_lam, 0.0, best_lam
    return 0.0, 1.0 - best_lam, best_lam


def _clamped_triangle_coordinates(e1: FloatArray, e2: FloatArray, r: FloatArray) -> FloatArray:
    """(n, 3) barycentric coordinates of the nearest point of each triangle (p0, p0+e1, p0+e2) to p0+r."""
    return np.array([_triangle_coordinates(np.ascontiguousarray(a), np.ascontiguousarray(b), np.ascontiguousarray(c))
                     for a, b, c in zip(e1, e2, r)]).reshape(-1, 3)


def refine_map(
    source: TriMesh,
    target: TriMesh,
    points: SurfacePoints,
    options: RefineOptions | None = None,
    *,
    source_mask: BoolArray | None = None,
    source_share: float = 1.0,
) -> SurfacePoints:
    """:func:`iter_refine` run to the end."""
    return drain(iter_refine(source, target, points, options, source_mask=source_mask, source_share=source_share))
