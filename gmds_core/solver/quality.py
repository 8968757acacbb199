"""How far a match can be trusted: unitless figures and the doubts they raise, with what to try.

The stress of a match is in squared length units and weighted towards short pairs at the fine
levels, so it cannot be compared between pairs. The figures here can:

- the *relative distortion*: the root mean square of ``d_S - d_Q`` over all sample pairs
  (source lengths scaled to the target's size), divided by the square root of the target's
  area: 0.04-0.065 for two poses of one body or of two people (long geodesics change most),
  0.05-0.075 between a lion and a cat or a horse and a camel. A map that puts the head on the
  feet leaves residuals of a good part of the body's size.
- the *orientation agreement* of the samples (:func:`~gmds_core.solver.orientation.orientation_agreement`):
  about +0.5 on right maps, negative on a mirror image or on a body whose front is mapped
  onto its back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geodesics.interpolation import pair_distances
from ..geodesics.oracle import GeodesicOracle
from ..surface_points import SurfacePoints
from ..typed import FloatArray

__all__ = ["SEED_SLACK", "MatchQuality", "assess_match"]

#: relative distortion above which a map is reported doubtful. Right maps measured 0.04-0.065
#: (faust_r poses, sumner cat poses, lion -> cat 0.049), horse -> camel 0.074; a cat embedded in
#: a horse, legs on legs, 0.053: the figure tells gross failures, not a plausible wrong map
DOUBTFUL_DISTORTION = 0.1
#: how far (over the square root of the target's area) the seeds' images may lie from the seeds
#: for a map to count as keeping them: seeds are clicks, a few per cent off; a right map at 20
#: samples is itself 0.05 off; a mirror image or a front-to-back map puts a hand or the face
#: 0.2-0.5 away
SEED_SLACK = 0.1
#: orientation agreement below which a map is reported doubtful
DOUBTFUL_ORIENTATION = 0.2

ADVICE = (
    "try 3-6 seed pairs on clear landmarks (press S in the viewer, or gmds match --seeds), "
    "paint a mask over parts that differ (open mouth, missing pieces), or more samples"
)


@dataclass(frozen=True)
class MatchQuality:
    """Unitless figures of a match and the doubts they raise.

    Attributes
    ----------
    relative_distortion : float
        RMS pair residual over the square root of the target's area.
    orientation : float
        Orientation agreement of the samples, in [-1, 1] (nan when not measured).
    doubts : tuple of str
        One sentence per reason to doubt the map, each ending with what to try; empty for a
        map that looks right.
    """

    relative_distortion: float
    orientation: float
    doubts: tuple[str, ...] = ()

    @property
    def doubtful(self) -> bool:
        """Whether any figure says the map is probably wrong."""
        return bool(self.doubts)

    def summary(self) -> str:
        """One line: the figures, and the doubts if any."""
        line = f"relative distortion {self.relative_distortion:.4f}, orientation agreement {self.orientation:+.2f}"
        return line + ("; DOUBTFUL: " + " ".join(self.doubts) if self.doubts else "")


def assess_match(
    d_source: FloatArray,
    weights: FloatArray,
    target_oracle: GeodesicOracle,
    points: SurfacePoints,
    orientation: float = float("nan"),
    seed_offset: float = 0.0,
) -> MatchQuality:
    """Figures and doubts of a finished match.

    Parameters
    ----------
    d_source : (N, N) float
        Source geodesic distances between the samples, in target units (scaled by the size ratio).
    weights : (N, N) float
        Pair weights of the match (zero for pairs a mask made inconsistent).
    target_oracle : GeodesicOracle
    points : SurfacePoints
        The samples' images.
    orientation : float, optional
        Orientation agreement of the samples; nan when not measured (seeded or masked matches
        of non-orientable meshes).
    seed_offset : float, optional
        Mean distance of the seeds' images from their targets over the square root of the
        target's area; over :data:`SEED_SLACK` the map is doubtful.

    Returns
    -------
    MatchQuality
    """
    d_target = pair_distances(target_oracle, points).distances
    used = weights > 0
    np.fill_diagonal(used, False)
    residual = (d_source - d_target)[used]
    relative = float(np.sqrt(np.mean(residual**2)) / np.sqrt(target_oracle.mesh.area)) if residual.size else 0.0
    doubts = []
    if relative > DOUBTFUL_DISTORTION:
        doubts.append(
            f"Geodesic distances disagree by {relative:.3f} of the shape's size on average: the shapes are far "
            f"from isometric or the map is wrong in places; {ADVICE}."
        )
    if orientation < DOUBTFUL_ORIENTATION:
        doubts.append(
            f"The map turns the surface over in many places (orientation agreement {orientation:+.2f}): probably "
            f"a mirror image, or front mapped onto back; {ADVICE}."
        )
    if seed_offset > SEED_SLACK:
        doubts.append(
            f"The map puts the seeds {seed_offset:.2f} of the shape's size from where they were clicked on "
            "average: the surfaces fit better another way; check the seeds (left and right, front and back), "
            "or add seeds on clear landmarks."
        )
    return MatchQuality(relative, orientation, tuple(doubts))
