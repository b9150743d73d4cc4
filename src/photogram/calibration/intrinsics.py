"""Intrinsic calibration of one camera from views of a planar board (Zhang's method via OpenCV).

:func:`calibrate_camera` wraps ``cv2.calibrateCameraExtended`` (Zhang, "A flexible new technique for
camera calibration", PAMI 2000: closed-form initialisation from the board homographies, then
Levenberg-Marquardt on the reprojection error of all corners) with

* a choice of distortion model (:data:`DISTORTION_MODELS`): none, k1-k2, k1-k2-p1-p2,
  k1-k2-p1-p2-k3 (OpenCV's default 5 coefficients) and rational (k1..k6, p1, p2); each maps to the
  photogram / COLMAP camera model that represents it exactly;
* per-view RMS reprojection errors and rejection of bad views (a view far worse than the median,
  e.g. a blurred image or a mis-localised corner, is dropped and the calibration rerun);
* the result as a :class:`~photogram.camera.Camera` in photogram's pixel convention (COLMAP, +0.5 px
  from OpenCV, converted once by :meth:`Camera.from_opencv`) plus the board poses ``cam_from_board``.

Errors are in pixels; lengths (board poses) in the unit of :attr:`Board.square_size`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from photogram.calibration.chessboard import Board, BoardDetection
from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.rigid import Rigid3

__all__ = [
    "DISTORTION_MODELS",
    "CalibrationOptions",
    "CalibrationResult",
    "DistortionModel",
    "board_reprojection_errors",
    "calibrate_camera",
    "calibrate_from_points",
    "distortion_model",
]


@dataclass(frozen=True)
class DistortionModel:
    """A lens distortion model of ``cv2.calibrateCamera``.

    Attributes:
        name: the model's name on the command line.
        flags: OpenCV flags that select it.
        num_coeffs: length of the OpenCV distortion vector it produces (k1, k2, p1, p2[, k3[, k4, k5, k6]]).
        camera_model: the photogram (COLMAP) camera model that represents it exactly.
        description: what it is.
    """

    name: str
    flags: int
    num_coeffs: int
    camera_model: str
    description: str


#: The distortion models, by name.
DISTORTION_MODELS: dict[str, DistortionModel] = {m.name: m for m in (
    DistortionModel("none", cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K1 | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3,
                    0, "PINHOLE", "no distortion (pinhole)"),
    DistortionModel("k1-k2", cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3, 4, "OPENCV",
                    "two radial terms"),
    DistortionModel("k1-k2-p1-p2", cv2.CALIB_FIX_K3, 4, "OPENCV", "two radial and two tangential terms"),
    DistortionModel("k1-k2-p1-p2-k3", 0, 5, "FULL_OPENCV", "three radial and two tangential terms (OpenCV default)"),
    DistortionModel("rational", cv2.CALIB_RATIONAL_MODEL, 8, "FULL_OPENCV",
                    "rational radial (k1..k6) and two tangential terms"),
)}


def distortion_model(name: str) -> DistortionModel:
    """Look up a distortion model by name (case-insensitive; "opencv" = k1-k2-p1-p2-k3)."""
    key = str(name).strip().lower().replace("_", "-")
    key = {"opencv": "k1-k2-p1-p2-k3", "radial": "k1-k2", "pinhole": "none"}.get(key, key)
    if key not in DISTORTION_MODELS:
        raise ValueError(f"unknown distortion model {name!r}; use one of {', '.join(DISTORTION_MODELS)}")
    return DISTORTION_MODELS[key]


@dataclass(frozen=True)
class CalibrationOptions:
    """Options of :func:`calibrate_camera`.

    Attributes:
        model: distortion model name (:data:`DISTORTION_MODELS`).
        fix_aspect_ratio: keep fx = fy (``CALIB_FIX_ASPECT_RATIO``; OpenCV's calibration sample does).
        fix_principal_point: keep the principal point at the image centre.
        min_views: fewer usable views is an error (three views of a plane determine the five
            pinhole intrinsics, Zhang 2000 §3.1; more are needed in practice for distortion).
        reject_bad_views: drop bad views one at a time (the worst first) and recalibrate.
        reject_factor, min_reject_error: a view is bad when its RMS error exceeds both
            ``reject_factor`` × the median view error and ``min_reject_error`` pixels.
        max_rejected_fraction: never drop more than this fraction of the views.
    """

    model: str = "k1-k2-p1-p2-k3"
    fix_aspect_ratio: bool = False
    fix_principal_point: bool = False
    min_views: int = 3
    reject_bad_views: bool = True
    reject_factor: float = 3.0
    min_reject_error: float = 1.0
    max_rejected_fraction: float = 0.5

    def __post_init__(self) -> None:
        distortion_model(self.model)
        if self.min_views < 1:
            raise ValueError(f"min_views must be at least 1, got {self.min_views}")
        if not (self.reject_factor > 1 and self.min_reject_error >= 0 and 0 <= self.max_rejected_fraction < 1):
            raise ValueError("need reject_factor > 1, min_reject_error >= 0 and 0 <= max_rejected_fraction < 1")

    def opencv_flags(self) -> int:
        flags = distortion_model(self.model).flags
        if self.fix_aspect_ratio:
            flags |= cv2.CALIB_FIX_ASPECT_RATIO
        if self.fix_principal_point:
            flags |= cv2.CALIB_FIX_PRINCIPAL_POINT
        return flags


@dataclass
class CalibrationResult:
    """An intrinsic calibration.

    Attributes:
        camera: the camera (photogram pixel convention, model of the distortion model).
        model: the distortion model name.
        image_size: (width, height).
        rms: RMS reprojection error over all corners of the used views, pixels (OpenCV's value).
        view_names: names of the used views.
        per_view_errors: (V,) RMS reprojection error of each used view, pixels.
        cam_from_board: the V board poses (board frame to camera frame, lengths in board units).
        rejected: {view name: its RMS error when it was dropped}, in rejection order.
        skipped: {image name: reason} of images without a usable board (filled by the caller).
        intrinsics_std: standard deviations of fx, fy, cx, cy and the distortion terms estimated by
            OpenCV from the Jacobian at the solution (pixels, unitless for distortion).
        flags: the OpenCV flags used.
        K_opencv, dist_opencv: (3, 3) and (D,) in OpenCV's convention, D = the model's num_coeffs.
    """

    camera: Camera
    model: str
    image_size: tuple[int, int]
    rms: float
    view_names: list[str]
    per_view_errors: np.ndarray
    cam_from_board: list[Rigid3]
    rejected: dict[str, float] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    intrinsics_std: dict[str, float] = field(default_factory=dict)
    flags: int = 0
    K_opencv: np.ndarray = field(default_factory=lambda: np.eye(3))
    dist_opencv: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def lines(self) -> list[str]:
        """A human-readable summary."""
        cam = self.camera
        out = [f"model {self.model} ({cam.model}), {len(self.view_names)} views, RMS {self.rms:.4f} px",
               f"fx {cam.focal_length_x:.3f}  fy {cam.focal_length_y:.3f}  cx {cam.principal_point[0]:.3f}  "
               f"cy {cam.principal_point[1]:.3f}  (photogram pixels; OpenCV cx, cy are 0.5 less)"]
        if self.dist_opencv.size:
            out.append("distortion (OpenCV order) " + " ".join(f"{v:.6g}" for v in self.dist_opencv))
        for name, err in zip(self.view_names, self.per_view_errors, strict=True):
            out.append(f"  {name}: {err:.3f} px")
        for name, err in self.rejected.items():
            out.append(f"  {name}: rejected ({err:.3f} px)")
        for name, reason in self.skipped.items():
            out.append(f"  {name}: skipped ({reason})")
        return out


_STD_NAMES = ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")


def _opencv_calibrate(object_points: list[np.ndarray], image_points_cv: list[np.ndarray], size: tuple[int, int],
                      flags: int):
    K0 = np.eye(3)
    K0[0, 2], K0[1, 2] = (size[0] - 1) / 2.0, (size[1] - 1) / 2.0  # image centre (OpenCV pixels)
    obj = [np.ascontiguousarray(o, dtype=np.float32).reshape(-1, 1, 3) for o in object_points]
    img = [np.ascontiguousarray(p, dtype=np.float32).reshape(-1, 1, 2) for p in image_points_cv]
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    try:
        rms, K, dist, rvecs, tvecs, std_in, _, per_view = cv2.calibrateCameraExtended(
            obj, img, size, K0, None, flags=flags, criteria=criteria)
    except cv2.error as err:
        raise ValueError(f"cv2.calibrateCamera failed: {str(err).strip()}") from None
    return float(rms), K, dist.ravel(), rvecs, tvecs, std_in.ravel(), per_view.ravel()


def calibrate_from_points(object_points: Sequence[np.ndarray], image_points: Sequence[np.ndarray],
                          image_size: tuple[int, int], names: Sequence[str] | None = None,
                          options: CalibrationOptions | None = None) -> CalibrationResult:
    """Calibrate from 3D board points and their pixels in each view, rejecting bad views.

    Args:
        object_points: V arrays (N_v, 3) of board points (z = 0 for a plane), board units.
        image_points: V arrays (N_v, 2) of their pixels, photogram (COLMAP) convention.
        image_size: (width, height) of the images.
        names: V view names (default "view0", "view1", ...).
        options: model and rejection settings.
    Returns:
        a :class:`CalibrationResult`.
    Raises:
        ValueError: fewer than ``options.min_views`` views, mismatched lengths, fewer than 4 points in a
            view, or OpenCV failing.
    """
    options = options or CalibrationOptions()
    model = distortion_model(options.model)
    names = list(names) if names is not None else [f"view{k}" for k in range(len(object_points))]
    if not (len(object_points) == len(image_points) == len(names)):
        raise ValueError(f"calibration: {len(object_points)} object point sets, {len(image_points)} image point "
                         f"sets and {len(names)} names must agree")
    if len(names) < options.min_views:
        raise ValueError(f"calibration needs at least {options.min_views} views with the board, got {len(names)}")
    width, height = (int(image_size[0]), int(image_size[1]))
    obj, img = [], []
    for name, o, p in zip(names, object_points, image_points, strict=True):
        o = np.asarray(o, dtype=np.float64)
        p = np.asarray(p, dtype=np.float64)
        if o.ndim != 2 or o.shape[1] != 3 or p.shape != (o.shape[0], 2):
            raise ValueError(f"calibration: view {name}: need (N, 3) object points and (N, 2) pixels, got "
                             f"{o.shape} and {p.shape}")
        if o.shape[0] < 4 or not (np.all(np.isfinite(o)) and np.all(np.isfinite(p))):
            raise ValueError(f"calibration: view {name}: need at least 4 finite points, got {o.shape[0]}")
        obj.append(o)
        img.append(pixels_to_opencv(p))
    flags = options.opencv_flags()
    active = list(range(len(names)))
    rejected: dict[str, float] = {}
    max_rejected = math.floor(options.max_rejected_fraction * len(names))
    while True:
        rms, K, dist, rvecs, tvecs, std_in, per_view = _opencv_calibrate([obj[k] for k in active],
                                                                         [img[k] for k in active], (width, height),
                                                                         flags)
        if not options.reject_bad_views or len(active) <= options.min_views or len(rejected) >= max_rejected:
            break
        worst = int(np.argmax(per_view))
        limit = max(options.reject_factor * float(np.median(per_view)), options.min_reject_error)
        if per_view[worst] <= limit:
            break
        rejected[names[active[worst]]] = float(per_view[worst])
        del active[worst]
    dist = dist[:model.num_coeffs] if model.num_coeffs else np.zeros(0)
    camera = Camera.from_opencv(K, dist if dist.size else None, width, height, model=model.camera_model)
    poses = [Rigid3(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs, tvecs, strict=True)]
    std = {n: float(s) for n, s in zip(_STD_NAMES[:4 + max(model.num_coeffs, 0)], std_in, strict=False)}
    return CalibrationResult(camera, model.name, (width, height), rms, [names[k] for k in active],
                             np.asarray(per_view, dtype=np.float64), poses, rejected, {}, std, flags,
                             np.asarray(K, dtype=np.float64), np.asarray(dist, dtype=np.float64))


def calibrate_camera(detections: Sequence[BoardDetection], board: Board,
                     options: CalibrationOptions | None = None,
                     skipped: dict[str, str] | None = None) -> CalibrationResult:
    """Calibrate a camera from board detections (:func:`~photogram.calibration.chessboard.detect_boards`).

    Args:
        detections: the views with a detected board, all of the same image size.
        board: the target (its object points and square size).
        options: distortion model, fixed parameters, bad-view rejection.
        skipped: {image name: reason} of the images without a board, recorded in the result (and
            named in the error when too few views remain).
    Returns:
        a :class:`CalibrationResult`.
    Raises:
        ValueError: too few views (naming how many images were skipped and why), different image sizes.
    """
    options = options or CalibrationOptions()
    skipped = dict(skipped or {})
    if len(detections) < options.min_views:
        detail = "".join(f"\n  {name}: {reason}" for name, reason in skipped.items())
        raise ValueError(f"calibration needs at least {options.min_views} views with a complete "
                         f"{board.describe()}, found {len(detections)}"
                         + (f"; {len(skipped)} image(s) skipped:{detail}" if skipped else ""))
    sizes = {d.image_size for d in detections}
    if len(sizes) != 1:
        raise ValueError(f"calibration: the views have different image sizes {sorted(sizes)}")
    obj = board.object_points()
    result = calibrate_from_points([obj] * len(detections), [d.corners for d in detections], detections[0].image_size,
                                   [d.name for d in detections], options)
    result.skipped = skipped
    return result


def board_reprojection_errors(camera: Camera, cam_from_board: Rigid3, board: Board,
                              corners: np.ndarray) -> np.ndarray:
    """(N,) pixel distances between the detected corners and the board points projected through the
    photogram camera model (an independent check of the OpenCV calibration and the ±0.5 convention).

    Args:
        camera: the calibrated camera.
        cam_from_board: the view's board pose.
        board: the target.
        corners: (N, 2) detected corners, photogram pixels.
    """
    projected = camera.img_from_cam(cam_from_board.apply(board.object_points()))
    return np.linalg.norm(projected - np.asarray(corners, dtype=np.float64), axis=1)
