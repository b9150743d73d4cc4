"""Projective bundle adjustment: 3x4 camera matrices and homogeneous points, gauge fixed.

Minimises ½ Σ ρ(‖s_i (π(P_i X_j) − x_ij)‖²) over V projective cameras P_i (3x4) and N homogeneous
points X_j (4-vectors), with π(y) = (y₁/y₃, y₂/y₃) and s_i the pixels per image unit of image i
(H&Z §18.1: the maximum-likelihood projective reconstruction).

Parameterisation (H&Z §A6.9, over-parameterisation on spheres): each P is a unit vector of R¹² and
each X a unit vector of R⁴; a step moves them in the tangent space of their sphere and renormalises
(11 and 3 parameters). The 15-dof projective gauge (P H, H⁻¹ X) is fixed by holding one camera (P_r,
11 dof) and removing from a second camera (P_g) the 4 directions P_g G of the transformations
H = I + G that keep P_r unchanged up to scale (H&Z §18.1 / Triggs et al., "Bundle adjustment — a
modern synthesis", 2000, §9), so the normal equations are regular.

The solver is the BA engine's: the same Levenberg–Marquardt loop (the shared trust-region driver,
:func:`photogram.optim.trust_region.minimize`) and options as :func:`photogram.ba.solver.bundle_adjust`
(:class:`~photogram.ba.solver.BundleOptions`), the same Schur complement on the points
(:mod:`photogram.ba.schur`, 3x3 point blocks) with the dense reduced camera system.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from photogram._threads import blas_threads
from photogram.ba.schur import back_substitute, model_cost_decrease, point_observation_lists, reduced_camera_system
from photogram.ba.solver import BundleOptions, BundleSummary, SchurStep, SchurSystem, dense_schur_solve
from photogram.geometry.projective import householder_basis, normalize_cameras, normalize_points
from photogram.optim.trust_region import minimize

logger = logging.getLogger(__name__)

_AT_INFINITY = 1e-12
_CAMERA_DOF = 11


@dataclass
class ProjectiveBundleProblem:
    """State and structure of a projective bundle adjustment (updated in place by the solver).

    Attributes:
        cameras: (V, 3, 4) camera matrices (any scale; normalised on entry).
        points: (N, 4) homogeneous points.
        image_index: (M,) camera of each observation; point_index: (M,) point of each observation.
        observations: (M, 2) image coordinates (normalised coordinates recommended).
        error_scale: (V,) pixels per image unit of each camera (residuals and the loss are in pixels).
        fixed_cameras: (V,) bool, cameras held fixed (besides the gauge).
        gauge: (r, g): camera r held fixed and camera g with the 4 gauge directions removed; None
            when ``fixed_cameras`` already fixes the gauge (two or more fixed cameras).
    """

    cameras: np.ndarray
    points: np.ndarray
    image_index: np.ndarray
    point_index: np.ndarray
    observations: np.ndarray
    error_scale: np.ndarray
    fixed_cameras: np.ndarray = field(default=None)  # type: ignore[assignment]
    gauge: tuple[int, int] | None = (0, 1)

    def __post_init__(self) -> None:
        self.cameras = normalize_cameras(np.array(self.cameras, dtype=np.float64).reshape(-1, 3, 4))
        self.points = normalize_points(np.array(self.points, dtype=np.float64).reshape(-1, 4))
        self.image_index = np.asarray(self.image_index, dtype=np.int64).reshape(-1)
        self.point_index = np.asarray(self.point_index, dtype=np.int64).reshape(-1)
        self.observations = np.asarray(self.observations, dtype=np.float64).reshape(-1, 2)
        V, N, M = len(self.cameras), len(self.points), len(self.observations)
        self.error_scale = np.broadcast_to(np.asarray(self.error_scale, dtype=np.float64), (V,)).copy()
        if len(self.image_index) != M or len(self.point_index) != M:
            raise ValueError(f"ProjectiveBundleProblem: {M} observations but {len(self.image_index)} image and "
                             f"{len(self.point_index)} point indices")
        for name, idx, bound in (("image_index", self.image_index, V), ("point_index", self.point_index, N)):
            if idx.size and (idx.min() < 0 or idx.max() >= bound):
                raise ValueError(f"ProjectiveBundleProblem: {name} outside [0, {bound})")
        if not np.all(np.isfinite(self.points)):
            raise ValueError("ProjectiveBundleProblem: points must be finite (NaN rows are not allowed)")
        if self.fixed_cameras is None:
            self.fixed_cameras = np.zeros(V, dtype=bool)
        self.fixed_cameras = np.asarray(self.fixed_cameras, dtype=bool).reshape(V)
        if self.gauge is not None:
            r, g = self.gauge
            if not (0 <= r < V and 0 <= g < V and r != g):
                raise ValueError(f"ProjectiveBundleProblem: gauge cameras {self.gauge} invalid for {V} cameras")

    @property
    def num_cameras(self) -> int:
        return len(self.cameras)

    def reprojection_errors(self) -> np.ndarray:
        """(M,) reprojection error of each observation in pixels (inf for a point at infinity)."""
        r, valid = _residuals(self.cameras, self.points, self.image_index, self.point_index, self.observations,
                              self.error_scale)
        return np.where(valid, np.linalg.norm(r, axis=1), np.inf)


def gauge_basis(P_ref: np.ndarray, P_gauge: np.ndarray) -> np.ndarray:
    """(12, 7) orthonormal basis of the updates of ``P_gauge`` that are not a projective gauge motion.

    The transformations H = I + G that keep P_ref fixed up to scale (P_ref G = λ P_ref, a 5-dim space
    including G = I) move P_gauge along P_gauge G; the basis spans the orthogonal complement of those
    5 directions (which include P_gauge itself, the scale) in R¹².
    """
    p_ref = np.asarray(P_ref, dtype=np.float64).reshape(3, 4)
    system = np.hstack([np.kron(p_ref, np.eye(4)), -p_ref.reshape(12, 1)])  # (12, 17) in (vec G, λ)
    _, S, Vt = np.linalg.svd(system)
    rank = int(np.count_nonzero(S > 1e-10 * S[0]))
    stabiliser = Vt[rank:, :16].reshape(-1, 4, 4)  # the G of each null vector
    directions = np.einsum("ij,kjl->kil", np.asarray(P_gauge, dtype=np.float64), stabiliser).reshape(-1, 12)
    _, S2, Vt2 = np.linalg.svd(directions)
    rank2 = int(np.count_nonzero(S2 > 1e-10 * S2[0]))
    return Vt2[rank2:].T


def _residuals(P, X, image_index, point_index, observations, error_scale):
    y = np.einsum("mij,mj->mi", P[image_index], X[point_index])
    w = y[:, 2]
    valid = np.abs(w) > _AT_INFINITY * np.linalg.norm(y, axis=1)
    inv = np.where(valid, 1.0 / np.where(valid, w, 1.0), 0.0)
    r = error_scale[image_index, None] * (y[:, :2] * inv[:, None] - observations)
    r[~valid] = 0.0
    return r, valid


@dataclass
class _Layout:
    camera_basis: np.ndarray  # (V, 12, 11), zero columns where unused
    camera_table: np.ndarray  # (V, 11) global index of each camera parameter, -1 when unused
    num_camera_params: int
    obs_of_camera: list[np.ndarray]


def _layout(problem: ProjectiveBundleProblem, P: np.ndarray) -> _Layout:
    V = problem.num_cameras
    basis = np.zeros((V, 12, _CAMERA_DOF))
    table = np.full((V, _CAMERA_DOF), -1, dtype=np.int64)
    fixed = problem.fixed_cameras.copy()
    gauge_cam = -1
    if problem.gauge is not None:
        fixed[problem.gauge[0]] = True
        gauge_cam = problem.gauge[1]
    count = 0
    for v in range(V):
        if fixed[v]:
            continue
        B = gauge_basis(P[problem.gauge[0]], P[v]) if v == gauge_cam else householder_basis(P[v].reshape(12))
        k = B.shape[1]
        basis[v, :, :k] = B
        table[v, :k] = np.arange(count, count + k)
        count += k
    order = np.argsort(problem.image_index, kind="stable")
    bounds = np.searchsorted(problem.image_index[order], np.arange(V + 1))
    obs_of_camera = [order[bounds[v]:bounds[v + 1]] for v in range(V)]
    return _Layout(basis, table, count, obs_of_camera)


@njit(cache=True)
def _jacobian_kernel(P: np.ndarray, X: np.ndarray, image_index: np.ndarray, point_index: np.ndarray,
                     observations: np.ndarray, error_scale: np.ndarray, camera_basis: np.ndarray,
                     camera_free: np.ndarray, point_basis: np.ndarray, r: np.ndarray, valid: np.ndarray,
                     J_cam: np.ndarray, J_pt: np.ndarray) -> None:
    """Per observation m: y = P X, r = s (π(y) − x), J_cam = (dr/dy ⊗ Xᵀ) B_cam, J_pt = dr/dy P B_X."""
    L = camera_basis.shape[2]
    dvec = np.empty((2, 12))
    for m in range(image_index.shape[0]):
        v, j = image_index[m], point_index[m]
        y0 = P[v, 0, 0] * X[j, 0] + P[v, 0, 1] * X[j, 1] + P[v, 0, 2] * X[j, 2] + P[v, 0, 3] * X[j, 3]
        y1 = P[v, 1, 0] * X[j, 0] + P[v, 1, 1] * X[j, 1] + P[v, 1, 2] * X[j, 2] + P[v, 1, 3] * X[j, 3]
        y2 = P[v, 2, 0] * X[j, 0] + P[v, 2, 1] * X[j, 1] + P[v, 2, 2] * X[j, 2] + P[v, 2, 3] * X[j, 3]
        if not abs(y2) > _AT_INFINITY * np.sqrt(y0 * y0 + y1 * y1 + y2 * y2):
            valid[m] = False
            r[m, 0] = r[m, 1] = 0.0
            J_cam[m] = 0.0
            J_pt[m] = 0.0
            continue
        valid[m] = True
        s = error_scale[v]
        inv = 1.0 / y2
        r[m, 0] = s * (y0 * inv - observations[m, 0])
        r[m, 1] = s * (y1 * inv - observations[m, 1])
        # dr/dy = s [[1/y2, 0, -y0/y2²], [0, 1/y2, -y1/y2²]]
        a00, a02 = s * inv, -s * y0 * inv * inv
        a11, a12 = s * inv, -s * y1 * inv * inv
        for c in range(4):
            dvec[0, c], dvec[0, 4 + c], dvec[0, 8 + c] = a00 * X[j, c], 0.0, a02 * X[j, c]
            dvec[1, c], dvec[1, 4 + c], dvec[1, 8 + c] = 0.0, a11 * X[j, c], a12 * X[j, c]
        if camera_free[v]:
            for l in range(L):
                acc0, acc1 = 0.0, 0.0
                for k in range(12):
                    b = camera_basis[v, k, l]
                    acc0 += dvec[0, k] * b
                    acc1 += dvec[1, k] * b
                J_cam[m, 0, l], J_cam[m, 1, l] = acc0, acc1
        else:
            J_cam[m] = 0.0
        for l in range(3):
            acc0, acc1 = 0.0, 0.0
            for c in range(4):
                q = point_basis[j, c, l]
                acc0 += (a00 * P[v, 0, c] + a02 * P[v, 2, c]) * q
                acc1 += (a11 * P[v, 1, c] + a12 * P[v, 2, c]) * q
            J_pt[m, 0, l], J_pt[m, 1, l] = acc0, acc1


def _linearize(problem: ProjectiveBundleProblem, layout: _Layout, P: np.ndarray, X: np.ndarray):
    """Residuals (M, 2), validity (M,), camera Jacobians (M, 2, 11), point Jacobians (M, 2, 3) and
    the point tangent bases (N, 4, 3)."""
    M = len(problem.observations)
    r, valid = np.empty((M, 2)), np.empty(M, dtype=np.bool_)
    J_cam, J_pt = np.empty((M, 2, _CAMERA_DOF)), np.empty((M, 2, 3))
    point_basis = np.ascontiguousarray(householder_basis(X))
    _jacobian_kernel(np.ascontiguousarray(P), np.ascontiguousarray(X), problem.image_index, problem.point_index,
                     problem.observations, problem.error_scale, layout.camera_basis, layout.camera_table[:, 0] >= 0,
                     point_basis, r, valid, J_cam, J_pt)
    return r, valid, J_cam, J_pt, point_basis


def _robust_cost(r: np.ndarray, valid: np.ndarray, loss) -> tuple[float, np.ndarray]:
    rho, d1, _ = loss.evaluate(np.einsum("mk,mk->m", r, r))
    return 0.5 * float(np.sum(np.where(valid, rho, 0.0))), np.where(valid, d1, 0.0)


@dataclass
class _Linearized:
    """The projective problem linearised at (P, X): the tangent bases there (camera layout, point
    bases), residuals, Jacobians, IRLS weights and the cost ½ Σ ρ."""

    layout: _Layout
    cam_index: np.ndarray  # (M, 11) global camera-parameter index of each observation, -1 when fixed
    r: np.ndarray
    valid: np.ndarray
    J_cam: np.ndarray
    J_pt: np.ndarray
    point_basis: np.ndarray
    weights: np.ndarray
    cost: float
    parameter_norm: float  # the parameters are unit vectors: ‖x‖² = V + N


class _ProjectiveBundle:
    """The projective bundle problem as the trust-region driver's problem
    (:class:`~photogram.optim.trust_region.TrustRegionProblem`, states (P (V, 3, 4), X (N, 4)))."""

    def __init__(self, problem: ProjectiveBundleProblem, options: BundleOptions) -> None:
        self.problem, self.options = problem, options
        self.point_ptr, self.point_obs = point_observation_lists(problem.point_index, len(problem.points))

    def linearize(self, state: tuple[np.ndarray, np.ndarray]) -> _Linearized:
        P, X = state
        layout = _layout(self.problem, P)
        r, valid, J_cam, J_pt, point_basis = _linearize(self.problem, layout, P, X)
        cost, weights = _robust_cost(r, valid, self.options.loss)
        return _Linearized(layout, layout.camera_table[self.problem.image_index], r, valid, J_cam, J_pt, point_basis,
                           weights, cost, np.sqrt(len(P) + len(X)))

    def damped_system(self, at: _Linearized, radius: float) -> SchurSystem:
        D, options = at.layout.num_camera_params, self.options
        S, rhs, Vinv, g_p, g_c = reduced_camera_system(
            at.r, at.weights, at.J_cam, at.cam_index, at.J_pt, self.problem.point_index, self.point_ptr,
            self.point_obs, D, len(self.problem.points), 1.0 / radius, options.min_diagonal, options.max_diagonal,
            np.zeros((D, D)), np.zeros(D), np.zeros((len(self.problem.points), 3, 3)),
            np.zeros((len(self.problem.points), 3)))
        return SchurSystem(Vinv, g_p, g_c, S=S, rhs=rhs)

    def solve(self, at: _Linearized, system: SchurSystem) -> SchurStep | None:
        delta_cam = dense_schur_solve(system.S, system.rhs)
        if delta_cam is None:
            return None
        delta_pt = back_substitute(delta_cam, at.weights, at.J_cam, at.cam_index, at.J_pt, self.point_ptr,
                                   self.point_obs, system.Vinv, system.g_p)
        predicted = model_cost_decrease(at.r, at.weights, at.J_cam, at.cam_index, at.J_pt, self.problem.point_index,
                                        delta_cam, delta_pt)
        return SchurStep(delta_cam, delta_pt, predicted, chart=(at.layout, at.point_basis))

    def apply(self, state: tuple[np.ndarray, np.ndarray], step: SchurStep) -> tuple[np.ndarray, np.ndarray]:
        layout, point_basis = step.chart
        return _apply_step(layout, *state, point_basis, step.delta_cam, step.delta_pt)

    def cost(self, candidate: tuple[np.ndarray, np.ndarray], at: _Linearized) -> float:
        problem = self.problem
        r_new, valid_new = _residuals(*candidate, problem.image_index, problem.point_index, problem.observations,
                                      problem.error_scale)
        return _robust_cost(r_new, valid_new & at.valid, self.options.loss)[0]


def projective_bundle_adjust(problem: ProjectiveBundleProblem, options: BundleOptions | None = None) -> BundleSummary:
    """Solve the projective bundle problem in place (its cameras and points are updated).

    Observations of a point at infinity for their camera (π undefined) are excluded and counted in the
    summary. ``options.linear_solver`` is ignored: the reduced camera system (11 parameters per
    camera) is factored densely.

    Args:
        problem: the :class:`ProjectiveBundleProblem`.
        options: LM options (loss scale in pixels, iterations, tolerances), as for metric BA.
    Returns:
        The :class:`~photogram.ba.solver.BundleSummary` (costs ½ Σ ρ in pixels²).
    """
    options = options or BundleOptions()
    start_time = time.perf_counter()
    bundle = _ProjectiveBundle(problem, options)
    state = (problem.cameras.copy(), problem.points.copy())
    tic = time.perf_counter()
    first = bundle.linearize(state)
    t_first = time.perf_counter() - tic
    with blas_threads(1 if first.layout.num_camera_params < 3000 else None):
        result = minimize(bundle, state, options, linearization=first, start_time=start_time, logger=logger,
                          label="projective BA ")
    problem.cameras[:], problem.points[:] = result.state
    return BundleSummary.from_result(result, start_time, t_first, len(problem.observations),
                                     int((~result.linearization.valid).sum()))


def _apply_step(layout: _Layout, P: np.ndarray, X: np.ndarray, point_basis: np.ndarray, delta_cam: np.ndarray,
                delta_pt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P ← (P + B δ)/‖·‖ per camera, X ← (X + B δ)/‖·‖ per point."""
    table = layout.camera_table
    padded = np.where(table >= 0, delta_cam[np.maximum(table, 0)] if len(delta_cam) else 0.0, 0.0)
    P_new = P + np.einsum("vkl,vl->vk", layout.camera_basis, padded).reshape(P.shape)
    X_new = X + np.einsum("nij,nj->ni", point_basis, delta_pt)
    return normalize_cameras(P_new), normalize_points(X_new)


__all__ = ["ProjectiveBundleProblem", "gauge_basis", "projective_bundle_adjust"]
