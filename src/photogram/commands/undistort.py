"""``photogram undistort WORKSPACE|IMAGES -o OUT``: undistorted images and their PINHOLE cameras.

* a workspace (a folder with ``database.db`` and ``sparse/<k>``): model k and its images become
  ``OUT/images/`` and ``OUT/sparse/`` (COLMAP model, PINHOLE cameras, undistorted keypoints), the
  layout dense and radiance-field stages read (COLMAP's ``image_undistorter``);
* images (files, folders or glob patterns) with ``--camera FILE`` (any format of ``read_camera_file``):
  ``OUT/images/`` and ``OUT/cameras.txt`` (the PINHOLE camera line).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from photogram.commands._common import float_range, nonnegative_int

__all__ = ["register"]


def register(commands) -> None:
    """Add the ``undistort`` sub-command to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("undistort", help="undistorted images and PINHOLE cameras (for dense / radiance stages)",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", help="a workspace folder, or images (files, folders, glob patterns)")
    p.add_argument("-o", "--output", required=True, help="output folder (images/ and sparse/ or cameras.txt)")
    p.add_argument("--camera", default=None, help="the images' camera file (needed for images, not for a workspace)")
    p.add_argument("--images", default=None, help="workspace mode: the image folder (default: the one recorded)")
    p.add_argument("--model", type=nonnegative_int, default=0, help="workspace mode: model index (default 0)")
    p.add_argument("--alpha", type=float_range(0, 1), default=0.0,
                   help="0: only valid pixels (crop) .. 1: every source pixel (blank corners); default 0")
    p.add_argument("--max-scale", type=float_range(1, None), default=2.0,
                   help="cap on the undistorted size per axis (default 2)")
    p.add_argument("--interpolation", choices=("nearest", "linear", "cubic", "lanczos"), default="linear",
                   help="resampling of the undistorted images (default linear)")
    p.set_defaults(func=_cmd_undistort)


def _cmd_undistort(args: argparse.Namespace) -> int:
    from photogram.calibration.chessboard import expand_image_inputs
    from photogram.io.camera_files import read_camera_file
    from photogram.io.workspace import is_workspace
    from photogram.undistort import UndistortOptions, undistort_images, undistort_workspace

    options = UndistortOptions(alpha=args.alpha, max_scale=args.max_scale, interpolation=args.interpolation)
    first = Path(args.inputs[0])
    if len(args.inputs) == 1 and is_workspace(first):
        if args.camera:
            raise ValueError(f"{first} is a workspace: its model has the cameras; --camera is for image folders")
        rec, skipped = undistort_workspace(first, args.output, args.images, args.model, options)
        print(f"photogram undistort: model {args.model} of {first}: {len(rec.registered_image_ids())} images, "
              f"{len(rec.cameras)} PINHOLE camera(s), {len(rec.points3d)} points -> {args.output}/sparse, "
              f"{args.output}/images")
        for cam in rec.cameras.values():
            print(f"  camera {cam.camera_id}: PINHOLE {cam.width}x{cam.height} "
                  + " ".join(f"{v:.3f}" for v in cam.params))
    else:
        if not args.camera:
            raise ValueError("undistorting images needs --camera FILE (or give a workspace folder)")
        paths = expand_image_inputs(args.inputs)
        if not paths:
            raise ValueError(f"no images in {', '.join(args.inputs)}")
        from photogram.io.images import image_size

        camera = read_camera_file(args.camera, *image_size(paths[0]))
        pinhole, skipped = undistort_images(paths, camera, args.output, options)
        print(f"photogram undistort: {len(paths) - len(skipped)} images -> {args.output}/images; PINHOLE camera "
              f"{pinhole.width}x{pinhole.height} " + " ".join(f"{v:.3f}" for v in pinhole.params)
              + f" in {args.output}/cameras.txt")
    for name, reason in sorted(skipped.items()):
        print(f"  skipped {name}: {reason}")
    return 0
