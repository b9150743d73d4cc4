"""Mosaics of a plane (or of a rotating camera): homographies between images, chained to a reference,
globally adjusted, warped onto one canvas and blended; and the orthophoto of a reconstructed plane.

Pipeline of :func:`build_mosaic` (Szeliski, "Image Alignment and Stitching: A Tutorial", 2006, §3-6;
Brown & Lowe, "Automatic panoramic image stitching using invariant features", IJCV 2007):

1. :func:`image_homography` for every pair: SIFT matches, robust homography (LO-MSAC + refinement of the
   symmetric transfer error, :func:`photogram.geometry.homography.estimate_homography`); a pair is
   kept with at least ``min_inliers`` inliers and a usable H (:func:`homography_problem`).
2. :func:`chain_homographies`: a maximum spanning tree of the pair graph (weights = inlier counts)
   from the reference image; each image's ``reference_from_image`` is the product along its tree path.
3. :func:`adjust_homographies`: all pairs at once (the loops the tree ignores), Levenberg–Marquardt
   on the symmetric transfer error of every inlier match in the images' own pixels, the reference
   fixed (its H = I fixes the gauge), analytic Jacobians.
4. :func:`warp_to_canvas` and :func:`blend`: each image warped into the reference frame (shifted and
   optionally scaled to a canvas) with a feather weight (distance to its own border, warped with it);
   feathering (weighted average) or multi-band blending (Burt & Adelson, "A multiresolution spline
   with application to image mosaics", ACM TOG 2(4), 1983): Laplacian pyramids of the images combined
   with Gaussian pyramids of the seam masks.
5. :func:`overlap_residuals`: the photometric residual of every overlapping pair after warping — the
   seam check (a misregistration of a pixel on textured images is tens of grey levels).

:func:`image_pair_homography_report` is ``photogram homography``: the homography of two image files and
its figures (:mod:`photogram.geometry.homography_report`).

:func:`orthophoto` projects a reconstructed planar scene orthographically on its fitted plane
(:mod:`photogram.sfm.planar`) at a chosen ground sampling distance, sampling every registered image
through its camera (distortion included) and blending the same way.

Pixels follow the photogram convention (centre of the top-left pixel at (0.5, 0.5)); the ±0.5 shift into
OpenCV's warps goes through :mod:`photogram.camera.pixels`.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass, field

import cv2
import numpy as np

from photogram.camera.pixels import homography_to_opencv, pixel_centers, pixels_to_opencv
from photogram.features.asift import AsiftOptions, extract_asift, match_asift
from photogram.features.matching import MatchingOptions, match_descriptors
from photogram.features.sift import Features, SiftOptions, extract_sift
from photogram.geometry.homography import (
    estimate_homography,
    homography_problem,
    normalize_homography_scale,
)
from photogram.geometry.homography_report import PIXEL_CONVENTION, homography_report
from photogram.geometry.rigid import Rigid3
from photogram.io.images import read_image
from photogram.optim.dense_lm import LMOptions, levenberg_marquardt
from photogram.robust.losses import RobustLoss
from photogram.robust.ransac import RansacOptions

logger = logging.getLogger(__name__)

__all__ = [
    "MosaicOptions",
    "MosaicResult",
    "OverlapResidual",
    "PairHomography",
    "adjust_homographies",
    "blend",
    "build_mosaic",
    "chain_homographies",
    "image_homography",
    "image_pair_homography_report",
    "orthophoto",
    "overlap_residuals",
    "warp_to_canvas",
]

def _apply(H: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = x @ H[:, :2].T + H[:, 2]
    return y[:, :2] / y[:, 2:]


# --------------------------------------------------------------------------------------------------
# Pairwise homographies
# --------------------------------------------------------------------------------------------------


@dataclass
class PairHomography:
    """The homography of one image pair and its inlier matches.

    Attributes:
        H: (3, 3) x_b ~ H x_a in pixels, or None.
        points_a, points_b: (K, 2) inlier matches (pixels of image a and b).
        num_matches: putative matches.
        message: why H is None (or why the pair is unusable); empty on success.
    """

    H: np.ndarray | None
    points_a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    points_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    num_matches: int = 0
    message: str = ""

    @property
    def num_inliers(self) -> int:
        return len(self.points_a)


def image_homography(features_a: Features, features_b: Features, max_error: float = 2.0,
                     rng: np.random.Generator | None = None, matching: MatchingOptions | None = None,
                     size_a: tuple[int, int] | None = None, size_b: tuple[int, int] | None = None,
                     affine: bool = False) -> PairHomography:
    """The homography between two images from their features: mutual ratio-test matches (or, with
    ``affine``, :func:`photogram.features.asift.match_asift` of B into A's affine-simulated features),
    then :func:`estimate_homography` (LO-MSAC, transfer-error threshold ``max_error`` px, refinement).

    Args:
        features_a, features_b: SIFT features of the two images.
        max_error: inlier threshold (pixels). 2 px rather than COLMAP's 4: on the Oxford graf 1→3 pair,
            4 px also admits a cluster of matches on a second, nearby plane (the strip below the
            wall's ledge) and biases H by more than a pixel.
        rng: seeded generator (default seed 0).
        matching: descriptor matching options.
        size_a, size_b: (width, height) of the images, to check that H is usable
            (:func:`homography_problem`: not near-singular, image a not folded over the horizon).
        affine: ``features_a`` come from :func:`photogram.features.asift.extract_asift` (strong
            viewpoint changes: graf 1→4…1→6).
    Returns:
        A :class:`PairHomography`; ``H`` is None with a message when there are fewer than 4 matches,
        the points are degenerate, or H is unusable.
    """
    if affine:
        ratio = (matching or MatchingOptions()).ratio
        matches = match_asift(features_a, features_b, ratio=ratio)
    else:
        matches = match_descriptors(features_a.descriptors, features_b.descriptors, matching)
    xa, xb = features_a.xy[matches[:, 0]], features_b.xy[matches[:, 1]]
    if len(matches) < 4:
        return PairHomography(None, num_matches=len(matches),
                              message=f"{len(matches)} matches; a homography needs at least 4")
    result = estimate_homography(xa, xb, RansacOptions(max_error=max_error, min_iterations=100), rng)
    if not result.success:
        return PairHomography(None, num_matches=len(matches), message=result.message)
    problem = homography_problem(result.H, size_a, size_b)
    inl = result.inlier_mask
    return PairHomography(result.H, xa[inl], xb[inl], len(matches), problem)


def image_pair_homography_report(image_a: str, image_b: str, camera_a=None, camera_b=None, max_error: float = 2.0,
                                 max_image_size: int = 1600, max_features: int = 8192, seed: int = 0,
                                 min_inliers: int = 15, affine: bool = False) -> dict:
    """The homography between two image files as a JSON-ready dict (``photogram homography``).

    SIFT features (affine-simulated on A with ``affine``), :func:`image_homography`, then the figures of
    :func:`photogram.geometry.homography_report.homography_report`.

    Args:
        image_a, image_b: image paths.
        camera_a, camera_b: :class:`photogram.camera.Camera` of the images, or None (no decomposition).
        max_error: inlier threshold (pixels).
        max_image_size, max_features: SIFT options.
        seed: random seed.
        min_inliers: fewer inliers than this is an error (a chance fit of a few matches).
        affine: affine-simulated features on image A (:mod:`photogram.features.asift`).
    Returns:
        A dict: the image names and sizes, the pixel convention, H and H_opencv, the keypoint, match and
        inlier counts, the median transfer error, the condition number, the threshold and the features
        used, and (with cameras) the decompositions.
    Raises:
        ValueError: unreadable images, fewer than 4 matches, degenerate points, too few inliers, or an
            unusable H.
    """
    img_a, img_b = read_image(image_a), read_image(image_b)
    size_a, size_b = (img_a.shape[1], img_a.shape[0]), (img_b.shape[1], img_b.shape[0])
    options = SiftOptions(max_image_size=max_image_size, max_num_features=max_features)
    fb = extract_sift(img_b, options)
    fa = extract_asift(img_a, AsiftOptions(max_image_size=max_image_size)) if affine else extract_sift(img_a, options)
    pair = image_homography(fa, fb, max_error, np.random.default_rng(seed), size_a=size_a, size_b=size_b,
                            affine=affine)
    if pair.H is None:
        raise ValueError(f"{image_a} -> {image_b}: {pair.message} ({len(fa)} and {len(fb)} keypoints, "
                         f"{pair.num_matches} matches)")
    if pair.num_inliers < min_inliers:
        raise ValueError(f"{image_a} -> {image_b}: only {pair.num_inliers} of {pair.num_matches} matches fit one "
                         f"homography (at least {min_inliers} needed): the images may not show the same plane, or "
                         "the viewpoint change is too strong for the features")
    if pair.message:
        raise ValueError(f"{image_a} -> {image_b}: {pair.message} ({pair.num_inliers} inliers of {pair.num_matches} "
                         "matches)")
    figures = homography_report(pair.H, pair.points_a, pair.points_b, size_a, size_b, camera_a, camera_b)
    report = {
        "image_a": str(image_a), "image_b": str(image_b), "size_a": list(size_a), "size_b": list(size_b),
        "pixel_convention": PIXEL_CONVENTION, "H": figures.pop("H"), "H_opencv": figures.pop("H_opencv"),
        "num_keypoints": [len(fa), len(fb)], "num_matches": pair.num_matches, "num_inliers": pair.num_inliers,
        "inlier_ratio": pair.num_inliers / max(pair.num_matches, 1),
        "median_transfer_error_px": figures.pop("median_transfer_error_px"),
        "condition_number": figures.pop("condition_number"),
        "max_error_px": max_error, "features": "affine-simulated SIFT on A" if affine else "SIFT",
    }
    return report | figures  # the decompositions, with cameras


# --------------------------------------------------------------------------------------------------
# Chaining and global adjustment
# --------------------------------------------------------------------------------------------------


def _oriented_pair(pairs: dict[tuple[int, int], PairHomography], a: int, b: int
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(H_b_from_a, points in a, points in b) of the pair in either stored order."""
    if (a, b) in pairs:
        p = pairs[(a, b)]
        return p.H, p.points_a, p.points_b
    if (b, a) in pairs:
        p = pairs[(b, a)]
        return np.linalg.inv(p.H), p.points_b, p.points_a
    return None


def _usable(pairs: dict[tuple[int, int], PairHomography], min_inliers: int) -> dict[tuple[int, int], PairHomography]:
    return {k: p for k, p in pairs.items() if p.H is not None and not p.message and p.num_inliers >= min_inliers}


def chain_homographies(num_images: int, pairs: dict[tuple[int, int], PairHomography], reference: int,
                       min_inliers: int = 30) -> list[np.ndarray | None]:
    """``reference_from_image`` of every image by composing pairwise homographies along a maximum
    spanning tree of the pair graph (edge weight: inlier count; Prim's algorithm from the reference).

    Args:
        num_images: N.
        pairs: (a, b) → the homography x_b ~ H x_a, for some pairs a < b (or any order).
        reference: index of the reference image (its homography is the identity).
        min_inliers: pairs with fewer inliers (or a message) are not edges.
    Returns:
        N (3, 3) homographies (H[2, 2] = 1) mapping each image's pixels to the reference's; None for the
        images not connected to the reference.
    """
    if not 0 <= reference < num_images:
        raise ValueError(f"reference {reference} outside 0..{num_images - 1}")
    usable = _usable(pairs, min_inliers)
    out: list[np.ndarray | None] = [None] * num_images
    out[reference] = np.eye(3)
    while True:
        best = None
        for (a, b), p in usable.items():
            for src, dst in ((a, b), (b, a)):  # src in the tree, dst not yet
                if out[src] is not None and out[dst] is None and (best is None or p.num_inliers > best[0]):
                    best = (p.num_inliers, src, dst)
        if best is None:
            return out
        _, src, dst = best
        H_dst_from_src, _, _ = _oriented_pair(usable, src, dst)
        out[dst] = normalize_homography_scale(out[src] @ np.linalg.inv(H_dst_from_src))


def _drop22(J: np.ndarray) -> np.ndarray:
    """(..., 9) → (..., 8): drop the column of the (2, 2) entry (the scale, fixed)."""
    return J[..., :8]


def _adjustment_terms(Hs: np.ndarray, pair_index: np.ndarray, xa: np.ndarray, xb: np.ndarray,
                      column_of: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residuals (M, 4) and Jacobians (M, 4, D) of the symmetric transfer errors of all matches.

    Match m of images (i, j) = pair_index[m], points a (image i) and b (image j); G = H_j⁻¹ H_i maps
    i to j. Residuals: π(G ã) − b (image j pixels) and π(G⁻¹ b̃) − a (image i pixels). Updates are
    H ← H (I + Δ), Δ with 8 free entries (Δ₂₂ = 0); for the forward point y = G ã:
    dy/dΔ_i[p, q] = G[:, p] ã_q and dy/dΔ_j[p, q] = −e_p y_q (and symmetrically for z = G⁻¹ b̃).
    ``column_of[i]`` is the first Jacobian column of image i (−1 for the fixed reference).
    """
    i, j = pair_index[:, 0], pair_index[:, 1]
    Hinv = np.linalg.inv(Hs)
    G = Hinv[j] @ Hs[i]  # (M, 3, 3)
    Ginv = Hinv[i] @ Hs[j]
    at = np.concatenate([xa, np.ones((len(xa), 1))], axis=1)
    bt = np.concatenate([xb, np.ones((len(xb), 1))], axis=1)
    y = np.einsum("mij,mj->mi", G, at)
    z = np.einsum("mij,mj->mi", Ginv, bt)

    def projection(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        w = v[:, 2]
        p = v[:, :2] / w[:, None]
        P = np.zeros((len(v), 2, 3))
        P[:, 0, 0] = P[:, 1, 1] = 1.0 / w
        P[:, :, 2] = -p / w[:, None]
        return p, P

    py, Py = projection(y)
    pz, Pz = projection(z)
    residuals = np.concatenate([py - xb, pz - xa], axis=1)
    M = len(xa)
    D = int(column_of.max()) + 8 if np.any(column_of >= 0) else 0
    J = np.zeros((M, 4, D))
    # forward block (rows 0, 1) and backward block (rows 2, 3)
    Jf_i = _drop22(np.einsum("mkp,mq->mkpq", Py @ G, at).reshape(M, 2, 9))
    Jf_j = _drop22(-np.einsum("mkp,mq->mkpq", Py, y).reshape(M, 2, 9))
    Jb_j = _drop22(np.einsum("mkp,mq->mkpq", Pz @ Ginv, bt).reshape(M, 2, 9))
    Jb_i = _drop22(-np.einsum("mkp,mq->mkpq", Pz, z).reshape(M, 2, 9))
    rows = np.arange(M)
    for image, forward, backward in ((i, Jf_i, Jb_i), (j, Jf_j, Jb_j)):
        col = column_of[image]
        free = col >= 0
        for k in range(8):
            J[rows[free], 0:2, col[free] + k] = forward[free, :, k]
            J[rows[free], 2:4, col[free] + k] = backward[free, :, k]
    return residuals, J


def adjust_homographies(homographies: list[np.ndarray | None], pairs: dict[tuple[int, int], PairHomography],
                        reference: int, min_inliers: int = 30, max_matches_per_pair: int = 400,
                        loss: RobustLoss | None = None, options: LMOptions | None = None,
                        rng: np.random.Generator | None = None) -> list[np.ndarray | None]:
    """Globally adjust ``reference_from_image`` homographies over all pairwise matches (bundle adjustment
    of a mosaic; Szeliski 2006 §5.1, Brown & Lowe 2007 §4).

    Minimises ½ Σ ρ(‖π(H_j⁻¹ H_i a) − b‖² + ‖π(H_i⁻¹ H_j b) − a‖²) over every inlier match (a in image
    i, b in image j) of every usable pair — the residuals in the images' own pixels, so no image is
    weighted by how much the reference frame stretches it — with the reference's H fixed to the
    identity (the gauge). Levenberg–Marquardt (:func:`photogram.optim.dense_lm.levenberg_marquardt`)
    with the analytic Jacobians of :func:`_adjustment_terms`; each H is updated as H (I + Δ), 8 dof.

    Args:
        homographies: N initial ``reference_from_image`` (e.g. :func:`chain_homographies`); None for
            images left out (their pairs are ignored).
        pairs: pairwise homographies and inlier matches.
        reference: the fixed image.
        min_inliers: pairs with fewer inliers are ignored.
        max_matches_per_pair: an even random subset of each pair's inliers (seeded), to bound the
            dense problem (4 residuals × D = 8 (N − 1) columns per match).
        loss: robust loss on each match's squared symmetric error (default Huber, 2 px).
        options: LM stopping rules (default 30 iterations).
        rng: generator of the subsets (default seed 0).
    Returns:
        The adjusted homographies (H[2, 2] = 1), None where the input was None.
    """
    n = len(homographies)
    if homographies[reference] is None:
        raise ValueError("the reference image has no homography")
    rng = rng if rng is not None else np.random.default_rng(0)
    column_of = np.full(n, -1, dtype=np.int64)
    free = [k for k in range(n) if k != reference and homographies[k] is not None]
    for c, k in enumerate(free):
        column_of[k] = 8 * c
    if not free:
        return list(homographies)
    index, xa_all, xb_all = [], [], []
    for (a, b), p in sorted(_usable(pairs, min_inliers).items()):
        if homographies[a] is None or homographies[b] is None:
            continue
        take = np.arange(p.num_inliers)
        if len(take) > max_matches_per_pair:
            take = np.sort(rng.choice(len(take), max_matches_per_pair, replace=False))
        index.append(np.tile([a, b], (len(take), 1)))
        xa_all.append(p.points_a[take])
        xb_all.append(p.points_b[take])
    if not index:
        return list(homographies)
    pair_index = np.concatenate(index)
    xa, xb = np.concatenate(xa_all), np.concatenate(xb_all)
    H0 = np.stack([np.eye(3) if h is None else normalize_homography_scale(h) for h in homographies])

    def evaluate(Hs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return _adjustment_terms(Hs, pair_index, xa, xb, column_of)

    def retract(Hs: np.ndarray, delta: np.ndarray) -> np.ndarray:
        out = Hs.copy()
        for k in free:
            D = np.append(delta[column_of[k]:column_of[k] + 8], 0.0).reshape(3, 3)
            out[k] = normalize_homography_scale(Hs[k] @ (np.eye(3) + D))
        return out

    result = levenberg_marquardt(evaluate, H0, retract, loss or RobustLoss("huber", 2.0),
                                 options or LMOptions(max_iterations=30))
    logger.info("mosaic adjustment: %d matches over %d images, cost %.4g -> %.4g in %d iterations", len(xa),
                len(free) + 1, result.initial_cost, result.final_cost, result.num_iterations)
    return [None if homographies[k] is None else result.x[k] for k in range(n)]


# --------------------------------------------------------------------------------------------------
# Warping and blending
# --------------------------------------------------------------------------------------------------


def _border_weight(height: int, width: int) -> np.ndarray:
    """(H, W) float32 feather weight of an image: distance (pixels) of each pixel to the image border."""
    y, x = pixel_centers(height), pixel_centers(width)
    y, x = np.minimum(y, height - y), np.minimum(x, width - x)
    return np.minimum(y[:, None], x[None, :]).astype(np.float32)


def _as_float_image(image: np.ndarray, channels: int) -> np.ndarray:
    img = np.asarray(image, dtype=np.float32)
    if img.ndim == 2:
        img = img[:, :, None]
    if img.shape[2] == 4:
        img = img[:, :, :3]
    if img.shape[2] == 1 and channels == 3:
        img = np.repeat(img, 3, axis=2)
    elif img.shape[2] == 3 and channels == 1:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)[:, :, None]
    return img


def warp_to_canvas(images: list[np.ndarray], homographies: list[np.ndarray | None],
                   max_canvas_pixels: int = 40_000_000, scale: float = 1.0
                   ) -> tuple[list[np.ndarray | None], list[np.ndarray | None], np.ndarray]:
    """Warp images into one canvas that holds them all.

    Args:
        images: N (H, W) or (H, W, C) images (uint8 or float); colour if any image is colour.
        homographies: N ``reference_from_image`` (None: left out).
        max_canvas_pixels: the canvas is scaled down to at most this many pixels.
        scale: canvas pixels per reference pixel (before the size cap).
    Returns:
        (warped, weights, canvas_from_reference): warped (Hc, Wc, C) float32 images, their (Hc, Wc)
        float32 feather weights (0 outside the image), and the (3, 3) similarity from the reference
        image's pixels to the canvas's.
    Raises:
        ValueError: no image, or a homography that sends part of its image to infinity.
    """
    keep = [k for k, h in enumerate(homographies) if h is not None]
    if not keep:
        raise ValueError("no image to warp (no homography)")
    channels = 3 if any(np.asarray(images[k]).ndim == 3 and np.asarray(images[k]).shape[2] >= 3 for k in keep) else 1
    corners = []
    for k in keep:
        h, w = images[k].shape[:2]
        problem = homography_problem(homographies[k], (w, h))
        if problem:
            raise ValueError(f"image {k}: {problem}")
        corners.append(_apply(homographies[k], np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])))
    corners = np.concatenate(corners)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    extent = (hi - lo) * scale
    if extent.prod() > max_canvas_pixels:
        scale *= float(np.sqrt(max_canvas_pixels / extent.prod()))
        logger.info("mosaic canvas scaled by %.3f to stay within %d pixels", scale, max_canvas_pixels)
    canvas_from_reference = np.array([[scale, 0.0, -scale * lo[0]], [0.0, scale, -scale * lo[1]], [0.0, 0.0, 1.0]])
    width, height = (int(np.ceil(v)) for v in (hi - lo) * scale)
    warped: list[np.ndarray | None] = [None] * len(images)
    weights: list[np.ndarray | None] = [None] * len(images)
    for k in keep:
        img = _as_float_image(images[k], channels)
        M = homography_to_opencv(canvas_from_reference @ homographies[k])  # what cv2.warpPerspective takes
        out = cv2.warpPerspective(img, M, (width, height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        warped[k] = out.reshape(height, width, channels)
        weights[k] = cv2.warpPerspective(_border_weight(*img.shape[:2]), M, (width, height), flags=cv2.INTER_LINEAR,
                                         borderMode=cv2.BORDER_CONSTANT)
    return warped, weights, canvas_from_reference


def _fill_outside(image: np.ndarray, mask: np.ndarray, levels: int) -> np.ndarray:
    """Fill the pixels outside ``mask`` smoothly from inside (push-pull: normalised pyramid reduce, then
    expand into the holes), so that Laplacian pyramids do not ring at an image's border."""
    m = mask.astype(np.float32)
    stack = [(image * m[:, :, None], m)]
    for _ in range(levels):
        img, w = stack[-1]
        if min(w.shape) < 2:
            break
        stack.append((_pyr_down(img), cv2.pyrDown(w)))
    # pull: from the coarsest level up, fill where the weight is small
    filled = stack[-1][0] / np.maximum(stack[-1][1], 1e-6)[:, :, None]
    for img, w in reversed(stack[:-1]):
        up = _pyr_up(filled, img.shape[:2])
        own = img / np.maximum(w, 1e-6)[:, :, None]
        alpha = np.clip(w, 0.0, 1.0)[:, :, None]
        filled = alpha * own + (1.0 - alpha) * up
    return np.where(mask[:, :, None], image, filled)


def _pyr_down(img: np.ndarray) -> np.ndarray:
    out = cv2.pyrDown(img)
    return out.reshape(out.shape[0], out.shape[1], img.shape[2])


def _pyr_up(img: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    out = cv2.pyrUp(img, dstsize=(shape[1], shape[0]))
    return out.reshape(shape[0], shape[1], img.shape[2])


def blend(warped: list[np.ndarray | None], weights: list[np.ndarray | None], method: str = "multiband",
          bands: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Blend warped images with their feather weights.

    * ``"feather"``: Σ wᵢ Iᵢ / Σ wᵢ (weights: distance to each image's border).
    * ``"multiband"``: each pixel is assigned to the image of largest weight (the seam masks Mᵢ); level l
      of the result's Laplacian pyramid is Σ G_l(Mᵢ) L_l(Iᵢ) / Σ G_l(Mᵢ) (Burt & Adelson 1983): low
      frequencies blend over wide transitions, fine detail over narrow ones, so neither exposure steps
      nor ghosting show. Outside its own footprint an image is filled smoothly before its pyramid is built.
    * ``"none"``: the image of largest weight at each pixel (hard seams).

    Args:
        warped: (H, W, C) float32 images (None entries are skipped).
        weights: (H, W) float32 weights, 0 outside each image.
        method: "multiband", "feather" or "none".
        bands: pyramid levels of the multi-band blend.
    Returns:
        (mosaic (H, W, C) float32, coverage (H, W) bool).
    """
    if method not in ("multiband", "feather", "none"):
        raise ValueError(f"blend method must be 'multiband', 'feather' or 'none', got {method!r}")
    items = [(img, w) for img, w in zip(warped, weights, strict=True) if img is not None]
    if not items:
        raise ValueError("nothing to blend")
    W = np.stack([w for _, w in items])
    coverage = W.max(axis=0) > 0
    if method == "feather":
        total = np.maximum(W.sum(axis=0), 1e-12)[:, :, None]
        out = sum(img * w[:, :, None] for img, w in items) / total
        return np.where(coverage[:, :, None], out, 0.0).astype(np.float32), coverage
    owner = np.argmax(W, axis=0)
    if method == "none" or len(items) == 1:
        out = np.zeros_like(items[0][0])
        for k, (img, _) in enumerate(items):
            sel = (owner == k) & coverage
            out[sel] = img[sel]
        return out, coverage
    levels = int(max(1, min(bands, np.floor(np.log2(max(2, min(coverage.shape)))) - 2)))
    result_pyramid = None
    total_pyramid = None
    for k, (img, w) in enumerate(items):
        seam = ((owner == k) & coverage).astype(np.float32)
        filled = _fill_outside(img, w > 0, levels)
        gauss = [filled]
        masks = [seam]
        for _ in range(levels):
            gauss.append(_pyr_down(gauss[-1]))
            masks.append(cv2.pyrDown(masks[-1]))
        lap = [gauss[l] - _pyr_up(gauss[l + 1], gauss[l].shape[:2]) for l in range(levels)] + [gauss[-1]]
        contrib = [lp * m[:, :, None] for lp, m in zip(lap, masks, strict=True)]
        if result_pyramid is None:
            result_pyramid, total_pyramid = contrib, masks
        else:
            result_pyramid = [a + b for a, b in zip(result_pyramid, contrib, strict=True)]
            total_pyramid = [a + b for a, b in zip(total_pyramid, masks, strict=True)]
    levels_out = [r / np.maximum(t, 1e-6)[:, :, None] for r, t in zip(result_pyramid, total_pyramid, strict=True)]
    out = levels_out[-1]
    for l in range(levels - 1, -1, -1):
        out = _pyr_up(out, levels_out[l].shape[:2]) + levels_out[l]
    return np.where(coverage[:, :, None], out, 0.0).astype(np.float32), coverage


@dataclass
class OverlapResidual:
    """Photometric agreement of two warped images where both are defined.

    Attributes:
        pair: (i, j) image indices.
        num_pixels: overlap pixels compared (away from both borders).
        median_abs: median |I_i − I_j| over the overlap and channels (grey levels, 0-255 images).
        mean_abs: mean |I_i − I_j|.
    """

    pair: tuple[int, int]
    num_pixels: int
    median_abs: float
    mean_abs: float


def overlap_residuals(warped: list[np.ndarray | None], weights: list[np.ndarray | None],
                      min_border: float = 3.0, min_pixels: int = 500) -> list[OverlapResidual]:
    """The seam check: the photometric residual of every overlapping pair of warped images.

    Where two warped images overlap, a correct registration leaves only noise and photometric
    differences; a misregistration of one pixel on textured images adds tens of grey levels. Pixels
    closer than ``min_border`` to either image's border (interpolated with the black outside) are
    left out.

    Args:
        warped, weights: from :func:`warp_to_canvas`.
        min_border: weight (distance to the border, source pixels) a pixel needs in both images.
        min_pixels: pairs with a smaller overlap are not reported.
    Returns:
        One :class:`OverlapResidual` per overlapping pair.
    """
    out = []
    for i, j in itertools.combinations(range(len(warped)), 2):
        if warped[i] is None or warped[j] is None:
            continue
        both = (weights[i] >= min_border) & (weights[j] >= min_border)
        count = int(np.count_nonzero(both))
        if count < min_pixels:
            continue
        diff = np.abs(warped[i][both] - warped[j][both])
        out.append(OverlapResidual((i, j), count, float(np.median(diff)), float(np.mean(diff))))
    return out


# --------------------------------------------------------------------------------------------------
# The mosaic end to end
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MosaicOptions:
    """Options of :func:`build_mosaic`.

    Attributes:
        sift: feature options (detection at ``max_image_size``; keypoints at full resolution).
        max_error: homography inlier threshold, pixels.
        min_inliers: a pair needs this many inliers to link two images.
        reference: index of the reference image (its pixels are the mosaic's frame); None: the image
            with the most inliers to the others.
        global_adjustment: adjust all homographies together after chaining them.
        blend: "multiband", "feather" or "none".
        bands: multi-band levels.
        max_canvas_pixels: the canvas is scaled down beyond this.
        scale: canvas pixels per reference pixel.
        affine: match each pair with affine-simulated features of its first image
            (:mod:`photogram.features.asift`; strong viewpoint changes, several times slower).
    """

    sift: SiftOptions = field(default_factory=lambda: SiftOptions(max_image_size=1600, max_num_features=8192))
    max_error: float = 2.0
    min_inliers: int = 30
    reference: int | None = None
    global_adjustment: bool = True
    blend: str = "multiband"
    bands: int = 5
    max_canvas_pixels: int = 40_000_000
    scale: float = 1.0
    affine: bool = False

    def __post_init__(self) -> None:
        def number(name: str, value, integer: bool = False) -> float:
            ok = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float, np.number))
            if isinstance(value, bool) or not ok or not np.isfinite(value):
                kind = "an integer" if integer else "a finite number"
                raise ValueError(f"MosaicOptions: {name} must be {kind}, got {value!r}")
            return value

        problems = []
        if not number("max_error", self.max_error) > 0:
            problems.append(f"max_error must be > 0, got {self.max_error}")
        if not number("min_inliers", self.min_inliers, integer=True) >= 1:
            problems.append(f"min_inliers must be >= 1, got {self.min_inliers}")
        if self.reference is not None and not number("reference", self.reference, integer=True) >= 0:
            problems.append(f"reference must be >= 0 or None, got {self.reference}")
        if self.blend not in ("multiband", "feather", "none"):
            problems.append(f"blend must be 'multiband', 'feather' or 'none', got {self.blend!r}")
        if not number("bands", self.bands, integer=True) >= 1:
            problems.append(f"bands must be >= 1, got {self.bands}")
        if not number("max_canvas_pixels", self.max_canvas_pixels, integer=True) >= 1:
            problems.append(f"max_canvas_pixels must be >= 1, got {self.max_canvas_pixels}")
        if not number("scale", self.scale) > 0:
            problems.append(f"scale must be > 0, got {self.scale}")
        if problems:
            raise ValueError(f"MosaicOptions: {'; '.join(problems)}")


@dataclass
class MosaicResult:
    """Output of :func:`build_mosaic`.

    Attributes:
        image: (H, W, C) uint8 mosaic.
        coverage: (H, W) bool, pixels covered by some image.
        homographies: N ``reference_from_image`` after adjustment (None: not in the mosaic).
        chained: the same before the global adjustment.
        canvas_from_reference: (3, 3) similarity from reference pixels to mosaic pixels.
        reference: the reference image index.
        pairs: every pair's :class:`PairHomography`.
        overlaps: the seam check, :func:`overlap_residuals` of the warped images.
        messages: why images were left out.
    """

    image: np.ndarray
    coverage: np.ndarray
    homographies: list[np.ndarray | None]
    chained: list[np.ndarray | None]
    canvas_from_reference: np.ndarray
    reference: int
    pairs: dict[tuple[int, int], PairHomography]
    overlaps: list[OverlapResidual]
    messages: dict[int, str] = field(default_factory=dict)


def build_mosaic(images: list[np.ndarray], options: MosaicOptions | None = None,
                 rng: np.random.Generator | None = None) -> MosaicResult:
    """A mosaic of images related by homographies (a planar scene, or a camera rotating about its centre).

    Args:
        images: N ≥ 2 images (H, W) or (H, W, 3) (BGR), uint8 or any depth.
        options: see :class:`MosaicOptions`.
        rng: seeded generator (default seed 0).
    Returns:
        A :class:`MosaicResult`.
    Raises:
        ValueError: fewer than 2 images, or no pair linked by a usable homography.
    """
    options = options or MosaicOptions()
    rng = rng if rng is not None else np.random.default_rng(0)
    n = len(images)
    if n < 2:
        raise ValueError(f"a mosaic needs at least 2 images, got {n}")
    features = [extract_sift(img, options.sift) for img in images]
    simulated = ([extract_asift(img, AsiftOptions(max_image_size=options.sift.max_image_size)) for img in images[:-1]]
                 if options.affine else features)
    sizes = [(img.shape[1], img.shape[0]) for img in images]
    pairs = {}
    for a, b in itertools.combinations(range(n), 2):
        pairs[(a, b)] = image_homography(simulated[a], features[b], options.max_error, rng, size_a=sizes[a],
                                         size_b=sizes[b], affine=options.affine)
        p = pairs[(a, b)]
        logger.info("mosaic pair %d-%d: %d matches, %d inliers%s", a, b, p.num_matches, p.num_inliers,
                    f" ({p.message})" if p.message else "")
    usable = _usable(pairs, options.min_inliers)
    if not usable:
        reasons = "; ".join(f"{a}-{b}: {p.message or f'{p.num_inliers} inliers'}" for (a, b), p in pairs.items())
        raise ValueError(f"no pair of images is linked by a usable homography ({reasons})")
    reference = options.reference
    if reference is None:
        strength = np.zeros(n)
        for (a, b), p in usable.items():
            strength[a] += p.num_inliers
            strength[b] += p.num_inliers
        reference = int(np.argmax(strength))
    chained = chain_homographies(n, pairs, reference, options.min_inliers)
    messages = {k: "no homography links it to the other images" for k in range(n) if chained[k] is None}
    adjusted = (adjust_homographies(chained, pairs, reference, options.min_inliers, rng=rng)
                if options.global_adjustment else list(chained))
    warped, weights, canvas_from_reference = warp_to_canvas(images, adjusted, options.max_canvas_pixels,
                                                            options.scale)
    mosaic, coverage = blend(warped, weights, options.blend, options.bands)
    overlaps = overlap_residuals(warped, weights)
    image = np.clip(np.round(mosaic), 0, 255).astype(np.uint8)
    if image.shape[2] == 1:
        image = image[:, :, 0]
    return MosaicResult(image, coverage, adjusted, chained, canvas_from_reference, reference, pairs, overlaps,
                        messages)


# --------------------------------------------------------------------------------------------------
# Orthophoto of a reconstructed plane
# --------------------------------------------------------------------------------------------------


def orthophoto(reconstruction, images: dict[int, np.ndarray], plane_from_world: Rigid3, gsd: float | None = None,
               bounds: tuple[float, float, float, float] | None = None, method: str = "multiband",
               max_pixels: int = 40_000_000) -> tuple[np.ndarray, dict]:
    """Orthographic projection of a reconstructed planar scene on its plane z = 0 (plane frame).

    Output pixel (c, r) (photogram convention, centres at half-integers) is the plane point
    X = x_min + c · gsd, Y = y_max − r · gsd, Z = 0 (north-up: the plane's +y axis points up in the
    image). Each registered image is sampled at the projection of these points through its pose and
    camera (distortion included; points behind a camera or outside its image are not sampled), with a
    feather weight (distance to its image border), and the samples are blended (:func:`blend`).

    Args:
        reconstruction: a :class:`photogram.scene.reconstruction.Reconstruction` (world frame).
        images: image id → the image (H, W) or (H, W, 3) at the camera's resolution.
        plane_from_world: e.g. :func:`photogram.sfm.planar.plane_from_world` of the fitted plane.
        gsd: ground sampling distance (world units per output pixel); default the median over the
            images of depth / focal length at the image centre (the images' native resolution).
        bounds: (x_min, x_max, y_min, y_max) on the plane; default the extent of the 3D points within
            1 % of the spread from the plane.
        method: blend method.
        max_pixels: the GSD is coarsened so the output has at most this many pixels.
    Returns:
        (orthophoto (H, W, C) uint8, info) with info: gsd, bounds, size, images used.
    """
    world_from_plane = plane_from_world.inverse()
    ids = [i for i in reconstruction.registered_image_ids() if i in images]
    if not ids:
        raise ValueError("orthophoto: no registered image with pixels")
    if bounds is None:
        xyz = np.array([p.xyz for p in reconstruction.points3d.values()]).reshape(-1, 3)
        if len(xyz) < 3:
            raise ValueError("orthophoto: the model has fewer than 3 points; give bounds")
        local = plane_from_world.apply(xyz)
        spread = np.ptp(local[:, :2], axis=0).max()
        near = local[np.abs(local[:, 2]) <= 0.01 * spread] if spread > 0 else local
        near = near if len(near) >= 3 else local
        lo, hi = np.percentile(near[:, :2], 0.5, axis=0), np.percentile(near[:, :2], 99.5, axis=0)
        bounds = (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))
    x_min, x_max, y_min, y_max = bounds
    if not (x_max > x_min and y_max > y_min):
        raise ValueError(f"orthophoto: empty bounds {bounds}")
    if gsd is None:
        values = []
        for i in ids:
            image = reconstruction.images[i]
            camera = reconstruction.cameras[image.camera_id]
            pose = image.cam_from_world * world_from_plane  # cam_from_plane
            # depth along the optical axis to the plane z = 0
            ray_plane = pose.rotation.T @ np.array([0.0, 0.0, 1.0])
            center = pose.projection_center()
            if abs(ray_plane[2]) > 1e-9:
                values.append(abs(center[2] / ray_plane[2]) / camera.focal_length)
        if not values:
            raise ValueError("orthophoto: no camera looks at the plane; give gsd")
        gsd = float(np.median(values))
    if not gsd > 0:
        raise ValueError(f"orthophoto: gsd must be positive, got {gsd}")
    width, height = int(np.ceil((x_max - x_min) / gsd)), int(np.ceil((y_max - y_min) / gsd))
    if width * height > max_pixels:
        gsd *= float(np.sqrt(width * height / max_pixels))
        width, height = int(np.ceil((x_max - x_min) / gsd)), int(np.ceil((y_max - y_min) / gsd))
    cols, rows = np.meshgrid(pixel_centers(width), pixel_centers(height))
    plane_points = np.stack([x_min + cols.ravel() * gsd, y_max - rows.ravel() * gsd, np.zeros(cols.size)], axis=1)
    world_points = world_from_plane.apply(plane_points)
    channels = 3 if any(np.asarray(images[i]).ndim == 3 for i in ids) else 1
    warped, weights = [], []
    for i in ids:
        image = reconstruction.images[i]
        camera = reconstruction.cameras[image.camera_id]
        pc = image.cam_from_world.apply(world_points)
        front = pc[:, 2] > 1e-9
        px = np.full((len(pc), 2), -1e6)
        px[front] = camera.img_from_cam(pc[front])
        src = _as_float_image(images[i], channels)
        map_xy = pixels_to_opencv(px).astype(np.float32).reshape(height, width, 2)  # what cv2.remap takes
        sample = cv2.remap(src, map_xy[:, :, 0], map_xy[:, :, 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        weight = cv2.remap(_border_weight(*src.shape[:2]), map_xy[:, :, 0], map_xy[:, :, 1], cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_CONSTANT)
        warped.append(sample.reshape(height, width, channels))
        weights.append(weight)
    out, coverage = blend(warped, weights, method)
    result = np.clip(np.round(out), 0, 255).astype(np.uint8)
    if result.shape[2] == 1:
        result = result[:, :, 0]
    info = {"gsd": gsd, "bounds": [x_min, x_max, y_min, y_max], "size": [width, height], "images": ids,
            "coverage": float(coverage.mean())}
    return result, info
