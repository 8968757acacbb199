"""The gmds command on bad arguments: one line `gmds: error: ...`, exit code 2, no traceback."""

from __future__ import annotations

import numpy as np
import pytest

from gmds_core.cli.main import main
from gmds_core.io.mesh_io import write_mesh


@pytest.fixture(scope="module")
def files(tmp_path_factory, figures):
    folder = tmp_path_factory.mktemp("cli")
    write_mesh(figures[0], folder / "a.off")
    write_mesh(figures[1], folder / "b.off")
    (folder / "garbage.txt").write_text("garbage\n")
    (folder / "negative.txt").write_text("\n".join(str(-i) for i in range(346)))  # -1 says "no image": -2 is refused
    (folder / "empty.txt").write_text("")
    (folder / "most.txt").write_text("\n".join(str(i) for i in range(346) if i not in (0, 100, 200)))
    (folder / "folder").mkdir()
    np.savez(folder / "partial.npz", source_vertices=np.arange(3), target_faces=np.arange(3),
             target_barycentric=np.full((3, 3), 1 / 3), level_sizes=np.array([3]))
    np.savez(folder / "nan.npz", source_vertices=np.arange(3), target_faces=np.arange(3),
             target_barycentric=np.full((3, 3), np.nan))
    np.savez(folder / "mismatch.npz", source_vertices=np.arange(3), target_faces=np.arange(4),
             target_barycentric=np.ones((2, 3)))
    (folder / "truncated.npz").write_bytes(b"PK\x03\x04" + b"\0" * 40)
    return folder


MATCH = ["match", "a.off", "b.off", "-o", "r.npz", "--samples", "20", "--levels", "2"]


def run(args) -> int:
    """Exit code of ``gmds ARGS``; argparse's own errors leave through SystemExit."""
    try:
        return main(args)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["match", "a.off", "b.off", "-o", "r.npz", "--samples", "abc"], "invalid int value: 'abc'"),
        (["match", "a.off"], "the following arguments are required"),
        (["frobnicate"], "invalid choice"),
        (MATCH[:-4] + ["--samples", "5000"], "5000 samples asked but a.off has only 346"),
        (MATCH + ["--iterations", "-1"], "max_iterations"),
        (MATCH + ["--p", "nan"], "p must be"),
        (MATCH[:4] + ["folder"], "is a folder"),
        (MATCH[:4] + ["/proc/r.npz"], "cannot write into /proc"),
        (MATCH + ["--seeds", "1,2,3:4,5,99999"], "out of range for b.off"),
        (MATCH + ["--mask-source", "garbage.txt"], "holds 0-based vertex ids"),
        (MATCH + ["--mask-source", "empty.txt"], "holds no vertex ids"),
        (MATCH + ["--mask-source", "most.txt"], "leaves no whole triangle"),
        (["evaluate", "partial.npz", "a.off", "b.off"], "incomplete correspondence file"),
        (["evaluate", "nan.npz", "a.off", "b.off"], "NaN or infinite"),
        (["evaluate", "mismatch.npz", "a.off", "b.off"], "expected (N,) and (N, 3)"),
        (["evaluate", "truncated.npz", "a.off", "b.off"], "not a correspondence file"),
                (["blend", "a.off", "b.off", "-o", "out.obj", "--samples", "2"], "n_samples must be at least 3"),
        (["blend", "a.off", "b.off", "-o", "out.obj", "--map", "truncated.npz"], "not a correspondence file"),
    ],
)
def test_bad_arguments_give_one_line_and_exit_code_2(files, capsys, monkeypatch, args, message):
    monkeypatch.chdir(files)
    code = run(args)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("gmds: error: "), err
    assert message in err[0]
    assert not (files / "r.npz").exists()


def test_ground_truth_files_are_checked(files, capsys, monkeypatch, figures):
    monkeypatch.chdir(files)
    assert main(MATCH + ["--iterations", "5"]) == 0
    capsys.readouterr()
    for gt, message in [("garbage.txt", "whole numbers"), ("negative.txt", "vertex id -2 is out of range")]:
        assert main(["evaluate", "r.npz", "a.off", "b.off", "--gt", gt]) == 2
        assert message in capsys.readouterr().err
    assert main(["evaluate", "r.npz", "a.off", "b.off", "--symmetry", "garbage.txt"]) == 2
    assert "symmetry file" in capsys.readouterr().err
    (files / "r.npz").unlink()
