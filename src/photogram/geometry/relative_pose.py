"""Robust relative pose (essential matrix) and fundamental matrix estimation.

Both run on the generic LO-MSAC engine (:mod:`photogram.robust.ransac`) and finish with a nonlinear
refinement of the Sampson error on the inliers, which is what brings the accuracy of PoseLib
(Larsson et al., https://github.com/PoseLib/PoseLib) over a plain RANSAC + linear fit:

* calibrated: 5-point minimal solver on normalised coordinates, each solution decomposed into the
  pose that puts the sample in front of both cameras; the model is the pose ``cam2_from_cam1``
  (‖t‖ = 1) and refinement is on its 5-dof manifold (R·exp(δω), t on the unit sphere);
* uncalibrated: 7-point minimal solver, 8-point non-minimal refit, refinement on the orthonormal
  (Bartoli–Sturm) 7-dof representation of F.

Residuals are Sampson distances in pixels (normalised distances times the mean focal length for the
calibrated case, as PoseLib does).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from photogram.camera import Camera
from photogram.geometry._five_point import PRODUCT, five_point_essentials
from photogram.geometry._small_linalg import gather_sample
from photogram.geometry.epipolar import (
    CUBIC_FROM_SAMPLES,
    ESSENTIAL_W,
    cheirality_mask,
    essential_decompositions,
    essential_from_pose,
    essential_jacobian_wrt_pose,
    fundamental_8point,
    fundamental_and_jacobian,
    fundamental_from_essential,
    fundamental_from_orthonormal,
    fundamental_retract,
    orthonormal_from_fundamental,
    pose_from_essential,
    poses_from_essentials,
    relative_pose_retract,
    sampson_abs,
    sampson_cost,
    sampson_msac,
    sampson_normal_equations,
    seven_point,
)
from photogram.geometry.homography import estimate_homography
from photogram.geometry.normalization import check_points2d
from photogram.geometry.rigid import Rigid3
from photogram.optim.dense_lm import LMOptions, levenberg_marquardt_normal
from photogram.robust.losses import RobustLoss, loss_code
from photogram.robust.ransac import RansacOptions, ransac

DEFAULT_MAX_ERROR_PX = 1.0


@njit(cache=True)
def _essential_of(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    E = np.empty((3, 3))
    for j in range(3):
        E[0, j] = -t[2] * R[1, j] + t[1] * R[2, j]
        E[1, j] = t[2] * R[0, j] - t[0] * R[2, j]
        E[2, j] = -t[1] * R[0, j] + t[0] * R[1, j]
    return E


@njit(cache=True)
def _essential_search(x1: np.ndarray, x2: np.ndarray, samples: np.ndarray, row: int, index: int, best_score: float,
                      scale: float, max_error: float, table: np.ndarray, W: np.ndarray
                      ) -> tuple[int, int, np.ndarray, np.ndarray, float, int]:
    """The compiled RANSAC loop of :class:`EssentialEstimator` (:meth:`EssentialEstimator.search`): for
    each (5,) row of ``samples`` from ``row`` on, the five-point essentials, their poses with the sample
    in front, and the MSAC cost of each; stops at the first cost below ``best_score``.

    The models of a row are the decompositions 4k + d (d as in
    :func:`~photogram.geometry.epipolar.essential_decompositions`) of its essentials E_k that put the
    sample in front of both cameras, as :meth:`EssentialEstimator.fit` lists them. E_k itself is scored
    first (the Sampson error does not depend on the sign or scale of E, so this is the cost of its
    poses up to rounding): only an E that can beat ``best_score`` is decomposed (an SVD and the
    cheirality tests, which cost more than the five-point solve).

    Returns:
        (row, model index 4k + d, R (3, 3), t (3,), MSAC cost, inliers); (B, 0, I, 0, inf, 0) when no
        model beats ``best_score``.
    """
    s1 = np.empty((5, 2))
    s2 = np.empty((5, 2))
    for r in range(row, samples.shape[0]):
        gather_sample(x1, x2, samples[r], s1, s2)
        essentials = five_point_essentials(s1, s2, table)
        first = index if r == row else 0
        for k in range(first // 4, essentials.shape[0]):
            bound, _ = sampson_msac(essentials[k], x1, x2, scale, max_error)
            if bound >= best_score * (1.0 + 1e-6) + 1e-12:  # no pose of this E beats the best
                continue
            rotations, translations, valid = essential_decompositions(essentials[k], s1, s2, W)
            for d in range(first - 4 * k if 4 * k < first else 0, 4):
                if not valid[d]:
                    continue
                score, count = sampson_msac(_essential_of(rotations[d], translations[d]), x1, x2, scale, max_error)
                if score < best_score:
                    return r, 4 * k + d, rotations[d].copy(), translations[d].copy(), score, count
    return samples.shape[0], 0, np.eye(3), np.zeros(3), np.inf, 0


@njit(cache=True)
def _fundamental_search(x1: np.ndarray, x2: np.ndarray, samples: np.ndarray, row: int, index: int,
                        best_score: float, max_error: float, cubic_from_samples: np.ndarray
                        ) -> tuple[int, int, np.ndarray, float, int]:
    """The compiled RANSAC loop of :class:`FundamentalEstimator` (:meth:`FundamentalEstimator.search`):
    seven-point fundamentals of each (7,) row of ``samples`` from ``row`` on, scored by MSAC on the
    Sampson error (pixels); stops at the first cost below ``best_score``.

    Returns:
        (row, model index, F (3, 3), MSAC cost, inliers); (B, 0, 0, inf, 0) when none beats it.
    """
    s1 = np.empty((7, 2))
    s2 = np.empty((7, 2))
    for r in range(row, samples.shape[0]):
        gather_sample(x1, x2, samples[r], s1, s2)
        models = seven_point(s1, s2, cubic_from_samples)
        for m in range(index if r == row else 0, models.shape[0]):
            score, count = sampson_msac(models[m], x1, x2, 1.0, max_error)
            if score < best_score:
                return r, m, models[m].copy(), score, count
    return samples.shape[0], 0, np.zeros((3, 3)), np.inf, 0


class EssentialEstimator:
    """Relative pose from normalised correspondences, for :func:`~photogram.robust.ransac.ransac`.

    Models are :class:`Rigid3` ``cam2_from_cam1`` with unit translation.

    Args:
        x1, x2: (N, 2) normalised image coordinates.
        error_scale: pixels per normalised unit (the mean focal length), so residuals are in pixels.
        max_error: the RANSAC threshold in pixels (the scale of the truncated loss in LO).
    """

    sample_size = 5

    def __init__(self, x1: np.ndarray, x2: np.ndarray, error_scale: float, max_error: float) -> None:
        self.x1 = np.ascontiguousarray(x1, dtype=np.float64)
        self.x2 = np.ascontiguousarray(x2, dtype=np.float64)
        self.num_data = len(self.x1)
        self.error_scale = float(error_scale)
        self.max_error = float(max_error)

    def fit(self, sample: np.ndarray) -> list[Rigid3]:
        s1, s2 = self.x1[sample], self.x2[sample]
        essentials = five_point_essentials(s1, s2, PRODUCT)
        if len(essentials) == 0:
            return []
        rotations, translations = poses_from_essentials(essentials, s1, s2, ESSENTIAL_W)
        return [Rigid3.from_trusted(R, t) for R, t in zip(rotations, translations, strict=True)]

    def residuals(self, model: Rigid3) -> np.ndarray:
        E = _essential_of(model.rotation, model.translation)
        return sampson_abs(E, self.x1, self.x2) * self.error_scale

    def score(self, model: Rigid3, max_error: float) -> tuple[float, int]:
        E = _essential_of(model.rotation, model.translation)
        return sampson_msac(E, self.x1, self.x2, self.error_scale, max_error)

    def search(self, samples: np.ndarray, row: int, index: int, best_score: float,
               max_error: float) -> tuple[int, int, Rigid3 | None, float, int]:
        """The compiled fit + score loop over a block of samples (the ``SearchingEstimator`` protocol)."""
        r, m, R, t, score, count = _essential_search(self.x1, self.x2, samples, row, index, float(best_score),
                                                     self.error_scale, float(max_error), PRODUCT, ESSENTIAL_W)
        if r >= len(samples):
            return r, 0, None, math.inf, 0
        return r, m, Rigid3.from_trusted(R, t), score, count

    def refine(self, model: Rigid3, inliers: np.ndarray) -> Rigid3 | None:
        x1, x2 = self.x1[inliers], self.x2[inliers]
        # LO only has to rank models: a loose tolerance; the final refinement converges fully.
        refined = refine_relative_pose(model, x1, x2, RobustLoss("truncated", self.max_error), self.error_scale,
                                       LMOptions(max_iterations=25, function_tolerance=1e-6))
        return choose_pose_by_cheirality(refined, x1, x2)


class FundamentalEstimator:
    """Fundamental matrix from pixel correspondences: 7-point samples, 8-point + nonlinear refit.

    Args:
        x1, x2: (N, 2) pixels (undistorted).
        max_error: RANSAC threshold in pixels (scale of the truncated loss in LO).
    """

    sample_size = 7

    def __init__(self, x1: np.ndarray, x2: np.ndarray, max_error: float) -> None:
        self.x1 = np.ascontiguousarray(x1, dtype=np.float64)
        self.x2 = np.ascontiguousarray(x2, dtype=np.float64)
        self.num_data = len(self.x1)
        self.max_error = float(max_error)

    def fit(self, sample: np.ndarray) -> list[np.ndarray]:
        return list(seven_point(self.x1[sample], self.x2[sample], CUBIC_FROM_SAMPLES))

    def residuals(self, model: np.ndarray) -> np.ndarray:
        return sampson_abs(np.ascontiguousarray(model), self.x1, self.x2)

    def score(self, model: np.ndarray, max_error: float) -> tuple[float, int]:
        return sampson_msac(np.ascontiguousarray(model), self.x1, self.x2, 1.0, max_error)

    def search(self, samples: np.ndarray, row: int, index: int, best_score: float,
               max_error: float) -> tuple[int, int, np.ndarray | None, float, int]:
        """The compiled fit + score loop over a block of samples (the ``SearchingEstimator`` protocol)."""
        r, m, F, score, count = _fundamental_search(self.x1, self.x2, samples, row, index, float(best_score),
                                                    float(max_error), CUBIC_FROM_SAMPLES)
        if r >= len(samples):
            return r, 0, None, math.inf, 0
        return r, m, F, score, count

    def refine(self, model: np.ndarray, inliers: np.ndarray) -> np.ndarray | None:
        if len(inliers) < 8:
            return None
        F = fundamental_8point(self.x1[inliers], self.x2[inliers])
        if F is None:
            return None
        return refine_fundamental(F, self.x1[inliers], self.x2[inliers], RobustLoss("truncated", self.max_error),
                                  LMOptions(max_iterations=10))


# --------------------------------------------------------------------------------------------------
# Nonlinear refinement
# --------------------------------------------------------------------------------------------------

def choose_pose_by_cheirality(cam2_from_cam1: Rigid3, x1: np.ndarray, x2: np.ndarray) -> Rigid3:
    """Among the four poses with the same essential matrix (±t, and R twisted by π about t), the one
    that puts most of the (inlier) correspondences in front of both cameras. The Sampson error cannot
    tell them apart, so refinement or a contaminated minimal sample may leave the wrong one."""
    pose, _ = pose_from_essential(essential_from_pose(cam2_from_cam1), x1, x2)
    return pose

def refine_relative_pose(cam2_from_cam1: Rigid3, x1: np.ndarray, x2: np.ndarray, loss: RobustLoss | None = None,
                         error_scale: float = 1.0, options: LMOptions | None = None) -> Rigid3:
    """Minimise the robustified Sampson error of E = [t]ₓR over the 5-dof relative pose.

    Args:
        cam2_from_cam1: initial pose (translation is normalised to unit length).
        x1, x2: (N, 2) normalised coordinates.
        loss: robust loss, its scale in the units of ``error_scale`` × normalised distance (pixels).
        error_scale: multiplies the residuals (use the focal length to work in pixels).
        options: LM stopping rules.
    Returns:
        The refined pose, ‖t‖ = 1; the initial one when refinement cannot decrease the cost.
    """
    a = check_points2d(x1, "x1")
    b = check_points2d(x2, "x2")
    t = cam2_from_cam1.translation
    if np.linalg.norm(t) == 0:
        raise ValueError("refine_relative_pose: the translation must be non-zero (pure rotation has no E)")
    pose = Rigid3(cam2_from_cam1.rotation, t / np.linalg.norm(t))

    loss = loss or RobustLoss()
    code, loss_scale = loss_code(loss), loss.scale
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)

    def normal_equations(p: Rigid3) -> tuple[float, np.ndarray, np.ndarray]:
        return sampson_normal_equations(_essential_of(p.rotation, p.translation), essential_jacobian_wrt_pose(p),
                                        a, b, error_scale, code, loss_scale)

    def cost_only(p: Rigid3) -> float:
        return sampson_cost(_essential_of(p.rotation, p.translation), a, b, error_scale, code, loss_scale)

    return levenberg_marquardt_normal(normal_equations, cost_only, pose, relative_pose_retract, options).x


def refine_fundamental(F: np.ndarray, x1: np.ndarray, x2: np.ndarray, loss: RobustLoss | None = None,
                       options: LMOptions | None = None) -> np.ndarray:
    """Minimise the robustified Sampson error over rank-2 fundamental matrices (7 dof).

    Args:
        F: (3, 3) initial fundamental matrix (pixels).
        x1, x2: (N, 2) pixel correspondences.
    Returns:
        (3, 3) refined F, rank 2, unit Frobenius norm.
    """
    a = check_points2d(x1, "x1")
    b = check_points2d(x2, "x2")
    state0 = orthonormal_from_fundamental(np.asarray(F, dtype=np.float64))

    loss = loss or RobustLoss()
    code, loss_scale = loss_code(loss), loss.scale
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)

    def normal_equations(state: tuple[np.ndarray, np.ndarray, float]) -> tuple[float, np.ndarray, np.ndarray]:
        return sampson_normal_equations(*fundamental_and_jacobian(*state), a, b, 1.0, code, loss_scale)

    def cost_only(state: tuple[np.ndarray, np.ndarray, float]) -> float:
        return sampson_cost(fundamental_from_orthonormal(state), a, b, 1.0, code, loss_scale)

    result = levenberg_marquardt_normal(normal_equations, cost_only, state0, fundamental_retract, options)
    F_out = fundamental_from_orthonormal(result.x)
    return F_out / np.linalg.norm(F_out)


# --------------------------------------------------------------------------------------------------
# High-level estimation
# --------------------------------------------------------------------------------------------------

@dataclass
class RelativePoseResult:
    """Outcome of :func:`estimate_relative_pose`.

    Attributes:
        cam2_from_cam1: relative pose with ‖t‖ = 1, or None on failure.
        essential_matrix: (3, 3) E = [t]ₓR, or None.
        inlier_mask: (N,) bool over the input correspondences: Sampson error below the threshold and
            the triangulated point in front of both cameras.
        num_iterations: RANSAC samples drawn.
        message: why estimation failed, empty on success.
    """

    cam2_from_cam1: Rigid3 | None
    essential_matrix: np.ndarray | None
    inlier_mask: np.ndarray
    num_iterations: int = 0
    message: str = ""

    @property
    def success(self) -> bool:
        return self.cam2_from_cam1 is not None

    @property
    def num_inliers(self) -> int:
        return int(np.count_nonzero(self.inlier_mask))


@dataclass
class FundamentalResult:
    """Outcome of :func:`estimate_fundamental`: F (pixels) or None, inliers, iterations, message."""

    fundamental_matrix: np.ndarray | None
    inlier_mask: np.ndarray
    num_iterations: int = 0
    message: str = ""

    @property
    def success(self) -> bool:
        return self.fundamental_matrix is not None

    @property
    def num_inliers(self) -> int:
        return int(np.count_nonzero(self.inlier_mask))


def _finite_rows(points1: np.ndarray, points2: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = check_points2d(points1, "points1")
    b = check_points2d(points2, "points2")
    if a.shape != b.shape:
        raise ValueError(f"{what}: points1 and points2 must have the same shape, got {a.shape} and {b.shape}")
    finite = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    if not np.all(finite):
        warnings.warn(f"{what}: ignoring {np.count_nonzero(~finite)} correspondences with NaN/inf coordinates",
                      RuntimeWarning, stacklevel=3)
    return a, b, finite


@dataclass(frozen=True)
class RelativePoseOptions:
    """Options of :func:`estimate_relative_pose`.

    Attributes:
        ransac: engine options; ``max_error`` is the Sampson threshold in pixels.
        refine: finish with a robust nonlinear refinement on the inliers.
        refine_loss: loss of the final refinement (scale in pixels).
    """

    ransac: RansacOptions = field(default_factory=lambda: RansacOptions(max_error=DEFAULT_MAX_ERROR_PX,
                                                                        min_iterations=100))
    refine: bool = True
    refine_loss: RobustLoss = field(default_factory=lambda: RobustLoss("cauchy", 1.0))


def estimate_relative_pose(points1: np.ndarray, points2: np.ndarray, camera1: Camera, camera2: Camera,
                           options: RelativePoseOptions | None = None,
                           rng: np.random.Generator | None = None) -> RelativePoseResult:
    """Calibrated relative pose (essential matrix) from pixel correspondences.

    LO-MSAC with the 5-point solver, then a Cauchy-robust refinement of the Sampson error on the
    inliers, then the inliers re-selected with the threshold and the cheirality check.

    Args:
        points1, points2: (N, 2) matched keypoints in pixels (COLMAP convention), distorted.
        camera1, camera2: the cameras (intrinsics and distortion) of the two images.
        options: thresholds; default threshold 1 px.
        rng: seeded generator (default seed 0).
    Returns:
        A :class:`RelativePoseResult`; failure (too few correspondences, no model) gives
        ``cam2_from_cam1=None`` and a message.
    """
    options = options or RelativePoseOptions()
    rng = rng if rng is not None else np.random.default_rng(0)
    a, b, finite = _finite_rows(points1, points2, "estimate_relative_pose")
    mask = np.zeros(len(a), dtype=bool)
    idx = np.flatnonzero(finite)
    if len(idx) < 5:
        return RelativePoseResult(None, None, mask, 0, f"{len(idx)} finite correspondences, need at least 5")
    x1 = camera1.cam_from_img(a[idx])
    x2 = camera2.cam_from_img(b[idx])
    ok = np.all(np.isfinite(x1), axis=1) & np.all(np.isfinite(x2), axis=1)
    idx, x1, x2 = idx[ok], x1[ok], x2[ok]
    scale = 0.5 * (camera1.focal_length + camera2.focal_length)
    max_error = options.ransac.max_error
    estimator = EssentialEstimator(x1, x2, scale, max_error)
    result = ransac(estimator, options.ransac, rng)
    if result.model is None:
        return RelativePoseResult(None, None, mask, result.num_iterations, result.message)
    pose = result.model
    if options.refine:
        inl = np.flatnonzero(result.inlier_mask)
        pose = refine_relative_pose(pose, x1[inl], x2[inl], options.refine_loss, scale, LMOptions(max_iterations=50))
        pose = choose_pose_by_cheirality(pose, x1[inl], x2[inl])
    residuals = estimator.residuals(pose)
    inliers = (residuals < max_error) & cheirality_mask(pose, x1, x2)
    mask[idx[inliers]] = True
    return RelativePoseResult(pose, essential_from_pose(pose), mask, result.num_iterations)


def estimate_fundamental(points1: np.ndarray, points2: np.ndarray, options: RansacOptions | None = None,
                         rng: np.random.Generator | None = None, refine: bool = True,
                         check_degeneracy: bool = True, max_h_inlier_ratio: float = 0.9) -> FundamentalResult:
    """Fundamental matrix from pixel correspondences (LO-MSAC over 7-point samples, 8-point refits,
    final Cauchy-robust refinement of the Sampson error on the inliers).

    When one homography explains the inliers (a planar scene, or a camera that only rotates), F is not
    determined by the data (H&Z §11.9: a family of solutions F = [e']ₓH): with ``check_degeneracy``
    this is detected, as in DEGENSAC (Chum, Werner & Matas, CVPR 2005), and no F is returned.

    Args:
        points1, points2: (N, 2) pixels (undistorted: F models a pinhole pair).
        options: engine options; default threshold 1 px.
        rng: seeded generator (default seed 0).
        refine: run the final nonlinear refinement.
        check_degeneracy: fit a homography to the inliers of F and give up on F when it explains more
            than ``max_h_inlier_ratio`` of them (callers that compare F and H themselves, like
            two-view verification, turn this off).
    Returns:
        A :class:`FundamentalResult` (F with unit Frobenius norm, x2ᵀ F x1 = 0). For a degenerate
        configuration ``fundamental_matrix`` is None, ``inlier_mask`` holds the homography's inliers
        and ``message`` says so.
    """
    options = options or RansacOptions(max_error=DEFAULT_MAX_ERROR_PX, min_iterations=100)
    rng = rng if rng is not None else np.random.default_rng(0)
    a, b, finite = _finite_rows(points1, points2, "estimate_fundamental")
    mask = np.zeros(len(a), dtype=bool)
    idx = np.flatnonzero(finite)
    if len(idx) < 8:
        return FundamentalResult(None, mask, 0, f"{len(idx)} finite correspondences, need at least 8")
    x1, x2 = a[idx], b[idx]
    estimator = FundamentalEstimator(x1, x2, options.max_error)
    result = ransac(estimator, options, rng)
    if result.model is None:
        return FundamentalResult(None, mask, result.num_iterations, result.message)
    F = result.model
    if refine and result.num_inliers >= 8:
        inl = np.flatnonzero(result.inlier_mask)
        F = refine_fundamental(F, x1[inl], x2[inl], RobustLoss("cauchy", 0.5 * options.max_error),
                               LMOptions(max_iterations=50))
    inliers = estimator.residuals(F) < options.max_error
    if check_degeneracy:
        inl = np.flatnonzero(inliers)
        h_result = estimate_homography(x1[inl], x2[inl], RansacOptions(max_error=options.max_error,
                                                                       min_inlier_ratio=0.25), rng, refine=False)
        if h_result.success and h_result.num_inliers > max_h_inlier_ratio * inl.size:
            mask[idx[inl[h_result.inlier_mask]]] = True
            return FundamentalResult(None, mask, result.num_iterations,
                                     f"degenerate: one homography explains {h_result.num_inliers} of the "
                                     f"{inl.size} inliers (planar scene or pure rotation), F is not determined")
    mask[idx[inliers]] = True
    return FundamentalResult(F, mask, result.num_iterations)


def fundamental_from_relative_pose(cam2_from_cam1: Rigid3, camera1: Camera, camera2: Camera) -> np.ndarray:
    """F = K2⁻ᵀ [t]ₓ R K1⁻¹ of a calibrated pair (pinhole part of the cameras), unit norm."""
    return fundamental_from_essential(essential_from_pose(cam2_from_cam1), camera1.calibration_matrix(),
                                      camera2.calibration_matrix())


__all__ = [
    "EssentialEstimator",
    "FundamentalEstimator",
    "FundamentalResult",
    "RelativePoseOptions",
    "RelativePoseResult",
    "choose_pose_by_cheirality",
    "estimate_fundamental",
    "estimate_relative_pose",
    "fundamental_from_relative_pose",
    "refine_fundamental",
    "refine_relative_pose",
]
