"""LIOP: the Local Intensity Order Pattern descriptor (Wang, Fan & Wu, "Local Intensity Order Pattern
for feature description", ICCV 2011).

A patch (a disc of ``patch_size`` pixels in diameter around a keypoint, smoothed with a Gaussian) is
split into ``num_bins`` (B = 6) ORDINAL bins: the pixels sorted by intensity, cut into B groups of equal
count. For every pixel x, ``num_neighbours`` (N = 4) samples are taken on a circle of radius R around
it, the first on the ray from the patch centre through x, the others every 2π/N further on; the
order of their N intensities is one of N! = 24 permutations (the local intensity order pattern). The
descriptor is, for each ordinal bin, the histogram over the 24 patterns of its pixels, each counted
with the weight w(x) = 1 + #{i < j : |I(x_i) − I(x_j)| > T} (the paper's sgn-based weight, which
down-weights pixels whose order is decided by noise); B · N! = 144 values, L2-normalised.

Properties: both the ordinal bins and the patterns depend only on the ORDER of intensities, so a
strictly increasing intensity change leaves them unchanged (the weights too when T is relative to
the patch's intensity range and the change is affine) up to the bilinear interpolation of the
samples between pixels (the interpolated value of transformed pixels is not the transformed
interpolated value), which changes a few near-ties; the sampling directions are measured from the
ray through the patch centre and the bins are rotation-free, so a rotation of the patch leaves the
descriptor unchanged without any dominant orientation. Both suit thermal images, whose intensities
relate non-linearly between views after per-image contrast stretching.

The geometry of a patch is the same for every keypoint, so the bilinear sampling tables are built
once; the per-patch work (sort, patterns, weighted histogram) runs in a numba kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from itertools import permutations

import cv2
import numpy as np
from numba import njit

from photogram.camera.pixels import pixels_from_opencv, pixels_to_opencv
from photogram.features.sift import Features, detect_sift_keypoints, to_gray_uint8
from photogram.io.images import downscale_for_features

__all__ = ["LiopOptions", "describe_liop", "extract_liop", "liop_from_patches", "liop_patches"]


@dataclass(frozen=True)
class LiopOptions:
    """Options of the LIOP descriptor (defaults from the paper).

    Attributes:
        patch_size: diameter of the normalised disc in patch pixels (odd; 41 in the paper).
        num_neighbours: N, samples per pixel (N! patterns; 4 -> 24).
        num_bins: B, ordinal bins (6).
        radius: R, distance of the samples from their pixel (patch pixels; 6).
        smoothing_sigma: Gaussian smoothing of the patch before sampling (patch pixels; 1.2).
        weight_threshold: T as a fraction of the patch's intensity range (5/255 ≈ 0.02, the paper's
            T = 5 grey levels on 0..255 patches); 0 turns the weighting off (all weights 1 + the number
            of unequal pairs, i.e. 7 almost everywhere).
        support_scale: the disc covers ``support_scale`` · keypoint size / 2 image pixels around a
            keypoint of OpenCV/SIFT size ``size`` (diameter of the DoG blob's neighbourhood). 12, measured:
            on Thermitage CLAHE pairs 108 F-inliers (6: 69; SIFT: 192), on graf 1→2 the same recall as 6.
        max_image_size, max_num_features, contrast_threshold: the DoG detection of :func:`extract_liop`.
    """

    patch_size: int = 41
    num_neighbours: int = 4
    num_bins: int = 6
    radius: float = 6.0
    smoothing_sigma: float = 1.2
    weight_threshold: float = 5.0 / 255.0
    support_scale: float = 12.0
    max_image_size: int = 1600
    max_num_features: int = 8192
    contrast_threshold: float = 0.02

    def __post_init__(self) -> None:
        if self.patch_size < 5 or self.patch_size % 2 == 0:
            raise ValueError(f"patch_size must be odd and >= 5, got {self.patch_size}")
        if not 2 <= self.num_neighbours <= 6:
            raise ValueError(f"num_neighbours must be 2..6, got {self.num_neighbours}")
        if self.num_bins < 1 or self.radius <= 0:
            raise ValueError("num_bins must be >= 1 and radius > 0")

    @property
    def dimension(self) -> int:
        """B · N! (144 with the defaults)."""
        return self.num_bins * math.factorial(self.num_neighbours)

    @property
    def margin(self) -> int:
        """Extra patch pixels around the disc so that every sample of a disc pixel is inside."""
        return math.ceil(self.radius) + 2


@lru_cache(maxsize=8)
def _tables(patch_size: int, num_neighbours: int, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sampling tables of the fixed patch geometry.

    Returns:
        pixel_idx: (M,) flat indices (into the (S + 2m)² sampled patch) of the disc pixels (centre
            pixel excluded: its ray is undefined).
        corner_idx: (M, N, 4) flat indices of the bilinear corners of each pixel's N samples.
        corner_w: (M, N, 4) their bilinear weights.
    """
    margin = math.ceil(radius) + 2
    side = patch_size + 2 * margin
    c = (side - 1) / 2.0
    half = (patch_size - 1) / 2.0
    rows, cols = np.mgrid[0:side, 0:side]
    dx, dy = cols - c, rows - c
    rho2 = dx**2 + dy**2
    inside = (rho2 <= half**2 + 1e-9) & (rho2 > 0)
    py, px = rows[inside].astype(np.float64), cols[inside].astype(np.float64)
    theta = np.arctan2(dy[inside], dx[inside])
    k = np.arange(num_neighbours) * (2.0 * np.pi / num_neighbours)
    sx = px[:, None] + radius * np.cos(theta[:, None] + k[None])
    sy = py[:, None] + radius * np.sin(theta[:, None] + k[None])
    x0, y0 = np.floor(sx).astype(np.int64), np.floor(sy).astype(np.int64)
    fx, fy = sx - x0, sy - y0
    corner_idx = np.stack([y0 * side + x0, y0 * side + x0 + 1, (y0 + 1) * side + x0, (y0 + 1) * side + x0 + 1],
                          axis=-1)
    corner_w = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy], axis=-1)
    pixel_idx = (rows[inside] * side + cols[inside]).astype(np.int64)
    return pixel_idx, corner_idx.astype(np.int64), corner_w


@lru_cache(maxsize=8)
def _pattern_table(num_neighbours: int) -> np.ndarray:
    """(N^N,) pattern index of each argsort result written in base N (−1 for non-permutations)."""
    table = np.full(num_neighbours**num_neighbours, -1, dtype=np.int64)
    for index, perm in enumerate(permutations(range(num_neighbours))):
        code = 0
        for p in perm:
            code = code * num_neighbours + p
        table[code] = index
    return table


@njit(cache=True)
def _liop_kernel(patches: np.ndarray, pixel_idx: np.ndarray, corner_idx: np.ndarray, corner_w: np.ndarray,
                 pattern: np.ndarray, num_bins: int, num_patterns: int, threshold: float, out: np.ndarray) -> None:
    num_pix = pixel_idx.shape[0]
    n = corner_idx.shape[1]
    vals = np.empty(n)
    order = np.empty(n, dtype=np.int64)
    for p in range(patches.shape[0]):
        patch = patches[p]
        centre_vals = np.empty(num_pix)
        lo, hi = np.inf, -np.inf
        for m in range(num_pix):
            v = patch[pixel_idx[m]]
            centre_vals[m] = v
            lo = min(lo, v)
            hi = max(hi, v)
        if not hi > lo:  # a constant patch has no intensity order: zero descriptor
            continue
        t = threshold * (hi - lo)
        ranks = np.argsort(centre_vals, kind="mergesort")
        bins = np.empty(num_pix, dtype=np.int64)
        for r in range(num_pix):
            bins[ranks[r]] = (r * num_bins) // num_pix
        for m in range(num_pix):
            for k in range(n):
                s = 0.0
                for c in range(4):
                    s += corner_w[m, k, c] * patch[corner_idx[m, k, c]]
                vals[k] = s
            # argsort of n values (insertion sort, stable)
            for k in range(n):
                order[k] = k
            for i in range(1, n):
                j = i
                while j > 0 and vals[order[j - 1]] > vals[order[j]]:
                    tmp = order[j - 1]
                    order[j - 1] = order[j]
                    order[j] = tmp
                    j -= 1
            code = 0
            for k in range(n):
                code = code * n + order[k]
            w = 1.0
            for i in range(n):
                for j in range(i + 1, n):
                    if abs(vals[i] - vals[j]) > t:
                        w += 1.0
            out[p, bins[m] * num_patterns + pattern[code]] += w
        norm = 0.0
        for d in range(out.shape[1]):
            norm += out[p, d] * out[p, d]
        norm = math.sqrt(norm)
        if norm > 0:
            for d in range(out.shape[1]):
                out[p, d] /= norm


def liop_from_patches(patches: np.ndarray, options: LiopOptions | None = None) -> np.ndarray:
    """LIOP descriptors of already sampled patches.

    Args:
        patches: (P, S', S') float patches, S' = ``patch_size + 2 * margin`` (the disc of diameter
            ``patch_size`` at the centre plus room for the samples; :attr:`LiopOptions.margin`), or
            (S', S') for one. The patches are smoothed here (``smoothing_sigma``).
    Returns:
        (P, B · N!) float32, unit L2 norm (zero rows for constant patches).
    """
    options = options or LiopOptions()
    arr = np.asarray(patches, dtype=np.float64)
    single = arr.ndim == 2
    if single:
        arr = arr[None]
    side = options.patch_size + 2 * options.margin
    if arr.ndim != 3 or arr.shape[1:] != (side, side):
        raise ValueError(f"patches must be (P, {side}, {side}) for patch_size {options.patch_size} and radius "
                         f"{options.radius}, got {np.asarray(patches).shape}")
    if options.smoothing_sigma > 0:
        k = 2 * math.ceil(3 * options.smoothing_sigma) + 1
        arr = np.stack([cv2.GaussianBlur(a, (k, k), options.smoothing_sigma, borderType=cv2.BORDER_REFLECT_101)
                        for a in arr]) if len(arr) else arr
    pixel_idx, corner_idx, corner_w = _tables(options.patch_size, options.num_neighbours, float(options.radius))
    out = np.zeros((len(arr), options.dimension))
    _liop_kernel(np.ascontiguousarray(arr.reshape(len(arr), -1)), pixel_idx, corner_idx, corner_w,
                 _pattern_table(options.num_neighbours), options.num_bins, math.factorial(options.num_neighbours),
                 float(options.weight_threshold), out)
    out = out.astype(np.float32)
    return out[0] if single else out


def liop_patches(gray: np.ndarray, keypoints: np.ndarray, options: LiopOptions | None = None,
                 chunk: int = 512) -> np.ndarray:
    """Sample the LIOP patch of every keypoint (upright: LIOP needs no orientation).

    The disc of ``support_scale · size / 2`` image pixels around each keypoint is resampled to
    ``patch_size`` pixels (bilinear), from the level of a Gaussian pyramid whose pixel is closest to
    (not larger than) the patch pixel, so large regions are not aliased.

    Args:
        gray: (H, W) image (any real dtype).
        keypoints: (P, 3+) x, y (COLMAP convention, pixels of ``gray``), size (pixels, SIFT/OpenCV size).
        options: patch geometry.
        chunk: keypoints resampled per ``cv2.remap`` call.
    Returns:
        (P, S', S') float32 patches (S' = patch_size + 2 · margin).
    """
    options = options or LiopOptions()
    kp = np.asarray(keypoints, dtype=np.float64).reshape(len(keypoints), -1)
    side = options.patch_size + 2 * options.margin
    out = np.zeros((len(kp), side, side), dtype=np.float32)
    if len(kp) == 0:
        return out
    img = np.asarray(gray, dtype=np.float32)
    radius_img = options.support_scale * kp[:, 2] / 2.0
    step = radius_img / ((options.patch_size - 1) / 2.0)  # image pixels per patch pixel
    levels = np.clip(np.floor(np.log2(np.maximum(step, 1.0))), 0, 8).astype(int)
    grid = np.arange(side, dtype=np.float64) - (side - 1) / 2.0
    pyramid = [img]
    for _ in range(int(levels.max())):
        pyramid.append(cv2.pyrDown(pyramid[-1]))
    for level in np.unique(levels):
        image = pyramid[level]
        sel = np.flatnonzero(levels == level)
        factor = 2.0**level
        for start in range(0, len(sel), chunk):
            idx = sel[start:start + chunk]
            centre = pixels_to_opencv(kp[idx, :2] / factor)
            s = step[idx] / factor
            map_x = (centre[:, 0, None, None] + s[:, None, None] * grid[None, None, :]) * np.ones((1, side, 1))
            map_y = (centre[:, 1, None, None] + s[:, None, None] * grid[None, :, None]) * np.ones((1, 1, side))
            sampled = cv2.remap(image, map_x.reshape(-1, side).astype(np.float32),
                                map_y.reshape(-1, side).astype(np.float32), cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
            out[idx] = sampled.reshape(len(idx), side, side)
    return out


def describe_liop(gray: np.ndarray, keypoints: np.ndarray, options: LiopOptions | None = None) -> np.ndarray:
    """LIOP descriptors (P, 144) float32 of keypoints (P, 3+) (x, y COLMAP convention, size) of ``gray``."""
    options = options or LiopOptions()
    return liop_from_patches(liop_patches(gray, keypoints, options), options)


def extract_liop(image: np.ndarray, options: LiopOptions | None = None) -> Features:
    """DoG (SIFT) keypoints described by LIOP.

    Args:
        image: (H, W) or (H, W, C), any depth (see :func:`photogram.features.sift.to_gray_uint8`).
        options: detection and descriptor options.
    Returns:
        :class:`photogram.features.sift.Features` with (N, 144) descriptors; keypoints at full
        resolution, COLMAP convention (x, y, size, orientation 0).
    """
    options = options or LiopOptions()
    gray = to_gray_uint8(image)
    small_from_full = np.ones(2)
    if options.max_image_size:
        gray, small_from_full = downscale_for_features(gray, options.max_image_size)
    # one keypoint per location: LIOP has no orientation, so OpenCV's per-orientation copies would be
    # identical descriptors that fail each other's ratio test
    sift = cv2.SIFT_create(nfeatures=0, contrastThreshold=options.contrast_threshold)
    kps = detect_sift_keypoints(gray, sift, options.max_num_features, max_orientations=1)
    if not kps:
        return Features(np.zeros((0, 4)), np.zeros((0, options.dimension), dtype=np.float32))
    xy = pixels_from_opencv(np.array([kp.pt for kp in kps], dtype=np.float64))
    size = np.array([kp.size for kp in kps], dtype=np.float64)
    desc = describe_liop(gray, np.column_stack([xy, size]), options)
    scale = float(np.mean(1.0 / small_from_full))
    keypoints = np.column_stack([xy / small_from_full, size * scale, np.zeros(len(kps))])
    return Features(keypoints, desc)
