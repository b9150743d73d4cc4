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

__all__ = ["homography_report", "register"]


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


def _matrix(M) -> list[list[float]]:
    return [[float(v) for v in row] for row in M]


def homography_report(image_a: str, image_b: str, camera_a=None, camera_b=None, max_error: float = 2.0,
                      max_image_size: int = 1600, max_features: int = 8192, seed: int = 0,
                      min_inliers: int = 15, affine: bool = False) -> dict:
    """The homography of two image files as a JSON-ready dict (see the module docstring).

    Args:
        image_a, image_b: image paths.
        camera_a, camera_b: :class:`photogram.camera.Camera` of the images, or None (no decomposition).
        max_error: inlier threshold (pixels).
        max_image_size, max_features: SIFT options.
        seed: random seed.
        min_inliers: fewer inliers than this is an error (a chance fit of a few matches).
        affine: affine-simulated features on image A (:mod:`photogram.features.asift`).
    Returns:
        A dict with H, H_opencv, counts, errors and (with cameras) the decompositions.
    Raises:
        ValueError: unreadable images, fewer than 4 matches, degenerate points, too few inliers, or an
            unusable H.
    """
    import numpy as np

    from photogram.features.asift import AsiftOptions, extract_asift
    from photogram.features.sift import SiftOptions, extract_sift
    from photogram.geometry.homography import (
        decompose_homography,
        estimate_homography,
        homography_condition,
        homography_problem,
        homography_transfer_error,
        select_homography_solutions,
    )
    from photogram.geometry.rotation import rotation_angle
    from photogram.io.images import read_image
    from photogram.mosaic import image_homography

    img_a, img_b = read_image(image_a), read_image(image_b)
    size_a, size_b = (img_a.shape[1], img_a.shape[0]), (img_b.shape[1], img_b.shape[0])
    options = SiftOptions(max_image_size=max_image_size, max_num_features=max_features)
    fb = extract_sift(img_b, options)
    fa = extract_asift(img_a, AsiftOptions(max_image_size=max_image_size)) if affine else extract_sift(img_a, options)
    pair = image_homography(fa, fb, max_error, np.random.default_rng(seed), size_a=size_a, size_b=size_b,
                            affine=affine)
    if pair.H is None:
        raise ValueError(f"{image_a} -> {image_b}: {pair.message} ({len(fa)} and {len(fb)} keypoints, "
                         f"{pair.num_matches} matches)")
    if pair.num_inliers < min_inliers:
        raise ValueError(f"{image_a} -> {image_b}: only {pair.num_inliers} of {pair.num_matches} matches fit one "
                         f"homography (at least {min_inliers} needed): the images may not show the same plane, or "
                         "the viewpoint change is too strong for the features")
    if pair.message:
        raise ValueError(f"{image_a} -> {image_b}: {pair.message} ({pair.num_inliers} inliers of {pair.num_matches} "
                         "matches)")
    H = pair.H
    shift = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])
    H_cv = np.linalg.inv(shift) @ H @ shift
    errors = homography_transfer_error(H, pair.points_a, pair.points_b)
    box = [np.array([[2.0 / w, 0.0, -1.0], [0.0, 2.0 / h, -1.0], [0.0, 0.0, 1.0]]) for w, h in (size_a, size_b)]
    report = {
        "image_a": str(image_a), "image_b": str(image_b), "size_a": list(size_a), "size_b": list(size_b),
        "pixel_convention": "photogram/COLMAP: centre of the top-left pixel at (0.5, 0.5)",
        "H": _matrix(H / H[2, 2]), "H_opencv": _matrix(H_cv / H_cv[2, 2]),
        "num_keypoints": [len(fa), len(fb)], "num_matches": pair.num_matches, "num_inliers": pair.num_inliers,
        "inlier_ratio": pair.num_inliers / max(pair.num_matches, 1),
        "median_transfer_error_px": float(np.median(errors)),
        "condition_number": homography_condition(H, box[0], box[1]),
        "max_error_px": max_error, "features": "affine-simulated SIFT on A" if affine else "SIFT",
    }
    if camera_a is None:
        return report
    camera_b = camera_b or camera_a
    for name, cam, size in (("A", camera_a, size_a), ("B", camera_b, size_b)):
        if (cam.width, cam.height) != tuple(size):
            raise ValueError(f"camera of {name} is {cam.width}x{cam.height} but the image is {size[0]}x{size[1]}")
    K_a, K_b = camera_a.calibration_matrix(), camera_b.calibration_matrix()
    m_a, m_b = camera_a.cam_from_img(pair.points_a), camera_b.cam_from_img(pair.points_b)
    u_a, u_b = m_a @ K_a[:2, :2].T + K_a[:2, 2], m_b @ K_b[:2, :2].T + K_b[:2, 2]
    distorted = bool(np.any(camera_a.extra_params) or np.any(camera_b.extra_params))
    H_ideal = H
    if distorted:  # decompose the homography of the undistorted inliers
        refit = estimate_homography(u_a, u_b)
        if refit.H is None:
            raise ValueError(f"no homography between the undistorted inliers: {refit.message}")
        H_ideal = refit.H
        report["H_undistorted"] = _matrix(H_ideal)
        problem = homography_problem(H_ideal)
        if problem:
            raise ValueError(f"undistorted homography: {problem}")
    decompositions = decompose_homography(H_ideal, K_a, K_b)
    if not decompositions:
        raise ValueError("the homography cannot be decomposed with these cameras (singular K_B⁻¹ H K_A)")
    valid = select_homography_solutions(decompositions, m_a, m_b)
    entries = []
    for dec in decompositions:
        pose = dec.cam2_from_cam1
        entries.append({
            "rotation": _matrix(pose.rotation),
            "rotation_angle_deg": float(np.degrees(rotation_angle(pose.rotation))),
            "translation_over_d": [float(v) for v in pose.translation],
            "normal": [float(v) for v in dec.normal],
            "valid": any(dec is v for v in valid),
            "best": bool(valid) and dec is valid[0],
        })
    report["pure_rotation"] = bool(decompositions[0].is_pure_rotation)
    report["decompositions"] = entries
    report["num_valid_decompositions"] = len(valid)
    if len(valid) > 1:
        report["note"] = ("two solutions are physically valid for two views; the first (plane most nearly facing "
                          "camera A) is marked best — a third view of the plane decides")
    return report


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

    camera_a = camera_b = None
    if args.camera:
        camera_a = read_camera_file(args.camera, *image_size(args.image_a))
        camera_b = read_camera_file(args.camera_b or args.camera, *image_size(args.image_b))
    elif args.camera_b:
        raise ValueError("--camera-b needs --camera (the camera of image A)")
    report = homography_report(args.image_a, args.image_b, camera_a, camera_b, args.max_error,
                               args.max_image_size, args.max_features, args.seed, args.min_inliers, args.affine)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_text(report)
    return 0
