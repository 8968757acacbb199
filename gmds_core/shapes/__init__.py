"""Analytic test shapes with known geodesics, and the demo figure, made here (nothing downloaded)."""

from .analytic import cylinder_geodesic, icosphere, midpoint_subdivide, open_cylinder, plane_grid, sphere_geodesic, torus
from .figure import humanoid

__all__ = ["cylinder_geodesic", "humanoid", "icosphere", "midpoint_subdivide", "open_cylinder", "plane_grid", "sphere_geodesic", "torus"]
