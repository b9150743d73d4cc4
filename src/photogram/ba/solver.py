"""Levenberg–Marquardt bundle adjustment with the Schur complement on the points (dense reduced system).

The trust-region strategy, damping and termination tests follow Ceres Solver's defaults
(``ceres::Solver::Options``; Agarwal, Mierle et al.): LM with μ₀ = 1e4, the diagonal of JᵀJ clamped to
[1e-6, 1e32] and divided by μ as damping, a step accepted when its relative decrease ρ > 1e-3, μ
updated by Nielsen's rule; stop when |Δcost|/cost < function_tolerance, ‖g‖∞ < gradient_tolerance,
‖δ‖ < parameter_tolerance (‖x‖ + parameter_tolerance), or after max_iterations. The loop is the shared
trust-region driver (:func:`photogram.optim.trust_region.minimize`); this module supplies the metric
problem's linearisation, damped reduced camera system, step (dense Cholesky or preconditioned CG, then
back-substitution of the points) and update. :mod:`photogram.ba.projective` drives its projective
problem through the same loop with :class:`SchurSystem`, :class:`SchurStep` and
:func:`dense_schur_solve`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse

from photogram._threads import blas_threads
from photogram.ba.priors import IntrinsicPriors, PointPriors, pose_prior_terms, position_prior_terms
from photogram.ba.problem import BundleProblem
from photogram.ba.residuals import Linearization, ParameterLayout, build_layout, linearize, sorted_by_camera
from photogram.ba.schur import (
    back_substitute,
    model_cost_decrease,
    point_blocks,
    point_observation_lists,
    reduced_camera_system,
    schur_block_jacobi,
    schur_matvec,
    schur_rhs,
)
from photogram.ba.sparse_schur import SchurPattern, schur_pattern, sparse_reduced_camera_system, sparse_schur_solve
from photogram.geometry.rotation import so3_exp
from photogram.optim.trust_region import IterationLog, TrustRegionOptions, TrustRegionResult, minimize
from photogram.robust.losses import RobustLoss

logger = logging.getLogger(__name__)

LINEAR_SOLVERS = ("auto", "dense_schur", "sparse_schur", "iterative_schur")


@dataclass(frozen=True)
class BundleOptions(TrustRegionOptions):
    """Solver options (defaults as Ceres's): the trust-region strategy and termination of
    :class:`~photogram.optim.trust_region.TrustRegionOptions` (max_iterations, function_tolerance,
    gradient_tolerance, parameter_tolerance, initial/max/min_trust_region_radius,
    min_relative_decrease, verbose), and:

    Attributes:
        loss: robust loss on each observation's squared pixel residual (scale in pixels; in σ units for
            observations with a pixel σ, ``BundleProblem.observation_sigma``).
        prior_loss: robust loss on each prior's squared Mahalanobis distance (scale in sigmas).
        min_diagonal, max_diagonal: the clamp of the diagonal of JᵀJ that damps the normal equations.
        linear_solver: "dense_schur" (Cholesky of the dense reduced camera system), "sparse_schur" (the
            reduced camera system in its block-sparse pattern, SuperLU: :mod:`photogram.ba.sparse_schur`),
            "iterative_schur" (conjugate gradients on the implicit reduced system with the Schur–Jacobi
            preconditioner, never forming it), or "auto": dense below SINGLE_THREAD_BLAS_BELOW camera-side
            parameters, sparse below ITERATIVE_SCHUR_FROM, iterative beyond.
        max_linear_iterations, eta: conjugate-gradient limits (stop at ‖residual‖ ≤ eta ‖rhs‖, as
            Ceres's forcing sequence).
        verbose (of the trust region): log one line per evaluated step (logger ``photogram.ba.solver``,
            INFO; ``photogram.ba.projective`` for projective BA).
    """

    loss: RobustLoss = field(default_factory=RobustLoss)
    prior_loss: RobustLoss = field(default_factory=RobustLoss)
    min_diagonal: float = 1e-6
    max_diagonal: float = 1e32
    linear_solver: str = "auto"
    max_linear_iterations: int = 500
    eta: float = 0.1


@dataclass
class BundleSummary:
    """What the solve did: costs (½ Σ ρ(‖r‖²), pixels²), iterations, why it stopped, time per phase."""

    initial_cost: float
    final_cost: float
    num_iterations: int
    num_successful_steps: int
    termination: str
    seconds_total: float
    seconds_linearize: float
    seconds_schur: float
    seconds_solve: float
    seconds_evaluate: float
    num_observations: int
    num_invalid_observations: int
    iterations: list[IterationLog]

    def __str__(self) -> str:
        return (f"bundle adjustment: cost {self.initial_cost:.6g} -> {self.final_cost:.6g} in "
                f"{self.num_iterations} iterations ({self.num_successful_steps} successful), {self.termination}, "
                f"{self.seconds_total:.2f} s (linearize {self.seconds_linearize:.2f}, schur {self.seconds_schur:.2f}, "
                f"solve {self.seconds_solve:.2f}, evaluate {self.seconds_evaluate:.2f}); "
                f"{self.num_invalid_observations} of {self.num_observations} observations invalid")

    @classmethod
    def from_result(cls, result: TrustRegionResult, start_time: float, seconds_first_linearize: float,
                    num_observations: int, num_invalid_observations: int) -> BundleSummary:
        """The summary of a :func:`~photogram.optim.trust_region.minimize` run begun at ``start_time``
        (``time.perf_counter()``), whose first linearisation the caller made (and timed)."""
        return cls(result.initial_cost, result.final_cost, result.num_iterations, result.num_successful_steps,
                   result.termination, time.perf_counter() - start_time,
                   seconds_first_linearize + result.seconds_linearize, result.seconds_system, result.seconds_solve,
                   result.seconds_evaluate, num_observations, num_invalid_observations, result.iterations)


@dataclass
class SchurSystem:
    """The damped normal equations after eliminating the points (the driver's damped system).

    Attributes:
        Vinv: (N', 3, 3) inverses of the damped point blocks; g_p: (N', 3) point gradients;
            g_c: (D,) camera-side gradient.
        S, rhs: (D, D) reduced camera system and its right-hand side (dense solvers), or None.
        damping: (D,) camera-side damping and U0: (D, D) sparse prior terms (iterative solver), or None.
    """

    Vinv: np.ndarray
    g_p: np.ndarray
    g_c: np.ndarray
    S: np.ndarray | None = None
    rhs: np.ndarray | None = None
    damping: np.ndarray | None = None
    U0: scipy.sparse.csr_matrix | None = None

    @property
    def gradient_max_norm(self) -> float:
        """‖g‖∞ over the camera-side and point parameters."""
        return max(float(np.max(np.abs(self.g_c), initial=0.0)), float(np.max(np.abs(self.g_p), initial=0.0)))


@dataclass
class SchurStep:
    """A step of the Schur-complement solvers (the driver's step).

    Attributes:
        delta_cam: (D,) camera-side update; delta_pt: (N', 3) update of the free points.
        predicted_decrease: the decrease of the cost's local (Gauss–Newton, robustified) model.
        chart: what the update is expressed in when that depends on the state (projective BA: the
            tangent bases of the cameras and points); None otherwise.
    """

    delta_cam: np.ndarray
    delta_pt: np.ndarray
    predicted_decrease: float
    chart: object = None

    @property
    def norm(self) -> float:
        """‖δ‖ over all parameters."""
        return float(np.sqrt(self.delta_cam @ self.delta_cam + np.sum(self.delta_pt * self.delta_pt)))


def dense_schur_solve(S: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """(D,) δc with S δc = −rhs by Cholesky; None when S is not positive definite or δc is not finite."""
    if len(rhs) == 0:
        return np.zeros(0)
    try:
        factor = scipy.linalg.cho_factor(S, lower=True, check_finite=False)
        delta_cam = scipy.linalg.cho_solve(factor, -rhs, check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return delta_cam if np.all(np.isfinite(delta_cam)) else None


@dataclass
class _State:
    rotations: np.ndarray
    translations: np.ndarray
    points: np.ndarray
    intrinsics: list[np.ndarray]


class _Priors:
    """Camera-only prior terms (position priors, pose priors): residuals, Jacobians, weights, cost.

    Each kind gives residuals (Q, k) and Jacobians (Q, k, 6) w.r.t. its image's pose update; the
    robust loss acts on each prior's squared Mahalanobis distance.
    """

    def __init__(self, problem: BundleProblem, layout: ParameterLayout, loss: RobustLoss) -> None:
        self.problem, self.loss = problem, loss
        self.kinds = []
        if len(problem.prior_image):
            self.kinds.append((layout.pose_index[problem.prior_image], lambda R, t, jac: position_prior_terms(
                R, t, problem.prior_image, problem.prior_center, problem.prior_sqrt_information, jac)))
        if len(problem.pose_prior_image):
            self.kinds.append((layout.pose_index[problem.pose_prior_image], lambda R, t, jac: pose_prior_terms(
                R, t, problem.pose_prior_image, problem.pose_prior_rotation, problem.pose_prior_center,
                problem.pose_prior_sqrt_information, jac)))

    def evaluate(self, rotations: np.ndarray, translations: np.ndarray, jacobians: bool = True):
        """[(index (Q, 6), r, J, w)] per kind, and the total prior cost."""
        terms, cost = [], 0.0
        for index, fn in self.kinds:
            r, J = fn(rotations, translations, jacobians)
            rho, d1, _ = self.loss.evaluate(np.einsum("qk,qk->q", r, r))
            terms.append((index, r, J, d1))
            cost += 0.5 * float(rho.sum())
        return terms, cost

    @staticmethod
    def normal_equations(terms, D: int) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
        """(U0 (D, D) sparse, g0 (D,)): the priors' JᵀWJ and JᵀWr on the camera-side parameters."""
        rows, cols, vals = [], [], []
        g0 = np.zeros(D)
        for index, r, J, w in terms:  # batched over the Q priors of each kind; fixed coordinates (−1) dropped
            keep = index >= 0
            Jk = np.where(keep[:, None, :], J, 0.0)
            H = w[:, None, None] * np.einsum("qki,qkj->qij", Jk, Jk)
            g = w[:, None] * np.einsum("qki,qk->qi", Jk, r)
            both = keep[:, :, None] & keep[:, None, :]
            rows.append(np.broadcast_to(index[:, :, None], both.shape)[both])
            cols.append(np.broadcast_to(index[:, None, :], both.shape)[both])
            vals.append(H[both])
            np.add.at(g0, index[keep], g[keep])
        if not rows or not sum(len(v) for v in vals):
            return scipy.sparse.csr_matrix((D, D)), g0
        U0 = scipy.sparse.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                                     shape=(D, D)).tocsr()
        return U0, g0

    @staticmethod
    def model_decrease(terms, delta_cam: np.ndarray) -> float:
        total = 0.0
        for index, r, J, w in terms:
            step = np.where(index >= 0, delta_cam[np.maximum(index, 0)], 0.0)  # (Q, 6)
            e = np.einsum("qkj,qj->qk", J, step)
            total -= float(np.sum(w * (np.einsum("qk,qk->q", r, e) + 0.5 * np.einsum("qk,qk->q", e, e))))
        return total


def _cost_and_weights(residuals: np.ndarray, valid: np.ndarray, loss: RobustLoss,
                      inverse_variance: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """½ Σ ρ(‖r‖²/σ²) and the IRLS weights ρ'(‖r‖²/σ²)/σ² of the (M, 2) pixel residuals (σ: each
    observation's pixel standard deviation, ``inverse_variance`` = 1/σ², default 1)."""
    sq = np.einsum("mk,mk->m", residuals, residuals)
    if inverse_variance is not None:
        sq = sq * inverse_variance
    rho, d1, _ = loss.evaluate(sq)
    rho = np.where(valid, rho, 0.0)
    weights = np.where(valid, d1, 0.0)
    if inverse_variance is not None:
        weights = weights * inverse_variance
    return 0.5 * float(rho.sum()), weights


def bundle_adjust(problem: BundleProblem, options: BundleOptions | None = None) -> BundleSummary:
    """Solve the bundle problem in place (its poses, points and cameras' params are updated).

    Observations whose point is behind the camera (or project to a non-finite pixel) at the start or
    during the solve are excluded from the cost and reported in the summary.

    Returns:
        The :class:`BundleSummary`.
    """
    options = options or BundleOptions()
    ordered, _ = sorted_by_camera(problem)
    layout = build_layout(ordered)
    # a reduced camera system of a few thousand rows factors fastest on one BLAS thread
    threads = 1 if layout.num_camera_params < SINGLE_THREAD_BLAS_BELOW else None
    with blas_threads(threads):
        summary = _bundle_adjust(ordered, layout, options)
    # the parameter arrays are shared with ``ordered``; the cameras were updated in place
    return summary


SINGLE_THREAD_BLAS_BELOW = 3000
# "auto": the dense reduced camera system below SINGLE_THREAD_BLAS_BELOW camera-side parameters, the
# sparse one (SuperLU) up to this many, conjugate gradients beyond (about 10 000 images)
ITERATIVE_SCHUR_FROM = 60000


@dataclass
class _Linearized:
    """The metric problem linearised at a state: residuals and Jacobians, IRLS weights, prior terms,
    the cost ½ Σ ρ (observations and priors) and the state's norm."""

    lin: Linearization
    weights: np.ndarray
    prior_terms: list
    cost: float
    parameter_norm: float
    point_prior_terms: tuple | None = None
    intrinsic_prior_residuals: np.ndarray | None = None


class _MetricBundle:
    """The metric bundle problem as the trust-region driver's problem
    (:class:`~photogram.optim.trust_region.TrustRegionProblem`, states :class:`_State`)."""

    def __init__(self, problem: BundleProblem, layout: ParameterLayout, options: BundleOptions) -> None:
        if options.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"unknown linear_solver {options.linear_solver!r}; use {', '.join(LINEAR_SOLVERS)}")
        self.problem, self.layout, self.options = problem, layout, options
        self.free_points = layout.point_index >= 0
        self.num_free_points = int(self.free_points.sum())
        self.obs_point = layout.point_index[problem.point_index]
        point_ptr, self.point_obs = point_observation_lists(
            np.where(self.obs_point >= 0, self.obs_point, self.num_free_points), self.num_free_points + 1)
        self.point_ptr = point_ptr[:self.num_free_points + 1]
        self.priors = _Priors(problem, layout, options.prior_loss)
        self.point_priors = PointPriors(problem, layout, options.prior_loss)
        self.intrinsic_priors = IntrinsicPriors(problem, layout)
        sigma = problem.observation_sigma
        self.inverse_variance = None if sigma is None else 1.0 / (sigma * sigma)
        self.solver = options.linear_solver
        if self.solver == "auto":
            D = layout.num_camera_params
            self.solver = ("dense_schur" if D < SINGLE_THREAD_BLAS_BELOW
                           else "sparse_schur" if D < ITERATIVE_SCHUR_FROM else "iterative_schur")
        self.iterative = self.solver == "iterative_schur"
        self.blocks = _camera_blocks(layout) if self.solver != "dense_schur" else None
        self.pattern: SchurPattern | None = None  # sparse_schur: found at the first system (priors included)

    def linearize(self, state: _State) -> _Linearized:
        lin = linearize(self.problem, self.layout, state.rotations, state.translations, state.points,
                        state.intrinsics)
        cost, weights = _cost_and_weights(lin.residuals, lin.valid, self.options.loss, self.inverse_variance)
        prior_terms, prior_cost = self.priors.evaluate(state.rotations, state.translations)
        point_terms, point_cost = self.point_priors.evaluate(state.points)
        intrinsic_residuals, intrinsic_cost = self.intrinsic_priors.evaluate(state.intrinsics)
        cost += prior_cost + point_cost + intrinsic_cost
        x_norm = float(np.sqrt(np.sum(state.translations**2) + np.sum(state.points[self.free_points] ** 2)
                               + sum(float(np.sum(p**2)) for p in state.intrinsics)))
        return _Linearized(lin, weights, prior_terms, cost, x_norm, point_terms, intrinsic_residuals)

    def damped_system(self, at: _Linearized, radius: float) -> SchurSystem:
        lin, layout, options = at.lin, self.layout, self.options
        U0, g0 = self.priors.normal_equations(at.prior_terms, layout.num_camera_params)
        U0, g0 = self.intrinsic_priors.add_to(at.intrinsic_prior_residuals, U0, g0)
        V0, g_p0 = self.point_priors.normal_equations(at.point_prior_terms, self.num_free_points)
        if self.iterative:
            Vinv, g_p, g_c, damping = point_blocks(
                lin.residuals, at.weights, lin.camera_jacobian, layout.obs_index, lin.point_jacobian, self.obs_point,
                layout.num_camera_params, self.num_free_points, 1.0 / radius, options.min_diagonal,
                options.max_diagonal, U0.diagonal(), g0, V0, g_p0)
            return SchurSystem(Vinv, g_p, g_c, damping=damping, U0=U0)
        if self.solver == "sparse_schur":
            if self.pattern is None:
                self.pattern = schur_pattern(layout.obs_index, self.obs_point, self.point_ptr, self.point_obs,
                                             self.blocks[0], U0)
            S, rhs, Vinv, g_p, g_c = sparse_reduced_camera_system(
                lin.residuals, at.weights, lin.camera_jacobian, layout.obs_index, lin.point_jacobian, self.obs_point,
                self.point_ptr, self.point_obs, layout.num_camera_params, self.num_free_points, 1.0 / radius,
                options.min_diagonal, options.max_diagonal, U0, g0, self.pattern, V0, g_p0)
            return SchurSystem(Vinv, g_p, g_c, S=S, rhs=rhs)
        S, rhs, Vinv, g_p, g_c = reduced_camera_system(
            lin.residuals, at.weights, lin.camera_jacobian, layout.obs_index, lin.point_jacobian, self.obs_point,
            self.point_ptr, self.point_obs, layout.num_camera_params, self.num_free_points, 1.0 / radius,
            options.min_diagonal, options.max_diagonal, U0.toarray(), g0, V0, g_p0)
        return SchurSystem(Vinv, g_p, g_c, S=S, rhs=rhs)

    def solve(self, at: _Linearized, system: SchurSystem) -> SchurStep | None:
        lin, layout = at.lin, self.layout
        if self.iterative:
            delta_cam = _iterative_schur_step(lin, at.weights, layout, self.obs_point, system.Vinv, system.g_p,
                                              system.g_c, system.damping, system.U0, self.blocks, self.options)
        elif self.solver == "sparse_schur":
            delta_cam = sparse_schur_solve(system.S, system.rhs)
        else:
            delta_cam = dense_schur_solve(system.S, system.rhs)
        if delta_cam is None:
            return None
        delta_pt = back_substitute(delta_cam, at.weights, lin.camera_jacobian, layout.obs_index, lin.point_jacobian,
                                   self.point_ptr, self.point_obs, system.Vinv, system.g_p)
        predicted = model_cost_decrease(lin.residuals, at.weights, lin.camera_jacobian, layout.obs_index,
                                        lin.point_jacobian, self.obs_point, delta_cam, delta_pt)
        predicted += self.priors.model_decrease(at.prior_terms, delta_cam)
        predicted += self.point_priors.model_decrease(at.point_prior_terms, delta_pt)
        predicted += self.intrinsic_priors.model_decrease(at.intrinsic_prior_residuals, delta_cam)
        return SchurStep(delta_cam, delta_pt, predicted)

    def apply(self, state: _State, step: SchurStep) -> _State:
        return _apply_step(state, self.layout, step.delta_cam, step.delta_pt, self.free_points)

    def cost(self, candidate: _State, at: _Linearized) -> float:
        trial = linearize(self.problem, self.layout, candidate.rotations, candidate.translations, candidate.points,
                          candidate.intrinsics, jacobians=False)
        # observations that became invalid count as outliers at the largest residual seen (no free lunch)
        new_cost, _ = _cost_and_weights(trial.residuals, trial.valid & at.lin.valid, self.options.loss,
                                        self.inverse_variance)
        return (new_cost + self.priors.evaluate(candidate.rotations, candidate.translations, jacobians=False)[1]
                + self.point_priors.evaluate(candidate.points)[1]
                + self.intrinsic_priors.evaluate(candidate.intrinsics)[1])


def _bundle_adjust(problem: BundleProblem, layout: ParameterLayout, options: BundleOptions) -> BundleSummary:
    start_time = time.perf_counter()
    bundle = _MetricBundle(problem, layout, options)
    state = _State(problem.rotations.copy(), problem.translations.copy(), problem.points.copy(),
                   [c.params.copy() for c in problem.cameras])
    tic = time.perf_counter()
    first = bundle.linearize(state)
    t_first = time.perf_counter() - tic
    invalid_at_start = int((~first.lin.valid).sum())
    if invalid_at_start:
        logger.warning("bundle adjustment: %d of %d observations are behind their camera or not finite; excluded",
                       invalid_at_start, problem.num_observations)
    result = minimize(bundle, state, options, linearization=first, start_time=start_time, logger=logger)
    state = result.state
    problem.rotations[:] = state.rotations
    problem.translations[:] = state.translations
    problem.points[:] = state.points
    for camera, params in zip(problem.cameras, state.intrinsics, strict=True):
        camera.params[:] = params
    return BundleSummary.from_result(result, start_time, t_first, problem.num_observations,
                                     int((~result.linearization.lin.valid).sum()))


def _camera_blocks(layout: ParameterLayout) -> tuple[np.ndarray, np.ndarray]:
    """(block_start (B + 1,), block_of (D,)): the camera-side blocks (each pose, each camera's
    intrinsics) of the preconditioner; the global numbering keeps each block contiguous."""
    sizes = [int(n) for n in (layout.pose_index >= 0).sum(axis=1) if n] + [len(i) for i in layout.intrinsic_index
                                                                          if len(i)]
    block_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    block_of = np.repeat(np.arange(len(sizes)), sizes).astype(np.int64)
    return block_start, block_of


def _iterative_schur_step(lin, weights, layout, obs_point, Vinv, g_p, g_c, damping, U0, blocks,
                          options: BundleOptions) -> np.ndarray | None:
    """Solve S δc = −rhs by preconditioned conjugate gradients on the implicit S (Ceres ITERATIVE_SCHUR)."""
    block_start, block_of = blocks
    J_cam, idx, J_pt = lin.camera_jacobian, layout.obs_index, lin.point_jacobian
    rhs = schur_rhs(g_c, g_p, weights, J_cam, idx, J_pt, obs_point, Vinv)
    bmax = int(np.max(np.diff(block_start), initial=1))
    U0_blocks = np.zeros((len(block_start) - 1, bmax, bmax))
    if U0.nnz:
        for b in range(len(block_start) - 1):
            s0, s1 = block_start[b], block_start[b + 1]
            U0_blocks[b, :s1 - s0, :s1 - s0] = U0[s0:s1, s0:s1].toarray()
    inv_rows = schur_block_jacobi(weights, J_cam, idx, J_pt, obs_point, Vinv, damping, U0_blocks, block_start,
                                  block_of)
    offsets = np.arange(bmax)[None, :] + block_start[block_of][:, None]
    sizes = np.diff(block_start)[block_of]
    gather = np.where(np.arange(bmax)[None, :] < sizes[:, None], offsets, 0)

    def precondition(r: np.ndarray) -> np.ndarray:
        return np.einsum("dj,dj->d", inv_rows, r[gather])

    def matvec(x: np.ndarray) -> np.ndarray:
        y = schur_matvec(x, weights, J_cam, idx, J_pt, obs_point, Vinv, damping)
        return y + U0 @ x if U0.nnz else y

    b = -rhs
    x = np.zeros_like(b)
    r = b.copy()
    z = precondition(r)
    p = z.copy()
    rz = r @ z
    b_norm = float(np.linalg.norm(b))
    if b_norm == 0.0:
        return x
    for _ in range(options.max_linear_iterations):
        q = matvec(p)
        pq = p @ q
        if not np.isfinite(pq) or pq <= 0.0:
            break
        alpha = rz / pq
        x += alpha * p
        r -= alpha * q
        if np.linalg.norm(r) <= options.eta * b_norm:
            break
        z = precondition(r)
        rz_new = r @ z
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x if np.all(np.isfinite(x)) else None


def _apply_step(state: _State, layout, delta_cam: np.ndarray, delta_pt: np.ndarray, free_points: np.ndarray) -> _State:
    """x ⊞ δ: R ← exp([δω]ₓ) R, t ← t + δt, X ← X + δX, params ← params + δ."""
    pose_delta = np.zeros(layout.pose_index.shape)
    has = layout.pose_index >= 0
    pose_delta[has] = delta_cam[layout.pose_index[has]]
    rotations = so3_exp(pose_delta[:, :3]) @ state.rotations
    translations = state.translations + pose_delta[:, 3:]
    points = state.points.copy()
    points[free_points] += delta_pt
    intrinsics = []
    for params, free, idx in zip(state.intrinsics, layout.free_intrinsics, layout.intrinsic_index, strict=True):
        new = params.copy()
        if len(free):
            new[free] += delta_cam[idx]
        intrinsics.append(new)
    return _State(rotations, translations, points, intrinsics)
