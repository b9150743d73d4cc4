"""PSNR and SSIM (Wang et al. 2004)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

from photogram.radiance.metrics import psnr, ssim


def test_psnr_of_a_known_error() -> None:
    a = np.zeros((8, 8, 3))
    assert psnr(a + 0.1, a) == pytest.approx(20.0)
    assert math.isinf(psnr(a, a))


def test_ssim_identity_noise_and_shape_checks() -> None:
    rng = np.random.default_rng(0)
    img = rng.random((40, 40, 3))
    assert ssim(img, img) == pytest.approx(1.0)
    noisy = np.clip(img + rng.normal(0, 0.1, img.shape), 0, 1)
    worse = np.clip(img + rng.normal(0, 0.3, img.shape), 0, 1)
    assert 0 < ssim(worse, img) < ssim(noisy, img) < 1
    assert ssim(noisy, img) == pytest.approx(ssim(img, noisy))
    # a constant image against itself shifted: only the luminance term, (2 mu1 mu2 + C1) / (mu1^2 + mu2^2 + C1)
    c1 = 0.01**2
    flat = np.full((20, 20), 0.4)
    assert ssim(flat + 0.2, flat) == pytest.approx((2 * 0.4 * 0.6 + c1) / (0.4**2 + 0.6**2 + c1))
    with pytest.raises(ValueError, match="shapes differ"):
        ssim(img, img[:30])
