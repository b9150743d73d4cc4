"""The incremental mapper: one growing model and the steps that grow it (COLMAP's ``IncrementalMapper``).

Schönberger & Frahm, "Structure-from-Motion Revisited", CVPR 2016. :class:`IncrementalMapper` holds one
:class:`~photogram.scene.reconstruction.Reconstruction` and its link to the tracks, and exposes the steps
as public methods: :meth:`~IncrementalMapper.initialize` from a verified pair, rank the next images
(:meth:`~IncrementalMapper.rank_next_images`: visible points *and* their spread, COLMAP's visibility
pyramid), :meth:`~IncrementalMapper.register` one (PnP; a weak pose must agree with the image's verified
pairs), :meth:`~IncrementalMapper.triangulate_image`, :meth:`~IncrementalMapper.complete_tracks`,
:meth:`~IncrementalMapper.retriangulate`, local and global adjustment, :meth:`~IncrementalMapper.filter`,
:meth:`~IncrementalMapper.check_registrations` / :meth:`~IncrementalMapper.deregister`, and
:meth:`~IncrementalMapper.merge` of another model sharing images. :meth:`~IncrementalMapper.grow` is the
loop over them; :func:`photogram.sfm.incremental.incremental_mapping` drives models over a whole set.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from photogram.ba.reconstruction import adjust_reconstruction
from photogram.ba.solver import BundleOptions
from photogram.camera import Camera
from photogram.geometry.absolute_pose import estimate_absolute_pose
from photogram.geometry.rigid import Rigid3, Sim3, umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.georef import align_to_priors, priors_apply
from photogram.progress import ProgressBar
from photogram.robust.ransac import RansacOptions
from photogram.scene.reconstruction import INVALID_POINT3D_ID, Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.tracks import Tracks
from photogram.sfm.triangulator import complete_tracks, filter_points, triangulate_tracks

logger = logging.getLogger(__name__)

__all__ = ["IncrementalMapper", "RegistrationAttempt", "pair_rotations", "visibility_score"]

VISIBILITY_PYRAMID_LEVELS = 6  # COLMAP's IncrementalMapper default


@dataclass
class RegistrationAttempt:
    """The outcome of one registration attempt of an image (the report shows the best one).

    Attributes:
        image_id: the image.
        success: registered.
        correspondences: 2D-3D correspondences tried (visible triangulated points).
        inliers: PnP inliers (0 when RANSAC found nothing).
        pair_disagreement_deg: smallest rotation difference to a verified pair with a registered image
            (NaN without such pairs); pairs_agreeing / pairs: how many of those pairs agree within the
            threshold, of how many.
        reason: why it failed ("" on success).
    """

    image_id: int
    success: bool
    correspondences: int = 0
    inliers: int = 0
    pair_disagreement_deg: float = float("nan")
    pairs_agreeing: int = 0
    pairs: int = 0
    reason: str = ""

    def describe(self) -> str:
        """One line for the report: the reason and the attempt's figures."""
        text = f"{self.reason} ({self.inliers} PnP inliers of {self.correspondences} 2D-3D correspondences"
        if self.pairs:
            text += (f"; pose within {self.pair_disagreement_deg:.1f} deg of its best verified pair, "
                     f"{self.pairs_agreeing} of {self.pairs} pairs agree")
        return text + ")"


def pair_rotations(geometries: dict[tuple[int, int], TwoViewGeometry]) -> dict[int, list[tuple[int, np.ndarray]]]:
    """image id -> [(other id, other_from_image rotation (3, 3))] of the verified pairs with a relative pose
    (calibrated or planar)."""
    out: dict[int, list[tuple[int, np.ndarray]]] = {}
    for (id1, id2), g in geometries.items():
        if (g.num_inliers and g.cam2_from_cam1 is not None
                and g.config in (TwoViewConfiguration.CALIBRATED, TwoViewConfiguration.PLANAR)):
            rotation = g.cam2_from_cam1.rotation
            out.setdefault(id1, []).append((id2, rotation))
            out.setdefault(id2, []).append((id1, rotation.T))
    return out


def visibility_score(pixels: np.ndarray, width: int, height: int, levels: int = VISIBILITY_PYRAMID_LEVELS) -> int:
    """COLMAP's visibility pyramid score of an image's visible points (Schönberger & Frahm 2016 §4.2).

    Level l = 1..levels splits the image into 2^l x 2^l cells; every occupied cell of level l adds
    4^l, so many points spread over the image score higher than as many points in one corner.

    Args:
        pixels: (N, 2) positions of the keypoints that see a triangulated point.
        width, height: the image size in pixels.
    """
    if len(pixels) == 0:
        return 0
    u = np.clip(pixels[:, 0] / max(width, 1), 0.0, 1.0 - 1e-9)
    v = np.clip(pixels[:, 1] / max(height, 1), 0.0, 1.0 - 1e-9)
    score = 0
    for level in range(1, levels + 1):
        dim = 1 << level
        cells = (v * dim).astype(np.int64) * dim + (u * dim).astype(np.int64)
        score += len(np.unique(cells)) * dim * dim
    return int(score)


class IncrementalMapper:
    """One growing reconstruction, its link to the tracks, and the steps that grow it.

    Attributes:
        rec: the model (registered images are those with a pose).
        tracks: the tracks over all images; ``track_point[t]`` the point id of track t (or
            ``INVALID_POINT3D_ID``).
        options: :class:`photogram.sfm.incremental.MapperOptions`.
        order: image ids in the order they were registered.
        priors: position priors of the global adjustments (:class:`photogram.geo.PositionPriors`) or None.
        pair_rotations: :func:`pair_rotations` of the verified pairs (for the weak-pose checks).
        attempts: the best failed registration attempt of each image not registered.
        deregistered: image id -> how many times it was de-registered.
    """

    def __init__(self, cameras: dict[int, Camera], images: dict[int, Image], tracks: Tracks, options,
                 pair_rotations: dict[int, list[tuple[int, np.ndarray]]] | None = None, priors=None) -> None:
        self.rec = Reconstruction()
        for camera_id, camera in cameras.items():
            self.rec.add_camera(camera.copy(), camera_id)
        for image in images.values():
            self.rec.add_image(Image(image.image_id, image.name, image.camera_id, None, image.keypoints.copy()))
        self.tracks = tracks
        self.options = options
        self.index_of = {int(i): k for k, i in enumerate(tracks.image_ids)}
        self.track_point = np.full(tracks.num_tracks, INVALID_POINT3D_ID, dtype=np.int64)
        self.order: list[int] = []
        self.priors = priors
        self.pair_rotations = pair_rotations or {}
        self.attempts: dict[int, RegistrationAttempt] = {}
        self.deregistered: dict[int, int] = {}
        self.initial_pair: tuple[int, int] | None = None
        self.by_pnp: set[int] = set()  # images this mapper registered by PnP (the ones it re-checks)
        self.initial_focal = {int(c): float(camera.focal_length) for c, camera in cameras.items()}
        self.focal_held: str | None = None  # why the focal lengths are held (flat nadir), once they are
        self.attitude_fit = None  # the XMP attitudes against the registered rotations (photogram.attitude)

    # ------------------------------------------------------------------ tracks and points

    def image_tracks(self, image_id: int) -> np.ndarray:
        """(N,) track id of each keypoint of the image (−1 for none)."""
        k = self.index_of[image_id]
        start, stop = self.tracks.keypoint_offset[k], self.tracks.keypoint_offset[k + 1]
        return self.tracks.track_of[start:stop]

    def visible_points(self, image_id: int) -> np.ndarray:
        """(N,) 3D point id seen by each keypoint of the image through its track (−1 for none)."""
        tracks = self.image_tracks(image_id)
        out = np.full(len(tracks), INVALID_POINT3D_ID, dtype=np.int64)
        has = tracks >= 0
        out[has] = self.track_point[tracks[has]]
        return out

    def add_point_from_track(self, track: int, xyz: np.ndarray, image_ids: np.ndarray, keypoints: np.ndarray) -> int:
        pid = self.rec.add_point3d(xyz, image_ids, keypoints)
        self.track_point[track] = pid
        return pid

    def delete_point(self, pid: int) -> None:
        self.rec.delete_point3d(pid)
        self._forget_points(np.array([pid]))

    def _forget_points(self, pids: np.ndarray) -> None:
        if len(pids):
            self.track_point[np.isin(self.track_point, pids)] = INVALID_POINT3D_ID

    def triangulate(self, track_ids: np.ndarray) -> int:
        """Triangulate these tracks (those without a point) from the registered images; returns the
        number of new points."""
        track_ids = np.asarray(track_ids, dtype=np.int64)
        track_ids = track_ids[self.track_point[track_ids] == INVALID_POINT3D_ID]
        new = triangulate_tracks(self.rec, self.tracks, track_ids, self.options.max_reproj_error_px,
                                 self.options.tri_min_angle_deg)
        for k, track in enumerate(new.track_ids):
            a, b = new.ptr[k], new.ptr[k + 1]
            self.add_point_from_track(int(track), new.xyz[k], new.image_ids[a:b], new.keypoints[a:b])
        return len(new)

    def triangulate_image(self, image_id: int) -> int:
        """Triangulate the tracks of the image's keypoints that have no point yet."""
        track_ids = self.image_tracks(image_id)
        track_ids = np.unique(track_ids[track_ids >= 0])
        return self.triangulate(track_ids)

    def retriangulate(self) -> int:
        """Triangulate every track without a point (earlier attempts may have failed on too small an
        angle or an image missing; COLMAP retriangulates under-reconstructed pairs before a global BA)."""
        return self.triangulate(np.flatnonzero(self.track_point == INVALID_POINT3D_ID))

    def complete_tracks(self, image_ids: np.ndarray | None = None) -> int:
        """Link the keypoints of triangulated tracks that now reproject within the threshold
        (:func:`photogram.sfm.triangulator.complete_tracks`); returns the observations added."""
        return complete_tracks(self.rec, self.tracks, self.track_point, self.options.max_reproj_error_px,
                               image_ids)

    # ------------------------------------------------------------------ initialisation

    def initialize(self, pair: tuple[int, int], geometry: TwoViewGeometry) -> bool:
        """Start the model from a verified pair: its relative pose, its triangulated tracks, one
        adjustment. False (and nothing kept) for a pure rotation or too few points."""
        options = self.options
        if geometry.config == TwoViewConfiguration.PANORAMIC or not np.any(geometry.cam2_from_cam1.translation):
            logger.info("initial pair %s rejected: a pure rotation, nothing to triangulate", pair)
            return False
        id1, id2 = pair
        self.rec.images[id1].cam_from_world = Rigid3()
        self.rec.images[id2].cam_from_world = geometry.cam2_from_cam1
        self.order += [id1, id2]
        t1, t2 = self.image_tracks(id1), self.image_tracks(id2)
        m = geometry.inlier_matches
        same = (t1[m[:, 0]] >= 0) & (t1[m[:, 0]] == t2[m[:, 1]])
        self.triangulate(np.unique(t1[m[same, 0]]))
        if len(self.rec.points3d) >= options.init_min_num_inliers // 2:
            self.adjust_global()
            self.filter()
        if len(self.rec.points3d) < options.init_min_num_inliers // 2:
            logger.info("initial pair %s rejected: %d points", pair, len(self.rec.points3d))
            self._reset()
            return False
        self.initial_pair = (id1, id2)
        logger.info("initialised from images %d and %d with %d points", id1, id2, len(self.rec.points3d))
        return True

    def _reset(self) -> None:
        for pid in list(self.rec.points3d):
            self.rec.delete_point3d(pid)
        for image in self.rec.images.values():
            image.cam_from_world = None
        self.track_point[:] = INVALID_POINT3D_ID
        self.order.clear()

    # ------------------------------------------------------------------ registration

    def rank_next_images(self, candidates) -> list[tuple[int, int, int]]:
        """[(image id, visibility score, visible points)] of the candidates, best first: COLMAP's
        visibility pyramid score (:func:`visibility_score`), ties by more visible points, then lower id."""
        ranked = []
        for image_id in candidates:
            pids = self.visible_points(image_id)
            seen = pids >= 0
            count = int(np.count_nonzero(seen))
            if count == 0:
                continue
            image = self.rec.images[image_id]
            camera = self.rec.cameras[image.camera_id]
            ranked.append((image_id, visibility_score(image.keypoints[seen], camera.width, camera.height), count))
        ranked.sort(key=lambda r: (-r[1], -r[2], r[0]))
        return ranked

    def pair_agreement(self, image_id: int, cam_from_world: Rigid3) -> tuple[float, int, int]:
        """(smallest rotation difference in degrees between the relative rotation implied by the pose and
        a verified pair's to a registered image, pairs agreeing within the threshold, such pairs);
        (NaN, 0, 0) without such pairs."""
        angles = []
        for other, other_from_image in self.pair_rotations.get(image_id, ()):
            other_image = self.rec.images.get(other)
            if other_image is None or not other_image.registered or other == image_id:
                continue
            implied = other_image.cam_from_world.rotation @ cam_from_world.rotation.T
            angles.append(float(relative_rotation_error_deg(implied, other_from_image)))
        if not angles:
            return float("nan"), 0, 0
        agreeing = sum(a <= self.options.abs_pose_max_pair_rotation_deg for a in angles)
        return float(min(angles)), int(agreeing), len(angles)

    def register(self, image_id: int, rng: np.random.Generator, visible: np.ndarray | None = None
                 ) -> RegistrationAttempt:
        """Register the image by PnP RANSAC on its visible points (``visible``: (N,) 3D point id per
        keypoint, −1 for none, instead of those its tracks see), and link the inliers.

        A pose is accepted when it is strong (at least ``abs_pose_min_num_inliers`` inliers and
        ``abs_pose_min_inlier_ratio`` of the correspondences) and, when weakly supported (fewer than
        ``abs_pose_pair_check_max_inliers``), does not contradict every one of two or more verified
        pairs; or when it is weak but confirmed (at least ``abs_pose_min_num_inliers_weak`` inliers and
        the relative rotations of ``min(2, pairs)`` of its verified pairs to registered images agree
        within ``abs_pose_max_pair_rotation_deg``): on feature-poor or repeated structure a correct
        view may have only 15-30 correct correspondences among many wrong ones (COLMAP's 30-inlier,
        25 % rule then rejects it), and the pairs, checked for cycle consistency, vouch for it.
        """
        options = self.options
        image = self.rec.images[image_id]
        camera = self.rec.cameras[image.camera_id]
        pids = self.visible_points(image_id) if visible is None else np.asarray(visible, dtype=np.int64)
        keypoints = np.flatnonzero(pids >= 0)
        attempt = RegistrationAttempt(image_id, False, correspondences=len(keypoints))
        if len(keypoints) < min(options.abs_pose_min_num_inliers, options.abs_pose_min_num_inliers_weak):
            attempt.reason = "not enough 2D-3D correspondences to register"
            return self._failed(attempt)
        X = np.array([self.rec.points3d[int(p)].xyz for p in pids[keypoints]]).reshape(-1, 3)
        result = estimate_absolute_pose(image.keypoints[keypoints], X, camera,
                                        RansacOptions(max_error=options.abs_pose_max_error_px, min_iterations=100),
                                        rng)
        attempt.inliers = int(result.num_inliers) if result.success else 0
        if not result.success or attempt.inliers < options.abs_pose_min_num_inliers_weak:
            attempt.reason = "not enough 2D-3D correspondences to register"
            return self._failed(attempt)
        disagreement, agreeing, num_pairs = self.pair_agreement(image_id, result.cam_from_world)
        attempt.pair_disagreement_deg, attempt.pairs_agreeing, attempt.pairs = disagreement, agreeing, num_pairs
        strong = (attempt.inliers >= options.abs_pose_min_num_inliers
                  and attempt.inliers >= options.abs_pose_min_inlier_ratio * len(keypoints))
        if strong and attempt.inliers < options.abs_pose_pair_check_max_inliers and num_pairs >= 2 and agreeing == 0:
            attempt.reason = ("its pose disagrees with each of its verified pairs to registered images "
                              "(symmetric or repeated structure?)")
            return self._failed(attempt)
        if not strong and not (num_pairs >= 1 and agreeing >= min(2, num_pairs)):
            attempt.reason = ("a weakly supported pose that its verified pairs do not confirm" if num_pairs
                              else "too few PnP inliers, and no verified pair to a registered image to confirm")
            return self._failed(attempt)
        image.cam_from_world = result.cam_from_world
        self.order.append(image_id)
        self.by_pnp.add(image_id)
        for kp in keypoints[result.inlier_mask]:  # extends the points' tracks into this image
            pid = int(pids[kp])
            point = self.rec.points3d[pid]
            if np.any(point.image_ids == image_id):
                continue
            point.image_ids = np.append(point.image_ids, image_id)
            point.point2d_idxs = np.append(point.point2d_idxs, kp)
            image.point3d_ids[kp] = pid
        attempt.success = True
        self.attempts.pop(image_id, None)
        logger.info("registered image %d with %d inliers%s", image_id, attempt.inliers,
                    "" if strong else f" (weak, confirmed by {agreeing} of {num_pairs} verified pairs)")
        return attempt

    def _failed(self, attempt: RegistrationAttempt) -> RegistrationAttempt:
        best = self.attempts.get(attempt.image_id)
        if best is None or attempt.inliers >= best.inliers:
            self.attempts[attempt.image_id] = attempt
        logger.info("image %d not registered: %s", attempt.image_id, attempt.describe())
        return attempt

    def deregister(self, image_id: int, reason: str = "") -> None:
        """Remove an image from the model: its observations (points left with fewer than two go too)
        and its pose; it may be registered again later."""
        image = self.rec.images[image_id]
        linked = np.flatnonzero(image.point3d_ids != INVALID_POINT3D_ID)
        doomed = []
        for kp in linked:
            pid = int(image.point3d_ids[kp])
            point = self.rec.points3d[pid]
            keep = point.image_ids != image_id
            point.image_ids, point.point2d_idxs = point.image_ids[keep], point.point2d_idxs[keep]
            if point.track_length < 2:
                doomed.append(pid)
        image.point3d_ids[:] = INVALID_POINT3D_ID
        for pid in doomed:
            self.delete_point(pid)
        image.cam_from_world = None
        self.order.remove(image_id)
        self.by_pnp.discard(image_id)
        self.deregistered[image_id] = self.deregistered.get(image_id, 0) + 1
        self.attempts[image_id] = RegistrationAttempt(image_id, False, reason=f"de-registered: {reason}")
        logger.info("image %d de-registered: %s", image_id, reason)

    def check_registrations(self) -> list[int]:
        """After a global adjustment: de-register the images registered here by PnP that kept fewer than
        ``abs_pose_min_num_inliers_weak`` observations (their pose no longer explains their points), or
        that are weakly supported (fewer than ``abs_pose_pair_check_max_inliers``) and contradict every
        one of two or more verified pairs. Images the model started from (the initial pair, an upgraded
        or merged model's images) are not checked: they gain points as the model grows. Returns the
        de-registered images."""
        options = self.options
        out = []
        for image_id in list(self.order):
            if image_id not in self.by_pnp:
                continue
            image = self.rec.images[image_id]
            observations = image.num_points3d
            reason = ""
            if observations < options.abs_pose_min_num_inliers_weak:
                reason = f"only {observations} of its observations survived the adjustment"
            elif observations < options.abs_pose_pair_check_max_inliers:
                _, agreeing, num_pairs = self.pair_agreement(image_id, image.cam_from_world)
                if num_pairs >= 2 and agreeing == 0:
                    reason = (f"after the adjustment its pose ({observations} observations) contradicts each of "
                              f"its {num_pairs} verified pairs")
            if reason:
                self.deregister(image_id, reason)
                out.append(image_id)
        return out

    # ------------------------------------------------------------------ adjustment and filtering

    def adjust_global(self, final: bool = False) -> None:
        """Bundle-adjust every registered image and point (and the intrinsics the options free).

        With position priors (``self.priors``) whose registered images constrain a similarity
        (:func:`photogram.georef.priors_apply`), the model is first mapped onto them by a robust Sim3
        (:func:`photogram.georef.align_to_priors`) and then adjusted with their prior residuals, which fix
        the gauge; otherwise (no priors, too few, or all on a line) the first image and the scale do."""
        options = self.options
        if not self.rec.points3d:
            return
        priors = self.priors
        if priors is not None and not (priors_apply(self.rec, priors) and align_to_priors(self.rec, priors)):
            priors = None
        iterations = options.ba_max_iterations if final else options.ba_intermediate_iterations
        mode = self._flat_nadir_focal()
        focal_priors = ({c: (f, options.flat_nadir_focal_sigma) for c, f in self.initial_focal.items()}
                        if mode == "prior" else None)
        rotation_priors = None
        if priors is not None and options.attitude_priors and getattr(priors, "attitudes", None):
            from photogram.attitude import fit_attitudes

            self.attitude_fit = fit_attitudes(self.rec, priors.attitudes)
            if self.attitude_fit is not None:
                sigma = np.radians(self.attitude_fit.sigma_deg)
                rotation_priors = {int(i): (R, sigma) for i, R in zip(self.attitude_fit.image_ids,
                                                                      self.attitude_fit.predicted, strict=True)}
        adjust_reconstruction(self.rec, BundleOptions(loss=options.ba_loss, max_iterations=iterations),
                              refine_focal=options.refine_focal and mode != "fixed",
                              refine_principal_point=options.refine_principal_point,
                              refine_extra=options.refine_extra, fix_gauge=True, position_priors=priors,
                              focal_priors=focal_priors, rotation_priors=rotation_priors)

    def _flat_nadir_focal(self) -> str:
        """How this global adjustment treats the focal lengths: "refine", or, once the model is a flat
        block seen from above (:func:`photogram.sfm.flat_nadir.model_viewing_configuration`) and
        ``options.flat_nadir_focal`` says so, "prior" (a Gaussian prior at the initial, EXIF, focal
        length with σ = ``flat_nadir_focal_sigma`` of it) or "fixed" (back to the initial focal length
        and kept). Said once in the log and in ``focal_held``; a model that stops being flat (new
        views) is refined freely again."""
        mode = self.options.flat_nadir_focal
        if mode == "refine" or not self.options.refine_focal:
            return "refine"
        from photogram.sfm.flat_nadir import model_viewing_configuration

        config = model_viewing_configuration(self.rec)
        if config is None or not config.flat_nadir:
            if self.focal_held is not None and config is not None:
                logger.info("mapping: the model is no longer a flat nadir block (%s): focal lengths refined freely "
                            "again", config.describe())
                self.focal_held = None
            return "refine"
        first = self.focal_held is None
        sigma = 100 * self.options.flat_nadir_focal_sigma
        how = ("held at their initial (EXIF) values" if mode == "fixed" else
               f"kept near their initial (EXIF) values by a prior of σ {sigma:g} %")
        self.focal_held = (f"focal lengths {how}: the model is {config.describe()}, where focal length and "
                           "flying height are one unknown")
        if first:
            drift = []
            for camera_id, camera in self.rec.cameras.items():
                initial = self.initial_focal.get(int(camera_id))
                if initial is None:
                    continue
                drift.append(f"camera {camera_id}: {camera.focal_length:.1f} px, initial {initial:.1f} px")
                if mode == "fixed":
                    params = camera.params.copy()
                    params[list(camera.focal_idxs)] = initial
                    camera.params = params
            logger.info("mapping: %s (%s)", self.focal_held, "; ".join(drift))
        return mode

    def adjust_local(self, image_id: int) -> None:
        """Local BA (COLMAP): the new image and the registered images sharing most points with it."""
        options = self.options
        seen = self.rec.images[image_id].point3d_ids
        shared: dict[int, int] = {}
        for pid in seen[seen >= 0]:
            for other in self.rec.points3d[int(pid)].image_ids:
                if int(other) != image_id:
                    shared[int(other)] = shared.get(int(other), 0) + 1
        neighbours = sorted(shared, key=lambda i: (-shared[i], i))[:options.local_ba_num_images - 1]
        if len(neighbours) < 2:
            return
        adjust_reconstruction(self.rec, BundleOptions(loss=options.ba_loss,
                                                      max_iterations=options.ba_intermediate_iterations),
                              local_image_ids=[image_id, *neighbours])

    def filter(self) -> int:
        """Drop observations above the threshold and the points then too weak
        (:func:`photogram.sfm.triangulator.filter_points`); returns the points deleted."""
        doomed = filter_points(self.rec, self.options.max_reproj_error_px, self.options.tri_min_angle_deg)
        self._forget_points(doomed)
        return len(doomed)

    def refine_model(self, final: bool = False) -> list[int]:
        """The global round: retriangulate, complete the tracks, adjust, filter, complete again, and check
        every registration; returns the images de-registered."""
        self.retriangulate()
        self.complete_tracks()
        self.adjust_global(final=final)
        self.filter()
        self.complete_tracks()
        return self.check_registrations()

    # ------------------------------------------------------------------ growing

    def grow(self, candidates: set[int], rng: np.random.Generator, bar: ProgressBar | None = None,
             stop: Callable[[int], bool] | None = None) -> None:
        """Register images of ``candidates`` one at a time until none can be: rank them
        (:meth:`rank_next_images`), try them in that order until one registers, then triangulate its
        tracks, complete the tracks it joins, and adjust (locally, or globally once the model grew by
        ``global_ba_growth``, with :meth:`refine_model`). An image that failed is tried again after the
        model changed; one de-registered ``max_deregistrations`` times is not tried again. ``stop(image_id)``
        after a registration ends the growth at once (without the final global round) when it says so."""
        options = self.options
        if bar is None:
            with ProgressBar(len(candidates), desc="mapping", unit="img") as own:
                own.update(len([i for i in self.order if i in candidates]))
                self.grow(candidates, rng, own, stop)
            return
        adjusted_size = len(self.order)
        while True:
            registered = set(self.order)
            pool = [i for i in sorted(candidates) if i not in registered
                    and self.deregistered.get(i, 0) < options.max_deregistrations]
            ranked = [r for r in self.rank_next_images(pool)
                      if r[2] >= min(options.abs_pose_min_num_inliers, options.abs_pose_min_num_inliers_weak)]
            registered_now = None
            for image_id, _, _ in ranked:
                if self.register(image_id, rng).success:
                    registered_now = image_id
                    break
            if registered_now is None:
                break
            bar.update()
            self.triangulate_image(registered_now)
            self.complete_tracks([registered_now])
            if stop is not None and stop(registered_now):
                return
            size = len(self.order)
            if size <= options.small_model_images or size >= adjusted_size * (1.0 + options.global_ba_growth):
                for _ in self.refine_model():
                    bar.update(-1)
                adjusted_size = len(self.order)
            else:
                self.adjust_local(registered_now)
        for _ in self.refine_model(final=True):
            bar.update(-1)

    # ------------------------------------------------------------------ merging

    def merge(self, other: IncrementalMapper, min_common: int = 3) -> bool:
        """Merge another model into this one when they share registered images (Sim3 from the common
        images' poses, then one global round). The other model's images that this one lacks come over
        with their poses; its points of tracks this model has not triangulated come over, observed by
        the images of this model; then the tracks are completed and everything adjusted.

        The alignment must be consistent: every common image's rotation, mapped, within
        ``abs_pose_max_pair_rotation_deg`` of this model's, and its centre within 5 % of the common
        images' spread (a mirrored or wrongly registered view in either model fails it).

        Returns:
            True when merged (``other`` is then consumed and must not be used).
        """
        common = [i for i in other.order if self.rec.images[i].registered]
        if len(common) < min_common:
            return False
        mine = np.stack([self.rec.images[i].cam_from_world.projection_center() for i in common])
        theirs = np.stack([other.rec.images[i].cam_from_world.projection_center() for i in common])
        spread = float(np.sqrt(np.mean(np.sum((mine - mine.mean(axis=0)) ** 2, axis=1))))
        if not spread > 0:
            return False
        try:
            mine_from_theirs = umeyama(theirs, mine)
        except (ValueError, np.linalg.LinAlgError):
            return False
        residual = np.linalg.norm(mine_from_theirs.apply(theirs) - mine, axis=1)
        rotation_errors = [float(relative_rotation_error_deg(
            mine_from_theirs.transform_pose(other.rec.images[i].cam_from_world).rotation,
            self.rec.images[i].cam_from_world.rotation)) for i in common]
        if max(rotation_errors) > self.options.abs_pose_max_pair_rotation_deg or residual.max() > 0.05 * spread:
            logger.info("models not merged: %d common images, rotation error up to %.1f deg, centre error up to "
                        "%.1f %% of their spread", len(common), max(rotation_errors), 100 * residual.max() / spread)
            return False
        # The common images can agree and still be wrong together: registered into the other model through
        # matches on symmetric parts, they carry it over mirrored. The images that come over must not
        # contradict their verified pairs to this model's images.
        for image_id in (i for i in other.order if not self.rec.images[i].registered):
            moved = mine_from_theirs.transform_pose(other.rec.images[image_id].cam_from_world)
            disagreement, agreeing, num_pairs = self.pair_agreement(image_id, moved)
            if num_pairs and not agreeing:
                logger.info("models not merged: image %d would come over %.1f deg away from its best verified pair "
                            "to this model (0 of %d agree)", image_id, disagreement, num_pairs)
                return False
        self._take_over(other, mine_from_theirs)
        logger.info("merged a model of %d images (%d in common, rotations within %.2f deg)", len(other.order),
                    len(common), max(rotation_errors))
        for _ in self.refine_model():
            pass
        return True

    def _take_over(self, other: IncrementalMapper, mine_from_theirs: Sim3) -> None:
        for image_id in other.order:
            image = self.rec.images[image_id]
            if not image.registered:
                image.cam_from_world = mine_from_theirs.transform_pose(other.rec.images[image_id].cam_from_world)
                self.order.append(image_id)
                if image_id in other.by_pnp:
                    self.by_pnp.add(image_id)
                self.attempts.pop(image_id, None)
        for track in np.flatnonzero((other.track_point != INVALID_POINT3D_ID)
                                    & (self.track_point == INVALID_POINT3D_ID)):
            point = other.rec.points3d[int(other.track_point[track])]
            keep = np.array([image.point3d_ids[kp] == INVALID_POINT3D_ID for image, kp in
                             ((self.rec.images[int(i)], int(k)) for i, k in zip(point.image_ids, point.point2d_idxs,
                                                                                  strict=True))], dtype=bool)
            if keep.sum() >= 2:
                self.add_point_from_track(int(track), mine_from_theirs.apply(point.xyz), point.image_ids[keep],
                                          point.point2d_idxs[keep])
