"""Hand–eye calibration: the pose of a camera mounted on a robot arm relative to the arm's gripper.

The robot reports, for every view i, the gripper pose ``base_from_gripper_i`` (OpenCV's
"gripper2base"); the camera sees a fixed board and gives ``cam_from_target_i`` (OpenCV's
"target2cam", from the detected corners and the camera intrinsics). The unknown
``X = gripper_from_camera`` (OpenCV's "cam2gripper") is constant, and so is the board in the base
frame::

    base_from_target = base_from_gripper_i · X · cam_from_target_i      for every i

Between two views this is the classic A X = X B with A = gripper_i_from_gripper_j (robot motion)
and B = cam_i_from_cam_j (camera motion). :func:`calibrate_hand_eye` solves it with each method
``cv2.calibrateHandEye`` offers:

========== ==================================================================================
tsai       R. Tsai, R. Lenz, IEEE Trans. Robotics and Automation 5(3), 1989
park       F. Park, B. Martin, IEEE Trans. Robotics and Automation 10(5), 1994
horaud     R. Horaud, F. Dornaika, Int. J. Robotics Research 14(3), 1995
andreff    N. Andreff, R. Horaud, B. Espiau, 3DIM 1999
daniilidis K. Daniilidis, Int. J. Robotics Research 18(3), 1999 (dual quaternions)
========== ==================================================================================

and compares their residuals (:func:`hand_eye_residuals`). The eye-to-hand set-up (camera fixed,
board held by the gripper) is the same problem with the robot poses inverted (``eye_to_hand=True``);
X is then ``base_from_camera``.

Lengths are in the unit of the robot translations, which must be the unit of the board square size.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import project_to_so3, relative_rotation_error_deg, rotmat_from_quat, so3_exp

__all__ = [
    "HAND_EYE_METHODS",
    "HandEyeResult",
    "calibrate_hand_eye",
    "hand_eye_residuals",
    "read_robot_poses",
    "write_robot_poses",
]

#: The methods of ``cv2.calibrateHandEye``, by name.
HAND_EYE_METHODS: dict[str, int] = {
    "tsai": cv2.CALIB_HAND_EYE_TSAI,
    "park": cv2.CALIB_HAND_EYE_PARK,
    "horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}


@dataclass
class HandEyeResult:
    """One method's hand–eye solution and its residuals.

    Attributes:
        method: the method name (:data:`HAND_EYE_METHODS`).
        gripper_from_camera: X (``base_from_camera`` for eye-to-hand), robot length unit.
        base_from_target: the board in the base frame (``gripper_from_target`` for eye-to-hand), the
            chordal mean of the per-view estimates.
        target_rotation_rms_deg, target_translation_rms: RMS over the views of the deviation of
            base_from_gripper_i · X · cam_from_target_i from ``base_from_target`` (degrees, length unit).
        axxb_rotation_rms_deg, axxb_translation_rms: RMS over all view pairs of the A X = X B residual
            (rotation angle of (A X)⁻¹ X B in degrees; norm of its translation, length unit).
    """

    method: str
    gripper_from_camera: Rigid3
    base_from_target: Rigid3
    target_rotation_rms_deg: float
    target_translation_rms: float
    axxb_rotation_rms_deg: float
    axxb_translation_rms: float


def _stack(poses: Sequence[Rigid3]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([p.rotation for p in poses]).reshape(-1, 3, 3),
            np.array([p.translation for p in poses]).reshape(-1, 3))


def hand_eye_residuals(base_from_gripper: Sequence[Rigid3], cam_from_target: Sequence[Rigid3],
                       gripper_from_camera: Rigid3) -> dict[str, float | Rigid3 | np.ndarray]:
    """Residuals of a hand–eye solution X (vectorised over views and view pairs).

    Args:
        base_from_gripper: V robot poses.
        cam_from_target: V board poses in the camera.
        gripper_from_camera: the solution X.
    Returns:
        dict with ``base_from_target`` (Rigid3, chordal mean), ``target_rotation_deg`` (V,),
        ``target_translation`` (V,), their RMS ``target_rotation_rms_deg``, ``target_translation_rms``,
        and the A X = X B RMS over the V(V-1)/2 pairs ``axxb_rotation_rms_deg``, ``axxb_translation_rms``.
    """
    Rg, tg = _stack(base_from_gripper)
    Rc, tc = _stack(cam_from_target)
    Rx, tx = gripper_from_camera.rotation, gripper_from_camera.translation
    # base_from_target_i = G_i X C_i
    R_bt = Rg @ Rx @ Rc
    t_bt = np.einsum("vij,vj->vi", Rg, tc @ Rx.T + tx) + tg
    R_mean = project_to_so3(R_bt.sum(axis=0))
    t_mean = t_bt.mean(axis=0)
    rot_dev = relative_rotation_error_deg(R_bt, np.broadcast_to(R_mean, R_bt.shape))
    trans_dev = np.linalg.norm(t_bt - t_mean, axis=1)
    # A X = X B over all pairs: A = G_i^-1 G_j, B = C_i C_j^-1
    i, j = np.triu_indices(len(Rg), k=1)
    RA = np.swapaxes(Rg[i], 1, 2) @ Rg[j]
    tA = np.einsum("vji,vj->vi", Rg[i], tg[j] - tg[i])
    RB = Rc[i] @ np.swapaxes(Rc[j], 1, 2)
    tB = tc[i] - np.einsum("vij,vj->vi", RB, tc[j])
    R_left, t_left = RA @ Rx, np.einsum("vij,j->vi", RA, tx) + tA  # A X
    R_right, t_right = Rx @ RB, np.einsum("ij,vj->vi", Rx, tB) + tx  # X B
    axxb_rot = relative_rotation_error_deg(R_left, R_right) if len(i) else np.zeros(0)
    axxb_trans = np.linalg.norm(t_left - t_right, axis=1) if len(i) else np.zeros(0)

    def rms(v: np.ndarray) -> float:
        return float(np.sqrt(np.mean(v**2))) if v.size else 0.0

    return {"base_from_target": Rigid3(R_mean, t_mean), "target_rotation_deg": rot_dev,
            "target_translation": trans_dev, "target_rotation_rms_deg": rms(rot_dev),
            "target_translation_rms": rms(trans_dev), "axxb_rotation_rms_deg": rms(axxb_rot),
            "axxb_translation_rms": rms(axxb_trans)}


def calibrate_hand_eye(base_from_gripper: Sequence[Rigid3], cam_from_target: Sequence[Rigid3],
                       methods: Sequence[str] | None = None, eye_to_hand: bool = False) -> dict[str, HandEyeResult]:
    """Solve A X = X B with each requested OpenCV method and compute its residuals.

    Args:
        base_from_gripper: V ≥ 3 robot poses (gripper frame to base frame).
        cam_from_target: the V board poses seen by the camera (board frame to camera frame).
        methods: names from :data:`HAND_EYE_METHODS` (default: all five).
        eye_to_hand: the camera is fixed and the board moves with the gripper; X is then
            ``base_from_camera``.
    Returns:
        {method: :class:`HandEyeResult`}, in the order asked; methods that fail (OpenCV error or a
        non-finite answer) are left out.
    Raises:
        ValueError: fewer than 3 views, different counts, an unknown method, every method failing, or
            motions without rotation (all robot rotations the same: X is then not determined).
    """
    methods = list(methods) if methods is not None else list(HAND_EYE_METHODS)
    unknown = [m for m in methods if m not in HAND_EYE_METHODS]
    if unknown:
        raise ValueError(f"unknown hand-eye method(s) {unknown}; use {', '.join(HAND_EYE_METHODS)}")
    if len(base_from_gripper) != len(cam_from_target):
        raise ValueError(f"hand-eye: {len(base_from_gripper)} robot poses but {len(cam_from_target)} board poses")
    if len(base_from_gripper) < 3:
        raise ValueError(f"hand-eye calibration needs at least 3 views (2 motions with different rotation axes), "
                         f"got {len(base_from_gripper)}")
    robot = [p.inverse() for p in base_from_gripper] if eye_to_hand else list(base_from_gripper)
    Rg, tg = _stack(robot)
    spread = relative_rotation_error_deg(Rg, np.broadcast_to(Rg[0], Rg.shape)).max()
    if spread < 1e-3:
        raise ValueError("hand-eye: the robot poses all have the same rotation; the rotation of X is not determined "
                         "(rotate the gripper between views about at least two different axes)")
    Rc, tc = _stack(cam_from_target)
    out: dict[str, HandEyeResult] = {}
    for name in methods:
        try:
            R, t = cv2.calibrateHandEye(list(Rg), list(tg.reshape(-1, 3, 1)), list(Rc), list(tc.reshape(-1, 3, 1)),
                                        method=HAND_EYE_METHODS[name])
        except cv2.error:
            continue
        if R is None or not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
            continue
        X = Rigid3(project_to_so3(R), np.asarray(t, dtype=np.float64).ravel())
        res = hand_eye_residuals(robot, cam_from_target, X)
        out[name] = HandEyeResult(name, X, res["base_from_target"], res["target_rotation_rms_deg"],
                                  res["target_translation_rms"], res["axxb_rotation_rms_deg"],
                                  res["axxb_translation_rms"])
    if not out:
        raise ValueError(f"hand-eye: every method failed ({', '.join(methods)})")
    return out


def best_method(results: dict[str, HandEyeResult]) -> str:
    """The method whose solution keeps the board most stable in the base frame (smallest
    ``target_translation_rms``, which rotation errors of X also inflate through the lever arm)."""
    return min(results, key=lambda m: (results[m].target_translation_rms, results[m].target_rotation_rms_deg))


# ------------------------------------------------------------------------------------------------ CSV

_ROTATION_FORMS = (("qw", "qx", "qy", "qz"), ("rx", "ry", "rz"),
                   ("r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"))


def read_robot_poses(path: str | os.PathLike) -> dict[str, Rigid3]:
    """Robot gripper poses ``base_from_gripper`` (gripper frame to base frame) from a CSV file.

    Format: a header row naming the columns, then one row per image; ``#`` lines are comments.
    Columns (case-insensitive, any order, extra columns ignored):

    * ``image``: the image file name the pose belongs to;
    * the rotation, one of: a unit quaternion ``qw, qx, qy, qz`` (normalised on reading), a rotation
      vector ``rx, ry, rz`` (axis × angle, radians), or the matrix ``r11 … r33`` (row-major);
    * the translation ``tx, ty, tz`` (the unit of the board square size, e.g. metres).

    Returns:
        {image name: base_from_gripper}, in file order.
    Raises:
        ValueError: naming the file and line: no header, missing columns, a non-number, a zero
            quaternion, a matrix that is not a rotation, a repeated image.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text (CSV) file") from None
    rows = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: empty pose file (expected a header row and one row per image)")
    header_line, header_text = rows[0]
    header = [h.strip().lower() for h in next(csv.reader([header_text]))]
    if "image" not in header:
        raise ValueError(f"{path}:{header_line}: the header must name an 'image' column, got {header}")
    form = next((f for f in _ROTATION_FORMS if all(c in header for c in f)), None)
    if form is None or not all(c in header for c in ("tx", "ty", "tz")):
        raise ValueError(f"{path}:{header_line}: the header needs tx, ty, tz and a rotation (qw, qx, qy, qz | "
                         f"rx, ry, rz | r11..r33), got {header}")
    col = {name: header.index(name) for name in (*form, "tx", "ty", "tz", "image")}
    poses: dict[str, Rigid3] = {}
    for line_no, line in rows[1:]:
        fields = [f.strip() for f in next(csv.reader([line]))]
        if len(fields) < len(header):
            raise ValueError(f"{path}:{line_no}: {len(fields)} fields, the header has {len(header)}")
        name = fields[col["image"]]
        try:
            rot = np.array([float(fields[col[c]]) for c in form])
            t = np.array([float(fields[col[c]]) for c in ("tx", "ty", "tz")])
        except ValueError:
            raise ValueError(f"{path}:{line_no}: pose of {name!r} has a field that is not a number") from None
        if not (np.all(np.isfinite(rot)) and np.all(np.isfinite(t))):
            raise ValueError(f"{path}:{line_no}: pose of {name!r} is not finite")
        if form[0] == "qw":
            norm = np.linalg.norm(rot)
            if norm < 1e-9:
                raise ValueError(f"{path}:{line_no}: quaternion of {name!r} is zero")
            R = rotmat_from_quat(rot / norm)
        elif form[0] == "rx":
            R = so3_exp(rot)
        else:
            R = rot.reshape(3, 3)
            if np.abs(R @ R.T - np.eye(3)).max() > 1e-5 or np.linalg.det(R) < 0:
                raise ValueError(f"{path}:{line_no}: the matrix of {name!r} is not a rotation")
            R = project_to_so3(R)
        if name in poses:
            raise ValueError(f"{path}:{line_no}: image {name!r} appears twice")
        poses[name] = Rigid3(R, t)
    if not poses:
        raise ValueError(f"{path}: a header but no pose rows")
    return poses


def write_robot_poses(path: str | os.PathLike, poses: dict[str, Rigid3]) -> Path:
    """Write ``{image: base_from_gripper}`` in the quaternion form read by :func:`read_robot_poses`."""
    from photogram.io.atomic import atomic_write_text

    lines = ["image,qw,qx,qy,qz,tx,ty,tz"]
    for name, pose in poses.items():
        q, t = pose.quat, pose.translation
        lines.append(",".join([name, *(repr(float(v)) for v in (*q, *t))]))
    path = Path(path)
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path
