"""Planar scenes in structure from motion: the initial pair from a homography, the dominant plane of a
sparse model, and the model expressed in the plane's frame.

* :func:`initial_pair_geometry` — a pair whose matches one homography explains (``PLANAR``) gets its
  relative pose from the decomposition H = K₂ (R + t nᵀ/d) K₁⁻¹ (Malis & Vargas, INRIA RR-6303, 2007).
  Two solutions normally survive the visibility test; the homographies from the same reference image to
  other images of the same plane share its normal, which picks the true one
  (:func:`photogram.geometry.homography.select_consistent_solutions`).
* :func:`fit_plane` — the dominant plane of a point cloud by LO-MSAC over 3-point samples on the
  generic engine (:func:`photogram.robust.ransac.ransac`), refined by total least squares (the
  smallest principal axis of the inliers; Hartley & Zisserman §A5.3 / Pearson 1901).
* :func:`plane_from_world` and :func:`transform_to_plane_frame` — the rigid transform that puts the
  plane at z = 0 (its normal +z, towards the cameras) and a reconstruction moved into that frame.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from photogram.camera import Camera
from photogram.geometry.homography import (
    HomographyDecomposition,
    decompose_homography,
    select_consistent_solutions,
    select_homography_solutions,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.two_view import median_triangulation_angle
from photogram.robust.ransac import RansacOptions, ransac
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry

logger = logging.getLogger(__name__)

__all__ = [
    "PlaneEstimator",
    "PlaneFit",
    "fit_plane",
    "initial_pair_geometry",
    "planar_pair_solutions",
    "plane_from_world",
    "transform_to_plane_frame",
]

#: Configurations whose homography is decomposed for the multi-view disambiguation.
_HOMOGRAPHY_CONFIGS = (TwoViewConfiguration.PLANAR, TwoViewConfiguration.PLANAR_OR_PANORAMIC)


# --------------------------------------------------------------------------------------------------
# The initial pair of a planar scene
# --------------------------------------------------------------------------------------------------


def _oriented(geometries: dict[tuple[int, int], TwoViewGeometry], a: int, b: int) -> TwoViewGeometry | None:
    """The geometry of the pair as seen from a to b (inverted when stored as (b, a))."""
    if (a, b) in geometries:
        return geometries[(a, b)]
    if (b, a) in geometries:
        return geometries[(b, a)].inverted()
    return None


def planar_pair_solutions(geometry: TwoViewGeometry, camera1: Camera, camera2: Camera, keypoints1: np.ndarray,
                          keypoints2: np.ndarray) -> list[HomographyDecomposition]:
    """The physically valid decompositions of a pair's homography for its inlier matches, best first.

    Args:
        geometry: the pair (image 1 → image 2) with ``H`` in undistorted pixels and ``inlier_matches``.
        camera1, camera2: intrinsics of the two images.
        keypoints1, keypoints2: (N1, 2) and (N2, 2) keypoint pixels of the two images (distorted).
    Returns:
        :func:`photogram.geometry.homography.select_homography_solutions` of the decomposition; empty
        when the pair has no homography or no inliers.
    """
    if geometry.H is None or len(geometry.inlier_matches) == 0:
        return []
    m = geometry.inlier_matches
    K1, K2 = camera1.calibration_matrix(), camera2.calibration_matrix()
    n1 = camera1.cam_from_img(keypoints1[m[:, 0]])
    n2 = camera2.cam_from_img(keypoints2[m[:, 1]])
    return select_homography_solutions(decompose_homography(geometry.H, K1, K2), n1, n2)


def initial_pair_geometry(pair: tuple[int, int], geometries: dict[tuple[int, int], TwoViewGeometry],
                          cameras: dict[int, Camera], images: dict[int, Image],
                          max_other_views: int = 8) -> TwoViewGeometry:
    """The geometry to initialise a model from: for a PLANAR pair, the relative pose of the homography
    decomposition that agrees with the other views of the plane; other pairs unchanged.

    For the pair (a, b), the valid solutions of H_ab (:func:`planar_pair_solutions`) are compared with
    those of H_ac for the images c that share a homography-verified pair with a (the ``max_other_views``
    with most inliers); all their normals are in camera a's frame, and the solution whose normal the
    others agree with is chosen (:func:`select_consistent_solutions`). Without such images the first
    (fronto-parallel) solution is kept.

    Args:
        pair: (a, b) image ids, a key of ``geometries``.
        geometries: every verified pair (id1 < id2).
        cameras: camera id → intrinsics.
        images: image id → image with keypoints.
        max_other_views: how many other images of the plane to consult.
    Returns:
        A copy of ``geometries[pair]`` with ``cam2_from_cam1`` (unit translation) and ``tri_angle``
        replaced, or the geometry itself when it is not PLANAR or cannot be decomposed.
    """
    geometry = geometries[pair]
    if geometry.config != TwoViewConfiguration.PLANAR:
        return geometry
    a, b = pair
    image_a, image_b = images[a], images[b]
    cam_a, cam_b = cameras[image_a.camera_id], cameras[image_b.camera_id]
    candidates = planar_pair_solutions(geometry, cam_a, cam_b, image_a.keypoints, image_b.keypoints)
    candidates = [c for c in candidates if not c.is_pure_rotation]
    if not candidates:
        return geometry
    chosen = candidates[0]
    if len(candidates) > 1:
        others = []
        for (i, j), g in geometries.items():
            if a not in (i, j) or b in (i, j) or g.config not in _HOMOGRAPHY_CONFIGS or g.H is None:
                continue
            others.append((g.num_inliers, j if i == a else i))
        sets = [candidates]
        for _, c in sorted(others, reverse=True)[:max_other_views]:
            g = _oriented(geometries, a, c)
            image_c = images[c]
            solutions = planar_pair_solutions(g, cam_a, cameras[image_c.camera_id], image_a.keypoints,
                                              image_c.keypoints)
            if solutions:
                sets.append(solutions)
        if len(sets) > 1:
            picks, _ = select_consistent_solutions(sets)
            chosen = picks[0] if picks[0] is not None else chosen
            logger.info("planar pair %s: pose from the homography solution consistent with %d other views", pair,
                        len(sets) - 1)
    t = chosen.cam2_from_cam1.translation
    pose = Rigid3(chosen.cam2_from_cam1.rotation, t / np.linalg.norm(t))
    m = geometry.inlier_matches
    n1 = cam_a.cam_from_img(image_a.keypoints[m[:, 0]])
    n2 = cam_b.cam_from_img(image_b.keypoints[m[:, 1]])
    return replace(geometry, cam2_from_cam1=pose, tri_angle=median_triangulation_angle(pose, n1, n2))


# --------------------------------------------------------------------------------------------------
# Dominant plane of a point cloud
# --------------------------------------------------------------------------------------------------


@dataclass
class PlaneFit:
    """A plane nᵀX = d fitted to points.

    Attributes:
        normal: (3,) unit normal.
        offset: d, so that nᵀX − d is the signed distance of X (world units).
        inlier_mask: (N,) bool, |nᵀX − d| below the RANSAC threshold.
        rms: root mean square distance of the inliers to the plane (world units).
        message: why no plane was found (normal and offset are then NaN); empty on success.
    """

    normal: np.ndarray
    offset: float
    inlier_mask: np.ndarray
    rms: float
    message: str = ""

    @property
    def success(self) -> bool:
        return not self.message

    @property
    def num_inliers(self) -> int:
        return int(np.count_nonzero(self.inlier_mask))

    def distances(self, points: np.ndarray) -> np.ndarray:
        """(N,) signed distances nᵀX − d of (N, 3) points."""
        return np.asarray(points, dtype=np.float64) @ self.normal - self.offset


def _plane_tls(points: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Total-least-squares plane of (K, 3) points, K ≥ 3: the smallest principal axis through the centroid."""
    centroid = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - centroid, full_matrices=False)
    if s.shape[0] < 3 or s[1] <= 1e-12 * max(s[0], 1e-300):
        return None  # collinear or coincident: no unique plane
    n = vt[2]
    return n, float(n @ centroid)


class PlaneEstimator:
    """Plane estimator for :func:`photogram.robust.ransac.ransac`: 3-point samples, point-to-plane distances,
    total-least-squares refit on the inliers.

    Args:
        points: (N, 3) finite points.
    """

    sample_size: int = 3

    def __init__(self, points: np.ndarray) -> None:
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("PlaneEstimator: points must be finite")
        self.points = p
        self.num_data = p.shape[0]

    def fit(self, sample: np.ndarray) -> list[tuple[np.ndarray, float]]:
        a, b, c = self.points[sample]
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        if norm <= 1e-12 * max(np.linalg.norm(b - a) * np.linalg.norm(c - a), 1e-300):
            return []
        n = n / norm
        return [(n, float(n @ a))]

    def residuals(self, model: tuple[np.ndarray, float]) -> np.ndarray:
        n, d = model
        return np.abs(self.points @ n - d)

    def refine(self, model: tuple[np.ndarray, float], inliers: np.ndarray) -> tuple[np.ndarray, float] | None:
        if len(inliers) < 3:
            return None
        return _plane_tls(self.points[inliers])


def fit_plane(points: np.ndarray, max_distance: float | None = None, rng: np.random.Generator | None = None,
              options: RansacOptions | None = None) -> PlaneFit:
    """The dominant plane of a point cloud (RANSAC/LO-MSAC, then total least squares on the inliers).

    Args:
        points: (N, 3) points (NaN/inf rows are ignored and never inliers).
        max_distance: inlier threshold (world units). Default (None, no ``options``): adaptive — RANSAC at
            5 % of the median distance of the points from their median (a scale-free start for a
            sparse model of unknown units), then the threshold is lowered to 3 σ of the inlier
            distances (σ = 1.4826 × their median) and the plane refitted, three times.
        rng: seeded generator (default seed 0).
        options: RANSAC options; overrides ``max_distance`` when given.
    Returns:
        A :class:`PlaneFit`; on failure (fewer than 3 finite points, all collinear, no model) its
        ``message`` says why.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    mask = np.zeros(len(p), dtype=bool)
    nan3 = np.full(3, np.nan)
    finite = np.flatnonzero(np.all(np.isfinite(p), axis=1))
    if finite.size < 3:
        return PlaneFit(nan3, float("nan"), mask, float("nan"), f"{finite.size} finite points; a plane needs 3")
    q = p[finite]
    if _plane_tls(q) is None:
        return PlaneFit(nan3, float("nan"), mask, float("nan"), "all points are collinear; the plane is undetermined")
    adaptive = options is None and max_distance is None
    if options is None:
        if max_distance is None:
            spread = float(np.median(np.linalg.norm(q - np.median(q, axis=0), axis=1)))
            max_distance = 0.05 * spread if spread > 0 else 1e-9
        options = RansacOptions(max_error=max_distance, min_iterations=100)
    rng = rng if rng is not None else np.random.default_rng(0)
    estimator = PlaneEstimator(q)
    result = ransac(estimator, options, rng)
    if result.model is None:
        return PlaneFit(nan3, float("nan"), mask, float("nan"), result.message or "no plane found")
    inliers = result.inlier_mask
    threshold = options.max_error
    n, d = result.model
    for _ in range(3 if adaptive else 1):
        refit = _plane_tls(q[inliers]) if np.count_nonzero(inliers) >= 3 else None
        n, d = refit if refit is not None else (n, d)
        residuals = estimator.residuals((n, d))
        if adaptive:  # 3 σ of the inlier distances (σ = 1.4826 × their median absolute value)
            threshold = min(threshold, max(3.0 * 1.4826 * float(np.median(residuals[inliers])), 1e-12))
        inliers = residuals < threshold
    mask[finite] = inliers
    rms = float(np.sqrt(np.mean((q[inliers] @ n - d) ** 2))) if inliers.any() else float("nan")
    return PlaneFit(n, d, mask, rms)


# --------------------------------------------------------------------------------------------------
# The plane's frame
# --------------------------------------------------------------------------------------------------


def plane_from_world(plane: PlaneFit, points: np.ndarray | None = None,
                     camera_centers: np.ndarray | None = None) -> Rigid3:
    """The rigid transform ``plane_from_world`` that puts the plane at z = 0.

    The new z axis is the plane normal, oriented towards the cameras (the side where most camera
    centres lie; +n when none are given); the origin is the projection on the plane of the centroid of
    its inliers (of ``points``, when given, else the foot of the perpendicular from the world origin);
    the x axis is the projection of the world x axis on the plane (or of y when x is nearly normal).

    Args:
        plane: the fitted plane.
        points: (N, 3) the points the plane was fitted to (for the origin), or None.
        camera_centers: (V, 3) camera centres (for the orientation of +z), or None.
    Returns:
        Rigid3 mapping world coordinates to plane coordinates: X_plane = R X + t, z = 0 on the plane.
    """
    if not plane.success:
        raise ValueError(f"no plane: {plane.message}")
    n = plane.normal / np.linalg.norm(plane.normal)
    d = plane.offset
    if camera_centers is not None and len(camera_centers):
        side = np.asarray(camera_centers, dtype=np.float64) @ n - d
        if np.count_nonzero(side < 0) > np.count_nonzero(side > 0):
            n, d = -n, -d
    if points is not None and np.any(plane.inlier_mask):
        centroid = np.asarray(points, dtype=np.float64)[plane.inlier_mask].mean(axis=0)
    else:
        centroid = np.zeros(3)
    origin = centroid - (centroid @ n - d) * n
    axis = np.eye(3)[0] if abs(n[0]) < 0.9 else np.eye(3)[1]
    x = axis - (axis @ n) * n
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    R = np.stack([x, y, n])  # rows: the plane axes in world coordinates
    return Rigid3(R, -R @ origin)


def transform_to_plane_frame(reconstruction: Reconstruction, plane_from_world_: Rigid3) -> Reconstruction:
    """Express a reconstruction in the plane's frame (z = 0 on the plane), in place.

    Points become X' = T X; each pose becomes cam_from_plane = cam_from_world · T⁻¹, so every projection
    (and reprojection error) is unchanged.

    Args:
        reconstruction: the model (modified in place and returned).
        plane_from_world_: from :func:`plane_from_world`.
    Returns:
        The same reconstruction.
    """
    world_from_plane = plane_from_world_.inverse()
    for point in reconstruction.points3d.values():
        point.xyz = plane_from_world_.apply(point.xyz)
    for image in reconstruction.images.values():
        if image.cam_from_world is not None:
            image.cam_from_world = image.cam_from_world * world_from_plane
    return reconstruction
