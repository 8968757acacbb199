"""Ground-truth correspondences and the files they come in, read with one-line errors.

A :class:`GroundTruth` says that source vertex ``source_vertices[k]`` truly maps to target
vertex ``target_vertices[k]`` (and, when known, that ``target_mirror[k]`` is that vertex's
left/right mirror image). It covers every source vertex (a vertex map, the identity) or a
set of template points (the ``.vts`` protocol of the shape-correspondence literature, where
two independently meshed shapes share template points rather than vertices).

Formats
-------
identity
    Vertex i of the source is vertex i of the target (poses of one mesh).
vertex map (``.map``, ``.txt``, ...)
    Line i is the target vertex of source vertex i; 0-based unless ``one_based=True``.
template points (``.vts``)
    One file a mesh, 1-based; line k is the mesh's vertex at template point k. For a pair,
    ``source.vts[k]`` truly maps to ``target.vts[k]``; the target's ``.sym.vts`` lists the
    template points mirrored left/right.
symmetry (``.sym``)
    Line i is the mirror vertex of target vertex i, 0-based.

Every reader checks the file at the boundary (missing, unreadable, empty, not whole
numbers, 0 in a 1-based file, ids out of range, wrong line counts) and raises a
:class:`~gmds_core.errors.GMDSError` whose one line names the file and what to do.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import BoolArray, IndexArray

__all__ = [
    "GroundTruth",
    "identity_truth",
    "read_ground_truth",
    "read_symmetry",
    "read_template_truth",
    "read_vertex_map",
]


@dataclass(frozen=True, eq=False)
class GroundTruth:
    """True target vertices of some (or all) source vertices.

    Attributes
    ----------
    source_vertices : (K,) int
        Source vertices with a known image (may repeat: two template points can share a vertex).
    target_vertices : (K,) int
        True target vertex of each.
    target_mirror : (K,) int or None
        Left/right mirror image of each true target vertex, when known.
    description : str
        Where the truth came from, for summaries ("identity", a file name, ...).
    """

    source_vertices: IndexArray
    target_vertices: IndexArray
    target_mirror: IndexArray | None = None
    description: str = "ground truth"

    def __post_init__(self) -> None:
        arrays = {"source_vertices": self.source_vertices, "target_vertices": self.target_vertices}
        if self.target_mirror is not None:
            arrays["target_mirror"] = self.target_mirror
        k = None
        for name, value in arrays.items():
            a = np.array(value, dtype=np.int64)
            if a.ndim != 1:
                raise ValueError(f"GroundTruth.{name} must be one-dimensional, got shape {a.shape}")
            if k is not None and len(a) != k:
                raise ValueError(f"GroundTruth.{name} has {len(a)} entries, source_vertices {k}")
            k = len(a)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return len(self.source_vertices)

    def covers(self, vertices: IndexArray) -> bool:
        """Whether every given source vertex has a true image.

        Parameters
        ----------
        vertices : (N,) int

        Returns
        -------
        bool
        """
        return bool(np.isin(np.asarray(vertices), self.source_vertices).all())

    def subset(self, keep: BoolArray) -> GroundTruth:
        """The pairs where ``keep`` ((K,) bool) is set, mirrors included."""
        keep = np.asarray(keep, dtype=bool)
        mirror = None if self.target_mirror is None else self.target_mirror[keep]
        return replace(self, source_vertices=self.source_vertices[keep], target_vertices=self.target_vertices[keep],
                       target_mirror=mirror)

    def with_symmetry(self, symmetry: IndexArray, description: str | None = None) -> GroundTruth:
        """The same truth with mirrors from a per-vertex symmetry map of the target.

        Parameters
        ----------
        symmetry : (M_t,) int
            Mirror vertex of every target vertex (:func:`read_symmetry`).
        description : str, optional
            Replaces the description (default: the old one, "with mirror").

        Returns
        -------
        GroundTruth
        """
        symmetry = np.asarray(symmetry, dtype=np.int64)
        if len(self) and self.target_vertices.max() >= len(symmetry):
            raise GMDSError(f"the symmetry map has {len(symmetry)} entries but the ground truth "
                            f"refers to target vertex {int(self.target_vertices.max())}")
        return replace(self, target_mirror=symmetry[self.target_vertices],
                       description=description or f"{self.description}, with mirror")


def _count(n: int) -> str:
    return f"{n:,}"


def _read_ids(path: str | os.PathLike, what: str, n_vertices: int, mesh: TriMesh, one_based: bool,
              missing: bool = False) -> IndexArray:
    """Vertex ids one a line, checked; returned 0-based.

    Parameters
    ----------
    path : path-like
    what : str
        What the file is, for the messages ("ground-truth", "template-point", "symmetry").
    n_vertices : int
        Vertices of the mesh the ids refer to.
    mesh : TriMesh
        That mesh (its name goes into the messages).
    one_based : bool
        Ids start at 1 in the file.
    missing : bool
        A line of -1 (in either numbering) says the vertex has no image; it is returned as -1.

    Returns
    -------
    (n,) int
        0-based ids, one per line.
    """
    p = Path(path)
    base = "1-based" if one_based else "0-based"
    if not p.exists():
        raise GMDSError(f"{p}: no such {what} file")
    if not p.is_file():
        raise GMDSError(f"{p}: is not a file; give a {what} file (one {base} vertex id a line)")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise GMDSError(f"{p}: cannot read the {what} file ({reason})") from None
    lines = text.rstrip().splitlines()
    if not lines:
        raise GMDSError(f"{p}: the {what} file is empty; it should hold one {base} vertex id a line")
    ids = np.empty(len(lines), dtype=np.int64)
    for i, line in enumerate(lines):
        try:
            ids[i] = int(line)
        except (ValueError, OverflowError):
            shown = line.strip()[:30] or "an empty line"
            raise GMDSError(f"{p}: line {i + 1} ({shown!r}) is not a vertex id; a {what} file holds "
                            f"{base} vertex ids (whole numbers), one a line") from None
    none = (ids == -1) if missing else np.zeros(len(ids), dtype=bool)
    if one_based:
        zero = np.flatnonzero(ids == 0)
        if len(zero):
            raise GMDSError(f"{p}: line {zero[0] + 1} holds vertex id 0, but the {what} file is read as 1-based "
                            "(ids 1..n); if it is 0-based, do not read it as 1-based")
        ids[~none] -= 1
    bad = np.flatnonzero(((ids < 0) | (ids >= n_vertices)) & ~none)
    if len(bad):
        i = int(bad[0])
        shown = int(ids[i]) + (1 if one_based else 0)
        lo, hi = (1, n_vertices) if one_based else (0, n_vertices - 1)
        raise GMDSError(f"{p}: line {i + 1}: vertex id {shown} is out of range ({mesh.name} has "
                        f"{_count(n_vertices)} vertices, {base} ids {lo}..{hi})")
    return ids


def identity_truth(source: TriMesh, target: TriMesh) -> GroundTruth:
    """Vertex i of the source is vertex i of the target.

    Parameters
    ----------
    source, target : TriMesh
        Must have the same number of vertices (poses of one mesh).

    Returns
    -------
    GroundTruth
        Covering every source vertex.

    Raises
    ------
    GMDSError
        When the vertex counts differ (the meshes are not poses of one mesh).
    """
    if source.n_vertices != target.n_vertices:
        raise GMDSError(
            f"identity ground truth needs one vertex order on both meshes, but {source.name} has "
            f"{_count(source.n_vertices)} vertices and {target.name} {_count(target.n_vertices)}; "
            "give a ground-truth file (a vertex map or template points, .vts) instead"
        )
    ids = np.arange(source.n_vertices)
    return GroundTruth(ids, ids, None, "identity")


def read_vertex_map(path: str | os.PathLike, source: TriMesh, target: TriMesh,
                    one_based: bool = False) -> GroundTruth:
    """A vertex map file: line i is the true target vertex of source vertex i.

    Parameters
    ----------
    path : path-like
        ``.map``, ``.txt`` or any text file of one id a line.
    source, target : TriMesh
    one_based : bool
        Ids count from 1 (default: from 0).

    Returns
    -------
    GroundTruth
        Covering every source vertex but those of a line -1 (no image: the target has parts
        missing there, as the viewer's ``.map`` export writes them).
    """
    p = Path(path)
    ids = _read_ids(p, "ground-truth", target.n_vertices, target, one_based, missing=True)
    if len(ids) != source.n_vertices:
        raise GMDSError(f"{p}: {_count(len(ids))} lines but {source.name} has {_count(source.n_vertices)} vertices; "
                        "a vertex map has one line per source vertex (its target vertex)")
    known = np.flatnonzero(ids >= 0)
    if not len(known):
        raise GMDSError(f"{p}: every line is -1 (no image): the file holds no true pair")
    label = f"{p.name} (1-based)" if one_based else p.name
    return GroundTruth(known, ids[known], None, label)


def read_template_truth(source_vts: str | os.PathLike, target_vts: str | os.PathLike, source: TriMesh,
                        target: TriMesh, target_mirror_vts: str | os.PathLike | None = None) -> GroundTruth:
    """Ground truth at template points: two ``.vts`` files (1-based), and the target's mirrored one.

    Parameters
    ----------
    source_vts, target_vts : path-like
        Line k: the vertex of the mesh at template point k (1-based).
    source, target : TriMesh
    target_mirror_vts : path-like, optional
        The target's ``.sym.vts``: line k is the target vertex at template point k mirrored.

    Returns
    -------
    GroundTruth
        ``source_vertices[k]`` and ``target_vertices[k]`` are template point k on either mesh.
    """
    s_path, t_path = Path(source_vts), Path(target_vts)
    s = _read_ids(s_path, "template-point", source.n_vertices, source, True)
    t = _read_ids(t_path, "template-point", target.n_vertices, target, True)
    if len(t) != len(s):
        raise GMDSError(f"{t_path}: {_count(len(t))} lines but {s_path} has {_count(len(s))} template points; "
                        "the two .vts files must list the same template points")
    mirror = None
    label = f"template points {s_path.name} -> {t_path.name}"
    if target_mirror_vts is not None:
        m_path = Path(target_mirror_vts)
        mirror = _read_ids(m_path, "template-point", target.n_vertices, target, True)
        if len(mirror) != len(t):
            raise GMDSError(f"{m_path}: {_count(len(mirror))} lines but {t_path} has {_count(len(t))} template "
                            "points; the mirrored .sym.vts must list the same template points")
        label += f", mirror {m_path.name}"
    return GroundTruth(s, t, mirror, label)


def read_symmetry(path: str | os.PathLike, target: TriMesh) -> IndexArray:
    """A left/right symmetry map of the target: line i is the mirror vertex of vertex i (0-based).

    Parameters
    ----------
    path : path-like
    target : TriMesh

    Returns
    -------
    (M_t,) int
    """
    p = Path(path)
    ids = _read_ids(p, "symmetry", target.n_vertices, target, False)
    if len(ids) != target.n_vertices:
        raise GMDSError(f"{p}: {_count(len(ids))} lines but {target.name} has {_count(target.n_vertices)} vertices; "
                        "a symmetry file has one line per target vertex (its mirror vertex)")
    return ids


def read_ground_truth(spec: str | os.PathLike, source: TriMesh, target: TriMesh,
                      one_based: bool = False) -> GroundTruth:
    """``"identity"`` or a vertex map file, as the command line and the viewer name them.

    Parameters
    ----------
    spec : str or path-like
        ``"identity"`` or the path of a vertex map.
    source, target : TriMesh
    one_based : bool
        The file's ids count from 1.

    Returns
    -------
    GroundTruth
    """
    if str(spec) == "identity":
        if one_based:
            raise GMDSError("identity ground truth has no file to read as 1-based; drop the 1-based option")
        return identity_truth(source, target)
    p = Path(spec)
    if p.suffix.lower() == ".vts":
        raise GMDSError(f"{p}: template points need the .vts files of both meshes "
                        "(gmds evaluate --gt-vts SOURCE.vts TARGET.vts)")
    return read_vertex_map(p, source, target, one_based)
