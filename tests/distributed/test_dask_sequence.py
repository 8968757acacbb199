"""gmds sequence on a real local Dask cluster: same results as a serial run, resume, bad frames.

One cluster of 2 worker processes on 127.0.0.1 serves the whole module; it is closed in the
fixture, so no shutdown warning escapes (pytest turns warnings into errors).
"""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GMDSOptions
from gmds_core.cli.main import main
from gmds_core.geodesics.cache import cache_path, load_oracle
from gmds_core.sequence.distributed import SequenceSettings, frame_jobs, run_sequence

from .conftest import write_scene

SMALL = GMDSOptions(n_samples=30, levels=3)
SMALL_ARGS = ["--samples", "30", "--levels", "3"]
POSES = (0.0, 0.3)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    root = tmp_path_factory.mktemp("sequence")
    reference, frames = write_scene(root, POSES, 0.15)
    return root, reference, frames


def _run(reference, frames, out, client, **settings):
    out.mkdir(exist_ok=True)
    jobs = frame_jobs(frames, out)
    return jobs, sorted(run_sequence(reference, jobs, SequenceSettings(SMALL, **settings), client),
                        key=lambda o: o.index)


@pytest.fixture(scope="module")
def runs(scene, client):
    root, reference, frames = scene
    serial = _run(reference, frames, root / "serial", None)
    dask = _run(reference, frames, root / "dask", client, cache_dir=root / "cache")
    return serial, dask


def test_dask_results_equal_the_serial_run(runs):
    (serial_jobs, serial), (dask_jobs, dask) = runs
    assert [o.error for o in serial + dask] == [None] * 4
    for a, b in zip(serial_jobs, dask_jobs):
        with np.load(a.map_path) as x, np.load(b.map_path) as y:
            assert sorted(x.files) == sorted(y.files)
            for key in ("source_vertices", "target_faces", "target_barycentric",
                        "dense_target_faces", "dense_target_barycentric"):
                assert np.array_equal(x[key], y[key]), key
        assert a.obj_path.read_bytes() == b.obj_path.read_bytes()


def test_geodesic_rows_are_cached_by_content(runs, scene):
    root, reference, frames = scene
    from gmds_core.io.mesh_io import read_mesh

    frame = read_mesh(frames[0])
    assert cache_path(frame, "fmm", root / "cache").is_file()
    oracle = load_oracle(frame, "fmm", root / "cache")
    assert oracle.store.shape[0] >= SMALL.n_samples and oracle.rows_computed == 0
    assert np.allclose(oracle.rows(oracle.vertex_ids()[:3]), load_oracle(frame, "fmm", None).rows(
        oracle.vertex_ids()[:3]), atol=1e-6)


def test_a_rerun_recomputes_only_the_missing_frame(runs, scene, client):
    root, reference, frames = scene
    _, (jobs, _) = runs
    kept = jobs[0].map_path.stat().st_mtime_ns
    jobs[1].map_path.unlink()  # as if the run had been killed before this frame finished
    _, outcomes = _run(reference, frames, root / "dask", client, cache_dir=root / "cache")
    assert [(o.skipped, o.error) for o in outcomes] == [(True, None), (False, None)]
    assert jobs[1].done and jobs[0].map_path.stat().st_mtime_ns == kept


def test_a_bad_frame_is_reported_by_name_and_the_others_finish(scene, client, tmp_path, capsys):
    root, _, frames = scene
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "good.obj").write_bytes(frames[0].read_bytes())
    (folder / "broken.obj").write_text("this is not a mesh\n")
    out = tmp_path / "out"
    code = main(["sequence", str(root / "reference.obj"), str(folder), "-o", str(out),
                 "--scheduler", client.scheduler.address, "--cache", str(root / "cache"), *SMALL_ARGS])
    err = capsys.readouterr().err
    assert code == 1
    assert "1 of 2 frames failed" in err and "broken.obj" in err
    assert (out / "good.npz").is_file() and (out / "good.obj").is_file()
    assert not (out / "broken.npz").exists()


def test_chain_seeds_each_frame_with_the_previous_result(scene, client, tmp_path):
    _, reference, frames = scene
    _, outcomes = _run(reference, frames, tmp_path / "chain", client, chain=True)
    assert [(o.error, o.seeded) for o in outcomes] == [(None, False), (None, True)]


@pytest.mark.parametrize(("extra", "message"), [
    (["--chain"], "--chain goes with --workers"),
    (["--workers", "0"], "--workers 0: give at least 1 worker"),
    (["--workers", "1", "--insert", "1"], "--insert needs every painted frame"),
])
def test_bad_options_give_one_line_errors(scene, tmp_path, capsys, extra, message):
    root, _, _ = scene
    code = main(["sequence", str(root / "reference.obj"), str(root / "frames"), "-o", str(tmp_path / "o"),
                 *extra])
    assert code == 2
    assert f"gmds: error: {message}" in capsys.readouterr().err


def test_iter_sequence_ticks_while_waiting_and_close_cancels_its_tasks(scene, client, tmp_path):
    import time

    from gmds_core.sequence.distributed import iter_sequence

    _, reference, frames = scene
    out = tmp_path / "closed"
    out.mkdir()
    steps = iter_sequence(reference, frame_jobs(frames, out), SequenceSettings(SMALL, chain=True), client,
                          poll=0.05)
    reports = []
    for progress in steps:
        reports.append(progress)
        if progress.latest is not None:
            break
    assert reports[0].latest is None and reports[0].n_frames == 2  # ticks came while frame 0 ran
    assert (reports[-1].latest.name, reports[-1].n_done) == ("frame-0.obj", 1)
    steps.close()  # the cancel point: frame 1's task, frame 0's result and the shipped oracle go
    deadline = time.monotonic() + 10
    while client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)) and (
            time.monotonic() < deadline):
        time.sleep(0.05)
    assert client.run_on_scheduler(lambda dask_scheduler: sorted(dask_scheduler.tasks)) == []


def test_a_done_frame_reads_back_as_it_was_painted_with_a_mask_and_colours(tmp_path):
    from gmds_core import GMDSError, TriMesh, projection_uv, propagate_texture, read_mesh, write_mesh
    from gmds_core.sequence.distributed import read_painted_frame
    from gmds_core.shapes import humanoid

    mesh = humanoid(0.0, resolution=1)
    uv, face_uv = projection_uv(mesh, "cylindrical")
    reference = TriMesh(mesh.vertices, mesh.faces, uv, face_uv, None, "reference")
    mask = reference.vertices[:, 1] > 1.6  # the head left out: the reference is the source
    colours = (reference.vertices - reference.vertices.min(0)) / np.ptp(reference.vertices, axis=0)
    frame_path = tmp_path / "pose.obj"
    write_mesh(humanoid(0.6, resolution=1), frame_path)
    options = GMDSOptions(n_samples=30, levels=2, hypotheses=2)
    settings = SequenceSettings(options, mask, colours)
    out = tmp_path / "out"
    out.mkdir()
    jobs = frame_jobs([frame_path], out)
    assert [o.error for o in run_sequence(reference, jobs, settings)] == [None]

    back = read_painted_frame(jobs[0], reference, settings)
    (direct,) = propagate_texture(reference, [frame_path], options, reference_mask=mask,
                                  reference_colors=colours)
    assert np.allclose(back.colors, direct.colors) and np.allclose(back.mesh.uv, direct.mesh.uv)
    written = read_mesh(jobs[0].obj_path)
    assert np.allclose(written.uv[written.face_uv], back.mesh.uv[back.mesh.face_uv], atol=1e-6)

    jobs[0].map_path.write_bytes(b"not an npz")
    with pytest.raises(GMDSError, match="pose.npz: cannot show the painted pose.obj"):
        read_painted_frame(jobs[0], reference, settings)


def test_an_output_folder_holding_the_frames_is_refused(scene):
    from gmds_core import GMDSError

    _, _, frames = scene
    with pytest.raises(GMDSError, match="the output folder holds the frames"):
        frame_jobs(frames, frames[0].parent)


def test_a_cancelled_run_stops_its_running_frames(scene, client, tmp_path):
    """Closing the run sets its stop event: the frames being painted return at their next solver
    report (before, a running task went on until its end, about 4 s, since a worker thread cannot
    be killed), and write nothing. Reports come every 0.1 s or less in the iterations; the first
    stages of a frame have longer gaps (the eigenpairs 0.4 s alone, 0.9 s in a worker's first
    frame, about 2 s with two workers on two loaded cores), where a cancel waits for the stage."""
    import time

    from gmds_core.sequence.distributed import CANCELLED, iter_sequence

    def executing() -> int:
        return sum(client.run(lambda dask_worker: dask_worker.state.executing_count).values())

    _, reference, frames = scene
    out = tmp_path / "stopped"
    out.mkdir()
    slow = SequenceSettings(GMDSOptions(max_iterations=400, tolerance=1e-12))  # far longer than the wait below
    steps = iter_sequence(reference, frame_jobs(frames, out), slow, client, poll=0.05)
    started = None
    for progress in steps:
        assert progress.latest is None, "a frame finished before the run was cancelled"
        if started is None and executing() == len(frames):
            started = time.monotonic()
        if started is not None and time.monotonic() - started > 6.0:  # both in their iterations
            break
    closed = time.monotonic()
    steps.close()
    while executing() and time.monotonic() - closed < 10:
        time.sleep(0.02)
    stopped_after = time.monotonic() - closed
    assert executing() == 0
    # each frame had about 10 s left; how soon they stop (0.07-0.51 s measured) is a figure of
    # docs/benchmarks.md, not of a timed test on a shared machine
    assert stopped_after < 5.0, f"the running frames stopped {stopped_after:.2f} s after the cancel"
    assert not list(out.glob("*.npz")) and not list(out.glob("*.obj"))
    assert CANCELLED.startswith("cancelled")
