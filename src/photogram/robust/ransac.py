"""One generic robust estimator: RANSAC with MSAC scoring and local optimisation (LO-RANSAC).

Every robust model fit in photogram (fundamental, essential, homography, absolute pose, projective
resection, auto-calibration over views, ...) goes through :func:`ransac` with an object that follows
the small :class:`Estimator` protocol. The estimator owns its data; the engine only sees indices.

Algorithm (Fischler & Bolles 1981; Torr & Zisserman, MLESAC/MSAC, CVIU 2000; Chum, Matas & Kittler,
"Locally optimized RANSAC", DAGM 2003; Lebeda, Matas & Chum, "Fixing the locally optimized RANSAC",
BMVC 2012):

1. draw a minimal sample with the seeded generator, fit zero or more models to it;
2. score each model by the MSAC cost  Σ min(rᵢ², τ²)  (lower is better; τ = ``max_error``);
3. when a model beats the best so far, locally optimise it: refit on its inliers (the estimator's
   non-minimal ``refine``) and repeat while the score improves;
4. stop after N = log(1 − p) / log(1 − wˢ) iterations, with w the best inlier ratio so far, s the
   sample size and p the confidence, clamped to [min_iterations, max_iterations]. w never drops
   below ``min_inlier_ratio`` nor below ``min_num_inliers / n``: a model that explains fewer data is
   rejected by the caller anyway, so searching longer for one cannot change the outcome (with
   probability p an all-inlier sample of any acceptable model has been drawn by then). On the
   small, mostly hopeless pairs of an exhaustive matching (15–40 matches) this bound is what ends
   the search, long before the generic 0.25 floor would.

Steps 1–2 are the hot loop. An estimator with a compiled ``search`` (:class:`SearchingEstimator`)
runs them for a whole block of samples in one call and comes back only with a model that beats the
best score (O(log N) times per run), so the Python engine costs nothing per iteration; the samples
and the visiting order are the same as one ``fit`` + ``score`` call per sample, and so is the result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np

ModelT = TypeVar("ModelT")


@runtime_checkable
class Estimator(Protocol[ModelT]):
    """What the engine needs from a model estimator.

    Attributes:
        sample_size: size of a minimal sample.
        num_data: number of data items (correspondences, points...).
    """

    sample_size: int
    num_data: int

    def fit(self, sample: np.ndarray) -> Sequence[ModelT]:
        """Models (zero or more) fitted to the data items at the (sample_size,) indices ``sample``.
        Return an empty sequence for a degenerate sample."""
        ...

    def residuals(self, model: ModelT) -> np.ndarray:
        """(num_data,) non-negative residuals of all data, in the units of ``max_error``.
        NaN or inf count as outliers."""
        ...


@runtime_checkable
class ScoringEstimator(Estimator[ModelT], Protocol[ModelT]):
    """An estimator with a fused scorer (e.g. numba) that avoids materialising the residuals."""

    def score(self, model: ModelT, max_error: float) -> tuple[float, int]:
        """(MSAC cost Σ min(r², τ²), inlier count) of ``model``; must equal :func:`msac_score` of
        ``residuals(model)``."""
        ...


@runtime_checkable
class SearchingEstimator(Estimator[ModelT], Protocol[ModelT]):
    """An estimator whose hypothesise-and-verify loop is compiled (numba): minimal fits and MSAC
    scores of a block of samples in one call."""

    def search(self, samples: np.ndarray, row: int, index: int, best_score: float,
               max_error: float) -> tuple[int, int, ModelT | None, float, int]:
        """Fit the (B, sample_size) minimal ``samples`` from row ``row`` on (in row ``row``, from the
        model at position ``index`` on), score every model, and stop at the first whose MSAC cost is
        below ``best_score``.

        Returns:
            (its row, its position in that row, the model, its MSAC cost, its inlier count), where
            position + 1 resumes after it; (B, 0, None, inf, 0) when no model of the block beats
            ``best_score``. A row's models must be those of ``fit`` in the same order (positions may
            skip numbers), and each cost that of ``score``.
        """
        ...


@runtime_checkable
class RefinableEstimator(Estimator[ModelT], Protocol[ModelT]):
    """An estimator that can also fit a model to many data (least squares or nonlinear refinement)."""

    def refine(self, model: ModelT, inliers: np.ndarray) -> ModelT | None:
        """A model fitted to the data at the (K,) indices ``inliers``, starting from ``model``; None
        when the fit fails."""
        ...


@dataclass(frozen=True)
class RansacOptions:
    """Options of :func:`ransac`.

    Attributes:
        max_error: inlier threshold τ, in the units of the estimator's residuals (e.g. pixels).
        confidence: probability p of drawing at least one all-inlier sample.
        min_iterations: iterations always run (guards against a lucky early stop).
        max_iterations: hard cap on the number of samples drawn.
        local_optimization: run LO on each new best model (needs ``refine`` on the estimator).
        max_lo_steps: refits per local optimisation.
        min_inlier_ratio: the iteration bound never assumes a lower inlier ratio than this, so a
            hopeless problem stops after log(1-p)/log(1-min_inlier_ratioˢ) samples instead of the cap.
        min_num_inliers: the fewest inliers the caller accepts in a model (0: any); the iteration
            bound never assumes fewer inliers than this either (see the module docstring), also
            before the first model is found.
    """

    max_error: float
    confidence: float = 0.9999
    min_iterations: int = 50
    max_iterations: int = 10_000
    local_optimization: bool = True
    max_lo_steps: int = 10
    min_inlier_ratio: float = 0.0
    min_num_inliers: int = 0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.max_error) and self.max_error > 0):
            raise ValueError(f"RansacOptions.max_error must be positive, got {self.max_error}")
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"RansacOptions.confidence must be in (0, 1), got {self.confidence}")
        if self.min_iterations < 0 or self.max_iterations < 1 or self.min_iterations > self.max_iterations:
            raise ValueError(f"RansacOptions: need 0 <= min_iterations <= max_iterations, got "
                             f"{self.min_iterations}, {self.max_iterations}")
        if not 0.0 <= self.min_inlier_ratio < 1.0:
            raise ValueError(f"RansacOptions.min_inlier_ratio must be in [0, 1), got {self.min_inlier_ratio}")
        if self.min_num_inliers < 0:
            raise ValueError(f"RansacOptions.min_num_inliers must be non-negative, got {self.min_num_inliers}")


@dataclass
class RansacResult(Generic[ModelT]):
    """Outcome of :func:`ransac`.

    Attributes:
        model: the best model, or None when no model was found.
        inlier_mask: (num_data,) bool, residual < max_error for the best model.
        score: MSAC cost of the best model (inf when none).
        num_iterations: samples drawn.
        message: why no model was found, empty on success.
    """

    model: ModelT | None
    inlier_mask: np.ndarray
    score: float
    num_iterations: int
    message: str = ""

    @property
    def success(self) -> bool:
        return self.model is not None

    @property
    def num_inliers(self) -> int:
        return int(np.count_nonzero(self.inlier_mask))

    @property
    def inlier_ratio(self) -> float:
        n = self.inlier_mask.size
        return self.num_inliers / n if n else 0.0


def required_iterations(inlier_ratio: float, sample_size: int, confidence: float) -> float:
    """N = log(1 − p) / log(1 − wˢ): samples needed to draw one all-inlier sample with probability p."""
    if inlier_ratio <= 0.0:
        return math.inf
    good_sample = inlier_ratio**sample_size
    if good_sample >= 1.0:
        return 0.0
    return math.log(1.0 - confidence) / math.log1p(-good_sample)


def msac_score(residuals: np.ndarray, max_error: float) -> tuple[float, int]:
    """MSAC cost Σ min(r², τ²) (NaN counts as τ²) and the inlier count (r < τ)."""
    r2 = residuals * residuals
    t2 = max_error * max_error
    return float(np.fmin(r2, t2).sum()), int(np.count_nonzero(r2 < t2))


class MinimalSampler:
    """Uniform minimal samples of distinct indices in [0, num_data), drawn in blocks.

    Blocks of candidate rows come from one ``Generator.integers`` call and rows with a repeated index
    are rejected, which is many times cheaper per sample than ``Generator.choice`` for the small
    samples of minimal solvers. Small populations (fewer than 4 × sample_size, where most candidate
    rows would repeat an index) take the first sample_size columns of the argsort of a block of
    uniform keys instead (a uniformly random ordered subset per row). Samples come one at a time
    (``sampler()``) or as blocks of rows of the same stream (:meth:`take`, :meth:`give_back`).
    """

    def __init__(self, rng: np.random.Generator, num_data: int, sample_size: int, block: int = 64) -> None:
        self.rng, self.num_data, self.sample_size, self.block = rng, num_data, sample_size, block
        self._rows = np.zeros((0, sample_size), dtype=np.int64)
        self._next = 0

    def _refill(self) -> None:
        if self.num_data < 4 * self.sample_size:
            keys = self.rng.random((self.block, self.num_data))
            self._rows = np.ascontiguousarray(np.argsort(keys, axis=1)[:, :self.sample_size], dtype=np.int64)
        else:
            candidates = self.rng.integers(0, self.num_data, size=(self.block, self.sample_size))
            ordered = np.sort(candidates, axis=1)
            distinct = np.all(ordered[:, 1:] != ordered[:, :-1], axis=1)
            self._rows = np.ascontiguousarray(candidates[distinct], dtype=np.int64)
        self._next = 0

    def __call__(self) -> np.ndarray:
        return self.take(1)[0]

    def take(self, count: int) -> np.ndarray:
        """(k, sample_size) int64 rows, 1 ≤ k ≤ count: the next samples of the stream, at most those
        already drawn (a new block is drawn only when none is left, as for single samples)."""
        while self._next >= len(self._rows):
            self._refill()
        rows = self._rows[self._next:self._next + max(int(count), 1)]
        self._next += len(rows)
        return rows

    def give_back(self, count: int) -> None:
        """Return the last ``count`` rows of the latest :meth:`take` to the stream (they come next)."""
        self._next -= int(count)


def ransac(estimator: Estimator[ModelT], options: RansacOptions, rng: np.random.Generator) -> RansacResult[ModelT]:
    """Robustly fit a model with LO-MSAC (see the module docstring).

    Args:
        estimator: the model's :class:`Estimator` (a :class:`RefinableEstimator` enables LO; a
            :class:`SearchingEstimator` runs the sampling loop compiled, with the same result).
        options: thresholds and iteration limits.
        rng: the seeded random generator; the same seed gives the same result.
    Returns:
        A :class:`RansacResult`; ``model`` is None with a ``message`` when there are fewer data than
        a minimal sample or no sample gave a model with at least ``sample_size`` inliers.
    """
    num_data = int(estimator.num_data)
    sample_size = int(estimator.sample_size)
    empty = np.zeros(num_data, dtype=bool)
    if num_data < sample_size:
        return RansacResult(None, empty, math.inf, 0,
                            f"{num_data} data items, fewer than the minimal sample of {sample_size}")
    can_refine = options.local_optimization and callable(getattr(estimator, "refine", None))
    fused_score = getattr(estimator, "score", None)
    search = getattr(estimator, "search", None)
    t2 = options.max_error**2
    # the inlier ratio the iteration bound never goes below (module docstring, step 4)
    ratio_floor = max(options.min_inlier_ratio, min(options.min_num_inliers / num_data, 1.0))

    best_model: Any = None
    best_score = math.inf
    best_inliers = 0
    best_residuals: np.ndarray | None = None
    needed = (required_iterations(ratio_floor, sample_size, options.confidence) if options.min_num_inliers > 0
              else float(options.max_iterations))
    draw_sample = MinimalSampler(rng, num_data, sample_size)

    def accept(model: Any, score: float, num_inliers: int, residuals: np.ndarray | None) -> None:
        """A model that beats the best: local optimisation, then the new best and iteration bound."""
        nonlocal best_model, best_score, best_inliers, best_residuals, needed
        if residuals is None:
            residuals = estimator.residuals(model)
        if can_refine and num_inliers > sample_size:
            model, residuals, score, num_inliers = _local_optimization(
                estimator, model, residuals, score, num_inliers, options)
        best_model, best_score, best_inliers, best_residuals = model, score, num_inliers, residuals
        needed = required_iterations(max(best_inliers / num_data, ratio_floor), sample_size, options.confidence)

    def limit() -> int:
        """Samples the loop ``while iteration < max_iterations and (iteration < min_iterations or
        iteration < needed)`` draws in all."""
        bound = options.max_iterations if math.isinf(needed) else min(math.ceil(needed), options.max_iterations)
        return min(options.max_iterations, max(options.min_iterations, bound))

    iteration = 0
    if search is not None:
        while iteration < limit():
            block = draw_sample.take(limit() - iteration)
            row, index, stop = 0, 0, len(block)
            while row < stop:
                row, index, model, score, num_inliers = search(block[:stop], row, index, best_score,
                                                               options.max_error)
                if model is None:
                    break
                accept(model, score, num_inliers, None)
                index += 1  # the rest of this sample's models come next, then the samples still allowed
                stop = max(row + 1, min(stop, limit() - iteration))
            iteration += stop
            draw_sample.give_back(len(block) - stop)
    else:
        while iteration < limit():
            iteration += 1
            sample = draw_sample()
            for model in estimator.fit(sample):
                if fused_score is not None:
                    score, num_inliers = fused_score(model, options.max_error)
                    if score >= best_score:
                        continue
                    residuals = None
                else:
                    residuals = estimator.residuals(model)
                    score, num_inliers = msac_score(residuals, options.max_error)
                    if score >= best_score:
                        continue
                accept(model, score, num_inliers, residuals)

    if best_model is None or best_inliers < sample_size:
        return RansacResult(None, empty, math.inf, iteration,
                            f"no model with at least {sample_size} inliers after {iteration} samples")
    assert best_residuals is not None
    inlier_mask = best_residuals * best_residuals < t2
    return RansacResult(best_model, inlier_mask, best_score, iteration)


def _local_optimization(estimator: Any, model: Any, residuals: np.ndarray, score: float, num_inliers: int,
                        options: RansacOptions) -> tuple[Any, np.ndarray, float, int]:
    """Iterated refit on the inliers while the MSAC score improves (LO-RANSAC, Chum et al. 2003)."""
    t2 = options.max_error**2
    for _ in range(options.max_lo_steps):
        inliers = np.flatnonzero(residuals * residuals < t2)
        if inliers.size <= estimator.sample_size:
            break
        refined = estimator.refine(model, inliers)
        if refined is None:
            break
        refined_residuals = estimator.residuals(refined)
        refined_score, refined_inliers = msac_score(refined_residuals, options.max_error)
        if refined_score >= score * (1.0 - 1e-4):  # under 0.01 % better: converged
            if refined_score < score:
                model, residuals, score, num_inliers = refined, refined_residuals, refined_score, refined_inliers
            break
        model, residuals, score, num_inliers = refined, refined_residuals, refined_score, refined_inliers
    return model, residuals, score, num_inliers
