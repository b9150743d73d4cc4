"""Uncalibrated reconstruction: projective incremental SfM, auto-calibration to metric, then the
self-calibrating metric bundle adjustment.

Hartley & Zisserman, "Multiple View Geometry", 2nd ed.: the images alone determine cameras and
points up to a projective transformation (§10.2); auto-calibration (ch. 19) finds the metric upgrade
from assumptions on the intrinsics (zero skew, unit aspect ratio, principal point near the centre).
Pollefeys et al., "Visual modeling with a hand-held camera", IJCV 2004, describe the same pipeline.

:func:`uncalibrated_mapping` runs, without any focal length:

1. pair inliers from the fundamental matrix of each verified pair (re-selected from the raw matches
   by their Sampson distance when they are given, so a guessed focal length used during verification
   cannot have filtered them), tracks over them;
2. projective initialisation from the pair with the most F inliers among those not explained by a
   homography: canonical cameras from F (§9.5.3), DLT triangulation (§12.2), projective BA;
3. resection of one image at a time: DLT from ≥ 6 2D–3D correspondences in the generic RANSAC engine
   (§7.1), refinement, triangulation of the tracks it completes, projective BA
   (:mod:`photogram.ba.projective`) and outlier filtering; retriangulation at the end;
4. auto-calibration (:func:`photogram.geometry.autocalibration.autocalibrate`) with the images of one
   camera sharing their intrinsics (or each image its own), the upgrade PᵢH, H⁻¹X to metric, and the
   critical-motion warnings;
5. the metric model handed to the calibrated mapper's machinery (:mod:`photogram.sfm.incremental`):
   self-calibrating BA with focal length, principal point and distortion freed per
   :class:`~photogram.sfm.incremental.MapperOptions`, filtering, registration of any image the
   projective stage left out, retriangulation and the final BA.

When the upgrade fails (no plausible absolute dual quadric, a metric result with implausible
intrinsics, too few images registered), the route falls back to the calibrated mapper seeded with the
cameras' EXIF or default focal lengths and self-calibrating BA (COLMAP's approach), and says so.
"""

from __future__ import annotations

import dataclasses
import itertools
import logging
import warnings
from dataclasses import dataclass, field

import numpy as np

from photogram.ba.projective import ProjectiveBundleProblem, projective_bundle_adjust
from photogram.ba.solver import BundleOptions
from photogram.camera import Camera, camera_model
from photogram.geometry.autocalibration import (
    AutoCalibrationError,
    AutoCalibrationOptions,
    autocalibrate,
    critical_motion_warnings,
    upgrade_to_metric,
)
from photogram.geometry.epipolar import sampson_distance
from photogram.geometry.homography import homography_transfer_error
from photogram.geometry.projective import (
    canonical_cameras,
    estimate_projective_camera,
    homogeneous_normalization,
    image_normalization,
    normalize_points,
    project_homogeneous,
    triangulate_projective,
)
from photogram.geometry.relative_pose import RelativePoseOptions, estimate_relative_pose
from photogram.robust.losses import RobustLoss
from photogram.robust.ransac import RansacOptions
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.incremental import MapperOptions, MappingReport, incremental_mapping
from photogram.sfm.mapper import IncrementalMapper
from photogram.sfm.tracks import Tracks, build_tracks

logger = logging.getLogger(__name__)

#: verified pairs whose inliers enter the tracks without an F (a homography explains them)
_H_CONFIGS = (TwoViewConfiguration.PLANAR, TwoViewConfiguration.PANORAMIC, TwoViewConfiguration.PLANAR_OR_PANORAMIC)


class CriticalMotionWarning(UserWarning):
    """The camera motion is (nearly) critical for self-calibration: the intrinsics may be wrong."""


class UncalibratedReconstructionError(RuntimeError):
    """The projective route cannot produce a metric model (the reason is the message)."""


@dataclass(frozen=True)
class UncalibratedOptions:
    """Options of :func:`uncalibrated_mapping`.

    Attributes:
        f_max_error_px: Sampson distance to a pair's F below which a raw match is an inlier.
        init_min_num_inliers: F inliers an initial pair needs.
        init_max_h_inlier_ratios: an initial pair must not be explained by its homography: the
            share of F inliers that H transfers within ``f_max_error_px`` must stay below these
            bounds, tried in turn.
        resection_max_error_px: RANSAC threshold of the projective resection.
        resection_min_num_inliers, resection_min_inlier_ratio: to accept a registration.
        max_reproj_error_px: observations above this are dropped (triangulation and filtering).
        ba_loss: robust loss of the projective bundle adjustments (scale in pixels).
        ba_intermediate_iterations, ba_max_iterations: LM iterations of the projective BAs during
            growth and of the final one.
        global_ba_growth: with more than ``small_model_images`` images, the projective BA runs when
            the model has grown by this fraction (every registration below).
        small_model_images: see ``global_ba_growth``.
        intrinsics: "camera": images of one camera id share their intrinsics; "image": each image has
            its own (varying focal length).
        camera_model: model of the metric cameras (COLMAP name; distortion starts at 0); None: the
            model of each input camera (the features stage's ``camera_model``).
        autocalibration: options of the metric upgrade.
        metric: options of the metric stage (self-calibrating BA groups, filtering, registration of
            left-over images); also the options of the fallback.
        fallback: when the upgrade fails, run the calibrated mapper from the cameras' EXIF/default
            focal lengths instead of raising.
    """

    f_max_error_px: float = 4.0
    init_min_num_inliers: int = 100
    init_max_h_inlier_ratios: tuple[float, ...] = (0.7, 0.8, 0.9)
    resection_max_error_px: float = 8.0
    resection_min_num_inliers: int = 30
    resection_min_inlier_ratio: float = 0.25
    max_reproj_error_px: float = 4.0
    ba_loss: RobustLoss = field(default_factory=lambda: RobustLoss("cauchy", 1.0))
    ba_intermediate_iterations: int = 15
    ba_max_iterations: int = 50
    global_ba_growth: float = 0.1
    small_model_images: int = 30
    intrinsics: str = "camera"
    camera_model: str | None = None
    autocalibration: AutoCalibrationOptions = field(default_factory=AutoCalibrationOptions)
    metric: MapperOptions = field(default_factory=MapperOptions)
    fallback: bool = True

    def __post_init__(self) -> None:
        if self.intrinsics not in ("camera", "image"):
            raise ValueError(f"UncalibratedOptions.intrinsics must be 'camera' or 'image', got {self.intrinsics!r}")
        if self.camera_model is not None:
            camera_model(self.camera_model)  # raises on an unknown model


@dataclass
class UncalibratedReport(MappingReport):
    """What the uncalibrated route did, stage by stage.

    Attributes (besides :class:`~photogram.sfm.incremental.MappingReport`'s):
        route: "projective" (projective → metric) or "fallback" (EXIF/default focal prior).
        projective: the projective stage: initial pair, images, points, observations, RMS
            reprojection error (px).
        autocalibration: inlier views, whether principal points were estimated, algebraic RMS, notes.
        intrinsics: per camera id, the K the upgrade gave ("upgrade": fx, fy, cx, cy) and the final
            camera ("final": model and params).
        warnings: critical-motion and other warnings.
        fallback_reason: why the projective route was abandoned, or None.
    """

    route: str = "projective"
    projective: dict = field(default_factory=dict)
    autocalibration: dict = field(default_factory=dict)
    intrinsics: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    fallback_reason: str | None = None

    def summary(self) -> dict:
        """The report as plain JSON-compatible data."""
        return {"route": self.route, "projective": self.projective, "autocalibration": self.autocalibration,
                "intrinsics": {str(k): v for k, v in self.intrinsics.items()}, "warnings": list(self.warnings),
                "fallback_reason": self.fallback_reason}

    def lines(self) -> list[str]:
        """Human-readable lines: projective stage, recovered K per camera, warnings, fallback."""
        out = []
        if self.fallback_reason:
            out.append(f"uncalibrated route failed ({self.fallback_reason}); fell back to the EXIF/default focal "
                       "prior with self-calibrating bundle adjustment")
        p = self.projective
        if p:
            out.append(f"projective stage: {p.get('images', 0)} images, {p.get('points', 0)} points, "
                       f"RMS reprojection error {p.get('rms_reprojection_error_px', float('nan')):.3f} px "
                       f"(initial pair {p.get('initial_pair')})")
        a = self.autocalibration
        if a:
            out.append(f"auto-calibration: {a.get('inlier_views')}/{a.get('views')} views consistent, principal "
                       f"point {'estimated' if a.get('principal_point_free') else 'at the image centre'}, "
                       f"algebraic RMS {a.get('algebraic_rms', float('nan')):.2g}")
            if "max_skew" in a:
                out.append(f"  upgraded cameras by RQ: |skew|/f ≤ {a['max_skew']:.2g}, |aspect − 1| ≤ "
                           f"{a['max_aspect_deviation']:.2g}, {100 * a['fraction_in_front']:.1f} % of the points in "
                           "front")
            out.extend(f"  note: {n}" for n in a.get("notes", []))
        for camera_id, k in sorted(self.intrinsics.items()):
            up = k.get("upgrade")
            final = k.get("final")
            text = f"camera {camera_id}:"
            if up:
                text += f" upgrade f={0.5 * (up[0] + up[1]):.2f} c=({up[2]:.2f}, {up[3]:.2f})"
            if final:
                text += f"; final {final['model']} " + " ".join(f"{v:.6g}" for v in final["params"])
            out.append(text)
        out.extend(f"warning: {w}" for w in self.warnings)
        return out


# ------------------------------------------------------------------------------------------------
# Pair inliers and tracks
# ------------------------------------------------------------------------------------------------

@dataclass
class _Pair:
    F: np.ndarray | None
    inliers: np.ndarray  # (K, 2) keypoint indices
    h_ratio: float


def _pair_inliers(images: dict[int, Image], geometries: dict[tuple[int, int], TwoViewGeometry],
                  matches: dict[tuple[int, int], np.ndarray] | None, max_error: float) -> dict[tuple[int, int], _Pair]:
    """F inliers of every pair with an F (from the raw matches when given), the H-explained share of
    them; pairs verified by a homography only keep their inliers (for tracks) without an F."""
    out = {}
    for (id1, id2), g in geometries.items():
        if id1 not in images or id2 not in images:
            continue
        kp1, kp2 = images[id1].keypoints, images[id2].keypoints
        if g.F is not None and g.config not in _H_CONFIGS and g.config != TwoViewConfiguration.DEGENERATE:
            m = matches.get((id1, id2)) if matches is not None else None
            m = g.inlier_matches if m is None or len(m) == 0 else np.asarray(m, dtype=np.int64).reshape(-1, 2)
            if len(m) == 0:
                continue
            x1, x2 = kp1[m[:, 0]], kp2[m[:, 1]]
            inl = sampson_distance(g.F, x1, x2) < max_error
            m = m[inl]
            h_ratio = 1.0
            if g.H is not None and len(m):
                h_ratio = float(np.mean(homography_transfer_error(g.H, kp1[m[:, 0]], kp2[m[:, 1]]) < max_error))
            out[(id1, id2)] = _Pair(g.F, m, h_ratio)
        elif g.config in _H_CONFIGS and g.num_inliers:
            out[(id1, id2)] = _Pair(None, g.inlier_matches, 1.0)
    return out


# ------------------------------------------------------------------------------------------------
# The projective model
# ------------------------------------------------------------------------------------------------

class _ProjectiveModel:
    """A growing projective reconstruction in normalised image coordinates.

    Cameras are kept in registration order (the first two fix the gauge of the BA); points are unit
    homogeneous 4-vectors, one per triangulated track; observations are flat arrays."""

    def __init__(self, images: dict[int, Image], tracks: Tracks, sizes: dict[int, tuple[int, int]]) -> None:
        self.tracks = tracks
        self.image_ids = [int(i) for i in tracks.image_ids]
        self.index_of = {i: k for k, i in enumerate(self.image_ids)}
        self.T = {i: image_normalization(*sizes[i]) for i in self.image_ids}
        self.scale = {i: 1.0 / self.T[i][0, 0] for i in self.image_ids}
        self.xn = {i: images[i].keypoints @ self.T[i][:2, :2].T + self.T[i][:2, 2] for i in self.image_ids}
        self.order: list[int] = []  # registered image ids
        self.P: dict[int, np.ndarray] = {}
        self.X = np.zeros((0, 4))
        self.point_track = np.zeros(0, dtype=np.int64)
        self.track_point = np.full(tracks.num_tracks, -1, dtype=np.int64)
        self.obs_image = np.zeros(0, dtype=np.int64)  # image id
        self.obs_point = np.zeros(0, dtype=np.int64)
        self.obs_kp = np.zeros(0, dtype=np.int64)

    def image_tracks(self, image_id: int) -> np.ndarray:
        k = self.index_of[image_id]
        return self.tracks.track_of[self.tracks.keypoint_offset[k]:self.tracks.keypoint_offset[k + 1]]

    def visible(self, image_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(keypoints, point indices) of the image's keypoints whose track has a point."""
        t = self.image_tracks(image_id)
        kps = np.flatnonzero(t >= 0)
        pts = self.track_point[t[kps]]
        keep = pts >= 0
        return kps[keep], pts[keep]

    def errors(self) -> np.ndarray:
        """(M,) reprojection errors in pixels of all observations."""
        if len(self.obs_image) == 0:
            return np.zeros(0)
        P = np.stack([self.P[int(i)] for i in self.obs_image])
        s = np.array([self.scale[int(i)] for i in self.obs_image])
        with np.errstate(invalid="ignore"):
            return s * np.linalg.norm(project_homogeneous(P, self.X[self.obs_point]) - self._observed(), axis=1)

    def _observed(self) -> np.ndarray:
        out = np.empty((len(self.obs_image), 2))
        for i in np.unique(self.obs_image):
            sel = self.obs_image == i
            out[sel] = self.xn[int(i)][self.obs_kp[sel]]
        return out

    def add_observations(self, image_id: int, kps: np.ndarray, pts: np.ndarray) -> None:
        self.obs_image = np.concatenate([self.obs_image, np.full(len(kps), image_id, dtype=np.int64)])
        self.obs_point = np.concatenate([self.obs_point, pts.astype(np.int64)])
        self.obs_kp = np.concatenate([self.obs_kp, kps.astype(np.int64)])

    def keep_observations(self, keep: np.ndarray) -> None:
        """Drop observations (mask False), then the points left with fewer than 2 (their tracks can be
        triangulated again) and renumber."""
        self.obs_image, self.obs_point, self.obs_kp = self.obs_image[keep], self.obs_point[keep], self.obs_kp[keep]
        counts = np.bincount(self.obs_point, minlength=len(self.X))
        alive = counts >= 2
        new_index = np.cumsum(alive) - 1
        self.track_point[:] = -1
        self.track_point[self.point_track[alive]] = new_index[alive]
        obs_keep = alive[self.obs_point]
        self.obs_image, self.obs_point, self.obs_kp = (self.obs_image[obs_keep], new_index[self.obs_point[obs_keep]],
                                                       self.obs_kp[obs_keep])
        self.X, self.point_track = self.X[alive], self.point_track[alive]

    def reframe(self) -> None:
        """Change the projective frame so the points are isotropic in R⁴ (conditioning of the DLT)."""
        if len(self.X) < 4:
            return
        U = homogeneous_normalization(self.X)
        self.X = normalize_points(self.X @ U.T)
        Uinv = np.linalg.inv(U)
        for i in self.order:
            P = self.P[i] @ Uinv
            self.P[i] = P / np.linalg.norm(P)

    def triangulate(self, track_ids: np.ndarray, max_error_px: float) -> int:
        """Triangulate tracks without a point from their observations in the registered images; keep
        the observations within ``max_error_px`` and points with ≥ 2 of them. Returns points added."""
        track_ids = np.asarray(track_ids, dtype=np.int64)
        track_ids = track_ids[self.track_point[track_ids] < 0]
        if len(track_ids) == 0 or len(self.order) < 2:
            return 0
        tr = self.tracks
        slot = np.full(len(self.image_ids), -1, dtype=np.int64)
        for s, i in enumerate(self.order):
            slot[self.index_of[i]] = s
        lengths = tr.track_ptr[track_ids + 1] - tr.track_ptr[track_ids]
        row = np.repeat(np.arange(len(track_ids)), lengths)
        nodes = tr.track_nodes[np.concatenate([np.arange(tr.track_ptr[t], tr.track_ptr[t + 1]) for t in track_ids])]
        image_index, kp = tr.split(nodes)
        s = slot[image_index]
        reg = s >= 0
        row, image_index, kp, s = row[reg], image_index[reg], kp[reg], s[reg]
        V = len(self.order)
        x = np.full((len(track_ids), V, 2), np.nan)
        kp_of = np.full((len(track_ids), V), -1, dtype=np.int64)
        for v, i in enumerate(self.order):
            sel = s == v
            x[row[sel], v] = self.xn[i][kp[sel]]
            kp_of[row[sel], v] = kp[sel]
        seen = np.isfinite(x[:, :, 0])
        enough = seen.sum(axis=1) >= 2
        if not enough.any():
            return 0
        track_ids, x, kp_of, seen = track_ids[enough], x[enough], kp_of[enough], seen[enough]
        P = np.stack([self.P[i] for i in self.order])
        X = triangulate_projective(P, x)
        err = np.full(seen.shape, np.inf)
        for v, i in enumerate(self.order):
            sel = seen[:, v] & np.all(np.isfinite(X), axis=1)
            if sel.any():
                with np.errstate(invalid="ignore"):
                    err[sel, v] = self.scale[i] * np.linalg.norm(project_homogeneous(P[v], X[sel]) - x[sel, v], axis=1)
        good = seen & (err <= max_error_px)
        ok = good.sum(axis=1) >= 2
        if not ok.any():
            return 0
        first = len(self.X)
        self.X = np.vstack([self.X, X[ok]])
        self.point_track = np.concatenate([self.point_track, track_ids[ok]])
        self.track_point[track_ids[ok]] = np.arange(first, len(self.X))
        rows, views = np.nonzero(good[ok])
        ids = np.array(self.order, dtype=np.int64)[views]
        self.obs_image = np.concatenate([self.obs_image, ids])
        self.obs_point = np.concatenate([self.obs_point, first + rows])
        self.obs_kp = np.concatenate([self.obs_kp, kp_of[np.flatnonzero(ok)[rows], views]])
        return int(ok.sum())

    def adjust(self, loss: RobustLoss, iterations: int) -> None:
        if len(self.X) == 0 or len(self.order) < 2:
            return
        index = {i: k for k, i in enumerate(self.order)}
        img = np.array([index[int(i)] for i in self.obs_image], dtype=np.int64)
        problem = ProjectiveBundleProblem(np.stack([self.P[i] for i in self.order]), self.X, img, self.obs_point,
                                          self._observed(), np.array([self.scale[i] for i in self.order]),
                                          gauge=(0, 1))
        summary = projective_bundle_adjust(problem, BundleOptions(loss=loss, max_iterations=iterations))
        logger.debug("projective %s", summary)
        for k, i in enumerate(self.order):
            self.P[i] = problem.cameras[k]
        self.X = problem.points

    def filter(self, max_error_px: float) -> None:
        self.keep_observations(self.errors() <= max_error_px)


def _initial_pairs(pairs: dict[tuple[int, int], _Pair], options: UncalibratedOptions, tried: set):
    usable = [(p, g) for p, g in pairs.items() if g.F is not None and len(g.inliers) >= options.init_min_num_inliers]
    seen = set()
    for bound in options.init_max_h_inlier_ratios:
        good = [(p, g) for p, g in usable if g.h_ratio <= bound and p not in seen and p not in tried]
        for p, _ in sorted(good, key=lambda item: -len(item[1].inliers)):
            seen.add(p)
            yield p


def _initialize(model: _ProjectiveModel, pair: tuple[int, int], F: np.ndarray, options: UncalibratedOptions) -> bool:
    id1, id2 = pair
    Fn = np.linalg.solve(model.T[id2].T, F) @ np.linalg.inv(model.T[id1])  # x2nᵀ Fn x1n = 0
    try:
        P1, P2 = canonical_cameras(Fn)
    except ValueError:
        return False
    model.order, model.P = [id1, id2], {id1: P1, id2: P2}
    t1, t2 = model.image_tracks(id1), model.image_tracks(id2)
    common = np.intersect1d(t1[t1 >= 0], t2[t2 >= 0])
    model.triangulate(common, options.max_reproj_error_px)
    minimum = options.init_min_num_inliers // 2
    if len(model.X) < minimum:
        return False
    model.reframe()
    model.adjust(options.ba_loss, options.ba_intermediate_iterations)
    model.filter(options.max_reproj_error_px)
    return len(model.X) >= minimum


def _register(model: _ProjectiveModel, image_id: int, options: UncalibratedOptions, rng: np.random.Generator) -> bool:
    kps, pts = model.visible(image_id)
    if len(kps) < options.resection_min_num_inliers:
        return False
    result = estimate_projective_camera(model.xn[image_id][kps], model.X[pts],
                                        RansacOptions(max_error=options.resection_max_error_px, min_iterations=100),
                                        rng, error_scale=model.scale[image_id])
    if (not result.success or result.num_inliers < options.resection_min_num_inliers
            or result.num_inliers < options.resection_min_inlier_ratio * len(kps)):
        logger.info("projective: image %d not registered: %d of %d correspondences are inliers", image_id,
                    result.num_inliers, len(kps))
        return False
    model.order.append(image_id)
    model.P[image_id] = result.P
    model.add_observations(image_id, kps[result.inlier_mask], pts[result.inlier_mask])
    logger.info("projective: registered image %d with %d inliers", image_id, result.num_inliers)
    return True


def _grow_projective(model: _ProjectiveModel, options: UncalibratedOptions, rng: np.random.Generator) -> None:
    failed: set[int] = set()
    adjusted = len(model.order)
    while True:
        candidates = [i for i in model.image_ids if i not in model.P and i not in failed]
        if not candidates:
            break
        scores = {i: len(model.visible(i)[0]) for i in candidates}
        image_id = max(candidates, key=lambda i: (scores[i], -i))
        if scores[image_id] < options.resection_min_num_inliers:
            break
        if not _register(model, image_id, options, rng):
            failed.add(image_id)
            continue
        failed.clear()
        t = model.image_tracks(image_id)
        model.triangulate(np.unique(t[t >= 0]), options.max_reproj_error_px)
        size = len(model.order)
        if size <= options.small_model_images or size >= adjusted * (1.0 + options.global_ba_growth):
            model.adjust(options.ba_loss, options.ba_intermediate_iterations)
            model.filter(options.max_reproj_error_px)
            adjusted = size
    model.triangulate(np.flatnonzero(model.track_point < 0), options.max_reproj_error_px)
    model.adjust(options.ba_loss, options.ba_max_iterations)
    model.filter(options.max_reproj_error_px)


def projective_reconstruction(images: dict[int, Image], sizes: dict[int, tuple[int, int]],
                              pairs: dict[tuple[int, int], _Pair], options: UncalibratedOptions,
                              rng: np.random.Generator) -> tuple[_ProjectiveModel, tuple[int, int]]:
    """The projective incremental reconstruction (steps 2–3 of the module docstring)."""
    image_ids = np.array(sorted(images), dtype=np.int64)
    tracks = build_tracks(image_ids, np.array([len(images[int(i)].keypoints) for i in image_ids]),
                          {p: g.inliers for p, g in pairs.items() if len(g.inliers)})
    tried: set = set()
    for pair in _initial_pairs(pairs, options, tried):
        tried.add(pair)
        model = _ProjectiveModel(images, tracks, sizes)
        if _initialize(model, pair, pairs[pair].F, options):
            logger.info("projective: initialised from images %d and %d with %d points", *pair, len(model.X))
            _grow_projective(model, options, rng)
            return model, pair
        logger.info("projective: initial pair %s rejected", pair)
    raise UncalibratedReconstructionError(
        f"no image pair has a fundamental matrix with at least {options.init_min_num_inliers} inliers that a "
        "homography does not explain (the projective reconstruction needs one to start)")


# ------------------------------------------------------------------------------------------------
# The whole route
# ------------------------------------------------------------------------------------------------

def uncalibrated_mapping(cameras: dict[int, Camera], images: dict[int, Image],
                         geometries: dict[tuple[int, int], TwoViewGeometry], options: UncalibratedOptions | None = None,
                         rng: np.random.Generator | None = None,
                         matches: dict[tuple[int, int], np.ndarray] | None = None
                         ) -> tuple[list[Reconstruction], UncalibratedReport]:
    """Reconstruct without known intrinsics: projective SfM, auto-calibration, self-calibrating BA.

    Args:
        cameras: camera id -> camera; only the image sizes are used by the projective route (the
            parameters, e.g. a guessed focal length, are ignored), and the fallback starts from them.
        images: image id -> :class:`Image` with keypoints in pixels (poses ignored).
        geometries: verified pairs (id1 < id2) with F and inlier matches.
        options: :class:`UncalibratedOptions`.
        rng: seeded generator (default seed 0).
        matches: raw matches of each pair; when given, the pair inliers are re-selected from them by
            the Sampson distance to F.
    Returns:
        (models, largest first (at most one from the projective route); :class:`UncalibratedReport`).
    Raises:
        AutoCalibrationError: fewer than 3 images (the metric upgrade needs at least three views).
        UncalibratedReconstructionError: the route failed and ``options.fallback`` is off.
    """
    options = options or UncalibratedOptions()
    rng = rng if rng is not None else np.random.default_rng(0)
    if len(images) < 3:
        raise AutoCalibrationError(
            f"uncalibrated reconstruction needs at least 3 images, got {len(images)}: with unknown intrinsics, "
            "auto-calibration needs three views (two views determine the reconstruction only up to a projective "
            "transformation); give the intrinsics (--camera) or use --intrinsics exif")
    try:
        return _projective_route(cameras, images, geometries, options, rng, matches)
    except (AutoCalibrationError, UncalibratedReconstructionError) as err:
        if not options.fallback:
            if isinstance(err, UncalibratedReconstructionError):
                raise
            raise UncalibratedReconstructionError(str(err)) from err
        reason = str(err)
    logger.warning("uncalibrated reconstruction failed: %s; falling back to the EXIF/default focal prior with "
                   "self-calibrating bundle adjustment", reason)
    metric = dataclasses.replace(options.metric, refine_focal=True, refine_extra=True)
    calibrated = _calibrated_geometries(cameras, images, geometries, matches, options, rng)
    models, base = incremental_mapping(cameras, images, calibrated, metric, rng)
    report = UncalibratedReport(base.registered, base.unregistered_reasons, route="fallback", fallback_reason=reason)
    for camera_id in sorted({images[i].camera_id for rec in models[:1] for i in rec.registered_image_ids()}):
        cam = models[0].cameras[camera_id]
        report.intrinsics[camera_id] = {"final": {"model": cam.model, "params": [float(v) for v in cam.params]}}
    return models, report


def _calibrated_geometries(cameras, images, geometries, matches, options: UncalibratedOptions,
                           rng: np.random.Generator) -> dict[tuple[int, int], TwoViewGeometry]:
    """The pairs for the fallback's calibrated mapper: the verified geometries, with a relative pose
    estimated from the cameras' (EXIF or default) intrinsics for the pairs that have only an F (the
    calibrated mapper starts from a relative pose, as COLMAP re-estimates one for its initial pair)."""
    out = dict(geometries)
    for pair, p in _pair_inliers(images, geometries, matches, options.f_max_error_px).items():
        g = geometries[pair]
        if g.cam2_from_cam1 is not None or p.F is None or len(p.inliers) < options.init_min_num_inliers:
            continue
        im1, im2 = images[pair[0]], images[pair[1]]
        result = estimate_relative_pose(im1.keypoints[p.inliers[:, 0]], im2.keypoints[p.inliers[:, 1]],
                                        cameras[im1.camera_id], cameras[im2.camera_id],
                                        RelativePoseOptions(ransac=RansacOptions(max_error=options.f_max_error_px)),
                                        rng)
        if result.success and result.num_inliers >= options.init_min_num_inliers:
            out[pair] = TwoViewGeometry(config=TwoViewConfiguration.CALIBRATED,
                                        inlier_matches=p.inliers[result.inlier_mask], E=result.essential_matrix, F=p.F,
                                        H=g.H, cam2_from_cam1=result.cam2_from_cam1)
    return out


def _projective_route(cameras, images, geometries, options: UncalibratedOptions, rng, matches):
    sizes = {i: (cameras[im.camera_id].width, cameras[im.camera_id].height) for i, im in images.items()}
    pairs = _pair_inliers(images, geometries, matches, options.f_max_error_px)
    model, init_pair = projective_reconstruction(images, sizes, pairs, options, rng)
    registered = list(model.order)
    errors = model.errors()
    report = UncalibratedReport()
    report.projective = {"initial_pair": list(init_pair), "images": len(registered), "points": len(model.X),
                         "observations": len(model.obs_image),
                         "rms_reprojection_error_px": float(np.sqrt(np.mean(errors**2))) if len(errors) else 0.0}
    logger.info("projective reconstruction: %d images, %d points, RMS reprojection error %.3f px", len(registered),
                len(model.X), report.projective["rms_reprojection_error_px"])

    # auto-calibration (pixel-coordinate cameras)
    P_pixels = np.stack([np.linalg.solve(model.T[i], model.P[i]) for i in registered])
    group_key = [images[i].camera_id if options.intrinsics == "camera" else i for i in registered]
    calib = autocalibrate(P_pixels, np.array([sizes[i] for i in registered]), np.array(group_key),
                          options.autocalibration, rng)
    report.autocalibration = {"views": len(registered), "inlier_views": int(calib.inlier_mask.sum()),
                              "principal_point_free": calib.principal_point_free,
                              "algebraic_rms": calib.algebraic_rms, "notes": list(calib.notes)}
    index = {i: k for k, i in enumerate(registered)}
    img = np.array([index[int(i)] for i in model.obs_image], dtype=np.int64)
    upgrade = upgrade_to_metric(P_pixels, model.X, calib.H, calib.calibration_matrices, img, model.obs_point)
    if upgrade.fraction_in_front < 0.5:
        raise UncalibratedReconstructionError(
            f"after the metric upgrade only {100 * upgrade.fraction_in_front:.0f} % of the points are in front of "
            "their cameras")
    Kd = upgrade.decomposed  # each upgraded camera's own K (RQ): zero skew and unit aspect ratio are the test
    report.autocalibration.update(
        max_skew=float(np.max(np.abs(Kd[:, 0, 1]) / Kd[:, 0, 0])),
        max_aspect_deviation=float(np.max(np.abs(Kd[:, 1, 1] / Kd[:, 0, 0] - 1.0))),
        fraction_in_front=upgrade.fraction_in_front)
    varying = len(set(group_key)) > 1
    found = critical_motion_warnings(upgrade.cams_from_world, upgrade.points[upgrade.in_front], varying)
    for text in found:
        logger.warning(text)
        warnings.warn(text, CriticalMotionWarning, stacklevel=3)
    report.warnings.extend(found)

    # the metric model, handed to the calibrated mapper's machinery; a metric camera per group
    def key_of(image_id: int) -> int:
        return images[image_id].camera_id if options.intrinsics == "camera" else image_id

    group_K: dict[int, np.ndarray] = {}
    for k, key in enumerate(group_key):
        group_K.setdefault(key, calib.calibration_matrices[k])
        report.intrinsics[key] = {"upgrade": [float(v) for v in calib.calibration_matrices[k][[0, 1, 0, 1],
                                                                                               [0, 1, 2, 2]]]}
    median_K = np.median(np.stack(list(group_K.values())), axis=0)
    metric_cameras = {}
    for image_id in images:
        key = key_of(image_id)
        if key not in metric_cameras:
            cls = camera_model(options.camera_model or cameras[images[image_id].camera_id].model)
            K = group_K.get(key, median_K)
            f = 0.5 * (K[0, 0] + K[1, 1])
            metric_cameras[key] = Camera(cls.name, *sizes[image_id], cls.params_from_intrinsics(f, f, K[0, 2], K[1, 2]))
    metric_images = {i: dataclasses.replace(im, camera_id=key_of(i)) for i, im in images.items()}
    mapper = IncrementalMapper(metric_cameras, metric_images, model.tracks, options.metric)
    for k, image_id in enumerate(registered):
        mapper.rec.images[image_id].cam_from_world = upgrade.cams_from_world[k]
    _add_metric_points(mapper, model, upgrade, img, options.metric.max_reproj_error_px)
    logger.info("metric upgrade: %d of %d points in front of their cameras and within %.1f px",
                len(mapper.rec.points3d), len(model.X), options.metric.max_reproj_error_px)
    if len(mapper.rec.points3d) < 10:
        raise UncalibratedReconstructionError(f"after the metric upgrade only {len(mapper.rec.points3d)} points "
                                              "reproject well")
    mapper.order = list(registered)
    mapper.initial_pair = tuple(registered[:2])
    mapper.adjust_global()
    mapper.filter()
    mapper.grow(set(images), rng)
    rec = mapper.rec
    _check_metric(rec, options)
    for camera_id, cam in rec.cameras.items():
        report.intrinsics.setdefault(camera_id, {})["final"] = {"model": cam.model,
                                                                "params": [float(v) for v in cam.params]}
    registered_ids = rec.registered_image_ids()
    for image_id in registered_ids:
        report.registered[image_id] = 0
    connected = {i for p, g in pairs.items() if len(g.inliers) for i in p}
    for image_id in images:
        if image_id not in report.registered:
            report.unregistered_reasons[image_id] = ("no verified image pair" if image_id not in connected
                                                     else "not enough 2D-3D correspondences to register")
    return [rec], report


def _add_metric_points(mapper: IncrementalMapper, model: _ProjectiveModel, upgrade, img: np.ndarray,
                       max_error_px: float) -> None:
    """Points of the upgraded model in front of their cameras, with the observations that reproject
    within ``max_error_px`` through the metric cameras (at least two)."""
    rec = mapper.rec
    registered = model.order
    errors = np.full(len(img), np.inf)
    for k, image_id in enumerate(registered):
        sel = img == k
        if not sel.any():
            continue
        cam = rec.cameras[rec.images[image_id].camera_id]
        pc = upgrade.cams_from_world[k].apply(np.nan_to_num(upgrade.points[model.obs_point[sel]]))
        with np.errstate(invalid="ignore", divide="ignore"):
            proj = cam.img_from_cam(pc)
        pix = rec.images[image_id].keypoints[model.obs_kp[sel]]
        e = np.linalg.norm(proj - pix, axis=1)
        errors[sel] = np.where(pc[:, 2] > 0, e, np.inf)
    good = upgrade.in_front[model.obs_point] & (errors <= max_error_px)
    order = np.argsort(model.obs_point[good], kind="stable")
    pts, ims, kps = model.obs_point[good][order], model.obs_image[good][order], model.obs_kp[good][order]
    bounds = np.flatnonzero(np.diff(np.concatenate([[-1], pts, [len(model.X)]])))
    for a, b in itertools.pairwise(bounds):
        if b - a >= 2:
            p = int(pts[a])
            mapper.add_point_from_track(int(model.point_track[p]), upgrade.points[p], ims[a:b], kps[a:b])


def _check_metric(rec: Reconstruction, options: UncalibratedOptions) -> None:
    """Raise when the metric result is not plausible (then the route falls back)."""
    if len(rec.registered_image_ids()) < 3:
        raise UncalibratedReconstructionError(f"the metric model kept only {len(rec.registered_image_ids())} images")
    ac = options.autocalibration
    for camera_id, cam in rec.cameras.items():
        unit = 0.5 * (cam.width + cam.height)
        f = cam.focal_length / unit
        if not ac.min_focal <= f <= ac.max_focal:
            raise UncalibratedReconstructionError(f"camera {camera_id}: the self-calibrated focal length "
                                                  f"{cam.focal_length:.1f} px is implausible")


INTRINSICS_CHOICES = ("auto", "unknown", "exif")


def choose_intrinsics_route(intrinsics: str, has_camera_file: bool, has_exif_focal: bool, num_images: int) -> str:
    """Which mapping route a reconstruction takes.

    Args:
        intrinsics: "unknown" (projective → metric, :func:`uncalibrated_mapping`), "exif" (the
            calibrated mapper from the EXIF focal length, or COLMAP's default guess, with
            self-calibrating BA) or "auto" (by what the images carry: a camera file gives "known",
            EXIF focal lengths on every camera "exif", else "unknown" from 3 images on).
        has_camera_file: the intrinsics were given (``--camera``).
        has_exif_focal: every camera has a focal length from EXIF.
        num_images: images in the workspace.
    Returns:
        "known", "exif" or "unknown".
    """
    if intrinsics not in INTRINSICS_CHOICES:
        raise ValueError(f"--intrinsics must be one of {', '.join(INTRINSICS_CHOICES)}, got {intrinsics!r}")
    if has_camera_file:
        if intrinsics != "auto":
            raise ValueError(f"--intrinsics {intrinsics} contradicts --camera, which gives the intrinsics; drop one")
        return "known"
    if intrinsics != "auto":
        return intrinsics
    if has_exif_focal:
        return "exif"
    return "unknown" if num_images >= 3 else "exif"


def uncalibrated_mapper(matches: dict[tuple[int, int], np.ndarray] | None = None,
                        options: UncalibratedOptions | None = None, rng: np.random.Generator | None = None):
    """A mapper with :func:`~photogram.sfm.incremental.incremental_mapping`'s signature
    ``(cameras, images, geometries, mapper_options) -> (models, report)`` that runs
    :func:`uncalibrated_mapping`; ``mapper_options`` (when given) become the metric stage's options."""

    def mapper(cameras, images, geometries, mapper_options: MapperOptions | None = None):
        opts = options or UncalibratedOptions()
        if mapper_options is not None:
            opts = dataclasses.replace(opts, metric=mapper_options)
        return uncalibrated_mapping(cameras, images, geometries, opts, rng, matches)

    return mapper


__all__ = [
    "INTRINSICS_CHOICES",
    "CriticalMotionWarning",
    "UncalibratedOptions",
    "UncalibratedReconstructionError",
    "UncalibratedReport",
    "choose_intrinsics_route",
    "projective_reconstruction",
    "uncalibrated_mapper",
    "uncalibrated_mapping",
]
