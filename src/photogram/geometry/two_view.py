"""Two-view geometric verification: estimate E, F and H for a matched pair and decide which explains it.

Two decision rules (``TwoViewGeometryOptions.model_selection``):

* ``"inlier_ratio"`` (default) follows COLMAP's ``EstimateCalibratedTwoViewGeometry`` (Schönberger &
  Frahm, "Structure-from-Motion Revisited", CVPR 2016, §4.2): E is preferred when it explains (almost)
  as many matches as F; the pair is planar or panoramic when H explains most of the matches of the
  chosen model; a planar pair is told from a pure rotation by the translation of the homography's
  decomposition.
* ``"gric"``: Torr's Geometric Robust Information Criterion (P. H. S. Torr, "An assessment of
  information criteria for motion model selection", CVPR 1997; "Geometric motion segmentation and
  model selection", Phil. Trans. R. Soc. A 356, 1998) scores every model on all matches — residuals
  against the noise level, capped for outliers, plus penalties for the dimension of the model's
  variety and its number of parameters — and the lowest score wins. The candidates are the general
  motion (E, or F without intrinsics), the plane (H) and, with intrinsics, the pure rotation
  (H = K₂ R K₁⁻¹, 3 parameters), so a camera that only rotates is recognised as such directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from photogram.camera import Camera
from photogram.geometry.epipolar import fundamental_from_essential, sampson_distance
from photogram.geometry.homography import estimate_homography, homography_sampson_error, pose_from_homography
from photogram.geometry.relative_pose import RelativePoseOptions, estimate_fundamental, estimate_relative_pose
from photogram.geometry.rigid import Rigid3
from photogram.geometry.triangulation import triangulate_two_view, triangulation_angles
from photogram.robust.ransac import RansacOptions
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry


@dataclass(frozen=True)
class TwoViewGeometryOptions:
    """Options of :func:`estimate_two_view_geometry` (defaults as COLMAP's where it has them).

    Attributes:
        max_error: inlier threshold of E (Sampson, pixels), F (Sampson, pixels) and H (transfer, pixels).
        min_num_inliers: fewer inliers than this for every model: DEGENERATE.
        max_e_f_inlier_ratio: E is chosen when inliers(E) / inliers(F) exceeds this.
        max_h_inlier_ratio: planar or panoramic when inliers(H) / inliers(E or F) exceeds this.
        max_panoramic_translation: a homography whose decomposed translation t/d (in units of the plane
            distance) is shorter than this is a pure rotation.
        confidence, min_iterations, max_iterations: RANSAC settings shared by the three models.
        min_inlier_ratio: the RANSAC stopping bound never assumes fewer inliers than this (COLMAP's
            0.25), so a model that explains few matches (H of a non-planar scene) stops early.
        model_selection: "inlier_ratio" (COLMAP's rule, the ratios above) or "gric" (Torr's GRIC over
            the general motion, the plane and, calibrated, the pure rotation; see the module docstring).
        gric_min_sigma_px: floor of the noise level GRIC estimates from the general model's residuals
            (pixels), so that noise-free synthetic data do not make every residual infinitely costly.
        bound_by_min_inliers: the RANSAC stopping bound of each model never assumes fewer inliers than
            ``min_num_inliers`` either (``RansacOptions.min_num_inliers``): a pair of n matches stops
            after log(1 − p) / log(1 − (min_num_inliers / n)ˢ) samples at most, which ends the search on
            small hopeless pairs early (about half the verification time of an exhaustive matching of
            the lego views). This is the stopping rule of the question verification asks (is there a
            model of at least ``min_num_inliers`` inliers?), with the confidence ``confidence``; it only
            changes pairs of fewer than ``min_num_inliers / min_inlier_ratio`` matches, which end
            DEGENERATE unless such a model is found.
    """

    max_error: float = 2.0
    min_num_inliers: int = 15
    max_e_f_inlier_ratio: float = 0.95
    max_h_inlier_ratio: float = 0.8
    max_panoramic_translation: float = 0.01
    confidence: float = 0.9999
    min_iterations: int = 100
    max_iterations: int = 10_000
    min_inlier_ratio: float = 0.25
    model_selection: str = "inlier_ratio"
    gric_min_sigma_px: float = 0.1
    bound_by_min_inliers: bool = True

    def __post_init__(self) -> None:
        if self.model_selection not in ("inlier_ratio", "gric"):
            raise ValueError(f"model_selection must be 'inlier_ratio' or 'gric', got {self.model_selection!r}")

    def ransac(self) -> RansacOptions:
        return RansacOptions(max_error=self.max_error, confidence=self.confidence,
                             min_iterations=self.min_iterations, max_iterations=self.max_iterations,
                             min_inlier_ratio=self.min_inlier_ratio,
                             min_num_inliers=self.min_num_inliers if self.bound_by_min_inliers else 0)


def ideal_pixels(camera: Camera, pixels: np.ndarray) -> np.ndarray:
    """Undistorted pixel coordinates: K · cam_from_img(pixels) (what F and H model)."""
    normalised = camera.cam_from_img(pixels)
    K = camera.calibration_matrix()
    return normalised @ K[:2, :2].T + K[:2, 2]


def median_triangulation_angle(cam2_from_cam1: Rigid3, x1: np.ndarray, x2: np.ndarray) -> float:
    """Median triangulation angle (radians) of normalised correspondences for a relative pose."""
    if len(x1) == 0:
        return 0.0
    points = triangulate_two_view(Rigid3(), cam2_from_cam1, x1, x2)
    angles = triangulation_angles(np.zeros(3), cam2_from_cam1.projection_center(), points)
    angles = angles[np.isfinite(angles)]
    return float(np.median(angles)) if angles.size else 0.0


def gric(residuals: np.ndarray, sigma: float, manifold_dim: int, num_params: int, data_dim: int = 4) -> float:
    """Torr's Geometric Robust Information Criterion of a model on N correspondences (lower is better).

    GRIC = Σᵢ ρ(eᵢ² / σ²) + λ₁ d N + λ₂ k, with ρ(x) = min(x, λ₃ (r − d)), λ₁ = ln r, λ₂ = ln(r N),
    λ₃ = 2 (Torr, "An assessment of information criteria for motion model selection", CVPR 1997, and
    Phil. Trans. R. Soc. A 356, 1998, §7; the values used by Pollefeys et al.'s and ORB-SLAM's
    initialisers). r = 4 is the dimension of a correspondence (x1, y1, x2, y2); the model's variety
    has dimension d (3 for F or E, 2 for H or a pure rotation) and k parameters (F 7, E 5, H 8,
    rotation 3). The residual eᵢ is the distance of correspondence i to the variety in R⁴ (the Sampson
    distance to F or E, :func:`photogram.geometry.homography.homography_sampson_error` for H); a
    non-finite residual counts as an outlier (the cap).

    Args:
        residuals: (N,) distances to the model's variety, pixels.
        sigma: noise standard deviation of each coordinate, pixels (> 0).
        manifold_dim: d.
        num_params: k.
        data_dim: r (4 for two-view correspondences).
    Returns:
        The GRIC score (dimensionless).
    """
    e = np.asarray(residuals, dtype=np.float64).reshape(-1)
    if not sigma > 0:
        raise ValueError(f"sigma must be positive, got {sigma}")
    if not 0 < manifold_dim < data_dim:
        raise ValueError(f"manifold_dim must be in (0, {data_dim}), got {manifold_dim}")
    n = e.size
    cap = 2.0 * (data_dim - manifold_dim)
    with np.errstate(over="ignore", invalid="ignore"):
        scaled = (e / sigma) ** 2
    rho = np.where(np.isfinite(scaled), np.minimum(scaled, cap), cap)
    return float(rho.sum() + np.log(data_dim) * manifold_dim * n + np.log(data_dim * max(n, 1)) * num_params)


def rotation_from_correspondences(x1_normalised: np.ndarray, x2_normalised: np.ndarray) -> np.ndarray:
    """The rotation R minimising Σ ‖b₂ − R b₁‖² over unit bearing vectors (Wahba's problem, solved by SVD as
    in Kabsch 1976 / Umeyama 1991): the pure-rotation model x₂ ~ K₂ R K₁⁻¹ x₁ fitted to correspondences.

    Args:
        x1_normalised: (N, 2) normalised image coordinates (K₁⁻¹ x, dehomogenised) in camera 1, N ≥ 2.
        x2_normalised: (N, 2) corresponding normalised coordinates in camera 2.
    Returns:
        (3, 3) rotation cam2_from_cam1 (det +1).
    """
    b1 = np.column_stack([x1_normalised, np.ones(len(x1_normalised))])
    b2 = np.column_stack([x2_normalised, np.ones(len(x2_normalised))])
    b1 /= np.linalg.norm(b1, axis=1, keepdims=True)
    b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
    U, _, Vt = np.linalg.svd(b2.T @ b1)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt)) or 1.0])
    return U @ D @ Vt


@dataclass
class _GricChoice:
    config: TwoViewConfiguration
    mask: np.ndarray
    rotation: np.ndarray | None = None  # for the pure-rotation model


def _robust_sigma(residuals: np.ndarray, mask: np.ndarray, codimension: int, floor: float) -> float:
    """Noise σ per coordinate from the inlier distances to a variety of the given codimension."""
    e = residuals[mask & np.isfinite(residuals)]
    if e.size == 0:
        return floor
    # the distance to a variety of codimension c is σ·χ_c: median σ·0.6745 (c = 1), σ·1.1774 (c = 2)
    median_chi = {1: 0.6745, 2: 1.1774}[codimension]
    return max(float(np.median(e)) / median_chi, floor)


def _gric_sigma(candidates: list, floor: float) -> float:
    """The noise level for GRIC: from the inliers of the most constrained candidate that explains
    (almost) all the inliers of the most general one (Torr estimates σ from the general model; but
    where a sub-model explains the same matches — a plane, a pure rotation — the general model is
    degenerate there, over-fits the noise with its spare freedom and underestimates σ)."""
    general_mask = candidates[0][3].mask
    general_count = max(np.count_nonzero(general_mask), 1)
    for residuals, d, _, choice in sorted(candidates, key=lambda c: (c[1], c[2])):
        if np.count_nonzero(choice.mask & general_mask) >= 0.95 * general_count or choice is candidates[0][3]:
            return _robust_sigma(residuals, choice.mask, 4 - d, floor)
    return _robust_sigma(candidates[0][0], general_mask, 4 - candidates[0][1], floor)


def _choose_by_gric(u1: np.ndarray, u2: np.ndarray, camera1: Camera | None, camera2: Camera | None,
                    e_result, f_result, h_result, use_essential: bool,
                    options: TwoViewGeometryOptions) -> _GricChoice | None:
    """The configuration of lowest GRIC among general motion (E or F), plane (H) and pure rotation."""
    minimum = options.min_num_inliers
    thr = options.max_error
    general = None
    if use_essential:
        K1, K2 = camera1.calibration_matrix(), camera2.calibration_matrix()
        general = (sampson_distance(fundamental_from_essential(e_result.essential_matrix, K1, K2), u1, u2),
                   e_result.inlier_mask, 5, TwoViewConfiguration.CALIBRATED)
    elif f_result.success:
        general = (sampson_distance(f_result.fundamental_matrix, u1, u2), f_result.inlier_mask, 7,
                   TwoViewConfiguration.UNCALIBRATED)
    h_residuals = homography_sampson_error(h_result.H, u1, u2) if h_result.success else None
    if general is None and h_residuals is None:
        return None
    # (residuals, manifold dimension, parameters, choice) of every candidate with enough inliers
    candidates = []
    if general is not None and np.count_nonzero(general[1]) >= minimum:
        candidates.append((general[0], 3, general[2], _GricChoice(general[3], general[1])))
    if h_residuals is not None and h_result.num_inliers >= minimum:
        candidates.append((h_residuals, 2, 8,
                           _GricChoice(TwoViewConfiguration.PLANAR_OR_PANORAMIC, h_result.inlier_mask)))
        if camera1 is not None and camera2 is not None:
            K1, K2 = camera1.calibration_matrix(), camera2.calibration_matrix()
            inl = h_result.inlier_mask
            m1 = (u1[inl] - K1[:2, 2]) @ np.linalg.inv(K1[:2, :2]).T
            m2 = (u2[inl] - K2[:2, 2]) @ np.linalg.inv(K2[:2, :2]).T
            R = rotation_from_correspondences(m1, m2)
            r_residuals = homography_sampson_error(K2 @ R @ np.linalg.inv(K1), u1, u2)
            r_mask = r_residuals < thr
            if np.count_nonzero(r_mask) >= minimum:
                candidates.append((r_residuals, 2, 3, _GricChoice(TwoViewConfiguration.PANORAMIC, r_mask, R)))
    if not candidates:
        return None
    sigma = _gric_sigma(candidates, options.gric_min_sigma_px)
    # Score on the matches that at least one candidate explains: a mismatch that no model explains
    # would add each model's outlier cap 2 (r − d) and so penalise the lower-dimensional varieties
    # (H, rotation) for matches none of them could explain.
    explained = np.zeros(len(u1), dtype=bool)
    for _, _, _, choice in candidates:
        explained |= choice.mask
    scores = [gric(res[explained], sigma, d, k) for res, d, k, _ in candidates]
    return candidates[int(np.argmin(scores))][3]


def estimate_two_view_geometry(points1: np.ndarray, points2: np.ndarray, matches: np.ndarray,
                               camera1: Camera | None = None, camera2: Camera | None = None,
                               options: TwoViewGeometryOptions | None = None,
                               rng: np.random.Generator | None = None) -> TwoViewGeometry:
    """Verify a matched pair and find the model that best explains it.

    Args:
        points1: (N1, 2) keypoint positions of image 1, pixels (COLMAP convention, distorted).
        points2: (N2, 2) keypoint positions of image 2.
        matches: (M, 2) int indices into points1 and points2.
        camera1, camera2: known intrinsics; when either is None only F and H are estimated and the
            best result is UNCALIBRATED, PLANAR_OR_PANORAMIC or DEGENERATE.
        options: thresholds and decision ratios.
        rng: seeded generator (default seed 0).
    Returns:
        The :class:`TwoViewGeometry`; ``inlier_matches`` are rows of ``matches``.
    """
    options = options or TwoViewGeometryOptions()
    rng = rng if rng is not None else np.random.default_rng(0)
    matches = np.asarray(matches, dtype=np.int64).reshape(-1, 2)
    p1 = np.asarray(points1, dtype=np.float64)
    p2 = np.asarray(points2, dtype=np.float64)
    if matches.size and (matches.min() < 0 or matches[:, 0].max() >= len(p1) or matches[:, 1].max() >= len(p2)):
        raise ValueError(f"matches index outside the keypoints ({len(p1)} and {len(p2)} keypoints)")
    geometry = TwoViewGeometry(config=TwoViewConfiguration.DEGENERATE)
    if len(matches) < options.min_num_inliers:
        return geometry
    x1, x2 = p1[matches[:, 0]], p2[matches[:, 1]]
    calibrated = camera1 is not None and camera2 is not None
    if calibrated:
        u1, u2 = ideal_pixels(camera1, x1), ideal_pixels(camera2, x2)
    else:
        u1, u2 = x1, x2
    ransac = options.ransac()
    f_result = estimate_fundamental(u1, u2, ransac, rng, check_degeneracy=False)
    h_result = estimate_homography(u1, u2, ransac, rng)
    e_result = (estimate_relative_pose(x1, x2, camera1, camera2, RelativePoseOptions(ransac=ransac), rng)
                if calibrated else None)
    num_f = f_result.num_inliers if f_result.success else 0
    num_h = h_result.num_inliers if h_result.success else 0
    num_e = e_result.num_inliers if e_result is not None and e_result.success else 0
    geometry.num_inliers_E, geometry.num_inliers_F, geometry.num_inliers_H = num_e, num_f, num_h
    geometry.F = f_result.fundamental_matrix
    geometry.H = h_result.H
    if e_result is not None:
        geometry.E = e_result.essential_matrix
    minimum = options.min_num_inliers

    if options.model_selection == "gric":
        use_essential = calibrated and num_e >= minimum and num_e > options.max_e_f_inlier_ratio * num_f
        choice = _choose_by_gric(u1, u2, camera1 if calibrated else None, camera2 if calibrated else None,
                                 e_result, f_result, h_result, use_essential, options)
        if choice is None:
            return geometry
        config, mask = choice.config, choice.mask
        if choice.rotation is not None:  # the pure-rotation model won: no translation, no triangulation
            geometry.config = config
            geometry.inlier_matches = matches[mask]
            geometry.cam2_from_cam1 = Rigid3(choice.rotation, np.zeros(3))
            geometry.tri_angle = 0.0
            return geometry
    elif calibrated and num_e >= minimum and num_e > options.max_e_f_inlier_ratio * num_f:
        if num_h > options.max_h_inlier_ratio * num_e:
            config, mask = TwoViewConfiguration.PLANAR_OR_PANORAMIC, (
                h_result.inlier_mask if num_h > num_e else e_result.inlier_mask)
        else:
            config, mask = TwoViewConfiguration.CALIBRATED, e_result.inlier_mask
    elif num_f >= minimum:
        if num_h > options.max_h_inlier_ratio * num_f:
            config, mask = TwoViewConfiguration.PLANAR_OR_PANORAMIC, h_result.inlier_mask
        else:
            config, mask = TwoViewConfiguration.UNCALIBRATED, f_result.inlier_mask
    elif num_h >= minimum:
        config, mask = TwoViewConfiguration.PLANAR_OR_PANORAMIC, h_result.inlier_mask
    else:
        return geometry

    geometry.config = config
    geometry.inlier_matches = matches[mask]
    if not calibrated:
        return geometry
    n1 = camera1.cam_from_img(x1[mask])
    n2 = camera2.cam_from_img(x2[mask])
    if config == TwoViewConfiguration.CALIBRATED:
        geometry.cam2_from_cam1 = e_result.cam2_from_cam1
        geometry.tri_angle = median_triangulation_angle(geometry.cam2_from_cam1, n1, n2)
    elif config == TwoViewConfiguration.PLANAR_OR_PANORAMIC and geometry.H is not None:
        decomposition = pose_from_homography(geometry.H, camera1.calibration_matrix(),
                                             camera2.calibration_matrix(), u1[mask], u2[mask])
        if decomposition is None:
            return geometry
        t = decomposition.cam2_from_cam1.translation
        if decomposition.is_pure_rotation or np.linalg.norm(t) < options.max_panoramic_translation:
            geometry.config = TwoViewConfiguration.PANORAMIC
            geometry.cam2_from_cam1 = Rigid3(decomposition.cam2_from_cam1.rotation, np.zeros(3))
            geometry.tri_angle = 0.0
        else:
            geometry.config = TwoViewConfiguration.PLANAR
            geometry.cam2_from_cam1 = Rigid3(decomposition.cam2_from_cam1.rotation, t / np.linalg.norm(t))
            geometry.tri_angle = median_triangulation_angle(geometry.cam2_from_cam1, n1, n2)
    return geometry
