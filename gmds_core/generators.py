"""Running the project's generators (long work whose yields are progress reports) to the end."""

from __future__ import annotations

from collections.abc import Generator
from typing import TypeVar

__all__ = ["run_to_end"]

R = TypeVar("R")


def run_to_end(steps: Generator[object, None, R]) -> R:
    """Drain a generator, dropping its reports, and return its value."""
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return done.value
