"""The calculus commands: transfer-texture, blend, average, sequence, and their one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core import Correspondence, SurfacePoints, read_mesh, write_mesh
from gmds_core.cli.main import main
from gmds_core.shapes import humanoid

SMALL = ["--samples", "30", "--levels", "2"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Two poses of the figure and an identity correspondence between them (--map)."""
    folder = tmp_path_factory.mktemp("calculus")
    rest, bent = humanoid(0.0, resolution=1), humanoid(1.0, resolution=1)
    write_mesh(rest, folder / "rest.obj")
    write_mesh(bent, folder / "bent.obj")
    ids = np.arange(rest.n_vertices)
    dense = SurfacePoints.from_vertices(bent, ids)
    Correspondence(ids[:5], dense.subset(slice(0, 5)), 0.0, 0.0, np.ones((5, 5)), dense=dense).save(folder / "map.npz")
    frames = folder / "frames"
    frames.mkdir()
    write_mesh(humanoid(0.5, resolution=1), frames / "frame-1.obj")
    write_mesh(bent, frames / "frame-2.obj")
    return folder


def test_transfer_texture_writes_the_other_mesh_with_the_carried_uvs(files, tmp_path):
    out, ref = tmp_path / "bent_painted.obj", tmp_path / "rest_painted.obj"
    code = main(["transfer-texture", str(files / "rest.obj"), str(files / "bent.obj"), "-o", str(out),
                 "--map", str(files / "map.npz"), "--generate", "grid", "--reference-output", str(ref)])
    assert code == 0
    painted, reference = read_mesh(out), read_mesh(ref)
    assert np.array_equal(painted.vertices, read_mesh(files / "bent.obj").vertices)
    assert np.allclose(painted.uv[painted.face_uv], reference.uv[reference.face_uv])
    assert painted.texture_path and painted.texture_path.endswith("bent_painted_texture.png")


def test_transfer_texture_with_coordinate_colours(files, tmp_path):
    out = tmp_path / "coloured.obj"
    assert main(["transfer-texture", str(files / "rest.obj"), str(files / "bent.obj"), "-o", str(out),
                 "--map", str(files / "map.npz"), "--generate", "coords"]) == 0
    rows = [line.split() for line in out.read_text().splitlines() if line.startswith("v ")]
    assert len(rows) == 346 and all(len(r) == 7 for r in rows)


def test_blend_writes_one_file_per_lambda(files, tmp_path):
    out = tmp_path / "blend.obj"
    assert main(["blend", str(files / "rest.obj"), str(files / "bent.obj"), "-o", str(out),
                 "--map", str(files / "map.npz"), "--lambda", "0,1,2", "--no-align"]) == 0
    rest, bent = read_mesh(files / "rest.obj"), read_mesh(files / "bent.obj")
    assert np.allclose(read_mesh(tmp_path / "blend-0.obj").vertices, rest.vertices)
    assert np.allclose(read_mesh(tmp_path / "blend-1.obj").vertices, bent.vertices)
    assert np.allclose(read_mesh(tmp_path / "blend-2.obj").vertices, 2 * bent.vertices - rest.vertices)


def test_average_caricature_and_pca(files, tmp_path):
    out = tmp_path / "avg.obj"
    assert main(["average", str(files / "rest.obj"), str(files / "bent.obj"), "-o", str(out),
                 "--caricature", str(files / "bent.obj"), "--amount", "0", "--pca", "2"]) == 0
    avg = read_mesh(out)
    assert np.allclose(read_mesh(tmp_path / "avg-caricature.obj").vertices, avg.vertices)  # amount 0
    basis = np.load(tmp_path / "avg.pca.npz")
    assert basis["components"].shape == (2, 346, 3)
    assert basis["explained"][0] > 0.999  # two shapes: one direction carries all variance


def test_sequence_paints_every_frame_and_inserts_frames(files, tmp_path):
    out = tmp_path / "painted"
    assert main(["sequence", str(files / "rest.obj"), str(files / "frames"), "-o", str(out),
                 "--generate", "checker", "--insert", "1", *SMALL]) == 0
    names = sorted(p.name for p in out.glob("*.obj"))
    assert names == ["frame-1.obj", "frame-2.obj"]
    frame = read_mesh(out / "frame-2.obj")
    assert frame.has_uv and frame.texture_path.endswith("reference_texture.png")
    assert len(list((out / "super_resolution").glob("*.obj"))) == 3


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["transfer-texture", "{d}/rest.obj", "{d}/bent.obj", "-o", "x.obj", "--map", "{d}/map.npz"], "--generate"),
        (["transfer-texture", "{d}/rest.obj", "{d}/bent.obj", "-o", "x.ply", "--generate", "grid"], ".obj"),
        (["transfer-texture", "{d}/rest.obj", "{d}/bent.obj", "-o", "x.obj", "--texture", "no.png",
          "--map", "{d}/map.npz"], "no such texture image"),
        (["blend", "{d}/rest.obj", "{d}/bent.obj", "-o", "x.obj", "--lambda", "a,b"], "--lambda"),
        (["blend", "{d}/rest.obj", "{d}/bent.obj", "-o", "x.obj", "--map", "{d}/missing.npz"], "no such"),
        (["average", "{d}/rest.obj", "{d}/frames/../rest.obj", "{h}", "-o", "x.obj"], "--match"),
        (["sequence", "{d}/rest.obj", "{d}/nowhere", "-o", "out", "--generate", "grid"], "no such folder"),
    ],
)
def test_bad_input_ends_with_one_line_and_nonzero_exit(files, tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    other = tmp_path / "other.obj"
    write_mesh(humanoid(0.0, resolution=2), other)
    code = main([a.format(d=files, h=other) for a in args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0
    assert err[-1].startswith("gmds: error:") and message in err[-1]
