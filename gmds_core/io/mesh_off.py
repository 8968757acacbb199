"""ASCII OFF reader (``OFF``/``COFF``/``NOFF``... header, counts, vertices, faces).

Why not trimesh (5.2.5, ``process=False, maintain_order=True``): it does not check the
header counts against the data (``3 2 0`` with one face line gives one face; an extra face
line is read), and a file mixing quads and triangles comes back with its faces reordered,
triangles first (``4 0 1 2 3`` then ``3 1 4 2`` gives [[1, 4, 2], [0, 1, 2], [2, 3, 0]]), so
face ids and the fan order would change. This parser keeps both and names the bad line.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .mesh_raw import _MAX_INDEX, _error, _fan, _is_number, _RawMesh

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
