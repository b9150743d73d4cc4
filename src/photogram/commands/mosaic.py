"""``photogram mosaic IMAGES -o mosaic.png`` and ``photogram orthophoto MODEL --images DIR -o ortho.png``.

* ``mosaic``: images of a plane (or from a camera rotating about its centre) registered by homographies,
  chained from a reference image along the strongest pairs and adjusted together over all pairs, then
  warped into the reference's frame and blended (multi-band by default, or feathered). Prints the
  pairs, the canvas and the seam check: the median photometric residual |I_i − I_j| of every
  overlapping pair after warping (grey levels).
* ``orthophoto``: a reconstructed scene (a workspace or a COLMAP model folder) whose dominant plane is
  fitted by RANSAC; every registered image is projected orthographically on the plane at a ground
  sampling distance (``--gsd`` in model units per pixel; default: the images' native resolution).
  ``--plane-model DIR`` also writes the model expressed in the plane's frame (z = 0 on the plane, +z
  towards the cameras).
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from pathlib import Path

from photogram.commands._common import (
    existing_folder,
    image_output_path,
    nonnegative_int,
    output_file,
    positive_float,
    positive_int,
)

__all__ = ["expand_images", "register"]

MOSAIC_DESCRIPTION = """\
A mosaic of images of a plane (or from a camera rotating about its centre), registered by homographies:
chained from a reference image along the strongest pairs and adjusted together over all pairs, then
warped into the reference's frame and blended (multi-band by default, or feathered). Prints the pairs,
the canvas and the seam check: the median photometric residual |I_i - I_j| of every overlapping pair
after warping (grey levels)."""

ORTHOPHOTO_DESCRIPTION = """\
An orthophoto of a reconstructed scene (a workspace or a COLMAP model folder) whose dominant plane is
fitted by RANSAC: every registered image is projected orthographically on the plane at a ground
sampling distance (--gsd, model units per pixel; default: the images' native resolution).
--plane-model DIR also writes the model expressed in the plane's frame (z = 0 on the plane, +z towards
the cameras)."""


def register(commands) -> None:
    """Add the ``mosaic`` and ``orthophoto`` sub-commands to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("mosaic", help="a mosaic of images related by homographies (planar scene or rotation)",
                            description=MOSAIC_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("images", nargs="+", help="image files or folders (at least 2 images)")
    p.add_argument("-o", "--output", required=True, type=image_output_path,
                   help="mosaic image file; its extension picks the format (.png, .jpg, .tif, ...)")
    p.add_argument("--reference", type=nonnegative_int, default=None,
                   help="index (0-based, in the sorted input order) of the reference image "
                        "(default: the best connected one)")
    p.add_argument("--blend", choices=("multiband", "feather", "none"), default="multiband",
                   help="how overlapping images are blended (default: %(default)s)")
    p.add_argument("--bands", type=positive_int, default=5, help="multi-band levels (default: %(default)s)")
    p.add_argument("--no-adjust", action="store_true", help="chained homographies only, no global adjustment")
    p.add_argument("--max-error", type=positive_float, default=2.0,
                   help="homography inlier threshold, pixels (default: %(default)s)")
    p.add_argument("--min-inliers", type=positive_int, default=30,
                   help="inliers a pair needs to link two images (default: %(default)s)")
    p.add_argument("--max-image-size", type=nonnegative_int, default=1600,
                   help="longest side for feature detection, pixels; 0: full resolution (default: %(default)s)")
    p.add_argument("--max-features", type=nonnegative_int, default=8192,
                   help="features per image; 0: no limit (default: %(default)s)")
    p.add_argument("--affine", action="store_true", help="affine-simulated SIFT (strong viewpoint changes, slower)")
    p.add_argument("--scale", type=positive_float, default=1.0,
                   help="mosaic pixels per reference-image pixel (default: %(default)s)")
    p.add_argument("--report", type=output_file, default=None,
                   help="also write a JSON report to this file (default: none)")
    p.add_argument("--quiet", action="store_true", help="no progress log")
    p.set_defaults(func=_cmd_mosaic)

    o = commands.add_parser("orthophoto", help="orthographic projection of a reconstructed planar scene",
                            description=ORTHOPHOTO_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    o.add_argument("model", help="workspace (with sparse/<k>) or COLMAP model folder")
    o.add_argument("--images", required=True, type=existing_folder, help="the image folder of the model")
    o.add_argument("-o", "--output", required=True, type=image_output_path,
                   help="orthophoto image file; its extension picks the format (.png, .jpg, .tif, ...)")
    o.add_argument("--model-index", type=nonnegative_int, default=0,
                   help="model k of a workspace (default: %(default)s)")
    o.add_argument("--gsd", type=positive_float, default=None,
                   help="ground sampling distance, model units per pixel (default: the images' native resolution)")
    o.add_argument("--blend", choices=("multiband", "feather", "none"), default="multiband",
                   help="how overlapping images are blended (default: %(default)s)")
    o.add_argument("--plane-threshold", type=positive_float, default=None,
                   help="plane RANSAC inlier distance in model units (default: adaptive)")
    o.add_argument("--plane-model", default=None,
                   help="also write the model in the plane's frame (z = 0) to this folder (default: none)")
    o.add_argument("--report", type=output_file, default=None,
                   help="also write a JSON report to this file (default: none)")
    o.set_defaults(func=_cmd_orthophoto)


@contextlib.contextmanager
def _opencv_errors() -> Iterator[None]:
    """Turn an OpenCV failure (``cv2.error``, which the CLI does not catch) into a one-line RuntimeError."""
    import cv2

    try:
        yield
    except cv2.error as err:
        text = " ".join(str(err).split())
        raise RuntimeError(f"OpenCV failed: {text}") from err


def expand_images(inputs: list[str]) -> list[Path]:
    """Image paths from files and folders (a folder gives its images sorted by name), in input order."""
    from photogram.io.images import list_images

    paths: list[Path] = []
    for item in inputs:
        path = Path(item)
        if path.is_dir():
            paths.extend(list_images(path))
        elif path.is_file():
            paths.append(path)
        else:
            raise FileNotFoundError(f"{path}: no such image or folder")
    return paths


def _cmd_mosaic(args: argparse.Namespace) -> int:
    with _opencv_errors():
        return _mosaic(args)


def _cmd_orthophoto(args: argparse.Namespace) -> int:
    with _opencv_errors():
        return _orthophoto(args)


def _mosaic(args: argparse.Namespace) -> int:
    import logging

    import numpy as np

    from photogram.features.sift import SiftOptions
    from photogram.io.atomic import atomic_write_json
    from photogram.io.images import read_image, write_image
    from photogram.mosaic import MosaicOptions, build_mosaic

    if not args.quiet:
        logging.basicConfig(level=logging.INFO, format="%(message)s")
    paths = expand_images(args.images)
    if len(paths) < 2:
        raise ValueError(f"a mosaic needs at least 2 images, got {len(paths)} from {', '.join(args.images)}")
    if args.reference is not None and not 0 <= args.reference < len(paths):
        raise ValueError(f"--reference {args.reference} outside 0..{len(paths) - 1}")
    images = [read_image(p) for p in paths]
    options = MosaicOptions(sift=SiftOptions(max_image_size=args.max_image_size, max_num_features=args.max_features),
                            max_error=args.max_error, min_inliers=args.min_inliers, reference=args.reference,
                            global_adjustment=not args.no_adjust, blend=args.blend, bands=args.bands,
                            scale=args.scale, affine=args.affine)
    result = build_mosaic(images, options)
    write_image(args.output, result.image)  # the format by the extension
    names = [p.name for p in paths]
    print(f"photogram mosaic: {sum(h is not None for h in result.homographies)}/{len(paths)} images, reference "
          f"{names[result.reference]}, {result.image.shape[1]}x{result.image.shape[0]} px -> {args.output}")
    for (a, b), pair in sorted(result.pairs.items()):
        if pair.num_inliers:
            print(f"  pair {names[a]} - {names[b]}: {pair.num_inliers} inliers of {pair.num_matches} matches"
                  + (f" ({pair.message})" if pair.message else ""))
    for k, reason in sorted(result.messages.items()):
        print(f"  left out {names[k]}: {reason}")
    print("  seam check (median |I_i - I_j| in the overlap, grey levels):")
    for o in result.overlaps:
        print(f"    {names[o.pair[0]]} - {names[o.pair[1]]}: {o.median_abs:.2f} over {o.num_pixels} px")
    if args.report:
        atomic_write_json(args.report, {
            "images": [str(p) for p in paths], "reference": result.reference, "output": args.output,
            "size": [int(result.image.shape[1]), int(result.image.shape[0])],
            "canvas_from_reference": np.asarray(result.canvas_from_reference).tolist(),
            "reference_from_image": [None if h is None else np.asarray(h).tolist() for h in result.homographies],
            "pairs": {f"{a}-{b}": {"matches": p.num_matches, "inliers": p.num_inliers, "message": p.message}
                      for (a, b), p in result.pairs.items()},
            "overlaps": [{"pair": list(o.pair), "pixels": o.num_pixels, "median_abs": o.median_abs,
                          "mean_abs": o.mean_abs} for o in result.overlaps],
            "left_out": {names[k]: v for k, v in result.messages.items()},
        })
    return 0


def _orthophoto(args: argparse.Namespace) -> int:
    import numpy as np

    from photogram.io.atomic import atomic_write_json
    from photogram.io.colmap_model import read_model, write_model
    from photogram.io.images import read_image, write_image
    from photogram.mosaic import orthophoto
    from photogram.sfm.planar import fit_plane, plane_from_world, transform_to_plane_frame

    root = Path(args.model)
    folder = root / "sparse" / str(args.model_index) if (root / "sparse").is_dir() else root
    rec = read_model(folder)
    ids = rec.registered_image_ids()
    xyz = np.array([p.xyz for p in rec.points3d.values()]).reshape(-1, 3)
    plane = fit_plane(xyz, max_distance=args.plane_threshold)
    if not plane.success:
        raise ValueError(f"{folder}: no dominant plane: {plane.message}")
    centers = np.array([rec.images[i].cam_from_world.projection_center() for i in ids]).reshape(-1, 3)
    T = plane_from_world(plane, xyz, centers)
    pixels = {i: read_image(Path(args.images) / rec.images[i].name) for i in ids}
    ortho, info = orthophoto(rec, pixels, T, gsd=args.gsd, method=args.blend)
    write_image(args.output, ortho)
    inlier_fraction = plane.num_inliers / max(len(xyz), 1)
    print(f"photogram orthophoto: {len(ids)} images on the plane fitted to {plane.num_inliers}/{len(xyz)} points "
          f"({inlier_fraction:.0%}, rms {plane.rms:.4g}); GSD {info['gsd']:.4g} units/px, "
          f"{info['size'][0]}x{info['size'][1]} px -> {args.output}")
    if inlier_fraction < 0.5:
        print("  warning: fewer than half of the points lie on the plane; the scene may not be planar")
    if args.plane_model:
        write_model(transform_to_plane_frame(rec, T), args.plane_model)
        print(f"  model in the plane's frame (z = 0 on the plane) -> {args.plane_model}")
    if args.report:
        atomic_write_json(args.report, {**info, "plane_normal": plane.normal.tolist(), "plane_offset": plane.offset,
                                        "plane_inliers": plane.num_inliers, "points": len(xyz), "plane_rms": plane.rms,
                                        "plane_from_world": T.matrix().tolist()})
    return 0
