"""The figures of a fitted image-to-image homography, as ``photogram homography`` reports them.

Given H (pixels of image A to pixels of image B, photogram/COLMAP convention: the centre of the
top-left pixel at (0.5, 0.5)) and its inlier matches: H and the same map in OpenCV's pixel convention
(:func:`photogram.camera.pixels.homography_to_opencv`), the median transfer error of the inliers, the
condition number in image-normalised coordinates, and — with the cameras of the two images — the
decompositions H ~ K_B (R + t nᵀ/d) K_A⁻¹ (Malis & Vargas, INRIA RR-6303, 2007), which of them are
physically valid for the inliers (points in front of both cameras), the best one, or that the motion is
a pure rotation. With lens distortion the homography of the undistorted inliers is refitted and
decomposed. Pure maths: no file is read or written and nothing is printed.
"""

from __future__ import annotations

import numpy as np

from photogram.camera.pixels import homography_to_opencv
from photogram.geometry.homography import (
    decompose_homography,
    estimate_homography,
    homography_condition,
    homography_problem,
    homography_transfer_error,
    select_homography_solutions,
)
from photogram.geometry.rotation import rotation_angle

__all__ = ["PIXEL_CONVENTION", "homography_report"]

#: How the report names its pixel convention.
PIXEL_CONVENTION = "photogram/COLMAP: centre of the top-left pixel at (0.5, 0.5)"


def _matrix(M) -> list[list[float]]:
    return [[float(v) for v in row] for row in M]


def homography_report(H: np.ndarray, points_a: np.ndarray, points_b: np.ndarray, size_a: tuple[int, int],
                      size_b: tuple[int, int], camera_a=None, camera_b=None) -> dict:
    """The figures of a homography and its inliers as a JSON-ready dict.

    Args:
        H: (3, 3) x_b ~ H x_a in pixels (photogram convention).
        points_a, points_b: (K, 2) inlier matches, pixels of image A and B.
        size_a, size_b: (width, height) of the images, pixels.
        camera_a, camera_b: :class:`photogram.camera.Camera` of the images, or None (no decomposition);
            ``camera_b`` defaults to ``camera_a``.
    Returns:
        ``H`` and ``H_opencv`` (scaled to H[2, 2] = 1), ``median_transfer_error_px``,
        ``condition_number`` (in coordinates normalised to each image's box, [-1, 1]²); with cameras
        also ``H_undistorted`` (when either camera has distortion), ``pure_rotation``,
        ``decompositions`` (each: ``rotation``, ``rotation_angle_deg``, ``translation_over_d``,
        ``normal``, ``valid``, ``best``), ``num_valid_decompositions`` and, when two solutions are
        valid, a ``note``.
    Raises:
        ValueError: a camera's size differs from its image's, the undistorted inliers give no usable
            homography, or H cannot be decomposed with the cameras.
    """
    H_cv = homography_to_opencv(H)
    errors = homography_transfer_error(H, points_a, points_b)
    box = [np.array([[2.0 / w, 0.0, -1.0], [0.0, 2.0 / h, -1.0], [0.0, 0.0, 1.0]]) for w, h in (size_a, size_b)]
    report = {
        "H": _matrix(H / H[2, 2]), "H_opencv": _matrix(H_cv / H_cv[2, 2]),
        "median_transfer_error_px": float(np.median(errors)),
        "condition_number": homography_condition(H, box[0], box[1]),
    }
    if camera_a is None:
        return report
    camera_b = camera_b or camera_a
    for name, cam, size in (("A", camera_a, size_a), ("B", camera_b, size_b)):
        if (cam.width, cam.height) != tuple(size):
            raise ValueError(f"camera of {name} is {cam.width}x{cam.height} but the image is {size[0]}x{size[1]}")
    K_a, K_b = camera_a.calibration_matrix(), camera_b.calibration_matrix()
    m_a, m_b = camera_a.cam_from_img(points_a), camera_b.cam_from_img(points_b)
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
