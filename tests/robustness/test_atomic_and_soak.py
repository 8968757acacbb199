"""Failing writes keep the old file; many matches, cancels and round trips keep memory and files flat."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from gmds_core import GMDSOptions, GMDSProblem, iter_match, load_correspondence, match
from gmds_core.atomic import replace_file
from gmds_core.errors import GMDSError
from gmds_core.io.mesh_io import write_mesh
from gmds_core.io.texture_images import write_texture

from .conftest import TINY


def _fail(*args, **kwargs):
    raise OSError(28, "No space left on device")


@pytest.mark.parametrize("writer", ["correspondence", "mesh", "texture", "bytes"])
def test_a_failing_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch, figures, writer):
    source, target = figures
    corr = match(source, target, **{**TINY, "levels": 1, "max_iterations": 2}) if writer == "correspondence" else None
    path = tmp_path / {"correspondence": "r.npz", "mesh": "m.ply", "texture": "t.png", "bytes": "b.bin"}[writer]
    path.write_bytes(b"the old contents")
    if writer == "correspondence":
        monkeypatch.setattr(np, "savez_compressed", _fail)
        call = lambda: corr.save(path)  # noqa: E731
    elif writer == "mesh":
        monkeypatch.setattr("gmds_core.io.mesh_write._ply_bytes", lambda mesh: _fail())
        call = lambda: write_mesh(source, path)  # noqa: E731
    elif writer == "texture":
        monkeypatch.setattr(os, "fsync", _fail)
        call = lambda: write_texture(np.zeros((4, 4, 3)), path)  # noqa: E731
    else:
        monkeypatch.setattr(os, "replace", _fail)
        call = lambda: replace_file(path, b"new")  # noqa: E731
    with pytest.raises(OSError):
        call()
    assert path.read_bytes() == b"the old contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def _rss_pages() -> int:
    return int(Path("/proc/self/statm").read_text().split()[1])


def _open_files() -> int:
    return len(os.listdir("/proc/self/fd"))


@pytest.mark.slow
def test_soak_matches_cancels_and_round_trips_stay_flat(tmp_path, figures):
    source, target = figures
    options = GMDSOptions(n_samples=12, levels=2, max_iterations=8, hypotheses=1, probe_levels=1)
    problem = GMDSProblem(source, target)

    def one_round(i):
        corr = match(source, target, options)
        steps = iter_match(problem, options)
        for report, _ in zip(steps, range(4 + i % 5)):
            pass
        steps.close()  # cancel mid-run
        path = tmp_path / "soak.npz"
        corr.save(path)
        back = load_correspondence(path)
        assert np.array_equal(back.source_vertices, corr.source_vertices)
        with pytest.raises(GMDSError):
            load_correspondence(tmp_path / "missing.npz")

    for i in range(2):  # warm up caches, numba and the allocator
        one_round(i)
    rss, files = _rss_pages(), _open_files()
    for i in range(10):
        one_round(i)
    page_mib = os.sysconf("SC_PAGE_SIZE") / 1024**2
    assert (_rss_pages() - rss) * page_mib < 40, "resident memory grew"
    assert _open_files() <= files  # no leak; an earlier test's descriptor may close meanwhile (24 -> 22 once)
    assert [p.name for p in tmp_path.iterdir()] == ["soak.npz"]
