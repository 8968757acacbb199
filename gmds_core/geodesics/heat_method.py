"""Heat-method geodesic distances (Crane, Weischedel, Wardetzky 2013), batched over sources.

Both linear systems are factored once per mesh; each batch of sources is then two
triangular solves with a dense right-hand side of one column per source, which is
several times cheaper per source than solving one source at a time.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..mesh import TriMesh
from ..typed import FloatArray, IndexArray

__all__ = ["HeatMethodSolver", "stiffness_matrix"]

#: heat values below this fraction of the peak are rounding noise for the gradient
_RESOLVED = 1e-9


def gradient_operator(mesh: TriMesh) -> sp.csr_matrix:
    """Per-face gradient of a piecewise-linear function.

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    (3 F, M) sparse
        Rows ``[0, F)`` give the x components, ``[F, 2F)`` y and ``[2F, 3F)`` z.
    """
    f = mesh.faces
    n_faces = mesh.n_faces
    grads = mesh.barycentric_gradients  # (F, 3 corners, 3 xyz)
    rows = (np.arange(3)[:, None, None] * n_faces + np.arange(n_faces)[None, :, None]).repeat(3, 2)
    cols = np.broadcast_to(f[None, :, :], (3, n_faces, 3))
    vals = np.transpose(grads, (2, 0, 1))  # (xyz, F, corner)
    return sp.csr_matrix(
        (vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * n_faces, mesh.n_vertices)
    )


def stiffness_matrix(mesh: TriMesh) -> sp.csc_matrix:
    """Cotangent stiffness matrix ``G^T diag(face areas) G`` (symmetric, positive semi-definite).

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    (M, M) sparse
        ``u^T K u`` is the Dirichlet energy of the piecewise-linear function u.
    """
    grad = gradient_operator(mesh)
    return (grad.T @ sp.diags(np.tile(mesh.face_areas, 3)) @ grad).tocsc()


def _factor_spd(matrix: sp.csc_matrix) -> spla.SuperLU:
    """LU of a symmetric positive definite matrix without pivoting (5-15x faster than default)."""
    return spla.splu(
        matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
    )


class HeatMethodSolver:
    """Geodesic distances from vertices by the heat method.

    Parameters
    ----------
    mesh : TriMesh
    time_factor : float
        Diffusion time as a multiple of the squared mean edge length (1 in the paper
        of Crane et al.).

    Notes
    -----
    On meshes with a boundary the heat step averages the Neumann and Dirichlet
    solutions, as Crane et al. recommend, which keeps the distance from bending
    towards the boundary. The kernel of one heat step decays like exp(-d / sqrt(t))
    and is lost in rounding error beyond about 30 sqrt(t), so larger times (16x
    apart) supply the gradient direction in the far field.

    Measured (tests/core/test_geodesics.py): 0.8 % mean relative error on a
    2,562-vertex sphere, under 3 % on a jittered plane and a cylinder. Rows from
    neighbouring sources are still not 1-Lipschitz in the source on the sumner
    horse (median ratio 1.19, worst 5.7, against 1.0 for fast marching), which
    makes the interpolated stress rough; GMDS therefore defaults to fast marching.
    """

    def __init__(self, mesh: TriMesh, time_factor: float = 1.0) -> None:
        self.mesh = mesh
        self._grad = gradient_operator(mesh)
        area3 = np.tile(mesh.face_areas, 3)
        self._div = (self._grad.T @ sp.diags(area3)).tocsr()  # (M, 3F)
        stiffness = (self._div @ self._grad).tocsc()
        mass = sp.diags(mesh.vertex_areas)
        boundary = mesh.boundary_vertices
        self._interior = np.setdiff1d(np.arange(mesh.n_vertices), boundary) if len(boundary) else None
        # The heat kernel decays like exp(-d / sqrt(t)); beyond about 30 sqrt(t) it drowns in
        # rounding error and its gradient points anywhere. Larger times cover the far field.
        h2 = mesh.mean_edge_length**2
        extent = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
        times = [time_factor * h2]
        while 25.0 * np.sqrt(times[-1]) < extent:
            times.append(16.0 * times[-1])
        self._heat = []
        for t in times:
            heat = (mass + t * stiffness).tocsc()
            neumann = _factor_spd(heat)
            dirichlet = None
            if self._interior is not None:
                dirichlet = _factor_spd(heat[self._interior][:, self._interior].tocsc())
            self._heat.append((neumann, dirichlet))
        # the Poisson matrix is singular (constants); a tiny mass term fixes the gauge
        # without moving the solution, since every right-hand side sums to zero
        eps = 1e-10 * stiffness.diagonal().mean() / max(mesh.vertex_areas.mean(), 1e-300)
        self._poisson = _factor_spd((stiffness + eps * mass).tocsc())

    def distances(self, sources: IndexArray) -> FloatArray:
        """Distances from each source vertex to every vertex.

        Parameters
        ----------
        sources : (k,) int
            Source vertex ids; each gets its own distance field.

        Returns
        -------
        (k, M) float
        """
        sources = np.asarray(sources, dtype=np.int64).ravel()
        m, k = self.mesh.n_vertices, len(sources)
        rhs = np.zeros((m, k))
        rhs[sources, np.arange(k)] = 1.0
        return self._distance_fields(rhs, sources)

    def _distance_fields(self, rhs: FloatArray, sources: IndexArray) -> FloatArray:
        n_faces = self.mesh.n_faces
        field = None
        for neumann, dirichlet in reversed(self._heat):  # far field first, finer times overwrite
            u = neumann.solve(rhs)
            if dirichlet is not None:
                u_d = np.zeros_like(u)
                u_d[self._interior] = dirichlet.solve(rhs[self._interior])
                u = 0.5 * (u + u_d)
            g = (self._grad @ u).reshape(3, n_faces, -1)
            norm = np.sqrt(np.sum(g * g, axis=0))
            x = -g / np.where(norm > 0, norm, 1.0)
            if field is None:
                field = x
                continue
            resolved = u[self.mesh.faces].min(axis=1) > _RESOLVED * u.max(axis=0)  # (F, k)
            field = np.where(resolved[None], x, field)
        phi = self._poisson.solve(self._div @ field.reshape(3 * n_faces, -1))  # (M, k)
        phi -= phi[sources, np.arange(len(sources))][None, :]
        np.maximum(phi, 0.0, out=phi)
        return np.ascontiguousarray(phi.T)
