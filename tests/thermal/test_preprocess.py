"""Contrast preprocessing for detection: formulas, no change to the input, uniform-image detection."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.thermal.preprocess import (
    PREPROCESS_METHODS,
    PreprocessOptions,
    equalise_histogram,
    is_nearly_uniform,
    noise_sigma,
    normalise_minmax,
    preprocess_for_detection,
    sequence_range,
    unsharp_kernel_size,
    unsharp_mask,
    value_range,
)


def _thermal(seed: int = 0, shape=(96, 128), lo: int = 3000, span: int = 600) -> np.ndarray:
    """A smooth 16-bit 'façade' with a few bricks, a hot spot and sensor noise."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]]
    base = lo + span * (0.4 + 0.2 * np.sin(xx / 9.0) * np.cos(yy / 7.0) + 0.1 * ((xx // 16 + yy // 8) % 2))
    base[40:44, 60:64] = lo + span  # a lamp
    return np.clip(base + rng.normal(0, 3, shape), 0, 65535).astype(np.uint16)


def test_normalise_is_the_min_max_formula():
    g = np.array([[3000, 3100], [3200, 3400]], dtype=np.uint16)
    f = normalise_minmax(g, 3000, 3400)
    expected = np.round((g.astype(float) - 3000) / 400 * 255)
    np.testing.assert_array_equal(f, expected.astype(np.uint8))
    assert f.dtype == np.uint8
    f16 = normalise_minmax(g, 3000, 3400, bpp=16)
    assert f16.dtype == np.uint16 and f16.max() == 65535 and f16.min() == 0
    assert not normalise_minmax(np.full((3, 3), 7), 7, 7).any()  # constant: zeros, no division by zero


def test_value_range_extremes_and_percentiles():
    g = np.arange(1000, dtype=np.float64)
    assert value_range(g) == (0.0, 999.0)
    lo, hi = value_range(g, 1.0)
    assert lo == pytest.approx(9.99) and hi == pytest.approx(989.01)


def test_sequence_range_spans_all_images():
    a, b = np.full((4, 4), 10.0), np.full((4, 4), 50.0)
    a[0, 0], b[0, 0] = 5.0, 70.0
    assert sequence_range([a, b]) == (5.0, 70.0)
    opts = PreprocessOptions("normalise", scope="sequence", sequence_range=(5.0, 70.0))
    # one grey level means one value across the sequence
    assert preprocess_for_detection(a, opts)[1, 1] == round((10 - 5) / 65 * 255)
    assert preprocess_for_detection(b, opts)[1, 1] == round((50 - 5) / 65 * 255)
    with pytest.raises(ValueError, match="sequence_range"):
        preprocess_for_detection(a, PreprocessOptions("normalise", scope="sequence"))


def test_equalisation_flattens_the_histogram_on_all_levels():
    rng = np.random.default_rng(1)
    g = (3000 + rng.gamma(2.0, 40.0, (200, 200))).astype(np.uint16)  # skewed, ~600 distinct levels
    e = equalise_histogram(g)
    assert e.min() == 0 and e.max() == 255
    counts = np.bincount(e.ravel() // 32, minlength=8)  # 8 equal-width bands hold ~ equal counts
    assert counts.min() > 0.7 * counts.mean()
    # monotonic: a larger raw value never gets a smaller grey level
    order = np.argsort(g.ravel(), kind="stable")
    assert np.all(np.diff(e.ravel()[order].astype(int)) >= 0)


def test_unsharp_kernel_and_formula():
    assert [unsharp_kernel_size(s) for s in (0.5, 1.0, 1.2, 2.0, 2.6)] == [3, 5, 7, 9, 13]
    flat = np.full((20, 20), 100, dtype=np.uint8)
    np.testing.assert_array_equal(unsharp_mask(flat, 2.0), flat)  # I − I_σ = 0 on a flat image
    step = np.zeros((20, 20), dtype=np.uint8)
    step[:, 10:] = 100
    sharp = unsharp_mask(step, 1.0)
    assert sharp[5, 10] > 100 and sharp[5, 9] == 0  # overshoot on the bright side, clipped on the dark


@pytest.mark.parametrize("method", PREPROCESS_METHODS)
def test_every_method_gives_uint8_and_leaves_the_input_untouched(method):
    g = _thermal()
    before = g.copy()
    out = preprocess_for_detection(g, PreprocessOptions(method))
    assert out.dtype == np.uint8 and out.shape == g.shape
    np.testing.assert_array_equal(g, before)
    if method == "none":
        assert out.max() <= round(3600 / 257)  # 16-bit range scaled: nearly black, no contrast
    else:
        assert int(out.max()) - int(out.min()) > 200


def test_clip_percent_keeps_the_facade_contrast_despite_a_hot_spot():
    g = _thermal()
    exact = preprocess_for_detection(g, PreprocessOptions("normalise", clip_percent=0.0))
    robust = preprocess_for_detection(g, PreprocessOptions("normalise", clip_percent=1.0))
    facade = (slice(0, 30), slice(0, 50))
    assert np.std(robust[facade].astype(float)) > np.std(exact[facade].astype(float))


def test_nearly_uniform_detection():
    rng = np.random.default_rng(2)
    noise_only = (4000 + rng.normal(0, 3, (64, 80))).astype(np.uint16)
    uniform, why = is_nearly_uniform(noise_only)
    assert uniform and "noise sigma" in why
    assert is_nearly_uniform(np.full((10, 10), 3000, dtype=np.uint16))[0]
    textured, why = is_nearly_uniform(_thermal())
    assert not textured, why
    assert noise_sigma(noise_only) == pytest.approx(3.0, rel=0.25)


def test_options_are_checked():
    with pytest.raises(ValueError, match="unknown thermal preprocessing"):
        PreprocessOptions("sharpen")
    with pytest.raises(ValueError, match="scope"):
        PreprocessOptions(scope="all")
