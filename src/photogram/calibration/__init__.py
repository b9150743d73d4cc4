"""Camera calibration from planar boards: detection, intrinsics, stereo, hand–eye, synthetic views.

Owns camera calibration from images of a known planar target, with OpenCV's calib3d underneath, and
its camera files and pictures. It builds on camera, geometry and io; no pipeline stage calls it (the
``calibrate`` command does, and undistortion and the thermal plots borrow its writers).

* :mod:`~photogram.calibration.chessboard`: :class:`Board` (chessboard / circle grids) and detection
  with sub-pixel refinement;
* :mod:`~photogram.calibration.intrinsics`: ``cv2.calibrateCamera`` with a choice of distortion model,
  per-view errors and bad-view rejection, the result as a photogram :class:`~photogram.camera.Camera`;
* :mod:`~photogram.calibration.stereo`: stereo calibration (R, T, E, F) and rectification;
* :mod:`~photogram.calibration.hand_eye`: the gripper-from-camera transform, every OpenCV method;
* :mod:`~photogram.calibration.output`, :mod:`~photogram.calibration.plots`: camera files and pictures;
* :mod:`~photogram.calibration.synthetic`: rendered board views with known truth.

The command line is ``photogram calibrate`` (:mod:`photogram.commands.calibrate`).
"""

from photogram.calibration.chessboard import Board, BoardDetection, detect_board, detect_boards
from photogram.calibration.hand_eye import HAND_EYE_METHODS, HandEyeResult, calibrate_hand_eye, read_robot_poses
from photogram.calibration.intrinsics import (
    DISTORTION_MODELS,
    CalibrationOptions,
    CalibrationResult,
    calibrate_camera,
)
from photogram.calibration.stereo import StereoOptions, StereoResult, calibrate_stereo

__all__ = [
    "DISTORTION_MODELS",
    "HAND_EYE_METHODS",
    "Board",
    "BoardDetection",
    "CalibrationOptions",
    "CalibrationResult",
    "HandEyeResult",
    "StereoOptions",
    "StereoResult",
    "calibrate_camera",
    "calibrate_hand_eye",
    "calibrate_stereo",
    "detect_board",
    "detect_boards",
    "read_robot_poses",
]
