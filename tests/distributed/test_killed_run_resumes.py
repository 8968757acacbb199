"""A real ``gmds sequence --workers 2`` killed with SIGKILL mid-run resumes and ends as a serial run.

The command runs in its own process group (its session), so one ``killpg`` takes the driver,
the scheduler, the nannies and the worker processes at once, as a crash or an out-of-memory
kill would. Nothing is cleaned up by the killed run: what is on disk is what atomic writes
left.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gmds_core import read_mesh
from gmds_core.cli.main import main
from gmds_core.shapes import humanoid

from .conftest import write_scene

ROOT = Path(__file__).resolve().parents[2]
POSES = (0.0, 0.45, 0.9)
ARGS = ["--samples", "16", "--levels", "2", "--iterations", "15"]
MAP_KEYS = ("source_vertices", "target_faces", "target_barycentric", "dense_target_faces",
            "dense_target_barycentric")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    root = tmp_path_factory.mktemp("killed")
    write_scene(root, POSES, 0.5)
    return root


def command(root: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "gmds_core.cli.main", "sequence", str(root / "reference.obj"),
            str(root / "frames"), "-o", str(out), "--workers", "2", *ARGS]


def environment() -> dict:
    # this checkout, not whichever one the environment's editable install points at (the workers too)
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)
    return dict(os.environ, PYTHONPATH=path)


def group_alive(pgid: int) -> list[int]:
    """Processes of the group that are still running (zombies waiting to be reaped excluded)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            alive.append(int(entry.name))
    return alive


def assert_complete(out: Path, n_vertices: int) -> list[str]:
    """Every result under its final name is whole; returns the stems of the frames done."""
    done = sorted(p.stem for p in out.glob("*.npz"))
    for stem in done:
        with np.load(out / f"{stem}.npz") as data:
            assert all(key in data.files for key in MAP_KEYS), stem
            assert data["dense_target_faces"].shape == (n_vertices,)
        assert read_mesh(out / f"{stem}.obj").n_vertices == n_vertices  # written before the .npz
    for obj in out.glob("*.obj"):
        assert read_mesh(obj).has_uv, obj.name  # an .obj without its .npz is still a whole file
    return done


def test_a_killed_run_resumes_skipping_the_done_frames_and_equals_a_serial_run(scene, tmp_path):
    n_frames, n_vertices = len(POSES), humanoid(0.0, resolution=2).n_vertices
    out = tmp_path / "dask"
    log = (tmp_path / "run.out").open("w")
    run = subprocess.Popen(command(scene, out), stdout=log, stderr=subprocess.STDOUT, env=environment(),
                           cwd=tmp_path, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(list(out.glob("*.npz"))) == 0:
            assert run.poll() is None, (tmp_path / "run.out").read_text()
            assert time.monotonic() < deadline, "no frame was done in 120 s"
            time.sleep(0.02)
    finally:
        os.killpg(run.pid, signal.SIGKILL)  # the driver and every Dask process of its group
        run.wait(30)
        log.close()
    assert run.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 10
    while group_alive(run.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not group_alive(run.pid), "Dask processes outlived the kill"

    done = assert_complete(out, n_vertices)
    assert 1 <= len(done) < n_frames, f"the kill came too late: {done}"
    kept = {stem: (out / f"{stem}.npz").stat().st_mtime_ns for stem in done}

    rerun = subprocess.run(command(scene, out), capture_output=True, text=True, env=environment(),
                           cwd=tmp_path, timeout=180)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{n_frames - len(done)} frames painted from reference.obj, {len(done)} already done" in rerun.stdout
    assert {stem: (out / f"{stem}.npz").stat().st_mtime_ns for stem in done} == kept  # not recomputed
    assert assert_complete(out, n_vertices) == [f"frame-{i}" for i in range(n_frames)]
    assert not list(out.glob("*.tmp"))  # what a kill left of a write is swept by the rerun

    serial = tmp_path / "serial"  # the plain command: one frame after the other, in this process
    assert main(["sequence", str(scene / "reference.obj"), str(scene / "frames"), "-o", str(serial),
                 *ARGS]) == 0
    for i in range(n_frames):
        a, b = read_mesh(serial / f"frame-{i}.obj"), read_mesh(out / f"frame-{i}.obj")
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
        assert np.array_equal(a.uv[a.face_uv], b.uv[b.face_uv]), f"frame-{i}"
