"""Interpolation and extrapolation of geometry and texture, eq. (8) of the paper.

``s_lambda(s) = (1 - lambda) s_t(s) + lambda s_{t+dt}(phi(s))`` for every source vertex s,
after the target has been rigidly aligned to the source through the correspondence. lambda
in [0, 1] interpolates (temporal super-resolution, morphing between two shapes), lambda > 1
exaggerates the change (an expression), lambda < 0 goes the other way.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import GMDSError
from ..io.texture_images import read_texture, resample_texture
from ..map_inversion import check_dense_map
from ..mesh import TriMesh
from ..surface_points import SurfacePoints
from ..typed import FloatArray
from .rigid_alignment import RigidTransform, fit_rigid
from .texture_transfer import transfer_colors, transfer_texture

__all__ = ["Blend", "blend_pair", "insert_frames", "lerp"]


def lerp(start: FloatArray, end: FloatArray, lam: float) -> FloatArray:
    """``(1 - lam) * start + lam * end`` for arrays of one shape (eq. 8)."""
    start, end = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    if start.shape != end.shape:
        raise GMDSError(f"cannot blend arrays of shapes {start.shape} and {end.shape}")
    if not np.isfinite(lam):
        raise GMDSError(f"lambda must be a finite number, got {lam}")
    return (1.0 - lam) * start + lam * end


@dataclass(frozen=True, eq=False)
class Blend:
    """Two shapes in correspondence, ready to be blended at any lambda.

    Attributes
    ----------
    source : TriMesh
        The shape at lambda = 0; its faces (and UVs) are those of every blend.
    end : (M, 3) float
        Target positions at phi(s) for every source vertex, in the source's frame.
    alignment : RigidTransform
        The rigid motion that took the target into the source's frame.
    start_colors, end_colors : (M, k) float or None
        Per-vertex colours of the source and the target carried through phi.
    start_image, end_image : (H, W, 3) float or None
        The source's texture and the target's texture resampled into the source's UV
        layout (texels the target texture does not reach keep the source's colour).
    """

    source: TriMesh
    end: FloatArray
    alignment: RigidTransform
    start_colors: FloatArray | None = None
    end_colors: FloatArray | None = None
    start_image: FloatArray | None = None
    end_image: FloatArray | None = None

    def vertices(self, lam: float) -> FloatArray:
        """(M, 3) float: eq. (8) at ``lam``."""
        return lerp(self.source.vertices, self.end, lam)

    def colors(self, lam: float) -> FloatArray | None:
        """(M, k) float in [0, 1]: blended per-vertex colours, or None without colours."""
        if self.start_colors is None or self.end_colors is None:
            return None
        return np.clip(lerp(self.start_colors, self.end_colors, lam), 0.0, 1.0)

    def image(self, lam: float) -> FloatArray | None:
        """(H, W, 3) float in [0, 1]: texture blended pixel by pixel, or None without images."""
        if self.start_image is None or self.end_image is None:
            return None
        return np.clip(lerp(self.start_image, self.end_image, lam), 0.0, 1.0)

    def mesh(self, lam: float) -> TriMesh:
        """The blended shape: the source's faces and UVs with eq. (8) vertices."""
        return replace(self.source, vertices=self.vertices(lam), name=f"{self.source.name} blend {lam:g}")


def blend_pair(
    source: TriMesh,
    target: TriMesh,
    dense: SurfacePoints,
    *,
    align: bool = True,
    source_colors: FloatArray | None = None,
    target_colors: FloatArray | None = None,
    texture_size: int | None = None,
) -> Blend:
    """Prepare the blend of ``source`` towards ``target`` through a dense map.

    Parameters
    ----------
    source : TriMesh
        M_s vertices.
    target : TriMesh
        M_t vertices.
    dense : SurfacePoints
        Image on ``target`` of every source vertex (``Correspondence.dense``).
    align : bool
        Rigidly align the target to the source first (weighted Kabsch over the mapped
        vertex pairs, weights the source vertex areas). Turn it off when the two are
        already in one frame and their rigid motion is part of what to interpolate.
    source_colors : (M_s, k) float, optional
    target_colors : (M_t, k) float, optional
        Per-vertex colours to blend (both or neither).
    texture_size : int, optional
        When both meshes have UVs and a texture image, blend the images at this
        resolution (default: the source image's width).

    Returns
    -------
    Blend
    """
    check_dense_map(source, target, dense)
    if (source_colors is None) != (target_colors is None):
        raise GMDSError("give colours for both meshes or for neither")
    mapped = dense.to_cartesian(target)
    alignment = RigidTransform.identity()
    if align:
        alignment = fit_rigid(mapped, source.vertices, source.vertex_areas + 1e-300)
        mapped = alignment.apply(mapped)
    start_colors = end_colors = None
    if source_colors is not None:
        start_colors = np.asarray(source_colors, dtype=np.float64)
        if start_colors.shape[0] != source.n_vertices:
            raise GMDSError(f"{start_colors.shape[0]} source colours for {source.n_vertices} vertices")
        end_colors = transfer_colors(source, target, dense, target_colors)
    start_image = end_image = None
    if _has_image(source) and _has_image(target):
        start_image = read_texture(source.texture_path)
        size = texture_size or start_image.shape[1]
        if start_image.shape[:2] != (size, size):
            start_image = _resized(start_image, size)
        carried = transfer_texture(source, target, dense)
        end_image, covered = resample_texture(source, carried, read_texture(target.texture_path), size)
        end_image = np.where(covered[:, :, None], end_image, start_image)
    return Blend(source, mapped, alignment, start_colors, end_colors, start_image, end_image)


def _has_image(mesh: TriMesh) -> bool:
    return mesh.has_uv and mesh.texture_path is not None


def _resized(image: FloatArray, size: int) -> FloatArray:
    from PIL import Image

    data = Image.fromarray(np.clip(np.rint(image * 255), 0, 255).astype(np.uint8), "RGB")
    return np.asarray(data.resize((size, size), Image.Resampling.BILINEAR), dtype=np.float64) / 255.0


def insert_frames(
    frames: Sequence[TriMesh], dense_maps: Sequence[SurfacePoints], k: int, *, align: bool = False
) -> list[TriMesh]:
    """Temporal super-resolution: ``k`` interpolated frames between each two frames.

    Parameters
    ----------
    frames : sequence of TriMesh
        T frames (their meshes may differ from frame to frame).
    dense_maps : sequence of SurfacePoints
        T - 1 maps; ``dense_maps[i]`` sends every vertex of ``frames[i]`` onto ``frames[i + 1]``.
    k : int
        Frames to insert in each interval (k >= 0).
    align : bool
        Remove the rigid motion between frames before interpolating (off by default: in a
        video the motion of the head is part of the motion to interpolate).

    Returns
    -------
    list of TriMesh
        ``(T - 1) * (k + 1) + 1`` frames: each given frame followed by ``k`` frames at
        lambda = j / (k + 1) in its own mesh, the last given frame at the end.
    """
    if k < 0:
        raise GMDSError(f"the number of frames to insert must be >= 0, got {k}")
    if len(frames) < 2:
        raise GMDSError(f"super-resolution needs at least two frames, got {len(frames)}")
    if len(dense_maps) != len(frames) - 1:
        raise GMDSError(f"{len(frames)} frames need {len(frames) - 1} maps between them, got {len(dense_maps)}")
    out: list[TriMesh] = []
    for i, dense in enumerate(dense_maps):
        blend = blend_pair(frames[i], frames[i + 1], dense, align=align)
        out.append(frames[i])
        out.extend(blend.mesh(j / (k + 1)) for j in range(1, k + 1))
    out.append(frames[-1])
    return out
