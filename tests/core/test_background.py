"""The background run of a core generator: its value, its errors, its cancellation, and the match that uses it."""

import threading

import numpy as np
import pytest

from gmds_core import GMDSOptions, GMDSProblem, iter_match, match
from gmds_core.background import BackgroundRun, kernels_thread_safe
from gmds_core.generators import drain
from gmds_core.solver import gmds

from ..conftest import faust_mesh, needs_data


def _count(n, started=None, ended=None):
    """Yields 0..n-1 (waiting on ``started`` first when given); returns their sum; sets ``ended`` on exit."""
    try:
        if started is not None:
            started.wait(5)
        total = 0
        for i in range(n):
            total += i
            yield i
        return total
    finally:
        if ended is not None:
            ended.set()


@pytest.mark.parametrize("threaded", [True, False])
def test_the_value_is_the_generators_and_the_wait_yields_reports(threaded):
    release = threading.Event()
    run = BackgroundRun(_count(1000, started=release if threaded else None), threaded=threaded)
    waiting = run.result("waiting")
    if threaded:
        assert next(waiting) == "waiting"  # still held: the wait is a cancel point of the caller
        release.set()
    assert drain(waiting) == sum(range(1000))
    assert drain(run.result("waiting")) == sum(range(1000))  # asked again: the same value


def test_an_error_of_the_work_is_raised_where_the_value_is_asked():
    def failing():
        yield 1
        raise ValueError("the signatures could not be computed")

    run = BackgroundRun(failing())
    with pytest.raises(ValueError, match="signatures could not"):
        drain(run.result(None))


def test_cancel_stops_the_work_at_its_next_report():
    ended = threading.Event()
    forever = (i for i in iter(int, 1))  # never ends by itself

    def endless():
        try:
            yield from forever
        finally:
            ended.set()

    run = BackgroundRun(endless())
    run.cancel()
    assert ended.is_set()
    assert not any(t.name == "gmds-background" and t.is_alive() for t in threading.enumerate())


@needs_data
def test_a_match_closed_early_leaves_no_thread_behind():
    source, target = faust_mesh("tr_reg_002"), faust_mesh("tr_reg_007")
    steps = iter_match(GMDSProblem(source, target), GMDSOptions(dense=True))
    for report in steps:
        if "in the background" in (report.message or ""):
            next(steps)  # the run starts once its report is out
            break
    else:
        pytest.fail("the signatures' map was not started in the background")
    if not kernels_thread_safe():
        pytest.skip("numba's threading layer is workqueue: the signatures' map is computed on the spot")
    assert any(t.name == "gmds-background" for t in threading.enumerate())
    steps.close()
    assert not any(t.name == "gmds-background" and t.is_alive() for t in threading.enumerate())


@needs_data
def test_the_map_is_the_same_with_the_signatures_map_computed_beside_the_levels(monkeypatch):
    source, target = faust_mesh("tr_reg_002"), faust_mesh("tr_reg_007")
    beside = match(source, target, dense=True)
    monkeypatch.setattr(gmds, "run_in_background", lambda steps: BackgroundRun(steps, threaded=False))
    before = match(source, target, dense=True)
    assert np.array_equal(beside.dense.faces, before.dense.faces)
    assert np.allclose(beside.dense.bary, before.dense.bary)
    assert np.allclose(beside.target_points.bary, before.target_points.bary)
