"""A Dask cluster as a user starts one: ``dask scheduler`` and ``dask worker`` processes on the
loopback, each in its own process group; and what the sequence tests that run on it check.

Shared by ``tests/distributed/test_separate_cluster.py`` (the command line) and
``tests/gui/test_sequence_on_a_separate_cluster.py`` (the viewer's Sequence dock).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from gmds_core import read_mesh

from .distributed.test_killed_run_resumes import environment

DASK = os.path.join(os.path.dirname(sys.executable), "dask")


def start(args: list[str], log) -> subprocess.Popen:
    """A Dask process in its own group (a worker's nanny and its worker die together)."""
    return subprocess.Popen([DASK, *args], stdout=log, stderr=subprocess.STDOUT, env=environment(),
                            start_new_session=True)


def kill_group(process: subprocess.Popen) -> None:
    """SIGKILL the process and every process of its group (a worker: its nanny too, so it is not restarted)."""
    os.killpg(process.pid, signal.SIGKILL)


@contextmanager
def dask_processes(folder: Path, n_workers: int = 2) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A scheduler and ``n_workers`` one-thread workers, all stopped (SIGKILL) when the block ends.

    Parameters
    ----------
    folder : Path
        Gets ``scheduler.json`` and ``cluster.log`` (every process's output).
    n_workers : int

    Yields
    ------
    address : str
        The scheduler's, ``tcp://127.0.0.1:PORT``.
    workers : list of subprocess.Popen
        Connected to the scheduler when the block starts.
    """
    if not os.path.exists(DASK):
        pytest.skip("no dask command beside this Python")
    file, log_path = folder / "scheduler.json", folder / "cluster.log"
    log = log_path.open("w")
    # every port on the loopback and chosen by the system (--no-dashboard still took 8787)
    processes = [start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", "127.0.0.1:0",
                        "--scheduler-file", str(file)], log)]
    try:
        wait_until(lambda: file.is_file() and file.read_text().strip(), 60, log_path.read_text)
        address = json.loads(file.read_text())["address"]
        workers = [start(["worker", "--scheduler-file", str(file), "--nthreads", "1", "--host", "127.0.0.1",
                          "--dashboard-address", "127.0.0.1:0", "--name", f"w{i}"], log) for i in range(n_workers)]
        processes += workers
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(n_workers, timeout=60)
        yield address, workers
    finally:
        for process in processes:
            if process.poll() is None:
                kill_group(process)
            process.wait(30)
        log.close()


def wait_until(condition: Callable[[], object], seconds: float, why: Callable[[], str],
               run: subprocess.Popen | None = None) -> None:
    """Poll ``condition`` every 20 ms; fail with ``why()`` after ``seconds`` or when ``run`` has exited."""
    deadline = time.monotonic() + seconds
    while not condition():
        assert run is None or run.poll() is None, why()
        assert time.monotonic() < deadline, why()
        time.sleep(0.02)


def sequence_command(root: Path, out: Path, address: str, args: list[str]) -> list[str]:
    """``gmds sequence ROOT/reference.obj ROOT/frames -o OUT --scheduler ADDRESS ARGS`` for a subprocess."""
    return [sys.executable, "-m", "gmds_core.cli.main", "sequence", str(root / "reference.obj"),
            str(root / "frames"), "-o", str(out), "--scheduler", address, *args]


def assert_same_frames(expected: Path, out: Path, names: list[str]) -> None:
    """The textured frames ``NAME.obj`` of two runs have the same vertices, faces and corner UVs."""
    for name in names:
        a, b = read_mesh(expected / f"{name}.obj"), read_mesh(out / f"{name}.obj")
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces), name
        assert np.array_equal(a.uv[a.face_uv], b.uv[b.face_uv]), name
