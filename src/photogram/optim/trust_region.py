"""The one Levenberg–Marquardt trust-region driver of the bundle adjusters (metric and projective BA).

The driver owns the strategy; a problem supplies the algebra through :class:`TrustRegionProblem`:

1. ``linearize(x)``: residuals and derivatives at the state x, as an object with the cost
   ½ Σ ρ(‖r‖²) (``cost``) and the norm ‖x‖ the parameter tolerance compares with
   (``parameter_norm``);
2. ``damped_system(lin, radius)``: the normal equations damped with D/μ (μ the trust-region
   radius, D the problem's clamped diagonal of JᵀJ), with the max-norm of the gradient
   (``gradient_max_norm``);
3. ``solve(lin, system)``: the step δ, with its norm ``norm`` and the decrease of the linear
   model ``predicted_decrease``; None when the damped system cannot be solved;
4. ``apply(x, step)``: the candidate state x ⊞ δ;
5. ``cost(candidate, lin)``: the cost at the candidate.

Strategy and termination are Ceres Solver's defaults (``ceres::Solver::Options``, LEVENBERG_MARQUARDT;
Agarwal, Mierle et al.): a step is accepted when ρ = actual / predicted decrease exceeds
``min_relative_decrease`` (a non-positive prediction is rejected); then μ ← min(μ / max(1/3,
1 − (2ρ − 1)³), μ_max) and ν ← 2 (Nielsen, 1999; Madsen, Nielsen & Tingleff, "Methods for non-linear
least squares problems", 2004, §3.2), otherwise μ ← μ/ν and ν ← 2ν. The solve stops when
‖g‖∞ < gradient_tolerance (checked before the step; that iteration is not counted), when
‖δ‖ ≤ parameter_tolerance (‖x‖ + parameter_tolerance), when an accepted step changes the cost by less
than function_tolerance · cost, when μ < μ_min, or after max_iterations (accepted or not).

The small dense LM of single poses and homographies is :mod:`photogram.optim.dense_lm`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

import numpy as np

__all__ = [
    "IterationLog",
    "TrustRegionOptions",
    "TrustRegionProblem",
    "TrustRegionResult",
    "minimize",
]


class Linearization(Protocol):
    """What the driver reads of a linearisation: the cost at its state and the state's norm."""

    cost: float
    parameter_norm: float


class DampedSystem(Protocol):
    """What the driver reads of a damped system: the max-norm of the gradient."""

    gradient_max_norm: float


class Step(Protocol):
    """What the driver reads of a step: ‖δ‖ and the model's predicted cost decrease."""

    norm: float
    predicted_decrease: float


StateT = TypeVar("StateT")
LinT = TypeVar("LinT", bound=Linearization)
SysT = TypeVar("SysT", bound=DampedSystem)
StepT = TypeVar("StepT", bound=Step)


class TrustRegionProblem(Protocol[StateT, LinT, SysT, StepT]):
    """The four operations (and the damped system) of a least-squares problem, see the module docstring."""

    def linearize(self, state: StateT) -> LinT: ...

    def damped_system(self, lin: LinT, radius: float) -> SysT: ...

    def solve(self, lin: LinT, system: SysT) -> StepT | None: ...

    def apply(self, state: StateT, step: StepT) -> StateT: ...

    def cost(self, candidate: StateT, lin: LinT) -> float: ...


@dataclass(frozen=True)
class TrustRegionOptions:
    """Strategy and termination of :func:`minimize` (defaults as Ceres's).

    Attributes:
        max_iterations: iterations (accepted or not), as Ceres's max_num_iterations.
        function_tolerance, gradient_tolerance, parameter_tolerance: Ceres's termination tests.
        initial_trust_region_radius: μ₀; max_trust_region_radius, min_trust_region_radius: its bounds
            (below the minimum the solve stops).
        min_relative_decrease: accept a step when actual/predicted decrease exceeds this.
        verbose: log one line per evaluated step (INFO, on the logger given to :func:`minimize`).
    """

    max_iterations: int = 50
    function_tolerance: float = 1e-6
    gradient_tolerance: float = 1e-10
    parameter_tolerance: float = 1e-8
    initial_trust_region_radius: float = 1e4
    max_trust_region_radius: float = 1e16
    min_trust_region_radius: float = 1e-32
    min_relative_decrease: float = 1e-3
    verbose: bool = False


@dataclass
class IterationLog:
    """One iteration: cost after it (½ Σ ρ), its change, ‖g‖∞, ‖δ‖, μ, accepted, seconds."""

    iteration: int
    cost: float
    cost_change: float
    gradient_max_norm: float
    step_norm: float
    trust_region_radius: float
    accepted: bool
    seconds: float
    cumulative_seconds: float  # since the start of the solve, setup included (as Ceres's log)


@dataclass
class TrustRegionResult(Generic[StateT, LinT]):
    """What :func:`minimize` did: the final state and its linearisation, costs, iterations, why it
    stopped, and the seconds spent in each operation of the problem."""

    state: StateT
    linearization: LinT
    initial_cost: float
    final_cost: float
    num_iterations: int
    num_successful_steps: int
    termination: str
    iterations: list[IterationLog]
    seconds_linearize: float
    seconds_system: float
    seconds_solve: float
    seconds_evaluate: float


def minimize(problem: TrustRegionProblem[StateT, LinT, SysT, StepT], state: StateT,
             options: TrustRegionOptions | None = None, *, linearization: LinT | None = None,
             start_time: float | None = None, logger: logging.Logger | None = None,
             label: str = "") -> TrustRegionResult[StateT, LinT]:
    """Minimise the problem's cost from ``state`` by Levenberg–Marquardt (see the module docstring).

    Args:
        problem: the :class:`TrustRegionProblem`.
        state: the initial state (not modified; the problem's ``apply`` makes new states).
        options: strategy and termination.
        linearization: ``problem.linearize(state)`` when the caller has it already (its time is the
            caller's to count).
        start_time: ``time.perf_counter()`` at the start of the caller's setup (the iteration log's
            cumulative seconds count from it); now by default.
        logger, label: where the verbose lines go and the prefix of each.
    Returns:
        The :class:`TrustRegionResult`; its state never has a higher cost than ``state``.
    """
    options = options or TrustRegionOptions()
    start = time.perf_counter() if start_time is None else start_time
    t_lin = t_system = t_solve = t_eval = 0.0
    lin = linearization
    if lin is None:
        tic = time.perf_counter()
        lin = problem.linearize(state)
        t_lin += time.perf_counter() - tic
    cost = lin.cost
    initial_cost = cost
    radius, nu = options.initial_trust_region_radius, 2.0
    history: list[IterationLog] = []
    termination, successful, iteration = "no iterations", 0, 0
    for iteration in range(1, options.max_iterations + 1):
        it_start = time.perf_counter()
        tic = time.perf_counter()
        system = problem.damped_system(lin, radius)
        t_system += time.perf_counter() - tic
        gradient_norm = system.gradient_max_norm
        if gradient_norm < options.gradient_tolerance:
            termination, iteration = "gradient tolerance reached", iteration - 1
            break
        tic = time.perf_counter()
        step = problem.solve(lin, system)
        t_solve += time.perf_counter() - tic
        if step is None:
            radius, nu = radius / nu, 2.0 * nu
            history.append(IterationLog(iteration, cost, 0.0, gradient_norm, 0.0, radius, False,
                                        time.perf_counter() - it_start, time.perf_counter() - start))
            if radius < options.min_trust_region_radius:
                termination = "trust region radius below minimum"
                break
            continue
        step_norm = step.norm
        if step_norm <= options.parameter_tolerance * (lin.parameter_norm + options.parameter_tolerance):
            termination = "parameter tolerance reached"
            break
        predicted = step.predicted_decrease
        candidate = problem.apply(state, step)
        tic = time.perf_counter()
        new_cost = problem.cost(candidate, lin)
        t_eval += time.perf_counter() - tic
        actual = cost - new_cost
        ratio = actual / predicted if predicted > 0 else -1.0
        accepted = bool(np.isfinite(new_cost) and ratio > options.min_relative_decrease)
        history.append(IterationLog(iteration, new_cost if accepted else cost, actual, gradient_norm, step_norm,
                                    radius, accepted, time.perf_counter() - it_start, time.perf_counter() - start))
        if options.verbose and logger is not None:
            logger.info("%siter %3d cost %.6e change %+.3e |g| %.3e |step| %.3e radius %.3e %s %.3fs", label,
                        iteration, history[-1].cost, actual, gradient_norm, step_norm, radius,
                        "accepted" if accepted else "rejected", history[-1].seconds)
        if accepted:
            successful += 1
            radius = min(radius / max(1.0 / 3.0, 1.0 - (2.0 * ratio - 1.0) ** 3), options.max_trust_region_radius)
            nu = 2.0
            state = candidate
            relative_change = actual / cost if cost > 0 else 0.0
            tic = time.perf_counter()
            lin = problem.linearize(state)
            t_lin += time.perf_counter() - tic
            cost = lin.cost
            if relative_change < options.function_tolerance:
                termination = "function tolerance reached"
                break
        else:
            radius, nu = radius / nu, 2.0 * nu
            if radius < options.min_trust_region_radius:
                termination = "trust region radius below minimum"
                break
    else:
        termination = "maximum iterations reached"
    return TrustRegionResult(state, lin, initial_cost, cost, iteration, successful, termination, history,
                             t_lin, t_system, t_solve, t_eval)
