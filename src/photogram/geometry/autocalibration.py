"""Auto-calibration: upgrade a projective reconstruction to metric through the absolute dual quadric.

Hartley & Zisserman, "Multiple View Geometry", 2nd ed., ch. 19. The absolute dual quadric Q*∞ (4x4,
symmetric, rank 3) projects into every view as the dual image of the absolute conic,
ω*ᵢ = Pᵢ Q*∞ Pᵢᵀ = Kᵢ Kᵢᵀ (up to scale, eq. 19.6). Once Q*∞ is known, the rectifying homography H
with Q*∞ = H Ĩ Hᵀ, Ĩ = diag(1, 1, 1, 0), takes the cameras to metric (Pᵢ H) and the points with them
(H⁻¹ Xⱼ), and each metric camera decomposes into Kᵢ [Rᵢ | tᵢ] (RQ, §6.2.4).

Steps of :func:`autocalibrate`:

1. image coordinates normalised per view (:func:`~photogram.geometry.projective.image_normalization`,
   centre to the origin, (w + h)/2 to one), so a plausible focal length is about 1 and the
   principal point about 0 (§19.3.1, "normalization of image coordinates");
2. linear estimate of Q*∞ (§19.3.1, Table 19.2 / Pollefeys et al., "Visual modeling with a hand-held
   camera", IJCV 2004, §4.3): per view, the equations ω*₀₁ = 0 (zero skew), ω*₀₂ = ω*₁₂ = 0
   (principal point at the centre), ω*₀₀ = ω*₁₁ (unit aspect ratio) and the weak ω*₀₀ = ω*₂₂,
   ω*₁₁ = ω*₂₂ (focal about 1), each weighted by its expected deviation and by 1/ω*₂₂ (iterated);
   the least-squares Q*∞ has its smallest eigenvalue zeroed (rank 3) and the sign that makes it
   positive semi-definite;
3. robustness: RANSAC over view triplets on the generic engine (:mod:`photogram.robust.ransac`): a
   sample of 3 views gives a linear Q*∞, scored by how plausible the intrinsics it implies in every
   view are (ω* positive definite, focal length within a range, small skew, unit aspect ratio,
   principal point near the centre);
4. nonlinear refinement (§19.3.2 / §19.5.2): in the frame where a reference camera is [I | 0],
   Q*∞ = [[KKᵀ, −KKᵀp], [−pᵀKKᵀ, pᵀKKᵀp]] (eq. 19.8) is parameterised by the plane at infinity
   (p, 1) and the zero-skew, unit-aspect K = [[f, 0, u], [0, f, v], [0, 0, 1]] of each group of views
   that share intrinsics; the residuals ω*ᵢ/ω*ᵢ,₂₂ − KᵢKᵢᵀ are minimised by Levenberg–Marquardt
   with analytic Jacobians. The principal points are free when the views determine them (2 constraints
   per view and group, §19.3 Table 19.1 counting), else held at the image centre;
5. H = T·[[K_ref, 0], [−pᵀK_ref, 1]] (eq. 19.11 with T the frame change).

:func:`critical_motion_warnings` flags the configurations where self-calibration is ambiguous (H&Z
§19.9 and Sturm, "Critical motion sequences for monocular self-calibration and uncalibrated
Euclidean reconstruction", CVPR 1997; Sturm, "Critical motion sequences for the self-calibration of
cameras and stereo systems with variable focal length", IVC 2002): no translation (pure rotation), no
rotation or parallel optical axes, and — for varying focal lengths — optical axes meeting in one point.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from photogram.geometry.projective import (
    decompose_projection,
    image_normalization,
    normalize_cameras,
    pose_from_projection,
)
from photogram.geometry.rigid import Rigid3
from photogram.optim.dense_lm import LMOptions, levenberg_marquardt
from photogram.robust.ransac import RansacOptions, ransac


class AutoCalibrationError(ValueError):
    """Auto-calibration cannot upgrade the reconstruction (too few views, no plausible quadric)."""


@dataclass(frozen=True)
class AutoCalibrationOptions:
    """Options of :func:`autocalibrate`. Lengths are in normalised image units ((w + h)/2 pixels).

    Attributes:
        min_focal, max_focal: plausible focal lengths (0.1 and 10 cover 0.6° to 170° fields of view).
        max_skew: plausible |skew| / f.
        max_aspect_deviation: plausible |f_y / f_x − 1|.
        max_principal_point: plausible distance of the principal point from the image centre.
        linear_sigmas: expected deviation of (skew ω*₀₁, principal point ω*₀₂ and ω*₁₂, aspect
            ω*₀₀ − ω*₁₁, focal ω*₀₀ − ω*₂₂ and ω*₁₁ − ω*₂₂) in the linear equations.
        linear_reweighting: re-solves with the weights 1/ω*₂₂ of the previous solution.
        ransac_min_iterations, ransac_max_iterations, confidence: RANSAC over view triplets.
        refine: run the nonlinear refinement.
        principal_point: "auto" (free when the views determine it, else at the image centre), "free"
            or "centre" in the refinement.
        max_principal_point_sigma: with "auto", principal points whose standard deviation (from the
            refinement's covariance) exceeds this are held at the image centre instead.
        lm: stopping rules of the refinement.
    """

    min_focal: float = 0.1
    max_focal: float = 10.0
    max_skew: float = 0.05
    max_aspect_deviation: float = 0.05
    max_principal_point: float = 0.25
    linear_sigmas: tuple[float, float, float, float] = (0.01, 0.1, 0.01, 9.0)
    linear_reweighting: int = 2
    ransac_min_iterations: int = 50
    ransac_max_iterations: int = 1000
    confidence: float = 0.999
    refine: bool = True
    principal_point: str = "auto"
    max_principal_point_sigma: float = 0.01
    lm: LMOptions = field(default_factory=lambda: LMOptions(max_iterations=100, function_tolerance=1e-15))

    def __post_init__(self) -> None:
        if not 0 < self.min_focal < self.max_focal:
            raise ValueError(f"AutoCalibrationOptions: need 0 < min_focal < max_focal, got {self.min_focal}, "
                             f"{self.max_focal}")
        if self.principal_point not in ("auto", "free", "centre"):
            raise ValueError(f"AutoCalibrationOptions.principal_point must be auto, free or centre, got "
                             f"{self.principal_point!r}")


@dataclass
class AutoCalibrationResult:
    """Outcome of :func:`autocalibrate`.

    Attributes:
        H: (4, 4) rectifying homography: Pᵢ H are metric cameras (pixel coordinates), H⁻¹ X metric points.
        Q: (4, 4) absolute dual quadric of the input frame, Q = H Ĩ Hᵀ, unit Frobenius norm.
        calibration_matrices: (V, 3, 3) Kᵢ in pixels (zero skew, unit aspect ratio), the same for the
            views of one group.
        groups: (V,) group of each view (views of a group share K).
        inlier_mask: (V,) views whose intrinsics are plausible under Q (the others were not used).
        principal_point_free: whether the refinement estimated the principal points.
        algebraic_rms: RMS of the refined residuals ω*ᵢ/ω*ᵢ,₂₂ − KᵢKᵢᵀ (normalised units²).
        num_iterations: RANSAC samples drawn.
        notes: what was decided on the way (e.g. a refinement rejected).
    """

    H: np.ndarray
    Q: np.ndarray
    calibration_matrices: np.ndarray
    groups: np.ndarray
    inlier_mask: np.ndarray
    principal_point_free: bool
    algebraic_rms: float
    num_iterations: int
    notes: list[str] = field(default_factory=list)


# ------------------------------------------------------------------------------------------------
# Linear estimation
# ------------------------------------------------------------------------------------------------

_IU = np.triu_indices(4)  # the 10 unknowns of Q: (0,0) (0,1) (0,2) (0,3) (1,1) (1,2) (1,3) (2,2) (2,3) (3,3)


def _omega_coefficients(P: np.ndarray, a: int, b: int) -> np.ndarray:
    """(V, 10) coefficients c with ω*_ab = Pₐ Q P_bᵀ = c · q for the 10 upper-triangular entries q of Q."""
    outer = P[:, a, :, None] * P[:, b, None, :]
    sym = outer + np.swapaxes(outer, 1, 2)
    c = sym[:, _IU[0], _IU[1]]
    c[:, _IU[0] == _IU[1]] *= 0.5
    return c


def _quadric_from_vector(q: np.ndarray) -> np.ndarray:
    Q = np.zeros((4, 4))
    Q[_IU] = q
    return Q + np.triu(Q, 1).T


def _rank3_psd(Q: np.ndarray) -> np.ndarray | None:
    """The closest rank-3 matrix (smallest |eigenvalue| zeroed), signed to be positive semi-definite;
    None when the three remaining eigenvalues do not share a sign (no real metric upgrade)."""
    lam, V = np.linalg.eigh(Q)
    order = np.argsort(np.abs(lam))
    keep = lam[order[1:]]
    if not (np.all(keep > 0) or np.all(keep < 0)):
        return None
    lam = lam.copy()
    lam[order[0]] = 0.0
    Q3 = (V * lam) @ V.T
    if keep[0] < 0:
        Q3 = -Q3
    return Q3 / np.linalg.norm(Q3)


def linear_dual_quadric(cameras: np.ndarray, sigmas: tuple[float, float, float, float] = (0.01, 0.1, 0.01, 9.0),
                        reweighting: int = 2) -> np.ndarray | None:
    """Linear estimate of the absolute dual quadric from normalised cameras (H&Z §19.3.1).

    Args:
        cameras: (V, 3, 4) cameras in normalised image coordinates (focal about 1, principal point
            about 0), V ≥ 3.
        sigmas: expected deviations of skew (ω*₀₁), principal point (ω*₀₂, ω*₁₂), aspect (ω*₀₀ − ω*₁₁)
            and focal (ω*₀₀ − ω*₂₂, ω*₁₁ − ω*₂₂) terms; the equations are divided by them.
        reweighting: extra solves with each view's equations divided by its ω*₂₂.
    Returns:
        (4, 4) Q*∞, rank 3, positive semi-definite, unit norm; None when the solution is not of that
        kind (e.g. a critical or inconsistent set of views).
    """
    P = normalize_cameras(cameras)
    if len(P) < 3:
        raise AutoCalibrationError(f"linear_dual_quadric: {len(P)} views; the linear method needs at least 3")
    s_skew, s_pp, s_aspect, s_focal = sigmas
    c = {(a, b): _omega_coefficients(P, a, b) for a in range(3) for b in range(a, 3)}
    rows = np.stack([c[0, 1] / s_skew, c[0, 2] / s_pp, c[1, 2] / s_pp, (c[0, 0] - c[1, 1]) / s_aspect,
                     (c[0, 0] - c[2, 2]) / s_focal, (c[1, 1] - c[2, 2]) / s_focal], axis=1)  # (V, 6, 10)
    nu = np.ones(len(P))
    Q = None
    for _ in range(1 + max(0, reweighting)):
        A = (rows / nu[:, None, None]).reshape(-1, 10)
        _, _, Vt = np.linalg.svd(A, full_matrices=False)
        Q = _rank3_psd(_quadric_from_vector(Vt[-1]))
        if Q is None:
            return None
        nu_new = c[2, 2] @ Q[_IU]
        if not np.all(nu_new > 0):
            break
        nu = nu_new / np.median(nu_new)
    return Q


def _upper_cholesky(omega: np.ndarray) -> np.ndarray | None:
    """(..., 3, 3) upper-triangular K with K Kᵀ = ω and K[2, 2] = 1; None when some ω is not
    positive definite."""
    J = np.eye(3)[::-1]
    try:
        L = np.linalg.cholesky(J @ omega @ J)
    except np.linalg.LinAlgError:
        return None
    K = J @ L @ J
    return K / K[..., 2:3, 2:3]


def _intrinsics_from_quadric(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K (V, 3, 3) normalised, ok (V,)): Kᵢ from ω*ᵢ = Pᵢ Q Pᵢᵀ (NaN and ok False where ω*ᵢ is not
    positive definite)."""
    omega = np.einsum("vij,jk,vlk->vil", P, Q, P)
    omega = 0.5 * (omega + np.swapaxes(omega, 1, 2))
    K = np.full((len(P), 3, 3), np.nan)
    ok = np.zeros(len(P), dtype=bool)
    pd = (omega[:, 2, 2] > 0) & np.all(np.linalg.eigvalsh(omega) > 0, axis=1)
    if pd.any():
        Kpd = _upper_cholesky(omega[pd])
        if Kpd is not None:
            K[pd], ok[pd] = Kpd, True
    return K, ok


def _plausibility(K: np.ndarray, ok: np.ndarray, options: AutoCalibrationOptions) -> np.ndarray:
    """(V,) residual of each view's intrinsics: ≤ 1 when plausible (inf outside the focal range)."""
    f = 0.5 * (K[:, 0, 0] + K[:, 1, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        skew = K[:, 0, 1] / f
        aspect = K[:, 1, 1] / K[:, 0, 0] - 1.0
        pp = np.linalg.norm(K[:, :2, 2], axis=1)
        r = np.sqrt((skew / options.max_skew) ** 2 + (aspect / options.max_aspect_deviation) ** 2
                    + (pp / options.max_principal_point) ** 2)
    in_range = ok & (f >= options.min_focal) & (f <= options.max_focal)
    return np.where(in_range & np.isfinite(r), r, np.inf)


class DualQuadricEstimator:
    """Q*∞ from view triplets for :func:`~photogram.robust.ransac.ransac`; the data are the views and
    a view's residual is the plausibility of the intrinsics Q implies for it (≤ 1: plausible).

    Args:
        cameras: (V, 3, 4) cameras in normalised image coordinates.
        options: plausibility ranges and linear weights.
    """

    sample_size = 3

    def __init__(self, cameras: np.ndarray, options: AutoCalibrationOptions) -> None:
        self.P = normalize_cameras(cameras)
        self.num_data = len(self.P)
        self.options = options

    def _linear(self, views: np.ndarray) -> list[np.ndarray]:
        Q = linear_dual_quadric(self.P[views], self.options.linear_sigmas, self.options.linear_reweighting)
        return [] if Q is None else [Q]

    def fit(self, sample: np.ndarray) -> list[np.ndarray]:
        return self._linear(np.sort(sample))

    def residuals(self, model: np.ndarray) -> np.ndarray:
        return _plausibility(*_intrinsics_from_quadric(self.P, model), self.options)

    def refine(self, model: np.ndarray, inliers: np.ndarray) -> np.ndarray | None:
        models = self._linear(inliers)
        return models[0] if models else None


# ------------------------------------------------------------------------------------------------
# Nonlinear refinement
# ------------------------------------------------------------------------------------------------

_ENTRIES = (np.array([0, 0, 0, 1, 1]), np.array([0, 1, 2, 1, 2]))  # residual entries of the 3x3 ω


def _calibration(f: float, u: float, v: float) -> np.ndarray:
    return np.array([[f, 0.0, u], [0.0, f, v], [0.0, 0.0, 1.0]])


def _frame_to_reference(P_ref: np.ndarray) -> np.ndarray:
    """(4, 4) T with P_ref T ∝ [I | 0]: T⁻¹ = [P_ref; Cᵀ], C the centre (null vector) of P_ref."""
    C = np.linalg.svd(P_ref)[2][-1]
    return np.linalg.inv(np.vstack([P_ref, C]))


class _RefinementModel:
    """Residuals and Jacobians of the refinement in the reference frame (P_ref = [I | 0]).

    State θ = (p (3), then f, u, v of each group); with ``free_pp`` False the u, v entries stay 0."""

    def __init__(self, P: np.ndarray, groups: np.ndarray, ref_group: int, num_groups: int, free_pp: bool) -> None:
        self.P, self.groups, self.ref_group, self.G, self.free_pp = P, groups, ref_group, num_groups, free_pp
        self.dim = 3 + 3 * num_groups

    def quadric_and_derivatives(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Q (4, 4) and dQ/dθ for p and the reference group's (f, u, v): (6, 4, 4)."""
        p = theta[:3]
        f, u, v = theta[3 + 3 * self.ref_group: 6 + 3 * self.ref_group]
        K = _calibration(f, u, v)
        A = np.vstack([K, -p @ K])  # (4, 3)
        dA = np.zeros((6, 4, 3))
        for j in range(3):
            dA[j, 3] = -K[j]
        for k, E in enumerate((np.diag([1.0, 1.0, 0.0]), np.eye(3)[[0]].T @ np.eye(3)[[2]],
                               np.eye(3)[[1]].T @ np.eye(3)[[2]])):
            dA[3 + k, :3] = E
            dA[3 + k, 3] = -p @ E
        dQ = dA @ A.T
        return A @ A.T, dQ + np.swapaxes(dQ, 1, 2)

    def evaluate(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Q, dQ = self.quadric_and_derivatives(theta)
        P = self.P
        omega = np.einsum("vij,jk,vlk->vil", P, Q, P)
        d_omega = np.einsum("vij,djk,vlk->dvil", P, dQ, P)  # (6, V, 3, 3)
        w = omega[:, 2, 2]
        safe = np.where(np.abs(w) > 1e-300, w, 1e-300)
        rho = omega / safe[:, None, None]
        d_rho = (d_omega - rho[None] * d_omega[:, :, 2:3, 2:3]) / safe[None, :, None, None]
        g = self.groups
        f, u, v = (theta[3 + 3 * g + k] for k in range(3))
        M = np.zeros((len(P), 3, 3))
        M[:, 0, 0], M[:, 0, 1], M[:, 0, 2] = f * f + u * u, u * v, u
        M[:, 1, 1], M[:, 1, 2] = f * f + v * v, v
        r = (rho - M)[:, _ENTRIES[0], _ENTRIES[1]]  # (V, 5)
        J = np.zeros((len(P), 5, self.dim))
        cols = [0, 1, 2, 3 + 3 * self.ref_group, 4 + 3 * self.ref_group, 5 + 3 * self.ref_group]
        J[:, :, cols] = np.moveaxis(d_rho[:, :, _ENTRIES[0], _ENTRIES[1]], 0, 2)
        dM_df = np.stack([2 * f, 0 * f, 0 * f, 2 * f, 0 * f], axis=1)
        dM_du = np.stack([2 * u, v, np.ones_like(u), 0 * u, 0 * u], axis=1)
        dM_dv = np.stack([0 * v, u, 0 * v, 2 * v, np.ones_like(v)], axis=1)
        rows = np.arange(len(P))
        for k, dM in enumerate((dM_df, dM_du, dM_dv)):
            np.add.at(J, (rows, slice(None), 3 + 3 * g + k), -dM)
        if not self.free_pp:
            J[:, :, 4::3] = 0.0
            J[:, :, 5::3] = 0.0
        bad = ~(np.abs(w) > 1e-300)
        r[bad], J[bad] = 0.0, 0.0
        return r, J


def _refine(P: np.ndarray, groups: np.ndarray, Q0: np.ndarray, free_pp: bool,
            options: AutoCalibrationOptions) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Refine (the frame-independent) Q from the initial Q0; returns (H, K per group (G, 3, 3), rms)."""
    G = int(groups.max()) + 1
    ref = 0
    ref_group = int(groups[ref])
    T = _frame_to_reference(P[ref])
    Pf = normalize_cameras(P @ T)
    Qf = np.linalg.solve(T, np.linalg.solve(T, Q0.T).T)  # T⁻¹ Q0 T⁻ᵀ
    scale = Qf[2, 2]
    if not scale > 0:
        return None
    omega_ref = Qf[:3, :3] / scale
    K_ref = _upper_cholesky(omega_ref)
    if K_ref is None:
        return None
    p = -np.linalg.solve(omega_ref, Qf[:3, 3] / scale)
    K_all, ok = _intrinsics_from_quadric(Pf, Qf)
    theta = np.zeros(3 + 3 * G)
    theta[:3] = p
    for g in range(G):
        sel = (groups == g) & ok
        Kg = K_ref if g == ref_group else (np.mean(K_all[sel], axis=0) if sel.any() else K_ref)
        theta[3 + 3 * g: 6 + 3 * g] = (0.5 * (Kg[0, 0] + Kg[1, 1]), Kg[0, 2], Kg[1, 2])
    if not free_pp:
        theta[4::3] = 0.0
        theta[5::3] = 0.0
    model = _RefinementModel(Pf, groups, ref_group, G, free_pp)
    if options.refine:
        theta = levenberg_marquardt(model.evaluate, theta, lambda x, d: x + d, None, options.lm).x
    r, J = model.evaluate(theta)
    f, u, v = theta[3 + 3 * ref_group: 6 + 3 * ref_group]
    K_ref = _calibration(f, u, v)
    H = T @ np.block([[K_ref, np.zeros((3, 1))], [-(theta[:3] @ K_ref)[None], np.ones((1, 1))]])
    Ks = np.stack([_calibration(*theta[3 + 3 * g: 6 + 3 * g]) for g in range(G)])
    return H, Ks, float(np.sqrt(np.mean(r**2))), _principal_point_sigma(r, J, free_pp)


def _principal_point_sigma(r: np.ndarray, J: np.ndarray, free_pp: bool) -> float:
    """Largest standard deviation of a principal-point coordinate from the refinement's Gauss–Newton
    covariance σ²(JᵀJ)⁻¹, σ² the residual variance (normalised units; 0 when not estimated)."""
    if not free_pp:
        return 0.0
    A = J.reshape(-1, J.shape[-1])
    free = np.flatnonzero(np.any(A != 0, axis=0))
    redundancy = A.shape[0] - len(free)
    if redundancy <= 0:
        return np.inf
    try:
        cov = np.linalg.inv(A[:, free].T @ A[:, free]) * (float(r.ravel() @ r.ravel()) / redundancy)
    except np.linalg.LinAlgError:
        return np.inf
    is_pp = np.isin(free, np.concatenate([np.arange(4, J.shape[-1], 3), np.arange(5, J.shape[-1], 3)]))
    return float(np.sqrt(np.max(np.diag(cov)[is_pp], initial=0.0)))


def rectifying_homography(Q: np.ndarray) -> np.ndarray:
    """(4, 4) H with Q = H diag(1, 1, 1, 0) Hᵀ for a rank-3 positive semi-definite Q (H&Z §19.1,
    from the eigen-decomposition Q = V diag(λ₁, λ₂, λ₃, 0) Vᵀ: H = V diag(√λ₁, √λ₂, √λ₃, 1))."""
    Q = np.asarray(Q, dtype=np.float64)
    lam, V = np.linalg.eigh(0.5 * (Q + Q.T))
    order = np.argsort(-lam)  # the three positive eigenvalues first, the zero one last
    lam, V = lam[order], V[:, order]
    if not np.all(lam[:3] > 0):
        raise AutoCalibrationError("rectifying_homography: Q is not positive semi-definite of rank 3")
    return V @ np.diag([*np.sqrt(lam[:3]), 1.0])


# ------------------------------------------------------------------------------------------------
# The whole auto-calibration
# ------------------------------------------------------------------------------------------------

def _constraints_suffice(num_views: int, num_groups: int) -> bool:
    """Whether the refinement with free principal points is determined: 5 equations per
    non-reference view against 3 (plane at infinity) + 3 per group unknowns (H&Z Table 19.1 counts
    the same: 4 views for varying focal length and principal point)."""
    return 5 * (num_views - 1) >= 3 + 3 * num_groups


def autocalibrate(cameras: np.ndarray, image_sizes: np.ndarray, groups: np.ndarray | None = None,
                  options: AutoCalibrationOptions | None = None,
                  rng: np.random.Generator | None = None) -> AutoCalibrationResult:
    """Metric upgrade of a projective reconstruction by the absolute dual quadric (see the module
    docstring for the steps).

    Args:
        cameras: (V, 3, 4) projective cameras mapping to pixel coordinates (COLMAP convention).
        image_sizes: (V, 2) width and height of each view's image, pixels.
        groups: (V,) int, views with the same value share their intrinsics (one camera); default:
            every view its own (varying focal length and principal point).
        options: :class:`AutoCalibrationOptions`.
        rng: seeded generator for the RANSAC over view triplets (default seed 0).
    Returns:
        An :class:`AutoCalibrationResult`.
    Raises:
        AutoCalibrationError: fewer than 3 views (the absolute dual quadric has 8 degrees of freedom
            and a view gives at most 4 linear constraints on it with zero skew, unit aspect ratio and
            a known principal point, H&Z Table 19.2), or no quadric makes the intrinsics of at least
            3 views plausible.
    """
    options = options or AutoCalibrationOptions()
    rng = rng if rng is not None else np.random.default_rng(0)
    P = np.asarray(cameras, dtype=np.float64)
    if P.ndim != 3 or P.shape[1:] != (3, 4):
        raise ValueError(f"autocalibrate: cameras must have shape (V, 3, 4), got {P.shape}")
    V = len(P)
    if V < 3:
        raise AutoCalibrationError(
            f"auto-calibration needs at least 3 views, got {V}: the absolute dual quadric has 8 degrees of "
            "freedom and each view constrains at most 4 of them (zero skew, unit aspect ratio, principal point "
            "at the centre), so two views cannot fix the metric upgrade")
    sizes = np.asarray(image_sizes, dtype=np.float64).reshape(V, 2)
    groups = np.arange(V) if groups is None else np.unique(np.asarray(groups).reshape(V), return_inverse=True)[1]
    T = np.stack([image_normalization(w, h) for w, h in sizes])
    Pn = normalize_cameras(T @ P)

    estimator = DualQuadricEstimator(Pn, options)
    num_triplets = math.comb(V, 3)
    ransac_options = RansacOptions(max_error=1.0, confidence=options.confidence,
                                   min_iterations=min(options.ransac_min_iterations, num_triplets),
                                   max_iterations=max(1, min(options.ransac_max_iterations, 10 * num_triplets)))
    if num_triplets <= ransac_options.min_iterations:
        result = _exhaustive_triplets(estimator, V, ransac_options)
    else:
        result = ransac(estimator, ransac_options, rng)
    if result.model is None or result.num_inliers < 3:
        raise AutoCalibrationError(
            f"auto-calibration found no absolute dual quadric that gives plausible intrinsics (focal length in "
            f"[{options.min_focal}, {options.max_focal}] x (w+h)/2, small skew, unit aspect ratio, principal point "
            f"near the centre) in at least 3 of the {V} views: the projective reconstruction may be wrong or "
            "the motion critical")
    inliers = result.inlier_mask
    notes: list[str] = []
    refined = _refine_with_policy(Pn, groups, inliers, result.model, options, notes)
    if refined is None:
        raise AutoCalibrationError("auto-calibration: the absolute dual quadric does not give a positive "
                                   "definite image of the absolute conic in the reference view")
    H, K_groups, rms, free_pp = refined
    Q = H @ np.diag([1.0, 1.0, 1.0, 0.0]) @ H.T
    Q /= np.linalg.norm(Q)
    # the views the refined quadric makes plausible (the linear one, biased by its centred principal
    # points, may have missed some): refine once more on them when they changed
    plausible = estimator.residuals(Q) < 1.0
    if plausible.sum() >= 3 and np.any(plausible != inliers):
        again = _refine_with_policy(Pn, groups, plausible, Q, options, notes)
        if again is not None:
            inliers = plausible
            H, K_groups, rms, free_pp = again
            Q = H @ np.diag([1.0, 1.0, 1.0, 0.0]) @ H.T
            Q /= np.linalg.norm(Q)
    order = np.flatnonzero(inliers)
    used_groups = np.unique(groups[inliers], return_inverse=True)[1]
    # every view's K: its group's (outlier views of a known group get the group's K, the others their own)
    K_n, _ = _intrinsics_from_quadric(Pn, Q)
    group_K = {int(groups[i]): K_groups[used_groups[k]] for k, i in enumerate(order)}
    K_out = np.empty((V, 3, 3))
    for i in range(V):
        Ki = group_K.get(int(groups[i]))
        if Ki is None:
            Kn = K_n[i] if np.all(np.isfinite(K_n[i])) else np.diag([1.0, 1.0, 1.0])
            Ki = _calibration(0.5 * (Kn[0, 0] + Kn[1, 1]), Kn[0, 2], Kn[1, 2])
        K_out[i] = np.linalg.solve(T[i], Ki)
    return AutoCalibrationResult(H, Q, K_out, groups, inliers, free_pp, rms, result.num_iterations, notes)


def _refine_with_policy(Pn: np.ndarray, groups: np.ndarray, inliers: np.ndarray, Q0: np.ndarray,
                        options: AutoCalibrationOptions, notes: list[str]):
    """The refinement on the inlier views with the principal-point policy of ``options``: free when
    asked, or with "auto" when the views determine them, are well conditioned (standard deviation
    below ``max_principal_point_sigma``) and plausible; else at the image centres (said in ``notes``).
    Returns (H, K per group, rms, principal points free) or None."""
    order = np.flatnonzero(inliers)
    used_groups = np.unique(groups[inliers], return_inverse=True)[1]
    num_groups = int(used_groups.max()) + 1
    free_pp = options.principal_point == "free"
    if options.principal_point == "auto":
        free_pp = _constraints_suffice(len(order), num_groups)
        if not free_pp:
            notes.append(f"principal points held at the image centres: {len(order)} views do not determine them")
    refined = _refine(Pn[order], used_groups, Q0, free_pp, options)
    if refined is None or not free_pp:
        return None if refined is None else (*refined[:3], free_pp)
    H, K_groups, rms, sigma = refined
    reason = None
    if options.principal_point == "auto" and sigma > options.max_principal_point_sigma:
        reason = f"principal points poorly determined by the views (σ {sigma:.2g} of (w+h)/2)"
    elif options.refine and np.any(_plausibility(K_groups[used_groups], np.ones(len(order), dtype=bool), options) > 1):
        reason = "refinement with free principal points gave implausible intrinsics"
    if reason is None:
        return H, K_groups, rms, True
    notes.append(reason + "; held at the image centres")
    fixed = _refine(Pn[order], used_groups, Q0, False, options)
    return None if fixed is None else (*fixed[:3], False)


def _exhaustive_triplets(estimator: DualQuadricEstimator, V: int, options: RansacOptions):
    """Every view triplet once (few views): the best MSAC score, refitted on its inliers."""
    from photogram.robust.ransac import RansacResult, msac_score

    best, best_score, best_res = None, math.inf, None
    count = 0
    for sample in itertools.combinations(range(V), 3):
        count += 1
        for Q in estimator.fit(np.array(sample)):
            res = estimator.residuals(Q)
            score, n = msac_score(res, options.max_error)
            if n > 3:
                refined = estimator.refine(Q, np.flatnonzero(res < options.max_error))
                if refined is not None:
                    res2 = estimator.residuals(refined)
                    score2, _ = msac_score(res2, options.max_error)
                    if score2 < score:
                        Q, res, score = refined, res2, score2
            if score < best_score:
                best, best_score, best_res = Q, score, res
    if best is None:
        return RansacResult(None, np.zeros(V, dtype=bool), math.inf, count, "no triplet gave a quadric")
    return RansacResult(best, best_res < options.max_error, best_score, count)


# ------------------------------------------------------------------------------------------------
# Upgrade and critical configurations
# ------------------------------------------------------------------------------------------------

@dataclass
class MetricUpgrade:
    """Cameras and points after the metric upgrade.

    Attributes:
        cams_from_world: V poses (world-to-camera, metric up to a similarity).
        points: (N, 3) points (NaN for points at infinity of the metric frame).
        in_front: (N,) bool, the point has positive depth in every view of ``observations``
            (all views when none were given).
        fraction_in_front: share of the finite points in front.
        decomposed: (V, 3, 3) the K of each metric camera Pᵢ H by its own RQ decomposition (skew
            and aspect ratio free): how well the upgraded cameras meet the assumptions.
    """

    cams_from_world: list[Rigid3]
    points: np.ndarray
    in_front: np.ndarray
    fraction_in_front: float
    decomposed: np.ndarray


def upgrade_to_metric(cameras: np.ndarray, points: np.ndarray, H: np.ndarray, calibration_matrices: np.ndarray,
                      image_index: np.ndarray | None = None, point_index: np.ndarray | None = None) -> MetricUpgrade:
    """Apply the rectifying homography: Pᵢ H (metric cameras) and H⁻¹ Xⱼ (metric points), decomposed
    with the given Kᵢ into poses; the mirror image (a reflection is invisible to Q*∞) is resolved by the
    points' depths.

    Args:
        cameras: (V, 3, 4) projective cameras (pixel coordinates); points (N, 4) homogeneous.
        H: (4, 4) rectifying homography.
        calibration_matrices: (V, 3, 3) the Kᵢ to decompose with (:func:`pose_from_projection`).
        image_index, point_index: (M,) observations for the depth test (default: every point in every view).
    """
    P = normalize_cameras(np.asarray(cameras, dtype=np.float64) @ H)
    X = np.linalg.solve(H, np.asarray(points, dtype=np.float64).T).T
    V, N = len(P), len(X)
    if image_index is None:
        image_index = np.repeat(np.arange(V), N)
        point_index = np.tile(np.arange(N), V)
    w = X[:, 3]
    finite = np.abs(w) > 1e-12 * np.linalg.norm(X, axis=1)
    Xe = np.full((N, 3), np.nan)
    Xe[finite] = X[finite, :3] / w[finite, None]

    def depths(Pm: np.ndarray, Y: np.ndarray) -> np.ndarray:
        return np.einsum("mj,mj->m", Pm[image_index, 2, :3], Y[point_index]) + Pm[image_index, 2, 3]

    d = depths(P, Xe)
    if np.count_nonzero(d < 0) > np.count_nonzero(d > 0):  # the mirror image: X -> -X
        flip = np.diag([1.0, 1.0, 1.0, -1.0])
        P = normalize_cameras(P @ flip)
        Xe = -Xe
        d = depths(P, Xe)
    bad = np.zeros(N, dtype=bool)
    np.logical_or.at(bad, point_index, ~(d > 0))
    in_front = finite & ~bad
    poses = [pose_from_projection(P[i], calibration_matrices[i]) for i in range(V)]
    decomposed = np.stack([decompose_projection(P[i])[0] for i in range(V)])
    return MetricUpgrade(poses, Xe, in_front, float(np.count_nonzero(in_front) / max(np.count_nonzero(finite), 1)),
                         decomposed)


def critical_motion_warnings(cams_from_world: list[Rigid3], points: np.ndarray | None = None,
                             varying_focal: bool = False, min_baseline: float = 0.01, min_rotation_deg: float = 2.0,
                             max_axis_offset: float = 0.02) -> list[str]:
    """Warnings for (nearly) critical motions of self-calibration (H&Z §19.9; Sturm 1997, 2002).

    Args:
        cams_from_world: the upgraded poses.
        points: (N, 3) scene points (sets the scale of the baseline test); default: the distance of
            the centres from the point closest to all optical axes.
        varying_focal: the focal lengths were estimated per view (then optical axes through one
            point are critical, Sturm 2002).
        min_baseline: largest centre distance / scene depth below which the motion is a pure rotation.
        min_rotation_deg: largest angle between optical axes below which they are parallel.
        max_axis_offset: RMS distance of the optical axes from their closest common point, relative
            to the centres' distance from it, below which the axes meet in one point.
    Returns:
        Human-readable warnings, empty when none applies.
    """
    if len(cams_from_world) < 2:
        return []
    R = np.stack([p.rotation for p in cams_from_world])
    C = np.stack([p.projection_center() for p in cams_from_world])
    axes = R[:, 2, :]  # optical axes in world coordinates
    # the point closest (least squares) to all optical axes
    proj = np.eye(3)[None] - axes[:, :, None] * axes[:, None, :]
    A = proj.sum(axis=0)
    b = np.einsum("vij,vj->i", proj, C)
    meet = np.linalg.lstsq(A, b, rcond=None)[0]
    offsets = np.linalg.norm(np.einsum("vij,vj->vi", proj, meet - C), axis=1)
    to_meet = np.linalg.norm(C - meet, axis=1)
    if points is not None and len(points):
        pts = np.asarray(points, dtype=np.float64)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        depth = float(np.median(np.linalg.norm(pts[None, :, :] - C[:, None, :], axis=2))) if len(pts) else np.nan
    else:
        depth = float(np.median(to_meet))
    baseline = float(np.max(np.linalg.norm(C[:, None] - C[None], axis=2)))
    warnings = []
    if np.isfinite(depth) and depth > 0 and baseline < min_baseline * depth:
        warnings.append(f"critical motion: the camera centres nearly coincide (baseline {baseline / depth:.2g} of the "
                        "scene depth, pure rotation): no projective reconstruction, and the metric upgrade is "
                        "unreliable")
    axis_angle = float(np.degrees(np.max(np.arccos(np.clip(axes @ axes.T, -1.0, 1.0)))))
    if axis_angle < min_rotation_deg:
        warnings.append(f"critical motion: the optical axes are parallel (largest angle {axis_angle:.2f} deg, e.g. a "
                        "pure translation): the plane at infinity and the focal length are not determined")
    elif varying_focal:
        rel = float(np.sqrt(np.mean(offsets**2)) / max(float(np.mean(to_meet)), 1e-300))
        if rel < max_axis_offset:
            warnings.append(f"critical motion: all optical axes pass through one point (RMS offset {rel:.2g} of the "
                            "viewing distance), so varying focal lengths are ambiguous (Sturm 2002); share the "
                            "intrinsics between views or add a view looking elsewhere")
    return warnings


__all__ = [
    "AutoCalibrationError",
    "AutoCalibrationOptions",
    "AutoCalibrationResult",
    "DualQuadricEstimator",
    "MetricUpgrade",
    "autocalibrate",
    "critical_motion_warnings",
    "linear_dual_quadric",
    "rectifying_homography",
    "upgrade_to_metric",
]
