"""gmds_core: intrinsic correspondence between nonrigid surfaces by generalized MDS.

Implements Bronstein, Bronstein and Kimmel, "Calculus of Nonrigid Surfaces for Geometry
and Texture Manipulation" (IEEE TVCG 2007), Sections 2-4. Never imports a GUI toolkit.

>>> from gmds_core import read_mesh, match
>>> corr = match(read_mesh("a.obj"), read_mesh("b.obj"), n_samples=200)  # doctest: +SKIP
"""

from .correspondence import Correspondence, LevelRecord, load_correspondence
from .errors import GMDSError, MeshError
from .evaluation import ErrorReport, evaluate_map, geodesic_errors
from .geodesics import GeodesicOracle, geodesic_matrix
from .gmds import GMDSOptions, GMDSProblem, IterationReport, iter_match, match
from .mesh import TriMesh
from .mesh_io import read_mesh, write_mesh
from .sampling import farthest_point_sampling
from .surface_points import SurfacePoints

__all__ = [
    "Correspondence",
    "ErrorReport",
    "GMDSError",
    "GMDSOptions",
    "GMDSProblem",
    "GeodesicOracle",
    "IterationReport",
    "LevelRecord",
    "MeshError",
    "SurfacePoints",
    "TriMesh",
    "evaluate_map",
    "farthest_point_sampling",
    "geodesic_errors",
    "geodesic_matrix",
    "iter_match",
    "load_correspondence",
    "match",
    "read_mesh",
    "write_mesh",
]
