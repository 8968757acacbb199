"""Tests of gmds_core.io.mesh_io: a corpus of small broken files, round trips and the real data."""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np
import pytest

from gmds_core.io import mesh_io, mesh_obj, mesh_write
from gmds_core.errors import MeshError, MeshWarning
from gmds_core.io.mesh_io import check_mesh, mesh_summary, read_mesh, write_mesh
from gmds_core.mesh import TriMesh

# Any MeshWarning that a test does not expect with pytest.warns fails that test.
pytestmark = pytest.mark.filterwarnings("error::gmds_core.errors.MeshWarning")

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
needs_data = pytest.mark.skipif(not DATA.is_dir(), reason="../shared/data is not present")

TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
# a tetrahedron: closed, genus 0, 4 vertices, 4 faces, outward normals
TETRA_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(content, str):
        path.write_text(content)
    else:
        path.write_bytes(content)
    return path


def obj_text(vertices, faces, extra: str = "") -> str:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(vertices, float).tolist()]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in faces]
    return "\n".join(lines) + "\n" + extra


def assert_error(path: Path, *fragments: str, **kwargs) -> MeshError:
    """read_mesh(path) raises a MeshError naming the file and containing every fragment."""
    with pytest.raises(MeshError) as info:
        read_mesh(path, **kwargs)
    message = str(info.value)
    assert path.name in message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return info.value


def torus(n_major: int = 8, n_minor: int = 6) -> TriMesh:
    u, v = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a, b = 2 * np.pi * u.ravel() / n_major, 2 * np.pi * v.ravel() / n_minor
    vertices = np.stack([(3 + np.cos(b)) * np.cos(a), (3 + np.cos(b)) * np.sin(a), np.sin(b)], 1)

    def vid(i, j):
        return (i % n_major) * n_minor + (j % n_minor)

    faces = []
    for i in range(n_major):
        for j in range(n_minor):
            faces += [(vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)),
                      (vid(i, j), vid(i + 1, j + 1), vid(i, j + 1))]
    return TriMesh(vertices, np.array(faces), name="torus")


# ============================================================================ file-level errors
def test_missing_file(tmp_path):
    assert_error(tmp_path / "nothere.obj", "file not found", "Check the path")


@pytest.mark.parametrize("name", ["empty.obj", "empty.off", "empty.ply", "empty.stl"])
def test_empty_file(tmp_path, name):
    assert_error(write(tmp_path, name, ""), "empty")


def test_whitespace_only_file_is_empty(tmp_path):
    assert_error(write(tmp_path, "blank.obj", "\n  \n\t\n"), "empty")


@pytest.mark.parametrize("name", ["mesh.xyz", "mesh", "mesh.obj.bak"])
def test_unknown_extension(tmp_path, name):
    assert_error(write(tmp_path, name, TRIANGLE_OBJ), "unknown mesh file type", ".obj, .off")


def test_extension_is_case_insensitive(tmp_path):
    mesh = read_mesh(write(tmp_path, "TRI.OBJ", TRIANGLE_OBJ))
    assert mesh.n_faces == 1


def test_folder_is_not_a_file(tmp_path):
    (tmp_path / "dir.obj").mkdir()
    assert_error(tmp_path / "dir.obj", "is a folder")


GARBAGE = bytes(np.random.default_rng(0).integers(0, 256, 2000, dtype=np.uint8))


@pytest.mark.parametrize("name, fragment", [
    ("garbage.obj", "binary file"),
    ("garbage.off", "binary file"),
    ("garbage.ply", "does not start with 'ply'"),
    ("garbage.stl", "neither a binary STL"),
])
def test_binary_garbage(tmp_path, name, fragment):
    assert_error(write(tmp_path, name, GARBAGE), fragment)


def test_text_that_is_not_obj(tmp_path):
    assert_error(write(tmp_path, "notes.obj", "hello world\nthis is not a mesh\n"),
                 "no OBJ data")


# ============================================================================== OBJ contents
def test_one_triangle_loads_cleanly(tmp_path):
    mesh = read_mesh(write(tmp_path, "tri.obj", TRIANGLE_OBJ))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert mesh.name == "tri.obj"
    assert not mesh.has_uv
    assert check_mesh(mesh) == []


def test_truncated_obj_face(tmp_path):
    path = write(tmp_path, "cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2")
    assert_error(path, "line 4", "at least 3 corners", "truncated")


def test_truncated_obj_vertex(tmp_path):
    path = write(tmp_path, "cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1")
    assert_error(path, "line 3", "three numbers")


def test_obj_face_refers_to_missing_vertex(tmp_path):
    path = write(tmp_path, "short.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    assert_error(path, "line 4", "refers to vertex 4", "only 3 vertices")


def test_obj_non_numeric_corner(tmp_path):
    path = write(tmp_path, "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n")
    assert_error(path, "line 4", "not an index")


def test_obj_index_zero_is_invalid(tmp_path):
    path = write(tmp_path, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    assert_error(path, "line 4", "index 0 is invalid", "0-based")


def test_obj_vt_index_zero_is_invalid(tmp_path):
    path = write(tmp_path, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/0 2/1 3/1\n")
    assert_error(path, "line 5", "index 0 is invalid")


def test_obj_negative_indices_are_relative(tmp_path):
    # -1 is the last vertex defined *before* the face line, so the same text means
    # different vertices at different places in the file
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf -3/-3 -2/-2 -1/-1\n"
            "v 1 1 0\nvt 1 1\nf -3/-3 -1/-1 -2/-2\n")
    mesh = read_mesh(write(tmp_path, "rel.obj", text))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [1, 3, 2]])
    np.testing.assert_array_equal(mesh.face_uv, [[0, 1, 2], [1, 3, 2]])


def test_obj_relative_index_before_start(tmp_path):
    path = write(tmp_path, "rel.obj", "v 0 0 0\nv 1 0 0\nf -3 -2 -1\nv 0 1 0\n")
    assert_error(path, "line 3", "points before the first vertex", "2 defined so far")


def test_obj_relative_and_absolute_agree(tmp_path):
    relative = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf -4 -3 -2\nf -3 -1 -2\n"
    absolute = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
    a = read_mesh(write(tmp_path, "rel.obj", relative))
    b = read_mesh(write(tmp_path, "abs.obj", absolute))
    np.testing.assert_array_equal(a.faces, b.faces)


def test_obj_quads_are_fan_triangulated_with_warning(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n"
    with pytest.warns(MeshWarning, match=r"triangulated 2 non-triangle faces \(2 with 4 corners"):
        mesh = read_mesh(write(tmp_path, "quads.obj", text))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])


def test_obj_pentagon_is_fan_triangulated(tmp_path):
    angles = 2 * np.pi * np.arange(5) / 5
    vertices = np.stack([np.cos(angles), np.sin(angles), np.zeros(5)], 1)
    path = write(tmp_path, "penta.obj", obj_text(vertices, [[0, 1, 2, 3, 4]]))
    with pytest.warns(MeshWarning, match="1 with 5 corners"):
        mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    assert mesh.area == pytest.approx(2.5 * np.sin(2 * np.pi / 5))


def test_obj_polygon_uvs_follow_the_fan(tmp_path):
    text = ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/4 2/3 3/2 4/1\n")
    with pytest.warns(MeshWarning, match="triangulated"):
        mesh = read_mesh(write(tmp_path, "quad_uv.obj", text))
    np.testing.assert_array_equal(mesh.face_uv, [[3, 2, 1], [3, 1, 0]])


def test_obj_keeps_uv_per_corner_as_written(tmp_path):
    # 4 vertices, 5 vt (a seam): the vt indices must come back unchanged
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
            "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.5 0\n"
            "f 1/1/1 2/2/1 3/3/1\nf 2/5/1 4/4/1 3/3/1\nvn 0 0 1\n")
    mesh = read_mesh(write(tmp_path, "uv.obj", text))
    np.testing.assert_array_equal(mesh.face_uv, [[0, 1, 2], [4, 3, 2]])
    np.testing.assert_array_equal(mesh.uv[4], [0.5, 0.5])
    assert mesh.uv.shape == (5, 2)
    assert mesh.texture_path is None


def test_obj_v_slash_slash_vn_has_no_uv(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"
    mesh = read_mesh(write(tmp_path, "vn.obj", text))
    assert not mesh.has_uv
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


def test_obj_faces_with_and_without_uv_drop_uvs_with_warning(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 2 4 3\n"
    with pytest.warns(MeshWarning, match="1 faces have no texture coordinates"):
        mesh = read_mesh(write(tmp_path, "mixed.obj", text))
    assert not mesh.has_uv


def test_obj_tolerates_tabs_indentation_comments_and_crlf(tmp_path):
    text = ("# comment\r\n\tv\t0 0 0\r\n  v 1 0 0 # trailing\r\nv 0 1 0 1.0\r\n"
            "g group\r\ns off\r\nf 1 2 \\\r\n 3\r\n")
    mesh = read_mesh(write(tmp_path, "messy.obj", text))
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


def test_obj_point_cloud_has_no_faces(tmp_path):
    assert_error(write(tmp_path, "cloud.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
                 "no faces", "point cloud")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_obj_non_finite_coordinate(tmp_path, value):
    path = write(tmp_path, "nan.obj", f"v 0 0 0\nv 1 {value} 0\nv 0 1 0\nf 1 2 3\n")
    assert_error(path, "NaN or infinite", "0-based ids 1")


def test_fast_and_general_obj_face_parsers_agree(tmp_path):
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
            "f 1/1/1 2/2/1 3/3/1\nf 2/2/1 4/1/1 3/3/1\n")
    lines = mesh_obj._ObjLines.scan(text)
    fast = mesh_obj._obj_faces_fast(lines)
    general = mesh_obj._obj_faces(Path("x.obj"), lines)
    assert fast is not None
    for a, b in zip(fast[:3], general[:3]):
        np.testing.assert_array_equal(a, b)


# ============================================================================== OBJ materials
def test_obj_texture_from_mtl(tmp_path):
    (tmp_path / "tex").mkdir()
    (tmp_path / "tex" / "skin.png").write_bytes(b"\x89PNG fake")
    write(tmp_path, "mat.mtl", "newmtl other\nKd 1 0 0\nnewmtl skin\nmap_Kd -s 1 1 1 tex/skin.png\n")
    text = "mtllib mat.mtl\nusemtl skin\n" + TRIANGLE_OBJ.replace("f 1 2 3", "vt 0 0\nf 1/1 2/1 3/1")
    mesh = read_mesh(write(tmp_path, "textured.obj", text))
    assert Path(mesh.texture_path) == (tmp_path / "tex" / "skin.png").resolve()
    assert Path(mesh.texture_path).is_absolute()


def test_obj_missing_mtl_is_a_warning(tmp_path):
    text = "mtllib gone.mtl\n" + TRIANGLE_OBJ.replace("f 1 2 3", "vt 0 0\nf 1/1 2/1 3/1")
    with pytest.warns(MeshWarning, match="material library 'gone.mtl' not found"):
        mesh = read_mesh(write(tmp_path, "nomtl.obj", text))
    assert mesh.has_uv and mesh.texture_path is None


def test_obj_missing_texture_image_is_a_warning(tmp_path):
    write(tmp_path, "m.mtl", "newmtl a\nmap_Kd lost.png\n")
    text = "mtllib m.mtl\nusemtl a\n" + TRIANGLE_OBJ.replace("f 1 2 3", "vt 0 0\nf 1/1 2/1 3/1")
    with pytest.warns(MeshWarning, match="texture image 'lost.png'"):
        mesh = read_mesh(write(tmp_path, "noimg.obj", text))
    assert mesh.texture_path is None


def test_obj_without_mtl_finds_image_named_like_it(tmp_path):
    (tmp_path / "cow_texture.png").write_bytes(b"fake")
    (tmp_path / "unrelated.png").write_bytes(b"fake")
    text = TRIANGLE_OBJ.replace("f 1 2 3", "vt 0 0\nf 1/1 2/1 3/1")
    mesh = read_mesh(write(tmp_path, "cow_triangulated.obj", text))
    assert Path(mesh.texture_path).name == "cow_texture.png"


# ============================================================================ OFF, PLY, STL
def test_off_reads_and_triangulates(tmp_path):
    text = "OFF\n# a comment\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n"
    with pytest.warns(MeshWarning, match="1 with 4 corners"):
        mesh = read_mesh(write(tmp_path, "quad.off", text))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])


def test_off_counts_on_the_header_line(tmp_path):
    mesh = read_mesh(write(tmp_path, "one.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    assert mesh.n_faces == 1


def test_off_header_declares_too_many(tmp_path):
    path = write(tmp_path, "wrong.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert_error(path, "declares 4 vertices and 1 faces", "only 4 data lines")


def test_off_header_declares_too_few(tmp_path):
    path = write(tmp_path, "wrong.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n")
    assert_error(path, "declares 3 vertices and 1 faces", "line 7 is extra")


def test_off_header_vertex_count_off_by_one(tmp_path):
    # one vertex too few declared: a vertex line is read as a face
    path = write(tmp_path, "wrong.off", "OFF\n2 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert_error(path, "line 5", "is not a face", "vertex count may be wrong")


def test_off_without_header(tmp_path):
    assert_error(write(tmp_path, "nohead.off", "3 1 0\n0 0 0\n"), "does not start with an OFF header")


def test_off_index_out_of_range(tmp_path):
    path = write(tmp_path, "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    assert_error(path, "face indices out of range", "3 vertices")


def test_off_nan(tmp_path):
    path = write(tmp_path, "nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")
    assert_error(path, "NaN or infinite")


PLY_HEADER = ("ply\nformat {fmt} 1.0\nelement vertex {m}\nproperty float x\nproperty float y\n"
              "property float z\nelement face {f}\nproperty list uchar int vertex_indices\n"
              "end_header\n")


def test_ply_ascii_with_polygons(tmp_path):
    text = PLY_HEADER.format(fmt="ascii", m=5, f=2) + (
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n")
    with pytest.warns(MeshWarning, match="1 with 4 corners"):
        mesh = read_mesh(write(tmp_path, "poly.ply", text))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])


@pytest.mark.parametrize("order, fmt", [("<", "binary_little_endian"), (">", "binary_big_endian")])
def test_ply_binary_both_byte_orders(tmp_path, order, fmt):
    body = np.asarray(TETRA_V, dtype=order + "f4").tobytes()
    body += b"".join(struct.pack(order + "B3i", 3, *face) for face in TETRA_F.tolist())
    path = write(tmp_path, "tet.ply", PLY_HEADER.format(fmt=fmt, m=4, f=4).encode() + body)
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.vertices, TETRA_V)
    np.testing.assert_array_equal(mesh.faces, TETRA_F)


def test_ply_binary_mixed_polygon_sizes(tmp_path):
    body = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], "<f4").tobytes()
    body += struct.pack("<B4i", 4, 0, 1, 2, 3) + struct.pack("<B3i", 3, 1, 4, 2)
    path = write(tmp_path, "mixed.ply",
                 PLY_HEADER.format(fmt="binary_little_endian", m=5, f=2).encode() + body)
    with pytest.warns(MeshWarning, match="triangulated 1"):
        mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])


def test_ply_truncated(tmp_path):
    body = np.asarray(TETRA_V, dtype="<f4").tobytes()[:-5]
    path = write(tmp_path, "cut.ply",
                 PLY_HEADER.format(fmt="binary_little_endian", m=4, f=4).encode() + body)
    assert_error(path, "shorter than its header declares")


def test_stl_binary_merges_equal_corners_in_order_of_appearance(tmp_path):
    corners = TETRA_V[TETRA_F]
    records = b"".join(struct.pack("<3f", 0, 0, 0) + corners[i].astype("<f4").tobytes() + b"\0\0"
                       for i in range(len(corners)))
    path = write(tmp_path, "tet.stl", b"solid but binary".ljust(80, b" ")
                 + struct.pack("<I", len(corners)) + records)
    mesh = read_mesh(path)
    assert mesh.n_vertices == 4
    first_seen = [0, 2, 1, 3]  # order in which the corners of TETRA_F appear
    np.testing.assert_array_equal(mesh.vertices, TETRA_V[first_seen])
    np.testing.assert_array_equal(mesh.vertices[mesh.faces], corners)


def test_stl_ascii(tmp_path):
    facets = "".join(
        "facet normal 0 0 0\n outer loop\n" + "".join(f"  vertex {x} {y} {z}\n" for x, y, z in tri)
        + " endloop\nendfacet\n" for tri in TETRA_V[TETRA_F].tolist())
    mesh = read_mesh(write(tmp_path, "tet.stl", f"solid tet\n{facets}endsolid tet\n"))
    assert (mesh.n_vertices, mesh.n_faces) == (4, 4)
    assert mesh_summary(mesh).endswith("closed, genus 0")


# ============================================================================== repair policy
def test_repeated_index_face_is_dropped_with_warning(tmp_path):
    text = TRIANGLE_OBJ + "f 1 2 2\n"
    with pytest.warns(MeshWarning, match="1 degenerate faces .1 repeat a vertex index"):
        mesh = read_mesh(write(tmp_path, "rep.obj", text))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


def test_zero_area_face_is_dropped_and_ids_kept(tmp_path):
    # vertex 4 lies on the segment 1-2: face (1, 2, 4) is flat; vertex 4 then is unused
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.5 0 0\nf 1 2 3\nf 1 2 4\n"
    path = write(tmp_path, "flat.obj", text)
    with pytest.warns(MeshWarning) as record:
        mesh = read_mesh(path)
    messages = " | ".join(str(w.message) for w in record)
    assert "0 repeat a vertex index, 1 have zero area" in messages
    assert "vertex ids are unchanged" in messages
    assert "1 vertices are used by no face" in messages
    assert mesh.n_vertices == 4
    np.testing.assert_array_equal(mesh.vertices[3], [0.5, 0, 0])


def test_degenerate_face_with_repair_false_is_an_error(tmp_path):
    path = write(tmp_path, "rep.obj", TRIANGLE_OBJ + "f 1 2 2\n")
    assert_error(path, "degenerate faces", "repair=True", repair=False)


def test_only_degenerate_faces_is_an_error(tmp_path):
    path = write(tmp_path, "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    assert_error(path, "all faces are degenerate")


def test_unreferenced_vertex_is_kept_with_warning(tmp_path):
    path = write(tmp_path, "extra.obj", "v 9 9 9\n" + TRIANGLE_OBJ.replace("f 1 2 3", "f 2 3 4"))
    with pytest.warns(MeshWarning, match=r"1 vertices are used by no face \(0-based ids 0\)"):
        mesh = read_mesh(path)
    assert mesh.n_vertices == 4
    np.testing.assert_array_equal(mesh.vertices[0], [9, 9, 9])
    np.testing.assert_array_equal(mesh.faces, [[1, 2, 3]])


def test_unreferenced_vertex_with_repair_false_is_an_error(tmp_path):
    path = write(tmp_path, "extra.obj", TRIANGLE_OBJ + "v 9 9 9\n")
    assert_error(path, "used by no face", repair=False)


def write_two_components(tmp_path) -> Path:
    # a triangle (vertices 0-2, written first) and a tetrahedron (vertices 3-6)
    text = "v 5 0 0\nv 6 0 0\nv 5 1 0\n" + "".join(
        f"v {x} {y} {z}\n" for x, y, z in TETRA_V.tolist())
    text += "f 1 2 3\n" + "".join("f " + " ".join(str(i + 4) for i in f) + "\n"
                                  for f in TETRA_F.tolist())
    return write(tmp_path, "two.obj", text)


def test_two_components_is_an_error(tmp_path):
    path = write_two_components(tmp_path)
    assert_error(path, "2 connected components", "4 vertices/4 faces, 3 vertices/1 faces",
                 "largest_component=True", "--largest-component")


def test_two_components_keep_largest(tmp_path):
    path = write_two_components(tmp_path)
    with pytest.warns(MeshWarning, match="kept only the largest, so vertex ids were renumbered"):
        mesh = read_mesh(path, largest_component=True)
    np.testing.assert_array_equal(mesh.vertices, TETRA_V)
    np.testing.assert_array_equal(mesh.faces, TETRA_F)


def test_largest_component_keeps_uvs_consistent(tmp_path):
    text = ("v 5 0 0\nv 6 0 0\nv 5 1 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
            "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
            "f 1/1 2/2 3/3\nf 4/1 5/2 6/3\nf 5/2 7/4 6/3\n")
    with pytest.warns(MeshWarning, match="renumbered"):
        mesh = read_mesh(write(tmp_path, "uvparts.obj", text), largest_component=True)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [1, 3, 2]])
    np.testing.assert_array_equal(mesh.uv[mesh.face_uv], [[[0, 0], [1, 0], [0, 1]],
                                                          [[1, 0], [1, 1], [0, 1]]])


def write_fin(tmp_path) -> Path:
    # three triangles sharing the edge 1-2
    text = "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n"
    return write(tmp_path, "fin.obj", text)


def test_non_manifold_edge_loads_with_warning(tmp_path):
    with pytest.warns(MeshWarning, match="1 non-manifold edges"):
        mesh = read_mesh(write_fin(tmp_path))
    assert mesh.n_faces == 3
    assert "genus undefined" in mesh_summary(mesh)


def test_non_manifold_edge_with_repair_false_is_an_error(tmp_path):
    assert_error(write_fin(tmp_path), "non-manifold", repair=False)


def write_bowtie(tmp_path) -> Path:
    # two triangles that touch at vertex 1 alone, and a strip whose boundary vertices are manifold
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nv 2 0 0\nv 2 1 0\n"
            "f 1 2 3\nf 1 4 5\nf 2 6 7\nf 2 7 3\n")
    return write(tmp_path, "bowtie.obj", text)


def test_bowtie_vertex_loads_with_a_warning_naming_it(tmp_path):
    with pytest.warns(MeshWarning, match=r"1 bow-tie vertices.*0-based ids 0\)"):
        mesh = read_mesh(write_bowtie(tmp_path))
    assert mesh.n_faces == 4
    assert any("bow-tie" in problem for problem in check_mesh(mesh))


def test_bowtie_vertex_with_repair_false_is_an_error_with_advice(tmp_path):
    assert_error(write_bowtie(tmp_path), "bow-tie", "Split each into one vertex a fan", repair=False)


def test_manifold_meshes_and_fins_have_no_bowtie_vertices(tmp_path):
    from gmds_core.io.mesh_checks import _bowtie_vertices
    from gmds_core.shapes import humanoid

    assert len(_bowtie_vertices(humanoid(0.0, resolution=2))) == 0  # closed
    strip = TriMesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]), np.array([[0, 1, 2], [1, 3, 2]]))
    assert len(_bowtie_vertices(strip)) == 0  # every vertex on the boundary, one fan each
    with pytest.warns(MeshWarning):
        fin = read_mesh(write_fin(tmp_path))
    assert len(_bowtie_vertices(fin)) == 0  # a non-manifold edge is reported as such, not as bow-ties


# ======================================================================= check and summary
def test_check_mesh_lists_every_problem():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5], [7, 7, 7], [8, 7, 7],
                         [7, 8, 7], [np.nan, 0, 0]])
    faces = np.array([[0, 1, 2], [0, 1, 1], [4, 5, 6]])
    problems = check_mesh(TriMesh(vertices, faces))
    text = " | ".join(problems)
    assert len(problems) == 4
    for fragment in ["NaN or infinite", "1 degenerate faces", "2 vertices are used by no face",
                     "2 connected components"]:
        assert fragment in text


def test_check_mesh_without_faces():
    assert check_mesh(TriMesh(TETRA_V, np.zeros((0, 3), int))) == [
        "no faces (a point cloud, not a surface)"]


def test_summary_of_closed_and_open_meshes():
    tetra = TriMesh(TETRA_V, TETRA_F, name="tet")
    assert mesh_summary(tetra) == (
        "tet: 4 vertices, 4 faces, area 2.366, 0 boundary loops, 1 component, closed, genus 0")
    assert mesh_summary(torus()).endswith("0 boundary loops, 1 component, closed, genus 1")
    open_torus = TriMesh(torus().vertices, torus().faces[2:], name="cut")
    assert mesh_summary(open_torus).endswith("1 boundary loop, 1 component, open, genus 1")
    triangle = TriMesh(TETRA_V[:3], [[0, 1, 2]], name="tri")
    assert mesh_summary(triangle).endswith("1 boundary loop, 1 component, open, genus 0")


# ================================================================================ round trips
def textured_mesh(tmp_path) -> TriMesh:
    image = tmp_path / "src" / "grid.png"
    image.parent.mkdir()
    image.write_bytes(b"\x89PNG not really")
    rng = np.random.default_rng(1)
    vertices = TETRA_V + rng.normal(scale=1e-3, size=TETRA_V.shape)  # awkward decimals
    uv = rng.random((6, 2))
    face_uv = np.array([[0, 1, 2], [0, 2, 3], [4, 1, 3], [5, 3, 1]])
    return TriMesh(vertices, TETRA_F, uv, face_uv, str(image), name="tet")


def test_obj_round_trip_with_uvs_and_texture(tmp_path):
    mesh = textured_mesh(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    write_mesh(mesh, out / "tet.obj")
    back = read_mesh(out / "tet.obj")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)  # exact: shortest repr
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_array_equal(back.uv, mesh.uv)
    np.testing.assert_array_equal(back.face_uv, mesh.face_uv)
    assert (out / "tet.mtl").is_file()
    assert Path(back.texture_path) == (out / "grid.png").resolve()
    assert Path(back.texture_path).read_bytes() == Path(mesh.texture_path).read_bytes()


def test_obj_texture_in_the_destination_folder_is_referenced_not_copied(tmp_path):
    mesh = textured_mesh(tmp_path)
    write_mesh(mesh, tmp_path / "src" / "tet.obj")
    assert sorted(p.name for p in (tmp_path / "src").iterdir()) == ["grid.png", "tet.mtl",
                                                                    "tet.obj"]
    assert Path(read_mesh(tmp_path / "src" / "tet.obj").texture_path).name == "grid.png"


def test_obj_texture_name_clash_is_not_overwritten(tmp_path):
    mesh = textured_mesh(tmp_path)
    (tmp_path / "grid.png").write_bytes(b"someone else's image")
    write_mesh(mesh, tmp_path / "tet.obj")
    assert (tmp_path / "grid.png").read_bytes() == b"someone else's image"
    assert Path(read_mesh(tmp_path / "tet.obj").texture_path).name == "tet_texture.png"


def test_write_with_missing_texture_warns(tmp_path):
    mesh = TriMesh(TETRA_V, TETRA_F, texture_path=str(tmp_path / "gone.png"))
    with pytest.warns(MeshWarning, match="not found; the OBJ is written without a material"):
        write_mesh(mesh, tmp_path / "tet.obj")
    assert not (tmp_path / "tet.mtl").exists()
    assert read_mesh(tmp_path / "tet.obj").n_faces == 4


@pytest.mark.parametrize("suffix", [".obj", ".off", ".ply", ".OFF"])
def test_round_trip_keeps_vertices_faces_and_order(tmp_path, suffix):
    rng = np.random.default_rng(2)
    mesh = torus(10, 7)
    order = rng.permutation(mesh.n_vertices)  # a vertex order no writer could invent
    inverse = np.argsort(order)
    shuffled = TriMesh(mesh.vertices[order] * np.pi, inverse[mesh.faces], name="t")
    write_mesh(shuffled, tmp_path / f"t{suffix}")
    back = read_mesh(tmp_path / f"t{suffix}")
    np.testing.assert_array_equal(back.vertices, shuffled.vertices)
    np.testing.assert_array_equal(back.faces, shuffled.faces)


def test_write_is_atomic_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / "tet.off"
    path.write_text("old content")
    write_mesh(TriMesh(TETRA_V, TETRA_F), path)
    assert read_mesh(path).n_faces == 4
    assert sorted(os.listdir(tmp_path)) == ["tet.off"]


def test_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "tet.off"
    path.write_text("old content")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(mesh_write.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_mesh(TriMesh(TETRA_V, TETRA_F), path)
    assert path.read_text() == "old content"
    assert sorted(os.listdir(tmp_path)) == ["tet.off"]


@pytest.mark.parametrize("name", ["tet.stl", "tet.xyz"])
def test_write_unsupported_format(tmp_path, name):
    with pytest.raises(MeshError, match=f"{name}.*cannot write"):
        write_mesh(TriMesh(TETRA_V, TETRA_F), tmp_path / name)


def test_write_into_missing_folder(tmp_path):
    with pytest.raises(MeshError, match="destination folder does not exist"):
        write_mesh(TriMesh(TETRA_V, TETRA_F), tmp_path / "nope" / "tet.obj")


# ================================================================================= real data
def first_vertex_line(path: Path) -> list[float]:
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                return [float(x) for x in line.split()[1:4]]
    raise AssertionError("no v line")


@needs_data
def test_real_face_mesh():
    path = DATA / "faces" / "generic_neutral_mesh.obj"
    mesh = read_mesh(path)
    assert (mesh.n_vertices, mesh.n_faces, mesh.n_boundary_loops) == (9409, 18460, 4)
    assert mesh.has_uv and mesh.face_uv.shape == (18460, 3)
    assert mesh.uv.shape == (28911, 2)
    np.testing.assert_array_equal(mesh.vertices[0], first_vertex_line(path))
    assert check_mesh(mesh) == []


@needs_data
def test_real_face_mesh_general_parser_agrees(monkeypatch):
    path = DATA / "faces" / "generic_neutral_mesh.obj"
    fast = read_mesh(path)
    monkeypatch.setattr(mesh_obj, "_obj_faces_fast", lambda lines: None)
    general = read_mesh(path)
    np.testing.assert_array_equal(fast.faces, general.faces)
    np.testing.assert_array_equal(fast.face_uv, general.face_uv)


@needs_data
def test_real_camel_loads_with_non_manifold_and_bowtie_warnings():
    with pytest.warns(MeshWarning) as caught:
        mesh = read_mesh(DATA / "sumner" / "camel-poses" / "camel-reference.obj")
    messages = " ".join(str(w.message) for w in caught)
    assert "26 non-manifold edges" in messages
    assert "3 bow-tie vertices" in messages and "19856, 19870, 21044" in messages
    assert mesh.n_vertices == 21887


@needs_data
def test_real_horse():
    path = DATA / "sumner" / "horse-poses" / "horse-reference.obj"
    mesh = read_mesh(path)
    assert mesh.n_vertices == 8431
    np.testing.assert_array_equal(mesh.vertices[0], first_vertex_line(path))


@needs_data
def test_real_textured_spot():
    (obj,) = sorted((DATA / "textured" / "spot").glob("*.obj"))
    mesh = read_mesh(obj)
    assert mesh.has_uv and mesh.face_uv.shape == (mesh.n_faces, 3)
    assert mesh.texture_path is not None and Path(mesh.texture_path).is_file()
    assert Path(mesh.texture_path).suffix.lower() in mesh_io.IMAGE_SUFFIXES
