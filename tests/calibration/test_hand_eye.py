"""Hand–eye calibration on synthetic robot and camera poses with known truth, with and without noise."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.calibration.hand_eye import (
    HAND_EYE_METHODS,
    best_method,
    calibrate_hand_eye,
    hand_eye_residuals,
    read_robot_poses,
    write_robot_poses,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp

GRIPPER_FROM_CAMERA = Rigid3(so3_exp(np.array([0.3, -1.2, 0.4])), np.array([0.04, -0.03, 0.11]))
BASE_FROM_TARGET = Rigid3(so3_exp(np.array([0.1, 0.2, -0.3])), np.array([0.7, 0.05, -0.1]))


def _scene(rng: np.random.Generator, views: int = 15, rot_noise_deg: float = 0.0, trans_noise: float = 0.0,
           robot_noise: float = 0.0) -> tuple[list[Rigid3], list[Rigid3]]:
    """Robot poses base_from_gripper_i and the board poses the camera sees, cam_from_target_i =
    (base_from_gripper_i X)⁻¹ base_from_target, with Gaussian noise on the camera (and robot) poses."""
    grippers, boards = [], []
    for _ in range(views):
        g = Rigid3(so3_exp(rng.normal(scale=0.4, size=3)), np.array([0.4, 0.0, 0.5]) + rng.normal(scale=0.1, size=3))
        c = (g * GRIPPER_FROM_CAMERA).inverse() * BASE_FROM_TARGET
        c = Rigid3(so3_exp(rng.normal(scale=np.radians(rot_noise_deg), size=3)) @ c.rotation,
                   c.translation + rng.normal(scale=trans_noise, size=3))
        if robot_noise:
            g = Rigid3(so3_exp(rng.normal(scale=np.radians(robot_noise), size=3)) @ g.rotation, g.translation)
        grippers.append(g)
        boards.append(c)
    return grippers, boards


def _errors(X: Rigid3) -> tuple[float, float]:
    return (float(relative_rotation_error_deg(X.rotation, GRIPPER_FROM_CAMERA.rotation)),
            float(np.linalg.norm(X.translation - GRIPPER_FROM_CAMERA.translation)))


def test_every_method_is_exact_without_noise() -> None:
    grippers, boards = _scene(np.random.default_rng(0))
    results = calibrate_hand_eye(grippers, boards)
    assert list(results) == list(HAND_EYE_METHODS)
    for name, r in results.items():
        rot, trans = _errors(r.gripper_from_camera)
        assert rot < 1e-6 and trans < 1e-8, name
        assert r.target_translation_rms < 1e-8 and r.axxb_rotation_rms_deg < 1e-6
        assert relative_rotation_error_deg(r.base_from_target.rotation, BASE_FROM_TARGET.rotation) < 1e-6


def test_methods_compared_under_noise() -> None:
    """0.1° and 1 mm of noise on the camera's board poses (a typical chessboard PnP), 0.02° on the robot:
    every method recovers X to a fraction of a degree and a few millimetres, and the residuals tell the
    solutions apart from a wrong one."""
    grippers, boards = _scene(np.random.default_rng(1), views=20, rot_noise_deg=0.1, trans_noise=1e-3,
                              robot_noise=0.02)
    results = calibrate_hand_eye(grippers, boards)
    assert set(results) == set(HAND_EYE_METHODS)
    for name, r in results.items():
        rot, trans = _errors(r.gripper_from_camera)
        assert rot < 0.25 and trans < 4e-3, (name, rot, trans)
        assert 0.05 < r.target_rotation_rms_deg < 0.5 and 2e-4 < r.target_translation_rms < 5e-3, name
    best = best_method(results)
    assert results[best].target_translation_rms == min(r.target_translation_rms for r in results.values())
    wrong = Rigid3(GRIPPER_FROM_CAMERA.rotation, GRIPPER_FROM_CAMERA.translation + np.array([0.02, 0, 0]))
    wrong_rms = hand_eye_residuals(grippers, boards, wrong)["target_translation_rms"]
    assert wrong_rms > 3 * results[best].target_translation_rms


def test_eye_to_hand() -> None:
    """Camera fixed in the base frame, board on the gripper: the same solver on inverted robot poses."""
    rng = np.random.default_rng(2)
    base_from_camera = Rigid3(so3_exp(np.array([2.0, 0.1, 0.2])), np.array([1.0, 0.2, 0.8]))
    gripper_from_target = Rigid3(so3_exp(np.array([0.0, 0.3, 0.0])), np.array([0.0, 0.0, 0.05]))
    grippers = [Rigid3(so3_exp(rng.normal(scale=0.4, size=3)), rng.normal(scale=0.2, size=3)) for _ in range(12)]
    boards = [base_from_camera.inverse() * g * gripper_from_target for g in grippers]
    results = calibrate_hand_eye(grippers, boards, ["tsai", "park"], eye_to_hand=True)
    for r in results.values():
        assert relative_rotation_error_deg(r.gripper_from_camera.rotation, base_from_camera.rotation) < 1e-6
        np.testing.assert_allclose(r.gripper_from_camera.translation, base_from_camera.translation, atol=1e-8)


def test_bad_input() -> None:
    grippers, boards = _scene(np.random.default_rng(3), views=5)
    with pytest.raises(ValueError, match="at least 3 views"):
        calibrate_hand_eye(grippers[:2], boards[:2])
    with pytest.raises(ValueError, match="4 board poses"):
        calibrate_hand_eye(grippers, boards[:4])
    with pytest.raises(ValueError, match="unknown hand-eye method"):
        calibrate_hand_eye(grippers, boards, ["zhang"])
    same = [Rigid3(grippers[0].rotation, g.translation) for g in grippers]
    with pytest.raises(ValueError, match="same rotation"):
        calibrate_hand_eye(same, boards)


def test_robot_pose_csv_round_trip_and_forms(tmp_path) -> None:
    grippers, _ = _scene(np.random.default_rng(4), views=4)
    poses = {f"img{k}.png": g for k, g in enumerate(grippers)}
    back = read_robot_poses(write_robot_poses(tmp_path / "robot.csv", poses))
    assert list(back) == list(poses)
    for name, pose in poses.items():
        np.testing.assert_allclose(back[name].matrix(), pose.matrix(), atol=1e-12)
    # rotation vector and matrix forms, comments, other columns, any column order
    g = grippers[0]
    from photogram.geometry.rotation import so3_log

    rv = so3_log(g.rotation)
    (tmp_path / "rv.csv").write_text("# robot log\ntx,ty,tz,stamp,rx,ry,rz,image\n"
                                     + ",".join(repr(float(v)) for v in [*g.translation, 17.0, *rv]) + ",a.png\n")
    np.testing.assert_allclose(read_robot_poses(tmp_path / "rv.csv")["a.png"].matrix(), g.matrix(), atol=1e-12)
    values = ",".join(repr(float(v)) for v in [*g.rotation.ravel(), *g.translation])
    (tmp_path / "m.csv").write_text("image,r11,r12,r13,r21,r22,r23,r31,r32,r33,tx,ty,tz\nb.png," + values + "\n")
    np.testing.assert_allclose(read_robot_poses(tmp_path / "m.csv")["b.png"].matrix(), g.matrix(), atol=1e-12)


@pytest.mark.parametrize("text, message", [
    ("", "empty pose file"),
    ("name,qw,qx,qy,qz,tx,ty,tz\n", r":1: the header must name an 'image' column"),
    ("image,qw,qx,qy,tx,ty,tz\n", r":1: the header needs tx, ty, tz and a rotation"),
    ("image,qw,qx,qy,qz,tx,ty,tz\na.png,1,0,0,0,0,0,x\n", r":2: pose of 'a.png' has a field that is not a number"),
    ("image,qw,qx,qy,qz,tx,ty,tz\na.png,0,0,0,0,0,0,0\n", r":2: quaternion of 'a.png' is zero"),
    ("image,qw,qx,qy,qz,tx,ty,tz\na.png,1,0,0,0,0,0\n", r":2: 7 fields, the header has 8"),
    ("image,qw,qx,qy,qz,tx,ty,tz\na.png,1,0,0,0,0,0,0\n\na.png,1,0,0,0,1,0,0\n", r":4: image 'a.png' appears twice"),
    ("image,r11,r12,r13,r21,r22,r23,r31,r32,r33,tx,ty,tz\na.png,1,0,0,0,1,0,0,0,2,0,0,0\n", ":2: .*not a rotation"),
])
def test_robot_pose_csv_errors_name_file_and_line(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "robot.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        read_robot_poses(path)
    assert str(path) in str(err.value)
