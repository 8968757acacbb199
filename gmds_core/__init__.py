"""gmds_core: intrinsic correspondence between nonrigid surfaces by generalized MDS.

Implements Bronstein, Bronstein and Kimmel, "Calculus of Nonrigid Surfaces for Geometry
and Texture Manipulation" (IEEE TVCG 2007), Sections 2-4 (correspondence) and 5-6 (texture transfer, blending, ensembles). Never imports a GUI toolkit.

>>> from gmds_core import read_mesh, match
>>> corr = match(read_mesh("a.obj"), read_mesh("b.obj"), n_samples=200)  # doctest: +SKIP
"""

import os

# numba's OpenMP threads wait for work without spinning: the match runs its signatures' map beside
# GMDS's levels (:mod:`gmds_core.background`), and threads spinning after each parallel kernel
# took the core the other thread needed (faust_r 002 -> 007: 6.1-6.3 s with spinning threads,
# 5.5-5.7 s without, against 6.0-6.2 s for the match without the background thread). It applies
# where OpenMP is not yet loaded when gmds_core is imported, and never overrides a user's setting.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .calculus.blending import Blend, blend_pair, insert_frames
from .calculus.ensemble import Ensemble, ShapeBasis, build_ensemble, corresponding_positions
from .calculus.generated_textures import checkerboard, coordinate_colors, numbered_grid, projection_uv
from .calculus.rigid_alignment import RigidTransform, fit_rigid
from .calculus.texture_transfer import carry_uv, carry_values, transfer_colors, transfer_texture, transfer_uv
from .errors import GMDSError, MeshError
from .geodesics.oracle import GeodesicOracle, geodesic_matrix
from .geodesics.sampling import farthest_point_sampling
from .io.mesh_io import read_mesh, write_mesh
from .io.obj_export import write_textured_obj
from .io.texture_images import read_texture, resample_texture, sample_texture, write_texture
from .map_inversion import invert_dense_map
from .mesh import TriMesh
from .sequence.local import (
    PaintedFrame,
    SequenceReport,
    frames_in_folder,
    iter_texture_propagation,
    propagate_texture,
)
from .solver.correspondence import Correspondence, LevelRecord, load_correspondence
from .solver.evaluation import ErrorReport, evaluate_map, geodesic_errors
from .solver.gmds import GMDSOptions, GMDSProblem, IterationReport, iter_match, match
from .surface_points import SurfacePoints

__all__ = [
    "Blend",
    "Correspondence",
    "Ensemble",
    "ErrorReport",
    "GMDSError",
    "GMDSOptions",
    "GMDSProblem",
    "GeodesicOracle",
    "IterationReport",
    "LevelRecord",
    "MeshError",
    "PaintedFrame",
    "RigidTransform",
    "SequenceReport",
    "ShapeBasis",
    "SurfacePoints",
    "TriMesh",
    "blend_pair",
    "build_ensemble",
    "carry_uv",
    "carry_values",
    "checkerboard",
    "coordinate_colors",
    "corresponding_positions",
    "evaluate_map",
    "farthest_point_sampling",
    "fit_rigid",
    "frames_in_folder",
    "geodesic_errors",
    "geodesic_matrix",
    "insert_frames",
    "invert_dense_map",
    "iter_match",
    "iter_texture_propagation",
    "load_correspondence",
    "match",
    "numbered_grid",
    "projection_uv",
    "propagate_texture",
    "read_mesh",
    "read_texture",
    "resample_texture",
    "sample_texture",
    "transfer_colors",
    "transfer_texture",
    "transfer_uv",
    "write_mesh",
    "write_texture",
    "write_textured_obj",
]
