"""Seed pairs: source vertex i is known to match target vertex j."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gmds_core.io.vertex_files import parse_seeds

__all__ = ["SeedPairs", "parse_seed_pairs"]


@dataclass(frozen=True)
class SeedPairs:
    """An immutable list of seed pairs (the undo stack keeps snapshots of it).

    Attributes
    ----------
    pairs : tuple of (int, int)
        ``(source vertex, target vertex)``; pair ``k`` is drawn with number ``k + 1``.
    """

    pairs: tuple[tuple[int, int], ...] = ()

    def __len__(self) -> int:
        return len(self.pairs)

    @property
    def source(self) -> np.ndarray:
        """(k,) int: source vertices."""
        return np.array([s for s, _ in self.pairs], dtype=np.int64)

    @property
    def target(self) -> np.ndarray:
        """(k,) int: target vertices."""
        return np.array([t for _, t in self.pairs], dtype=np.int64)

    def of_role(self, role: str) -> np.ndarray:
        """(k,) int: the vertices on ``"source"`` or ``"target"``."""
        return self.source if role == "source" else self.target

    def added(self, source_vertex: int, target_vertex: int) -> SeedPairs:
        """A copy with one more pair."""
        return SeedPairs((*self.pairs, (int(source_vertex), int(target_vertex))))

    def moved(self, index: int, role: str, vertex: int) -> SeedPairs:
        """A copy with one end of pair ``index`` on another vertex."""
        s, t = self.pairs[index]
        pair = (int(vertex), t) if role == "source" else (s, int(vertex))
        return SeedPairs((*self.pairs[:index], pair, *self.pairs[index + 1 :]))

    def removed(self, index: int) -> SeedPairs:
        """A copy without pair ``index`` (later pairs are renumbered)."""
        return SeedPairs(self.pairs[:index] + self.pairs[index + 1 :])

    def as_text(self) -> str:
        """The pairs in the command-line form ``12,40,77:3,99,150``."""
        return ",".join(str(s) for s, _ in self.pairs) + ":" + ",".join(str(t) for _, t in self.pairs)


def parse_seed_pairs(text: str) -> SeedPairs:
    """Read seed pairs written as source ids, a colon, target ids (``12,40,77:3,99,150``).

    Raises
    ------
    GMDSError
        On any other form or unequal counts.
    """
    src, tgt = parse_seeds(text, label="seeds")
    return SeedPairs(tuple(zip(src.tolist(), tgt.tolist(), strict=True)))
