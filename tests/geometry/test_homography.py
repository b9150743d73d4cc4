"""Tests of photogram.geometry.homography: DLT, errors, refinement, robust estimation, decomposition.

Synthetic planar scenes with known (R, t, n, d), OpenCV as an oracle (findHomography with USAC_MAGSAC,
decomposeHomographyMat), and the Oxford graf/boat pairs with ground-truth homographies.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from photogram.camera.pixels import pixels_from_opencv
from photogram.datasets.strecha import shared_data_dir
from photogram.geometry.homography import (
    HomographyDecomposition,
    HomographyEstimator,
    _sphere_basis,
    _symmetric_normal_equations,
    _symmetric_residuals_and_jacobians,
    decompose_homography,
    estimate_homography,
    homography_condition,
    homography_dlt,
    homography_from_plane,
    homography_problem,
    homography_sampson_error,
    homography_transfer_error,
    normalize_homography_scale,
    pose_from_homography,
    refine_homography,
    select_consistent_solutions,
    select_homography_solutions,
    symmetric_transfer_error,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp
from photogram.robust.losses import RobustLoss, loss_code, robustify
from photogram.robust.ransac import RansacOptions, RefinableEstimator, msac_score

DATA = shared_data_dir() / "oxford-affine-graf-boat"  # $PHOTOGRAM_DATA, else ../shared/data
WIDTH, HEIGHT = 640, 480
K_DEFAULT = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
# photogram pixel (top-left pixel centre at 0.5) from OpenCV pixel (centre at 0): x_ours = T x_cv
T_FROM_OPENCV = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])


# --------------------------------------------------------------------------------------------------
# Synthetic planar scenes
# --------------------------------------------------------------------------------------------------


@dataclass
class PlanarScene:
    K1: np.ndarray
    K2: np.ndarray
    cam2_from_cam1: Rigid3
    normal: np.ndarray  # unit, camera 1, plane nᵀX = d
    distance: float
    x1: np.ndarray  # (N, 2) noise-free pixels
    x2: np.ndarray

    @property
    def H(self) -> np.ndarray:
        return homography_from_plane(self.cam2_from_cam1, self.normal, self.distance, self.K1, self.K2)


def make_scene(seed: int, n: int = 300, rotation_scale: float = 0.15, translation_scale: float = 0.3,
               K1: np.ndarray = K_DEFAULT, K2: np.ndarray = K_DEFAULT) -> PlanarScene:
    """A random plane seen by two cameras; points uniform in image 1, visible in image 2."""
    rng = np.random.default_rng(seed)
    while True:
        R = so3_exp(rng.normal(size=3) * rotation_scale)
        t = rng.normal(size=3) * translation_scale
        normal = np.array([0.0, 0.0, 1.0]) + rng.normal(size=3) * 0.3
        normal /= np.linalg.norm(normal)
        distance = float(rng.uniform(2.0, 5.0))
        px = rng.uniform([0, 0], [WIDTH, HEIGHT], size=(4 * n, 2))
        rays = np.c_[px, np.ones(len(px))] @ np.linalg.inv(K1).T
        X1 = rays * (distance / (rays @ normal))[:, None]
        X2 = X1 @ R.T + t
        with np.errstate(divide="ignore", invalid="ignore"):
            proj = X2 @ K2.T
            x2 = proj[:, :2] / proj[:, 2:]
        ok = (X1[:, 2] > 0) & (X2[:, 2] > 0) & np.all((x2 > 0) & (x2 < [WIDTH, HEIGHT]), axis=1)
        if np.count_nonzero(ok) >= n:
            return PlanarScene(K1, K2, Rigid3(R, t), normal, distance, px[ok][:n], x2[ok][:n])


def corrupt(scene: PlanarScene, seed: int, outlier_ratio: float, sigma: float = 0.5):
    """Noisy observations with a fraction of gross outliers (uniform in image 2); returns y1, y2, outlier mask."""
    rng = np.random.default_rng(1000 + seed)
    n = scene.x1.shape[0]
    outliers = np.zeros(n, dtype=bool)
    outliers[rng.choice(n, round(outlier_ratio * n), replace=False)] = True
    y1 = scene.x1 + rng.normal(size=scene.x1.shape) * sigma
    y2 = scene.x2 + rng.normal(size=scene.x2.shape) * sigma
    y2[outliers] = rng.uniform([0, 0], [WIDTH, HEIGHT], size=(int(outliers.sum()), 2))
    return y1, y2, outliers


def relative_h_error(H_est: np.ndarray, H_true: np.ndarray) -> float:
    a = H_est / np.linalg.norm(H_est)
    b = H_true / np.linalg.norm(H_true)
    if np.sum(a * b) < 0:
        b = -b
    return float(np.max(np.abs(a - b)))


def cv2_homography(y1: np.ndarray, y2: np.ndarray, method: int, threshold: float) -> np.ndarray:
    """cv2.findHomography in the photogram pixel convention (the ±0.5 shift at the OpenCV boundary)."""
    H_cv, _ = cv2.findHomography(y1 - 0.5, y2 - 0.5, method, threshold, maxIters=10000, confidence=0.9999)
    assert H_cv is not None
    return T_FROM_OPENCV @ H_cv @ np.linalg.inv(T_FROM_OPENCV)


def normalised(K: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    rays = np.c_[pixels, np.ones(len(pixels))] @ np.linalg.inv(K).T
    return rays[:, :2] / rays[:, 2:]


# --------------------------------------------------------------------------------------------------
# DLT
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("n", [4, 5, 60])
def test_dlt_recovers_noise_free_homography(seed, n):
    scene = make_scene(seed, n=max(n, 20))
    idx = np.random.default_rng(seed).choice(scene.x1.shape[0], n, replace=False)
    H = homography_dlt(scene.x1[idx], scene.x2[idx])
    assert H is not None
    assert H[2, 2] == pytest.approx(1.0)
    assert relative_h_error(H, scene.H) < 1e-8
    assert np.max(homography_transfer_error(H, scene.x1, scene.x2)) < 1e-6


def test_dlt_degenerate_inputs_give_none():
    square = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])
    H = np.array([[1.1, 0.05, 10.0], [-0.02, 0.95, 5.0], [1e-4, 2e-5, 1.0]])
    image = (np.c_[square, np.ones(4)] @ H.T)
    image = image[:, :2] / image[:, 2:]
    assert homography_dlt(square, image) is not None
    # three collinear points in image 1 (and their images)
    collinear = square.copy()
    collinear[1] = [50.0, 50.0]
    assert homography_dlt(collinear, image) is None
    # collinear in image 2 only
    assert homography_dlt(square, np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [5.0, 0.0]])) is None
    # all points on one line (overdetermined)
    line = np.c_[np.linspace(0, 100, 10), 2 * np.linspace(0, 100, 10) + 3]
    assert homography_dlt(line, line + 1.0) is None
    # duplicate point in a minimal sample
    dup = square.copy()
    dup[3] = dup[0]
    assert homography_dlt(dup, image) is None
    # all points coincident
    same = np.tile([[10.0, 20.0]], (6, 1))
    assert homography_dlt(same, same) is None
    # (nearly) coincident relative to their magnitude, minimal and overdetermined: spread 1e-6 at 1e6
    for n in (4, 6):
        cluster = 1e6 + 1e-6 * np.random.default_rng(n).normal(size=(n, 2))
        assert homography_dlt(cluster, cluster) is None
        assert homography_dlt(square[np.arange(n) % 4] + 1e-3 * np.arange(n)[:, None], cluster) is None
    # fewer than 4 points, NaN, inf
    assert homography_dlt(square[:3], image[:3]) is None
    nan = image.copy()
    nan[2, 0] = np.nan
    assert homography_dlt(square, nan) is None
    inf = square.copy()
    inf[0, 1] = np.inf
    assert homography_dlt(inf, image) is None


def test_dlt_orientation_check_rejects_inconsistent_minimal_samples():
    square = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])
    # Swapping two corners in image 2 turns the square into a "bow tie": some triangles flip, others
    # do not; a homography exists algebraically but it folds the plane (OpenCV rejects it too).
    bow_tie = square[[0, 1, 3, 2]]
    assert homography_dlt(square, bow_tie) is None
    # A mirror image flips all four triangles consistently: accepted (as OpenCV).
    mirror = square * [-1.0, 1.0]
    H = homography_dlt(square, mirror)
    assert H is not None
    assert np.max(homography_transfer_error(H, square, mirror)) < 1e-9


def test_dlt_shape_errors():
    with pytest.raises(ValueError, match="x1"):
        homography_dlt(np.zeros((5, 3)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="same shape"):
        homography_dlt(np.zeros((5, 2)), np.zeros((6, 2)))


def test_normalize_scale_conventions():
    H = np.array([[2.0, 0.0, 1.0], [0.0, 2.0, 3.0], [0.0, 0.0, -2.0]])
    np.testing.assert_allclose(normalize_homography_scale(H), H / -2.0)
    # H[2, 2] = 0: unit Frobenius norm, largest entry positive
    H0 = np.array([[0.0, -3.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    Hn = normalize_homography_scale(H0)
    assert np.linalg.norm(Hn) == pytest.approx(1.0)
    assert Hn[0, 1] > 0


# --------------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------------


def test_transfer_errors_against_explicit_formulas():
    rng = np.random.default_rng(3)
    H = np.array([[1.2, 0.1, 5.0], [-0.05, 0.9, -3.0], [2e-4, -1e-4, 1.0]])
    x1 = rng.uniform(0, 500, size=(50, 2))
    x2 = rng.uniform(0, 500, size=(50, 2))

    def transfer(M, a):
        y = np.c_[a, np.ones(len(a))] @ M.T
        return y[:, :2] / y[:, 2:]

    forward = np.linalg.norm(transfer(H, x1) - x2, axis=1)
    backward = np.linalg.norm(transfer(np.linalg.inv(H), x2) - x1, axis=1)
    np.testing.assert_allclose(homography_transfer_error(H, x1, x2), forward, rtol=1e-12)
    np.testing.assert_allclose(homography_transfer_error(3.0 * H, x1, x2), forward, rtol=1e-12)
    np.testing.assert_allclose(symmetric_transfer_error(H, x1, x2), np.sqrt((forward**2 + backward**2) / 2),
                               rtol=1e-12)
    # exact correspondences: zero; a point mapped to infinity: inf; singular H: inf
    assert np.max(symmetric_transfer_error(H, x1, transfer(H, x1))) < 1e-9
    at_infinity = np.array([[0.0, 0.0]])
    H_inf = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    assert np.isinf(homography_transfer_error(H_inf, at_infinity, at_infinity)[0])
    assert np.all(np.isinf(symmetric_transfer_error(np.zeros((3, 3)), x1, x2)))


# --------------------------------------------------------------------------------------------------
# Refinement
# --------------------------------------------------------------------------------------------------


def test_symmetric_jacobians_match_finite_differences():
    rng = np.random.default_rng(5)
    Hn = np.eye(3) + rng.normal(size=(3, 3)) * 0.1
    p1 = rng.normal(size=(7, 2))
    p2 = rng.normal(size=(7, 2))
    r0, J = _symmetric_residuals_and_jacobians(Hn, p1, p2, 0.7, 1.3)
    assert r0.shape == (7, 4) and J.shape == (7, 4, 9)
    eps = 1e-6
    J_num = np.empty_like(J)
    for k in range(9):
        step = np.zeros(9)
        step[k] = eps
        rp, _ = _symmetric_residuals_and_jacobians(Hn + step.reshape(3, 3), p1, p2, 0.7, 1.3)
        rm, _ = _symmetric_residuals_and_jacobians(Hn - step.reshape(3, 3), p1, p2, 0.7, 1.3)
        J_num[:, :, k] = (rp - rm) / (2 * eps)
    np.testing.assert_allclose(J, J_num, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("loss", [RobustLoss(), RobustLoss("huber", 0.5), RobustLoss("cauchy", 1.0)])
def test_fused_symmetric_normal_equations_equal_the_generic_ones(loss):
    """The fused kernel of the refinement gives the normal equations that robustified residual blocks and
    Jacobians of :func:`_symmetric_residuals_and_jacobians` give (the generic LM's route)."""
    rng = np.random.default_rng(6)
    Hn = np.eye(3) + rng.normal(size=(3, 3)) * 0.1
    p1 = rng.normal(size=(40, 2))
    p2 = rng.normal(size=(40, 2))
    h = Hn.ravel() / np.linalg.norm(Hn)
    Hh = h.reshape(3, 3)
    B = _sphere_basis(h)
    r, J = _symmetric_residuals_and_jacobians(Hh, p1, p2, 0.7, 1.3)
    rr, JJ = robustify(r, J @ B, loss)
    J2 = JJ.reshape(-1, 8)
    cost, JtJ, g = _symmetric_normal_equations(Hh, np.linalg.inv(Hh), B, p1, p2, 0.7, 1.3, loss_code(loss),
                                               loss.scale, True)
    np.testing.assert_allclose(cost, loss.cost(np.einsum("nk,nk->n", r, r)), rtol=1e-12)
    np.testing.assert_allclose(JtJ, J2.T @ J2, rtol=1e-9, atol=1e-9 * np.abs(JtJ).max())
    np.testing.assert_allclose(g, J2.T @ rr.reshape(-1), rtol=1e-9, atol=1e-9 * np.abs(g).max())


@pytest.mark.parametrize("seed", range(3))
def test_refine_recovers_truth_from_perturbed_start(seed):
    scene = make_scene(seed, n=80)
    rng = np.random.default_rng(seed)
    # start: the DLT of 6 correspondences with 2 px noise (a few pixels off over the image)
    H0 = homography_dlt(scene.x1[:6] + rng.normal(size=(6, 2)) * 2.0, scene.x2[:6])
    assert 1.0 < np.mean(homography_transfer_error(H0, scene.x1, scene.x2)) < 50.0
    H = refine_homography(H0, scene.x1, scene.x2)
    assert relative_h_error(H, scene.H) < 1e-8
    # noisy data: the symmetric cost decreases and the estimate gets closer to the truth
    y1, y2, _ = corrupt(scene, seed, 0.0, sigma=0.5)
    H_noisy = refine_homography(H0, y1, y2)
    cost = lambda M: np.sum(symmetric_transfer_error(M, y1, y2) ** 2)  # noqa: E731
    assert cost(H_noisy) < cost(H0)
    assert np.mean(homography_transfer_error(H_noisy, scene.x1, scene.x2)) < \
        np.mean(homography_transfer_error(H0, scene.x1, scene.x2))
    # a robust loss runs too and does not increase its own cost's least-squares counterpart wildly
    H_robust = refine_homography(H0, y1, y2, loss=RobustLoss("cauchy", 1.0))
    assert np.mean(homography_transfer_error(H_robust, scene.x1, scene.x2)) < 1.0


def test_refine_input_errors():
    x = np.random.default_rng(0).uniform(size=(10, 2))
    with pytest.raises(ValueError, match="at least 4"):
        refine_homography(np.eye(3), x[:3], x[:3])
    bad = x.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        refine_homography(np.eye(3), bad, x)
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        refine_homography(np.eye(4), x, x)


# --------------------------------------------------------------------------------------------------
# Robust estimation
# --------------------------------------------------------------------------------------------------


def test_estimator_follows_the_engine_protocol():
    scene = make_scene(0, n=30)
    est = HomographyEstimator(scene.x1, scene.x2)
    assert isinstance(est, RefinableEstimator)
    assert est.sample_size == 4 and est.num_data == 30
    models = est.fit(np.arange(4))
    assert len(models) == 1 and relative_h_error(models[0], scene.H) < 1e-8
    assert est.residuals(models[0]).shape == (30,)
    refined = est.refine(models[0], np.arange(30))
    assert refined is not None and relative_h_error(refined, scene.H) < 1e-8
    est_sym = HomographyEstimator(scene.x1, scene.x2, residual="symmetric")
    assert np.max(est_sym.residuals(scene.H)) < 1e-8
    # the fused numba scorer agrees with msac_score of the residuals, also for a point mapped to infinity
    H_far = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0 / scene.x1[0, 0], 0.0, -1.0]])
    rng = np.random.default_rng(1)
    for e in (est, est_sym):
        for H in (scene.H, scene.H * (1 + rng.normal(size=(3, 3)) * 1e-4), H_far, np.zeros((3, 3))):
            cost, count = e.score(H, 2.0)
            ref_cost, ref_count = msac_score(e.residuals(H), 2.0)
            assert count == ref_count and cost == pytest.approx(ref_cost, rel=1e-9)
    with pytest.raises(ValueError, match="residual"):
        HomographyEstimator(scene.x1, scene.x2, residual="sampson")
    with pytest.raises(ValueError, match="finite"):
        HomographyEstimator(np.full((5, 2), np.nan), np.zeros((5, 2)))


@pytest.mark.parametrize("seed", range(3))
def test_estimate_noise_free(seed):
    scene = make_scene(seed, n=100)
    result = estimate_homography(scene.x1, scene.x2, rng=np.random.default_rng(seed))
    assert result.success and result.message == ""
    assert result.num_inliers == 100 and result.inlier_mask.all()
    assert relative_h_error(result.H, scene.H) < 1e-8


@pytest.mark.parametrize("outlier_ratio", [0.3, 0.5, 0.6])
def test_estimate_accuracy_not_worse_than_opencv_magsac(outlier_ratio):
    """Mean transfer error of the estimate on the clean ground-truth correspondences, vs OpenCV."""
    threshold = 3.0
    ours, theirs = [], []
    for seed in range(10):
        scene = make_scene(seed)
        y1, y2, outliers = corrupt(scene, seed, outlier_ratio)
        result = estimate_homography(y1, y2, RansacOptions(max_error=threshold), np.random.default_rng(seed))
        assert result.success
        clean = ~outliers
        ours.append(np.mean(homography_transfer_error(result.H, scene.x1[clean], scene.x2[clean])))
        H_cv = cv2_homography(y1, y2, cv2.USAC_MAGSAC, threshold)
        theirs.append(np.mean(homography_transfer_error(H_cv, scene.x1[clean], scene.x2[clean])))
        # the inlier set: nearly all clean points, (almost) no outliers
        assert np.count_nonzero(result.inlier_mask & clean) >= 0.97 * np.count_nonzero(clean)
        assert np.count_nonzero(result.inlier_mask & outliers) <= 0.03 * np.count_nonzero(outliers) + 1
        assert ours[-1] <= max(1.05 * theirs[-1], theirs[-1] + 0.05), (seed, ours[-1], theirs[-1])
    print(f"outliers {outlier_ratio:.0%}: mean transfer error ours {np.mean(ours):.4f} px, "
          f"cv2 USAC_MAGSAC {np.mean(theirs):.4f} px")
    assert np.mean(ours) <= 1.05 * np.mean(theirs)


def test_estimate_is_deterministic_for_a_seed():
    scene = make_scene(4)
    y1, y2, _ = corrupt(scene, 4, 0.5)
    a = estimate_homography(y1, y2, rng=np.random.default_rng(7))
    b = estimate_homography(y1, y2, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(a.H, b.H)
    np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)


def test_estimate_excludes_non_finite_rows():
    scene = make_scene(1, n=60)
    x1, x2 = scene.x1.copy(), scene.x2.copy()
    x1[3, 0] = np.nan
    x2[7, 1] = np.inf
    x1[11] = -np.inf
    result = estimate_homography(x1, x2)
    assert result.success
    assert not result.inlier_mask[[3, 7, 11]].any()
    assert result.num_inliers == 57 and result.inlier_mask.shape == (60,)
    assert relative_h_error(result.H, scene.H) < 1e-8


def test_estimate_bad_inputs_give_messages_not_crashes():
    scene = make_scene(2, n=20)
    # fewer than 4 points
    r = estimate_homography(scene.x1[:3], scene.x2[:3])
    assert r.H is None and "at least 4" in r.message and r.inlier_mask.shape == (3,)
    r = estimate_homography(np.zeros((0, 2)), np.zeros((0, 2)))
    assert r.H is None and r.num_inliers == 0
    # only 3 finite rows
    x1 = scene.x1[:6].copy()
    x1[:3] = np.nan
    r = estimate_homography(x1, scene.x2[:6])
    assert r.H is None and "NaN/inf" in r.message
    # all NaN
    r = estimate_homography(np.full((10, 2), np.nan), np.full((10, 2), np.nan))
    assert r.H is None and not r.inlier_mask.any()
    # collinear points
    t = np.linspace(0, 300, 30)
    line = np.c_[t, 0.5 * t + 10]
    r = estimate_homography(line, line * 1.1 + 3)
    assert r.H is None and "collinear" in r.message
    # duplicate points: only 3 distinct
    dup = np.repeat(scene.x1[:3], 5, axis=0)
    r = estimate_homography(dup, np.repeat(scene.x2[:3], 5, axis=0))
    assert r.H is None and "distinct" in r.message
    # pure noise: whatever happens, a well-formed result
    rng = np.random.default_rng(0)
    r = estimate_homography(rng.uniform(0, 100, (30, 2)), rng.uniform(0, 100, (30, 2)),
                            RansacOptions(max_error=0.01, max_iterations=200))
    assert r.inlier_mask.shape == (30,)
    assert (r.H is None) == bool(r.message)
    # shape errors
    with pytest.raises(ValueError, match="same shape"):
        estimate_homography(scene.x1, scene.x2[:10])
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        estimate_homography(np.zeros((10, 3)), np.zeros((10, 3)))


_coordinates = st.one_of(st.integers(-3, 3).map(float), st.floats(-1e6, 1e6),
                         st.sampled_from([np.nan, np.inf, -np.inf, 0.0]))


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(0, 12), st.just(4)), elements=_coordinates))
def test_estimate_and_dlt_never_crash(data):
    """Small, duplicated, collinear, huge or non-finite inputs: a well-formed answer, never an exception."""
    x1, x2 = data[:, :2], data[:, 2:]
    result = estimate_homography(x1, x2, RansacOptions(max_error=1.0, min_iterations=5, max_iterations=50))
    assert result.inlier_mask.shape == (data.shape[0],)
    assert (result.H is None) == bool(result.message)
    assert result.num_inliers == np.count_nonzero(result.inlier_mask)
    if result.H is not None:
        assert result.H.shape == (3, 3) and np.all(np.isfinite(result.H))
        assert result.num_inliers >= 4
    H = homography_dlt(x1, x2)
    assert H is None or (H.shape == (3, 3) and np.all(np.isfinite(H)))


# --------------------------------------------------------------------------------------------------
# Decomposition
# --------------------------------------------------------------------------------------------------


def truth_error(dec: HomographyDecomposition, scene: PlanarScene) -> tuple[float, float, float]:
    return (float(relative_rotation_error_deg(dec.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation)),
            float(np.linalg.norm(dec.cam2_from_cam1.translation - scene.cam2_from_cam1.translation / scene.distance)),
            float(np.linalg.norm(dec.normal - scene.normal)))


def find_truth(decs: list[HomographyDecomposition], scene: PlanarScene, tol_deg: float, tol: float) -> int | None:
    for i, dec in enumerate(decs):
        rot, trans, normal = truth_error(dec, scene)
        if rot < tol_deg and trans < tol and normal < tol:
            return i
    return None


def assert_same_solution_set(decs: list[HomographyDecomposition], Rs, ts, ns, tol: float = 1e-8):
    assert len(decs) == len(Rs)
    unmatched = list(range(len(Rs)))
    for dec in decs:
        match = next((j for j in unmatched
                      if np.abs(dec.cam2_from_cam1.rotation - Rs[j]).max() < tol
                      and np.abs(dec.cam2_from_cam1.translation - ts[j].ravel()).max() < tol
                      and np.abs(dec.normal - ns[j].ravel()).max() < tol), None)
        assert match is not None, f"no OpenCV solution matches {dec}"
        unmatched.remove(match)


@pytest.mark.parametrize("seed", range(6))
def test_decomposition_recovers_truth_and_matches_opencv(seed):
    scene = make_scene(seed, rotation_scale=0.3, translation_scale=0.5)
    H = scene.H
    decs = decompose_homography(H, scene.K1, scene.K2)
    assert len(decs) == 4
    assert find_truth(decs, scene, 1e-6, 1e-9) is not None
    for dec in decs:  # every solution reproduces H
        H_dec = homography_from_plane(dec.cam2_from_cam1, dec.normal, 1.0, scene.K1, scene.K2)
        assert relative_h_error(H_dec, H) < 1e-10
        assert np.linalg.det(dec.cam2_from_cam1.rotation) == pytest.approx(1.0)
        assert np.linalg.norm(dec.normal) == pytest.approx(1.0)
    # OpenCV works in its own pixel convention; the decomposition does not depend on it.
    K_cv = np.linalg.inv(T_FROM_OPENCV) @ scene.K1
    H_cv = np.linalg.inv(T_FROM_OPENCV) @ H @ T_FROM_OPENCV
    _, Rs, ts, ns = cv2.decomposeHomographyMat(H_cv, K_cv)
    assert_same_solution_set(decs, Rs, ts, ns)
    # the sign and scale of H do not matter
    assert_same_solution_set(decompose_homography(-7.0 * H, scene.K1, scene.K2), Rs, ts, ns)


def test_decomposition_with_two_calibrations():
    K2 = np.array([[650.0, 0.0, 300.0], [0.0, 660.0, 250.0], [0.0, 0.0, 1.0]])
    scene = make_scene(11, K2=K2, rotation_scale=0.2, translation_scale=0.4)
    decs = decompose_homography(scene.H, scene.K1, scene.K2)
    assert find_truth(decs, scene, 1e-6, 1e-9) is not None
    G = np.linalg.inv(K2) @ scene.H @ scene.K1
    _, Rs, ts, ns = cv2.decomposeHomographyMat(G, np.eye(3))
    assert_same_solution_set(decs, Rs, ts, ns)


@pytest.mark.parametrize("seed", range(6))
def test_selection_keeps_at_most_two_and_the_truth(seed):
    scene = make_scene(seed, rotation_scale=0.3, translation_scale=0.5)
    decs = decompose_homography(scene.H, scene.K1, scene.K2)
    m1, m2 = normalised(scene.K1, scene.x1), normalised(scene.K2, scene.x2)
    selected = select_homography_solutions(decs, m1, m2)
    assert 1 <= len(selected) <= 2
    assert find_truth(selected, scene, 1e-6, 1e-9) is not None
    # OpenCV's visibility filter keeps a superset-compatible set: our choice passes it too
    Rs = [d.cam2_from_cam1.rotation for d in decs]
    ns = [d.normal.reshape(3, 1) for d in decs]
    keep = cv2.filterHomographyDecompByVisibleRefpoints(
        Rs, ns, m1.reshape(-1, 1, 2).astype(np.float32), m2.reshape(-1, 1, 2).astype(np.float32))
    kept_cv = set(np.asarray(keep).ravel().tolist()) if keep is not None else set()
    for dec in selected:
        assert next(i for i, d in enumerate(decs) if d is dec) in kept_cv
    best = pose_from_homography(scene.H, scene.K1, scene.K2, scene.x1, scene.x2)
    assert best is not None and truth_error(best, scene) == truth_error(selected[0], scene)


@pytest.mark.parametrize("seed", range(3))
def test_pose_from_estimated_homography_end_to_end(seed):
    """Noisy, outlier-ridden matches -> estimate -> decompose -> select: the truth is among the selected."""
    scene = make_scene(seed, rotation_scale=0.3, translation_scale=0.6)
    y1, y2, _ = corrupt(scene, seed, 0.4, sigma=0.3)
    result = estimate_homography(y1, y2, rng=np.random.default_rng(seed))
    inl = result.inlier_mask
    decs = decompose_homography(result.H, scene.K1, scene.K2)
    selected = select_homography_solutions(decs, normalised(scene.K1, y1[inl]), normalised(scene.K2, y2[inl]))
    assert 1 <= len(selected) <= 2
    errors = [truth_error(d, scene) for d in selected]
    assert min(e[0] for e in errors) < 1.0  # degrees
    # noise-free: a DLT homography decomposes to the truth within 1e-6 degrees
    H = homography_dlt(scene.x1, scene.x2)
    decs = decompose_homography(H, scene.K1, scene.K2)
    assert find_truth(decs, scene, 1e-6, 1e-7) is not None


@pytest.mark.parametrize("seed", range(3))
def test_pure_rotation(seed):
    rng = np.random.default_rng(seed)
    R = so3_exp(rng.normal(size=3) * 0.2)
    K2 = np.array([[700.0, 0.0, 330.0], [0.0, 700.0, 235.0], [0.0, 0.0, 1.0]])
    H = K2 @ R @ np.linalg.inv(K_DEFAULT)
    decs = decompose_homography(3.0 * H, K_DEFAULT, K2)
    assert len(decs) == 1 and decs[0].is_pure_rotation
    assert relative_rotation_error_deg(decs[0].cam2_from_cam1.rotation, R) < 1e-6
    np.testing.assert_array_equal(decs[0].cam2_from_cam1.translation, np.zeros(3))
    # OpenCV agrees (a single solution) for the same K
    H_same = K_DEFAULT @ R @ np.linalg.inv(K_DEFAULT)
    n_cv, Rs, _, _ = cv2.decomposeHomographyMat(H_same, K_DEFAULT)
    assert n_cv == 1 and relative_rotation_error_deg(Rs[0], R) < 1e-6
    # estimation from pixels and the convenience function
    x1 = rng.uniform([0, 0], [WIDTH, HEIGHT], size=(100, 2))
    y = np.c_[x1, np.ones(100)] @ H.T
    x2 = y[:, :2] / y[:, 2:]
    result = estimate_homography(x1, x2)
    best = pose_from_homography(result.H, K_DEFAULT, K2, x1, x2)
    assert best is not None and best.is_pure_rotation
    assert relative_rotation_error_deg(best.cam2_from_cam1.rotation, R) < 1e-6
    assert np.linalg.norm(best.cam2_from_cam1.translation) < 1e-12


def test_decomposition_bad_inputs():
    assert decompose_homography(np.zeros((3, 3)), np.eye(3), np.eye(3)) == []
    assert decompose_homography(np.full((3, 3), np.nan), np.eye(3), np.eye(3)) == []
    rank2 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    assert decompose_homography(rank2, np.eye(3), np.eye(3)) == []
    with pytest.raises(ValueError, match="K1"):
        decompose_homography(np.eye(3), np.zeros((3, 3)), np.eye(3))
    with pytest.raises(ValueError, match="min_valid_fraction"):
        select_homography_solutions([], np.zeros((3, 2)), np.zeros((3, 2)), min_valid_fraction=0.0)
    assert select_homography_solutions(decompose_homography(np.diag([1.2, 1.0, 0.8]), np.eye(3), np.eye(3)),
                                       np.full((4, 2), np.nan), np.zeros((4, 2))) == []


def test_decomposition_noise_free_to_1e8_over_many_scenes():
    """Noise-free: one of the solutions equals the true (R, t/d, n) to 1e-8 (matrix entries) in every scene."""
    worst = 0.0
    for seed in range(200):
        scene = make_scene(seed, n=20, rotation_scale=0.4, translation_scale=0.6)
        decs = decompose_homography(scene.H, scene.K1, scene.K2)
        assert len(decs) == 4
        t_true = scene.cam2_from_cam1.translation / scene.distance
        errors = [max(np.abs(d.cam2_from_cam1.rotation - scene.cam2_from_cam1.rotation).max(),
                      np.abs(d.cam2_from_cam1.translation - t_true).max(), np.abs(d.normal - scene.normal).max())
                  for d in decs]
        worst = max(worst, min(errors))
    assert worst < 1e-8


def make_views(seed: int, num_views: int = 3, n: int = 150):
    """A plane seen by ``num_views`` cameras, camera 1 at the origin: (normal, d, poses cam_k_from_cam1, pixels)."""
    rng = np.random.default_rng(seed)
    while True:
        normal = np.array([0.0, 0.0, 1.0]) + rng.normal(size=3) * 0.35
        normal /= np.linalg.norm(normal)
        if normal[2] < 0.5:  # seen at more than 60° from fronto-parallel: grazing, drawn again
            continue
        distance = float(rng.uniform(2.0, 5.0))
        poses = [Rigid3(so3_exp(rng.normal(size=3) * 0.25), rng.normal(size=3) * 0.5) for _ in range(num_views - 1)]
        px = rng.uniform([0, 0], [WIDTH, HEIGHT], size=(6 * n, 2))
        rays = np.c_[px, np.ones(len(px))] @ np.linalg.inv(K_DEFAULT).T
        X1 = rays * (distance / (rays @ normal))[:, None]
        ok = X1[:, 2] > 0
        pixels = [px]
        for pose in poses:
            Xk = pose.apply(X1)
            with np.errstate(divide="ignore", invalid="ignore"):
                xk = (Xk @ K_DEFAULT.T)[:, :2] / Xk[:, 2:]
            ok &= (Xk[:, 2] > 0) & np.all((xk > 0) & (xk < [WIDTH, HEIGHT]), axis=1)
            pixels.append(xk)
        if np.count_nonzero(ok) >= n:
            return normal, distance, poses, [p[ok][:n] for p in pixels]


def closest_to_truth(decs: list[HomographyDecomposition], pose: Rigid3, normal: np.ndarray, distance: float) -> int:
    errors = [np.abs(d.cam2_from_cam1.rotation - pose.rotation).max() + np.linalg.norm(d.normal - normal)
              + np.linalg.norm(d.cam2_from_cam1.translation - pose.translation / distance) for d in decs]
    return int(np.argmin(errors))


def test_selected_solution_is_the_true_one_with_noise():
    """σ = 0.5 px, 200 random planar scenes of three views: H estimated from noisy matches, decomposed,
    the valid solutions selected; the consistent choice over the views (1→2, 1→3) is the true solution (the
    decomposition nearest to the truth) in ≥ 99 % of trials. Two views alone leave a genuine two-fold
    ambiguity (both solutions reproduce H); the visibility test plus the fronto-parallel tie-break are
    reported and must stay clearly better than chance."""
    trials, two_view_hits, multi_view_hits, normal_errors = 200, 0, 0, []
    for seed in range(trials):
        normal, distance, poses, pixels = make_views(seed)
        rng = np.random.default_rng(10_000 + seed)
        noisy = [p + rng.normal(size=p.shape) * 0.5 for p in pixels]
        sets, truth = [], []
        for k, pose in enumerate(poses, start=1):
            result = estimate_homography(noisy[0], noisy[k], RansacOptions(max_error=3.0), rng)
            decs = decompose_homography(result.H, K_DEFAULT, K_DEFAULT)
            selected = select_homography_solutions(decs, normalised(K_DEFAULT, noisy[0]),
                                                   normalised(K_DEFAULT, noisy[k]))
            assert selected
            sets.append(selected)
            truth.append(decs[closest_to_truth(decs, pose, normal, distance)])
        two_view_hits += sets[0][0] is truth[0]
        chosen, plane = select_consistent_solutions(sets)
        multi_view_hits += all(c is t for c, t in zip(chosen, truth, strict=True))
        normal_errors.append(np.degrees(np.arccos(min(1.0, plane @ normal))))
    print(f"true solution selected: two views {two_view_hits / trials:.1%}, "
          f"three views {multi_view_hits / trials:.1%}; "
          f"median plane-normal error {np.median(normal_errors):.2f} deg")
    assert np.median(normal_errors) < 2.0
    assert multi_view_hits >= 0.99 * trials
    assert two_view_hits >= 0.8 * trials


def test_consistent_selection_edge_cases():
    scene = make_scene(3, rotation_scale=0.3, translation_scale=0.5)
    decs = select_homography_solutions(decompose_homography(scene.H, scene.K1, scene.K2),
                                       normalised(scene.K1, scene.x1), normalised(scene.K2, scene.x2))
    rotation = HomographyDecomposition(Rigid3(so3_exp(np.array([0.1, 0.0, 0.0])), np.zeros(3)))
    chosen, normal = select_consistent_solutions([decs, [], [rotation]])
    assert chosen[0] is decs[0] and chosen[1] is None and chosen[2] is rotation
    assert normal is not None and np.linalg.norm(normal) == pytest.approx(1.0)
    chosen, normal = select_consistent_solutions([[rotation], []])
    assert chosen == [rotation, None] and normal is None


def test_sampson_error_against_the_gold_standard():
    """The Sampson error approximates the 4-D distance to the variety (both images corrected), found here
    by direct minimisation over the corrected point x̂1: min ‖x1 − x̂1‖² + ‖x2 − H x̂1‖²."""
    from scipy.optimize import least_squares

    scene = make_scene(4, n=30, rotation_scale=0.3, translation_scale=0.5)
    rng = np.random.default_rng(4)
    y1 = scene.x1 + rng.normal(size=scene.x1.shape) * 1.0
    y2 = scene.x2 + rng.normal(size=scene.x2.shape) * 1.0
    sampson = homography_sampson_error(scene.H, y1, y2)
    for i in range(len(y1)):
        res = least_squares(lambda p, i=i: np.r_[y1[i] - p, y2[i] - transferred(scene.H, p[None])[0]], y1[i],
                            xtol=1e-12, ftol=1e-12)
        assert sampson[i] == pytest.approx(np.linalg.norm(res.fun), rel=1e-2, abs=1e-4)
    np.testing.assert_allclose(homography_sampson_error(-3.0 * scene.H, y1, y2), sampson, rtol=1e-12)
    assert np.max(homography_sampson_error(scene.H, scene.x1, scene.x2)) < 1e-8
    assert np.all(np.isinf(homography_sampson_error(np.zeros((3, 3)), y1, y2)))


def test_homography_problem_messages():
    size = (800, 640)
    H = np.array([[0.9, 0.1, 20.0], [-0.05, 1.1, -8.0], [1e-4, -5e-5, 1.0]])
    assert homography_problem(H, size, size) == ""
    shifted = np.array([[1.0, 0.0, 500.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert homography_condition(shifted) > 1e5  # in pixels the translation dominates
    assert homography_condition(shifted, *(np.diag([2 / 800, 2 / 640, 1.0]),) * 2) < 10
    assert "NaN" in homography_problem(np.full((3, 3), np.nan))
    assert "zero" in homography_problem(np.zeros((3, 3)))
    rank2 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1e-3, 1e-9]])
    assert "near-singular" in homography_problem(rank2, size, size)
    horizon = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.004, -1.0]])  # w = 0 at y = 250
    assert "infinity" in homography_problem(horizon, size)
    with pytest.raises(ValueError, match="image size"):
        homography_problem(H, (0, 640))


def test_estimate_nearly_collinear_inliers_give_a_message():
    rng = np.random.default_rng(7)
    t = rng.uniform(0, 400, 60)
    line = np.c_[t, 0.5 * t + 10] + rng.normal(size=(60, 2)) * 1e-3  # 1e-3 px off a 400 px line
    result = estimate_homography(line, 1.1 * line + 3, RansacOptions(max_error=1.0))
    assert result.H is None and "collinear" in result.message


# --------------------------------------------------------------------------------------------------
# Real data: Oxford graf and boat, img1 -> img2, with ground-truth homographies
# --------------------------------------------------------------------------------------------------


def sift_matches(path1: Path, path2: Path) -> tuple[np.ndarray, np.ndarray]:
    """SIFT + ratio test 0.8; keypoints converted from OpenCV to photogram pixels (+0.5)."""
    img1 = cv2.imread(str(path1), cv2.IMREAD_GRAYSCALE)
    img2 = cv2.imread(str(path2), cv2.IMREAD_GRAYSCALE)
    assert img1 is not None and img2 is not None
    sift = cv2.SIFT_create(nfeatures=4000)
    kp1, desc1 = sift.detectAndCompute(img1, None)
    kp2, desc2 = sift.detectAndCompute(img2, None)
    knn = cv2.BFMatcher(cv2.NORM_L2).knnMatch(desc1, desc2, k=2)
    good = [m[0] for m in knn if len(m) == 2 and m[0].distance < 0.8 * m[1].distance]
    x1 = pixels_from_opencv(np.array([kp1[m.queryIdx].pt for m in good]))
    x2 = pixels_from_opencv(np.array([kp2[m.trainIdx].pt for m in good]))
    return x1, x2


def transferred(H: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = np.c_[x, np.ones(len(x))] @ H.T
    return y[:, :2] / y[:, 2:]


@pytest.mark.slow
@pytest.mark.parametrize(("sequence", "ext"), [("graf", "ppm"), ("boat", "pgm")])
def test_oxford_pairs_against_ground_truth(sequence, ext):
    folder = DATA / sequence
    if not (folder / "H1to2p").exists():
        pytest.skip(f"Oxford affine data not found at {folder} (see ../shared/data/INDEX.md)")
    x1, x2 = sift_matches(folder / f"img1.{ext}", folder / f"img2.{ext}")
    # The ground truth is in the OpenCV-like convention (top-left pixel centre at 0; it fits the matches
    # better that way, checked below); H_ours = T H_gt T⁻¹ with T the +0.5 shift.
    H_gt_file = np.loadtxt(folder / "H1to2p")
    H_gt = T_FROM_OPENCV @ H_gt_file @ np.linalg.inv(T_FROM_OPENCV)

    result = estimate_homography(x1, x2, RansacOptions(max_error=4.0), np.random.default_rng(0))
    assert result.success
    inl = result.inlier_mask
    assert result.num_inliers > 0.5 * len(x1)
    H_cv = cv2_homography(x1, x2, cv2.USAC_MAGSAC, 4.0)

    ours = np.median(np.linalg.norm(transferred(result.H, x1[inl]) - transferred(H_gt, x1[inl]), axis=1))
    theirs = np.median(np.linalg.norm(transferred(H_cv, x1[inl]) - transferred(H_gt, x1[inl]), axis=1))
    gt_on_matches = np.median(homography_transfer_error(H_gt, x1[inl], x2[inl]))
    gt_unshifted = np.median(homography_transfer_error(H_gt_file, x1[inl], x2[inl]))
    print(f"{sequence} img1->img2: {len(x1)} matches, {result.num_inliers} inliers; median |H x - H_gt x| "
          f"ours {ours:.3f} px, cv2 USAC_MAGSAC {theirs:.3f} px; median GT transfer error on the inliers "
          f"{gt_on_matches:.3f} px ({gt_unshifted:.3f} px without the 0.5 shift)")
    assert ours < 1.5
    assert ours <= max(1.05 * theirs, theirs + 0.05)
    assert gt_on_matches < gt_unshifted  # the half-pixel conversion of the GT is the right one
