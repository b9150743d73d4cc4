"""Projective reconstruction geometry: canonical cameras from F, projective triangulation, DLT
resection, camera normalisation and decomposition.

From image correspondences alone, cameras and points are determined up to a 3D projective
transformation H (4x4): ``P X = (P H)(H⁻¹ X)`` (Hartley & Zisserman, "Multiple View Geometry", 2nd
ed., §10.2). The functions here work in any such projective frame:

* :func:`canonical_cameras`: P1 = [I | 0], P2 = [[e']ₓF | e'] for a fundamental matrix (H&Z §9.5.3,
  Result 9.14);
* :func:`triangulate_projective`: homogeneous linear triangulation (H&Z §12.2), points as unit
  4-vectors so points at (or beyond) the plane at infinity of the frame stay representable;
* :func:`resection_dlt`, :class:`ResectionEstimator`, :func:`estimate_projective_camera`: a 3x4
  camera from ≥ 6 2D–3D correspondences by the normalised DLT (H&Z §7.1, Algorithm 7.1), robustly on
  the generic LO-MSAC engine, then a nonlinear refinement of the reprojection error (§7.2);
* :func:`normalize_cameras`, :func:`decompose_projection` (RQ, H&Z §6.2.4),
  :func:`pose_from_projection` for a metric camera once the frame has been upgraded.

Image coordinates: every function takes whatever 2D coordinates the cameras map to. The projective
mapper works in *normalised* image coordinates (:func:`image_normalization`: centre at the origin,
half the image-size sum as unit) for conditioning, with residuals scaled back to pixels by
``error_scale``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from photogram.geometry.normalization import check_points2d, hartley_normalization
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import skew
from photogram.geometry.triangulation import dlt_kernel
from photogram.optim.dense_lm import LMOptions, levenberg_marquardt
from photogram.robust.losses import RobustLoss
from photogram.robust.ransac import RansacOptions, ransac

#: a projected point whose third coordinate is below this fraction of its norm is at infinity
_AT_INFINITY = 1e-12


# ------------------------------------------------------------------------------------------------
# Image normalisation and camera normalisation
# ------------------------------------------------------------------------------------------------

def image_normalization(width: float, height: float) -> np.ndarray:
    """(3, 3) T with x_n = T·x: the image centre (w/2, h/2) (COLMAP pixel convention) to the origin,
    and (w + h)/2 pixels to one unit, so a typical focal length is about 1 (H&Z §19.3.1; Pollefeys et
    al., "Visual modeling with a hand-held camera", IJCV 2004, §4.3)."""
    s = 0.5 * (float(width) + float(height))
    if not s > 0:
        raise ValueError(f"image_normalization: image size must be positive, got {width}x{height}")
    return np.array([[1.0 / s, 0.0, -0.5 * width / s], [0.0, 1.0 / s, -0.5 * height / s], [0.0, 0.0, 1.0]])


def _as_cameras(P: np.ndarray, name: str = "cameras") -> np.ndarray:
    m = np.asarray(P, dtype=np.float64)
    if m.shape == (3, 4):
        m = m[None]
    if m.ndim != 3 or m.shape[1:] != (3, 4):
        raise ValueError(f"{name} must have shape (V, 3, 4) or (3, 4), got {np.shape(P)}")
    return m


def _as_homogeneous_points(X: np.ndarray, name: str = "points") -> np.ndarray:
    m = np.asarray(X, dtype=np.float64)
    if m.ndim != 2 or m.shape[1] != 4:
        raise ValueError(f"{name} must have shape (N, 4) (homogeneous), got {m.shape}")
    return m


def normalize_cameras(P: np.ndarray) -> np.ndarray:
    """Unit Frobenius norm, sign such that det(P[:, :3]) ≥ 0 (so a metric P is +K[R | t] with det R =
    +1 and points in front have positive depth).

    Args:
        P: (V, 3, 4) or (3, 4) camera matrices.
    Returns:
        The normalised cameras, same shape.
    """
    m = _as_cameras(P)
    norms = np.linalg.norm(m, axis=(1, 2))
    if np.any(~(norms > 0)):
        raise ValueError("normalize_cameras: a camera matrix is zero or not finite")
    sign = np.where(np.linalg.det(m[:, :, :3]) < 0, -1.0, 1.0)
    out = m * (sign / norms)[:, None, None]
    return out if np.ndim(P) == 3 else out[0]


def normalize_points(X: np.ndarray) -> np.ndarray:
    """(N, 4) homogeneous points scaled to unit norm with the last coordinate ≥ 0 (NaN rows stay NaN)."""
    m = _as_homogeneous_points(X)
    norms = np.linalg.norm(m, axis=1, keepdims=True)
    sign = np.where(m[:, 3:] < 0, -1.0, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return m * sign / norms


def homogeneous_normalization(X: np.ndarray) -> np.ndarray:
    """(4, 4) U with X' = U·X isotropic in R⁴: U = (Σ XᵢXᵢᵀ / N)^(-1/2) over the unit, finite rows.

    The projective counterpart of Hartley's normalisation (H&Z §4.4.4) for the DLT: it conditions the
    design matrix whatever the frame, also when the plane at infinity of the frame cuts through the
    points (where centring dehomogenised points would fail). The identity for fewer than 4 rows.
    """
    m = _as_homogeneous_points(X)
    m = m[np.all(np.isfinite(m), axis=1)]
    if len(m) < 4:
        return np.eye(4)
    u = m / np.linalg.norm(m, axis=1, keepdims=True)
    lam, V = np.linalg.eigh(u.T @ u / len(u))
    lam = np.maximum(lam, 1e-12 * lam[-1])
    return (V / np.sqrt(lam)) @ V.T


# ------------------------------------------------------------------------------------------------
# Two-view initialisation and triangulation
# ------------------------------------------------------------------------------------------------

def canonical_cameras(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The canonical projective camera pair of a fundamental matrix (H&Z §9.5.3, Result 9.14).

    Args:
        F: (3, 3) rank-2 fundamental matrix, x2ᵀ F x1 = 0.
    Returns:
        (P1, P2), each (3, 4): P1 = [I | 0], P2 = [[e']ₓF | e'] with e' the left null vector of F
        (the epipole in image 2, unit norm); P2 is scaled to unit Frobenius norm.
    """
    F = np.asarray(F, dtype=np.float64)
    if F.shape != (3, 3) or not np.all(np.isfinite(F)):
        raise ValueError(f"canonical_cameras: F must be a finite (3, 3) matrix, got shape {F.shape}")
    U, S, _ = np.linalg.svd(F)
    if not S[1] > 1e-12 * S[0]:
        raise ValueError("canonical_cameras: F has rank < 2 (no epipolar geometry)")
    e2 = U[:, 2]
    P1 = np.hstack([np.eye(3), np.zeros((3, 1))])
    P2 = np.hstack([skew(e2) @ F, e2[:, None]])
    return P1, P2 / np.linalg.norm(P2)


def triangulate_projective(P: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linear (DLT) triangulation in a projective frame (H&Z §12.2), homogeneous output.

    For each point, the unit X minimising ‖A X‖ with rows ``x P₃ − P₁``, ``y P₃ − P₂`` per view that
    sees it. The coordinates should be normalised (:func:`image_normalization`) for conditioning.

    Args:
        P: (V, 3, 4) camera matrices of any projective frame.
        x: (N, V, 2) image coordinates of each point in each view; NaN where unseen.
    Returns:
        (N, 4) unit homogeneous points with X[3] ≥ 0; NaN rows for points seen in fewer than two views.
    """
    cams = _as_cameras(P)
    obs = np.asarray(x, dtype=np.float64)
    if obs.ndim != 3 or obs.shape[1:] != (cams.shape[0], 2):
        raise ValueError(f"x must have shape (N, {cams.shape[0]}, 2), got {obs.shape}")
    n = obs.shape[0]
    out = np.empty((n, 4))
    if n == 0:
        return out
    num_seen = np.empty(n, dtype=np.int64)
    scale = np.linalg.norm(cams, axis=(1, 2))  # equal row weights per view
    dlt_kernel(np.ascontiguousarray(cams / scale[:, None, None]), np.ascontiguousarray(obs), out, num_seen)
    return normalize_points(out)


def project_homogeneous(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """(N, 2) projections of (N, 4) points by one (3, 4) camera, or by (N, 3, 4) cameras one per
    point; inf where a point is at infinity for its camera."""
    cams = np.asarray(P, dtype=np.float64)
    pts = _as_homogeneous_points(X)
    y = pts @ cams.T if cams.ndim == 2 else np.einsum("nij,nj->ni", cams, pts)
    w = y[:, 2:]
    bad = ~(np.abs(w) > _AT_INFINITY * np.linalg.norm(y, axis=1, keepdims=True))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = y[:, :2] / np.where(bad, 1.0, w)
    out[bad[:, 0]] = np.inf
    return out


# ------------------------------------------------------------------------------------------------
# Resection (camera from 2D–3D correspondences)
# ------------------------------------------------------------------------------------------------

def _dlt_camera(xn: np.ndarray, Xn: np.ndarray) -> np.ndarray | None:
    """Unit P' minimising the algebraic DLT error of normalised x (N, 2) and X (N, 4), N ≥ 6."""
    n = len(xn)
    A = np.zeros((2 * n, 12))
    A[0::2, 0:4] = Xn
    A[0::2, 8:12] = -xn[:, :1] * Xn
    A[1::2, 4:8] = Xn
    A[1::2, 8:12] = -xn[:, 1:] * Xn
    if not np.all(np.isfinite(A)):
        return None
    try:
        _, S, Vt = np.linalg.svd(A, full_matrices=n < 6)
    except np.linalg.LinAlgError:
        return None
    # a second (near) null vector means the points do not determine P (coplanar, collinear...)
    if len(S) >= 11 and S[10] <= 1e-9 * S[0]:
        return None
    return Vt[-1].reshape(3, 4)


def resection_dlt(points2d: np.ndarray, points3d: np.ndarray) -> np.ndarray | None:
    """Camera matrix from ≥ 6 2D–3D correspondences by the normalised DLT (H&Z §7.1, Algorithm 7.1).

    Args:
        points2d: (N, 2) image coordinates.
        points3d: (N, 4) homogeneous points (any projective frame).
    Returns:
        (3, 4) P with x ~ P X, unit Frobenius norm; None when the points do not determine it (fewer
        than 6, or a degenerate configuration such as coplanar points).
    """
    x = check_points2d(points2d, "points2d")
    X = _as_homogeneous_points(points3d, "points3d")
    if len(x) != len(X):
        raise ValueError(f"resection_dlt: {len(x)} 2D points but {len(X)} 3D points")
    if len(x) < 6:
        return None
    xn, T = hartley_normalization(x)
    U = homogeneous_normalization(X)
    Xn = normalize_points(X @ U.T)
    Pn = _dlt_camera(xn, Xn)
    if Pn is None:
        return None
    P = np.linalg.solve(T, Pn) @ U
    return P / np.linalg.norm(P)


def householder_basis(u: np.ndarray) -> np.ndarray:
    """Orthonormal bases of the tangent spaces of the unit sphere (H&Z §A6.9.2, over-parameterisation).

    The first n − 1 columns of the Householder reflection that maps the last axis onto ∓u: a step δ
    (n − 1,) moves u to (u + B δ)/‖u + B δ‖ (cameras on S¹¹, homogeneous points on S³).

    Args:
        u: (..., n) unit vectors.
    Returns:
        (..., n, n − 1) bases B, orthonormal columns orthogonal to u.
    """
    u = np.asarray(u, dtype=np.float64)
    n = u.shape[-1]
    v = u.copy()
    v[..., -1] += np.where(u[..., -1] < 0, -1.0, 1.0)
    vv = np.einsum("...i,...i->...", v, v)
    H = np.eye(n) - 2.0 * v[..., :, None] * v[..., None, :] / vv[..., None, None]
    return H[..., :, : n - 1]


def _reprojection_and_jacobian(P: np.ndarray, X: np.ndarray, x: np.ndarray, scale: float
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Residuals scale·(π(P X) − x) (N, 2), their Jacobian w.r.t. vec(P) row-major (N, 2, 12) and a
    validity mask (N,) (point not at infinity for P)."""
    y = X @ P.T
    w = y[:, 2]
    valid = np.abs(w) > _AT_INFINITY * np.linalg.norm(y, axis=1)
    inv = np.where(valid, 1.0 / np.where(valid, w, 1.0), 0.0)
    r = scale * (y[:, :2] * inv[:, None] - x)
    r[~valid] = 0.0
    A = np.zeros((len(X), 2, 3))
    A[:, 0, 0] = A[:, 1, 1] = scale * inv
    A[:, 0, 2] = -scale * y[:, 0] * inv * inv
    A[:, 1, 2] = -scale * y[:, 1] * inv * inv
    J = np.einsum("nar,nc->narc", A, X).reshape(len(X), 2, 12)
    return r, J, valid


def refine_projective_camera(P: np.ndarray, points2d: np.ndarray, points3d: np.ndarray,
                             loss: RobustLoss | None = None, error_scale: float = 1.0,
                             options: LMOptions | None = None) -> np.ndarray:
    """Minimise the (robust) reprojection error of one projective camera, points held fixed (H&Z §7.2).

    P moves on the unit sphere of R¹² (11 dof): P ← (P + δP)/‖P + δP‖ with δP in the tangent space.

    Args:
        P: (3, 4) initial camera.
        points2d: (N, 2) observations; points3d: (N, 4) homogeneous points.
        loss: robust loss on each squared residual (scale in the units of ``error_scale`` × image
            coordinates, e.g. pixels).
        error_scale: multiplies the residuals (pixels per image unit).
        options: LM stopping rules.
    Returns:
        (3, 4) refined camera, unit norm, sign as :func:`normalize_cameras`.
    """
    x = check_points2d(points2d, "points2d")
    X = _as_homogeneous_points(points3d, "points3d")
    # optimise in Hartley-normalised image and homogeneous-normalised space coordinates (conditioning);
    # the residuals keep their units: a similarity T scales image distances by T[0, 0]
    xn, T = hartley_normalization(x)
    U = homogeneous_normalization(X)
    Xn = normalize_points(X @ U.T)
    P0 = normalize_cameras(T @ np.asarray(P, dtype=np.float64) @ np.linalg.inv(U))
    scale = float(error_scale) / T[0, 0]

    def evaluate(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r, J, _ = _reprojection_and_jacobian(p, Xn, xn, scale)
        return r, J @ householder_basis(p.reshape(12))

    def retract(p: np.ndarray, delta: np.ndarray) -> np.ndarray:
        q = p.reshape(12) + householder_basis(p.reshape(12)) @ delta
        return (q / np.linalg.norm(q)).reshape(3, 4)

    result = levenberg_marquardt(evaluate, P0, retract, loss, options or LMOptions(max_iterations=30,
                                                                                     function_tolerance=1e-10))
    return normalize_cameras(np.linalg.solve(T, result.x) @ U)


class ResectionEstimator:
    """Projective camera from 2D–3D correspondences for :func:`~photogram.robust.ransac.ransac`:
    6-point DLT samples, DLT refits on the inliers; residuals are reprojection errors.

    Args:
        points2d: (N, 2) image coordinates (normalised coordinates recommended).
        points3d: (N, 4) homogeneous points.
        error_scale: multiplies the residuals (pixels per image unit), so thresholds are in pixels.
    """

    sample_size = 6

    def __init__(self, points2d: np.ndarray, points3d: np.ndarray, error_scale: float = 1.0) -> None:
        self.x = check_points2d(points2d, "points2d")
        self.X = _as_homogeneous_points(points3d, "points3d")
        if len(self.x) != len(self.X):
            raise ValueError(f"ResectionEstimator: {len(self.x)} 2D points but {len(self.X)} 3D points")
        self.num_data = len(self.x)
        self.error_scale = float(error_scale)
        finite = np.all(np.isfinite(self.x), axis=1) & np.all(np.isfinite(self.X), axis=1)
        x_ok = self.x[finite] if finite.any() else np.zeros((1, 2))
        _, self.T = hartley_normalization(x_ok)
        self.U = homogeneous_normalization(self.X[finite]) if finite.any() else np.eye(4)
        self.xn = self.x @ self.T[:2, :2].T + self.T[:2, 2]
        self.Xn = normalize_points(self.X @ self.U.T)

    def _denormalise(self, Pn: np.ndarray | None) -> np.ndarray | None:
        if Pn is None:
            return None
        P = np.linalg.solve(self.T, Pn) @ self.U
        return P / np.linalg.norm(P)

    def fit(self, sample: np.ndarray) -> list[np.ndarray]:
        P = self._denormalise(_dlt_camera(self.xn[sample], self.Xn[sample]))
        return [] if P is None else [P]

    def residuals(self, model: np.ndarray) -> np.ndarray:
        proj = project_homogeneous(model, self.X)
        with np.errstate(invalid="ignore"):
            return self.error_scale * np.linalg.norm(proj - self.x, axis=1)

    #: local optimisation refits on at most this many inliers (evenly spaced): it only ranks models,
    #: the final nonlinear refinement uses them all
    max_refit = 256

    def refine(self, model: np.ndarray, inliers: np.ndarray) -> np.ndarray | None:
        if len(inliers) < 6:
            return None
        if len(inliers) > self.max_refit:
            inliers = inliers[np.linspace(0, len(inliers) - 1, self.max_refit).astype(np.int64)]
        return self._denormalise(_dlt_camera(self.xn[inliers], self.Xn[inliers]))


@dataclass
class ResectionResult:
    """Outcome of :func:`estimate_projective_camera`: P (3, 4) or None, inliers (N,), iterations, message."""

    P: np.ndarray | None
    inlier_mask: np.ndarray
    num_iterations: int = 0
    message: str = ""

    @property
    def success(self) -> bool:
        return self.P is not None

    @property
    def num_inliers(self) -> int:
        return int(np.count_nonzero(self.inlier_mask))


def estimate_projective_camera(points2d: np.ndarray, points3d: np.ndarray, options: RansacOptions,
                               rng: np.random.Generator | None = None, error_scale: float = 1.0,
                               refine: bool = True) -> ResectionResult:
    """Robust projective resection: LO-MSAC over 6-point DLT samples, then a Cauchy-robust
    nonlinear refinement of the reprojection error on the inliers (H&Z §7.1–7.2).

    Args:
        points2d: (N, 2) image coordinates; points3d: (N, 4) homogeneous points (same frame as the
            cameras to be added); rows with NaN are outliers.
        options: engine options; ``max_error`` in the units of ``error_scale`` × image coordinates.
        rng: seeded generator (default seed 0).
        error_scale: pixels per image unit (1 for pixel coordinates).
        refine: run the final nonlinear refinement.
    Returns:
        A :class:`ResectionResult` with P normalised as :func:`normalize_cameras`.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    estimator = ResectionEstimator(points2d, points3d, error_scale)
    result = ransac(estimator, options, rng)
    if result.model is None:
        return ResectionResult(None, result.inlier_mask, result.num_iterations, result.message)
    P = result.model
    if refine:
        inl = np.flatnonzero(result.inlier_mask)
        P = refine_projective_camera(P, estimator.x[inl], estimator.X[inl],
                                     RobustLoss("cauchy", 0.5 * options.max_error), error_scale)
    residuals = estimator.residuals(P)
    return ResectionResult(normalize_cameras(P), residuals < options.max_error, result.num_iterations)


# ------------------------------------------------------------------------------------------------
# Metric cameras
# ------------------------------------------------------------------------------------------------

def decompose_projection(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P ∝ K [R | t] by the RQ decomposition of its left 3x3 block (H&Z §6.2.4).

    Args:
        P: (3, 4) finite camera (det P[:, :3] ≠ 0), any scale or sign.
    Returns:
        (K (3, 3) upper triangular with positive diagonal and K[2, 2] = 1 (skew kept), R (3, 3) with
        det +1, t (3,)), so the points in front of the camera have positive depth when ``P`` has the
        sign of :func:`normalize_cameras`.
    """
    P = np.asarray(P, dtype=np.float64)
    if P.shape != (3, 4):
        raise ValueError(f"decompose_projection: P must have shape (3, 4), got {P.shape}")
    M = P[:, :3]
    d = np.linalg.det(M)
    if not (np.isfinite(d) and abs(d) > 1e-300):
        raise ValueError("decompose_projection: P[:, :3] is singular (camera at infinity)")
    sign = 1.0 if d > 0 else -1.0
    K, R = scipy.linalg.rq(sign * M)
    D = np.diag(np.where(np.diag(K) < 0, -1.0, 1.0))
    K, R = K @ D, D @ R
    t = np.linalg.solve(K, sign * P[:, 3])
    return K / K[2, 2], R, t


def pose_from_projection(P: np.ndarray, K: np.ndarray) -> Rigid3:
    """The pose ``cam_from_world`` of a metric camera P ∝ K [R | t] for a given K: the rotation
    closest (Frobenius) to K⁻¹P[:, :3] up to scale, the translation with the same scale.

    Args:
        P: (3, 4) metric camera (any scale; the sign is chosen so that det R = +1).
        K: (3, 3) calibration matrix.
    """
    A = np.linalg.solve(np.asarray(K, dtype=np.float64), np.asarray(P, dtype=np.float64))
    if np.linalg.det(A[:, :3]) < 0:
        A = -A
    U, S, Vt = np.linalg.svd(A[:, :3])
    R = U @ Vt
    return Rigid3(R, A[:, 3] / float(np.mean(S)))


__all__ = [
    "ResectionEstimator",
    "ResectionResult",
    "canonical_cameras",
    "decompose_projection",
    "estimate_projective_camera",
    "homogeneous_normalization",
    "householder_basis",
    "image_normalization",
    "normalize_cameras",
    "normalize_points",
    "pose_from_projection",
    "project_homogeneous",
    "refine_projective_camera",
    "resection_dlt",
    "triangulate_projective",
]
