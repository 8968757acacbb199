"""The viewer paints a sequence on a real 2-worker local Dask cluster: progress, playback, cancel, resume.

The window is driven as a user would: the sequence panel's workers, chain and output fields,
its Paint button (the folder dialog answered by a stub) and its Cancel button.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import replace

import numpy as np
import pytest
from PySide6.QtCore import Qt, QTimer

from gmds_core import read_mesh, write_mesh
from gmds_core.shapes import humanoid

from .conftest import non_background_share
from .test_calculus_viewer import checker_shares

POSES = (0.25, 0.5, 0.75)


@pytest.fixture(scope="module")
def frames_dir(tmp_path_factory):
    """Three poses of the small humanoid (1,378 vertices, the source's vertex order)."""
    folder = tmp_path_factory.mktemp("walk") / "frames"
    folder.mkdir()
    for i, pose in enumerate(POSES):
        write_mesh(humanoid(pose, resolution=2), folder / f"frame-{i}.obj")
    return folder


@pytest.fixture
def panel(window, frames_dir, monkeypatch):
    """The sequence panel, checkerboard texture, fast options, the folder dialog answering ``frames_dir``."""
    w = window
    w.params.set_options(replace(w.params.options(), n_samples=20, levels=2, max_iterations=10))
    w.calculus.texture.set_kind("checker")
    monkeypatch.setattr(
        "app.window.file_dialogs.QFileDialog.getExistingDirectory", lambda *args, **kwargs: str(frames_dir)
    )
    w.calculus.raise_panel(w.calculus.sequence)
    form = w.calculus.sequence.run_form
    form.workers.setValue(2)
    assert form.workers.maximum() >= 2  # 1..cores
    return w.calculus.sequence


def paint_and_wait(qtbot, window, panel, timeout=90000):
    """Click Paint; returns (the outcome, the job) once the run has ended."""
    with qtbot.waitSignal(window.job_ended, timeout=timeout) as ended:
        with qtbot.waitSignal(window.runner.started, timeout=5000) as started:
            qtbot.mouseClick(panel.run_form.paint_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=timeout)
    return ended.args[0], started.args[0]


def test_a_sequence_runs_on_two_workers_shows_its_progress_and_plays_textured(
    qtbot, window, panel, frames_dir, tmp_path, monkeypatch
):
    w, form = window, panel.run_form
    folder = tmp_path / "frames"  # the three poses and a broken file
    shutil.copytree(frames_dir, folder)
    (folder / "frame-3.obj").write_text("v 0 0 0\nf 1 2 3\n")
    monkeypatch.setattr(
        "app.window.file_dialogs.QFileDialog.getExistingDirectory", lambda *args, **kwargs: str(folder)
    )
    outcome, job = paint_and_wait(qtbot, w, panel)
    assert outcome == "finished"
    assert job.run.workers == 2 and job.run.scheduler is None and not job.run.chain
    out = tmp_path / "frames-painted"  # the default: a folder beside the frames
    assert job.out_dir == out
    assert (form.bar.value(), form.bar.maximum()) == (4, 4)
    assert form.bar_text == "4/4 frames · 1 failed · finished"
    assert form.failures.text().startswith("failed: ") and "frame-3.obj: line 2" in form.failures.text()
    log = w.progress.log_text()
    assert "1 failed: frame-3.obj" in log
    assert "local Dask cluster of 2 workers" in log
    assert all(f"{k}/4 done: " in log for k in (1, 2, 3, 4)) and "done: failed: " in log
    assert all(f"frame-{i}.obj painted in" in log for i in range(3))
    assert sorted(p.name for p in out.glob("*.npz")) == ["frame-0.npz", "frame-1.npz", "frame-2.npz"]
    assert (out / "reference_texture.png").is_file() and not list(out.glob("*.tmp"))

    # the playback holds the three frames, read back from the written results
    assert len(panel.frames) == 3 and panel.slider.maximum() == 2
    for i, frame in enumerate(panel.frames):
        on_disk = read_mesh(out / f"frame-{i}.obj")
        assert np.allclose(frame.mesh.vertices, read_mesh(folder / f"frame-{i}.obj").vertices)
        assert np.allclose(on_disk.uv[on_disk.face_uv], frame.mesh.uv[frame.mesh.face_uv], atol=1e-6)
    shot = panel.view.screenshot()
    drawn = non_background_share(shot)
    pale, blue = checker_shares(shot)
    assert drawn > 0.03 and pale > 0.1 * drawn and blue > 0.1 * drawn, (drawn, pale, blue)

    # it plays frame by frame: the view moves through the poses
    w.actions["sequence_play"].trigger()
    assert panel.playing
    qtbot.waitUntil(lambda: panel.slider.value() == 2, timeout=5000)
    w.actions["sequence_play"].trigger()
    shown = panel.slider.value()
    assert np.allclose(panel.view.positions(), panel.frames[shown].mesh.vertices)
    assert np.abs(panel.frames[2].mesh.vertices - panel.frames[0].mesh.vertices).max() > 0.05


def test_cancel_mid_run_keeps_the_done_frames_and_a_rerun_paints_only_the_missing(
    qtbot, window, panel, frames_dir, tmp_path, monkeypatch
):
    w, form = window, panel.run_form
    # four frames in a chain: at a cancel after the first, the frame being painted may still
    # finish (its worker gets a few seconds to stop) but the last one is never started
    folder = tmp_path / "frames"
    shutil.copytree(frames_dir, folder)
    write_mesh(humanoid(1.0, resolution=2), folder / "frame-3.obj")
    monkeypatch.setattr(
        "app.window.file_dialogs.QFileDialog.getExistingDirectory", lambda *args, **kwargs: str(folder)
    )
    out = tmp_path / "painted"
    form.set_output(out)
    form.chain.setChecked(True)  # frames one after the other: the cancel lands between two
    with qtbot.waitSignal(w.job_ended, timeout=90000) as ended:
        qtbot.mouseClick(form.paint_button, Qt.MouseButton.LeftButton)
        assert w.runner.busy and form.cancel_button.isEnabled()
        qtbot.waitUntil(lambda: form.bar.value() >= 1, timeout=60000)  # the first frame is done
        start = time.perf_counter()
        qtbot.mouseClick(form.cancel_button, Qt.MouseButton.LeftButton)
        assert time.perf_counter() - start < 0.5  # the click returns at once
        seen = []  # the event loop runs while the worker thread stops the cluster
        timer = QTimer()
        timer.timeout.connect(lambda: seen.append(w.runner.busy))
        timer.start(20)
    timer.stop()
    assert ended.args == ["cancelled"]
    assert True in seen, "no event was processed while the job was stopping"
    done = sorted(p.name for p in out.glob("*.npz"))
    assert 1 <= len(done) < 4, done
    kept = {name: (out / name).stat().st_mtime_ns for name in done}
    assert len(panel.frames) == len(done)  # what was finished plays
    assert "cancelled" in form.bar_text and form.paint_button.isEnabled()
    panel.step(+1)  # the window is still usable

    with qtbot.waitSignal(w.runner.finished, timeout=90000) as finished:
        qtbot.mouseClick(form.paint_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not w.runner.busy, timeout=30000)
    job = finished.args[0]
    skipped = sorted(f"{o.name[:-4]}.npz" for o in job.progress.outcomes if o.skipped)
    painted = [o for o in job.progress.outcomes if not o.skipped]
    assert skipped == done and len(painted) == 4 - len(done)
    assert all(o.error is None for o in painted)
    assert {name: (out / name).stat().st_mtime_ns for name in done} == kept  # not recomputed
    assert form.bar_text == "4/4 frames · finished"
    assert [f.index for f in panel.frames] == [0, 1, 2, 3]
    assert not list(out.glob("*.tmp"))


def test_an_output_folder_holding_the_frames_is_refused(qtbot, window, panel, frames_dir):
    panel.run_form.set_output(frames_dir)
    qtbot.mouseClick(panel.run_form.paint_button, Qt.MouseButton.LeftButton)
    assert not window.runner.busy
    assert window.error_box is not None and window.error_box.isVisible()
    assert "holds the frames" in window.last_error and "frames" in window.error_box.text()
