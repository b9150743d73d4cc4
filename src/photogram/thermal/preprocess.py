"""Contrast preprocessing of thermal images for feature DETECTION only.

Thermal images (microbolometer, 14/16-bit raw counts) have a narrow, image-dependent range of
values, little contrast and little high-frequency content; a detector that expects an 8-bit image
sees almost nothing after a plain depth conversion. The functions here map a radiometric image to
an 8-bit detection image. They never modify their input, and the temperature sampling
(:mod:`photogram.thermal.temperatures`) reads the original file, so no value written to the model
depends on the preprocessing.

Methods (:class:`PreprocessOptions.method`):

- ``none``: the value range of the data type mapped linearly to 0..255 (16-bit: g / 257), i.e. no
  contrast adaptation at all (8-bit images pass unchanged).
- ``normalise``: min–max normalisation to the full 8-bit range,
  f = (g − g_min) / (g_max − g_min) · (2^bpp − 1), with g_min, g_max of the image or of the whole
  sequence (``scope``), optionally the ``clip_percent`` / 100 − ``clip_percent`` percentiles instead
  of the extremes (a single hot lamp or cold sky pixel otherwise squeezes the façade into a few grey
  levels).
- ``equalise``: global histogram equalisation on the full-depth values (the empirical CDF, so no
  grey level is lost to an 8-bit quantisation before equalising; Gonzalez & Woods §3.3.1).
- ``clahe``: contrast-limited adaptive histogram equalisation (Zuiderveld, Graphics Gems IV, 1994;
  OpenCV's implementation) of the normalised image.
- ``unsharp``: unsharp masking of the normalised image, I + a·(I − I_σ), I_σ Gaussian-blurred with
  a kernel of 2⌈2σ⌉ + 1 pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = [
    "PREPROCESS_METHODS",
    "PreprocessOptions",
    "clahe",
    "equalise_histogram",
    "gray_values",
    "is_nearly_uniform",
    "noise_sigma",
    "normalise_minmax",
    "preprocess_for_detection",
    "sequence_range",
    "unsharp_kernel_size",
    "unsharp_mask",
    "value_range",
]

PREPROCESS_METHODS = ("none", "normalise", "equalise", "clahe", "unsharp")


@dataclass(frozen=True)
class PreprocessOptions:
    """How a thermal image becomes the 8-bit detection image (see the module docstring).

    Attributes:
        method: one of :data:`PREPROCESS_METHODS` (default "clahe": local contrast, the pipeline's
            choice for thermal detection).
        scope: "image" (g_min, g_max of each image) or "sequence" (of all images, ``sequence_range``).
        clip_percent: percentile clipped at each end when finding g_min, g_max (0: the true extremes,
            the formula of the issue; 0.5 default: robust to a few hot/cold outlier pixels).
        sequence_range: (g_min, g_max) of the whole sequence, filled in by the features stage when
            ``scope`` is "sequence" (:func:`sequence_range`).
        clahe_clip_limit, clahe_tiles: OpenCV CLAHE clip limit and tile grid (tiles per side).
        unsharp_sigma: Gaussian sigma of unsharp masking (pixels); kernel 2⌈2σ⌉ + 1.
        unsharp_amount: a in I + a·(I − I_σ) (1 in the issue's formula).
        min_contrast_to_noise: an image whose robust range (p99 − p1) is below this many times its
            noise sigma is "nearly uniform" (:func:`is_nearly_uniform`): warned about, not described.
    """

    method: str = "clahe"
    scope: str = "image"
    clip_percent: float = 0.5
    sequence_range: tuple[float, float] | None = None
    clahe_clip_limit: float = 2.0
    clahe_tiles: int = 8
    unsharp_sigma: float = 2.0
    unsharp_amount: float = 1.0
    min_contrast_to_noise: float = 8.0

    def __post_init__(self) -> None:
        if self.method not in PREPROCESS_METHODS:
            raise ValueError(f"unknown thermal preprocessing {self.method!r}; use one of "
                             + ", ".join(PREPROCESS_METHODS))
        if self.scope not in ("image", "sequence"):
            raise ValueError(f"preprocessing scope must be 'image' or 'sequence', got {self.scope!r}")
        if not 0.0 <= self.clip_percent < 50.0:
            raise ValueError(f"clip_percent must be in [0, 50), got {self.clip_percent}")
        if self.unsharp_sigma <= 0:
            raise ValueError(f"unsharp_sigma must be positive, got {self.unsharp_sigma}")


def gray_values(image: np.ndarray) -> np.ndarray:
    """(H, W) single-channel view of an image: (H, W) as is, (H, W, 3|4) BGR(A) converted to grey
    (in its own depth), (H, W, 1) squeezed. Values are never rescaled here."""
    img = np.asarray(image)
    if img.ndim == 3:
        if img.shape[2] == 1:
            return img[:, :, 0]
        if img.shape[2] in (3, 4):
            return cv2.cvtColor(np.ascontiguousarray(img[:, :, :3]), cv2.COLOR_BGR2GRAY)
    if img.ndim != 2:
        raise ValueError(f"expected a (H, W) or (H, W, C) image, got shape {img.shape}")
    return img


def value_range(image: np.ndarray, clip_percent: float = 0.0) -> tuple[float, float]:
    """(g_min, g_max) of the finite values of an image: the extremes, or the ``clip_percent`` and
    100 − ``clip_percent`` percentiles."""
    g = np.asarray(image, dtype=np.float64)
    g = g[np.isfinite(g)]
    if g.size == 0:
        return 0.0, 0.0
    if clip_percent > 0:
        lo, hi = np.percentile(g, [clip_percent, 100.0 - clip_percent])
        return float(lo), float(hi)
    return float(g.min()), float(g.max())


def sequence_range(images: Sequence[np.ndarray], clip_percent: float = 0.0) -> tuple[float, float]:
    """(g_min, g_max) over a whole sequence: the minimum of the images' lower bounds and the maximum
    of their upper bounds (each from :func:`value_range`), for per-sequence normalisation, which
    keeps one grey level meaning one temperature across the images."""
    ranges = np.array([value_range(gray_values(im), clip_percent) for im in images], dtype=np.float64)
    if ranges.size == 0:
        raise ValueError("sequence_range needs at least one image")
    return float(ranges[:, 0].min()), float(ranges[:, 1].max())


def normalise_minmax(image: np.ndarray, g_min: float, g_max: float, bpp: int = 8) -> np.ndarray:
    """f = (g − g_min) / (g_max − g_min) · (2^bpp − 1), clipped to 0..2^bpp − 1 and rounded.

    Args:
        image: (H, W) values of any numeric dtype.
        g_min, g_max: the range mapped to 0 and 2^bpp − 1.
        bpp: output bits per pixel, 8 (uint8) or 16 (uint16).
    Returns:
        (H, W) uint8 or uint16; all zeros when g_max <= g_min (a constant image). NaN -> 0.
    """
    if bpp not in (8, 16):
        raise ValueError(f"bpp must be 8 or 16, got {bpp}")
    top = float(2**bpp - 1)
    g = np.asarray(image, dtype=np.float64)
    if not (np.isfinite(g_min) and np.isfinite(g_max)) or g_max <= g_min:
        return np.zeros(g.shape, dtype=np.uint8 if bpp == 8 else np.uint16)
    f = (g - g_min) / (g_max - g_min) * top
    f = np.clip(np.nan_to_num(f, nan=0.0), 0.0, top)
    return np.round(f).astype(np.uint8 if bpp == 8 else np.uint16)


def equalise_histogram(image: np.ndarray) -> np.ndarray:
    """Global histogram equalisation of the full-depth values to 8 bits.

    Each distinct value v maps to round(255 · (CDF(v) − CDF(v_min)) / (N − CDF(v_min))), the
    classic rule (Gonzalez & Woods §3.3.1) with the empirical CDF of the image's own values, so a
    16-bit image is equalised on all its levels, not on an 8-bit quantisation of them.

    Args:
        image: (H, W) values, any numeric dtype (NaN pixels map to 0).
    Returns:
        (H, W) uint8.
    """
    g = np.asarray(image, dtype=np.float64)
    finite = np.isfinite(g)
    values = g[finite]
    out = np.zeros(g.shape, dtype=np.uint8)
    if values.size == 0:
        return out
    levels, inverse, counts = np.unique(values, return_inverse=True, return_counts=True)
    if len(levels) == 1:
        return out
    cdf = np.cumsum(counts)
    lut = np.round(255.0 * (cdf - cdf[0]) / max(cdf[-1] - cdf[0], 1)).astype(np.uint8)
    out[finite] = lut[inverse.reshape(-1)]
    return out


def clahe(image8: np.ndarray, clip_limit: float = 2.0, tiles: int = 8) -> np.ndarray:
    """Contrast-limited adaptive histogram equalisation (OpenCV) of an 8-bit image.

    Args:
        image8: (H, W) uint8.
        clip_limit: histogram clip limit (OpenCV's, relative to the mean bin count).
        tiles: tiles per image side.
    Returns:
        (H, W) uint8.
    """
    img = np.asarray(image8)
    if img.dtype != np.uint8 or img.ndim != 2:
        raise ValueError(f"clahe expects a (H, W) uint8 image, got {img.dtype} {img.shape}")
    return cv2.createCLAHE(clipLimit=float(clip_limit), tileGridSize=(int(tiles), int(tiles))).apply(img)


def unsharp_kernel_size(sigma: float) -> int:
    """The Gaussian kernel width of unsharp masking, 2⌈2σ⌉ + 1 pixels (odd)."""
    return 2 * math.ceil(2.0 * sigma) + 1


def unsharp_mask(image8: np.ndarray, sigma: float = 2.0, amount: float = 1.0) -> np.ndarray:
    """Unsharp masking I + a·(I − I_σ) of an 8-bit image, I_σ a Gaussian blur of sigma ``sigma``
    with a 2⌈2σ⌉ + 1 kernel (:func:`unsharp_kernel_size`); clipped to 0..255.

    Args:
        image8: (H, W) uint8.
        sigma: Gaussian sigma, pixels.
        amount: a (1: the plain I + (I − I_σ)).
    Returns:
        (H, W) uint8.
    """
    img = np.asarray(image8, dtype=np.float32)
    k = unsharp_kernel_size(sigma)
    blurred = cv2.GaussianBlur(img, (k, k), sigmaX=float(sigma), sigmaY=float(sigma),
                               borderType=cv2.BORDER_REFLECT_101)
    out = img + float(amount) * (img - blurred)
    return np.round(np.clip(out, 0.0, 255.0)).astype(np.uint8)


def noise_sigma(image: np.ndarray) -> float:
    """Robust estimate of the per-pixel noise sigma of an image (its own units): the MAD of the
    horizontal neighbour differences, 1.4826 · MAD / √2 (the differences of two independent
    noisy pixels have √2 sigma; the MAD ignores edges, which are few)."""
    g = np.asarray(image, dtype=np.float64)
    if g.ndim != 2 or g.shape[1] < 2:
        return 0.0
    d = np.diff(g, axis=1).ravel()
    d = d[np.isfinite(d)]
    if d.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def is_nearly_uniform(image: np.ndarray, min_contrast_to_noise: float = 8.0) -> tuple[bool, str]:
    """Whether an image is (nearly) uniform: its robust range p99 − p1 is below
    ``min_contrast_to_noise`` times its noise sigma (:func:`noise_sigma`; a quantisation floor of
    1/√12 levels for integer images whose noise is below one level), so stretching it for detection
    would amplify noise only (lens cap, a shutter / NUC frame, a view of the sky).

    Returns:
        (uniform, a short description with the figures).
    """
    g = gray_values(image)
    lo, hi = value_range(g, 1.0)
    sigma = noise_sigma(g)
    if np.issubdtype(np.asarray(g).dtype, np.integer):
        sigma = max(sigma, 1.0 / math.sqrt(12.0))
    spread = hi - lo
    if spread <= 0:
        return True, f"constant image (all values {lo:g})"
    ratio = spread / sigma if sigma > 0 else math.inf
    text = f"robust range {spread:.4g} (p1 {lo:.6g} .. p99 {hi:.6g}) is {ratio:.3g} x the noise sigma {sigma:.3g}"
    return bool(ratio < min_contrast_to_noise), text


def preprocess_for_detection(image: np.ndarray, options: PreprocessOptions | None = None) -> np.ndarray:
    """The 8-bit detection image of a thermal image (see the module docstring). The input is not
    modified.

    Args:
        image: (H, W) (or (H, W, C), converted to grey) uint8, uint16, integer or float values.
        options: method, scope and parameters; with scope "sequence", ``options.sequence_range``
            must be set.
    Returns:
        (H, W) uint8.
    Raises:
        ValueError: scope "sequence" without a sequence range.
    """
    options = options or PreprocessOptions()
    g = gray_values(image)
    if options.method == "none":
        if g.dtype == np.uint8:
            return g.copy()
        if np.issubdtype(g.dtype, np.integer):
            top = float(np.iinfo(g.dtype).max)
            return np.round(np.clip(g.astype(np.float64), 0, top) * (255.0 / top)).astype(np.uint8)
        return normalise_minmax(g, 0.0, 1.0)  # floats: taken as 0..1
    if options.method == "equalise":
        return equalise_histogram(g)
    if options.scope == "sequence":
        if options.sequence_range is None:
            raise ValueError("per-sequence normalisation needs PreprocessOptions.sequence_range (see sequence_range())")
        g_min, g_max = options.sequence_range
    else:
        g_min, g_max = value_range(g, options.clip_percent)
    normalised = normalise_minmax(g, g_min, g_max)
    if options.method == "normalise":
        return normalised
    if options.method == "clahe":
        return clahe(normalised, options.clahe_clip_limit, options.clahe_tiles)
    return unsharp_mask(normalised, options.unsharp_sigma, options.unsharp_amount)
