"""A reference painted onto many frames on a Dask cluster, resumable, one file per frame.

Every frame is one Dask task (:func:`paint_frame_job`) that reads the frame, matches it to
the reference, and writes ``OUT/<stem>.obj`` (the textured frame) and then
``OUT/<stem>.npz`` (the correspondence, :meth:`Correspondence.save`), both atomically; the
``.npz`` is written last, so its presence means the frame is done and a rerun skips it.
The frames and the output folder must be on a file system the workers see (the same
machine for a local cluster).

The reference's geodesic oracle is built and warmed once on the driver (its farthest-point
rows), then scattered to every worker, where it keeps growing across that worker's frames;
with a cache folder each mesh's rows are also kept on disk by content hash
(:mod:`~gmds_core.geodesics.cache`).

A task never raises: a failure comes back as a :class:`FrameOutcome` whose ``error``
names the file, so one bad frame never stops the others. With ``chain`` frame t is seeded
with a few sample pairs of frame t-1's result (read from its ``.npz``), so the frames run
one after the other; without it they are independent and run in parallel.

:func:`iter_sequence` is the one code path of the command line and the viewer: a generator
that yields a :class:`SequenceProgress` per finished frame and, while it waits, a tick every
``poll`` seconds; every yield is a cancel point (``close()`` cancels the frames not done).
"""

from __future__ import annotations

import os
import time
import uuid
from collections.abc import Generator, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import GMDSError
from ..generators import drain
from ..geodesics.cache import CachedOracle, load_oracle, save_oracle
from ..geodesics.sampling import farthest_point_sampling
from ..mesh import TriMesh
from ..solver.correspondence import load_correspondence
from ..solver.gmds import GMDSOptions
from ..typed import BoolArray, FloatArray, IndexArray
from .dask_cluster import check_workers_see

__all__ = [
    "CANCELLED",
    "FrameCancelled",
    "FrameJob",
    "FrameOutcome",
    "SequenceProgress",
    "SequenceSettings",
    "chain_seeds",
    "frame_jobs",
    "iter_sequence",
    "paint_frame_job",
    "read_painted_frame",
    "run_sequence",
    "warm_reference",
    "with_texture_file",
]

CHAIN_PAIRS = 8  # seed pairs carried from one frame to the next (the default coarse level size)
POLL_SECONDS = 0.2  # longest wait between two reports of iter_sequence (its cancel latency)
#: how often a running frame asks the scheduler whether its run was cancelled (between two solver
#: reports): a cancelled task stops within about this long, instead of running to its end
STOP_CHECK_SECONDS = 0.1
CANCELLED = "cancelled: the run was stopped while this frame was being painted"
REFERENCE_TEXTURE = "reference_texture.png"  # the one image every frame's material names


@dataclass(frozen=True)
class FrameJob:
    """One frame to paint and where its results go.

    Attributes
    ----------
    index : int
    path : Path
        The frame's mesh file.
    obj_path, map_path : Path
        The textured frame (``.obj``) and the correspondence (``.npz``, written last).
    """

    index: int
    path: Path
    obj_path: Path
    map_path: Path

    @property
    def done(self) -> bool:
        """Both results are on disk (from this run or an earlier one)."""
        return self.map_path.is_file() and self.obj_path.is_file()


@dataclass(frozen=True)
class FrameOutcome:
    """What became of one frame.

    Attributes
    ----------
    index : int
    name : str
        The frame's file name.
    error : str or None
        One-line message naming the file, when the frame failed.
    seconds : float
        Wall time of the task (0 for a skipped frame).
    skipped : bool
        Done by an earlier run.
    seeded : bool
        Started from the previous frame's result (chain).
    """

    index: int
    name: str
    error: str | None = None
    seconds: float = 0.0
    skipped: bool = False
    seeded: bool = False


@dataclass(frozen=True)
class SequenceProgress:
    """Where a running sequence stands.

    Attributes
    ----------
    n_frames : int
        Frames of the whole sequence (those done by an earlier run included).
    outcomes : tuple of FrameOutcome
        Every frame finished so far (skipped, painted or failed), in the order they finished.
    latest : FrameOutcome or None
        The frame this report is about; None for a tick (still waiting for the next one).
    """

    n_frames: int
    outcomes: tuple[FrameOutcome, ...] = ()
    latest: FrameOutcome | None = None

    @property
    def n_done(self) -> int:
        """Frames finished, failed ones included."""
        return len(self.outcomes)

    @property
    def failed(self) -> tuple[FrameOutcome, ...]:
        """The failed frames, in frame order."""
        return tuple(sorted((o for o in self.outcomes if o.error is not None), key=lambda o: o.index))


@dataclass(frozen=True, eq=False)
class SequenceSettings:
    """Everything a task needs besides the frame and the reference oracle.

    Attributes
    ----------
    options : GMDSOptions
    reference_mask : (M_r,) bool or None
    reference_colors : (M_r, k) float or None
    largest_component : bool
    cache_dir : Path or None
    chain : bool
    """

    options: GMDSOptions
    reference_mask: BoolArray | None = None
    reference_colors: FloatArray | None = None
    largest_component: bool = False
    cache_dir: Path | None = None
    chain: bool = False


def frame_jobs(frames: Sequence[str | os.PathLike], out_dir: str | os.PathLike) -> list[FrameJob]:
    """One job per frame file, results named after the frame in ``out_dir``.

    Raises
    ------
    GMDSError
        When two frames share a stem (their results would overwrite each other), or the
        output folder is a folder of frames.
    """
    out_dir = Path(out_dir)
    jobs, seen = [], {}
    for i, frame in enumerate(frames):
        path = Path(frame)
        if path.resolve().parent == out_dir.resolve():
            raise GMDSError(f"{out_dir}: the output folder holds the frames ({path.name}); its results "
                            "would mix with them (and overwrite .obj frames): choose another folder")
        if path.stem in seen:
            raise GMDSError(f"{seen[path.stem].name} and {path.name} would both be written to "
                            f"{out_dir / path.stem}.obj: rename one")
        seen[path.stem] = path
        jobs.append(FrameJob(i, path, out_dir / f"{path.stem}.obj", out_dir / f"{path.stem}.npz"))
    return jobs


def warm_reference(reference: TriMesh, options: GMDSOptions, cache_dir: Path | None = None) -> CachedOracle:
    """The reference's oracle, read from the cache and holding its farthest-point rows.

    These rows (the samples when the reference is the source, the candidate starts when
    it is the target) are what every match asks for first; computed here once, they go
    to the workers with the oracle.
    """
    oracle = load_oracle(reference, options.geodesics, cache_dir)
    n = min(max(options.n_samples, options.target_candidates), reference.n_vertices)
    farthest_point_sampling(oracle, n, rng=np.random.default_rng(options.seed))
    save_oracle(oracle, cache_dir)
    return oracle


def chain_seeds(previous_frame: TriMesh, previous_map, frame: TriMesh, reference: TriMesh,
                masked: bool, k: int = CHAIN_PAIRS) -> tuple[IndexArray, IndexArray] | None:
    """Seed pairs for ``frame`` from the previous frame's correspondence.

    The previous frame's first ``k`` samples (well spread: farthest-point order) are carried
    to ``frame`` by position (the nearest vertex: consecutive frames are close in space)
    and to the reference through the map (the corner with the largest barycentric weight).

    Parameters
    ----------
    previous_frame : TriMesh
    previous_map : Correspondence
        Previous frame -> reference without a mask, reference -> previous frame with one.
    frame, reference : TriMesh
    masked : bool
    k : int

    Returns
    -------
    (ids, ids) or None
        In the match's direction; None when fewer than 3 distinct pairs remain.
    """
    from scipy.spatial import cKDTree

    ids = previous_map.source_vertices[:k]
    images = previous_map.target_points.subset(slice(0, k))
    tree = cKDTree(frame.vertices)
    if masked:  # reference -> frame
        positions = images.to_cartesian(previous_frame)
        source, target = ids, tree.query(positions)[1]
    else:  # frame -> reference
        source = tree.query(previous_frame.vertices[ids])[1]
        target = images.nearest_vertices(reference)
    source, first = np.unique(source, return_index=True)
    order = np.argsort(first)  # keep the farthest-point order
    source, target = source[order], np.asarray(target)[first[order]]
    if len(source) < 3:
        return None
    return source.astype(np.int64), target.astype(np.int64)


def _previous_seeds(previous: FrameJob, frame: TriMesh, reference: TriMesh, settings: SequenceSettings):
    from ..io.mesh_io import read_mesh

    if not previous.map_path.is_file():
        return None  # the previous frame failed: start on our own
    before = read_mesh(previous.path, largest_component=settings.largest_component)
    return chain_seeds(before, load_correspondence(previous.map_path), frame, reference,
                       settings.reference_mask is not None, CHAIN_PAIRS)


class FrameCancelled(Exception):
    """The run a frame belongs to was cancelled (raised between two solver reports)."""


def _stop_check(name: str | None):
    """A callable for :func:`~gmds_core.generators.drain` that raises :class:`FrameCancelled` once the
    Dask event ``name`` is set, asking the scheduler at most every :data:`STOP_CHECK_SECONDS`."""
    if name is None:
        return None
    from distributed import Event

    event, asked = Event(name), [time.monotonic()]

    def check(_report) -> None:
        now = time.monotonic()
        if now - asked[0] >= STOP_CHECK_SECONDS:
            asked[0] = now
            if event.is_set():
                raise FrameCancelled

    return check


def paint_frame_job(job: FrameJob, reference_oracle: CachedOracle, settings: SequenceSettings,
                    previous: FrameJob | None = None, after: object = None, stop: str | None = None
                    ) -> FrameOutcome:
    """Paint one frame and write its results; the task every worker runs.

    Parameters
    ----------
    job : FrameJob
    reference_oracle : CachedOracle
        Its ``mesh`` is the (painted) reference.
    settings : SequenceSettings
    previous : FrameJob, optional
        With ``settings.chain``: the frame whose result seeds this one.
    after : object
        Ignored; the previous task's outcome, so that Dask runs the chain in order.
    stop : str, optional
        Name of the Dask event that cancels the run: the frame stops at its next solver report
        after it is set, and writes nothing (:data:`CANCELLED` in ``error``).

    Returns
    -------
    FrameOutcome
        Never raises: a failure is reported in ``error``, naming the file.
    """
    from ..io.mesh_io import read_mesh
    from ..io.obj_export import write_textured_obj
    from .local import iter_paint_frame

    start = time.perf_counter()
    reference = reference_oracle.mesh
    seeded = False
    try:
        frame = read_mesh(job.path, largest_component=settings.largest_component)
        seeds = None
        if settings.chain and previous is not None:
            seeds = _previous_seeds(previous, frame, reference, settings)
            seeded = seeds is not None
        frame_oracle = load_oracle(frame, settings.options.geodesics, settings.cache_dir)
        steps = iter_paint_frame(reference, frame, settings.options, index=job.index,
                                 reference_mask=settings.reference_mask,
                                 reference_colors=settings.reference_colors,
                                 reference_oracle=reference_oracle, frame_oracle=frame_oracle, seeds=seeds)
        try:
            painted = drain(steps, _stop_check(stop))
        except FrameCancelled:
            steps.close()
            return FrameOutcome(job.index, job.path.name, CANCELLED, time.perf_counter() - start, seeded=seeded)
        if painted.colors is not None:
            write_textured_obj(painted.mesh, job.obj_path, vertex_colors=painted.colors)
        else:
            from ..io.mesh_io import write_mesh

            write_mesh(painted.mesh, job.obj_path)
        painted.correspondence.save(job.map_path)  # last: marks the frame done
        save_oracle(frame_oracle, settings.cache_dir)
    except Exception as exc:  # noqa: BLE001 - reported per frame; the others go on
        message = str(exc) or type(exc).__name__
        if job.path.name not in message:
            message = f"{job.path.name}: {message}"
        return FrameOutcome(job.index, job.path.name, message.splitlines()[0],
                            time.perf_counter() - start, seeded=seeded)
    return FrameOutcome(job.index, job.path.name, None, time.perf_counter() - start, seeded=seeded)


def _task_key(job: FrameJob) -> str:
    return f"gmds-frame-{job.index}-{uuid.uuid4().hex[:12]}"  # readable on the dashboard, unique per run


def with_texture_file(reference: TriMesh, image: FloatArray, out_dir: str | os.PathLike) -> TriMesh:
    """The reference naming one image file in the output folder, written there (atomically).

    Every textured frame's material then names this one file instead of a copy per frame.

    Parameters
    ----------
    reference : TriMesh
        With UVs.
    image : (H, W, 3) float in [0, 1]
    out_dir : path
        Created when missing.

    Returns
    -------
    TriMesh
        ``reference`` with ``texture_path`` set to ``OUT/reference_texture.png``.
    """
    from ..io.texture_images import write_texture

    if not reference.has_uv:
        raise GMDSError(f"{reference.name} has no texture coordinates for the image")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / REFERENCE_TEXTURE
    write_texture(image, path)
    return replace(reference, texture_path=str(path.resolve()))


def read_painted_frame(job: FrameJob, reference: TriMesh, settings: SequenceSettings):
    """A finished frame from its files: the frame, its saved match and the carried texture.

    Parameters
    ----------
    job : FrameJob
        Done (its ``.npz`` is on disk).
    reference : TriMesh
        The painted reference the sequence ran with.
    settings : SequenceSettings
        Its mask and colours, as in the run.

    Returns
    -------
    PaintedFrame

    Raises
    ------
    GMDSError
        When a file is missing or unreadable, or the match does not fit the meshes; the
        message names the file.
    """
    from ..io.mesh_io import read_mesh
    from .local import paint_through

    try:
        frame = read_mesh(job.path, largest_component=settings.largest_component)
        correspondence = load_correspondence(job.map_path)
        return paint_through(reference, frame, correspondence, index=job.index,
                             reference_mask=settings.reference_mask,
                             reference_colors=settings.reference_colors)
    except (GMDSError, OSError, KeyError, ValueError) as exc:
        raise GMDSError(f"{job.map_path.name}: cannot show the painted {job.path.name} ({exc})") from None


def _remove_stale_temporaries(jobs: Sequence[FrameJob]) -> None:
    """Delete what a killed run or worker left of the atomic writes of these frames (``NAME.*.tmp``)."""
    for job in jobs:
        for result in (job.obj_path, job.map_path, job.obj_path.with_suffix(".mtl")):
            for tmp in result.parent.glob(f"{result.name}.*.tmp"):
                tmp.unlink(missing_ok=True)


def _outcome(future, job: FrameJob) -> FrameOutcome:
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001 - a worker died or the task was lost: report the frame
        return FrameOutcome(job.index, job.path.name, f"{job.path.name}: worker failed ({exc})")


def iter_sequence(reference: TriMesh, jobs: Sequence[FrameJob], settings: SequenceSettings,
                  client=None, *, poll: float = POLL_SECONDS
                  ) -> Generator[SequenceProgress, None, tuple[FrameOutcome, ...]]:
    """Paint every job not done yet; a report per finished frame, and ticks while waiting.

    Parameters
    ----------
    reference : TriMesh
        The painted reference (UVs and texture path, or with ``settings.reference_colors``).
    jobs : sequence of FrameJob
        In frame order; the output folder must exist.
    settings : SequenceSettings
    client : distributed.Client, optional
        Without one the frames run here, one after the other (the serial reference run;
        no ticks, so a cancel waits for the frame being painted).
    poll : float
        Seconds between two ticks while no frame finishes.

    Yields
    ------
    SequenceProgress
        Skipped frames first, then the others in the order they finish (``latest`` set),
        and ticks (``latest`` None). Every yield is a cancel point: ``close()`` cancels the
        frames not finished; their results are not written, those written stay.

    Returns
    -------
    tuple of FrameOutcome
        Every frame's outcome, in the order they finished.
    """
    settings = replace(settings, options=replace(settings.options, dense=True))
    if not reference.has_uv and settings.reference_colors is None:
        raise GMDSError(f"{reference.name} has neither texture coordinates nor colours to carry")
    outcomes: list[FrameOutcome] = []

    def finished(outcome: FrameOutcome) -> SequenceProgress:
        outcomes.append(outcome)
        return SequenceProgress(len(jobs), tuple(outcomes), outcome)

    todo = []
    for job in jobs:
        if job.done:
            yield finished(FrameOutcome(job.index, job.path.name, skipped=True))
        else:
            todo.append(job)
    if not todo:
        return tuple(outcomes)
    _remove_stale_temporaries(todo)
    oracle = warm_reference(reference, settings.options, settings.cache_dir)
    previous_of = {job.index: jobs[job.index - 1] if job.index > 0 else None for job in todo}
    if client is None:
        for job in todo:
            yield finished(paint_frame_job(job, oracle, settings, previous_of[job.index]))
        return tuple(outcomes)
    from distributed import Event, wait

    check_workers_see(client, todo)
    shipped = client.scatter(oracle, broadcast=True, hash=False)
    stop = f"gmds-sequence-stop-{uuid.uuid4().hex}"  # set when the run ends early: running frames stop
    job_of, last = {}, None
    for job in todo:
        if settings.chain:
            last = client.submit(paint_frame_job, job, shipped, settings, previous_of[job.index], last, stop,
                                 pure=False, key=_task_key(job))
            job_of[last] = job
        else:
            job_of[client.submit(paint_frame_job, job, shipped, settings, None, None, stop, pure=False,
                                 key=_task_key(job))] = job
    pending = set(job_of)
    try:
        while pending:
            try:
                ready = wait(list(pending), timeout=poll, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                yield SequenceProgress(len(jobs), tuple(outcomes), None)
                continue
            for future in sorted(ready, key=lambda f: job_of[f].index):
                pending.discard(future)
                yield finished(_outcome(future, job_of[future]))
        _remove_stale_temporaries(todo)  # a worker killed while writing leaves its temporary file
    finally:  # pending tasks are never started, running ones stop; results and the oracle leave the cluster
        if pending:
            Event(stop, client=client).set()
        client.cancel([*job_of, shipped])
    return tuple(outcomes)


def run_sequence(reference: TriMesh, jobs: Sequence[FrameJob], settings: SequenceSettings,
                 client=None) -> Iterator[FrameOutcome]:
    """Paint every job not done yet, yielding each outcome as it finishes.

    :func:`iter_sequence` without its ticks (same parameters).

    Yields
    ------
    FrameOutcome
        Skipped frames first, then the others in the order they finish.
    """
    steps = iter_sequence(reference, jobs, settings, client)
    try:
        for progress in steps:
            if progress.latest is not None:
                yield progress.latest
    finally:
        steps.close()
