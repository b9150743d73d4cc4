"""Tests of photogram.robust.ransac on the classic line-fitting problem with known truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from photogram.robust.ransac import (
    Estimator,
    RansacOptions,
    RansacResult,
    RefinableEstimator,
    ScoringEstimator,
    msac_score,
    ransac,
    required_iterations,
)

Line = tuple[np.ndarray, float]  # unit normal n and offset c: the points p with n·p = c

THRESHOLD = 0.1
NOISE = 0.02


class LineEstimator:
    """2D line through points: sample of 2, point-line distance, total least squares refinement."""

    sample_size = 2

    def __init__(self, points: np.ndarray) -> None:
        self.points = points
        self.num_data = len(points)
        self.samples: list[np.ndarray] = []
        self.num_fit = 0
        self.num_residuals = 0
        self.num_refine = 0

    def fit(self, sample: np.ndarray) -> list[Line]:
        self.num_fit += 1
        self.samples.append(np.array(sample))
        assert len(sample) == self.sample_size and len(set(sample.tolist())) == self.sample_size
        p, q = self.points[sample]
        d = q - p
        length = np.linalg.norm(d)
        if not length > 1e-12:
            return []
        n = np.array([-d[1], d[0]]) / length
        return [(n, float(n @ p))]

    def residuals(self, model: Line) -> np.ndarray:
        self.num_residuals += 1
        n, c = model
        return np.abs(self.points @ n - c)

    def refine(self, model: Line, inliers: np.ndarray) -> Line | None:
        self.num_refine += 1
        pts = self.points[inliers]
        centroid = pts.mean(axis=0)
        _, _, vt = np.linalg.svd(pts - centroid)
        n = vt[-1]
        return n, float(n @ centroid)


class PlainLineEstimator:
    """The same without ``refine`` (a bare Estimator)."""

    sample_size = 2

    def __init__(self, points: np.ndarray) -> None:
        self._inner = LineEstimator(points)
        self.num_data = len(points)

    def fit(self, sample: np.ndarray) -> list[Line]:
        return self._inner.fit(sample)

    def residuals(self, model: Line) -> np.ndarray:
        return self._inner.residuals(model)


class ScoringLineEstimator(LineEstimator):
    """A line estimator with a fused scorer that does not go through msac_score."""

    def __init__(self, points: np.ndarray) -> None:
        super().__init__(points)
        self.num_score = 0

    def score(self, model: Line, max_error: float) -> tuple[float, int]:
        self.num_score += 1
        n, c = model
        r = np.abs(self.points[:, 0] * n[0] + self.points[:, 1] * n[1] - c)
        r2 = r * r
        t2 = max_error * max_error
        return float(np.where(r2 < t2, r2, t2).sum()), int(np.sum(r2 < t2))


def make_line_data(rng: np.random.Generator, num_inliers: int = 100, num_outliers: int = 100,
                   noise: float = NOISE):
    """Points on the line y = 0.5 x + 1 with noise, plus outliers at least 0.5 away from it."""
    normal = np.array([-0.5, 1.0]) / np.linalg.norm([-0.5, 1.0])
    offset = 1.0 / np.linalg.norm([-0.5, 1.0])
    x = rng.uniform(-10, 10, num_inliers)
    inliers = np.column_stack([x, 0.5 * x + 1.0]) + noise * rng.normal(size=(num_inliers, 2))
    outliers = np.empty((0, 2))
    while len(outliers) < num_outliers:
        cand = rng.uniform(-10, 10, (num_outliers, 2))
        outliers = np.vstack([outliers, cand[np.abs(cand @ normal - offset) > 0.5]])
    outliers = outliers[:num_outliers]
    points = np.vstack([inliers, outliers])
    is_inlier = np.zeros(len(points), dtype=bool)
    is_inlier[:num_inliers] = True
    perm = rng.permutation(len(points))
    return points[perm], is_inlier[perm], (normal, offset)


def line_error(model: Line, truth: Line) -> tuple[float, float]:
    """(angle in radians, offset difference) between two lines, sign-invariant."""
    n, c = model
    n_true, c_true = truth
    sign = 1.0 if n @ n_true >= 0 else -1.0
    angle = math.atan2(abs(float(n[0] * n_true[1] - n[1] * n_true[0])), abs(float(n @ n_true)))
    return angle, abs(sign * c - c_true)


# -------------------------------------------------------------------------------------- line fitting


def test_protocols_are_recognised():
    points = np.zeros((3, 2))
    assert isinstance(LineEstimator(points), Estimator)
    assert isinstance(LineEstimator(points), RefinableEstimator)
    assert not isinstance(LineEstimator(points), ScoringEstimator)
    assert isinstance(ScoringLineEstimator(points), ScoringEstimator)
    assert not isinstance(PlainLineEstimator(points), RefinableEstimator)


def test_line_with_half_outliers():
    rng = np.random.default_rng(0)
    points, is_inlier, truth = make_line_data(rng)
    estimator = LineEstimator(points)
    result = ransac(estimator, RansacOptions(max_error=THRESHOLD), np.random.default_rng(1))
    assert isinstance(result, RansacResult)
    assert result.success and result.message == ""
    angle, offset = line_error(result.model, truth)
    assert angle < 1e-3 and offset < 1e-2
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)
    assert result.num_inliers == 100 and result.inlier_ratio == 0.5
    # the reported score is the MSAC score of the returned model and mask matches its residuals
    r = np.abs(points @ result.model[0] - result.model[1])
    assert result.score == pytest.approx(msac_score(r, THRESHOLD)[0], rel=1e-12)
    np.testing.assert_array_equal(result.inlier_mask, r < THRESHOLD)
    assert estimator.num_refine > 0  # LO ran
    # the iteration count is adaptive: far below the cap for 50% inliers
    assert result.num_iterations < 500
    assert estimator.num_fit == result.num_iterations


def test_line_model_is_the_total_least_squares_fit_of_its_inliers():
    rng = np.random.default_rng(2)
    points, is_inlier, _ = make_line_data(rng)
    result = ransac(LineEstimator(points), RansacOptions(max_error=THRESHOLD), np.random.default_rng(3))
    tls = LineEstimator(points).refine(None, np.flatnonzero(is_inlier))
    angle, offset = line_error(result.model, tls)
    assert angle < 1e-9 and offset < 1e-9


def test_determinism_same_seed_same_result():
    rng = np.random.default_rng(4)
    points, _, _ = make_line_data(rng, noise=0.03)
    runs = []
    for _ in range(2):
        est = LineEstimator(points)
        runs.append((ransac(est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(123)), est))
    (a, est_a), (b, est_b) = runs
    np.testing.assert_array_equal(a.model[0], b.model[0])
    assert a.model[1] == b.model[1]
    np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)
    assert a.score == b.score and a.num_iterations == b.num_iterations
    np.testing.assert_array_equal(np.array(est_a.samples), np.array(est_b.samples))


@pytest.mark.parametrize("seed", [5, 6, 7, 8, 9])
def test_different_seeds_draw_differently_but_all_succeed(seed):
    rng = np.random.default_rng(10)
    points, is_inlier, truth = make_line_data(rng)
    reference = LineEstimator(points)
    ransac(reference, RansacOptions(max_error=THRESHOLD), np.random.default_rng(0))
    est = LineEstimator(points)
    result = ransac(est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(seed))
    n = min(len(est.samples), len(reference.samples))
    assert not np.array_equal(np.array(est.samples[:n]), np.array(reference.samples[:n]))
    angle, offset = line_error(result.model, truth)
    assert angle < 1e-3 and offset < 1e-2
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)


def test_estimator_without_refine_still_works():
    rng = np.random.default_rng(11)
    points, is_inlier, truth = make_line_data(rng, noise=0.0)
    result = ransac(PlainLineEstimator(points), RansacOptions(max_error=THRESHOLD), np.random.default_rng(12))
    angle, offset = line_error(result.model, truth)
    assert angle < 1e-9 and offset < 1e-9
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)


def test_nan_data_count_as_outliers():
    rng = np.random.default_rng(13)
    points, is_inlier, truth = make_line_data(rng, num_outliers=50)
    points = np.vstack([points, np.full((10, 2), np.nan)])
    is_inlier = np.concatenate([is_inlier, np.zeros(10, dtype=bool)])
    result = ransac(LineEstimator(points), RansacOptions(max_error=THRESHOLD), np.random.default_rng(14))
    assert result.success and np.isfinite(result.score)
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)
    angle, offset = line_error(result.model, truth)
    assert angle < 1e-3 and offset < 1e-2


def test_best_of_several_models_per_sample_is_kept():
    class TwoModels(LineEstimator):
        def fit(self, sample):
            junk = (np.array([1.0, 0.0]), 1e6)  # a line far from every point
            return [junk, *super().fit(sample), junk]

    rng = np.random.default_rng(15)
    points, is_inlier, truth = make_line_data(rng)
    result = ransac(TwoModels(points), RansacOptions(max_error=THRESHOLD), np.random.default_rng(16))
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)
    assert line_error(result.model, truth)[0] < 1e-3


# ---------------------------------------------------------------------------- iterations and stopping


def test_required_iterations_formula():
    assert required_iterations(0.5, 2, 0.99) == pytest.approx(math.log(0.01) / math.log(0.75), rel=1e-14)
    assert required_iterations(0.3, 7, 0.9999) == pytest.approx(math.log(1e-4) / math.log(1 - 0.3**7), rel=1e-9)
    assert required_iterations(1.0, 5, 0.99) == 0.0
    assert required_iterations(0.0, 5, 0.99) == math.inf
    # the defining identity: N samples all fail with probability 1 - p
    for w, s, p in [(0.5, 2, 0.99), (0.2, 4, 0.999), (0.8, 8, 0.95)]:
        n = required_iterations(w, s, p)
        assert (1.0 - w**s) ** n == pytest.approx(1.0 - p, rel=1e-9)
    # monotone: more inliers -> fewer samples; bigger samples or more confidence -> more
    ws = np.linspace(0.05, 0.95, 19)
    assert np.all(np.diff([required_iterations(w, 3, 0.99) for w in ws]) < 0)
    assert required_iterations(0.5, 3, 0.99) > required_iterations(0.5, 2, 0.99)
    assert required_iterations(0.5, 2, 0.999) > required_iterations(0.5, 2, 0.99)


def test_adaptive_stop_with_no_outliers_runs_min_iterations():
    rng = np.random.default_rng(17)
    points, _, _ = make_line_data(rng, num_outliers=0)
    est = LineEstimator(points)
    result = ransac(est, RansacOptions(max_error=THRESHOLD, min_iterations=7), np.random.default_rng(18))
    assert result.num_inliers == len(points)
    assert result.num_iterations == 7
    assert est.num_fit == 7


def test_adaptive_stop_follows_the_inlier_ratio():
    rng = np.random.default_rng(19)
    points, _, _ = make_line_data(rng)
    options = RansacOptions(max_error=THRESHOLD, min_iterations=0, confidence=0.999)
    result = ransac(LineEstimator(points), options, np.random.default_rng(20))
    needed = required_iterations(result.inlier_ratio, 2, options.confidence)
    assert result.num_iterations >= math.ceil(needed) - 1e-9
    assert result.num_iterations <= max(math.ceil(needed), 60)


def test_max_iterations_cap_is_respected():
    rng = np.random.default_rng(21)
    points, _, _ = make_line_data(rng, num_inliers=40, num_outliers=160)  # 20% inliers -> ~225 needed
    for cap in (1, 5, 20):
        est = LineEstimator(points)
        result = ransac(est, RansacOptions(max_error=THRESHOLD, min_iterations=0, max_iterations=cap),
                        np.random.default_rng(22))
        assert result.num_iterations == cap
        assert est.num_fit == cap


def test_min_inlier_ratio_bounds_a_hopeless_search():
    rng = np.random.default_rng(23)
    points = rng.uniform(-100, 100, (300, 2))  # no line: tiny inlier ratios
    p = 0.99
    free = ransac(LineEstimator(points), RansacOptions(max_error=0.01, confidence=p, min_iterations=0,
                                                       max_iterations=3000), np.random.default_rng(24))
    bounded = ransac(LineEstimator(points), RansacOptions(max_error=0.01, confidence=p, min_iterations=0,
                                                          max_iterations=3000, min_inlier_ratio=0.5),
                     np.random.default_rng(24))
    assert free.num_iterations == 3000
    assert bounded.num_iterations <= math.ceil(required_iterations(0.5, 2, p))


def test_fewer_data_than_sample_size():
    est = LineEstimator(np.array([[1.0, 2.0]]))
    result = ransac(est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(0))
    assert result.model is None and not result.success
    assert "fewer" in result.message and "2" in result.message
    assert result.num_iterations == 0 and est.num_fit == 0
    assert result.inlier_mask.shape == (1,) and not result.inlier_mask.any()
    assert result.score == math.inf and result.inlier_ratio == 0.0
    empty = ransac(LineEstimator(np.zeros((0, 2))), RansacOptions(max_error=THRESHOLD), np.random.default_rng(0))
    assert empty.model is None and empty.inlier_mask.shape == (0,) and empty.inlier_ratio == 0.0


def test_fit_that_always_fails():
    class NeverFits(LineEstimator):
        def fit(self, sample):
            super().fit(sample)
            return []

    rng = np.random.default_rng(25)
    points, _, _ = make_line_data(rng)
    est = NeverFits(points)
    result = ransac(est, RansacOptions(max_error=THRESHOLD, max_iterations=100), np.random.default_rng(26))
    assert result.model is None and result.message
    assert result.num_iterations == 100 and est.num_fit == 100
    assert est.num_residuals == 0
    assert not result.inlier_mask.any() and result.inlier_mask.shape == (len(points),)
    assert result.score == math.inf


def test_models_with_too_few_inliers_are_rejected():
    class FarAway(LineEstimator):
        def fit(self, sample):
            return [(np.array([0.0, 1.0]), 1e3)]

    rng = np.random.default_rng(27)
    points, _, _ = make_line_data(rng)
    result = ransac(FarAway(points), RansacOptions(max_error=THRESHOLD, min_iterations=0, max_iterations=30),
                    np.random.default_rng(28))
    assert result.model is None
    assert "inliers" in result.message
    assert not result.inlier_mask.any()


# ------------------------------------------------------------------------------ LO and fused scoring


@pytest.mark.parametrize("seed", [30, 31, 32])
def test_local_optimization_improves_or_keeps_the_score(seed):
    rng = np.random.default_rng(seed)
    points, _, truth = make_line_data(rng, noise=0.04)
    # fixed iteration count so both runs draw exactly the same samples
    opts = {"max_error": 0.2, "min_iterations": 100, "max_iterations": 100}
    est_lo, est_plain = LineEstimator(points), LineEstimator(points)
    with_lo = ransac(est_lo, RansacOptions(**opts), np.random.default_rng(seed + 100))
    without = ransac(est_plain, RansacOptions(**opts, local_optimization=False), np.random.default_rng(seed + 100))
    np.testing.assert_array_equal(np.array(est_lo.samples), np.array(est_plain.samples))
    assert est_plain.num_refine == 0 and est_lo.num_refine > 0
    assert with_lo.score <= without.score
    # with noise, a 2-point line is never the least-squares optimum: LO strictly improves
    assert with_lo.score < without.score
    for result in (with_lo, without):
        angle, offset = line_error(result.model, truth)
        assert angle < 5e-3 and offset < 5e-2


def test_lo_handles_refine_failure():
    class RefineFails(LineEstimator):
        def refine(self, model, inliers):
            super().refine(model, inliers)
            return None

    rng = np.random.default_rng(33)
    points, is_inlier, truth = make_line_data(rng, noise=0.0)
    est = RefineFails(points)
    result = ransac(est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(34))
    assert est.num_refine > 0
    np.testing.assert_array_equal(result.inlier_mask, is_inlier)
    assert line_error(result.model, truth)[0] < 1e-9


def test_lo_never_accepts_a_worse_refinement():
    class RefineWorse(LineEstimator):
        def refine(self, model, inliers):
            super().refine(model, inliers)
            n, c = model
            return n, c + 0.05  # a shifted line: always a worse MSAC score

    rng = np.random.default_rng(35)
    points, _, _ = make_line_data(rng, noise=0.0)
    plain = ransac(LineEstimator(points), RansacOptions(max_error=THRESHOLD, local_optimization=False),
                   np.random.default_rng(36))
    worse = ransac(RefineWorse(points), RansacOptions(max_error=THRESHOLD), np.random.default_rng(36))
    assert worse.score == pytest.approx(plain.score, abs=1e-12)


def test_fused_score_gives_the_same_result():
    rng = np.random.default_rng(37)
    points, is_inlier, _ = make_line_data(rng, noise=0.03)
    plain_est, fused_est = LineEstimator(points), ScoringLineEstimator(points)
    plain = ransac(plain_est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(38))
    fused = ransac(fused_est, RansacOptions(max_error=THRESHOLD), np.random.default_rng(38))
    assert fused_est.num_score > 0
    # residuals are only materialised for models that beat the best (plus LO refits)
    assert fused_est.num_residuals < plain_est.num_residuals
    np.testing.assert_allclose(fused.model[0], plain.model[0], atol=1e-14)
    assert fused.model[1] == pytest.approx(plain.model[1], abs=1e-14)
    np.testing.assert_array_equal(fused.inlier_mask, plain.inlier_mask)
    np.testing.assert_array_equal(fused.inlier_mask, is_inlier)
    assert fused.score == pytest.approx(plain.score, rel=1e-12)
    assert fused.num_iterations == plain.num_iterations


def test_msac_score_identities():
    r = np.array([0.0, 0.05, 0.099, 0.1, 0.5, np.nan, np.inf])
    cost, count = msac_score(r, 0.1)
    expected = 0.0 + 0.05**2 + 0.099**2 + 4 * 0.1**2
    assert cost == pytest.approx(expected, rel=1e-12)
    assert count == 3  # r < tau strictly; NaN and inf are outliers
    assert msac_score(np.zeros(5), 1.0) == (0.0, 5)
    assert msac_score(np.full(5, 3.0), 2.0) == (pytest.approx(20.0), 0)


# ------------------------------------------------------------------------------------------- options


@pytest.mark.parametrize(
    "kwargs",
    [
        {"max_error": 0.0},
        {"max_error": -1.0},
        {"max_error": np.nan},
        {"max_error": np.inf},
        {"max_error": 1.0, "confidence": 0.0},
        {"max_error": 1.0, "confidence": 1.0},
        {"max_error": 1.0, "confidence": 1.5},
        {"max_error": 1.0, "min_iterations": -1},
        {"max_error": 1.0, "max_iterations": 0, "min_iterations": 0},
        {"max_error": 1.0, "min_iterations": 20, "max_iterations": 10},
        {"max_error": 1.0, "min_inlier_ratio": 1.0},
        {"max_error": 1.0, "min_inlier_ratio": -0.1},
    ],
)
def test_options_validation(kwargs):
    with pytest.raises(ValueError, match="RansacOptions"):
        RansacOptions(**kwargs)


def test_options_defaults_are_valid():
    options = RansacOptions(max_error=1.0)
    assert 0 < options.confidence < 1 and options.min_iterations <= options.max_iterations
    RansacOptions(max_error=1.0, min_iterations=0, max_iterations=1)


def test_min_num_inliers_bounds_the_search_before_any_model():
    """A model needs min_num_inliers of the n data: the search never runs longer than
    log(1-p)/log(1-(m/n)^s) samples, also when no sample gives a model at all."""
    from photogram.robust.ransac import MinimalSampler

    rng = np.random.default_rng(31)
    points = rng.uniform(-100, 100, (40, 2))

    class NeverFits(LineEstimator):
        def fit(self, sample):
            super().fit(sample)
            return []

    p = 0.999
    result = ransac(NeverFits(points), RansacOptions(max_error=0.01, confidence=p, min_iterations=0,
                                                     max_iterations=5000, min_num_inliers=20), rng)
    assert result.num_iterations == math.ceil(required_iterations(20 / 40, 2, p))
    # the sampler's blocks and single samples are one stream
    a, b = MinimalSampler(np.random.default_rng(5), 30, 3), MinimalSampler(np.random.default_rng(5), 30, 3)
    rows = np.vstack([a.take(7), a.take(50)])
    a.give_back(len(rows) - 9)
    assert np.array_equal(np.vstack([b() for _ in range(9)]), rows[:9])
    assert np.array_equal(a(), b())
