"""``gmds sequence ... --workers N | --scheduler ADDRESS``: the sequence on a Dask cluster.

The front end of :mod:`~gmds_core.distributed_sequence`: its options, a progress bar over
frames on stderr, and the list of failed frames at the end (exit status 1 when any failed).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import GMDSError

__all__ = ["add_dask_options", "run_dask_sequence", "wants_dask"]


def add_dask_options(p: argparse.ArgumentParser) -> None:
    """The Dask options of ``gmds sequence``."""
    g = p.add_argument_group("many frames on Dask (one task per frame; results per frame, resumable)")
    where = g.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="start a local Dask cluster of N worker processes")
    where.add_argument("--scheduler", help="use a running Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--chain", action="store_true",
                   help="seed each frame with the previous frame's result (in order, not in parallel)")
    g.add_argument("--cache", help="folder of geodesic rows kept by mesh content (reused by reruns)")


def wants_dask(args) -> bool:
    """Whether the sequence runs on Dask (``--workers`` or ``--scheduler`` given).

    Raises
    ------
    GMDSError
        For ``--chain`` or ``--cache`` without a cluster, or with ``--insert``.
    """
    dask = args.workers is not None or args.scheduler is not None
    if not dask:
        for flag, value in (("--chain", args.chain), ("--cache", args.cache)):
            if value:
                raise GMDSError(f"{flag} goes with --workers N or --scheduler ADDRESS")
    elif args.insert:
        raise GMDSError("--insert needs every painted frame in memory: run it without --workers/--scheduler")
    return dask


def run_dask_sequence(args, reference, colors, frames: list[Path], mask, out: Path) -> int:
    """Paint the frames on Dask and report; the exit status (1 when a frame failed)."""
    from tqdm import tqdm

    from .calculus_commands import _solver_options
    from .distributed_sequence import SequenceSettings, dask_client, frame_jobs, run_sequence

    jobs = frame_jobs(frames, out)
    settings = SequenceSettings(_solver_options(args), mask, colors, args.largest_component,
                                Path(args.cache) if args.cache else None, args.chain)
    failed, skipped, painted = [], 0, 0
    bar = tqdm(total=len(jobs), file=sys.stderr, unit="frame", dynamic_ncols=True, disable=None)
    try:
        with dask_client(args.workers, args.scheduler) as client:
            for outcome in run_sequence(reference, jobs, settings, client):
                if outcome.error is not None:
                    failed.append(outcome)
                elif outcome.skipped:
                    skipped += 1
                else:
                    painted += 1
                bar.set_description(outcome.name)
                bar.update(1)
    finally:
        bar.close()
    done = f"{painted} frames painted from {reference.name}"
    if skipped:
        done += f", {skipped} already done"
    print(f"{done}, written to {out}/")
    if failed:
        print(f"gmds: {len(failed)} of {len(jobs)} frames failed:", file=sys.stderr)
        for outcome in sorted(failed, key=lambda o: o.index):
            print(f"  {outcome.error}", file=sys.stderr)
        return 1
    return 0
