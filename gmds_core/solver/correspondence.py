"""The result of a match: source samples, their images on the target, and the solve's history."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_write
from ..errors import GMDSError
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import BoolArray, FloatArray, IndexArray
from .quality import MatchQuality

__all__ = ["Correspondence", "LevelRecord", "load_correspondence"]


@dataclass(frozen=True)
class LevelRecord:
    """One multiresolution level (Fig. 11 of the paper).

    Attributes
    ----------
    source_vertices : (n,) int
        Source samples of the level.
    initial : SurfacePoints
        Where the level's points started on the target.
    final : SurfacePoints
        Where they ended.
    stress : float
        Objective at the end of the level.
    distortion : float
        Objective in distance units.
    iterations : int
    """

    source_vertices: IndexArray
    initial: SurfacePoints
    final: SurfacePoints
    stress: float
    distortion: float
    iterations: int


@dataclass(frozen=True)
class Correspondence:
    """Map from source samples (and optionally every source vertex) to target surface points.

    Attributes
    ----------
    source_vertices : (N,) int
        Sample vertex ids on the source, in farthest-point order.
    target_points : SurfacePoints
        Image of each sample on the target.
    stress : float
        Final objective (weighted stress per pair, eq. 7 to the p-th power), with the source
        lengths in target units (scaled by the square root of the area ratio; for a source with
        parts missing, of the share of the target its first map covers).
    distortion : float
        Final objective in distance units.
    weights : (N, N) float
        Pair weights used (zeros where a mask made a geodesic inconsistent).
    levels : tuple of LevelRecord
    dense : SurfacePoints or None
        Image of every source vertex (``n_source_vertices`` points), when asked for.
    quality : MatchQuality or None
        Unitless figures of the match and its doubts (:mod:`~gmds_core.solver.quality`).
    unmatched : (n_source_vertices,) bool or None
        Source vertices with no image on the target, which has parts missing there
        (:mod:`~gmds_core.solver.partial_target`); their ``dense`` images are the nearest place the
        target has, not a correspondence. None when the target covers the whole source.
    """

    source_vertices: IndexArray
    target_points: SurfacePoints
    stress: float
    distortion: float
    weights: FloatArray
    levels: tuple[LevelRecord, ...] = field(default=())
    dense: SurfacePoints | None = None
    quality: MatchQuality | None = None
    unmatched: BoolArray | None = None

    def target_positions(self, target: TriMesh) -> FloatArray:
        """(N, 3) float: the sample images in space."""
        return self.target_points.to_cartesian(target)

    def save(self, path: str | os.PathLike) -> None:
        """Write the correspondence to an ``.npz`` file, atomically.

        Keys: ``source_vertices`` (N,), ``target_faces`` (N,), ``target_barycentric``
        (N, 3), ``stress``, ``distortion``, ``weights`` (N, N), per-level arrays
        ``level_sizes``, ``level_initial_faces``/``_barycentric`` and
        ``level_stress``, and with a dense map ``dense_target_faces`` (M,) and
        ``dense_target_barycentric`` (M, 3), ``unmatched`` (M,) bool for a target with parts
        missing, and the unitless figures of the match
        ``relative_distortion``, ``orientation_agreement`` and ``doubts`` (one sentence each,
        empty when nothing looks wrong).
        """
        path = Path(path)
        arrays = {
            "source_vertices": self.source_vertices,
            "target_faces": self.target_points.faces,
            "target_barycentric": self.target_points.bary,
            "stress": np.float64(self.stress),
            "distortion": np.float64(self.distortion),
            "weights": self.weights.astype(np.float32),
        }
        if self.levels:
            arrays["level_sizes"] = np.array([len(lv.source_vertices) for lv in self.levels])
            arrays["level_stress"] = np.array([lv.stress for lv in self.levels])
            arrays["level_distortion"] = np.array([lv.distortion for lv in self.levels])
            arrays["level_iterations"] = np.array([lv.iterations for lv in self.levels])
            arrays["level_initial_faces"] = np.concatenate([lv.initial.faces for lv in self.levels])
            arrays["level_initial_barycentric"] = np.concatenate([lv.initial.bary for lv in self.levels])
            arrays["level_final_faces"] = np.concatenate([lv.final.faces for lv in self.levels])
            arrays["level_final_barycentric"] = np.concatenate([lv.final.bary for lv in self.levels])
        if self.quality is not None:
            arrays["relative_distortion"] = np.float64(self.quality.relative_distortion)
            arrays["orientation_agreement"] = np.float64(self.quality.orientation)
            arrays["doubts"] = np.array(self.quality.doubts, dtype=str)
        if self.dense is not None:
            arrays["dense_target_faces"] = self.dense.faces
            arrays["dense_target_barycentric"] = self.dense.bary
        if self.unmatched is not None:
            arrays["unmatched"] = np.asarray(self.unmatched, dtype=bool)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(path) as fh:
            np.savez_compressed(fh, **arrays)


def load_correspondence(path: str | os.PathLike) -> Correspondence:
    """Read a correspondence written by :meth:`Correspondence.save`.

    Raises
    ------
    GMDSError
        When the file is missing, not an npz archive, damaged, lacks the required keys, or
        holds arrays of inconsistent sizes or non-finite barycentric coordinates.
    """
    path = Path(path)
    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        raise GMDSError(f"{path}: no such correspondence file") from None
    except OSError as exc:
        raise GMDSError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    with fh:  # np.load leaves a file it opened itself open when the archive is damaged
        try:
            data = np.load(fh, allow_pickle=False)
        except Exception as exc:
            raise GMDSError(f"{path}: not a correspondence file ({exc})") from None
        if not hasattr(data, "files"):
            raise GMDSError(f"{path}: holds a single array, not a correspondence; write it with `gmds match`")
        with data:
            missing = {"source_vertices", "target_faces", "target_barycentric"} - set(data.files)
            if missing:
                raise GMDSError(f"{path}: missing {', '.join(sorted(missing))}; write it with `gmds match`")
            try:
                return _correspondence_from_arrays(data)
            except KeyError as exc:
                raise GMDSError(f"{path}: incomplete correspondence file ({exc.args[0]}); write it again "
                                "with `gmds match`") from None
            except GMDSError as exc:
                raise GMDSError(f"{path}: {exc}; write it again with `gmds match`") from None
            except Exception as exc:  # a damaged member of the zip archive
                raise GMDSError(f"{path}: damaged correspondence file ({type(exc).__name__}: {exc})") from None


def _surface_points(data, faces_key: str, bary_key: str, rows: slice | None = None) -> SurfacePoints:
    """SurfacePoints from two arrays of an archive, checked for matching sizes and finite values."""
    faces, bary = np.asarray(data[faces_key]), np.asarray(data[bary_key], dtype=np.float64)
    if rows is not None:
        faces, bary = faces[rows], bary[rows]
    if faces.ndim != 1 or bary.shape != (len(faces), 3):
        raise GMDSError(f"{faces_key} has shape {faces.shape} and {bary_key} {bary.shape}, "
                        "expected (N,) and (N, 3)")
    if faces.dtype.kind not in "iu" or (len(faces) and faces.min() < 0):
        raise GMDSError(f"{faces_key} must hold non-negative face ids")
    if not np.isfinite(bary).all():
        raise GMDSError(f"{bary_key} holds NaN or infinite values")
    return SurfacePoints(faces, bary)


def _correspondence_from_arrays(data) -> Correspondence:
    source_vertices = np.asarray(data["source_vertices"])
    if source_vertices.ndim != 1 or source_vertices.dtype.kind not in "iu" or (
            len(source_vertices) and source_vertices.min() < 0):
        raise GMDSError("source_vertices must be a list of non-negative vertex ids")
    n = len(source_vertices)
    target_points = _surface_points(data, "target_faces", "target_barycentric")
    if len(target_points) != n:
        raise GMDSError(f"{n} source vertices but {len(target_points)} target points")
    levels: list[LevelRecord] = []
    if "level_sizes" in data.files:
        start = 0
        sizes = data["level_sizes"]
        for r, size in enumerate(sizes):
            sl = slice(start, start + int(size))
            levels.append(
                LevelRecord(
                    source_vertices[: int(size)],
                    _surface_points(data, "level_initial_faces", "level_initial_barycentric", sl),
                    _surface_points(data, "level_final_faces", "level_final_barycentric", sl),
                    float(data["level_stress"][r]),
                    float(data["level_distortion"][r]),
                    int(data["level_iterations"][r]),
                )
            )
            start += int(size)
    dense = None
    if "dense_target_faces" in data.files:
        dense = _surface_points(data, "dense_target_faces", "dense_target_barycentric")
    unmatched = np.asarray(data["unmatched"], dtype=bool) if "unmatched" in data.files else None
    if unmatched is not None and (unmatched.ndim != 1 or (dense is not None and len(unmatched) != len(dense))):
        raise GMDSError(f"unmatched has shape {unmatched.shape}, expected one flag per source vertex")
    weights = data["weights"].astype(np.float64) if "weights" in data.files else np.ones((n, n))
    if weights.shape != (n, n):
        raise GMDSError(f"weights has shape {weights.shape}, expected ({n}, {n})")
    quality = None
    if "relative_distortion" in data.files:
        doubts = tuple(str(d) for d in np.asarray(data["doubts"]).ravel()) if "doubts" in data.files else ()
        orientation = float(data["orientation_agreement"]) if "orientation_agreement" in data.files else float("nan")
        quality = MatchQuality(float(data["relative_distortion"]), orientation, doubts)
    return Correspondence(
        source_vertices=source_vertices.astype(np.int64),
        target_points=target_points,
        stress=float(data["stress"]) if "stress" in data.files else float("nan"),
        distortion=float(data["distortion"]) if "distortion" in data.files else float("nan"),
        weights=weights,
        levels=tuple(levels),
        dense=dense,
        quality=quality,
        unmatched=unmatched,
    )
