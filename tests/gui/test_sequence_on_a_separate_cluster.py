"""The viewer's Sequence dock on a cluster it did not make: ``dask scheduler`` and two ``dask worker``
processes on the loopback (``tests/cluster_processes.py``), one worker killed mid-run.

Driven as a user would: the dock's scheduler and output fields and its Paint button (the folder
dialog answered by a stub, as in ``test_sequence_on_dask.py``).
"""

from __future__ import annotations

import pytest
from PySide6.QtCore import Qt

from gmds_core.generators import drain
from gmds_core.sequence.distributed import frame_jobs, iter_sequence, with_texture_file
from gmds_core.shapes import humanoid

from ..cluster_processes import assert_same_frames, dask_processes, kill_group
from ..distributed.test_killed_run_resumes import assert_complete
from .test_sequence_on_dask import POSES, frames_dir, panel  # noqa: F401 - fixtures

NAMES = [f"frame-{i}" for i in range(len(POSES))]


@pytest.fixture
def own_cluster(tmp_path):
    """The scheduler's address and its two workers, for this test alone (it kills one)."""
    with dask_processes(tmp_path) as running:
        yield running


def test_the_dock_paints_on_a_separate_cluster_every_frame_once_when_a_worker_is_killed(
    qtbot, window, panel, own_cluster, tmp_path  # noqa: F811 - the imported fixture
):
    address, workers = own_cluster
    w, form = window, panel.run_form
    out = tmp_path / "painted"
    form.set_output(out)
    qtbot.keyClicks(form.scheduler, address)
    assert not form.workers.isEnabled()  # the scheduler's workers, no local cluster
    with qtbot.waitSignal(w.job_ended, timeout=180000) as ended:
        with qtbot.waitSignal(w.runner.started, timeout=5000) as started:
            qtbot.mouseClick(form.paint_button, Qt.MouseButton.LeftButton)
        qtbot.waitUntil(lambda: bool(list(out.glob("*.npz"))), timeout=120000)
        assert w.runner.busy, "every frame was done before the kill"
        kill_group(workers[0])  # the scheduler gives its frame to the other worker
    qtbot.waitUntil(lambda: not w.runner.busy, timeout=30000)
    job = started.args[0]
    assert ended.args == ["finished"] and job.run.scheduler == address
    assert assert_complete(out, humanoid(0.0, resolution=2).n_vertices) == NAMES
    assert not list(out.glob("*.tmp"))
    outcomes = job.progress.outcomes
    assert sorted(o.index for o in outcomes) == [0, 1, 2]  # each frame reported once
    assert all(o.error is None and not o.skipped for o in outcomes), outcomes

    # what the dock shows at the end: every frame done, no failure, no error box, the frames play
    assert (form.bar.value(), form.bar.maximum()) == (3, 3)
    assert form.bar_text == "3/3 frames · finished" and form.failures.text() == ""
    assert w.last_error is None and w.error_box is None
    assert form.paint_button.isEnabled() and not form.cancel_button.isEnabled()
    assert f"on the Dask cluster at {address}" in w.progress.log_text()
    assert [f.index for f in panel.frames] == [0, 1, 2]

    serial = tmp_path / "serial"  # the same reference, frames and settings, one after the other here
    reference = with_texture_file(job.reference.mesh, job.reference.image, serial)
    drain(iter_sequence(reference, frame_jobs(job.frames, serial), job.settings))
    assert_same_frames(serial, out, NAMES)
