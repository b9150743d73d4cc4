"""Tests of photogram.optim.trust_region: the shared Levenberg–Marquardt driver on a small dense problem
(an exponential curve fit, checked against scipy), its termination rules, rejected and failed steps and
the iteration log."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import least_squares

from photogram.optim.trust_region import TrustRegionOptions, minimize

TRUE_PARAMS = np.array([2.0, -1.5, 0.5])


@dataclass
class _Lin:
    r: np.ndarray
    J: np.ndarray
    cost: float
    parameter_norm: float


@dataclass
class _System:
    A: np.ndarray
    g: np.ndarray
    gradient_max_norm: float


@dataclass
class _Step:
    delta: np.ndarray
    norm: float
    predicted_decrease: float


class CurveFit:
    """½ Σ (a exp(b x) + c − y)² over (a, b, c) through the driver's protocol, damping D/μ with D the
    clamped diagonal of JᵀJ (as the bundle adjusters)."""

    def __init__(self, x: np.ndarray, y: np.ndarray, fail_solves: int = 0) -> None:
        self.x, self.y, self.fail_solves = x, y, fail_solves
        self.evaluations = 0

    def residuals(self, p: np.ndarray) -> np.ndarray:
        return p[0] * np.exp(p[1] * self.x) + p[2] - self.y

    def linearize(self, p: np.ndarray) -> _Lin:
        e = np.exp(p[1] * self.x)
        r = self.residuals(p)
        return _Lin(r, np.column_stack([e, p[0] * self.x * e, np.ones_like(self.x)]), 0.5 * float(r @ r),
                    float(np.linalg.norm(p)))

    def damped_system(self, lin: _Lin, radius: float) -> _System:
        JtJ = lin.J.T @ lin.J
        g = lin.J.T @ lin.r
        return _System(JtJ + np.diag(np.clip(np.diag(JtJ), 1e-6, 1e32)) / radius, g, float(np.max(np.abs(g))))

    def solve(self, lin: _Lin, system: _System) -> _Step | None:
        if self.fail_solves:
            self.fail_solves -= 1
            return None
        delta = np.linalg.solve(system.A, -system.g)
        e = lin.J @ delta
        return _Step(delta, float(np.linalg.norm(delta)), -float(lin.r @ e + 0.5 * e @ e))

    def apply(self, p: np.ndarray, step: _Step) -> np.ndarray:
        return p + step.delta

    def cost(self, candidate: np.ndarray, lin: _Lin) -> float:
        self.evaluations += 1
        r = self.residuals(candidate)
        return 0.5 * float(r @ r)


def _data(noise: float = 0.01):
    rng = np.random.default_rng(0)
    x = np.linspace(0.0, 2.0, 60)
    a, b, c = TRUE_PARAMS
    return x, a * np.exp(b * x) + c + noise * rng.normal(size=len(x))


def test_converges_to_the_scipy_minimum_and_logs_each_step() -> None:
    x, y = _data()
    problem = CurveFit(x, y)
    p0 = np.array([1.0, -0.5, 0.0])
    result = minimize(problem, p0, TrustRegionOptions(function_tolerance=1e-12, max_iterations=200))
    reference = least_squares(problem.residuals, p0, method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    np.testing.assert_allclose(result.state, reference.x, rtol=1e-6, atol=1e-8)
    assert result.final_cost == pytest.approx(0.5 * float(reference.fun @ reference.fun), rel=1e-9)
    assert result.final_cost < result.initial_cost and result.termination.endswith("reached")
    assert result.linearization.cost == result.final_cost
    # every iteration is logged but the last when the parameter tolerance ended it (its step is not taken)
    assert len(result.iterations) == result.num_iterations - (result.termination == "parameter tolerance reached")
    assert result.num_successful_steps == sum(it.accepted for it in result.iterations)
    accepted_costs = [it.cost for it in result.iterations if it.accepted]
    assert np.all(np.diff(accepted_costs) <= 0)
    assert p0.tolist() == [1.0, -0.5, 0.0]  # the initial state is not modified
    assert min(result.seconds_linearize, result.seconds_system, result.seconds_solve, result.seconds_evaluate) >= 0


def test_gradient_tolerance_at_the_minimum_stops_before_any_step() -> None:
    x = np.linspace(0.0, 2.0, 30)
    problem = CurveFit(x, TRUE_PARAMS[0] * np.exp(TRUE_PARAMS[1] * x) + TRUE_PARAMS[2])
    result = minimize(problem, TRUE_PARAMS.copy(), TrustRegionOptions(gradient_tolerance=1e-8))
    assert result.termination == "gradient tolerance reached"
    assert result.num_iterations == 0 and result.iterations == [] and problem.evaluations == 0
    np.testing.assert_array_equal(result.state, TRUE_PARAMS)


def test_max_iterations_and_parameter_tolerance() -> None:
    x, y = _data()
    result = minimize(CurveFit(x, y), np.array([1.0, -0.5, 0.0]), TrustRegionOptions(max_iterations=2))
    assert result.termination == "maximum iterations reached" and result.num_iterations == 2
    result = minimize(CurveFit(x, y), np.array([1.0, -0.5, 0.0]),
                      TrustRegionOptions(parameter_tolerance=1e3, function_tolerance=0.0))
    assert result.termination == "parameter tolerance reached" and result.num_successful_steps == 0


def test_failed_solves_shrink_the_radius_and_are_logged() -> None:
    x, y = _data()
    options = TrustRegionOptions(initial_trust_region_radius=1e4)
    result = minimize(CurveFit(x, y, fail_solves=2), np.array([1.0, -0.5, 0.0]), options)
    first, second = result.iterations[:2]
    assert not first.accepted and not second.accepted and first.step_norm == 0.0
    assert first.trust_region_radius == 1e4 / 2 and second.trust_region_radius == 1e4 / 2 / 4  # μ/ν, ν doubles
    assert result.final_cost < result.initial_cost
    # a solve that never succeeds ends at the minimum radius
    result = minimize(CurveFit(x, y, fail_solves=10**6), np.array([1.0, -0.5, 0.0]),
                      TrustRegionOptions(max_iterations=10**4))
    assert result.termination == "trust region radius below minimum" and result.num_successful_steps == 0


def test_a_step_that_increases_the_cost_is_rejected() -> None:
    x, y = _data()
    # a tiny damping (huge radius) from far away overshoots at first
    result = minimize(CurveFit(x, y), np.array([5.0, 1.0, -3.0]),
                      TrustRegionOptions(initial_trust_region_radius=1e12, max_iterations=100))
    log = result.iterations
    k = next(i for i, it in enumerate(log) if not it.accepted)
    assert k > 0 and log[k].cost_change < 0 and log[k].cost == log[k - 1].cost  # the state stays
    # consecutive rejections divide the radius by ν = 2, 4, 8, ... (Nielsen)
    assert not log[k + 1].accepted and not log[k + 2].accepted
    assert log[k + 1].trust_region_radius == log[k].trust_region_radius / 2
    assert log[k + 2].trust_region_radius == log[k + 1].trust_region_radius / 4
    assert result.final_cost < result.initial_cost


def test_verbose_lines_go_to_the_given_logger_with_the_label(caplog) -> None:
    x, y = _data()
    log = logging.getLogger("photogram.test_trust_region")
    with caplog.at_level(logging.INFO, logger=log.name):
        result = minimize(CurveFit(x, y), np.array([1.0, -0.5, 0.0]), TrustRegionOptions(verbose=True),
                          logger=log, label="curve ")
    lines = [r.getMessage() for r in caplog.records if r.name == log.name]
    assert len(lines) == len(result.iterations) > 0
    assert all(line.startswith("curve iter") and "radius" in line for line in lines)
