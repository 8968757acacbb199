"""Geodesic distances on a mesh: fast marching and the heat method, the cached oracle of rows the solver
asks for, the three-point interpolation of eq. (6) and farthest-point sampling.
"""

from .oracle import GeodesicOracle, geodesic_matrix

__all__ = ["GeodesicOracle", "geodesic_matrix"]
