"""Incremental structure from motion: initial pair, then one image at a time (COLMAP's strategy).

Schönberger & Frahm, "Structure-from-Motion Revisited", CVPR 2016: initialise from a well-conditioned
pair (many inliers, enough triangulation angle, not better explained by a homography), then
repeatedly register the image that sees the most triangulated points (PnP RANSAC + refinement),
triangulate the tracks it completes, bundle-adjust and filter; when no image can be registered any
more, start a new model from the remaining images, so disconnected sets give several models.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from photogram.ba.reconstruction import adjust_reconstruction
from photogram.ba.solver import BundleOptions
from photogram.camera import Camera
from photogram.geometry.absolute_pose import estimate_absolute_pose
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.geometry.triangulation import refine_points, triangulate_dlt
from photogram.geometry.two_view import median_triangulation_angle
from photogram.progress import ProgressBar
from photogram.robust.losses import RobustLoss
from photogram.robust.ransac import RansacOptions
from photogram.scene.reconstruction import INVALID_POINT3D_ID, Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.planar import initial_pair_geometry
from photogram.sfm.tracks import Tracks, build_tracks

logger = logging.getLogger(__name__)


MIN_FEATURES_TO_MATCH = 16  # below this an image cannot pass verification (15 inliers) with anything


@dataclass(frozen=True)
class MapperOptions:
    """Options of :func:`incremental_mapping` (defaults close to COLMAP's).

    Attributes:
        init_min_num_inliers: inliers an initial pair needs.
        init_min_tri_angle_deg: median triangulation angle an initial pair needs; relaxed by halves
            down to ``init_min_tri_angle_floor_deg`` when no pair qualifies.
        abs_pose_max_error_px: PnP RANSAC threshold.
        abs_pose_min_num_inliers, abs_pose_min_inlier_ratio: to accept a registration.
        abs_pose_max_pair_rotation_deg, abs_pose_pair_check_max_inliers: a new image registered from
            fewer than ``abs_pose_pair_check_max_inliers`` PnP inliers must agree, within
            ``abs_pose_max_pair_rotation_deg``, with the relative rotation of at least one of its
            verified (calibrated or planar) pairs to a registered image, when it has two or more such
            pairs (one pair alone can be the wrong one: on a thermal façade a correct pose met a pair 34
            degrees off).
            Repeated or symmetric structure can give a PnP pose rotated by about 180 degrees from
            30-odd inliers on the symmetric parts; that pose disagrees with every pair (by 9-25
            degrees on nerf-synthetic lego, where correct registrations agree with their best pair
            within 0.6 degrees). Strong registrations are trusted over the pairs: with a focal length
            that is only a prior, or on wide baselines, E's rotation can be off by 5-14 degrees.
        tri_min_angle_deg: a new point needs this triangulation angle (largest over its views).
        max_reproj_error_px: observations above this are dropped (triangulation and filtering).
        refine_focal, refine_extra, refine_principal_point: intrinsics refined by bundle adjustment.
        ba_loss: robust loss of the bundle adjustments.
        global_ba_growth: after the model has grown by this fraction of images since the last full
            adjustment, run one (every registration while the model has at most
            ``small_model_images``); in between, a local adjustment of the new image and its
            ``local_ba_num_images - 1`` best-connected neighbours.
        min_model_images: a model needs this many images to be kept.
        seed: seed of the RANSAC generators when no ``rng`` is given (same seed, same model, bit for bit).
        init_from_homography: a PLANAR pair (one homography explains its matches) may initialise a
            model, with the relative pose of the homography decomposition that the other views of the
            plane agree with (:func:`photogram.sfm.planar.initial_pair_geometry`); False: E-only
            initialisation (CALIBRATED pairs), which fails on a planar scene. Pure-rotation
            (PANORAMIC) pairs never initialise: nothing can be triangulated from them.
    """

    init_min_num_inliers: int = 100
    init_min_tri_angle_deg: float = 16.0
    init_min_tri_angle_floor_deg: float = 2.0
    abs_pose_max_error_px: float = 8.0
    abs_pose_min_num_inliers: int = 30
    abs_pose_min_inlier_ratio: float = 0.25
    abs_pose_max_pair_rotation_deg: float = 5.0
    abs_pose_pair_check_max_inliers: int = 50
    tri_min_angle_deg: float = 1.5
    max_reproj_error_px: float = 4.0
    refine_focal: bool = True
    refine_extra: bool = True
    refine_principal_point: bool = False
    ba_loss: RobustLoss = field(default_factory=lambda: RobustLoss("cauchy", 1.0))
    global_ba_growth: float = 0.1
    small_model_images: int = 30
    min_model_images: int = 2
    ba_max_iterations: int = 50
    ba_intermediate_iterations: int = 15
    local_ba_num_images: int = 6
    init_from_homography: bool = True
    seed: int = 0


@dataclass
class MappingReport:
    """What happened to each image: registered in which model, or why not."""

    registered: dict[int, int] = field(default_factory=dict)  # image id -> model index
    unregistered_reasons: dict[int, str] = field(default_factory=dict)
    registration_order: dict[int, list[int]] = field(default_factory=dict)  # model index -> image ids in order


class _Model:
    """One growing reconstruction and its link to the tracks."""

    def __init__(self, cameras: dict[int, Camera], images: dict[int, Image], tracks: Tracks) -> None:
        self.rec = Reconstruction()
        for camera_id, camera in cameras.items():
            self.rec.add_camera(camera.copy(), camera_id)
        for image in images.values():
            self.rec.add_image(Image(image.image_id, image.name, image.camera_id, None, image.keypoints.copy()))
        self.tracks = tracks
        self.index_of = {int(i): k for k, i in enumerate(tracks.image_ids)}
        self.track_point = np.full(tracks.num_tracks, INVALID_POINT3D_ID, dtype=np.int64)
        self.order: list[int] = []  # image ids in the order they were registered
        self.priors = None  # position priors of the global adjustments (photogram.geo.PositionPriors)
        # image id -> [(other image id, other_from_image rotation (3, 3))] of its verified relative poses
        self.pair_rotations: dict[int, list[tuple[int, np.ndarray]]] = {}

    # -- helpers -------------------------------------------------------------------------------
    def image_tracks(self, image_id: int) -> np.ndarray:
        """(N,) track id of each keypoint of the image (−1 for none)."""
        k = self.index_of[image_id]
        start, stop = self.tracks.keypoint_offset[k], self.tracks.keypoint_offset[k + 1]
        return self.tracks.track_of[start:stop]

    def add_point_from_track(self, track: int, xyz: np.ndarray, image_ids: np.ndarray, keypoints: np.ndarray) -> int:
        pid = self.rec.add_point3d(xyz, image_ids, keypoints)
        self.track_point[track] = pid
        return pid

    def delete_point(self, pid: int) -> None:
        self.rec.delete_point3d(pid)
        self.track_point[self.track_point == pid] = INVALID_POINT3D_ID


def incremental_mapping(cameras: dict[int, Camera], images: dict[int, Image],
                        geometries: dict[tuple[int, int], TwoViewGeometry],
                        options: MapperOptions | None = None,
                        rng: np.random.Generator | None = None,
                        position_priors=None) -> tuple[list[Reconstruction], MappingReport]:
    """Reconstruct as many images as possible, in one or several models.

    Args:
        cameras: camera id -> intrinsics (initial values; refined per ``options``).
        images: image id -> :class:`Image` with keypoints (poses ignored).
        geometries: verified pairs (id1 < id2) with their inlier matches and relative poses.
        options: mapper options.
        rng: seeded generator for the RANSAC steps (default seed 0).
        position_priors: :class:`photogram.geo.PositionPriors` (GPS): once a model's registered images
            with priors constrain a similarity, each global adjustment maps it onto them and adds their
            prior residuals (:func:`photogram.ba.reconstruction.adjust_reconstruction`); such models
            come out in the priors' metric frame.
    Returns:
        (models, largest first; report of registered / unregistered images with reasons).
    """
    options = options or MapperOptions()
    rng = rng if rng is not None else np.random.default_rng(options.seed)
    _fill_triangulation_angles(cameras, images, geometries)
    image_ids = np.array(sorted(images), dtype=np.int64)
    tracks = build_tracks(image_ids, np.array([len(images[int(i)].keypoints) for i in image_ids]),
                          {pair: g.inlier_matches for pair, g in geometries.items() if g.num_inliers})
    pair_rotations = _pair_rotations(geometries)
    report = MappingReport()
    models: list[Reconstruction] = []
    orders: list[list[int]] = []
    available = set(int(i) for i in image_ids)
    tried_pairs: set[tuple[int, int]] = set()
    while True:
        model = None
        for pair in _initial_pair_candidates(geometries, available, options, tried_pairs):
            tried_pairs.add(pair)
            model = _initialize(cameras, images, tracks, pair, initial_pair_geometry(pair, geometries, cameras, images)
                                if options.init_from_homography else geometries[pair], options)
            if model is not None:
                break
        if model is None:
            break
        model.priors = position_priors
        model.pair_rotations = pair_rotations
        _grow(model, available, options, rng)
        registered = model.rec.registered_image_ids()
        if len(registered) >= options.min_model_images:
            models.append(model.rec)
            orders.append(model.order)
            available -= set(registered)
        else:
            break
    by_size = sorted(range(len(models)), key=lambda k: -len(models[k].registered_image_ids()))
    models, orders = [models[k] for k in by_size], [orders[k] for k in by_size]
    for k, rec in enumerate(models):
        for image_id in rec.registered_image_ids():
            report.registered[image_id] = k
        report.registration_order[k] = [i for i in orders[k] if rec.images[i].registered]
    connected = {i for pair, g in geometries.items() if g.num_inliers for i in pair}
    for image_id in map(int, image_ids):
        if image_id in report.registered:
            continue
        num_features = len(images[image_id].keypoints)
        if num_features < MIN_FEATURES_TO_MATCH:
            report.unregistered_reasons[image_id] = (f"too few features ({num_features}): a blank, uniform or "
                                                     "featureless image")
        elif image_id not in connected:
            report.unregistered_reasons[image_id] = "no verified image pair (no overlap with the other images)"
        else:
            report.unregistered_reasons[image_id] = "not enough 2D-3D correspondences to register"
    return models, report


def _pair_rotations(geometries: dict[tuple[int, int], TwoViewGeometry]) -> dict[int, list[tuple[int, np.ndarray]]]:
    """image id -> [(other id, other_from_image rotation)] of the pairs with a relative pose."""
    out: dict[int, list[tuple[int, np.ndarray]]] = {}
    for (id1, id2), g in geometries.items():
        if (g.num_inliers and g.cam2_from_cam1 is not None
                and g.config in (TwoViewConfiguration.CALIBRATED, TwoViewConfiguration.PLANAR)):
            rotation = g.cam2_from_cam1.rotation
            out.setdefault(id1, []).append((id2, rotation))
            out.setdefault(id2, []).append((id1, rotation.T))
    return out


def _pair_rotation_disagreement(model: _Model, image_id: int, cam_from_world: Rigid3) -> tuple[float, int]:
    """(smallest angle in degrees between the relative rotation implied by ``cam_from_world`` and a
    verified pair's to a registered image, number of such pairs); (0, 0) without such pairs."""
    angles = []
    for other, other_from_image in model.pair_rotations.get(image_id, ()):
        other_image = model.rec.images.get(other)
        if other_image is None or not other_image.registered:
            continue
        implied = other_image.cam_from_world.rotation @ cam_from_world.rotation.T
        angles.append(float(relative_rotation_error_deg(implied, other_from_image)))
    return (float(min(angles)), len(angles)) if angles else (0.0, 0)


def _fill_triangulation_angles(cameras, images, geometries) -> None:
    """Median triangulation angle of calibrated pairs that lack it (a COLMAP database does not store it)."""
    for (id1, id2), g in geometries.items():
        if g.tri_angle > 0 or g.cam2_from_cam1 is None or g.config not in (TwoViewConfiguration.CALIBRATED,
                                                                             TwoViewConfiguration.PLANAR):
            continue
        m = g.inlier_matches
        im1, im2 = images.get(id1), images.get(id2)
        if im1 is None or im2 is None or len(m) == 0:
            continue
        x1 = cameras[im1.camera_id].cam_from_img(im1.keypoints[m[:, 0]])
        x2 = cameras[im2.camera_id].cam_from_img(im2.keypoints[m[:, 1]])
        g.tri_angle = median_triangulation_angle(g.cam2_from_cam1, x1, x2)


def _initial_pair_candidates(geometries: dict[tuple[int, int], TwoViewGeometry], available: set[int],
                             options: MapperOptions, tried: set[tuple[int, int]]):
    """Pairs with a calibrated (or, with ``init_from_homography``, planar) relative pose, best first, the
    angle requirement relaxed stepwise."""
    configs = ((TwoViewConfiguration.CALIBRATED, TwoViewConfiguration.PLANAR) if options.init_from_homography
               else (TwoViewConfiguration.CALIBRATED,))
    usable = [(pair, g) for pair, g in geometries.items()
              if pair not in tried and pair[0] in available and pair[1] in available
              and g.config in configs and g.cam2_from_cam1 is not None
              and g.num_inliers >= options.init_min_num_inliers]
    angle = options.init_min_tri_angle_deg
    seen = set()
    while angle >= options.init_min_tri_angle_floor_deg:
        good = [(pair, g) for pair, g in usable if np.degrees(g.tri_angle) >= angle and pair not in seen]
        # calibrated pairs first: a scene with general motion initialises from E as before
        for pair, _ in sorted(good, key=lambda item: (item[1].config != TwoViewConfiguration.CALIBRATED,
                                                      -item[1].num_inliers)):
            seen.add(pair)
            yield pair
        angle /= 2.0


def _initialize(cameras, images, tracks: Tracks, pair: tuple[int, int], geometry: TwoViewGeometry,
                options: MapperOptions) -> _Model | None:
    if geometry.config == TwoViewConfiguration.PANORAMIC or not np.any(geometry.cam2_from_cam1.translation):
        logger.info("initial pair %s rejected: a pure rotation, nothing to triangulate", pair)
        return None
    model = _Model(cameras, images, tracks)
    id1, id2 = pair
    model.rec.images[id1].cam_from_world = Rigid3()
    model.rec.images[id2].cam_from_world = geometry.cam2_from_cam1
    model.order += [id1, id2]
    t1 = model.image_tracks(id1)
    t2 = model.image_tracks(id2)
    m = geometry.inlier_matches
    same = (t1[m[:, 0]] >= 0) & (t1[m[:, 0]] == t2[m[:, 1]])
    candidates = np.unique(t1[m[same, 0]])
    _triangulate_tracks(model, candidates, options)
    if len(model.rec.points3d) < options.init_min_num_inliers // 2:
        logger.info("initial pair %s rejected: %d points", pair, len(model.rec.points3d))
        return None
    _adjust(model, options, fixed_gauge=True)
    _filter(model, options)
    if len(model.rec.points3d) < options.init_min_num_inliers // 2:
        return None
    logger.info("initialised from images %d and %d with %d points", id1, id2, len(model.rec.points3d))
    return model


def _grow(model: _Model, available: set[int], options: MapperOptions, rng: np.random.Generator) -> None:
    with ProgressBar(len(available), desc="mapping", unit="img") as bar:
        bar.update(len(model.rec.registered_image_ids()))
        _grow_with(model, available, options, rng, bar)


def _grow_with(model: _Model, available: set[int], options: MapperOptions, rng: np.random.Generator,
               bar: ProgressBar) -> None:
    failed: set[int] = set()
    adjusted_size = len(model.rec.registered_image_ids())
    while True:
        registered = set(model.rec.registered_image_ids())
        candidates = [i for i in available if i not in registered and i not in failed]
        if not candidates:
            break
        scores = {i: int(np.count_nonzero(_visible_points(model, i) >= 0)) for i in candidates}
        image_id = max(candidates, key=lambda i: (scores[i], -i))
        if scores[image_id] < options.abs_pose_min_num_inliers:
            break
        if not _register(model, image_id, options, rng):
            failed.add(image_id)
            continue
        failed.clear()  # the model changed: earlier failures may succeed now
        bar.update()
        track_ids = model.image_tracks(image_id)
        new_tracks = np.unique(track_ids[(track_ids >= 0) & (model.track_point[np.maximum(track_ids, 0)] < 0)])
        _triangulate_tracks(model, new_tracks, options)
        size = len(model.rec.registered_image_ids())
        if size <= options.small_model_images or size >= adjusted_size * (1.0 + options.global_ba_growth):
            _adjust(model, options, fixed_gauge=True)
            _filter(model, options)
            adjusted_size = size
        else:
            _adjust_local(model, image_id, options)
    # retriangulation: tracks that failed earlier (too small an angle, an image missing) may succeed
    # with the refined poses
    _triangulate_tracks(model, np.flatnonzero(model.track_point < 0), options)
    _adjust(model, options, fixed_gauge=True, final=True)
    _filter(model, options)


def _visible_points(model: _Model, image_id: int) -> np.ndarray:
    """(N,) 3D point id seen by each keypoint of the image through its track (−1 for none)."""
    tracks = model.image_tracks(image_id)
    out = np.full(len(tracks), INVALID_POINT3D_ID, dtype=np.int64)
    has = tracks >= 0
    out[has] = model.track_point[tracks[has]]
    return out


def _register(model: _Model, image_id: int, options: MapperOptions, rng: np.random.Generator) -> bool:
    image = model.rec.images[image_id]
    camera = model.rec.cameras[image.camera_id]
    pids = _visible_points(model, image_id)
    keypoints = np.flatnonzero(pids >= 0)
    X = np.array([model.rec.points3d[int(p)].xyz for p in pids[keypoints]]).reshape(-1, 3)
    result = estimate_absolute_pose(image.keypoints[keypoints], X, camera,
                                    RansacOptions(max_error=options.abs_pose_max_error_px, min_iterations=100), rng)
    if (not result.success or result.num_inliers < options.abs_pose_min_num_inliers
            or result.num_inliers < options.abs_pose_min_inlier_ratio * len(keypoints)):
        logger.info("image %d not registered: %d of %d correspondences are inliers", image_id,
                    result.num_inliers, len(keypoints))
        return False
    disagreement, num_pairs = (_pair_rotation_disagreement(model, image_id, result.cam_from_world)
                               if result.num_inliers < options.abs_pose_pair_check_max_inliers else (0.0, 0))
    if num_pairs >= 2 and disagreement > options.abs_pose_max_pair_rotation_deg:
        logger.info("image %d not registered: its pose (%d inliers) disagrees by %.1f degrees or more with "
                    "each of its %d verified pairs to registered images (symmetric or repeated structure?)",
                    image_id, result.num_inliers, disagreement, num_pairs)
        return False
    image.cam_from_world = result.cam_from_world
    model.order.append(image_id)
    # link the inlier keypoints to their points (extends the tracks into this image)
    for kp in keypoints[result.inlier_mask]:
        pid = int(pids[kp])
        point = model.rec.points3d[pid]
        point.image_ids = np.append(point.image_ids, image_id)
        point.point2d_idxs = np.append(point.point2d_idxs, kp)
        image.point3d_ids[kp] = pid
    logger.info("registered image %d with %d inliers", image_id, result.num_inliers)
    return True


_TRIANGULATION_CHUNK = 64  # tracks triangulated together


def _triangulate_tracks(model: _Model, track_ids: np.ndarray, options: MapperOptions) -> None:
    """Triangulate tracks (no point yet) from their observations in the registered images."""
    track_ids = np.asarray(track_ids, dtype=np.int64)
    track_ids = track_ids[model.track_point[track_ids] < 0]
    if track_ids.size == 0:
        return
    if track_ids.size > _TRIANGULATION_CHUNK:  # bounded memory: the angle test below is (N, V, V) per chunk
        for start in range(0, track_ids.size, _TRIANGULATION_CHUNK):
            _triangulate_tracks(model, track_ids[start:start + _TRIANGULATION_CHUNK], options)
        return
    rec, tracks = model.rec, model.tracks
    registered = np.array(rec.registered_image_ids(), dtype=np.int64)
    reg_index = {int(i): k for k, i in enumerate(registered)}
    V = len(registered)
    poses = [rec.images[int(i)].cam_from_world for i in registered]
    cams = [rec.cameras[rec.images[int(i)].camera_id] for i in registered]
    N = len(track_ids)
    pixels = np.full((N, V, 2), np.nan)
    keypoint_of = np.full((N, V), -1, dtype=np.int64)
    for n, t in enumerate(track_ids):
        nodes = tracks.track_nodes[tracks.track_ptr[t]:tracks.track_ptr[t + 1]]
        img_idx, kps = tracks.split(nodes)
        for ii, kp in zip(img_idx, kps, strict=True):
            image_id = int(tracks.image_ids[ii])
            v = reg_index.get(image_id)
            if v is not None:
                pixels[n, v] = rec.images[image_id].keypoints[kp]
                keypoint_of[n, v] = kp
    seen = np.isfinite(pixels[:, :, 0])
    keep = seen.sum(axis=1) >= 2
    if not keep.any():
        return
    track_ids, pixels, keypoint_of, seen = track_ids[keep], pixels[keep], keypoint_of[keep], seen[keep]
    used = np.flatnonzero(seen.any(axis=0))  # only the views that observe these tracks (V grows with the model)
    pixels, keypoint_of, seen, registered = pixels[:, used], keypoint_of[:, used], seen[:, used], registered[used]
    poses, cams = [poses[v] for v in used], [cams[v] for v in used]
    rays = np.full(pixels.shape, np.nan)
    for v, cam in enumerate(cams):
        sel = seen[:, v]
        if sel.any():
            rays[sel, v] = cam.cam_from_img(pixels[sel, v])
    P = np.stack([p.matrix() for p in poses])
    X = triangulate_dlt(P, rays)
    X = refine_points(P, pixels, X, cameras=cams if len({id(c) for c in cams}) > 1 else cams[0])
    # checks: in front of every view, reprojection error, triangulation angle
    centers = np.stack([p.projection_center() for p in poses])
    ok = np.all(np.isfinite(X), axis=1)
    errors = np.full(seen.shape, np.inf)
    depth_ok = np.ones(len(X), dtype=bool)
    for v, (pose, cam) in enumerate(zip(poses, cams, strict=True)):
        sel = seen[:, v] & ok
        if not sel.any():
            continue
        pc = pose.apply(X[sel])
        depth_ok[np.flatnonzero(sel)[pc[:, 2] <= 0]] = False
        errors[sel, v] = np.linalg.norm(cam.img_from_cam(pc) - pixels[sel, v], axis=1)
    good_obs = seen & (errors <= options.max_reproj_error_px)
    ok &= depth_ok & (good_obs.sum(axis=1) >= 2)
    directions = centers[None, :, :] - np.where(ok[:, None], X, 0.0)[:, None, :]
    norms = np.linalg.norm(directions, axis=2, keepdims=True)
    directions /= np.where(norms > 0, norms, 1.0)
    cosines = np.einsum("nvk,nwk->nvw", directions, directions)
    both = good_obs[:, :, None] & good_obs[:, None, :]
    max_angle = np.degrees(np.arccos(np.clip(np.where(both, cosines, 1.0), -1.0, 1.0))).max(axis=(1, 2))
    ok &= max_angle >= options.tri_min_angle_deg
    for n in np.flatnonzero(ok):
        views = np.flatnonzero(good_obs[n])
        model.add_point_from_track(int(track_ids[n]), X[n], registered[views], keypoint_of[n, views])


def _adjust(model: _Model, options: MapperOptions, fixed_gauge: bool, final: bool = False) -> None:
    if not model.rec.points3d:
        return
    iterations = options.ba_max_iterations if final else options.ba_intermediate_iterations
    adjust_reconstruction(model.rec, BundleOptions(loss=options.ba_loss, max_iterations=iterations),
                          refine_focal=options.refine_focal, refine_principal_point=options.refine_principal_point,
                          refine_extra=options.refine_extra, fix_gauge=fixed_gauge, position_priors=model.priors)


@njit(cache=True)
def _max_track_angles(track_ptr: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Largest angle (degrees) between any two viewing rays of each track; rays are unit (M, 3) rows,
    grouped by track as track_ptr (CSR) says."""
    out = np.zeros(track_ptr.shape[0] - 1)
    for t in range(track_ptr.shape[0] - 1):
        min_cos = 1.0
        for a in range(track_ptr[t], track_ptr[t + 1]):
            for b in range(a + 1, track_ptr[t + 1]):
                c = directions[a, 0] * directions[b, 0] + directions[a, 1] * directions[b, 1] \
                    + directions[a, 2] * directions[b, 2]
                min_cos = min(min_cos, c)
        out[t] = np.degrees(np.arccos(max(-1.0, min(1.0, min_cos))))
    return out


def _adjust_local(model: _Model, image_id: int, options: MapperOptions) -> None:
    """Local BA (COLMAP): the new image and the registered images sharing most points with it."""
    rec = model.rec
    seen = rec.images[image_id].point3d_ids
    shared: dict[int, int] = {}
    for pid in seen[seen >= 0]:
        for other in rec.points3d[int(pid)].image_ids:
            if int(other) != image_id:
                shared[int(other)] = shared.get(int(other), 0) + 1
    neighbours = sorted(shared, key=lambda i: -shared[i])[:options.local_ba_num_images - 1]
    if len(neighbours) < 2:
        return
    adjust_reconstruction(rec, BundleOptions(loss=options.ba_loss, max_iterations=options.ba_intermediate_iterations),
                          local_image_ids=[image_id, *neighbours])


def _filter(model: _Model, options: MapperOptions) -> None:
    """Drop observations with a large reprojection error, then points left with < 2 observations
    or with too small a triangulation angle."""
    rec = model.rec
    if not rec.points3d:
        return
    a = rec.to_arrays()
    errors = rec.reprojection_errors()
    bad = ~(errors <= options.max_reproj_error_px)
    # points with a bad observation lose it (a loop over those points only)
    for k in np.unique(a.obs_point[bad]):
        pid = int(a.point3d_ids[k])
        point = rec.points3d[pid]
        drop_images = a.image_ids[a.obs_image[bad & (a.obs_point == k)]]
        keep = ~np.isin(point.image_ids, drop_images)
        for image_id, idx in zip(point.image_ids[~keep], point.point2d_idxs[~keep], strict=True):
            rec.images[int(image_id)].point3d_ids[idx] = INVALID_POINT3D_ID
        point.image_ids, point.point2d_idxs = point.image_ids[keep], point.point2d_idxs[keep]
    # angles and lengths over the remaining observations, vectorised
    good = ~bad
    centers = np.stack([rec.images[int(i)].cam_from_world.projection_center() for i in a.image_ids])
    rays = centers[a.obs_image[good]] - a.points[a.obs_point[good]]
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-300)
    counts = np.bincount(a.obs_point[good], minlength=len(a.point3d_ids))
    ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    angles = _max_track_angles(ptr, rays)  # obs are grouped by point in to_arrays
    for k in np.flatnonzero((counts < 2) | (angles < options.tri_min_angle_deg)):
        model.delete_point(int(a.point3d_ids[k]))
