"""Source vertices with no image on the target (a target with parts missing): which, and in words.

A match onto a target with parts missing (a scan without a hand) flags the source vertices the
target has nothing for (:attr:`gmds_core.Correspondence.unmatched`); their dense images are
only the nearest place the target has. Pure numerics on gmds_core values (no Qt): the views
grey these vertices, the inspector and the hover say they have no image, the Accuracy panel
and the log give their share.
"""

from __future__ import annotations

import numpy as np

from gmds_core import Correspondence, GMDSError

__all__ = ["NO_IMAGE_REASON", "unmatched_legend", "unmatched_summary", "unmatched_vertices"]

#: why an unmatched vertex has no image, as the texts say it
NO_IMAGE_REASON = "the target has parts missing there"


def unmatched_vertices(result: Correspondence | None, n_source_vertices: int) -> np.ndarray | None:
    """The source vertices of a result that have no image on the target.

    Parameters
    ----------
    result : Correspondence or None
    n_source_vertices : int
        Vertex count of the source mesh the result belongs to.

    Returns
    -------
    (n_source_vertices,) bool or None
        True where a source vertex has no image; None without a result, without flags, or
        when every vertex has an image (the views then look as for a whole target).

    Raises
    ------
    GMDSError
        Flags of another length than the source's vertex count (a result of another source).
    """
    flags = None if result is None else result.unmatched
    if flags is None:
        return None
    flags = np.asarray(flags, dtype=bool)
    if flags.shape != (n_source_vertices,):
        raise GMDSError(f"the result flags {flags.size} source vertices as matched or not, "
                        f"but the source has {n_source_vertices}")
    return flags if flags.any() else None


def _amount(unmatched: np.ndarray) -> tuple[str, str]:
    """("12.3 %", "615 vertices"): the share and the count of the flagged vertices."""
    count = int(np.count_nonzero(unmatched))
    percent = 100.0 * count / len(unmatched)
    # a few vertices of a large mesh still read as some, not as 0.0 %
    share = f"{percent:.1f} %" if percent >= 0.1 else "under 0.1 %"
    return share, "1 vertex" if count == 1 else f"{count} vertices"


def unmatched_summary(unmatched: np.ndarray | None) -> str:
    """One sentence on how much of the source has no image, or ``""`` when all of it has one.

    Parameters
    ----------
    unmatched : (M_s,) bool or None
        As :func:`unmatched_vertices` returns it.

    Returns
    -------
    str
        E.g. ``"12.3 % of the source (615 vertices) has no image on the target: the target has
        parts missing there; shown grey"``.
    """
    if unmatched is None or not np.any(unmatched):
        return ""
    share, vertices = _amount(unmatched)
    return f"{share} of the source ({vertices}) has no image on the target: {NO_IMAGE_REASON}; shown grey"


def unmatched_legend(unmatched: np.ndarray | None) -> str:
    """The source view's legend line of the grey vertices, or ``""`` when every vertex has an image.

    Parameters
    ----------
    unmatched : (M_s,) bool or None

    Returns
    -------
    str
        E.g. ``"grey: no image on the target (615 vertices, 12.3 %)"``.
    """
    if unmatched is None or not np.any(unmatched):
        return ""
    share, vertices = _amount(unmatched)
    return f"grey: no image on the target ({vertices}, {share})"
