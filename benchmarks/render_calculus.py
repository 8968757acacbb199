"""Render the calculus results on ../shared/data into docs/calculus/*.png (pyvista, off screen).

Body painting of the horse and cat poses, interpolation and exaggeration of a face expression,
a morph between two faces, and the average face with a caricature. Every map is computed by
the solver (default options, dense=True) and kept in a cache folder between runs.

Usage (from the repository root; needs ``pip install pyvista`` in the venv)::

    VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow .venv/bin/python benchmarks/render_calculus.py \
        [--only horse,cat,face,morph,average,makeup] [--cache /tmp/calc_cache]
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

from face_data import lip_mask  # noqa: E402

from gmds_core import (  # noqa: E402
    GMDSOptions,
    SurfacePoints,
    TriMesh,
    blend_pair,
    build_ensemble,
    checkerboard,
    load_correspondence,
    match,
    numbered_grid,
    projection_uv,
    read_mesh,
    read_texture,
    transfer_texture,
)

DATA = ROOT / ".." / "shared" / "data"
OUT = ROOT / "docs" / "calculus"


def load(path: Path) -> TriMesh:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_mesh(path)


def dense_map(source: TriMesh, target: TriMesh, key: str, cache: Path):
    path = cache / f"{key}.npz"
    if path.is_file():
        return load_correspondence(path).dense
    print(f"matching {key} ...", flush=True)
    corr = match(source, target, GMDSOptions(dense=True))
    corr.save(path)
    return corr.dense


def polydata(mesh: TriMesh):
    """pyvista mesh with one point per distinct (vertex, uv) pair, so seams keep their UVs."""
    import pyvista as pv

    if not mesh.has_uv:
        cells = np.hstack([np.full((mesh.n_faces, 1), 3), mesh.faces]).ravel()
        return pv.PolyData(mesh.vertices, cells)
    pairs = np.stack([mesh.faces.ravel(), mesh.face_uv.ravel()], axis=1)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    cells = np.hstack([np.full((mesh.n_faces, 1), 3), inverse.reshape(-1, 3)]).ravel()
    poly = pv.PolyData(mesh.vertices[unique[:, 0]], cells)
    poly.active_texture_coordinates = mesh.uv[unique[:, 1]]
    return poly


def render_row(meshes, images, labels, path: Path, view: str, size=(360, 420)) -> None:
    """One picture per mesh, side by side, each textured with its image."""
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, shape=(1, len(meshes)), window_size=(size[0] * len(meshes), size[1]),
                         border=False)
    for i, (mesh, image, label) in enumerate(zip(meshes, images, labels)):
        plotter.subplot(0, i)
        plotter.set_background("white")
        texture = pv.Texture((np.clip(image, 0, 1) * 255).astype(np.uint8)) if image is not None else None
        poly = polydata(mesh).compute_normals(auto_orient_normals=False, split_vertices=False)
        plotter.add_mesh(poly, texture=texture, color=None if texture else "lightgray", smooth_shading=True,
                         ambient=0.25, diffuse=0.8, specular=0.05)
        plotter.add_text(label, font_size=10, color="black", position="upper_edge")
        # meshes are y up; the animals face along z (seen from their +x side), faces along +z
        plotter.view_vector((1, 0, 0) if view == "side" else (0, 0, 1), viewup=(0, 1, 0))
        plotter.camera.zoom(1.25 if view == "front" else 1.05)
    plotter.screenshot(str(path))
    plotter.close()
    print(f"wrote {path}", flush=True)


def body_painting(kind: str, poses: list[str], image, cache: Path) -> None:
    folder = DATA / "sumner" / f"{kind}-poses"
    reference = load(folder / f"{kind}-reference.obj")
    uv, face_uv = projection_uv(reference, "cylindrical")
    reference = TriMesh(reference.vertices, reference.faces, uv, face_uv, None, reference.name)
    meshes, labels = [reference], ["reference (painted)"]
    for pose in poses:
        other = load(folder / f"{pose}.obj")
        dense = dense_map(other, reference, f"{pose}_to_{kind}-reference", cache)
        meshes.append(transfer_texture(other, reference, dense))
        labels.append(f"{pose} (carried)")
    render_row(meshes, [image] * len(meshes), labels, OUT / f"body_painting_{kind}.png", "side")


def face_blend(expression: str, lambdas, cache: Path, *, true_map: bool = False) -> None:
    """Eq. (8) from the neutral face towards an expression; ``true_map``: the ground-truth
    correspondence (same vertex ids) instead of the computed one, to separate the calculus
    from the solver's error."""
    faces = DATA / "faces"
    neutral = load(faces / "generic_neutral_mesh.obj")
    target = load(faces / f"{expression}.obj")
    if true_map:
        dense = SurfacePoints.from_vertices(target, np.arange(target.n_vertices))
    else:
        dense = dense_map(neutral, target, f"neutral_to_{expression}", cache)
    blend = blend_pair(neutral, target, dense)
    image = numbered_grid(1024)
    meshes = [blend.mesh(lam) for lam in lambdas]
    which = "true map" if true_map else "computed map"
    labels = [f"lambda = {lam:g} ({which})" for lam in lambdas]
    suffix = "_true_map" if true_map else ""
    render_row(meshes, [image] * len(meshes), labels, OUT / f"face_{expression}_blend{suffix}.png", "front")


def face_morph(other: str, lambdas, cache: Path) -> None:
    import tempfile

    from gmds_core import write_texture

    faces = DATA / "faces"
    folder = Path(tempfile.mkdtemp())
    write_texture(checkerboard(1024, 16), folder / "a.png")
    write_texture(numbered_grid(1024), folder / "b.png")
    neutral = load(faces / "generic_neutral_mesh.obj")
    target = load(faces / f"{other}.obj")
    neutral = TriMesh(neutral.vertices, neutral.faces, neutral.uv, neutral.face_uv, str(folder / "a.png"), "neutral")
    target = TriMesh(target.vertices, target.faces, target.uv, target.face_uv, str(folder / "b.png"), other)
    dense = dense_map(neutral, target, f"neutral_to_{other}", cache)
    blend = blend_pair(neutral, target, dense, texture_size=1024)
    meshes = [blend.mesh(lam) for lam in lambdas]
    labels = [f"lambda = {lam:g}" for lam in lambdas]
    render_row(meshes, [blend.image(lam) for lam in lambdas], labels, OUT / f"face_morph_{other}.png", "front")


def face_average(cache: Path) -> None:
    faces = DATA / "faces"
    names = ["generic_neutral_mesh", "identity000", "identity001"]
    meshes = [load(faces / f"{n}.obj") for n in names]
    reference = meshes[0]
    positions = [reference.vertices]
    for name, mesh in zip(names[1:], meshes[1:]):
        dense = dense_map(reference, mesh, f"neutral_to_{name}", cache)
        positions.append(dense.to_cartesian(mesh))
    ensemble = build_ensemble(reference, positions)
    avg = ensemble.average_mesh()
    caricature = TriMesh(ensemble.caricature(positions[1], 2.0), reference.faces, reference.uv, reference.face_uv)
    image = numbered_grid(1024)
    shown = [TriMesh(p, reference.faces, reference.uv, reference.face_uv) for p in ensemble.shapes]
    render_row(shown + [avg, caricature], [image] * 5,
               ["neutral", "identity000 (via map)", "identity001 (via map)", "average",
                "identity000 caricature x2"], OUT / "face_average_caricature.png", "front")


def virtual_makeup(frames: list[str], cache: Path) -> None:
    """The neutral face, painted, onto expression frames with the lip mask (Section 6.2)."""
    from gmds_core import propagate_texture

    faces = DATA / "faces"
    image = read_texture(DATA / "textures" / "texture_1.jpg")
    neutral = load(faces / "generic_neutral_mesh.obj")
    mask = lip_mask(neutral)
    meshes, labels = [neutral], [f"reference ({int(mask.sum())} lip vertices)"]
    for name in frames:
        key = cache / f"makeup_{name}.npz"
        frame = load(faces / f"{name}.obj")
        if key.is_file():
            from gmds_core.map_inversion import invert_dense_map

            back = invert_dense_map(neutral, frame, load_correspondence(key).dense)
            meshes.append(transfer_texture(frame, neutral, back))
        else:
            print(f"matching makeup {name} ...", flush=True)
            (painted,) = propagate_texture(neutral, [frame], reference_mask=mask)
            painted.correspondence.save(key)
            meshes.append(painted.mesh)
        labels.append(f"{name} (lips masked)")
    render_row(meshes, [image] * len(meshes), labels, OUT / "virtual_makeup.png", "front")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="horse,cat,face,morph,average,makeup")
    parser.add_argument("--cache", type=Path, default=Path("/tmp/calc_cache"))
    args = parser.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    OUT.mkdir(parents=True, exist_ok=True)
    only = set(args.only.split(","))
    if "horse" in only:
        body_painting("horse", ["horse-02", "horse-05", "horse-08"], read_texture(DATA / "textures" / "texture_1.jpg"),
                      args.cache)
    if "cat" in only:
        body_painting("cat", ["cat-02", "cat-03", "cat-08"], read_texture(DATA / "textures" / "texture_2.jpg"),
                      args.cache)
    if "face" in only:
        face_blend("mouthSmile_L", [0.0, 0.5, 1.0, 1.5, 2.0], args.cache)
        face_blend("mouthSmile_L", [0.0, 0.5, 1.0, 1.5, 2.0], args.cache, true_map=True)
    if "morph" in only:
        face_morph("identity000", [0.0, 0.25, 0.5, 0.75, 1.0], args.cache)
    if "average" in only:
        face_average(args.cache)
    if "makeup" in only:
        virtual_makeup(["jawOpen", "mouthSmile_L", "mouthPucker"], args.cache)
    return 0


if __name__ == "__main__":
    sys.exit(main())
