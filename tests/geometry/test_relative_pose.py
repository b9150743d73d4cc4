"""Robust relative pose and fundamental matrix: synthetic truth, OpenCV as the oracle."""

from __future__ import annotations

import warnings

import cv2
import numpy as np
import pytest

from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.epipolar import essential_from_pose, sampson_distance
from photogram.geometry.relative_pose import (
    RelativePoseOptions,
    estimate_fundamental,
    estimate_relative_pose,
    fundamental_from_relative_pose,
    refine_relative_pose,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp
from photogram.robust.ransac import RansacOptions
from photogram.scene.synthetic import default_camera, random_two_view_scene


def _translation_error_deg(a: np.ndarray, b: np.ndarray) -> float:
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)))


def _opencv_relative_pose(scene, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """cv2.findEssentialMat(USAC_MAGSAC) + recoverPose on undistorted, OpenCV-convention pixels."""
    K, dist = scene.camera1.to_opencv()
    p1 = cv2.undistortPoints(pixels_to_opencv(scene.points1).reshape(-1, 1, 2), K, dist, P=K).reshape(-1, 2)
    p2 = cv2.undistortPoints(pixels_to_opencv(scene.points2).reshape(-1, 1, 2), K, dist, P=K).reshape(-1, 2)
    E, mask = cv2.findEssentialMat(p1, p2, K, cv2.USAC_MAGSAC, 0.9999, threshold)
    _, R, t, _ = cv2.recoverPose(E[:3], p1, p2, K, mask=mask)
    return R, t.ravel()


def _not_worse(ours: list[float], theirs: list[float]) -> bool:
    """Mean of ours ≤ mean of theirs + 2 standard errors of the paired difference."""
    diff = np.asarray(ours) - np.asarray(theirs)
    return bool(diff.mean() <= 2.0 * diff.std(ddof=1) / np.sqrt(diff.size))


@pytest.mark.parametrize("model", ["PINHOLE", "SIMPLE_RADIAL", "OPENCV"])
def test_noise_free_recovery(model: str) -> None:
    scene = random_two_view_scene(np.random.default_rng(1), 150, camera=default_camera(model))
    result = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2)
    assert result.success
    truth = scene.cam2_from_cam1
    assert relative_rotation_error_deg(result.cam2_from_cam1.rotation, truth.rotation) < 1e-8
    assert _translation_error_deg(result.cam2_from_cam1.translation, truth.translation) < 1e-7
    assert result.inlier_mask.all()


@pytest.mark.parametrize("outlier_ratio", [0.3, 0.6])
def test_noise_and_outliers_not_worse_than_opencv(outlier_ratio: float) -> None:
    """σ = 0.5 px with a 2 px threshold (4σ) for both, 48 seeded scenes. Both estimators are close to
    the Cramér–Rao bound here, so per-scene errors scatter by ±50 %: ours must not be worse than
    OpenCV's beyond two standard errors of the paired mean difference."""
    rot_ours, rot_cv, t_ours, t_cv = [], [], [], []
    options = RelativePoseOptions(ransac=RansacOptions(max_error=2.0, min_iterations=100))
    for seed in range(48):
        scene = random_two_view_scene(np.random.default_rng(100 + seed), 300, camera=default_camera("OPENCV"),
                                      noise_px=0.5, outlier_ratio=outlier_ratio)
        truth = scene.cam2_from_cam1
        result = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2, options,
                                        rng=np.random.default_rng(seed))
        R_cv, tcv = _opencv_relative_pose(scene, 2.0)
        rot_ours.append(relative_rotation_error_deg(result.cam2_from_cam1.rotation, truth.rotation))
        rot_cv.append(relative_rotation_error_deg(R_cv, truth.rotation))
        t_ours.append(_translation_error_deg(result.cam2_from_cam1.translation, truth.translation))
        t_cv.append(_translation_error_deg(tcv, truth.translation))
        # inliers found are the true inliers (up to noise at the threshold)
        agreement = np.mean(result.inlier_mask == scene.inlier_mask)
        assert agreement > 0.9
    print(f"\noutliers {outlier_ratio:.0%}: mean rotation error ours {np.mean(rot_ours):.4f} deg, "
          f"OpenCV {np.mean(rot_cv):.4f} deg; translation ours {np.mean(t_ours):.3f}, OpenCV {np.mean(t_cv):.3f}")
    assert _not_worse(rot_ours, rot_cv)
    assert _not_worse(t_ours, t_cv)


def test_refinement_reduces_error_from_perturbed_start() -> None:
    scene = random_two_view_scene(np.random.default_rng(5), 200, noise_px=0.5)
    truth = scene.cam2_from_cam1
    start = Rigid3(truth.rotation @ so3_exp(np.array([0.02, -0.01, 0.015])),
                   truth.translation / np.linalg.norm(truth.translation) + np.array([0.05, -0.05, 0.02]))
    x1 = scene.camera1.cam_from_img(scene.points1)
    x2 = scene.camera2.cam_from_img(scene.points2)
    refined = refine_relative_pose(start, x1, x2, error_scale=scene.camera1.focal_length)
    assert relative_rotation_error_deg(refined.rotation, truth.rotation) < 0.05
    assert relative_rotation_error_deg(refined.rotation, truth.rotation) < relative_rotation_error_deg(
        start.rotation, truth.rotation) / 10
    assert np.isclose(np.linalg.norm(refined.translation), 1.0)


def test_deterministic_for_a_seed() -> None:
    scene = random_two_view_scene(np.random.default_rng(8), 200, noise_px=0.5, outlier_ratio=0.5)
    a = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2,
                               rng=np.random.default_rng(3))
    b = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2,
                               rng=np.random.default_rng(3))
    assert np.array_equal(a.cam2_from_cam1.rotation, b.cam2_from_cam1.rotation)
    assert np.array_equal(a.inlier_mask, b.inlier_mask)


def test_bad_input() -> None:
    camera = default_camera()
    rng = np.random.default_rng(0)
    few = estimate_relative_pose(rng.uniform(0, 500, (4, 2)), rng.uniform(0, 500, (4, 2)), camera, camera)
    assert not few.success and "need at least 5" in few.message
    with pytest.raises(ValueError, match="same shape"):
        estimate_relative_pose(np.zeros((10, 2)), np.zeros((9, 2)), camera, camera)
    scene = random_two_view_scene(np.random.default_rng(2), 100, noise_px=0.3)
    p1 = scene.points1.copy()
    p1[:3] = np.nan
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = estimate_relative_pose(p1, scene.points2, scene.camera1, scene.camera2)
    assert any("NaN/inf" in str(w.message) for w in caught)
    assert result.success and not result.inlier_mask[:3].any()
    # pure noise: either no model or a model with few inliers, never a crash
    noise = estimate_relative_pose(rng.uniform(0, 1000, (50, 2)), rng.uniform(0, 700, (50, 2)), camera, camera,
                                   RelativePoseOptions(ransac=RansacOptions(max_error=0.5, max_iterations=500)))
    assert noise.num_inliers < 25


def test_fundamental_noise_free() -> None:
    scene = random_two_view_scene(np.random.default_rng(3), 200)
    result = estimate_fundamental(scene.points1, scene.points2)
    F_true = fundamental_from_relative_pose(scene.cam2_from_cam1, scene.camera1, scene.camera2)
    F = result.fundamental_matrix
    assert min(np.abs(F - F_true).max(), np.abs(F + F_true).max()) < 1e-7


@pytest.mark.parametrize("outlier_ratio", [0.3, 0.6])
def test_fundamental_noise_and_outliers_not_worse_than_opencv(outlier_ratio: float) -> None:
    """σ = 0.5 px, threshold 2 px (4σ) for both, 48 seeds, paired comparison of the Sampson error of
    the estimated F on the noise-free correspondences."""
    ours, theirs = [], []
    T = np.array([[1.0, 0, -0.5], [0, 1.0, -0.5], [0, 0, 1.0]])
    for seed in range(48):
        rng = np.random.default_rng(200 + seed)
        noisy = random_two_view_scene(rng, 300, noise_px=0.5, outlier_ratio=outlier_ratio)
        clean = random_two_view_scene(np.random.default_rng(200 + seed), 300)
        F = estimate_fundamental(noisy.points1, noisy.points2, RansacOptions(max_error=2.0, min_iterations=100),
                                 rng=np.random.default_rng(seed)).fundamental_matrix
        F_cv, _ = cv2.findFundamentalMat(pixels_to_opencv(noisy.points1), pixels_to_opencv(noisy.points2),
                                         cv2.USAC_MAGSAC, 2.0, 0.9999)
        F_cv = T.T @ F_cv @ T
        ours.append(np.median(sampson_distance(F, clean.points1, clean.points2)))
        theirs.append(np.median(sampson_distance(F_cv, clean.points1, clean.points2)))
    print(f"\nF, {outlier_ratio:.0%} outliers: median Sampson error on clean points: ours {np.mean(ours):.4f} px, "
          f"OpenCV {np.mean(theirs):.4f} px")
    assert _not_worse(ours, theirs)


def test_fundamental_bad_input() -> None:
    rng = np.random.default_rng(1)
    result = estimate_fundamental(rng.uniform(0, 100, (6, 2)), rng.uniform(0, 100, (6, 2)))
    assert not result.success and "need at least 8" in result.message


@pytest.mark.parametrize("kind", ["planar", "pure_rotation"])
def test_fundamental_degenerate_configuration_is_reported(kind: str) -> None:
    scene = random_two_view_scene(np.random.default_rng(9), 200, noise_px=0.3, outlier_ratio=0.2,
                                  planar=kind == "planar", pure_rotation=kind == "pure_rotation")
    result = estimate_fundamental(scene.points1, scene.points2)
    assert result.fundamental_matrix is None
    assert "degenerate" in result.message and "homography" in result.message
    # the homography's inliers are the true inliers
    assert np.mean(scene.inlier_mask[result.inlier_mask]) > 0.97
    # a general scene is not flagged
    general = random_two_view_scene(np.random.default_rng(9), 200, noise_px=0.3, outlier_ratio=0.2)
    assert estimate_fundamental(general.points1, general.points2).success


def test_essential_on_a_planar_scene() -> None:
    """The 5-point solver is not degenerate for a plane: the pose is recovered."""
    scene = random_two_view_scene(np.random.default_rng(10), 200, noise_px=0.3, outlier_ratio=0.3, planar=True)
    result = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2)
    assert relative_rotation_error_deg(result.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation) < 0.2
    assert _translation_error_deg(result.cam2_from_cam1.translation, scene.cam2_from_cam1.translation) < 2.0


def test_essential_matrix_of_result_is_consistent() -> None:
    scene = random_two_view_scene(np.random.default_rng(6), 100, noise_px=0.2)
    result = estimate_relative_pose(scene.points1, scene.points2, scene.camera1, scene.camera2)
    assert np.allclose(result.essential_matrix, essential_from_pose(result.cam2_from_cam1))


def _without_search(estimator):
    """The same estimator with the compiled search hidden: the engine then fits and scores per sample."""
    class Plain(type(estimator)):
        search = None

    plain = object.__new__(Plain)
    plain.__dict__.update(estimator.__dict__)
    return plain


@pytest.mark.parametrize("kind", ["essential", "fundamental", "homography"])
def test_compiled_search_gives_the_per_sample_result(kind: str) -> None:
    """The numba hypothesise-and-verify loop (``search``) visits the same samples and models in the same
    order as one ``fit`` + ``score`` per sample: the same model, inliers and iteration count."""
    from photogram.geometry.homography import HomographyEstimator
    from photogram.geometry.relative_pose import EssentialEstimator, FundamentalEstimator
    from photogram.robust.ransac import ransac

    scene = random_two_view_scene(np.random.default_rng(7), 150, noise_px=0.5, outlier_ratio=0.5,
                                  planar=kind == "homography")
    if kind == "essential":
        x1, x2 = scene.camera1.cam_from_img(scene.points1), scene.camera2.cam_from_img(scene.points2)
        estimator = EssentialEstimator(x1, x2, scene.camera1.focal_length, 2.0)
    elif kind == "fundamental":
        estimator = FundamentalEstimator(scene.points1, scene.points2, 2.0)
    else:
        estimator = HomographyEstimator(scene.points1, scene.points2)
    options = RansacOptions(max_error=2.0, min_iterations=100)
    fast = ransac(estimator, options, np.random.default_rng(3))
    slow = ransac(_without_search(estimator), options, np.random.default_rng(3))
    assert fast.success and slow.success
    assert fast.num_iterations == slow.num_iterations
    assert np.array_equal(fast.inlier_mask, slow.inlier_mask)
    assert fast.score == pytest.approx(slow.score, rel=1e-9)
