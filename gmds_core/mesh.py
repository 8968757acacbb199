"""Triangle mesh: a frozen container of validated arrays with cached derived quantities."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .typed import FloatArray, IndexArray

__all__ = ["TriMesh", "vertex_normals"]


def _read_only(array: np.ndarray, dtype) -> np.ndarray:
    out = np.array(array, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class TriMesh:
    """A triangle mesh whose vertex order is the ground-truth order of its file.

    Parameters
    ----------
    vertices : (M, 3) float
        Vertex positions.
    faces : (F, 3) int
        Vertex indices of each triangle, counter-clockwise as read.
    uv : (K, 2) float, optional
        Texture coordinates, indexed per face corner through ``face_uv``.
    face_uv : (F, 3) int, optional
        Index into ``uv`` of each face corner.
    texture_path : str, optional
        Path of the texture image that ``uv`` refers to.
    name : str
        What to call the mesh in messages (usually its file name).

    Notes
    -----
    Arrays are copied and made read-only, so a mesh can be shared between
    threads and cached quantities never go stale. Validation of user files
    happens in :func:`gmds_core.io.mesh_io.read_mesh`; this class only checks
    shapes and index ranges.
    """

    vertices: FloatArray
    faces: IndexArray
    uv: FloatArray | None = None
    face_uv: IndexArray | None = None
    texture_path: str | None = None
    name: str = field(default="mesh")

    def __post_init__(self) -> None:
        vertices = _read_only(self.vertices, np.float64)
        faces = _read_only(self.faces, np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise ValueError(f"{self.name}: vertices must have shape (M, 3), got {vertices.shape}")
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(f"{self.name}: faces must have shape (F, 3), got {faces.shape}")
        if len(faces) and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError(f"{self.name}: face indices must lie in [0, {len(vertices) - 1}]")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "faces", faces)
        if (self.uv is None) != (self.face_uv is None):
            raise ValueError(f"{self.name}: uv and face_uv go together")
        if self.uv is not None:
            uv = _read_only(self.uv, np.float64)
            face_uv = _read_only(self.face_uv, np.int64)
            if uv.ndim != 2 or uv.shape[1] != 2 or face_uv.shape != faces.shape:
                raise ValueError(f"{self.name}: uv must be (K, 2) and face_uv (F, 3)")
            if len(face_uv) and (face_uv.min() < 0 or face_uv.max() >= len(uv)):
                raise ValueError(f"{self.name}: face_uv indices out of range")
            object.__setattr__(self, "uv", uv)
            object.__setattr__(self, "face_uv", face_uv)

    # ------------------------------------------------------------------ sizes
    @property
    def n_vertices(self) -> int:
        """Number of vertices M."""
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        """Number of triangles F."""
        return len(self.faces)

    @property
    def has_uv(self) -> bool:
        """Whether the mesh carries texture coordinates."""
        return self.uv is not None

    # -------------------------------------------------------------- geometry
    @cached_property
    def corners(self) -> FloatArray:
        """(F, 3, 3) float: the three corner positions of every face."""
        return self.vertices[self.faces]

    @cached_property
    def face_normals_raw(self) -> FloatArray:
        """(F, 3) float: cross product of two edges (length = twice the area)."""
        c = self.corners
        return np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])

    @cached_property
    def face_areas(self) -> FloatArray:
        """(F,) float: triangle areas."""
        return 0.5 * np.linalg.norm(self.face_normals_raw, axis=1)

    @cached_property
    def face_normals(self) -> FloatArray:
        """(F, 3) float: unit normals (zero for degenerate faces)."""
        n = self.face_normals_raw
        length = np.linalg.norm(n, axis=1, keepdims=True)
        return np.divide(n, length, out=np.zeros_like(n), where=length > 0)

    @cached_property
    def orientation_signs(self) -> FloatArray:
        """(F,) +1 or -1: flips that make each connected piece consistently oriented.

        Across every manifold edge the two faces of a consistently oriented surface run
        through the edge in opposite directions. Signs are propagated face to face from
        that rule; each piece then keeps the orientation of the majority of its faces,
        so a few faces listed the wrong way round get -1. On a non-orientable piece
        (a Moebius strip) the breadth-first tree decides, and some edges disagree.
        """
        nbr_face, _ = self.face_adjacency
        f = self.faces
        # same[i, e]: face i and its neighbour across edge e traverse the edge the same way
        a, b = np.roll(f, -1, axis=1), np.roll(f, -2, axis=1)  # edge opposite corner e runs a -> b
        nf = np.where(nbr_face >= 0, nbr_face, 0)
        other = f[nf]  # (F, 3 edges, 3 corners)
        at_a = np.argmax(other == a[:, :, None], axis=2)
        same = (other[np.arange(len(f))[:, None], np.arange(3)[None, :], (at_a + 1) % 3] == b) & (nbr_face >= 0)
        parity, piece = _propagate_parity(nbr_face, same)
        size = np.bincount(piece, minlength=len(f))
        flipped = np.bincount(piece, weights=parity, minlength=len(f))
        parity ^= (2 * flipped > size)[piece]
        return np.where(parity, -1.0, 1.0)

    @cached_property
    def area(self) -> float:
        """Total surface area."""
        return float(self.face_areas.sum())

    @cached_property
    def vertex_areas(self) -> FloatArray:
        """(M,) float: barycentric (lumped) vertex areas, a third of each incident face."""
        return np.bincount(
            self.faces.ravel(), np.repeat(self.face_areas / 3.0, 3), minlength=self.n_vertices
        )

    @cached_property
    def edge_lengths_sq(self) -> FloatArray:
        """(F, 3) float: squared length of the edge opposite each corner."""
        c = self.corners
        return np.stack(
            [
                np.sum((c[:, 2] - c[:, 1]) ** 2, axis=1),
                np.sum((c[:, 0] - c[:, 2]) ** 2, axis=1),
                np.sum((c[:, 1] - c[:, 0]) ** 2, axis=1),
            ],
            axis=1,
        )

    @cached_property
    def mean_edge_length(self) -> float:
        """Mean length of the face edges."""
        return float(np.sqrt(self.edge_lengths_sq).mean())

    @cached_property
    def barycentric_gradients(self) -> FloatArray:
        """(F, 3, 3) float: gradient in 3D of each barycentric coordinate, per face.

        ``barycentric_gradients[f, i]`` is the in-plane vector g with
        ``du_i = g . dx`` for an in-plane displacement dx.
        """
        c = self.corners
        n = self.face_normals_raw
        denom = np.sum(n * n, axis=1)[:, None]
        denom = np.where(denom > 0, denom, np.inf)
        # grad u_i = n x (x_{i+2} - x_{i+1}) / |n|^2
        grads = np.stack(
            [
                np.cross(n, c[:, 2] - c[:, 1]),
                np.cross(n, c[:, 0] - c[:, 2]),
                np.cross(n, c[:, 1] - c[:, 0]),
            ],
            axis=1,
        )
        return grads / denom[:, :, None]

    # -------------------------------------------------------------- topology
    @cached_property
    def _edge_table(self) -> tuple[IndexArray, IndexArray, IndexArray, IndexArray]:
        """Sorted half-edges: (keys (2F... ,2), face, local edge, group start flags)."""
        f = self.faces
        a = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
        b = np.concatenate([f[:, 2], f[:, 0], f[:, 1]])
        face = np.tile(np.arange(self.n_faces), 3)
        local = np.repeat(np.arange(3), self.n_faces)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        order = np.lexsort((hi, lo))
        keys = np.stack([lo[order], hi[order]], axis=1)
        return keys, face[order], local[order], order

    @cached_property
    def face_adjacency(self) -> tuple[IndexArray, IndexArray]:
        """Neighbour across each edge.

        Returns
        -------
        neighbour_face : (F, 3) int
            Face across the edge opposite corner i, or -1 on a boundary.
        neighbour_corner : (F, 3) int
            Corner of that face opposite the shared edge, or -1.

        Notes
        -----
        At a non-manifold edge (three or more faces) the first two faces in
        sorted order are paired and the others see a boundary, so a walk on
        the surface always has a well-defined next face.
        """
        keys, face, local, _ = self._edge_table
        nbr_face = -np.ones((self.n_faces, 3), dtype=np.int64)
        nbr_corner = -np.ones((self.n_faces, 3), dtype=np.int64)
        if len(keys) < 2:
            return nbr_face, nbr_corner
        same_next = np.all(keys[1:] == keys[:-1], axis=1)
        starts = np.ones(len(keys), dtype=bool)
        starts[1:] = ~same_next
        # a pair is a group start followed by a member of the same group
        pair = np.flatnonzero(starts[:-1] & same_next)
        f0, l0, f1, l1 = face[pair], local[pair], face[pair + 1], local[pair + 1]
        nbr_face[f0, l0], nbr_corner[f0, l0] = f1, l1
        nbr_face[f1, l1], nbr_corner[f1, l1] = f0, l0
        nbr_face.setflags(write=False)
        nbr_corner.setflags(write=False)
        return nbr_face, nbr_corner

    @cached_property
    def edge_face_counts(self) -> tuple[IndexArray, IndexArray]:
        """Unique undirected edges and how many faces use each.

        Returns
        -------
        edges : (E, 2) int
            Vertex pairs, smaller index first.
        counts : (E,) int
            Number of faces containing the edge (1 boundary, 2 interior, >2 non-manifold).
        """
        keys, _, _, _ = self._edge_table
        edges, counts = np.unique(keys, axis=0, return_counts=True)
        return edges, counts

    @cached_property
    def boundary_vertices(self) -> IndexArray:
        """(B,) int: vertices on a boundary edge."""
        edges, counts = self.edge_face_counts
        return np.unique(edges[counts == 1])

    @cached_property
    def boundary_loops(self) -> tuple[IndexArray, IndexArray]:
        """Boundary vertices and the connected chain of boundary edges each belongs to.

        Returns
        -------
        vertices : (B,) int
            Sorted ids of the vertices on a boundary edge.
        loop : (B,) int
            Label of each one's chain, 0 to (number of chains - 1).
        """
        edges, counts = self.edge_face_counts
        b = edges[counts == 1]
        if len(b) == 0:
            return np.empty(0, np.int64), np.empty(0, np.int64)
        verts, inv = np.unique(b, return_inverse=True)
        inv = inv.reshape(-1, 2)
        g = sp.coo_matrix((np.ones(len(inv)), (inv[:, 0], inv[:, 1])), shape=(len(verts),) * 2)
        return verts, connected_components(g, directed=False)[1]

    @cached_property
    def n_boundary_loops(self) -> int:
        """Number of connected chains of boundary edges."""
        _, loop = self.boundary_loops
        return int(loop.max()) + 1 if len(loop) else 0

    @cached_property
    def boundary_loop_lengths(self) -> FloatArray:
        """(n_boundary_loops,) float: length of each chain of boundary edges (labels of
        :attr:`boundary_loops`)."""
        verts, loop = self.boundary_loops
        if len(verts) == 0:
            return np.empty(0)
        edges, counts = self.edge_face_counts
        rim = edges[counts == 1]
        lengths = np.linalg.norm(self.vertices[rim[:, 0]] - self.vertices[rim[:, 1]], axis=1)
        return np.bincount(loop[np.searchsorted(verts, rim[:, 0])], weights=lengths,
                           minlength=self.n_boundary_loops)

    @cached_property
    def vertex_incident_face(self) -> tuple[IndexArray, IndexArray]:
        """One face touching each vertex, and the vertex's corner in it (-1 if unreferenced).

        Returns
        -------
        face : (M,) int
        corner : (M,) int
        """
        face = -np.ones(self.n_vertices, dtype=np.int64)
        corner = -np.ones(self.n_vertices, dtype=np.int64)
        flat = self.faces.ravel()[::-1]  # reversed so the lowest face index wins
        idx = np.arange(flat.size)[::-1]
        face[flat] = idx // 3
        corner[flat] = idx % 3
        return face, corner

    @cached_property
    def vertex_faces(self) -> tuple[IndexArray, IndexArray]:
        """The faces around each vertex, as compressed lists.

        Returns
        -------
        offsets : (M + 1,) int
            Faces of vertex v are ``faces[offsets[v]:offsets[v + 1]]``.
        faces : (3 F,) int
        """
        flat = self.faces.ravel()
        order = np.argsort(flat, kind="stable")
        offsets = np.concatenate([[0], np.cumsum(np.bincount(flat, minlength=self.n_vertices))])
        return offsets.astype(np.int64), (order // 3).astype(np.int64)

    @cached_property
    def vertex_adjacency(self) -> sp.csr_matrix:
        """(M, M) sparse: edge lengths between adjacent vertices."""
        edges, _ = self.edge_face_counts
        w = np.linalg.norm(self.vertices[edges[:, 0]] - self.vertices[edges[:, 1]], axis=1)
        m = self.n_vertices
        g = sp.coo_matrix(
            (np.concatenate([w, w]), (np.concatenate(edges.T[::-1]), np.concatenate(edges.T))),
            shape=(m, m),
        )
        return g.tocsr()

    @cached_property
    def components(self) -> tuple[int, IndexArray]:
        """Connected components over faces: (count, (M,) label per vertex)."""
        f = self.faces
        m = self.n_vertices
        rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
        cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
        g = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(m, m))
        count, labels = connected_components(g, directed=False)
        return int(count), labels

    @cached_property
    def euler_characteristic(self) -> int:
        """V - E + F."""
        edges, _ = self.edge_face_counts
        return self.n_vertices - len(edges) + self.n_faces

    def submesh(self, keep_vertices: np.ndarray, name: str | None = None) -> tuple[TriMesh, IndexArray]:
        """The mesh made of the faces whose three corners are all kept.

        Parameters
        ----------
        keep_vertices : (M,) bool
            Which vertices to keep.
        name : str, optional
            Name of the new mesh.

        Returns
        -------
        mesh : TriMesh
            The cropped mesh; vertices no face uses are dropped.
        original_ids : (M',) int
            For each vertex of ``mesh``, its index in this mesh.
        """
        keep_vertices = np.asarray(keep_vertices, dtype=bool)
        face_kept = keep_vertices[self.faces].all(axis=1)
        faces = self.faces[face_kept]
        original_ids = np.unique(faces)
        remap = -np.ones(self.n_vertices, dtype=np.int64)
        remap[original_ids] = np.arange(len(original_ids))
        sub = TriMesh(
            self.vertices[original_ids], remap[faces], name=name or f"{self.name} (cropped)"
        )
        return sub, original_ids


def vertex_normals(mesh: TriMesh, outward: bool = False) -> FloatArray:
    """Area-weighted unit vertex normals.

    Parameters
    ----------
    mesh : TriMesh
    outward : bool
        Turn faces listed against the orientation of most of their piece first
        (:attr:`TriMesh.orientation_signs`), so every normal points the way its piece does.

    Returns
    -------
    (M, 3) float
        Zero at vertices of no face (or whose faces cancel).
    """
    raw = mesh.face_normals_raw  # length = twice the area: area weighting for free
    if outward:
        raw = raw * mesh.orientation_signs[:, None]
    normals = np.zeros((mesh.n_vertices, 3))
    for corner in range(3):
        np.add.at(normals, mesh.faces[:, corner], raw)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)


def _propagate_parity(nbr_face: IndexArray, same: np.ndarray) -> tuple[np.ndarray, IndexArray]:
    """Breadth first from each unvisited face: flip a face whose shared edge runs like its parent's.

    Returns the (F,) bool flips and the (F,) int piece (edge-connected component) of each face.
    """
    from collections import deque

    n = len(nbr_face)
    parity = np.zeros(n, dtype=bool)
    piece = -np.ones(n, dtype=np.int64)
    neighbours, agree = nbr_face.tolist(), same.tolist()
    for root in range(n):
        if piece[root] >= 0:
            continue
        piece[root] = root
        queue = deque([root])
        while queue:
            i = queue.popleft()
            for e in range(3):
                j = neighbours[i][e]
                if j >= 0 and piece[j] < 0:
                    piece[j] = root
                    parity[j] = parity[i] ^ agree[i][e]
                    queue.append(j)
    return parity, piece
