"""The settings of a match (:class:`GMDSOptions`), checked when they are made."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import GMDSError
from ..geodesics.oracle import GEODESIC_METHODS
from .optimize import OPTIMIZERS

__all__ = ["MASK_CRITERIA", "GMDSOptions"]

MASK_CRITERIA = ("full", "boundary")


@dataclass(frozen=True)
class GMDSOptions:
    """Settings of a match.

    Attributes
    ----------
    n_samples : int
        Source samples N at the finest level.
    levels : int
        Multiresolution levels R. Eight (growth about 1.6 a level) rather than six:
        on the faces, neutral to browInnerUp_L and eyeBlink_L fell from 0.025 to 0.001
        mean error, as eq. (6) starts each level closer to its minimum.
    p : float
        Stress exponent (``float("inf")`` for the max distortion of eq. 3).
    optimizer : {"cg", "steepest", "block"}
    max_iterations : int
        Iterations per level.
    tolerance : float
        Relative stress decrease below which a level stops.
    geodesics : {"fmm", "heat", "pp3d"}
    coarse_points : int
        Points of the coarsest level when no seeds are given.
    target_candidates : int
        Farthest-point candidates on the target searched by the automatic start (128: with
        64 the right assignment was missing among the hypotheses of faust_r 036 -> 039 and
        027 -> 077).
    hypotheses : int
        Coarse assignments refined over ``probe_levels`` levels before one is kept: the best
        that keep the turning sense, of distinct layouts
        (:func:`~gmds_core.solver.coarse_starts.distinct_layouts`); each comes with its image
        under the coarse points' own symmetry (left and right swapped), so both turning senses
        are tried.
    probe_levels : int
        Levels each hypothesis is refined over before they are ranked: those that keep the
        orientation at least half as well as the best one first, then by the signature gap
        (``signature_probe``) or the distortion. When the finished map still comes out
        mirrored, see ``retries``.
    retries : int
        When the finished map turns the surface over (orientation agreement under
        :data:`~gmds_core.solver.quality.DOUBTFUL_ORIENTATION`), up to this many next hypotheses are
        finished as well (with seeds, among those that keep them); the one keeping the
        orientation best is kept.
    signature_probe : int
        Source vertices at which the coarse hypotheses are compared by the wave kernel
        signature (:class:`~gmds_core.spectral.signatures.SignatureCheck`): among those of one
        orientation, the one whose spread and sharpened map carries local shape best is kept,
        not the least distorted; 0 ranks by distortion. A body turned front to back keeps
        its geodesics (faust_r 002 -> 007: distortion 0.0178 turned, 0.0204 right).
    prefer_orientation : bool
        Keep an orientation-preserving hypothesis over a mirrored one (see
        :mod:`~gmds_core.solver.orientation`); needs consistently oriented faces on both meshes.
        Turn it off to match a shape to its mirror image.
    neighbours : int
        Size of the neighbourhood in eq. (6).
    locality : float
        Exponent q of the pair weights ``(d_S / mean d_S) ** -q`` at the finest level,
        reached linearly from 0 at the coarsest. Coarse levels fit all distances
        alike, which fixes the global layout; fine levels trust short geodesics
        more, which are the most accurately computed and the most nearly
        preserved by real deformations (the error floor on the sumner cat falls
        from 0.037 with q = 0 to 0.019 with q = 3; on the automatic match of the cat
        poses 3 to 5 lowers the mean error from 0.044 to 0.040 on cat-04).
    commute_weight, commute_weight_coarse : float
        Weight of the commute-time stress (:mod:`~gmds_core.spectral.laplacian`) added to the
        geodesic stress at the finest and at the coarsest level (geometric in between;
        0 and 0 give the paper's objective alone). It is scaled at the start of each level
        to that fraction of the geodesic stress. With few points the fit is ruled by long
        geodesics, which a pose distorts most (12 % on the sumner cats); commute-time
        distances change 4 % and fix the global layout, the local geodesic stress then the
        detail. On the six sumner pairs over 0.03 with geodesics alone (cat-01, 04, 05, 07,
        horse-07, 09) the mean error fell from 0.036 to 0.028, see docs/accuracy.md. Not used
        with a source mask: cropping changes diffusion everywhere, not only at the cut.
    commute_modes : int
        Laplacian eigenpairs of the commute-time distance.
    repair_ratio : float
        After the first level with at least ``repair_points`` points, a region (the samples
        nearest one coarse sample) whose points carry over this many times the median
        region's share of the stress is re-seated from ``repair_starts`` starts, and kept
        where the objective falls (:mod:`~gmds_core.solver.region_repair`); 0 turns it off. With
        seeds too: they choose the start, they do not pin the coarse points. It turns the horse heads the right way round: horse-03, 07 and 09 from 0.028,
        0.026 and 0.031 to 0.023, 0.017 and 0.021. At the same level, with ``prefer_orientation``,
        the regions whose turning sense disagrees with the rest are re-seated together
        (:func:`~gmds_core.solver.region_repair.reseat_turned_regions`).
    repair_points, repair_starts : int
    realign_points : int
        After the first level with at least this many points (after the repair when both
        fall there), the layout is also re-aligned in the commute-time coordinates
        (:mod:`~gmds_core.spectral.alignment`), optimized from there and kept where the
        objective falls; 0 turns it off. Automatic mode with the commute-time stress only.
        It undoes slow drifts of the whole layout, which the local fine levels do not see:
        cat-07 0.031 -> 0.028 (0.027 at 80 points, which costs 1-3 s more on the horse with
        6 levels, where that level has 105 points; 0.3-0.7 s at 48).
    mask_criterion : {"full", "boundary"}
        How a source mask becomes pair weights: compare geodesics on the cropped and
        the full surface, or (when only the cropped one is trusted) the boundary test.
    dense : bool
        Also map every source vertex.
    coarse_mesh_vertices : int
        A mesh of over twice this many vertices is matched on a decimated copy of about this
        many (:mod:`~gmds_core.solver.decimated`), refinement included, and the map then
        carried to every vertex of the full meshes; 0 matches the meshes as they are. The
        copies keep the rows few and short: 6,000 is a little over the faust_r scans' 5,000,
        on which the map is as good as on the full meshes.
    refine : bool
        Refine the map of every source vertex in the Laplacian eigenbases after eq. (6)
        (:mod:`~gmds_core.spectral.refine`, ZoomOut-style spectral upsampling from the GMDS map);
        only with ``dense``.
    second_start : bool
        Also build a map of every vertex from the wave kernel signatures alone (an
        orientation-aware functional map, :mod:`~gmds_core.solver.second_start`). With ``dense`` and
        ``refine`` and no mask, the finished map and that one are weighed and the better kept:
        GMDS's stress cannot tell a body from its mirror image or its front from its back; on
        faust_r it settled into one of them on 9 of 40 pairs, and this kept the right map on
        each of them. With a mask, it is one more coarse hypothesis instead.
    seed : int
        Seed of the random generator (start of the farthest point sampling).
    gamma, beta : float
        Armijo parameters.
    """

    n_samples: int = 200
    levels: int = 8
    p: float = 2.0
    optimizer: str = "cg"
    max_iterations: int = 100
    tolerance: float = 1e-4
    geodesics: str = "fmm"
    coarse_points: int = 8
    target_candidates: int = 128
    hypotheses: int = 16
    probe_levels: int = 3
    signature_probe: int = 1000
    retries: int = 2
    prefer_orientation: bool = True
    neighbours: int = 10
    locality: float = 5.0
    commute_weight: float = 0.3
    commute_weight_coarse: float = 5.0
    commute_modes: int = 50
    repair_ratio: float = 3.0
    repair_points: int = 48
    repair_starts: int = 4
    realign_points: int = 48
    mask_criterion: str = "full"
    dense: bool = False
    coarse_mesh_vertices: int = 6000
    refine: bool = True
    second_start: bool = True
    seed: int = 0
    gamma: float = 0.3
    beta: float = 0.5

    def __post_init__(self) -> None:
        checks = [
            (self.n_samples >= 3, f"n_samples must be at least 3, got {self.n_samples}"),
            (self.levels >= 1, f"levels must be at least 1, got {self.levels}"),
            (self.p >= 1, f"p must be >= 1 (or inf), got {self.p}"),
            (self.optimizer in OPTIMIZERS, f"optimizer must be one of {', '.join(OPTIMIZERS)}"),
            (self.max_iterations >= 0, "max_iterations must be >= 0"),
            (self.geodesics in GEODESIC_METHODS, f"geodesics must be one of {', '.join(GEODESIC_METHODS)}"),
            (self.coarse_points >= 3, "coarse_points must be at least 3"),
            (self.mask_criterion in MASK_CRITERIA, f"mask_criterion must be one of {', '.join(MASK_CRITERIA)}"),
            (0 < self.gamma < 1 and 0 < self.beta < 1, "gamma and beta must lie in (0, 1)"),
            (self.hypotheses >= 1, "hypotheses must be at least 1"),
            (self.probe_levels >= 1, "probe_levels must be at least 1"),
            (self.locality >= 0, "locality must be >= 0"),
            (self.commute_weight >= 0 and self.commute_weight_coarse >= 0, "commute-time weights must be >= 0"),
            (self.commute_modes >= 1, "commute_modes must be at least 1"),
            (self.repair_ratio == 0 or self.repair_ratio > 1, "repair_ratio must be 0 (off) or over 1"),
            (self.repair_points >= 1 and self.repair_starts >= 1, "repair_points and repair_starts must be at least 1"),
            (self.coarse_mesh_vertices == 0 or self.coarse_mesh_vertices >= 500,
             f"coarse_mesh_vertices must be 0 (off) or at least 500, got {self.coarse_mesh_vertices}"),
            (self.realign_points >= 0, "realign_points must be >= 0 (0 turns the re-alignment off)"),
            (not (self.optimizer == "block" and np.isinf(self.p)),
             "the block-coordinate optimizer needs a finite p: the max does not split by point"),
        ]
        for ok, message in checks:
            if not ok:
                raise GMDSError(message)

    @property
    def uses_commute_time(self) -> bool:
        """Whether the commute-time stress is added at some level."""
        return max(self.commute_weight, self.commute_weight_coarse) > 0

    def with_commute_time(self, on: bool) -> GMDSOptions:
        """These options with the commute-time stress off (both weights 0), or on: kept as they
        are when already on, else the default weights."""
        if on == self.uses_commute_time:
            return self
        weights = GMDSOptions() if on else GMDSOptions(commute_weight=0.0, commute_weight_coarse=0.0)
        return replace(self, commute_weight=weights.commute_weight, commute_weight_coarse=weights.commute_weight_coarse)

    @property
    def uses_basin_escapes(self) -> bool:
        """Whether the region re-seating or the spectral re-alignment runs (automatic mode)."""
        return self.repair_ratio > 0 or self.realign_points > 0

    def with_basin_escapes(self, on: bool) -> GMDSOptions:
        """These options with both basin escapes off, or on: kept as they are when already on,
        else the defaults."""
        if on == self.uses_basin_escapes:
            return self
        source = GMDSOptions() if on else GMDSOptions(repair_ratio=0.0, realign_points=0)
        return replace(self, repair_ratio=source.repair_ratio, realign_points=source.realign_points)

    def commute_weight_at(self, fraction: float) -> float:
        """Weight of the commute-time stress at ``fraction`` of the way from the coarsest level (0)
        to the finest (1): geometric between the two weights, linear when one of them is 0."""
        fine, coarse = self.commute_weight, self.commute_weight_coarse
        if fine > 0 and coarse > 0:
            return coarse ** (1 - fraction) * fine**fraction
        return coarse + (fine - coarse) * fraction
