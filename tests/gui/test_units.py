"""Qt-free parts of the viewer: seed parsing, mask files, fill, sessions, analysis helpers, unmatched vertices."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from app.files.mask_io import read_mask, write_mask
from app.files.session import Session, read_session, write_session
from app.model.analysis import error_curve, per_point_distortion
from app.model.seeds import SeedPairs, parse_seed_pairs
from app.model.unmatched import unmatched_legend, unmatched_summary, unmatched_vertices
from app.model.vertex_inspection import inspect_vertex
from app.tools.mask_brush import filled_mask
from app.views.texture_view import BLANK_ROWS, Painted, without_image
from gmds_core import Correspondence, GMDSError, SurfacePoints
from gmds_core.shapes import plane_grid


def test_seed_pairs_parse_and_edit():
    seeds = parse_seed_pairs("12,40,77:3,99,150")
    assert seeds.pairs == ((12, 3), (40, 99), (77, 150))
    assert seeds.as_text() == "12,40,77:3,99,150"
    assert seeds.moved(1, "target", 5).pairs[1] == (40, 5)
    assert seeds.removed(0).pairs == ((40, 99), (77, 150))
    for bad in ("1,2", "1,2:3", "a:b"):
        with pytest.raises(GMDSError):
            parse_seed_pairs(bad)


def test_mask_files_round_trip_and_errors(tmp_path):
    mask = np.zeros(20, dtype=bool)
    mask[[1, 5, 7]] = True
    for name in ("m.txt", "m.npy"):
        write_mask(tmp_path / name, mask)
        assert np.array_equal(read_mask(tmp_path / name, 20), mask)
    assert (tmp_path / "m.txt").read_text() == "1\n5\n7\n"
    with pytest.raises(GMDSError, match="out of range"):
        read_mask(tmp_path / "m.txt", 6)
    with pytest.raises(GMDSError, match="shape"):
        read_mask(tmp_path / "m.npy", 21)
    with pytest.raises(GMDSError, match="no such mask"):
        read_mask(tmp_path / "none.txt", 20)


def test_fill_encloses_a_painted_ring():
    grid = plane_grid(21, 21)
    xy = grid.vertices[:, :2] - grid.vertices[:, :2].mean(axis=0)
    r = np.linalg.norm(xy, axis=1)
    scale = r.max()
    ring = (r > 0.2 * scale) & (r < 0.35 * scale)  # wider than one cell: no edge jumps it
    filled = filled_mask(grid.faces, ring)
    assert filled[r < 0.2 * scale].all() and not filled[r > 0.4 * scale].any()


def test_session_file_round_trip_and_damage(tmp_path):
    from gmds_core import GMDSOptions, write_mesh

    mesh_path = tmp_path / "a.obj"
    write_mesh(plane_grid(4, 4), mesh_path)
    session = Session(
        mesh_path,
        mesh_path,
        SeedPairs(((1, 2), (3, 4), (5, 6))),
        np.arange(16) % 2 == 0,
        GMDSOptions(n_samples=9, p=float("inf"), optimizer="cg"),
        None,
        "identity",
        "dense",
    )
    write_session(tmp_path / "s.gmds", session)
    back = read_session(tmp_path / "s.gmds")
    assert back.seeds == session.seeds and back.options == session.options
    assert (
        np.array_equal(back.mask, session.mask) and back.truth == "identity" and back.colour_mode == "dense"
    )
    mesh_path.unlink()
    with pytest.raises(GMDSError, match="a.obj it refers to is missing"):
        read_session(tmp_path / "s.gmds")


def test_per_point_distortion_and_error_curve():
    d_s = np.array([[0, 1, 2], [1, 0, 1], [2, 1, 0]], float)
    d_q = d_s.copy()
    d_q[0, 2] = d_q[2, 0] = 2.5
    out = per_point_distortion(d_s, d_q, np.ones((3, 3)))
    assert np.allclose(out, [np.sqrt(0.25 / 2), 0.0, np.sqrt(0.25 / 2)])
    t, share = error_curve(np.array([0.0, 0.1, 0.3]), n=6)
    assert share[0] == pytest.approx(1 / 3) and share[-1] == pytest.approx(2 / 3)


def _grid_result(unmatched):
    """The identity map of a 6 x 6 grid onto itself, with its analysis and the given flags."""
    from app.model.analysis import Analysis

    grid = plane_grid(6, 6)
    samples = np.array([0, 14, 35])
    dense = SurfacePoints.from_vertices(grid, np.arange(grid.n_vertices))
    result = Correspondence(samples, SurfacePoints.from_vertices(grid, samples), 0.0, 0.0, np.ones((3, 3)),
                            dense=dense, unmatched=unmatched)
    analysis = Analysis(np.zeros(grid.n_vertices, dtype=np.int64), np.zeros(grid.n_vertices, dtype=np.int64),
                        dense, np.array([0.01, 0.02, 0.03]))
    return grid, result, analysis


def test_unmatched_vertices_are_checked_counted_and_said():
    flags = np.zeros(5000, dtype=bool)
    flags[:615] = True
    result = Correspondence(np.array([0]), SurfacePoints(np.array([0]), np.eye(3)[:1]), 0.0, 0.0, np.ones((1, 1)))
    assert unmatched_vertices(None, 5000) is None and unmatched_vertices(result, 5000) is None
    assert unmatched_vertices(replace(result, unmatched=np.zeros(5000, bool)), 5000) is None  # all have an image
    assert np.array_equal(unmatched_vertices(replace(result, unmatched=flags), 5000), flags)
    with pytest.raises(GMDSError, match="flags 5000 source vertices as matched or not, but the source has 4999"):
        unmatched_vertices(replace(result, unmatched=flags), 4999)
    assert unmatched_summary(flags) == ("12.3 % of the source (615 vertices) has no image on the target: "
                                        "the target has parts missing there; shown grey")
    assert unmatched_legend(flags) == "grey: no image on the target (615 vertices, 12.3 %)"
    one = np.zeros(20000, dtype=bool)
    one[7] = True
    assert unmatched_summary(one).startswith("under 0.1 % of the source (1 vertex) has no image")
    assert unmatched_summary(None) == unmatched_summary(np.zeros(3, bool)) == unmatched_legend(None) == ""


def test_an_unmatched_vertex_is_inspected_as_having_no_image():
    grid = plane_grid(6, 6)
    lost = grid.vertices[:, 0] < 0.3  # the grid's left columns
    grid, result, analysis = _grid_result(lost)
    vertex = int(np.flatnonzero(lost)[3])
    shown = inspect_vertex("source", vertex, grid, grid, result, analysis)
    assert shown.unmatched and shown.image is None and shown.error is None and shown.distortion is None
    lines = "\n".join(shown.lines())
    assert ("image on the target: none, it has no image on the target (the target has parts missing there; "
            "shown grey)") in lines
    # known before the analysis too: the flags are the result's
    assert inspect_vertex("source", vertex, grid, grid, result, None).unmatched
    kept = int(np.flatnonzero(~lost)[3])
    shown = inspect_vertex("source", kept, grid, grid, result, analysis)
    assert not shown.unmatched and shown.image is not None
    np.testing.assert_allclose(shown.image.position, grid.vertices[kept], atol=1e-12)
    # a target vertex where the source has no image goes back to a triangle that has one
    back = inspect_vertex("target", vertex, grid, grid, result, analysis).image
    assert not lost[grid.faces[back.face]].any()
    # without flags the same vertex goes back onto itself
    _, whole, analysis = _grid_result(None)
    back = inspect_vertex("target", vertex, grid, grid, whole, analysis).image
    np.testing.assert_allclose(back.position, grid.vertices[vertex], atol=1e-12)
    assert not inspect_vertex("source", vertex, grid, grid, whole, analysis).unmatched


def test_faces_drawn_without_the_image_sample_a_white_band():
    grid = plane_grid(4, 4)
    uv = grid.vertices[:, :2] * [1.5, 1.0]  # u past 1 (a texture wrapping round), v in [0, 1]
    mesh = replace(grid, uv=uv, face_uv=grid.faces)
    image = np.random.default_rng(0).uniform(0.2, 0.8, (16, 10, 3))
    painted = Painted(mesh, image, np.zeros((grid.n_vertices, 3)))
    blank = np.zeros(grid.n_faces, dtype=bool)
    blank[:4] = True
    out = without_image(painted, blank)
    rows = 16 + 2 * BLANK_ROWS
    assert out.image.shape == (rows, 10, 3) and out.image.dtype == np.uint8
    assert np.all(out.image[:BLANK_ROWS] == 255) and np.all(out.image[-BLANK_ROWS:] == 255)
    np.testing.assert_array_equal(out.image[BLANK_ROWS:-BLANK_ROWS], np.rint(image * 255))
    # the other faces sample the same pixels as before, the blank ones the middle of a band
    kept = out.mesh.uv[out.mesh.face_uv[~blank]]
    np.testing.assert_allclose(kept[..., 0], uv[grid.faces[~blank]][..., 0])
    np.testing.assert_allclose(kept[..., 1] * rows - BLANK_ROWS, uv[grid.faces[~blank]][..., 1] * 16)
    assert np.all(out.mesh.uv[out.mesh.face_uv[blank]][..., 1] * rows == 0.5 * BLANK_ROWS)
    # nothing to blank, or a texture tiled in v: as it was
    assert without_image(painted, np.zeros(grid.n_faces, dtype=bool)) is painted
    tiled = Painted(replace(mesh, uv=uv * 2), image, painted.colours)
    assert without_image(tiled, blank) is tiled


def test_exports_mark_the_source_vertices_without_an_image(tmp_path):
    """A vertex map writes -1 for them (and reads back without them), the per-vertex CSV has_image 0."""
    from app.files.exporting import write_correspondence
    from gmds_core.io.ground_truth import read_vertex_map

    mesh = plane_grid(4, 4)
    dense = SurfacePoints.from_vertices(mesh, np.arange(16))
    unmatched = np.arange(16) >= 12
    corr = Correspondence(np.arange(3), dense.subset(np.arange(3)), 0.0, 0.0, np.ones((3, 3)), dense=dense,
                          unmatched=unmatched)
    write_correspondence(tmp_path / "m.map", corr, mesh, mesh)
    assert (tmp_path / "m.map").read_text().split() == [str(i) for i in range(12)] + ["-1"] * 4
    truth = read_vertex_map(tmp_path / "m.map", mesh, mesh)
    np.testing.assert_array_equal(truth.source_vertices, np.arange(12))
    write_correspondence(tmp_path / "m.csv", corr, mesh, mesh, kind="dense-csv")
    rows = [row.split(",") for row in (tmp_path / "m.csv").read_text().splitlines()]
    assert rows[0][-1] == "has_image"
    assert [row[-1] for row in rows[1:]] == ["1"] * 12 + ["0"] * 4
    write_correspondence(tmp_path / "whole.csv", replace(corr, unmatched=None), mesh, mesh, kind="dense-csv")
    assert (tmp_path / "whole.csv").read_text().splitlines()[0].endswith("target_nearest_vertex")
