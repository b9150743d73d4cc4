"""The classical calibrated structure-from-motion pipeline, step by step as the textbooks teach it,
with the reprojection error measured after every step.

For known intrinsics and given (outlier-contaminated) matches (Hartley & Zisserman; Szeliski,
"Computer Vision: Algorithms and Applications" ch. 11; the RBE549 "Buildings built in minutes" project):

1. F for every pair by the normalised 8-point algorithm inside RANSAC (H&Z Alg. 11.1 and §11.6;
   Sampson distance in pixels), which also rejects the outlier matches;
2. for the initial pair, E = K₂ᵀ F K₁ (H&Z eq. 9.12) projected onto the essential matrices, its four
   pose candidates (H&Z Result 9.19) and the cheirality test: the candidate that puts most linearly
   triangulated points in front of both cameras;
3. linear (DLT) triangulation (H&Z §12.2), then nonlinear triangulation: each point refined on its
   pixel reprojection error (H&Z §12.4);
4. every further image: 2D–3D correspondences through the F-inlier matches to registered images,
   linear PnP (DLT, H&Z §7.1) inside RANSAC then refitted on all inliers, then nonlinear PnP
   (Levenberg–Marquardt on the pixel reprojection error), then new points triangulated (linear, then
   nonlinear) from its matches with the registered images, and a bundle adjustment;
5. a final bundle adjustment of all poses and points (intrinsics fixed: they are known), outlier
   observations removed, and adjusted again.

:class:`ClassicalReport` holds, per image, the mean reprojection error (pixels) of the observations each
step produced, right after the step: linear triangulation, nonlinear triangulation, linear PnP,
nonlinear PnP and bundle adjustment (all observations of the final model).

The geometry is the library's: :mod:`photogram.geometry.epipolar` (8-point, E, decomposition),
:mod:`photogram.geometry.triangulation`, :mod:`photogram.geometry.absolute_pose` (DLT PnP,
refinement), :mod:`photogram.robust.ransac` and :mod:`photogram.ba`.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass, field

import numpy as np

from photogram.ba.reconstruction import adjust_reconstruction
from photogram.ba.solver import BundleOptions
from photogram.camera import Camera
from photogram.geometry.absolute_pose import pnp_dlt, refine_absolute_pose
from photogram.geometry.epipolar import (
    decompose_essential,
    essential_from_fundamental,
    fundamental_8point,
    project_to_essential,
    sampson_distance,
)
from photogram.geometry.rigid import Rigid3
from photogram.geometry.triangulation import (
    cheirality_mask,
    refine_points,
    triangulate_two_view,
    triangulation_angles,
)
from photogram.geometry.two_view import ideal_pixels
from photogram.optim.dense_lm import LMOptions
from photogram.robust.losses import RobustLoss
from photogram.robust.ransac import RansacOptions, msac_score, ransac
from photogram.scene.reconstruction import INVALID_POINT3D_ID, Image, Reconstruction

__all__ = [
    "STAGES",
    "ClassicalOptions",
    "ClassicalReport",
    "EightPointFundamentalEstimator",
    "LinearPnPEstimator",
    "classical_reconstruction",
    "run_classical",
]

logger = logging.getLogger(__name__)

#: The steps of the per-image error table, in order.
STAGES = ("linear_triangulation", "nonlinear_triangulation", "linear_pnp", "nonlinear_pnp", "bundle_adjustment")
STAGE_TITLES = {"linear_triangulation": "linear triang.", "nonlinear_triangulation": "nonlinear triang.",
                "linear_pnp": "linear PnP", "nonlinear_pnp": "nonlinear PnP", "bundle_adjustment": "BA"}


@dataclass(frozen=True)
class ClassicalOptions:
    """Options of the classical pipeline.

    Attributes:
        f_max_error: RANSAC threshold of F, Sampson distance in pixels.
        pnp_max_error: RANSAC threshold of the linear PnP, reprojection error in pixels.
        max_reprojection_error: points (after nonlinear triangulation) and observations (after the
            final bundle adjustment) with a larger reprojection error in pixels are dropped.
        min_triangulation_angle_deg: new points with a smaller angle between their rays are dropped.
        min_f_inliers: pairs with fewer F inliers are not used.
        min_pnp_inliers: an image with fewer PnP inliers is not registered.
        initial_pair: the two image ids to start from; None picks the pair with the most F inliers
            whose median triangulation angle is at least ``min_initial_angle_deg``.
        min_initial_angle_deg: see ``initial_pair``.
        ba_after_each_image: bundle-adjust after every registration (as the course does), besides the final one.
        ransac_iterations: cap on the RANSAC samples (F and PnP).
        seed: random seed of the RANSAC samplers.
    """

    f_max_error: float = 1.0
    pnp_max_error: float = 4.0
    max_reprojection_error: float = 4.0
    min_triangulation_angle_deg: float = 1.0
    min_f_inliers: int = 15
    min_pnp_inliers: int = 12
    initial_pair: tuple[int, int] | None = None
    min_initial_angle_deg: float = 3.0
    ba_after_each_image: bool = True
    ransac_iterations: int = 5000
    seed: int = 0


@dataclass
class ClassicalReport:
    """What each step did.

    Attributes:
        errors: {image id: {stage: mean reprojection error in pixels}} (only the stages that produced
            observations in that image). The row of an image holds the steps that registered it: for
            the initial pair, the triangulation of its points (each image its own observations); for a
            later image, its PnP (its observations of existing points) and the triangulation of its new
            points (all their observations, in this and the matched images). Triangulation errors are
            measured on the points kept after the nonlinear step, PnP errors on the RANSAC inliers.
        rms: the same cells as root mean square errors (what the nonlinear steps minimise).
        counts: {image id: {stage: number of observations measured}}.
        image_names: {image id: name}.
        registration_order: image ids in the order they were registered.
        initial_pair: the two starting image ids.
        pose_candidates: the four (R, t) of E with the number of points each puts in front of both
            cameras; ``chosen_candidate`` the index picked.
        f_inliers: {"i-j": [inliers, matches]} of the F RANSAC of every pair.
        pnp: {image id: {"correspondences", "inliers"}}.
        unregistered: {image id: why not}.
        final: summary of the final model (images, points, observations, mean error).
    """

    errors: dict[int, dict[str, float]] = field(default_factory=dict)
    rms: dict[int, dict[str, float]] = field(default_factory=dict)
    counts: dict[int, dict[str, int]] = field(default_factory=dict)
    image_names: dict[int, str] = field(default_factory=dict)
    registration_order: list[int] = field(default_factory=list)
    initial_pair: tuple[int, int] | None = None
    pose_candidates: list[dict] = field(default_factory=list)
    chosen_candidate: int = -1
    f_inliers: dict[str, list[int]] = field(default_factory=dict)
    pnp: dict[int, dict[str, int]] = field(default_factory=dict)
    unregistered: dict[int, str] = field(default_factory=dict)
    final: dict[str, float] = field(default_factory=dict)

    def record(self, image_id: int, stage: str, errors: np.ndarray) -> None:
        """Add observations' errors (pixels) to the (image, stage) cell: the cell keeps their running mean."""
        errors = np.asarray(errors, dtype=np.float64)
        errors = errors[np.isfinite(errors)]
        if errors.size:
            n0 = self.counts.get(image_id, {}).get(stage, 0)
            m0 = self.errors.get(image_id, {}).get(stage, 0.0)
            r0 = self.rms.get(image_id, {}).get(stage, 0.0)
            n = n0 + int(errors.size)
            self.errors.setdefault(image_id, {})[stage] = float((m0 * n0 + errors.sum()) / n)
            self.rms.setdefault(image_id, {})[stage] = float(np.sqrt((r0 * r0 * n0 + np.sum(errors**2)) / n))
            self.counts.setdefault(image_id, {})[stage] = n

    def stage_means(self, rms: bool = False) -> dict[str, float]:
        """Mean (or RMS) error of each stage over all the observations it measured, pixels."""
        out = {}
        for stage in STAGES:
            cells = [(self.errors[i][stage], self.rms[i][stage], self.counts[i][stage]) for i in self.errors
                     if stage in self.errors[i]]
            den = sum(c for _, _, c in cells)
            if den:
                out[stage] = (float(np.sqrt(sum(r * r * c for _, r, c in cells) / den)) if rms
                              else sum(m * c for m, _, c in cells) / den)
        return out

    def table(self) -> str:
        """The per-image error table (pixels), one row per registered image plus the overall mean."""
        head = f"{'image':<12}" + "".join(f"{STAGE_TITLES[s]:>19}" for s in STAGES)
        lines = ["mean reprojection error (px) [observations] after each step", head, "-" * len(head)]

        def cell(value: float | None, count: int | None) -> str:
            return f"{'-':>19}" if value is None else f"{value:>10.3f} [{count:>5}]"

        for image_id in self.registration_order:
            e, c = self.errors.get(image_id, {}), self.counts.get(image_id, {})
            lines.append(f"{self.image_names.get(image_id, str(image_id)):<12}"
                         + "".join(cell(e.get(s), c.get(s)) for s in STAGES))
        for label, means in (("all (mean)", self.stage_means()), ("all (RMS)", self.stage_means(rms=True))):
            lines.append(f"{label:<12}" + "".join(f"{means[s]:>19.3f}" if s in means else f"{'-':>19}" for s in STAGES))
        return "\n".join(lines)

    def to_json(self) -> dict:
        """A JSON-able dict (ids as strings)."""
        data = asdict(self)
        data["errors"] = {str(k): v for k, v in self.errors.items()}
        data["rms"] = {str(k): v for k, v in self.rms.items()}
        data["counts"] = {str(k): v for k, v in self.counts.items()}
        data["image_names"] = {str(k): v for k, v in self.image_names.items()}
        data["pnp"] = {str(k): v for k, v in self.pnp.items()}
        data["unregistered"] = {str(k): v for k, v in self.unregistered.items()}
        data["stage_means"] = self.stage_means()
        data["stage_rms"] = self.stage_means(rms=True)
        data["stages"] = list(STAGES)
        return data


# --------------------------------------------------------------------------------------------- estimators


class EightPointFundamentalEstimator:
    """F from pixel correspondences by the normalised 8-point algorithm, for
    :func:`photogram.robust.ransac.ransac`: 8-point samples, Sampson residuals in pixels, the local
    optimisation refits the 8-point algorithm on all inliers (no nonlinear step: this is the textbook F).

    Args:
        x1, x2: (N, 2) undistorted pixels of the two images.
    """

    sample_size = 8

    def __init__(self, x1: np.ndarray, x2: np.ndarray) -> None:
        self.x1 = np.ascontiguousarray(x1, dtype=np.float64)
        self.x2 = np.ascontiguousarray(x2, dtype=np.float64)
        self.num_data = len(self.x1)

    def fit(self, sample: np.ndarray) -> list[np.ndarray]:
        # fundamental_8point takes the null vector from a thin SVD, which needs at least 9 rows: the
        # minimal sample gets its first point once more (same 8 constraints, same exact solution)
        idx = np.append(sample, sample[0])
        F = fundamental_8point(self.x1[idx], self.x2[idx])
        return [] if F is None else [F]

    def residuals(self, model: np.ndarray) -> np.ndarray:
        return sampson_distance(model, self.x1, self.x2)

    def score(self, model: np.ndarray, max_error: float) -> tuple[float, int]:
        return msac_score(self.residuals(model), max_error)

    def refine(self, model: np.ndarray, inliers: np.ndarray) -> np.ndarray | None:
        if len(inliers) < 8:
            return None
        return fundamental_8point(self.x1[inliers], self.x2[inliers])


class LinearPnPEstimator:
    """Absolute pose by linear PnP (DLT of the projection matrix, 6-point samples) for RANSAC; residuals
    are pixel reprojection errors through the camera, the local optimisation refits the DLT on the inliers.

    Args:
        pixels: (N, 2) observed pixels; rays: (N, 2) their normalised coordinates; points: (N, 3) world
            points; camera: the image's camera.
    """

    sample_size = 6

    def __init__(self, pixels: np.ndarray, rays: np.ndarray, points: np.ndarray, camera: Camera) -> None:
        self.pixels, self.rays, self.points, self.camera = pixels, rays, points, camera
        self.num_data = len(points)

    def fit(self, sample: np.ndarray) -> list[Rigid3]:
        pose = pnp_dlt(self.rays[sample], self.points[sample])
        return [] if pose is None else [pose]

    def residuals(self, model: Rigid3) -> np.ndarray:
        return _reprojection_errors(self.camera, model, self.points, self.pixels)

    def score(self, model: Rigid3, max_error: float) -> tuple[float, int]:
        return msac_score(self.residuals(model), max_error)

    def refine(self, model: Rigid3, inliers: np.ndarray) -> Rigid3 | None:
        if len(inliers) < 6:
            return None
        return pnp_dlt(self.rays[inliers], self.points[inliers])


def _reprojection_errors(camera: Camera, pose: Rigid3, points: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """(N,) pixel distance between the projections of ``points`` (N, 3) and ``pixels`` (N, 2); inf behind."""
    err = np.linalg.norm(camera.img_from_cam(pose.apply(points)) - pixels, axis=1)
    return np.where(np.isfinite(err), err, np.inf)


# --------------------------------------------------------------------------------------------- the pipeline


class _State:
    """The growing model: a Reconstruction plus the per-pair F inliers."""

    def __init__(self, cameras: dict[int, Camera], images: dict[int, Image]) -> None:
        self.rec = Reconstruction()
        for cid, cam in cameras.items():
            self.rec.add_camera(cam.copy(), cid)
        for iid, im in images.items():
            self.rec.add_image(Image(iid, im.name, im.camera_id, None, im.keypoints.copy()))
        self.inliers: dict[tuple[int, int], np.ndarray] = {}

    def camera(self, image_id: int) -> Camera:
        return self.rec.cameras[self.rec.images[image_id].camera_id]

    def pixels(self, image_id: int, kps: np.ndarray) -> np.ndarray:
        return self.rec.images[image_id].keypoints[kps]

    def rays(self, image_id: int, kps: np.ndarray) -> np.ndarray:
        return self.camera(image_id).cam_from_img(self.pixels(image_id, kps))

    def pair_matches(self, a: int, b: int) -> np.ndarray:
        """(M, 2) F-inlier matches (kp in a, kp in b) of the pair, in this order."""
        if (a, b) in self.inliers:
            return self.inliers[(a, b)]
        if (b, a) in self.inliers:
            return self.inliers[(b, a)][:, ::-1]
        return np.zeros((0, 2), dtype=np.int64)

    def add_observation(self, point_id: int, image_id: int, kp: int) -> None:
        point = self.rec.points3d[point_id]
        point.image_ids = np.append(point.image_ids, image_id)
        point.point2d_idxs = np.append(point.point2d_idxs, kp)
        self.rec.images[image_id].point3d_ids[kp] = point_id


def _unique_pairs(m: np.ndarray) -> np.ndarray:
    """Rows of (M, 2) ``m`` whose first and second entries each occur once (first occurrence kept)."""
    if len(m) == 0:
        return m
    _, first_a = np.unique(m[:, 0], return_index=True)
    m = m[np.sort(first_a)]
    _, first_b = np.unique(m[:, 1], return_index=True)
    return m[np.sort(first_b)]


def _fundamental_inliers(state: _State, matches: dict[tuple[int, int], np.ndarray], options: ClassicalOptions,
                         rng: np.random.Generator, report: ClassicalReport) -> None:
    ransac_options = RansacOptions(max_error=options.f_max_error, confidence=0.9999, min_iterations=200,
                                   max_iterations=options.ransac_iterations)
    for (a, b), m in sorted(matches.items()):
        m = np.asarray(m, dtype=np.int64).reshape(-1, 2)
        if len(m) < 8:
            continue
        x1 = ideal_pixels(state.camera(a), state.pixels(a, m[:, 0]))
        x2 = ideal_pixels(state.camera(b), state.pixels(b, m[:, 1]))
        ok = np.all(np.isfinite(x1), axis=1) & np.all(np.isfinite(x2), axis=1)
        m, x1, x2 = m[ok], x1[ok], x2[ok]
        result = ransac(EightPointFundamentalEstimator(x1, x2), ransac_options, rng)
        count = result.num_inliers if result.model is not None else 0
        report.f_inliers[f"{a}-{b}"] = [count, len(m)]
        logger.info("classical: pair %d-%d: F (8-point RANSAC) keeps %d of %d matches", a, b, count, len(m))
        if result.model is not None and count >= options.min_f_inliers:
            state.inliers[(a, b)] = m[result.inlier_mask]


def _cheirality_candidates(E: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> tuple[list[dict], int, Rigid3]:
    """The four (R, t) of E, each with the number of linearly triangulated points in front of both cameras."""
    rotations, translations = decompose_essential(E)
    candidates, best, best_count = [], 0, -1
    for k, (R, t) in enumerate(zip(rotations, translations, strict=True)):
        pose = Rigid3(R, t)
        X = triangulate_two_view(Rigid3(), pose, x1, x2)
        front = int(np.count_nonzero(cheirality_mask([Rigid3(), pose], X)))
        candidates.append({"R": R.tolist(), "t": t.tolist(), "in_front": front})
        if front > best_count:
            best, best_count = k, front
    return candidates, best, Rigid3(rotations[best], translations[best])


def _choose_initial_pair(state: _State, options: ClassicalOptions) -> tuple[int, int]:
    if options.initial_pair is not None:
        a, b = (int(v) for v in options.initial_pair)
        if len(state.pair_matches(a, b)) < 8:
            raise ValueError(f"initial pair {a}-{b} has {len(state.pair_matches(a, b))} F inliers; need at least 8")
        return a, b
    ranked = sorted(state.inliers, key=lambda p: -len(state.inliers[p]))
    if not ranked:
        raise ValueError("no image pair has enough F inliers to start the reconstruction")
    for a, b in ranked:
        m = _unique_pairs(state.inliers[(a, b)])
        x1, x2 = state.rays(a, m[:, 0]), state.rays(b, m[:, 1])
        _, _, pose = _cheirality_candidates(project_to_essential(_essential(state, a, b, m)), x1, x2)
        X = triangulate_two_view(Rigid3(), pose, x1, x2)
        angles = np.degrees(triangulation_angles(np.zeros(3), pose.projection_center(), X))
        if np.nanmedian(angles) >= options.min_initial_angle_deg:
            return a, b
    return ranked[0]


def _essential(state: _State, a: int, b: int, m: np.ndarray) -> np.ndarray:
    """E = K_bᵀ F K_a from the 8-point F of the pair's inliers (pixels → E by the calibration matrices)."""
    x1 = ideal_pixels(state.camera(a), state.pixels(a, m[:, 0]))
    x2 = ideal_pixels(state.camera(b), state.pixels(b, m[:, 1]))
    F = fundamental_8point(x1, x2)
    if F is None:
        raise ValueError(f"pair {a}-{b}: the 8-point F of the inliers is degenerate")
    return essential_from_fundamental(F, state.camera(a).calibration_matrix(), state.camera(b).calibration_matrix())


def _triangulate_pair(state: _State, a: int, b: int, m: np.ndarray, options: ClassicalOptions,
                      report: ClassicalReport | None, row: int | None = None) -> int:
    """Linear then nonlinear triangulation of the matches ``m`` (kp in a, kp in b) of two registered images.

    Keeps the points that reproject within ``max_reprojection_error`` in both views after the nonlinear
    step, lie in front of both cameras and have a triangulation angle of at least
    ``min_triangulation_angle_deg``; records the errors of both views of those points after the linear
    and after the nonlinear step in ``report`` (in each view's own row, or all in row ``row``) and adds
    them. Returns the number added."""
    if len(m) == 0:
        return 0
    pa, pb = state.rec.images[a].cam_from_world, state.rec.images[b].cam_from_world
    xa, xb = state.rays(a, m[:, 0]), state.rays(b, m[:, 1])
    X = triangulate_two_view(pa, pb, xa, xb)
    front = cheirality_mask([pa, pb], X) & np.all(np.isfinite(X), axis=1)
    m, X = m[front], X[front]
    if len(m) == 0:
        return 0
    ua, ub = state.pixels(a, m[:, 0]), state.pixels(b, m[:, 1])
    cam_a, cam_b = state.camera(a), state.camera(b)
    linear_a, linear_b = _reprojection_errors(cam_a, pa, X, ua), _reprojection_errors(cam_b, pb, X, ub)
    X = refine_points([pa, pb], np.stack([ua, ub], axis=1), X, cameras=[cam_a, cam_b])
    ea, eb = _reprojection_errors(cam_a, pa, X, ua), _reprojection_errors(cam_b, pb, X, ub)
    angles = np.degrees(triangulation_angles(pa.projection_center(), pb.projection_center(), X))
    keep = ((np.maximum(ea, eb) <= options.max_reprojection_error) & (angles >= options.min_triangulation_angle_deg)
            & cheirality_mask([pa, pb], X))
    if report is not None:  # both steps measured on the points that are kept
        for image_id, linear, nonlinear in ((a, linear_a, ea), (b, linear_b, eb)):
            report.record(image_id if row is None else row, "linear_triangulation", linear[keep])
            report.record(image_id if row is None else row, "nonlinear_triangulation", nonlinear[keep])
    for (ka, kb), xyz in zip(m[keep], X[keep], strict=True):
        state.rec.add_point3d(xyz, np.array([a, b]), np.array([ka, kb]))
    return int(np.count_nonzero(keep))


def _continue_tracks(state: _State, image_id: int, options: ClassicalOptions) -> int:
    """Link keypoints of registered images to the points their F-inlier matches already observe, when the
    point reprojects within ``max_reprojection_error`` (longer tracks for the bundle adjustment)."""
    added = 0
    registered = [i for i in state.rec.registered_image_ids() if i != image_id]
    for other in registered:
        for src, dst in ((other, image_id), (image_id, other)):
            m = state.pair_matches(src, dst)
            if len(m) == 0:
                continue
            pid = state.rec.images[src].point3d_ids[m[:, 0]]
            free = state.rec.images[dst].point3d_ids[m[:, 1]] == INVALID_POINT3D_ID
            sel = (pid != INVALID_POINT3D_ID) & free
            if not np.any(sel):
                continue
            cand = _unique_pairs(np.column_stack([pid[sel], m[sel, 1]]))
            # a point may be observed only once per image
            cand = cand[[dst not in set(state.rec.points3d[int(p)].image_ids.tolist()) for p in cand[:, 0]]]
            if len(cand) == 0:
                continue
            X = np.array([state.rec.points3d[int(p)].xyz for p in cand[:, 0]])
            err = _reprojection_errors(state.camera(dst), state.rec.images[dst].cam_from_world, X,
                                       state.pixels(dst, cand[:, 1]))
            for (p, kp) in cand[err <= options.max_reprojection_error]:
                state.add_observation(int(p), dst, int(kp))
                added += 1
    return added


def _correspondences_2d3d(state: _State, image_id: int) -> tuple[np.ndarray, np.ndarray]:
    """(keypoint indices (N,), point ids (N,)) of ``image_id`` through F-inlier matches with registered images,
    each keypoint and each point used once."""
    rows = []
    for other in state.rec.registered_image_ids():
        m = state.pair_matches(image_id, other)
        if len(m) == 0:
            continue
        pid = state.rec.images[other].point3d_ids[m[:, 1]]
        sel = pid != INVALID_POINT3D_ID
        rows.append(np.column_stack([m[sel, 0], pid[sel]]))
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    c = _unique_pairs(np.vstack(rows))
    return c[:, 0], c[:, 1]


def _adjust(state: _State, max_iterations: int = 50) -> None:
    adjust_reconstruction(state.rec, BundleOptions(max_iterations=max_iterations), refine_focal=False,
                          refine_principal_point=False, refine_extra=False)


def _filter_observations(state: _State, max_error: float) -> int:
    """Remove observations above ``max_error`` pixels and points left with fewer than two; returns the count removed."""
    rec = state.rec
    a = rec.to_arrays()
    errors = rec.reprojection_errors()
    bad = ~(errors <= max_error)
    removed = 0
    for k in np.flatnonzero(bad):
        pid, iid, kp = int(a.point3d_ids[a.obs_point[k]]), int(a.image_ids[a.obs_image[k]]), int(a.obs_point2d_idx[k])
        point = rec.points3d.get(pid)
        if point is None:
            continue
        keep = ~((point.image_ids == iid) & (point.point2d_idxs == kp))
        point.image_ids, point.point2d_idxs = point.image_ids[keep], point.point2d_idxs[keep]
        rec.images[iid].point3d_ids[kp] = INVALID_POINT3D_ID
        removed += 1
    for pid in [p for p, point in rec.points3d.items() if point.track_length < 2]:
        rec.delete_point3d(pid)
    return removed


def _per_image_errors(rec: Reconstruction) -> dict[int, np.ndarray]:
    a = rec.to_arrays()
    errors = rec.reprojection_errors()
    return {int(iid): errors[a.obs_image == k] for k, iid in enumerate(a.image_ids)}


def classical_reconstruction(cameras: dict[int, Camera], images: dict[int, Image],
                             matches: dict[tuple[int, int], np.ndarray],
                             options: ClassicalOptions | None = None) -> tuple[Reconstruction, ClassicalReport]:
    """Run the classical pipeline (module docstring) on given matches with known cameras.

    Args:
        cameras: {camera id: Camera} (known intrinsics; kept fixed).
        images: {image id: Image} with ``keypoints`` (K, 2) pixels (COLMAP convention) and ``camera_id``.
        matches: {(i, j): (M, 2) keypoint indices (in i, in j)}, outliers allowed.
        options: thresholds.
    Returns:
        (the reconstruction, the :class:`ClassicalReport` with the per-image error table).
    Raises:
        ValueError: no pair to start from, or the initial pair cannot be triangulated.
    """
    options = options or ClassicalOptions()
    rng = np.random.default_rng(options.seed)
    state = _State(cameras, images)
    report = ClassicalReport(image_names={i: im.name for i, im in images.items()})
    _fundamental_inliers(state, matches, options, rng, report)

    # -- initial pair: E from F and K, the four candidates, cheirality, linear + nonlinear triangulation
    a, b = _choose_initial_pair(state, options)
    report.initial_pair = (a, b)
    m = _unique_pairs(state.inliers[(a, b)] if (a, b) in state.inliers else state.pair_matches(a, b))
    E = project_to_essential(_essential(state, a, b, m))
    candidates, chosen, pose = _cheirality_candidates(E, state.rays(a, m[:, 0]), state.rays(b, m[:, 1]))
    report.pose_candidates, report.chosen_candidate = candidates, chosen
    logger.info("classical: initial pair %d-%d, pose candidate %d puts %d of %d points in front", a, b, chosen,
                candidates[chosen]["in_front"], len(m))
    state.rec.images[a].cam_from_world = Rigid3()
    state.rec.images[b].cam_from_world = pose
    report.registration_order += [a, b]
    made = _triangulate_pair(state, a, b, m, options, report)
    if made < options.min_pnp_inliers:
        raise ValueError(f"initial pair {a}-{b}: only {made} points survive triangulation")
    _adjust(state)

    # -- further images: linear PnP in RANSAC, nonlinear PnP, new points, BA
    pnp_options = RansacOptions(max_error=options.pnp_max_error, confidence=0.9999, min_iterations=200,
                                max_iterations=options.ransac_iterations)
    remaining = set(images) - {a, b}
    failed: set[int] = set()
    while remaining - failed:
        counts = {i: len(_correspondences_2d3d(state, i)[0]) for i in remaining - failed}
        image_id = max(sorted(counts), key=lambda i: counts[i])
        kps, pids = _correspondences_2d3d(state, image_id)
        camera = state.camera(image_id)
        pixels = state.pixels(image_id, kps)
        X = np.array([state.rec.points3d[int(p)].xyz for p in pids]).reshape(-1, 3)
        if len(kps) < max(6, options.min_pnp_inliers):
            failed.add(image_id)
            report.unregistered[image_id] = f"{len(kps)} 2D-3D correspondences"
            continue
        estimator = LinearPnPEstimator(pixels, camera.cam_from_img(pixels), X, camera)
        result = ransac(estimator, pnp_options, rng)
        inl = np.flatnonzero(result.inlier_mask) if result.model is not None else np.zeros(0, dtype=np.int64)
        report.pnp[image_id] = {"correspondences": len(kps), "inliers": len(inl)}
        if len(inl) < options.min_pnp_inliers:
            failed.add(image_id)
            report.unregistered[image_id] = f"linear PnP RANSAC: {len(inl)} inliers of {len(kps)}"
            continue
        pose_linear = pnp_dlt(estimator.rays[inl], X[inl]) or result.model
        report.record(image_id, "linear_pnp", _reprojection_errors(camera, pose_linear, X[inl], pixels[inl]))
        pose = refine_absolute_pose(pose_linear, pixels[inl], X[inl], camera, loss=RobustLoss(),
                                    options=LMOptions(max_iterations=50, function_tolerance=1e-12))
        err = _reprojection_errors(camera, pose, X[inl], pixels[inl])
        report.record(image_id, "nonlinear_pnp", err)
        state.rec.images[image_id].cam_from_world = pose
        report.registration_order.append(image_id)
        remaining.discard(image_id)
        good = inl[err <= options.pnp_max_error]
        for kp, pid in zip(kps[good], pids[good], strict=True):
            if image_id not in state.rec.points3d[int(pid)].image_ids:
                state.add_observation(int(pid), image_id, int(kp))
        # new points with every registered image, linear then nonlinear
        for other in report.registration_order[:-1]:
            m = state.pair_matches(image_id, other)
            if len(m) == 0:
                continue
            free = ((state.rec.images[image_id].point3d_ids[m[:, 0]] == INVALID_POINT3D_ID)
                    & (state.rec.images[other].point3d_ids[m[:, 1]] == INVALID_POINT3D_ID))
            _triangulate_pair(state, image_id, other, _unique_pairs(m[free]), options, report, row=image_id)
        _continue_tracks(state, image_id, options)
        if options.ba_after_each_image:
            _adjust(state, 20)
        logger.info("classical: registered image %d (%d PnP inliers of %d), %d points", image_id, len(inl),
                    len(kps), len(state.rec.points3d))
    for image_id in failed:
        if image_id in remaining:
            logger.info("classical: image %d not registered: %s", image_id, report.unregistered.get(image_id))

    # -- final bundle adjustment, outlier observations out, again
    _adjust(state, 100)
    _filter_observations(state, options.max_reprojection_error)
    _adjust(state, 100)
    _filter_observations(state, options.max_reprojection_error)
    for image_id, errors in _per_image_errors(state.rec).items():
        report.record(image_id, "bundle_adjustment", errors)
    errors = state.rec.reprojection_errors()
    report.final = {"images": len(state.rec.registered_image_ids()), "points": len(state.rec.points3d),
                    "observations": len(errors), "mean_reprojection_error_px": float(np.mean(errors)),
                    "median_reprojection_error_px": float(np.median(errors))}
    state.rec.update_point_errors()
    return state.rec, report


def run_classical(workspace, options: ClassicalOptions | None = None, image_dir=None,
                  write: bool = True) -> tuple[Reconstruction, ClassicalReport]:
    """The classical pipeline on a workspace's cameras, keypoints and (given) matches.

    Reads the database (e.g. filled by :func:`photogram.io.given_matches.import_given_matches`), writes
    the model to ``sparse/0`` (COLMAP binary + ``points3D.ply``, points coloured from the images in
    ``image_dir`` or the folder the features stage recorded) and the stage table to
    ``reports/classical.json``.
    """
    from pathlib import Path

    from photogram.io.colmap_model import write_model
    from photogram.io.images import ImageReadError, read_image
    from photogram.io.ply import write_ply
    from photogram.io.workspace import atomic_write_json, config_hash

    options = options or ClassicalOptions()
    db = workspace.db
    cameras = db.cameras()
    images = {i: Image(i, r.name, r.camera_id, None, db.read_keypoints(i)[:, :2].astype(np.float64))
              for i, r in db.images().items() if db.has_keypoints(i)}
    matches = {pair: m for pair, m in db.all_matches().items() if len(m)}
    rec, report = classical_reconstruction(cameras, images, matches, options)
    if write:
        if image_dir is None:
            image_dir = ((workspace.stage_record("features") or {}).get("info") or {}).get("image_dir")
        if image_dir is not None:
            pixels = {}
            for iid in rec.registered_image_ids():
                try:
                    pixels[iid] = read_image(Path(image_dir) / rec.images[iid].name)
                except (ImageReadError, OSError) as err:
                    logger.warning("no colours from %s: %s", rec.images[iid].name, err)
            rec.set_point_colors(pixels)
        folder = workspace.sparse_dir(0)
        write_model(rec, folder)
        points = np.array([p.xyz for p in rec.points3d.values()]).reshape(-1, 3)
        colors = np.array([p.color for p in rec.points3d.values()], dtype=np.uint8).reshape(-1, 3)
        write_ply(folder / "points3D.ply", points, colors)
        atomic_write_json(workspace.reports_dir / "classical.json",
                          {"options": asdict(options), "report": report.to_json(),
                           "table": report.table().splitlines()})
        workspace.mark_done("classical_mapping", config_hash(asdict(options)), report.final)
    return rec, report

