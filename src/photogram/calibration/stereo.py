"""Stereo calibration and rectification of a camera pair from synchronised board views.

:func:`calibrate_stereo`:

1. calibrates each camera alone (:func:`~photogram.calibration.intrinsics.calibrate_camera`, with
   bad-view rejection);
2. pairs the views (by the number in the file name, ``left07.jpg`` with ``right07.jpg``, else by
   order) and keeps the pairs whose board was found and kept in both;
3. refines both cameras and the relative pose ``cam2_from_cam1`` = (R, T) jointly on the corners of
   both images (``cv2.stereoCalibrate``, initialised with the single-camera results; or with the
   intrinsics held fixed), giving E = [T]ₓR and F = K2⁻ᵀ E K1⁻¹;
4. rectifies (``cv2.stereoRectify``, Bouguet's algorithm: both image planes rotated to be coplanar
   and row-aligned) and builds the remap tables (``cv2.initUndistortRectifyMap``);
5. measures the vertical disparity |y_left − y_right| of every rectified corner pair, the direct check
   that rectification works (ideally 0; a good calibration gives a median of a fraction of a pixel).

Conventions: R, T map camera-1 coordinates to camera-2 coordinates (x₂ = R x₁ + T, OpenCV's and
photogram's ``cam2_from_cam1``), lengths in board units. The cameras are in photogram's pixel
convention; the rectification matrices P1, P2, Q and the remap tables are OpenCV's (they feed
OpenCV's remap); F is given in both conventions.

References: Bouguet, Camera Calibration Toolbox for Matlab (stereo, rectification);
Hartley & Zisserman §9.2 (F from a calibrated pair), §11.12 (rectification).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from photogram.calibration.chessboard import Board, BoardDetection
from photogram.calibration.intrinsics import (
    CalibrationOptions,
    CalibrationResult,
    calibrate_camera,
    distortion_model,
)
from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.rigid import Rigid3

__all__ = [
    "StereoOptions",
    "StereoResult",
    "calibrate_stereo",
    "pair_views",
    "rectified_pair_image",
    "rectify_pair",
]

_TO_OPENCV = np.array([[1.0, 0.0, -0.5], [0.0, 1.0, -0.5], [0.0, 0.0, 1.0]])  # x_cv = T x_photogram


@dataclass(frozen=True)
class StereoOptions:
    """Options of :func:`calibrate_stereo`.

    Attributes:
        calibration: the single-camera options (distortion model, rejection), used for both cameras.
        fix_intrinsics: keep the single-camera intrinsics and estimate only R, T
            (``CALIB_FIX_INTRINSIC``); by default they are refined jointly with the pose.
        same_focal_length: constrain fx (and fy) to be equal in both cameras (``CALIB_SAME_FOCAL_LENGTH``).
        alpha: rectification scaling: 0 keeps only valid pixels, 1 keeps all source pixels, -1 OpenCV's default.
        min_pairs: fewer usable pairs is an error.
    """

    calibration: CalibrationOptions = field(default_factory=CalibrationOptions)
    fix_intrinsics: bool = False
    same_focal_length: bool = False
    alpha: float = 0.0
    min_pairs: int = 3


@dataclass
class StereoResult:
    """A calibrated, rectified stereo pair.

    Attributes:
        left, right: the single-camera calibrations.
        camera1, camera2: the cameras after the joint refinement (photogram pixel convention).
        cam2_from_cam1: the pose of camera 2 relative to camera 1 (board units).
        essential_matrix: (3, 3) E = [T]ₓR (normalised coordinates, no pixel convention).
        fundamental_matrix: (3, 3) F with x₂ᵀ F x₁ = 0 for photogram pixels (unit Frobenius norm).
        fundamental_matrix_opencv: (3, 3) the same for OpenCV pixels (as returned by OpenCV).
        rms: RMS reprojection error of the joint refinement over both images, pixels.
        pairs: (left name, right name) of the pairs used.
        R1, R2: (3, 3) rectifying rotations; P1, P2: (3, 4) rectified projections (OpenCV pixels);
        Q: (4, 4) disparity-to-depth matrix; valid_roi1, valid_roi2: (x, y, w, h) of the valid pixels.
        rectified_camera1, rectified_camera2: PINHOLE cameras of the rectified images (photogram pixels).
        vertical_disparity: (M,) |y₁ − y₂| of the rectified corners of every used pair, pixels.
        image_size: (width, height) of both images.
        dist1_opencv, dist2_opencv: the OpenCV distortion vectors (5 or 8 values) of the refined cameras.
    """

    left: CalibrationResult
    right: CalibrationResult
    camera1: Camera
    camera2: Camera
    cam2_from_cam1: Rigid3
    essential_matrix: np.ndarray
    fundamental_matrix: np.ndarray
    fundamental_matrix_opencv: np.ndarray
    rms: float
    pairs: list[tuple[str, str]]
    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    Q: np.ndarray
    valid_roi1: tuple[int, int, int, int]
    valid_roi2: tuple[int, int, int, int]
    rectified_camera1: Camera
    rectified_camera2: Camera
    vertical_disparity: np.ndarray
    image_size: tuple[int, int]
    dist1_opencv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    dist2_opencv: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def baseline(self) -> float:
        """‖T‖, board units."""
        return float(np.linalg.norm(self.cam2_from_cam1.translation))

    def rectification_maps(self) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """((map1x, map1y), (map2x, map2y)) float32 (H, W) tables for ``cv2.remap`` of each image."""
        maps = []
        for cam, dist, R, P in ((self.camera1, self.dist1_opencv, self.R1, self.P1),
                                (self.camera2, self.dist2_opencv, self.R2, self.P2)):
            K, _ = cam.to_opencv()
            maps.append(cv2.initUndistortRectifyMap(K, dist, R, P, self.image_size, cv2.CV_32FC1))
        return maps[0], maps[1]

    def lines(self) -> list[str]:
        r = self.cam2_from_cam1
        angle = float(np.degrees(np.linalg.norm(cv2.Rodrigues(r.rotation)[0])))
        out = [f"{len(self.pairs)} pairs, joint RMS {self.rms:.4f} px, baseline {self.baseline:.5g} "
               f"(board units), rotation {angle:.3f} deg",
               f"T = {np.array2string(r.translation, precision=5)}",
               f"vertical disparity of the rectified corners: median {np.median(self.vertical_disparity):.3f} px, "
               f"90th percentile {np.percentile(self.vertical_disparity, 90):.3f} px"]
        for k, cam in ((1, self.camera1), (2, self.camera2)):
            out.append(f"camera {k}: fx {cam.focal_length_x:.3f} fy {cam.focal_length_y:.3f} "
                       f"cx {cam.principal_point[0]:.3f} cy {cam.principal_point[1]:.3f} (photogram pixels)")
        return out


def _number_key(name: str) -> int | None:
    numbers = re.findall(r"\d+", name.rsplit(".", 1)[0])
    return int(numbers[-1]) if numbers else None


def pair_views(left: Sequence[str], right: Sequence[str]) -> list[tuple[str, str]]:
    """Pair left and right view names: by the last number in the file name when every name has a
    distinct one (``left07.jpg`` ↔ ``right07.jpg``), else by position when the counts agree.

    Returns:
        the (left, right) pairs, in the left order; names without a partner are left out.
    Raises:
        ValueError: names without numbers and different counts.
    """
    lk = [_number_key(n) for n in left]
    rk = [_number_key(n) for n in right]
    if None not in lk and None not in rk and len(set(lk)) == len(lk) and len(set(rk)) == len(rk):
        by_key = dict(zip(rk, right, strict=True))
        return [(name, by_key[k]) for name, k in zip(left, lk, strict=True) if k in by_key]
    if len(left) != len(right):
        raise ValueError(f"cannot pair {len(left)} left and {len(right)} right images: their names carry no "
                         "distinct numbers and their counts differ")
    return list(zip(left, right, strict=True))


def _consistent_order(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Right corners in the same order as the left ones: a detector may start a symmetric board from
    the opposite corner in one image; for a (roughly) parallel rig the board's first-to-last-corner
    direction must point the same way in both images."""
    dl, dr = left[-1] - left[0], right[-1] - right[0]
    return right[::-1].copy() if float(dl @ dr) < 0 else right


def calibrate_stereo(left: Sequence[BoardDetection], right: Sequence[BoardDetection], board: Board,
                     options: StereoOptions | None = None, left_skipped: dict[str, str] | None = None,
                     right_skipped: dict[str, str] | None = None) -> StereoResult:
    """Calibrate and rectify a stereo pair (see the module docstring).

    Args:
        left, right: the board detections of the left (camera 1) and right (camera 2) images.
        board: the target.
        options: single-camera and stereo options.
        left_skipped, right_skipped: images without a board (recorded in the single-camera results).
    Returns:
        a :class:`StereoResult`.
    Raises:
        ValueError: too few views in a camera, too few usable pairs, different image sizes.
    """
    options = options or StereoOptions()
    mono = options.calibration
    res1 = calibrate_camera(left, board, mono, left_skipped)
    res2 = calibrate_camera(right, board, mono, right_skipped)
    if res1.image_size != res2.image_size:
        raise ValueError(f"stereo: the left images are {res1.image_size} and the right ones {res2.image_size}; "
                         "both cameras must have the same image size")
    by_name1 = {d.name: d for d in left if d.name in set(res1.view_names)}
    by_name2 = {d.name: d for d in right if d.name in set(res2.view_names)}
    pairs = [(a, b) for a, b in pair_views([d.name for d in left], [d.name for d in right])
             if a in by_name1 and b in by_name2]
    if len(pairs) < options.min_pairs:
        raise ValueError(f"stereo calibration needs at least {options.min_pairs} pairs with the board found and kept "
                         f"in both images, got {len(pairs)}")
    obj = board.object_points().astype(np.float32).reshape(-1, 1, 3)
    pts1 = [pixels_to_opencv(by_name1[a].corners) for a, _ in pairs]
    pts2 = [_consistent_order(p1, pixels_to_opencv(by_name2[b].corners))
            for p1, (_, b) in zip(pts1, pairs, strict=True)]
    model = distortion_model(mono.model)
    flags = model.flags | (cv2.CALIB_FIX_INTRINSIC if options.fix_intrinsics else cv2.CALIB_USE_INTRINSIC_GUESS)
    if mono.fix_aspect_ratio:
        flags |= cv2.CALIB_FIX_ASPECT_RATIO
    if mono.fix_principal_point:
        flags |= cv2.CALIB_FIX_PRINCIPAL_POINT
    if options.same_focal_length:
        flags |= cv2.CALIB_SAME_FOCAL_LENGTH
    n = 8 if model.num_coeffs == 8 else 5
    d1 = np.zeros(n)
    d1[:res1.dist_opencv.size] = res1.dist_opencv
    d2 = np.zeros(n)
    d2[:res2.dist_opencv.size] = res2.dist_opencv
    size = res1.image_size
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-10)
    try:  # OpenCV writes the refined intrinsics into its inputs: pass copies
        rms, K1, D1, K2, D2, R, T, E, F = cv2.stereoCalibrate(
            [obj] * len(pairs), [p.astype(np.float32).reshape(-1, 1, 2) for p in pts1],
            [p.astype(np.float32).reshape(-1, 1, 2) for p in pts2], res1.K_opencv.copy(), d1.copy(),
            res2.K_opencv.copy(), d2.copy(), size, flags=flags, criteria=criteria)
    except cv2.error as err:
        raise ValueError(f"cv2.stereoCalibrate failed: {str(err).strip()}") from None
    D1, D2 = D1.ravel().astype(np.float64), D2.ravel().astype(np.float64)
    camera1 = Camera.from_opencv(K1, D1[:model.num_coeffs] if model.num_coeffs else None, *size,
                                 model=model.camera_model)
    camera2 = Camera.from_opencv(K2, D2[:model.num_coeffs] if model.num_coeffs else None, *size,
                                 model=model.camera_model)
    R1, R2, P1, P2, Q, roi1, roi2 = cv2.stereoRectify(K1, D1, K2, D2, size, R, T, alpha=options.alpha)
    rect1 = [cv2.undistortPoints(p.reshape(-1, 1, 2), K1, D1, R=R1, P=P1).reshape(-1, 2) for p in pts1]
    rect2 = [cv2.undistortPoints(p.reshape(-1, 1, 2), K2, D2, R=R2, P=P2).reshape(-1, 2) for p in pts2]
    vertical = np.abs(np.concatenate(rect1)[:, 1] - np.concatenate(rect2)[:, 1])
    F_photogram = _TO_OPENCV.T @ F @ _TO_OPENCV
    rect_cam1 = Camera.from_opencv(P1[:, :3], None, *size, model="PINHOLE")
    rect_cam2 = Camera.from_opencv(P2[:, :3], None, *size, model="PINHOLE")
    return StereoResult(res1, res2, camera1, camera2, Rigid3(R, T.ravel()), E,
                        F_photogram / np.linalg.norm(F_photogram), F, float(rms), pairs, R1, R2, P1, P2, Q,
                        tuple(int(v) for v in roi1), tuple(int(v) for v in roi2), rect_cam1, rect_cam2, vertical,
                        size, D1, D2)


def rectify_pair(stereo: StereoResult, image1: np.ndarray, image2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rectified images of a left/right pair (bilinear ``cv2.remap``); corresponding points lie on
    the same row."""
    for k, image in ((1, image1), (2, image2)):
        if (image.shape[1], image.shape[0]) != stereo.image_size:
            raise ValueError(f"rectify_pair: image {k} is {image.shape[1]}x{image.shape[0]}, the calibration is for "
                             f"{stereo.image_size[0]}x{stereo.image_size[1]}")
    (m1x, m1y), (m2x, m2y) = stereo.rectification_maps()
    return (cv2.remap(image1, m1x, m1y, cv2.INTER_LINEAR), cv2.remap(image2, m2x, m2y, cv2.INTER_LINEAR))


def rectified_pair_image(rect1: np.ndarray, rect2: np.ndarray, line_step: int = 32) -> np.ndarray:
    """The two rectified images side by side (BGR) with horizontal lines every ``line_step`` rows, to
    check by eye that corresponding points share a row."""
    def bgr(img: np.ndarray) -> np.ndarray:
        return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img[:, :, :3]

    out = np.hstack([bgr(rect1), bgr(rect2)])
    for y in range(line_step // 2, out.shape[0], line_step):
        cv2.line(out, (0, y), (out.shape[1] - 1, y), (0, 255, 0) if (y // line_step) % 2 else (0, 0, 255), 1)
    return out
