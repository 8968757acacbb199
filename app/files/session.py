"""Sessions: mesh paths, seeds, mask, parameters and result in one file, written atomically.

A session file is an uncompressed-zip ``.npz`` archive: ``meta`` holds JSON text (format
version, mesh paths, seeds, parameters, ground-truth choice, colour mode), ``mask`` the
source mask, and ``result/*`` the arrays of :meth:`gmds_core.Correspondence.save`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gmds_core import Correspondence, GMDSError, GMDSOptions, load_correspondence
from gmds_core.atomic import atomic_write

from ..model.seeds import SeedPairs

#: asked where a session's mesh went: (role, path it is not at) -> its new path, or None
Locate = Callable[[str, Path], "Path | None"]

__all__ = ["SESSION_SUFFIX", "Session", "read_session", "write_session"]

SESSION_SUFFIX = ".gmds"
FORMAT = "gmds-viewer-session"
VERSION = 1


@dataclass
class Session:
    """What a session file holds.

    Attributes
    ----------
    source_path, target_path : Path or None
    seeds : SeedPairs
    mask : (M_s,) bool or None
    options : GMDSOptions
    result : Correspondence or None
    truth : str, dict or None
        The ground-truth choice as :meth:`app.truth_spec.TruthSpec.to_meta` writes it:
        ``"identity"``, a 0-based vertex map's path, or a dict (1-based maps, template points).
    colour_mode : str
    camera_bookmarks : str
        The views' named cameras (:meth:`app.model.camera_bookmarks.CameraBookmarks.to_json`).
    """

    source_path: Path | None
    target_path: Path | None
    seeds: SeedPairs = field(default_factory=SeedPairs)
    mask: np.ndarray | None = None
    options: GMDSOptions = field(default_factory=GMDSOptions)
    result: Correspondence | None = None
    truth: str | dict | None = None
    colour_mode: str = "shape"
    camera_bookmarks: str = ""


def _path_entry(path: Path | None, folder: Path) -> dict | None:
    if path is None:
        return None
    path = Path(path).resolve()
    return {"absolute": str(path), "relative": os.path.relpath(path, folder.resolve())}


def _resolve(entry: dict | None, folder: Path, session: Path, role: str, locate: Locate | None) -> Path | None:
    if entry is None:
        return None
    for candidate in (Path(entry["absolute"]), folder / entry["relative"]):
        if candidate.is_file():
            return candidate
    found = locate(role, Path(entry["absolute"])) if locate is not None else None
    if found is not None:
        return Path(found)
    raise GMDSError(
        f"{session}: the {role} mesh {entry['absolute']} it refers to is missing "
        f"(also not at {folder / entry['relative']})"
        + ("; choose Locate… to say where it went" if locate is not None else "")
    )


def write_session(path: str | os.PathLike, session: Session) -> None:
    """Write a session file atomically (temporary file in the same folder, then rename).

    Parameters
    ----------
    path : path-like
    session : Session
    """
    path = Path(path)
    folder = path.parent
    options = dataclasses.asdict(session.options)
    if options["p"] == float("inf"):
        options["p"] = "inf"
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "source": _path_entry(session.source_path, folder),
        "target": _path_entry(session.target_path, folder),
        "seeds": [list(pair) for pair in session.seeds.pairs],
        "options": options,
        "truth": session.truth,
        "colour_mode": session.colour_mode,
        "camera_bookmarks": session.camera_bookmarks,
    }
    arrays = {"meta": np.array(json.dumps(meta))}
    if session.mask is not None:
        arrays["mask"] = np.asarray(session.mask, dtype=bool)
    with tempfile.TemporaryDirectory() as scratch:
        if session.result is not None:
            result_file = Path(scratch) / "result.npz"
            session.result.save(result_file)  # the core's own format, nested under result/
            with np.load(result_file, allow_pickle=False) as data:
                arrays.update({f"result/{key}": data[key] for key in data.files})
        with atomic_write(path) as fh:
            np.savez_compressed(fh, **arrays)


def read_session(path: str | os.PathLike, locate: Locate | None = None) -> Session:
    """Read a session file.

    Parameters
    ----------
    path : path-like
    locate : callable (role, missing path) -> path or None, optional
        Asked where a mesh went that is neither at its absolute nor at its relative place.

    Raises
    ------
    GMDSError
        Missing file, not a session (damaged, truncated, another format), or meshes it
        names that are gone; the message names the file.
    """
    path = Path(path)
    if not path.is_file():
        raise GMDSError(f"{path}: no such session file")
    try:
        with (
            open(path, "rb") as fh,
            np.load(fh, allow_pickle=False) as data,
        ):  # own handle: closed on errors too
            arrays = {key: data[key] for key in data.files}
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise GMDSError(f"{path}: not a readable session file (damaged or another format: {exc})") from None
    try:
        meta = json.loads(str(arrays["meta"]))
        if meta.get("format") != FORMAT:
            raise ValueError("wrong format tag")
        if int(meta.get("version", 0)) > VERSION:
            raise GMDSError(f"{path}: written by a newer viewer (version {meta['version']})")
        options = dict(meta["options"])
        if options.get("p") == "inf":
            options["p"] = float("inf")
        known = {f.name for f in dataclasses.fields(GMDSOptions)}
        opts = GMDSOptions(**{k: v for k, v in options.items() if k in known})
        seeds = SeedPairs(tuple((int(s), int(t)) for s, t in meta["seeds"]))
    except GMDSError:
        raise
    except (KeyError, ValueError, TypeError) as exc:
        raise GMDSError(f"{path}: damaged session file ({type(exc).__name__}: {exc})") from None
    folder = path.parent
    result = None
    result_arrays = {k[len("result/") :]: v for k, v in arrays.items() if k.startswith("result/")}
    if result_arrays:
        with tempfile.TemporaryDirectory() as scratch:
            result_file = Path(scratch) / "result.npz"
            np.savez(result_file, **result_arrays)
            try:
                result = load_correspondence(result_file)
            except GMDSError as exc:
                raise GMDSError(f"{path}: damaged result in the session ({exc})") from None
    return Session(
        source_path=_resolve(meta.get("source"), folder, path, "source", locate),
        target_path=_resolve(meta.get("target"), folder, path, "target", locate),
        seeds=seeds,
        mask=arrays.get("mask"),
        options=opts,
        result=result,
        truth=meta.get("truth"),
        colour_mode=meta.get("colour_mode", "shape"),
        camera_bookmarks=str(meta.get("camera_bookmarks", "")),  # none in sessions before them
    )
