"""Multi-view depth and normal maps by plane sweeping with a windowed NCC over several source views.

For a reference image r and source images s = 1..S (chosen by :mod:`photogram.dense.neighbours`),
fronto-parallel planes ``z = z_d`` of the reference camera are swept through the depth range of
the sparse points (Collins, "A space-sweep approach to true multi-image matching", CVPR 1996; Gallup
et al., "Real-time plane-sweeping stereo with multiple sweeping directions", CVPR 2007). The planes
are spaced uniformly in inverse depth so that one step moves the reference centre by at most
``depth_step_px`` pixels in the farthest source view. For each plane and source:

1. the source image is warped into the reference by the plane homography
   ``H_d = K_s (R_sr + t_sr n^T / z_d) K_r^-1`` (n = (0, 0, 1), ``cv2.warpPerspective``);
2. the NCC over a (2w+1)² window comes from box filters of s, s², r·s and the warp's validity (one
   4-channel ``cv2.boxFilter``; the reference statistics are computed once), cost = 1 - NCC;
3. the S costs are aggregated into the mean of the best k (``best_k``, default ⌈S/2⌉: occlusions in
   some sources do not hurt), and the running minimum over the planes is kept together with the
   costs of its neighbouring planes (numba kernel, one pass per plane, no cost volume in memory).

The winner's depth is refined by a parabola through the three aggregated costs (sub-plane accuracy);
pixels whose best aggregated NCC is below ``min_ncc`` or whose reference window has no texture are
invalid. The normal map comes from the depth map (cross product of the back-projected neighbours'
differences, oriented towards the camera); the confidence map is the aggregated NCC.

Cameras are pinhole (the dense stage runs on undistorted images, :mod:`photogram.undistort`); depth is
z in the reference camera frame, in the units of the poses. PatchMatch stereo with slanted planes and
per-pixel view selection, started from this sweep, is :mod:`photogram.dense.patchmatch`; the fused
result is checked for geometric consistency across views in :mod:`photogram.dense.fusion` either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = ["DepthMap", "PlaneSweepOptions", "gray_image", "insert_sorted", "normals_from_depth", "plane_sweep_depth",
           "sweep_depths", "warped_window_sums"]


@dataclass(frozen=True)
class PlaneSweepOptions:
    """Options of the plane sweep.

    Attributes:
        window_radius: NCC window half size w (window (2w+1)²).
        depth_step_px: largest image motion of the reference centre in a source view between two
            consecutive planes (pixels); sets the number of planes.
        min_depths, max_depths: bounds on the number of planes.
        best_k: sources averaged per pixel (the k lowest costs); None: ⌈S/2⌉.
        min_ncc: pixels whose best aggregated NCC is lower are invalid.
        min_texture: pixels whose reference window has a grey-level standard deviation below this
            are invalid (0..255 scale).
        min_valid_fraction: a source window with less of it inside the source image costs the maximum.
        coarse_min_size: the sweep runs on images halved until their longest side is at most this,
            then is refined level by level up to full resolution (see :func:`plane_sweep_depth`).
        refine_hypotheses: inverse depths tried per pixel in the refinement, spread over ± one coarse
            plane step.
        refine_stride: the refinement's NCC window is sampled every this many pixels.
    """

    window_radius: int = 3
    depth_step_px: float = 1.5
    min_depths: int = 32
    max_depths: int = 256
    best_k: int | None = None
    min_ncc: float = 0.5
    min_texture: float = 2.0
    min_valid_fraction: float = 0.95
    coarse_min_size: int = 400
    refine_hypotheses: int = 5
    refine_stride: int = 2

    def __post_init__(self) -> None:
        if self.window_radius < 1:
            raise ValueError(f"window_radius must be at least 1, got {self.window_radius}")
        if not self.depth_step_px > 0:
            raise ValueError(f"depth_step_px must be positive, got {self.depth_step_px}")
        if not 2 <= self.min_depths <= self.max_depths:
            raise ValueError(f"need 2 <= min_depths <= max_depths, got {self.min_depths}, {self.max_depths}")


@dataclass
class DepthMap:
    """A reference view's depth, normal and confidence maps.

    Attributes:
        depth: (H, W) float32 depth (z in the camera frame), NaN where invalid.
        normal: (H, W, 3) float32 unit normals in the camera frame (pointing towards the camera), NaN
            where unknown.
        confidence: (H, W) float32 aggregated NCC of the winning plane (-1..1), NaN where invalid.
        num_depths: planes swept.
    """

    depth: np.ndarray
    normal: np.ndarray
    confidence: np.ndarray
    num_depths: int


def gray_image(image: np.ndarray) -> np.ndarray:
    """(H, W) float32 grey levels of a (H, W[, 3+]) image (BGR uint8 through OpenCV, else the channel mean)."""
    img = np.asarray(image)
    if img.ndim == 3:
        img = cv2.cvtColor(img[:, :, :3], cv2.COLOR_BGR2GRAY) if img.dtype == np.uint8 else img[:, :, :3].mean(axis=2)
    return np.ascontiguousarray(img, dtype=np.float32)


def _shift(a: float) -> np.ndarray:
    return np.array([[1.0, 0.0, a], [0.0, 1.0, a], [0.0, 0.0, 1.0]])


def _homography_parts(camera_ref: Camera, camera_src: Camera, src_from_ref: Rigid3) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) with the OpenCV-pixel plane homography ref -> src of the plane z = depth being A + B / depth."""
    K_r, K_s = camera_ref.calibration_matrix(), camera_src.calibration_matrix()
    n = np.array([0.0, 0.0, 1.0])
    to_cv, from_cv = _shift(-0.5), _shift(0.5)  # COLMAP <-> OpenCV pixels
    K_r_inv = np.linalg.inv(K_r)
    A = to_cv @ K_s @ src_from_ref.rotation @ K_r_inv @ from_cv
    B = to_cv @ K_s @ np.outer(src_from_ref.translation, n) @ K_r_inv @ from_cv
    return A, B


def sweep_depths(camera_ref: Camera, cam_ref_from_world: Rigid3, cameras_src: list[Camera],
                 cams_src_from_world: list[Rigid3], depth_range: tuple[float, float],
                 options: PlaneSweepOptions | None = None) -> np.ndarray:
    """The swept depths: uniform in inverse depth over ``depth_range``, as many as needed for a step
    of ``depth_step_px`` in the source view where the reference centre moves most.

    Returns:
        (D,) depths, near to far.
    """
    options = options or PlaneSweepOptions()
    near, far = depth_range
    if not 0 < near < far:
        raise ValueError(f"depth range must satisfy 0 < near < far, got {depth_range}")
    center = np.array([[camera_ref.width / 2, camera_ref.height / 2]])
    ray = np.append(camera_ref.cam_from_img(center)[0], 1.0)
    world_from_ref = cam_ref_from_world.inverse()
    motion = 0.0
    for cam, pose in zip(cameras_src, cams_src_from_world, strict=True):
        pts = pose.apply(world_from_ref.apply(np.stack([near * ray, far * ray])))
        if np.all(pts[:, 2] > 0):
            px = cam.img_from_cam(pts)
            motion = max(motion, float(np.linalg.norm(px[0] - px[1])))
    count = int(np.clip(math.ceil(motion / options.depth_step_px) + 1, options.min_depths, options.max_depths))
    return 1.0 / np.linspace(1.0 / near, 1.0 / far, count)


@numba.njit(cache=True)
def _stack_channels(warped, ref, out):  # pragma: no cover - compiled
    h, w = ref.shape
    for y in range(h):
        for x in range(w):
            s = warped[y, x, 0]
            out[y, x, 0] = s
            out[y, x, 1] = s * s
            out[y, x, 2] = s * ref[y, x]
            out[y, x, 3] = warped[y, x, 1]


@numba.njit(cache=True)
def _ncc_cost(box, mu_r, sig_r, min_valid, out):  # pragma: no cover - compiled
    h, w = mu_r.shape
    for y in range(h):
        for x in range(w):
            v = box[y, x, 3]
            if v < min_valid or sig_r[y, x] <= 0.0:
                out[y, x] = 2.0
                continue
            # the box means include the zero samples outside the source image: rescale by v
            mu_s = box[y, x, 0] / v
            var_s = box[y, x, 1] / v - mu_s * mu_s
            if var_s <= 1e-6:
                out[y, x] = 2.0
                continue
            cov = box[y, x, 2] / v - mu_r[y, x] * mu_s
            ncc = cov / (sig_r[y, x] * np.sqrt(var_s))
            if ncc > 1.0:
                ncc = 1.0
            elif ncc < -1.0:
                ncc = -1.0
            out[y, x] = 1.0 - ncc


@numba.njit(cache=True)
def _aggregate_and_track(costs, k, d, prev_agg, best_cost, best_idx, c_prev, c_next):  # pragma: no cover
    """Mean of the k lowest of the S costs, then the running minimum over the planes and the
    aggregated costs of the planes before and after the minimum."""
    n_src, h, w = costs.shape
    buf = np.empty(n_src, dtype=np.float32)
    for y in range(h):
        for x in range(w):
            for s in range(n_src):  # insertion sort of the S (few) costs
                c = costs[s, y, x]
                j = s
                while j > 0 and buf[j - 1] > c:
                    buf[j] = buf[j - 1]
                    j -= 1
                buf[j] = c
            agg = np.float32(0.0)
            for s in range(k):
                agg += buf[s]
            agg /= np.float32(k)
            if best_idx[y, x] == d - 1 and d > 0:
                c_next[y, x] = agg  # the plane after the current minimum (replaced if agg wins)
            if agg < best_cost[y, x]:
                best_cost[y, x] = agg
                best_idx[y, x] = d
                c_prev[y, x] = prev_agg[y, x] if d > 0 else np.float32(np.nan)
                c_next[y, x] = np.float32(np.nan)
            prev_agg[y, x] = agg


def normals_from_depth(depth: np.ndarray, camera: Camera) -> np.ndarray:
    """Unit normals of a depth map in the camera frame, pointing towards the camera.

    The depth map is back-projected to camera-frame points X (H, W, 3); the normal is the normalised
    cross product of the horizontal and vertical central differences of X (NaN where a neighbour is
    missing).

    Args:
        depth: (H, W) depth (z), NaN = invalid.
        camera: pinhole camera of the depth map's size.
    Returns:
        (H, W, 3) float32 normals.
    """
    h, w = depth.shape
    ys, xs = np.mgrid[0:h, 0:w]
    rays = camera.cam_from_img(np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])).reshape(h, w, 2)
    X = np.dstack([rays * depth[:, :, None], depth]).astype(np.float64)
    du = np.full_like(X, np.nan)
    dv = np.full_like(X, np.nan)
    du[:, 1:-1] = X[:, 2:] - X[:, :-2]
    dv[1:-1] = X[2:] - X[:-2]
    n = np.cross(du, dv)
    norm = np.linalg.norm(n, axis=2, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = n / norm
    flip = np.sum(n * X, axis=2) > 0  # towards the camera: n . X < 0
    n[flip] *= -1
    return n.astype(np.float32)


@numba.njit(cache=True, inline="always")
def warped_window_sums(srcs, s, umax, vmax, h00, h01, h02, h10, h11, h12, h20, h21, h22, xs, ys, weights, ref_values,
                       n):  # pragma: no cover - compiled
    """Weighted sums over the n window samples (xs, ys) of a reference pixel of source ``s``, sampled
    bilinearly through the homography (h00 .. h22, row-major, OpenCV pixels): (inside, Σ w v, Σ w v²,
    Σ w r v) with v the source values and r ``ref_values``; inside is False (sums partial) as soon as a
    sample maps behind the source camera or outside [0, umax) x [0, vmax). Shared by the sweep's
    refinement and PatchMatch (weights 1, or bilateral)."""
    sum_v = 0.0
    sum_vv = 0.0
    sum_rv = 0.0
    for i in range(n):
        xx = xs[i]
        yy = ys[i]
        den = h20 * xx + h21 * yy + h22
        if den <= 1e-12:
            return False, sum_v, sum_vv, sum_rv
        u = (h00 * xx + h01 * yy + h02) / den
        v = (h10 * xx + h11 * yy + h12) / den
        if not (u >= 0.0 and v >= 0.0 and u < umax and v < vmax):
            return False, sum_v, sum_vv, sum_rv
        iu = int(u)
        iv = int(v)
        fu = u - iu
        fv = v - iv
        top = srcs[s, iv, iu] + fu * (srcs[s, iv, iu + 1] - srcs[s, iv, iu])
        bottom = srcs[s, iv + 1, iu] + fu * (srcs[s, iv + 1, iu + 1] - srcs[s, iv + 1, iu])
        val = top + fv * (bottom - top)
        wt = weights[i]
        sum_v += wt * val
        sum_vv += wt * val * val
        sum_rv += wt * ref_values[i] * val
    return True, sum_v, sum_vv, sum_rv


@numba.njit(cache=True, inline="always")
def insert_sorted(values, count, value):  # pragma: no cover - compiled
    """Insert ``value`` into the ascending ``values[:count]`` (``values`` has room for one more)."""
    i = count
    while i > 0 and values[i - 1] > value:
        values[i] = values[i - 1]
        i -= 1
    values[i] = value


@numba.njit(cache=True)
def _refine_kernel(ref, srcs, sizes, A, B, depth0, half, n_hyp, k, radius, stride, out_depth,
                   out_ncc):  # pragma: no cover - compiled
    """Per-pixel search of n_hyp inverse depths in [1/d0 - half, 1/d0 + half]: windowed NCC (samples
    every ``stride`` pixels) in each source through the fronto-parallel plane homography, best-k mean,
    minimum, parabola through its neighbours."""
    h, w = ref.shape
    n_src = srcs.shape[0]
    costs_src = np.empty(n_src)
    agg = np.empty(n_hyp)
    side = (2 * radius) // stride + 1
    xs = np.empty(side * side)
    ys = np.empty(side * side)
    rv = np.empty(side * side)
    ones = np.ones(side * side)
    for y in range(h):
        for x in range(w):
            d0 = depth0[y, x]
            out_depth[y, x] = np.nan
            out_ncc[y, x] = np.nan
            if not np.isfinite(d0) or d0 <= 0:
                continue
            # the reference window, once per pixel
            n = 0
            sr = 0.0
            srr = 0.0
            for dy in range(-radius, radius + 1, stride):
                yy = min(max(y + dy, 0), h - 1)
                for dx in range(-radius, radius + 1, stride):
                    xx = min(max(x + dx, 0), w - 1)
                    r = ref[yy, xx]
                    xs[n] = xx
                    ys[n] = yy
                    rv[n] = r
                    sr += r
                    srr += r * r
                    n += 1
            var_r = n * srr - sr * sr
            if var_r <= 1e-9:
                continue
            inv0 = 1.0 / d0
            for j in range(n_hyp):
                inv = inv0 + half * (2.0 * j / (n_hyp - 1) - 1.0)
                if inv <= 0:
                    agg[j] = 2.0
                    continue
                for s in range(n_src):
                    h00 = A[s, 0, 0] + B[s, 0, 0] * inv
                    h01 = A[s, 0, 1] + B[s, 0, 1] * inv
                    h02 = A[s, 0, 2] + B[s, 0, 2] * inv
                    h10 = A[s, 1, 0] + B[s, 1, 0] * inv
                    h11 = A[s, 1, 1] + B[s, 1, 1] * inv
                    h12 = A[s, 1, 2] + B[s, 1, 2] * inv
                    h20 = A[s, 2, 0] + B[s, 2, 0] * inv
                    h21 = A[s, 2, 1] + B[s, 2, 1] * inv
                    h22 = A[s, 2, 2] + B[s, 2, 2] * inv
                    ok, ss, sss, srs = warped_window_sums(srcs, s, sizes[s, 0] - 1.0, sizes[s, 1] - 1.0, h00, h01,
                                                          h02, h10, h11, h12, h20, h21, h22, xs, ys, ones, rv, n)
                    cost = 2.0
                    if ok:
                        var_s = n * sss - ss * ss
                        if var_s > 1e-9:
                            ncc = (n * srs - sr * ss) / np.sqrt(var_r * var_s)
                            cost = 1.0 - min(max(ncc, -1.0), 1.0)
                    insert_sorted(costs_src, s, cost)
                total = 0.0
                for s in range(k):
                    total += costs_src[s]
                agg[j] = total / k
            best = 0
            for j in range(1, n_hyp):
                if agg[j] < agg[best]:
                    best = j
            if agg[best] >= 2.0:
                continue
            delta = 0.0
            if 0 < best < n_hyp - 1:
                den = agg[best - 1] - 2.0 * agg[best] + agg[best + 1]
                if den > 1e-9:
                    delta = min(max(0.5 * (agg[best - 1] - agg[best + 1]) / den, -0.5), 0.5)
            inv = inv0 + half * (2.0 * (best + delta) / (n_hyp - 1) - 1.0)
            if inv > 0:
                out_depth[y, x] = 1.0 / inv
                out_ncc[y, x] = 1.0 - agg[best]


def _sweep(ref: np.ndarray, camera_ref: Camera, cam_ref_from_world: Rigid3, grays: list[np.ndarray],
           cameras_src: list[Camera], cams_src_from_world: list[Rigid3], depth_range: tuple[float, float],
           options: PlaneSweepOptions, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The plane sweep proper: (depth (H, W) float32, aggregated NCC, texture mask, inverse-depth step)."""
    h, w = ref.shape
    sources = [np.ascontiguousarray(np.dstack([g, np.ones_like(g)])) for g in grays]
    depths = sweep_depths(camera_ref, cam_ref_from_world, cameras_src, cams_src_from_world, depth_range, options)
    ksize = (2 * options.window_radius + 1,) * 2
    mu_r = cv2.boxFilter(ref, -1, ksize, borderType=cv2.BORDER_REFLECT)
    var_r = cv2.boxFilter(ref * ref, -1, ksize, borderType=cv2.BORDER_REFLECT) - mu_r * mu_r
    sig_r = np.sqrt(np.maximum(var_r, 0.0)).astype(np.float32)
    textured = sig_r >= options.min_texture
    sig_r = np.where(textured, sig_r, 0.0).astype(np.float32)
    parts = [_homography_parts(camera_ref, cam, pose * cam_ref_from_world.inverse())
             for cam, pose in zip(cameras_src, cams_src_from_world, strict=True)]
    n_src = len(sources)
    costs = np.empty((n_src, h, w), dtype=np.float32)
    stack = np.empty((h, w, 4), dtype=np.float32)
    prev_agg = np.full((h, w), np.inf, dtype=np.float32)
    best_cost = np.full((h, w), np.inf, dtype=np.float32)
    best_idx = np.full((h, w), -1, dtype=np.int32)
    c_prev = np.full((h, w), np.nan, dtype=np.float32)
    c_next = np.full((h, w), np.nan, dtype=np.float32)
    flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    for d, z in enumerate(depths):
        for s, (src, (A, B)) in enumerate(zip(sources, parts, strict=True)):
            H = A + B / z
            warped = cv2.warpPerspective(src, H, (w, h), flags=flags, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
            _stack_channels(warped, ref, stack)
            box = cv2.boxFilter(stack, -1, ksize, borderType=cv2.BORDER_REFLECT)
            _ncc_cost(box, mu_r, sig_r, np.float32(options.min_valid_fraction), costs[s])
        _aggregate_and_track(costs, np.int32(k), np.int32(d), prev_agg, best_cost, best_idx, c_prev, c_next)
    inv = 1.0 / depths
    step = inv[1] - inv[0] if len(inv) > 1 else 0.0
    idx = np.clip(best_idx, 0, len(depths) - 1)
    denom = c_prev - 2.0 * best_cost + c_next
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.where(np.isfinite(denom) & (denom > 1e-9), 0.5 * (c_prev - c_next) / denom, 0.0)
    delta = np.clip(delta, -0.5, 0.5)
    depth = 1.0 / (inv[idx] + delta * step)
    ncc = 1.0 - best_cost
    # a minimum on the first or last plane is most likely a surface outside the range: dropped
    valid = textured & (best_idx > 0) & (best_idx < len(depths) - 1) & np.isfinite(depth) & (depth > 0)
    return np.where(valid, depth, np.nan).astype(np.float32), ncc.astype(np.float32), textured, float(abs(step))


def plane_sweep_depth(image_ref: np.ndarray, camera_ref: Camera, cam_ref_from_world: Rigid3,
                      images_src: list[np.ndarray], cameras_src: list[Camera], cams_src_from_world: list[Rigid3],
                      depth_range: tuple[float, float], options: PlaneSweepOptions | None = None) -> DepthMap:
    """Depth, normal and confidence maps of a reference image from S >= 1 source images.

    Coarse to fine: the images are halved until their longest side is at most
    ``options.coarse_min_size``, the sweep runs at that level, and each finer level refines the
    upsampled depth by a per-pixel search of ``options.refine_hypotheses`` inverse depths within ± one
    coarse plane step (halving at each level; windowed NCC every ``options.refine_stride`` pixels,
    numba). On fountain-P11 at 800 px this is 2.5 times faster than a full-resolution sweep and agrees
    with it to 0.03 % (median) of the depth.

    Args:
        image_ref: (H, W[, 3]) reference image (BGR or gray, any depth).
        camera_ref: its pinhole camera (size W x H).
        cam_ref_from_world: its pose.
        images_src, cameras_src, cams_src_from_world: the S source images, cameras and poses.
        depth_range: (near, far) depths swept (e.g. :func:`photogram.dense.neighbours.depth_ranges`).
        options: sweep options.
    Returns:
        the :class:`DepthMap`.
    Raises:
        ValueError: no source image, image sizes that differ from the cameras, a bad depth range.
    """
    options = options or PlaneSweepOptions()
    if not images_src or not (len(images_src) == len(cameras_src) == len(cams_src_from_world)):
        raise ValueError(f"plane_sweep_depth: need S >= 1 source images with as many cameras and poses, got "
                         f"{len(images_src)}, {len(cameras_src)}, {len(cams_src_from_world)}")
    ref = gray_image(image_ref)
    h, w = ref.shape
    if (w, h) != (camera_ref.width, camera_ref.height):
        raise ValueError(f"plane_sweep_depth: reference image {w}x{h}, camera {camera_ref.width}x{camera_ref.height}")
    grays = []
    for img, cam in zip(images_src, cameras_src, strict=True):
        g = gray_image(img)
        if (g.shape[1], g.shape[0]) != (cam.width, cam.height):
            raise ValueError(f"plane_sweep_depth: source image {g.shape[1]}x{g.shape[0]}, camera "
                             f"{cam.width}x{cam.height}")
        grays.append(g)
    n_src = len(grays)
    k = int(min(max(options.best_k or math.ceil(n_src / 2), 1), n_src))
    levels = 0
    while max(w, h) / 2 ** levels > options.coarse_min_size:
        levels += 1
    pyramid = [(ref, camera_ref, grays, list(cameras_src))]
    for _ in range(levels):  # halve the reference and the sources, level by level
        r, cr, gs, cs = pyramid[-1]
        cr2 = cr.rescaled(0.5)
        cs2 = [c.rescaled(0.5) for c in cs]
        pyramid.append((cv2.resize(r, (cr2.width, cr2.height), interpolation=cv2.INTER_AREA), cr2,
                        [cv2.resize(g, (c.width, c.height), interpolation=cv2.INTER_AREA) for g, c in zip(gs, cs2,
                                                                                                         strict=True)],
                        cs2))
    r, cr, gs, cs = pyramid[-1]
    depth, ncc, textured, step = _sweep(r, cr, cam_ref_from_world, gs, cs, cams_src_from_world, depth_range,
                                        options, k)
    num = len(sweep_depths(cr, cam_ref_from_world, cs, cams_src_from_world, depth_range, options))
    half = step
    for r, cr, gs, cs in reversed(pyramid[:-1]):  # refine at each finer level, the search halving in depth
        depth[~(ncc >= options.min_ncc - 0.1)] = np.nan  # hopeless pixels are not refined
        depth0 = cv2.resize(depth, (cr.width, cr.height), interpolation=cv2.INTER_NEAREST)
        hmax, wmax = max(g.shape[0] for g in gs), max(g.shape[1] for g in gs)
        srcs = np.zeros((n_src, hmax, wmax), dtype=np.float32)
        sizes = np.zeros((n_src, 2), dtype=np.int64)
        for si, g in enumerate(gs):
            srcs[si, :g.shape[0], :g.shape[1]] = g
            sizes[si] = (g.shape[1], g.shape[0])
        parts = [_homography_parts(cr, c, pose * cam_ref_from_world.inverse())
                 for c, pose in zip(cs, cams_src_from_world, strict=True)]
        A = np.stack([p[0] for p in parts])
        B = np.stack([p[1] for p in parts])
        depth = np.empty((cr.height, cr.width), dtype=np.float32)
        ncc = np.empty((cr.height, cr.width), dtype=np.float32)
        _refine_kernel(r, srcs, sizes, A, B, depth0, float(half), int(options.refine_hypotheses), k,
                       int(options.window_radius), int(options.refine_stride), depth, ncc)
        half /= 2.0
    if levels:
        ksize = (2 * options.window_radius + 1,) * 2
        mu = cv2.boxFilter(ref, -1, ksize, borderType=cv2.BORDER_REFLECT)
        var = cv2.boxFilter(ref * ref, -1, ksize, borderType=cv2.BORDER_REFLECT) - mu * mu
        textured = np.sqrt(np.maximum(var, 0.0)) >= options.min_texture
    valid = textured & (ncc >= options.min_ncc) & np.isfinite(depth) & (depth > 0)
    depth = np.where(valid, depth, np.nan).astype(np.float32)
    confidence = np.where(valid, ncc, np.nan).astype(np.float32)
    return DepthMap(depth, normals_from_depth(depth, camera_ref), confidence, num)
