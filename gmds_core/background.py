"""A generator of the core run to its end in a thread of its own while the caller goes on.

The match computes the signatures' map, which nothing needs until the end, beside GMDS's
levels: most of the one is single-threaded matrix products, most of the other Python, so on
two cores the two overlap. The compiled kernels may then run from two threads at once, which
numba's ``workqueue`` threading layer does not allow (it aborts the process): where that is
the layer, :func:`run_in_background` runs the work on the spot instead.
"""

from __future__ import annotations

import threading
from collections.abc import Generator
from typing import Generic, TypeVar

import numba

__all__ = ["BackgroundRun", "kernels_thread_safe", "run_in_background"]

R = TypeVar("R")
Y = TypeVar("Y")

#: seconds between the reports yielded while waiting for the result (each a cancel point)
WAIT_SECONDS = 0.1


def kernels_thread_safe() -> bool:
    """Whether numba's threading layer lets two threads launch parallel kernels at once."""
    try:
        return numba.threading_layer() in ("omp", "tbb")
    except ValueError:  # no parallel kernel has run yet: the layer is not chosen
        return False


class BackgroundRun(Generic[R]):
    """A generator drained in a daemon thread; its reports are dropped.

    Parameters
    ----------
    steps : generator
        Long work of the core (yields are progress reports, the return value the result).
    threaded : bool
        False: drain it on the spot, in the caller's thread.
    """

    def __init__(self, steps: Generator[Y, None, R], threaded: bool = True) -> None:
        self._steps = steps
        self._stop = threading.Event()
        self._value: R | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="gmds-background", daemon=True)
        if threaded:
            self._thread.start()
        else:
            self._run()

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                next(self._steps)
            self._steps.close()
        except StopIteration as done:
            self._value = done.value
        except BaseException as error:  # handed to the caller by result()
            self._error = error

    def result(self, waiting: Y) -> Generator[Y, None, R]:
        """The work's value; a generator that yields ``waiting`` every :data:`WAIT_SECONDS` until then."""
        while self._thread.is_alive():
            self._thread.join(WAIT_SECONDS)
            if self._thread.is_alive():
                yield waiting
        if self._error is not None:
            raise self._error
        return self._value

    def cancel(self) -> None:
        """Stop the work at its next report and wait for the thread to end."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()


def run_in_background(steps: Generator[Y, None, R]) -> BackgroundRun[R]:
    """Start ``steps`` in a thread of its own, or drain it here where the kernels are not thread-safe."""
    return BackgroundRun(steps, threaded=kernels_thread_safe())
