"""Undistortion: the PINHOLE camera, the remap tables (against OpenCV), points, models and the command."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.calibration.output import write_colmap_camera
from photogram.camera import Camera
from photogram.cli import main
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import so3_exp
from photogram.io.camera_files import read_camera_file
from photogram.io.colmap_model import read_model, write_model
from photogram.io.workspace import Workspace
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.undistort import (
    UndistortOptions,
    undistort_image,
    undistort_points,
    undistorted_camera,
    undistortion_maps,
)

BARREL = Camera("OPENCV", 320, 240, [260.0, 262.0, 162.0, 118.0, -0.3, 0.1, 0.001, -0.002])


def _texture(width: int, height: int) -> np.ndarray:
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    return (127 + 60 * np.sin(x / 9.0) * np.cos(y / 7.0) + 0.2 * x).clip(0, 255).astype(np.uint8)


def test_pinhole_cameras_are_unchanged() -> None:
    cam = Camera("SIMPLE_PINHOLE", 64, 48, [50.0, 31.0, 25.0], camera_id=3)
    out = undistorted_camera(cam)
    assert out.model == "PINHOLE" and (out.width, out.height) == (64, 48) and out.camera_id == 3
    np.testing.assert_allclose(out.params, [50, 50, 31, 25])
    fisheye = Camera("OPENCV_FISHEYE", 64, 48, [30.0, 30.0, 32.0, 24.0, 0, 0, 0, 0])
    assert undistorted_camera(fisheye).width != 64  # equidistant, not pinhole, even with zero terms


def test_matches_cv2_undistort() -> None:
    image = _texture(320, 240)
    K, dist = BARREL.to_opencv()
    expected = cv2.undistort(image, K, dist, newCameraMatrix=K)
    same_k = Camera("PINHOLE", 320, 240, BARREL.params[:4])
    ours = undistort_image(image, BARREL, same_k)
    inner = (slice(20, 220), slice(20, 300))
    assert np.mean(np.abs(ours[inner].astype(float) - expected[inner].astype(float))) < 0.5


def test_alpha_boxes_and_points() -> None:
    inner, outer = undistorted_camera(BARREL, alpha=0.0), undistorted_camera(BARREL, alpha=1.0)
    assert inner.width < outer.width and inner.height < outer.height
    assert inner.focal_length_x == BARREL.focal_length_x
    # alpha 0: every undistorted pixel comes from inside the original image
    mx, my = undistortion_maps(BARREL, inner)
    assert mx.min() >= -0.5 and my.min() >= -0.5 and mx.max() <= 319.5 and my.max() <= 239.5
    # alpha 1: every original border pixel lands inside the undistorted image
    border = np.array([[0.5, y] for y in np.linspace(0.5, 239.5, 30)] + [[x, 0.5] for x in np.linspace(0.5, 319.5, 30)])
    q = undistort_points(border, BARREL, outer)
    assert q.min() >= -1.0 and q[:, 0].max() <= outer.width + 1 and q[:, 1].max() <= outer.height + 1
    # points and maps agree: the map at an undistorted point gives back the original pixel
    pts = np.array([[40.3, 50.7], [160.0, 120.0], [290.2, 210.9]])
    q = undistort_points(pts, BARREL, inner)
    back = BARREL.img_from_cam(inner.unproject(q))
    np.testing.assert_allclose(back, pts, atol=1e-6)
    capped = undistorted_camera(Camera("OPENCV_FISHEYE", 320, 240, [150.0, 150.0, 160.0, 120.0, 0.05, 0, 0, 0]),
                                alpha=1.0, max_scale=1.5)
    assert capped.width <= 480 and capped.height <= 360
    with pytest.raises(ValueError, match="alpha"):
        UndistortOptions(alpha=2.0)
    with pytest.raises(ValueError, match="the camera 320x240"):
        undistort_image(np.zeros((10, 10), np.uint8), BARREL)


def _workspace_with_model(tmp_path):
    """A workspace with a two-image OPENCV model whose keypoints are exact projections, and its images."""
    rng = np.random.default_rng(0)
    rec = Reconstruction()
    rec.add_camera(BARREL.copy(), 1)
    X = rng.uniform(-1, 1, size=(40, 3)) + np.array([0.0, 0.0, 6.0])
    poses = [Rigid3(), Rigid3(so3_exp(np.array([0.0, 0.05, 0.0])), np.array([-0.5, 0.0, 0.0]))]
    images_dir = tmp_path / "images"
    images_dir.mkdir()
    for k, pose in enumerate(poses, start=1):
        kps = BARREL.img_from_cam(pose.apply(X))
        rec.add_image(Image(k, f"{k}.png", 1, pose, kps))
        cv2.imwrite(str(images_dir / f"{k}.png"), _texture(320, 240))
    for p in range(len(X)):
        rec.add_point3d(X[p], np.array([1, 2]), np.array([p, p]))
    ws = Workspace(tmp_path / "ws")
    write_model(rec, ws.sparse_dir(0))
    ws.mark_done("features", "x", {"image_dir": str(images_dir)})
    ws.close()
    return ws.root, rec


def test_workspace_undistortion_keeps_the_model_consistent(tmp_path, capsys) -> None:
    root, _ = _workspace_with_model(tmp_path)
    out = tmp_path / "undistorted"
    assert main(["undistort", str(root), "-o", str(out)]) == 0
    assert "PINHOLE" in capsys.readouterr().out
    model = read_model(out / "sparse")
    cam = model.cameras[1]
    assert cam.model == "PINHOLE" and len(model.points3d) == 40
    assert model.reprojection_errors().max() < 1e-6  # keypoints undistorted with the same ray geometry
    for k in (1, 2):
        image = cv2.imread(str(out / "images" / f"{k}.png"), cv2.IMREAD_UNCHANGED)
        assert image.shape[:2] == (cam.height, cam.width)
    assert main(["undistort", str(root), "-o", str(out), "--camera", "x.txt"]) == 1
    assert "--camera is for image folders" in capsys.readouterr().err


def test_image_folder_undistortion(tmp_path, capsys) -> None:
    images = tmp_path / "imgs"
    images.mkdir()
    cv2.imwrite(str(images / "a.png"), _texture(320, 240))
    cv2.imwrite(str(images / "b.png"), cv2.resize(_texture(320, 240), (160, 120)))  # rescaled camera
    cv2.imwrite(str(images / "c.png"), _texture(300, 240))  # another aspect ratio: skipped
    write_colmap_camera(tmp_path / "camera.txt", BARREL)
    assert main(["undistort", str(images), "--camera", str(tmp_path / "camera.txt"), "-o", str(tmp_path / "out")]) == 0
    text = capsys.readouterr().out
    assert "skipped c.png" in text
    pinhole = read_camera_file(tmp_path / "out" / "cameras.txt")
    assert pinhole.model == "PINHOLE"
    np.testing.assert_allclose(pinhole.params, undistorted_camera(BARREL).params)
    assert cv2.imread(str(tmp_path / "out" / "images" / "a.png")).shape[:2] == (pinhole.height, pinhole.width)
    assert cv2.imread(str(tmp_path / "out" / "images" / "b.png")).shape[1] < pinhole.width
    assert main(["undistort", str(images), "-o", str(tmp_path / "out2")]) == 1
    assert "needs --camera" in capsys.readouterr().err
