"""Global positioning of the global mapper: camera centres and points from bearings, rotations known.

GLOMAP (Pan, Baráth, Pollefeys & Schönberger, "Global Structure-from-Motion Revisited", ECCV 2024,
§3.3) estimates the camera centres C_i and the points X_p jointly, from random starts, once rotation
averaging has fixed the rotations. Each observation k of point p in image i gives the world-frame unit
bearing v_k = R_iᵀ normalize(K⁻¹ x_k), and the BATA residual (Zhuang, Cheong & Lee, "Baseline
desensitizing in translation averaging", CVPR 2018)

    r_k = v_k − s_k (X_p − C_i) ∈ R³,    s_k ≥ s_min,

with one free scale s_k per observation. Minimised over s_k, ‖r_k‖ = sin θ_k for the angle θ_k < 90°
between v_k and X_p − C_i (and 1 beyond): the residual is bounded and does not grow with the
baseline, which is what lets the problem converge from a random start. The cost is
½ Σ ρ(‖r_k‖²) with a robust loss ρ (GLOMAP: Huber at 0.1).

Choices of this implementation:

- Scales: s_k is a plain parameter, initialised at 1 (as GLOMAP) and kept ≥ ``min_scale`` by
  projection: every step is clipped so that s_k + δs_k ≥ s_min (Ceres's ``SetParameterLowerBound``
  projects onto the bounds the same way), and the step's predicted decrease is that of the clipped
  step. At the bound the s-gradient that points out of the box is left out of the gradient test.
- Initialisation: C and X uniform in the cube [−init_extent, init_extent]³ (GLOMAP: 100) from a seeded
  ``numpy.random.Generator``. With position priors, the centres that have a prior start at it and the
  other centres and the points start uniform in the cube of the priors' extent around their mean.
- Gauge: without priors, translation (3 dof) and scale (1 dof) are free; no camera is held fixed (as
  GLOMAP, "for easier convergence"); the Levenberg–Marquardt damping keeps the normal equations
  positive definite and the null directions have no gradient. With priors (two or more distinct
  ones), they fix the gauge and the result is in their frame, in metres.
- Priors: residuals L_i (C_i − c_i) with LᵀL = Σ_i⁻¹ (the prior's covariance), Cauchy loss at
  ``prior_loss_sigmas`` σ on the squared Mahalanobis distance (as the incremental mapper's GPS priors).
  The bearing residuals are angles (radians) of accuracy ``bearing_sigma``; the prior terms are
  weighed by ``bearing_sigma``² so both are in units of their σ: cost = ½ Σ ρ(‖r_k‖²)
  + ½ bearing_sigma² Σ ρ_prior(‖L_i (C_i − c_i)‖²).
- What takes part: points seen in ``min_views_per_point`` distinct images (GLOMAP's
  min_num_view_per_track, 3), images that see two distinct such points, both repeated until stable;
  then the largest connected component of the image–point graph (a disconnected part would have a
  gauge of its own). Everything else gets NaN (an image with a prior but no usable observation too).
- Solver: the project's trust-region driver (:func:`photogram.optim.trust_region.minimize`,
  Ceres's Levenberg–Marquardt strategy) with IRLS weights ρ′ (Ceres's corrector where ρ″ ≤ 0). The
  damped normal equations are reduced by Schur complements in numba: each observation's scale s_k
  enters residual k only, so it is eliminated first, leaving a 6x6 block [[Q, −Q], [−Q, Q]] on
  (C_i, X_p) with Q = w s² I − (w² s² / h) d dᵀ, d = X_p − C_i, h = w ‖d‖² + damping; then the 3x3
  point blocks are eliminated (Triggs et al., "Bundle adjustment — a modern synthesis", §6.1), leaving
  the reduced camera system of 3N unknowns, solved by dense Cholesky; X and s are back-substituted.
  The dense reduced system takes 72 N² bytes (800 images: 46 MB; 3000 images: 650 MB) and one
  Cholesky of (3N)³/3 flops per iteration; it suits up to a few thousand images.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse
from numba import njit
from scipy.sparse.csgraph import connected_components

from photogram._threads import blas_threads
from photogram.ba.schur import point_observation_lists
from photogram.ba.solver import SINGLE_THREAD_BLAS_BELOW, dense_schur_solve
from photogram.optim.trust_region import IterationLog, TrustRegionOptions, minimize
from photogram.robust.losses import RobustLoss

__all__ = ["PositioningOptions", "PositioningResult", "global_positions"]

logger = logging.getLogger(__name__)

_CONVERGED = ("function tolerance reached", "gradient tolerance reached", "parameter tolerance reached")


@dataclass(frozen=True)
class PositioningOptions(TrustRegionOptions):
    """Options of :func:`global_positions`: the trust-region strategy and termination of
    :class:`~photogram.optim.trust_region.TrustRegionOptions` (GLOMAP's: 100 iterations, function
    tolerance 1e-5; the other tolerances and radii as Ceres's), and:

    Attributes:
        loss, loss_scale: robust loss on each observation's squared residual norm ‖r_k‖² (a name of
            :data:`photogram.robust.losses.LOSS_NAMES`; scale in units of the unit bearing, ≈ radians;
            GLOMAP: Huber at 0.1).
        seed: seed of the random initialisation.
        min_scale: lower bound of the per-observation scales s_k (GLOMAP: 1e-5).
        init_extent: half-width of the cube [−e, e]³ the centres and points start in (GLOMAP: 100);
            unitless (the bearings carry no scale). With priors the cube is the priors' extent instead.
        min_views_per_point: points seen in fewer distinct images are left out (NaN).
        prior_loss, prior_loss_sigmas: robust loss on each prior's squared Mahalanobis distance, its
            scale in σ (Cauchy at 3 σ, as the incremental mapper's GPS priors).
        bearing_sigma: angular accuracy (radians) of a bearing after rotation averaging, the unit the
            prior terms are weighed against (their cost is multiplied by bearing_sigma²).
        min_diagonal, max_diagonal: clamp of the diagonal of JᵀJ that damps the normal equations.
    """

    max_iterations: int = 100
    function_tolerance: float = 1e-5
    loss: str = "huber"
    loss_scale: float = 0.1
    seed: int = 0
    min_scale: float = 1e-5
    init_extent: float = 100.0
    min_views_per_point: int = 3
    prior_loss: str = "cauchy"
    prior_loss_sigmas: float = 3.0
    bearing_sigma: float = 0.01
    min_diagonal: float = 1e-6
    max_diagonal: float = 1e32

    def __post_init__(self) -> None:
        RobustLoss(self.loss, self.loss_scale)
        RobustLoss(self.prior_loss, self.prior_loss_sigmas)
        for name in ("min_scale", "init_extent", "bearing_sigma", "min_diagonal", "max_diagonal"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"PositioningOptions.{name} must be positive and finite, got {value}")
        if self.max_iterations < 0:
            raise ValueError(f"PositioningOptions.max_iterations must be >= 0, got {self.max_iterations}")
        if self.min_views_per_point < 2:
            raise ValueError(f"PositioningOptions.min_views_per_point must be >= 2, got {self.min_views_per_point}")


@dataclass
class PositioningResult:
    """What :func:`global_positions` found.

    Attributes:
        centres: (N, 3) camera centres in the world frame (the priors' frame, metres, with priors;
            an arbitrary similarity frame without); NaN for images left out.
        points: (P, 3) points, same frame; NaN for points left out.
        scales: (M,) per-observation scales s_k (1 / depth in the solution's units); NaN where left out.
        iterations: trust-region iterations (accepted or not).
        initial_cost, final_cost: ½ Σ ρ(‖r‖²) (+ the weighed prior terms) at the random start and at
            the end.
        converged: a tolerance test stopped the solve (not the iteration limit or the radius).
        termination: why the solve stopped (the driver's words).
        num_successful_steps, seconds: accepted steps; wall-clock seconds of the whole call.
        num_priors: the position priors that took part.
        image_used (N,), point_used (P,), observation_used (M,): what took part.
        obs_image, obs_point (M,), bearings (M, 3): the observations (unit world-frame bearings), kept
            for :meth:`inlier_observations`.
        iteration_log: one :class:`~photogram.optim.trust_region.IterationLog` per iteration.
    """

    centres: np.ndarray
    points: np.ndarray
    scales: np.ndarray
    iterations: int
    initial_cost: float
    final_cost: float
    converged: bool
    termination: str = ""
    num_successful_steps: int = 0
    seconds: float = 0.0
    num_priors: int = 0
    image_used: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    point_used: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    observation_used: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    obs_image: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64), repr=False)
    obs_point: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64), repr=False)
    bearings: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)), repr=False)
    iteration_log: list[IterationLog] = field(default_factory=list, repr=False)

    def observation_angles_deg(self) -> np.ndarray:
        """(M,) angle (degrees) between each bearing v_k and X_p − C_i; NaN where left out."""
        if not len(self.obs_image):
            return np.zeros(0)
        d = self.points[self.obs_point] - self.centres[self.obs_image]
        norm = np.linalg.norm(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = np.einsum("mk,mk->m", d, self.bearings) / norm
        return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))

    def inlier_observations(self, max_angle_deg: float) -> np.ndarray:
        """(M,) bool: the observations whose bearing is within ``max_angle_deg`` degrees of X_p − C_i
        (False for those left out)."""
        with np.errstate(invalid="ignore"):
            return self.observation_angles_deg() < float(max_angle_deg)

    def lines(self) -> list[str]:
        """The convergence report: what took part, the costs, why it stopped, one line per iteration."""
        out = [f"global positioning: {int(self.image_used.sum())}/{len(self.centres)} images, "
               f"{int(self.point_used.sum())}/{len(self.points)} points, "
               f"{int(self.observation_used.sum())}/{len(self.scales)} observations"
               + (f", {self.num_priors} position priors" if self.num_priors else ""),
               f"cost {self.initial_cost:.6g} -> {self.final_cost:.6g} in {self.iterations} iterations "
               f"({self.num_successful_steps} successful): {self.termination}"
               f"{'' if self.converged else ' (not converged)'}; {self.seconds:.2f} s"]
        out += [f"  iter {it.iteration:3d} cost {it.cost:.6e} change {it.cost_change:+.3e} |g| "
                f"{it.gradient_max_norm:.3e} |step| {it.step_norm:.3e} radius {it.trust_region_radius:.3e} "
                f"{'accepted' if it.accepted else 'rejected'}" for it in self.iteration_log]
        return out

    def to_json(self) -> dict:
        """The summary as JSON-compatible data (no per-point arrays)."""
        angles = self.observation_angles_deg()
        used = self.observation_used
        return {"num_images": len(self.centres), "num_images_used": int(self.image_used.sum()),
                "num_points": len(self.points), "num_points_used": int(self.point_used.sum()),
                "num_observations": len(self.scales), "num_observations_used": int(used.sum()),
                "num_priors": self.num_priors, "iterations": self.iterations,
                "num_successful_steps": self.num_successful_steps, "initial_cost": self.initial_cost,
                "final_cost": self.final_cost, "converged": self.converged, "termination": self.termination,
                "seconds": self.seconds,
                "median_angle_deg": float(np.median(angles[used])) if used.any() else None}


def global_positions(num_images: int, num_points: int, obs_image: np.ndarray, obs_point: np.ndarray,
                     bearings_world: np.ndarray, options: PositioningOptions | None = None,
                     prior_centres: np.ndarray | None = None, prior_images: np.ndarray | None = None,
                     prior_covariances: np.ndarray | None = None) -> PositioningResult:
    """Camera centres and points from world-frame bearings (GLOMAP global positioning, BATA residual).

    See the module docstring for the model, the choices and the solver.

    Args:
        num_images: N, the images (indices 0..N−1).
        num_points: P, the points (indices 0..P−1).
        obs_image: (M,) int image index of each observation.
        obs_point: (M,) int point index of each observation.
        bearings_world: (M, 3) bearing of each observation in the world frame, v_k = R_iᵀ
            normalize(K⁻¹ x_k) with R_i the image's ``cam_from_world`` rotation (normalised here).
        options: :class:`PositioningOptions`.
        prior_centres: (Q, 3) optional position priors (metres, e.g. the local ENU frame of
            :class:`photogram.geo.PositionPriors`).
        prior_images: (Q,) int image index of each prior (with ``PositionPriors``, the row of each
            prior's image; :meth:`~photogram.geo.PositionPriors.lookup` maps the other way).
        prior_covariances: (Q, 3, 3) their covariances (metres², positive definite); identity if None.
    Returns:
        The :class:`PositioningResult`.
    Raises:
        ValueError: on arrays of the wrong shape, indices out of range, non-finite or zero bearings,
            non-finite priors or covariances that are not positive definite.
    """
    start = time.perf_counter()
    options = options or PositioningOptions()
    N, P = int(num_images), int(num_points)
    if N < 0 or P < 0:
        raise ValueError(f"global_positions: num_images and num_points must be >= 0, got {N}, {P}")
    img = np.asarray(obs_image)
    pt = np.asarray(obs_point)
    v = np.asarray(bearings_world, dtype=np.float64)
    if img.ndim != 1 or pt.shape != img.shape or v.shape != (len(img), 3):
        raise ValueError(f"global_positions: obs_image (M,), obs_point (M,) and bearings_world (M, 3) needed, got "
                         f"{img.shape}, {pt.shape}, {v.shape}")
    if len(img) and not (np.issubdtype(img.dtype, np.integer) and np.issubdtype(pt.dtype, np.integer)):
        raise ValueError("global_positions: obs_image and obs_point must be integer arrays")
    img, pt = img.astype(np.int64), pt.astype(np.int64)
    if len(img) and (img.min() < 0 or img.max() >= N or pt.min() < 0 or pt.max() >= P):
        raise ValueError(f"global_positions: observation indices out of range (images 0..{N - 1}, points 0..{P - 1})")
    norms = np.linalg.norm(v, axis=1)
    if not np.all(np.isfinite(norms) & (norms > 0)):
        raise ValueError("global_positions: bearings_world must be finite and non-zero")
    v = v / norms[:, None]
    priors = _check_priors(N, prior_centres, prior_images, prior_covariances)

    image_used, point_used, obs_used = _select(N, P, img, pt, options.min_views_per_point)
    centres = np.full((N, 3), np.nan)
    points = np.full((P, 3), np.nan)
    scales = np.full(len(img), np.nan)
    result = PositioningResult(centres, points, scales, 0, 0.0, 0.0, False, "nothing to position", 0, 0.0, 0,
                               image_used, point_used, obs_used, img, pt, v)
    if not obs_used.any():
        result.seconds = time.perf_counter() - start
        return result

    image_ids = np.flatnonzero(image_used)
    point_ids = np.flatnonzero(point_used)
    local_image = np.full(N, -1, dtype=np.int64)
    local_image[image_ids] = np.arange(len(image_ids))
    local_point = np.full(P, -1, dtype=np.int64)
    local_point[point_ids] = np.arange(len(point_ids))
    keep = np.flatnonzero(obs_used)
    problem = _Positioning(local_image[img[keep]], local_point[pt[keep]], v[keep], len(image_ids), len(point_ids),
                           options)
    if priors is not None:
        pc, pi, pcov = priors
        with_image = local_image[pi] >= 0
        if with_image.any():
            problem.set_priors(pc[with_image], local_image[pi[with_image]], pcov[with_image])
    state = problem.initial_state(np.random.default_rng(options.seed))
    threads = 1 if 3 * len(image_ids) < SINGLE_THREAD_BLAS_BELOW else None
    with blas_threads(threads):
        out = minimize(problem, state, options, logger=logger, label="global positioning: ", start_time=start)
    centres[image_ids] = out.state.centres
    points[point_ids] = out.state.points
    scales[keep] = out.state.scales
    result.iterations, result.initial_cost, result.final_cost = out.num_iterations, out.initial_cost, out.final_cost
    result.converged, result.termination = out.termination in _CONVERGED, out.termination
    result.num_successful_steps, result.num_priors = out.num_successful_steps, problem.num_priors
    result.iteration_log = out.iterations
    result.seconds = time.perf_counter() - start
    return result


# ------------------------------------------------------------------------------------------- inputs
def _check_priors(N: int, centres, images, covariances):
    """(centres (Q, 3), images (Q,), covariances (Q, 3, 3)) checked, or None without priors."""
    if centres is None and images is None:
        if covariances is not None:
            raise ValueError("global_positions: prior_covariances given without prior_centres and prior_images")
        return None
    if centres is None or images is None:
        raise ValueError("global_positions: give both prior_centres and prior_images (or neither)")
    c = np.asarray(centres, dtype=np.float64)
    i = np.asarray(images)
    if i.ndim != 1 or c.shape != (len(i), 3):
        raise ValueError(f"global_positions: prior_centres (Q, 3) and prior_images (Q,) needed, got {c.shape}, "
                         f"{i.shape}")
    if len(i) and not np.issubdtype(i.dtype, np.integer):
        raise ValueError("global_positions: prior_images must be an integer array")
    i = i.astype(np.int64)
    if len(i) and (i.min() < 0 or i.max() >= N):
        raise ValueError(f"global_positions: prior_images out of range 0..{N - 1}")
    if not np.all(np.isfinite(c)):
        raise ValueError("global_positions: prior_centres must be finite")
    if covariances is None:
        cov = np.broadcast_to(np.eye(3), (len(i), 3, 3)).copy()
    else:
        cov = np.asarray(covariances, dtype=np.float64)
        if cov.shape != (len(i), 3, 3):
            raise ValueError(f"global_positions: prior_covariances must be (Q, 3, 3) = ({len(i)}, 3, 3), got "
                             f"{cov.shape}")
        if not np.all(np.isfinite(cov)):
            raise ValueError("global_positions: prior_covariances must be finite")
        try:
            np.linalg.cholesky(0.5 * (cov + np.swapaxes(cov, 1, 2)))
        except np.linalg.LinAlgError as err:
            raise ValueError("global_positions: prior_covariances must be positive definite") from err
    return c, i, cov


def _select(N: int, P: int, img: np.ndarray, pt: np.ndarray, min_views: int):
    """(image_used (N,), point_used (P,), obs_used (M,)): points in ≥ min_views distinct images, images
    with ≥ 2 distinct such points (repeated until stable), then the largest connected component."""
    obs = np.ones(len(img), dtype=bool)
    while True:
        pairs = np.unique(img[obs] * max(P, 1) + pt[obs]) if obs.any() else np.zeros(0, dtype=np.int64)
        pair_img, pair_pt = pairs // max(P, 1), pairs % max(P, 1)
        views = np.bincount(pair_pt, minlength=P)
        ok_pt = views >= min_views
        per_image = np.bincount(pair_img[ok_pt[pair_pt]], minlength=N)
        ok_img = per_image >= 2
        new = obs & ok_pt[pt] & ok_img[img]
        if np.array_equal(new, obs):
            break
        obs = new
    image_used, point_used = np.zeros(N, dtype=bool), np.zeros(P, dtype=bool)
    if not obs.any():
        return image_used, point_used, obs
    # bipartite graph: nodes 0..N−1 images, N..N+P−1 points
    graph = scipy.sparse.coo_matrix((np.ones(int(obs.sum())), (img[obs], N + pt[obs])), shape=(N + P, N + P))
    _, labels = connected_components(graph, directed=False)
    obs_label = labels[img[obs]]
    images_per_label = np.bincount(labels[np.unique(img[obs])], minlength=labels.max() + 1)
    obs_per_label = np.bincount(obs_label, minlength=labels.max() + 1)
    best = int(np.lexsort((-obs_per_label, -images_per_label))[0])
    obs &= labels[img] == best
    image_used[img[obs]] = True
    point_used[pt[obs]] = True
    return image_used, point_used, obs


# ------------------------------------------------------------------------------------------ problem
@dataclass
class _State:
    centres: np.ndarray  # (N', 3)
    points: np.ndarray  # (P', 3)
    scales: np.ndarray  # (M',)


@dataclass
class _Lin:
    state: _State
    d: np.ndarray  # (M', 3) X_p − C_i
    r: np.ndarray  # (M', 3) residuals
    w: np.ndarray  # (M',) IRLS weights ρ′
    prior_offset: np.ndarray  # (Q, 3) C − c
    prior_weight: np.ndarray  # (Q,) bearing_sigma² ρ′_prior
    cost: float
    parameter_norm: float


@dataclass
class _System:
    S: np.ndarray
    rhs: np.ndarray
    Vinv: np.ndarray
    g_x: np.ndarray
    Q: np.ndarray
    h: np.ndarray
    g_s: np.ndarray
    gradient_max_norm: float


@dataclass
class _Step:
    delta_c: np.ndarray
    delta_x: np.ndarray
    delta_s: np.ndarray
    norm: float
    predicted_decrease: float


class _Positioning:
    """The positioning problem as the trust-region driver's problem (states :class:`_State`)."""

    def __init__(self, img: np.ndarray, pt: np.ndarray, v: np.ndarray, num_images: int, num_points: int,
                 options: PositioningOptions) -> None:
        self.img, self.pt, self.v = img, pt, v
        self.N, self.P, self.options = num_images, num_points, options
        self.loss = RobustLoss(options.loss, options.loss_scale)
        self.prior_loss = RobustLoss(options.prior_loss, options.prior_loss_sigmas)
        self.point_ptr, self.point_obs = point_observation_lists(pt, num_points)
        self.prior_centres = np.zeros((0, 3))
        self.prior_images = np.zeros(0, dtype=np.int64)
        self.prior_information = np.zeros((0, 3, 3))

    @property
    def num_priors(self) -> int:
        return len(self.prior_images)

    def set_priors(self, centres: np.ndarray, images: np.ndarray, covariances: np.ndarray) -> None:
        self.prior_centres, self.prior_images = centres, images
        sym = 0.5 * (covariances + np.swapaxes(covariances, 1, 2))
        self.prior_information = np.linalg.inv(sym)

    def initial_state(self, rng: np.random.Generator) -> _State:
        extent, centre = self.options.init_extent, np.zeros(3)
        if self.num_priors:
            centre = self.prior_centres.mean(axis=0)
            spread = float(np.max(np.abs(self.prior_centres - centre)))
            extent = spread if spread > 0 else extent
        centres = centre + rng.uniform(-extent, extent, (self.N, 3))
        points = centre + rng.uniform(-extent, extent, (self.P, 3))
        if self.num_priors:
            centres[self.prior_images] = self.prior_centres
        return _State(centres, points, np.ones(len(self.img)))

    def _observation_terms(self, state: _State):
        d = state.points[self.pt] - state.centres[self.img]
        r = self.v - state.scales[:, None] * d
        return d, r, np.einsum("mk,mk->m", r, r)

    def _prior_terms(self, centres: np.ndarray):
        offset = centres[self.prior_images] - self.prior_centres
        sq = np.einsum("qi,qij,qj->q", offset, self.prior_information, offset)
        rho, d1, _ = self.prior_loss.evaluate(sq)
        sigma2 = self.options.bearing_sigma ** 2
        return offset, sigma2 * d1, 0.5 * sigma2 * float(rho.sum())

    def linearize(self, state: _State) -> _Lin:
        d, r, sq = self._observation_terms(state)
        rho, w, _ = self.loss.evaluate(sq)
        offset, prior_weight, prior_cost = self._prior_terms(state.centres)
        norm = math.sqrt(float(np.sum(state.centres ** 2) + np.sum(state.points ** 2) + state.scales @ state.scales))
        return _Lin(state, d, r, w, offset, prior_weight, 0.5 * float(rho.sum()) + prior_cost, norm)

    def damped_system(self, lin: _Lin, radius: float) -> _System:
        N, options = self.N, self.options
        prior_H = np.zeros((N, 3, 3))
        prior_g = np.zeros((N, 3))
        if self.num_priors:
            np.add.at(prior_H, self.prior_images, lin.prior_weight[:, None, None] * self.prior_information)
            np.add.at(prior_g, self.prior_images,
                      lin.prior_weight[:, None] * np.einsum("qij,qj->qi", self.prior_information, lin.prior_offset))
        S, rhs, Vinv, g_x, Q, h, g_s, gmax = _reduced_system(
            lin.d, lin.r, lin.state.scales, lin.w, self.img, self.pt, self.point_ptr, self.point_obs, N, self.P,
            prior_H, prior_g, 1.0 / radius, options.min_diagonal, options.max_diagonal, options.min_scale)
        return _System(S, rhs, Vinv, g_x, Q, h, g_s, gmax)

    def solve(self, lin: _Lin, system: _System) -> _Step | None:
        delta = dense_schur_solve(system.S, system.rhs)
        if delta is None:
            return None
        delta_c = delta.reshape(-1, 3)
        delta_x, delta_s, predicted = _back_substitute(
            delta_c, lin.d, lin.r, lin.state.scales, lin.w, self.img, self.point_ptr, self.point_obs, system.Vinv,
            system.g_x, system.Q, system.h, system.g_s, self.options.min_scale)
        if self.num_priors:
            e = delta_c[self.prior_images]
            Le = np.einsum("qij,qj->qi", self.prior_information, e)
            predicted -= float(np.sum(lin.prior_weight * (np.einsum("qi,qi->q", Le, lin.prior_offset)
                                                          + 0.5 * np.einsum("qi,qi->q", Le, e))))
        if not (np.all(np.isfinite(delta_x)) and np.all(np.isfinite(delta_s))):
            return None
        norm = math.sqrt(float(delta @ delta + np.sum(delta_x ** 2) + delta_s @ delta_s))
        return _Step(delta_c, delta_x, delta_s, norm, predicted)

    def apply(self, state: _State, step: _Step) -> _State:
        scales = np.maximum(state.scales + step.delta_s, self.options.min_scale)
        return _State(state.centres + step.delta_c, state.points + step.delta_x, scales)

    def cost(self, candidate: _State, lin: _Lin) -> float:
        _, _, sq = self._observation_terms(candidate)
        return self.loss.cost(sq) + self._prior_terms(candidate.centres)[2]


# ------------------------------------------------------------------------------------------ kernels
@njit(cache=True)
def _inv3_sym(A: np.ndarray, out: np.ndarray) -> bool:
    """out = A⁻¹ of a symmetric 3x3 A; False (out zero) when it is singular or not finite."""
    a, b, c = A[0, 0], A[0, 1], A[0, 2]
    e, f, i = A[1, 1], A[1, 2], A[2, 2]
    co00, co01, co02 = e * i - f * f, c * f - b * i, b * f - c * e
    det = a * co00 + b * co01 + c * co02
    if not (np.isfinite(det) and det > 0.0):
        out[:, :] = 0.0
        return False
    inv = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = co00 * inv, co01 * inv, co02 * inv
    out[1, 0], out[1, 1], out[1, 2] = co01 * inv, (a * i - c * c) * inv, (b * c - a * f) * inv
    out[2, 0], out[2, 1], out[2, 2] = co02 * inv, (b * c - a * f) * inv, (a * e - b * b) * inv
    return True


@njit(cache=True)
def _reduced_system(d, r, s, w, img, pt, point_ptr, point_obs, num_images, num_points, prior_H, prior_g,
                    mu_inverse, min_diagonal, max_diagonal, min_scale):  # pragma: no cover - numba
    """The damped normal equations with the scales, then the points, eliminated.

    Args:
        d: (M, 3) X_p − C_i; r: (M, 3) residuals; s: (M,) scales; w: (M,) IRLS weights.
        img, pt: (M,) image and point of each observation; point_ptr, point_obs: CSR lists of each
            point's observations.
        prior_H, prior_g: (N, 3, 3), (N, 3) the priors' weighed JᵀJ and Jᵀr per image.
        mu_inverse: 1 / trust-region radius; min_diagonal, max_diagonal: clamp of the damping diagonal.
        min_scale: the scales' lower bound (for the projected gradient).
    Returns:
        S (3N, 3N) and rhs (3N,) with S δC = −rhs; V⁻¹ (P, 3, 3) of the damped point blocks and the
        reduced point gradient g_x (P, 3); per observation Q (M, 3, 3), h (M,) and the s-gradient
        g_s (M,) for the back-substitution; the max-norm of the (projected, undamped) gradient.
    """
    M = d.shape[0]
    diag_c = np.zeros((num_images, 3))
    diag_x = np.zeros(num_points)
    g_c_full = prior_g.copy()
    g_x_full = np.zeros((num_points, 3))
    g_c = prior_g.copy()
    g_x = np.zeros((num_points, 3))
    Q = np.empty((M, 3, 3))
    h = np.empty(M)
    g_s = np.empty(M)
    gmax = 0.0
    U = prior_H.copy()
    V = np.zeros((num_points, 3, 3))
    for k in range(M):
        wk, sk, i, p = w[k], s[k], img[k], pt[k]
        ws2 = wk * sk * sk
        d0, d1, d2 = d[k, 0], d[k, 1], d[k, 2]
        dd = d0 * d0 + d1 * d1 + d2 * d2
        dr = d0 * r[k, 0] + d1 * r[k, 1] + d2 * r[k, 2]
        gs = -wk * dr
        if not (sk <= min_scale and gs > 0.0):
            gmax = max(gmax, abs(gs))
        hs = wk * dd
        hk = hs + min(max(hs, min_diagonal), max_diagonal) * mu_inverse
        h[k] = hk
        g_s[k] = gs
        alpha = wk * wk * sk * sk / hk
        q = gs / hk
        for a in range(3):
            wsr = wk * sk * r[k, a]
            g_c_full[i, a] += wsr
            g_x_full[p, a] -= wsr
            ea = wsr + wk * sk * q * d[k, a]
            g_c[i, a] += ea
            g_x[p, a] -= ea
            diag_c[i, a] += ws2
            for b in range(3):
                value = -alpha * d[k, a] * d[k, b]
                if a == b:
                    value += ws2
                Q[k, a, b] = value
                U[i, a, b] += value
                V[p, a, b] += value
        diag_x[p] += ws2
    for i in range(num_images):
        for a in range(3):
            gmax = max(gmax, abs(g_c_full[i, a]))
            U[i, a, a] += min(max(diag_c[i, a] + prior_H[i, a, a], min_diagonal), max_diagonal) * mu_inverse
    S = np.zeros((3 * num_images, 3 * num_images))
    rhs = np.empty(3 * num_images)
    for i in range(num_images):
        for a in range(3):
            rhs[3 * i + a] = g_c[i, a]
            for b in range(3):
                S[3 * i + a, 3 * i + b] = U[i, a, b]
    Vinv = np.empty((num_points, 3, 3))
    Y = np.empty((64, 3, 3))
    for p in range(num_points):
        for a in range(3):
            gmax = max(gmax, abs(g_x_full[p, a]))
            V[p, a, a] += min(max(diag_x[p], min_diagonal), max_diagonal) * mu_inverse
        _inv3_sym(V[p], Vinv[p])
        Vi = Vinv[p]
        start, stop = point_ptr[p], point_ptr[p + 1]
        n = stop - start
        if n > Y.shape[0]:
            Y = np.empty((n, 3, 3))
        # Y_a = Q_a V⁻¹; rhs_i −= W V⁻¹ g_x with W = −Q; S_ij −= W_a V⁻¹ W_bᵀ = Y_a Q_b
        for qa in range(n):
            k = point_obs[start + qa]
            for a in range(3):
                for b in range(3):
                    Y[qa, a, b] = Q[k, a, 0] * Vi[0, b] + Q[k, a, 1] * Vi[1, b] + Q[k, a, 2] * Vi[2, b]
            i = img[k]
            for a in range(3):
                rhs[3 * i + a] += Y[qa, a, 0] * g_x[p, 0] + Y[qa, a, 1] * g_x[p, 1] + Y[qa, a, 2] * g_x[p, 2]
        for qa in range(n):
            ia = 3 * img[point_obs[start + qa]]
            for qb in range(qa, n):
                kb = point_obs[start + qb]
                ib = 3 * img[kb]
                for a in range(3):
                    y0, y1, y2 = Y[qa, a, 0], Y[qa, a, 1], Y[qa, a, 2]
                    for b in range(3):
                        value = y0 * Q[kb, 0, b] + y1 * Q[kb, 1, b] + y2 * Q[kb, 2, b]
                        S[ia + a, ib + b] -= value
                        if qb != qa:
                            S[ib + b, ia + a] -= value
    return S, rhs, Vinv, g_x, Q, h, g_s, gmax


@njit(cache=True)
def _back_substitute(delta_c, d, r, s, w, img, point_ptr, point_obs, Vinv, g_x, Q, h, g_s,
                     min_scale):  # pragma: no cover - numba
    """δX = −V⁻¹ (g_x − Σ Q_k δC_i) per point, δs_k = −(g_s + w s dᵀ (δX − δC)) / h clipped so that
    s + δs ≥ min_scale, and the decrease of the IRLS model −Σ w (rᵀ e + ½ ‖e‖²), e = J δ, of that step.
    Returns (δX (P, 3), δs (M,), predicted decrease)."""
    num_points = Vinv.shape[0]
    M = d.shape[0]
    delta_x = np.empty((num_points, 3))
    delta_s = np.empty(M)
    acc = np.empty(3)
    predicted = 0.0
    for p in range(num_points):
        acc[0], acc[1], acc[2] = g_x[p, 0], g_x[p, 1], g_x[p, 2]
        for j in range(point_ptr[p], point_ptr[p + 1]):
            k = point_obs[j]
            i = img[k]
            for a in range(3):
                acc[a] -= Q[k, a, 0] * delta_c[i, 0] + Q[k, a, 1] * delta_c[i, 1] + Q[k, a, 2] * delta_c[i, 2]
        for a in range(3):
            delta_x[p, a] = -(Vinv[p, a, 0] * acc[0] + Vinv[p, a, 1] * acc[1] + Vinv[p, a, 2] * acc[2])
        for j in range(point_ptr[p], point_ptr[p + 1]):
            k = point_obs[j]
            i = img[k]
            wk, sk = w[k], s[k]
            u0 = delta_x[p, 0] - delta_c[i, 0]
            u1 = delta_x[p, 1] - delta_c[i, 1]
            u2 = delta_x[p, 2] - delta_c[i, 2]
            ds = -(g_s[k] + wk * sk * (d[k, 0] * u0 + d[k, 1] * u1 + d[k, 2] * u2)) / h[k]
            if sk + ds < min_scale:
                ds = min_scale - sk
            delta_s[k] = ds
            # e = J δ = s (δC − δX) − d δs
            e0 = -sk * u0 - d[k, 0] * ds
            e1 = -sk * u1 - d[k, 1] * ds
            e2 = -sk * u2 - d[k, 2] * ds
            predicted -= wk * (r[k, 0] * e0 + r[k, 1] * e1 + r[k, 2] * e2 + 0.5 * (e0 * e0 + e1 * e1 + e2 * e2))
    return delta_x, delta_s, predicted
