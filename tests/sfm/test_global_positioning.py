"""Global positioning (GLOMAP §3.3, BATA residual): seeded synthetic scenes with known truth, bearings
from known rotations with 0.5 px-equivalent noise, outliers, GPS priors, unusable images, bad input,
and the Schur-complement step against the full damped normal equations."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geometry.rigid import umeyama
from photogram.scene.synthetic import look_at
from photogram.sfm.global_positioning import PositioningOptions, PositioningResult, global_positions

FOCAL_PX = 500.0  # 0.5 px at this focal length is 1e-3 in normalised coordinates


def bearings_from_cameras(centres, rotations, points, img, pt, rng, noise_px=0.5):
    """World-frame bearings v = Rᵀ normalize(K⁻¹ x) of points seen by cameras (cam_from_world rotations),
    with Gaussian pixel noise on the normalised image coordinates."""
    x_cam = np.einsum("mij,mj->mi", rotations[img], points[pt] - centres[img])
    assert np.all(x_cam[:, 2] > 0)
    xy = x_cam[:, :2] / x_cam[:, 2:] + rng.normal(0.0, noise_px / FOCAL_PX, (len(img), 2))
    rays = np.column_stack([xy, np.ones(len(img))])
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    return np.einsum("mji,mj->mi", rotations[img], rays)


def ring_scene(rng, num_cameras=30, num_points=500, seen=0.6):
    """Cameras on a ring of radius 10 looking at points in a 6 m cube at its centre; each camera sees a
    random ``seen`` fraction of the points. Returns (centres, rotations, points, img, pt)."""
    angles = 2 * np.pi * np.arange(num_cameras) / num_cameras
    centres = np.column_stack([10 * np.cos(angles), 10 * np.sin(angles), rng.uniform(-1.0, 1.0, num_cameras)])
    rotations = np.array([look_at(c, rng.normal(0.0, 0.3, 3)).rotation for c in centres])
    points = rng.uniform(-3.0, 3.0, (num_points, 3))
    img = np.repeat(np.arange(num_cameras), num_points)
    pt = np.tile(np.arange(num_points), num_cameras)
    keep = rng.random(len(img)) < seen
    return centres, rotations, points, img[keep], pt[keep]


def aligned_rmse(estimate, truth, reference_estimate, reference_truth):
    """RMSE of ``estimate`` against ``truth`` after the similarity that best maps the reference set."""
    sim = umeyama(reference_estimate, reference_truth, with_scale=True)
    return float(np.sqrt(np.mean(np.sum((sim.apply(estimate) - truth) ** 2, axis=1))))


def scene_size(centres):
    return float(np.max(np.linalg.norm(centres - centres.mean(axis=0), axis=1)) * 2)


def test_ring_with_noise_recovers_centres_and_points():
    rng = np.random.default_rng(0)
    centres, rotations, points, img, pt = ring_scene(rng)
    bearings = bearings_from_cameras(centres, rotations, points, img, pt, rng)
    result = global_positions(len(centres), len(points), img, pt, bearings)
    assert isinstance(result, PositioningResult)
    assert result.converged and result.final_cost < 1e-2 * result.initial_cost
    assert result.image_used.all() and result.point_used.all() and result.observation_used.all()
    size = scene_size(centres)
    centre_rmse = aligned_rmse(result.centres, centres, result.centres, centres)
    point_rmse = aligned_rmse(result.points, points, result.centres, centres)
    assert centre_rmse < 0.01 * size
    assert point_rmse < 0.01 * size
    assert np.all(result.scales >= PositioningOptions().min_scale)
    assert result.inlier_observations(1.0).mean() > 0.99
    report = result.to_json()
    assert report["num_images_used"] == 30 and report["converged"] and report["median_angle_deg"] < 0.2
    lines = result.lines()
    assert lines[0].startswith("global positioning: 30/30 images") and len(lines) == 2 + result.iterations
    # same input, same seed: the same answer
    again = global_positions(len(centres), len(points), img, pt, bearings)
    np.testing.assert_array_equal(again.centres, result.centres)


def test_robust_loss_copes_with_random_bearings():
    rng = np.random.default_rng(1)
    centres, rotations, points, img, pt = ring_scene(rng)
    bearings = bearings_from_cameras(centres, rotations, points, img, pt, rng)
    bad = rng.random(len(img)) < 0.10
    random_dirs = rng.normal(size=(int(bad.sum()), 3))
    bearings[bad] = random_dirs / np.linalg.norm(random_dirs, axis=1, keepdims=True)
    result = global_positions(len(centres), len(points), img, pt, bearings)
    size = scene_size(centres)
    assert aligned_rmse(result.centres, centres, result.centres, centres) < 0.02 * size
    assert aligned_rmse(result.points, points, result.centres, centres) < 0.02 * size
    inliers = result.inlier_observations(5.0)
    assert (~inliers[bad]).mean() > 0.9  # most random bearings flagged
    assert inliers[~bad].mean() > 0.95  # and most good ones kept


def test_gps_priors_fix_the_frame_in_metres():
    rng = np.random.default_rng(2)
    gx, gy = np.meshgrid(np.arange(5) * 12.0, np.arange(4) * 12.0)
    centres = np.column_stack([gx.ravel(), gy.ravel(), 30.0 + rng.normal(0.0, 1.0, 20)])
    rotations = np.array([look_at(c, c + np.array([rng.normal(0, 2), rng.normal(0, 2), -30.0])).rotation
                          for c in centres])
    points = np.column_stack([rng.uniform(-5, 53, 600), rng.uniform(-5, 41, 600), rng.normal(0.0, 1.5, 600)])
    # each camera sees the points within 25 m of its nadir (a ~80 degree field of view)
    horizontal = np.linalg.norm(points[None, :, :2] - centres[:, None, :2], axis=2)
    img, pt = np.nonzero(horizontal < 25.0)
    bearings = bearings_from_cameras(centres, rotations, points, img, pt, rng)
    sigma = 0.5
    priors = centres + rng.normal(0.0, sigma, centres.shape)
    covariances = np.broadcast_to(np.eye(3) * sigma**2, (20, 3, 3))
    result = global_positions(20, len(points), img, pt, bearings, prior_centres=priors,
                              prior_images=np.arange(20), prior_covariances=covariances)
    assert result.num_priors == 20 and result.image_used.all()
    centre_rmse = float(np.sqrt(np.mean(np.sum((result.centres - centres) ** 2, axis=1))))
    prior_rmse = float(np.sqrt(np.mean(np.sum((priors - centres) ** 2, axis=1))))
    assert centre_rmse < 1.0  # metres, in the priors' frame, no alignment
    assert centre_rmse < prior_rmse  # the bearings' shape averages the GPS noise down
    used = result.point_used
    assert float(np.sqrt(np.mean(np.sum((result.points[used] - points[used]) ** 2, axis=1)))) < 1.5
    assert "20 position priors" in result.lines()[0]


def test_unusable_images_and_points_get_nan():
    rng = np.random.default_rng(3)
    centres, rotations, points, img, pt = ring_scene(rng, num_cameras=20, num_points=300)
    bearings = bearings_from_cameras(centres, rotations, points, img, pt, rng)
    N, P = len(centres), len(points)
    # image N: no observation; images N+1..N+3: a disjoint cluster of 3 images and 10 points of their own;
    # point P+10: seen by two images only (below min_views_per_point = 3)
    cluster = rng.normal(size=(3 * 10, 3))
    extra_img = np.concatenate([np.repeat(np.arange(N + 1, N + 4), 10), [0, 1]])
    extra_pt = np.concatenate([np.tile(np.arange(P, P + 10), 3), [P + 10, P + 10]])
    extra_v = np.vstack([cluster, rng.normal(size=(2, 3))])
    result = global_positions(N + 4, P + 11, np.concatenate([img, extra_img]), np.concatenate([pt, extra_pt]),
                              np.vstack([bearings, extra_v]))
    assert np.all(np.isnan(result.centres[N:])) and np.all(np.isfinite(result.centres[:N]))
    assert np.all(np.isnan(result.points[P:])) and np.all(np.isfinite(result.points[:P]))
    assert np.all(np.isnan(result.scales[len(img):])) and not result.inlier_observations(5.0)[len(img):].any()
    assert result.image_used.sum() == N and result.point_used.sum() == P
    size = scene_size(centres)
    assert aligned_rmse(result.centres[:N], centres, result.centres[:N], centres) < 0.01 * size


def test_nothing_usable_gives_all_nan():
    result = global_positions(3, 2, np.array([0, 1]), np.array([0, 0]), np.array([[0.0, 0.0, 1.0]] * 2))
    assert np.all(np.isnan(result.centres)) and np.all(np.isnan(result.points)) and not result.converged
    assert result.to_json()["num_images_used"] == 0


def test_bad_input_raises():
    img, pt = np.array([0, 1, 2]), np.array([0, 0, 0])
    v = np.array([[0.0, 0.0, 1.0]] * 3)
    with pytest.raises(ValueError, match="bearings_world"):
        global_positions(3, 1, img, pt, v[:, :2])
    with pytest.raises(ValueError, match="obs_point"):
        global_positions(3, 1, img, pt[:2], v)
    with pytest.raises(ValueError, match="out of range"):
        global_positions(2, 1, img, pt, v)
    with pytest.raises(ValueError, match="integer"):
        global_positions(3, 1, img.astype(float), pt, v)
    with pytest.raises(ValueError, match="finite and non-zero"):
        global_positions(3, 1, img, pt, np.vstack([v[:2], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="prior_centres"):
        global_positions(3, 1, img, pt, v, prior_centres=np.zeros((2, 2)), prior_images=np.array([0, 1]))
    with pytest.raises(ValueError, match="both"):
        global_positions(3, 1, img, pt, v, prior_centres=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="positive definite"):
        global_positions(3, 1, img, pt, v, prior_centres=np.zeros((1, 3)), prior_images=np.array([0]),
                         prior_covariances=-np.eye(3)[None])
    with pytest.raises(ValueError, match=r"\(Q, 3, 3\)"):
        global_positions(3, 1, img, pt, v, prior_centres=np.zeros((1, 3)), prior_images=np.array([0]),
                         prior_covariances=np.eye(3))
    with pytest.raises(ValueError, match="loss"):
        PositioningOptions(loss="l3")
    with pytest.raises(ValueError, match="min_scale"):
        PositioningOptions(min_scale=0.0)


def test_schur_step_equals_the_full_damped_normal_equations():
    """The scale-then-point Schur elimination gives the step of the full damped system (JᵀWJ + D/μ) δ =
    −JᵀWr, with J by finite differences, D the clamped diagonal of JᵀWJ, priors included."""
    from photogram.sfm.global_positioning import _Positioning, _State

    rng = np.random.default_rng(4)
    N, P = 4, 6
    img = np.repeat(np.arange(N), P)
    pt = np.tile(np.arange(P), N)
    v = rng.normal(size=(len(img), 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    options = PositioningOptions(loss="huber", loss_scale=0.5, bearing_sigma=0.3)
    problem = _Positioning(img, pt, v, N, P, options)
    prior_cov = np.array([np.diag([0.5, 1.0, 2.0]), np.eye(3) * 0.3])
    problem.set_priors(rng.normal(size=(2, 3)), np.array([1, 3]), prior_cov)
    state = _State(rng.normal(size=(N, 3)), rng.normal(size=(P, 3)), rng.uniform(0.5, 1.5, len(img)))
    lin = problem.linearize(state)
    radius = 10.0
    step = problem.solve(lin, problem.damped_system(lin, radius))

    def residuals(x):
        C, X, s = x[:3 * N].reshape(N, 3), x[3 * N:3 * (N + P)].reshape(P, 3), x[3 * (N + P):]
        r_obs = (v - s[:, None] * (X[pt] - C[img])).ravel()
        L = np.linalg.cholesky(np.linalg.inv(prior_cov))  # LLᵀ = Σ⁻¹, so ‖Lᵀ e‖² = eᵀ Σ⁻¹ e
        r_prior = np.einsum("qji,qj->qi", L, C[problem.prior_images] - problem.prior_centres)
        return r_obs, options.bearing_sigma * r_prior.ravel()

    x0 = np.concatenate([state.centres.ravel(), state.points.ravel(), state.scales])
    r_obs, r_prior = residuals(x0)
    r = np.concatenate([r_obs, r_prior])
    J = np.empty((len(r), len(x0)))
    for j in range(len(x0)):
        e = np.zeros(len(x0))
        e[j] = 1e-6
        J[:, j] = (np.concatenate(residuals(x0 + e)) - np.concatenate(residuals(x0 - e))) / 2e-6
    w_obs = np.repeat(lin.w, 3)
    w_prior = np.repeat(lin.prior_weight / options.bearing_sigma**2, 3)
    W = np.concatenate([w_obs, w_prior])
    H = J.T @ (W[:, None] * J)
    g = J.T @ (W * r)
    H_damped = H + np.diag(np.clip(np.diag(H), options.min_diagonal, options.max_diagonal) / radius)
    delta = np.linalg.solve(H_damped, -g)
    expected_s = delta[3 * (N + P):]
    assert np.all(state.scales + expected_s > options.min_scale)  # no clipping in this check
    np.testing.assert_allclose(step.delta_c.ravel(), delta[:3 * N], rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(step.delta_x.ravel(), delta[3 * N:3 * (N + P)], rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(step.delta_s, expected_s, rtol=1e-5, atol=1e-8)
    predicted = -(g @ delta + 0.5 * delta @ H @ delta)
    assert step.predicted_decrease == pytest.approx(predicted, rel=1e-6)
