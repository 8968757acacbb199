"""The defect checks of a triangle mesh, their descriptions, and the one-line summary.

Each ``_check`` function finds one kind of defect on the arrays of a :class:`TriMesh`;
each ``_describe`` function puts a finding into the words that :func:`check_mesh` lists and
that :mod:`.mesh_repair` puts into its warnings and errors.
"""

from __future__ import annotations

import numpy as np

from ..mesh import TriMesh
from ..typed import BoolArray, FloatArray, IndexArray

# A face is degenerate when twice its area is at most this times its longest squared edge
# (the sine of its largest angle is below ~1e-12: collinear or coincident corners).
_ZERO_AREA_RTOL = 1e-12
_MAX_LISTED_COMPONENTS = 5

MESH_SIZE_RANGE = (1e-8, 1e15)
"""Smallest bounding-box diagonal and largest coordinate magnitude :func:`read_mesh` accepts.

Matches of a shape scaled by 1e-10 .. 1e17 agree with the unscaled match (the geodesics and
the solver's tolerances are relative); outside that, single-precision distance rows and
absolute floors near 1e-12 break it (docs/robustness.md). The range keeps a factor 100 of
margin on both sides.
"""


def _repeated_index_faces(faces: IndexArray) -> BoolArray:
    """(F,) bool: faces that use one vertex twice."""
    a, b, c = faces.T
    return (a == b) | (b == c) | (c == a)


def _zero_area_faces(mesh: TriMesh) -> BoolArray:
    """(F,) bool: faces with collinear or coincident corners (relative test, see module)."""
    twice_area = np.linalg.norm(mesh.face_normals_raw, axis=1)
    longest_sq = mesh.edge_lengths_sq.max(axis=1) if mesh.n_faces else np.zeros(0)
    return twice_area <= _ZERO_AREA_RTOL * longest_sq


def _degenerate_faces(mesh: TriMesh) -> BoolArray:
    """(F,) bool: faces with a repeated vertex index or zero area."""
    return _repeated_index_faces(mesh.faces) | _zero_area_faces(mesh)


def _unreferenced_vertices(mesh: TriMesh) -> IndexArray:
    """(U,) int: vertices that no face uses."""
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[mesh.faces.ravel()] = True
    return np.flatnonzero(~used)


def _face_components(mesh: TriMesh) -> tuple[IndexArray, IndexArray, IndexArray]:
    """Connected components of the faces (unreferenced vertices are not components).

    Returns
    -------
    face_component : (F,) int
        Component of each face, numbered 0..C-1 by decreasing face count.
    n_faces : (C,) int
        Faces per component, decreasing.
    n_vertices : (C,) int
        Vertices per component.
    """
    _, labels = mesh.components
    face_label = labels[mesh.faces[:, 0]]
    used_labels, face_component = np.unique(face_label, return_inverse=True)
    n_faces = np.bincount(face_component, minlength=len(used_labels))
    # stable ordering by decreasing size, ties broken by first appearance in the file
    first_face = np.full(len(used_labels), mesh.n_faces)
    np.minimum.at(first_face, face_component, np.arange(mesh.n_faces))
    order = np.lexsort((first_face, -n_faces))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    face_component = rank[face_component]
    vertex_component = np.full(mesh.n_vertices, -1)
    vertex_component[mesh.faces.ravel()] = np.repeat(face_component, 3)
    n_vertices = np.bincount(vertex_component[vertex_component >= 0], minlength=len(order))
    return face_component, n_faces[order], n_vertices


def _nonmanifold_edge_count(mesh: TriMesh) -> int:
    """Number of edges shared by more than two faces."""
    _, counts = mesh.edge_face_counts
    return int(np.count_nonzero(counts > 2))


def _bowtie_vertices(mesh: TriMesh) -> IndexArray:
    """Vertices where two or more fans of faces meet at the vertex alone (bow-ties), ascending.

    The corners at a vertex are joined when their faces share an edge through the vertex; a
    manifold vertex (inner or on the boundary) has one group of corners, a bow-tie several.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    faces = mesh.faces
    n_corners = 3 * len(faces)
    centre = faces.ravel()
    corner = np.arange(n_corners)
    # each corner's two edges through its vertex, keyed (vertex, other end)
    ends = np.stack([np.roll(faces, -1, axis=1).ravel(), np.roll(faces, 1, axis=1).ravel()], axis=1)
    keys = np.concatenate([centre * mesh.n_vertices + ends[:, 0], centre * mesh.n_vertices + ends[:, 1]])
    owners = np.concatenate([corner, corner])
    order = np.argsort(keys, kind="stable")
    keys, owners = keys[order], owners[order]
    same = keys[1:] == keys[:-1]
    graph = coo_matrix((np.ones(int(same.sum())), (owners[:-1][same], owners[1:][same])), shape=(n_corners,) * 2)
    n_labels, labels = connected_components(graph, directed=False)
    groups = np.unique(centre.astype(np.int64) * n_labels + labels) // n_labels  # a vertex once per fan
    vertices, fans = np.unique(groups, return_counts=True)
    return vertices[fans > 1]


def _nonfinite_vertices(vertices: FloatArray) -> IndexArray:
    """(N,) int: vertices with a NaN or infinite coordinate."""
    return np.flatnonzero(~np.isfinite(vertices).all(axis=1))


def _size_problem(vertices: FloatArray) -> str | None:
    """Why the (finite) coordinates are outside :data:`MESH_SIZE_RANGE`, or None."""
    smallest, largest = MESH_SIZE_RANGE
    magnitude = float(np.abs(vertices).max())
    if magnitude > largest:
        return (f"coordinates reach {magnitude:.3g}, beyond the {largest:.0e} that gmds can match "
                "in its precision")
    extent = np.ptp(vertices, axis=0)
    longest = float(extent.max())
    diagonal = longest * float(np.linalg.norm(extent / longest)) if longest > 0 else 0.0  # no underflow
    if diagonal < smallest:
        return (f"the whole mesh is only {diagonal:.3g} across, below the {smallest:.0e} that "
                "gmds can match in its precision")
    return None


def _duplicate_vertices(mesh: TriMesh) -> IndexArray:
    """(D,) int: vertices used by faces at exactly the position of an earlier used vertex."""
    used = np.unique(mesh.faces)
    _, first = np.unique(mesh.vertices[used], axis=0, return_index=True)
    repeated = np.ones(len(used), dtype=bool)
    repeated[first] = False
    return used[repeated]


def _misoriented_edge_count(mesh: TriMesh) -> int:
    """Manifold edges whose two faces run through them in the same direction.

    Consistently oriented neighbours traverse a shared edge in opposite directions; a face
    whose corners are listed the other way round makes its three edges fail that test.
    """
    n = mesh.n_vertices
    f = mesh.faces
    tail = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    head = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    directed, directed_count = np.unique(tail * n + head, return_counts=True)
    undirected, undirected_count = np.unique(np.minimum(tail, head) * n + np.maximum(tail, head),
                                             return_counts=True)
    twice = directed[directed_count > 1]
    a, b = twice // n, twice % n
    faces_at_edge = undirected_count[np.searchsorted(undirected, np.minimum(a, b) * n + np.maximum(a, b))]
    return int(np.count_nonzero(faces_at_edge == 2))


def _points_inward(mesh: TriMesh) -> bool:
    """True for a closed, consistently oriented surface whose face normals point inside."""
    if mesh.n_boundary_loops:
        return False
    corners = mesh.corners - mesh.vertices[np.unique(mesh.faces)].mean(axis=0)
    signed_volume = np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])) / 6.0
    return signed_volume < 0


def _describe_duplicates(duplicates: IndexArray, mesh: TriMesh) -> str:
    where = f"{len(duplicates)} vertices sit exactly on another vertex (0-based ids {_ids(duplicates)})"
    if np.isin(duplicates, mesh.boundary_vertices).any():
        return f"{where}, so the surface is cut open there"
    # each has a closed ring of faces of its own (the remeshed FAUST scans): no cut, a touching point
    return f"{where}, each with a closed ring of faces of its own, so the surface touches itself there"


def _describe_misoriented(count: int) -> str:
    return (f"{count} edges join faces of opposite orientation (their corners run the same way "
            "along the edge)")


_INWARD = "the faces of this closed surface are oriented inward (negative enclosed volume)"
_ORIENTATION_ADVICE = ("; geodesics do not mind, but the solver's mirror-image test (prefer_orientation) "
                       "compares orientations: orient both meshes the same way in a mesh editor, or "
                       "turn prefer_orientation off")


def _ids(ids: IndexArray, limit: int = 5) -> str:
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (", ..." if len(ids) > limit else "")


def _describe_nonfinite(bad: IndexArray) -> str:
    return f"{len(bad)} vertices have NaN or infinite coordinates (0-based ids {_ids(bad)})"


def _describe_degenerate(mesh: TriMesh, bad: BoolArray) -> str:
    repeated = int(np.count_nonzero(_repeated_index_faces(mesh.faces[bad])))
    return (f"{int(bad.sum())} degenerate faces ({repeated} repeat a vertex index, "
            f"{int(bad.sum()) - repeated} have zero area; 0-based ids "
            f"{_ids(np.flatnonzero(bad))})")


def _describe_unreferenced(unused: IndexArray) -> str:
    return f"{len(unused)} vertices are used by no face (0-based ids {_ids(unused)})"


def _describe_components(n_faces: IndexArray, n_vertices: IndexArray) -> str:
    sizes = ", ".join(f"{v} vertices/{f} faces" for v, f in
                      zip(n_vertices[:_MAX_LISTED_COMPONENTS], n_faces[:_MAX_LISTED_COMPONENTS]))
    more = f", and {len(n_faces) - _MAX_LISTED_COMPONENTS} more" \
        if len(n_faces) > _MAX_LISTED_COMPONENTS else ""
    return f"{len(n_faces)} connected components (largest first: {sizes}{more})"


def _describe_nonmanifold(count: int) -> str:
    return f"{count} non-manifold edges (shared by more than two faces)"


def _describe_bowties(vertices: IndexArray) -> str:
    return (f"{len(vertices)} bow-tie vertices, where fans of faces touch at the vertex alone "
            f"(0-based ids {_ids(vertices)}): geodesics pass from one fan to the other through that "
            "point")


def _keep_faces(mesh: TriMesh, keep: BoolArray) -> TriMesh:
    """The same vertices (same ids) with only the faces where ``keep`` is True."""
    face_uv = mesh.face_uv[keep] if mesh.has_uv else None
    return TriMesh(mesh.vertices, mesh.faces[keep], mesh.uv, face_uv, mesh.texture_path, mesh.name)


def check_mesh(mesh: TriMesh) -> list[str]:
    """Problems of a mesh, in words; an empty list means it is clean.

    Parameters
    ----------
    mesh : TriMesh
        The mesh to inspect (M vertices, F faces).

    Returns
    -------
    list of str
        One sentence per kind of problem: no faces, NaN/infinite coordinates, a size
        outside :data:`MESH_SIZE_RANGE`, degenerate faces (repeated index or zero area),
        unreferenced vertices, several connected components, non-manifold edges,
        bow-tie vertices, duplicate vertices, inconsistent orientation, a closed surface oriented inward.

    Notes
    -----
    Like :func:`read_mesh`, the topological checks (unreferenced vertices, components,
    non-manifold edges) look at the mesh without its degenerate faces.
    """
    if mesh.n_faces == 0:
        return ["no faces (a point cloud, not a surface)"]
    problems = []
    bad = _nonfinite_vertices(mesh.vertices)
    if len(bad):
        problems.append(_describe_nonfinite(bad))
    else:
        size = _size_problem(mesh.vertices)
        if size:
            return problems + [size]  # lengths and areas would overflow or underflow
    degenerate = _degenerate_faces(mesh)
    if degenerate.any():
        problems.append(_describe_degenerate(mesh, degenerate))
        if degenerate.all():
            return problems
        mesh = _keep_faces(mesh, ~degenerate)  # as read_mesh does before the checks below
    unused = _unreferenced_vertices(mesh)
    if len(unused):
        problems.append(_describe_unreferenced(unused))
    _, n_faces, n_vertices = _face_components(mesh)
    if len(n_faces) > 1:
        problems.append(_describe_components(n_faces, n_vertices))
    n_nonmanifold = _nonmanifold_edge_count(mesh)
    if n_nonmanifold:
        problems.append(_describe_nonmanifold(n_nonmanifold))
    bowties = _bowtie_vertices(mesh)
    if len(bowties):
        problems.append(_describe_bowties(bowties))
    duplicates = _duplicate_vertices(mesh)
    if len(duplicates):
        problems.append(_describe_duplicates(duplicates, mesh))
    n_misoriented = _misoriented_edge_count(mesh)
    if n_misoriented:
        problems.append(_describe_misoriented(n_misoriented))
    elif len(n_faces) == 1 and _points_inward(mesh):
        problems.append(_INWARD)
    return problems


def mesh_summary(mesh: TriMesh) -> str:
    """One line describing a mesh: sizes, area, boundary loops, components and genus.

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    str
        For example ``"generic_neutral_mesh.obj: 9409 vertices, 18460 faces, area 836.8,
        4 boundary loops, 1 component, open, genus 0, 28911 UVs"``.

    Notes
    -----
    The genus comes from the Euler characteristic of the faces and the vertices they use,
    chi = V - E + F, with b boundary loops and c components: genus = (2c - chi - b) / 2
    (for one component, (2 - chi - b) / 2). It is exact for a manifold mesh; with
    non-manifold edges the text says the genus is undefined instead.
    """
    parts = [f"{mesh.n_vertices} vertices", f"{mesh.n_faces} faces"]
    if mesh.n_faces:
        b = mesh.n_boundary_loops
        _, n_faces, _ = _face_components(mesh)
        c = len(n_faces)
        chi = mesh.euler_characteristic - len(_unreferenced_vertices(mesh))
        n_nonmanifold = _nonmanifold_edge_count(mesh)
        genus = (2 * c - chi - b) / 2
        if n_nonmanifold:
            genus_text = f"genus undefined ({n_nonmanifold} non-manifold edges)"
        elif genus == int(genus):
            genus_text = f"genus {int(genus)}"
        else:  # possible with non-manifold vertices
            genus_text = f"genus ~{genus:.1f} (non-manifold vertices?)"
        parts += [f"area {mesh.area:.4g}", f"{b} boundary loop{'s' * (b != 1)}",
                  f"{c} component{'s' * (c != 1)}", "closed" if b == 0 else "open",
                  genus_text]
    if mesh.has_uv:
        parts.append(f"{len(mesh.uv)} UVs")
    return f"{mesh.name}: " + ", ".join(parts)
