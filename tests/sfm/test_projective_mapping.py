"""Uncalibrated reconstruction (photogram.sfm.projective) on seeded synthetic scenes with known truth."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geometry.autocalibration import AutoCalibrationError, AutoCalibrationOptions
from photogram.geometry.rigid import umeyama
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.reconstruction import Image
from photogram.scene.synthetic import random_views_scene
from photogram.sfm.incremental import MapperOptions
from photogram.sfm.projective import (
    CriticalMotionWarning,
    UncalibratedOptions,
    UncalibratedReconstructionError,
    choose_intrinsics_route,
    uncalibrated_mapping,
)

W, H = 1024, 768


def _inputs(scene, rng: np.random.Generator, shared: bool, outlier_ratio: float = 0.1):
    """Cameras (a wrong guessed focal length, as a database without EXIF holds), images with the
    visible points as keypoints, and the verified geometry of every pair (F only: no intrinsics)."""
    V = len(scene.cameras)
    cameras = {}
    images = {}
    keypoint_of = []
    for v in range(V):
        visible = np.flatnonzero(np.isfinite(scene.pixels[:, v, 0]))
        order = rng.permutation(len(visible))
        kp = np.full(len(scene.points3d), -1)
        kp[visible[order]] = np.arange(len(visible))
        keypoint_of.append(kp)
        camera_id = 1 if shared else v + 1
        cameras.setdefault(camera_id, Camera("SIMPLE_RADIAL", W, H, [1.2 * W, W / 2, H / 2, 0.0]))
        images[v + 1] = Image(v + 1, f"{v:03d}.png", camera_id, None, scene.pixels[visible[order], v])
    geometries, matches = {}, {}
    for a, b in itertools.combinations(range(V), 2):
        both = (keypoint_of[a] >= 0) & (keypoint_of[b] >= 0)
        m = np.column_stack([keypoint_of[a][both], keypoint_of[b][both]])
        bad = rng.random(len(m)) < outlier_ratio
        m[bad, 1] = rng.integers(0, len(images[b + 1].keypoints), int(bad.sum()))
        matches[(a + 1, b + 1)] = m
        geometries[(a + 1, b + 1)] = estimate_two_view_geometry(images[a + 1].keypoints, images[b + 1].keypoints, m,
                                                                None, None, TwoViewGeometryOptions(max_error=4.0))
    return cameras, images, geometries, matches


def _centre_rmse(rec, scene) -> float:
    ids = rec.registered_image_ids()
    centers = np.stack([rec.images[i].cam_from_world.projection_center() for i in ids])
    truth = np.stack([scene.cams_from_world[i - 1].projection_center() for i in ids])
    sim = umeyama(centers, truth)
    return float(np.sqrt(np.mean(np.sum((sim.apply(centers) - truth) ** 2, axis=1))))


def test_shared_camera_recovered_without_any_focal_length() -> None:
    rng = np.random.default_rng(0)
    K = np.array([[950.0, 0, W / 2 + 25], [0, 950.0, H / 2 - 20], [0, 0, 1]])
    scene = random_views_scene(rng, np.tile(K, (8, 1, 1)), 500, noise_px=0.5, width=W, height=H)
    cameras, images, geometries, matches = _inputs(scene, rng, shared=True)
    models, report = uncalibrated_mapping(cameras, images, geometries, matches=matches)
    rec = models[0]
    assert len(rec.registered_image_ids()) == 8 and report.route == "projective"
    camera = rec.cameras[1]
    assert abs(camera.focal_length - 950.0) / 950.0 < 0.01
    assert np.linalg.norm(camera.principal_point - K[:2, 2]) / 950.0 < 0.01
    assert _centre_rmse(rec, scene) < 0.01 * 6.0  # 1 % of the viewing distance
    assert rec.mean_reprojection_error() < 1.0
    assert report.projective["images"] == 8 and report.projective["rms_reprojection_error_px"] < 1.0
    assert set(report.intrinsics[1]) == {"upgrade", "final"}
    text = "\n".join(report.lines())
    assert "projective stage" in text and "camera 1" in text and report.warnings == []
    assert cameras[1].focal_length == 1.2 * W  # the input cameras are left alone


def test_varying_intrinsics_per_image() -> None:
    rng = np.random.default_rng(1)
    V = 10
    f = rng.uniform(800, 1400, V)
    K = np.stack([np.array([[fi, 0, W / 2 + rng.uniform(-30, 30)], [0, fi, H / 2 + rng.uniform(-30, 30)], [0, 0, 1]])
                  for fi in f])
    scene = random_views_scene(rng, K, 500, noise_px=0.5, width=W, height=H)
    cameras, images, geometries, matches = _inputs(scene, rng, shared=False)
    options = UncalibratedOptions(intrinsics="image", camera_model="SIMPLE_PINHOLE",
                                  metric=MapperOptions(refine_principal_point=True))
    models, report = uncalibrated_mapping(cameras, images, geometries, options, matches=matches)
    rec = models[0]
    assert len(rec.registered_image_ids()) == V
    for image_id in rec.registered_image_ids():
        camera = rec.cameras[rec.images[image_id].camera_id]
        truth = K[image_id - 1]
        assert camera.model == "SIMPLE_PINHOLE"
        assert abs(camera.focal_length - truth[0, 0]) / truth[0, 0] < 0.01
        assert np.linalg.norm(camera.principal_point - truth[:2, 2]) / truth[0, 0] < 0.01
    assert len(report.intrinsics) == V


def test_fewer_than_three_images_is_a_clear_error() -> None:
    rng = np.random.default_rng(2)
    K = np.array([[900.0, 0, W / 2], [0, 900.0, H / 2], [0, 0, 1]])
    scene = random_views_scene(rng, np.tile(K, (2, 1, 1)), 200, width=W, height=H)
    cameras, images, geometries, matches = _inputs(scene, rng, shared=True, outlier_ratio=0.0)
    with pytest.raises(AutoCalibrationError, match="at least 3 images"):
        uncalibrated_mapping(cameras, images, geometries, matches=matches)


def test_failed_upgrade_falls_back_and_says_so() -> None:
    rng = np.random.default_rng(3)
    K = np.array([[900.0, 0, W / 2], [0, 900.0, H / 2], [0, 0, 1]])
    scene = random_views_scene(rng, np.tile(K, (6, 1, 1)), 300, noise_px=0.5, width=W, height=H)
    cameras, images, geometries, matches = _inputs(scene, rng, shared=True)
    impossible = AutoCalibrationOptions(min_focal=20.0, max_focal=30.0)  # no plausible quadric
    models, report = uncalibrated_mapping(cameras, images, geometries, UncalibratedOptions(autocalibration=impossible),
                                          matches=matches)
    assert report.route == "fallback" and "plausible" in report.fallback_reason
    assert "fell back" in report.lines()[0]
    assert len(models[0].registered_image_ids()) == 6  # the EXIF/default-focal route still reconstructs
    with pytest.raises(UncalibratedReconstructionError, match="plausible"):
        uncalibrated_mapping(cameras, images, geometries, UncalibratedOptions(autocalibration=impossible,
                                                                              fallback=False), matches=matches)


def test_critical_motion_is_reported() -> None:
    rng = np.random.default_rng(4)
    V = 8
    K = np.stack([np.array([[fi, 0, W / 2], [0, fi, H / 2], [0, 0, 1]]) for fi in rng.uniform(800, 1200, V)])
    scene = random_views_scene(rng, K, 400, noise_px=0.3, width=W, height=H, motion="orbit")
    cameras, images, geometries, matches = _inputs(scene, rng, shared=False, outlier_ratio=0.0)
    with pytest.warns(CriticalMotionWarning, match="one point"):
        _, report = uncalibrated_mapping(cameras, images, geometries, UncalibratedOptions(intrinsics="image"),
                                         matches=matches)
    assert any("one point" in w for w in report.warnings)


@pytest.mark.parametrize(("intrinsics", "camera_file", "exif", "images", "route"), [
    ("auto", True, False, 10, "known"), ("auto", False, True, 10, "exif"), ("auto", False, False, 10, "unknown"),
    ("auto", False, False, 2, "exif"), ("unknown", False, True, 10, "unknown"), ("exif", False, False, 10, "exif")])
def test_route_choice(intrinsics, camera_file, exif, images, route) -> None:
    assert choose_intrinsics_route(intrinsics, camera_file, exif, images) == route


def test_route_choice_refuses_contradictions() -> None:
    with pytest.raises(ValueError, match="--camera"):
        choose_intrinsics_route("unknown", True, False, 10)
    with pytest.raises(ValueError, match="intrinsics"):
        choose_intrinsics_route("guess", False, False, 10)
