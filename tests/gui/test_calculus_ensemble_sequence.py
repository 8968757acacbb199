"""The ensemble panel (average, caricature, PCA) and sequence painting with playback and export."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from gmds_core import read_mesh


def test_ensemble_average_caricature_and_pca_drive_the_source_view(qtbot, window, pair_files, tmp_path):
    w, calc = window, window.calculus
    source = w.document.mesh("source")
    view = w.views["source"]
    assert calc.add_source_to_ensemble()
    assert calc.show_ensemble("average")
    assert np.allclose(view.positions(), source.vertices, atol=1e-6)  # the average of one shape is that shape

    assert calc.add_files_to_ensemble([pair_files[1]]) == 1  # the second pose, same vertex order
    assert calc.shapes.names() == ["figure_a.obj", "figure_b.obj"]
    ensemble = calc.shapes.ensemble()
    calc.show_ensemble("average")
    assert np.allclose(view.positions(), ensemble.average(), atol=1e-6)
    average_shot = view.screenshot()

    calc.ensemble.caricature_of.setCurrentIndex(1)
    calc.ensemble.set_amount(2.0)
    assert calc.ensemble.mode == "caricature"
    expected = ensemble.caricature(read_mesh(pair_files[1]).vertices, 2.0)
    assert np.allclose(view.positions(), expected, atol=1e-6)
    assert (np.abs(view.screenshot().astype(int) - average_shot.astype(int)).sum(axis=2) > 30).mean() > 0.005
    calc.ensemble.set_amount(1.0)  # amount 1 gives the shape back (aligned to the average)
    assert np.linalg.norm(view.positions() - ensemble.shapes[1], axis=1).max() < 1e-6

    calc.ensemble.pca_sliders[0].setValue(150)  # a drag of the first PCA slider
    assert calc.ensemble.mode == "pca"
    basis = calc.shapes.basis()
    assert np.allclose(view.positions(), basis.synthesize([1.5, 0.0]), atol=1e-6)
    assert np.abs(view.positions() - ensemble.average()).max() > 1e-3
    assert not calc.ensemble.pca_sliders[1].isEnabled()  # two shapes: one component carries variance

    out = tmp_path / "pca.obj"
    assert calc.export_ensemble_shape(out)
    assert np.allclose(read_mesh(out).vertices, basis.synthesize([1.5]), atol=1e-6)

    w.undo_stack.undo()  # the second shape goes again
    assert calc.shapes.names() == ["figure_a.obj"]
    w.actions["ensemble_clear"].trigger()
    assert calc.shapes.entries == ()
    assert calc.display.owner == ""
    assert np.allclose(view.positions(), source.vertices)
    assert calc.add_to_ensemble("wrong", np.zeros((5, 3))) is False
    assert "vertices" in w.error_box.text()


def test_sequence_is_painted_in_the_worker_played_and_exported(qtbot, window, pair_files, tmp_path):
    w, calc = window, window.calculus
    w.params.set_options(replace(w.params.options(), n_samples=20, levels=2, max_iterations=10))
    calc.texture.set_kind("checker")
    with qtbot.waitSignal(w.job_ended, timeout=60000) as ended:
        assert calc.paint_sequence(list(pair_files))
        assert w.runner.busy  # the matching runs in the worker thread, the window stays responsive
        assert not calc.paint_sequence(list(pair_files))  # one job at a time, said in a dialog
    assert ended.args == ["finished"]
    seq = calc.sequence
    assert len(seq.frames) == 2 and seq.slider.maximum() == 1
    assert all(f.mesh.has_uv for f in seq.frames)
    first = seq.view.screenshot()
    w.actions["sequence_next"].trigger()
    assert seq.slider.value() == 1
    assert np.allclose(seq.view.positions(), read_mesh(pair_files[1]).vertices)
    assert (np.abs(seq.view.screenshot().astype(int) - first.astype(int)).sum(axis=2) > 30).mean() > 0.005
    w.actions["sequence_play"].trigger()
    assert seq.playing
    qtbot.waitUntil(lambda: seq.slider.value() == 0, timeout=3000)
    w.actions["sequence_play"].trigger()
    assert not seq.playing

    gif = tmp_path / "sequence.gif"
    assert calc.export_sequence_gif(gif)
    with Image.open(gif) as image:
        assert image.n_frames == 2
    assert calc.export_frames(tmp_path / "frames") == 2
    written = sorted((tmp_path / "frames").glob("*.obj"))
    assert [p.name for p in written] == ["0_figure_a.obj", "1_figure_b.obj"]
    assert read_mesh(written[1]).has_uv


@pytest.mark.parametrize("frames", [[], "no/such/folder"])
def test_sequence_without_frames_is_refused_with_a_dialog(window, frames):
    assert not window.calculus.paint_sequence(frames)
    assert window.error_box is not None and window.error_box.isVisible()
