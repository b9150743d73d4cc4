"""``photogram mosaic IMAGES -o mosaic.png``, ``photogram orthophoto MODEL --images DIR -o ortho.png`` and
``photogram orthophoto WORKSPACE --dsm [-o DIR]``.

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
* ``orthophoto --dsm``: a georeferenced workspace (EXIF GPS or ground control points): the DSM of its
  dense points and the true orthophoto over it, as GeoTIFFs in the survey's UTM zone
  (:func:`photogram.products.aerial.make_dsm_and_orthophoto`). Chosen by ``--dsm``, or when no
  ``--images`` is given and the workspace is georeferenced.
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
the cameras).

With --dsm (or without --images, for a georeferenced workspace): the aerial products of a workspace
georeferenced by EXIF GPS or ground control points, written into -o DIR (default WORKSPACE/products):
  dsm.tif         digital surface model of the dense points (else the sparse points, with a warning):
                  float32 heights above the WGS84 ellipsoid (m), nodata -9999, spikes removed, small
                  holes filled
  orthophoto.tif  true orthophoto on the same grid: each cell coloured from the best view that sees it
                  (occlusions tested against the DSM), seams blended (--blend); RGB + alpha
both in the survey's UTM zone (EPSG:326zz/327zz), tiled, DEFLATE-compressed, with internal overviews,
at --gsd metres per cell (default: the images' ground resolution at the dense stage's working size).
The HTML report gets the section reports/orthophoto.json and its pictures (orthophoto with the camera
positions, DSM hillshade). Example:
  photogram orthophoto WS --dsm -o WS/products --gsd 0.1"""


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

    o = commands.add_parser("orthophoto", help="orthophoto of a planar scene, or DSM + true orthophoto GeoTIFFs "
                            "of a georeferenced workspace (--dsm)",
                            description=ORTHOPHOTO_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    o.add_argument("model", help="workspace (with sparse/<k>) or COLMAP model folder")
    o.add_argument("--dsm", action="store_true",
                   help="georeferenced workspace: write dsm.tif and orthophoto.tif (GeoTIFF, UTM) into -o DIR")
    o.add_argument("--images", type=existing_folder, default=None,
                   help="the image folder of the model (required for a planar orthophoto; with --dsm: default "
                        "the workspace's recorded folder)")
    o.add_argument("-o", "--output", type=_orthophoto_output, default=None,
                   help="planar orthophoto: the image file, required (its extension picks the format: .png, .jpg, "
                        ".tif, ...); with --dsm: the folder for dsm.tif and orthophoto.tif (default: "
                        "WORKSPACE/products)")
    o.add_argument("--model-index", type=nonnegative_int, default=0,
                   help="model k of a workspace (default: %(default)s)")
    o.add_argument("--gsd", type=positive_float, default=None,
                   help="ground sampling distance: model units per pixel (default: the images' native resolution); "
                        "with --dsm metres per cell (default: the images' ground resolution at the dense stage's "
                        "working size)")
    o.add_argument("--points", choices=("auto", "dense", "sparse"), default="auto",
                   help="--dsm: the points of the DSM: the dense cloud, the sparse points, or auto (dense when there "
                        "is one, else sparse with a warning) (default: %(default)s)")
    o.add_argument("--fill-distance", type=positive_float, default=None,
                   help="--dsm: DSM holes up to this many metres from a valid cell are filled (default: 2 m, 20 "
                        "cells or 4 point spacings, the largest)")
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


def _orthophoto_output(text: str) -> str:
    """argparse type of ``orthophoto -o``: an image file to write (a path with an extension that is not
    a folder, :func:`image_output_path`) or a folder for the --dsm GeoTIFFs (no extension, or an
    existing folder). Returns the text."""
    path = Path(text)
    if path.is_dir() or not path.suffix:
        return text
    return image_output_path(text)


def _is_georeferenced(root: Path, model_index: int) -> bool:
    import json

    try:
        doc = json.loads((root / "sparse" / str(model_index) / "georeference.json").read_text())
    except (OSError, ValueError):
        return False
    return bool(doc.get("origin_wgs84") or doc.get("crs")) and not str(doc.get("georeferenced_by", "")).startswith(
        "not georeferenced")


def _cmd_orthophoto(args: argparse.Namespace) -> int:
    root = Path(args.model)
    if args.dsm or (args.images is None and _is_georeferenced(root, args.model_index)):
        return _dsm_orthophoto(args)
    if args.images is None:
        raise ValueError(f"{root} is not a georeferenced workspace: a planar orthophoto needs --images DIR (and "
                         "-o FILE); for GPS-tagged aerial images run `photogram reconstruct` first, then "
                         "`photogram orthophoto WS --dsm`")
    if args.output is None or Path(args.output).is_dir() or not Path(args.output).suffix:
        raise ValueError("a planar orthophoto needs -o FILE (an image file: .png, .jpg, .tif, ...)")
    with _opencv_errors():
        return _orthophoto(args)


def _dsm_orthophoto(args: argparse.Namespace) -> int:
    import logging

    from photogram.commands._common import setup_logging
    from photogram.products.aerial import make_dsm_and_orthophoto
    from photogram.products.dsm import DSMOptions
    from photogram.products.orthophoto import OrthoOptions

    setup_logging(args, args.model if (Path(args.model) / "logs").is_dir() else None)
    logging.getLogger("rasterio").setLevel(logging.WARNING)
    out = args.output
    if out is not None and Path(out).suffix and not Path(out).is_dir():
        raise ValueError(f"with --dsm, -o is a folder (dsm.tif and orthophoto.tif are written into it), got the file "
                         f"name {out}")
    with _opencv_errors():
        result = make_dsm_and_orthophoto(args.model, out, args.gsd, args.model_index, args.points, args.images,
                                         DSMOptions(fill_distance_m=args.fill_distance), OrthoOptions(blend=args.blend))
    print(f"photogram orthophoto --dsm: {result.dsm_path.parent}")
    for line in result.lines():
        print(f"  {line}")
    if args.report:
        from photogram.io.atomic import atomic_write_json

        atomic_write_json(args.report, result.to_json())
    return 0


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
