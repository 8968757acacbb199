"""Analytic test meshes with known geodesic distances, and the demo figure.

Every function here is deterministic: the same arguments give the same
vertices in the same order. Meshes are consistently oriented with outward
(or, for the plane, +z) normals.

The distance helpers take 3D points and return the exact geodesic distance
on the ideal surface (the sphere of the given radius, the infinite cylinder
around the z axis), which the meshes approximate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh import TriMesh
from .typed import FloatArray, IndexArray

__all__ = [
    "cylinder_geodesic",
    "humanoid",
    "icosphere",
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
def _midpoint_subdivide(vertices: FloatArray, faces: IndexArray) -> tuple[FloatArray, IndexArray]:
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
        vertices, faces = _midpoint_subdivide(vertices, faces)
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


# -------------------------------------------------------------- humanoid
class _Cage:
    """A closed quad mesh built by extruding faces of a box (box modelling)."""

    def __init__(self) -> None:
        self.points: list[np.ndarray] = []
        self.quads: dict[int, tuple[int, int, int, int]] = {}
        self._next = 0

    def point(self, p) -> int:
        self.points.append(np.asarray(p, dtype=np.float64))
        return len(self.points) - 1

    def quad(self, ids, outward=None) -> int:
        ids = tuple(int(i) for i in ids)
        if outward is not None:
            p = [self.points[i] for i in ids]
            n = np.cross(p[1] - p[0], p[2] - p[0]) + np.cross(p[3] - p[2], p[0] - p[2])
            if np.dot(n, outward) < 0:
                ids = ids[::-1]
        key = self._next
        self._next += 1
        self.quads[key] = ids
        return key

    def normal(self, key: int) -> np.ndarray:
        p = [self.points[i] for i in self.quads[key]]
        n = np.cross(p[2] - p[0], p[3] - p[1])
        return n / np.linalg.norm(n)

    def side_facing(self, keys, direction) -> int:
        """The face among ``keys`` whose normal is closest to ``direction``."""
        return max(keys, key=lambda k: float(np.dot(self.normal(k), direction)))

    def extrude(self, key: int, center, half) -> tuple[int, list[int]]:
        """Replace an axis-aligned face by a tube segment ending in a new ring.

        The new ring is the face moved to ``center`` with half-extent
        ``half[k]`` along each world axis k the face spans (the axis along
        its normal collapses to ``center[k]``). Returns the new cap face and
        the four new side faces.
        """
        ids = self.quads.pop(key)
        p = np.array([self.points[i] for i in ids])
        c = p.mean(axis=0)
        spread = np.abs(p - c).max(axis=0)
        center = np.asarray(center, dtype=np.float64)
        new = np.empty_like(p)
        for k in range(3):
            if spread[k] > 1e-9:
                new[:, k] = center[k] + np.sign(p[:, k] - c[k]) * half[k]
            else:
                new[:, k] = center[k]
        nid = [self.point(q) for q in new]
        sides = [self.quad((ids[i], ids[(i + 1) % 4], nid[(i + 1) % 4], nid[i])) for i in range(4)]
        cap = self.quad(nid)
        return cap, sides

    def arrays(self) -> tuple[FloatArray, IndexArray]:
        return np.array(self.points), np.array([self.quads[k] for k in sorted(self.quads)])


def _catmull_clark(vertices: FloatArray, quads: IndexArray) -> tuple[FloatArray, IndexArray]:
    """One Catmull-Clark step on a closed quad mesh (old vertices, then edges, then faces)."""
    n_v, n_f = len(vertices), len(quads)
    a = quads.ravel()
    b = np.roll(quads, -1, axis=1).ravel()
    face_of = np.repeat(np.arange(n_f), 4)
    key = np.sort(np.stack([a, b], 1), axis=1)
    edges, inverse = np.unique(key, axis=0, return_inverse=True)
    n_e = len(edges)
    face_pts = vertices[quads].mean(axis=1)
    # each closed-mesh edge has exactly two faces
    edge_face_sum = np.zeros((n_e, 3))
    np.add.at(edge_face_sum, inverse, face_pts[face_of])
    edge_pts = (vertices[edges[:, 0]] + vertices[edges[:, 1]] + edge_face_sum) / 4.0
    valence = np.bincount(edges.ravel(), minlength=n_v).astype(np.float64)
    face_avg = np.zeros((n_v, 3))
    np.add.at(face_avg, quads.ravel(), np.repeat(face_pts, 4, axis=0))
    face_avg /= np.bincount(quads.ravel(), minlength=n_v)[:, None]
    mid = 0.5 * (vertices[edges[:, 0]] + vertices[edges[:, 1]])
    mid_avg = np.zeros((n_v, 3))
    np.add.at(mid_avg, edges[:, 0], mid)
    np.add.at(mid_avg, edges[:, 1], mid)
    mid_avg /= valence[:, None]
    n = valence[:, None]
    moved = (face_avg + 2.0 * mid_avg + (n - 3.0) * vertices) / n
    new_vertices = np.concatenate([moved, edge_pts, face_pts])
    e = (inverse + n_v).reshape(n_f, 4)  # e[:, i] = edge (v_i, v_{i+1})
    f = np.arange(n_f) + n_v + n_e
    new_quads = np.concatenate(
        [np.stack([quads[:, i], e[:, i], f, e[:, (i - 1) % 4]], 1) for i in range(4)]
    )
    return new_vertices, new_quads


def _figure_cage() -> _Cage:
    """Control cage of the figure in its rest pose (y up, facing +z, arms out along x).

    The two sides differ on purpose (the +x arm is longer and thicker, the
    -x leg is thicker with a longer foot; the nose and the feet mark the
    front) so the figure has no exact left/right or front/back self-isometry.
    """
    cage = _Cage()
    xs = [-0.25, -0.07, 0.07, 0.25]
    rows = [  # (y, half width scale, half depth)
        (0.86, 0.90, 0.14),
        (1.12, 0.84, 0.13),
        (1.45, 1.00, 0.13),
    ]
    grid = {}
    for iy, (y, sx, d) in enumerate(rows):
        for ix, x in enumerate(xs):
            for iz, z in enumerate((-d, d)):
                grid[ix, iy, iz] = cage.point((x * sx if abs(x) > 0.1 else x, y, z))
    center = np.array([0.0, 1.15, 0.0])

    def add(ids):
        pts = np.array([cage.points[i] for i in ids])
        return cage.quad(ids, outward=pts.mean(axis=0) - center)

    for ix in range(3):
        for iy in range(2):
            for iz in (0, 1):  # back and front
                ring = [(ix, iy), (ix + 1, iy), (ix + 1, iy + 1), (ix, iy + 1)]
                add([grid[i, j, iz] for i, j in ring])
    sides = {}
    for ix in (0, 3):
        for iy in range(2):
            sides[ix, iy] = add(
                [grid[ix, iy, 0], grid[ix, iy + 1, 0], grid[ix, iy + 1, 1], grid[ix, iy, 1]]
            )
    caps = {}
    for iy in (0, 2):
        for ix in range(3):
            caps[ix, iy] = add(
                [grid[ix, iy, 0], grid[ix + 1, iy, 0], grid[ix + 1, iy, 1], grid[ix, iy, 1]]
            )

    # head: neck, jaw, crown, and a nose on the front of the face
    f, _ = cage.extrude(caps[1, 2], (0.0, 1.53, 0.0), (0.055, 0.0, 0.055))
    f, _ = cage.extrude(f, (0.0, 1.60, 0.015), (0.10, 0.0, 0.11))
    f, skull = cage.extrude(f, (0.0, 1.86, 0.0), (0.12, 0.0, 0.13))
    nose = cage.side_facing(skull, (0.0, 0.0, 1.0))
    cage.extrude(nose, (0.0, 1.69, 0.2), (0.025, 0.03, 0.0))

    # arms: shoulder ring, then the hand (the +x arm is longer and thicker)
    for sign, length, thick in ((1.0, 1.0, 1.08), (-1.0, 0.93, 1.0)):
        f = sides[0 if sign < 0 else 3, 1]
        f, _ = cage.extrude(f, (sign * 0.31, 1.36, 0.0), (0.0, 0.085 * thick, 0.085 * thick))
        f, _ = cage.extrude(
            f, (sign * (0.31 + 0.55 * length), 1.36, 0.0), (0.0, 0.04 * thick, 0.07 * thick)
        )

    # legs: knee, ankle, heel, foot (the -x leg is thicker, with a longer foot)
    for sign, foot, thick in ((1.0, 1.0, 1.0), (-1.0, 1.12, 1.06)):
        f = caps[0 if sign < 0 else 2, 0]
        f, _ = cage.extrude(f, (sign * 0.135, 0.47, 0.01), (0.095 * thick, 0.0, 0.095 * thick))
        f, _ = cage.extrude(f, (sign * 0.125, 0.10, -0.01), (0.062 * thick, 0.0, 0.068 * thick))
        f, heel = cage.extrude(f, (sign * 0.125, 0.0, -0.02), (0.068 * thick, 0.0, 0.08 * thick))
        toe = cage.side_facing(heel, (0.0, 0.0, 1.0))
        cage.extrude(toe, (sign * 0.125, 0.04, 0.07 + 0.14 * foot), (0.065 * thick, 0.035, 0.0))
    return cage


@dataclass(frozen=True)
class _Bend:
    """A smooth, length-preserving bend of a limb about its axis.

    The limb axis runs from ``joint`` along ``axis``; between axial
    coordinates ``u0`` and ``u1`` its direction turns towards ``toward``
    (a unit vector across the axis) by an angle that grows smoothly from 0
    to ``angle``; below ``u0`` nothing moves and beyond ``u1`` the limb
    moves rigidly. The axis keeps its length and points keep their offsets
    across it, so only inside the bend region do lengths change: a line at
    offset h towards ``toward`` is scaled by ``1 - h dtheta/du``.
    """

    joint: tuple[float, float, float]
    axis: tuple[float, float, float]
    toward: tuple[float, float, float]
    u0: float
    u1: float
    angle: float  # radians at pose 1

    def apply(self, points: FloatArray, pose: float) -> FloatArray:
        phi = self.angle * pose
        if phi == 0.0:
            return points
        j = np.asarray(self.joint)
        e = np.asarray(self.axis, dtype=np.float64)
        nrm = np.asarray(self.toward, dtype=np.float64)
        d = points - j
        u = d @ e
        h = d @ nrm
        rest = d - u[:, None] * e - h[:, None] * nrm
        span = self.u1 - self.u0

        def theta(s):
            t = np.clip((s - self.u0) / span, 0.0, 1.0)
            return phi * t * t * (3.0 - 2.0 * t)

        # axis curve c(u) = u0 e + integral_{u0}^{min(u,u1)} (cos th e + sin th n) ds + rigid tail
        nodes, weights = np.polynomial.legendre.leggauss(24)
        end = np.clip(u, self.u0, self.u1)
        half = 0.5 * (end - self.u0)
        s = self.u0 + half[:, None] * (nodes[None, :] + 1.0)
        th = theta(s)
        ce = self.u0 + half * (np.cos(th) @ weights)
        cn = half * (np.sin(th) @ weights)
        tail = np.maximum(u - self.u1, 0.0)
        ce = ce + tail * np.cos(phi)
        cn = cn + tail * np.sin(phi)
        th_u = theta(u)
        # offset h along the turned normal (-sin th e + cos th n)
        pe = np.where(u > self.u0, ce - h * np.sin(th_u), u)
        pn = np.where(u > self.u0, cn + h * np.cos(th_u), h)
        return j + pe[:, None] * e + pn[:, None] * nrm + rest


_X = (1.0, 0.0, 0.0)
_Y = (0.0, 1.0, 0.0)
_Z = (0.0, 0.0, 1.0)


def _chains() -> dict[str, tuple[_Bend, ...]]:
    """The limbs' bends, distal first, with the pose-1 angles."""
    deg = np.pi / 180.0
    return {
        # +x arm: raised at the shoulder and bent up at the elbow (waving)
        "arm+": (
            _Bend((0.57, 1.36, 0.0), _X, _Y, -0.10, 0.10, 50 * deg),
            _Bend((0.25, 1.36, 0.0), _X, _Y, 0.0, 0.30, 65 * deg),
        ),
        # -x arm: lowered at the shoulder, forearm bent forward
        "arm-": (
            _Bend((-0.54, 1.36, 0.0), (-1.0, 0.0, 0.0), _Z, -0.13, 0.13, 60 * deg),
            _Bend((-0.25, 1.36, 0.0), (-1.0, 0.0, 0.0), _Y, 0.0, 0.30, -40 * deg),
        ),
        # +x leg: thigh swung forward, knee bent
        "leg+": (
            _Bend((0.12, 0.46, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0), -0.17, 0.17, 75 * deg),
            _Bend((0.12, 0.80, 0.0), (0.0, -1.0, 0.0), _Z, 0.0, 0.20, 40 * deg),
        ),
        # -x leg: thigh slightly back
        "leg-": (
            _Bend((-0.12, 0.46, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0), -0.17, 0.17, 15 * deg),
            _Bend((-0.12, 0.80, 0.0), (0.0, -1.0, 0.0), _Z, 0.0, 0.20, -12 * deg),
        ),
        # head tilted towards +x
        "head": (_Bend((0.0, 1.49, 0.0), _Y, _X, 0.0, 0.10, 15 * deg),),
    }


def _chain_labels(
    vertices: FloatArray, chains: dict[str, tuple[_Bend, ...]]
) -> dict[str, np.ndarray]:
    """Which rest-pose vertices each limb moves: those past the limb's root joint."""
    labels = {}
    for name, bends in chains.items():
        root = bends[-1]
        u = (vertices - np.asarray(root.joint)) @ np.asarray(root.axis)
        mask = u > root.u0
        if name.startswith("leg"):
            mask &= np.sign(vertices[:, 0]) == np.sign(root.joint[0])
        labels[name] = mask
    return labels


def _figure_template(levels: int) -> tuple[FloatArray, IndexArray]:
    v, q = _figure_cage().arrays()
    for _ in range(levels):
        v, q = _catmull_clark(v, q)
    # split each quad along its shorter diagonal
    p = v[q]
    d02 = np.sum((p[:, 2] - p[:, 0]) ** 2, axis=1)
    d13 = np.sum((p[:, 3] - p[:, 1]) ** 2, axis=1)
    use02 = (d02 <= d13)[:, None]
    t1 = np.where(use02, q[:, [0, 1, 2]], q[:, [0, 1, 3]])
    t2 = np.where(use02, q[:, [0, 2, 3]], q[:, [1, 2, 3]])
    faces = np.stack([t1, t2], axis=1).reshape(-1, 3)
    return v, faces


def humanoid(pose: float = 0.0, resolution: int = 3) -> TriMesh:
    """A smooth, closed, genus-0 figure with a head, two arms and two legs.

    Parameters
    ----------
    pose : float
        In ``[0, 1]``: 0 is the rest pose (standing, arms stretched out
        sideways), 1 raises the +x arm and bends its elbow, lowers the -x arm
        and bends its forearm forward, swings the +x leg forward with a bent
        knee, moves the -x leg slightly back and tilts the head; angles are
        proportional to ``pose``.
    resolution : int
        Catmull-Clark subdivision steps of the 86-quad control cage, 1 to 4:
        ``4**resolution * 86 + 2`` vertices, so 346, 1378, 5506 (the
        default) or 22018.

    Returns
    -------
    TriMesh
        About 1.84 units tall, y up, facing +z, feet at y = 0. The faces and
        the vertex order are the same for every pose, so the ground-truth
        correspondence between two poses is the identity on vertex ids. The
        bends preserve lengths along and across each limb, so edge lengths
        change only in the joints and the pair is close to isometric. The
        two sides differ slightly (arm length and thickness, foot length,
        and a nose at the front), so the figure has no exact self-isometry.
    """
    if not 0.0 <= pose <= 1.0:
        raise ValueError("humanoid pose must lie in [0, 1]")
    if not 1 <= resolution <= 4:
        raise ValueError("humanoid resolution must be 1 to 4")
    vertices, faces = _figure_template(resolution)
    chains = _chains()
    labels = _chain_labels(vertices, chains)
    posed = vertices.copy()
    for name, bends in chains.items():
        idx = np.flatnonzero(labels[name])
        p = vertices[idx]
        for bend in bends:
            p = bend.apply(p, pose)
        posed[idx] = p
    return TriMesh(posed, faces, name=f"humanoid(pose={pose:g})")
