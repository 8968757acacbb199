"""What the Dask sequence tests share: a small painted reference and a folder of poses."""

from __future__ import annotations

from pathlib import Path

from gmds_core import TriMesh, projection_uv, write_mesh
from gmds_core.shapes import humanoid


def write_scene(root: Path, poses, reference_pose: float) -> tuple[TriMesh, list[Path]]:
    """``root/frames/frame-<i>.obj`` (1,378-vertex humanoids) and ``root/reference.obj``.

    Returns
    -------
    reference : TriMesh
        The humanoid in ``reference_pose`` with cylindrical texture coordinates.
    frames : list of Path
        In pose order.
    """
    frames = root / "frames"
    frames.mkdir()
    paths = []
    for i, pose in enumerate(poses):
        paths.append(frames / f"frame-{i}.obj")
        write_mesh(humanoid(pose, resolution=2), paths[-1])
    mesh = humanoid(reference_pose, resolution=2)
    uv, face_uv = projection_uv(mesh, "cylindrical")
    reference = TriMesh(mesh.vertices, mesh.faces, uv, face_uv, None, "reference")
    write_mesh(reference, root / "reference.obj")
    return reference, paths
