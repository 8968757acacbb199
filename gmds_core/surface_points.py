"""Points on a triangle mesh as (triangle, barycentric coordinates), and vertex values read at them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import GMDSError
from .mesh import TriMesh
from .typed import FloatArray, IndexArray

__all__ = ["SurfacePoints", "carry_values"]


@dataclass(frozen=True, eq=False)
class SurfacePoints:
    """N points on a mesh, each inside (or on the border of) one triangle.

    Parameters
    ----------
    faces : (N,) int
        Triangle of each point.
    bary : (N, 3) float
        Barycentric coordinates in that triangle: non-negative, summing to one.
    """

    faces: IndexArray
    bary: FloatArray

    def __post_init__(self) -> None:
        faces = np.array(self.faces, dtype=np.int64).reshape(-1)
        bary = np.array(self.bary, dtype=np.float64).reshape(-1, 3)
        if len(faces) != len(bary):
            raise ValueError(f"faces ({len(faces)},) and bary ({len(bary)}, 3) differ in length")
        bary = np.clip(bary, 0.0, None)
        total = bary.sum(axis=1, keepdims=True)
        bary = np.divide(bary, total, out=np.full_like(bary, 1 / 3), where=total > 0)
        faces.setflags(write=False)
        bary.setflags(write=False)
        object.__setattr__(self, "faces", faces)
        object.__setattr__(self, "bary", bary)

    def __len__(self) -> int:
        return len(self.faces)

    @classmethod
    def from_vertices(cls, mesh: TriMesh, vertex_ids: IndexArray) -> SurfacePoints:
        """Points sitting exactly on the given vertices.

        Parameters
        ----------
        mesh : TriMesh
        vertex_ids : (N,) int

        Returns
        -------
        SurfacePoints
        """
        vertex_ids = np.asarray(vertex_ids, dtype=np.int64).reshape(-1)
        face, corner = mesh.vertex_incident_face
        faces, corners = face[vertex_ids], corner[vertex_ids]
        if np.any(faces < 0):
            bad = vertex_ids[faces < 0][:5].tolist()
            raise ValueError(f"{mesh.name}: vertices {bad} belong to no triangle")
        bary = np.zeros((len(vertex_ids), 3))
        bary[np.arange(len(vertex_ids)), corners] = 1.0
        return cls(faces, bary)

    def subset(self, index) -> SurfacePoints:
        """The points selected by an index or mask."""
        return SurfacePoints(self.faces[index], self.bary[index])

    def concat(self, other: SurfacePoints) -> SurfacePoints:
        """These points followed by ``other``."""
        return SurfacePoints(
            np.concatenate([self.faces, other.faces]), np.concatenate([self.bary, other.bary])
        )

    def where(self, keep, other: SurfacePoints) -> SurfacePoints:
        """These points where ``keep`` (N,) bool is true, ``other``'s (as many) elsewhere."""
        keep = np.asarray(keep, dtype=bool)
        return SurfacePoints(np.where(keep, self.faces, other.faces), np.where(keep[:, None], self.bary, other.bary))

    def off_corners(self, amount: float = 0.05) -> SurfacePoints:
        """The points pulled slightly towards their triangle's centroid.

        The interpolated distance is only continuous, not smooth, across edges, so a
        point on a vertex or an edge has no descent direction that its triangle's
        gradient is sure to describe; a point inside the triangle does.
        """
        return SurfacePoints(self.faces, (1.0 - amount) * self.bary + amount / 3.0)

    def to_cartesian(self, mesh: TriMesh) -> FloatArray:
        """(N, 3) float: positions in space."""
        return carry_values(mesh, self, mesh.vertices)

    def nearest_vertices(self, mesh: TriMesh) -> IndexArray:
        """(N,) int: the corner with the largest barycentric weight."""
        return mesh.faces[self.faces, np.argmax(self.bary, axis=1)]


def carry_values(target: TriMesh, points: SurfacePoints, values: FloatArray) -> FloatArray:
    """Per-vertex values of ``target`` evaluated at surface points (barycentric interpolation).

    Parameters
    ----------
    target : TriMesh
        M_t vertices.
    points : SurfacePoints
        N points on ``target``.
    values : (M_t,) or (M_t, k) float
        One value (or row) per target vertex: colours, positions, ...

    Returns
    -------
    (N,) or (N, k) float
    """
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] != target.n_vertices:
        raise GMDSError(f"{values.shape[0]} values given for the {target.n_vertices} vertices of {target.name}")
    flat = values.reshape(target.n_vertices, -1)
    out = np.einsum("ni,nik->nk", points.bary, flat[target.faces[points.faces]])
    return out.reshape((len(points),) + values.shape[1:])
