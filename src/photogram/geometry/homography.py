"""Plane-induced homographies: estimation (DLT, robust, nonlinear), errors, decomposition to (R, t/d, n).

A homography ``H`` maps image-1 points to image-2 points, ``x2 ~ H x1`` in homogeneous coordinates
(Hartley & Zisserman, "Multiple View Geometry", 2nd ed., ch. 4). Points are (N, 2) float64 arrays; for
the estimation functions they are pixels in the photogram/COLMAP convention (centre of the top-left
pixel at (0.5, 0.5)); nothing here depends on the convention as long as both images use the same one.

Scale convention: every homography returned by this module is scaled so that ``H[2, 2] = 1`` (as
OpenCV and the Oxford data sets), except in the rare case ``|H[2, 2]| < 1e-12 ‖H‖_F`` (the origin of
image 1 maps to infinity), where it is scaled to ``‖H‖_F = 1`` with its largest-magnitude entry
positive. See :func:`normalize_homography_scale`.

Plane-induced homography (H&Z §13.1; Ma, Soatto, Košecká & Sastry, "An Invitation to 3-D Vision",
§5.3): for cameras ``K1 [I | 0]`` and ``K2 [R | t]`` (``cam2_from_cam1 = (R, t)``) and a plane
``nᵀ X = d`` in camera-1 coordinates (unit ``n``, ``d > 0``),

    H ~ K2 (R + t nᵀ / d) K1⁻¹.

:func:`decompose_homography` inverts this up to the unknown plane distance, returning ``t / d``.

Contents:
    homography_dlt              normalised DLT, minimal or overdetermined (H&Z Alg. 4.2)
    homography_transfer_error   one-sided transfer error d(x2, H x1)  (pixels)
    symmetric_transfer_error    RMS of the two one-sided errors (H&Z §4.2.2)
    HomographyEstimator         the :func:`photogram.robust.ransac.ransac` estimator
    refine_homography           Levenberg–Marquardt on the symmetric transfer error, analytic Jacobians
    estimate_homography         robust estimation end to end (LO-MSAC + refinement)
    homography_from_plane       H from (R, t, n, d, K1, K2)
    decompose_homography        the up-to-4 analytic solutions (Malis & Vargas, INRIA RR-6303, 2007)
    select_homography_solutions physically valid solutions for observed points, best first
    pose_from_homography        decompose + select, the best solution
    select_consistent_solutions several homographies of one plane from a reference view: the solutions
                                that agree on the plane normal (the multi-view disambiguation)
    homography_sampson_error    first-order geometric error in the joint image space (H&Z §4.2.6)
    homography_problem          why an H is unusable (near-singular, horizon through the image), in words
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit

from photogram.geometry._small_linalg import gather_sample
from photogram.geometry._so3_kernels import matmul3
from photogram.geometry.epipolar import hartley_normalise
from photogram.geometry.normalization import check_points2d, from_homogeneous, hartley_normalization, to_homogeneous
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import project_to_so3
from photogram.optim.dense_lm import LMOptions, levenberg_marquardt_normal
from photogram.robust.losses import RobustLoss, loss_code, loss_rho_weight
from photogram.robust.ransac import RansacOptions, ransac

__all__ = [
    "DEFAULT_MAX_ERROR_PX",
    "HomographyDecomposition",
    "HomographyEstimator",
    "HomographyResult",
    "decompose_homography",
    "estimate_homography",
    "homography_condition",
    "homography_dlt",
    "homography_from_plane",
    "homography_problem",
    "homography_sampson_error",
    "homography_transfer_error",
    "normalize_homography_scale",
    "pose_from_homography",
    "refine_homography",
    "select_consistent_solutions",
    "select_homography_solutions",
    "symmetric_transfer_error",
]

#: Default inlier threshold of :func:`estimate_homography` (one-sided transfer error, pixels), as COLMAP.
DEFAULT_MAX_ERROR_PX = 4.0

ResidualKind = Literal["transfer", "symmetric"]

# |sin| of the smallest admissible angle in a sample triangle: below it three points count as collinear.
_COLLINEAR_SINE = 1e-7
# Relative size of the second-smallest singular value of the DLT system below which it is rank-deficient.
_RANK_TOLERANCE = 1e-10
# |det| of a Frobenius-normalised homography (in normalised coordinates) below which it is singular.
_SINGULAR_DET = 1e-12
# Scale of the final refinement's Huber loss, in multiples of the median symmetric transfer error.
_HUBER_MEDIAN_FACTOR = 2.5


# --------------------------------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------------------------------


def _check_homography(H: np.ndarray, name: str = "H") -> np.ndarray:
    H = np.asarray(H, dtype=np.float64)
    if H.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got {H.shape}")
    return H


def _check_pair(x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x1 = check_points2d(x1, "x1")
    x2 = check_points2d(x2, "x2")
    if x1.shape != x2.shape:
        raise ValueError(f"x1 and x2 must have the same shape, got {x1.shape} and {x2.shape}")
    return x1, x2


def normalize_homography_scale(H: np.ndarray) -> np.ndarray:
    """Fix the free scale of a homography: ``H[2, 2] = 1``, or ``‖H‖_F = 1`` where that is ill-posed.

    Args:
        H: (3, 3) homography (any non-zero scale and sign).
    Returns:
        (3, 3) new array ``H / H[2, 2]`` when ``|H[2, 2]| >= 1e-12 ‖H‖_F``; otherwise ``H / ‖H‖_F`` with
        the sign that makes the largest-magnitude entry positive. A zero matrix is returned unchanged.
    """
    H = _check_homography(H)
    norm = np.linalg.norm(H)
    if norm == 0 or not np.isfinite(norm):
        return H.copy()
    if abs(H[2, 2]) >= 1e-12 * norm:
        return H / H[2, 2]
    largest = H.flat[np.argmax(np.abs(H))]
    return H * (np.sign(largest) / norm)


def _similarity_inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of an isotropic normalising transform [[s, 0, a], [0, s, b], [0, 0, 1]]."""
    s = T[0, 0]
    return np.array([[1.0 / s, 0.0, -T[0, 2] / s], [0.0, 1.0 / s, -T[1, 2] / s], [0.0, 0.0, 1.0]])


def _spread_ok(points: np.ndarray) -> bool:
    """False when all points coincide (relative to their magnitude)."""
    spread = np.mean(np.linalg.norm(points - points.mean(axis=0), axis=1))
    return bool(spread > 1e-10 * max(1.0, float(np.max(np.abs(points)))))


@njit(cache=True, error_model="numpy")
def _sample_spread_ok(x: np.ndarray, p: np.ndarray, scale: float) -> bool:
    """False when the points x (k, 2) coincide relative to their magnitude (:func:`_spread_ok` in numba).

    ``p`` (k, 2) and ``scale`` are the output of :func:`photogram.geometry.epipolar.hartley_normalise`
    on x: p = scale (x − centroid), so the mean distance of x from its centroid is mean ‖p‖ / scale.
    """
    magnitude = 1.0
    spread = 0.0
    for i in range(x.shape[0]):
        magnitude = max(magnitude, abs(x[i, 0]), abs(x[i, 1]))
        spread += np.sqrt(p[i, 0] * p[i, 0] + p[i, 1] * p[i, 1])
    return spread / (x.shape[0] * scale) > 1e-10 * magnitude


@njit(cache=True, error_model="numpy")
def _triangle_cross(p: np.ndarray, a: int, b: int, c: int) -> tuple[float, float]:
    """(signed doubled area, |e1|·|e2|) of the triangle (p[a], p[b], p[c])."""
    e1x, e1y = p[b, 0] - p[a, 0], p[b, 1] - p[a, 1]
    e2x, e2y = p[c, 0] - p[a, 0], p[c, 1] - p[a, 1]
    return e1x * e2y - e1y * e2x, np.sqrt(e1x * e1x + e1y * e1y) * np.sqrt(e2x * e2x + e2y * e2y)


@njit(cache=True, error_model="numpy")
def _minimal_homography(x1: np.ndarray, x2: np.ndarray, collinear_sine: float, rank_tolerance: float,
                        singular_det: float) -> tuple[bool, np.ndarray]:
    """Normalised 4-point DLT with the degeneracy tests (numba kernel of :func:`homography_dlt`, N = 4).

    Rejects samples with three collinear (or two coincident) points in either image, and samples whose
    four triangles do not all keep or all flip their orientation between the images (as OpenCV's
    ``HomographyEstimatorCallback::checkSubset``): a homography cannot map them consistently.

    Returns:
        (ok, H (3, 3) in the input coordinates, unnormalised scale).
    """
    H = np.zeros((3, 3))
    p1, T1 = hartley_normalise(x1)
    p2, T2 = hartley_normalise(x2)
    if not (_sample_spread_ok(x1, p1, T1[0, 0]) and _sample_spread_ok(x2, p2, T2[0, 0])):
        return False, H
    negative = 0
    for a, b, c in ((0, 1, 2), (1, 2, 3), (0, 2, 3), (0, 1, 3)):
        c1, l1 = _triangle_cross(p1, a, b, c)
        c2, l2 = _triangle_cross(p2, a, b, c)
        if abs(c1) <= collinear_sine * l1 or abs(c2) <= collinear_sine * l2:
            return False, H
        if c1 * c2 < 0:
            negative += 1
    if negative != 0 and negative != 4:
        return False, H
    # x2 × (H x1) = 0, two rows per correspondence (H&Z eq. 4.3); a zero 9th row makes A square.
    A = np.zeros((9, 9))
    for i in range(4):
        x, y, u, v = p1[i, 0], p1[i, 1], p2[i, 0], p2[i, 1]
        r = 2 * i
        A[r, 3], A[r, 4], A[r, 5] = -x, -y, -1.0
        A[r, 6], A[r, 7], A[r, 8] = v * x, v * y, v
        A[r + 1, 0], A[r + 1, 1], A[r + 1, 2] = x, y, 1.0
        A[r + 1, 6], A[r + 1, 7], A[r + 1, 8] = -u * x, -u * y, -u
    _, sv, vt = np.linalg.svd(A)
    if sv[7] <= rank_tolerance * sv[0]:
        return False, H
    Hn = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            Hn[i, j] = vt[8, 3 * i + j]
    if abs(np.linalg.det(Hn)) <= singular_det:
        return False, H
    # H = T2⁻¹ Hn T1 with T = [[s, 0, −s cx], [0, s, −s cy], [0, 0, 1]]
    s2 = T2[0, 0]
    T2inv = np.array([[1.0 / s2, 0.0, -T2[0, 2] / s2], [0.0, 1.0 / s2, -T2[1, 2] / s2], [0.0, 0.0, 1.0]])
    H = matmul3(matmul3(T2inv, Hn), T1)
    for i in range(3):
        for j in range(3):
            if not np.isfinite(H[i, j]):
                return False, H
    return True, H


@njit(cache=True, error_model="numpy")
def _transfer_msac(H: np.ndarray, G: np.ndarray, symmetric: bool, x1: np.ndarray, x2: np.ndarray,
                   max_error: float) -> tuple[float, int]:
    """Fused MSAC score Σ min(r², τ²) and inlier count (r < τ) of the (symmetric) transfer error."""
    t2 = max_error * max_error
    cost = 0.0
    count = 0
    for i in range(x1.shape[0]):
        X, Y = x1[i, 0], x1[i, 1]
        w = H[2, 0] * X + H[2, 1] * Y + H[2, 2]
        dx = (H[0, 0] * X + H[0, 1] * Y + H[0, 2]) / w - x2[i, 0]
        dy = (H[1, 0] * X + H[1, 1] * Y + H[1, 2]) / w - x2[i, 1]
        r2 = dx * dx + dy * dy
        if symmetric:
            U, V = x2[i, 0], x2[i, 1]
            w = G[2, 0] * U + G[2, 1] * V + G[2, 2]
            dx = (G[0, 0] * U + G[0, 1] * V + G[0, 2]) / w - X
            dy = (G[1, 0] * U + G[1, 1] * V + G[1, 2]) / w - Y
            r2 = 0.5 * (r2 + dx * dx + dy * dy)
        if r2 < t2:
            cost += r2
            count += 1
        else:
            cost += t2  # also for NaN/inf (a point mapped to infinity)
    return cost, count


@njit(cache=True, error_model="numpy")
def _homography_search(x1: np.ndarray, x2: np.ndarray, samples: np.ndarray, row: int, best_score: float,
                       max_error: float, collinear_sine: float, rank_tolerance: float, singular_det: float
                       ) -> tuple[int, np.ndarray, float, int]:
    """The compiled RANSAC loop of :class:`HomographyEstimator` with the transfer error
    (:meth:`HomographyEstimator.search`): the minimal DLT of each (4,) row of ``samples`` from ``row``
    on, its scale fixed as :func:`normalize_homography_scale` fixes it, and its MSAC cost; stops at
    the first cost below ``best_score``.

    Returns:
        (row, H (3, 3), MSAC cost, inliers); (B, 0, inf, 0) when no sample's model beats it.
    """
    s1 = np.empty((4, 2))
    s2 = np.empty((4, 2))
    for r in range(row, samples.shape[0]):
        gather_sample(x1, x2, samples[r], s1, s2)
        ok, H = _minimal_homography(s1, s2, collinear_sine, rank_tolerance, singular_det)
        if not ok:
            continue
        norm = np.sqrt(np.sum(H * H))
        if norm == 0.0 or not np.isfinite(norm):
            pass
        elif abs(H[2, 2]) >= 1e-12 * norm:
            H = H / H[2, 2]
        else:
            largest = H.ravel()[np.argmax(np.abs(H.ravel()))]
            H = H * (np.sign(largest) / norm)
        score, count = _transfer_msac(H, H, False, x1, x2, max_error)
        if score < best_score:
            return r, H, score, count
    return samples.shape[0], np.zeros((3, 3)), np.inf, 0


def _dlt_unchecked(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    """Normalised DLT on finite (N, 2) arrays, N >= 4; the degeneracy checks of :func:`homography_dlt`."""
    n = x1.shape[0]
    if n == 4:
        ok, H = _minimal_homography(np.ascontiguousarray(x1), np.ascontiguousarray(x2), _COLLINEAR_SINE,
                                    _RANK_TOLERANCE, _SINGULAR_DET)
        return normalize_homography_scale(H) if ok else None
    if not (_spread_ok(x1) and _spread_ok(x2)):
        return None
    p1, T1 = hartley_normalization(x1)
    p2, T2 = hartley_normalization(x2)
    x, y = p1[:, 0], p1[:, 1]
    u, v = p2[:, 0], p2[:, 1]
    zeros, ones = np.zeros(n), np.ones(n)
    # x2 × (H x1) = 0: two independent rows per correspondence (H&Z eq. 4.3), h row-major.
    A = np.empty((2 * n, 9))
    A[0::2] = np.stack([zeros, zeros, zeros, -x, -y, -ones, v * x, v * y, v], axis=1)
    A[1::2] = np.stack([x, y, ones, zeros, zeros, zeros, -u * x, -u * y, -u], axis=1)
    try:
        # A = Q R: A and the (9, 9) R share singular values and right singular vectors (cheaper SVD).
        _, s, vt = np.linalg.svd(np.linalg.qr(A, mode="r"))
    except np.linalg.LinAlgError:
        return None
    # A one-dimensional null space needs rank 8: the 8th singular value must be clearly non-zero.
    if s[7] <= _RANK_TOLERANCE * s[0]:
        return None
    Hn = vt[-1].reshape(3, 3)
    if abs(np.linalg.det(Hn)) <= _SINGULAR_DET:  # ‖Hn‖_F = 1 here
        return None
    H = _similarity_inverse(T2) @ Hn @ T1
    if not np.all(np.isfinite(H)):
        return None
    return normalize_homography_scale(H)


# --------------------------------------------------------------------------------------------------
# Linear estimation and errors
# --------------------------------------------------------------------------------------------------


def homography_dlt(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    """Normalised direct linear transform for a homography (H&Z §4.1, §4.4, Algorithm 4.2).

    Each image's points are first translated and scaled isotropically (centroid at the origin, mean
    distance √2, H&Z §4.4.4); the null vector of the stacked 2N × 9 system (two rows per
    correspondence, H&Z eq. 4.3) is taken from the SVD and the normalisation undone.

    Args:
        x1: (N, 2) points in image 1 (pixels, any consistent convention), N >= 4.
        x2: (N, 2) corresponding points in image 2.
    Returns:
        (3, 3) H with x2 ~ H x1, scaled as :func:`normalize_homography_scale` (``H[2, 2] = 1``). For
        N > 4 it is the algebraic least-squares solution. None for a degenerate configuration: fewer
        than 4 points, non-finite values, all points coincident in an image, a rank-deficient system
        (e.g. collinear points), a singular result, and — for a minimal sample (N = 4) — three
        collinear points in either image or inconsistent orientations of the four sample triangles
        (some flip, some keep their orientation; the test of OpenCV's RANSAC homography).
    Raises:
        ValueError: x1 or x2 not of shape (N, 2), or of different shapes.
    """
    x1, x2 = _check_pair(x1, x2)
    if x1.shape[0] < 4 or not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
        return None
    return _dlt_unchecked(x1, x2)


def _transfer_unchecked(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    y = x1 @ H[:, :2].T + H[:, 2]
    w = y[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        err = np.hypot(y[:, 0] / w - x2[:, 0], y[:, 1] / w - x2[:, 1])
    return np.where(np.isfinite(err), err, np.inf)


def _inverse_or_none(H: np.ndarray) -> np.ndarray | None:
    try:
        G = np.linalg.inv(H)
    except np.linalg.LinAlgError:
        return None
    return G if np.all(np.isfinite(G)) else None


def homography_transfer_error(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """One-sided transfer error d(x2, H x1) in image 2 (H&Z §4.2.2, eq. 4.6 without the square).

    This is the residual COLMAP and OpenCV use for robust homography estimation.

    Args:
        H: (3, 3) homography, x2 ~ H x1.
        x1: (N, 2) points in image 1 (pixels).
        x2: (N, 2) points in image 2 (pixels).
    Returns:
        (N,) Euclidean distances in image-2 pixels; inf where H x1 is at infinity or non-finite.
    """
    H = _check_homography(H)
    x1, x2 = _check_pair(x1, x2)
    return _transfer_unchecked(H, x1, x2)


def _symmetric_unchecked(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    G = _inverse_or_none(H)
    if G is None:
        return np.full(x1.shape[0], np.inf)
    forward = _transfer_unchecked(H, x1, x2)
    backward = _transfer_unchecked(G, x2, x1)
    return np.sqrt(0.5 * (forward * forward + backward * backward))


def symmetric_transfer_error(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Symmetric transfer error (H&Z §4.2.2, eq. 4.7), as the root mean square of the two directions.

    H&Z's cost is the sum d(x1, H⁻¹x2)² + d(x2, H x1)²; this returns
    ``sqrt((d(x2, H x1)² + d(x1, H⁻¹ x2)²) / 2)`` per correspondence, so that it is in pixels and
    equals the one-sided error when both directions agree (thresholds are interchangeable).

    Args:
        H: (3, 3) invertible homography, x2 ~ H x1.
        x1: (N, 2) points in image 1 (pixels).
        x2: (N, 2) points in image 2 (pixels).
    Returns:
        (N,) errors in pixels; inf where a transferred point is at infinity or H is singular.
    """
    H = _check_homography(H)
    x1, x2 = _check_pair(x1, x2)
    return _symmetric_unchecked(H, x1, x2)


def homography_sampson_error(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """First-order geometric (Sampson) error of each correspondence to H (H&Z §4.2.6, eq. 4.12).

    The algebraic residual ε = A(x1, x2) h (the two rows of x2 × H x1 of H&Z eq. 4.3) is linearised
    in the four coordinates X = (x1, y1, x2, y2); the Sampson error ‖δX‖ = sqrt(εᵀ (J Jᵀ)⁻¹ ε), J = ∂ε/∂X,
    approximates the distance from X to the variety of H in the joint image space R⁴ (the
    reprojection error of the Gold Standard estimate, both images corrected). It is the residual Torr's
    GRIC compares across models (with the Sampson distance to F, the same kind of quantity). It does
    not depend on the scale or sign of H.

    Args:
        H: (3, 3) homography, x2 ~ H x1.
        x1: (N, 2) points in image 1 (pixels).
        x2: (N, 2) points in image 2 (pixels).
    Returns:
        (N,) errors in pixels; inf where undefined (a zero or non-finite H, a point mapped to infinity
        with a singular J Jᵀ).
    """
    H = _check_homography(H)
    x1, x2 = _check_pair(x1, x2)
    norm = np.linalg.norm(H)
    if not (np.isfinite(norm) and norm > 0):
        return np.full(x1.shape[0], np.inf)
    H = H / norm
    x, y = x1[:, 0], x1[:, 1]
    u, v = x2[:, 0], x2[:, 1]
    a = H[0, 0] * x + H[0, 1] * y + H[0, 2]  # h1ᵀ x1
    b = H[1, 0] * x + H[1, 1] * y + H[1, 2]  # h2ᵀ x1
    w = H[2, 0] * x + H[2, 1] * y + H[2, 2]  # h3ᵀ x1
    e1 = v * w - b
    e2 = a - u * w
    # J = ∂(e1, e2)/∂(x, y, u, v): rows [v h31 − h21, v h32 − h22, 0, w] and [h11 − u h31, h12 − u h32, −w, 0]
    j1x, j1y = v * H[2, 0] - H[1, 0], v * H[2, 1] - H[1, 1]
    j2x, j2y = H[0, 0] - u * H[2, 0], H[0, 1] - u * H[2, 1]
    s11 = j1x * j1x + j1y * j1y + w * w
    s22 = j2x * j2x + j2y * j2y + w * w
    s12 = j1x * j2x + j1y * j2y
    det = s11 * s22 - s12 * s12
    with np.errstate(divide="ignore", invalid="ignore"):
        squared = (s22 * e1 * e1 - 2.0 * s12 * e1 * e2 + s11 * e2 * e2) / det
        err = np.sqrt(np.maximum(squared, 0.0))
    return np.where(np.isfinite(err) & (det > 0), err, np.inf)


# --------------------------------------------------------------------------------------------------
# Nonlinear refinement
# --------------------------------------------------------------------------------------------------


def _sphere_basis(h: np.ndarray) -> np.ndarray:
    """(9, 8) orthonormal basis of the tangent space h⊥ of the unit sphere at the unit vector h.

    A Householder reflection Q maps h to ±e_k (k the largest entry of h); the other columns of Q span
    h⊥. It is a deterministic function of h, so ``evaluate`` and ``retract`` agree on the chart.
    """
    k = int(np.argmax(np.abs(h)))
    v = h.copy()
    v[k] += np.copysign(1.0, h[k])
    Q = np.eye(9) - (2.0 / (v @ v)) * np.outer(v, v)
    return np.delete(Q, k, axis=1)


def _projection_jacobian(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dehomogenised points (N, 2) and d(y[:2]/y[2])/dy, (N, 2, 3)."""
    w = y[:, 2]
    p = y[:, :2] / w[:, None]
    inv_w = 1.0 / w
    J = np.zeros((y.shape[0], 2, 3))
    J[:, 0, 0] = inv_w
    J[:, 1, 1] = inv_w
    J[:, :, 2] = -p * inv_w[:, None]
    return p, J


def _symmetric_residuals_and_jacobians(
    Hn: np.ndarray, p1: np.ndarray, p2: np.ndarray, scale1: float, scale2: float
) -> tuple[np.ndarray, np.ndarray]:
    """Residual blocks of the symmetric transfer error and their Jacobians w.r.t. vec(Hn) (row-major).

    Works in Hartley-normalised coordinates p = s (x − c): ``Hn`` maps p1 to p2. Residuals are divided
    by the normalising scales so that they are in pixels of the original images.

    Returns:
        residuals (N, 4): [H p1 − p2 (image 2), H⁻¹ p2 − p1 (image 1)], pixels;
        jacobians (N, 4, 9) w.r.t. the entries of Hn.
    """
    n = p1.shape[0]
    G = np.linalg.inv(Hn)
    q1 = to_homogeneous(p1)
    q2 = to_homogeneous(p2)
    with np.errstate(divide="ignore", invalid="ignore"):
        # forward: y = H q1, d y_k / d H_ij = δ_ki q1_j
        y = q1 @ Hn.T
        fwd, dfwd = _projection_jacobian(y)
        J_f = np.einsum("nai,nj->naij", dfwd, q1).reshape(n, 2, 9)
        # backward: z = H⁻¹ q2, d z = −H⁻¹ dH z, so d z_k / d H_ij = −G_ki z_j
        z = q2 @ G.T
        bwd, dbwd = _projection_jacobian(z)
        J_b = -np.einsum("nai,nj->naij", dbwd @ G, z).reshape(n, 2, 9)
    residuals = np.concatenate([(fwd - p2) / scale2, (bwd - p1) / scale1], axis=1)
    jacobians = np.concatenate([J_f / scale2, J_b / scale1], axis=1)
    return residuals, jacobians


@njit(cache=True, error_model="numpy")
def _symmetric_normal_equations(Hn: np.ndarray, G: np.ndarray, B: np.ndarray, p1: np.ndarray, p2: np.ndarray,
                                scale1: float, scale2: float, loss: int, loss_scale: float,
                                with_jacobians: bool) -> tuple[float, np.ndarray, np.ndarray]:
    """Robust Gauss–Newton normal equations of the symmetric transfer error in one fused pass: the
    residual blocks and Jacobians of :func:`_symmetric_residuals_and_jacobians`, times the tangent
    basis ``B``, without materialising them.

    Args:
        Hn: (3, 3) homography in Hartley-normalised coordinates; G: its inverse.
        B: (9, 8) tangent basis (:func:`_sphere_basis`) of the local step.
        p1, p2: (N, 2) normalised points; scale1, scale2: their normalising scales (residuals in pixels).
        loss, loss_scale: robust loss code (:func:`photogram.robust.losses.loss_code`) and scale.
        with_jacobians: False for the cost alone.
    Returns:
        (cost ½ Σ ρ(‖rᵢ‖²) (inf with a point mapped to infinity, unless the loss caps it), JᵀWJ (8, 8),
        JᵀWr (8,)) with W = ρ'(‖rᵢ‖²) per point (IRLS weights, as Ceres and
        :func:`photogram.optim.dense_lm.levenberg_marquardt`).
    """
    A = np.zeros((9, 9))  # Σ w J9ᵀ J9 and Σ w J9ᵀ r over vec(Hn); the tangent basis is applied once at the end
    b = np.zeros(9)
    cost = 0.0
    r = np.empty(4)
    J9 = np.zeros((4, 9))
    for i in range(p1.shape[0]):
        x, y, u, v = p1[i, 0], p1[i, 1], p2[i, 0], p2[i, 1]
        w = 1.0 / (Hn[2, 0] * x + Hn[2, 1] * y + Hn[2, 2])
        fx = (Hn[0, 0] * x + Hn[0, 1] * y + Hn[0, 2]) * w
        fy = (Hn[1, 0] * x + Hn[1, 1] * y + Hn[1, 2]) * w
        z0 = G[0, 0] * u + G[0, 1] * v + G[0, 2]
        z1 = G[1, 0] * u + G[1, 1] * v + G[1, 2]
        z2 = G[2, 0] * u + G[2, 1] * v + G[2, 2]
        wz = 1.0 / z2
        bx, by = z0 * wz, z1 * wz
        r[0], r[1] = (fx - u) / scale2, (fy - v) / scale2
        r[2], r[3] = (bx - x) / scale1, (by - y) / scale1
        sq = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]
        if not np.isfinite(sq):
            rho, _ = loss_rho_weight(loss, np.inf, loss_scale)
            cost += 0.5 * rho
            continue
        rho, weight = loss_rho_weight(loss, sq, loss_scale)
        cost += 0.5 * rho
        if not with_jacobians or weight == 0.0:
            continue
        q = (x, y, 1.0)
        zz = (z0, z1, z2)
        for j in range(3):
            # forward: d(fx)/dH_0j = w q_j, d(fy)/dH_1j = w q_j, d(f)/dH_2j = −f w q_j
            J9[0, j] = w * q[j] / scale2
            J9[0, 6 + j] = -fx * w * q[j] / scale2
            J9[1, 3 + j] = w * q[j] / scale2
            J9[1, 6 + j] = -fy * w * q[j] / scale2
            # backward: d(b)/dH_ij = −(db/dz · G[:, i]) z_j
            for ii in range(3):
                J9[2, 3 * ii + j] = -(wz * G[0, ii] - bx * wz * G[2, ii]) * zz[j] / scale1
                J9[3, 3 * ii + j] = -(wz * G[1, ii] - by * wz * G[2, ii]) * zz[j] / scale1
        for c in range(9):
            acc = 0.0
            for a in range(4):
                acc += J9[a, c] * r[a]
            b[c] += weight * acc
            for d in range(c, 9):
                acc = 0.0
                for a in range(4):
                    acc += J9[a, c] * J9[a, d]
                A[c, d] += weight * acc
    for c in range(9):
        for d in range(c):
            A[c, d] = A[d, c]
    JtJ = np.zeros((8, 8))
    g = np.zeros(8)
    for c in range(8):
        for m in range(9):
            g[c] += B[m, c] * b[m]
        for d in range(8):
            acc = 0.0
            for m in range(9):
                for k in range(9):
                    acc += B[m, c] * A[m, k] * B[k, d]
            JtJ[c, d] = acc
    return cost, JtJ, g


def _refine_unchecked(H: np.ndarray, x1: np.ndarray, x2: np.ndarray, loss: RobustLoss | None,
                      options: LMOptions | None) -> np.ndarray:
    p1, T1 = hartley_normalization(x1)
    p2, T2 = hartley_normalization(x2)
    s1, s2 = T1[0, 0], T2[0, 0]
    Hn = T2 @ H @ _similarity_inverse(T1)
    norm = np.linalg.norm(Hn)
    if not (np.isfinite(norm) and norm > 0) or _inverse_or_none(Hn) is None:
        return normalize_homography_scale(H)
    h0 = Hn.ravel() / norm
    loss = loss or RobustLoss()
    code, loss_scale = loss_code(loss), float(loss.scale)
    p1, p2 = np.ascontiguousarray(p1), np.ascontiguousarray(p2)

    def normal_equations(h: np.ndarray, with_jacobians: bool = True) -> tuple[float, np.ndarray, np.ndarray]:
        Hh = np.ascontiguousarray(h.reshape(3, 3))
        G = _inverse_or_none(Hh)
        if G is None:  # every point goes to infinity
            return 0.5 * float(np.sum(loss.evaluate(np.full(p1.shape[0], np.inf))[0])), np.zeros((8, 8)), np.zeros(8)
        # Jacobian w.r.t. the tangent step: d/dδ (h + Bδ)/‖h + Bδ‖ at δ = 0 is B (B ⊥ h).
        return _symmetric_normal_equations(Hh, G, _sphere_basis(h), p1, p2, s1, s2, code, loss_scale, with_jacobians)

    def cost_only(h: np.ndarray) -> float:
        return normal_equations(h, with_jacobians=False)[0]

    def retract(h: np.ndarray, delta: np.ndarray) -> np.ndarray:
        g = h + _sphere_basis(h) @ delta
        return g / np.linalg.norm(g)

    result = levenberg_marquardt_normal(normal_equations, cost_only, h0, retract, options)
    H_out = _similarity_inverse(T2) @ result.x.reshape(3, 3) @ T1
    return normalize_homography_scale(H_out)


def refine_homography(
    H: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    loss: RobustLoss | None = None,
    options: LMOptions | None = None,
) -> np.ndarray:
    """Minimise the symmetric transfer error over the 8 degrees of freedom of H (H&Z §4.2.2, §4.5).

    Cost ½ Σᵢ ρ(d(x2ᵢ, H x1ᵢ)² + d(x1ᵢ, H⁻¹ x2ᵢ)²) in pixels², solved by Levenberg–Marquardt
    (:func:`photogram.optim.dense_lm.levenberg_marquardt_normal`, with analytic Jacobians folded into
    the normal equations in one numba pass, :func:`_symmetric_normal_equations`). For conditioning,
    H is optimised in Hartley-normalised coordinates of each image (residuals still in pixels), as a
    unit 9-vector updated on the sphere: ``h ← (h + B δ) / ‖h + B δ‖`` with B an orthonormal basis of
    h⊥ (so no entry of H needs to be fixed, and H[2, 2] ≈ 0 is fine).

    Args:
        H: (3, 3) initial homography, x2 ~ H x1, invertible.
        x1: (N, 2) finite points in image 1 (pixels), N >= 4, not all collinear.
        x2: (N, 2) finite corresponding points in image 2.
        loss: robust loss on each correspondence's squared symmetric error (pixels²); trivial
            (least squares) by default.
        options: LM stopping rules; default :class:`LMOptions`.
    Returns:
        (3, 3) refined H, scaled as :func:`normalize_homography_scale`; its cost is never higher than
        the initial one. Returned as is (rescaled) when H is singular or maps a point to infinity.
    Raises:
        ValueError: bad shapes, fewer than 4 points, or non-finite values.
    """
    H = _check_homography(H)
    x1, x2 = _check_pair(x1, x2)
    if x1.shape[0] < 4:
        raise ValueError(f"refine_homography needs at least 4 correspondences, got {x1.shape[0]}")
    if not (np.all(np.isfinite(H)) and np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
        raise ValueError("refine_homography: H, x1 and x2 must be finite")
    return _refine_unchecked(H, x1, x2, loss, options)


# --------------------------------------------------------------------------------------------------
# Robust estimation
# --------------------------------------------------------------------------------------------------


class HomographyEstimator:
    """Homography estimator for :func:`photogram.robust.ransac.ransac` (the ``RefinableEstimator`` protocol).

    * ``fit``: minimal 4-point normalised DLT with the degeneracy checks of :func:`homography_dlt`
      (collinear triples, inconsistent triangle orientations); an empty list for a degenerate sample.
    * ``residuals`` (and ``score``, the fused numba MSAC scorer the engine prefers): by default the
      one-sided transfer error d(x2, H x1) in pixels (COLMAP's and OpenCV's choice; COLMAP compares
      its square with the squared threshold, which is the same test); ``residual="symmetric"`` uses
      :func:`symmetric_transfer_error` instead.
    * ``refine`` (local optimisation): DLT on the inliers, then ``lm_iterations`` Levenberg–Marquardt
      iterations of :func:`refine_homography` (symmetric transfer error).

    Args:
        x1: (N, 2) finite points in image 1 (pixels).
        x2: (N, 2) finite corresponding points in image 2 (pixels).
        residual: "transfer" (default) or "symmetric".
        lm_iterations: LM iterations per local-optimisation refit (0 = DLT only).
    Raises:
        ValueError: bad shapes, non-finite values, or an unknown residual kind.
    """

    sample_size: int = 4

    def __init__(self, x1: np.ndarray, x2: np.ndarray, residual: ResidualKind = "transfer",
                 lm_iterations: int = 5) -> None:
        x1, x2 = _check_pair(x1, x2)
        if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
            raise ValueError("HomographyEstimator: x1 and x2 must be finite (drop NaN/inf rows first)")
        if residual not in ("transfer", "symmetric"):
            raise ValueError(f"residual must be 'transfer' or 'symmetric', got {residual!r}")
        self.x1 = np.ascontiguousarray(x1)
        self.x2 = np.ascontiguousarray(x2)
        self.num_data = x1.shape[0]
        self.residual = residual
        self.lm_iterations = int(lm_iterations)

    def fit(self, sample: np.ndarray) -> list[np.ndarray]:
        """[H] from the 4 correspondences at ``sample``; [] when the sample is degenerate."""
        H = _dlt_unchecked(self.x1[sample], self.x2[sample])
        return [] if H is None else [H]

    def residuals(self, model: np.ndarray) -> np.ndarray:
        """(num_data,) transfer (or symmetric transfer) errors in pixels; inf at infinity."""
        if self.residual == "symmetric":
            return _symmetric_unchecked(model, self.x1, self.x2)
        return _transfer_unchecked(model, self.x1, self.x2)

    def score(self, model: np.ndarray, max_error: float) -> tuple[float, int]:
        """Fused (numba) MSAC cost Σ min(r², τ²) and inlier count of :meth:`residuals` (ScoringEstimator)."""
        H = np.ascontiguousarray(model, dtype=np.float64)
        symmetric = self.residual == "symmetric"
        G = _inverse_or_none(H) if symmetric else H
        if G is None:
            return float(self.num_data) * max_error * max_error, 0
        return _transfer_msac(H, G, symmetric, self.x1, self.x2, float(max_error))

    def search(self, samples: np.ndarray, row: int, index: int, best_score: float,
               max_error: float) -> tuple[int, int, np.ndarray | None, float, int]:
        """The compiled fit + score loop over a block of samples (the ``SearchingEstimator`` protocol of
        :func:`photogram.robust.ransac.ransac`); one model per sample, so ``index`` 0 is the sample's
        model and ``index`` 1 moves on to the next sample."""
        if self.residual == "symmetric":  # not compiled: one fit and score per sample
            for r in range(row + (index > 0), len(samples)):
                for model in self.fit(samples[r]):
                    score, count = self.score(model, max_error)
                    if score < best_score:
                        return r, 0, model, score, count
            return len(samples), 0, None, float("inf"), 0
        r, H, score, count = _homography_search(self.x1, self.x2, samples, row + (index > 0), float(best_score),
                                                float(max_error), _COLLINEAR_SINE, _RANK_TOLERANCE, _SINGULAR_DET)
        if r >= len(samples):
            return r, 0, None, float("inf"), 0
        return r, 0, H, score, count

    def refine(self, model: np.ndarray, inliers: np.ndarray) -> np.ndarray | None:
        """DLT on the (K,) ``inliers`` (falls back to ``model`` if degenerate), then a few LM steps."""
        a, b = self.x1[inliers], self.x2[inliers]
        if a.shape[0] < 4:
            return None
        start = _dlt_unchecked(a, b)
        if start is None:
            start = model
        if self.lm_iterations <= 0:
            return start
        return _refine_unchecked(start, a, b, None, LMOptions(max_iterations=self.lm_iterations))


@dataclass
class HomographyResult:
    """Result of :func:`estimate_homography`.

    Attributes:
        H: (3, 3) homography x2 ~ H x1 in pixels (``H[2, 2] = 1``), or None when none was found.
        inlier_mask: (N,) bool over all input rows (False for the non-finite rows excluded).
        num_inliers: number of True entries of ``inlier_mask``.
        num_iterations: RANSAC samples drawn.
        message: why H is None; empty on success.
    """

    H: np.ndarray | None
    inlier_mask: np.ndarray
    num_inliers: int
    num_iterations: int
    message: str = ""

    @property
    def success(self) -> bool:
        return self.H is not None


def _configuration_problem(x1: np.ndarray, x2: np.ndarray) -> str:
    """A message when no homography can be estimated from these (finite) points at all, else ''."""
    for name, pts in (("x1", x1), ("x2", x2)):
        unique = np.unique(pts, axis=0).shape[0]
        if unique < 4:
            return f"only {unique} distinct points in {name}; a homography needs 4 in general position"
        centred = pts - pts.mean(axis=0)
        s = np.linalg.svd(centred, compute_uv=False)
        if s[1] <= 1e-9 * s[0]:
            return f"all points in {name} are collinear; the homography is undetermined"
    return ""


#: Largest condition number σ₁/σ₃ of a homography in normalised coordinates that is not "near-singular".
MAX_HOMOGRAPHY_CONDITION = 1e6


def _box_normalisation(size: tuple[float, float] | None) -> np.ndarray:
    """T mapping the image box [0, w] x [0, h] to [-1, 1]²; identity for None."""
    if size is None:
        return np.eye(3)
    w, h = float(size[0]), float(size[1])
    if not (w > 0 and h > 0 and np.isfinite(w) and np.isfinite(h)):
        raise ValueError(f"image size must be two positive numbers (width, height), got {size}")
    return np.array([[2.0 / w, 0.0, -1.0], [0.0, 2.0 / h, -1.0], [0.0, 0.0, 1.0]])


def homography_condition(H: np.ndarray, T1: np.ndarray | None = None, T2: np.ndarray | None = None) -> float:
    """Condition number σ₁/σ₃ of ``T2 H T1⁻¹`` (inf for a singular or non-finite H).

    In pixels the condition number mostly measures the translation (H = [[1, 0, 500], [0, 1, 0], [0, 0, 1]]
    has σ₁/σ₃ ≈ 2.5·10⁵); in coordinates normalised to the images (``T`` from the image size, or
    Hartley's normalisation of the points, H&Z §4.4.4) it measures how close H is to collapsing the
    plane onto a line: about 1 for a similarity, tens for a strong (60°) viewpoint change.

    Args:
        H: (3, 3) homography x2 ~ H x1.
        T1, T2: (3, 3) normalising similarities of images 1 and 2; identity when None.
    Returns:
        σ₁/σ₃ ≥ 1, or inf.
    """
    H = _check_homography(H)
    T1 = np.eye(3) if T1 is None else T1
    T2 = np.eye(3) if T2 is None else T2
    if not np.all(np.isfinite(H)):
        return float("inf")
    s = np.linalg.svd(T2 @ H @ np.linalg.inv(T1), compute_uv=False)
    return float(s[0] / s[2]) if s[2] > 0 and np.isfinite(s[0] / s[2]) else float("inf")


def homography_problem(H: np.ndarray, size1: tuple[float, float] | None = None,
                       size2: tuple[float, float] | None = None,
                       max_condition: float = MAX_HOMOGRAPHY_CONDITION) -> str:
    """Why a homography is unusable, in words, or '' when it is fine.

    Checks, in order: non-finite entries; a zero matrix; a (near-)singular H — condition number of H
    in image-normalised coordinates (:func:`homography_condition` with the image boxes mapped to
    [-1, 1]²) above ``max_condition``, i.e. H maps image 1 onto almost a line (nearly collinear
    points, or a wrong estimate); and, with ``size1``, whether the line h₃ᵀx = 0 that H sends to
    infinity (the vanishing line of the plane, H&Z §8.6) crosses image 1, so that part of image 1 has
    no image in image 2 (warping it would fold the plane over the horizon).

    Args:
        H: (3, 3) homography x2 ~ H x1, pixels.
        size1, size2: (width, height) of images 1 and 2 in pixels; None for already normalised
            coordinates (then the condition is that of H itself).
        max_condition: largest acceptable σ₁/σ₃.
    Returns:
        A message naming the problem, or ''.
    Raises:
        ValueError: H not (3, 3), or a bad image size.
    """
    H = _check_homography(H)
    if not np.all(np.isfinite(H)):
        return "the homography has NaN or inf entries"
    if not np.any(H):
        return "the homography is the zero matrix"
    condition = homography_condition(H, _box_normalisation(size1), _box_normalisation(size2))
    if not condition <= max_condition:
        return (f"the homography is near-singular (condition number {condition:.3g} > {max_condition:.3g} in "
                "image-normalised coordinates): it maps image 1 onto almost a line, so the points are nearly "
                "collinear or the estimate is wrong")
    if size1 is not None:
        w, h = float(size1[0]), float(size1[1])
        corners = np.array([[0.0, 0.0, 1.0], [w, 0.0, 1.0], [w, h, 1.0], [0.0, h, 1.0]])
        depth = corners @ H[2]
        if (np.any(depth > 0) and np.any(depth < 0)) or not np.any(depth):
            return ("the homography sends part of image 1 to infinity: its vanishing line h3ᵀx = 0 crosses the "
                    "image, so that part has no image in image 2")
    return ""


#: Inliers whose second principal spread is below this fraction of the first count as nearly collinear.
_NEARLY_COLLINEAR = 1e-3


def _inlier_problem(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> str:
    """A message when the final inliers cannot determine H (nearly collinear) or H is near-singular."""
    for name, pts in (("image 1", x1), ("image 2", x2)):
        s = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)
        if s[1] <= _NEARLY_COLLINEAR * s[0]:
            return (f"the {len(pts)} inliers are nearly collinear in {name} (spread {s[1] / np.sqrt(len(pts)):.3g} px "
                    f"across their line, {s[0] / np.sqrt(len(pts)):.3g} px along it): the homography is undetermined")
    _, T1 = hartley_normalization(x1)
    _, T2 = hartley_normalization(x2)
    condition = homography_condition(H, T1, T2)
    if not condition <= MAX_HOMOGRAPHY_CONDITION:
        return (f"the estimated homography is near-singular (condition number {condition:.3g} in normalised "
                "coordinates): the matches do not determine a plane-to-plane mapping")
    return ""


def _adaptive_huber(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> RobustLoss:
    """Huber loss with scale 2.5 × the median symmetric transfer error of the given inliers (pixels)."""
    errors = _symmetric_unchecked(H, x1, x2)
    errors = errors[np.isfinite(errors)]
    median = float(np.median(errors)) if errors.size else 0.0
    return RobustLoss("huber", max(_HUBER_MEDIAN_FACTOR * median, 1e-9))


def estimate_homography(
    x1: np.ndarray,
    x2: np.ndarray,
    options: RansacOptions | None = None,
    rng: np.random.Generator | None = None,
    refine: bool = True,
    refine_loss: RobustLoss | None = None,
) -> HomographyResult:
    """Robust homography from putative correspondences: LO-MSAC, then nonlinear refinement.

    Runs :func:`photogram.robust.ransac.ransac` with a :class:`HomographyEstimator` (one-sided transfer
    error, threshold ``options.max_error`` in pixels; local optimisation = DLT + a few LM steps on the
    inliers). With ``refine``, the best model is then refined by :func:`refine_homography` on its
    inliers (symmetric transfer error) and the inliers recomputed, up to three times while they change.
    The default ``refine_loss`` is a Huber loss whose scale is 2.5 × the median symmetric transfer
    error of the current inliers: with Gaussian noise it changes the result very little, and it
    down-weights the heavy tail of real matches that lie within the inlier threshold (on the Oxford
    graf img1→img2 SIFT matches it lowers the median deviation from the ground-truth homography
    from 0.44 to 0.34 px).

    Rows with a NaN or inf coordinate in x1 or x2 are excluded before estimation and are never inliers.

    Args:
        x1: (N, 2) points in image 1, pixels (photogram/COLMAP convention; any consistent convention works).
        x2: (N, 2) corresponding points in image 2, pixels.
        options: RANSAC options; default ``RansacOptions(max_error=DEFAULT_MAX_ERROR_PX)`` (4 px).
        rng: random generator; default ``np.random.default_rng(0)`` (deterministic).
        refine: run the final nonlinear refinement.
        refine_loss: robust loss of the final refinement (pixels); None for the adaptive Huber loss
            above, ``RobustLoss("trivial")`` for plain least squares.
    Returns:
        A :class:`HomographyResult`; ``H`` is None with a ``message`` when fewer than 4 finite
        correspondences are given, when the points are degenerate (fewer than 4 distinct points,
        all collinear), or when RANSAC finds no model.
    Raises:
        ValueError: x1 or x2 not of shape (N, 2), or of different shapes.
    """
    x1, x2 = _check_pair(x1, x2)
    n = x1.shape[0]
    full_mask = np.zeros(n, dtype=bool)
    finite = np.all(np.isfinite(x1), axis=1) & np.all(np.isfinite(x2), axis=1)
    rows = np.flatnonzero(finite)
    if rows.size < 4:
        detail = f" ({n - rows.size} of {n} rows had NaN/inf and were excluded)" if rows.size < n else ""
        return HomographyResult(None, full_mask, 0, 0,
                                f"{rows.size} finite correspondences, a homography needs at least 4{detail}")
    a, b = x1[rows], x2[rows]
    problem = _configuration_problem(a, b)
    if problem:
        return HomographyResult(None, full_mask, 0, 0, problem)
    options = options or RansacOptions(max_error=DEFAULT_MAX_ERROR_PX)
    rng = rng if rng is not None else np.random.default_rng(0)
    estimator = HomographyEstimator(a, b)
    result = ransac(estimator, options, rng)
    if result.model is None:
        return HomographyResult(None, full_mask, 0, result.num_iterations, result.message)
    H = result.model
    inliers = result.inlier_mask
    if refine:
        for _ in range(3):
            a_in, b_in = a[inliers], b[inliers]
            loss = refine_loss if refine_loss is not None else _adaptive_huber(H, a_in, b_in)
            H_new = _refine_unchecked(H, a_in, b_in, loss, LMOptions(max_iterations=30))
            new_inliers = estimator.residuals(H_new) < options.max_error
            if np.count_nonzero(new_inliers) < 4:
                break
            changed = not np.array_equal(new_inliers, inliers)
            H, inliers = H_new, new_inliers
            if not changed:
                break
    problem = _inlier_problem(H, a[inliers], b[inliers])
    if problem:
        return HomographyResult(None, full_mask, 0, result.num_iterations, problem)
    full_mask[rows] = inliers
    return HomographyResult(H, full_mask, int(np.count_nonzero(full_mask)), result.num_iterations, "")


# --------------------------------------------------------------------------------------------------
# Decomposition into motion and plane
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HomographyDecomposition:
    """One (R, t/d, n) interpretation of a plane-induced homography H ~ K2 (R + t nᵀ / d) K1⁻¹.

    Attributes:
        cam2_from_cam1: relative pose; its translation is t / d (the plane distance d is not observable,
            so the translation is in units of d). Zero for a pure rotation.
        normal: (3,) unit plane normal in camera-1 coordinates, the plane being nᵀ X = d (d > 0 when
            the normal points away from camera 1). Zeros for a pure rotation (plane undetermined).
    """

    cam2_from_cam1: Rigid3
    normal: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        n = np.array(self.normal, dtype=np.float64).reshape(-1)
        if n.shape != (3,):
            raise ValueError(f"normal must have shape (3,), got {n.shape}")
        n.flags.writeable = False
        object.__setattr__(self, "normal", n)

    @property
    def is_pure_rotation(self) -> bool:
        """True when the translation is zero (the plane normal is then undetermined)."""
        return not np.any(self.cam2_from_cam1.translation) and not np.any(self.normal)


def _check_calibration(K: np.ndarray, name: str) -> np.ndarray:
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got {K.shape}")
    if not np.all(np.isfinite(K)) or abs(np.linalg.det(K)) <= 1e-300:
        raise ValueError(f"{name} must be finite and invertible")
    return K


def homography_from_plane(cam2_from_cam1: Rigid3, normal: np.ndarray, distance: float = 1.0,
                          K1: np.ndarray | None = None, K2: np.ndarray | None = None) -> np.ndarray:
    """The homography induced by the plane nᵀ X = d (camera-1 coordinates): H = K2 (R + t nᵀ / d) K1⁻¹.

    H&Z §13.1 (result 13.1 with the plane written nᵀX = d, i.e. v = −n/d).

    Args:
        cam2_from_cam1: relative pose (R, t).
        normal: (3,) plane normal in camera-1 coordinates (not necessarily unit; d is in its units).
        distance: d, non-zero.
        K1, K2: (3, 3) calibration matrices; identity (normalised coordinates) when None.
    Returns:
        (3, 3) H with x2 ~ H x1, scaled as :func:`normalize_homography_scale`.
    """
    n = np.asarray(normal, dtype=np.float64).reshape(-1)
    if n.shape != (3,):
        raise ValueError(f"normal must have shape (3,), got {n.shape}")
    if distance == 0 or not np.isfinite(distance):
        raise ValueError(f"distance must be finite and non-zero, got {distance}")
    K1 = np.eye(3) if K1 is None else _check_calibration(K1, "K1")
    K2 = np.eye(3) if K2 is None else _check_calibration(K2, "K2")
    G = cam2_from_cam1.rotation + np.outer(cam2_from_cam1.translation, n) / distance
    return normalize_homography_scale(K2 @ G @ np.linalg.inv(K1))


def _opposite_minor(S: np.ndarray, row: int, col: int) -> float:
    """−det of the 2x2 minor of S without ``row`` and ``col`` (Malis & Vargas' M_S,ij)."""
    r = [i for i in range(3) if i != row]
    c = [j for j in range(3) if j != col]
    return float(S[r[0], c[1]] * S[r[1], c[0]] - S[r[0], c[0]] * S[r[1], c[1]])


def _sign(x: float) -> float:
    return 1.0 if x >= 0 else -1.0


def decompose_homography(H: np.ndarray, K1: np.ndarray, K2: np.ndarray,
                         rotation_tolerance: float = 1e-3) -> list[HomographyDecomposition]:
    """All (R, t/d, n) with H ~ K2 (R + t nᵀ / d) K1⁻¹: the analytic method of Malis & Vargas.

    E. Malis and M. Vargas, "Deeper understanding of the homography decomposition for vision-based
    control", INRIA Research Report RR-6303 (2007), §3 (the method OpenCV's ``decomposeHomographyMat``
    implements); see also Ma et al., "An Invitation to 3-D Vision", §5.3.3, and H&Z §13.1.

    The Euclidean homography G = K2⁻¹ H K1 is scaled by its middle singular value (so G = R + t nᵀ/d
    up to sign); with S = GᵀG − I the two normals n_a, n_b come from the (opposite) minors of S and
    t*_a, t*_b = Rᵀ t / d in closed form, R = G (I − (2/ν) t* nᵀ) with its sign fixed by det R = +1.
    When ‖S‖_max < ``rotation_tolerance`` G is a rotation: a single solution (R, t = 0, n = 0).

    Args:
        H: (3, 3) homography x2 ~ H x1 in pixels, any scale and sign.
        K1: (3, 3) calibration matrix of camera 1 (same pixel convention as H).
        K2: (3, 3) calibration matrix of camera 2.
        rotation_tolerance: threshold on max |GᵀG − I| for the pure-rotation case (OpenCV: 1e-3).
    Returns:
        The 4 solutions in the order (R_a, t_a, n_a), (R_a, −t_a, −n_a), (R_b, t_b, n_b),
        (R_b, −t_b, −n_b) (OpenCV's order), or the single pure-rotation solution; translations are t/d
        and normals unit. An empty list for a singular or non-finite H. Use
        :func:`select_homography_solutions` to keep the physically valid ones.
    Raises:
        ValueError: bad shapes or a non-invertible K.
    """
    H = _check_homography(H)
    K1 = _check_calibration(K1, "K1")
    K2 = _check_calibration(K2, "K2")
    if not np.all(np.isfinite(H)):
        return []
    G = np.linalg.solve(K2, H @ K1)
    sv = np.linalg.svd(G, compute_uv=False)
    if not np.all(np.isfinite(sv)) or sv[1] <= 1e-12 * sv[0] or sv[2] <= 1e-12 * sv[0]:
        return []
    G = G / sv[1]
    if np.linalg.det(G) < 0:
        G = -G  # R + t nᵀ/d has det 1 + nᵀRᵀt/d > 0 when both cameras see the same side of the plane
    S = G.T @ G - np.eye(3)
    if np.max(np.abs(S)) < rotation_tolerance:
        return [HomographyDecomposition(Rigid3(project_to_so3(G), np.zeros(3)), np.zeros(3))]

    M00 = max(_opposite_minor(S, 0, 0), 0.0)
    M11 = max(_opposite_minor(S, 1, 1), 0.0)
    M22 = max(_opposite_minor(S, 2, 2), 0.0)
    r00, r11, r22 = np.sqrt(M00), np.sqrt(M11), np.sqrt(M22)
    e01 = _sign(_opposite_minor(S, 0, 1))
    e02 = _sign(_opposite_minor(S, 0, 2))
    e12 = _sign(_opposite_minor(S, 1, 2))
    k = int(np.argmax(np.abs(np.diag(S))))
    if k == 0:
        na = np.array([S[0, 0], S[0, 1] + r22, S[0, 2] + e12 * r11])
        nb = np.array([S[0, 0], S[0, 1] - r22, S[0, 2] - e12 * r11])
    elif k == 1:
        na = np.array([S[0, 1] + r22, S[1, 1], S[1, 2] - e02 * r00])
        nb = np.array([S[0, 1] - r22, S[1, 1], S[1, 2] + e02 * r00])
    else:
        na = np.array([S[0, 2] + e01 * r11, S[1, 2] + r00, S[2, 2]])
        nb = np.array([S[0, 2] - e01 * r11, S[1, 2] - r00, S[2, 2]])
    na /= np.linalg.norm(na)
    nb /= np.linalg.norm(nb)

    trace = float(np.trace(S))
    nu = 2.0 * np.sqrt(max(1.0 + trace - M00 - M11 - M22, 0.0))
    rho = np.sqrt(max(2.0 + trace + nu, 0.0))
    te = np.sqrt(max(2.0 + trace - nu, 0.0))  # ‖t_e‖, the norm of t*
    if nu <= 0:
        return []
    eps = _sign(S[k, k])
    ta_star = 0.5 * te * (eps * rho * nb - te * na)
    tb_star = 0.5 * te * (eps * rho * na - te * nb)

    solutions: list[HomographyDecomposition] = []
    for t_star, n in ((ta_star, na), (tb_star, nb)):
        R = G @ (np.eye(3) - (2.0 / nu) * np.outer(t_star, n))
        if np.linalg.det(R) < 0:
            R = -R
        R = project_to_so3(R)
        t = R @ t_star
        solutions.append(HomographyDecomposition(Rigid3(R, t), n))
        solutions.append(HomographyDecomposition(Rigid3(R, -t), -n))
    return solutions


def _depths(decomposition: HomographyDecomposition, m1: np.ndarray, m2: np.ndarray) -> np.ndarray:
    """(N, 2) depths of the ray–plane intersections in cameras 1 and 2 (plane distance d = 1).

    Camera 1: nᵀ X1 = 1 along X1 = λ1 m1 gives λ1 = 1 / (nᵀ m1). Camera 2: the plane is
    (R n)ᵀ X2 = 1 + (R n)ᵀ t (t in units of d), so λ2 = (1 + (R n)ᵀ t) / ((R n)ᵀ m2).
    """
    R = decomposition.cam2_from_cam1.rotation
    t = decomposition.cam2_from_cam1.translation
    n = decomposition.normal
    rn = R @ n
    d2 = 1.0 + rn @ t
    with np.errstate(divide="ignore", invalid="ignore"):
        lam1 = 1.0 / (m1 @ n[:2] + n[2])
        lam2 = d2 / (m2 @ rn[:2] + rn[2])
    return np.stack([lam1, lam2], axis=1)


def select_homography_solutions(
    decompositions: list[HomographyDecomposition],
    x1_normalised: np.ndarray,
    x2_normalised: np.ndarray,
    min_valid_fraction: float = 0.9,
) -> list[HomographyDecomposition]:
    """Keep the physically valid decompositions for the observed points, best first.

    A point is valid for a solution when its ray–plane intersection lies in front of both cameras:
    depth λ1 = d / (nᵀ m1) > 0 in camera 1 (the visibility test nᵀ m1 > 0 of OpenCV's
    ``filterHomographyDecompByVisibleRefpoints``) and λ2 = (d + (R n)ᵀ t) / ((R n)ᵀ m2) > 0 in camera 2
    (OpenCV tests only the denominator; the numerator also requires camera 2 on the visible side of the
    plane). A solution is kept when at least ``min_valid_fraction`` of the finite points are valid (a few
    outliers do not eliminate the true solution). Kept solutions are ranked by their number of valid
    points, ties broken by the plane facing camera 1 most directly (largest n_z: a fronto-parallel
    prior, a heuristic — two views cannot tell the two remaining solutions apart; a third view can).
    A pure-rotation solution (n = 0) is kept as is.

    Args:
        decompositions: from :func:`decompose_homography`.
        x1_normalised: (N, 2) normalised image coordinates (K1⁻¹ x, dehomogenised) in camera 1.
        x2_normalised: (N, 2) corresponding normalised coordinates in camera 2.
        min_valid_fraction: in (0, 1]; 1.0 requires every point to be valid, as OpenCV.
    Returns:
        The valid decompositions, best first (normally 1 or 2 of the 4); empty when none is valid or
        there is no finite point.
    Raises:
        ValueError: bad shapes or ``min_valid_fraction`` outside (0, 1].
    """
    m1, m2 = _check_pair(x1_normalised, x2_normalised)
    if not 0.0 < min_valid_fraction <= 1.0:
        raise ValueError(f"min_valid_fraction must be in (0, 1], got {min_valid_fraction}")
    finite = np.all(np.isfinite(m1), axis=1) & np.all(np.isfinite(m2), axis=1)
    m1, m2 = m1[finite], m2[finite]
    if m1.shape[0] == 0:
        return []
    ranked: list[tuple[int, float, int, HomographyDecomposition]] = []
    for order, dec in enumerate(decompositions):
        if dec.is_pure_rotation:
            ranked.append((m1.shape[0], 1.0, order, dec))
            continue
        depths = _depths(dec, m1, m2)
        valid = int(np.count_nonzero(np.all(depths > 0, axis=1)))
        if valid >= min_valid_fraction * m1.shape[0] and valid > 0:
            ranked.append((valid, float(dec.normal[2]), order, dec))
    ranked.sort(key=lambda item: (-item[0], -item[1], item[2]))
    return [item[3] for item in ranked]


def _normalised_points(K: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """(N, 2) normalised coordinates K⁻¹ [x; 1], dehomogenised."""
    return from_homogeneous(np.linalg.solve(K, to_homogeneous(pixels).T).T)


def pose_from_homography(H: np.ndarray, K1: np.ndarray, K2: np.ndarray, x1_pixels: np.ndarray,
                         x2_pixels: np.ndarray) -> HomographyDecomposition | None:
    """The best physically valid (R, t/d, n) of a homography for the observed (inlier) points.

    :func:`decompose_homography` followed by :func:`select_homography_solutions` on the points
    normalised by K1⁻¹ and K2⁻¹ (a pinhole model: undistort the pixels first if needed).

    Args:
        H: (3, 3) homography x2 ~ H x1, pixels.
        K1, K2: (3, 3) calibration matrices (same pixel convention as H and the points).
        x1_pixels: (N, 2) points of camera 1 (inliers of H), pixels.
        x2_pixels: (N, 2) corresponding points of camera 2, pixels.
    Returns:
        The first solution of :func:`select_homography_solutions`, or None when none is valid. With two
        views a second solution usually remains equally valid; this returns the one ranked first.
    """
    x1, x2 = _check_pair(x1_pixels, x2_pixels)
    K1 = _check_calibration(K1, "K1")
    K2 = _check_calibration(K2, "K2")
    solutions = select_homography_solutions(decompose_homography(H, K1, K2), _normalised_points(K1, x1),
                                            _normalised_points(K2, x2))
    return solutions[0] if solutions else None


def select_consistent_solutions(
    solution_sets: list[list[HomographyDecomposition]],
) -> tuple[list[HomographyDecomposition | None], np.ndarray | None]:
    """One decomposition per homography so that all agree on the plane: the multi-view disambiguation.

    With two views a plane-induced homography generally leaves two physically valid (R, t/d, n)
    (:func:`select_homography_solutions`); both reproduce H exactly, so no two-view cost can tell them
    apart. The homographies H₁ₖ (k = 2…V) from one reference view 1 to the others, induced by the same
    plane, share its normal n in camera-1 coordinates (and its distance d, the unit of every t/d): the
    true solutions agree on n, the spurious ones (which depend on each motion) do not (Malis & Vargas,
    INRIA RR-6303, §4; Ma et al., "An Invitation to 3-D Vision", §5.3.3).

    Every non-rotation solution's normal is a candidate plane normal; the candidate with the smallest
    sum over the sets of the angle to the nearest normal of that set wins, each set's solution nearest
    to it is chosen, and the choice is repeated once with their mean normal.

    Args:
        solution_sets: for each homography H₁ₖ of the reference view, its valid decompositions (e.g. the
            output of :func:`select_homography_solutions`, all normals in camera-1 coordinates).
    Returns:
        (chosen, normal): ``chosen[k]`` is the decomposition chosen for set k (the pure-rotation solution
        of a set that has only that, None for an empty set); ``normal`` is the (3,) unit mean of the
        chosen normals, or None when no set has a plane normal.
    """
    def angles(normal: np.ndarray, solutions: list[HomographyDecomposition]) -> np.ndarray:
        planar = [s for s in solutions if not s.is_pure_rotation]
        if not planar:
            return np.zeros(0)
        cosines = np.array([s.normal for s in planar]) @ normal
        return np.arccos(np.clip(cosines, -1.0, 1.0))

    candidates = [s.normal for sols in solution_sets for s in sols if not s.is_pure_rotation]
    chosen: list[HomographyDecomposition | None] = [
        (sols[0] if sols else None) for sols in solution_sets]
    if not candidates:
        return chosen, None

    def choose(normal: np.ndarray) -> tuple[float, list[HomographyDecomposition | None]]:
        total, picks = 0.0, []
        for sols in solution_sets:
            a = angles(normal, sols)
            if a.size == 0:
                picks.append(sols[0] if sols else None)
                continue
            planar = [s for s in sols if not s.is_pure_rotation]
            k = int(np.argmin(a))
            total += float(a[k])
            picks.append(planar[k])
        return total, picks

    costs = [choose(c)[0] for c in candidates]
    best = candidates[int(np.argmin(costs))]
    _, chosen = choose(best)
    normals = np.array([s.normal for s in chosen if s is not None and not s.is_pure_rotation])
    mean = normals.sum(axis=0)
    mean /= np.linalg.norm(mean)
    _, chosen = choose(mean)
    normals = np.array([s.normal for s in chosen if s is not None and not s.is_pure_rotation])
    mean = normals.sum(axis=0)
    return chosen, mean / np.linalg.norm(mean)
