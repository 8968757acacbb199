"""Broken and odd mesh files opened in the real window: loaded or refused with the file named."""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import non_background_share

GRID = "".join(f"v {x} {y} 0\n" for y in range(3) for x in range(3)) + "".join(
    f"f {a} {b} {c}\n" for a, b, c in [(1, 2, 5), (1, 5, 4), (2, 3, 6), (2, 6, 5), (4, 5, 8), (4, 8, 7), (5, 6, 9), (5, 9, 8)]
)

# name -> (file name, bytes, loads?)
CASES = {
    "truncated": ("truncated.obj", GRID[: len(GRID) // 2].rsplit("\n", 3)[0].encode() + b"\nf 1 2", False),
    "binary garbage": ("garbage.ply", bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8)), False),
    "wrong OFF counts": ("counts.off", b"OFF\n9 20 0\n" + b"0 0 0\n" * 9 + b"3 0 1 2\n", False),
    "NaN": ("nan.obj", GRID.replace("v 1 1 0", "v nan 1 0").encode(), False),
    "huge coordinates": ("huge.obj", GRID.replace("v 2 2 0", "v 2e200 2 0").encode(), False),
    "index out of range": ("range.obj", (GRID + "f 1 2 99\n").encode(), False),
    "one triangle": ("one.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", True),
    "several components": ("parts.obj", (GRID + "v 5 5 0\nv 6 5 0\nv 5 6 0\nf 10 11 12\n").encode(), False),
    "duplicate vertices": ("dup.obj", (GRID.replace("f 5 9 8", "f 5 10 8") + "v 2 2 0\n").encode(), True),
    "non-manifold edge": ("fin.obj", (GRID + "v 1 1 1\nf 5 6 10\n").encode(), True),
    "micro scale": ("micro.obj", ("".join(f"v {1e-6 * x} {1e-6 * y} 0\n" for y in range(3) for x in range(3))
                                  + GRID[GRID.index("f "):]).encode(), True),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_file_loads_or_is_refused_and_the_window_keeps_working(window, tmp_path, pair_files, case):
    name, data, loads = CASES[case]
    path = tmp_path / name
    path.write_bytes(data)
    opened = window.open_mesh("source", path)
    if loads:
        assert opened, window.last_error
        assert window.document.path("source") == path.resolve()
        assert window.views["source"].colours().shape[0] == window.document.mesh("source").n_vertices
    else:
        assert not opened
        assert name in window.last_error
        assert window.document.path("source") == pair_files[0].resolve()  # the old mesh stays
        window.error_box.close()
    # the window still works: the good pair opens and shows geometry
    assert window.open_pair(*pair_files)
    assert non_background_share(window.views["source"].screenshot()) > 0.05
