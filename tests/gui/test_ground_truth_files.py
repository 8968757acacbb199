"""Ground truth from file in the real window: vertex maps, template points (.vts), identity refused."""

from __future__ import annotations

import numpy as np
import pytest

from app.model.truth_spec import TruthSpec
from app.panels.truth_dialog import MAP_1, VTS

from .conftest import run_and_wait


def write(path, ids):
    path.write_text("".join(f"{i}\n" for i in ids))
    return path


@pytest.fixture
def dialogs(monkeypatch):
    """Replaces the file dialogs: answers queued (path, filter) pairs and records the titles."""
    answers, titles = [], []

    def fake(parent, title, folder, filters):
        titles.append(title)
        return answers.pop(0)

    monkeypatch.setattr("app.panels.truth_dialog.QFileDialog.getOpenFileName", fake)
    return answers, titles


def test_identity_is_refused_for_meshes_of_different_vertex_counts(window, tmp_path, pair_files):
    from gmds_core import write_mesh
    from gmds_core.shapes import humanoid

    coarse = tmp_path / "coarse.obj"
    write_mesh(humanoid(1.0, resolution=1), coarse)
    assert window.open_mesh("target", coarse)
    assert window.document.truth_spec is None  # not guessed for different meshes
    window.actions["truth_identity"].trigger()
    assert window.document.truth is None and window.actions["truth_none"].isChecked()
    n_source, n_target = window.document.mesh("source").n_vertices, window.document.mesh("target").n_vertices
    reason = f"figure_a.obj has {n_source:,} vertices and coarse.obj {n_target:,}"
    assert reason in window.error_box.text() and reason in window.last_error
    window.error_box.close()


def test_template_points_picked_with_their_partner_and_shown_at_those_vertices(
        qtbot, window, tmp_path, pair_files, dialogs):
    answers, titles = dialogs
    doc = window.document
    n = doc.mesh("source").n_vertices
    ids = np.arange(0, n, 9)  # template points at every 9th vertex (the pair has one vertex order)
    source_vts = write(tmp_path / "figure_a.vts", ids + 1)
    target_vts = write(tmp_path / "figure_b.vts", ids + 1)
    mirror_vts = write(tmp_path / "figure_b.sym.vts", ids[::-1] + 1)
    answers.append((str(source_vts), VTS))
    window.actions["truth_file"].trigger()
    assert len(titles) == 1  # the target's .vts and its mirror were found beside the source's
    assert doc.truth_spec == TruthSpec.template(source_vts, target_vts, mirror_vts)
    assert window.actions["truth_file"].isChecked() and len(doc.truth) == len(ids)

    assert run_and_wait(qtbot, window) == "finished", window.last_error
    analysis = doc.analysis
    assert not analysis.errors_at_samples and len(analysis.errors) == len(ids)
    assert analysis.error_report.symmetric_mean is not None
    assert f"errors at {len(ids)} template points (dense map)" in window.accuracy.summary.text()
    window.set_colour_mode("error")
    colours = window.views["source"].colours()
    others = np.setdiff1d(np.arange(n), ids)
    assert (colours[others] == 128).all()  # no truth there: grey
    assert not (colours[ids] == 128).all(axis=1).all()
    assert "template points" in window.views["target"].plotter.actors["legend"].GetText(0)

    # another truth re-analyses the result: the identity scores the samples again
    window.actions["truth_identity"].trigger()
    qtbot.waitUntil(lambda: doc.analysis is not None and doc.analysis.truth is doc.truth, timeout=60000)
    assert doc.analysis.errors_at_samples and len(doc.analysis.errors) == len(doc.result.source_vertices)


def test_template_partner_asked_for_and_one_based_maps(window, tmp_path, dialogs):
    answers, titles = dialogs
    doc = window.document
    n = doc.mesh("source").n_vertices
    source_vts = write(tmp_path / "src_points.vts", [1, 2, 3])
    target_vts = write(tmp_path / "tgt_points.vts", [3, 2, 1])
    answers += [(str(source_vts), VTS), (str(target_vts), "")]
    window.actions["truth_file"].trigger()
    assert titles == ["Ground truth from file", "Template points of the target (.vts)"]
    assert doc.truth_spec == TruthSpec.template(source_vts, target_vts)
    np.testing.assert_array_equal(doc.truth.target_vertices, [2, 1, 0])

    one_based = write(tmp_path / "truth.map", np.arange(n) + 1)
    answers.append((str(one_based), MAP_1))
    window.actions["truth_file"].trigger()
    assert doc.truth_spec == TruthSpec.vertex_map(one_based, one_based=True)
    np.testing.assert_array_equal(doc.truth.target_vertices, np.arange(n))
    # read as 0-based the same file is refused, with the file and line named; the old truth stays
    answers.append((str(one_based), "Vertex map, 0-based"))
    window.actions["truth_file"].trigger()
    assert f"{one_based}: line {n}: vertex id {n} is out of range" in window.last_error
    assert doc.truth_spec == TruthSpec.vertex_map(one_based, one_based=True)
    window.error_box.close()
    # a session keeps the 1-based choice
    session = window.current_session()
    assert TruthSpec.parse(session.truth) == doc.truth_spec
