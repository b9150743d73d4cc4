"""``photogram dense WORKSPACE`` and ``photogram mesh POINTS.ply``: dense points and surfaces on the CPU.

* ``dense``: model ``sparse/<k>`` of a workspace is undistorted into ``WORKSPACE/dense/<k>/``, then
  per-image depth maps (plane sweep, several source views, in parallel processes; resumable), fused
  points (``fused.ply`` + ``fused.ply.vis``) and a mesh (``meshed.ply``, ``meshed.obj``); the report
  figures go to ``WORKSPACE/reports/dense.json`` and the pictures ``dense_fused.png``, ``dense_mesh.png``.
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
    m.add_argument("--obj", action="store_true", help="also write the OBJ beside the PLY")
    m.set_defaults(func=_cmd_mesh)


def print_dense_report(report, where) -> None:
    print(f"photogram dense: {where}")
    for line in report.lines():
        print("  " + line)
    for key, path in sorted(report.files.items()):
        print(f"  {key}: {path}")


def _cmd_dense(args: argparse.Namespace) -> int:
    from photogram.commands.pipeline_options import config_from_args
    from photogram.config import read_workspace_config
    from photogram.dense.pipeline import densify_workspace

    setup_logging(args)
    saved = read_workspace_config(args.workspace) if Path(args.workspace).is_dir() else None
    config = config_from_args(args, saved)
    report = densify_workspace(args.workspace, config.dense.options, args.model, args.images)
    print_dense_report(report, f"{args.workspace}/dense/{args.model}")
    return 0 if report.num_points else 1


def _cmd_mesh(args: argparse.Namespace) -> int:
    import time

    from photogram.dense.mesh import MeshOptions, mesh_from_points, write_mesh
    from photogram.io.ply import read_ply

    source = Path(args.points)
    cloud = read_ply(source)
    if "normals" not in cloud:
        raise ValueError(f"{source}: the points have no normals (nx ny nz); meshing needs oriented points")
    start = time.perf_counter()
    mesh = mesh_from_points(cloud["points"], cloud["normals"], cloud.get("colors", None)[:, :3]
                            if "colors" in cloud else None,
                            MeshOptions(method=args.method, poisson_depth=args.depth, density_quantile=args.trim))
    out = Path(args.output) if args.output else source.with_name("meshed.ply")
    write_mesh(out, mesh)
    written = [str(out)]
    if args.obj and out.suffix.lower() != ".obj":
        write_mesh(out.with_suffix(".obj"), mesh)
        written.append(str(out.with_suffix(".obj")))
    print(f"photogram mesh ({mesh.method}): {len(cloud['points'])} points -> {len(mesh.vertices)} vertices, "
          f"{len(mesh.faces)} faces in {time.perf_counter() - start:.1f} s: {', '.join(written)}")
    return 0 if len(mesh.faces) else 1
