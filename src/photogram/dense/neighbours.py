"""Source-view selection and depth ranges for multi-view stereo, from the sparse model.

For a reference image, every other registered image that shares sparse points with it is scored by
the triangulation angles of those points (MVSNet's view-selection score, Yao et al., ECCV 2018, which
refines COLMAP's use of shared points and triangulation angles, Schönberger et al., ECCV 2016):

    score(r, s) = Σ_p G(θ_rs(p)),  G(θ) = exp(-(θ - θ0)² / (2 σ1²)) for θ <= θ0, exp(-(θ - θ0)² / (2 σ2²)) above,

with θ0 = 5°, σ1 = 1°, σ2 = 10°, θ_rs(p) the angle at point p between the rays to the two camera centres.
An image needs ``min_shared_points`` shared points, a median triangulation angle of at least
``min_triangulation_angle_deg`` (a pure rotation or a tiny baseline gives no depth) and its optical
axis within ``max_view_angle_deg`` of the reference's. The best ``max_neighbours`` are kept.

The depth range of an image is the 1st..99th percentile of the depths of the sparse points it
observes, widened by ``margin`` on both sides (in inverse depth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from photogram.scene.reconstruction import Reconstruction

__all__ = ["NeighbourOptions", "depth_ranges", "select_neighbours", "view_selection_scores"]


@dataclass(frozen=True)
class NeighbourOptions:
    """Options of the source-view selection (angles in degrees).

    Attributes:
        max_neighbours: source views kept per reference image.
        min_shared_points: sparse points two images must share.
        min_triangulation_angle_deg: smallest median triangulation angle of the shared points.
        max_view_angle_deg: largest angle between the two optical axes.
        theta0_deg, sigma1_deg, sigma2_deg: the score's preferred angle and its widths below and above.
    """

    max_neighbours: int = 5
    min_shared_points: int = 10
    min_triangulation_angle_deg: float = 1.0
    max_view_angle_deg: float = 75.0
    theta0_deg: float = 5.0
    sigma1_deg: float = 1.0
    sigma2_deg: float = 10.0


def view_selection_scores(reconstruction: Reconstruction, options: NeighbourOptions | None = None
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Scores of every (reference, source) pair of registered images.

    Returns:
        (image_ids (I,), scores (I, I) float64) with ``scores[r, s]`` the score of source s for
        reference r (0 where the pair fails a requirement, and on the diagonal).
    """
    options = options or NeighbourOptions()
    a = reconstruction.to_arrays()
    n_img, n_pts = len(a.image_ids), len(a.points)
    scores = np.zeros((n_img, n_img))
    if n_img < 2 or n_pts == 0:
        return a.image_ids, scores
    centers = -np.einsum("kji,kj->ki", a.rotations, a.translations)  # C = -R^T t
    axes = a.rotations[:, 2, :]  # optical axes in world coordinates
    seen = np.zeros((n_img, n_pts), dtype=bool)
    seen[a.obs_image, a.obs_point] = True
    theta0, s1, s2 = np.radians([options.theta0_deg, options.sigma1_deg, options.sigma2_deg])
    max_axis = np.cos(np.radians(options.max_view_angle_deg))
    min_tri = np.radians(options.min_triangulation_angle_deg)
    for r in range(n_img):  # a loop over images; each step is vectorised over the points
        pts = np.flatnonzero(seen[r])
        if pts.size == 0:
            continue
        ray_r = centers[r] - a.points[pts]
        ray_r /= np.linalg.norm(ray_r, axis=1, keepdims=True)
        for s in range(n_img):
            if s == r or axes[r] @ axes[s] < max_axis:
                continue
            shared = seen[s, pts]
            if np.count_nonzero(shared) < options.min_shared_points:
                continue
            ray_s = centers[s] - a.points[pts[shared]]
            ray_s /= np.linalg.norm(ray_s, axis=1, keepdims=True)
            theta = np.arccos(np.clip(np.sum(ray_r[shared] * ray_s, axis=1), -1.0, 1.0))
            if np.median(theta) < min_tri:
                continue
            g = np.where(theta <= theta0, np.exp(-(theta - theta0) ** 2 / (2 * s1 ** 2)),
                         np.exp(-(theta - theta0) ** 2 / (2 * s2 ** 2)))
            scores[r, s] = g.sum()
    return a.image_ids, scores


def select_neighbours(reconstruction: Reconstruction, options: NeighbourOptions | None = None
                      ) -> dict[int, list[int]]:
    """The source images of every registered image, best first.

    Returns:
        {image_id: [source image ids]}; an empty list for an image that has no usable neighbour (it
        gets no depth map).
    """
    options = options or NeighbourOptions()
    ids, scores = view_selection_scores(reconstruction, options)
    out = {}
    for r, image_id in enumerate(ids):
        order = np.argsort(-scores[r], kind="stable")
        out[int(image_id)] = [int(ids[s]) for s in order[:options.max_neighbours] if scores[r, s] > 0]
    return out


def depth_ranges(reconstruction: Reconstruction, margin: float = 0.2, min_points: int = 5
                 ) -> dict[int, tuple[float, float]]:
    """(near, far) depth of every registered image from the sparse points it observes.

    Args:
        reconstruction: the sparse model.
        margin: the 1st..99th percentile range [z1, z99] becomes [z1 / (1 + m), z99 * (1 + m)].
        min_points: images observing fewer points (in front of the camera) get no range.
    Returns:
        {image_id: (near, far)} in the units of the model.
    """
    a = reconstruction.to_arrays()
    if len(a.obs_image) == 0:
        return {}
    z = np.einsum("mj,mj->m", a.rotations[a.obs_image, 2, :], a.points[a.obs_point]) + a.translations[a.obs_image, 2]
    out = {}
    for k, image_id in enumerate(a.image_ids):
        zk = z[(a.obs_image == k) & (z > 0)]
        if zk.size < min_points:
            continue
        lo, hi = np.percentile(zk, [1, 99])
        out[int(image_id)] = (float(lo / (1.0 + margin)), float(hi * (1.0 + margin)))
    return out
