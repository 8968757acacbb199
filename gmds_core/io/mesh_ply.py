"""PLY reader (ASCII or binary, either byte order).

Why not trimesh (5.2.5, ``process=False, maintain_order=True``): a binary PLY whose faces
have different corner counts (a quad and a triangle) is refused with ``ValueError: PLY is
unexpected length!``; an ASCII one comes back triangulated triangles first, so the face order
changes; a PLY without faces comes back with no vertices at all. This parser reads every
case and keeps the file's face order.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..typed import IndexArray
from .mesh_raw import _error, _fan, _fan_array, _RawMesh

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
