"""What the vertex inspector shows of one vertex: where it is, where the map sends it, how good that is.

Pure numerics on gmds_core values (no Qt). A source vertex goes to the target through the
dense map; a target vertex goes back to the closest point of the *pushed* source (the
source triangles with their corners moved by the dense map), as
:func:`gmds_core.map_inversion.invert_dense_map` does for every target vertex.
Errors and distortions are known per sample (or per template point); a vertex that is not
one shows its patch's value, and the note says so. On a target with parts missing, a source
vertex flagged unmatched (:mod:`.unmatched`) has no image, and a target vertex goes back only
to the source triangles that have one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gmds_core import Correspondence, GMDSError, SurfacePoints, TriMesh
from gmds_core.map_inversion import closest_points_on_triangles

from .analysis import Analysis
from .unmatched import NO_IMAGE_REASON, unmatched_vertices

__all__ = ["OTHER", "SurfaceImage", "VertexInspection", "inspect_vertex", "parse_vertex_id"]

#: the other surface of each role
OTHER = {"source": "target", "target": "source"}


def parse_vertex_id(text: str | int, role: str, mesh: TriMesh | None) -> int:
    """A typed vertex id, checked against the mesh of ``role``.

    Parameters
    ----------
    text : str or int
    role : {"source", "target"}
    mesh : TriMesh or None

    Returns
    -------
    int

    Raises
    ------
    GMDSError
        No mesh, not a whole number, or out of range; the message names the valid range.
    """
    if mesh is None:
        raise GMDSError(f"open a {role} mesh first (File > Open)")
    last = mesh.n_vertices - 1
    try:
        vertex = int(str(text).strip())
    except ValueError:
        raise GMDSError(f"{str(text).strip()!r} is not a vertex id: type a whole number from 0 to {last}") from None
    if not 0 <= vertex <= last:
        raise GMDSError(f"vertex {vertex} is out of range: the {role} ({mesh.name}) has "
                        f"{mesh.n_vertices} vertices, ids 0 to {last}")
    return vertex


@dataclass(frozen=True)
class SurfaceImage:
    """A point on the other surface.

    Attributes
    ----------
    face : int
        Triangle of the other surface the point lies in.
    bary : (3,) float
        Its barycentric coordinates in that triangle.
    position : (3,) float
    nearest_vertex : int
        The triangle's corner of largest barycentric weight.
    """

    face: int
    bary: np.ndarray
    position: np.ndarray
    nearest_vertex: int


@dataclass(frozen=True)
class VertexInspection:
    """One vertex and its image through the current map.

    Attributes
    ----------
    role : {"source", "target"}
    vertex : int
    position : (3,) float
    image : SurfaceImage or None
        On the other surface; None without an analysed result, or for a source vertex with no
        image on the target.
    error : float or None
        Geodesic error against the ground truth over sqrt(target area).
    error_note : str
        Whose error it is (this sample, its patch's sample, ...) or why there is none.
    true_vertex : int or None
        The ground truth's target vertex of this source vertex (of the image's source vertex,
        for a target vertex), when the truth names one.
    true_distance : float or None
        Straight-line distance from the image to it, over sqrt(target area).
    distortion : float or None
        Per-point distortion (RMS pair residual over sqrt(target area)).
    distortion_note : str
    image_note : str
        Why there is no image, when there is none.
    unmatched : bool
        A source vertex with no image on the target (the target has parts missing there).
    """

    role: str
    vertex: int
    position: np.ndarray
    image: SurfaceImage | None = None
    error: float | None = None
    error_note: str = "no ground truth"
    true_vertex: int | None = None
    true_distance: float | None = None
    distortion: float | None = None
    distortion_note: str = "no result"
    image_note: str = "none (no analysed result; press Run, F5)"
    unmatched: bool = False

    def lines(self) -> list[str]:
        """The inspector's text, one ``label: value`` line each."""
        other = OTHER[self.role]
        rows = [f"{self.role} vertex: {self.vertex}", f"position: {_vector(self.position)}"]
        if self.image is None:
            rows.append(f"image on the {other}: {self.image_note}")
        else:
            rows += [
                f"image on the {other}: face {self.image.face}",
                f"barycentric: {_vector(self.image.bary, 4)}",
                f"image position: {_vector(self.image.position)}",
                f"nearest {other} vertex: {self.image.nearest_vertex}",
            ]
        if self.error is None:
            rows.append(f"error: {self.error_note}")
        else:
            rows.append(f"error: {self.error:.4f} / sqrt(area), {self.error_note}")
        if self.true_vertex is not None:
            rows.append(f"true target vertex: {self.true_vertex}, straight-line distance "
                        f"{self.true_distance:.4f} / sqrt(area)")
        if self.distortion is None:
            rows.append(f"distortion: {self.distortion_note}")
        else:
            rows.append(f"distortion: {self.distortion:.4f} / sqrt(area), {self.distortion_note}")
        return rows


def _vector(values: np.ndarray, digits: int = 4) -> str:
    return "(" + ", ".join(f"{v:.{digits}f}" for v in np.asarray(values, dtype=float)) + ")"


def _surface_image(mesh: TriMesh, face: int, bary: np.ndarray) -> SurfaceImage:
    point = SurfacePoints(np.array([face]), np.asarray(bary)[None])
    return SurfaceImage(int(point.faces[0]), point.bary[0].copy(), point.to_cartesian(mesh)[0],
                        int(point.nearest_vertices(mesh)[0]))


def _target_image(
    source: TriMesh, target: TriMesh, dense: SurfacePoints, vertex: int, unmatched: np.ndarray | None = None
) -> SurfaceImage | None:
    """The closest point of the pushed source to a target vertex, read on the source.

    Source triangles with an ``unmatched`` ((M_s,) bool) corner are left out: their corners lie
    on the target's nearest place, not on images. None when no triangle is left.
    """
    kept = np.ones(source.n_faces, dtype=bool) if unmatched is None else ~unmatched[source.faces].any(axis=1)
    faces = np.flatnonzero(kept)
    if not len(faces):
        return None
    pushed = dense.to_cartesian(target)[source.faces[faces]]  # (F, 3, 3)
    point = np.broadcast_to(target.vertices[vertex], (len(faces), 3))
    bary, distance_sq = closest_points_on_triangles(point, pushed)
    best = int(np.argmin(distance_sq))
    return _surface_image(source, int(faces[best]), bary[best])


def inspect_vertex(
    role: str,
    vertex: int,
    source: TriMesh,
    target: TriMesh,
    result: Correspondence | None,
    analysis: Analysis | None,
) -> VertexInspection:
    """Inspect a vertex of the source or the target.

    Parameters
    ----------
    role : {"source", "target"}
    vertex : int
        A valid vertex id of that mesh (see :func:`parse_vertex_id`).
    source, target : TriMesh
    result : Correspondence or None
    analysis : Analysis or None
        Its ``dense`` gives the image; its ``errors`` and ``distortion`` the scores.

    Returns
    -------
    VertexInspection
    """
    mesh = source if role == "source" else target
    position = np.array(mesh.vertices[vertex], dtype=np.float64)
    unmatched = unmatched_vertices(result, source.n_vertices)
    if role == "source" and unmatched is not None and unmatched[vertex]:
        note = "none, it has no image on the target"
        return VertexInspection(role, vertex, position, error_note=note, distortion_note=note,
                                image_note=f"{note} ({NO_IMAGE_REASON}; shown grey)", unmatched=True)
    if result is None or analysis is None:
        note = "no result (press Run, F5)" if result is None else "computing the analysis"
        return VertexInspection(role, vertex, position, error_note=note, distortion_note=note)
    if role == "source":
        dense = analysis.dense
        image = _surface_image(target, int(dense.faces[vertex]), dense.bary[vertex])
        scores = _source_scores(vertex, image.position, target, result, analysis)
        samples = np.asarray(result.source_vertices)
        own = np.flatnonzero(samples == vertex)
        index = int(own[0]) if len(own) else int(analysis.source_labels[vertex])
        what = f"at this sample (#{index})" if len(own) else \
            f"of its patch's sample #{index} (source vertex {int(samples[index])})"
    else:
        image = _target_image(source, target, analysis.dense, vertex, unmatched)
        if image is None:
            note = f"none, no source vertex has an image on the target ({NO_IMAGE_REASON})"
            return VertexInspection(role, vertex, position, error_note=note, distortion_note=note,
                                    image_note=note)
        through = image.nearest_vertex
        error, note, true_vertex, true_distance = _source_scores(
            through, analysis.dense.to_cartesian(target)[through], target, result, analysis)
        if analysis.truth is not None and analysis.errors is not None:
            note = f"of source vertex {through} (its image's nearest vertex): {note}"
        scores = (error, note, true_vertex, true_distance)
        index = int(analysis.target_labels[vertex])
        what = f"of its patch's embedded point #{index}"
    distortion = float(analysis.distortion[index])
    if not np.isfinite(distortion):
        distortion, what = None, f"none (no weighted pairs) {what}"
    return VertexInspection(role, vertex, position, image, *scores, distortion, what)


def _source_scores(
    vertex: int, image_position: np.ndarray, target: TriMesh, result: Correspondence, analysis: Analysis
) -> tuple[float | None, str, int | None, float | None]:
    """(error, its note, true target vertex, straight-line distance) of a source vertex."""
    truth = analysis.truth
    if truth is None or analysis.errors is None:
        return None, "no ground truth", None, None
    scale = np.sqrt(target.area)
    known = np.flatnonzero(truth.source_vertices == vertex)
    true_vertex = int(truth.target_vertices[known[0]]) if len(known) else None
    true_distance = None if true_vertex is None else \
        float(np.linalg.norm(image_position - target.vertices[true_vertex]) / scale)
    errors = analysis.errors
    if analysis.errors_at_samples:
        samples = np.asarray(result.source_vertices)
        own = np.flatnonzero(samples == vertex)
        if len(own):
            return float(errors[own[0]]), f"geodesic, at this sample (#{int(own[0])})", true_vertex, true_distance
        k = int(analysis.source_labels[vertex])
        return (float(errors[k]), f"geodesic, of its patch's sample #{k} (source vertex {int(samples[k])})",
                true_vertex, true_distance)
    at = np.flatnonzero(analysis.error_report.source_vertices == vertex)
    if len(at):
        return float(errors[at[0]]), "geodesic, at this template point", true_vertex, true_distance
    return None, f"not one of the {len(errors)} template points of the ground truth", true_vertex, true_distance
