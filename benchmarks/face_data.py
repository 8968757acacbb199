"""The ICT faces of ../shared/data/faces as the benchmarks use them: where they are, and the lip mask."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gmds_core import TriMesh
from gmds_core.solver.partial import rim_band

FACES = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "faces"


def lip_mask(face: TriMesh, radius: float = 0.8) -> np.ndarray:
    """(M,) bool: vertices within ``radius`` (cm) of the mouth's rim.

    The mouth is the boundary loop nearest to the inner-lip landmarks (60-67 of the
    68-point scheme in faces/landmarks.txt)."""
    landmarks = np.loadtxt(FACES / "landmarks.txt", dtype=np.int64)
    return rim_band(face, face.vertices[landmarks[60:68]].mean(axis=0), radius)
