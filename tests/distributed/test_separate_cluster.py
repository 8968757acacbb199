"""gmds sequence on a cluster it did not make: ``dask scheduler`` and two ``dask worker`` processes
started here on the loopback, one worker killed in the middle of the run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from gmds_core import read_mesh
from gmds_core.cli.main import main
from gmds_core.shapes import humanoid

from .conftest import write_scene
from .test_killed_run_resumes import ARGS, assert_complete, environment

POSES = (0.0, 0.3, 0.6, 0.9)
DASK = os.path.join(os.path.dirname(sys.executable), "dask")


def start(args: list[str], log) -> subprocess.Popen:
    """A Dask process in its own group (a worker's nanny and its worker die together)."""
    return subprocess.Popen([DASK, *args], stdout=log, stderr=subprocess.STDOUT, env=environment(),
                            start_new_session=True)


@pytest.fixture
def cluster(tmp_path):
    """The scheduler's address, and the two worker processes (scheduler and workers stopped after)."""
    if not os.path.exists(DASK):
        pytest.skip("no dask command beside this Python")
    file = tmp_path / "scheduler.json"
    log = (tmp_path / "cluster.log").open("w")
    # every port on the loopback and chosen by the system (--no-dashboard still took 8787)
    processes = [start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", "127.0.0.1:0",
                        "--scheduler-file", str(file)], log)]
    try:
        deadline = time.monotonic() + 60
        while not file.is_file() or not file.read_text().strip():
            assert time.monotonic() < deadline, (tmp_path / "cluster.log").read_text()
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        workers = [start(["worker", "--scheduler-file", str(file), "--nthreads", "1", "--host", "127.0.0.1",
                          "--dashboard-address", "127.0.0.1:0", "--name", f"w{i}"], log) for i in range(2)]
        processes += workers
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for process in processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(30)
        log.close()


def test_a_separate_cluster_paints_every_frame_once_when_a_worker_is_killed(cluster, tmp_path):
    address, workers = cluster
    write_scene(tmp_path, POSES, 0.5)
    n_vertices = humanoid(0.0, resolution=2).n_vertices
    out = tmp_path / "out"
    run = subprocess.Popen([sys.executable, "-m", "gmds_core.cli.main", "sequence", str(tmp_path / "reference.obj"),
                            str(tmp_path / "frames"), "-o", str(out), "--scheduler", address, *ARGS],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment(),
                           cwd=tmp_path)
    deadline = time.monotonic() + 120
    while not list(out.glob("*.npz")):
        assert run.poll() is None, run.communicate()
        assert time.monotonic() < deadline, "no frame was done in 120 s"
        time.sleep(0.02)
    os.killpg(workers[0].pid, signal.SIGKILL)  # a worker dies mid-run: its frame goes to the other
    stdout, stderr = run.communicate(timeout=240)
    assert run.returncode == 0, stderr
    assert f"{len(POSES)} frames painted from reference.obj" in stdout
    assert assert_complete(out, n_vertices) == [f"frame-{i}" for i in range(len(POSES))]
    assert not list(out.glob("*.tmp"))

    serial = tmp_path / "serial"
    assert main(["sequence", str(tmp_path / "reference.obj"), str(tmp_path / "frames"), "-o", str(serial),
                 *ARGS]) == 0
    for i in range(len(POSES)):
        a, b = read_mesh(serial / f"frame-{i}.obj"), read_mesh(out / f"frame-{i}.obj")
        assert np.array_equal(a.faces, b.faces) and np.array_equal(a.uv[a.face_uv], b.uv[b.face_uv]), f"frame-{i}"


def test_a_frame_the_workers_cannot_read_stops_the_run_before_any_task(cluster, tmp_path):
    """What a remote cluster needs (the frames and the output on a path every worker sees) is asked
    of the workers at the start: a frame gone since it was listed is named with the worker, before
    any frame is painted, not found as a missing-file error in a task."""
    from distributed import Client

    from gmds_core import GMDSError, GMDSOptions
    from gmds_core.generators import drain
    from gmds_core.sequence.distributed import SequenceSettings, frame_jobs, iter_sequence

    address, _ = cluster
    reference, frames = write_scene(tmp_path, POSES[:2], 0.5)
    out = tmp_path / "out"
    out.mkdir()
    jobs = frame_jobs(frames, out)
    frames[1].unlink()
    with Client(address, timeout="30s") as client:
        with pytest.raises(GMDSError, match=r"Dask worker tcp://127\.0\.0\.1:\d+ cannot read the frame .*frame-1\.obj"):
            drain(iter_sequence(reference, jobs, SequenceSettings(GMDSOptions(n_samples=16, levels=2)), client))
    assert not list(out.iterdir())  # frame 0 was not painted either
