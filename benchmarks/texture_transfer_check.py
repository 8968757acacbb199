"""Texture transfer checked exactly on the faces: carried UVs against each file's own UVs.

The ICT faces in ../shared/data/faces share one UV layout and one vertex order. For each
expression E a dense map phi: E -> N onto the neutral face N is computed with the default
solver options (plus ``dense=True``) in two ways: the virtual-makeup path of Section 6.2
(N with its lip mask embedded into E, the dense map inverted: what ``propagate_texture``,
``gmds sequence --mask-source`` and the viewer's sequence panel do), and directly (E
embedded into N, no mask). N's UVs are carried onto E's vertices through phi
(alpha_E = alpha_N o phi) and compared with E's own UVs. The UV error of a vertex is the
Euclidean distance between the two, reported as a share of the UV range (the larger side
of the used UVs' bounding box). The results go into docs/calculus.md between markers.

Usage (from the repository root)::

    .venv/bin/python benchmarks/texture_transfer_check.py [--identities] [--cache DIR]
"""

from __future__ import annotations

import argparse
import io
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from face_data import FACES, lip_mask  # noqa: E402

from gmds_core import GMDSOptions, SurfacePoints, match, propagate_texture, read_mesh  # noqa: E402
from gmds_core.atomic import replace_file  # noqa: E402
from gmds_core.calculus.texture_transfer import carry_uv  # noqa: E402

EXPRESSIONS = ("browInnerUp_L", "cheekPuff_L", "eyeBlink_L", "jawOpen", "mouthPucker", "mouthSmile_L", "mouthSmile_R")
IDENTITIES = ("identity000", "identity001")
PATHS = ("makeup", "direct")
DOC = ROOT / "docs" / "calculus.md"
START, END = "<!-- uv-check:start -->", "<!-- uv-check:end -->"


def vertex_uv(mesh) -> np.ndarray:
    """(M, 2): the UV of every vertex (the faces have one UV per vertex, no seams)."""
    uv = np.full((mesh.n_vertices, 2), np.nan)
    uv[mesh.faces.ravel()] = mesh.uv[mesh.face_uv.ravel()]
    return uv


def expression_to_neutral(name: str, expression, neutral, options: GMDSOptions, path: str,
                          mask, cache: Path | None):
    """Image on the neutral face of every expression vertex, and the seconds it took.

    ``path`` ``"makeup"``: the virtual-makeup path of Section 6.2 (``propagate_texture``
    with the neutral face's lip mask: the cropped neutral face embedded into the expression,
    the dense map inverted). ``"direct"``: the expression matched into the neutral face.
    """
    cached = cache / f"{name}_{path}.npz" if cache else None
    if cached and cached.is_file():
        with np.load(cached) as saved:  # seconds as measured when the map was computed
            return SurfacePoints(saved["faces"], saved["bary"]), float(saved["seconds"])
    start = time.perf_counter()
    if path == "makeup":
        (painted,) = propagate_texture(neutral, [expression], options, reference_mask=mask)
        to_neutral = painted.frame_to_reference
    else:
        to_neutral = match(expression, neutral, options).dense
    seconds = time.perf_counter() - start
    if cached:
        buffer = io.BytesIO()
        np.savez(buffer, faces=to_neutral.faces, bary=to_neutral.bary, seconds=seconds)
        replace_file(cached, buffer.getvalue())
    return to_neutral, seconds


def uv_range(mesh) -> float:
    """The larger side of the bounding box of the UVs the faces use."""
    used = mesh.uv[np.unique(mesh.face_uv)]
    return float(np.max(used.max(axis=0) - used.min(axis=0)))


def check(name: str, neutral, options: GMDSOptions, path: str, mask, cache: Path | None) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        expression = read_mesh(FACES / f"{name}.obj")
    to_neutral, seconds = expression_to_neutral(name, expression, neutral, options, path, mask, cache)
    carried = carry_uv(neutral, to_neutral)
    own = vertex_uv(expression)
    err = np.linalg.norm(carried - own, axis=1) / uv_range(neutral)
    exact = float(np.mean(to_neutral.nearest_vertices(neutral) == np.arange(expression.n_vertices)))
    # the map's own error: distance on the neutral face from phi(v) to vertex v (Euclidean, a lower
    # bound of the geodesic one), over the square root of the area, to tell map error from transfer error
    miss = np.linalg.norm(to_neutral.to_cartesian(neutral) - neutral.vertices, axis=1) / np.sqrt(neutral.area)
    return {
        "name": name, "path": path, "median": float(np.median(err)), "p95": float(np.percentile(err, 95)),
        "mean": float(err.mean()), "max": float(err.max()), "exact": exact, "seconds": seconds,
        "map_error": float(np.median(miss)),
    }


def table(rows: list[dict]) -> str:
    lines = [
        "| mesh | path | median UV error | 95th percentile | mean | max | vertices mapped to themselves "
        "| median map error / sqrt(area) | match time |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        verdict = "" if r["median"] < 0.01 else " (over 1%)"
        lines.append(
            f"| {r['name']} | {r['path']} | {100 * r['median']:.3f}%{verdict} | {100 * r['p95']:.2f}% | {100 * r['mean']:.2f}% | "
            f"{100 * r['max']:.1f}% | {100 * r['exact']:.1f}% | {r['map_error']:.4f} | {r['seconds']:.0f} s |"
        )
    return "\n".join(lines)


def write_doc(text: str) -> None:
    block = f"{START}\n{text}\n{END}"
    if DOC.is_file() and START in DOC.read_text():
        old = DOC.read_text()
        new = old[: old.index(START)] + block + old[old.index(END) + len(END):]
    else:
        new = f"# Calculus of nonrigid surfaces\n\n{block}\n"
    replace_file(DOC, new.encode())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--identities", action="store_true", help="also the two other faces (not isometric)")
    parser.add_argument("--cache", type=Path, help="folder to keep the correspondences in")
    args = parser.parse_args()
    if not FACES.is_dir():
        print(f"no data at {FACES}", file=sys.stderr)
        return 1
    if args.cache:
        args.cache.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        neutral = read_mesh(FACES / "generic_neutral_mesh.obj")
    options = GMDSOptions(dense=True)
    mask = lip_mask(neutral)
    names = EXPRESSIONS + (IDENTITIES if args.identities else ())
    rows = []
    for name in names:
        for path in PATHS:
            rows.append(check(name, neutral, options, path, mask, args.cache))
            r = rows[-1]
            print(f"{name} ({path}): median {100 * r['median']:.3f}%  p95 {100 * r['p95']:.2f}%  "
                  f"({r['seconds']:.0f} s)", flush=True)
    expr = [r for r in rows if r["name"] in EXPRESSIONS and r["path"] == "makeup"]
    passed = all(r["median"] < 0.01 for r in expr)
    text = (
        "For each expression E, a dense map from E onto generic_neutral_mesh N computed with "
        f"`GMDSOptions(dense=True)` (all other options at their defaults: {GMDSOptions().n_samples} samples, "
        f"{GMDSOptions().levels} levels, fast marching, automatic start, no seeds), N's UVs carried onto E's "
        "vertices through it and compared with E's own UVs. Two paths: **makeup**, the virtual makeup of "
        f"Section 6.2 (`propagate_texture` with N's lip mask, {int(mask.sum())} vertices within 0.8 cm of "
        "the mouth's rim: the cropped N embedded into E and the dense map inverted), and **direct** "
        "(E embedded into N, no mask). Errors are Euclidean UV distances as a share of the UV "
        f"range (the larger side of the used UVs' bounding box, {uv_range(neutral):.4f}). Written by "
        "`benchmarks/texture_transfer_check.py"
        + (" --identities" if args.identities else "") + "`.\n\n"
        + table(rows)
        + f"\n\nRequirement (median under 1% of the UV range on all {len(expr)} expressions, makeup path): "
        + ("**met**." if passed else "**not met** (see the rows marked over 1%).")
    )
    if args.identities:
        text += ("\n\nidentity000 and identity001 are other people's faces (not isometric to the neutral "
                 "face); the same vertex id is the same anatomical point, so the check applies, "
                 "but there is no requirement on them.")
    write_doc(text)
    print(f"{'PASS' if passed else 'FAIL'}: written to {DOC}")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
