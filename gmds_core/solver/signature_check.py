"""How well a map carries the wave kernel signature: a check of hypotheses.

Geodesic distances cannot tell the front of a body from its back any better than its left
from its right: a person is nearly symmetric both ways, so a map turned round the vertical axis
(front onto back and left onto right at once) keeps the geodesics and the orientation of the
surface, and its stress at 20 coarse points is as low as the right map's (faust_r: 0.0178
against 0.0204 on 002 -> 007). Local shape tells them apart (toes against heels, the face
against the back of the head), and the signature sees it once the coarse map is spread over the
surface and sharpened: eq. (6) from the coarse points to a thousand source vertices, a short
ZoomOut, then the gap between the signatures of each vertex and of its image. The signature
only chooses between hypotheses; as a term of the stress it pulled points to look-alike
places (docs/accuracy.md).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..generators import drain
from ..geodesics.oracle import GeodesicOracle
from ..mesh import TriMesh, vertex_normals
from ..spectral.refine import basis_sizes, spectral_bases, two_rings, zoomout
from ..spectral.signatures import SIGNATURE_MODES, signature_modes, wave_kernel_signature
from ..surface_points import SurfacePoints, carry_values
from ..typed import FloatArray, IndexArray
from .dense_map import dense_map
from .orientation import signed_sine

__all__ = ["SignatureCheck"]


class SignatureCheck:
    """Scores coarse hypotheses by the signature gap of their spread and sharpened maps.

    Parameters
    ----------
    source, target : TriMesh
    probe : (p,) int
        Source vertices the maps are spread to and scored at.
    modes : int
        Eigenpairs of the signatures at most (:func:`~gmds_core.spectral.signatures.signature_modes`).
    zoomout_modes : tuple of int
        First and last basis size of the short ZoomOut, in steps of 5.
    """

    #: meshes with fewer vertices are ranked by distortion: too few modes for a signature
    MIN_VERTICES = 100

    def __init__(self, source: TriMesh, target: TriMesh, probe: IndexArray, modes: int = SIGNATURE_MODES,
                 zoomout_modes: tuple[int, int] = (10, 40)) -> None:
        self.source, self.target, self.probe = source, target, np.asarray(probe, dtype=np.int64)
        modes = signature_modes(source, target, modes)
        self._signature_s = wave_kernel_signature(source, modes)[self.probe]
        self._signature_t = wave_kernel_signature(target, modes)
        last = min(zoomout_modes[1], modes)
        phi_s, self._phi_t = spectral_bases(source, target, modes)
        self._phi_s = phi_s[self.probe]
        self._sizes = basis_sizes(zoomout_modes[0], last, 5)
        self._rings = two_rings(target)
        self._areas = source.vertex_areas[self.probe]
        # small triangles of probe vertices: each with its two nearest probe neighbours in space
        positions = source.vertices[self.probe]
        _, near = cKDTree(positions).query(positions, k=3)
        self._triangles = near  # (p, 3): the vertex itself first
        normals = vertex_normals(source, outward=True)[self.probe]
        self._source_turn = _turn(positions, near, normals)
        self._target_normals = vertex_normals(target, outward=True)

    def gap(self, source_rows: FloatArray, target_oracle: GeodesicOracle, points: SurfacePoints) -> tuple[float, float]:
        """Signature gap and orientation agreement of one hypothesis at the probe vertices.

        Parameters
        ----------
        source_rows : (n, M_s) float
            Source distances from the hypothesis' n samples, in target units.
        target_oracle : GeodesicOracle
        points : SurfacePoints
            The n samples' images.

        Returns
        -------
        gap : float
            Area-weighted mean squared gap of the log signatures: lower for the map that
            carries local shape onto like shape.
        orientation : float
            In [-1, 1]: how many small probe triangles keep their turning sense (weighted by
            how far from flat they are), near 1 for a right map and -1 for a mirror image. Unlike
            the test at 20 coarse points, it sees the whole spread map.
        """
        spread = dense_map(source_rows[:, self.probe], target_oracle, points)
        vertices, _ = drain(zoomout(self._phi_s, self._areas, self._phi_t, self._rings,
                                         carry_values(self.target, spread, self._phi_t),
                                         spread.nearest_vertices(self.target), self._sizes))
        return self.score(vertices)

    def score(self, vertices: IndexArray) -> tuple[float, float]:
        """Signature gap and orientation agreement of a map given at the probe vertices.

        Parameters
        ----------
        vertices : (p,) int
            Target vertex of each probe vertex.

        Returns
        -------
        gap, orientation : float
            As :meth:`gap` returns them.
        """
        gap = np.sum((self._signature_s - self._signature_t[vertices]) ** 2, axis=1)
        turn_t = _turn(self.target.vertices[vertices], self._triangles, self._target_normals[vertices])
        weight = np.abs(self._source_turn)
        orientation = float(np.sum(weight * np.sign(self._source_turn) * np.sign(turn_t)) / max(weight.sum(), 1e-300))
        return float(np.average(gap, weights=self._areas)), orientation


def _turn(positions: FloatArray, triangles: IndexArray, normals: FloatArray) -> FloatArray:
    """Signed sine of the turn of each small triangle (rows of point ids) about the normal at its first point."""
    corner = positions[triangles[:, 0]]
    return signed_sine(positions[triangles[:, 1]] - corner, positions[triangles[:, 2]] - corner, normals)
