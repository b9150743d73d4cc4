"""Epipolar geometry: fundamental and essential matrices, their estimation and decomposition.

Conventions: correspondences satisfy x2ᵀ F x1 = 0 (pixels) and x2ᵀ E x1 = 0 (normalised coordinates),
with E = [t]ₓ R for the relative pose ``cam2_from_cam1`` = (R, t), x_cam2 = R x_cam1 + t.

References: Hartley & Zisserman (H&Z) §9.2–9.6 (F, E, decomposition), §11.1–11.2 (normalised
8-point, 7-point), §11.4.3 (Sampson distance); Stewénius, Engels & Nistér 2006 (5-point, in
:mod:`photogram.geometry._five_point`); Bartoli & Sturm, "Nonlinear estimation of the fundamental
matrix with minimal parameters", TPAMI 2004 (orthonormal representation used to refine F).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from photogram.geometry._five_point import real_eigenvalues, solve_five_point
from photogram.geometry._small_linalg import gauss_jordan_reduce
from photogram.geometry._so3_kernels import matmul3, skew3, so3_exp3
from photogram.geometry.normalization import check_points2d, hartley_normalization
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import skew
from photogram.robust.losses import loss_rho_weight

#: W of the decomposition E = U diag(1, 1, 0) Vᵀ into R = U W Vᵀ or U Wᵀ Vᵀ (H&Z Result 9.19)
ESSENTIAL_W = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def _check_pair(x1: np.ndarray, x2: np.ndarray, min_points: int = 0) -> tuple[np.ndarray, np.ndarray]:
    a = check_points2d(x1, "x1")
    b = check_points2d(x2, "x2")
    if a.shape != b.shape:
        raise ValueError(f"x1 and x2 must have the same shape, got {a.shape} and {b.shape}")
    if a.shape[0] < min_points:
        raise ValueError(f"need at least {min_points} correspondences, got {a.shape[0]}")
    return a, b


# --------------------------------------------------------------------------------------------------
# Construction and conversion
# --------------------------------------------------------------------------------------------------

def essential_from_pose(cam2_from_cam1: Rigid3) -> np.ndarray:
    """E = [t]ₓ R (H&Z eq. 9.12). Returns (3, 3)."""
    return skew(cam2_from_cam1.translation) @ cam2_from_cam1.rotation


def fundamental_from_essential(E: np.ndarray, K1: np.ndarray, K2: np.ndarray) -> np.ndarray:
    """F = K2⁻ᵀ E K1⁻¹ (H&Z eq. 9.13), scaled to unit Frobenius norm. Returns (3, 3)."""
    F = np.linalg.inv(K2).T @ E @ np.linalg.inv(K1)
    return F / np.linalg.norm(F)


def essential_from_fundamental(F: np.ndarray, K1: np.ndarray, K2: np.ndarray) -> np.ndarray:
    """E = K2ᵀ F K1 projected onto the essential manifold (singular values 1, 1, 0). Returns (3, 3)."""
    return project_to_essential(K2.T @ F @ K1)


def project_to_essential(M: np.ndarray) -> np.ndarray:
    """Closest essential matrix in Frobenius norm (H&Z Thm 9.19 remark): singular values (1, 1, 0)."""
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=np.float64))
    return U @ np.diag([1.0, 1.0, 0.0]) @ Vt / np.sqrt(2.0)


def enforce_rank2(F: np.ndarray) -> np.ndarray:
    """Closest rank-2 matrix (zero the smallest singular value), unit Frobenius norm (H&Z §11.1.1)."""
    U, S, Vt = np.linalg.svd(F)
    F2 = U @ np.diag([S[0], S[1], 0.0]) @ Vt
    return F2 / np.linalg.norm(F2)


def epipoles(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right and left null vectors (e1, e2) of F: F e1 = 0, e2ᵀ F = 0, unit norm, homogeneous."""
    U, _, Vt = np.linalg.svd(F)
    return Vt[2], U[:, 2]


# --------------------------------------------------------------------------------------------------
# Distances
# --------------------------------------------------------------------------------------------------

@njit(cache=True, inline="always")
def _epipolar_terms(F: np.ndarray, u1: float, v1: float, u2: float, v2: float
                    ) -> tuple[float, float, float, float, float, float]:
    """For one correspondence: c = x2ᵀFx1, g = ‖(Fx1)₁,₂‖² + ‖(Fᵀx2)₁,₂‖², and (Fx1)₁,₂, (Fᵀx2)₁,₂;
    the Sampson distance is |c| / √g (H&Z eq. 11.9)."""
    a0 = F[0, 0] * u1 + F[0, 1] * v1 + F[0, 2]
    a1 = F[1, 0] * u1 + F[1, 1] * v1 + F[1, 2]
    a2 = F[2, 0] * u1 + F[2, 1] * v1 + F[2, 2]
    b0 = F[0, 0] * u2 + F[1, 0] * v2 + F[2, 0]
    b1 = F[0, 1] * u2 + F[1, 1] * v2 + F[2, 1]
    c = u2 * a0 + v2 * a1 + a2
    return c, a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1, a0, a1, b0, b1


@njit(cache=True, fastmath=False)
def sampson_abs(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Kernel of :func:`sampson_distance`: (N,) |Sampson distance| of x1, x2 (N, 2) to F (3, 3); no checks."""
    n = x1.shape[0]
    out = np.empty(n)
    for i in range(n):
        u1, v1, u2, v2 = x1[i, 0], x1[i, 1], x2[i, 0], x2[i, 1]
        c, g, _, _, _, _ = _epipolar_terms(F, u1, v1, u2, v2)
        out[i] = abs(c) / np.sqrt(g) if g > 0.0 else np.inf
    return out


@njit(cache=True, fastmath=False)
def sampson_msac(F: np.ndarray, x1: np.ndarray, x2: np.ndarray, scale: float, max_error: float) -> tuple[float, int]:
    """(MSAC score, inlier count) of F (3, 3) on x1, x2 (N, 2): squared Sampson errors times ``scale``²,
    each capped at ``max_error``²."""
    n = x1.shape[0]
    t2 = max_error * max_error
    s2 = scale * scale
    score = 0.0
    count = 0
    for i in range(n):
        u1, v1, u2, v2 = x1[i, 0], x1[i, 1], x2[i, 0], x2[i, 1]
        c, g, _, _, _, _ = _epipolar_terms(F, u1, v1, u2, v2)
        r2 = c * c / g * s2 if g > 0.0 else np.inf
        if r2 < t2:
            score += r2
            count += 1
        else:
            score += t2
    return score, count


def sampson_distance(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """First-order geometric (Sampson) distance of each correspondence to F (H&Z eq. 11.9).

    Args:
        F: (3, 3) fundamental (pixels) or essential (normalised coordinates) matrix.
        x1, x2: (N, 2) corresponding points.
    Returns:
        (N,) |x2ᵀFx1| / ‖(Fx1)₁,₂, (Fᵀx2)₁,₂‖, in the units of the points; inf where undefined.
    """
    a, b = _check_pair(x1, x2)
    return sampson_abs(np.ascontiguousarray(F, dtype=np.float64), np.ascontiguousarray(a),
                        np.ascontiguousarray(b))


def symmetric_epipolar_distance(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """RMS of the distances of x2 to the line F x1 and of x1 to the line Fᵀ x2 (H&Z eq. 11.10).

    Returns:
        (N,) sqrt((d(x2, Fx1)² + d(x1, Fᵀx2)²) / 2), in the units of the points.
    """
    a, b = _check_pair(x1, x2)
    h1 = np.column_stack([a, np.ones(len(a))])
    h2 = np.column_stack([b, np.ones(len(b))])
    l2 = h1 @ F.T  # epipolar lines in image 2
    l1 = h2 @ F  # epipolar lines in image 1
    c = np.einsum("ni,ni->n", h2, l2)
    with np.errstate(divide="ignore", invalid="ignore"):
        d2 = c**2 / (l2[:, 0] ** 2 + l2[:, 1] ** 2)
        d1 = c**2 / (l1[:, 0] ** 2 + l1[:, 1] ** 2)
    return np.sqrt(0.5 * (d1 + d2))


# --------------------------------------------------------------------------------------------------
# Minimal and linear solvers
# --------------------------------------------------------------------------------------------------

def _epipolar_design(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Rows kron(x2h, x1h) so that A·vec(F) = x2ᵀ F x1 with F flattened row-major."""
    n = len(x1)
    h1 = np.column_stack([x1, np.ones(n)])
    h2 = np.column_stack([x2, np.ones(n)])
    return (h2[:, :, None] * h1[:, None, :]).reshape(n, 9)


def fundamental_8point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    """Normalised eight-point algorithm with rank-2 enforcement (H&Z Algorithm 11.1).

    Args:
        x1, x2: (N, 2) corresponding points, N >= 8.
    Returns:
        (3, 3) F with unit Frobenius norm, or None for a degenerate configuration (the design
        matrix has a null space of dimension > 1, e.g. all points on a plane seen by both cameras
        under pure rotation, or too few distinct points).
    """
    a, b = _check_pair(x1, x2, 8)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("fundamental_8point: correspondences must be finite")
    n1, T1 = hartley_normalization(a)
    n2, T2 = hartley_normalization(b)
    A = _epipolar_design(n1, n2)
    # full V for exactly 8 rows: the null vector is then the 9th right singular vector
    _, S, Vt = np.linalg.svd(A, full_matrices=A.shape[0] < 9)
    if S[7] < 1e-10 * S[0]:  # rank below 8: the solution is not unique
        return None
    Fn = enforce_rank2(Vt[8].reshape(3, 3))
    F = T2.T @ Fn @ T1
    norm = np.linalg.norm(F)
    return F / norm if norm > 0 else None


@njit(cache=True)
def hartley_normalise(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`photogram.geometry.normalization.hartley_normalization` in numba (for other kernels):
    (normalised (N, 2), T (3, 3)), centroid at the origin and mean distance √2; no input checks."""
    n = x.shape[0]
    cx, cy = 0.0, 0.0
    for i in range(n):
        cx += x[i, 0]
        cy += x[i, 1]
    cx /= n
    cy /= n
    dist = 0.0
    for i in range(n):
        dist += np.sqrt((x[i, 0] - cx) ** 2 + (x[i, 1] - cy) ** 2)
    dist /= n
    scale = np.sqrt(2.0) / dist if dist > 1e-300 else 1.0
    out = np.empty((n, 2))
    for i in range(n):
        out[i, 0] = (x[i, 0] - cx) * scale
        out[i, 1] = (x[i, 1] - cy) * scale
    T = np.array([[scale, 0.0, -scale * cx], [0.0, scale, -scale * cy], [0.0, 0.0, 1.0]])
    return out, T


#: det(F2 + a D) = c3 a³ + c2 a² + c1 a + c0 is recovered exactly from its values at a = -1, 0, 1, 2:
#: (c3, c2, c1, c0) = CUBIC_FROM_SAMPLES @ values (the last argument of :func:`seven_point`).
CUBIC_FROM_SAMPLES = np.linalg.inv(np.vander(np.array([-1.0, 0.0, 1.0, 2.0]), 4))


@njit(cache=True)
def _det3(A: np.ndarray) -> float:
    return (A[0, 0] * (A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]) - A[0, 1] * (A[1, 0] * A[2, 2] - A[1, 2] * A[2, 0])
            + A[0, 2] * (A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]))


@njit(cache=True)
def _null_space_7x9(A: np.ndarray) -> np.ndarray:
    """(2, 9) orthonormal basis of the null space of a (7, 9) matrix of rank 7 (Gauss–Jordan with
    partial pivoting, several times cheaper than the SVD); an empty (0, 9) array when the rank is
    below 7 (checked by the SVD, which also takes over when a pivot is tiny)."""
    M = A.copy()
    if not gauss_jordan_reduce(M, 7, 1e-10 * np.abs(M).max()):
        _, S, Vt = np.linalg.svd(A)  # full: (9, 9)
        if S[6] < 1e-10 * S[0]:
            return np.zeros((0, 9))
        return Vt[7:9].copy()
    basis = np.zeros((2, 9))
    for k in range(2):
        for r in range(7):
            basis[k, r] = -M[r, 7 + k]
        basis[k, 7 + k] = 1.0
        if k == 1:
            basis[1] -= np.sum(basis[1] * basis[0]) * basis[0]
        basis[k] /= np.sqrt(np.sum(basis[k] * basis[k]))
    return basis


@njit(cache=True)
def seven_point(x1: np.ndarray, x2: np.ndarray, cubic_from_samples: np.ndarray) -> np.ndarray:
    """Kernel of :func:`fundamental_7point` (no input checks): (M, 3, 3) unit-norm fundamental matrices of
    x1, x2 (7, 2), M from 0 (degenerate) to 3; ``cubic_from_samples`` is :data:`CUBIC_FROM_SAMPLES`.

    The null space of the 7 × 9 system by Gauss–Jordan elimination, the cubic's real roots as the
    eigenvalues of its companion matrix (:func:`photogram.geometry._five_point.real_eigenvalues`),
    3 × 3 determinants and products written out: no LAPACK call in the common case (~2 µs)."""
    n1, T1 = hartley_normalise(x1)
    n2, T2 = hartley_normalise(x2)
    A = np.empty((7, 9))
    for i in range(7):
        for a in range(3):
            qa = n2[i, a] if a < 2 else 1.0
            for b in range(3):
                pb = n1[i, b] if b < 2 else 1.0
                A[i, 3 * a + b] = qa * pb
    out = np.zeros((3, 3, 3))
    basis = _null_space_7x9(A)
    if basis.shape[0] == 0:
        return out[:0].copy()
    F1 = basis[0].copy().reshape(3, 3)
    F2 = basis[1].copy().reshape(3, 3)
    D = F1 - F2
    dets = np.empty(4)
    for k, a in enumerate((-1.0, 0.0, 1.0, 2.0)):
        dets[k] = _det3(F2 + a * D)
    c = np.zeros(4)  # c3, c2, c1, c0
    for i in range(4):
        for j in range(4):
            c[i] += cubic_from_samples[i, j] * dets[j]
    scale = max(abs(c[0]), abs(c[1]), abs(c[2]), abs(c[3]))
    if scale == 0.0:
        return out[:0].copy()
    roots = np.empty(3)
    num = 0
    if abs(c[0]) > 1e-12 * scale:
        companion = np.zeros((3, 3))
        companion[0, 0] = -c[1] / c[0]
        companion[0, 1] = -c[2] / c[0]
        companion[0, 2] = -c[3] / c[0]
        companion[1, 0] = 1.0
        companion[2, 1] = 1.0
        re, im, ok = real_eigenvalues(companion)
        if not ok:
            return out[:0].copy()
        for k in range(3):
            if im[k] == 0.0:
                roots[num] = re[k]
                num += 1
    elif abs(c[1]) > 1e-12 * scale:  # quadratic
        disc = c[2] * c[2] - 4.0 * c[1] * c[3]
        if disc >= 0.0:
            root = np.sqrt(disc)
            roots[0] = (-c[2] + root) / (2.0 * c[1])
            roots[1] = (-c[2] - root) / (2.0 * c[1])
            num = 2
    count = 0
    for k in range(num):
        F = matmul3(matmul3(T2.T.copy(), F2 + roots[k] * D), T1)
        norm = np.sqrt(np.sum(F * F))
        if norm > 0.0 and np.isfinite(norm):
            out[count] = F / norm
            count += 1
    return out[:count].copy()


def fundamental_7point(x1: np.ndarray, x2: np.ndarray) -> list[np.ndarray]:
    """Seven-point algorithm (H&Z §11.1.2): F = α F₁ + (1 − α) F₂ with det F = 0 (a cubic in α).

    Args:
        x1, x2: (7, 2) corresponding points.
    Returns:
        One to three (3, 3) fundamental matrices (unit Frobenius norm); empty when degenerate.
    """
    a, b = _check_pair(x1, x2, 7)
    if len(a) != 7:
        raise ValueError(f"fundamental_7point takes exactly 7 correspondences, got {len(a)}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return []
    return list(seven_point(np.ascontiguousarray(a), np.ascontiguousarray(b), CUBIC_FROM_SAMPLES))


def essential_5point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Five-point essential matrices (Stewénius et al. 2006).

    Args:
        x1, x2: (5, 2) normalised image coordinates.
    Returns:
        (M, 3, 3) up to 10 real solutions, unit Frobenius norm.
    """
    a, b = _check_pair(x1, x2, 5)
    if len(a) != 5:
        raise ValueError(f"essential_5point takes exactly 5 correspondences, got {len(a)}")
    return solve_five_point(a, b)


def essential_8point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    """Linear essential matrix from N >= 8 normalised correspondences, projected onto the essential
    manifold (H&Z §9.6, §11.1 applied to normalised coordinates). None when degenerate."""
    F = fundamental_8point(x1, x2)
    return None if F is None else project_to_essential(F)


# --------------------------------------------------------------------------------------------------
# Decomposition and cheirality
# --------------------------------------------------------------------------------------------------

def decompose_essential(E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four (R, t) with E ∝ [t]ₓ R (H&Z Result 9.19), ‖t‖ = 1.

    Returns:
        rotations (4, 3, 3) and translations (4, 3): (R1, t), (R1, −t), (R2, t), (R2, −t).
    """
    U, _, Vt = np.linalg.svd(np.asarray(E, dtype=np.float64))
    if np.linalg.det(U) < 0:
        U = -U
    if np.linalg.det(Vt) < 0:
        Vt = -Vt
    R1 = U @ ESSENTIAL_W @ Vt
    R2 = U @ ESSENTIAL_W.T @ Vt
    t = U[:, 2] / np.linalg.norm(U[:, 2])
    return np.stack([R1, R1, R2, R2]), np.stack([t, -t, t, -t])


@njit(cache=True)
def _ray_depths(R: np.ndarray, t: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Depths (λ1, λ2) with λ2 x2h ≈ R λ1 x1h + t, by least squares on the two rays (the midpoint
    method); used for the cheirality sign test. Parallel rays give depth 0."""
    n = x1.shape[0]
    d1 = np.empty(n)
    d2 = np.empty(n)
    for i in range(n):
        r0 = R[0, 0] * x1[i, 0] + R[0, 1] * x1[i, 1] + R[0, 2]
        r1 = R[1, 0] * x1[i, 0] + R[1, 1] * x1[i, 1] + R[1, 2]
        r2 = R[2, 0] * x1[i, 0] + R[2, 1] * x1[i, 1] + R[2, 2]
        q0, q1, q2 = x2[i, 0], x2[i, 1], 1.0
        # minimise ‖λ1 r − λ2 q + t‖²
        a = r0 * r0 + r1 * r1 + r2 * r2
        b = -(r0 * q0 + r1 * q1 + r2 * q2)
        c = q0 * q0 + q1 * q1 + q2 * q2
        e = -(r0 * t[0] + r1 * t[1] + r2 * t[2])
        f = q0 * t[0] + q1 * t[1] + q2 * t[2]
        det = a * c - b * b
        if det <= 1e-14 * a * c:
            d1[i] = 0.0
            d2[i] = 0.0
            continue
        d1[i] = (e * c - b * f) / det
        d2[i] = (a * f - b * e) / det
    return d1, d2


def cheirality_mask(cam2_from_cam1: Rigid3, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """(N,) bool: the point triangulated from x1, x2 (normalised) lies in front of both cameras."""
    a, b = _check_pair(x1, x2)
    d1, d2 = _ray_depths(cam2_from_cam1.rotation, cam2_from_cam1.translation, np.ascontiguousarray(a),
                         np.ascontiguousarray(b))
    return (d1 > 0) & (d2 > 0)


def pose_from_essential(E: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> tuple[Rigid3, np.ndarray]:
    """The decomposition of E that puts most correspondences in front of both cameras.

    Args:
        E: (3, 3) essential matrix.
        x1, x2: (N, 2) normalised coordinates (typically the inliers).
    Returns:
        (cam2_from_cam1 with ‖t‖ = 1, (N,) bool cheirality mask of that pose).
    """
    a, b = _check_pair(x1, x2)
    rotations, translations = decompose_essential(E)
    best = None
    best_mask = np.zeros(len(a), dtype=bool)
    for R, t in zip(rotations, translations, strict=True):
        pose = Rigid3(R, t)
        mask = cheirality_mask(pose, a, b)
        if best is None or mask.sum() > best_mask.sum():
            best, best_mask = pose, mask
    assert best is not None
    return best, best_mask


@njit(cache=True)
def essential_decompositions(E: np.ndarray, x1: np.ndarray, x2: np.ndarray, W: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The four decompositions (U W Vᵀ or U Wᵀ Vᵀ, ±t) of one E (3, 3) and, for each, whether every
    point of x1, x2 (N, 2) lies in front of both cameras: (4, 3, 3) R, (4, 3) t, (4,) bool, in the
    order R₁ t, R₁ −t, R₂ t, R₂ −t."""
    U, _, Vt = np.linalg.svd(E)
    if np.linalg.det(U) < 0:
        U = -U
    if np.linalg.det(Vt) < 0:
        Vt = -Vt
    t = U[:, 2].copy()
    out_R = np.empty((4, 3, 3))
    out_t = np.empty((4, 3))
    valid = np.zeros(4, dtype=np.bool_)
    k = 0
    for R in (U @ W @ Vt, U @ W.T @ Vt):
        for sign in (1.0, -1.0):
            ts = sign * t
            d1, d2 = _ray_depths(R, ts, x1, x2)
            out_R[k] = R
            out_t[k] = ts
            valid[k] = np.all(d1 > 0) and np.all(d2 > 0)
            k += 1
    return out_R, out_t, valid


@njit(cache=True)
def poses_from_essentials(essentials: np.ndarray, x1: np.ndarray, x2: np.ndarray,
                          W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each E the decomposition with all sample points in front; (M', 3, 3), (M', 3)."""
    m = essentials.shape[0]
    out_R = np.empty((4 * m, 3, 3))
    out_t = np.empty((4 * m, 3))
    count = 0
    for k in range(m):
        rotations, translations, valid = essential_decompositions(essentials[k], x1, x2, W)
        for d in range(4):
            if valid[d]:
                out_R[count] = rotations[d]
                out_t[count] = translations[d]
                count += 1
    return out_R[:count].copy(), out_t[:count].copy()


# --------------------------------------------------------------------------------------------------
# Jacobians of the Sampson error, for refinement
# --------------------------------------------------------------------------------------------------

def sampson_residuals_and_jacobian(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed Sampson residuals and their Jacobian with respect to the 9 entries of F (row-major).

    Args:
        F: (3, 3). x1, x2: (N, 2).
    Returns:
        residuals (N,) and jacobian (N, 9).
    """
    n = len(x1)
    h1 = np.column_stack([x1, np.ones(n)])
    h2 = np.column_stack([x2, np.ones(n)])
    a = h1 @ F.T  # F x1
    b = h2 @ F  # Fᵀ x2
    c = np.einsum("ni,ni->n", h2, a)
    g = a[:, 0] ** 2 + a[:, 1] ** 2 + b[:, 0] ** 2 + b[:, 1] ** 2
    g = np.maximum(g, 1e-300)
    sg = np.sqrt(g)
    r = c / sg
    dc = (h2[:, :, None] * h1[:, None, :]).reshape(n, 9)
    # dg/dF_ij = 2 a_i x1_j [i < 2] + 2 b_j x2_i [j < 2]
    a01 = np.column_stack([a[:, 0], a[:, 1], np.zeros(n)])
    b01 = np.column_stack([b[:, 0], b[:, 1], np.zeros(n)])
    dg = 2.0 * (a01[:, :, None] * h1[:, None, :] + h2[:, :, None] * b01[:, None, :]).reshape(n, 9)
    J = dc / sg[:, None] - 0.5 * (c / (g * sg))[:, None] * dg
    return r, J


@njit(cache=True)
def sampson_normal_equations(F: np.ndarray, dF: np.ndarray, x1: np.ndarray, x2: np.ndarray, scale: float,
                             loss: int, loss_scale: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Robust Gauss–Newton normal equations of the Sampson error in one fused pass.

    Args:
        F: (3, 3) fundamental or essential matrix.
        dF: (9, P) derivative of vec(F) (row-major) w.r.t. the P local parameters.
        x1, x2: (N, 2) correspondences (C-contiguous).
        scale: multiplies each residual (e.g. focal length: normalised -> pixels).
        loss: robust loss code (:func:`photogram.robust.losses.loss_code`), ``loss_scale`` its scale.
    Returns:
        (cost ½ Σ ρ(rᵢ²), JᵀWJ (P, P), JᵀWr (P,)) with W = ρ'(rᵢ²) (IRLS weights, as Ceres).
    """
    n = x1.shape[0]
    p = dF.shape[1]
    A = np.zeros((9, 9))  # Σ w ∂r/∂vec(F) ∂r/∂vec(F)ᵀ and Σ w r ∂r/∂vec(F): dF is applied once at the end
    b = np.zeros(9)
    cost = 0.0
    dr = np.empty(9)
    for i in range(n):
        u1, v1, u2, v2 = x1[i, 0], x1[i, 1], x2[i, 0], x2[i, 1]
        c, gg, a0, a1, b0, b1 = _epipolar_terms(F, u1, v1, u2, v2)
        if gg <= 0.0:
            continue
        sg = np.sqrt(gg)
        r = c / sg * scale
        k = -0.5 * c / (gg * sg)
        h1 = (u1, v1, 1.0)
        h2 = (u2, v2, 1.0)
        av = (a0, a1, 0.0)
        bv = (b0, b1, 0.0)
        for ii in range(3):
            for jj in range(3):
                dg = 2.0 * (av[ii] * h1[jj] + h2[ii] * bv[jj])
                dr[3 * ii + jj] = (h2[ii] * h1[jj] / sg + k * dg) * scale
        rho, w = loss_rho_weight(loss, r * r, loss_scale)
        cost += 0.5 * rho
        if w == 0.0:
            continue
        for q in range(9):
            b[q] += w * dr[q] * r
            for m in range(q, 9):
                A[q, m] += w * dr[q] * dr[m]
    for q in range(9):
        for m in range(q):
            A[q, m] = A[m, q]
    JtJ = np.zeros((p, p))
    g = np.zeros(p)
    for q in range(p):
        for m in range(9):
            g[q] += dF[m, q] * b[m]
        for c in range(q, p):
            acc = 0.0
            for m in range(9):
                for k in range(9):
                    acc += dF[m, q] * A[m, k] * dF[k, c]
            JtJ[q, c] = acc
            JtJ[c, q] = acc
    return cost, JtJ, g


@njit(cache=True)
def sampson_cost(F: np.ndarray, x1: np.ndarray, x2: np.ndarray, scale: float, loss: int, loss_scale: float) -> float:
    """½ Σ ρ((scale · Sampson distance)²), fused (see :func:`sampson_normal_equations`)."""
    r = sampson_abs(F, x1, x2)
    cost = 0.0
    for i in range(r.shape[0]):
        if np.isfinite(r[i]):
            rho, _ = loss_rho_weight(loss, (r[i] * scale) ** 2, loss_scale)
            cost += 0.5 * rho
    return cost


@njit(cache=True)
def _tangent_basis(t: np.ndarray) -> np.ndarray:
    """(3, 2) orthonormal basis of the plane orthogonal to the unit vector t."""
    k = 0
    if abs(t[1]) < abs(t[k]):
        k = 1
    if abs(t[2]) < abs(t[k]):
        k = 2
    axis = np.zeros(3)
    axis[k] = 1.0
    b1 = np.cross(t, axis)
    b1 /= np.sqrt(np.sum(b1 * b1))
    b2 = np.cross(t, b1)
    out = np.empty((3, 2))
    out[:, 0] = b1
    out[:, 1] = b2
    return out


@njit(cache=True)
def _relative_pose_retract(R: np.ndarray, t: np.ndarray, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    R_new = R @ so3_exp3(delta[:3].copy())
    t_new = t + _tangent_basis(t) @ delta[3:5].copy()
    return R_new, t_new / np.sqrt(np.sum(t_new * t_new))


@njit(cache=True)
def _essential_pose_jacobian(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    tx = skew3(t)
    txR = tx @ R
    B = _tangent_basis(t)
    J = np.empty((9, 5))
    for k in range(3):
        e = np.zeros(3)
        e[k] = 1.0
        J[:, k] = (txR @ skew3(e)).ravel()
    for j in range(2):
        J[:, 3 + j] = (skew3(B[:, j].copy()) @ R).ravel()
    return J


def relative_pose_retract(pose: Rigid3, delta: np.ndarray) -> Rigid3:
    """Apply a 5-dof step: R ← R·exp([δ₀₋₂]ₓ), t ← normalise(t + B δ₃₋₄) with B ⟂ t."""
    R, t = _relative_pose_retract(pose.rotation, pose.translation, np.asarray(delta, dtype=np.float64))
    return Rigid3(R, t)


def essential_jacobian_wrt_pose(pose: Rigid3) -> np.ndarray:
    """(9, 5) derivative of vec(E) = vec([t]ₓ R) for the step of :func:`relative_pose_retract`."""
    return _essential_pose_jacobian(pose.rotation, pose.translation)


@njit(cache=True)
def _fundamental_retract(U: np.ndarray, V: np.ndarray, sigma: float, delta: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, float]:
    return matmul3(U, so3_exp3(delta[0:3].copy())), matmul3(V, so3_exp3(delta[3:6].copy())), sigma + delta[6]


@njit(cache=True)
def fundamental_and_jacobian(U: np.ndarray, V: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """F = U diag(1, σ, 0) Vᵀ (3, 3) and the (9, 7) derivative of vec(F) (row-major) for the step of
    :func:`fundamental_retract` (U ← U exp([δ₁₋₃]ₓ), V ← V exp([δ₄₋₆]ₓ), σ ← σ + δ₇), in one kernel:
    the columns are U [e_k]ₓ D Vᵀ, −U D [e_k]ₓ Vᵀ and U diag(0, 1, 0) Vᵀ."""
    D = np.zeros((3, 3))
    D[0, 0], D[1, 1] = 1.0, sigma
    Vt = V.T.copy()
    F = matmul3(matmul3(U, D), Vt)
    dF = np.empty((9, 7))
    E = np.zeros(3)
    for k in range(3):
        E[:] = 0.0
        E[k] = 1.0
        G = skew3(E)
        left = matmul3(matmul3(matmul3(U, G), D), Vt)
        right = matmul3(matmul3(matmul3(U, D), G), Vt)
        for m in range(9):
            dF[m, k] = left[m // 3, m % 3]
            dF[m, 3 + k] = -right[m // 3, m % 3]
    mid = np.zeros((3, 3))
    mid[1, 1] = 1.0
    last = matmul3(matmul3(U, mid), Vt)
    for m in range(9):
        dF[m, 6] = last[m // 3, m % 3]
    return F, dF


def fundamental_retract(state: tuple[np.ndarray, np.ndarray, float], delta: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, float]:
    """Orthonormal representation F = U diag(1, σ, 0) Vᵀ (Bartoli & Sturm 2004): 7-dof step."""
    U, V, sigma = state
    U2, V2, sigma2 = _fundamental_retract(np.ascontiguousarray(U, dtype=np.float64),
                                          np.ascontiguousarray(V, dtype=np.float64), float(sigma),
                                          np.ascontiguousarray(delta, dtype=np.float64))
    return U2, V2, float(sigma2)


def fundamental_from_orthonormal(state: tuple[np.ndarray, np.ndarray, float]) -> np.ndarray:
    U, V, sigma = state
    return U @ np.diag([1.0, sigma, 0.0]) @ V.T


def orthonormal_from_fundamental(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    U, S, Vt = np.linalg.svd(F)
    if np.linalg.det(U) < 0:
        U = -U
    V = Vt.T
    if np.linalg.det(V) < 0:
        V = -V
    return np.ascontiguousarray(U), np.ascontiguousarray(V), float(S[1] / S[0])


def fundamental_jacobian_wrt_orthonormal(state: tuple[np.ndarray, np.ndarray, float]) -> np.ndarray:
    """(9, 7) derivative of vec(F) for the step of :func:`fundamental_retract`."""
    U, V, sigma = state
    return fundamental_and_jacobian(np.ascontiguousarray(U, dtype=np.float64),
                                    np.ascontiguousarray(V, dtype=np.float64), float(sigma))[1]
