"""Triangulation of 3D points from two or more calibrated views.

All core functions work in *normalised* image coordinates (x, y) = (X_c / Z_c, Y_c / Z_c) of points
X_c = R X + t in each camera frame, with the poses given as ``cam_from_world`` projection matrices
[R | t] (3, 4) or :class:`~photogram.geometry.rigid.Rigid3`. The camera-aware helpers
(:func:`triangulate_points`, :func:`refine_points` with cameras) unproject / project pixels through a
:class:`photogram.camera.Camera`, in the COLMAP pixel convention.

Methods:

* :func:`triangulate_dlt`: linear (DLT) triangulation from any number of views, homogeneous
  least squares solved per point by a one-sided Jacobi SVD in numba (Hartley & Zisserman §12.2).
* :func:`triangulate_two_view`: the same for two views, the fast path for cheirality checks.
* :func:`triangulate_two_view_optimal`: Lindstrom's ``niter2`` correction of the two observations
  onto the epipolar constraint, then exact intersection of the corrected rays (P. Lindstrom,
  "Triangulation made easy", CVPR 2010; optimal for the error in normalised coordinates).
* :func:`refine_points`: batched Levenberg-Marquardt on the reprojection error of every point
  (3 dof each), in pixels when cameras are given (Hartley & Zisserman §12.4 / appendix 6).

Degenerate input never raises: points seen in fewer than two views, points whose homogeneous
solution lies at infinity (parallel rays) and all points of views with no baseline (coincident camera
centres) come back as NaN. Points *behind* a camera are returned as computed (use
:func:`cheirality_mask` to reject them) because callers such as the essential-matrix decomposition
need them to count cheirality votes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numba
import numpy as np

from photogram.geometry.normalization import check_points2d, check_points3d, to_homogeneous
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import skew
from photogram.robust.losses import RobustLoss, robustify

__all__ = [
    "cheirality_mask",
    "depths",
    "dlt_kernel",
    "refine_points",
    "triangulate_dlt",
    "triangulate_points",
    "triangulate_two_view",
    "triangulate_two_view_optimal",
    "triangulation_angles",
]

#: |w| of the unit homogeneous solution below which a point is treated as at infinity (in the
#: normalised world frame, whose unit is the spread of the camera centres: a point farther than
#: 1e12 baselines).
_INFINITY_W = 1e-12
#: Relative spread of the camera centres below which the views are treated as having no baseline.
_ZERO_BASELINE = 1e-12


# ----------------------------------------------------------------------------------------------
# Input checking
# ----------------------------------------------------------------------------------------------


def _as_pose_matrix(pose: Rigid3 | np.ndarray, name: str = "cam_from_world") -> np.ndarray:
    if isinstance(pose, Rigid3):
        return pose.matrix()
    m = np.asarray(pose, dtype=np.float64)
    if m.shape == (4, 4):
        m = m[:3]
    if m.shape != (3, 4):
        raise ValueError(f"{name} must be a Rigid3 or a (3, 4) matrix [R | t], got shape {m.shape}")
    return m


def _as_pose_stack(cams_from_world: Any, name: str = "cams_from_world") -> np.ndarray:
    """(V, 3, 4) float64 from a (V, 3, 4) array or a sequence of Rigid3 / (3, 4) matrices."""
    if isinstance(cams_from_world, np.ndarray):
        m = np.asarray(cams_from_world, dtype=np.float64)
        if m.ndim != 3 or m.shape[1:] != (3, 4):
            raise ValueError(f"{name} must have shape (V, 3, 4), got {m.shape}")
        return m
    if isinstance(cams_from_world, Rigid3):
        raise ValueError(f"{name} must be a sequence of poses or a (V, 3, 4) array, got a single Rigid3")
    try:
        items = list(cams_from_world)
    except TypeError as exc:
        raise ValueError(f"{name} must be a sequence of poses or a (V, 3, 4) array") from exc
    if not items:
        raise ValueError(f"{name} is empty")
    return np.stack([_as_pose_matrix(p, f"{name}[{i}]") for i, p in enumerate(items)])


def _check_observations(obs: np.ndarray, num_views: int, name: str) -> np.ndarray:
    o = np.asarray(obs, dtype=np.float64)
    if o.ndim != 3 or o.shape[2] != 2 or o.shape[1] != num_views:
        raise ValueError(f"{name} must have shape (N, {num_views}, 2) for {num_views} views, got {o.shape}")
    return o


def _world_normalization(P: np.ndarray) -> tuple[np.ndarray, float, bool]:
    """Centroid c and spread s of the camera centres; ``degenerate`` when they all coincide."""
    R, t = P[:, :, :3], P[:, :, 3]
    centers = -np.einsum("vji,vj->vi", R, t)
    c = centers.mean(axis=0)
    spread = float(np.mean(np.linalg.norm(centers - c, axis=1)))
    magnitude = max(float(np.max(np.linalg.norm(centers, axis=1))), spread)
    degenerate = spread <= _ZERO_BASELINE * magnitude or spread == 0.0
    return c, (spread if spread > 0 else 1.0), degenerate


# ----------------------------------------------------------------------------------------------
# Linear triangulation (numba core)
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _null_vector_jacobi(A: np.ndarray, m: int, out: np.ndarray) -> None:
    """Right singular vector of the smallest singular value of A[:m] (m x 4), by one-sided
    (Hestenes) Jacobi rotations; written into out (4,), unit norm. A is overwritten."""
    V = np.eye(4)
    for _sweep in range(30):
        rotated = False
        for p in range(3):
            for q in range(p + 1, 4):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(m):
                    alpha += A[i, p] * A[i, p]
                    beta += A[i, q] * A[i, q]
                    gamma += A[i, p] * A[i, q]
                if gamma == 0.0 or abs(gamma) <= 1e-15 * np.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                tt = (1.0 if zeta >= 0 else -1.0) / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                c = 1.0 / np.sqrt(1.0 + tt * tt)
                s = c * tt
                for i in range(m):
                    ap = A[i, p]
                    aq = A[i, q]
                    A[i, p] = c * ap - s * aq
                    A[i, q] = s * ap + c * aq
                for i in range(4):
                    vp = V[i, p]
                    vq = V[i, q]
                    V[i, p] = c * vp - s * vq
                    V[i, q] = s * vp + c * vq
        if not rotated:
            break
    best = 0
    best_norm = np.inf
    for j in range(4):
        nrm = 0.0
        for i in range(m):
            nrm += A[i, j] * A[i, j]
        if nrm < best_norm:
            best_norm = nrm
            best = j
    for i in range(4):
        out[i] = V[i, best]


@numba.njit(cache=True)
def dlt_kernel(P: np.ndarray, rays: np.ndarray, out: np.ndarray, num_seen: np.ndarray) -> None:
    """Homogeneous DLT solutions out (N, 4) for projection matrices P (V, 3, 4) and rays (N, V, 2)."""
    n = rays.shape[0]
    v_count = P.shape[0]
    A = np.empty((2 * v_count, 4))
    x = np.empty(4)
    for k in range(n):
        m = 0
        for v in range(v_count):
            u = rays[k, v, 0]
            w = rays[k, v, 1]
            if not (np.isfinite(u) and np.isfinite(w)):
                continue
            for j in range(4):
                A[m, j] = u * P[v, 2, j] - P[v, 0, j]
                A[m + 1, j] = w * P[v, 2, j] - P[v, 1, j]
            m += 2
        num_seen[k] = m // 2
        if m < 4:
            for j in range(4):
                out[k, j] = np.nan
            continue
        _null_vector_jacobi(A, m, x)
        for j in range(4):
            out[k, j] = x[j]


def triangulate_dlt(cams_from_world: np.ndarray | Sequence[Rigid3 | np.ndarray], rays: np.ndarray) -> np.ndarray:
    """Linear (DLT) triangulation of many points from many views (Hartley & Zisserman §12.2).

    For each point, the homogeneous X minimising ‖A X‖ with two rows ``x P₃ − P₁``, ``y P₃ − P₂`` per
    view that sees it (the smallest right singular vector of A). The world frame is first shifted to
    the centroid of the camera centres and scaled by their spread, so coordinates far from the origin
    (geo-referenced scenes) keep full precision.

    Args:
        cams_from_world: (V, 3, 4) matrices [R | t] of the V views (or a sequence of V
            :class:`Rigid3` / (3, 4) matrices), mapping world to camera coordinates.
        rays: (N, V, 2) normalised image coordinates (X_c/Z_c, Y_c/Z_c) of each point in each
            view; NaN where unseen.
    Returns:
        (N, 3) points in world coordinates; NaN for points seen in fewer than two views, for points
        at infinity (parallel rays) and for all points when the camera centres coincide. Points
        behind a camera are returned as computed (see :func:`cheirality_mask`).
    Raises:
        ValueError: on malformed shapes.
    """
    P = _as_pose_stack(cams_from_world)
    obs = _check_observations(rays, P.shape[0], "rays")
    n = obs.shape[0]
    if n == 0:
        return np.zeros((0, 3))
    c, s, degenerate = _world_normalization(P)
    if degenerate or not np.all(np.isfinite(P)):
        return np.full((n, 3), np.nan)
    # X = s X' + c  =>  P [X; 1] = [s R | R c + t] [X'; 1]
    Pn = np.empty_like(P)
    Pn[:, :, :3] = P[:, :, :3]
    Pn[:, :, 3] = (np.einsum("vij,j->vi", P[:, :, :3], c) + P[:, :, 3]) / s
    Xh = np.empty((n, 4))
    num_seen = np.empty(n, dtype=np.int64)
    dlt_kernel(np.ascontiguousarray(Pn), np.ascontiguousarray(obs), Xh, num_seen)
    w = Xh[:, 3]
    bad = ~(np.abs(w) > _INFINITY_W)  # also catches NaN rows
    w_safe = np.where(bad, 1.0, w)
    X = Xh[:, :3] / w_safe[:, None] * s + c
    X[bad] = np.nan
    return X


def _two_view_rays(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    p1 = check_points2d(x1, "x1")
    p2 = check_points2d(x2, "x2")
    if p1.shape[0] != p2.shape[0]:
        raise ValueError(f"x1 and x2 must have the same number of points, got {p1.shape[0]} and {p2.shape[0]}")
    return np.stack([p1, p2], axis=1)


def triangulate_two_view(cam1_from_world: Rigid3 | np.ndarray, cam2_from_world: Rigid3 | np.ndarray,
                         x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Linear (DLT) two-view triangulation, batched over points (Hartley & Zisserman §12.2).

    Args:
        cam1_from_world: pose of view 1, :class:`Rigid3` or (3, 4) [R | t].
        cam2_from_world: pose of view 2.
        x1: (N, 2) normalised image coordinates in view 1.
        x2: (N, 2) normalised image coordinates in view 2.
    Returns:
        (N, 3) world points; NaN for non-finite observations, points at infinity (parallel rays) and
        for all points when the two camera centres coincide (no baseline). Points behind either
        camera are returned as computed.
    Raises:
        ValueError: on malformed shapes.
    """
    P = np.stack([_as_pose_matrix(cam1_from_world, "cam1_from_world"),
                  _as_pose_matrix(cam2_from_world, "cam2_from_world")])
    return triangulate_dlt(P, _two_view_rays(x1, x2))


def triangulate_two_view_optimal(cam1_from_world: Rigid3 | np.ndarray, cam2_from_world: Rigid3 | np.ndarray,
                                 x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Optimal two-view triangulation: Lindstrom's ``niter2`` correction, then ray intersection.

    The observations are moved by the (near-)smallest displacement, in normalised coordinates, that
    satisfies the epipolar constraint x̂₂ᵀ E x̂₁ = 0 (two Newton-like iterations; exact to second order
    for small noise), and the corrected rays, which then intersect, are intersected exactly.
    P. Lindstrom, "Triangulation made easy", CVPR 2010, listing ``niter2``; Hartley & Zisserman §12.5
    for the problem. With equal focal lengths this is the optimal pixel-error triangulation.

    Args:
        cam1_from_world: pose of view 1, :class:`Rigid3` or (3, 4) [R | t].
        cam2_from_world: pose of view 2.
        x1: (N, 2) normalised image coordinates in view 1.
        x2: (N, 2) normalised image coordinates in view 2.
    Returns:
        (N, 3) world points; NaN for non-finite observations, parallel corrected rays (points at
        infinity) and for all points when the camera centres coincide or a pose is not finite.
    Raises:
        ValueError: on malformed shapes.
    """
    P1 = _as_pose_matrix(cam1_from_world, "cam1_from_world")
    P2 = _as_pose_matrix(cam2_from_world, "cam2_from_world")
    obs = _two_view_rays(x1, x2)
    n = obs.shape[0]
    _, _, degenerate = _world_normalization(np.stack([P1, P2]))
    if n == 0:
        return np.zeros((0, 3))
    if degenerate or not (np.all(np.isfinite(P1)) and np.all(np.isfinite(P2))):
        return np.full((n, 3), np.nan)
    R1, t1, R2, t2 = P1[:, :3], P1[:, 3], P2[:, :3], P2[:, 3]
    R = R2 @ R1.T  # cam2_from_cam1
    t = t2 - R @ t1
    tn = np.linalg.norm(t)
    E = skew(t) @ R / tn  # essential matrix [t]x R of cam2_from_cam1, unit translation
    # Lindstrom's x^T E x' = 0 with x = x2 (view 2) and x' = x1 (view 1).
    xa = obs[:, 1]  # x
    xb = obs[:, 0]  # x'
    Et = E[:2, :2]
    # n = S E x', n' = S E^T x  (S drops the third coordinate)
    n_a = xb @ E[:2, :2].T + E[:2, 2]
    n_b = xa @ E[:2, :2] + E[2, :2]
    c = np.einsum("ni,ni->n", xa, n_a) + xb @ E[2, :2] + E[2, 2]
    a = np.einsum("ni,ij,nj->n", n_a, Et, n_b)
    b = 0.5 * (np.einsum("ni,ni->n", n_a, n_a) + np.einsum("ni,ni->n", n_b, n_b))
    d = np.sqrt(np.maximum(b * b - a * c, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = c / (b + d)
        dxa = lam[:, None] * n_a
        dxb = lam[:, None] * n_b
        n_a = n_a - dxb @ Et.T
        n_b = n_b - dxa @ Et
        lam = lam * 2.0 * d / (np.einsum("ni,ni->n", n_a, n_a) + np.einsum("ni,ni->n", n_b, n_b))
    xa_hat = to_homogeneous(xa - lam[:, None] * n_a)
    xb_hat = to_homogeneous(xb - lam[:, None] * n_b)
    # Intersect: x̂2 ∝ z1 R x̂1 + t  =>  z1 (x̂2 × R x̂1) = -(x̂2 × t)
    ray = xb_hat @ R.T
    a_vec = np.cross(xa_hat, ray)
    b_vec = np.cross(xa_hat, t)
    aa = np.einsum("ni,ni->n", a_vec, a_vec)
    scale = np.einsum("ni,ni->n", xa_hat, xa_hat) * np.einsum("ni,ni->n", ray, ray)
    parallel = ~(aa > (_INFINITY_W**2) * scale)
    z1 = -np.einsum("ni,ni->n", a_vec, b_vec) / np.where(parallel, 1.0, aa)
    X_cam1 = z1[:, None] * xb_hat
    X = (X_cam1 - t1) @ R1  # R1^T (X_cam1 - t1)
    X[parallel] = np.nan
    return X


# ----------------------------------------------------------------------------------------------
# Geometry helpers
# ----------------------------------------------------------------------------------------------


def triangulation_angles(center1: np.ndarray, center2: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Angle at each point between the rays to two camera centres (Hartley & Zisserman §12.6 for its
    role in the accuracy of triangulation).

    Args:
        center1: (3,) or (N, 3) first camera centre(s), world coordinates.
        center2: (3,) or (N, 3) second camera centre(s).
        points: (N, 3) world points.
    Returns:
        (N,) angles in radians in [0, π]; NaN for non-finite points or a point on a centre.
    """
    X = check_points3d(points)
    c1 = np.asarray(center1, dtype=np.float64)
    c2 = np.asarray(center2, dtype=np.float64)
    for name, c in (("center1", c1), ("center2", c2)):
        if c.shape != (3,) and c.shape != X.shape:
            raise ValueError(f"{name} must have shape (3,) or {X.shape}, got {c.shape}")
    a = X - c1
    b = X - c2
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    dot = np.einsum("ni,ni->n", a, b)
    angle = np.arctan2(cross, dot)
    zero = (np.einsum("ni,ni->n", a, a) == 0) | (np.einsum("ni,ni->n", b, b) == 0)
    angle[zero] = np.nan
    return angle


def depths(cam_from_world: Rigid3 | np.ndarray, points: np.ndarray) -> np.ndarray:
    """Depth Z_c = (R X + t)_z of world points in one camera (Hartley & Zisserman §6.2.3).

    Args:
        cam_from_world: :class:`Rigid3` or (3, 4) [R | t].
        points: (N, 3) world points.
    Returns:
        (N,) depths in world units; positive in front of the camera, NaN for NaN points.
    """
    P = _as_pose_matrix(cam_from_world)
    X = check_points3d(points)
    return X @ P[2, :3] + P[2, 3]


def cheirality_mask(cams_from_world: np.ndarray | Sequence[Rigid3 | np.ndarray], points: np.ndarray,
                    visibility: np.ndarray | None = None) -> np.ndarray:
    """Which points lie in front of every given camera (positive depth).

    Args:
        cams_from_world: (V, 3, 4) or a sequence of V :class:`Rigid3` / (3, 4) poses.
        points: (N, 3) world points.
        visibility: optional (N, V) bool; only views where it is True are checked for that point.
    Returns:
        (N,) bool; False for non-finite points.
    """
    P = _as_pose_stack(cams_from_world)
    X = check_points3d(points)
    z = np.einsum("nj,vj->nv", X, P[:, 2, :3]) + P[:, 2, 3]
    front = z > 0  # NaN -> False
    if visibility is not None:
        vis = np.asarray(visibility, dtype=bool)
        if vis.shape != z.shape:
            raise ValueError(f"visibility must have shape {z.shape}, got {vis.shape}")
        front |= ~vis
    return np.all(front, axis=1) & np.all(np.isfinite(X), axis=1)


# ----------------------------------------------------------------------------------------------
# Nonlinear refinement
# ----------------------------------------------------------------------------------------------


def _cameras_per_view(cameras: Any, num_views: int) -> list[Any] | None:
    if cameras is None:
        return None
    if isinstance(cameras, (list, tuple)):
        if len(cameras) != num_views:
            raise ValueError(f"got {len(cameras)} cameras for {num_views} views")
        return list(cameras)
    return [cameras] * num_views


def _project_views(P: np.ndarray, cams: list[Any] | None, X: np.ndarray, seen: np.ndarray,
                   with_jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Predicted observations (n, V, 2) (NaN where unseen or behind) and their Jacobians (n, V, 2, 3)
    w.r.t. the world point, for the views marked in ``seen`` (n, V)."""
    n, v_count = seen.shape
    pred = np.full((n, v_count, 2), np.nan)
    jac = np.zeros((n, v_count, 2, 3)) if with_jacobian else None
    Xc_all = np.einsum("vij,nj->nvi", P[:, :, :3], X) + P[:, :, 3][None]
    for v in range(v_count):
        rows = np.flatnonzero(seen[:, v])
        if rows.size == 0:
            continue
        Xc = Xc_all[rows, v]
        if cams is None:
            z = Xc[:, 2]
            ok = z > 0
            zs = np.where(ok, z, np.nan)
            inv_z = 1.0 / zs
            uv = Xc[:, :2] * inv_z[:, None]
            pred[rows, v] = uv
            if jac is not None:
                Jp = np.zeros((rows.size, 2, 3))
                Jp[:, 0, 0] = inv_z
                Jp[:, 1, 1] = inv_z
                Jp[:, 0, 2] = -uv[:, 0] * inv_z
                Jp[:, 1, 2] = -uv[:, 1] * inv_z
        else:
            pred[rows, v] = cams[v].img_from_cam(Xc)
            if jac is not None:
                Jp = np.asarray(cams[v].project_jacobian(Xc)[0], dtype=np.float64)
        if jac is not None:
            jac[rows, v] = Jp @ P[v, :, :3]
    return pred, jac


def _point_costs(res: np.ndarray, seen: np.ndarray, loss: RobustLoss) -> np.ndarray:
    sq = np.einsum("nvk,nvk->nv", res, res)
    sq = np.where(seen, sq, 0.0)
    rho = loss.evaluate(np.where(np.isfinite(sq), sq, 0.0))[0]
    cost = np.where(seen, rho, 0.0).sum(axis=1)
    cost[~np.all(np.isfinite(sq) | ~seen, axis=1)] = np.inf
    return cost


def refine_points(cams_from_world: np.ndarray | Sequence[Rigid3 | np.ndarray], observations: np.ndarray,
                  points0: np.ndarray, cameras: Any = None, loss: RobustLoss | None = None,
                  max_iterations: int = 20, tolerance: float = 1e-10) -> np.ndarray:
    """Refine points by minimising their reprojection error, all points at once (batched LM).

    Each point is an independent 3-dof problem ½ Σ_v ρ(‖π_v(X) − x_v‖²); every iteration builds the
    (N, 3, 3) Gauss-Newton normal equations of all points, damps them per point (Marquardt) and
    solves them batched; a step is kept only for the points whose cost decreases (Hartley &
    Zisserman §12.4 and appendix A6).

    Args:
        cams_from_world: (V, 3, 4) or a sequence of V :class:`Rigid3` / (3, 4) poses.
        observations: (N, V, 2) observations, NaN where unseen: pixels (COLMAP convention) when
            ``cameras`` is given, normalised image coordinates otherwise.
        points0: (N, 3) initial world points.
        cameras: None, one :class:`photogram.camera.Camera` shared by all views, or a sequence of V.
        loss: robust loss on each observation's squared error (trivial by default), scale in the
            units of ``observations``.
        max_iterations: LM iterations.
        tolerance: stop a point when its relative cost decrease or its step relative to its
            distance from the origin falls below this.
    Returns:
        (N, 3) refined points. Points seen in fewer than two views, with non-finite initial values
        or behind a camera that sees them are returned unchanged (NaN stays NaN).
    Raises:
        ValueError: on malformed shapes, mismatched point counts, or a camera count other than V.
    """
    P = _as_pose_stack(cams_from_world)
    obs = _check_observations(observations, P.shape[0], "observations")
    X = check_points3d(points0, "points0").copy()
    if X.shape[0] != obs.shape[0]:
        raise ValueError(f"points0 has {X.shape[0]} points but observations has {obs.shape[0]}")
    loss = loss or RobustLoss()
    cams = _cameras_per_view(cameras, P.shape[0])
    seen_all = np.all(np.isfinite(obs), axis=2)
    active = np.flatnonzero((seen_all.sum(axis=1) >= 2) & np.all(np.isfinite(X), axis=1))
    if active.size == 0:
        return X
    pred, jac = _project_views(P, cams, X[active], seen_all[active], True)
    cost = _point_costs(pred - obs[active], seen_all[active], loss)
    keep = np.isfinite(cost)
    active, pred, jac, cost = active[keep], pred[keep], jac[keep], cost[keep]
    damping = np.full(active.size, 1e-4)
    for _ in range(max_iterations):
        if active.size == 0:
            break
        seen = seen_all[active]
        obs_a = obs[active]
        res = np.where(seen[:, :, None], pred - obs_a, 0.0)
        J = np.where(seen[:, :, None, None], jac, 0.0)
        n, v_count = seen.shape
        r_flat, J_flat = robustify(res.reshape(-1, 2), J.reshape(-1, 2, 3), loss)
        r_w = r_flat.reshape(n, v_count * 2)
        J_w = J_flat.reshape(n, v_count * 2, 3)
        H = np.einsum("nki,nkj->nij", J_w, J_w)
        g = np.einsum("nki,nk->ni", J_w, r_w)
        diag = np.clip(np.einsum("nii->ni", H), 1e-12, None)
        H_damped = H + (damping[:, None] * diag)[:, :, None] * np.eye(3)[None]
        try:
            step = -np.linalg.solve(H_damped, g[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            step = -np.einsum("nij,nj->ni", np.linalg.pinv(H_damped), g)
        X_new = X[active] + step
        pred_new, jac_new = _project_views(P, cams, X_new, seen, True)
        cost_new = _point_costs(pred_new - obs_a, seen, loss)
        better = cost_new < cost
        decrease = np.where(better, cost - cost_new, 0.0)
        X[active[better]] = X_new[better]
        pred[better] = pred_new[better]
        jac[better] = jac_new[better]
        damping = np.where(better, np.maximum(damping / 10.0, 1e-12), damping * 10.0)
        step_norm = np.linalg.norm(step, axis=1)
        x_norm = np.linalg.norm(X[active], axis=1) + 1e-300
        done = ((better & ((decrease <= tolerance * cost) | (step_norm <= tolerance * x_norm)))
                | (damping > 1e12) | (cost_new == 0))
        cost = np.where(better, cost_new, cost)
        remaining = ~done
        active, pred, jac, cost, damping = (active[remaining], pred[remaining], jac[remaining],
                                            cost[remaining], damping[remaining])
    return X


# ----------------------------------------------------------------------------------------------
# Camera-aware convenience
# ----------------------------------------------------------------------------------------------


def triangulate_points(cameras: Any, cams_from_world: np.ndarray | Sequence[Rigid3 | np.ndarray],
                       pixels: np.ndarray, refine: bool = True, loss: RobustLoss | None = None) -> np.ndarray:
    """Triangulate points from pixel observations: unproject, DLT, then refine in pixels.

    Args:
        cameras: one :class:`photogram.camera.Camera` shared by all views, or a sequence of V.
        cams_from_world: (V, 3, 4) or a sequence of V :class:`Rigid3` / (3, 4) poses.
        pixels: (N, V, 2) pixel observations (COLMAP convention, top-left pixel centre (0.5, 0.5));
            NaN where unseen.
        refine: run :func:`refine_points` on the reprojection error in pixels after the DLT.
        loss: robust loss of the refinement (trivial by default), scale in pixels.
    Returns:
        (N, 3) world points; NaN as in :func:`triangulate_dlt`.
    Raises:
        ValueError: on malformed shapes, ``cameras`` None, or a camera count other than V.
    """
    P = _as_pose_stack(cams_from_world)
    obs = _check_observations(pixels, P.shape[0], "pixels")
    cams = _cameras_per_view(cameras, P.shape[0])
    if cams is None:
        raise ValueError("triangulate_points needs cameras (pixels are unprojected through them); "
                         "for normalised coordinates use triangulate_dlt")
    rays = np.full(obs.shape, np.nan)
    seen = np.all(np.isfinite(obs), axis=2)
    for v, cam in enumerate(cams):
        rows = np.flatnonzero(seen[:, v])
        if rows.size:
            rays[rows, v] = cam.cam_from_img(obs[rows, v])
    X = triangulate_dlt(P, rays)
    if refine:
        X = refine_points(P, obs, X, cameras=cams, loss=loss)
    return X
