"""Which ground truth the viewer uses: identity, a vertex map or template points (no Qt, no reading).

A :class:`TruthSpec` is what the user chose (and what a session stores); ``document.read_truth``
reads it with the core readers of :mod:`gmds_core.io.ground_truth`. Template points come as one
``.vts`` file a mesh; :func:`template_partner` and :func:`mirror_partner` find the target's
files beside the source's when they follow the dataset's naming (``tr_reg_001.off`` ->
``tr_reg_001.vts``, ``tr_reg_001.sym.vts``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from gmds_core import GMDSError

__all__ = ["TruthSpec", "mirror_partner", "template_partner"]

KINDS = ("identity", "map", "vts")


@dataclass(frozen=True)
class TruthSpec:
    """A ground-truth choice.

    Attributes
    ----------
    kind : {"identity", "map", "vts"}
        Same vertex order; a vertex map file; template points.
    paths : tuple of str
        ``()`` for identity, ``(map,)``, or ``(source.vts, target.vts[, target.sym.vts])``.
    one_based : bool
        The vertex map's ids count from 1.
    """

    kind: str
    paths: tuple[str, ...] = ()
    one_based: bool = False

    def __post_init__(self) -> None:
        sizes = {"identity": (0,), "map": (1,), "vts": (2, 3)}
        if self.kind not in KINDS:
            raise GMDSError(f"unknown kind of ground truth {self.kind!r}; expected one of {', '.join(KINDS)}")
        if len(self.paths) not in sizes[self.kind]:
            raise GMDSError(f"a {self.kind} ground truth takes {' or '.join(map(str, sizes[self.kind]))} "
                            f"files, got {len(self.paths)}")

    @classmethod
    def identity(cls) -> TruthSpec:
        """Vertex i of the source is vertex i of the target."""
        return cls("identity")

    @classmethod
    def vertex_map(cls, path: str | os.PathLike, one_based: bool = False) -> TruthSpec:
        """A file whose line i is the target vertex of source vertex i."""
        return cls("map", (str(path),), one_based)

    @classmethod
    def template(cls, source_vts: str | os.PathLike, target_vts: str | os.PathLike,
                 mirror_vts: str | os.PathLike | None = None) -> TruthSpec:
        """Template points: the source's and the target's ``.vts``, and the target's ``.sym.vts``."""
        paths = (str(source_vts), str(target_vts)) + ((str(mirror_vts),) if mirror_vts else ())
        return cls("vts", paths)

    @classmethod
    def parse(cls, value: TruthSpec | str | os.PathLike | dict) -> TruthSpec:
        """A spec from what the command line (``"identity"`` or a path) or a session file holds.

        Raises
        ------
        GMDSError
            When a session's entry is not a ground-truth choice.
        """
        if isinstance(value, TruthSpec):
            return value
        if isinstance(value, dict):
            try:
                return cls(str(value["kind"]), tuple(str(p) for p in value.get("paths", ())),
                           bool(value.get("one_based", False)))
            except (KeyError, TypeError):
                raise GMDSError(f"not a ground-truth choice: {value!r}") from None
        if isinstance(value, (str, os.PathLike)):
            return cls.identity() if str(value) == "identity" else cls.vertex_map(value)
        raise GMDSError(f"not a ground-truth choice: {value!r}")

    def to_meta(self) -> str | dict:
        """What a session stores: ``"identity"``, a 0-based map's path, or a dict for the others."""
        if self.kind == "identity":
            return "identity"
        if self.kind == "map" and not self.one_based:
            return self.paths[0]
        return {"kind": self.kind, "paths": list(self.paths), "one_based": self.one_based}

    def __str__(self) -> str:
        if self.kind == "identity":
            return "identity"
        if self.kind == "map":
            return self.paths[0] + (" (1-based)" if self.one_based else "")
        text = f"template points {self.paths[0]} -> {self.paths[1]}"
        return text + (f", mirror {self.paths[2]}" if len(self.paths) == 3 else "")


def _stem(path: Path) -> str:
    """The name without ``.vts`` or ``.sym.vts``."""
    name = path.name
    for suffix in (".sym.vts", ".vts"):
        if name.lower().endswith(suffix):
            return name[: -len(suffix)]
    return path.stem


def template_partner(source_vts: str | os.PathLike, target_mesh: str | os.PathLike | None) -> Path | None:
    """The target's ``.vts`` beside the source's, named after the target mesh.

    Parameters
    ----------
    source_vts : path-like
        The source's template points, e.g. ``corres/tr_reg_000.vts``.
    target_mesh : path-like or None
        The target mesh file, e.g. ``meshes/tr_reg_001.off``.

    Returns
    -------
    Path or None
        ``corres/tr_reg_001.vts`` when it exists and is not the source's file.
    """
    if target_mesh is None:
        return None
    source_vts = Path(source_vts)
    candidate = source_vts.with_name(f"{Path(target_mesh).stem}.vts")
    if candidate.is_file() and candidate.resolve() != source_vts.resolve():
        return candidate
    return None


def mirror_partner(target_vts: str | os.PathLike) -> Path | None:
    """``TARGET.sym.vts`` beside ``TARGET.vts`` when it exists (the mirrored template points)."""
    target_vts = Path(target_vts)
    candidate = target_vts.with_name(f"{_stem(target_vts)}.sym.vts")
    return candidate if candidate.is_file() and candidate.resolve() != target_vts.resolve() else None
