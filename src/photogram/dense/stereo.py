"""Two-view dense stereo for calibrated pairs: rectification from the poses, disparity, depth.

The chain for one pair of posed images:

1. :func:`rectify_pair`: OpenCV's ``stereoRectify`` (Bouguet's method, ``CALIB_ZERO_DISPARITY``) on the
   relative pose ``cam2_from_cam1`` gives the rectifying rotations and the common projection; the
   ``cv2.remap`` tables are computed with photogram's own camera models (any model, distortion
   included), so that the ±0.5 pixel shift between COLMAP and OpenCV pixels is applied in one place.
   Pairs whose baseline is vertical, or whose second camera lies to the left, are brought to the
   standard "second camera on the right" layout by transposing / mirroring the rectified images
   (:attr:`RectifiedPair.layout`), so every matcher sees ``x_right = x_left - d`` with ``d > 0``.
2. :func:`compute_disparity`: semi-global matching (Hirschmüller, "Stereo processing by semiglobal
   matching and mutual information", TPAMI 30(2), 2008; OpenCV ``StereoSGBM``) or block matching
   (``StereoBM``), a left–right consistency check against the disparity of the right view (computed
   by matching the mirrored pair), and sub-pixel refinement (a parabola through the window SSD at
   d-1, d, d+1, numba kernel).
3. :func:`depth_from_disparity`: the disparity of the rectified left image becomes the depth map of
   the original first image (every pixel looked up through the rectification, no forward splatting,
   so no holes).

:func:`two_view_depth` runs the whole chain; :func:`disparity_range_from_matches` picks the disparity
search range from SIFT matches when no sparse model gives it. Disparities are in rectified pixels,
depths in the units of the poses (z along the first camera's optical axis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = [
    "RectifiedPair",
    "StereoOptions",
    "compute_disparity",
    "depth_from_disparity",
    "disparity_errors",
    "disparity_range_from_matches",
    "fill_invalid_disparity",
    "left_right_check",
    "rectify_pair",
    "refine_subpixel",
    "two_view_depth",
]


# ============================================================================================ rectification


@dataclass
class RectifiedPair:
    """A rectified pair and what is needed to map results back to the original first image.

    Attributes:
        R1, R2: (3, 3) rotations rect_from_cam of the two cameras (``stereoRectify``'s R1, R2).
        P1, P2: (3, 4) projections of the rectified cameras, OpenCV pixels.
        size: (width, height) of the rectified images as ``stereoRectify`` returns them.
        maps1, maps2: ``cv2.remap`` tables (float32 (H, W) x and y) from rectified to original pixels.
        baseline: distance between the camera centres (pose units).
        focal: focal length of the rectified cameras (pixels).
        layout: "identity", "mirror", "transpose" or "transpose_mirror": how the rectified images are
            turned so that the second camera is on the right (see :meth:`to_standard`).
    """

    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    size: tuple[int, int]
    maps1: tuple[np.ndarray, np.ndarray]
    maps2: tuple[np.ndarray, np.ndarray]
    baseline: float
    focal: float
    layout: str

    def to_standard(self, image: np.ndarray) -> np.ndarray:
        """A rectified image (H, W[, C]) in the standard layout (second camera on the right)."""
        if self.layout.startswith("transpose"):
            image = np.swapaxes(image, 0, 1)
        if self.layout.endswith("mirror"):
            image = image[:, ::-1]
        return np.ascontiguousarray(image)

    def from_standard(self, image: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`to_standard`."""
        if self.layout.endswith("mirror"):
            image = image[:, ::-1]
        if self.layout.startswith("transpose"):
            image = np.swapaxes(image, 0, 1)
        return np.ascontiguousarray(image)

    def rectify(self, image1: np.ndarray, image2: np.ndarray,
                interpolation: int = cv2.INTER_LINEAR) -> tuple[np.ndarray, np.ndarray]:
        """Both original images resampled into the standard rectified layout (left, right)."""
        left = cv2.remap(image1, *self.maps1, interpolation, borderMode=cv2.BORDER_CONSTANT)
        right = cv2.remap(image2, *self.maps2, interpolation, borderMode=cv2.BORDER_CONSTANT)
        return self.to_standard(left), self.to_standard(right)


def _rectification_maps(camera: Camera, R: np.ndarray, P: np.ndarray, size: tuple[int, int]):
    """remap tables: rectified OpenCV pixel -> original OpenCV pixel, through photogram's camera model."""
    width, height = size
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    pix = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)], axis=1)
    rays_rect = pix @ np.linalg.inv(P[:, :3]).T
    rays_cam = rays_rect @ R  # R is rect_from_cam: cam = R^T rect
    src = camera.img_from_cam(rays_cam) - 0.5  # COLMAP -> OpenCV pixels (the one conversion)
    src = np.where(np.isfinite(src) & (rays_cam[:, 2:] > 0), src, -1e6).astype(np.float32)
    return src[:, 0].reshape(height, width), src[:, 1].reshape(height, width)


def rectify_pair(camera1: Camera, cam1_from_world: Rigid3, camera2: Camera, cam2_from_world: Rigid3,
                 alpha: float = 0.0) -> RectifiedPair:
    """Rectify a posed pair (Bouguet's method through ``cv2.stereoRectify``).

    Args:
        camera1, camera2: the cameras (any model; the rectification resamples through them).
        cam1_from_world, cam2_from_world: the poses.
        alpha: ``stereoRectify``'s free scaling, 0 (only valid pixels) .. 1 (all source pixels).
    Returns:
        the :class:`RectifiedPair`.
    Raises:
        ValueError: the camera centres coincide (no baseline) or the images differ in size.
    """
    if (camera1.width, camera1.height) != (camera2.width, camera2.height):
        raise ValueError(f"rectify_pair: images of different sizes ({camera1.width}x{camera1.height}, "
                         f"{camera2.width}x{camera2.height}); resize one first")
    rel = cam2_from_world * cam1_from_world.inverse()
    baseline = float(np.linalg.norm(rel.translation))
    if baseline <= 1e-12 * max(1.0, float(np.linalg.norm(cam1_from_world.translation))):
        raise ValueError("rectify_pair: the camera centres coincide (no baseline)")
    K1 = Camera("PINHOLE", camera1.width, camera1.height, [camera1.focal_length_x, camera1.focal_length_y,
                                                           *camera1.principal_point]).to_opencv()[0]
    K2 = Camera("PINHOLE", camera2.width, camera2.height, [camera2.focal_length_x, camera2.focal_length_y,
                                                           *camera2.principal_point]).to_opencv()[0]
    size = (camera1.width, camera1.height)
    R1, R2, P1, P2, _, _, _ = cv2.stereoRectify(K1, np.zeros(5), K2, np.zeros(5), size, rel.rotation,
                                                rel.translation.reshape(3, 1), flags=cv2.CALIB_ZERO_DISPARITY,
                                                alpha=alpha)
    tx, ty = P2[0, 3], P2[1, 3]
    if abs(tx) >= abs(ty):
        layout = "identity" if tx < 0 else "mirror"
    else:
        layout = "transpose" if ty < 0 else "transpose_mirror"
    return RectifiedPair(R1, R2, P1, P2, size, _rectification_maps(camera1, R1, P1, size),
                         _rectification_maps(camera2, R2, P2, size), baseline, float(P1[0, 0]), layout)


# ============================================================================================ disparity


@dataclass(frozen=True)
class StereoOptions:
    """Options of the two-view matcher.

    Attributes:
        method: "sgbm" (semi-global matching, Hirschmüller 2008) or "bm" (block matching).
        min_disparity: smallest disparity searched (rectified pixels).
        num_disparities: number of disparities searched (rounded up to a multiple of 16).
        block_size: matching window (odd; SGBM 3..11, BM 5..255).
        p1, p2: SGM smoothness penalties per channel and window pixel (P1 = p1 * channels * block²,
            P2 = p2 * channels * block², OpenCV's recommended 8 and 32).
        mode: SGBM variant, "sgbm" (5 paths), "3way" (OpenCV's 3-way, the default: on Aloe as accurate
            as "hh" and 4 times faster) or "hh" (full 8 paths, memory W·H·D).
        uniqueness_ratio: percent margin by which the best cost must win (0: off).
        speckle_window, speckle_range: remove blobs under this many pixels whose disparity varies by
            at most this much (0: off).
        lr_check: run the left–right consistency check (doubles the matching time).
        lr_max_diff: largest |d_left(x) - d_right(x - d_left(x))| kept (pixels).
        subpixel: refine with a parabola through the window SSD at d-1, d, d+1. SGBM's own sub-pixel
            step locks to the pixel grid (a 7.3 px shift reads 7.06); the SSD parabola reads 7.29, and
            halves the median depth error of rendered pairs (1.05 % -> 0.64 %). On the JPEG-compressed
            Middlebury Aloe it costs 0.3 points of bad-2.0 (benchmarks/stereo.py).
        subpixel_radius: half size of that window.
        pre_filter_cap: SGBM's derivative clip (OpenCV default 0 = 15 internally).
    """

    method: str = "sgbm"
    min_disparity: int = 0
    num_disparities: int = 128
    block_size: int = 5
    p1: int = 8
    p2: int = 32
    mode: str = "3way"
    uniqueness_ratio: int = 5
    speckle_window: int = 100
    speckle_range: int = 2
    lr_check: bool = True
    lr_max_diff: float = 1.0
    subpixel: bool = True
    subpixel_radius: int = 2
    pre_filter_cap: int = 63

    def __post_init__(self) -> None:
        if self.method not in ("sgbm", "bm"):
            raise ValueError(f"unknown stereo method {self.method!r}; use 'sgbm' or 'bm'")
        if self.mode not in _SGBM_MODES:
            raise ValueError(f"unknown SGBM mode {self.mode!r}; use one of {', '.join(_SGBM_MODES)}")
        if self.block_size < 1 or self.block_size % 2 == 0:
            raise ValueError(f"block_size must be odd and positive, got {self.block_size}")
        if self.num_disparities < 1:
            raise ValueError(f"num_disparities must be positive, got {self.num_disparities}")


_SGBM_MODES = {"sgbm": cv2.STEREO_SGBM_MODE_SGBM, "3way": cv2.STEREO_SGBM_MODE_SGBM_3WAY,
               "hh": cv2.STEREO_SGBM_MODE_HH}


def _matcher(options: StereoOptions, channels: int):
    num = 16 * math.ceil(options.num_disparities / 16)
    if options.method == "bm":
        bm = cv2.StereoBM_create(numDisparities=num, blockSize=max(5, options.block_size))
        bm.setMinDisparity(options.min_disparity)
        bm.setUniquenessRatio(options.uniqueness_ratio)
        bm.setSpeckleWindowSize(options.speckle_window)
        bm.setSpeckleRange(options.speckle_range)
        bm.setPreFilterCap(min(63, max(1, options.pre_filter_cap)))
        bm.setTextureThreshold(10)
        return bm
    area = channels * options.block_size ** 2
    return cv2.StereoSGBM_create(minDisparity=options.min_disparity, numDisparities=num,
                                 blockSize=options.block_size, P1=options.p1 * area, P2=options.p2 * area,
                                 disp12MaxDiff=-1, preFilterCap=options.pre_filter_cap,
                                 uniquenessRatio=options.uniqueness_ratio,
                                 speckleWindowSize=options.speckle_window, speckleRange=options.speckle_range,
                                 mode=_SGBM_MODES[options.mode])


def _to_8bit(image: np.ndarray, gray: bool) -> np.ndarray:
    img = np.asarray(image)
    if img.dtype != np.uint8:
        f = img.astype(np.float64)
        img = np.clip(255.0 * (f - np.nanmin(f)) / max(float(np.nanmax(f) - np.nanmin(f)), 1e-12), 0, 255)
        img = img.astype(np.uint8)
    if gray and img.ndim == 3:
        img = cv2.cvtColor(img[:, :, :3], cv2.COLOR_BGR2GRAY)
    return img


def _raw_disparity(left: np.ndarray, right: np.ndarray, options: StereoOptions) -> np.ndarray:
    gray = options.method == "bm"
    lft, rgt = _to_8bit(left, gray), _to_8bit(right, gray)
    matcher = _matcher(options, 1 if lft.ndim == 2 else lft.shape[2])
    raw = matcher.compute(lft, rgt).astype(np.float32) / 16.0
    raw[raw < options.min_disparity] = np.nan  # OpenCV marks invalid pixels with min_disparity - 1
    return raw


def left_right_check(disparity_left: np.ndarray, disparity_right: np.ndarray, max_diff: float = 1.0) -> np.ndarray:
    """Left–right consistency: keep d_L(x, y) where |d_L(x, y) - d_R(x - d_L(x, y), y)| <= max_diff.

    Args:
        disparity_left: (H, W) disparity of the left image (``x_right = x_left - d``), NaN = invalid.
        disparity_right: (H, W) disparity of the right image (``x_left = x_right + d``), NaN = invalid.
        max_diff: tolerance in pixels.
    Returns:
        (H, W) float32 copy of ``disparity_left`` with the inconsistent pixels set to NaN (occlusions
        and mismatches).
    """
    dl = np.asarray(disparity_left, dtype=np.float32)
    dr = np.asarray(disparity_right, dtype=np.float32)
    if dl.shape != dr.shape or dl.ndim != 2:
        raise ValueError(f"left_right_check: disparities must be two (H, W) arrays of one shape, got {dl.shape} "
                         f"and {dr.shape}")
    h, w = dl.shape
    xs = np.arange(w, dtype=np.float32)[None, :]
    xr = np.rint(xs - np.nan_to_num(dl, nan=-1e6)).astype(np.int64)
    inside = np.isfinite(dl) & (xr >= 0) & (xr < w)
    rows = np.broadcast_to(np.arange(h)[:, None], (h, w))
    other = np.full((h, w), np.nan, dtype=np.float32)
    other[inside] = dr[rows[inside], xr[inside]]
    out = dl.copy()
    out[~(inside & (np.abs(dl - other) <= max_diff))] = np.nan
    return out


@numba.njit(cache=True)
def _subpixel_kernel(left, right, disparity, radius):  # pragma: no cover - compiled
    h, w = left.shape
    out = disparity.copy()
    for y in range(h):
        for x in range(w):
            d = disparity[y, x]
            if not np.isfinite(d):
                continue
            d0 = int(np.floor(d + 0.5))
            costs = np.zeros(3)
            ok = True
            for k in range(3):
                dd = d0 - 1 + k
                c = 0.0
                n = 0
                for j in range(-radius, radius + 1):
                    yy = y + j
                    if yy < 0 or yy >= h:
                        continue
                    for i in range(-radius, radius + 1):
                        xl = x + i
                        xr = xl - dd
                        if xl < 0 or xl >= w or xr < 0 or xr >= w:
                            continue
                        diff = left[yy, xl] - right[yy, xr]
                        c += diff * diff
                        n += 1
                if n == 0:
                    ok = False
                    break
                costs[k] = c / n
            if not ok:
                continue
            denom = costs[0] - 2.0 * costs[1] + costs[2]
            if denom <= 1e-9 or costs[1] > costs[0] or costs[1] > costs[2]:
                continue  # not a minimum at d0: keep the matcher's own sub-pixel value
            delta = 0.5 * (costs[0] - costs[2]) / denom
            if delta < -0.5:
                delta = -0.5
            elif delta > 0.5:
                delta = 0.5
            out[y, x] = d0 + delta
    return out


def refine_subpixel(left: np.ndarray, right: np.ndarray, disparity: np.ndarray, radius: int = 2) -> np.ndarray:
    """Sub-pixel disparity: a parabola through the mean squared difference over a (2r+1)² window
    at the integer disparities d0 - 1, d0, d0 + 1 around each pixel's rounded disparity d0.

    Args:
        left, right: (H, W[, C]) rectified images (standard layout; colour is averaged to gray).
        disparity: (H, W) float disparity of the left image, NaN = invalid.
        radius: window half size r.
    Returns:
        (H, W) float32 refined disparity; pixels whose cost has no minimum at d0 keep their value.
    """
    def gray(img):
        img = np.asarray(img, dtype=np.float32)
        return img.mean(axis=2) if img.ndim == 3 else img

    lft, rgt = gray(left), gray(right)
    disp = np.asarray(disparity, dtype=np.float32)
    if lft.shape != disp.shape or rgt.shape != disp.shape:
        raise ValueError(f"refine_subpixel: images {lft.shape}, {rgt.shape} and disparity {disp.shape} differ")
    return _subpixel_kernel(np.ascontiguousarray(lft), np.ascontiguousarray(rgt), np.ascontiguousarray(disp),
                            int(radius))


def compute_disparity(left: np.ndarray, right: np.ndarray, options: StereoOptions | None = None) -> np.ndarray:
    """Disparity of the left image of a rectified pair (standard layout: ``x_right = x_left - d``).

    SGBM or BM (``options.method``), then the left–right check (the right view's disparity is the
    left disparity of the mirrored pair (mirror(right), mirror(left))), then sub-pixel refinement.

    Args:
        left, right: (H, W) gray or (H, W, 3) BGR images, uint8 (other depths are stretched to 8 bits).
        options: matcher options.
    Returns:
        (H, W) float32 disparity in pixels, NaN where invalid (unmatched, occluded, inconsistent).
    """
    options = options or StereoOptions()
    if left.shape != right.shape:
        raise ValueError(f"compute_disparity: images of different shapes {left.shape} and {right.shape}")
    disp = _raw_disparity(left, right, options)
    if options.lr_check:
        mirrored = _raw_disparity(np.ascontiguousarray(right[:, ::-1]), np.ascontiguousarray(left[:, ::-1]),
                                  options)
        disp = left_right_check(disp, mirrored[:, ::-1], options.lr_max_diff)
    if options.subpixel:
        disp = refine_subpixel(left, right, disp, options.subpixel_radius)
    return disp


def fill_invalid_disparity(disparity: np.ndarray) -> np.ndarray:
    """Fill invalid (NaN) pixels row by row with the smaller of the nearest valid disparities to the
    left and right (background interpolation, as the KITTI stereo evaluation does before scoring a
    method that leaves holes). Rows without any valid pixel become 0.

    Args:
        disparity: (H, W) float, NaN = invalid.
    Returns:
        (H, W) float32 dense disparity.
    """
    d = np.asarray(disparity, dtype=np.float32)
    h, w = d.shape
    valid = np.isfinite(d)
    idx = np.where(valid, np.arange(w)[None, :], -1)
    left_idx = np.maximum.accumulate(idx, axis=1)
    idx_r = np.where(valid, np.arange(w)[None, :], w)
    right_idx = np.minimum.accumulate(idx_r[:, ::-1], axis=1)[:, ::-1]
    rows = np.arange(h)[:, None]
    big = np.float32(np.inf)
    left_val = np.where(left_idx >= 0, d[rows, np.clip(left_idx, 0, w - 1)], big)
    right_val = np.where(right_idx < w, d[rows, np.clip(right_idx, 0, w - 1)], big)
    fill = np.minimum(left_val, right_val)
    out = np.where(valid, d, fill)
    return np.where(np.isfinite(out), out, 0.0).astype(np.float32)


def disparity_errors(disparity: np.ndarray, truth: np.ndarray, threshold: float = 2.0) -> dict[str, float]:
    """Middlebury-style scores of a disparity map against ground truth (pixels with truth > 0 count).

    Invalid (NaN) pixels are first filled by :func:`fill_invalid_disparity` (KITTI's convention), so a
    method is not rewarded for leaving hard pixels out.

    Returns:
        {"bad": share of pixels with |d - d_gt| > threshold, "mae": mean |d - d_gt| (px), "density":
        share of those pixels that were valid before filling}.
    """
    truth = np.asarray(truth, dtype=np.float32)
    known = truth > 0
    if not np.any(known):
        raise ValueError("disparity_errors: the ground truth has no pixel > 0")
    density = float(np.mean(np.isfinite(np.asarray(disparity)[known])))
    err = np.abs(fill_invalid_disparity(disparity)[known] - truth[known])
    return {"bad": float(np.mean(err > threshold)), "mae": float(np.mean(err)), "density": density}


def disparity_range_from_matches(left: np.ndarray, right: np.ndarray, margin: float = 0.15,
                                 max_row_error: float = 1.5) -> tuple[int, int]:
    """A disparity search range for a rectified pair from SIFT matches that lie on the same row.

    Args:
        left, right: rectified images (standard layout).
        margin: widen the 1st..99th percentile range of the match disparities by this fraction.
        max_row_error: largest |y_left - y_right| of a match that counts (pixels).
    Returns:
        (min_disparity, num_disparities), num_disparities a multiple of 16.
    Raises:
        ValueError: fewer than 20 matches on the same rows (the pair may not be rectified).
    """
    from photogram.features.matching import match_descriptors
    from photogram.features.sift import SiftOptions, extract_sift

    sift = SiftOptions(max_image_size=max(left.shape[:2]), max_num_features=4096)
    f1, f2 = extract_sift(left, sift), extract_sift(right, sift)
    m = match_descriptors(f1.descriptors, f2.descriptors)
    p1, p2 = f1.xy[m[:, 0]], f2.xy[m[:, 1]]
    keep = np.abs(p1[:, 1] - p2[:, 1]) <= max_row_error
    d = (p1[:, 0] - p2[:, 0])[keep]
    if d.size < 20:
        raise ValueError(f"disparity_range_from_matches: only {d.size} matches on the same rows; is the pair "
                         "rectified?")
    lo, hi = np.percentile(d, [1, 99])
    pad = margin * (hi - lo) + 2.0
    dmin = math.floor(max(lo - pad, 0.0) if lo >= 0 else lo - pad)
    num = 16 * math.ceil((math.ceil(hi + pad) - dmin) / 16)
    return int(dmin), int(max(num, 16))


# ============================================================================================ depth


def depth_from_disparity(disparity: np.ndarray, pair: RectifiedPair, camera1: Camera) -> np.ndarray:
    """The depth map of the original first image from the disparity of the rectified left image.

    Every pixel of the first image is mapped into the rectified image (through ``camera1``'s model
    and ``R1``, ``P1``), the disparity there is looked up (nearest pixel, never mixing across depth
    edges), and the depth along its ray is ``z_rect / (R1 · ray)_z`` with ``z_rect = f · B / d``.

    Args:
        disparity: (H', W') disparity in the standard layout (:meth:`RectifiedPair.to_standard`).
        pair: the rectification.
        camera1: the first camera.
    Returns:
        (H, W) float32 depth (z in camera-1 coordinates, pose units), NaN where unknown.
    """
    disp = pair.from_standard(np.asarray(disparity, dtype=np.float32))
    width, height = pair.size
    if disp.shape != (height, width):
        raise ValueError(f"depth_from_disparity: disparity of shape {disp.shape}, the rectified images are "
                         f"{height}x{width}")
    ys, xs = np.mgrid[0:camera1.height, 0:camera1.width]
    pixels = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    rays = camera1.cam_from_img(pixels)
    rays = np.column_stack([rays, np.ones(len(rays))])  # normalised, z = 1
    rect = rays @ pair.R1.T
    proj = rect @ pair.P1[:, :3].T
    with np.errstate(invalid="ignore", divide="ignore"):
        u = proj[:, 0] / proj[:, 2]
        v = proj[:, 1] / proj[:, 2]
    ui, vi = np.rint(u), np.rint(v)
    inside = np.isfinite(ui) & np.isfinite(vi) & (ui >= 0) & (ui < width) & (vi >= 0) & (vi < height) & \
        (rect[:, 2] > 0)
    d = np.full(len(rays), np.nan, dtype=np.float64)
    d[inside] = disp[vi[inside].astype(np.int64), ui[inside].astype(np.int64)]
    with np.errstate(invalid="ignore", divide="ignore"):
        z_rect = pair.focal * pair.baseline / d
        depth = z_rect / rect[:, 2]
    depth[~(np.isfinite(depth) & (d > 0))] = np.nan
    return depth.reshape(camera1.height, camera1.width).astype(np.float32)


def two_view_depth(image1: np.ndarray, image2: np.ndarray, camera1: Camera, cam1_from_world: Rigid3,
                   camera2: Camera, cam2_from_world: Rigid3, options: StereoOptions | None = None,
                   depth_range: tuple[float, float] | None = None) -> tuple[np.ndarray, RectifiedPair]:
    """Depth map of image 1 from a calibrated pair: rectify, match, check, refine, convert.

    Args:
        image1, image2: (H, W[, 3]) images of the two cameras.
        camera1, camera2, cam1_from_world, cam2_from_world: their cameras and poses.
        options: matcher options; their disparity range is replaced by the one of ``depth_range``.
        depth_range: (near, far) depths of the scene (e.g. from the sparse points) that set the
            disparity search range (f·B/far .. f·B/near, widened by 10 %); None keeps ``options``'.
    Returns:
        ((H, W) float32 depth of image 1, NaN where unknown; the :class:`RectifiedPair`).
    """
    import dataclasses

    options = options or StereoOptions()
    pair = rectify_pair(camera1, cam1_from_world, camera2, cam2_from_world)
    left, right = pair.rectify(image1, image2)
    if depth_range is not None:
        near, far = depth_range
        fb = pair.focal * pair.baseline
        dmin = max(0, math.floor(0.9 * fb / far) - 1)
        num = 16 * math.ceil((math.ceil(1.1 * fb / near) + 1 - dmin) / 16)
        options = dataclasses.replace(options, min_disparity=int(dmin), num_disparities=int(max(16, num)))
    disparity = compute_disparity(left, right, options)
    return depth_from_disparity(disparity, pair, camera1), pair
