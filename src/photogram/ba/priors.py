"""Prior residuals on camera positions (GPS, survey), a first-class residual kind of the adjustment.

For image i with camera centre C_i = −R_iᵀ t_i, a prior (C̄, Σ) contributes r = L (C_i − C̄) with
LᵀL = Σ⁻¹ (so ‖r‖² is the Mahalanobis distance). With the left pose update R ← exp([δω]ₓ) R,
t ← t + δt, to first order C ← C − Rᵀ [t]ₓ δω − Rᵀ δt, hence
    ∂r/∂δω = −L Rᵀ [t]ₓ,   ∂r/∂δt = −L Rᵀ.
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
