"""Broken mesh files made at run time, and property-based fuzzing of the readers.

tests/core/test_mesh_io.py covers the common corpus (truncation, garbage, OFF counts, NaN,
non-manifold edges, components, ...); these are the cases it does not.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmds_core.errors import MeshError, MeshWarning
from gmds_core.io.mesh_io import check_mesh, read_mesh, write_mesh
from gmds_core.mesh import TriMesh
from gmds_core.shapes import icosphere

from ..conftest import DATA, needs_data
from .conftest import obj_text, write

SPHERE = icosphere(1)


def refused(path, *fragments):
    with pytest.raises(MeshError) as info:
        read_mesh(path)
    message = str(info.value)
    assert path.name in message
    for fragment in fragments:
        assert fragment in message, message


@pytest.mark.parametrize("scale", [1e200, 1e16])
def test_huge_coordinates_are_refused_without_overflow(tmp_path, scale):
    path = write(tmp_path, "huge.obj", obj_text(SPHERE.vertices * scale, SPHERE.faces))
    refused(path, "coordinates reach", "Rescale")


@pytest.mark.parametrize("scale", [1e-200, 1e-10])
def test_tiny_meshes_are_refused_as_too_small(tmp_path, scale):
    path = write(tmp_path, "tiny.off", f"OFF\n{SPHERE.n_vertices} {SPHERE.n_faces} 0\n"
                 + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in (SPHERE.vertices * scale).tolist())
                 + "".join(f"3 {a} {b} {c}\n" for a, b, c in SPHERE.faces.tolist()))
    refused(path, "across", "Rescale")


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_micro_and_mega_scale_meshes_load_cleanly(tmp_path, scale):
    path = write(tmp_path, "scaled.obj", obj_text(SPHERE.vertices * scale, SPHERE.faces))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mesh = read_mesh(path)
    assert np.allclose(mesh.vertices, SPHERE.vertices * scale)
    assert check_mesh(mesh) == []


def test_huge_obj_face_index_names_its_line(tmp_path):
    path = write(tmp_path, "idx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n")
    refused(path, "line 4", "far beyond any vertex")


def test_huge_off_face_index_is_a_face_error(tmp_path):
    path = write(tmp_path, "idx.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999999\n")
    refused(path, "line 6", "is not a face")


def test_duplicate_vertices_warn_and_keep_ids(tmp_path):
    vertices = np.vstack([SPHERE.vertices, SPHERE.vertices[:1]])
    faces = SPHERE.faces.copy()
    first = np.flatnonzero((faces == 0).any(axis=1))[:2]
    faces[first] = np.where(faces[first] == 0, len(SPHERE.vertices), faces[first])
    path = write(tmp_path, "dup.obj", obj_text(vertices, faces))
    with pytest.warns(MeshWarning, match="sit exactly on another vertex.*cut open"):
        mesh = read_mesh(path)
    assert mesh.n_vertices == len(vertices)
    with pytest.raises(MeshError, match="Weld them"):
        read_mesh(path, repair=False)


@needs_data
def test_coincident_vertices_with_closed_rings_are_not_called_a_cut():
    """tr_reg_007 of faust_r: vertex 4998 sits on vertex 1937, each with a closed ring of faces."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        read_mesh(DATA / "faust_r/meshes/tr_reg_007.off")
    text = " ".join(str(w.message) for w in seen)
    assert "touches itself" in text and "cut open" not in text


def test_inconsistent_orientation_warns(tmp_path):
    faces = SPHERE.faces.copy()
    faces[:3] = faces[:3, ::-1]
    path = write(tmp_path, "mixed.obj", obj_text(SPHERE.vertices, faces))
    with pytest.warns(MeshWarning, match="opposite orientation.*prefer_orientation"):
        mesh = read_mesh(path)
    assert np.array_equal(mesh.faces, faces)  # accepted as written


def test_inward_closed_surface_warns(tmp_path):
    path = write(tmp_path, "inward.obj", obj_text(SPHERE.vertices, SPHERE.faces[:, ::-1]))
    with pytest.warns(MeshWarning, match="oriented inward"):
        read_mesh(path)
    assert any("inward" in p for p in check_mesh(TriMesh(SPHERE.vertices, SPHERE.faces[:, ::-1])))


def test_a_parser_crash_becomes_a_mesh_error(tmp_path, monkeypatch):
    from gmds_core.io import mesh_io

    def broken(path, data):
        raise IndexError("list index out of range")

    monkeypatch.setitem(mesh_io._READERS, ".off", broken)
    path = write(tmp_path, "x.off", "OFF\n")
    refused(path, "cannot be parsed as OFF", "IndexError")


# ----------------------------------------------------------------- property-based
def _valid_files(folder):
    files = {}
    for suffix in (".obj", ".off", ".ply"):
        write_mesh(SPHERE, folder / f"base{suffix}")
        files[suffix] = (folder / f"base{suffix}").read_bytes()
    triangles = SPHERE.vertices[SPHERE.faces].astype("<f4")
    records = np.zeros(len(triangles), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    records["v"] = triangles
    files[".stl"] = b"\0" * 80 + np.uint32(len(triangles)).tobytes() + records.tobytes()
    return files


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(suffix=st.sampled_from([".obj", ".off", ".ply", ".stl"]),
       edits=st.lists(st.tuples(st.integers(0, 10**6), st.binary(max_size=8), st.integers(0, 8)),
                      min_size=1, max_size=4),
       cut=st.none() | st.integers(0, 10**6))
def test_corrupted_files_load_or_raise_a_mesh_error(tmp_path, suffix, edits, cut):
    """Bytes inserted, deleted or cut anywhere: a mesh or a MeshError naming the file, nothing else."""
    data = bytearray(_CORPUS[suffix])
    for position, inserted, deleted in edits:
        position %= len(data) + 1
        data[position:position + deleted] = inserted
    if cut is not None:
        data = data[: cut % (len(data) + 1)]
    path = write(tmp_path, f"fuzz{suffix}", bytes(data))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)
        warnings.simplefilter("error", RuntimeWarning)  # no overflow deep inside numpy
        try:
            mesh = read_mesh(path)
        except MeshError as exc:
            assert str(path) in str(exc)
            return
    assert mesh.n_faces > 0 and np.isfinite(mesh.vertices).all()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scale=st.floats(1e-6, 1e9), shift=st.floats(-1e3, 1e3), suffix=st.sampled_from([".obj", ".off", ".ply"]))
def test_round_trip_keeps_every_coordinate_at_any_sane_scale(tmp_path, scale, shift, suffix):
    mesh = TriMesh(SPHERE.vertices * scale + shift * scale, SPHERE.faces)
    write_mesh(mesh, tmp_path / f"m{suffix}")
    back = read_mesh(tmp_path / f"m{suffix}")
    assert np.array_equal(back.vertices, mesh.vertices) and np.array_equal(back.faces, mesh.faces)


@pytest.fixture(scope="module", autouse=True)
def _corpus(tmp_path_factory):
    _CORPUS.update(_valid_files(tmp_path_factory.mktemp("corpus")))


_CORPUS: dict[str, bytes] = {}
