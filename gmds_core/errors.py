"""Exceptions raised at the library's boundary, with messages meant for users."""

from __future__ import annotations

__all__ = ["GMDSError", "MeshError", "MeshWarning"]


class GMDSError(ValueError):
    """Bad input to a GMDS computation: the message says what is wrong and what to do."""


class MeshError(GMDSError):
    """A mesh file that cannot be used as it is; the message names the file and the problem."""


class MeshWarning(UserWarning):
    """A mesh file was usable but not clean (it was repaired or has a known defect); the message says what."""
