"""The demo figure: a humanoid made by box modelling and Catmull-Clark subdivision, posable.

Deterministic: the same pose and resolution give the same vertices in the same order, consistently
oriented with outward normals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray

__all__ = ["humanoid"]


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
