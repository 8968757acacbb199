"""Body painting / virtual makeup as a background job: one textured reference onto many frames."""

from __future__ import annotations

from collections.abc import Generator, Sequence
from pathlib import Path

import numpy as np

from gmds_core import GMDSOptions, IterationReport
from gmds_core.sequence import PaintedFrame, iter_texture_propagation

from .texture_view import Painted

__all__ = ["SequenceJob"]


class SequenceJob:
    """Match every frame to the painted reference and carry its texture (``gmds_core.sequence``).

    Parameters
    ----------
    reference : Painted
        The reference with its texture (UVs and image) or coordinate colours.
    frames : sequence of path
        Mesh files, read one at a time in the worker.
    options : GMDSOptions
    mask : (M_r,) bool, optional
        Region of the reference left out of every match (the lips, Section 6.2).

    Attributes
    ----------
    painted : list of PaintedFrame
        The frames finished so far (kept when the job is cancelled or fails).
    """

    kind = "sequence"

    def __init__(
        self,
        reference: Painted,
        frames: Sequence[str | Path],
        options: GMDSOptions,
        mask: np.ndarray | None = None,
    ) -> None:
        self.reference, self.frames, self.options = reference, [Path(p) for p in frames], options
        self.mask = None if mask is None or not np.any(mask) else np.asarray(mask, dtype=bool)
        self.painted: list[PaintedFrame] = []

    def steps(self) -> Generator[IterationReport, None, SequenceJob]:
        """The job's generator; returns the job itself."""
        colours = self.reference.colours if self.reference.image is None else None
        steps = iter_texture_propagation(
            self.reference.mesh,
            self.frames,
            self.options,
            reference_mask=self.mask,
            reference_colors=colours,
        )
        current = -1
        try:
            while True:
                try:
                    report = next(steps)
                except StopIteration:
                    break
                if report.frame != current:
                    current = report.frame
                    yield IterationReport(
                        "sequence",
                        message=f"frame {report.frame + 1}/{report.n_frames}: matching {report.name}",
                    )
                if report.done is not None:
                    self.painted.append(report.done)
                    yield IterationReport(
                        "sequence",
                        message=f"frame {report.frame + 1}/{report.n_frames}: {report.name} painted",
                    )
                elif report.step is not None:
                    yield report.step
        finally:
            steps.close()
        return self
