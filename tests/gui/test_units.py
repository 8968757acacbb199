"""Qt-free parts of the viewer: seed parsing, mask files, fill, sessions, analysis helpers."""

from __future__ import annotations

import numpy as np
import pytest

from app.files.mask_io import read_mask, write_mask
from app.files.session import Session, read_session, write_session
from app.model.analysis import error_curve, per_point_distortion
from app.model.seeds import SeedPairs, parse_seed_pairs
from app.tools.mask_brush import filled_mask
from gmds_core import GMDSError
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
