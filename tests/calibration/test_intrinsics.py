"""Intrinsic calibration on rendered views with a known camera: accuracy, distortion models, bad-view
rejection, too few views, the written camera files and the pictures."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from photogram.calibration.intrinsics import (
    DISTORTION_MODELS,
    CalibrationOptions,
    board_reprojection_errors,
    calibrate_camera,
    calibrate_from_points,
    distortion_model,
)
from photogram.calibration.output import camera_file_paths, write_colmap_camera, write_opencv_yaml
from photogram.calibration.plots import (
    distortion_displacement,
    draw_corners_mosaic,
    draw_distortion_field,
    draw_view_errors,
)
from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.io.camera_files import read_camera_file


def test_recovers_the_true_camera(rendered_views) -> None:
    result = calibrate_camera(rendered_views.detections, rendered_views.board)
    truth, cam = rendered_views.camera, result.camera
    assert cam.model == "FULL_OPENCV" and result.model == "k1-k2-p1-p2-k3"
    assert result.rms < 0.2 and not result.rejected
    np.testing.assert_allclose([cam.focal_length_x, cam.focal_length_y], [520.0, 522.0], rtol=3e-3)
    np.testing.assert_allclose(cam.principal_point, truth.principal_point, atol=1.0)
    # the lens: displacements over the image agree with the true ones to a small fraction of their size
    grid = np.stack(np.meshgrid(np.linspace(20, 620, 16), np.linspace(20, 460, 12)), -1).reshape(-1, 2)
    d_true, d_est = distortion_displacement(truth, grid), distortion_displacement(cam, grid)
    assert np.abs(d_true).max() > 10  # a real lens distortion is being tested
    assert np.max(np.linalg.norm(d_est - d_true, axis=1)) < 0.5
    # board poses
    for pose, true_pose in zip(result.cam_from_board, rendered_views.poses, strict=True):
        assert relative_rotation_error_deg(pose.rotation, true_pose.rotation) < 0.2
        assert np.linalg.norm(pose.translation - true_pose.translation) < 2e-3 * np.linalg.norm(true_pose.translation)


def test_photogram_projection_reproduces_opencv_errors(rendered_views) -> None:
    """The Camera built from OpenCV's result (±0.5 shift, model mapping) reprojects the corners with the
    per-view and overall RMS OpenCV reports: an independent check of the conversion."""
    result = calibrate_camera(rendered_views.detections, rendered_views.board)
    errors = [board_reprojection_errors(result.camera, pose, rendered_views.board, det.corners)
              for pose, det in zip(result.cam_from_board, rendered_views.detections, strict=True)]
    per_view = [np.sqrt(np.mean(e**2)) for e in errors]
    np.testing.assert_allclose(per_view, result.per_view_errors, rtol=1e-4)
    assert np.sqrt(np.mean(np.concatenate(errors) ** 2)) == pytest.approx(result.rms, rel=1e-4)


def test_same_rms_as_cv2_calibrate_camera(rendered_views) -> None:
    dets = rendered_views.detections
    obj = [rendered_views.board.object_points().astype(np.float32)] * len(dets)
    img = [pixels_to_opencv(d.corners).astype(np.float32) for d in dets]
    rms_cv, *_ = cv2.calibrateCamera(obj, img, (640, 480), None, None)
    result = calibrate_camera(dets, rendered_views.board, CalibrationOptions(reject_bad_views=False))
    assert abs(result.rms - rms_cv) < 0.05


@pytest.mark.parametrize("name, camera_model, free", [
    ("none", "PINHOLE", 0), ("k1-k2", "OPENCV", 2), ("k1-k2-p1-p2", "OPENCV", 4),
    ("k1-k2-p1-p2-k3", "FULL_OPENCV", 5), ("rational", "FULL_OPENCV", 8)])
def test_distortion_models(rendered_views, name: str, camera_model: str, free: int) -> None:
    result = calibrate_camera(rendered_views.detections, rendered_views.board,
                              CalibrationOptions(model=name, reject_bad_views=False))
    cam = result.camera
    assert cam.model == camera_model and result.dist_opencv.size == DISTORTION_MODELS[name].num_coeffs
    assert np.count_nonzero(cam.extra_params) == free
    if name == "none":
        assert result.rms > 1.0  # a pinhole cannot explain the barrel distortion of the views
    else:
        assert result.rms < 0.25


def test_fixed_aspect_ratio_and_principal_point(rendered_views) -> None:
    r = calibrate_camera(rendered_views.detections, rendered_views.board,
                         CalibrationOptions(fix_aspect_ratio=True, fix_principal_point=True))
    assert r.camera.focal_length_x == r.camera.focal_length_y
    np.testing.assert_allclose(r.camera.principal_point, [320.0, 240.0], atol=1e-9)  # the image centre


def test_bad_view_is_rejected(rendered_views) -> None:
    dets = [dataclasses.replace(d) for d in rendered_views.detections]
    rng = np.random.default_rng(3)
    dets[4] = dataclasses.replace(dets[4], corners=dets[4].corners + rng.normal(scale=3.0, size=(54, 2)))
    result = calibrate_camera(dets, rendered_views.board)
    assert list(result.rejected) == [dets[4].name] and result.rejected[dets[4].name] > 2.0
    assert dets[4].name not in result.view_names and len(result.view_names) == 11 and result.rms < 0.2
    kept = calibrate_camera(dets, rendered_views.board, CalibrationOptions(reject_bad_views=False))
    assert kept.rms > 3 * result.rms


def test_too_few_views_is_a_clear_error(rendered_views) -> None:
    with pytest.raises(ValueError, match=r"at least 3 views.*found 2.*1 image\(s\) skipped:\n  wall.png: no board"):
        calibrate_camera(rendered_views.detections[:2], rendered_views.board, skipped={"wall.png": "no board"})
    with pytest.raises(ValueError, match="at least 5 views"):
        calibrate_from_points([np.zeros((4, 3))] * 4, [np.zeros((4, 2))] * 4, (640, 480),
                              options=CalibrationOptions(min_views=5))


def test_bad_point_sets_are_rejected() -> None:
    with pytest.raises(ValueError, match="view v0: need"):
        calibrate_from_points([np.zeros((5, 2))] * 3, [np.zeros((5, 2))] * 3, (64, 48), names=["v0", "v1", "v2"])
    with pytest.raises(ValueError, match="unknown distortion model"):
        CalibrationOptions(model="k1-k9")
    assert distortion_model("OpenCV").name == "k1-k2-p1-p2-k3"


@pytest.mark.parametrize("model", ["none", "k1-k2", "k1-k2-p1-p2-k3", "rational"])
def test_written_files_read_back_to_the_same_camera(rendered_views, tmp_path, model) -> None:
    result = calibrate_camera(rendered_views.detections, rendered_views.board, CalibrationOptions(model=model))
    yaml_path, txt_path = camera_file_paths(tmp_path / "camera.yaml")
    n = max(DISTORTION_MODELS[model].num_coeffs, 5)
    write_opencv_yaml(yaml_path, result.camera, {"avg_reprojection_error": result.rms}, dist_length=n)
    write_colmap_camera(txt_path, result.camera)
    grid = np.stack(np.meshgrid(np.linspace(1, 639, 9), np.linspace(1, 479, 7)), -1).reshape(-1, 2)
    rays = result.camera.unproject(grid)
    for path in (yaml_path, txt_path):
        cam = read_camera_file(path)
        assert (cam.width, cam.height) == (640, 480)
        np.testing.assert_allclose(cam.img_from_cam(rays), grid, atol=1e-9)
    # a reader for another image size rescales the calibration
    assert read_camera_file(yaml_path, 320, 240).focal_length_x == pytest.approx(result.camera.focal_length_x / 2)
    # the YAML is what OpenCV itself reads
    fs = cv2.FileStorage(str(yaml_path), cv2.FILE_STORAGE_READ)
    np.testing.assert_allclose(fs.getNode("camera_matrix").mat(), result.K_opencv)
    assert fs.getNode("distortion_coefficients").mat().size == n
    fs.release()


def test_camera_file_paths(tmp_path) -> None:
    assert camera_file_paths(tmp_path / "c.yml") == (tmp_path / "c.yml", tmp_path / "c.txt")
    assert camera_file_paths(tmp_path / "c.txt") == (tmp_path / "c.yaml", tmp_path / "c.txt")
    assert camera_file_paths(tmp_path / "c") == (tmp_path / "c.yaml", tmp_path / "c.txt")


def test_pictures(rendered_views, tmp_path) -> None:
    result = calibrate_camera(rendered_views.detections, rendered_views.board)
    for path in (draw_corners_mosaic(rendered_views.detections, rendered_views.board, result, tmp_path / "c.png"),
                 draw_distortion_field(result.camera, tmp_path / "d.png"),
                 draw_view_errors(result, tmp_path / "e.png")):
        image = cv2.imread(str(path))
        assert image is not None and image.size > 0
    pinhole = Camera("PINHOLE", 64, 48, [50.0, 50.0, 32.0, 24.0])
    np.testing.assert_allclose(distortion_displacement(pinhole, np.array([[3.0, 4.0], [60.0, 40.0]])), 0.0,
                               atol=1e-12)
    draw_distortion_field(pinhole, tmp_path / "none.png")
