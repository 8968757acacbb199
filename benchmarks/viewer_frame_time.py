"""Frame time of the viewer when a view is rotated, on large meshes (run under a display or Xvfb).

Usage::

    xvfb-run -a -s "-screen 0 1600x1000x24" .venv/bin/python benchmarks/viewer_frame_time.py

Opens the real main window on pairs of growing size (sumner horse, camel, and the camel
with every triangle split into four, written to a temporary folder), turns the source view
by 2 degrees per frame for 60 frames with the camera link on (the target view follows), and
prints the median and 90th-percentile time of one render of the turned view. Software
OpenGL under Xvfb is slower than any real GPU, so this is an upper bound.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("QT_API", "pyside6")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from memory import subdivided  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

from app.window.main_window import MainWindow  # noqa: E402
from gmds_core import read_mesh, write_mesh  # noqa: E402

SUMNER = ROOT / ".." / "shared" / "data" / "sumner"


def frame_times(window, frames: int = 60) -> np.ndarray:
    view = window.views["source"]
    times = []
    for _ in range(frames):
        view.plotter.camera.Azimuth(2.0)
        start = time.perf_counter()
        view.plotter.render()
        QApplication.processEvents()
        times.append(time.perf_counter() - start)
    return np.array(times)


def main() -> int:
    app = QApplication.instance() or QApplication([])
    window = MainWindow(assets=tempfile.mkdtemp())
    window.resize(1500, 950)
    window.show()
    with tempfile.TemporaryDirectory() as tmp:
        big = Path(tmp) / "camel-subdivided.obj"
        write_mesh(subdivided(read_mesh(SUMNER / "camel-poses/camel-reference.obj")), big)
        cases = [
            ("horse", SUMNER / "horse-poses/horse-reference.obj"),
            ("camel", SUMNER / "camel-poses/camel-reference.obj"),
            ("camel subdivided", big),
        ]
        for name, path in cases:
            if not window.open_pair(path, path):
                return 1
            QApplication.processEvents()
            frame_times(window, 5)  # first frames upload the buffers
            t = frame_times(window)
            m = window.document.mesh("source").n_vertices
            print(f"{name} ({m} vertices a view): median {1000 * np.median(t):.0f} ms, "
                  f"90th percentile {1000 * np.quantile(t, 0.9):.0f} ms a frame", flush=True)
    window.close()
    app.processEvents()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
