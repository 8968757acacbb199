"""Shared fixtures: small analytic meshes and the path of the real data."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
needs_data = pytest.mark.skipif(not DATA.is_dir(), reason="../shared/data is not beside the checkout")


def faust_mesh(name: str):
    """A faust_r scan by name (``tr_reg_002``)."""
    import warnings

    from gmds_core import read_mesh

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the faust_r files have vertices at one position
        return read_mesh(DATA / f"faust_r/meshes/{name}.off")


def faust_template(name: str, mirrored: bool = False) -> np.ndarray:
    """0-based vertex ids of a faust_r scan's template points (``.vts``; ``.sym.vts`` mirrored)."""
    return np.loadtxt(DATA / f"faust_r/corres/{name}{'.sym' if mirrored else ''}.vts", dtype=np.int64) - 1


def run_steps(steps):
    """Every report of a generator, and what it returns."""
    reports = []
    while True:
        try:
            reports.append(next(steps))
        except StopIteration as done:
            return reports, done.value


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(scope="session")
def sphere():
    from gmds_core.shapes import icosphere

    return icosphere(4)


@pytest.fixture(scope="session")
def plane():
    from gmds_core.shapes import plane_grid

    return plane_grid(40, 40, jitter=0.2, rng=np.random.default_rng(1))


@pytest.fixture(scope="session")
def cylinder():
    from gmds_core.shapes import open_cylinder

    return open_cylinder(64, 33, radius=1.0, height=3.0)


def sumner_match(kind: str, pose: int, **options):
    """The automatic match of a sumner pose: (correspondence, target oracle, repair messages)."""
    from gmds_core import GeodesicOracle, GMDSOptions, GMDSProblem, iter_match, read_mesh

    source = read_mesh(DATA / f"sumner/{kind}-poses/{kind}-reference.obj")
    target = read_mesh(DATA / f"sumner/{kind}-poses/{kind}-{pose:02d}.obj")
    oracle = GeodesicOracle(target, "fmm")
    steps = iter_match(GMDSProblem(source, target), GMDSOptions(**options), target_oracle=oracle)
    messages = []
    while True:
        try:
            report = next(steps)
        except StopIteration as done:
            return done.value, oracle, messages
        if report.stage == "repair" and report.iteration == 0:
            messages.append(report.message)
