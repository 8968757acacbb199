"""Small meshes and writers shared by the robustness tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gmds_core.shapes import humanoid

# options small enough for a match of two 346-vertex figures in about a second
TINY = dict(n_samples=24, levels=2, max_iterations=20, hypotheses=2, probe_levels=1)


def obj_text(vertices, faces) -> str:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(vertices, float).tolist()]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in np.asarray(faces)]
    return "\n".join(lines) + "\n"


def write(folder: Path, name: str, content: str | bytes) -> Path:
    path = folder / name
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


@pytest.fixture(scope="session")
def figures():
    return humanoid(0.0, resolution=1), humanoid(1.0, resolution=1)
