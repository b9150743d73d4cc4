"""Image quality of rendered views: PSNR and SSIM (Wang, Bovik, Sheikh & Simoncelli, "Image quality
assessment: from error visibility to structural similarity", IEEE TIP 2004)."""

from __future__ import annotations

import math

import numpy as np

from photogram.radiance import require_torch

torch = require_torch()
F = torch.nn.functional

__all__ = ["mse_to_psnr", "psnr", "ssim"]


def mse_to_psnr(mse: float) -> float:
    """PSNR in dB of a mean squared error of values in [0, 1]: −10 log₁₀(MSE) (inf for 0)."""
    return float("inf") if mse <= 0 else -10.0 * math.log10(mse)


def psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """PSNR (dB) of two (H, W[, C]) images with values in [0, 1]."""
    a, b = np.asarray(image, dtype=np.float64), np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"psnr: shapes differ, {a.shape} vs {b.shape}")
    return mse_to_psnr(float(np.mean((a - b) ** 2)))


def ssim(image: np.ndarray, reference: np.ndarray, window: int = 11, sigma: float = 1.5) -> float:
    """Mean SSIM of two (H, W[, C]) images in [0, 1] (data range 1), per channel then averaged.

    Wang et al. 2004 eq. 13 with their constants K₁ = 0.01, K₂ = 0.03 and an 11×11 Gaussian window of
    σ = 1.5, statistics over 'valid' windows only (no padding), as their reference code and the NeRF
    evaluations (tf.image.ssim) compute it.

    Raises:
        ValueError: different shapes, or an image smaller than the window.
    """
    a, b = np.asarray(image, dtype=np.float64), np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"ssim: shapes differ, {a.shape} vs {b.shape}")
    if a.ndim == 2:
        a, b = a[..., None], b[..., None]
    if min(a.shape[:2]) < window:
        raise ValueError(f"ssim: image {a.shape[:2]} smaller than the {window}x{window} window")
    x = torch.from_numpy(np.ascontiguousarray(a.transpose(2, 0, 1)))[:, None]  # (C, 1, H, W)
    y = torch.from_numpy(np.ascontiguousarray(b.transpose(2, 0, 1)))[:, None]
    g = torch.exp(-((torch.arange(window, dtype=torch.float64) - (window - 1) / 2) ** 2) / (2 * sigma**2))
    g = g / g.sum()
    kernel = (g[:, None] * g[None, :])[None, None]

    def blur(z):
        return F.conv2d(z, kernel)

    mu_x, mu_y = blur(x), blur(y)
    sxx = blur(x * x) - mu_x**2
    syy = blur(y * y) - mu_y**2
    sxy = blur(x * y) - mu_x * mu_y
    c1, c2 = 0.01**2, 0.03**2
    s = ((2 * mu_x * mu_y + c1) * (2 * sxy + c2)) / ((mu_x**2 + mu_y**2 + c1) * (sxx + syy + c2))
    return float(s.mean())
