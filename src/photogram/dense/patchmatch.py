"""Multi-view depth and normal maps by PatchMatch stereo: per-pixel slanted planes on the CPU.

For a reference image r and source images s = 1..S, every pixel p of r carries a plane hypothesis:
its depth d (z in the reference camera frame) and a unit normal n (camera frame, facing the camera,
``n . X < 0``). With X = d K_r^-1 p̃ the pixel's 3D point and ρ = nᵀX, the plane ``nᵀY = ρ`` maps r
to s by the plane-induced homography ``H = K_s (R_sr + t_sr nᵀ / ρ) K_r^-1``; with n = (0, 0, 1) and
ρ = z it is the fronto-parallel homography of :mod:`photogram.dense.planesweep`
(``_homography_parts``: ``A + B / z``).

Cost of a hypothesis (Schönberger et al., "Pixelwise view selection for unstructured multi-view
stereo", ECCV 2016, eq. 4): ``1 - NCC_w`` per source, the NCC weighted bilaterally (Gaussian in the
sample's distance to p and in its grey-level difference to p's, reference side only) over a window
of radius ``window_radius`` sampled every ``window_step`` pixels (as Gipuma and COLMAP), the source
sampled bilinearly through H; a source whose warped window leaves its image costs the maximum (2).
Per-pixel view selection: the S costs are aggregated into the mean of the best k (``best_k``,
default ⌈S/2⌉), so a source in which p is occluded does not count (the "best-k" selection of Xu &
Tao, "Multi-scale geometric consistency guided multi-view stereo" (ACMH), CVPR 2019, in its simplest
form).

Search (Galliani et al., "Massively parallel multiview stereopsis by surface normal diffusion"
(Gipuma), ICCV 2015): the pixels are split in a red-black checkerboard; the red pixels are updated in
parallel from the black ones, then the black from the red (``numba.prange`` over the rows of one
colour; a pixel reads only the other colour, so the result does not depend on the thread count).
Each update tries the planes of the neighbours at distance 1 and 5 along the rows and columns (all of
the other colour; a neighbour's plane is intersected with p's ray, not copied), then refines: a fully
random plane, random depth with the current normal, the current depth with a random normal, and
perturbations of both whose ranges shrink within the update and from iteration to iteration. A
hypothesis replaces the current one when its aggregated cost is lower. Random numbers come from a
hash of (seed, pass, pixel): same seed, same bytes.

Coarse to fine: the images are halved until their longest side is at most ``coarse_max_size``; the
plane sweep (:func:`photogram.dense.planesweep.plane_sweep_depth`) or ``initial`` gives the start
(pixels without a depth get random planes), ``coarse_iterations`` iterations run there, and each finer
level starts from the planes of the coarser one (each fine pixel intersects its coarse pixel's plane)
with ``fine_iterations`` iterations, up to the size of the given images. The finer levels search
locally: the neighbours at distance 1 and the perturbations only (``fine_far_propagation``,
``fine_first_random``), half the planes of a coarse update. Pixels whose aggregated NCC
is below ``min_ncc`` or whose reference window has no texture are invalid (NaN), as in the sweep.

Geometric consistency (Schönberger et al. 2016, §4.3 and eq. 8; COLMAP's ``geom_consistency``; the
"geometric consistency guided" iterations of Xu & Tao's ACMM, CVPR 2019): once every image has a
photometric map, a second round refines each map against its sources' maps (``source_depths``). A
source's cost of a hypothesis becomes ``(1 - NCC_s) + λ min(ψ_s, ψ_max)``, ψ_s the forward-backward
reprojection error of the hypothesis' centre point (the point at its depth on the pixel's ray): project
it into s, read s's depth at the nearest pixel (COLMAP's point-filtered depth texture; bilinear reads
would blend the two sides of a depth edge into a point on neither), back-project that source pixel at
that depth and project it into the reference; ψ_s is the distance to the pixel, in reference pixels
(:func:`forward_backward_error`). A lookup behind a camera, outside s's map or on an invalid depth costs
ψ_max. λ = ``geom_consistency_regularizer`` (0.3), ψ_max = ``geom_consistency_max_cost`` (3 px), as in
COLMAP. The best-k selection uses these combined per-source costs, so a source whose map disagrees
counts less. The round starts from the photometric planes at the images' size (``initial``; its
invalid pixels get random planes) and runs ``geom_iterations`` red-black iterations there (the
perturbation ranges of a late iteration). Validity and confidence then use the winning plane's
photometric cost alone (mean of its k lowest 1 - NCC_s, ``min_ncc``), as COLMAP's filter tests the
photometric NCC: the confidence keeps its meaning (an NCC in [-1, 1]) in both rounds, and the
agreement between views is left to the fusion, which checks it anyway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from photogram.camera import Camera
from photogram.camera.pixels import calibration_matrix_to_opencv
from photogram.dense.planesweep import (
    DepthMap,
    PlaneSweepOptions,
    gray_image,
    insert_sorted,
    plane_sweep_depth,
    warped_window_sums,
)
from photogram.geometry.rigid import Rigid3

__all__ = ["PatchMatchOptions", "forward_backward_error", "patchmatch_depth"]

_MAX_COST = 2.0
_MASK32 = 0xFFFFFFFF
# propagation neighbours (dx, dy): distance 1 and 5 along the axes, all of the other colour (Gipuma)
_PROPAGATION = np.array([[-1, 0], [1, 0], [0, -1], [0, 1], [-5, 0], [5, 0], [0, -5], [0, 5]], dtype=np.int64)
_NEAR_PROPAGATION = _PROPAGATION[:4]  # distance 1 only: the finer levels' local search
_GEOMETRIC_LEVEL = 512  # the geometric round's passes draw from pass ids no photometric level uses


@dataclass(frozen=True)
class PatchMatchOptions:
    """Options of PatchMatch stereo (:func:`patchmatch_depth`).

    Attributes:
        window_radius: half size of the NCC window, pixels (samples at offsets -r, -r + step, ..., r).
        window_step: the window is sampled every this many pixels.
        sigma_spatial: bilateral weight's spatial standard deviation, pixels (None: ``window_radius``).
        sigma_color: bilateral weight's grey-level standard deviation (0..255 scale).
        best_k: sources averaged per pixel (the k lowest costs); None: ⌈S/2⌉.
        coarse_max_size: PatchMatch starts on the images halved until their longest side is at most this.
        coarse_iterations: red-black iterations (one red and one black pass each) at the coarsest level.
        fine_iterations: iterations at each finer level.
        refine_steps: perturbations of depth and normal per update, their ranges divided by 4 each.
        min_ncc: pixels whose best aggregated NCC is lower are invalid.
        min_texture: pixels whose reference window has a grey-level standard deviation below this are
            invalid (0..255 scale).
        min_cos_view: hypotheses whose normal makes an angle with the viewing ray of cosine below this
            are not tried (grazing planes).
        seed: seed of the random hypotheses.
        geom_consistency: the dense stage (:func:`photogram.dense.pipeline.dense_reconstruct`) runs a
            second, geometric round from the first round's (photometric) maps of every image (module
            docstring). :func:`patchmatch_depth` itself runs it whenever it is given ``source_depths``.
            Off by default: it makes the depth maps more accurate (benchmarks/dense.py at 400 px: share
            of pixels within 1 % of the true depth 93.3 -> 94.5 %, fountain maps agreeing 87.6 -> 90.1 %)
            but not the fused points (F1 at 0.5 % 86.2 -> 86.0: the fusion's consistency check already
            removes what it removes, and consistent errors pass both), for 1.5-2x the time.
        geom_consistency_regularizer: λ, the weight of the forward-backward reprojection error in a
            source's cost (Schönberger et al. 2016, eq. 8; COLMAP's default 0.3).
        geom_consistency_max_cost: ψ_max, the truncation of that error, reference pixels (COLMAP: 3).
        geom_iterations: red-black iterations of the geometric round (at the images' size only).
        fine_far_propagation: the levels finer than the coarsest also try the neighbours at distance 5
            (default False: distance 1 only).
        fine_first_random: the random hypotheses of the finer levels' updates start at this one (0: a
            fully random plane, a random depth with the current normal, the current depth with a
            random normal; 2: the random normal only; 3, the default: none, perturbations only).
            The finer levels start from the coarser level's planes, so what is left there is local
            search: with both defaults an update tries 7 planes instead of 14, and a 1600 px map of
            the benchmark's synthetic scene takes 31.5 s instead of 55.2 s (4 sources, 2 threads)
            with the same accuracy (pixels within 1 % of the true depth 98.8 %, within 0.2 % 96.3 %
            against 96.4 %).
    """

    window_radius: int = 5
    window_step: int = 2
    sigma_spatial: float | None = None
    sigma_color: float = 0.2 * 255
    best_k: int | None = None
    coarse_max_size: int = 400
    coarse_iterations: int = 4
    fine_iterations: int = 2
    refine_steps: int = 3
    min_ncc: float = 0.5
    min_texture: float = 2.0
    min_cos_view: float = 0.1
    seed: int = 0
    geom_consistency: bool = False
    geom_consistency_regularizer: float = 0.3
    geom_consistency_max_cost: float = 3.0
    geom_iterations: int = 2
    fine_far_propagation: bool = False
    fine_first_random: int = 3

    def __post_init__(self) -> None:
        if self.window_radius < 1:
            raise ValueError(f"window_radius must be at least 1, got {self.window_radius}")
        if not 1 <= self.window_step <= self.window_radius:
            raise ValueError(f"window_step must be in 1..window_radius, got {self.window_step}")
        if self.sigma_spatial is not None and not self.sigma_spatial > 0:
            raise ValueError(f"sigma_spatial must be positive, got {self.sigma_spatial}")
        if not self.sigma_color > 0:
            raise ValueError(f"sigma_color must be positive, got {self.sigma_color}")
        if self.best_k is not None and self.best_k < 1:
            raise ValueError(f"best_k must be at least 1, got {self.best_k}")
        if self.coarse_max_size < 16:
            raise ValueError(f"coarse_max_size must be at least 16, got {self.coarse_max_size}")
        if self.coarse_iterations < 0 or self.fine_iterations < 0 or self.refine_steps < 0:
            raise ValueError("coarse_iterations, fine_iterations and refine_steps must be non-negative, got "
                             f"{self.coarse_iterations}, {self.fine_iterations}, {self.refine_steps}")
        if not -1.0 <= self.min_ncc <= 1.0:
            raise ValueError(f"min_ncc must be in [-1, 1], got {self.min_ncc}")
        if self.min_texture < 0:
            raise ValueError(f"min_texture must be non-negative, got {self.min_texture}")
        if not 0.0 <= self.min_cos_view < 1.0:
            raise ValueError(f"min_cos_view must be in [0, 1), got {self.min_cos_view}")
        if not (math.isfinite(self.geom_consistency_regularizer) and self.geom_consistency_regularizer >= 0):
            raise ValueError("geom_consistency_regularizer must be non-negative, got "
                             f"{self.geom_consistency_regularizer}")
        if not (math.isfinite(self.geom_consistency_max_cost) and self.geom_consistency_max_cost > 0):
            raise ValueError(f"geom_consistency_max_cost must be positive, got {self.geom_consistency_max_cost}")
        if not 0 <= self.fine_first_random <= 3:
            raise ValueError(f"fine_first_random must be in 0..3, got {self.fine_first_random}")
        if self.geom_iterations < 0:
            raise ValueError(f"geom_iterations must be non-negative, got {self.geom_iterations}")


# ------------------------------------------------------------------------------------------ kernels


@numba.njit(cache=True)
def _hash32(x):  # pragma: no cover - compiled
    """A 32-bit integer hash (xorshift-multiply rounds; multipliers < 2^31 so int64 never overflows)."""
    x = (x ^ (x >> 16)) & 0xFFFFFFFF
    x = (x * 0x2C1B3C6D) & 0xFFFFFFFF
    x = (x ^ (x >> 15)) & 0xFFFFFFFF
    x = (x * 0x297A2D39) & 0xFFFFFFFF
    x = (x ^ (x >> 16)) & 0xFFFFFFFF
    return x


@numba.njit(cache=True)
def _uniform(state):  # pragma: no cover - compiled
    """(next state, a uniform number in [0, 1))."""
    state = _hash32((state + 0x6F4A7C15) & 0xFFFFFFFF)
    return state, state / 4294967296.0


@numba.njit(cache=True)
def _reference_window(ref, x, y, radius, step, sigma_s, sigma_c, xs, ys, rv, wv):  # pragma: no cover
    """The bilateral-weighted reference window of pixel (x, y): sample positions (xs, ys), values rv
    and weights wv (normalised to sum 1); returns (samples, weighted mean, weighted variance)."""
    h, w = ref.shape
    centre = ref[y, x]
    n = 0
    total = 0.0
    for dy in range(-radius, radius + 1, step):
        yy = min(max(y + dy, 0), h - 1)
        for dx in range(-radius, radius + 1, step):
            xx = min(max(x + dx, 0), w - 1)
            r = ref[yy, xx]
            diff = r - centre
            wt = math.exp(-(dx * dx + dy * dy) / (2.0 * sigma_s * sigma_s) - diff * diff / (2.0 * sigma_c * sigma_c))
            xs[n] = xx
            ys[n] = yy
            rv[n] = r
            wv[n] = wt
            total += wt
            n += 1
    mean = 0.0
    for i in range(n):
        wv[i] /= total
        mean += wv[i] * rv[i]
    var = 0.0
    for i in range(n):
        var += wv[i] * (rv[i] - mean) * (rv[i] - mean)
    return n, mean, var


@numba.njit(cache=True)
def _fb_error(M, b, Mb, bb, dsrc, dsizes, s, x, y, depth, max_cost):  # pragma: no cover - compiled
    """Forward-backward reprojection error ψ (reference pixels) of the point at ``depth`` on pixel (x, y)'s
    ray through source ``s``'s depth map (Schönberger et al. 2016, §4.3; COLMAP's
    ``ComputeGeomConsistencyCost``), truncated at ``max_cost``; OpenCV pixel coordinates.

    The point projects into s at ``p_s ~ depth M_s (x, y, 1) + b_s``; s's depth D there is read at the
    nearest pixel (as COLMAP's point-filtered texture: no blending across depth edges); the source point
    ``D K_s^-1 (u, v, 1)`` projects back into the reference at ``p_r ~ D Mb_s (u, v, 1) + bb_s``;
    ψ = |(x, y) - p_r|. A projection behind a camera, outside s's map or onto an invalid (NaN) depth
    costs ``max_cost``."""
    pz = depth * (M[s, 2, 0] * x + M[s, 2, 1] * y + M[s, 2, 2]) + b[s, 2]
    if not pz > 1e-12:
        return max_cost
    u = (depth * (M[s, 0, 0] * x + M[s, 0, 1] * y + M[s, 0, 2]) + b[s, 0]) / pz
    v = (depth * (M[s, 1, 0] * x + M[s, 1, 1] * y + M[s, 1, 2]) + b[s, 1]) / pz
    if not (u >= -0.5 and v >= -0.5 and u < dsizes[s, 0] - 0.5 and v < dsizes[s, 1] - 0.5):
        return max_cost
    d_s = float(dsrc[s, int(v + 0.5), int(u + 0.5)])  # the nearest pixel (u, v >= -0.5: truncation = floor)
    if not d_s > 0.0:
        return max_cost
    qz = d_s * (Mb[s, 2, 0] * u + Mb[s, 2, 1] * v + Mb[s, 2, 2]) + bb[s, 2]
    if not qz > 1e-12:
        return max_cost
    ex = x - (d_s * (Mb[s, 0, 0] * u + Mb[s, 0, 1] * v + Mb[s, 0, 2]) + bb[s, 0]) / qz
    ey = y - (d_s * (Mb[s, 1, 0] * u + Mb[s, 1, 1] * v + Mb[s, 1, 2]) + bb[s, 1]) / qz
    return min(math.sqrt(ex * ex + ey * ey), max_cost)


@numba.njit(cache=True)
def _plane_cost(srcs, sizes, M, b, Kinv, x, y, depth, n0, n1, n2, k, xs, ys, rv, wv, n_samp, mean_r, var_r,
                costs_src, dsrc, dsizes, Mb, bb, geom_w, geom_max):  # pragma: no cover - compiled
    """Aggregated cost (mean of the k lowest per-source costs) of the plane through the point at
    ``depth`` on pixel (x, y)'s ray with normal (n0, n1, n2); OpenCV pixel coordinates. A source's cost
    is 1 - NCC_w, plus ``geom_w`` min(ψ_s, ``geom_max``) when ``geom_w`` > 0 (:func:`_fb_error` through
    the source depth maps ``dsrc``)."""
    # q = nᵀ K_r^-1 (OpenCV pixels): rho = nᵀX = depth * q.(x, y, 1)
    q0 = n0 * Kinv[0, 0] + n1 * Kinv[1, 0] + n2 * Kinv[2, 0]
    q1 = n0 * Kinv[0, 1] + n1 * Kinv[1, 1] + n2 * Kinv[2, 1]
    q2 = n0 * Kinv[0, 2] + n1 * Kinv[1, 2] + n2 * Kinv[2, 2]
    rho = depth * (q0 * x + q1 * y + q2)
    if abs(rho) < 1e-12:
        return _MAX_COST
    n_src = srcs.shape[0]
    for s in range(n_src):
        c0 = b[s, 0] / rho
        c1 = b[s, 1] / rho
        c2 = b[s, 2] / rho
        h00 = M[s, 0, 0] + c0 * q0
        h01 = M[s, 0, 1] + c0 * q1
        h02 = M[s, 0, 2] + c0 * q2
        h10 = M[s, 1, 0] + c1 * q0
        h11 = M[s, 1, 1] + c1 * q1
        h12 = M[s, 1, 2] + c1 * q2
        h20 = M[s, 2, 0] + c2 * q0
        h21 = M[s, 2, 1] + c2 * q1
        h22 = M[s, 2, 2] + c2 * q2
        ok, ms, mss, mrs = warped_window_sums(srcs, s, sizes[s, 0] - 1.0, sizes[s, 1] - 1.0, h00, h01, h02, h10, h11,
                                              h12, h20, h21, h22, xs, ys, wv, rv, n_samp)
        cost = _MAX_COST
        if ok:
            var_s = mss - ms * ms
            if var_s > 1e-6:
                ncc = (mrs - mean_r * ms) / math.sqrt(var_r * var_s)
                cost = 1.0 - min(max(ncc, -1.0), 1.0)
        if geom_w > 0.0:
            cost += geom_w * _fb_error(M, b, Mb, bb, dsrc, dsizes, s, x, y, depth, geom_max)
        insert_sorted(costs_src, s, cost)
    total = 0.0
    for s in range(k):
        total += costs_src[s]
    return total / k


@numba.njit(parallel=True, cache=True, fastmath=False)
def _initial_costs(ref, srcs, sizes, M, b, Kinv, depth, normal, k, radius, step, sigma_s, sigma_c, cost, dsrc,
                   dsizes, Mb, bb, geom_w, geom_max):  # pragma: no cover - compiled
    """The aggregated cost of every pixel's current plane (with the geometric term when ``geom_w`` > 0)."""
    h, w = ref.shape
    side = (2 * radius) // step + 1
    for y in numba.prange(h):
        xs = np.empty(side * side)
        ys = np.empty(side * side)
        rv = np.empty(side * side)
        wv = np.empty(side * side)
        costs_src = np.empty(srcs.shape[0])
        for x in range(w):
            n_samp, mean_r, var_r = _reference_window(ref, x, y, radius, step, sigma_s, sigma_c, xs, ys, rv, wv)
            if var_r < 1e-4:
                cost[y, x] = _MAX_COST
                continue
            cost[y, x] = _plane_cost(srcs, sizes, M, b, Kinv, x, y, depth[y, x], normal[y, x, 0], normal[y, x, 1],
                                     normal[y, x, 2], k, xs, ys, rv, wv, n_samp, mean_r, var_r, costs_src, dsrc,
                                     dsizes, Mb, bb, geom_w, geom_max)


@numba.njit(cache=True)
def _random_unit(state):  # pragma: no cover - compiled
    state, u = _uniform(state)
    state, v = _uniform(state)
    z = 2.0 * u - 1.0
    r = math.sqrt(max(1.0 - z * z, 0.0))
    phi = 2.0 * math.pi * v
    return state, r * math.cos(phi), r * math.sin(phi), z


@numba.njit(parallel=True, cache=True, fastmath=False)
def _patchmatch_pass(ref, srcs, sizes, M, b, Kinv, depth, normal, cost, colour, k, radius, step, sigma_s, sigma_c,
                     inv_near, inv_far, depth_scale, normal_scale, refine_steps, min_cos, seed, pass_id,
                     offsets, dsrc, dsizes, Mb, bb, geom_w, geom_max, first_random):  # pragma: no cover - compiled
    """One checkerboard pass: every pixel with (x + y) % 2 == colour tries its neighbours' planes
    (``offsets`` (P, 2) of the other colour), then random and perturbed planes; keeps the cheapest
    (costs of :func:`_plane_cost`, with the geometric term when ``geom_w`` > 0). ``first_random``: the
    random hypotheses tried are those from this one on (0: fully random, random depth, random normal;
    2: the random normal only; 3: none).

    ``depth_scale``: range of the inverse-depth perturbation (1 / depth units); ``normal_scale``: of
    the normal's (unitless, per component); both divided by 4 at each refinement step.
    """
    h, w = ref.shape
    side = (2 * radius) // step + 1
    n_prop = offsets.shape[0]
    pass_hash = _hash32((_hash32(seed & 0xFFFFFFFF) ^ pass_id) & 0xFFFFFFFF)
    for y in numba.prange(h):
        xs = np.empty(side * side)
        ys = np.empty(side * side)
        rv = np.empty(side * side)
        wv = np.empty(side * side)
        costs_src = np.empty(srcs.shape[0])
        for x in range((y + colour) % 2, w, 2):
            n_samp, mean_r, var_r = _reference_window(ref, x, y, radius, step, sigma_s, sigma_c, xs, ys, rv, wv)
            if var_r < 1e-4:
                cost[y, x] = _MAX_COST
                continue
            # the viewing ray (z = 1) and its unit direction
            r0 = Kinv[0, 0] * x + Kinv[0, 1] * y + Kinv[0, 2]
            r1 = Kinv[1, 0] * x + Kinv[1, 1] * y + Kinv[1, 2]
            r2 = Kinv[2, 0] * x + Kinv[2, 1] * y + Kinv[2, 2]
            r_norm = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
            best_d = depth[y, x]
            best_n0 = normal[y, x, 0]
            best_n1 = normal[y, x, 1]
            best_n2 = normal[y, x, 2]
            best_c = cost[y, x]
            # propagation: the neighbours' planes intersected with this pixel's ray
            for j in range(n_prop):
                xn = x + offsets[j, 0]
                yn = y + offsets[j, 1]
                if xn < 0 or yn < 0 or xn >= w or yn >= h:
                    continue
                m0 = normal[yn, xn, 0]
                m1 = normal[yn, xn, 1]
                m2 = normal[yn, xn, 2]
                dn = depth[yn, xn]
                rn0 = Kinv[0, 0] * xn + Kinv[0, 1] * yn + Kinv[0, 2]
                rn1 = Kinv[1, 0] * xn + Kinv[1, 1] * yn + Kinv[1, 2]
                rn2 = Kinv[2, 0] * xn + Kinv[2, 1] * yn + Kinv[2, 2]
                den = m0 * r0 + m1 * r1 + m2 * r2
                if den > -min_cos * r_norm:
                    continue  # grazing or facing away from this pixel's ray
                d = dn * (m0 * rn0 + m1 * rn1 + m2 * rn2) / den
                if not (d > 0.0) or 1.0 / d > inv_near or 1.0 / d < inv_far:
                    continue
                if m0 == best_n0 and m1 == best_n1 and m2 == best_n2 and abs(d - best_d) <= 1e-9 * d:
                    continue  # the plane this pixel already has
                c = _plane_cost(srcs, sizes, M, b, Kinv, x, y, d, m0, m1, m2, k, xs, ys, rv, wv, n_samp, mean_r,
                                var_r, costs_src, dsrc, dsizes, Mb, bb, geom_w, geom_max)
                if c < best_c:
                    best_c = c
                    best_d = d
                    best_n0 = m0
                    best_n1 = m1
                    best_n2 = m2
            # refinement: random and perturbed planes
            state = _hash32((pass_hash ^ _hash32(y * w + x)) & 0xFFFFFFFF)
            for t in range(first_random, 3 + refine_steps):
                if t < 3:
                    state, u = _uniform(state)
                    inv = inv_far + u * (inv_near - inv_far)
                    state, m0, m1, m2 = _random_unit(state)
                    if t == 1:  # random depth, current normal
                        m0 = best_n0
                        m1 = best_n1
                        m2 = best_n2
                    elif t == 2:  # current depth, random normal
                        inv = 1.0 / best_d
                else:
                    scale = 0.25 ** (t - 3)
                    state, u = _uniform(state)
                    inv = 1.0 / best_d + (2.0 * u - 1.0) * depth_scale * scale
                    state, u0 = _uniform(state)
                    state, u1 = _uniform(state)
                    state, u2 = _uniform(state)
                    m0 = best_n0 + (2.0 * u0 - 1.0) * normal_scale * scale
                    m1 = best_n1 + (2.0 * u1 - 1.0) * normal_scale * scale
                    m2 = best_n2 + (2.0 * u2 - 1.0) * normal_scale * scale
                if inv > inv_near or inv < inv_far or not (inv > 0.0):
                    continue
                norm = math.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
                if norm < 1e-9:
                    continue
                m0 /= norm
                m1 /= norm
                m2 /= norm
                den = m0 * r0 + m1 * r1 + m2 * r2
                if den > 0.0:  # facing away: flipped
                    m0 = -m0
                    m1 = -m1
                    m2 = -m2
                    den = -den
                if den > -min_cos * r_norm:
                    continue
                d = 1.0 / inv
                c = _plane_cost(srcs, sizes, M, b, Kinv, x, y, d, m0, m1, m2, k, xs, ys, rv, wv, n_samp, mean_r,
                                var_r, costs_src, dsrc, dsizes, Mb, bb, geom_w, geom_max)
                if c < best_c:
                    best_c = c
                    best_d = d
                    best_n0 = m0
                    best_n1 = m1
                    best_n2 = m2
            depth[y, x] = best_d
            normal[y, x, 0] = best_n0
            normal[y, x, 1] = best_n1
            normal[y, x, 2] = best_n2
            cost[y, x] = best_c


# ------------------------------------------------------------------------------------------- driver


def _rays(camera: Camera) -> np.ndarray:
    """(H, W, 3) viewing rays (z = 1) of the pixel centres, camera frame."""
    h, w = camera.height, camera.width
    ys, xs = np.mgrid[0:h, 0:w]
    xy = camera.cam_from_img(np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])).reshape(h, w, 2)
    return np.dstack([xy, np.ones((h, w))])


def _random_planes(rng: np.random.Generator, rays: np.ndarray, mask: np.ndarray, inv_range: tuple[float, float],
                   depth: np.ndarray, normal: np.ndarray) -> None:
    """Random planes (depth uniform in inverse depth, normal facing the camera) where ``mask``."""
    count = int(mask.sum())
    inv_far, inv_near = inv_range
    depth[mask] = 1.0 / rng.uniform(inv_far, inv_near, count)
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    r = rays[mask]
    n[np.sum(n * r, axis=1) > 0] *= -1
    # grazing draws become fronto-parallel
    r_unit = r / np.linalg.norm(r, axis=1, keepdims=True)
    grazing = np.sum(n * r_unit, axis=1) > -0.3
    n[grazing] = -r_unit[grazing]
    normal[mask] = n


def _fill_start(depth: np.ndarray, normal: np.ndarray, camera: Camera, inv_range: tuple[float, float],
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The start planes from a depth and a normal map (NaN = unknown): pixels without a depth (or
    out of range) get random planes, depths without a normal a normal facing the camera."""
    rays = _rays(camera)
    depth = np.array(depth, dtype=np.float64)
    normal = np.array(normal, dtype=np.float64)
    inv_far, inv_near = inv_range
    with np.errstate(invalid="ignore", divide="ignore"):
        bad = ~(np.isfinite(depth) & (1.0 / depth >= inv_far) & (1.0 / depth <= inv_near))
    _random_planes(rng, rays, bad, inv_range, depth, normal)
    r_unit = rays / np.linalg.norm(rays, axis=2, keepdims=True)
    with np.errstate(invalid="ignore"):
        no_normal = ~np.all(np.isfinite(normal), axis=2) | (np.sum(normal * r_unit, axis=2) > -0.05)
    normal[no_normal] = -r_unit[no_normal]
    normal /= np.linalg.norm(normal, axis=2, keepdims=True)
    return depth, np.ascontiguousarray(normal)


def _upsample_planes(depth: np.ndarray, normal: np.ndarray, coarse: Camera, fine: Camera,
                     inv_range: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Planes of a finer level: each fine pixel takes its coarse pixel's plane, intersected with its
    own ray (depths clipped to the range)."""
    hf, wf = fine.height, fine.width
    hc, wc = coarse.height, coarse.width
    rows = np.minimum((np.arange(hf) * hc) // hf, hc - 1)
    cols = np.minimum((np.arange(wf) * wc) // wf, wc - 1)
    d_c = depth[np.ix_(rows, cols)]
    n = normal[np.ix_(rows, cols)]
    rho = d_c * np.sum(n * _rays(coarse)[np.ix_(rows, cols)], axis=2)
    den = np.sum(n * _rays(fine), axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        d_f = rho / den
    inv_far, inv_near = inv_range
    ok = np.isfinite(d_f) & (d_f > 0)
    d_f = np.where(ok, d_f, d_c)
    d_f = 1.0 / np.clip(1.0 / d_f, inv_far, inv_near)
    return d_f, np.ascontiguousarray(n)


def _level_arrays(camera_ref: Camera, cam_ref_from_world: Rigid3, grays: list[np.ndarray], cameras: list[Camera],
                  poses: list[Rigid3]):
    """Kernel inputs of one level: padded sources (S, Hmax, Wmax), sizes (S, 2), the homographies'
    parts M (S, 3, 3) and b (S, 3) in OpenCV pixels (H = M + b qᵀ / ρ, q = nᵀ K_r^-1), K_r^-1 (OpenCV
    pixels)."""
    n_src = len(grays)
    hmax, wmax = max(g.shape[0] for g in grays), max(g.shape[1] for g in grays)
    srcs = np.zeros((n_src, hmax, wmax), dtype=np.float32)
    sizes = np.zeros((n_src, 2), dtype=np.int64)
    for s, g in enumerate(grays):
        srcs[s, :g.shape[0], :g.shape[1]] = g
        sizes[s] = (g.shape[1], g.shape[0])
    Kinv = np.linalg.inv(calibration_matrix_to_opencv(camera_ref.calibration_matrix()))
    M = np.empty((n_src, 3, 3))
    b = np.empty((n_src, 3))
    world_from_ref = cam_ref_from_world.inverse()
    for s, (cam, pose) in enumerate(zip(cameras, poses, strict=True)):
        src_from_ref = pose * world_from_ref
        K_s = calibration_matrix_to_opencv(cam.calibration_matrix())
        M[s] = K_s @ src_from_ref.rotation @ Kinv
        b[s] = K_s @ src_from_ref.translation
    return srcs, sizes, M, b, np.ascontiguousarray(Kinv)


def _texture_mask(ref: np.ndarray, radius: int, min_texture: float) -> np.ndarray:
    ksize = (2 * radius + 1,) * 2
    mu = cv2.boxFilter(ref, -1, ksize, borderType=cv2.BORDER_REFLECT)
    var = cv2.boxFilter(ref * ref, -1, ksize, borderType=cv2.BORDER_REFLECT) - mu * mu
    return np.sqrt(np.maximum(var, 0.0)) >= min_texture


def _backward_arrays(camera_ref: Camera, cam_ref_from_world: Rigid3, cameras: list[Camera],
                     poses: list[Rigid3]) -> tuple[np.ndarray, np.ndarray]:
    """The back-projection parts of the forward-backward error, OpenCV pixels: Mb (S, 3, 3) =
    K_r R_rs K_s^-1 and bb (S, 3) = K_r t_rs, so that a source pixel (u, v) at depth D maps to the
    reference pixel ``~ D Mb (u, v, 1) + bb``."""
    K_r = calibration_matrix_to_opencv(camera_ref.calibration_matrix())
    Mb = np.empty((len(cameras), 3, 3))
    bb = np.empty((len(cameras), 3))
    for s, (cam, pose) in enumerate(zip(cameras, poses, strict=True)):
        ref_from_src = cam_ref_from_world * pose.inverse()
        Mb[s] = K_r @ ref_from_src.rotation @ np.linalg.inv(calibration_matrix_to_opencv(cam.calibration_matrix()))
        bb[s] = K_r @ ref_from_src.translation
    return Mb, bb


def _source_depth_arrays(depths: list[np.ndarray] | None, cameras: list[Camera],
                         where: str) -> tuple[np.ndarray, np.ndarray]:
    """The source depth maps padded into (S, Hmax, Wmax) float32 (NaN outside each map) and their
    sizes (S, 2) (width, height); with ``depths`` None, the empty placeholders of the photometric
    kernels. Raises ValueError on a count or a size that does not match the cameras."""
    if depths is None:
        return np.zeros((1, 1, 1), dtype=np.float32), np.zeros((1, 2), dtype=np.int64)
    if len(depths) != len(cameras):
        raise ValueError(f"{where}: {len(depths)} source depth maps for {len(cameras)} source images")
    shapes = [np.shape(d) for d in depths]
    for s, (shape, cam) in enumerate(zip(shapes, cameras, strict=True)):
        if shape != (cam.height, cam.width):
            raise ValueError(f"{where}: source depth map {s} has shape {shape}, its camera is "
                             f"{cam.width}x{cam.height}")
    dsrc = np.full((len(depths), max(h for h, _ in shapes), max(w for _, w in shapes)), np.nan, dtype=np.float32)
    dsizes = np.zeros((len(depths), 2), dtype=np.int64)
    for s, d in enumerate(depths):
        dsrc[s, :d.shape[0], :d.shape[1]] = d
        dsizes[s] = (d.shape[1], d.shape[0])
    return dsrc, dsizes


@numba.njit(parallel=True, cache=True)
def _forward_backward_errors(depth, M, b, Mb, bb, dsrc, dsizes, max_cost, out):  # pragma: no cover - compiled
    """ψ (:func:`_fb_error`, source 0) of every pixel's depth; NaN where the depth is not positive."""
    h, w = depth.shape
    for y in numba.prange(h):
        for x in range(w):
            d = depth[y, x]
            if d > 0.0:
                out[y, x] = _fb_error(M, b, Mb, bb, dsrc, dsizes, 0, x, y, d, max_cost)
            else:
                out[y, x] = np.nan


def forward_backward_error(depth_ref: np.ndarray, camera_ref: Camera, cam_ref_from_world: Rigid3,
                           depth_src: np.ndarray, camera_src: Camera, cam_src_from_world: Rigid3,
                           max_cost: float = 3.0) -> np.ndarray:
    """The forward-backward reprojection error of a reference depth map through a source depth map.

    The geometric term of PatchMatch (Schönberger et al., "Pixelwise view selection for unstructured
    multi-view stereo", ECCV 2016, §4.3): pixel p of the reference at depth d is the point X; X projects
    into the source at q, the source's depth at q (nearest pixel) gives the source point Y, and
    ψ = |p - π_r(Y)| in reference pixels (0 where both maps agree on the surface).

    Args:
        depth_ref: (H, W) reference depths (z, pose units; NaN or <= 0: no depth) at the size of ``camera_ref``.
        camera_ref, cam_ref_from_world: the reference's pinhole camera and pose.
        depth_src: (Hs, Ws) the source's depth map (NaN = invalid) at the size of ``camera_src``.
        camera_src, cam_src_from_world: the source's pinhole camera and pose.
        max_cost: ψ is truncated here; a point that projects behind a camera, outside the source map or
            onto an invalid source depth gets ``max_cost`` (pixels).
    Returns:
        (H, W) float64 ψ in [0, max_cost] (pixels); NaN where the reference has no depth.
    """
    depth_ref = np.asarray(depth_ref, dtype=np.float64)
    if depth_ref.shape != (camera_ref.height, camera_ref.width):
        raise ValueError(f"forward_backward_error: reference depth map {depth_ref.shape}, camera "
                         f"{camera_ref.width}x{camera_ref.height}")
    if not max_cost > 0:
        raise ValueError(f"forward_backward_error: max_cost must be positive, got {max_cost}")
    _, _, M, b, _ = _level_arrays(camera_ref, cam_ref_from_world, [np.zeros((1, 1), np.float32)], [camera_src],
                                  [cam_src_from_world])
    Mb, bb = _backward_arrays(camera_ref, cam_ref_from_world, [camera_src], [cam_src_from_world])
    dsrc, dsizes = _source_depth_arrays([np.asarray(depth_src, dtype=np.float32)], [camera_src],
                                        "forward_backward_error")
    out = np.empty(depth_ref.shape)
    _forward_backward_errors(np.ascontiguousarray(depth_ref), M, b, Mb, bb, dsrc, dsizes, float(max_cost), out)
    return out


def patchmatch_depth(image_ref: np.ndarray, camera_ref: Camera, cam_ref_from_world: Rigid3,
                     images_src: list[np.ndarray], cameras_src: list[Camera], cams_src_from_world: list[Rigid3],
                     depth_range: tuple[float, float], options: PatchMatchOptions | None = None,
                     initial: DepthMap | None = None, sweep_options: PlaneSweepOptions | None = None,
                     source_depths: list[np.ndarray] | None = None) -> DepthMap:
    """Depth, normal and confidence maps of a reference image from S >= 1 source images by PatchMatch.

    Same conventions as :func:`photogram.dense.planesweep.plane_sweep_depth`; the method is in the
    module docstring.

    Args:
        image_ref: (H, W[, 3]) reference image (BGR or gray, any depth).
        camera_ref: its pinhole camera (size W x H).
        cam_ref_from_world: its pose.
        images_src, cameras_src, cams_src_from_world: the S source images, cameras and poses.
        depth_range: (near, far): the depths searched (z, pose units).
        options: PatchMatch options.
        initial: a start (depth, normal maps; NaN = unknown) at the size of one of the pyramid's levels
            (the images halved 0, 1, ... times), PatchMatch starts there; at another size it is
            resized to the coarsest level. None: the plane sweep at the coarsest level. With
            ``source_depths``: the photometric map this geometric round starts from, at the images'
            size (another size is resized to it; None: computed here first, photometric, with the
            same options).
        sweep_options: options of that plane sweep.
        source_depths: the geometric-consistency round (module docstring): the S source views'
            (photometric) depth maps, (Hs, Ws) float at each source camera's size, NaN = invalid.
            Then ``options.geom_iterations`` iterations run at the images' size with the per-source
            cost (1 - NCC_s) + λ min(ψ_s, ψ_max) (λ = ``geom_consistency_regularizer``, ψ_max =
            ``geom_consistency_max_cost``, ψ_s: :func:`forward_backward_error`), used by the best-k
            selection too; validity and confidence use the winning plane's photometric NCC alone.
    Returns:
        the :class:`~photogram.dense.planesweep.DepthMap`: depth (H, W), normals (H, W, 3) in the camera
        frame facing the camera, confidence = aggregated NCC of the winning plane (photometric: the mean
        of its k best 1 - NCC_s, also with ``source_depths``); NaN where invalid.
        ``num_depths`` is the number of planes of the starting sweep (0 with ``initial``).
    Raises:
        ValueError: no source image, image sizes that differ from the cameras, a bad depth range,
            source depth maps that do not match the source cameras.
    """
    options = options or PatchMatchOptions()
    if not images_src or not (len(images_src) == len(cameras_src) == len(cams_src_from_world)):
        raise ValueError(f"patchmatch_depth: need S >= 1 source images with as many cameras and poses, got "
                         f"{len(images_src)}, {len(cameras_src)}, {len(cams_src_from_world)}")
    near, far = (float(v) for v in depth_range)
    if not (np.isfinite(near) and np.isfinite(far) and 0 < near < far):
        raise ValueError(f"patchmatch_depth: depth range must satisfy 0 < near < far, got {tuple(depth_range)}")
    ref = gray_image(image_ref)
    h, w = ref.shape
    if (w, h) != (camera_ref.width, camera_ref.height):
        raise ValueError(f"patchmatch_depth: reference image {w}x{h}, camera {camera_ref.width}x{camera_ref.height}")
    grays = []
    for img, cam in zip(images_src, cameras_src, strict=True):
        g = gray_image(img)
        if (g.shape[1], g.shape[0]) != (cam.width, cam.height):
            raise ValueError(f"patchmatch_depth: source image {g.shape[1]}x{g.shape[0]}, camera "
                             f"{cam.width}x{cam.height}")
        grays.append(g)
    dsrc, dsizes = _source_depth_arrays(source_depths, list(cameras_src), "patchmatch_depth")
    geometric = source_depths is not None
    n_src = len(grays)
    k = int(min(max(options.best_k or math.ceil(n_src / 2), 1), n_src))
    inv_range = (1.0 / far, 1.0 / near)
    sigma_s = float(options.sigma_spatial or options.window_radius)
    radius, step = int(options.window_radius), int(options.window_step)
    sigma_c = float(options.sigma_color)
    inv_span = inv_range[1] - inv_range[0]
    no_geom = _source_depth_arrays(None, [], "")
    no_back = (np.zeros((1, 3, 3)), np.zeros((1, 3)))

    if geometric:
        num_depths = 0
        if initial is None:
            initial = patchmatch_depth(image_ref, camera_ref, cam_ref_from_world, images_src, cameras_src,
                                       cams_src_from_world, depth_range, options, None, sweep_options)
            num_depths = initial.num_depths
        depth0, normal0 = np.asarray(initial.depth, dtype=np.float32), np.asarray(initial.normal, dtype=np.float32)
        if depth0.shape != (h, w):
            depth0 = cv2.resize(depth0, (w, h), interpolation=cv2.INTER_NEAREST)
            normal0 = cv2.resize(normal0, (w, h), interpolation=cv2.INTER_NEAREST)
        # the geometric round's random starts (invalid photometric pixels) come from their own stream
        depth, normal = _fill_start(depth0, normal0, camera_ref, inv_range, np.random.default_rng([options.seed, 1]))
        srcs, sizes, M, b, Kinv = _level_arrays(camera_ref, cam_ref_from_world, grays, list(cameras_src),
                                                list(cams_src_from_world))
        Mb, bb = _backward_arrays(camera_ref, cam_ref_from_world, list(cameras_src), list(cams_src_from_world))
        geom_w, geom_max = float(options.geom_consistency_regularizer), float(options.geom_consistency_max_cost)
        cost = np.empty(depth.shape)
        _initial_costs(ref, srcs, sizes, M, b, Kinv, depth, normal, k, radius, step, sigma_s, sigma_c, cost, dsrc,
                       dsizes, Mb, bb, geom_w, geom_max)
        for it in range(options.geom_iterations):
            scale = 0.5 ** (it + 2)  # the photometric map is close: perturbations of a late iteration
            for colour in (0, 1):
                pass_id = (_GEOMETRIC_LEVEL * 1024 + it) * 2 + colour
                _patchmatch_pass(ref, srcs, sizes, M, b, Kinv, depth, normal, cost, colour, k, radius, step, sigma_s,
                                 sigma_c, inv_range[1], inv_range[0], 0.25 * inv_span * scale, 0.5 * scale,
                                 int(options.refine_steps), float(options.min_cos_view), int(options.seed), pass_id,
                                 _PROPAGATION, dsrc, dsizes, Mb, bb, geom_w, geom_max, 0)
        # validity and confidence: the winning plane's photometric cost (as COLMAP's filter)
        _initial_costs(ref, srcs, sizes, M, b, Kinv, depth, normal, k, radius, step, sigma_s, sigma_c, cost,
                       *no_geom, *no_back, 0.0, 1.0)
        return _finish(ref, depth, normal, cost, options, num_depths)

    # the pyramid, finest first
    pyramid = [(ref, camera_ref, grays, list(cameras_src))]
    while max(pyramid[-1][1].width, pyramid[-1][1].height) > options.coarse_max_size:
        r, cr, gs, cs = pyramid[-1]
        cr2 = cr.rescaled(0.5)
        cs2 = [c.rescaled(0.5) for c in cs]
        pyramid.append((cv2.resize(r, (cr2.width, cr2.height), interpolation=cv2.INTER_AREA), cr2,
                        [cv2.resize(g, (c.width, c.height), interpolation=cv2.INTER_AREA)
                         for g, c in zip(gs, cs2, strict=True)], cs2))
    num_depths = 0
    start = len(pyramid) - 1
    if initial is None:
        r, cr, gs, cs = pyramid[start]
        sweep = plane_sweep_depth(r, cr, cam_ref_from_world, gs, cs, cams_src_from_world, (near, far), sweep_options)
        num_depths = sweep.num_depths
        depth0, normal0 = sweep.depth, sweep.normal
    else:
        shapes = [(c.height, c.width) for _, c, _, _ in pyramid]
        depth0, normal0 = np.asarray(initial.depth, dtype=np.float32), np.asarray(initial.normal, dtype=np.float32)
        if depth0.shape in shapes:
            start = shapes.index(depth0.shape)
        else:
            hc, wc = shapes[start]
            depth0 = cv2.resize(depth0, (wc, hc), interpolation=cv2.INTER_NEAREST)
            normal0 = cv2.resize(normal0, (wc, hc), interpolation=cv2.INTER_NEAREST)
    rng = np.random.default_rng(options.seed)
    depth, normal = _fill_start(depth0, normal0, pyramid[start][1], inv_range, rng)

    sweeps_done = 0
    cost = np.empty(depth.shape)
    for level in range(start, -1, -1):
        r, cr, gs, cs = pyramid[level]
        if level != start:
            depth, normal = _upsample_planes(depth, normal, pyramid[level + 1][1], cr, inv_range)
        srcs, sizes, M, b, Kinv = _level_arrays(cr, cam_ref_from_world, gs, cs, cams_src_from_world)
        cost = np.empty(depth.shape)
        _initial_costs(r, srcs, sizes, M, b, Kinv, depth, normal, k, radius, step, sigma_s, sigma_c, cost,
                       *no_geom, *no_back, 0.0, 1.0)
        coarsest = level == start
        iterations = options.coarse_iterations if coarsest else options.fine_iterations
        # finer levels start from the coarser level's planes: local search is what is left to do
        propagation = _PROPAGATION if coarsest or options.fine_far_propagation else _NEAR_PROPAGATION
        first_random = 0 if coarsest else int(options.fine_first_random)
        for it in range(iterations):
            scale = 0.5 ** sweeps_done
            for colour in (0, 1):
                pass_id = (level * 1024 + it) * 2 + colour
                _patchmatch_pass(r, srcs, sizes, M, b, Kinv, depth, normal, cost, colour, k, radius, step, sigma_s,
                                 sigma_c, inv_range[1], inv_range[0], 0.25 * inv_span * scale, 0.5 * scale,
                                 int(options.refine_steps), float(options.min_cos_view), int(options.seed), pass_id,
                                 propagation, *no_geom, *no_back, 0.0, 1.0, first_random)
            sweeps_done += 1
    return _finish(ref, depth, normal, cost, options, num_depths)


def _finish(ref: np.ndarray, depth: np.ndarray, normal: np.ndarray, cost: np.ndarray, options: PatchMatchOptions,
            num_depths: int) -> DepthMap:
    """The output maps: NaN where the aggregated photometric NCC (1 - ``cost``) is below ``min_ncc`` or
    the reference window has no texture."""
    ncc = 1.0 - cost
    textured = _texture_mask(ref, options.window_radius, options.min_texture)
    valid = textured & (ncc >= options.min_ncc) & np.isfinite(depth) & (depth > 0)
    depth_out = np.where(valid, depth, np.nan).astype(np.float32)
    normal_out = np.where(valid[:, :, None], normal, np.nan).astype(np.float32)
    confidence = np.where(valid, np.clip(ncc, -1.0, 1.0), np.nan).astype(np.float32)
    return DepthMap(depth_out, normal_out, confidence, num_depths)
