"""``photogram homography IMAGE_A IMAGE_B [--camera FILE] [--json]``: the homography between two images.

SIFT features, mutual ratio-test matches, a robust homography (LO-MSAC, refinement of the symmetric
transfer error). Prints H mapping pixels of A to pixels of B (photogram/COLMAP convention: the centre of
the top-left pixel is (0.5, 0.5); ``H_opencv`` is the same map in OpenCV's convention), the number of
matches and inliers and the median transfer error of the inliers. With ``--camera`` (any format of
``read_camera_file``; ``--camera-b`` when B has another camera) it also prints the decompositions
H ~ K_B (R + t nᵀ/d) K_A⁻¹ (Malis & Vargas): the up-to-four (R, t/d, n), which are physically valid for
the inliers (points in front of both cameras), and the best one — or that the motion is a pure rotation.
Fewer than 4 matches, collinear points, a near-singular H or one that folds image A over the horizon
end with a message naming the problem.
"""

from __future__ import annotations

import argparse
import json

from photogram.commands._common import int_range, nonnegative_int, positive_float, positive_int

__all__ = ["register"]


def register(commands) -> None:
    """Add the ``homography`` sub-command to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("homography", help="the homography between two images (and its decompositions)",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("image_a", help="first image (H maps its pixels ...)")
    p.add_argument("image_b", help="second image (... to these)")
    p.add_argument("--camera", default=None, help="intrinsics of A (and of B without --camera-b): decompose H")
    p.add_argument("--camera-b", default=None, help="intrinsics of B when it differs from A's")
    p.add_argument("--max-error", type=positive_float, default=2.0, help="inlier threshold, pixels (default 2)")
    p.add_argument("--min-inliers", type=int_range(4), default=15,
                   help="fewer inliers than this is an error (default 15)")
    p.add_argument("--affine", action="store_true",
                   help="affine-simulated SIFT on image A (ASIFT-style; strong viewpoint changes, slower)")
    p.add_argument("--max-image-size", type=nonnegative_int, default=1600,
                   help="longest image side for feature detection, in pixels (default 1600; 0: full size)")
    p.add_argument("--max-features", type=positive_int, default=8192, help="features per image at most (default 8192)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_homography)


def _print_text(report: dict) -> None:
    import numpy as np

    print(f"photogram homography {report['image_a']} -> {report['image_b']}")
    print(f"  {report['num_matches']} matches, {report['num_inliers']} inliers "
          f"({report['inlier_ratio']:.0%}), median transfer error {report['median_transfer_error_px']:.3f} px")
    print("  H (pixels of A -> pixels of B, centre of the top-left pixel at (0.5, 0.5)):")
    for row in report["H"]:
        print("    " + "  ".join(f"{v: .6e}" for v in row))
    if "decompositions" in report:
        if report["pure_rotation"]:
            d = report["decompositions"][0]
            print(f"  pure rotation: {d['rotation_angle_deg']:.3f} deg (no translation, plane undetermined)")
            return
        print(f"  decompositions (R, t/d, n); {report['num_valid_decompositions']} physically valid:")
        for k, d in enumerate(report["decompositions"]):
            flag = "best " if d["best"] else ("valid" if d["valid"] else "     ")
            print(f"    {k}: {flag} rotation {d['rotation_angle_deg']:7.3f} deg, t/d "
                  f"{np.array2string(np.array(d['translation_over_d']), precision=4)}, n "
                  f"{np.array2string(np.array(d['normal']), precision=4)}")
        if "note" in report:
            print(f"  note: {report['note']}")


def _cmd_homography(args: argparse.Namespace) -> int:
    from photogram.io.camera_files import read_camera_file
    from photogram.io.images import image_size
    from photogram.mosaic import image_pair_homography_report

    camera_a = camera_b = None
    if args.camera:
        camera_a = read_camera_file(args.camera, *image_size(args.image_a))
        camera_b = read_camera_file(args.camera_b or args.camera, *image_size(args.image_b))
    elif args.camera_b:
        raise ValueError("--camera-b needs --camera (the camera of image A)")
    report = image_pair_homography_report(args.image_a, args.image_b, camera_a, camera_b, args.max_error,
                                          args.max_image_size, args.max_features, args.seed, args.min_inliers,
                                          args.affine)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_text(report)
    return 0
