"""The ``gmds`` subcommands of Sections 5-6: transfer-texture, blend, average, sequence."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from .correspondence import load_correspondence
from .errors import GMDSError
from .generated_textures import GENERATED_TEXTURES, PROJECTIONS, coordinate_colors, generated_texture, projection_uv
from .geodesics import GEODESIC_METHODS
from .gmds import GMDSOptions, GMDSProblem
from .mesh import TriMesh
from .sequence_dask_command import add_dask_options
from .surface_points import SurfacePoints
from .texture_images import read_texture
from .typed import FloatArray

__all__ = ["add_calculus_commands"]


# ------------------------------------------------------------------ shared pieces
def _add_solver_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("matching (when no --map is given)")
    g.add_argument("--samples", type=int, default=200)
    g.add_argument("--levels", type=int, default=GMDSOptions.levels)
    g.add_argument("--iterations", type=int, default=100, help="iterations per level")
    g.add_argument("--geodesics", choices=GEODESIC_METHODS, default="fmm")
    g.add_argument("--seed", type=int, default=0, help="random seed")
    g.add_argument("--largest-component", action="store_true", help="keep only the largest connected piece")


def _solver_options(args) -> GMDSOptions:
    return GMDSOptions(n_samples=args.samples, levels=args.levels, max_iterations=args.iterations,
                       geodesics=args.geodesics, seed=args.seed, dense=True)


def _read(path: str, args) -> TriMesh:
    from .mesh_io import read_mesh

    return read_mesh(path, largest_component=args.largest_component)


def _dense_map(source: TriMesh, target: TriMesh, args) -> SurfacePoints:
    """The dense map source -> target: from --map, or computed with a progress bar."""
    from .cli import _run_match

    if getattr(args, "map", None):
        corr = load_correspondence(args.map)
        if corr.dense is None:
            raise GMDSError(f"{args.map} has no dense map: write it with `gmds match {source.name} "
                            f"{target.name} --dense`")
        if len(corr.dense) != source.n_vertices or corr.dense.faces.max() >= target.n_faces:
            raise GMDSError(f"{args.map}: its dense map does not go from {source.name} "
                            f"({source.n_vertices} vertices) into {target.name}")
        return corr.dense
    return _run_match(GMDSProblem(source, target), _solver_options(args), sys.stderr).dense


def _paint(mesh: TriMesh, generate: str | None, projection: str, texture: str | None
           ) -> tuple[TriMesh, FloatArray | None, FloatArray | None]:
    """The mesh ready to lend its texture: (mesh with UVs, image to write, vertex colours)."""
    if generate == "coords":
        return mesh, None, coordinate_colors(mesh)
    if generate is None and texture is None:
        if not mesh.has_uv:
            raise GMDSError(f"{mesh.name} has no texture coordinates: pass --generate "
                            f"{'|'.join(GENERATED_TEXTURES)}|coords or --texture IMAGE")
        return mesh, None, None
    if not mesh.has_uv:
        uv, face_uv = projection_uv(mesh, projection)
        mesh = TriMesh(mesh.vertices, mesh.faces, uv, face_uv, None, mesh.name)
    image = read_texture(texture) if texture else generated_texture(generate)
    return mesh, image, None


def _write(mesh: TriMesh, path: Path, image=None, colors=None) -> None:
    from .obj_export import write_textured_obj

    if image is not None or colors is not None:
        write_textured_obj(mesh, path, image=image, vertex_colors=colors)
    else:
        from .mesh_io import write_mesh

        write_mesh(mesh, path)


def _numbered(path: Path, index: int, count: int) -> Path:
    return path.with_name(f"{path.stem}-{index:0{len(str(count - 1))}d}{path.suffix}")


def _out_obj(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() != ".obj":
        raise GMDSError(f"{path}: the output is written as .obj (with .mtl and .png beside it)")
    if not path.parent.is_dir():
        raise GMDSError(f"{path}: the destination folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise GMDSError(f"{path}: cannot write into {path.parent}; choose another place")
    return path


# -------------------------------------------------------------- transfer-texture
def _cmd_transfer_texture(args) -> int:
    from .texture_transfer import transfer_colors, transfer_texture

    out = _out_obj(args.output)
    textured, image, colors = _paint(_read(args.textured, args), args.generate, args.projection, args.texture)
    other = _read(args.other, args)
    dense = _dense_map(other, textured, args)
    if args.reference_output:
        _write(textured, _out_obj(args.reference_output), image, colors)
    if colors is not None:
        _write(other, out, colors=transfer_colors(other, textured, dense, colors))
    else:
        carried = transfer_texture(other, textured, dense)
        _write(carried, out, image=image)
    print(f"texture of {textured.name} carried onto {other.name} ({other.n_vertices} vertices), written to {out}")
    return 0


# ------------------------------------------------------------------------ blend
def _lambdas(args) -> list[float]:
    if args.morph is not None:
        if args.morph < 2:
            raise GMDSError(f"--morph {args.morph}: a morph needs at least 2 frames")
        return np.linspace(0.0, 1.0, args.morph).tolist()
    try:
        values = [float(v) for v in args.lam.split(",") if v.strip()]
    except ValueError:
        raise GMDSError(f"--lambda {args.lam!r}: give numbers separated by commas, e.g. 0,0.5,1.5") from None
    if not values or not np.all(np.isfinite(values)):
        raise GMDSError(f"--lambda {args.lam!r}: give at least one finite number")
    return values


def _cmd_blend(args) -> int:
    from tqdm import tqdm

    from .blending import blend_pair

    out = _out_obj(args.output)
    lambdas = _lambdas(args)
    source, target = _read(args.source, args), _read(args.target, args)
    dense = _dense_map(source, target, args)
    blend = blend_pair(source, target, dense, align=not args.no_align)
    paths = [out] if len(lambdas) == 1 else [_numbered(out, i, len(lambdas)) for i in range(len(lambdas))]
    for lam, path in tqdm(list(zip(lambdas, paths)), file=sys.stderr, desc="writing", disable=None):
        _write(blend.mesh(lam), path, image=blend.image(lam))
    shown = ", ".join(f"{v:g}" for v in lambdas)
    print(f"blended {source.name} -> {target.name} at lambda {shown}; written to "
          f"{paths[0]}" + (f" .. {paths[-1].name}" if len(paths) > 1 else ""))
    return 0


# ---------------------------------------------------------------------- average
def _cmd_average(args) -> int:
    from tqdm import tqdm

    from .ensemble import build_ensemble, corresponding_positions

    out = _out_obj(args.output)
    if args.amount is not None and not args.caricature:
        raise GMDSError("--amount goes with --caricature MESH")
    meshes = [_read(p, args) for p in tqdm(args.meshes, file=sys.stderr, desc="reading", disable=None)]
    reference = meshes[0]
    if args.match:
        positions = [reference.vertices] + [
            corresponding_positions(reference, m, _dense_map(reference, m, args)) for m in meshes[1:]
        ]
    else:
        positions = [_same_vertices(m, reference) for m in meshes]
    ensemble = build_ensemble(reference, positions)
    _write(ensemble.average_mesh(), out)
    print(f"average of {len(meshes)} shapes written to {out}")
    if args.caricature:
        shape = _read(args.caricature, args)
        q = (corresponding_positions(reference, shape, _dense_map(reference, shape, args))
             if args.match else _same_vertices(shape, reference))
        amount = 1.5 if args.amount is None else args.amount
        path = out.with_name(f"{out.stem}-caricature{out.suffix}")
        _write(replace(reference, vertices=ensemble.caricature(q, amount)), path)
        print(f"caricature of {shape.name} (amount {amount:g}) written to {path}")
    if args.pca:
        basis = ensemble.pca(min(args.pca, len(meshes)))
        path = out.with_suffix(".pca.npz")
        _save_basis(basis, path)
        shares = ", ".join(f"{e:.1%}" for e in basis.explained)
        print(f"{len(basis.std)} principal components (variance {shares}) written to {path}")
    return 0


def _same_vertices(shape: TriMesh, reference: TriMesh) -> FloatArray:
    if shape.n_vertices != reference.n_vertices:
        raise GMDSError(f"{shape.name} has {shape.n_vertices} vertices but {reference.name} has "
                        f"{reference.n_vertices}: pass --match to compute correspondences")
    return shape.vertices


def _save_basis(basis, path: Path) -> None:
    import io

    from .atomic import replace_file

    buffer = io.BytesIO()
    np.savez_compressed(buffer, mean=basis.mean, components=basis.components, std=basis.std,
                        explained=basis.explained)
    replace_file(path, buffer.getvalue())


# --------------------------------------------------------------------- sequence
def _cmd_sequence(args) -> int:
    from tqdm import tqdm

    from .vertex_files import read_mask
    from .sequence import frames_in_folder, iter_texture_propagation

    from .sequence_dask_command import run_dask_sequence, wants_dask

    dask = wants_dask(args)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    reference, image, colors = _paint(_read(args.reference, args), args.generate, args.projection, args.texture)
    if image is not None:  # one image file for all frames
        from .distributed_sequence import with_texture_file

        reference, image = with_texture_file(reference, image, out), None
    frames = frames_in_folder(args.folder, exclude=[args.reference])
    mask = read_mask(args.mask_source, reference.n_vertices) if args.mask_source else None
    if dask:
        return run_dask_sequence(args, reference, colors, frames, mask, out)
    steps = iter_texture_propagation(reference, frames, _solver_options(args), reference_mask=mask,
                                     reference_colors=colors, largest_component=args.largest_component)
    painted = []
    bar = tqdm(total=len(frames), file=sys.stderr, unit="frame", dynamic_ncols=True, disable=None)
    try:
        for report in steps:
            if report.done is None:
                level = f" level {report.step.level}/{report.step.n_levels}" if report.step.level else ""
                bar.set_description(f"{report.name}{level}")
                continue
            frame = report.done
            path = out / f"{Path(frames[frame.index]).stem}.obj"
            _write(frame.mesh, path, colors=frame.colors)
            painted.append(frame)
            bar.update(1)
    finally:
        steps.close()
        bar.close()
    print(f"{len(painted)} frames painted from {reference.name}, written to {out}/")
    if args.insert:
        _write_super_resolution(painted, args, out)
    return 0


def _write_super_resolution(painted, args, out: Path) -> None:
    from tqdm import tqdm

    from .blending import insert_frames

    meshes = [p.mesh for p in painted]
    maps = [_dense_map(a, b, args) for a, b in zip(meshes[:-1], meshes[1:])]
    frames = insert_frames(meshes, maps, args.insert)
    folder = out / "super_resolution"
    folder.mkdir(exist_ok=True)
    for i, mesh in enumerate(tqdm(frames, file=sys.stderr, desc="writing", disable=None)):
        _write(mesh, folder / f"frame-{i:04d}.obj")
    print(f"{len(frames)} frames ({args.insert} inserted between each two) written to {folder}/")


# ---------------------------------------------------------------------- parsers
def _add_texture_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--generate", choices=GENERATED_TEXTURES + ("coords",),
                   help="paint the textured mesh with a generated texture (coords: vertex colours)")
    p.add_argument("--texture", help="texture image for the textured mesh (replaces its own)")
    p.add_argument("--projection", choices=PROJECTIONS, default="cylindrical",
                   help="how to make texture coordinates for a mesh that has none")


def add_calculus_commands(sub) -> None:
    """Register transfer-texture, blend, average and sequence on a subparsers object."""
    t = sub.add_parser("transfer-texture", help="carry the texture of TEXTURED onto OTHER through the map")
    t.add_argument("textured")
    t.add_argument("other")
    t.add_argument("-o", "--output", required=True, help="OTHER with the carried texture (.obj)")
    t.add_argument("--map", help="dense correspondence OTHER -> TEXTURED from `gmds match OTHER TEXTURED --dense`")
    t.add_argument("--reference-output", help="also write TEXTURED with its (generated) texture here (.obj)")
    _add_texture_options(t)
    _add_solver_options(t)
    t.set_defaults(run=_cmd_transfer_texture)

    b = sub.add_parser("blend", help="interpolate (0..1), exaggerate (>1) or morph SOURCE towards TARGET (eq. 8)")
    b.add_argument("source")
    b.add_argument("target")
    b.add_argument("-o", "--output", required=True, help="result .obj (numbered -0, -1, ... for several lambdas)")
    how = b.add_mutually_exclusive_group()
    how.add_argument("--lambda", dest="lam", default="0.5", help="lambda values, comma separated (default 0.5)")
    how.add_argument("--morph", type=int, help="write this many frames with lambda from 0 to 1")
    b.add_argument("--map", help="dense correspondence SOURCE -> TARGET from `gmds match SOURCE TARGET --dense`")
    b.add_argument("--no-align", action="store_true", help="skip the rigid alignment of TARGET to SOURCE")
    _add_solver_options(b)
    b.set_defaults(run=_cmd_blend)

    a = sub.add_parser("average", help="average of corresponding shapes, caricature, PCA basis")
    a.add_argument("meshes", nargs="+", help="shapes; the first is the reference whose faces are kept")
    a.add_argument("-o", "--output", required=True, help="average shape (.obj)")
    a.add_argument("--match", action="store_true",
                   help="compute correspondences to the first mesh (default: same vertex order)")
    a.add_argument("--caricature", help="also exaggerate this shape against the average (OUT-caricature.obj)")
    a.add_argument("--amount", type=float, help="caricature amount lambda (default 1.5; 1 = the shape)")
    a.add_argument("--pca", type=int, help="also write this many principal components (OUT.pca.npz)")
    _add_solver_options(a)
    a.set_defaults(run=_cmd_average)

    s = sub.add_parser("sequence", help="paint every frame of a folder with the texture of REFERENCE")
    s.add_argument("reference")
    s.add_argument("folder")
    s.add_argument("-o", "--output", required=True, help="output folder (one textured .obj per frame)")
    s.add_argument("--mask-source", help="reference region left out (lips): vertex ids or a .npy bool array")
    s.add_argument("--insert", type=int, default=0, help="frames to insert between each two (super-resolution)")
    _add_texture_options(s)
    _add_solver_options(s)
    add_dask_options(s)
    s.set_defaults(run=_cmd_sequence)
