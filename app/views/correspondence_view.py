"""Surface colours of both views: plain, Voronoi patches, dense map, distortion, error; hover marks.

Patches (Fig. 4): every vertex takes the colour of its geodesically nearest sample (source)
or embedded point (target), one colour per point on both surfaces. The dense view carries
coordinate colours from the target to the source through the dense map. The masked region
is tinted on the source whatever the mode, and so are the source vertices with no image on
a target that has parts missing (:mod:`app.model.unmatched`): grey over the mode's colours,
and the hover marks no image for them.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QObject, Signal
from scipy.spatial import cKDTree

from gmds_core import GMDSError, carry_values

from ..model.document import Document
from ..model.unmatched import NO_IMAGE_REASON, unmatched_legend, unmatched_vertices
from .mesh_view import MeshView
from .palette import (
    HOVER_RGB,
    MASK_RGB,
    NO_IMAGE_RGB,
    SURFACE_RGB,
    coordinate_colours,
    distinct_colours,
    scalar_colours,
    to_rgb8,
)
from .texture_view import without_image

__all__ = ["COLOUR_MODES", "CorrespondenceView", "tinted"]

#: colour modes and their menu names
COLOUR_MODES = {
    "shape": "Shape",
    "patches": "Correspondence patches",
    "dense": "Dense map (colours carried target -> source)",
    "distortion": "Per-point distortion",
    "error": "Error against ground truth",
    "texture": "Texture (carried target -> source)",
}

#: how strongly the mask tint covers the surface colour
MASK_ALPHA = 0.7
#: colour map of the scalar modes: light for small values (readable on the dark background), red for large
SCALAR_CMAP = "YlOrRd"
#: the scalar modes and the top of their colour range (over sqrt(area)), until the user sets it
DEFAULT_RANGES = {"distortion": 0.1, "error": 0.1}


def tinted(rgb: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """(M, 3) uint8: colours with the masked vertices tinted red."""
    out = np.array(rgb, dtype=np.uint8)
    if mask is not None and mask.any():
        out[mask] = np.round((1 - MASK_ALPHA) * out[mask] + MASK_ALPHA * MASK_RGB).astype(np.uint8)
    return out


class CorrespondenceView(QObject):
    """Keeps the surface colours of both views in step with the document and the colour mode.

    Parameters
    ----------
    document : Document
    views : dict of str -> MeshView

    Signals
    -------
    message(str)
        Status text: why a mode shows nothing yet, or what the hovered point maps to.
    """

    message = Signal(str)

    def __init__(self, document: Document, views: dict[str, MeshView]) -> None:
        super().__init__()
        self._doc, self._views = document, views
        self.mode = "shape"
        self._base: dict[str, np.ndarray | None] = dict.fromkeys(views)
        self._dense_positions: np.ndarray | None = None
        #: the source vertices the tree of dense images holds (those with an image), (k,) int
        self._matched: np.ndarray | None = None
        self._dense_tree: cKDTree | None = None
        #: gives the "texture" mode its colours (a TextureView); set by the window
        self.texture = None
        #: what the views draw as textures in the "texture" mode: role -> Painted (mesh with UVs, image)
        self._textures: dict = {}
        #: top of the colour range of each scalar mode (fixed, so two results compare by colour)
        self.ranges = dict(DEFAULT_RANGES)
        document.mesh_changed.connect(lambda _role: self.refresh())
        document.result_changed.connect(self.refresh)
        document.mask_changed.connect(self._on_mask_changed)

    def set_range(self, mode: str, top: float) -> None:
        """The colour range of a scalar mode (:data:`DEFAULT_RANGES`) becomes ``0 .. top``."""
        if mode not in self.ranges or not top > 0:
            raise ValueError(f"a colour range is a positive top for one of {', '.join(self.ranges)}, not {mode} {top}")
        self.ranges[mode] = float(top)
        if self.mode == mode:
            self.refresh()

    def set_mode(self, mode: str) -> None:
        """Switch the colour mode (see :data:`COLOUR_MODES`)."""
        if mode not in COLOUR_MODES:
            raise ValueError(f"unknown colour mode {mode!r}")
        self.mode = mode
        self.refresh()

    # -------------------------------------------------------------- colours
    def _plain(self, role: str) -> np.ndarray:
        return np.tile(SURFACE_RGB, (self._doc.mesh(role).n_vertices, 1))

    def _mode_colours(self) -> tuple[dict[str, np.ndarray], str]:
        """Base colours of both roles for the current mode, and a legend line."""
        doc = self._doc
        plain = {role: self._plain(role) for role in self._views}
        analysis, result = doc.analysis, doc.result
        if self.mode == "shape":
            return plain, ""
        if result is None:
            self.message.emit(f"{COLOUR_MODES[self.mode]}: run the solver first (F5)")
            return plain, ""
        if analysis is None:
            self.message.emit(f"{COLOUR_MODES[self.mode]}: computing patches and dense map...")
            return plain, ""
        if self.mode == "texture":
            if self.texture is None:
                return plain, ""
            try:
                painted, legend = self.texture.shown()
            except GMDSError as exc:
                self.message.emit(f"texture: {exc}")
                return plain, ""
            # an image is drawn through the UVs, untinted (white); coordinate colours are vertex colours
            self._textures = {role: p for role, p in painted.items() if p.image is not None}
            unmatched = self.unmatched()
            if "source" in self._textures and unmatched is not None:
                # faces with no image at any corner show the grey, not the texture smeared there
                blank = unmatched[doc.mesh("source").faces].all(axis=1)
                self._textures["source"] = without_image(painted["source"], blank)
            return {role: np.full_like(plain[role], 255) if p.image is not None else to_rgb8(p.colours)
                    for role, p in painted.items()}, legend
        n = len(result.source_vertices)
        src_lab, tgt_lab = analysis.source_labels, analysis.target_labels
        if self.mode == "patches":
            palette = distinct_colours(n)
            return {"source": palette[src_lab], "target": palette[tgt_lab]}, f"{n} patches"
        if self.mode == "dense":
            target = doc.mesh("target")
            target_rgb = coordinate_colours(target.vertices)
            carried = carry_values(target, analysis.dense, target_rgb)
            return {
                "source": np.round(carried).astype(np.uint8),
                "target": target_rgb,
            }, "target coordinates carried to the source"
        top = self.ranges[self.mode]
        if self.mode == "distortion":
            rgb, _, _ = scalar_colours(analysis.distortion, 0.0, top, cmap=SCALAR_CMAP)
            return {
                "source": rgb[src_lab],
                "target": rgb[tgt_lab],
            }, f"per-point distortion / sqrt(area), colour bar 0 .. {top:.3g}"
        if analysis.errors is None:
            self.message.emit("error view: choose a ground truth (Solve > Ground truth)")
            return plain, ""
        legend = f"geodesic error / sqrt(area), colour bar 0 .. {top:.3g}; mean {analysis.error_report.mean:.4f}"
        if not analysis.errors_at_samples:
            return self._template_error_colours(analysis, top), legend + " at the template points (grey: none)"
        rgb, _, _ = scalar_colours(analysis.errors, 0.0, top, cmap=SCALAR_CMAP)
        return {
            "source": rgb[src_lab],
            "target": rgb[tgt_lab],
        }, legend

    def _template_error_colours(self, analysis, hi: float) -> dict[str, np.ndarray]:
        """Errors known only at template points: those vertices coloured, the others grey.

        A source vertex shows the error of its template point through the dense map, its true
        target vertex the same error; a vertex at several template points shows the largest.
        """
        report, truth = analysis.error_report, analysis.truth
        colours = {}
        for role, vertices in (("source", report.source_vertices), ("target", truth.target_vertices)):
            values = np.full(self._doc.mesh(role).n_vertices, np.nan)
            np.fmax.at(values, vertices, analysis.errors)
            colours[role] = scalar_colours(values, 0.0, hi, cmap=SCALAR_CMAP)[0]
        return colours

    def refresh(self) -> None:
        """Recompute and apply both views' colours."""
        if any(self._doc.mesh(role) is None for role in self._views):
            for role, view in self._views.items():
                if self._doc.mesh(role) is not None:
                    self._base[role] = self._plain(role)
                    view.set_colours(self._shown(role))
            return
        self._textures = {}
        base, legend = self._mode_colours()
        if legend:  # what is shown replaces a stale "run the solver first" or "computing..."
            self.message.emit(f"{COLOUR_MODES[self.mode]}: {legend}")
        self._base = base
        self._dense_positions = self._matched = self._dense_tree = None
        scalar = self.mode in self.ranges and legend != ""
        no_image = unmatched_legend(self.unmatched())
        for role, view in self._views.items():
            view.set_text("legend", legend if role == "target" else no_image, "lower_left", 9)
            view.set_colour_bar(self.mode if scalar and role == "target" else None, SCALAR_CMAP,
                                0.0, self.ranges.get(self.mode, 1.0))
            view.set_colours(self._shown(role))
            painted = self._textures.get(role)
            view.set_texture(None if painted is None else painted.mesh, None if painted is None else painted.image)

    def unmatched(self) -> np.ndarray | None:
        """(M_s,) bool: the shown result's source vertices with no image on the target, or None."""
        source = self._doc.mesh("source")
        return None if source is None else unmatched_vertices(self._doc.result, source.n_vertices)

    def _shown(self, role: str, ids: np.ndarray | None = None) -> np.ndarray:
        """(M, 3) uint8, or (k, 3) of ``ids``: the base colours as drawn (source: no image grey, mask tint)."""
        base = self._base[role]
        if role != "source":
            return base
        out = np.array(base if ids is None else base[ids], dtype=np.uint8)
        unmatched, mask = self.unmatched(), self._doc.mask
        if unmatched is not None:
            out[unmatched if ids is None else unmatched[ids]] = NO_IMAGE_RGB
        return tinted(out, mask if ids is None or mask is None else mask[ids])

    def _on_mask_changed(self, ids) -> None:
        base, mask = self._base.get("source"), self._doc.mask
        view = self._views["source"]
        if base is None or mask is None or len(base) != len(mask):
            return
        if ids is None:
            view.set_colours(self._shown("source"))
            return
        ids = np.asarray(ids)
        view.set_colours(self._shown("source", ids), ids)  # only the dab's vertices change

    # ---------------------------------------------------------------- hover
    def image_of(self, role: str, vertex: int) -> np.ndarray | None:
        """Where a vertex of one surface goes on the other.

        Parameters
        ----------
        role : {"source", "target"}
        vertex : int

        Returns
        -------
        (3,) float or None
            On the target, the dense image of a source vertex; on the source, the vertex with an
            image whose dense image is nearest to the target vertex. None without an analysed
            result, for a source vertex with no image on the target, or when none has one.
        """
        analysis = self._doc.analysis
        if analysis is None:
            return None
        source, target = self._doc.mesh("source"), self._doc.mesh("target")
        if self._dense_positions is None:
            self._dense_positions = analysis.dense.to_cartesian(target)
            unmatched = self.unmatched()
            # an unmatched vertex's dense image is the target's nearest place: no preimage of it
            self._matched = np.arange(source.n_vertices) if unmatched is None else np.flatnonzero(~unmatched)
            self._dense_tree = cKDTree(self._dense_positions[self._matched])
        if role == "source":
            return None if self._has_no_image(role, vertex) else self._dense_positions[vertex]
        if not len(self._matched):
            return None
        _, nearest = self._dense_tree.query(target.vertices[vertex])
        return source.vertices[int(self._matched[nearest])]

    def _has_no_image(self, role: str, vertex: int) -> bool:
        """Whether a vertex is a source vertex the shown result gives no image on the target."""
        unmatched = self.unmatched() if role == "source" and vertex >= 0 else None
        return unmatched is not None and bool(unmatched[vertex])

    def mark(self, role: str, vertex: int) -> None:
        """Mark a vertex of one view and its image on the other (vertex -1 clears)."""
        other = "target" if role == "source" else "source"
        if self._has_no_image(role, vertex):
            # marked on the source alone: the target has nothing to show for it
            if self._views[other].has_overlay("hover"):
                self._views[other].remove_overlay("hover")
            here = self._doc.mesh(role).vertices[vertex]
            self._views[role].set_overlay("hover", here[None], HOVER_RGB, size=18)
            self.message.emit(f"{role} vertex {vertex} has no image on the {other}: {NO_IMAGE_REASON}")
            return
        image = None if vertex < 0 else self.image_of(role, vertex)
        if image is None:
            for view in self._views.values():
                if view.has_overlay("hover"):
                    view.remove_overlay("hover")
            return
        here = self._doc.mesh(role).vertices[vertex]
        self._views[role].set_overlay("hover", here[None], HOVER_RGB, size=18)
        self._views[other].set_overlay("hover", image[None], HOVER_RGB, size=18)
        self.message.emit(
            f"{role} vertex {vertex} -> {other} point ({image[0]:.3f}, {image[1]:.3f}, {image[2]:.3f})"
        )

    def on_hovered(self, role: str, vertex: int, position) -> None:
        """Mark the hovered vertex's image."""
        self.mark(role, vertex)
