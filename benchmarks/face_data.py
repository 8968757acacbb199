"""The ICT faces of ../shared/data/faces as the benchmarks use them: where they are, and the lip mask."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gmds_core import TriMesh

FACES = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "faces"


def lip_mask(face: TriMesh, radius: float = 0.8) -> np.ndarray:
    """(M,) bool: vertices within ``radius`` (cm) of the mouth's boundary loop.

    The mouth loop is the boundary component nearest to the inner-lip landmarks (60-67 of
    the 68-point scheme in faces/landmarks.txt)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    edges, counts = face.edge_face_counts
    rim = edges[counts == 1]
    verts, inv = np.unique(rim, return_inverse=True)
    inv = inv.reshape(-1, 2)
    graph = coo_matrix((np.ones(len(inv)), (inv[:, 0], inv[:, 1])), shape=(len(verts),) * 2)
    _, label = connected_components(graph, directed=False)
    landmarks = np.loadtxt(FACES / "landmarks.txt", dtype=np.int64)
    inner_lips = face.vertices[landmarks[60:68]].mean(axis=0)
    nearest = np.argmin(np.linalg.norm(face.vertices[verts] - inner_lips, axis=1))
    mouth = verts[label == label[nearest]]
    distance, _ = cKDTree(face.vertices[mouth]).query(face.vertices)
    return distance <= radius
