"""Running the solver in the background: live progress, levels, correspondence views, cancel, failures."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from PySide6.QtCore import QPoint

from app.panels.progress_panel import progress_fraction
from app.views.level_view import RESULT_MARKER_SCALE
from app.views.line_plot import _tick
from app.views.palette import INITIAL_RGB, RESULT_RGB, SAMPLE_RGB
from gmds_core import GMDSOptions
from gmds_core.solver.gmds import SEED_SLACK

from .conftest import colour_share, frontal_vertex, non_background_share, run_and_wait


def test_run_shows_levels_patches_dense_distortion_and_error(qtbot, window):
    doc = window.document
    seen = []
    window.runner.progress.connect(lambda reports: seen.extend(reports))
    assert run_and_wait(qtbot, window) == "finished"
    corr, analysis = doc.result, doc.analysis
    assert corr is not None and analysis is not None
    assert len(corr.source_vertices) == 30 and len(corr.levels) == 3
    # progress came as reports with moving points; the plot holds the stress history
    assert any(r.points is not None for r in seen)
    assert window.progress.bar.value() == 1000
    x, y = window.progress.plot.data
    assert len(x) > 5 and np.all(y > 0)
    # the automatic start says which hypothesis it probes, and the bar never goes back through them
    probed = [r for r in seen if r.n_hypotheses]
    assert {r.hypothesis for r in probed} == set(range(1, probed[0].n_hypotheses + 1))
    options = doc.options
    shares = [progress_fraction(r, options.max_iterations, options.probe_levels) for r in seen
              if r.stage in ("initialization", "optimize") and r.level]
    assert np.all(np.diff(shares) >= 0) and 0 < shares[-1] <= 1
    labels = [label for _, label in window.progress.plot.markers]
    assert labels[:2] == ["h1", "h2"]

    # level slider: three styles, point count and stress of each level
    panel = window.level_panel
    assert panel.slider.maximum() == 3 and panel.level() == 3
    # after a run the markers are quieter: the starts (which hide the crosses) off, smaller markers
    assert not panel.kind_boxes["initial"].isChecked() and panel.size_slider.value() == RESULT_MARKER_SCALE
    assert not window.views["target"].has_overlay("initial") and window.views["target"].has_overlay("result")
    panel.kind_boxes["initial"].setChecked(True)  # the user's choice, kept from here on
    for level in (1, 2, 3):
        panel.set_level(level)
        record = corr.levels[level - 1]
        assert f"{len(record.source_vertices)} points" in panel.label.text()
        assert f"stress {record.stress:.4g}" in panel.label.text()
        assert len(window.views["source"].overlay_positions("samples")) == len(record.source_vertices)
        assert len(window.views["target"].overlay_positions("initial")) == len(record.source_vertices)
        assert len(window.views["target"].overlay_positions("result")) == len(record.source_vertices)
    window.actions["prev_level"].trigger()
    assert panel.level() == 2
    src_img, tgt_img = (window.views[r].screenshot() for r in ("source", "target"))
    assert colour_share(src_img, SAMPLE_RGB, tolerance=60) > 0.0005  # white samples on the source
    assert colour_share(tgt_img, INITIAL_RGB, tolerance=150) > 0.0005  # green starts on the target
    assert colour_share(tgt_img, RESULT_RGB, tolerance=60) > 0.0002  # blue crosses on the target
    window.actions["show_levels"].trigger()
    assert not window.views["target"].has_overlay("result")
    window.actions["show_levels"].trigger()
    panel.kind_boxes["result"].setChecked(False)  # one kind off, the others stay
    assert not window.views["target"].has_overlay("result") and window.views["target"].has_overlay("initial")
    panel.kind_boxes["result"].setChecked(True)

    # patches: one colour per point on both surfaces
    window.set_colour_mode("patches")
    n = len(corr.source_vertices)
    for role, labels in (("source", analysis.source_labels), ("target", analysis.target_labels)):
        colours = window.views[role].colours()
        assert len(np.unique(colours, axis=0)) >= n - 2, role
        assert np.unique(labels).size >= n - 2
        image = window.views[role].screenshot()
        assert non_background_share(image) > 0.05
        assert len(np.unique(image.reshape(-1, 3) // 32, axis=0)) > 20  # many patch colours drawn
    # a sample's patch has the same colour on both surfaces
    k = 5
    src_colour = window.views["source"].colours()[corr.source_vertices[k]]
    tgt_vertex = corr.target_points.nearest_vertices(doc.mesh("target"))[k]
    assert np.array_equal(window.views["target"].colours()[tgt_vertex], src_colour)

    # dense view: target coordinate colours carried to the source; identity pair -> nearly equal
    window.set_colour_mode("dense")
    src, tgt = window.views["source"].colours().astype(int), window.views["target"].colours().astype(int)
    assert np.median(np.abs(src - tgt).sum(axis=1)) < 60

    window.set_colour_mode("distortion")
    assert "distortion" in window.views["target"].plotter.actors["legend"].GetText(0)
    assert np.isfinite(analysis.distortion).all()
    # a colour bar with a fixed range (results compare by colour), light for small values, settable
    assert window.views["target"].colour_bar_range() == (0.0, 0.1) and window.range_box.isEnabled()
    best, worst = (corr.source_vertices[int(f(analysis.distortion))] for f in (np.argmin, np.argmax))
    colours = window.views["source"].colours().astype(int)
    assert colours[best].sum() > colours[worst].sum()  # the least distorted patch is the lightest
    window.range_box.setValue(0.5 * float(analysis.distortion.max()))
    assert window.views["target"].colour_bar_range()[1] == pytest.approx(window.range_box.value())
    assert tuple(window.views["source"].colours()[worst]) == (128, 0, 38)  # past the top: the darkest red

    # error against the (identity) ground truth: colour map, summary and curve
    assert str(doc.truth_spec) == "identity" and analysis.errors is not None
    window.set_colour_mode("error")
    assert window.views["target"].colour_bar_range() == (0.0, 0.1)  # the error's own range
    assert "mean geodesic error" in window.accuracy.summary.text()
    t, share = window.accuracy.plot.data
    assert t[0] == 0 and np.all(np.diff(share) >= 0) and share[-1] > 0.5

    # hovering a source vertex marks its image on the target
    view = window.views["source"]
    vertex = frontal_vertex(window, "source", doc.mesh("source").vertices.mean(axis=0) + [0, 0.3, 0])
    target_xyz = doc.mesh("source").vertices[vertex]

    where = view.display_position(target_xyz)
    nudges = itertools.count()

    def marks_the_vertex():  # an earlier mouse position may still be marked: wait for this one
        if (window.views["target"].has_overlay("hover") and
                np.linalg.norm(window.views["source"].overlay_positions("hover")[0] - target_xyz) < 0.05):
            return True
        # a move can reach the view while it still draws the last colour mode and pick nothing;
        # the pointer then rests and no further event comes: move it again by a pixel
        qtbot.mouseMove(view.plotter.interactor, where + QPoint(next(nudges) % 2, 0))
        return False

    qtbot.mouseMove(view.plotter.interactor, where)
    qtbot.waitUntil(marks_the_vertex, timeout=5000)
    here = window.views["source"].overlay_positions("hover")[0]
    hovered = int(np.argmin(np.linalg.norm(doc.mesh("source").vertices - here, axis=1)))
    assert np.linalg.norm(here - doc.mesh("source").vertices[vertex]) < 0.05  # the vertex under the mouse
    image = window.colours.image_of("source", hovered)
    assert np.allclose(window.views["target"].overlay_positions("hover")[0], image)
    assert np.linalg.norm(image - doc.mesh("target").vertices[hovered]) < 0.25  # near its true image
    qtbot.mouseMove(view.plotter.interactor, QPoint(5, 5))  # off the surface
    qtbot.waitUntil(lambda: not window.views["target"].has_overlay("hover"), timeout=3000)


def test_cancel_keeps_last_state_and_rerun_after_edits(qtbot, window):
    doc = window.document
    window.params.set_options(replace(window.params.options(), n_samples=60, levels=4, max_iterations=400))
    with qtbot.waitSignal(window.job_ended, timeout=60000) as blocker:
        assert window.run()
        qtbot.waitUntil(lambda: doc.live is not None and doc.live.points is not None, timeout=30000)
        window.actions["cancel"].trigger()
    assert blocker.args == ["cancelled"]
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=10000)
    assert doc.result is not None and doc.result_partial
    assert len(doc.result.levels) == 1
    assert window.views["target"].has_overlay("result")  # the last points stay on the view
    assert "cancelled" in window.progress.bar.format()

    # edit seeds and parameters, run again: it just works
    doc.set_seeds(doc.seeds.added(99, 99))
    assert not window.run()
    assert "at least 3" in window.last_error
    for vertex in (500, 900):
        doc.set_seeds(doc.seeds.added(vertex, vertex))
    window.params.set_options(replace(window.params.options(), n_samples=25, levels=2, max_iterations=20))
    assert run_and_wait(qtbot, window) == "finished", window.last_error
    assert not doc.result_partial and len(doc.result.source_vertices) == 25
    # the kept map puts the seeds where they were clicked, give or take the core's slack
    target = doc.mesh("target")
    seeds = np.array([99, 500, 900])
    off = np.linalg.norm(doc.result.dense.subset(seeds).to_cartesian(target) - target.vertices[seeds], axis=1)
    assert np.all(off < SEED_SLACK * np.sqrt(target.area))


def test_worker_failure_shows_a_dialog_and_the_app_keeps_working(qtbot, window):
    doc = window.document
    window.params.set_options(replace(window.params.options(), n_samples=5000))  # more than 1,378 vertices
    assert run_and_wait(qtbot, window) == "failed"
    assert window.error_box is not None and window.error_box.isVisible()
    assert "5000 samples asked" in window.error_box.text()
    assert doc.result is None
    window.error_box.close()
    # bad input stopped before the worker: a seed inside the mask
    mask = np.zeros(doc.mesh("source").n_vertices, dtype=bool)
    mask[:50] = True
    doc.set_mask(mask)
    for vertex in (3, 600, 900):
        doc.set_seeds(doc.seeds.added(vertex, vertex))
    assert not window.run()
    assert "inside the mask" in window.last_error
    doc.set_seeds(doc.seeds.removed(0).removed(0).removed(0))
    window.params.set_options(replace(window.params.options(), n_samples=25, levels=2, max_iterations=15))
    assert run_and_wait(qtbot, window) == "finished"
    assert doc.result is not None and not np.isin(doc.result.source_vertices, np.arange(50)).any()


@pytest.mark.parametrize("box, fields", [
    ("commute", ("commute_weight", "commute_weight_coarse")),
    ("escapes", ("repair_ratio", "realign_points")),
])
def test_switch_checkboxes_set_the_options(window, box, fields):
    params = window.params
    checkbox = getattr(params, box)
    assert checkbox.isChecked()
    checkbox.setChecked(False)
    off = params.options()
    assert all(getattr(off, f) == 0 for f in fields)
    params.set_options(off)
    assert not checkbox.isChecked()
    checkbox.setChecked(True)
    on = params.options()
    assert all(getattr(on, f) == getattr(GMDSOptions(), f) for f in fields)


def test_progress_log_keeps_one_line_per_message(window):
    from gmds_core.solver.gmds import IterationReport

    progress = window.progress
    progress.start(100, "solve")
    before = progress.log_text().count("spectral re-alignment")
    trial = [IterationReport("repair", 4, 4, i, 1.0 / i, 0.1, 0.01, 60, message="spectral re-alignment")
             for i in range(1, 30)]
    progress.add_reports(trial[:10])
    progress.add_reports(trial[10:])
    progress.add_reports([IterationReport("repair", 4, 4, n_points=60, message="spectral re-alignment kept: lower stress")])
    text = progress.log_text()
    assert text.count("spectral re-alignment") - before == 2  # the trial's line and the outcome's
    assert "spectral re-alignment kept: lower stress" in text


def test_a_run_refines_the_dense_map_and_shows_its_quality_and_doubts(qtbot, window):
    doc = window.document
    assert window.params.refine.isChecked()
    assert window.params.options().dense and window.params.options().refine
    assert run_and_wait(qtbot, window) == "finished"
    corr = doc.result
    assert corr.dense is not None and len(corr.dense) == doc.mesh("source").n_vertices
    assert doc.analysis.dense is corr.dense  # the views show the solver's refined map
    label = window.accuracy.quality.text()
    assert f"relative distortion {corr.quality.relative_distortion:.4f}" in label
    assert "Doubtful" not in label
    assert "orientation agreement" in window.progress.log_text()
    # a doubtful result (the same map, flagged) is shown in red with what to try
    flagged = replace(corr, quality=replace(corr.quality, orientation=-0.8, doubts=("The map turns over; try seeds.",)))
    doc.set_result(flagged, doc.analysis)
    assert "Doubtful map" in window.accuracy.quality.text() and "try seeds" in window.accuracy.quality.text()
    # without the refinement the dense map is the eq. (6) one
    window.params.refine.setChecked(False)
    assert not window.params.options().refine


def test_a_new_pair_or_session_clears_the_last_run_display(qtbot, window, pair_files, tmp_path):
    assert run_and_wait(qtbot, window) == "finished"
    assert window.save_session(tmp_path / "run.gmds")
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=60000)
    assert len(window.progress.plot.data[0]) > 0 and "done" in window.progress.bar.format()
    assert window.open_pair(*pair_files)
    assert len(window.progress.plot.data[0]) == 0
    assert window.progress.bar.format() == "idle" and window.progress.bar.value() == 0
    assert run_and_wait(qtbot, window) == "finished"
    qtbot.waitUntil(lambda: not window.runner.busy, timeout=60000)
    assert window.open_session(tmp_path / "run.gmds")  # its result's views are recomputed, not its curve
    assert len(window.progress.plot.data[0]) == 0


def test_axis_labels_read_as_numbers():
    assert _tick(1640.0) == "1640" and _tick(12345.6) == "12346"  # iteration counts are not cut
    assert _tick(10 ** -1.5) == "0.0316" and _tick(1.5) == "1.5"  # a log axis shows values, not exponents
    assert _tick(8.71e-05) == "8.7e-05"  # small values fit the margin
