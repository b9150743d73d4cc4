"""Affine-simulated SIFT (ASIFT-style) for strong viewpoint changes of planar scenes, and its matcher.

SIFT is invariant to similarities only; beyond ~40-50° of viewpoint change (a tilt of the plane's
image by t = 1/cos θ ≳ 1.5) its descriptors of the same point no longer match. ASIFT (Morel & Yu,
"ASIFT: A new framework for fully affine invariant image comparison", SIAM J. Imaging Sciences 2(2),
2009) simulates the missing tilts: the image is rotated by φ and compressed by 1/t along x (after an
anti-aliasing blur σ = 0.8 √(t² − 1), their §4.1), SIFT runs on every simulated view, and keypoints
are mapped back to the original image. Tilts t ∈ {1, √2, 2, 2√2, ...} and rotations φ ∈ [0°, 180°) in
steps of 72°/t cover tilts up to the largest t with the spacing they recommend.

Here only one image of a pair needs the simulation (:func:`extract_asift`); the other keeps plain SIFT.
The same physical point is found in several simulated views with similar descriptors, which would
defeat Lowe's ratio test, so :func:`match_asift` compares the nearest neighbour with the nearest one
that lies elsewhere in the original image (more than ``min_separation`` pixels away).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from photogram.camera.pixels import pixels_from_opencv
from photogram.features.sift import Features, normalise_descriptors, to_gray_uint8
from photogram.io.images import downscale_for_features

__all__ = ["AsiftOptions", "extract_asift", "match_asift", "simulated_views"]


@dataclass(frozen=True)
class AsiftOptions:
    """Options of :func:`extract_asift`.

    Attributes:
        tilts: simulated tilts t ≥ 1 (1 is the image itself).
        rotation_step_deg: rotations φ in [0, 180) in steps of ``rotation_step_deg / t`` (Morel & Yu: 72°).
        max_features_per_view: SIFT keypoints kept per simulated view (strongest first).
        contrast_threshold, edge_threshold: OpenCV SIFT thresholds.
        max_image_size: longest side of the image before simulation (0: full size).
        root_sift: RootSIFT descriptors (as :func:`photogram.features.sift.extract_sift`).
    """

    tilts: tuple[float, ...] = (1.0, 2 ** 0.5, 2.0, 2 * 2 ** 0.5)
    rotation_step_deg: float = 72.0
    max_features_per_view: int = 2000
    contrast_threshold: float = 0.02
    edge_threshold: float = 10.0
    max_image_size: int = 1600
    root_sift: bool = True

    def __post_init__(self) -> None:
        if not self.tilts or min(self.tilts) < 1.0:
            raise ValueError(f"tilts must be >= 1, got {self.tilts}")
        if not self.rotation_step_deg > 0:
            raise ValueError(f"rotation_step_deg must be positive, got {self.rotation_step_deg}")


def simulated_views(options: AsiftOptions) -> list[tuple[float, float]]:
    """The (tilt, rotation in degrees) of every simulated view."""
    views = []
    for t in options.tilts:
        if t == 1.0:
            views.append((1.0, 0.0))
            continue
        views.extend((float(t), float(phi)) for phi in np.arange(0.0, 180.0, options.rotation_step_deg / t))
    return views


def _simulate(gray: np.ndarray, tilt: float, phi_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(view, valid mask, A): the view = A applied to the image (3x3 affine, OpenCV pixel coordinates)."""
    h, w = gray.shape
    R = cv2.getRotationMatrix2D((0.0, 0.0), phi_deg, 1.0)
    corners = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]) @ R[:, :2].T
    R[:, 2] = -corners.min(axis=0)
    size = np.ceil(corners.max(axis=0) - corners.min(axis=0)).astype(int)
    view = cv2.warpAffine(gray, R, (int(size[0]), int(size[1])), flags=cv2.INTER_LINEAR, borderValue=0)
    mask = cv2.warpAffine(np.full_like(gray, 255), R, (int(size[0]), int(size[1])), flags=cv2.INTER_NEAREST)
    A = np.vstack([R, [0.0, 0.0, 1.0]])
    if tilt > 1.0:
        view = cv2.GaussianBlur(view, (0, 0), sigmaX=0.8 * np.sqrt(tilt * tilt - 1.0), sigmaY=0.01)
        new_w = max(1, int(size[0] / tilt))
        view = cv2.resize(view, (new_w, int(size[1])), interpolation=cv2.INTER_LINEAR)
        mask = cv2.resize(mask, (new_w, int(size[1])), interpolation=cv2.INTER_NEAREST)
        A = np.diag([new_w / size[0], 1.0, 1.0]) @ A
    mask = cv2.erode(mask, np.ones((5, 5), np.uint8))  # no keypoints on the simulated border
    return view, mask, A


def extract_asift(image: np.ndarray, options: AsiftOptions | None = None) -> Features:
    """SIFT on affine-simulated views of an image, keypoints mapped back to the image.

    Args:
        image: (H, W) or (H, W, C) image, any depth.
        options: tilts, rotations and SIFT settings.
    Returns:
        :class:`Features` over all views: keypoints (N, 4) x, y (full-resolution pixels, photogram
        convention), scale (the view's SIFT size divided by √(tilt), an isotropic equivalent) and
        orientation in the view (radians); RootSIFT (or SIFT) descriptors.
    """
    options = options or AsiftOptions()
    gray = to_gray_uint8(image)
    if options.max_image_size:
        gray, small_from_full = downscale_for_features(gray, options.max_image_size)
    else:
        small_from_full = np.ones(2)
    sift = cv2.SIFT_create(nfeatures=options.max_features_per_view, contrastThreshold=options.contrast_threshold,
                           edgeThreshold=options.edge_threshold)
    keypoints, descriptors = [], []
    for tilt, phi in simulated_views(options):
        view, mask, A = _simulate(gray, tilt, phi)
        kps, desc = sift.detectAndCompute(view, mask)
        if desc is None or not kps:
            continue
        pts = np.array([kp.pt for kp in kps], dtype=np.float64)
        back = np.c_[pts, np.ones(len(pts))] @ np.linalg.inv(A).T  # OpenCV pixels of the (small) image
        xy = pixels_from_opencv(back[:, :2]) / small_from_full
        size = np.array([kp.size for kp in kps]) / np.sqrt(tilt) / float(np.mean(small_from_full))
        angle = np.radians(np.array([kp.angle for kp in kps]))
        keypoints.append(np.column_stack([xy, size, angle]))
        descriptors.append(normalise_descriptors(desc, options.root_sift))
    if not keypoints:
        return Features(np.zeros((0, 4)), np.zeros((0, 128), dtype=np.float32))
    return Features(np.vstack(keypoints), np.vstack(descriptors))


def match_asift(features_a: Features, features_b: Features, ratio: float = 0.8, min_separation: float = 3.0,
                neighbours: int = 8, chunk: int = 1024) -> np.ndarray:
    """Match plain features of image B into the affine-simulated features of image A.

    For each descriptor of B, the ``neighbours`` nearest descriptors of A (exact L2, BLAS products in
    chunks); the match to the nearest is kept when its distance is below ``ratio`` times the distance of
    the nearest neighbour lying more than ``min_separation`` pixels away from it in image A (the other
    simulated views of the same point are not competitors). Each keypoint of A keeps only its best match.

    Args:
        features_a: :func:`extract_asift` features of image A (N_A keypoints).
        features_b: features of image B (e.g. :func:`photogram.features.sift.extract_sift`).
        ratio: Lowe's ratio.
        min_separation: pixels in image A between the nearest neighbour and its competitor.
        neighbours: candidates per query.
        chunk: queries per matrix product.
    Returns:
        (M, 2) int indices (into A, into B), sorted by the index into A.
    """
    da = np.ascontiguousarray(features_a.descriptors, dtype=np.float32)
    db = np.ascontiguousarray(features_b.descriptors, dtype=np.float32)
    if len(da) < 2 or len(db) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    k = min(neighbours, len(da) - 1)
    xa = features_a.xy
    sq_a = np.einsum("ij,ij->i", da, da)
    rows, cols, dists = [], [], []
    for start in range(0, len(db), chunk):
        q = db[start:start + chunk]
        d2 = sq_a[None, :] - 2.0 * (q @ da.T) + np.einsum("ij,ij->i", q, q)[:, None]
        idx = np.argpartition(d2, k, axis=1)[:, :k + 1]
        dd = np.take_along_axis(d2, idx, axis=1)
        order = np.argsort(dd, axis=1)
        idx = np.take_along_axis(idx, order, axis=1)
        dd = np.sqrt(np.maximum(np.take_along_axis(dd, order, axis=1), 0.0))
        far = np.linalg.norm(xa[idx] - xa[idx[:, :1]], axis=2) > min_separation
        far[:, 0] = False
        competitor = np.where(far.any(axis=1), far.argmax(axis=1), k)
        second = dd[np.arange(len(q)), competitor]
        keep = dd[:, 0] < ratio * second
        rows.append(idx[keep, 0])
        cols.append(start + np.flatnonzero(keep))
        dists.append(dd[keep, 0])
    ia, ib, dist = np.concatenate(rows), np.concatenate(cols), np.concatenate(dists)
    # one match per keypoint of A: the closest
    order = np.lexsort((dist, ia))
    ia, ib = ia[order], ib[order]
    first = np.r_[True, ia[1:] != ia[:-1]]
    return np.column_stack([ia[first], ib[first]]).astype(np.int64)
