"""Projective bundle adjustment (photogram.ba.projective) on seeded synthetic scenes."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.ba.projective import ProjectiveBundleProblem, _layout, _linearize, gauge_basis, projective_bundle_adjust
from photogram.ba.solver import BundleOptions
from photogram.geometry.projective import householder_basis, image_normalization, normalize_points
from photogram.robust.losses import RobustLoss
from photogram.scene.synthetic import random_views_scene

W, H = 1024, 768


def _problem(seed: int, noise_px: float, perturb: float, V: int = 6, N: int = 150):
    """A projective problem in normalised coordinates: true cameras in a random frame, perturbed."""
    rng = np.random.default_rng(seed)
    K = np.stack([np.array([[f, 0, W / 2 + 10], [0, f, H / 2 - 10], [0, 0, 1]]) for f in rng.uniform(800, 1400, V)])
    scene = random_views_scene(rng, K, N, noise_px=noise_px, width=W, height=H)
    T = image_normalization(W, H)
    s = 1.0 / T[0, 0]
    H0 = np.eye(4) + 0.2 * rng.normal(size=(4, 4))
    P_true = np.stack([T @ c.calibration_matrix() @ p.matrix() for c, p in zip(scene.cameras, scene.cams_from_world,
                                                                                 strict=True)]) @ np.linalg.inv(H0)
    X_true = normalize_points(np.hstack([scene.points3d, np.ones((N, 1))]) @ H0.T)
    seen = np.isfinite(scene.pixels[:, :, 0])
    pt, img = np.nonzero(seen)
    obs = scene.pixels[pt, img] @ T[:2, :2].T + T[:2, 2]
    P0 = P_true / np.linalg.norm(P_true, axis=(1, 2), keepdims=True)
    P0 = P0 + perturb * rng.normal(size=P0.shape)
    P0[:2] = P_true[:2] / np.linalg.norm(P_true[:2], axis=(1, 2), keepdims=True)  # the gauge cameras exact
    X0 = X_true + perturb * rng.normal(size=X_true.shape)
    problem = ProjectiveBundleProblem(P0, X0, img, pt, obs, np.full(V, s))
    return problem, P_true, X_true, rng


def test_noise_free_problem_converges_to_zero_error() -> None:
    problem, _, _, _ = _problem(0, 0.0, 2e-3)
    assert problem.reprojection_errors().max() > 1.0
    first = problem.cameras[0].copy()
    summary = projective_bundle_adjust(problem, BundleOptions(max_iterations=100, function_tolerance=1e-14))
    assert summary.final_cost < 1e-10 * summary.initial_cost
    assert problem.reprojection_errors().max() < 1e-5
    assert np.allclose(problem.cameras[0], first)  # the gauge camera did not move


def test_noisy_problem_reaches_the_noise_level_with_outliers() -> None:
    problem, _, _, rng = _problem(1, 0.5, 1e-3, V=8, N=300)
    bad = rng.random(len(problem.observations)) < 0.05
    problem.observations[bad] += rng.uniform(-0.1, 0.1, size=(int(bad.sum()), 2))
    projective_bundle_adjust(problem, BundleOptions(loss=RobustLoss("cauchy", 1.0)))
    errors = problem.reprojection_errors()
    rms = float(np.sqrt(np.mean(errors[~bad] ** 2)))
    # 0.5 px per axis: 0.71 px per observation, less the fitted degrees of freedom
    assert 0.5 < rms < 0.75
    assert np.median(errors[bad]) > 20


def test_gauge_basis_removes_the_projective_freedom() -> None:
    rng = np.random.default_rng(2)
    P_ref, P_g = rng.normal(size=(3, 4)), rng.normal(size=(3, 4))
    B = gauge_basis(P_ref, P_g)
    assert B.shape == (12, 7)
    assert np.allclose(B.T @ B, np.eye(7))
    # transformations that keep P_ref fixed up to scale: G = [[a I, 0], [v^T, b]] in P_ref's frame
    M = np.vstack([P_ref, rng.normal(size=(1, 4))])
    for _ in range(5):
        G0 = np.zeros((4, 4))
        G0[:3, :3] = rng.normal() * np.eye(3)
        G0[3] = rng.normal(size=4)
        G = np.linalg.solve(M, G0 @ M)  # M G M^-1 = G0  =>  P_ref G = a P_ref
        assert np.allclose(P_ref @ G, G0[0, 0] * P_ref)
        assert np.allclose(B.T @ (P_g @ G).reshape(12), 0.0, atol=1e-10)
    assert np.allclose(B.T @ P_g.reshape(12), 0.0, atol=1e-10)


def test_jacobians_match_finite_differences() -> None:
    problem, _, _, _ = _problem(3, 0.3, 1e-3, V=4, N=12)
    P, X = problem.cameras.copy(), problem.points.copy()
    layout = _layout(problem, P)
    r0, valid, J_cam, J_pt, _ = _linearize(problem, layout, P, X)
    assert valid.all()
    h = 1e-7
    for v in (1, 2):  # the gauge camera (7 dof) and a free one (11)
        B = layout.camera_basis[v]
        for k in np.flatnonzero(layout.camera_table[v] >= 0):
            P1 = P.copy()
            P1[v] = P[v] + h * B[:, k].reshape(3, 4)
            r1, _, _, _, _ = _linearize(problem, layout, P1, X)
            obs = problem.image_index == v
            assert np.allclose((r1 - r0)[obs] / h, J_cam[obs, :, k], rtol=1e-4, atol=1e-3)
    for j in range(3):
        X1 = X.copy()
        X1[0] = X[0] + h * householder_basis(X[0])[:, j]
        r1, _, _, _, _ = _linearize(problem, layout, P, X1)
        obs = problem.point_index == 0
        assert np.allclose((r1 - r0)[obs] / h, J_pt[obs, :, j], rtol=1e-4, atol=1e-3)


def test_bad_problems_are_refused() -> None:
    problem, _, _, _ = _problem(4, 0.0, 0.0, V=3, N=20)
    with pytest.raises(ValueError, match="observations"):
        ProjectiveBundleProblem(problem.cameras, problem.points, problem.image_index[:-1], problem.point_index,
                                problem.observations, 1.0)
    with pytest.raises(ValueError, match="gauge"):
        ProjectiveBundleProblem(problem.cameras, problem.points, problem.image_index, problem.point_index,
                                problem.observations, 1.0, gauge=(0, 0))
    with pytest.raises(ValueError, match="finite"):
        ProjectiveBundleProblem(problem.cameras, np.full_like(problem.points, np.nan), problem.image_index,
                                problem.point_index, problem.observations, 1.0)
