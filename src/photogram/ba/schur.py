"""The Schur complement on the points: the reduced camera system of bundle adjustment, in numba.

With the camera-side parameters c and the points p, the damped Gauss–Newton system
    [ U   W ] [δc]   [−g_c]
    [ Wᵀ  V ] [δp] = [−g_p]
has a block-diagonal V (one 3x3 block per point), so δp can be eliminated:
    S δc = −(g_c − W V⁻¹ g_p),   S = U − W V⁻¹ Wᵀ,     δp = −V⁻¹ (g_p + Wᵀ δc)
(Triggs et al., "Bundle adjustment — a modern synthesis", 2000, §6.1; Agarwal et al., "Bundle
adjustment in the large", ECCV 2010). Damping follows Ceres's Levenberg–Marquardt: the diagonal of
JᵀJ, clamped to [min_diagonal, max_diagonal], divided by the trust-region radius μ, is added to U and V.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def point_observation_lists(point_index: np.ndarray, num_points: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR lists of the observations of each point: obs[ptr[p]:ptr[p+1]] are point p's observations."""
    counts = np.zeros(num_points + 1, dtype=np.int64)
    for m in range(point_index.shape[0]):
        counts[point_index[m] + 1] += 1
    ptr = np.cumsum(counts)
    fill = ptr[:-1].copy()
    obs = np.empty(point_index.shape[0], dtype=np.int64)
    for m in range(point_index.shape[0]):
        p = point_index[m]
        obs[fill[p]] = m
        fill[p] += 1
    return ptr, obs


@njit(cache=True)
def _inv3(A: np.ndarray) -> np.ndarray:
    a, b, c = A[0, 0], A[0, 1], A[0, 2]
    d, e, f = A[1, 0], A[1, 1], A[1, 2]
    g, h, i = A[2, 0], A[2, 1], A[2, 2]
    co00, co01, co02 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co00 + b * co01 + c * co02
    out = np.empty((3, 3))
    if det == 0.0 or not np.isfinite(det):
        out[:] = 0.0
        return out
    inv = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = co00 * inv, (c * h - b * i) * inv, (b * f - c * e) * inv
    out[1, 0], out[1, 1], out[1, 2] = co01 * inv, (a * i - c * g) * inv, (c * d - a * f) * inv
    out[2, 0], out[2, 1], out[2, 2] = co02 * inv, (b * g - a * h) * inv, (a * e - b * d) * inv
    return out


@njit(cache=True, inline="always")
def point_schur_terms(p: int, start: int, k: int, point_obs: np.ndarray, weights: np.ndarray, J_cam: np.ndarray,
                      J_pt: np.ndarray, cam_index: np.ndarray, Vinv: np.ndarray, g_p: np.ndarray, Wm: np.ndarray,
                      Y: np.ndarray, rhs: np.ndarray) -> None:
    """One point's part of the Schur complement: for its k observations point_obs[start:start+k],
    Wm[q] = w J_cᵀ J_p (L, 3) and Y[q] = Wm[q] V⁻¹, and rhs −= Y g_p (the S −= Y Wmᵀ sums are the caller's,
    dense or sparse)."""
    L = J_cam.shape[2]
    Vi = Vinv[p]
    for q in range(k):
        m = point_obs[start + q]
        w = weights[m]
        for a in range(L):
            for b in range(3):
                Wm[q, a, b] = w * (J_cam[m, 0, a] * J_pt[m, 0, b] + J_cam[m, 1, a] * J_pt[m, 1, b])
        for a in range(L):
            for b in range(3):
                Y[q, a, b] = Wm[q, a, 0] * Vi[0, b] + Wm[q, a, 1] * Vi[1, b] + Wm[q, a, 2] * Vi[2, b]
        if w == 0.0:
            continue
        for a in range(L):
            ia = cam_index[m, a]
            if ia >= 0:
                rhs[ia] -= Y[q, a, 0] * g_p[p, 0] + Y[q, a, 1] * g_p[p, 1] + Y[q, a, 2] * g_p[p, 2]


@njit(cache=True)
def reduced_camera_system(residuals: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray,
                          J_pt: np.ndarray, obs_point: np.ndarray, point_ptr: np.ndarray, point_obs: np.ndarray,
                          num_camera_params: int, num_points: int, mu_inverse: float, min_diagonal: float,
                          max_diagonal: float, U0: np.ndarray, g0: np.ndarray, V0: np.ndarray, g_p0: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Build the damped reduced camera system.

    Args:
        residuals: (M, 2) residuals; weights (M,) robust IRLS weights ρ'(‖r‖²) (0 drops an observation).
        J_cam: (M, 2, L) camera-side Jacobians; cam_index (M, L) their global indices (−1: fixed).
        J_pt: (M, 2, 3) point Jacobians; obs_point (M,) free-point index of each observation (−1: fixed).
        point_ptr, point_obs: CSR observation lists of the free points (:func:`point_observation_lists`).
        num_camera_params: D. num_points: number of free points.
        mu_inverse: 1 / trust-region radius. min_diagonal, max_diagonal: clamp of the damping diagonal.
        U0, g0: (D, D), (D,) camera-only terms (priors) added to U and g_c before damping.
        V0, g_p0: (P, 3, 3), (P, 3) point-only terms (point position priors) added to V and g_p before
            damping (zeros when there are none).
    Returns:
        S (D, D), rhs (D,) with S δc = −rhs, V⁻¹ (P, 3, 3) of the damped point blocks, g_p (P, 3), and
        the gradient g_c (D,) (undamped, for the convergence test).
    """
    L = J_cam.shape[2]
    U0_diagonal = np.empty(num_camera_params)
    for d in range(num_camera_params):
        U0_diagonal[d] = U0[d, d]
    Vinv, g_p, g_c, damping = point_blocks(residuals, weights, J_cam, cam_index, J_pt, obs_point, num_camera_params,
                                           num_points, mu_inverse, min_diagonal, max_diagonal, U0_diagonal, g0, V0,
                                           g_p0)
    # U = Σ w J_cᵀ J_c (plus the camera-only terms and the damping)
    S = U0.copy()
    for m in range(residuals.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        for a in range(L):
            ia = cam_index[m, a]
            if ia < 0:
                continue
            ja0, ja1 = J_cam[m, 0, a], J_cam[m, 1, a]
            for b in range(L):
                ib = cam_index[m, b]
                if ib >= 0:
                    S[ia, ib] += w * (ja0 * J_cam[m, 0, b] + ja1 * J_cam[m, 1, b])
    for d in range(num_camera_params):
        S[d, d] += damping[d]
    rhs = g_c.copy()
    # S −= W V⁻¹ Wᵀ and rhs −= W V⁻¹ g_p, point by point over pairs of its observations
    Y = np.empty((64, L, 3))
    Wm = np.empty((64, L, 3))
    for p in range(num_points):
        start, stop = point_ptr[p], point_ptr[p + 1]
        k = stop - start
        if k > Y.shape[0]:
            Y = np.empty((k, L, 3))
            Wm = np.empty((k, L, 3))
        point_schur_terms(p, start, k, point_obs, weights, J_cam, J_pt, cam_index, Vinv, g_p, Wm, Y, rhs)
        for q in range(k):
            mq = point_obs[start + q]
            if weights[mq] == 0.0:
                continue
            # S is symmetric: each pair (q, s ≥ q) once, its transpose mirrored
            for s in range(q, k):
                ms = point_obs[start + s]
                if weights[ms] == 0.0:
                    continue
                for a in range(L):
                    ia = cam_index[mq, a]
                    if ia < 0:
                        continue
                    y0, y1, y2 = Y[q, a, 0], Y[q, a, 1], Y[q, a, 2]
                    for b in range(L):
                        ib = cam_index[ms, b]
                        if ib < 0:
                            continue
                        value = y0 * Wm[s, b, 0] + y1 * Wm[s, b, 1] + y2 * Wm[s, b, 2]
                        S[ia, ib] -= value
                        if s != q:
                            S[ib, ia] -= value
    return S, rhs, Vinv, g_p, g_c


@njit(cache=True, inline="always")
def _camera_jacobian_times(J_cam: np.ndarray, cam_index: np.ndarray, m: int, x: np.ndarray) -> tuple[float, float]:
    """(J_c x) of observation m: its camera-side Jacobian times the camera-side vector x (2-vector)."""
    e0, e1 = 0.0, 0.0
    for a in range(J_cam.shape[2]):
        ia = cam_index[m, a]
        if ia >= 0:
            e0 += J_cam[m, 0, a] * x[ia]
            e1 += J_cam[m, 1, a] * x[ia]
    return e0, e1


@njit(cache=True)
def back_substitute(delta_cam: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray,
                    J_pt: np.ndarray, point_ptr: np.ndarray, point_obs: np.ndarray, Vinv: np.ndarray,
                    g_p: np.ndarray) -> np.ndarray:
    """δp = −V⁻¹ (g_p + Wᵀ δc) for every free point. Returns (P, 3)."""
    num_points = Vinv.shape[0]
    out = np.empty((num_points, 3))
    for p in range(num_points):
        acc = g_p[p].copy()
        for j in range(point_ptr[p], point_ptr[p + 1]):
            m = point_obs[j]
            w = weights[m]
            if w == 0.0:
                continue
            e0, e1 = _camera_jacobian_times(J_cam, cam_index, m, delta_cam)
            for b in range(3):
                acc[b] += w * (J_pt[m, 0, b] * e0 + J_pt[m, 1, b] * e1)
        for b in range(3):
            out[p, b] = -(Vinv[p, b, 0] * acc[0] + Vinv[p, b, 1] * acc[1] + Vinv[p, b, 2] * acc[2])
    return out


@njit(cache=True)
def model_cost_decrease(residuals: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray,
                        J_pt: np.ndarray, obs_point: np.ndarray, delta_cam: np.ndarray, delta_pt: np.ndarray) -> float:
    """Decrease of the (IRLS-weighted) linear model: −Σ w (rᵀ Jδ + ½ ‖Jδ‖²)."""
    total = 0.0
    for m in range(residuals.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        e0, e1 = _camera_jacobian_times(J_cam, cam_index, m, delta_cam)
        p = obs_point[m]
        if p >= 0:
            for b in range(3):
                e0 += J_pt[m, 0, b] * delta_pt[p, b]
                e1 += J_pt[m, 1, b] * delta_pt[p, b]
        total -= w * (residuals[m, 0] * e0 + residuals[m, 1] * e1 + 0.5 * (e0 * e0 + e1 * e1))
    return total


# ------------------------------------------------------------------------------------------------
# Implicit Schur complement for large problems: S x without forming S (Ceres's ITERATIVE_SCHUR)
# ------------------------------------------------------------------------------------------------

@njit(cache=True)
def point_blocks(residuals: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray,
                 J_pt: np.ndarray, obs_point: np.ndarray, num_camera_params: int, num_points: int,
                 mu_inverse: float, min_diagonal: float, max_diagonal: float, U0_diagonal: np.ndarray,
                 g0: np.ndarray, V0: np.ndarray, g_p0: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The parts of the damped normal equations the implicit Schur complement needs.

    ``U0_diagonal``, ``g0`` (D,) are the camera-only prior terms' diagonal and gradient; ``V0`` (P, 3, 3)
    and ``g_p0`` (P, 3) the point-only ones (point position priors), added to V and g_p before damping.

    Returns:
        V⁻¹ (P, 3, 3) of the damped point blocks, g_p (P, 3), g_c (D,) and the camera-side damping
        diagonal (D,) (clamp(diag U) / μ; U itself is applied on the fly by :func:`schur_matvec`).
    """
    D = num_camera_params
    g_c = g0.copy()
    U_diag = U0_diagonal.copy()
    V = V0.copy()
    g_p = g_p0.copy()
    L = J_cam.shape[2]
    for m in range(residuals.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        r0, r1 = residuals[m, 0], residuals[m, 1]
        for a in range(L):
            ia = cam_index[m, a]
            if ia < 0:
                continue
            ja0, ja1 = J_cam[m, 0, a], J_cam[m, 1, a]
            g_c[ia] += w * (ja0 * r0 + ja1 * r1)
            U_diag[ia] += w * (ja0 * ja0 + ja1 * ja1)
        p = obs_point[m]
        if p < 0:
            continue
        for a in range(3):
            g_p[p, a] += w * (J_pt[m, 0, a] * r0 + J_pt[m, 1, a] * r1)
            for b in range(3):
                V[p, a, b] += w * (J_pt[m, 0, a] * J_pt[m, 0, b] + J_pt[m, 1, a] * J_pt[m, 1, b])
    damping = np.empty(D)
    for d in range(D):
        damping[d] = min(max(U_diag[d], min_diagonal), max_diagonal) * mu_inverse
    Vinv = np.empty((num_points, 3, 3))
    for p in range(num_points):
        for a in range(3):
            V[p, a, a] += min(max(V[p, a, a], min_diagonal), max_diagonal) * mu_inverse
        Vinv[p] = _inv3(V[p])
    return Vinv, g_p, g_c, damping


@njit(cache=True)
def schur_matvec(x: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray, J_pt: np.ndarray,
                 obs_point: np.ndarray, Vinv: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """S x = (U + damping) x − W V⁻¹ Wᵀ x, in two passes over the observations (camera-only prior
    terms U0 x are added by the caller)."""
    L = J_cam.shape[2]
    y = damping * x
    z = np.zeros((Vinv.shape[0], 3))
    for m in range(J_cam.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        e0, e1 = _camera_jacobian_times(J_cam, cam_index, m, x)
        for a in range(L):
            ia = cam_index[m, a]
            if ia >= 0:
                y[ia] += w * (J_cam[m, 0, a] * e0 + J_cam[m, 1, a] * e1)
        p = obs_point[m]
        if p >= 0:
            for b in range(3):
                z[p, b] += w * (J_pt[m, 0, b] * e0 + J_pt[m, 1, b] * e1)
    for p in range(z.shape[0]):
        z0, z1, z2 = z[p, 0], z[p, 1], z[p, 2]
        for b in range(3):
            z[p, b] = Vinv[p, b, 0] * z0 + Vinv[p, b, 1] * z1 + Vinv[p, b, 2] * z2
    for m in range(J_cam.shape[0]):
        w = weights[m]
        p = obs_point[m]
        if w == 0.0 or p < 0:
            continue
        f0 = J_pt[m, 0, 0] * z[p, 0] + J_pt[m, 0, 1] * z[p, 1] + J_pt[m, 0, 2] * z[p, 2]
        f1 = J_pt[m, 1, 0] * z[p, 0] + J_pt[m, 1, 1] * z[p, 1] + J_pt[m, 1, 2] * z[p, 2]
        for a in range(L):
            ia = cam_index[m, a]
            if ia >= 0:
                y[ia] -= w * (J_cam[m, 0, a] * f0 + J_cam[m, 1, a] * f1)
    return y


@njit(cache=True)
def schur_rhs(g_c: np.ndarray, g_p: np.ndarray, weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray,
              J_pt: np.ndarray, obs_point: np.ndarray, Vinv: np.ndarray) -> np.ndarray:
    """g_c − W V⁻¹ g_p (the reduced system is S δc = −rhs)."""
    L = J_cam.shape[2]
    rhs = g_c.copy()
    for m in range(J_cam.shape[0]):
        w = weights[m]
        p = obs_point[m]
        if w == 0.0 or p < 0:
            continue
        y0 = Vinv[p, 0, 0] * g_p[p, 0] + Vinv[p, 0, 1] * g_p[p, 1] + Vinv[p, 0, 2] * g_p[p, 2]
        y1 = Vinv[p, 1, 0] * g_p[p, 0] + Vinv[p, 1, 1] * g_p[p, 1] + Vinv[p, 1, 2] * g_p[p, 2]
        y2 = Vinv[p, 2, 0] * g_p[p, 0] + Vinv[p, 2, 1] * g_p[p, 1] + Vinv[p, 2, 2] * g_p[p, 2]
        f0 = J_pt[m, 0, 0] * y0 + J_pt[m, 0, 1] * y1 + J_pt[m, 0, 2] * y2
        f1 = J_pt[m, 1, 0] * y0 + J_pt[m, 1, 1] * y1 + J_pt[m, 1, 2] * y2
        for a in range(L):
            ia = cam_index[m, a]
            if ia >= 0:
                rhs[ia] -= w * (J_cam[m, 0, a] * f0 + J_cam[m, 1, a] * f1)
    return rhs


@njit(cache=True)
def schur_block_jacobi(weights: np.ndarray, J_cam: np.ndarray, cam_index: np.ndarray, J_pt: np.ndarray,
                       obs_point: np.ndarray, Vinv: np.ndarray, damping: np.ndarray, U0_blocks: np.ndarray,
                       block_start: np.ndarray, block_of: np.ndarray) -> np.ndarray:
    """Inverses of the diagonal blocks of S (Schur–Jacobi preconditioner, Ceres's SCHUR_JACOBI).

    Each block takes U's block and, of W V⁻¹ Wᵀ, the terms of each observation with itself (exact for
    a pose block unless a point is seen twice in one image; for a shared camera's intrinsics block the
    cross terms between images are left out — it is a preconditioner).

    Args:
        U0_blocks: (B, bmax, bmax) the camera-only prior terms of each diagonal block.
        block_start: (B + 1,) first global index of each camera-side block (a pose, or a camera's
            intrinsics); block_of (D,) the block of each global index.
    Returns:
        (D, Bmax) rows: row d holds the row of block_of[d]'s inverse for index d (padded with zeros).
    """
    D = damping.shape[0]
    nblocks = block_start.shape[0] - 1
    bmax = 0
    for b in range(nblocks):
        bmax = max(bmax, block_start[b + 1] - block_start[b])
    blocks = U0_blocks[:, :bmax, :bmax].copy()
    for d in range(D):
        b = block_of[d]
        blocks[b, d - block_start[b], d - block_start[b]] += damping[d]
    L = J_cam.shape[2]
    for m in range(J_cam.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        p = obs_point[m]
        for a in range(L):
            ia = cam_index[m, a]
            if ia < 0:
                continue
            ba = block_of[ia]
            for c in range(L):
                ic = cam_index[m, c]
                if ic < 0 or block_of[ic] != ba:
                    continue
                value = w * (J_cam[m, 0, a] * J_cam[m, 0, c] + J_cam[m, 1, a] * J_cam[m, 1, c])
                if p >= 0:
                    # − w² (J_cᵀ J_p) V⁻¹ (J_pᵀ J_c) for this observation's own pair (q = s)
                    wa = np.empty(3)
                    wc = np.empty(3)
                    for k in range(3):
                        wa[k] = w * (J_cam[m, 0, a] * J_pt[m, 0, k] + J_cam[m, 1, a] * J_pt[m, 1, k])
                        wc[k] = w * (J_cam[m, 0, c] * J_pt[m, 0, k] + J_cam[m, 1, c] * J_pt[m, 1, k])
                    for k in range(3):
                        for l in range(3):
                            value -= wa[k] * Vinv[p, k, l] * wc[l]
                blocks[ba, ia - block_start[ba], ic - block_start[ba]] += value
    out = np.zeros((D, bmax))
    for b in range(nblocks):
        size = block_start[b + 1] - block_start[b]
        if size == 0:
            continue
        inv = np.linalg.inv(blocks[b, :size, :size])
        for i in range(size):
            for j in range(size):
                out[block_start[b] + i, j] = inv[i, j]
    return out
