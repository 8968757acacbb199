"""Running the project's generators (long work whose yields are progress reports and cancel points).

Every long computation of the core is a generator: its yields are progress reports, its return
value the result. :func:`drain` runs one to its end; :func:`relay` passes its reports on,
translated, from inside another generator (``result = yield from relay(steps, translate)``).
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import TypeVar

__all__ = ["drain", "relay"]

R = TypeVar("R")
Y = TypeVar("Y")
T = TypeVar("T")


def drain(steps: Generator[Y, None, R], on_report: Callable[[Y], object] | None = None) -> R:
    """Run a generator to its end, handing each report to ``on_report`` (or dropping it); its value."""
    while True:
        try:
            report = next(steps)
        except StopIteration as done:
            return done.value
        if on_report is not None:
            on_report(report)


def relay(steps: Generator[Y, None, R], translate: Callable[[Y], T]) -> Generator[T, None, R]:
    """Yield ``translate(report)`` for each report of ``steps``; return its value."""
    while True:
        try:
            report = next(steps)
        except StopIteration as done:
            return done.value
        yield translate(report)
