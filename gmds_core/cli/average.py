"""``gmds average MESH... -o OUT.obj``: the average shape, a caricature and a PCA basis (Section 6)."""

from __future__ import annotations

import argparse
import io
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..atomic import replace_file
from ..calculus.ensemble import build_ensemble, corresponding_positions
from ..errors import GMDSError
from ..mesh import TriMesh
from ..typed import FloatArray
from .calculus_io import dense_map_of, obj_output, write_result
from .solving import add_solver_options, read_input

__all__ = ["add_average_command"]


def _cmd_average(args) -> int:
    from tqdm import tqdm

    out = obj_output(args.output)
    if args.amount is not None and not args.caricature:
        raise GMDSError("--amount goes with --caricature MESH")
    meshes = [read_input(p, args) for p in tqdm(args.meshes, file=sys.stderr, desc="reading", disable=None)]
    reference = meshes[0]
    if args.match:
        positions = [reference.vertices] + [
            corresponding_positions(reference, m, dense_map_of(reference, m, args)) for m in meshes[1:]
        ]
    else:
        positions = [_same_vertices(m, reference) for m in meshes]
    ensemble = build_ensemble(reference, positions)
    write_result(ensemble.average_mesh(), out)
    print(f"average of {len(meshes)} shapes written to {out}")
    if args.caricature:
        shape = read_input(args.caricature, args)
        q = (corresponding_positions(reference, shape, dense_map_of(reference, shape, args))
             if args.match else _same_vertices(shape, reference))
        amount = 1.5 if args.amount is None else args.amount
        path = out.with_name(f"{out.stem}-caricature{out.suffix}")
        write_result(replace(reference, vertices=ensemble.caricature(q, amount)), path)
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
    buffer = io.BytesIO()
    np.savez_compressed(buffer, mean=basis.mean, components=basis.components, std=basis.std,
                        explained=basis.explained)
    replace_file(path, buffer.getvalue())


def add_average_command(sub: argparse._SubParsersAction) -> None:
    """Register ``average`` on a subparsers object."""
    a = sub.add_parser("average", help="average of corresponding shapes, caricature, PCA basis")
    a.add_argument("meshes", nargs="+", help="shapes; the first is the reference whose faces are kept")
    a.add_argument("-o", "--output", required=True, help="average shape (.obj)")
    a.add_argument("--match", action="store_true",
                   help="compute correspondences to the first mesh (default: same vertex order)")
    a.add_argument("--caricature", help="also exaggerate this shape against the average (OUT-caricature.obj)")
    a.add_argument("--amount", type=float, help="caricature amount lambda (default 1.5; 1 = the shape)")
    a.add_argument("--pca", type=int, help="also write this many principal components (OUT.pca.npz)")
    add_solver_options(a, "matching (with --match)")
    a.set_defaults(run=_cmd_average)
