"""Body painting / virtual makeup as a background job on Dask: one textured reference onto many frames.

The job runs ``gmds_core.sequence.distributed.iter_sequence`` (the code path of
``gmds sequence --workers N``) on a local cluster it starts and stops, or on a running one.
Each frame's map and textured OBJ go to the output folder as soon as it is done, atomically,
so a cancelled run resumes on a rerun; finished frames are read back for the playback.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gmds_core import GMDSError, GMDSOptions, IterationReport
from gmds_core.sequence.dask_cluster import dask_client
from gmds_core.sequence.distributed import (
    FrameOutcome,
    SequenceProgress,
    SequenceSettings,
    frame_jobs,
    iter_sequence,
    read_painted_frame,
    with_texture_file,
)
from gmds_core.sequence.local import PaintedFrame

from ..views.texture_view import Painted

__all__ = ["SequenceJob", "SequenceRun", "default_output_folder"]


def default_output_folder(frames: Sequence[str | Path]) -> Path:
    """``<frames folder>-painted`` beside the folder of the first frame."""
    folder = Path(frames[0]).resolve().parent
    return folder.with_name(f"{folder.name}-painted")


@dataclass(frozen=True)
class SequenceRun:
    """Where and how a sequence runs (the choices of the sequence panel).

    Attributes
    ----------
    workers : int
        Worker processes of the local cluster (ignored with a scheduler).
    scheduler : str or None
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.
    chain : bool
        Frame t starts from frame t-1's result (in order) instead of independent frames.
    out_dir : Path or None
        Output folder; None for :func:`default_output_folder`.
    """

    workers: int = 1
    scheduler: str | None = None
    chain: bool = False
    out_dir: Path | None = None

    def where(self) -> str:
        """The cluster in words, for the log."""
        if self.scheduler:
            return f"the Dask cluster at {self.scheduler}"
        return f"a local Dask cluster of {self.workers} worker{'s' if self.workers != 1 else ''}"


def outcome_line(outcome: FrameOutcome, progress: SequenceProgress) -> str:
    """One log line for a finished frame."""
    count = f"{progress.n_done}/{progress.n_frames} done"
    if outcome.error is not None:
        return f"{count}: failed: {outcome.error}"
    if outcome.skipped:
        return f"{count}: {outcome.name} already done (kept)"
    seeded = ", from the previous frame" if outcome.seeded else ""
    return f"{count}: {outcome.name} painted in {outcome.seconds:.1f} s{seeded}"


class SequenceJob:
    """Paint every frame on Dask, write its results, and read the finished frames back.

    Parameters
    ----------
    reference : Painted
        The reference with its texture (UVs and image) or coordinate colours.
    frames : sequence of path
        Mesh files, read by the workers.
    options : GMDSOptions
    mask : (M_r,) bool, optional
        Region of the reference left out of every match (the lips, Section 6.2).
    run : SequenceRun, optional
        Cluster, chain and output folder (default: one local worker, independent frames,
        the folder beside the frames).

    Raises
    ------
    GMDSError
        When the output folder would mix with the frames or two frames share a name.

    Attributes
    ----------
    out_dir : Path
    jobs : list of FrameJob
    progress : SequenceProgress or None
        The latest report (replaced whole, so the GUI thread may read it at any time).
    painted : list of PaintedFrame
        The finished frames, this run's and earlier runs' (kept when the job is cancelled).
    notes : list of str
        Frames done but not readable for the playback, by name.
    """

    label = "sequence"

    def __init__(
        self,
        reference: Painted,
        frames: Sequence[str | Path],
        options: GMDSOptions,
        mask: np.ndarray | None = None,
        run: SequenceRun | None = None,
    ) -> None:
        self.reference, self.frames, self.options = reference, [Path(p) for p in frames], options
        if not self.frames:
            raise GMDSError("no frames to paint")
        self.mask = None if mask is None or not np.any(mask) else np.asarray(mask, dtype=bool)
        self.run = run or SequenceRun()
        self.out_dir = Path(self.run.out_dir) if self.run.out_dir else default_output_folder(self.frames)
        self.jobs = frame_jobs(self.frames, self.out_dir)
        colours = reference.colours if reference.image is None else None
        self.settings = SequenceSettings(options, self.mask, colours, chain=self.run.chain)
        self.progress: SequenceProgress | None = None
        self.painted: list[PaintedFrame] = []
        self.notes: list[str] = []

    def steps(self) -> Generator[IterationReport, None, SequenceJob]:
        """The job's generator; every yield is a cancel point. Returns the job itself."""
        mesh = self.reference.mesh
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise GMDSError(f"{self.out_dir}: cannot create the output folder ({exc.strerror})") from None
        if self.reference.image is not None:
            mesh = with_texture_file(mesh, self.reference.image, self.out_dir)
        yield IterationReport("sequence", message=f"sequence: starting {self.run.where()}")
        try:
            with dask_client(self.run.workers, self.run.scheduler) as client:
                yield IterationReport(
                    "sequence", message=f"sequence: {len(self.jobs)} frames to {self.out_dir}"
                )
                with closing(iter_sequence(mesh, self.jobs, self.settings, client)) as steps:
                    for progress in steps:
                        self.progress = progress
                        outcome = progress.latest
                        if outcome is None:  # a tick: nothing finished, but a chance to cancel
                            yield IterationReport("sequence")
                            continue
                        if outcome.error is None:
                            self._read_back(mesh, outcome.index)
                        yield IterationReport("sequence", message=outcome_line(outcome, progress))
        finally:  # the cluster has stopped: take the frames its workers finished meanwhile
            self._read_back_finished_late(mesh)
        return self

    def _read_back(self, mesh, index: int) -> None:
        try:
            self.painted.append(read_painted_frame(self.jobs[index], mesh, self.settings))
        except GMDSError as exc:
            self.notes.append(str(exc))
        self.painted.sort(key=lambda f: f.index)

    def _read_back_finished_late(self, mesh) -> None:
        """Frames whose task was running at a cancel and still wrote its results."""
        if self.progress is None:
            return
        reported = {o.index for o in self.progress.outcomes}
        late = [job for job in self.jobs if job.index not in reported and job.done]
        outcomes = self.progress.outcomes
        for job in late:
            self._read_back(mesh, job.index)
            outcomes += (FrameOutcome(job.index, job.path.name),)
        if late:
            self.progress = SequenceProgress(len(self.jobs), outcomes, outcomes[-1])

    # ------------------------------------------- outcome (GUI thread, see app.jobs)
    def on_started(self, window) -> None:
        """The calculus controller showed the start when it queued the job."""

    def on_reports(self, window, reports: list[IterationReport]) -> None:
        """Show the frames done so far on the sequence panel."""
        window.calculus.sequence_progressed(self)

    def on_finished(self, window) -> None:
        """Show the painted frames."""
        window.calculus.sequence_ended(self, "finished")

    def on_stopped(self, window, outcome: str) -> None:
        """Show the frames painted before the stop (they are on disk, kept for a rerun)."""
        window.calculus.sequence_ended(self, outcome)
