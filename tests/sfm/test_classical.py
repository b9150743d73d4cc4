"""The classical pipeline on a synthetic scene with known truth, noise and outlier matches."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geometry.epipolar import sampson_distance
from photogram.geometry.relative_pose import fundamental_from_relative_pose
from photogram.geometry.rigid import umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.scene.reconstruction import Image
from photogram.scene.synthetic import default_camera, random_multi_view_scene
from photogram.sfm.classical import (
    STAGES,
    ClassicalOptions,
    EightPointFundamentalEstimator,
    LinearPnPEstimator,
    classical_reconstruction,
)


def _given_matches(scene, rng, outlier_ratio: float):
    """Keypoints = the observations of each view; matches = every shared point of every pair, plus
    random wrong matches."""
    images, index = {}, {}
    for v in range(len(scene.cams_from_world)):
        sel = np.flatnonzero(scene.image_index == v)
        images[v + 1] = Image(v + 1, f"{v + 1}.png", 1, None, scene.observations[sel])
        index[v] = dict(zip(scene.point_index[sel].tolist(), range(len(sel)), strict=True))
    matches = {}
    views = len(scene.cams_from_world)
    for a in range(views):
        for b in range(a + 1, views):
            common = sorted(set(index[a]) & set(index[b]))
            m = np.array([[index[a][p], index[b][p]] for p in common], dtype=np.int64).reshape(-1, 2)
            k = int(outlier_ratio * len(m))
            wrong = np.column_stack([rng.integers(0, len(index[a]), k), rng.integers(0, len(index[b]), k)])
            matches[(a + 1, b + 1)] = np.vstack([m, wrong])
    return images, matches


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(4)
    camera = default_camera("PINHOLE", 1024, 768, 900.0)
    return random_multi_view_scene(rng, num_views=5, num_points=400, camera=camera, noise_px=0.5), camera


def test_classical_pipeline_recovers_the_scene(scene) -> None:
    scene, camera = scene
    images, matches = _given_matches(scene, np.random.default_rng(5), 0.25)
    rec, report = classical_reconstruction({1: camera.copy()}, images, matches, ClassicalOptions(f_max_error=1.5))
    assert rec.registered_image_ids() == [1, 2, 3, 4, 5] and not report.unregistered
    # poses: up to a similarity (the pipeline fixes the first camera and the scale)
    ids = rec.registered_image_ids()
    est_centres = np.array([rec.images[i].cam_from_world.projection_center() for i in ids])
    true_centres = np.array([scene.cams_from_world[i - 1].projection_center() for i in ids])
    sim = umeyama(est_centres, true_centres)
    spread = np.ptp(true_centres, axis=0).max()
    assert np.linalg.norm(sim.apply(est_centres) - true_centres, axis=1).max() < 0.02 * spread
    for i in ids:
        R_est = rec.images[i].cam_from_world.rotation @ sim.rotation.T
        assert relative_rotation_error_deg(R_est, scene.cams_from_world[i - 1].rotation) < 0.3
    # the per-step table: every image has its steps, errors fall from linear to nonlinear, BA near the noise
    assert report.registration_order[:2] == list(report.initial_pair)
    for i in report.registration_order[:2]:
        assert {"linear_triangulation", "nonlinear_triangulation", "bundle_adjustment"} <= set(report.errors[i])
    for i in report.registration_order[2:]:  # (new points only where a match has no point yet)
        assert {"linear_pnp", "nonlinear_pnp", "bundle_adjustment"} <= set(report.errors[i]) <= set(STAGES)
        assert report.errors[i]["nonlinear_pnp"] <= report.errors[i]["linear_pnp"]
    rms = report.stage_means(rms=True)
    assert rms["nonlinear_triangulation"] <= rms["linear_triangulation"]
    assert rms["nonlinear_pnp"] < rms["linear_pnp"]
    assert report.final["mean_reprojection_error_px"] < 0.7  # 0.5 px noise: E|e| = 0.63 px before fitting
    assert sum(c["in_front"] for c in report.pose_candidates) >= report.pose_candidates[report.chosen_candidate][
        "in_front"] > 0.9 * len(scene.points3d) / 2
    # the wrong matches were rejected by the F RANSAC
    for inliers, total in report.f_inliers.values():
        assert inliers < total
    text = report.table()
    assert "linear PnP" in text and "BA" in text and "all (mean)" in text
    means = report.to_json()["stage_means"]
    assert means["bundle_adjustment"] == pytest.approx(report.stage_means()["bundle_adjustment"])


def test_initial_pair_option_and_errors(scene) -> None:
    scene, camera = scene
    images, matches = _given_matches(scene, np.random.default_rng(6), 0.1)
    rec, report = classical_reconstruction({1: camera.copy()}, images, matches, ClassicalOptions(initial_pair=(2, 4)))
    assert report.initial_pair == (2, 4) and len(rec.registered_image_ids()) == 5
    with pytest.raises(ValueError, match="no image pair has enough F inliers"):
        classical_reconstruction({1: camera.copy()}, images, {}, ClassicalOptions())


def test_eight_point_estimator_minimal_sample_is_exact(scene) -> None:
    scene, camera = scene
    cam1, cam2 = scene.cams_from_world[0], scene.cams_from_world[1]
    X = scene.points3d[:50]
    x1, x2 = camera.img_from_cam(cam1.apply(X)), camera.img_from_cam(cam2.apply(X))
    est = EightPointFundamentalEstimator(x1, x2)
    (F,) = est.fit(np.arange(8))
    assert est.residuals(F).max() < 1e-6  # noise-free: the 8-point F explains every correspondence
    F_true = fundamental_from_relative_pose(cam2 * cam1.inverse(), camera, camera)
    assert sampson_distance(F_true, x1, x2).max() < 1e-6
    np.testing.assert_allclose(F / np.sign(F[2, 2]), F_true / np.sign(F_true[2, 2]), atol=1e-6)


def test_linear_pnp_estimator_is_exact_without_noise(scene) -> None:
    scene, camera = scene
    pose = scene.cams_from_world[2]
    X = scene.points3d[:30]
    px = camera.img_from_cam(pose.apply(X))
    est = LinearPnPEstimator(px, camera.cam_from_img(px), X, camera)
    (fit,) = est.fit(np.arange(6))
    assert relative_rotation_error_deg(fit.rotation, pose.rotation) < 1e-6
    assert est.residuals(fit).max() < 1e-6
