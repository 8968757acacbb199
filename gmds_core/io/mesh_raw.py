"""What a mesh reader returns before any check, and the helpers the readers share.

Every reader (:mod:`.mesh_obj`, :mod:`.mesh_off`, :mod:`.mesh_ply`, the STL reader in
:mod:`.mesh_read`) turns the bytes of one file into a :class:`RawMesh`; the checks and the
repair policy (:mod:`.mesh_repair`) then decide what becomes of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import MeshError
from ..typed import FloatArray, IndexArray

_MAX_INDEX = 2**40


@dataclass
class _RawMesh:
    """What a parser found, before any checks.

    Attributes
    ----------
    vertices : (M, 3) float
    faces : (F, 3) int
        Triangles, 0-based; polygons are already split into fans.
    n_polygons_split : dict[int, int]
        For each polygon size > 3, how many polygons of that size were split.
    uv : (K, 2) float or None
    face_uv : (F, 3) int or None
    texture_path : str or None
    notes : list of str
        Warnings found while parsing (missing material file, ...).
    """

    vertices: FloatArray
    faces: IndexArray
    n_polygons_split: dict[int, int] = field(default_factory=dict)
    uv: FloatArray | None = None
    face_uv: IndexArray | None = None
    texture_path: str | None = None
    notes: list[str] = field(default_factory=list)


def _error(path: Path, problem: str, advice: str) -> MeshError:
    """A :class:`MeshError` that names the file, the problem and what to do."""
    return MeshError(f"{path}: {problem}. {advice}.")


def _fan(polygon: list[int]) -> list[tuple[int, int, int]]:
    """Triangles (p0, p_i, p_i+1) of a polygon given as a list of corner ids."""
    p0 = polygon[0]
    return [(p0, polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]


def _fan_array(polygons: IndexArray) -> IndexArray:
    """(P, k) polygons of one size -> (P * (k - 2), 3) fan triangles, each polygon's together."""
    p, k = polygons.shape
    first = np.repeat(polygons[:, :1], k - 2, axis=1)
    tris = np.stack([first, polygons[:, 1:-1], polygons[:, 2:]], axis=2)
    return tris.reshape(p * (k - 2), 3)



def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True
