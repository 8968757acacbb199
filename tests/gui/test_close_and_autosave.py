"""Closing the viewer: the unsaved-changes prompt, autosave and recovery, closing during a run,
two quick runs."""

from __future__ import annotations

import gc
from dataclasses import replace

import numpy as np
from PySide6.QtCore import QSettings

from app.files.session import read_session
from app.model.seeds import SeedPairs

from .conftest import run_and_wait


def _edit(window) -> tuple[SeedPairs, np.ndarray]:
    """Two seed pairs and a small mask: unsaved changes."""
    seeds = SeedPairs(((5, 5), (200, 200)))
    window.document.set_seeds(seeds)
    mask = np.zeros(window.document.mesh("source").n_vertices, dtype=bool)
    mask[10:40] = True
    window.mask_brush.load(mask, "test mask")
    return seeds, mask


def _answers(window, *replies):
    """Patch the close prompt to give these answers in turn; returns the list of calls."""
    calls = []

    def ask():
        calls.append(len(calls))
        return replies[len(calls) - 1]

    window.ask_save_changes = ask
    return calls


def test_unsaved_changes_prompt_cancel_keeps_the_window_discard_closes(qtbot, window):
    window.changes.mark_saved()
    _edit(window)
    assert window.changes.unsaved()
    calls = _answers(window, "cancel", "discard")
    assert not window.close()
    assert window.isVisible() and len(calls) == 1
    assert window.close()
    assert not window.isVisible() and len(calls) == 2


def test_save_answer_writes_the_session_and_a_saved_one_closes_without_asking(qtbot, window, tmp_path):
    seeds, mask = _edit(window)
    window.session_path = tmp_path / "work.gmds"
    calls = _answers(window, "save")
    assert window.close()
    assert calls == [0]
    session = read_session(tmp_path / "work.gmds")
    assert session.seeds == seeds and np.array_equal(session.mask, mask)


def test_parameters_and_open_session_count_as_change_and_clean(qtbot, window, tmp_path, pair_files):
    window.changes.mark_saved()
    assert window.open_pair(*pair_files)
    assert not window.changes.unsaved()  # opening meshes into a saved state is no change
    window.params.set_options(replace(window.params.options(), n_samples=31))
    assert window.changes.unsaved()
    assert window.save_session(tmp_path / "a.gmds")
    assert not window.changes.unsaved()
    _edit(window)
    assert window.changes.unsaved()
    assert window.open_session(tmp_path / "a.gmds")
    assert not window.changes.unsaved()
    calls = _answers(window, "cancel")
    assert window.close() and calls == []


def test_autosave_is_written_while_unsaved_and_removed_on_close(qtbot, window):
    window.changes.mark_saved()
    window.autosave.timer.setInterval(100)
    path = window.autosave.path
    qtbot.wait(300)
    assert not path.exists()  # nothing unsaved, nothing written
    seeds, mask = _edit(window)
    qtbot.waitUntil(path.is_file, timeout=5000)
    session = read_session(path)  # an ordinary session file
    assert session.seeds == seeds and np.array_equal(session.mask, mask)
    assert not list(path.parent.glob("*.tmp"))
    assert window.close()
    assert not path.exists()


def _killed(window) -> None:
    """The viewer is "killed": it never closes normally, and its lock dies with its process."""
    window.autosave.timer.stop()
    window.autosave.lock.unlock()


def _other_window(qtbot, tmp_path, name: str):
    from app.window.main_window import MainWindow

    settings = QSettings(str(tmp_path / f"{name}.ini"), QSettings.Format.IniFormat)
    other = MainWindow(settings=settings, assets=tmp_path / "assets", autosave_dir=tmp_path / "autosave")
    qtbot.addWidget(other)
    other.ask_save_changes = lambda: "discard"
    return other


def test_a_new_window_recovers_the_autosave_of_a_killed_run(qtbot, window, tmp_path):
    window.autosave.timer.setInterval(100)
    seeds, mask = _edit(window)
    qtbot.waitUntil(window.autosave.path.is_file, timeout=5000)
    left = window.autosave.path
    _killed(window)

    other = _other_window(qtbot, tmp_path, "other")
    asked = []
    other.ask_recover = lambda path: asked.append(path) or True
    assert other.autosave.path != left  # each window its own file
    assert other.offer_recovery()
    assert asked == [left]
    assert other.document.seeds == seeds
    assert np.array_equal(other.document.mask, mask)
    assert other.changes.unsaved() and other.session_path is None  # Ctrl+S asks where to save
    assert all(kind != "session" for kind, _p in other.recent.entries())
    assert not left.exists() and other.autosave.path.is_file()  # the recovered state lives in its autosave
    other.close()

    # a declined recovery deletes the autosave; without one nothing is asked
    _edit(window)
    window.autosave.lock.tryLock(0)
    assert window.autosave.tick()
    _killed(window)
    third = _other_window(qtbot, tmp_path, "third")
    third.ask_recover = lambda path: False
    assert not third.offer_recovery()
    assert not window.autosave.path.exists()
    third.ask_recover = lambda path: (_ for _ in ()).throw(AssertionError("asked without an autosave"))
    assert not third.offer_recovery()
    third.close()


def test_two_viewers_keep_their_own_autosaves_and_both_are_offered(qtbot, window, tmp_path):
    """Two windows open at once: neither writes over the other, a living one is not offered, and
    when both were killed the next start offers each."""
    first = _other_window(qtbot, tmp_path, "first")
    second = _other_window(qtbot, tmp_path, "second")
    for viewer, seeds in ((first, SeedPairs(((1, 1),))), (second, SeedPairs(((2, 2), (3, 3))))):
        viewer.open_pair(*[window.document.path(role) for role in ("source", "target")])
        viewer.document.set_seeds(seeds)
        assert viewer.autosave.tick()
    assert first.autosave.path != second.autosave.path
    assert read_session(first.autosave.path).seeds != read_session(second.autosave.path).seeds
    third = _other_window(qtbot, tmp_path, "third")
    assert third.autosave.left() == []  # both viewers are alive: nothing to recover
    _killed(first)
    _killed(second)
    asked = []
    third.ask_recover = lambda path: asked.append(path) or len(asked) == 2  # the newest declined, the next taken
    assert third.offer_recovery()
    assert asked == [second.autosave.path, first.autosave.path]
    assert third.document.seeds == SeedPairs(((1, 1),))
    assert not first.autosave.path.exists() and not second.autosave.path.exists()
    for viewer in (first, second, third):  # their render windows freed here, on the GUI thread
        viewer.close()
    gc.collect()


def test_closing_during_a_run_ends_the_run_and_its_thread(qtbot, window):
    window.params.set_options(replace(window.params.options(), max_iterations=200))
    assert window.run()
    qtbot.waitUntil(lambda: window.document.live is not None, timeout=30000)
    thread = window.runner._thread
    assert thread is not None and thread.isRunning()
    assert window.close()
    assert thread.isFinished()
    assert not window.runner.busy and window.runner.job is None


def test_two_quick_runs_give_the_second_runs_result_only(qtbot, window):
    outcomes = []
    window.job_ended.connect(outcomes.append)
    started = []
    window.runner.started.connect(started.append)
    assert window.run()
    window.params.set_options(replace(window.params.options(), n_samples=20))
    assert run_and_wait(qtbot, window) == "finished"
    assert len(started) >= 2 and started[0] is not started[1]
    second = started[1]
    result = window.document.result
    assert result is second.correspondence and not window.document.result_partial
    assert len(result.source_vertices) == 20
    assert window.document.analysis is second.analysis
    assert outcomes == ["finished"]  # one ending for both: the first run was dropped, not reported
