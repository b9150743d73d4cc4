"""Projective geometry (photogram.geometry.projective) on seeded synthetic scenes with known truth."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geometry.epipolar import fundamental_8point, sampson_distance
from photogram.geometry.projective import (
    _reprojection_and_jacobian,
    canonical_cameras,
    decompose_projection,
    estimate_projective_camera,
    homogeneous_normalization,
    image_normalization,
    normalize_cameras,
    pose_from_projection,
    project_homogeneous,
    refine_projective_camera,
    resection_dlt,
    triangulate_projective,
)
from photogram.geometry.rotation import so3_exp
from photogram.robust.ransac import RansacOptions
from photogram.scene.synthetic import random_views_scene

W, H = 1024, 768


def _calibrations(rng: np.random.Generator, V: int) -> np.ndarray:
    f = rng.uniform(700, 1500, V)
    return np.stack([np.array([[fi, 0, W / 2 + rng.uniform(-40, 40)], [0, fi, H / 2 + rng.uniform(-40, 40)],
                               [0, 0, 1]]) for fi in f])


def _projective_scene(seed: int = 0, V: int = 5, N: int = 200):
    """Metric cameras P = K[R|t] (pixels), a random projective frame H0, the points in that frame."""
    rng = np.random.default_rng(seed)
    scene = random_views_scene(rng, _calibrations(rng, V), N, width=W, height=H)
    P = np.stack([c.calibration_matrix() @ p.matrix() for c, p in zip(scene.cameras, scene.cams_from_world,
                                                                        strict=True)])
    H0 = np.eye(4) + 0.3 * rng.normal(size=(4, 4))
    Pp = P @ np.linalg.inv(H0) * rng.uniform(0.5, 2.0, (V, 1, 1))
    X = np.hstack([scene.points3d, np.ones((N, 1))]) @ H0.T
    return scene, P, Pp, X, rng


def _same_up_to_scale(A: np.ndarray, B: np.ndarray) -> float:
    a, b = A.ravel() / np.linalg.norm(A), B.ravel() / np.linalg.norm(B)
    return float(min(np.linalg.norm(a - b), np.linalg.norm(a + b)))


def test_canonical_cameras_explain_the_fundamental_matrix() -> None:
    scene, _, _, _, _ = _projective_scene()
    x = scene.pixels
    both = np.all(np.isfinite(x[:, :2, 0]), axis=1)
    F = fundamental_8point(x[both, 0], x[both, 1])
    P1, P2 = canonical_cameras(F)
    assert np.allclose(P1, np.hstack([np.eye(3), np.zeros((3, 1))]))
    # the F of the camera pair, F = [e']x P2 P1^+, is the input F (H&Z Result 9.9)
    e2 = P2[:, 3]
    F_back = np.cross(e2[:, None], (P2 @ np.linalg.pinv(P1)), axis=0)
    assert _same_up_to_scale(F_back, F) < 1e-8
    X = triangulate_projective(np.stack([P1, P2]), x[both][:, :2])
    assert np.abs(project_homogeneous(P1, X) - x[both, 0]).max() < 1e-6
    assert np.abs(project_homogeneous(P2, X) - x[both, 1]).max() < 1e-6
    assert np.all(sampson_distance(F, x[both, 0], x[both, 1]) < 1e-6)


def test_canonical_cameras_reject_a_rank_one_matrix() -> None:
    with pytest.raises(ValueError, match="rank"):
        canonical_cameras(np.outer([1.0, 2.0, 3.0], [1.0, 0.0, 1.0]))


def test_triangulation_is_homogeneous_and_marks_unseen_points() -> None:
    _, _, Pp, X, _ = _projective_scene(1)
    x = np.stack([project_homogeneous(p, X) for p in Pp], axis=1)
    x[0, 1:] = np.nan  # seen once: not triangulated
    direction = np.array([[0.3, -0.2, 0.9, 0.0]])  # a point at infinity of the frame
    x_inf = np.stack([project_homogeneous(p, direction) for p in Pp], axis=1)
    Xt = triangulate_projective(Pp, np.concatenate([x, x_inf]))
    assert np.all(np.isnan(Xt[0]))
    assert np.allclose(np.linalg.norm(Xt[1:], axis=1), 1.0)
    assert np.all(Xt[1:, 3] >= 0)
    for v in range(len(Pp)):
        assert np.abs(project_homogeneous(Pp[v], Xt[1:-1]) - x[1:, v]).max() < 1e-6
    assert abs(Xt[-1, 3]) < 1e-9 and _same_up_to_scale(Xt[-1], direction[0]) < 1e-9


def test_resection_recovers_the_camera_exactly() -> None:
    _, _, Pp, X, _ = _projective_scene(2)
    for P in Pp:
        x = project_homogeneous(P, X)
        assert _same_up_to_scale(resection_dlt(x, X), P) < 1e-9
    # any projective frame: scale the points' homogeneous coordinates arbitrarily
    Xs = X * np.random.default_rng(0).uniform(-3, 3, (len(X), 1))
    assert _same_up_to_scale(resection_dlt(project_homogeneous(Pp[0], X), Xs), Pp[0]) < 1e-9


def test_resection_refuses_degenerate_configurations() -> None:
    rng = np.random.default_rng(3)
    P = rng.normal(size=(3, 4))
    plane = np.column_stack([rng.normal(size=(20, 2)), np.zeros(20), np.ones(20)])  # coplanar points
    assert resection_dlt(project_homogeneous(P, plane), plane) is None
    assert resection_dlt(np.zeros((5, 2)), np.ones((5, 4))) is None  # fewer than 6
    with pytest.raises(ValueError, match="points3d"):
        resection_dlt(np.zeros((6, 2)), np.ones((6, 3)))


def test_robust_resection_with_noise_and_outliers() -> None:
    _, _, Pp, X, rng = _projective_scene(4, N=300)
    T = image_normalization(W, H)
    scale = 1.0 / T[0, 0]
    P = T @ Pp[2]
    x = project_homogeneous(P, X)
    truth = x.copy()
    x += rng.normal(scale=0.5 / scale, size=x.shape)
    outlier = rng.random(len(x)) < 0.3
    x[outlier] += rng.uniform(-0.3, 0.3, size=(int(outlier.sum()), 2))
    result = estimate_projective_camera(x, X, RansacOptions(max_error=3.0), rng, error_scale=scale)
    assert result.success
    assert not np.any(result.inlier_mask & outlier)
    assert result.num_inliers >= 0.95 * np.count_nonzero(~outlier)
    # noise-free projections through the estimate stay within a fraction of the noise
    err = scale * np.linalg.norm(project_homogeneous(result.P, X) - truth, axis=1)
    assert np.sqrt(np.mean(err**2)) < 0.2
    assert np.linalg.det(result.P[:, :3]) > 0 and np.isclose(np.linalg.norm(result.P), 1.0)


def test_refinement_reduces_the_reprojection_error() -> None:
    _, _, Pp, X, rng = _projective_scene(5)
    x = project_homogeneous(Pp[0], X) + rng.normal(scale=0.5, size=(len(X), 2))
    T = image_normalization(W, H)
    Pn = T @ Pp[0] / np.linalg.norm(T @ Pp[0])
    start = np.linalg.solve(T, Pn + 2e-3 * rng.normal(size=(3, 4)))  # pixel-coordinate camera, a few px off
    before = np.linalg.norm(project_homogeneous(start, X) - x, axis=1)
    refined = refine_projective_camera(start, x, X)
    after = np.linalg.norm(project_homogeneous(refined, X) - x, axis=1)
    assert np.mean(after**2) < 0.5 * np.mean(before**2)
    assert np.sqrt(np.mean(after**2)) < 0.75  # about the noise level (0.5 px per axis)


def test_reprojection_jacobian_matches_finite_differences() -> None:
    _, _, Pp, X, _ = _projective_scene(6, N=10)
    P = image_normalization(W, H) @ Pp[1]  # normalised coordinates: a well-conditioned P
    P /= np.linalg.norm(P)
    x = project_homogeneous(P, X) + 0.01
    r0, J, valid = _reprojection_and_jacobian(P, X, x, 7.0)
    assert valid.all()
    h = 1e-7
    for k in range(12):
        dP = np.zeros(12)
        dP[k] = h
        r1, _, _ = _reprojection_and_jacobian(P + dP.reshape(3, 4), X, x, 7.0)
        assert np.allclose((r1 - r0) / h, J[:, :, k], rtol=1e-4, atol=1e-4 * np.abs(J).max())


def test_decomposition_round_trip() -> None:
    rng = np.random.default_rng(7)
    K = np.array([[1200.0, 3.0, 500.0], [0.0, 1100.0, 380.0], [0.0, 0.0, 1.0]])
    R = so3_exp(rng.normal(size=3))
    t = rng.normal(size=3)
    for scale in (2.5, -0.1):  # any scale and sign
        P = scale * K @ np.column_stack([R, t])
        K2, R2, t2 = decompose_projection(P)
        assert np.allclose(K2, K) and np.allclose(R2, R) and np.allclose(t2, t)
        assert np.isclose(np.linalg.det(R2), 1.0)
        pose = pose_from_projection(P, K)
        assert np.allclose(pose.rotation, R) and np.allclose(pose.translation, t)
    with pytest.raises(ValueError, match="singular"):
        decompose_projection(np.hstack([np.zeros((3, 3)), np.ones((3, 1))]))


def test_camera_normalisation_and_homogeneous_normalisation() -> None:
    _, _, Pp, X, _ = _projective_scene(8)
    N = normalize_cameras(-Pp)
    assert np.allclose(np.linalg.norm(N, axis=(1, 2)), 1.0)
    assert np.all(np.linalg.det(N[:, :, :3]) > 0)
    U = homogeneous_normalization(X)
    Y = (X / np.linalg.norm(X, axis=1, keepdims=True)) @ U.T  # the unit rows, whitened
    assert np.allclose(Y.T @ Y / len(Y), np.eye(4))
    with pytest.raises(ValueError, match="shape"):
        normalize_cameras(np.zeros((3, 3)))
    assert np.allclose(image_normalization(W, H) @ [W / 2, H / 2, 1], [0, 0, 1])
