"""Rotations: SO(3) exponential and logarithm, quaternions, angles.

Conventions: rotation matrices act on column vectors (x' = R x); rotation vectors are axis * angle in
radians; quaternions are (w, x, y, z) with w >= 0 after normalisation (Hamilton convention, as COLMAP
and Eigen). All functions accept a single element ((3,), (3, 3), (4,)) or a batch ((N, 3), (N, 3, 3),
(N, 4)) and return the same batching.

Reference: Barfoot, "State Estimation for Robotics" (2017) §7.1; Sola, Deray, Atchuthan, "A micro Lie
theory for state estimation in robotics" (2018) for the Jacobians.
"""

from __future__ import annotations

import numpy as np

_SMALL_ANGLE = 1e-8


def _as_batch(array: np.ndarray, item_shape: tuple[int, ...], name: str) -> tuple[np.ndarray, bool]:
    array = np.asarray(array, dtype=np.float64)
    if array.shape == item_shape:
        return array[None], True
    if array.ndim == len(item_shape) + 1 and array.shape[1:] == item_shape:
        return array, False
    raise ValueError(f"{name} must have shape {item_shape} or (N, {', '.join(map(str, item_shape))}), "
                     f"got {array.shape}")


def skew(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices [v]x with [v]x @ w = v x w.

    Args:
        vectors: (3,) or (N, 3).
    Returns:
        (3, 3) or (N, 3, 3).
    """
    v, single = _as_batch(vectors, (3,), "vectors")
    out = np.zeros((v.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2] = -v[:, 2], v[:, 1]
    out[:, 1, 0], out[:, 1, 2] = v[:, 2], -v[:, 0]
    out[:, 2, 0], out[:, 2, 1] = -v[:, 1], v[:, 0]
    return out[0] if single else out


def so3_exp(rotvecs: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: rotation matrices from rotation vectors (axis * angle, radians).

    Args:
        rotvecs: (3,) or (N, 3).
    Returns:
        (3, 3) or (N, 3, 3) rotation matrices.
    """
    w, single = _as_batch(rotvecs, (3,), "rotvecs")
    theta2 = np.einsum("ni,ni->n", w, w)
    theta = np.sqrt(theta2)
    small = theta < _SMALL_ANGLE
    safe_theta = np.where(small, 1.0, theta)
    # Taylor series near zero keeps the result exactly orthogonal to first order.
    a = np.where(small, 1.0 - theta2 / 6.0, np.sin(safe_theta) / safe_theta)
    b = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(safe_theta)) / np.where(small, 1.0, theta2))
    K = skew(w)
    R = np.eye(3)[None] + a[:, None, None] * K + b[:, None, None] * (K @ K)
    return R[0] if single else R


def so3_log(rotations: np.ndarray) -> np.ndarray:
    """Rotation vectors (axis * angle in [0, pi]) of rotation matrices; inverse of :func:`so3_exp`.

    Goes through the quaternion, which is numerically stable over the whole range including
    angles near pi.

    Args:
        rotations: (3, 3) or (N, 3, 3).
    Returns:
        (3,) or (N, 3).
    """
    R, single = _as_batch(rotations, (3, 3), "rotations")
    q = quat_from_rotmat(R)
    rv = rotvec_from_quat(q)
    return rv[0] if single else rv


def rotvec_from_quat(quats: np.ndarray) -> np.ndarray:
    """Rotation vectors from unit quaternions (w, x, y, z). (4,)|(N,4) -> (3,)|(N,3)."""
    q, single = _as_batch(quats, (4,), "quats")
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q = np.where(q[:, :1] < 0, -q, q)
    vec_norm = np.linalg.norm(q[:, 1:], axis=1)
    angle = 2.0 * np.arctan2(vec_norm, q[:, 0])
    small = vec_norm < _SMALL_ANGLE
    # angle / sin(angle/2) -> 2 as angle -> 0
    scale = np.where(small, 2.0 / np.where(small, q[:, 0], 1.0), angle / np.where(small, 1.0, vec_norm))
    rv = q[:, 1:] * scale[:, None]
    return rv[0] if single else rv


def quat_from_rotvec(rotvecs: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) from rotation vectors. (3,)|(N,3) -> (4,)|(N,4)."""
    w, single = _as_batch(rotvecs, (3,), "rotvecs")
    theta = np.linalg.norm(w, axis=1)
    small = theta < _SMALL_ANGLE
    half_sinc = np.where(small, 0.5 - theta**2 / 48.0, np.sin(theta / 2) / np.where(small, 1.0, theta))
    q = np.concatenate([np.cos(theta / 2)[:, None], w * half_sinc[:, None]], axis=1)
    # Angles >= pi (including pi itself, where cos(theta/2) rounds to about -1.6e-16) give w < 0:
    # flip to the equivalent quaternion with w >= 0, the module's convention.
    q = np.where(q[:, :1] < 0, -q, q)
    return q[0] if single else q


def rotmat_from_quat(quats: np.ndarray) -> np.ndarray:
    """Rotation matrices from quaternions (w, x, y, z), normalised first. (4,)|(N,4) -> (3,3)|(N,3,3)."""
    q, single = _as_batch(quats, (4,), "quats")
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    if np.any(norm == 0) or not np.all(np.isfinite(q)):
        raise ValueError("quaternions must be finite and non-zero")
    w, x, y, z = (q / norm).T
    R = np.empty((q.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R[0] if single else R


def quat_from_rotmat(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z), w >= 0, from rotation matrices (Shepperd's method).

    Args:
        rotations: (3, 3) or (N, 3, 3); projected onto SO(3) implicitly by the method.
    Returns:
        (4,) or (N, 4).
    """
    R, single = _as_batch(rotations, (3, 3), "rotations")
    n = R.shape[0]
    trace = np.trace(R, axis1=1, axis2=2)
    diag = np.stack([R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], axis=1)
    # Choose the largest of (trace, R00, R11, R22) for numerical stability.
    choice = np.argmax(np.concatenate([trace[:, None], diag], axis=1), axis=1)
    q = np.empty((n, 4))
    for case in range(4):
        sel = choice == case
        if not np.any(sel):
            continue
        m = R[sel]
        if case == 0:
            s = 2.0 * np.sqrt(1.0 + trace[sel])
            q[sel] = np.stack([0.25 * s, (m[:, 2, 1] - m[:, 1, 2]) / s, (m[:, 0, 2] - m[:, 2, 0]) / s,
                               (m[:, 1, 0] - m[:, 0, 1]) / s], axis=1)
        else:
            i = case - 1
            j, k = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * np.sqrt(1.0 + m[:, i, i] - m[:, j, j] - m[:, k, k])
            qi = np.empty((m.shape[0], 4))
            qi[:, 0] = (m[:, k, j] - m[:, j, k]) / s
            qi[:, 1 + i] = 0.25 * s
            qi[:, 1 + j] = (m[:, j, i] + m[:, i, j]) / s
            qi[:, 1 + k] = (m[:, k, i] + m[:, i, k]) / s
            q[sel] = qi
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q = np.where(q[:, :1] < 0, -q, q)
    return q[0] if single else q


def quat_multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product q1 * q2 (the rotation q2 first, then q1). (4,)|(N,4) each, broadcast."""
    a = np.asarray(q1, dtype=np.float64)
    b = np.asarray(q2, dtype=np.float64)
    if a.ndim not in (1, 2) or b.ndim not in (1, 2) or a.shape[-1] != 4 or b.shape[-1] != 4:
        raise ValueError(f"quaternions must have shape (4,) or (N, 4), got {a.shape} and {b.shape}")
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=-1)


def rotation_angle(rotations: np.ndarray) -> np.ndarray:
    """Rotation angle in radians, in [0, pi], of each rotation matrix. (3,3)|(N,3,3) -> float|(N,)."""
    return np.linalg.norm(so3_log(rotations), axis=-1)


def relative_rotation_error_deg(rotation_a: np.ndarray, rotation_b: np.ndarray) -> np.ndarray:
    """Angle in degrees of R_a R_bᵀ, the rotation that takes one estimate onto the other."""
    ra = np.asarray(rotation_a, dtype=np.float64)
    rb = np.asarray(rotation_b, dtype=np.float64)
    return np.degrees(rotation_angle(ra @ np.swapaxes(rb, -1, -2)))


def project_to_so3(matrices: np.ndarray) -> np.ndarray:
    """Nearest rotation (Frobenius norm) of each 3x3 matrix, via SVD with det = +1.

    Args:
        matrices: (3, 3) or (N, 3, 3).
    Returns:
        Same shape, rotation matrices.
    Raises:
        ValueError: a non-finite entry (LAPACK's SVD loops forever on inf).
    """
    M, single = _as_batch(matrices, (3, 3), "matrices")
    if not np.all(np.isfinite(M)):
        raise ValueError("project_to_so3: the matrices hold NaN or inf")
    U, _, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)
    U[:, :, 2] *= d[:, None]
    R = U @ Vt
    return R[0] if single else R


def so3_right_jacobian(rotvecs: np.ndarray) -> np.ndarray:
    """Right Jacobian J_r of SO(3): exp(w + dw) ≈ exp(w) exp(J_r(w) dw) (Barfoot eq. 7.77a).

    Args:
        rotvecs: (3,) or (N, 3).
    Returns:
        (3, 3) or (N, 3, 3).
    """
    w, single = _as_batch(rotvecs, (3,), "rotvecs")
    theta2 = np.einsum("ni,ni->n", w, w)
    theta = np.sqrt(theta2)
    small = theta < 1e-5
    st = np.where(small, 1.0, theta)
    a = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(st)) / st**2)
    b = np.where(small, 1.0 / 6.0 - theta2 / 120.0, (st - np.sin(st)) / st**3)
    K = skew(w)
    J = np.eye(3)[None] - a[:, None, None] * K + b[:, None, None] * (K @ K)
    return J[0] if single else J


def so3_left_jacobian_inverse(rotvecs: np.ndarray) -> np.ndarray:
    """Inverse left Jacobian J_l⁻¹ of SO(3): exp(δ) exp(φ) ≈ exp(φ + J_l⁻¹(φ) δ) (Barfoot eq. 7.76b),
    J_l⁻¹(φ) = I − ½[φ]ₓ + (1/θ² − (1 + cos θ) / (2 θ sin θ)) [φ]ₓ².

    Args:
        rotvecs: (3,) or (N, 3), angles below π.
    Returns:
        (3, 3) or (N, 3, 3).
    """
    w, single = _as_batch(rotvecs, (3,), "rotvecs")
    theta2 = np.einsum("ni,ni->n", w, w)
    theta = np.sqrt(theta2)
    small = theta < 1e-4
    st = np.where(small, 1.0, theta)
    c = np.where(small, 1.0 / 12.0 + theta2 / 720.0, 1.0 / st**2 - (1.0 + np.cos(st)) / (2.0 * st * np.sin(st)))
    K = skew(w)
    J = np.eye(3)[None] - 0.5 * K + c[:, None, None] * (K @ K)
    return J[0] if single else J
