"""Read and write triangle-mesh files (OBJ, OFF, PLY, STL), checking them on the way in.

The readers are small hand-written parsers so that the vertex order of the file is kept
exactly (correspondence ground truth is "vertex i of one file is vertex i of another") and
so that every problem can be reported with the file name, the line and a suggestion.

Policy of :func:`read_mesh` (``repair=True``, the default):

=================================  ==========================================================
problem                            what happens
=================================  ==========================================================
missing / unreadable / empty file  :class:`MeshError`
unknown extension                  :class:`MeshError`
no faces (a point cloud)           :class:`MeshError`
NaN or infinite coordinates        :class:`MeshError`
size outside MESH_SIZE_RANGE       :class:`MeshError` (coordinates above 1e15 in magnitude,
                                   or the whole mesh less than 1e-8 across)
face index out of range, OBJ 0     :class:`MeshError`
quads and larger polygons          split into triangle fans, :class:`MeshWarning` with counts
repeated-index / zero-area faces   dropped (vertex order untouched), :class:`MeshWarning`
unreferenced vertices              kept so vertex ids stay valid, :class:`MeshWarning`
non-manifold edges                 accepted as they are, :class:`MeshWarning`
duplicate vertices (same position) kept (ids match the file), :class:`MeshWarning`
inconsistent face orientation      accepted, :class:`MeshWarning` (also in ``repair=False``)
closed surface oriented inward     accepted, :class:`MeshWarning` (also in ``repair=False``)
several connected components       :class:`MeshError`, unless ``largest_component=True``:
                                   then only the largest is kept (ids change), warning
=================================  ==========================================================

With ``repair=False`` the degenerate-face, unreferenced-vertex, non-manifold and
duplicate-vertex cases raise :class:`MeshError` instead. Polygon triangulation is a conversion, not a repair, and happens
in both modes. ``largest_component=True`` is an explicit request and is honoured in both modes.
"""

from __future__ import annotations

import io
import os
import re
import struct
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..errors import MeshError, MeshWarning
from ..mesh import TriMesh
from ..typed import BoolArray, FloatArray, IndexArray

__all__ = [
    "READ_FORMATS",
    "WRITE_FORMATS",
    "check_mesh",
    "mesh_summary",
    "read_mesh",
    "write_mesh",
]

READ_FORMATS = (".obj", ".off", ".ply", ".stl")
"""File extensions :func:`read_mesh` understands (compared case-insensitively)."""

WRITE_FORMATS = (".obj", ".off", ".ply")
"""File extensions :func:`write_mesh` can write (STL cannot keep vertex order)."""

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga", ".tif", ".tiff")

# A face is degenerate when twice its area is at most this times its longest squared edge
# (the sine of its largest angle is below ~1e-12: collinear or coincident corners).
_ZERO_AREA_RTOL = 1e-12
_MAX_LISTED_COMPONENTS = 5

MESH_SIZE_RANGE = (1e-8, 1e15)
"""Smallest bounding-box diagonal and largest coordinate magnitude :func:`read_mesh` accepts.

Matches of a shape scaled by 1e-10 .. 1e17 agree with the unscaled match (the geodesics and
the solver's tolerances are relative); outside that, single-precision distance rows and
absolute floors near 1e-12 break it (docs/robustness.md). The range keeps a factor 100 of
margin on both sides.
"""
# larger than any vertex count a file can mean; stops int64 overflow in corrupted files
_MAX_INDEX = 2**40


# ============================================================================ raw parse result
@dataclass
class _RawMesh:
    """What a parser found, before any checks.

    Attributes
    ----------
    vertices : (M, 3) float
    faces : (F, 3) int
        Triangles, 0-based; polygons are already split into fans.
    n_polygons_split : dict[int, int]
        For each polygon size > 3, how many polygons of that size were split.
    uv : (K, 2) float or None
    face_uv : (F, 3) int or None
    texture_path : str or None
    notes : list of str
        Warnings found while parsing (missing material file, ...).
    """

    vertices: FloatArray
    faces: IndexArray
    n_polygons_split: dict[int, int] = field(default_factory=dict)
    uv: FloatArray | None = None
    face_uv: IndexArray | None = None
    texture_path: str | None = None
    notes: list[str] = field(default_factory=list)


def _error(path: Path, problem: str, advice: str) -> MeshError:
    """A :class:`MeshError` that names the file, the problem and what to do."""
    return MeshError(f"{path}: {problem}. {advice}.")


def _fan(polygon: list[int]) -> list[tuple[int, int, int]]:
    """Triangles (p0, p_i, p_i+1) of a polygon given as a list of corner ids."""
    p0 = polygon[0]
    return [(p0, polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]


def _fan_array(polygons: IndexArray) -> IndexArray:
    """(P, k) polygons of one size -> (P * (k - 2), 3) fan triangles, each polygon's together."""
    p, k = polygons.shape
    first = np.repeat(polygons[:, :1], k - 2, axis=1)
    tris = np.stack([first, polygons[:, 1:-1], polygons[:, 2:]], axis=2)
    return tris.reshape(p * (k - 2), 3)


# ====================================================================================== OBJ
def _read_obj(path: Path, data: bytes) -> _RawMesh:
    """Parse a Wavefront OBJ file (``v``, ``vt``, ``f``, ``mtllib``, ``usemtl``).

    Negative indices are relative to the vertices (or ``vt``) defined so far, as the OBJ
    specification says; index 0 is invalid. Normals, groups, lines and points are ignored.
    Lines are first sorted by keyword, then each kind is converted in bulk; face lines go
    through a fast path when they are all plain triangles, else through a line-by-line parser
    that also splits polygons and reports the line of any problem.
    """
    if b"\0" in data:
        raise _error(path, "is a binary file, not a text OBJ file",
                     "Check that the file is a Wavefront OBJ mesh and was not corrupted")
    text = data.decode("utf-8", errors="replace")
    if "\\\n" in text or "\\\r\n" in text:  # line continuations
        text = text.replace("\\\r\n", " ").replace("\\\n", " ")
    lines = _ObjLines.scan(text)
    if not (lines.v or lines.vt or lines.f or lines.other):
        raise _error(path, "contains no OBJ data (no v, vt or f lines)",
                     "Check that the file is a Wavefront OBJ mesh and not empty or corrupted")
    vertices = _obj_numbers(path, lines.v, lines.v_lineno, 3, "a vertex needs three numbers x y z")
    uvs = _obj_numbers(path, lines.vt, lines.vt_lineno, 2, "a texture coordinate needs numbers u v")
    faces = _obj_faces_fast(lines)
    if faces is None:
        faces = _obj_faces(path, lines)
    tri_v, tri_vt, tri_line, split = faces

    if len(tri_v) and tri_v.max() >= len(vertices):
        tri = int(np.argmax(tri_v.max(axis=1) >= len(vertices)))
        raise _error(path, f"line {tri_line[tri]}: face refers to vertex {tri_v[tri].max() + 1} "
                     f"but the file defines only {len(vertices)} vertices",
                     "The file is truncated or its face indices are wrong; re-export it")
    raw = _RawMesh(vertices, tri_v, split)
    if tri_vt is None:
        return raw
    if (tri_vt < 0).any():
        n_without = len(np.unique(tri_line[(tri_vt < 0).any(axis=1)]))
        raw.notes.append(f"{path}: {n_without} faces have no texture coordinates; UVs were "
                         "ignored for the whole mesh")
        return raw
    if tri_vt.max() >= len(uvs):
        tri = int(np.argmax(tri_vt.max(axis=1) >= len(uvs)))
        raise _error(path, f"line {tri_line[tri]}: face refers to texture coordinate "
                     f"{tri_vt[tri].max() + 1} but the file defines only {len(uvs)} vt",
                     "The file is truncated or its vt indices are wrong; re-export it")
    raw.uv, raw.face_uv = uvs, tri_vt
    raw.texture_path = _find_texture(path, lines.mtllibs, lines.first_material, raw.notes)
    return raw


@dataclass
class _ObjLines:
    """The ``v``, ``vt`` and ``f`` lines of an OBJ file, each with its 1-based line number."""

    v: list[str] = field(default_factory=list)
    v_lineno: list[int] = field(default_factory=list)
    vt: list[str] = field(default_factory=list)
    vt_lineno: list[int] = field(default_factory=list)
    f: list[str] = field(default_factory=list)
    f_lineno: list[int] = field(default_factory=list)
    mtllibs: list[str] = field(default_factory=list)
    first_material: str | None = None
    other: int = 0  # other known OBJ statements (vn, g, o, s, ...)

    @classmethod
    def scan(cls, text: str) -> _ObjLines:
        """Sort the lines of ``text`` by keyword (a hot loop: the common cases come first)."""
        out = cls()
        add_v, add_v_lineno = out.v.append, out.v_lineno.append
        add_vt, add_vt_lineno = out.vt.append, out.vt_lineno.append
        add_f, add_f_lineno = out.f.append, out.f_lineno.append
        for lineno, line in enumerate(text.splitlines(), start=1):
            head = line[:2]
            if head == "v ":
                add_v(line)
                add_v_lineno(lineno)
            elif head == "f ":
                add_f(line)
                add_f_lineno(lineno)
            elif head == "vt" and line[2:3] in (" ", "\t"):
                add_vt(line)
                add_vt_lineno(lineno)
            elif head == "vn" and line[2:3] in (" ", "\t"):
                out.other += 1
            else:
                out._scan_other(lineno, line)
        return out

    def _scan_other(self, lineno: int, line: str) -> None:
        """A line the fast tests in :meth:`scan` did not sort (indented, tabs, other keys)."""
        parts = line.split(maxsplit=1)
        if not parts or parts[0][0] == "#":
            return
        key = parts[0]
        if key in ("v", "vt", "f"):
            getattr(self, key).append(line)
            getattr(self, key + "_lineno").append(lineno)
        elif key == "mtllib":
            self.mtllibs.append(line.strip()[len("mtllib"):].strip())
        elif key == "usemtl":
            if self.first_material is None:
                self.first_material = line.strip()[len("usemtl"):].strip()
        elif key in _OBJ_OTHER_KEYWORDS:
            self.other += 1

    def defined_before_faces(self) -> tuple[IndexArray, IndexArray]:
        """(F,) int twice: how many ``v`` and ``vt`` come before each ``f`` line."""
        f_lineno = np.asarray(self.f_lineno)
        return (np.searchsorted(np.asarray(self.v_lineno), f_lineno),
                np.searchsorted(np.asarray(self.vt_lineno), f_lineno))


_OBJ_OTHER_KEYWORDS = frozenset(
    ["vn", "vp", "g", "o", "s", "l", "p", "mg", "usemap", "maplib", "cstype", "deg", "curv",
     "surf", "end"])


def _obj_numbers(path: Path, lines: list[str], linenos: list[int], width: int,
                 problem: str) -> FloatArray:
    """(N, width) float: the numbers after the keyword of ``v`` or ``vt`` lines.

    A ``vt`` with only u gets v = 0; extra numbers (w, colours) are ignored.
    """
    if not lines:
        return np.zeros((0, width))
    try:
        return np.loadtxt(lines, usecols=range(1, width + 1), comments="#", ndmin=2,
                          dtype=np.float64)
    except ValueError:
        pass  # some line is short or not numeric: find it, or pad a lone u
    rows = []
    for line, lineno in zip(lines, linenos):
        values = line.split("#", 1)[0].split()[1:width + 1]
        if width == 2 and len(values) == 1:
            values.append("0")
        try:
            if len(values) < width:
                raise ValueError
            rows.append([float(x) for x in values])
        except ValueError:
            shown = line.strip()[:60]
            raise _error(path, f"line {lineno} ({shown!r}): {problem}",
                         "The file may be truncated or corrupted; re-export it") from None
    return np.array(rows, dtype=np.float64)


# corner formats of all-triangle OBJ files: first corner's slashes -> (regex, ints per corner)
_OBJ_CORNER_FORMATS = {
    "": (r"\d+", 1),  # v
    "/": (r"\d+/\d+", 2),  # v/vt
    "//": (r"\d+/\d+/\d+", 3),  # v/vt/vn
    "///": (r"\d+//\d+", 2),  # v//vn (marked "///" below)
}

_FaceTable = tuple[IndexArray, IndexArray | None, IndexArray, dict[int, int]]


def _obj_faces_fast(lines: _ObjLines) -> _FaceTable | None:
    """Faces of an OBJ whose face lines are all triangles in one plain corner format.

    This covers almost every file and is several times faster than :func:`_obj_faces`,
    which it returns the same as. Returns None (so that the general parser runs) for
    anything else: polygons, relative or zero indices, mixed formats, comments on face lines.
    """
    if not lines.f:
        return None
    first = lines.f[0].split()
    if len(first) != 4:
        return None
    slashes = "///" if "//" in first[1] else "/" * first[1].count("/")
    if slashes not in _OBJ_CORNER_FORMATS:
        return None
    corner, per_corner = _OBJ_CORNER_FORMATS[slashes]
    block = "\n".join(lines.f) + "\n"
    if re.fullmatch(rf"(?:f[ \t]+{corner}[ \t]+{corner}[ \t]+{corner}[ \t]*\n)+", block) is None:
        return None
    try:
        table = np.loadtxt(io.StringIO(block.replace("/", " ")), usecols=range(1, 1 + 3 * per_corner),
                           comments=None, ndmin=2, dtype=np.int64) - 1
    except (ValueError, OverflowError):
        return None  # an index too large for int64: the general parser names its line
    tri_v = table[:, 0::per_corner]
    tri_vt = table[:, 1::per_corner] if slashes in ("/", "//") else None
    if tri_v.min() < 0 or (tri_vt is not None and tri_vt.min() < 0):
        return None  # an index 0: let the general parser report its line
    return tri_v, tri_vt, np.asarray(lines.f_lineno, dtype=np.int64), {}


class _BadLine(Exception):
    """A problem with one OBJ line: (problem, advice)."""


def _obj_faces(path: Path, lines: _ObjLines) -> _FaceTable:
    """Faces of any OBJ, line by line: polygons are split into fans, indices resolved.

    Returns
    -------
    tri_v : (F, 3) int
        0-based vertex index of each triangle corner.
    tri_vt : (F, 3) int or None
        0-based ``vt`` index of each corner, -1 where a face has none; None if no face has.
    tri_line : (F,) int
        Line number each triangle comes from.
    split : dict
        Polygon size -> how many polygons of that size were split.
    """
    tri_v: list[list[int] | tuple[int, int, int]] = []  # 1-based, as in the file
    tri_vt: list[list[int] | tuple[int, int, int]] = []
    tri_line: list[int] = []
    split: dict[int, int] = {}
    any_uv = False
    n_v_before, n_vt_before = lines.defined_before_faces()
    for line, lineno, n_v, n_vt in zip(lines.f, lines.f_lineno, n_v_before.tolist(),
                                       n_vt_before.tolist()):
        try:
            poly_v, poly_vt = _obj_face_indices(line, n_v, n_vt)
        except _BadLine as exc:
            shown = line.strip()
            shown = shown if len(shown) <= 60 else shown[:57] + "..."
            problem, advice = exc.args
            raise _error(path, f"line {lineno} ({shown!r}): {problem}", advice) from None
        if poly_vt is None:
            poly_vt = [0] * len(poly_v)  # becomes -1: this face has no UV
        else:
            any_uv = True
        if len(poly_v) == 3:
            tri_v.append(poly_v)
            tri_vt.append(poly_vt)
            tri_line.append(lineno)
        else:
            split[len(poly_v)] = split.get(len(poly_v), 0) + 1
            fan = _fan(poly_v)
            tri_v.extend(fan)
            tri_vt.extend(_fan(poly_vt))
            tri_line.extend([lineno] * len(fan))
    faces = np.asarray(tri_v, dtype=np.int64).reshape(-1, 3) - 1
    face_uv = np.asarray(tri_vt, dtype=np.int64).reshape(-1, 3) - 1 if any_uv else None
    return faces, face_uv, np.asarray(tri_line, dtype=np.int64), split


def _obj_face_indices(line: str, n_v: int, n_vt: int) -> tuple[list[int], list[int] | None]:
    """1-based absolute vertex and vt indices of one ``f`` line (vt None if it has none)."""
    corners = line.split("#", 1)[0].split()[1:]
    if len(corners) < 3:
        raise _BadLine(f"a face needs at least 3 corners, this one has {len(corners)}",
                       "The file may be truncated; re-export it")
    try:  # corners look like v, v/vt, v//vn or v/vt/vn
        fields = [corner.split("/") for corner in corners]
        poly_v = [int(f[0]) for f in fields]
        poly_vt = [int(f[1]) for f in fields if len(f) > 1 and f[1]]
    except ValueError:
        raise _BadLine("a face corner is not an index",
                       "Face corners must look like v, v/vt, v//vn or v/vt/vn") from None
    if max(map(abs, poly_v + poly_vt)) > _MAX_INDEX:
        raise _BadLine(f"face index {max(poly_v + poly_vt, key=abs)} is far beyond any vertex",
                       "The file is corrupted; re-export it")
    poly_v = _absolute_obj_indices(poly_v, n_v, "vertex")
    if len(poly_vt) != len(poly_v):
        return poly_v, None
    return poly_v, _absolute_obj_indices(poly_vt, n_vt, "texture coordinate")


def _absolute_obj_indices(indices: list[int], n_defined: int, what: str) -> list[int]:
    """1-based indices with negative (relative) ones made absolute.

    In OBJ, -1 is the last ``what`` defined *before* the face line, -2 the one before, etc.
    """
    if min(indices) > 0:
        return indices
    out = []
    for i in indices:
        if i == 0:
            raise _BadLine("index 0 is invalid in OBJ (indices start at 1)",
                           "The file was probably written with 0-based indices; add 1 to "
                           "every face index or re-export it")
        if i < 0:
            if -i > n_defined:
                raise _BadLine(f"relative {what} index {i} points before the first {what} "
                               f"({n_defined} defined so far)",
                               "The file is corrupted or truncated; re-export it")
            i += n_defined + 1
        out.append(i)
    return out


def _find_texture(obj_path: Path, mtllibs: list[str], material: str | None,
                  notes: list[str]) -> str | None:
    """Texture image of an OBJ: ``map_Kd`` of its material, else an image named after it.

    Without any ``mtllib`` line, an image next to the OBJ whose name starts with the OBJ's
    name (``spot_texture.png`` for ``spot.obj`` or ``spot_triangulated.obj``) is used.
    Missing material files or images are recorded in ``notes``, never raised.
    """
    folder = obj_path.parent
    if not mtllibs:
        return _guess_texture(obj_path, notes)
    textures: dict[str, str] = {}  # material name -> image path as written
    for entry in mtllibs:
        mtl = _existing(folder, entry) or next(
            (p for p in (_existing(folder, e) for e in entry.split()) if p), None)
        if mtl is None:
            notes.append(f"{obj_path}: material library {entry!r} not found next to the OBJ; "
                         "loaded without a texture")
            continue
        textures.update(_mtl_textures(mtl))
    if not textures:
        return None
    name = material if material in textures else next(iter(textures))
    image = _existing(folder, textures[name])
    if image is None:
        notes.append(f"{obj_path}: texture image {textures[name]!r} (map_Kd of material "
                     f"{name!r}) not found; loaded without a texture")
        return None
    if len(set(textures.values())) > 1:
        notes.append(f"{obj_path}: the materials use {len(set(textures.values()))} texture "
                     f"images; only {image.name} is kept")
    return str(image)


def _existing(folder: Path, written: str) -> Path | None:
    """The file ``written`` in an OBJ/MTL (relative to ``folder``), if it exists."""
    written = written.strip().strip('"')
    if not written:
        return None
    for candidate in (written, written.replace("\\", "/")):
        p = Path(candidate)
        p = p if p.is_absolute() else folder / p
        if p.is_file():
            return p.resolve()
    return None


# map_Kd options and how many arguments each takes (-o/-s/-t take 1 to 3 numbers)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-texres": 1, "-type": 1, "-o": 3, "-s": 3, "-t": 3}


def _mtl_textures(mtl: Path) -> dict[str, str]:
    """Map material name -> ``map_Kd`` image (as written) for an MTL file."""
    out: dict[str, str] = {}
    current = None
    for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "newmtl":
            current = line.strip()[len("newmtl"):].strip()
        elif parts[0] == "map_Kd" and current is not None and len(parts) > 1:
            args = parts[1:]
            i = 0
            while i < len(args) - 1 and args[i] in _MAP_OPTIONS:
                n = _MAP_OPTIONS[args[i]]
                i += 1
                for _ in range(n):
                    if i < len(args) - 1 and (n == 1 or _is_number(args[i])):
                        i += 1
            out[current] = " ".join(args[i:])
    return out


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _guess_texture(obj_path: Path, notes: list[str]) -> str | None:
    """An image beside an OBJ without material file, named like the OBJ (see _find_texture)."""
    stems = {obj_path.stem.lower(), obj_path.stem.split("_")[0].lower()}
    candidates = sorted(
        p for p in obj_path.parent.iterdir()
        if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()
        and any(p.stem.lower() == s or p.stem.lower().startswith(s + "_") for s in stems)
    )
    if not candidates:
        return None
    if len(candidates) > 1:
        notes.append(f"{obj_path}: no material file; {len(candidates)} images could be its "
                     f"texture, using {candidates[0].name}")
    return str(candidates[0].resolve())


# ====================================================================================== OFF
_OFF_HEADER = re.compile(r"(ST)?C?N?(?P<dim>4|n|4n)?OFF")


def _read_off(path: Path, data: bytes) -> _RawMesh:
    """Parse an ASCII OFF file (``OFF``/``COFF``/``NOFF``... header, counts, vertices, faces).

    The counts in the header must match the data lines exactly: a mismatch is reported
    rather than guessed around, because it means the file is truncated or mis-written.
    """
    if b"\0" in data:
        raise _error(path, "is a binary file, not a text OFF file",
                     "Binary OFF is not supported; convert the file to ASCII OFF, OBJ or PLY")
    lines: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
        tokens = line.split("#", 1)[0].split()
        if tokens:
            lines.append((lineno, tokens))
    if not lines:
        raise _error(path, "contains no OFF data", "Check that the file is an OFF mesh")
    header = lines[0][1]
    variant = _OFF_HEADER.fullmatch(header[0]) or _OFF_HEADER.fullmatch(header[0].upper())
    if variant is None:
        raise _error(path, f"does not start with an OFF header (found {header[0]!r})",
                     "Check that the file is an OFF mesh, or give it its right extension")
    if variant.group("dim"):
        raise _error(path, f"header {header[0]!r} is not a 3D OFF variant",
                     "Only 3D meshes are supported; convert the file to 3D OFF, OBJ or PLY")
    if "BINARY" in (t.upper() for t in header[1:]):
        raise _error(path, "is a binary OFF file", "Convert it to ASCII OFF, OBJ or PLY")
    counts_tokens, body = (header[1:], lines[1:]) if len(header) > 1 else (
        (lines[1][1], lines[2:]) if len(lines) > 1 else ([], []))
    try:
        n_vertices, n_faces = int(counts_tokens[0]), int(counts_tokens[1])
        if n_vertices < 0 or n_faces < 0:
            raise ValueError
    except (IndexError, ValueError):
        raise _error(path, "the OFF header has no valid 'vertices faces edges' counts line",
                     "The second line must hold three integers; fix the header") from None
    if len(body) < n_vertices + n_faces:
        raise _error(path, f"the header declares {n_vertices} vertices and {n_faces} faces but "
                     f"only {len(body)} data lines follow",
                     "The header counts are wrong or the file is truncated; fix or re-export it")
    if len(body) > n_vertices + n_faces:
        extra_line = body[n_vertices + n_faces][0]
        raise _error(path, f"the header declares {n_vertices} vertices and {n_faces} faces but "
                     f"{len(body)} data lines follow (line {extra_line} is extra)",
                     "The header counts are wrong; fix them or re-export the file")
    try:
        vertices = np.array([tokens[:3] for _, tokens in body[:n_vertices]], dtype=np.float64)
        if vertices.size == 0:
            vertices = np.zeros((0, 3))
    except ValueError:
        lineno, tokens = next((lineno, tokens) for lineno, tokens in body[:n_vertices]
                              if len(tokens) < 3 or not all(map(_is_number, tokens[:3])))
        raise _error(path, f"line {lineno}: vertex {' '.join(tokens)!r} is not three numbers",
                     "The header counts may be wrong, or the file is corrupted; check it"
                     ) from None
    triangles: list[tuple[int, int, int]] = []
    split: dict[int, int] = {}
    for lineno, tokens in body[n_vertices:]:
        try:
            k = int(tokens[0])
            polygon = [int(t) for t in tokens[1:1 + k]]
            if k < 3 or len(polygon) != k or max(map(abs, polygon)) > _MAX_INDEX:
                raise ValueError
        except ValueError:
            raise _error(path, f"line {lineno}: {' '.join(tokens)!r} is not a face "
                         "'n i1 ... in' with n >= 3", "The header's vertex count may be wrong, "
                         "or the file is corrupted; check the file") from None
        if k == 3:
            triangles.append((polygon[0], polygon[1], polygon[2]))
        else:
            split[k] = split.get(k, 0) + 1
            triangles.extend(_fan(polygon))
    return _RawMesh(vertices, np.asarray(triangles, dtype=np.int64).reshape(-1, 3), split)


# ====================================================================================== PLY
_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


@dataclass
class _PlyProperty:
    name: str
    dtype: str  # value type, e.g. "f4"
    count_dtype: str | None = None  # set for list properties


@dataclass
class _PlyElement:
    name: str
    count: int
    properties: list[_PlyProperty] = field(default_factory=list)


def _read_ply(path: Path, data: bytes) -> _RawMesh:
    """Parse a PLY file (ASCII or binary, either byte order): ``vertex`` x y z and ``face``
    ``vertex_indices`` (or ``vertex_index``); other elements and properties are skipped."""
    elements, encoding, body = _ply_header(path, data)
    values: dict[str, dict[str, object]] = {}
    try:
        if encoding == "ascii":
            tokens = body.split()
            pos = 0
            for element in elements:
                values[element.name], pos = _ply_ascii_element(element, tokens, pos)
        else:
            order = "<" if encoding == "binary_little_endian" else ">"
            pos = 0
            for element in elements:
                values[element.name], pos = _ply_binary_element(element, body, pos, order)
    except (ValueError, IndexError, struct.error):
        raise _error(path, "the PLY data is shorter than its header declares or is not "
                     "numeric", "The file is truncated or corrupted; re-export it") from None
    vertex = values.get("vertex")
    if vertex is None or not all(k in vertex for k in "xyz"):
        raise _error(path, "the PLY file has no vertex element with x, y, z",
                     "Check that the file is a PLY mesh")
    vertices = np.stack([np.asarray(vertex[k], dtype=np.float64) for k in "xyz"], axis=1)
    face = values.get("face", {})
    polygons = face.get("vertex_indices", face.get("vertex_index"))
    if polygons is None:
        return _RawMesh(vertices, np.zeros((0, 3), dtype=np.int64))
    return _RawMesh(vertices, *_triangulate_polygons(path, polygons))


def _ply_header(path: Path, data: bytes) -> tuple[list[_PlyElement], str, bytes]:
    """Elements, encoding and body bytes of a PLY file."""
    if not data.startswith(b"ply"):
        raise _error(path, "does not start with 'ply'", "Check that the file is a PLY mesh")
    end = data.find(b"end_header")
    if end < 0:
        raise _error(path, "the PLY header has no 'end_header' line",
                     "The file is truncated or corrupted; re-export it")
    body_start = data.find(b"\n", end) + 1 or len(data)
    elements: list[_PlyElement] = []
    encoding = None
    for line in data[:end].decode("ascii", errors="replace").splitlines()[1:]:
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info"):
            continue
        try:
            if parts[0] == "format":
                encoding = parts[1]
            elif parts[0] == "element":
                elements.append(_PlyElement(parts[1], int(parts[2])))
            elif parts[0] == "property" and parts[1] == "list":
                elements[-1].properties.append(
                    _PlyProperty(parts[4], _PLY_TYPES[parts[3]], _PLY_TYPES[parts[2]]))
            elif parts[0] == "property":
                elements[-1].properties.append(_PlyProperty(parts[2], _PLY_TYPES[parts[1]]))
        except (IndexError, KeyError, ValueError):
            raise _error(path, f"bad PLY header line {line.strip()!r}",
                         "The file is corrupted; re-export it") from None
    if encoding not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise _error(path, f"unknown PLY format {encoding!r}",
                     "PLY must be ascii, binary_little_endian or binary_big_endian")
    return elements, encoding, data[body_start:]


def _ply_ascii_element(element: _PlyElement, tokens: list[bytes], pos: int
                       ) -> tuple[dict[str, object], int]:
    """Values of one element from ASCII tokens starting at ``pos``; returns the next pos."""
    props = element.properties
    if all(p.count_dtype is None for p in props):
        n = len(props) * element.count
        if pos + n > len(tokens):
            raise ValueError("truncated")
        table = np.array(tokens[pos:pos + n], dtype=np.float64).reshape(element.count, len(props))
        return {p.name: table[:, j] for j, p in enumerate(props)}, pos + n
    out: dict[str, list] = {p.name: [] for p in props}
    for _ in range(element.count):
        for p in props:
            if p.count_dtype is None:
                out[p.name].append(float(tokens[pos]))
                pos += 1
            else:
                k = int(tokens[pos])
                if pos + 1 + k > len(tokens):
                    raise ValueError("truncated")
                out[p.name].append([int(float(t)) for t in tokens[pos + 1:pos + 1 + k]])
                pos += 1 + k
    return out, pos


def _ply_binary_element(element: _PlyElement, body: bytes, pos: int, order: str
                        ) -> tuple[dict[str, object], int]:
    """Values of one element from binary ``body`` at byte ``pos``; returns the next pos."""
    props = element.properties
    if element.count == 0:
        return {p.name: [] for p in props}, pos
    if all(p.count_dtype is None for p in props):
        dtype = np.dtype([(p.name, order + p.dtype) for p in props])
        table = np.frombuffer(body, dtype=dtype, count=element.count, offset=pos)
        return {p.name: table[p.name] for p in props}, pos + dtype.itemsize * element.count
    # Fast path: every list has the length of the first one (all triangles, say).
    fields, first = [], pos
    for p in props:
        if p.count_dtype is None:
            fields.append((p.name, order + p.dtype))
            first += np.dtype(p.dtype).itemsize
        else:
            k = int(np.frombuffer(body, order + p.count_dtype, count=1, offset=first)[0])
            fields += [("n_" + p.name, order + p.count_dtype), (p.name, order + p.dtype, (k,))]
            first += np.dtype(p.count_dtype).itemsize + k * np.dtype(p.dtype).itemsize
    dtype = np.dtype(fields)
    if pos + dtype.itemsize * element.count <= len(body):
        table = np.frombuffer(body, dtype=dtype, count=element.count, offset=pos)
        if all(np.all(table["n_" + p.name] == dtype[p.name].shape[0])
               for p in props if p.count_dtype is not None):
            return {p.name: table[p.name] for p in props}, pos + dtype.itemsize * element.count
    # General path: lists of varying length, read one by one.
    out: dict[str, list] = {p.name: [] for p in props}
    for _ in range(element.count):
        for p in props:
            if p.count_dtype is None:
                out[p.name].append(struct.unpack_from(order + _struct_code(p.dtype), body, pos)[0])
                pos += np.dtype(p.dtype).itemsize
            else:
                (k,) = struct.unpack_from(order + _struct_code(p.count_dtype), body, pos)
                pos += np.dtype(p.count_dtype).itemsize
                out[p.name].append(list(struct.unpack_from(
                    order + str(k) + _struct_code(p.dtype), body, pos)))
                pos += k * np.dtype(p.dtype).itemsize
    return out, pos


def _struct_code(dtype: str) -> str:
    """struct format code of a numpy type string such as 'u1' or 'f8'."""
    return {"i1": "b", "u1": "B", "i2": "h", "u2": "H", "i4": "i", "u4": "I",
            "f4": "f", "f8": "d"}[dtype]


def _triangulate_polygons(path: Path, polygons: object) -> tuple[IndexArray, dict[int, int]]:
    """(F, 3) fan triangles and split counts from an (P, k) array or a list of index lists."""
    if isinstance(polygons, np.ndarray) and polygons.ndim == 2:
        k = polygons.shape[1]
        if k < 3:
            raise _error(path, f"faces have {k} corners", "Faces need at least 3 corners")
        faces = polygons.astype(np.int64)
        return (faces, {}) if k == 3 else (_fan_array(faces), {k: len(faces)})
    triangles: list[tuple[int, int, int]] = []
    split: dict[int, int] = {}
    for polygon in polygons:  # type: ignore[union-attr]
        k = len(polygon)
        if k < 3:
            raise _error(path, f"a face has {k} corners", "Faces need at least 3 corners")
        if k > 3:
            split[k] = split.get(k, 0) + 1
        triangles.extend(_fan([int(i) for i in polygon]))
    return np.asarray(triangles, dtype=np.int64).reshape(-1, 3), split


# ====================================================================================== STL
def _read_stl(path: Path, data: bytes) -> _RawMesh:
    """Parse a binary or ASCII STL file and merge exactly-equal corner positions.

    STL stores each triangle with its own three corners (a "soup"), so there is no vertex
    order to keep: vertices are numbered in order of first appearance after merging
    corners with bit-for-bit equal coordinates.
    """
    n_binary = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
    if len(data) == 84 + 50 * n_binary:
        records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3),
                                                      ("corners", "<f4", (3, 3)),
                                                      ("attr", "<u2")]),
                                count=n_binary, offset=84)
        soup = records["corners"].reshape(-1, 3).astype(np.float64)
    elif data.lstrip()[:5].lower() == b"solid":
        tokens = data.split()
        at = [i for i, t in enumerate(tokens) if t.lower() == b"vertex"]
        try:
            soup = np.array([tokens[i + 1:i + 4] for i in at], dtype=np.float64).reshape(-1, 3)
        except ValueError:
            raise _error(path, "an ASCII STL 'vertex' line does not hold three numbers",
                         "The file is truncated or corrupted; re-export it") from None
        if len(soup) % 3:
            raise _error(path, f"the ASCII STL has {len(soup)} vertex lines, not a multiple "
                         "of 3", "The file is truncated or corrupted; re-export it")
    else:
        raise _error(path, "is neither a binary STL (size does not match its triangle count) "
                     "nor an ASCII STL (no 'solid' header)",
                     "The file is truncated or corrupted; re-export it")
    if len(soup) == 0:
        return _RawMesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    unique, first, inverse = np.unique(soup, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return _RawMesh(unique[order], rank[inverse.ravel()].reshape(-1, 3))


_READERS: dict[str, Callable[[Path, bytes], _RawMesh]] = {
    ".obj": _read_obj, ".off": _read_off, ".ply": _read_ply, ".stl": _read_stl,
}


# ================================================================================= checks
def _repeated_index_faces(faces: IndexArray) -> BoolArray:
    """(F,) bool: faces that use one vertex twice."""
    a, b, c = faces.T
    return (a == b) | (b == c) | (c == a)


def _zero_area_faces(mesh: TriMesh) -> BoolArray:
    """(F,) bool: faces with collinear or coincident corners (relative test, see module)."""
    twice_area = np.linalg.norm(mesh.face_normals_raw, axis=1)
    longest_sq = mesh.edge_lengths_sq.max(axis=1) if mesh.n_faces else np.zeros(0)
    return twice_area <= _ZERO_AREA_RTOL * longest_sq


def _degenerate_faces(mesh: TriMesh) -> BoolArray:
    """(F,) bool: faces with a repeated vertex index or zero area."""
    return _repeated_index_faces(mesh.faces) | _zero_area_faces(mesh)


def _unreferenced_vertices(mesh: TriMesh) -> IndexArray:
    """(U,) int: vertices that no face uses."""
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[mesh.faces.ravel()] = True
    return np.flatnonzero(~used)


def _face_components(mesh: TriMesh) -> tuple[IndexArray, IndexArray, IndexArray]:
    """Connected components of the faces (unreferenced vertices are not components).

    Returns
    -------
    face_component : (F,) int
        Component of each face, numbered 0..C-1 by decreasing face count.
    n_faces : (C,) int
        Faces per component, decreasing.
    n_vertices : (C,) int
        Vertices per component.
    """
    _, labels = mesh.components
    face_label = labels[mesh.faces[:, 0]]
    used_labels, face_component = np.unique(face_label, return_inverse=True)
    n_faces = np.bincount(face_component, minlength=len(used_labels))
    # stable ordering by decreasing size, ties broken by first appearance in the file
    first_face = np.full(len(used_labels), mesh.n_faces)
    np.minimum.at(first_face, face_component, np.arange(mesh.n_faces))
    order = np.lexsort((first_face, -n_faces))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    face_component = rank[face_component]
    vertex_component = np.full(mesh.n_vertices, -1)
    vertex_component[mesh.faces.ravel()] = np.repeat(face_component, 3)
    n_vertices = np.bincount(vertex_component[vertex_component >= 0], minlength=len(order))
    return face_component, n_faces[order], n_vertices


def _nonmanifold_edge_count(mesh: TriMesh) -> int:
    """Number of edges shared by more than two faces."""
    _, counts = mesh.edge_face_counts
    return int(np.count_nonzero(counts > 2))


def _nonfinite_vertices(vertices: FloatArray) -> IndexArray:
    """(N,) int: vertices with a NaN or infinite coordinate."""
    return np.flatnonzero(~np.isfinite(vertices).all(axis=1))


def _size_problem(vertices: FloatArray) -> str | None:
    """Why the (finite) coordinates are outside :data:`MESH_SIZE_RANGE`, or None."""
    smallest, largest = MESH_SIZE_RANGE
    magnitude = float(np.abs(vertices).max())
    if magnitude > largest:
        return (f"coordinates reach {magnitude:.3g}, beyond the {largest:.0e} that gmds can match "
                "in its precision")
    extent = np.ptp(vertices, axis=0)
    longest = float(extent.max())
    diagonal = longest * float(np.linalg.norm(extent / longest)) if longest > 0 else 0.0  # no underflow
    if diagonal < smallest:
        return (f"the whole mesh is only {diagonal:.3g} across, below the {smallest:.0e} that "
                "gmds can match in its precision")
    return None


def _duplicate_vertices(mesh: TriMesh) -> IndexArray:
    """(D,) int: vertices used by faces at exactly the position of an earlier used vertex."""
    used = np.unique(mesh.faces)
    _, first = np.unique(mesh.vertices[used], axis=0, return_index=True)
    repeated = np.ones(len(used), dtype=bool)
    repeated[first] = False
    return used[repeated]


def _misoriented_edge_count(mesh: TriMesh) -> int:
    """Manifold edges whose two faces run through them in the same direction.

    Consistently oriented neighbours traverse a shared edge in opposite directions; a face
    whose corners are listed the other way round makes its three edges fail that test.
    """
    n = mesh.n_vertices
    f = mesh.faces
    tail = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    head = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    directed, directed_count = np.unique(tail * n + head, return_counts=True)
    undirected, undirected_count = np.unique(np.minimum(tail, head) * n + np.maximum(tail, head),
                                             return_counts=True)
    twice = directed[directed_count > 1]
    a, b = twice // n, twice % n
    faces_at_edge = undirected_count[np.searchsorted(undirected, np.minimum(a, b) * n + np.maximum(a, b))]
    return int(np.count_nonzero(faces_at_edge == 2))


def _points_inward(mesh: TriMesh) -> bool:
    """True for a closed, consistently oriented surface whose face normals point inside."""
    if mesh.n_boundary_loops:
        return False
    corners = mesh.corners - mesh.vertices[np.unique(mesh.faces)].mean(axis=0)
    signed_volume = np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])) / 6.0
    return signed_volume < 0


def _describe_duplicates(duplicates: IndexArray, mesh: TriMesh) -> str:
    where = f"{len(duplicates)} vertices sit exactly on another vertex (0-based ids {_ids(duplicates)})"
    if np.isin(duplicates, mesh.boundary_vertices).any():
        return f"{where}, so the surface is cut open there"
    # each has a closed ring of faces of its own (the remeshed FAUST scans): no cut, a touching point
    return f"{where}, each with a closed ring of faces of its own, so the surface touches itself there"


def _describe_misoriented(count: int) -> str:
    return (f"{count} edges join faces of opposite orientation (their corners run the same way "
            "along the edge)")


_INWARD = "the faces of this closed surface are oriented inward (negative enclosed volume)"
_ORIENTATION_ADVICE = ("; geodesics do not mind, but the solver's mirror-image test (prefer_orientation) "
                       "compares orientations: orient both meshes the same way in a mesh editor, or "
                       "turn prefer_orientation off")


def _ids(ids: IndexArray, limit: int = 5) -> str:
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (", ..." if len(ids) > limit else "")


def _describe_nonfinite(bad: IndexArray) -> str:
    return f"{len(bad)} vertices have NaN or infinite coordinates (0-based ids {_ids(bad)})"


def _describe_degenerate(mesh: TriMesh, bad: BoolArray) -> str:
    repeated = int(np.count_nonzero(_repeated_index_faces(mesh.faces[bad])))
    return (f"{int(bad.sum())} degenerate faces ({repeated} repeat a vertex index, "
            f"{int(bad.sum()) - repeated} have zero area; 0-based ids "
            f"{_ids(np.flatnonzero(bad))})")


def _describe_unreferenced(unused: IndexArray) -> str:
    return f"{len(unused)} vertices are used by no face (0-based ids {_ids(unused)})"


def _describe_components(n_faces: IndexArray, n_vertices: IndexArray) -> str:
    sizes = ", ".join(f"{v} vertices/{f} faces" for v, f in
                      zip(n_vertices[:_MAX_LISTED_COMPONENTS], n_faces[:_MAX_LISTED_COMPONENTS]))
    more = f", and {len(n_faces) - _MAX_LISTED_COMPONENTS} more" \
        if len(n_faces) > _MAX_LISTED_COMPONENTS else ""
    return f"{len(n_faces)} connected components (largest first: {sizes}{more})"


def _describe_nonmanifold(count: int) -> str:
    return f"{count} non-manifold edges (shared by more than two faces)"


def check_mesh(mesh: TriMesh) -> list[str]:
    """Problems of a mesh, in words; an empty list means it is clean.

    Parameters
    ----------
    mesh : TriMesh
        The mesh to inspect (M vertices, F faces).

    Returns
    -------
    list of str
        One sentence per kind of problem: no faces, NaN/infinite coordinates, a size
        outside :data:`MESH_SIZE_RANGE`, degenerate faces (repeated index or zero area),
        unreferenced vertices, several connected components, non-manifold edges,
        duplicate vertices, inconsistent orientation, a closed surface oriented inward.

    Notes
    -----
    Like :func:`read_mesh`, the topological checks (unreferenced vertices, components,
    non-manifold edges) look at the mesh without its degenerate faces.
    """
    if mesh.n_faces == 0:
        return ["no faces (a point cloud, not a surface)"]
    problems = []
    bad = _nonfinite_vertices(mesh.vertices)
    if len(bad):
        problems.append(_describe_nonfinite(bad))
    else:
        size = _size_problem(mesh.vertices)
        if size:
            return problems + [size]  # lengths and areas would overflow or underflow
    degenerate = _degenerate_faces(mesh)
    if degenerate.any():
        problems.append(_describe_degenerate(mesh, degenerate))
        if degenerate.all():
            return problems
        mesh = _keep_faces(mesh, ~degenerate)  # as read_mesh does before the checks below
    unused = _unreferenced_vertices(mesh)
    if len(unused):
        problems.append(_describe_unreferenced(unused))
    _, n_faces, n_vertices = _face_components(mesh)
    if len(n_faces) > 1:
        problems.append(_describe_components(n_faces, n_vertices))
    n_nonmanifold = _nonmanifold_edge_count(mesh)
    if n_nonmanifold:
        problems.append(_describe_nonmanifold(n_nonmanifold))
    duplicates = _duplicate_vertices(mesh)
    if len(duplicates):
        problems.append(_describe_duplicates(duplicates, mesh))
    n_misoriented = _misoriented_edge_count(mesh)
    if n_misoriented:
        problems.append(_describe_misoriented(n_misoriented))
    elif len(n_faces) == 1 and _points_inward(mesh):
        problems.append(_INWARD)
    return problems


def mesh_summary(mesh: TriMesh) -> str:
    """One line describing a mesh: sizes, area, boundary loops, components and genus.

    Parameters
    ----------
    mesh : TriMesh

    Returns
    -------
    str
        For example ``"generic_neutral_mesh.obj: 9409 vertices, 18460 faces, area 836.8,
        4 boundary loops, 1 component, open, genus 0, 28911 UVs"``.

    Notes
    -----
    The genus comes from the Euler characteristic of the faces and the vertices they use,
    chi = V - E + F, with b boundary loops and c components: genus = (2c - chi - b) / 2
    (for one component, (2 - chi - b) / 2). It is exact for a manifold mesh; with
    non-manifold edges the text says the genus is undefined instead.
    """
    parts = [f"{mesh.n_vertices} vertices", f"{mesh.n_faces} faces"]
    if mesh.n_faces:
        b = mesh.n_boundary_loops
        _, n_faces, _ = _face_components(mesh)
        c = len(n_faces)
        chi = mesh.euler_characteristic - len(_unreferenced_vertices(mesh))
        n_nonmanifold = _nonmanifold_edge_count(mesh)
        genus = (2 * c - chi - b) / 2
        if n_nonmanifold:
            genus_text = f"genus undefined ({n_nonmanifold} non-manifold edges)"
        elif genus == int(genus):
            genus_text = f"genus {int(genus)}"
        else:  # possible with non-manifold vertices
            genus_text = f"genus ~{genus:.1f} (non-manifold vertices?)"
        parts += [f"area {mesh.area:.4g}", f"{b} boundary loop{'s' * (b != 1)}",
                  f"{c} component{'s' * (c != 1)}", "closed" if b == 0 else "open",
                  genus_text]
    if mesh.has_uv:
        parts.append(f"{len(mesh.uv)} UVs")
    return f"{mesh.name}: " + ", ".join(parts)


# ==================================================================================== read
def read_mesh(path: str | os.PathLike, *, largest_component: bool = False,
              repair: bool = True) -> TriMesh:
    """Read a triangle mesh, keeping the file's vertex order, and check it.

    Parameters
    ----------
    path : str or path-like
        An ``.obj``, ``.off``, ``.ply`` or ``.stl`` file (extension case-insensitive).
    largest_component : bool
        If the surface has several connected components, keep only the one with the most
        faces instead of failing. Vertices are then renumbered (ids no longer match the file).
    repair : bool
        Drop degenerate faces, keep unreferenced vertices and accept non-manifold edges,
        each with a :class:`MeshWarning`. If False, these raise :class:`MeshError`.

    Returns
    -------
    TriMesh
        ``vertices`` (M, 3) in file order, ``faces`` (F, 3); for OBJ with texture
        coordinates also ``uv`` (K, 2) and ``face_uv`` (F, 3) exactly as the ``vt`` indices
        of the file, and ``texture_path`` (absolute) from the MTL's ``map_Kd`` when it
        exists (without an MTL, an image named like the OBJ next to it).

    Raises
    ------
    MeshError
        If the file is missing, unreadable, empty, of unknown type, has no faces, has NaN or
        infinite coordinates or out-of-range indices, or has several components (unless
        ``largest_component``); with ``repair=False`` also for the problems listed above.

    Warns
    -----
    MeshWarning
        For every repair or accepted defect, and when polygons were split into triangles.

    Notes
    -----
    STL stores unconnected triangles; corners with exactly equal coordinates are merged and
    numbered in order of first appearance (STL has no vertex order to keep).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _READERS:
        raise _error(path, f"unknown mesh file type {path.suffix or '(no extension)'!r}",
                     f"Use one of {', '.join(READ_FORMATS)}")
    if not path.exists():
        raise _error(path, "file not found", "Check the path and the current folder")
    if path.is_dir():
        raise _error(path, "is a folder, not a mesh file", "Give the path of the mesh file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _error(path, f"cannot be read ({exc.strerror or exc})",
                     "Check the file's permissions") from None
    if not data.strip():
        raise _error(path, "file is empty", "Re-export the mesh; the file holds no data")
    try:
        raw = _READERS[suffix](path, data)
    except MeshError:
        raise
    except (ValueError, OverflowError, IndexError, KeyError, struct.error, MemoryError) as exc:
        # a corruption no specific check caught: still a MeshError that names the file
        raise _error(path, f"cannot be parsed as {suffix[1:].upper()} ({type(exc).__name__}: {exc})",
                     "The file is corrupted or not what its extension says; re-export it") from None
    mesh, notes = _checked_mesh(raw, path, largest_component=largest_component, repair=repair)
    for note in notes:
        warnings.warn(note, MeshWarning, stacklevel=2)
    return mesh


def _checked_mesh(raw: _RawMesh, path: Path, *, largest_component: bool, repair: bool
                  ) -> tuple[TriMesh, list[str]]:
    """Apply the module's policy to a parse result: the mesh and the warnings to emit."""
    notes = list(raw.notes)
    if len(raw.vertices) == 0:
        raise _error(path, "has no vertices", "The file is empty or not a mesh; re-export it")
    if len(raw.faces) == 0:
        raise _error(path, f"has {len(raw.vertices)} vertices but no faces (a point cloud)",
                     "A surface mesh is needed; reconstruct a surface from the points first")
    bad = _nonfinite_vertices(raw.vertices)
    if len(bad):
        raise _error(path, _describe_nonfinite(bad), "Fix or remove these vertices and re-export")
    size = _size_problem(raw.vertices)
    if size:
        raise _error(path, size, "Rescale the mesh (for example to a size near 1) and re-export it; "
                     "the result maps vertex ids, so it holds for the original too")
    if raw.faces.min() < 0 or raw.faces.max() >= len(raw.vertices):
        raise _error(path, f"face indices out of range (the file has {len(raw.vertices)} "
                     f"vertices, indices span {raw.faces.min()}..{raw.faces.max()} 0-based)",
                     "The file is truncated or its faces are wrong; re-export it")
    if raw.n_polygons_split:
        sizes = ", ".join(f"{n} with {k} corners" for k, n in sorted(raw.n_polygons_split.items()))
        notes.append(f"{path}: triangulated {sum(raw.n_polygons_split.values())} non-triangle "
                     f"faces ({sizes}) into triangle fans; there are now {len(raw.faces)} faces")
    mesh = TriMesh(raw.vertices, raw.faces, raw.uv, raw.face_uv, raw.texture_path, path.name)

    degenerate = _degenerate_faces(mesh)
    if degenerate.any():
        problem = _describe_degenerate(mesh, degenerate)
        if not repair:
            raise _error(path, problem, "Remove them, or read with repair=True to drop them")
        if degenerate.all():
            raise _error(path, "all faces are degenerate (zero area or repeated vertex)",
                         "The mesh has no usable surface; re-export it")
        mesh = _keep_faces(mesh, ~degenerate)
        notes.append(f"{path}: dropped {problem}; vertex ids are unchanged")

    face_component, n_faces, n_vertices = _face_components(mesh)
    if len(n_faces) > 1:
        problem = _describe_components(n_faces, n_vertices)
        if not largest_component:
            raise _error(path, problem, "Pass largest_component=True (command line: "
                         "--largest-component) to keep only the largest one, or split the file")
        mesh = _largest_component(mesh, face_component == 0)
        notes.append(f"{path}: {problem}; kept only the largest, so vertex ids were renumbered "
                     "and no longer match the file")

    unused = _unreferenced_vertices(mesh)
    if len(unused):
        problem = _describe_unreferenced(unused)
        if not repair:
            raise _error(path, problem, "Remove them, or read with repair=True to keep them")
        notes.append(f"{path}: {problem}; kept so vertex ids match the file")

    n_nonmanifold = _nonmanifold_edge_count(mesh)
    if n_nonmanifold:
        problem = _describe_nonmanifold(n_nonmanifold)
        if not repair:
            raise _error(path, problem, "Repair them in a mesh editor, or read with "
                         "repair=True to accept them")
        notes.append(f"{path}: {problem}; accepted as they are, results near them may be less "
                     "accurate")

    duplicates = _duplicate_vertices(mesh)
    if len(duplicates):
        problem = _describe_duplicates(duplicates, mesh)
        if not repair:
            raise _error(path, problem, "Weld them (merge by distance) in a mesh editor, or read "
                         "with repair=True to accept them")
        if "cut open" in problem:
            notes.append(f"{path}: {problem}; kept so vertex ids match the file, but geodesics go "
                         "around the cut: weld them in a mesh editor if it is not meant to be there")
        else:
            notes.append(f"{path}: {problem}; kept as they are (geodesics are not affected)")

    n_misoriented = _misoriented_edge_count(mesh)
    if n_misoriented:
        notes.append(f"{path}: {_describe_misoriented(n_misoriented)}{_ORIENTATION_ADVICE}")
    elif _points_inward(mesh):
        notes.append(f"{path}: {_INWARD}{_ORIENTATION_ADVICE}")
    return mesh, notes


def _keep_faces(mesh: TriMesh, keep: BoolArray) -> TriMesh:
    """The same vertices (same ids) with only the faces where ``keep`` is True."""
    face_uv = mesh.face_uv[keep] if mesh.has_uv else None
    return TriMesh(mesh.vertices, mesh.faces[keep], mesh.uv, face_uv, mesh.texture_path, mesh.name)


def _largest_component(mesh: TriMesh, keep: BoolArray) -> TriMesh:
    """The faces where ``keep`` is True, with vertices (and UVs) renumbered compactly."""
    faces = mesh.faces[keep]
    vertex_ids, new_faces = np.unique(faces, return_inverse=True)
    uv = face_uv = None
    if mesh.has_uv:
        uv_ids, new_face_uv = np.unique(mesh.face_uv[keep], return_inverse=True)
        uv, face_uv = mesh.uv[uv_ids], new_face_uv.reshape(-1, 3)
    return TriMesh(mesh.vertices[vertex_ids], new_faces.reshape(-1, 3), uv, face_uv,
                   mesh.texture_path, mesh.name)


# =================================================================================== write
def write_mesh(mesh: TriMesh, path: str | os.PathLike) -> None:
    """Write a mesh as OBJ, OFF or PLY (by extension), replacing the file atomically.

    Parameters
    ----------
    mesh : TriMesh
        M vertices, F faces; for OBJ also its UVs (``vt`` and ``f v/vt``) and texture.
    path : str or path-like
        Destination; its folder must exist.

    Notes
    -----
    Each file is written to a temporary file in the destination folder and then moved over
    the destination with :func:`os.replace`, so a reader never sees a half-written file.
    Coordinates are written with full precision (shortest round-trip text for OBJ/OFF,
    float64 for binary little-endian PLY), so reading the file back gives the same numbers.

    For OBJ with a ``texture_path``, a material file ``<name>.mtl`` is written next to it
    with ``map_Kd`` naming the image. An image already in the destination folder is
    referenced; otherwise it is copied there under its own name (or as
    ``<name>_texture<ext>`` if a different file of that name is already there). A missing
    image gives a :class:`MeshWarning` and the OBJ is written without a material.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in WRITE_FORMATS:
        raise _error(path, f"cannot write mesh file type {path.suffix or '(no extension)'!r}",
                     f"Use one of {', '.join(WRITE_FORMATS)} (STL cannot keep vertex order)")
    if not path.parent.is_dir():
        raise _error(path, "the destination folder does not exist", "Create it first")
    if suffix == ".obj":
        _write_obj(mesh, path)
    elif suffix == ".off":
        replace_file(path, _off_text(mesh).encode())
    else:
        replace_file(path, _ply_bytes(mesh))




def _rows(prefix: str, values: Iterable[Iterable[object]]) -> str:
    """Lines ``prefix a b c`` using Python's shortest round-trip formatting."""
    return "".join(prefix + " ".join(map(repr, row)) + "\n" for row in values)


def _write_obj(mesh: TriMesh, path: Path) -> None:
    header = f"# {mesh.n_vertices} vertices, {mesh.n_faces} triangles, written by gmds_core\n"
    material = _write_texture_material(mesh, path) if mesh.texture_path else None
    if material:
        header += f"mtllib {material}\nusemtl material_0\n"
    text = [header, _rows("v ", mesh.vertices.tolist())]
    if mesh.has_uv:
        text.append(_rows("vt ", mesh.uv.tolist()))
        corners = np.stack([mesh.faces + 1, mesh.face_uv + 1], axis=2).reshape(-1, 6).tolist()
        text.append("".join("f %d/%d %d/%d %d/%d\n" % tuple(c) for c in corners))
    else:
        text.append("".join("f %d %d %d\n" % tuple(f) for f in (mesh.faces + 1).tolist()))
    replace_file(path, "".join(text).encode())


def _write_texture_material(mesh: TriMesh, obj_path: Path) -> str | None:
    """Write ``<name>.mtl`` (and copy the image if needed); return the MTL's file name."""
    image = Path(mesh.texture_path)
    if not image.is_file():
        warnings.warn(f"{obj_path}: texture image {image} not found; the OBJ is written "
                      "without a material", MeshWarning, stacklevel=4)
        return None
    folder = obj_path.parent
    target = folder / image.name
    if target.exists() and not target.samefile(image) and target.read_bytes() != image.read_bytes():
        target = folder / f"{obj_path.stem}_texture{image.suffix}"
    if not (target.exists() and target.samefile(image)):
        replace_file(target, image.read_bytes())
    mtl = obj_path.with_suffix(".mtl")
    replace_file(mtl, f"# written by gmds_core\nnewmtl material_0\nKa 1 1 1\nKd 1 1 1\n"
                       f"Ks 0 0 0\nmap_Kd {target.name}\n".encode())
    return mtl.name


def _off_text(mesh: TriMesh) -> str:
    return (f"OFF\n{mesh.n_vertices} {mesh.n_faces} 0\n" + _rows("", mesh.vertices.tolist())
            + _rows("3 ", mesh.faces.tolist()))


def _ply_bytes(mesh: TriMesh) -> bytes:
    header = (f"ply\nformat binary_little_endian 1.0\ncomment written by gmds_core\n"
              f"element vertex {mesh.n_vertices}\nproperty double x\nproperty double y\n"
              f"property double z\nelement face {mesh.n_faces}\n"
              f"property list uchar int vertex_indices\nend_header\n")
    faces = np.empty(mesh.n_faces, dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"] = 3
    faces["v"] = mesh.faces
    return header.encode() + mesh.vertices.astype("<f8").tobytes() + faces.tobytes()
