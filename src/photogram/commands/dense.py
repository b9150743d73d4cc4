"""``photogram dense WORKSPACE`` and ``photogram mesh POINTS.ply``: dense points and surfaces on the CPU.

* ``dense``: the dense and mesh stages (:func:`photogram.pipeline.run_dense`, :func:`~photogram.pipeline.run_mesh`):
  model ``sparse/<k>`` of a workspace is undistorted into ``WORKSPACE/dense/<k>/``, then per-image depth
  maps (PatchMatch, or the faster plane sweep with ``--dense-method sweep``; several source views, in
  parallel processes; resumable), fused points (``fused.ply`` + ``fused.ply.vis``), a mesh (``meshed.ply``,
  ``meshed.obj``) and its texture (``textured.obj`` + ``.mtl`` + ``.png``, ``textured.glb``; ``--no-texture``:
  none); the report figures go to ``WORKSPACE/reports/dense.json`` and ``mesh.json``, the
  pictures to ``dense_fused.png``, ``dense_mesh.png``.
* ``mesh``: a mesh of any PLY point cloud with normals (e.g. a ``fused.ply``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from photogram.commands._common import float_range, int_range, nonnegative_int, setup_logging
from photogram.commands.pipeline_options import add_dense_options

__all__ = ["print_dense_report", "register"]


def register(commands) -> None:
    """Add the ``dense`` and ``mesh`` sub-commands to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("dense", help="depth maps, fused dense points and a mesh of a reconstructed workspace",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("workspace", metavar="WORKSPACE", help="a workspace with a sparse model")
    p.add_argument("--model", type=nonnegative_int, default=0, help="model index (default 0)")
    p.add_argument("--images", default=None, help="the image folder (default: the one the features stage recorded)")
    p.add_argument("--workers", type=nonnegative_int, default=None,
                   help="depth-map processes (default 0: one per core)")
    add_dense_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars, only warnings in the log")
    p.add_argument("--verbose", action="store_true", help="debug log")
    p.set_defaults(func=_cmd_dense)

    m = commands.add_parser("mesh", help="a surface mesh (PLY and OBJ) of an oriented point cloud (PLY with normals)")
    m.add_argument("points", help="PLY point cloud with nx ny nz (e.g. WORKSPACE/dense/0/fused.ply)")
    m.add_argument("-o", "--output", default=None,
                   help="mesh file, .ply or .obj (default: meshed.ply beside the input)")
    m.add_argument("--method", choices=("auto", "poisson", "sdf"), default="auto",
                   help="auto (default): screened Poisson when Open3D is installed (photogram[mesh]), else sdf")
    m.add_argument("--depth", type=int_range(1, 16), default=9, help="Poisson octree depth (default 9)")
    m.add_argument("--trim", type=float_range(0, 1, inclusive=(True, False)), default=0.05,
                   help="Poisson: drop this lowest density quantile (default 0.05)")
    m.add_argument("--faces", type=nonnegative_int, default=None, metavar="N",
                   help="decimate the mesh to at most N faces (quadric error edge collapses) after dropping "
                        "small pieces (default {=dense.options.mesh.max_faces}; 0: no decimation)")
    m.add_argument("--obj", action="store_true", help="also write the OBJ beside the PLY")
    m.set_defaults(func=_cmd_mesh)


def print_dense_report(report, where, mesh=None) -> None:
    """The dense stage's summary (a :class:`photogram.dense.pipeline.DenseReport`), then the mesh stage's
    (a :class:`photogram.dense.pipeline.MeshReport`) when there is one."""
    print(f"photogram dense: {where}")
    lines, files = report.lines(), dict(report.files)
    if mesh is not None:
        lines[-1:-1] = mesh.lines()  # before the time line
        files.update(mesh.files)
    for line in lines:
        print("  " + line)
    for key, path in sorted(files.items()):
        print(f"  {key}: {path}")


def _cmd_dense(args: argparse.Namespace) -> int:
    from photogram.commands.pipeline_options import config_from_args
    from photogram.config import read_workspace_config
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_dense, run_mesh

    setup_logging(args)
    with Workspace(args.workspace, must_exist=True) as ws:
        config = config_from_args(args, read_workspace_config(ws.root)).override({"dense.model": args.model})
        dense = run_dense(ws, config, images=args.images).dense
        mesh = None
        if config.dense.options.make_mesh and dense.num_points:
            mesh = run_mesh(ws, config, images=args.images).mesh
    print_dense_report(dense, f"{args.workspace}/dense/{args.model}", mesh)
    return 0 if dense.num_points else 1


def _cmd_mesh(args: argparse.Namespace) -> int:
    import time

    from photogram.dense.mesh import MeshOptions, mesh_from_ply, write_mesh

    source = Path(args.points)
    start = time.perf_counter()
    budget = {} if args.faces is None else {"max_faces": args.faces}  # else the default of MeshOptions
    mesh, cloud = mesh_from_ply(source, MeshOptions(method=args.method, poisson_depth=args.depth,
                                                    density_quantile=args.trim, **budget))
    out = Path(args.output) if args.output else source.with_name("meshed.ply")
    write_mesh(out, mesh)
    written = [str(out)]
    if args.obj and out.suffix.lower() != ".obj":
        write_mesh(out.with_suffix(".obj"), mesh)
        written.append(str(out.with_suffix(".obj")))
    decimated = "" if mesh.decimated_from is None else f" (decimated from {mesh.decimated_from})"
    print(f"photogram mesh ({mesh.method}): {len(cloud['points'])} points -> {len(mesh.vertices)} vertices, "
          f"{len(mesh.faces)} faces{decimated} in {time.perf_counter() - start:.1f} s: {', '.join(written)}")
    return 0 if len(mesh.faces) else 1
