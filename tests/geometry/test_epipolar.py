"""Epipolar solvers, decomposition, distances and Jacobians on seeded synthetic scenes."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.epipolar import (
    cheirality_mask,
    decompose_essential,
    enforce_rank2,
    epipoles,
    essential_5point,
    essential_8point,
    essential_from_fundamental,
    essential_from_pose,
    essential_jacobian_wrt_pose,
    fundamental_7point,
    fundamental_8point,
    fundamental_from_essential,
    fundamental_from_orthonormal,
    fundamental_jacobian_wrt_orthonormal,
    fundamental_retract,
    orthonormal_from_fundamental,
    pose_from_essential,
    project_to_essential,
    relative_pose_retract,
    sampson_distance,
    sampson_normal_equations,
    sampson_residuals_and_jacobian,
    symmetric_epipolar_distance,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.robust.losses import RobustLoss, loss_code
from photogram.scene.synthetic import random_two_view_scene


def _normalised_scene(seed: int, n: int = 50, **kw):
    scene = random_two_view_scene(np.random.default_rng(seed), n, **kw)
    x1 = scene.camera1.cam_from_img(scene.points1)
    x2 = scene.camera2.cam_from_img(scene.points2)
    return scene, x1, x2


def _unit_pose(pose: Rigid3) -> Rigid3:
    return Rigid3(pose.rotation, pose.translation / np.linalg.norm(pose.translation))


def _same_up_to_scale(A: np.ndarray, B: np.ndarray) -> float:
    a = A / np.linalg.norm(A)
    b = B / np.linalg.norm(B)
    return min(np.abs(a - b).max(), np.abs(a + b).max())


@pytest.mark.parametrize("seed", range(5))
def test_five_point_contains_truth_noise_free(seed: int) -> None:
    scene, x1, x2 = _normalised_scene(seed, 5)
    E_true = essential_from_pose(scene.cam2_from_cam1)
    solutions = essential_5point(x1, x2)
    assert 1 <= len(solutions) <= 10
    assert min(_same_up_to_scale(E, E_true) for E in solutions) < 1e-8
    # every solution satisfies the five constraints and the cubic constraints
    for E in solutions:
        h1 = np.column_stack([x1, np.ones(5)])
        h2 = np.column_stack([x2, np.ones(5)])
        assert np.abs(np.einsum("ni,ij,nj->n", h2, E, h1)).max() < 1e-9
        assert abs(np.linalg.det(E)) < 1e-9
        assert np.abs(2 * E @ E.T @ E - np.trace(E @ E.T) * E).max() < 1e-9


def test_five_point_matches_opencv_solution_set() -> None:
    _, x1, x2 = _normalised_scene(11, 5)
    ours = essential_5point(x1, x2)
    E_cv, _ = cv2.findEssentialMat(x1, x2, np.eye(3), method=cv2.RANSAC, prob=0.999, threshold=1e-3)
    cv_solutions = E_cv.reshape(-1, 3, 3)
    # each OpenCV solution is one of ours (OpenCV returns the same 5-point roots)
    for E in cv_solutions:
        assert min(_same_up_to_scale(E, F) for F in ours) < 1e-6


@pytest.mark.parametrize("seed", range(3))
def test_eight_and_seven_point_noise_free(seed: int) -> None:
    scene, x1, x2 = _normalised_scene(seed, 40)
    K = scene.camera1.calibration_matrix()
    F_true = fundamental_from_essential(essential_from_pose(scene.cam2_from_cam1), K, K)
    F8 = fundamental_8point(scene.points1, scene.points2)
    assert F8 is not None and _same_up_to_scale(F8, F_true) < 1e-8
    assert np.linalg.matrix_rank(F8, tol=1e-10) == 2
    F7 = fundamental_7point(scene.points1[:7], scene.points2[:7])
    assert 1 <= len(F7) <= 3
    assert min(_same_up_to_scale(F, F_true) for F in F7) < 1e-7
    E8 = essential_8point(x1, x2)
    assert E8 is not None and _same_up_to_scale(E8, essential_from_pose(scene.cam2_from_cam1)) < 1e-8


def test_eight_point_from_exactly_eight_points() -> None:
    scene, x1, x2 = _normalised_scene(4, 8)
    K = scene.camera1.calibration_matrix()
    F8 = fundamental_8point(scene.points1, scene.points2)
    assert F8 is not None
    assert _same_up_to_scale(F8, fundamental_from_essential(essential_from_pose(scene.cam2_from_cam1), K, K)) < 1e-7
    E8 = essential_8point(x1, x2)
    assert E8 is not None and _same_up_to_scale(E8, essential_from_pose(scene.cam2_from_cam1)) < 1e-7


def test_eight_point_not_worse_than_opencv_with_noise() -> None:
    errors_ours, errors_cv = [], []
    for seed in range(10):
        scene = random_two_view_scene(np.random.default_rng(seed), 100, noise_px=0.5)
        clean = random_two_view_scene(np.random.default_rng(seed), 100, noise_px=0.0)
        F = fundamental_8point(scene.points1, scene.points2)
        F_cv, _ = cv2.findFundamentalMat(pixels_to_opencv(scene.points1), pixels_to_opencv(scene.points2),
                                         cv2.FM_8POINT)
        # express OpenCV's F in our pixel convention: x_cv = x - 0.5
        T = np.array([[1.0, 0, -0.5], [0, 1.0, -0.5], [0, 0, 1.0]])
        F_cv = T.T @ F_cv @ T
        errors_ours.append(np.median(sampson_distance(F, clean.points1, clean.points2)))
        errors_cv.append(np.median(sampson_distance(F_cv, clean.points1, clean.points2)))
    assert np.mean(errors_ours) <= 1.02 * np.mean(errors_cv) + 1e-9


def test_degenerate_inputs() -> None:
    rng = np.random.default_rng(3)
    # fewer than the minimal set
    with pytest.raises(ValueError, match="at least 8"):
        fundamental_8point(rng.normal(size=(5, 2)), rng.normal(size=(5, 2)))
    with pytest.raises(ValueError, match="exactly 5"):
        essential_5point(rng.normal(size=(6, 2)), rng.normal(size=(6, 2)))
    with pytest.raises(ValueError, match="finite"):
        bad = rng.normal(size=(10, 2))
        bad[3, 0] = np.nan
        fundamental_8point(bad, rng.normal(size=(10, 2)))
    # all points identical: no model
    same = np.ones((10, 2))
    assert fundamental_8point(same, same) is None
    assert fundamental_7point(same[:7], same[:7]) == []
    # collinear points in both images
    t = np.linspace(0, 1, 10)[:, None]
    line = np.hstack([t, 2 * t + 1])
    assert fundamental_8point(line, line * 3) is None
    # a wrong shape
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        sampson_distance(np.eye(3), np.zeros((4, 3)), np.zeros((4, 3)))


def test_all_points_on_a_plane_give_degenerate_8point_system() -> None:
    """A plane makes the 8-point system rank-deficient (a family of F): no silent garbage."""
    scene = random_two_view_scene(np.random.default_rng(5), 60, planar=True)
    F = fundamental_8point(scene.points1, scene.points2)
    assert F is None


@pytest.mark.parametrize("seed", range(4))
def test_decompose_essential_and_cheirality(seed: int) -> None:
    scene, x1, x2 = _normalised_scene(seed, 60)
    truth = _unit_pose(scene.cam2_from_cam1)
    E = essential_from_pose(truth)
    rotations, translations = decompose_essential(E)
    assert len(rotations) == 4
    pose, mask = pose_from_essential(E, x1, x2)
    assert mask.all()
    assert relative_rotation_error_deg(pose.rotation, truth.rotation) < 1e-8
    assert np.abs(pose.translation - truth.translation).max() < 1e-8
    # the other three solutions put points behind a camera
    for R, t in zip(rotations, translations, strict=True):
        if relative_rotation_error_deg(R, truth.rotation) > 1e-6 or np.abs(t - truth.translation).max() > 1e-6:
            assert cheirality_mask(Rigid3(R, t), x1, x2).mean() < 0.5


def test_pose_matches_opencv_recover_pose() -> None:
    scene, x1, x2 = _normalised_scene(21, 80)
    E = essential_from_pose(scene.cam2_from_cam1)
    _, R_cv, t_cv, _ = cv2.recoverPose(E, x1, x2, np.eye(3))
    pose, _ = pose_from_essential(E, x1, x2)
    assert relative_rotation_error_deg(pose.rotation, R_cv) < 1e-8
    assert np.abs(pose.translation - t_cv.ravel()).max() < 1e-8


def test_conversions() -> None:
    scene, _, _ = _normalised_scene(2, 20)
    K = scene.camera1.calibration_matrix()
    E = essential_from_pose(_unit_pose(scene.cam2_from_cam1))
    F = fundamental_from_essential(E, K, K)
    assert _same_up_to_scale(essential_from_fundamental(F, K, K), E) < 1e-10
    assert np.allclose(np.linalg.svd(project_to_essential(E + 1e-3))[1][:2], 1 / np.sqrt(2), atol=1e-12)
    assert np.linalg.matrix_rank(enforce_rank2(np.random.default_rng(0).normal(size=(3, 3))), tol=1e-10) == 2
    e1, e2 = epipoles(F)
    assert np.abs(F @ e1).max() < 1e-10 and np.abs(e2 @ F).max() < 1e-10
    # e1 is the image of camera 2's centre in camera 1
    c2 = scene.cam2_from_world.projection_center()
    img = K @ scene.cam1_from_world.apply(c2)
    assert np.abs(np.cross(img / np.linalg.norm(img), e1)).max() < 1e-8


def test_distances_agree_and_vanish_on_truth() -> None:
    scene = random_two_view_scene(np.random.default_rng(4), 100, noise_px=1.0)
    K = scene.camera1.calibration_matrix()
    F = fundamental_from_essential(essential_from_pose(scene.cam2_from_cam1), K, K)
    s = sampson_distance(F, scene.points1, scene.points2)
    d = symmetric_epipolar_distance(F, scene.points1, scene.points2)
    assert np.all(s >= 0) and np.all(d >= 0)
    # Sampson ≈ geometric error; the symmetric epipolar distance is of the same order
    assert 0.5 < np.median(d / s) < 2.0
    clean = random_two_view_scene(np.random.default_rng(4), 100)
    assert np.max(sampson_distance(F, clean.points1, clean.points2)) < 1e-8


def test_sampson_jacobian_finite_differences() -> None:
    scene = random_two_view_scene(np.random.default_rng(7), 30, noise_px=1.0)
    F = fundamental_8point(scene.points1, scene.points2)
    r, J = sampson_residuals_and_jacobian(F, scene.points1, scene.points2)
    assert np.allclose(np.abs(r), sampson_distance(F, scene.points1, scene.points2))
    h = 1e-7
    for k in range(9):
        dF = np.zeros(9)
        dF[k] = h
        rp, _ = sampson_residuals_and_jacobian(F + dF.reshape(3, 3), scene.points1, scene.points2)
        rm, _ = sampson_residuals_and_jacobian(F - dF.reshape(3, 3), scene.points1, scene.points2)
        assert np.allclose(J[:, k], (rp - rm) / (2 * h), rtol=1e-5, atol=1e-6)


def test_manifold_jacobians_finite_differences() -> None:
    scene, _, _ = _normalised_scene(9, 10)
    pose = _unit_pose(scene.cam2_from_cam1)
    J = essential_jacobian_wrt_pose(pose)
    h = 1e-7
    for k in range(5):
        d = np.zeros(5)
        d[k] = h
        numeric = (essential_from_pose(relative_pose_retract(pose, d))
                   - essential_from_pose(relative_pose_retract(pose, -d))).reshape(9) / (2 * h)
        assert np.allclose(J[:, k], numeric, atol=1e-7)
    K = scene.camera1.calibration_matrix()
    state = orthonormal_from_fundamental(fundamental_from_essential(essential_from_pose(pose), K, K)
                                         + 1e-3 * np.random.default_rng(0).normal(size=(3, 3)))
    JF = fundamental_jacobian_wrt_orthonormal(state)
    for k in range(7):
        d = np.zeros(7)
        d[k] = h
        numeric = (fundamental_from_orthonormal(fundamental_retract(state, d))
                   - fundamental_from_orthonormal(fundamental_retract(state, -d))).reshape(9) / (2 * h)
        assert np.allclose(JF[:, k], numeric, atol=1e-7)


def test_fused_normal_equations_match_dense() -> None:
    scene, x1, x2 = _normalised_scene(12, 40, noise_px=2.0)
    pose = _unit_pose(scene.cam2_from_cam1)
    E = essential_from_pose(pose)
    dE = essential_jacobian_wrt_pose(pose)
    for loss in (RobustLoss("trivial"), RobustLoss("cauchy", 1.0), RobustLoss("huber", 0.5)):
        cost, JtJ, g = sampson_normal_equations(E, dE, np.ascontiguousarray(x1), np.ascontiguousarray(x2),
                                                900.0, loss_code(loss), loss.scale)
        r, JE = sampson_residuals_and_jacobian(E, x1, x2)
        r, J = r * 900.0, JE @ dE * 900.0
        _, w, _ = loss.evaluate(r**2)
        assert np.isclose(cost, loss.cost(r**2), rtol=1e-10)
        assert np.allclose(JtJ, (J * w[:, None]).T @ J, rtol=1e-9, atol=1e-9)
        assert np.allclose(g, J.T @ (w * r), rtol=1e-9, atol=1e-9)


def test_real_eigenvalues_match_numpy() -> None:
    """The Hessenberg QR eigenvalues of the five- and seven-point solvers against LAPACK (numpy)."""
    from photogram.geometry._five_point import real_eigenvalues

    rng = np.random.default_rng(2)
    for trial in range(300):
        n = int(rng.integers(1, 11))
        A = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-3, 3)
        if trial % 3 == 0:
            A = A @ A.T  # real spectrum
        re, im, ok = real_eigenvalues(A)
        assert ok
        ours = re + 1j * im
        ref = np.linalg.eigvals(A).astype(complex)
        scale = max(1.0, np.abs(ref).max())
        assert max(np.min(np.abs(ours - r)) for r in ref) < 1e-10 * scale
        if trial % 3 == 0:
            assert np.all(im == 0.0)
