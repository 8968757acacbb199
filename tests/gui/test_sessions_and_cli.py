"""Sessions saved and reopened, export, damaged files, and the scripted start of run_app.py."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
from PIL import Image

from gmds_core import load_correspondence
from gmds_core.io.ground_truth import read_vertex_map

from .conftest import non_background_share, run_and_wait

ROOT = Path(__file__).resolve().parents[2]


def test_session_round_trip_and_export(qtbot, window, tmp_path, pair_files):
    from PySide6.QtCore import QSettings

    from app.window.main_window import MainWindow

    doc = window.document
    mask = np.zeros(doc.mesh("source").n_vertices, dtype=bool)
    mask[doc.mesh("source").vertices[:, 1] > 1.7] = True  # top of the head
    doc.set_mask(mask)
    for s, t in ((10, 10), (900, 900), (1200, 1200)):
        doc.set_seeds(doc.seeds.added(s, t))
    assert run_and_wait(qtbot, window) == "finished", window.last_error
    window.set_colour_mode("patches")
    path = tmp_path / "work.gmds"
    assert window.save_session(path)
    assert not list(tmp_path.glob("*.tmp"))  # written through a temporary file, renamed

    # export: the core's npz and a CSV with one row per sample
    qtbot.waitUntil(lambda: doc.analysis is not None, timeout=60000)  # the views' map of every vertex
    assert window.export_correspondence(tmp_path / "out.npz")
    again = load_correspondence(tmp_path / "out.npz")
    assert np.array_equal(again.source_vertices, doc.result.source_vertices)
    assert window.export_correspondence(tmp_path / "out.csv")
    rows = (tmp_path / "out.csv").read_text().splitlines()
    assert rows[0].startswith("source_vertex,") and len(rows) == 1 + len(doc.result.source_vertices)
    # the map of every source vertex the views show goes out too: in the npz, per vertex, as a vertex map
    source, target, dense = doc.mesh("source"), doc.mesh("target"), doc.analysis.dense
    assert again.dense is not None and len(again.dense) == source.n_vertices
    np.testing.assert_array_equal(again.dense.faces, dense.faces)
    assert window.export_correspondence(tmp_path / "every.csv", "dense-csv")
    rows = (tmp_path / "every.csv").read_text().splitlines()
    assert len(rows) == 1 + source.n_vertices and rows[1].split(",")[4] == str(dense.faces[0])
    assert window.export_correspondence(tmp_path / "out.map")
    truth = read_vertex_map(tmp_path / "out.map", source, target)  # what Ground Truth from File reads
    np.testing.assert_array_equal(truth.target_vertices, dense.nearest_vertices(target))
    assert window.save_screenshot(tmp_path / "shot.png")
    assert non_background_share(np.asarray(Image.open(tmp_path / "shot.png"))[..., :3]) > 0.3

    other = MainWindow(
        settings=QSettings(str(tmp_path / "s2.ini"), QSettings.Format.IniFormat), assets=tmp_path / "assets"
    )
    qtbot.addWidget(other)
    other.show()
    with qtbot.waitSignal(other.job_ended, timeout=60000):  # the views of the loaded result are recomputed
        assert other.open_session(path)
    restored = other.document
    assert restored.path("source") == pair_files[0].resolve()
    assert restored.seeds == doc.seeds
    assert np.array_equal(restored.mask, doc.mask)
    assert other.params.options() == window.params.options()
    assert np.array_equal(restored.result.source_vertices, doc.result.source_vertices)
    assert np.allclose(restored.result.target_points.bary, doc.result.target_points.bary)
    assert len(restored.result.levels) == len(doc.result.levels)
    assert other.colours.mode == "patches" and restored.analysis is not None
    assert other.level_panel.slider.maximum() == len(doc.result.levels)
    other.close()

    # missing and damaged session files: a clear message, nothing changes
    before = doc.seeds
    assert not window.open_session(tmp_path / "nope.gmds")
    assert "no such session file" in window.last_error
    (tmp_path / "junk.gmds").write_bytes(b"not a zip at all")
    assert not window.open_session(tmp_path / "junk.gmds")
    assert "not a readable session file" in window.last_error
    truncated = tmp_path / "cut.gmds"
    truncated.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    assert not window.open_session(truncated)
    with zipfile.ZipFile(tmp_path / "nometa.gmds", "w") as z:
        z.writestr("mask.npy", b"")
    assert not window.open_session(tmp_path / "nometa.gmds")
    assert "nometa.gmds" in window.last_error
    assert doc.seeds == before


def test_scripted_start_runs_and_writes_a_screenshot(tmp_path, pair_files, qtbot):
    """``run_app.py --source --target --seeds --mask --run --screenshot --quit-when-done`` end to end."""
    mask = tmp_path / "mask.txt"
    mask.write_text("1370\n1371\n")
    shot = tmp_path / "run.png"
    env = dict(os.environ, QT_API="pyside6")
    cmd = [
        sys.executable,
        str(ROOT / "run_app.py"),
        "--source",
        str(pair_files[0]),
        "--target",
        str(pair_files[1]),
        "--seeds",
        "10,500,1200:10,500,1200",
        "--mask",
        str(mask),
        "--samples",
        "25",
        "--levels",
        "2",
        "--colour",
        "patches",
        "--run",
        "--screenshot",
        str(shot),
        "--quit-when-done",
        "--assets",
        str(tmp_path / "assets"),
        "--size",
        "1200x800",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    image = np.asarray(Image.open(shot))[..., :3]
    assert image.shape[:2] == (800, 1200) or image.shape[0] >= 800
    assert non_background_share(image) > 0.3
    assert len(np.unique(image.reshape(-1, 3) // 32, axis=0)) > 30  # patch colours on the views

    bad = subprocess.run(
        cmd[:2]
        + [
            "--source",
            str(tmp_path / "missing.obj"),
            "--target",
            str(pair_files[1]),
            "--quit-when-done",
            "--assets",
            str(tmp_path / "assets"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
        cwd=tmp_path,
    )
    assert bad.returncode == 1 and "missing.obj" in bad.stderr
