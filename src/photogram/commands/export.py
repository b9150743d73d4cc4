"""``photogram export WORKSPACE --las [-o FILE.las|FILE.laz]``: the point cloud of a georeferenced workspace.

The dense stage's points (``dense/<k>/fused.ply``; else the model's sparse points, with a warning)
in the survey's UTM zone (EPSG:326zz/327zz) as ASPRS LAS 1.4 (point format 7): the CRS as a WKT VLR,
millimetre coordinates, 16-bit RGB and, in a thermal workspace, the per-point ``temperature`` as an
extra dimension (:func:`photogram.products.aerial.export_point_cloud`). ``.laz`` is LASzip-compressed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from photogram.commands._common import nonnegative_int

__all__ = ["register"]

EXPORT_DESCRIPTION = """\
Export the point cloud of a georeferenced workspace (EXIF GPS or ground control points).

--las: the dense points (WORKSPACE/dense/<k>/fused.ply; without one, the sparse points with a warning)
in the survey's UTM zone (EPSG:326zz/327zz, heights above the WGS84 ellipsoid) as LAS 1.4 point format
7: the CRS as a WKT VLR, 1 mm coordinates, 16-bit RGB and, for thermal workspaces, the temperature as
an extra dimension. A .laz name is LASzip-compressed. The file is written to a temporary name and
renamed, so an existing file is replaced only by a complete one. Example:
  photogram export WS --las -o WS/products/points.laz"""


def _point_cloud_file(text: str) -> str:
    """argparse type: a .las or .laz file name whose folder exists (or will be made: WORKSPACE/products)."""
    path = Path(text)
    if path.suffix.lower() not in (".las", ".laz"):
        raise argparse.ArgumentTypeError(f"{text}: give a .las or .laz file name")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a folder; give a file name")
    return text


def _cmd_export(args: argparse.Namespace) -> int:
    import logging

    from photogram.commands._common import setup_logging
    from photogram.products.aerial import export_point_cloud

    setup_logging(args, args.workspace if (Path(args.workspace) / "logs").is_dir() else None)
    logging.getLogger("rasterio").setLevel(logging.WARNING)
    if args.output is not None and not Path(args.output).parent.is_dir():
        raise FileNotFoundError(f"{args.output}: folder {Path(args.output).parent} does not exist")
    result = export_point_cloud(args.workspace, args.output, args.model, args.points)
    lo, hi = result.bounds[:3], result.bounds[3:]
    print(f"photogram export: {result.num_points} {result.source} points in EPSG:{result.epsg}"
          + (f" with {', '.join(result.extra)}" if result.extra else "") + f" -> {result.path}")
    print(f"  bounds E {lo[0]:.3f} .. {hi[0]:.3f}, N {lo[1]:.3f} .. {hi[1]:.3f}, height {lo[2]:.3f} .. {hi[2]:.3f} m")
    return 0


def register(commands) -> None:
    """Add the ``export`` sub-command to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("export", help="point cloud of a georeferenced workspace as LAS/LAZ (UTM, RGB)",
                            description=EXPORT_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("workspace", help="a georeferenced workspace (reconstructed from GPS-tagged images, or "
                                     "georegistered to control points)")
    formats = p.add_mutually_exclusive_group(required=True)
    formats.add_argument("--las", action="store_true", help="write LAS/LAZ (the format of -o's extension)")
    p.add_argument("-o", "--output", type=_point_cloud_file, default=None,
                   help="the .las or .laz file (default: WORKSPACE/products/points.laz)")
    p.add_argument("--model", type=nonnegative_int, default=0, help="model index (default: %(default)s)")
    p.add_argument("--points", choices=("auto", "dense", "sparse"), default="auto",
                   help="the dense cloud, the sparse points, or auto: dense when there is one, else sparse with a "
                        "warning (default: %(default)s)")
    p.add_argument("--quiet", action="store_true", help="only warnings in the log")
    p.set_defaults(func=_cmd_export)
