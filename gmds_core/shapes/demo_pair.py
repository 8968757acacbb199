"""The demo pair shown on a fresh machine: the synthetic figure in two poses."""

from __future__ import annotations

import os
from pathlib import Path

from ..io.mesh_io import write_mesh
from .figure import humanoid

__all__ = ["DEMO_SOURCE", "DEMO_TARGET", "ensure_demo_pair", "write_demo_pair"]

DEMO_SOURCE = "demo_source.obj"
DEMO_TARGET = "demo_target.obj"


def write_demo_pair(folder: str | os.PathLike) -> tuple[Path, Path]:
    """Write the figure at pose 0 and at pose 1 as OBJ files into ``folder``.

    Parameters
    ----------
    folder : path-like
        Destination; created if missing.

    Returns
    -------
    source, target : Path
        ``folder/demo_source.obj`` (:func:`gmds_core.shapes.humanoid` at
        pose 0) and ``folder/demo_target.obj`` (pose 1). Both have the same
        faces and vertex order, so the true correspondence is the identity.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    source, target = folder / DEMO_SOURCE, folder / DEMO_TARGET
    write_mesh(humanoid(pose=0.0), source)  # atomic: temporary file, then rename
    write_mesh(humanoid(pose=1.0), target)
    return source, target


def ensure_demo_pair(folder: str | os.PathLike) -> tuple[Path, Path]:
    """The demo pair in ``folder``, written only if a file of it is missing.

    Parameters
    ----------
    folder : path-like
        Where the pair lives; created if missing.

    Returns
    -------
    source, target : Path
        As for :func:`write_demo_pair`. Existing files are left untouched;
        if either is missing both are written, so the pair stays consistent.
    """
    folder = Path(folder)
    source, target = folder / DEMO_SOURCE, folder / DEMO_TARGET
    if source.is_file() and target.is_file():
        return source, target
    return write_demo_pair(folder)
