"""Auto-calibration (photogram.geometry.autocalibration) on synthetic projective reconstructions."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.ba.projective import ProjectiveBundleProblem, projective_bundle_adjust
from photogram.geometry.autocalibration import (
    AutoCalibrationError,
    AutoCalibrationOptions,
    _RefinementModel,
    autocalibrate,
    critical_motion_warnings,
    linear_dual_quadric,
    rectifying_homography,
    upgrade_to_metric,
)
from photogram.geometry.projective import estimate_projective_camera, image_normalization, normalize_cameras
from photogram.geometry.rigid import umeyama
from photogram.robust.ransac import RansacOptions
from photogram.scene.synthetic import look_at, random_views_scene

W, H = 1024, 768
SIZES = np.array([W, H])


def _calibrations(rng: np.random.Generator, V: int, shared: bool = False, centred: bool = False) -> np.ndarray:
    out = []
    f0, u0, v0 = rng.uniform(700, 1500), W / 2 + rng.uniform(-40, 40), H / 2 + rng.uniform(-40, 40)
    for _ in range(V):
        f, u, v = (f0, u0, v0) if shared else (rng.uniform(700, 1500), W / 2 + rng.uniform(-40, 40),
                                                H / 2 + rng.uniform(-40, 40))
        if centred:
            u, v = W / 2, H / 2
        out.append(np.array([[f, 0, u], [0, f, v], [0, 0, 1]]))
    return np.stack(out)


def _projective(scene, rng):
    """The metric cameras and points taken to a random projective frame (cameras rescaled too)."""
    V = len(scene.cameras)
    P = np.stack([c.calibration_matrix() @ p.matrix() for c, p in zip(scene.cameras, scene.cams_from_world,
                                                                        strict=True)])
    H0 = np.eye(4) + 0.5 * rng.normal(size=(4, 4))
    X = np.hstack([scene.points3d, np.ones((len(scene.points3d), 1))]) @ H0.T
    return P @ np.linalg.inv(H0) * rng.uniform(0.2, 5.0, (V, 1, 1)), X


def _k_errors(K: np.ndarray, K_true: np.ndarray) -> tuple[float, float]:
    """Largest relative focal error and largest principal-point error relative to the focal length."""
    f = K_true[:, 0, 0]
    return (float(np.max(np.abs(K[:, 0, 0] - f) / f)),
            float(np.max(np.linalg.norm(K[:, :2, 2] - K_true[:, :2, 2], axis=1) / f)))


@pytest.mark.parametrize(("V", "shared"), [(3, True), (6, False), (10, False), (10, True)])
def test_noise_free_upgrade_recovers_k_exactly(V: int, shared: bool) -> None:
    rng = np.random.default_rng(V + 10 * shared)
    K_true = _calibrations(rng, V, shared)
    scene = random_views_scene(rng, K_true, 50, width=W, height=H)
    P, X = _projective(scene, rng)
    result = autocalibrate(P, np.tile(SIZES, (V, 1)), np.zeros(V, dtype=int) if shared else None)
    focal, pp = _k_errors(result.calibration_matrices, K_true)
    assert focal < 1e-6 and pp < 1e-6
    assert result.inlier_mask.all() and result.principal_point_free
    # Q = H diag(1, 1, 1, 0) H^T, and P_i H = K_i [R_i | t_i]: the upgraded scene is the truth up to a similarity
    Q = result.H @ np.diag([1.0, 1.0, 1.0, 0.0]) @ result.H.T
    assert np.allclose(Q / np.linalg.norm(Q), result.Q)
    up = upgrade_to_metric(P, X, result.H, result.calibration_matrices)
    assert up.in_front.all()
    assert np.abs(up.decomposed - K_true).max() < 1e-6 * K_true[:, 0, 0].min()  # each P_i H by RQ: K_i itself
    centers = np.stack([p.projection_center() for p in up.cams_from_world])
    truth = np.stack([p.projection_center() for p in scene.cams_from_world])
    sim = umeyama(centers, truth)
    assert np.abs(sim.apply(centers) - truth).max() < 1e-6
    assert np.abs(sim.apply(up.points) - scene.points3d).max() < 1e-6


def test_linear_solution_is_exact_for_centred_principal_points() -> None:
    rng = np.random.default_rng(1)
    K_true = _calibrations(rng, 5, centred=True)
    P, _ = _projective(random_views_scene(rng, K_true, 30, width=W, height=H), rng)
    T = image_normalization(W, H)
    Pn = normalize_cameras(T @ P)
    Kn = T @ K_true
    KKt = Kn @ np.swapaxes(Kn, 1, 2)

    def omega(Q: np.ndarray) -> np.ndarray:
        w = np.einsum("vij,jk,vlk->vil", Pn, Q, Pn)
        return w / w[:, 2:3, 2:3]

    # zero skew, unit aspect and centred principal points hold exactly: without the weak "focal about 1"
    # equations the linear solution is exact; with them (the default) it is close
    assert np.abs(omega(linear_dual_quadric(Pn, sigmas=(0.01, 0.1, 0.01, np.inf))) - KKt).max() < 1e-8
    Q = linear_dual_quadric(Pn)
    assert np.abs(omega(Q) - KKt).max() < 0.05
    H_rect = rectifying_homography(Q)
    assert np.allclose(H_rect @ np.diag([1.0, 1, 1, 0]) @ H_rect.T, Q)


def _noisy_projective_reconstruction(rng, K_true, noise_px, outlier_ratio, N=300):
    """A projective reconstruction from noisy observations with outliers: robust resection of each view
    from the (projective) points, then projective BA of everything on the inliers."""
    V = len(K_true)
    scene = random_views_scene(rng, K_true, N, noise_px=noise_px, width=W, height=H)
    P_proj, X = _projective(scene, rng)
    T = image_normalization(W, H)
    s = 1.0 / T[0, 0]
    pixels = scene.pixels.copy()
    seen = np.isfinite(pixels[:, :, 0])
    bad = seen & (rng.random(seen.shape) < outlier_ratio)
    pixels[bad] = rng.uniform([0, 0], [W, H], size=(int(bad.sum()), 2))
    xn = pixels @ T[:2, :2].T + T[:2, 2]
    cameras, img, pt, obs = [], [], [], []
    for v in range(V):
        sel = np.flatnonzero(seen[:, v])
        res = estimate_projective_camera(xn[sel, v], X[sel], RansacOptions(max_error=4.0), rng, error_scale=s)
        cameras.append(np.linalg.solve(T, res.P) if v >= 2 else P_proj[v])  # the first two fix the frame
        keep = sel[res.inlier_mask]
        img.append(np.full(len(keep), v))
        pt.append(keep)
        obs.append(xn[keep, v])
    cams_n = np.stack([T @ c for c in cameras])
    problem = ProjectiveBundleProblem(cams_n, X + 1e-3 * rng.normal(size=X.shape) * np.abs(X).mean(),
                                      np.concatenate(img), np.concatenate(pt), np.concatenate(obs), np.full(V, s))
    from photogram.ba.solver import BundleOptions
    from photogram.robust.losses import RobustLoss

    projective_bundle_adjust(problem, BundleOptions(loss=RobustLoss("cauchy", 1.0), max_iterations=100))
    return np.stack([np.linalg.solve(T, c) for c in problem.cameras]), problem.points, scene


@pytest.mark.parametrize(("V", "shared"), [(10, False), (6, True)])
def test_upgrade_with_noise_and_outliers_recovers_k_to_one_percent(V: int, shared: bool) -> None:
    rng = np.random.default_rng(20 + V)
    K_true = _calibrations(rng, V, shared)
    P, _, _ = _noisy_projective_reconstruction(rng, K_true, 0.5, 0.1, N=500)
    # one camera is wrong (a failed registration): RANSAC over triplets must leave it out
    P_bad = np.concatenate([P, rng.normal(size=(1, 3, 4))])
    groups = np.zeros(V + 1, dtype=int) if shared else None
    if shared:
        groups[-1] = 1
    result = autocalibrate(P_bad, np.tile(SIZES, (V + 1, 1)), groups)
    assert result.inlier_mask[:V].all() and not result.inlier_mask[V]
    focal, pp = _k_errors(result.calibration_matrices[:V], K_true)
    assert focal < 0.01 and pp < 0.01, (focal, pp)


def test_fewer_than_three_views_is_a_clear_error() -> None:
    rng = np.random.default_rng(3)
    P, _ = _projective(random_views_scene(rng, _calibrations(rng, 2), 20, width=W, height=H), rng)
    with pytest.raises(AutoCalibrationError, match="at least 3 views"):
        autocalibrate(P, np.tile(SIZES, (2, 1)))


def test_no_plausible_quadric_is_a_clear_error() -> None:
    rng = np.random.default_rng(4)
    K_true = _calibrations(rng, 5)
    P, _ = _projective(random_views_scene(rng, K_true, 20, width=W, height=H), rng)
    with pytest.raises(AutoCalibrationError, match="plausible"):  # focal lengths outside an absurd range
        autocalibrate(P, np.tile(SIZES, (5, 1)), options=AutoCalibrationOptions(min_focal=20.0, max_focal=30.0))


def test_refinement_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(5)
    P = normalize_cameras(rng.normal(size=(4, 3, 4)))
    model = _RefinementModel(P, np.array([0, 1, 1, 2]), 1, 3, True)
    theta = np.concatenate([0.1 * rng.normal(size=3), np.tile([1.1, 0.02, -0.03], 3) + 0.01 * rng.normal(size=9)])
    r0, J = model.evaluate(theta)
    h = 1e-7
    for k in range(len(theta)):
        d = np.zeros_like(theta)
        d[k] = h
        r1, _ = model.evaluate(theta + d)
        assert np.allclose((r1 - r0) / h, J[:, :, k], rtol=1e-4, atol=1e-5 * max(1.0, np.abs(J).max()))


def _poses(motion: str, rng: np.random.Generator, V: int = 6):
    return random_views_scene(rng, _calibrations(rng, V), 50, width=W, height=H, motion=motion)


def test_critical_motions_are_flagged() -> None:
    rng = np.random.default_rng(6)
    orbit = _poses("orbit", rng)
    assert any("one point" in w for w in critical_motion_warnings(orbit.cams_from_world, orbit.points3d, True))
    assert critical_motion_warnings(orbit.cams_from_world, orbit.points3d, False) == []  # constant focal: fine
    translation = _poses("translation", rng)
    assert any("parallel" in w for w in critical_motion_warnings(translation.cams_from_world, translation.points3d))
    rotation = _poses("rotation", rng)
    assert any("coincide" in w for w in critical_motion_warnings(rotation.cams_from_world, rotation.points3d))
    general = _poses("general", rng)
    assert critical_motion_warnings(general.cams_from_world, general.points3d, True) == []


def test_upgrade_resolves_the_mirror_image() -> None:
    rng = np.random.default_rng(7)
    K_true = _calibrations(rng, 5, shared=True)
    scene = random_views_scene(rng, K_true, 40, width=W, height=H)
    P, X = _projective(scene, rng)
    result = autocalibrate(P, np.tile(SIZES, (5, 1)), np.zeros(5, dtype=int))
    mirrored = result.H @ np.diag([1.0, 1.0, -1.0, 1.0])  # the same quadric, a reflected scene
    for H_rect in (result.H, mirrored, -result.H):
        up = upgrade_to_metric(P, X, H_rect, result.calibration_matrices)
        assert up.in_front.all() and up.fraction_in_front == 1.0
        assert all(np.isclose(np.linalg.det(p.rotation), 1.0) for p in up.cams_from_world)


def test_optical_axes_through_one_point_are_flagged_for_varying_focal() -> None:
    rng = np.random.default_rng(8)
    poses = [look_at(np.array([6 * np.sin(a), 0.5 * np.cos(3 * a), -6 * np.cos(a)]), np.zeros(3))
             for a in np.linspace(-0.6, 0.6, 7)]
    warnings = critical_motion_warnings(poses, rng.uniform(-1, 1, (30, 3)), varying_focal=True)
    assert len(warnings) == 1 and "varying focal" in warnings[0]
