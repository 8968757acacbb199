"""The gmds command line: match, evaluate, errors with one-line messages."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gmds_core import GeodesicOracle, read_mesh
from gmds_core.cli.main import main
from gmds_core.io.mesh_io import write_mesh
from gmds_core.shapes.demo_pair import write_demo_pair
from gmds_core.solver.correspondence import load_correspondence
from gmds_core.solver.gmds import SEED_SLACK
from gmds_core.solver.partial import crop


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    return write_demo_pair(tmp_path_factory.mktemp("demo"))


def test_match_then_evaluate(demo, tmp_path, capsys):
    src, tgt = demo
    out = tmp_path / "out.npz"
    assert main(["match", str(src), str(tgt), "-o", str(out), "--samples", "60", "--levels", "4", "--dense"]) == 0
    data = np.load(out)
    assert data["source_vertices"].shape == (60,)
    assert data["target_faces"].shape == (60,)
    assert data["target_barycentric"].shape == (60, 3)
    assert np.allclose(data["target_barycentric"].sum(axis=1), 1)
    assert data["dense_target_faces"].shape == (5506,)
    assert float(data["stress"]) >= 0
    assert main(["evaluate", str(out), str(src), str(tgt), "--gt", "identity"]) == 0
    printed = capsys.readouterr().out
    assert "mean geodesic error" in printed and "under 0.05" in printed
    # a result onto a target with parts missing: the vertices it gives no image are not scored
    corr = load_correspondence(out)
    unmatched = np.zeros(len(corr.dense), dtype=bool)
    unmatched[:500] = True
    flagged = tmp_path / "flagged.npz"
    replace(corr, unmatched=unmatched).save(flagged)
    assert main(["evaluate", str(flagged), str(src), str(tgt), "--gt", "identity"]) == 0
    printed = capsys.readouterr().out
    assert f"{len(unmatched) - 500} points scored" in printed
    assert "true pairs left out, their source vertex reported without an image: 500" in printed


def test_match_reports_unitless_figures_and_no_refine_keeps_the_eq6_map(demo, tmp_path, capsys):
    src, tgt = demo
    outs = {flag: tmp_path / f"out{flag}.npz" for flag in ("", "--no-refine")}
    for flag, out in outs.items():
        args = ["match", str(src), str(tgt), "-o", str(out), "--samples", "40", "--levels", "4", "--dense"]
        assert main(args + ([flag] if flag else [])) == 0
    printed = capsys.readouterr()
    assert "relative distortion" in printed.out and "orientation agreement" in printed.out
    assert "doubtful" not in printed.err  # the demo pair is matched right
    refined, plain = (np.load(out) for out in outs.values())
    assert 0 < float(refined["relative_distortion"]) < 0.05
    assert refined["doubts"].shape == (0,)
    assert np.array_equal(refined["source_vertices"], plain["source_vertices"])
    assert np.any(refined["dense_target_faces"] != plain["dense_target_faces"])


def test_seeds_and_mask_files(demo, tmp_path):
    src, tgt = demo
    mask = tmp_path / "mask.txt"
    mask.write_text("\n".join(str(i) for i in range(30)))
    out = tmp_path / "seeded.npz"
    code = main(["match", str(src), str(tgt), "-o", str(out), "--samples", "30", "--levels", "3",
                 "--seeds", "100,2000,4000:100,2000,4000", "--mask-source", str(mask), "--dense"])
    assert code == 0
    corr = load_correspondence(out)
    assert not np.isin(corr.source_vertices, np.arange(30)).any()  # nothing sampled in the mask
    # the seeds' images are where the seeds said (the demo pair shares one vertex order)
    target = read_mesh(tgt)
    seeds = np.array([100, 2000, 4000])
    off = np.linalg.norm(corr.dense.subset(seeds).to_cartesian(target) - target.vertices[seeds], axis=1)
    assert np.all(off < SEED_SLACK * np.sqrt(target.area))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["match", "missing.obj", "{tgt}", "-o", "x.npz"], "missing.obj"),
        (["match", "{src}", "{tgt}", "-o", "x.npz", "--seeds", "1,2:3"], "--seeds"),
        (["match", "{src}", "{tgt}", "-o", "x.npz", "--mask-source", "nope.txt"], "no such mask file"),
        (["evaluate", "nope.npz", "{src}", "{tgt}"], "no such correspondence file"),
        (["match", "{src}", "{tgt}", "-o", "x.npz", "--coarse-vertices", "100"], "at least 500"),
    ],
)
def test_bad_arguments_end_with_one_line_and_nonzero_exit(demo, tmp_path, capsys, args, message, monkeypatch):
    monkeypatch.chdir(tmp_path)
    src, tgt = demo
    code = main([a.format(src=src, tgt=tgt) for a in args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0
    assert message in err[-1] and err[-1].startswith("gmds: error:")


def test_coarse_vertices_match_a_decimated_copy_and_map_every_full_vertex(demo, tmp_path, capsys):
    src, tgt = demo
    out = tmp_path / "coarse.npz"
    assert main(["match", str(src), str(tgt), "-o", str(out), "--samples", "30", "--levels", "2", "--dense",
                 "--coarse-vertices", "1000"]) == 0
    source, target = read_mesh(src), read_mesh(tgt)
    assert source.n_vertices > 2000  # so the copies are made
    corr = load_correspondence(out)
    assert len(corr.dense) == source.n_vertices and corr.dense.faces.max() < target.n_faces
    # one vertex order; measured 0.017 on copies of 1,000 vertices (0.001 at full resolution)
    off = np.linalg.norm(corr.dense.to_cartesian(target) - target.vertices, axis=1)
    assert np.median(off) < 0.03 * np.sqrt(target.area)


@pytest.mark.parametrize("flag, samples, levels, off", [
    # the paper's objective alone
    ("--geodesic-stress-only", 30, 2, dict(commute_weight=0.0, commute_weight_coarse=0.0)),
    # 60 samples in 3 levels: the last has 60 points, so both escapes would run there
    ("--no-basin-escapes", 60, 3, dict(repair_ratio=0.0, realign_points=0)),
])
def test_switch_flags_match_the_options(demo, tmp_path, flag, samples, levels, off):
    from gmds_core import match, read_mesh

    src, tgt = demo
    out = tmp_path / "switched.npz"
    args = ["match", str(src), str(tgt), "-o", str(out), "--samples", str(samples), "--levels", str(levels), flag]
    assert main(args) == 0
    expected = match(read_mesh(src), read_mesh(tgt), n_samples=samples, levels=levels, **off)
    data = np.load(out)
    np.testing.assert_array_equal(data["target_faces"], expected.target_points.faces)
    np.testing.assert_allclose(data["target_barycentric"], expected.target_points.bary)



def test_a_target_with_a_part_missing_reports_the_source_vertices_without_an_image(demo, tmp_path, capsys):
    """The demo target without the ball of 0.3 around its highest vertex: the source's vertices
    there (the same ids: the pair is one mesh posed twice) are saved and reported unmatched."""
    src, tgt = demo
    target = read_mesh(tgt)
    top = int(np.argmax(target.vertices[:, 1]))
    cut, kept = crop(target, GeodesicOracle(target).distance_to_set(np.array([top])) < 0.3)
    cut_path = tmp_path / "cut.obj"
    write_mesh(cut, cut_path)
    out = tmp_path / "out.npz"
    assert main(["match", str(src), str(cut_path), "-o", str(out), "--samples", "60", "--levels", "4", "--dense"]) == 0
    printed = capsys.readouterr().out
    assert "have no image" in printed and "has parts missing" in printed
    unmatched = load_correspondence(out).unmatched
    gone = np.ones(target.n_vertices, dtype=bool)
    gone[kept] = False
    assert np.mean(unmatched[gone]) > 0.7
    assert np.mean(unmatched[~gone]) < 0.05
