"""``gmds sequence REFERENCE FOLDER -o OUT``: paint every frame, here or on a Dask cluster.

With ``--workers N`` or ``--scheduler ADDRESS`` the frames run on Dask
(:mod:`~gmds_core.sequence.distributed`): a progress bar over frames on stderr, and the list of
failed frames at the end (exit status 1 when any failed).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..calculus.blending import insert_frames
from ..errors import GMDSError
from ..io.vertex_files import read_mask
from ..sequence.dask_cluster import TLSFiles, dask_client
from ..sequence.distributed import SequenceSettings, frame_jobs, run_sequence, with_texture_file
from ..sequence.local import frames_in_folder, iter_texture_propagation
from .calculus_io import add_texture_options, dense_map_of, paint, write_result
from .solving import add_solver_options, options_from_args, read_input

__all__ = ["add_sequence_command"]


def _cmd_sequence(args) -> int:
    from tqdm import tqdm

    dask = _wants_dask(args)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    reference, image, colors = paint(read_input(args.reference, args), args.generate, args.projection, args.texture)
    if image is not None:  # one image file for all frames
        reference, image = with_texture_file(reference, image, out), None
    frames = frames_in_folder(args.folder, exclude=[args.reference])
    mask = read_mask(args.mask_source, reference.n_vertices) if args.mask_source else None
    if dask:
        return _run_on_dask(args, reference, colors, frames, mask, out)
    steps = iter_texture_propagation(reference, frames, options_from_args(args, dense=True), reference_mask=mask,
                                     reference_colors=colors, largest_component=args.largest_component)
    painted = []
    bar = tqdm(total=len(frames), file=sys.stderr, unit="frame", dynamic_ncols=True, disable=None)
    try:
        for report in steps:
            if report.done is None:
                level = f" level {report.step.level}/{report.step.n_levels}" if report.step.level else ""
                bar.set_description(f"{report.name}{level}")
                continue
            frame = report.done
            write_result(frame.mesh, out / f"{Path(frames[frame.index]).stem}.obj", colors=frame.colors)
            painted.append(frame)
            bar.update(1)
    finally:
        steps.close()
        bar.close()
    print(f"{len(painted)} frames painted from {reference.name}, written to {out}/")
    if args.insert:
        _write_super_resolution(painted, args, out)
    return 0


def _write_super_resolution(painted, args, out: Path) -> None:
    from tqdm import tqdm

    meshes = [p.mesh for p in painted]
    maps = [dense_map_of(a, b, args) for a, b in zip(meshes[:-1], meshes[1:])]
    frames = insert_frames(meshes, maps, args.insert)
    folder = out / "super_resolution"
    folder.mkdir(exist_ok=True)
    for i, mesh in enumerate(tqdm(frames, file=sys.stderr, desc="writing", disable=None)):
        write_result(mesh, folder / f"frame-{i:04d}.obj")
    print(f"{len(frames)} frames ({args.insert} inserted between each two) written to {folder}/")


def _wants_dask(args) -> bool:
    """Whether the sequence runs on Dask (``--workers`` or ``--scheduler`` given).

    Raises
    ------
    GMDSError
        For ``--chain`` or ``--cache`` without a cluster, or with ``--insert``.
    """
    dask = args.workers is not None or args.scheduler is not None
    if args.scheduler is None:
        for flag, value in (("--tls-ca-file", args.tls_ca_file), ("--tls-cert", args.tls_cert), ("--tls-key", args.tls_key)):
            if value:
                raise GMDSError(f"{flag} goes with --scheduler tls://ADDRESS")
    if not dask:
        for flag, value in (("--chain", args.chain), ("--cache", args.cache)):
            if value:
                raise GMDSError(f"{flag} goes with --workers N or --scheduler ADDRESS")
    elif args.insert:
        raise GMDSError("--insert needs every painted frame in memory: run it without --workers/--scheduler")
    return dask


def _run_on_dask(args, reference, colors, frames: list[Path], mask, out: Path) -> int:
    """Paint the frames on Dask and report; the exit status (1 when a frame failed)."""
    from tqdm import tqdm

    jobs = frame_jobs(frames, out)
    settings = SequenceSettings(options_from_args(args, dense=True), mask, colors, args.largest_component,
                                Path(args.cache) if args.cache else None, args.chain)
    failed, skipped, painted = [], 0, 0
    bar = tqdm(total=len(jobs), file=sys.stderr, unit="frame", dynamic_ncols=True, disable=None)
    try:
        with dask_client(args.workers, args.scheduler, TLSFiles(args.tls_ca_file, args.tls_cert, args.tls_key)) as client:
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


def add_sequence_command(sub: argparse._SubParsersAction) -> None:
    """Register ``sequence`` on a subparsers object."""
    s = sub.add_parser("sequence", help="paint every frame of a folder with the texture of REFERENCE")
    s.add_argument("reference")
    s.add_argument("folder")
    s.add_argument("-o", "--output", required=True, help="output folder (one textured .obj per frame)")
    s.add_argument("--mask-source", help="reference region left out (lips): vertex ids or a .npy bool array")
    s.add_argument("--insert", type=int, default=0, help="frames to insert between each two (super-resolution)")
    add_texture_options(s)
    add_solver_options(s)
    g = s.add_argument_group("many frames on Dask (one task per frame; results per frame, resumable)")
    where = g.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="start a local Dask cluster of N worker processes")
    where.add_argument("--scheduler", help="use a running Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--tls-ca-file", help="with a tls:// scheduler: the certificate authority (PEM)")
    g.add_argument("--tls-cert", help="with a tls:// scheduler: this client's certificate (PEM)")
    g.add_argument("--tls-key", help="with a tls:// scheduler: the key of --tls-cert (PEM)")
    g.add_argument("--chain", action="store_true",
                   help="seed each frame with the previous frame's result (in order, not in parallel)")
    g.add_argument("--cache", help="folder of geodesic rows kept by mesh content (reused by reruns)")
    s.set_defaults(run=_cmd_sequence)
