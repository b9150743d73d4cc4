"""``photogram calibrate`` end to end on rendered images: a folder with board-less images, too few views,
the written files read back by ``read_camera_file``, and the hand-eye mode against known truth."""

from __future__ import annotations

import json
import shutil

import cv2
import numpy as np

from photogram.calibration.hand_eye import write_robot_poses
from photogram.calibration.output import write_colmap_camera
from photogram.calibration.synthetic import random_board_poses, render_board_view
from photogram.cli import main
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp
from photogram.io.camera_files import read_camera_file


def test_calibrate_skips_boardless_images_and_writes_readable_files(rendered_views, tmp_path, capsys) -> None:
    images = tmp_path / "images"
    shutil.copytree(rendered_views.folder, images)
    cv2.imwrite(str(images / "wall.png"), np.full((480, 640), 90, np.uint8))
    cv2.imwrite(str(images / "floor.jpg"), np.random.default_rng(0).integers(0, 255, (480, 640), dtype=np.uint8))
    out = tmp_path / "calib" / "camera.yaml"
    rc = main(["calibrate", str(images), "--pattern", "9x6", "--square", "0.025", "-o", str(out)])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert "warning: skipping wall.png: no complete chessboard" in captured.err
    assert "warning: skipping floor.jpg" in captured.err
    assert "12 of 14 images show the chessboard" in captured.out
    for suffix in (".yaml", ".txt", "_report.json", "_corners.png", "_distortion.png", "_view_errors.png"):
        assert (tmp_path / "calib" / f"camera{suffix}").is_file(), suffix
    report = json.loads((tmp_path / "calib" / "camera_report.json").read_text())
    assert set(report["skipped"]) == {"wall.png", "floor.jpg"} and report["rms_px"] < 0.2
    yaml_cam = read_camera_file(out, 640, 480)  # what `photogram reconstruct --camera` does
    txt_cam = read_camera_file(tmp_path / "calib" / "camera.txt", 640, 480)
    np.testing.assert_allclose(yaml_cam.params, txt_cam.params, rtol=1e-12)
    np.testing.assert_allclose(yaml_cam.params[:4], [520.0, 522.0, 330.0, 245.0], rtol=3e-3)


def test_calibrate_with_too_few_views_is_a_clear_error(rendered_views, tmp_path, capsys) -> None:
    images = tmp_path / "two"
    images.mkdir()
    for k in range(2):
        shutil.copy(rendered_views.folder / f"view{k:02d}.png", images)
    cv2.imwrite(str(images / "wall.png"), np.full((480, 640), 90, np.uint8))
    rc = main(["calibrate", str(images), "-o", str(tmp_path / "c.yaml"), "--no-plots"])
    err = capsys.readouterr().err
    assert rc == 1
    assert "calibration needs at least 3 views with a complete chessboard 9x6" in err and "found 2" in err
    assert "wall.png: no complete chessboard" in err
    assert not (tmp_path / "c.yaml").exists()
    assert main(["calibrate", str(tmp_path / "nowhere"), "-o", str(tmp_path / "c.yaml")]) == 1
    assert "no such image file or folder" in capsys.readouterr().err


def test_hand_eye_cli_recovers_the_mount(rendered_views, tmp_path, capsys) -> None:
    """Rendered views of a board fixed in the base frame, robot poses consistent with a known
    gripper-from-camera X: the CLI recovers X with every method (intrinsics calibrated from the same views
    and given as a file)."""
    rng = np.random.default_rng(5)
    camera, board = rendered_views.camera, rendered_views.board
    X = Rigid3(so3_exp(np.array([0.2, -0.1, 1.4])), np.array([0.03, 0.05, 0.12]))
    base_from_target = Rigid3(so3_exp(np.array([3.0, 0.1, 0.0])), np.array([0.6, -0.1, 0.0]))
    images = tmp_path / "arm"
    images.mkdir()
    robot = {}
    for k, cam_from_target in enumerate(random_board_poses(rng, board, camera, 10)):
        name = f"arm{k:02d}.png"
        cv2.imwrite(str(images / name), render_board_view(board, camera, cam_from_target, rng))
        robot[name] = base_from_target * cam_from_target.inverse() * X.inverse()  # base_from_gripper
    robot["extra.png"] = robot["arm00.png"]  # a pose without an image is reported, not fatal
    write_robot_poses(tmp_path / "robot.csv", robot)
    write_colmap_camera(tmp_path / "camera.txt", camera)
    for extra in ([], ["--camera", str(tmp_path / "camera.txt")]):
        out = tmp_path / f"hand_eye{len(extra)}.yaml"
        rc = main(["calibrate", "--hand-eye", str(images), "--poses", str(tmp_path / "robot.csv"), "--square", "0.025",
                   "-o", str(out), *extra])
        captured = capsys.readouterr()
        assert rc == 0, captured.err
        assert "extra.png" in captured.err and "<- best" in captured.out
        report = json.loads((tmp_path / f"hand_eye{len(extra)}_report.json").read_text())
        assert set(report["methods"]) == {"tsai", "park", "horaud", "andreff", "daniilidis"}
        for name, m in report["methods"].items():
            M = np.array(m["matrix"])
            assert relative_rotation_error_deg(M[:3, :3], X.rotation) < 0.3, name
            assert np.linalg.norm(M[:3, 3] - X.translation) < 3e-3, name
        fs = cv2.FileStorage(str(out), cv2.FILE_STORAGE_READ)
        assert fs.getNode("gripper_from_camera").mat().shape == (4, 4)
        fs.release()
    assert main(["calibrate", "--hand-eye", str(images), "-o", str(tmp_path / "x.yaml")]) == 1
    assert "--poses" in capsys.readouterr().err
