"""Ground-truth files (identity, vertex maps, template points, symmetry) and scoring a map against them."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import GeodesicOracle, GMDSError, SurfacePoints, TriMesh
from gmds_core.io.ground_truth import (
    GroundTruth,
    identity_truth,
    read_ground_truth,
    read_symmetry,
    read_template_truth,
    read_vertex_map,
)
from gmds_core.shapes import plane_grid
from gmds_core.solver.evaluation import evaluate_map, evaluate_truth

from ..conftest import DATA, needs_data

FAUST = DATA / "faust_r"


def grid(nx: int, ny: int, name: str) -> TriMesh:
    mesh = plane_grid(nx, ny)
    return TriMesh(mesh.vertices, mesh.faces, name=name)


@pytest.fixture(scope="module")
def pair():
    """Two 4 x 3 grids (12 vertices each) and one with 4 x 4 (16)."""
    return grid(4, 3, "a.off"), grid(4, 3, "b.off"), grid(4, 4, "c.off")


def write(path, ids):
    path.write_text("".join(f"{i}\n" for i in ids))
    return path


def test_identity_needs_equal_vertex_counts(pair):
    a, b, c = pair
    truth = identity_truth(a, b)
    assert truth.description == "identity" and truth.target_mirror is None
    np.testing.assert_array_equal(truth.source_vertices, np.arange(12))
    np.testing.assert_array_equal(truth.target_vertices, np.arange(12))
    with pytest.raises(GMDSError) as err:
        identity_truth(a, c)
    assert str(err.value) == (
        "identity ground truth needs one vertex order on both meshes, but a.off has 12 vertices and c.off 16; "
        "give a ground-truth file (a vertex map or template points, .vts) instead"
    )
    big = TriMesh(np.zeros((5000, 3)), [[0, 1, 2]], name="big.off")
    small = TriMesh(np.zeros((4999, 3)), [[0, 1, 2]], name="small.off")
    with pytest.raises(GMDSError, match="small.off has 4,999 vertices and big.off 5,000"):
        identity_truth(small, big)


def test_vertex_maps_zero_and_one_based(pair, tmp_path):
    a, _, c = pair
    ids = (np.arange(12) * 5) % 16
    zero = read_vertex_map(write(tmp_path / "a2c.map", ids), a, c)
    np.testing.assert_array_equal(zero.source_vertices, np.arange(12))
    np.testing.assert_array_equal(zero.target_vertices, ids)
    one = read_vertex_map(write(tmp_path / "a2c1.map", ids + 1), a, c, one_based=True)
    np.testing.assert_array_equal(one.target_vertices, ids)
    assert one.description == "a2c1.map (1-based)"
    # today's per-source-vertex text file is the same format; read_ground_truth dispatches
    assert np.array_equal(read_ground_truth(tmp_path / "a2c.map", a, c).target_vertices, ids)
    assert read_ground_truth("identity", a, a).description == "identity"


def test_a_vertex_map_says_minus_one_for_a_vertex_without_an_image(pair, tmp_path):
    """As the viewer exports a match onto a target with parts missing: those lines are left out."""
    a, _, c = pair
    ids = (np.arange(12) * 5) % 16
    ids[[2, 7]] = -1
    for one_based, written in ((False, ids), (True, np.where(ids >= 0, ids + 1, -1))):
        truth = read_vertex_map(write(tmp_path / f"a2c{one_based}.map", written), a, c, one_based=one_based)
        np.testing.assert_array_equal(truth.source_vertices, np.delete(np.arange(12), [2, 7]))
        np.testing.assert_array_equal(truth.target_vertices, np.delete(ids, [2, 7]))


def test_template_points_with_mirror_and_symmetry_maps(pair, tmp_path):
    a, _, c = pair
    s = write(tmp_path / "a.vts", [1, 5, 5, 12])  # two template points may share a vertex
    t = write(tmp_path / "c.vts", [16, 2, 3, 1])
    m = write(tmp_path / "c.sym.vts", [1, 3, 2, 16])
    truth = read_template_truth(s, t, a, c, m)
    np.testing.assert_array_equal(truth.source_vertices, [0, 4, 4, 11])
    np.testing.assert_array_equal(truth.target_vertices, [15, 1, 2, 0])
    np.testing.assert_array_equal(truth.target_mirror, [0, 2, 1, 15])
    assert truth.description == "template points a.vts -> c.vts, mirror c.sym.vts"
    assert truth.covers([0, 4]) and not truth.covers([0, 1])
    symmetry = read_symmetry(write(tmp_path / "c.sym", np.arange(16)[::-1]), c)
    mirrored = read_template_truth(s, t, a, c).with_symmetry(symmetry)
    np.testing.assert_array_equal(mirrored.target_mirror, 15 - truth.target_vertices)


def bad_cases():
    """(file name, content, reader, exact message after the path)."""
    a_map = "ground-truth file holds 0-based vertex ids (whole numbers), one a line"
    return {
        "missing": ("nope.map", None, "map", "no such ground-truth file"),
        "empty": ("empty.map", "\n\n", "map", "the ground-truth file is empty; it should hold one 0-based vertex id a line"),
        "not integers": ("text.map", "1\n2\n2.5\n", "map", f"line 3 ('2.5') is not a vertex id; a {a_map}"),
        "blank line inside": ("blank.map", "1\n\n2\n", "map", f"line 2 ('an empty line') is not a vertex id; a {a_map}"),
        "out of range": ("range.map", "0\n" * 11 + "16\n", "map",
                         "line 12: vertex id 16 is out of range (c.off has 16 vertices, 0-based ids 0..15)"),
        "negative": ("neg.map", "-2\n" + "0\n" * 11, "map",
                     "line 1: vertex id -2 is out of range (c.off has 16 vertices, 0-based ids 0..15)"),
        "no image at all": ("none.map", "-1\n" * 12, "map",
                            "every line is -1 (no image): the file holds no true pair"),
        "wrong line count": ("short.map", "0\n" * 11, "map",
                             "11 lines but a.off has 12 vertices; a vertex map has one line per source vertex "
                             "(its target vertex)"),
        "zero in 1-based": ("zero.map", "1\n" * 5 + "0\n" + "1\n" * 6, "map1",
                            "line 6 holds vertex id 0, but the ground-truth file is read as 1-based (ids 1..n); "
                            "if it is 0-based, do not read it as 1-based"),
        "1-based out of range": ("big.map", "17\n" * 12, "map1",
                                 "line 1: vertex id 17 is out of range (c.off has 16 vertices, 1-based ids 1..16)"),
        "zero in a .vts": ("zero.vts", "0\n1\n", "vts",
                           "line 1 holds vertex id 0, but the template-point file is read as 1-based (ids 1..n); "
                           "if it is 0-based, do not read it as 1-based"),
        "short target .vts": ("short.vts", "1\n", "vts",
                              "1 lines but {tmp}/good.vts has 2 template points; the two .vts files must list "
                              "the same template points"),
        "short mirror .vts": ("short.sym.vts", "1\n", "sym.vts",
                              "1 lines but {tmp}/good_c.vts has 2 template points; the mirrored .sym.vts must list "
                              "the same template points"),
        "symmetry count": ("c.sym", "0\n" * 15, "sym",
                           "15 lines but c.off has 16 vertices; a symmetry file has one line per target vertex "
                           "(its mirror vertex)"),
        "symmetry text": ("t.sym", "x\n", "sym",
                          "line 1 ('x') is not a vertex id; a symmetry file holds 0-based vertex ids "
                          "(whole numbers), one a line"),
    }


@pytest.mark.parametrize("case", list(bad_cases()))
def test_bad_files_give_one_line_naming_the_file(pair, tmp_path, case):
    a, _, c = pair
    name, content, reader, message = bad_cases()[case]
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    good = write(tmp_path / "good.vts", [1, 2])
    good_c = write(tmp_path / "good_c.vts", [1, 2])
    read = {
        "map": lambda: read_vertex_map(path, a, c),
        "map1": lambda: read_vertex_map(path, a, c, one_based=True),
        "vts": lambda: read_template_truth(good, path, a, c) if name.startswith("short") else
        read_template_truth(path, good, a, c),
        "sym.vts": lambda: read_template_truth(good, good_c, a, c, path),
        "sym": lambda: read_symmetry(path, c),
    }[reader]
    with pytest.raises(GMDSError) as err:
        read()
    text = str(err.value)
    assert "\n" not in text
    assert text == f"{path}: " + message.format(tmp=tmp_path)


def test_scoring_dense_map_samples_and_refusal(pair, tmp_path):
    _, b, c = pair
    oracle = GeodesicOracle(c)
    perfect = SurfacePoints.from_vertices(c, (np.arange(12) * 5) % 16)
    truth = GroundTruth(np.arange(12), (np.arange(12) * 5) % 16, None, "map")
    report = evaluate_truth(oracle, truth, perfect)
    assert report.mean == pytest.approx(0, abs=1e-9) and report.symmetric_mean is None
    np.testing.assert_array_equal(report.source_vertices, np.arange(12))
    # without a dense map a vertex map is scored at the samples, as evaluate_map does
    samples = np.array([3, 7, 1])
    shifted = SurfacePoints.from_vertices(c, [0, 0, 0])
    at_samples = evaluate_truth(oracle, truth, None, samples, shifted)
    expected = evaluate_map(oracle, shifted, truth.target_vertices[samples])
    np.testing.assert_allclose(at_samples.errors, expected.errors)
    np.testing.assert_array_equal(at_samples.source_vertices, samples)
    # template points: fine when all are samples, refused otherwise
    template = GroundTruth([7, 3], [0, 0], [5, 5], "template points a.vts -> c.vts")
    ok = evaluate_truth(oracle, template, None, samples, shifted)
    assert ok.mean == pytest.approx(0, abs=1e-9) and ok.symmetric_mean == pytest.approx(0, abs=1e-9)
    with pytest.raises(GMDSError) as err:
        evaluate_truth(oracle, GroundTruth([7, 2], [0, 0], None, "template points a.vts -> c.vts"), None,
                       samples, shifted)
    assert str(err.value) == (
        "template points a.vts -> c.vts: 1 of its 2 source vertices are not among the 3 matched samples and the "
        "result has no dense map; match with --dense (dense=True) to map every source vertex"
    )


def test_mirrored_map_is_flagged_and_its_symmetric_error_is_zero(pair):
    _, _, c = pair
    oracle = GeodesicOracle(c)
    true = np.array([0, 1, 4, 5])
    mirror = np.array([3, 2, 7, 6])  # across the grid's middle column
    truth = GroundTruth(np.arange(4), true, mirror, "t")
    flipped = evaluate_truth(oracle, truth, SurfacePoints.from_vertices(c, mirror))
    assert flipped.flipped and flipped.mirror_mean == pytest.approx(0, abs=1e-9)
    assert flipped.symmetric_mean == pytest.approx(0, abs=1e-9) and flipped.mean > 0.1
    assert any("symmetric mean error" in line for line in flipped.lines())
    direct = evaluate_truth(oracle, truth, SurfacePoints.from_vertices(c, true))
    assert not direct.flipped and direct.mean == pytest.approx(0, abs=1e-9)


@needs_data
@pytest.mark.skipif(not FAUST.is_dir(), reason="../shared/data/faust_r is missing")
def test_real_faust_pair_through_the_vts_protocol():
    from gmds_core import read_mesh

    source = read_mesh(FAUST / "meshes/tr_reg_000.off")
    target = read_mesh(FAUST / "meshes/tr_reg_001.off")
    truth = read_template_truth(FAUST / "corres/tr_reg_000.vts", FAUST / "corres/tr_reg_001.vts", source, target,
                                FAUST / "corres/tr_reg_001.sym.vts")
    assert len(truth) == 5000 and truth.target_mirror is not None
    assert truth.source_vertices.max() < source.n_vertices and truth.target_vertices.max() < target.n_vertices
    with pytest.raises(GMDSError, match="4,999 vertices and tr_reg_001.off 5,000"):
        identity_truth(source, target)
    # the first 200 template points with distinct source vertices, mapped exactly, then to their mirrors
    _, first = np.unique(truth.source_vertices, return_index=True)
    keep = np.sort(first)[:200]
    sub = GroundTruth(truth.source_vertices[keep], truth.target_vertices[keep], truth.target_mirror[keep], "sub")
    dense = np.zeros(source.n_vertices, dtype=np.int64)
    oracle = GeodesicOracle(target)
    dense[sub.source_vertices] = sub.target_vertices
    direct = evaluate_truth(oracle, sub, SurfacePoints.from_vertices(target, dense))
    assert direct.mean == pytest.approx(0, abs=1e-6) and not direct.flipped
    dense[sub.source_vertices] = sub.target_mirror
    mirrored = evaluate_truth(oracle, sub, SurfacePoints.from_vertices(target, dense))
    assert mirrored.flipped and mirrored.mean > 0.2 and mirrored.symmetric_mean == pytest.approx(0, abs=1e-6)


@pytest.fixture(scope="module")
def figure_match(tmp_path_factory):
    """A small humanoid matched into a second pose, with and without the dense map."""
    from gmds_core import write_mesh
    from gmds_core.cli.main import main
    from gmds_core.shapes import humanoid

    folder = tmp_path_factory.mktemp("figure")
    src, tgt = folder / "figure_a.obj", folder / "figure_b.obj"
    write_mesh(humanoid(0.0, resolution=2), src)
    write_mesh(humanoid(1.0, resolution=2), tgt)
    for name, extra in (("dense.npz", ["--dense"]), ("samples.npz", [])):
        args = ["match", str(src), str(tgt), "-o", str(folder / name), "--samples", "30", "--levels", "3"]
        assert main(args + extra) == 0
    return folder, src, tgt


def scored(capsys, *args) -> tuple[int, str, str]:
    from gmds_core.cli.main import main

    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err.strip()


def value(printed: str, start: str) -> float:
    return float(next(line for line in printed.splitlines() if line.startswith(start)).rsplit(" ", 1)[1])


def test_cli_evaluate_with_map_vts_and_symmetry_files(figure_match, capsys):
    from scipy.spatial import cKDTree

    from gmds_core import read_mesh

    folder, src, tgt = figure_match
    target = read_mesh(tgt)
    n = target.n_vertices
    one_based = write(folder / "truth.map", np.arange(n) + 1)  # the identity, written 1-based
    mirrored = target.vertices * [-1, 1, 1]
    symmetry = write(folder / "figure_b.sym", cKDTree(target.vertices).query(mirrored)[1])
    dense = folder / "dense.npz"

    code, identity, _ = scored(capsys, "evaluate", dense, src, tgt, "--symmetry", symmetry)
    assert code == 0 and f"{n} points scored (source vertices through the dense map)" in identity
    code, printed, _ = scored(capsys, "evaluate", dense, src, tgt, "--gt", one_based, "--one-based",
                              "--symmetry", symmetry)
    assert code == 0 and "ground truth: truth.map (1-based), " in printed
    mean = value(printed, "mean geodesic error")
    assert mean == value(identity, "mean geodesic error") and mean < 0.1
    assert value(printed, "symmetric mean error") <= mean
    # read as 0-based, the last line (n) is out of range: one line naming the file
    code, _, err = scored(capsys, "evaluate", dense, src, tgt, "--gt", one_based)
    assert code == 2 and err == (f"gmds: error: {one_based}: line {n}: vertex id {n} is out of range "
                                 f"(figure_b.obj has {n:,} vertices, 0-based ids 0..{n - 1})")

    # template points at every 7th vertex, 1-based, with their mirrors
    ids = np.arange(0, n, 7)
    s_vts, t_vts = write(folder / "a.vts", ids + 1), write(folder / "b.vts", ids + 1)
    m_vts = write(folder / "b.sym.vts", np.loadtxt(symmetry, dtype=int)[ids] + 1)
    code, printed, _ = scored(capsys, "evaluate", dense, src, tgt, "--gt-vts", s_vts, t_vts, "--gt-sym", m_vts)
    assert code == 0 and f"{len(ids)} points scored (source vertices through the dense map)" in printed
    assert "symmetric mean error" in printed and value(printed, "mean geodesic error") < 0.1
    # without the dense map the template points are not all samples: refused, saying what to do
    code, _, err = scored(capsys, "evaluate", folder / "samples.npz", src, tgt, "--gt-vts", s_vts, t_vts)
    assert code == 2 and err.endswith("match with --dense (dense=True) to map every source vertex")
    # a vertex map without the dense map is scored at the 30 samples
    code, printed, _ = scored(capsys, "evaluate", folder / "samples.npz", src, tgt, "--gt", one_based, "--one-based")
    assert code == 0 and "30 points scored (samples)" in printed


@pytest.mark.parametrize("args, message", [
    (["--gt-sym", "b.sym.vts"], "--gt-sym gives the target's mirrored template points: use it with --gt-vts"),
    (["--gt-vts", "a.vts", "b.vts", "--one-based"], "--one-based is for --gt FILE"),
    (["--gt", "identity", "--one-based"], "identity ground truth has no file to read as 1-based"),
    (["--gt-vts", "a.vts", "b.vts", "--gt-sym", "b.sym.vts", "--symmetry", "x.sym"], "give the mirror once"),
    (["--gt", "nope.map"], "nope.map: no such ground-truth file"),
    (["--gt", "a.vts"], "template points need the .vts files of both meshes"),
])
def test_cli_evaluate_refuses_inconsistent_truth_flags(figure_match, capsys, monkeypatch, args, message):
    folder, src, tgt = figure_match
    monkeypatch.chdir(folder)
    code, _, err = scored(capsys, "evaluate", "dense.npz", src, tgt, *args)
    assert code == 2 and len(err.splitlines()) == 1 and message in err, err


def test_pairs_whose_source_vertex_has_no_image_are_left_out_and_counted(pair):
    _, _, c = pair
    oracle = GeodesicOracle(c)
    truth = GroundTruth(np.arange(12), np.arange(12), None, "map")
    images = np.arange(16)
    images[[2, 5, 9]] = 15  # flagged vertices: their images were pressed somewhere far
    dense = SurfacePoints.from_vertices(c, images)
    unmatched = np.zeros(16, dtype=bool)
    unmatched[[2, 5, 9, 13]] = True  # 13 has no true pair: nothing to leave out there
    report = evaluate_truth(oracle, truth, dense, unmatched=unmatched)
    assert report.mean == pytest.approx(0, abs=1e-9) and report.left_unmatched == 3
    np.testing.assert_array_equal(report.source_vertices, np.setdiff1d(np.arange(12), [2, 5, 9]))
    assert "true pairs left out, their source vertex reported without an image: 3" in report.lines()
    assert evaluate_truth(oracle, truth, dense).mean > 0.1  # scored as they are without the flags
    # the samples always have an image: the flags do not apply there
    samples = np.array([2, 3])
    at_samples = evaluate_truth(oracle, truth, None, samples, SurfacePoints.from_vertices(c, samples),
                                unmatched=unmatched)
    assert len(at_samples.errors) == 2 and at_samples.left_unmatched == 0
    with pytest.raises(GMDSError, match="^map: the map gives none of its 12 source vertices an image on the target"):
        evaluate_truth(oracle, truth, dense, unmatched=np.ones(16, dtype=bool))
    with pytest.raises(GMDSError, match="^3 unmatched flags for a dense map of 16 points: give one flag per"):
        evaluate_truth(oracle, truth, dense, unmatched=np.ones(3, dtype=bool))
