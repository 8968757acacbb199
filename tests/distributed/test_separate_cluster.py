"""gmds sequence on a cluster it did not make: ``dask scheduler`` and two ``dask worker`` processes
started here on the loopback (``tests/cluster_processes.py``); one worker killed in the middle of a
run, or the command itself killed and run again."""

from __future__ import annotations

import re
import subprocess

import pytest

from gmds_core.cli.main import main
from gmds_core.shapes import humanoid

from ..cluster_processes import assert_same_frames, dask_processes, kill_group, sequence_command, wait_until
from .conftest import write_scene
from .test_killed_run_resumes import ARGS, assert_complete, environment

POSES = (0.0, 0.3, 0.6, 0.9)
NAMES = [f"frame-{i}" for i in range(len(POSES))]


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """The reference, the four frames and their serial run (``serial/``), which every cluster run must equal."""
    root = tmp_path_factory.mktemp("scene")
    write_scene(root, POSES, 0.5)
    assert main(["sequence", str(root / "reference.obj"), str(root / "frames"), "-o", str(root / "serial"),
                 *ARGS]) == 0
    return root


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The scheduler's address and the two workers, shared by the tests that kill no worker."""
    with dask_processes(tmp_path_factory.mktemp("cluster")) as running:
        yield running


@pytest.fixture
def own_cluster(tmp_path):
    """A cluster for one test, that kills one of its workers."""
    with dask_processes(tmp_path) as running:
        yield running


def test_a_separate_cluster_paints_every_frame_once_when_a_worker_is_killed(own_cluster, scene, tmp_path):
    address, workers = own_cluster
    n_vertices = humanoid(0.0, resolution=2).n_vertices
    out = tmp_path / "out"
    run = subprocess.Popen(sequence_command(scene, out, address, ARGS), stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, env=environment(), cwd=tmp_path)
    wait_until(lambda: list(out.glob("*.npz")), 120, lambda: str(run.communicate()), run)
    kill_group(workers[0])  # a worker dies mid-run: its frame goes to the other
    stdout, stderr = run.communicate(timeout=240)
    assert run.returncode == 0, stderr
    assert f"{len(POSES)} frames painted from reference.obj" in stdout
    assert assert_complete(out, n_vertices) == NAMES
    assert not list(out.glob("*.tmp"))
    assert_same_frames(scene / "serial", out, NAMES)


def test_a_rerun_after_the_command_is_killed_resumes_on_the_same_cluster(cluster, scene, tmp_path):
    """The tasks of the killed command go on on the workers (a worker thread cannot be stopped) and
    may write their frames while the rerun paints the same ones: both write atomically, the same
    numbers, so every frame ends whole and once."""
    address, _ = cluster
    n_vertices = humanoid(0.0, resolution=2).n_vertices
    out = tmp_path / "out"
    log_path = tmp_path / "killed.log"
    with log_path.open("w") as log:
        run = subprocess.Popen(sequence_command(scene, out, address, ARGS), stdout=log, stderr=subprocess.STDOUT,
                               env=environment(), cwd=tmp_path, start_new_session=True)
        try:
            wait_until(lambda: list(out.glob("*.npz")), 120, log_path.read_text, run)
        finally:
            kill_group(run)  # the client only: the cluster is not of its group
            run.wait(30)
    done = assert_complete(out, n_vertices)
    assert 1 <= len(done) < len(POSES), f"the kill came too late: {done}"
    kept = {stem: (out / f"{stem}.npz").stat().st_mtime_ns for stem in done}

    rerun = subprocess.run(sequence_command(scene, out, address, ARGS), capture_output=True, text=True,
                           env=environment(), cwd=tmp_path, timeout=240)
    assert rerun.returncode == 0, rerun.stderr
    said = re.search(r"(\d+) frames painted from reference\.obj, (\d+) already done", rerun.stdout)
    assert said, rerun.stdout
    painted, skipped = int(said[1]), int(said[2])
    # a frame the killed command's tasks finished after the kill is done for the rerun too
    assert skipped >= len(done) and painted + skipped == len(POSES), rerun.stdout
    assert {stem: (out / f"{stem}.npz").stat().st_mtime_ns for stem in done} == kept  # not painted again
    assert assert_complete(out, n_vertices) == NAMES
    assert not list(out.glob("*.tmp"))
    assert_same_frames(scene / "serial", out, NAMES)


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
