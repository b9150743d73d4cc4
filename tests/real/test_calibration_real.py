"""Calibration on OpenCV's chessboard stereo samples (../shared/data/opencv-chessboard-stereo): 13 left
and 13 right 640x480 views of a 9x6 board; the OpenCV reference calibrations are checked to 1 %."""

from __future__ import annotations

import logging
import shutil

import cv2
import numpy as np
import pytest

from photogram.calibration.chessboard import Board, detect_boards
from photogram.calibration.intrinsics import CalibrationOptions, calibrate_camera
from photogram.calibration.stereo import StereoOptions, calibrate_stereo
from photogram.camera.pixels import pixels_to_opencv
from photogram.datasets.strecha import shared_data_dir
from photogram.io.camera_files import read_camera_file

BOARD = Board.parse("9x6", 0.025)


@pytest.fixture(scope="module")
def data():
    folder = shared_data_dir() / "opencv-chessboard-stereo"
    if not folder.is_dir():
        pytest.skip(f"real dataset {folder} not found (set PHOTOGRAM_DATA)")
    return folder


@pytest.fixture(scope="module")
def detections(data):
    left, left_skipped = detect_boards([str(data / "left*.jpg")], BOARD)
    right, right_skipped = detect_boards([str(data / "right*.jpg")], BOARD)
    return left, right, left_skipped, right_skipped


def _reference(path, key_k, key_d):
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    K, D = fs.getNode(key_k).mat(), fs.getNode(key_d).mat()
    fs.release()
    return K, D


def _within(K_ours, K_ref, tol=0.01):
    ours = np.array([K_ours[0, 0], K_ours[1, 1], K_ours[0, 2], K_ours[1, 2]])
    ref = np.array([K_ref[0, 0], K_ref[1, 1], K_ref[0, 2], K_ref[1, 2]])
    return np.abs(ours - ref) / ref, ours, ref


def test_all_views_detected(detections) -> None:
    left, right, left_skipped, right_skipped = detections
    assert len(left) == 13 and len(right) == 13 and not left_skipped and not right_skipped


def test_single_camera_against_opencv_and_the_reference(data, detections) -> None:
    left = detections[0]
    result = calibrate_camera(left, BOARD, CalibrationOptions(fix_aspect_ratio=True))  # the reference's flags: 2
    obj = [BOARD.object_points().astype(np.float32)] * len(result.view_names)
    kept = {d.name: d for d in left}
    img = [pixels_to_opencv(kept[n].corners).astype(np.float32) for n in result.view_names]
    rms_cv, *_ = cv2.calibrateCamera(obj, img, (640, 480), None, None)
    print(f"\nleft: photogram RMS {result.rms:.4f} px, cv2.calibrateCamera {rms_cv:.4f} px, "
          f"{len(result.view_names)} views")
    assert abs(result.rms - rms_cv) <= 0.05
    assert result.rms < 0.3  # the reference has 0.39 px (a fixed 11-px sub-pixel window on left02: 1.18 px)
    K_ref, _ = _reference(data / "left_intrinsics.yml", "camera_matrix", "distortion_coefficients")
    rel, ours, ref = _within(result.K_opencv, K_ref)
    print(f"left fx fy cx cy: {np.round(ours, 3)} vs left_intrinsics.yml {np.round(ref, 3)}: "
          f"{np.round(100 * rel, 3)} %")
    assert np.all(rel < 0.01)


def test_stereo_against_the_reference_and_rectification(data, detections) -> None:
    left, right, left_skipped, right_skipped = detections
    # intrinsics.yml comes from OpenCV's stereo_calib sample, which refines both cameras jointly with one
    # focal length (CALIB_SAME_FOCAL_LENGTH | CALIB_USE_INTRINSIC_GUESS)
    options = StereoOptions(same_focal_length=True)
    st = calibrate_stereo(left, right, BOARD, options, left_skipped, right_skipped)
    assert len(st.pairs) == 13
    for key, cam in (("M1", st.camera1), ("M2", st.camera2)):
        K_ref, _ = _reference(data / "intrinsics.yml", key, "D" + key[1])
        rel, ours, ref = _within(cam.to_opencv()[0], K_ref)
        print(f"\n{key} fx fy cx cy: {np.round(ours, 3)} vs intrinsics.yml {np.round(ref, 3)}: "
              f"{np.round(100 * rel, 3)} %")
        assert np.all(rel < 0.01)
    median = float(np.median(st.vertical_disparity))
    print(f"stereo RMS {st.rms:.4f} px, baseline {st.baseline:.4f} m, vertical disparity median {median:.3f} px")
    assert median <= 0.5
    # the default (each camera its own focal length, 5 distortion terms) rectifies as well
    default = calibrate_stereo(left, right, BOARD)
    assert np.median(default.vertical_disparity) <= 0.5 and default.rms < 0.5
    assert 0.08 < default.baseline < 0.09  # 25 mm squares: a ~8 cm rig


def test_cli_on_the_samples(data, tmp_path, capsys) -> None:
    from photogram.cli import main

    rc = main(["calibrate", str(data / "left*.jpg"), "--pattern", "9x6", "--square", "0.025", "--fix-aspect-ratio",
               "-o", str(tmp_path / "left.yaml")])
    assert rc == 0, capsys.readouterr().err
    cam_yaml, cam_txt = read_camera_file(tmp_path / "left.yaml", 640, 480), read_camera_file(tmp_path / "left.txt")
    np.testing.assert_allclose(cam_yaml.params, cam_txt.params, rtol=1e-12)
    rc = main(["calibrate", "--stereo", str(data / "left*.jpg"), str(data / "right*.jpg"), "--square", "0.025",
               "-o", str(tmp_path / "stereo.yaml"), "--check-image", "left03.jpg"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    assert "vertical disparity of the rectified corners: median" in out.out
    rect = cv2.imread(str(tmp_path / "stereo_rectified_pair.png"))
    assert rect.shape == (480, 1280, 3)
    # the stereo file reads as camera 1; the per-camera files too
    np.testing.assert_allclose(read_camera_file(tmp_path / "stereo.yaml").params,
                               read_camera_file(tmp_path / "stereo_left.txt").params, rtol=1e-9)


def test_boardless_images_are_skipped(data, tmp_path, caplog) -> None:
    folder = tmp_path / "mixed"
    folder.mkdir()
    for k in ("01", "03", "05", "07", "09"):
        shutil.copy(data / f"left{k}.jpg", folder)
    unity = shared_data_dir() / "rbe549-unity-hall" / "1.png"
    scene = cv2.imread(str(unity)) if unity.is_file() else np.full((600, 800, 3), 100, np.uint8)
    cv2.imwrite(str(folder / "hall.jpg"), scene[:480, :640])
    cv2.imwrite(str(folder / "blank.jpg"), np.full((480, 640), 200, np.uint8))
    with caplog.at_level(logging.WARNING):
        detections, skipped = detect_boards(folder, BOARD)
    assert "no complete chessboard" in caplog.text
    assert set(skipped) == {"hall.jpg", "blank.jpg"} and len(detections) == 5
    result = calibrate_camera(detections, BOARD, CalibrationOptions(fix_aspect_ratio=True), skipped)
    assert result.rms < 0.3 and result.skipped == skipped
    with pytest.raises(ValueError, match="at least 6 views"):
        calibrate_camera(detections, BOARD, CalibrationOptions(min_views=6), skipped)
