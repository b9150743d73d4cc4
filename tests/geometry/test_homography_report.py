"""photogram.geometry.homography_report on a plane seen by two known cameras (noise-free matches)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.camera.pixels import homography_to_opencv
from photogram.geometry.homography import homography_from_plane
from photogram.geometry.homography_report import homography_report
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp

W, H = 640, 480


def _plane_pair(model: str = "PINHOLE", params=(500.0, 500.0, 320.0, 240.0)):
    """Camera 1 at the origin, camera 2 moved and turned; the plane z = 4 (nᵀX = d, n = (0, 0.2, 1))."""
    camera = Camera(model, W, H, list(params))
    pose = Rigid3(so3_exp(np.array([0.02, -0.15, 0.03])), np.array([0.6, -0.1, 0.05]))
    rng = np.random.default_rng(4)
    normal, distance = np.array([0.0, 0.2, 1.0]), 4.0
    uv = rng.uniform([-1.5, -1.0], [1.5, 1.0], (200, 2))
    z = distance / (normal[2] + normal[1] * uv[:, 1])
    X1 = np.column_stack([uv * z[:, None], z])  # on the plane, in front of camera 1
    X2 = pose.apply(X1)
    xa, xb = camera.img_from_cam(X1), camera.img_from_cam(X2)
    K = camera.calibration_matrix()
    return camera, pose, normal / np.linalg.norm(normal), homography_from_plane(pose, normal, distance, K, K), xa, xb


def test_figures_without_cameras() -> None:
    _, _, _, Hm, xa, xb = _plane_pair()
    report = homography_report(2.0 * Hm, xa, xb, (W, H), (W, H))
    assert list(report) == ["H", "H_opencv", "median_transfer_error_px", "condition_number"]
    np.testing.assert_allclose(report["H"], Hm / Hm[2, 2], rtol=1e-12)
    H_cv = homography_to_opencv(Hm)
    np.testing.assert_allclose(report["H_opencv"], H_cv / H_cv[2, 2], rtol=1e-12)
    assert report["median_transfer_error_px"] < 1e-8
    assert 1.0 <= report["condition_number"] < 10.0
    json.dumps(report)  # JSON-ready


def test_decompositions_recover_the_pose_and_the_plane() -> None:
    camera, pose, normal, Hm, xa, xb = _plane_pair()
    report = homography_report(Hm, xa, xb, (W, H), (W, H), camera)
    assert "H_undistorted" not in report and not report["pure_rotation"]
    assert len(report["decompositions"]) == 4 and 1 <= report["num_valid_decompositions"] <= 2
    [best] = [d for d in report["decompositions"] if d["best"]]
    assert best["valid"]
    assert relative_rotation_error_deg(np.array(best["rotation"]), pose.rotation) < 1e-6
    t = np.array(best["translation_over_d"])
    assert np.degrees(np.arccos(t @ pose.translation / np.linalg.norm(t) / np.linalg.norm(pose.translation))) < 1e-4
    assert abs(np.array(best["normal"]) @ normal) == pytest.approx(1.0, abs=1e-9)
    assert ("note" in report) == (report["num_valid_decompositions"] > 1)
    json.dumps(report)


def test_distortion_refits_the_undistorted_homography() -> None:
    camera, pose, _, _, xa, xb = _plane_pair("SIMPLE_RADIAL", (500.0, 320.0, 240.0, 0.05))
    H_distorted = np.eye(3)  # the figures of this H are not what is decomposed
    report = homography_report(H_distorted, xa, xb, (W, H), (W, H), camera)
    H_ideal = np.array(report["H_undistorted"])
    K = camera.calibration_matrix()
    ua = camera.cam_from_img(xa) @ K[:2, :2].T + K[:2, 2]
    ub = camera.cam_from_img(xb) @ K[:2, :2].T + K[:2, 2]
    pred = np.c_[ua, np.ones(len(ua))] @ H_ideal.T
    assert np.max(np.linalg.norm(pred[:, :2] / pred[:, 2:] - ub, axis=1)) < 1e-6
    [best] = [d for d in report["decompositions"] if d["best"]]
    assert relative_rotation_error_deg(np.array(best["rotation"]), pose.rotation) < 1e-5


def test_camera_of_another_size_is_an_error() -> None:
    camera, _, _, Hm, xa, xb = _plane_pair()
    with pytest.raises(ValueError, match="camera of B is 640x480 but the image is 800x600"):
        homography_report(Hm, xa, xb, (W, H), (800, 600), camera)
