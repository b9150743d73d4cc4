"""GPS priors in bundle adjustment and robust Sim3 georegistration: the model lands in the GPS frame,
the priors (not one camera) fix the gauge, and one image 100 m off is down-weighted and reported."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.ba.priors import sqrt_information, sqrt_information_batch
from photogram.ba.reconstruction import adjust_reconstruction
from photogram.ba.solver import BundleOptions
from photogram.geometry.rigid import Sim3
from photogram.geometry.rotation import so3_exp
from photogram.georef import (
    align_to_priors,
    camera_centres,
    prior_residuals,
    priors_apply,
    priors_constrain,
    robust_sim3,
)

from .conftest import gps_priors, scrambled


def adjust_with_gps(rec, priors, options, **kwargs):
    """What the mapper's global adjustment does with GPS priors that constrain the model
    (:meth:`photogram.sfm.mapper.IncrementalMapper.adjust_global`): a robust Sim3 onto them, then
    bundle adjustment with their prior residuals."""
    assert priors_apply(rec, priors) and align_to_priors(rec, priors) is not None
    return adjust_reconstruction(rec, options, position_priors=priors, **kwargs)


def test_sqrt_information_batch_matches_single():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(5, 3, 3))
    cov = A @ np.swapaxes(A, 1, 2) + 0.1 * np.eye(3)
    L = sqrt_information_batch(cov)
    for k in range(5):
        np.testing.assert_allclose(L[k], sqrt_information(cov[k]), atol=1e-10)
        np.testing.assert_allclose(L[k].T @ L[k], np.linalg.inv(cov[k]), atol=1e-8)


def test_robust_sim3_ignores_an_outlier():
    rng = np.random.default_rng(1)
    src = rng.uniform(-50, 50, size=(40, 3))
    truth = Sim3(2.5, so3_exp(np.array([0.1, 0.2, -0.3])), np.array([100.0, -20.0, 5.0]))
    dst = truth.apply(src) + rng.normal(0, 0.5, size=src.shape)
    dst[7] += [100.0, 0, 0]
    sim, inliers = robust_sim3(src, dst, sigmas=np.array([0.5, 0.5, 0.5]))
    assert not inliers[7] and inliers.sum() >= 36
    assert abs(sim.scale - 2.5) < 0.01
    assert np.max(np.linalg.norm(sim.apply(src) - truth.apply(src), axis=1)) < 1.0


def test_collinear_priors_do_not_constrain():
    line = np.column_stack([np.arange(10) * 10.0, np.zeros(10), np.full(10, 80.0)])
    assert not priors_constrain(line, np.full((10, 3), 2.0))
    grid = np.vstack([line, line + np.array([0.0, 40.0, 0.0])])
    assert priors_constrain(grid, np.full((20, 3), 2.0))


def test_gps_priors_georeference_and_downweight_an_outlier(block):
    truth, centres = block
    rng = np.random.default_rng(11)
    priors, _ = gps_priors(rng, centres, outlier=4)
    rec = scrambled(truth)
    summary = adjust_with_gps(rec, priors, BundleOptions(max_iterations=30), refine_focal=False, refine_extra=False)
    assert summary.final_cost < summary.initial_cost
    est = camera_centres(rec, range(1, len(centres) + 1))
    errors = np.linalg.norm(est - centres, axis=1)
    # 15 images, σ = 2 / 4 m: the frame is good to about a metre, and the outlier pulls nothing
    assert np.median(errors) < 2.5, errors
    assert errors[4] < 3.0, errors[4]
    res = prior_residuals(rec, priors, priors.loss)
    assert res.outliers == ["img004.jpg"]
    k = res.names.index("img004.jpg")
    assert res.weights[k] < 0.01 and np.all(np.delete(res.weights, k) > 0.3)
    assert 95.0 < np.linalg.norm(res.residuals[k]) < 105.0


def test_mixed_priors_only_where_present(block):
    truth, centres = block
    rng = np.random.default_rng(5)
    priors, _ = gps_priors(rng, centres)
    keep = np.arange(len(centres)) % 3 != 0  # a third of the images have no GPS
    from photogram.geo import PositionPriors

    partial = PositionPriors(priors.image_ids[keep], priors.centers[keep], priors.covariances[keep])
    rec = scrambled(truth)
    adjust_with_gps(rec, partial, BundleOptions(max_iterations=30), refine_focal=False, refine_extra=False)
    est = camera_centres(rec, range(1, len(centres) + 1))
    assert np.median(np.linalg.norm(est - centres, axis=1)) < 3.0
    res = prior_residuals(rec, partial)
    assert len(res.names) == int(keep.sum())


def test_align_to_priors_is_a_similarity(block):
    truth, centres = block
    priors, _ = gps_priors(np.random.default_rng(2), centres, sigma=(0.01, 0.01, 0.01))
    rec = scrambled(truth)
    sim = align_to_priors(rec, priors)
    assert sim is not None
    np.testing.assert_allclose(camera_centres(rec, range(1, len(centres) + 1)), centres, atol=0.05)
    # image projections unchanged by the similarity
    before = scrambled(truth).reprojection_errors()
    np.testing.assert_allclose(rec.reprojection_errors(), before, atol=1e-6)


@pytest.mark.parametrize("n", [3])
def test_robust_sim3_minimal(n):
    src = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    sim, inl = robust_sim3(src, src * 2 + 1)
    assert inl.all() and abs(sim.scale - 2) < 1e-9


def test_priors_in_ba_beat_a_sim3_to_gps_on_average(block):
    """Over GPS noise realisations (σ 2/2/4 m), adjusting with the priors (their anisotropic covariance,
    robust loss) puts the cameras closer to the truth than a robust Sim3 of the vision-only model onto
    the same GPS, on average: the maximum-likelihood use of the priors, not luck of one draw."""
    import copy

    truth, centres = block
    base = scrambled(truth)
    adjust_reconstruction(base, BundleOptions(max_iterations=20), refine_focal=False, refine_extra=False)
    ids = range(1, len(centres) + 1)
    with_priors, with_sim3 = [], []
    for trial in range(12):
        priors, _ = gps_priors(np.random.default_rng(100 + trial), centres)
        rec = copy.deepcopy(base)
        align_to_priors(rec, priors)
        with_sim3.append(np.sqrt(np.mean(np.sum((camera_centres(rec, ids) - centres) ** 2, axis=1))))
        rec = copy.deepcopy(base)
        adjust_with_gps(rec, priors, BundleOptions(max_iterations=20), refine_focal=False, refine_extra=False)
        with_priors.append(np.sqrt(np.mean(np.sum((camera_centres(rec, ids) - centres) ** 2, axis=1))))
    print(f"\nmean camera centre RMSE over 12 GPS draws ({len(centres)} images): {np.mean(with_priors):.3f} m with GPS "
          f"priors in BA, {np.mean(with_sim3):.3f} m with a Sim3 to GPS")
    assert np.mean(with_priors) < np.mean(with_sim3)
    assert np.mean(with_priors) < 2.5  # sqrt(2² + 2² + 4²) / sqrt(15) ≈ 1.3 m for the frame, plus its rotation


def test_georeference_models_and_summary(block):
    from photogram.georef import georeference_models, georeference_summary

    truth, centres = block
    priors, _ = gps_priors(np.random.default_rng(4), centres, outlier=2)
    rec = scrambled(truth)
    [(how, res)] = georeference_models([rec], priors, adjusted_with_priors=False)
    assert how == "Sim3 to GPS (robust)" and res.outliers == ["img002.jpg"]
    assert np.median(np.linalg.norm(camera_centres(rec, range(1, 16)) - centres, axis=1)) < 3.0
    doc = georeference_summary([(how, res)], None)
    assert doc["images_with_gps"] == 15 and doc["gps_outliers"].startswith("img002.jpg (")
    line = np.column_stack([np.arange(5) * 10.0, np.zeros(5), np.zeros(5)])
    from photogram.geo import PositionPriors

    flat = PositionPriors(np.arange(1, 6), line, np.repeat(np.eye(3)[None], 5, 0))
    [(how, res)] = georeference_models([scrambled(truth)], flat, adjusted_with_priors=True)
    assert how.startswith("not georeferenced") and res is None
