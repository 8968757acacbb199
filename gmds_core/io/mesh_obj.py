"""Wavefront OBJ reader (``v``, ``vt``, ``f``, ``mtllib``, ``usemtl``) and texture lookup.

Why not trimesh (measured with trimesh 5.2.5, ``process=False, maintain_order=True``):

* per-corner texture coordinates are lost. ``spot_triangulated.obj`` (shared data) has
  2,930 ``v`` and 3,225 ``vt``; trimesh keeps one UV per vertex, (2930, 2), so the UV seams
  are wrong. Without ``maintain_order`` it splits vertices instead: 3,225 vertices for spot,
  9,547 instead of 9,409 for ``faces/generic_neutral_mesh.obj``, which breaks the vertex
  ids the ground truth relies on. :class:`TriMesh` keeps ``uv`` (K, 2) and ``face_uv`` (F, 3)
  as written, which needs the ``f v/vt`` indices themselves.
* broken files are read silently wrong: ``f 0 1 2`` (0-based by mistake) gives the face
  [0, 0, 1], ``f 1 2`` is dropped, ``v 1 0`` turns every vertex into two coordinates, quads
  are split (0, 1, 2), (2, 3, 0) instead of the fan (0, 1, 2), (0, 2, 3) of the other
  formats; none of it can be told apart afterwards, and no error can name its line.

So this parser stays; it keeps the file's vertex order and names the line of every problem.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..typed import FloatArray, IndexArray
from .mesh_raw import _MAX_INDEX, _error, _fan, _is_number, _RawMesh

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tga", ".tif", ".tiff")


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
