"""Animations of the views (a morph, a sequence) as animated GIF, written atomically."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from gmds_core import GMDSError
from gmds_core.atomic import atomic_write

__all__ = ["write_gif"]


def write_gif(path: str | os.PathLike, frames: Sequence[np.ndarray], duration_ms: int = 80) -> None:
    """Write frames as an animated GIF that loops forever.

    Parameters
    ----------
    path : path-like
        Destination ``.gif``; its folder must exist.
    frames : sequence of (H, W, 3) uint8
        At least one frame; all of one size.
    duration_ms : int
        Display time of each frame.

    Raises
    ------
    GMDSError
        For no frames, frames of different sizes, or a path that is not ``.gif``.
    """
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise GMDSError(f"{path}: animations are written as .gif")
    if not path.parent.is_dir():
        raise GMDSError(f"{path}: the destination folder does not exist")
    if len(frames) == 0:
        raise GMDSError("no frames to write")
    if len({np.shape(f) for f in frames}) != 1:
        raise GMDSError("the frames of an animation must all have one size")
    # one adaptive palette per frame; frames that quantize alike are not merged (that would change the count)
    images = [Image.fromarray(np.ascontiguousarray(f, dtype=np.uint8), "RGB").quantize(256) for f in frames]
    with atomic_write(path) as fh:
        images[0].save(
            fh,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=int(duration_ms),
            loop=0,
            disposal=1,
            optimize=False,
        )
