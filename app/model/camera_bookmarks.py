"""Named camera bookmarks of the views, as plain data that round-trips through JSON text.

A bookmark holds one :class:`CameraPose` per view it was taken of (``"source"``,
``"target"``, ``"superimposed"``). The window keeps the list in its settings; text that is
missing or damaged reads as no bookmarks, so an old or hand-edited store never stops a start.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

__all__ = ["CameraBookmarks", "CameraPose"]


@dataclass(frozen=True)
class CameraPose:
    """Where a camera is and how it looks.

    Attributes
    ----------
    position, focal_point, view_up : (3,) tuple of float
    view_angle : float
        Vertical view angle in degrees.
    """

    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    view_up: tuple[float, float, float]
    view_angle: float

    def to_dict(self) -> dict:
        """JSON-ready values."""
        return {"position": list(self.position), "focal_point": list(self.focal_point),
                "view_up": list(self.view_up), "view_angle": self.view_angle}

    @classmethod
    def from_dict(cls, values: dict) -> CameraPose:
        """The pose of :meth:`to_dict`'s values.

        Raises
        ------
        ValueError
            A missing key, or a vector that is not three finite numbers.
        """
        vectors = []
        for key in ("position", "focal_point", "view_up"):
            vector = np.asarray(values[key], dtype=np.float64)
            if vector.shape != (3,) or not np.isfinite(vector).all():
                raise ValueError(f"camera {key} must be three finite numbers, not {values[key]!r}")
            vectors.append(tuple(float(v) for v in vector))
        angle = float(values["view_angle"])
        if not 0 < angle < 180:
            raise ValueError(f"camera view angle {angle} is not between 0 and 180 degrees")
        return cls(*vectors, angle)


class CameraBookmarks:
    """An ordered list of named bookmarks; a name saved again replaces its bookmark in place."""

    def __init__(self) -> None:
        self._entries: dict[str, dict[str, CameraPose]] = {}

    def names(self) -> list[str]:
        """The names, in the order they were first saved."""
        return list(self._entries)

    def poses(self, name: str) -> dict[str, CameraPose]:
        """The poses of a bookmark, by view.

        Raises
        ------
        KeyError
            No bookmark of that name.
        """
        return dict(self._entries[name])

    def save(self, name: str, poses: dict[str, CameraPose]) -> None:
        """Keep the poses under a (stripped, non-empty) name.

        Raises
        ------
        ValueError
            An empty name or no poses.
        """
        name = name.strip()
        if not name or not poses:
            raise ValueError("a camera bookmark needs a name and at least one view's camera")
        self._entries[name] = dict(poses)

    def remove(self, name: str) -> None:
        """Forget a bookmark (no error if absent)."""
        self._entries.pop(name, None)

    def to_json(self) -> str:
        """The bookmarks as JSON text: a list of ``{"name", "views": {view: pose}}``."""
        return json.dumps([{"name": name, "views": {view: pose.to_dict() for view, pose in poses.items()}}
                           for name, poses in self._entries.items()])

    @classmethod
    def from_json(cls, text: str | None) -> CameraBookmarks:
        """Bookmarks from :meth:`to_json`'s text; None, empty or damaged text gives none.

        A damaged entry is skipped; the others are kept.
        """
        bookmarks = cls()
        try:
            rows = json.loads(text) if text else []
        except (TypeError, ValueError):
            return bookmarks
        for row in rows if isinstance(rows, list) else []:
            try:
                poses = {str(view): CameraPose.from_dict(pose) for view, pose in row["views"].items()}
                bookmarks.save(str(row["name"]), poses)
            except (KeyError, TypeError, ValueError, AttributeError):
                continue
        return bookmarks
