"""Prior residuals on camera positions (GPS, survey), whole poses and point positions (ground control
points), first-class residual kinds of the adjustment.

For image i with camera centre C_i = −R_iᵀ t_i, a prior (C̄, Σ) contributes r = L (C_i − C̄) with
LᵀL = Σ⁻¹ (so ‖r‖² is the Mahalanobis distance). With the left pose update R ← exp([δω]ₓ) R,
t ← t + δt, to first order C ← C − Rᵀ [t]ₓ δω − Rᵀ δt, hence
    ∂r/∂δω = −L Rᵀ [t]ₓ,   ∂r/∂δt = −L Rᵀ.
A point prior (X̄, Σ) on point X contributes r = L (X − X̄), ∂r/∂X = L (:class:`PointPriors`; they enter
the point blocks of the Schur complement, :mod:`photogram.ba.schur`).
"""

from __future__ import annotations

import numpy as np

from photogram.geometry.rotation import skew, so3_left_jacobian_inverse, so3_log


def sqrt_information(covariance: np.ndarray, size: int = 3) -> np.ndarray:
    """(n, n) L with LᵀL = Σ⁻¹ for a (n, n) symmetric positive definite covariance Σ (n = ``size``)."""
    cov = np.asarray(covariance, dtype=np.float64)
    if cov.shape != (size, size) or not np.allclose(cov, cov.T):
        raise ValueError(f"a prior covariance must be a symmetric ({size}, {size}) matrix, got shape {cov.shape}")
    try:
        chol = np.linalg.cholesky(np.linalg.inv(cov))  # Σ⁻¹ = chol cholᵀ
    except np.linalg.LinAlgError as err:
        raise ValueError("a prior covariance must be positive definite") from err
    return chol.T


def sqrt_information_batch(covariances: np.ndarray) -> np.ndarray:
    """(Q, n, n) L with LᵀL = Σ⁻¹ for each of the (Q, n, n) symmetric positive definite covariances."""
    cov = np.asarray(covariances, dtype=np.float64)
    if cov.ndim != 3 or cov.shape[1] != cov.shape[2]:
        raise ValueError(f"covariances must have shape (Q, n, n), got {cov.shape}")
    if not np.allclose(cov, np.swapaxes(cov, 1, 2)):
        raise ValueError("a prior covariance must be symmetric")
    try:
        chol = np.linalg.cholesky(np.linalg.inv(cov))
    except np.linalg.LinAlgError as err:
        raise ValueError("a prior covariance must be positive definite") from err
    return np.swapaxes(chol, 1, 2)


def position_prior_terms(rotations: np.ndarray, translations: np.ndarray, prior_image: np.ndarray,
                         prior_center: np.ndarray, prior_sqrt_information: np.ndarray,
                         jacobians: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """Residuals (Q, 3) and Jacobians (Q, 3, 6) w.r.t. (δω, δt) of the images' position priors."""
    R = rotations[prior_image]
    t = translations[prior_image]
    centers = -np.einsum("qji,qj->qi", R, t)
    residuals = np.einsum("qij,qj->qi", prior_sqrt_information, centers - prior_center)
    if not jacobians:
        return residuals, None
    LRt = prior_sqrt_information @ np.swapaxes(R, 1, 2)
    J = np.concatenate([-LRt @ skew(t), -LRt], axis=2)
    return residuals, J


def pose_prior_terms(rotations: np.ndarray, translations: np.ndarray, prior_image: np.ndarray,
                     prior_rotation: np.ndarray, prior_center: np.ndarray, prior_sqrt_information: np.ndarray,
                     jacobians: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """Full pose priors: r = L [log(R R̄ᵀ); C − C̄] (rotation error in radians first, then the centre).

    With the left update, R R̄ᵀ ← exp(δω) R R̄ᵀ, so ∂log/∂δω = J_l⁻¹(log(R R̄ᵀ)) (Barfoot §7.1.5);
    the centre part is as :func:`position_prior_terms`.

    Returns:
        residuals (Q, 6) and Jacobians (Q, 6, 6) w.r.t. (δω, δt).
    """
    R = rotations[prior_image]
    t = translations[prior_image]
    rotation_error = so3_log(R @ np.swapaxes(prior_rotation, 1, 2))
    centers = -np.einsum("qji,qj->qi", R, t)
    error = np.concatenate([rotation_error, centers - prior_center], axis=1)
    residuals = np.einsum("qij,qj->qi", prior_sqrt_information, error)
    if not jacobians:
        return residuals, None
    q = len(prior_image)
    J_error = np.zeros((q, 6, 6))
    J_error[:, :3, :3] = so3_left_jacobian_inverse(rotation_error)
    Rt = np.swapaxes(R, 1, 2)
    J_error[:, 3:, :3] = -Rt @ skew(t)
    J_error[:, 3:, 3:] = -Rt
    return residuals, prior_sqrt_information @ J_error


class IntrinsicPriors:
    """Gaussian priors on free intrinsic parameters about their initial values (e.g. an EXIF focal
    length known to a few percent): residual ``(p − p̄) / σ`` per parameter, Jacobian ``1/σ`` on that
    parameter's camera-side index; no robust loss (the prior is the metadata, not an observation that
    may be an outlier). Built from :attr:`BundleProblem.intrinsic_prior_sigma` and the layout.
    """

    def __init__(self, problem, layout) -> None:
        index, camera, param, mean, sigma = [], [], [], [], []
        for c, sig in enumerate(problem.intrinsic_prior_sigma):
            if sig is None:
                continue
            free = layout.free_intrinsics[c]
            for k, p in enumerate(free):
                if np.isfinite(sig[p]) and sig[p] > 0:
                    index.append(layout.intrinsic_index[c][k])
                    camera.append(c)
                    param.append(p)
                    mean.append(problem.intrinsic_prior_mean[c][p])
                    sigma.append(sig[p])
        self.index = np.asarray(index, dtype=np.int64)
        self.camera = np.asarray(camera, dtype=np.int64)
        self.param = np.asarray(param, dtype=np.int64)
        self.mean = np.asarray(mean, dtype=np.float64)
        self.sigma = np.asarray(sigma, dtype=np.float64)

    def __len__(self) -> int:
        return len(self.index)

    def evaluate(self, intrinsics: list[np.ndarray]) -> tuple[np.ndarray, float]:
        """((Q,) whitened residuals, cost ½ Σ r²) at the cameras' ``intrinsics``."""
        if not len(self):
            return np.zeros(0), 0.0
        values = np.array([intrinsics[c][p] for c, p in zip(self.camera, self.param, strict=True)])
        r = (values - self.mean) / self.sigma
        return r, 0.5 * float(r @ r)

    def add_to(self, residuals: np.ndarray, U0, g0: np.ndarray):
        """(U0 + diag(1/σ²) on the priors' indices, g0 + r/σ): the priors in the camera-side normal equations."""
        if not len(self):
            return U0, g0
        import scipy.sparse

        D = g0.shape[0]
        diag = scipy.sparse.coo_matrix((1.0 / self.sigma**2, (self.index, self.index)), shape=(D, D)).tocsr()
        g = g0.copy()
        np.add.at(g, self.index, residuals / self.sigma)
        return U0 + diag, g

    def model_decrease(self, residuals: np.ndarray, delta_cam: np.ndarray) -> float:
        """The priors' share of the predicted cost decrease of the step ``delta_cam``."""
        if not len(self):
            return 0.0
        e = delta_cam[self.index] / self.sigma
        return -float(np.sum(residuals * e + 0.5 * e * e))


def point_prior_terms(points: np.ndarray, prior_point: np.ndarray, prior_position: np.ndarray,
                      prior_sqrt_information: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residuals r = L (X − X̄) (R, 3) of point position priors and their Jacobians ∂r/∂X = L (R, 3, 3).

    Args:
        points: (P, 3) current points.
        prior_point: (R,) index of each prior's point.
        prior_position: (R, 3) prior positions X̄.
        prior_sqrt_information: (R, 3, 3) L with LᵀL = Σ⁻¹.
    """
    residuals = np.einsum("rij,rj->ri", prior_sqrt_information, points[prior_point] - prior_position)
    return residuals, prior_sqrt_information


class PointPriors:
    """The point position priors of a bundle problem as the solver uses them: cost, the point-only
    blocks V0 (Nf, 3, 3) and gradient g_p0 (Nf, 3) of the free points, and the model decrease. The
    robust loss acts on each prior's squared Mahalanobis distance; a prior on a fixed point only adds
    its (constant) cost."""

    def __init__(self, problem, layout, loss) -> None:
        self.prior_point = problem.point_prior_point
        self.position = problem.point_prior_position
        self.L = problem.point_prior_sqrt_information
        self.free = layout.point_index[self.prior_point] if len(self.prior_point) else np.zeros(0, dtype=np.int64)
        self.loss = loss

    def evaluate(self, points: np.ndarray) -> tuple[tuple | None, float]:
        """((residuals (R, 3), Jacobians (R, 3, 3), weights (R,)) or None, ½ Σ ρ(‖r‖²))."""
        if not len(self.prior_point):
            return None, 0.0
        r, J = point_prior_terms(points, self.prior_point, self.position, self.L)
        rho, d1, _ = self.loss.evaluate(np.einsum("rk,rk->r", r, r))
        return (r, J, d1), 0.5 * float(rho.sum())

    def normal_equations(self, terms: tuple | None, num_free_points: int) -> tuple[np.ndarray, np.ndarray]:
        """(V0 (Nf, 3, 3), g_p0 (Nf, 3)): Σ w JᵀJ and Σ w Jᵀr on each free point (zeros elsewhere)."""
        V0 = np.zeros((num_free_points, 3, 3))
        g0 = np.zeros((num_free_points, 3))
        if terms is None:
            return V0, g0
        r, J, w = terms
        keep = self.free >= 0
        np.add.at(V0, self.free[keep], w[keep, None, None] * np.einsum("rki,rkj->rij", J[keep], J[keep]))
        np.add.at(g0, self.free[keep], w[keep, None] * np.einsum("rki,rk->ri", J[keep], r[keep]))
        return V0, g0

    def model_decrease(self, terms: tuple | None, delta_pt: np.ndarray) -> float:
        """−Σ w (rᵀ J δX + ½ ‖J δX‖²) for the free points' step ``delta_pt`` (Nf, 3)."""
        if terms is None:
            return 0.0
        r, J, w = terms
        keep = self.free >= 0
        e = np.einsum("rij,rj->ri", J[keep], delta_pt[self.free[keep]])
        return -float(np.sum(w[keep] * (np.einsum("rk,rk->r", r[keep], e) + 0.5 * np.einsum("rk,rk->r", e, e))))
