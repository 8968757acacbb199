"""A second map of every vertex, from the signatures, and the choice between it and GMDS's.

GMDS can settle a body into its mirror image or with its front on its back, whose stress is as
low as the right map's (:mod:`~gmds_core.spectral.functional_map`). The orientation-aware functional map
starts from the wave kernel signatures alone, so it fails elsewhere (on faust_r: where GMDS was
right, it was often front onto back or limbs swapped; where GMDS was turned over, it was right).
Both dense maps are scored and the better one kept:

1. a map whose small probe triangles keep their turning sense less than half as well as the
   other's is a mirror image, or partly one: it loses;
2. otherwise the lower product of the signature gap (local shape carried onto like shape), the
   relative distortion (geodesics kept) and the rigid misfit of small discs
   (:mod:`~gmds_core.solver.local_rigidity`: pieces of the surface moved as solids) wins: a map
   that is right in every sense is low in each, a front-to-back map keeps geodesics but not the
   signatures nor the shape of the discs, a map with limbs swapped matches the signatures of
   look-alike places but not the geodesics. Between GMDS's map and the signatures'
   (:func:`better_layout`) the product is divided by the square root of the orientation agreement.

On 40 faust_r pairs the rule kept the better of the two maps on every pair when it was written
(mean error of the kept map 0.0206, of the better one 0.0205; GMDS alone 0.106, the functional map
alone 0.070). The functional map alone is now 0.024 (right on 38 of 40): narrower signature bands
(:attr:`~gmds_core.spectral.functional_map.FunctionalMapOptions.energy_width`) and a refinement
that searches the whole target up to ``GLOBAL_MODES`` modes.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from ..geodesics.oracle import GeodesicOracle
from ..mesh import TriMesh
from ..spectral.functional_map import FunctionalMapOptions, oriented_functional_map, point_map
from ..spectral.refine import RefineOptions, RefineReport, iter_refine, spectral_bases
from ..spectral.signatures import signature_modes
from ..surface_points import SurfacePoints
from ..typed import FloatArray, IndexArray
from .local_rigidity import SourcePatches, rigid_misfit
from .quality import assess_match
from .signature_check import SignatureCheck

__all__ = ["MapScore", "better_layout", "better_map", "iter_signature_map", "preference_keys", "score_map"]

#: basis sizes up to which the signatures' map is refined by a search over the whole target
#: (:attr:`~gmds_core.spectral.refine.RefineOptions.global_modes`): its point map is wrong in
#: places by a limb's width or more (0.03-0.3 on faust_r), where the descent from it stays
GLOBAL_MODES = 60


def iter_signature_map(source: TriMesh, target: TriMesh,
                       options: FunctionalMapOptions | None = None) -> Generator[RefineReport, None, SurfacePoints]:
    """The orientation-aware functional map's point map, refined; a generator of refinement steps.

    Returns
    -------
    SurfacePoints
        The image of every source vertex.
    """
    options = options or FunctionalMapOptions()
    c = oriented_functional_map(source, target, options)
    modes = signature_modes(source, target, options.signature_modes)
    phi_s, phi_t = spectral_bases(source, target, modes)
    start = SurfacePoints.from_vertices(target, point_map(c, phi_s, phi_t))
    return (yield from iter_refine(source, target, start, RefineOptions(global_modes=GLOBAL_MODES)))


@dataclass(frozen=True)
class MapScore:
    """How a map of every vertex looks without ground truth.

    Attributes
    ----------
    gap : float
        Signature gap at the probe vertices (:meth:`SignatureCheck.score`).
    orientation : float
        Orientation agreement of the probe triangles, in [-1, 1].
    distortion : float
        Relative distortion of the map at the samples (:func:`~gmds_core.solver.quality.assess_match`).
    seed_offset : float
        Mean distance of the seeds' images from their targets over the square root of the
        target's area (0 without seeds).
    rigidity : float
        :func:`~gmds_core.solver.local_rigidity.rigid_misfit` of the map: how far small pieces of
        the source are from being moved rigidly (1 when not measured).
    """

    gap: float
    orientation: float
    distortion: float
    seed_offset: float = 0.0
    rigidity: float = 1.0

    @property
    def product(self) -> float:
        """Signature gap x distortion x rigid misfit: what the rules of the choice weigh."""
        return self.gap * self.distortion * self.rigidity


def score_map(check: SignatureCheck, d_source: FloatArray, weights: FloatArray, target_oracle: GeodesicOracle,
              samples: IndexArray, dense: SurfacePoints, seed_offset: float = 0.0,
              patches: SourcePatches | None = None) -> MapScore:
    """Score a map of every source vertex.

    Parameters
    ----------
    check : SignatureCheck
    d_source : (N, N) float
        Source distances between the samples, in target units.
    weights : (N, N) float
        Pair weights of the match.
    target_oracle : GeodesicOracle
    samples : (N,) int
        Source samples.
    dense : SurfacePoints
        The image of every source vertex.
    seed_offset : float
        :attr:`MapScore.seed_offset`, measured by the caller.
    patches : SourcePatches, optional
        Source discs of :attr:`MapScore.rigidity` (not measured without them).
    """
    gap, orientation = check.score(dense.subset(check.probe).nearest_vertices(check.target))
    distortion = assess_match(d_source, weights, target_oracle, dense.subset(samples)).relative_distortion
    rigidity = 1.0 if patches is None else rigid_misfit(patches, check.target, dense)
    return MapScore(gap, orientation, distortion, seed_offset, rigidity)


def preference_keys(seed_offsets, orientations, scores, seed_slack: float = float("inf"), *,
                    prefer_orientation: bool = True, held_back=None) -> list[tuple]:
    """Sort keys of candidate maps, lowest first: the one rule of the coarse ranking and the final choice.

    First the maps that keep the seeds (offset within ``seed_slack`` of the lowest), then those
    not ``held_back``, then the maps that keep the orientation at least half as well as the
    best one (a map half mirrored, agreement near 0, is no better than a mirror image), then the
    lowest score.

    Parameters
    ----------
    seed_offsets, orientations, scores : sequences of float, one per map
    seed_slack : float
    prefer_orientation : bool
    held_back : sequence of bool, optional
        Maps to take only when no other keeps the seeds.
    """
    best_offset, best = min(seed_offsets), max(orientations)
    held_back = held_back if held_back is not None else [False] * len(scores)
    return [(off > best_offset + seed_slack, back, prefer_orientation and o < 0.5 * best, score)
            for off, back, o, score in zip(seed_offsets, held_back, orientations, scores)]


def better_map(scores: list[MapScore], seed_slack: float = float("inf")) -> int:
    """Index of the map to keep (:func:`preference_keys`, scored by the gap times the distortion)."""
    return _lowest(scores, [s.product for s in scores], seed_slack)


def better_layout(scores: list[MapScore], seed_slack: float = float("inf")) -> int:
    """Index of the map to keep of GMDS's and the signatures' maps: as :func:`better_map`, the product
    divided by the square root of the orientation agreement.

    GMDS's finished map minimized the distortion and the signatures' map did not, so a body GMDS
    turned round (a near isometry) still had a distortion 6-9 % under the right map's, and kept
    its place on the gap x distortion when the gaps were 3 % apart (faust_r 026 -> 050 with the
    source at 2,000 vertices: 0.531 against 0.0295 off), while its orientation agreement was lower
    (+0.47 against +0.62). Recorded on 140 cases (40 faust_r pairs whole, 40 with the source
    decimated, 40 partial sources, the 19 cat and horse poses, lion -> cat; docs/accuracy.md), the
    two maps' true errors under this rule: wrong maps kept 8 -> 7, horse-10 0.0117 -> 0.0086, none
    worse by more than 0.0014. Other rules lost right maps: the orientation agreement itself as the
    divisor (faust_r 042 -> 069 0.021 -> 0.040), the distortion counted only above 25 % over the
    lower one (019 -> 048 with a hole 0.020 -> 0.19).
    """
    return _lowest(scores, [s.product / np.sqrt(max(s.orientation, 1e-3)) for s in scores], seed_slack)


def _lowest(scores: list[MapScore], weighed: list[float], seed_slack: float) -> int:
    keys = preference_keys([s.seed_offset for s in scores], [s.orientation for s in scores], weighed, seed_slack)
    return min(range(len(keys)), key=keys.__getitem__)
