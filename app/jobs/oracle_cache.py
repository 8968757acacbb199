"""Geodesic oracles kept across runs, and the reports of their creation."""

from __future__ import annotations

import warnings
from collections.abc import Generator

from gmds_core import GeodesicOracle, IterationReport, TriMesh

__all__ = ["OracleCache", "oracle_reports"]


class OracleCache:
    """Geodesic oracles by mesh and method, reused across runs (their rows stay cached).

    Only the running job touches it (one job at a time), from the worker thread.
    """

    def __init__(self) -> None:
        self._oracles: dict[tuple[int, str], tuple[TriMesh, GeodesicOracle]] = {}

    def get(self, mesh: TriMesh, method: str) -> tuple[GeodesicOracle, list[str]]:
        """The oracle of a mesh, and the warnings its creation gave (e.g. a method fallback)."""
        key = (id(mesh), method)
        if key in self._oracles and self._oracles[key][0] is mesh:
            return self._oracles[key][1], []
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            oracle = GeodesicOracle(mesh, method)
        self._oracles = {k: v for k, v in self._oracles.items() if v[0] is not mesh or k[1] != method}
        self._oracles[key] = (mesh, oracle)
        return oracle, [str(w.message) for w in caught]

    def forget(self, keep: tuple[TriMesh | None, ...]) -> None:
        """Drop the oracles of meshes no longer shown."""
        self._oracles = {k: v for k, v in self._oracles.items() if any(v[0] is m for m in keep)}


def oracle_reports(
    cache: OracleCache, meshes: tuple[TriMesh, TriMesh], method: str
) -> Generator[IterationReport, None, tuple[GeodesicOracle, GeodesicOracle]]:
    """Get both oracles, yielding a report for every warning; returns them."""
    oracles = []
    for mesh in meshes:
        oracle, notes = cache.get(mesh, method)
        for note in notes:
            yield IterationReport("geodesics", message=f"warning: {note}")
        oracles.append(oracle)
    return tuple(oracles)
