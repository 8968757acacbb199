"""Analytic test meshes with known geodesic distances.

Every function here is deterministic: the same arguments give the same
vertices in the same order. Meshes are consistently oriented with outward
(or, for the plane, +z) normals.

The distance helpers take 3D points and return the exact geodesic distance
on the ideal surface (the sphere of the given radius, the infinite cylinder
around the z axis), which the meshes approximate.
"""

from __future__ import annotations

import numpy as np

from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray

__all__ = [
    "cylinder_geodesic",
    "icosphere",
    "midpoint_subdivide",
    "open_cylinder",
    "plane_grid",
    "sphere_geodesic",
    "torus",
]


# ----------------------------------------------------------------- plane
def plane_grid(
    nx: int,
    ny: int,
    width: float = 1.0,
    height: float = 1.0,
    jitter: float = 0.0,
    rng: np.random.Generator | None = None,
) -> TriMesh:
    """A flat rectangle ``[0, width] x [0, height]`` in the plane z = 0.

    Parameters
    ----------
    nx, ny : int
        Number of vertices along x and y (at least 2 each).
    width, height : float
        Size of the rectangle.
    jitter : float
        In-plane random displacement of the interior vertices, as a fraction
        of the grid spacing, in ``[0, 0.5)``; boundary vertices never move,
        so the rectangle keeps its outline.
    rng : numpy.random.Generator, optional
        Source of the jitter; ``np.random.default_rng(0)`` if not given.

    Returns
    -------
    TriMesh
        ``nx * ny`` vertices (row-major: index ``j * nx + i`` is at column i,
        row j) and ``2 (nx - 1) (ny - 1)`` faces with normals along +z. The
        cells are split along alternating diagonals (a checkerboard), so the
        triangulation has no preferred direction. The geodesic distance is
        the Euclidean distance.
    """
    if nx < 2 or ny < 2:
        raise ValueError("plane_grid needs nx >= 2 and ny >= 2")
    if not 0.0 <= jitter < 0.5:
        raise ValueError("plane_grid jitter must lie in [0, 0.5)")
    xs = np.linspace(0.0, width, nx)
    ys = np.linspace(0.0, height, ny)
    gx, gy = np.meshgrid(xs, ys)  # (ny, nx)
    vertices = np.stack([gx.ravel(), gy.ravel(), np.zeros(nx * ny)], axis=1)
    if jitter > 0:
        rng = np.random.default_rng(0) if rng is None else rng
        interior = np.zeros((ny, nx), dtype=bool)
        interior[1:-1, 1:-1] = True
        interior = interior.ravel()
        step = np.array([width / (nx - 1), height / (ny - 1)])
        offset = rng.uniform(-jitter, jitter, size=(int(interior.sum()), 2)) * step
        vertices[interior, :2] += offset

    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
    i, j = i.ravel(), j.ravel()
    v00 = j * nx + i
    v10 = v00 + 1
    v01 = v00 + nx
    v11 = v01 + 1
    even = (i + j) % 2 == 0
    # even cells: diagonal v00-v11; odd cells: diagonal v10-v01 (all CCW from +z)
    t1 = np.where(even[:, None], np.stack([v00, v10, v11], 1), np.stack([v00, v10, v01], 1))
    t2 = np.where(even[:, None], np.stack([v00, v11, v01], 1), np.stack([v10, v11, v01], 1))
    faces = np.stack([t1, t2], axis=1).reshape(-1, 3)
    return TriMesh(vertices, faces, name=f"plane_grid({nx}x{ny})")


# ---------------------------------------------------------------- sphere
def midpoint_subdivide(vertices: FloatArray, faces: IndexArray) -> tuple[FloatArray, IndexArray]:
    """Split every triangle into four at its edge midpoints (vertices first, then edges)."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e = np.sort(e, axis=1)
    edges, inverse = np.unique(e, axis=0, return_inverse=True)
    inverse = inverse.reshape(3, -1).T  # (F, 3): edge 01, 12, 20 of each face
    mid = 0.5 * (vertices[edges[:, 0]] + vertices[edges[:, 1]])
    m = inverse + len(vertices)
    a, b, c = faces.T
    m01, m12, m20 = m.T
    new_faces = np.concatenate(
        [
            np.stack([a, m01, m20], 1),
            np.stack([b, m12, m01], 1),
            np.stack([c, m20, m12], 1),
            np.stack([m01, m12, m20], 1),
        ]
    )
    return np.concatenate([vertices, mid]), new_faces


def icosphere(subdivisions: int, radius: float = 1.0) -> TriMesh:
    """A subdivided icosahedron projected onto a sphere centred at the origin.

    Parameters
    ----------
    subdivisions : int
        Number of 1-to-4 splits, at least 0.
    radius : float
        Sphere radius.

    Returns
    -------
    TriMesh
        ``10 * 4**subdivisions + 2`` vertices (2562 for 4, 10242 for 5), all
        at distance ``radius`` from the origin, and ``20 * 4**subdivisions``
        outward-facing faces. Geodesic distance: see :func:`sphere_geodesic`.
    """
    if subdivisions < 0:
        raise ValueError("icosphere needs subdivisions >= 0")
    t = (1.0 + np.sqrt(5.0)) / 2.0
    vertices = np.array(
        [
            [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
            [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
            [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
        ],
        dtype=np.float64,
    )  # fmt: skip
    faces = np.array(
        [
            [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
            [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
            [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
            [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
        ],
        dtype=np.int64,
    )  # fmt: skip
    vertices /= np.linalg.norm(vertices, axis=1, keepdims=True)
    for _ in range(subdivisions):
        vertices, faces = midpoint_subdivide(vertices, faces)
        vertices /= np.linalg.norm(vertices, axis=1, keepdims=True)
    return TriMesh(vertices * radius, faces, name=f"icosphere({subdivisions})")


def _as_points(points: np.ndarray) -> FloatArray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {np.shape(points)}")
    return p


def sphere_geodesic(points_a: np.ndarray, points_b: np.ndarray, radius: float = 1.0) -> FloatArray:
    """Great-circle distances on the sphere of ``radius`` centred at the origin.

    Parameters
    ----------
    points_a : (A, 3) float
        Points; only their direction from the origin is used.
    points_b : (B, 3) float
        Points; only their direction from the origin is used.
    radius : float
        Sphere radius.

    Returns
    -------
    (A, B) float
        ``radius * angle`` between each pair of directions (computed with
        ``arctan2`` so that small and near-antipodal angles stay accurate).
    """
    a = _as_points(points_a)
    b = _as_points(points_b)
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    dot = a @ b.T
    cross = np.linalg.norm(np.cross(a[:, None, :], b[None, :, :]), axis=2)
    return radius * np.arctan2(cross, dot)


# -------------------------------------------------------------- cylinder
def open_cylinder(
    n_around: int, n_height: int, radius: float = 1.0, height: float = 2.0
) -> TriMesh:
    """An open tube around the z axis, from ``z = -height/2`` to ``z = height/2``.

    Parameters
    ----------
    n_around : int
        Vertices per ring, at least 3.
    n_height : int
        Number of rings, at least 2.
    radius, height : float
        Tube size.

    Returns
    -------
    TriMesh
        ``n_around * n_height`` vertices (ring k is ``k * n_around ...``) and
        ``2 n_around (n_height - 1)`` outward-facing faces; every other ring
        is turned by half a step so the triangles are close to isosceles
        instead of right-angled. Two boundary loops. Geodesic distance: see
        :func:`cylinder_geodesic`.
    """
    if n_around < 3 or n_height < 2:
        raise ValueError("open_cylinder needs n_around >= 3 and n_height >= 2")
    k = np.arange(n_height)
    i = np.arange(n_around)
    theta = 2.0 * np.pi * (i[None, :] + 0.5 * (k[:, None] % 2)) / n_around  # (K, N)
    z = np.broadcast_to(np.linspace(-height / 2, height / 2, n_height)[:, None], theta.shape)
    vertices = np.stack(
        [radius * np.cos(theta).ravel(), radius * np.sin(theta).ravel(), z.ravel()], axis=1
    )
    faces = []
    for ring in range(n_height - 1):
        a = ring * n_around + i
        a1 = ring * n_around + (i + 1) % n_around
        b = (ring + 1) * n_around + i
        b1 = (ring + 1) * n_around + (i + 1) % n_around
        if ring % 2 == 0:  # upper ring turned by +half step: b_i sits between a_i and a_{i+1}
            faces.append(np.stack([a, a1, b], 1))
            faces.append(np.stack([b, a1, b1], 1))
        else:  # lower ring turned: a_i sits between b_i and b_{i+1}
            faces.append(np.stack([a, b1, b], 1))
            faces.append(np.stack([a, a1, b1], 1))
    return TriMesh(vertices, np.concatenate(faces), name=f"open_cylinder({n_around}x{n_height})")


def cylinder_geodesic(
    points_a: np.ndarray, points_b: np.ndarray, radius: float = 1.0
) -> FloatArray:
    """Geodesic distances on the infinite cylinder of ``radius`` around the z axis.

    Parameters
    ----------
    points_a : (A, 3) float
        Points; only their angle around the z axis and their z are used.
    points_b : (B, 3) float
        Points, likewise.
    radius : float
        Cylinder radius.

    Returns
    -------
    (A, B) float
        ``sqrt((radius * dtheta)**2 + dz**2)`` with ``dtheta`` the angle
        difference wrapped to ``[0, pi]`` (the cylinder unrolled). This is also
        the distance on a finite open cylinder that contains both points.
    """
    a = _as_points(points_a)
    b = _as_points(points_b)
    ta = np.arctan2(a[:, 1], a[:, 0])
    tb = np.arctan2(b[:, 1], b[:, 0])
    dtheta = np.abs(ta[:, None] - tb[None, :]) % (2.0 * np.pi)
    dtheta = np.minimum(dtheta, 2.0 * np.pi - dtheta)
    dz = a[:, 2][:, None] - b[:, 2][None, :]
    return np.sqrt((radius * dtheta) ** 2 + dz**2)


# ----------------------------------------------------------------- torus
def torus(n_major: int, n_minor: int, R: float = 1.0, r: float = 0.3) -> TriMesh:
    """A torus around the z axis (genus 1, Euler characteristic 0).

    Parameters
    ----------
    n_major : int
        Vertices around the z axis, at least 3.
    n_minor : int
        Vertices around the tube, at least 3.
    R : float
        Distance from the z axis to the centre of the tube.
    r : float
        Tube radius (``r < R``).

    Returns
    -------
    TriMesh
        ``n_major * n_minor`` vertices (index ``i * n_minor + j``) and
        ``2 n_major n_minor`` outward-facing faces.
    """
    if n_major < 3 or n_minor < 3:
        raise ValueError("torus needs n_major >= 3 and n_minor >= 3")
    if not 0 < r < R:
        raise ValueError("torus needs 0 < r < R")
    u = 2.0 * np.pi * np.arange(n_major) / n_major
    v = 2.0 * np.pi * np.arange(n_minor) / n_minor
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = R + r * np.cos(vv)
    vertices = np.stack(
        [(ring * np.cos(uu)).ravel(), (ring * np.sin(uu)).ravel(), (r * np.sin(vv)).ravel()], axis=1
    )
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    i, j = i.ravel(), j.ravel()
    v00 = i * n_minor + j
    v10 = ((i + 1) % n_major) * n_minor + j
    v01 = i * n_minor + (j + 1) % n_minor
    v11 = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    faces = np.stack([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)], 1).reshape(-1, 3)
    return TriMesh(vertices, faces, name=f"torus({n_major}x{n_minor})")
