"""Incremental structure from motion: initial pair, then one image at a time (COLMAP's strategy).

Schönberger & Frahm, "Structure-from-Motion Revisited", CVPR 2016: initialise from a well-conditioned
pair (many inliers, enough triangulation angle, not better explained by a homography), then
repeatedly register the image whose triangulated points are most and best spread (PnP RANSAC +
refinement), triangulate and complete the tracks it joins, bundle-adjust, filter and re-check every
registration; when no image can be registered any more, start a new model from the remaining images,
let it reach into the earlier models' images, and merge it into the model it shares images with, so
only disconnected sets give several models. :func:`incremental_mapping` is the loop; the steps are the
public methods of :class:`photogram.sfm.mapper.IncrementalMapper`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from photogram.camera import Camera
from photogram.geometry.two_view import median_triangulation_angle
from photogram.progress import ProgressBar
from photogram.robust.losses import RobustLoss
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.mapper import IncrementalMapper, RegistrationAttempt, pair_rotations
from photogram.sfm.planar import initial_pair_geometry
from photogram.sfm.tracks import build_tracks
from photogram.sfm.view_graph import CycleConsistencyOptions, CycleConsistencyReport, check_cycle_consistency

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
        abs_pose_min_num_inliers, abs_pose_min_inlier_ratio: to accept a registration on its own.
        abs_pose_min_num_inliers_weak: fewer PnP inliers than ``abs_pose_min_num_inliers`` (or a lower
            ratio), down to this many, are accepted when the pose agrees with ``min(2, pairs)`` of the
            image's verified pairs to registered images (:meth:`IncrementalMapper.register`).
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
        flat_nadir_focal: with ``refine_focal``, what a global adjustment does with the focal length
            of a model that is flat and seen from above (:mod:`photogram.sfm.flat_nadir`), where the
            focal and the flying height are one unknown: "prior" refines it with a Gaussian prior at
            its initial (EXIF) value of σ ``flat_nadir_focal_sigma`` × that value (the data still move
            it where they can tell), "fixed" keeps the initial value, "refine" refines it freely.
        attitude_priors: with GPS priors and an XMP attitude (senseFly, DJI) on the images, every global
            adjustment of a georeferenced model adds robust rotation priors from the attitudes: the
            camera's mounting rotation and the attitude's accuracy (tilt and yaw σ) are fitted to the
            registered images first (:func:`photogram.attitude.estimate_boresight`), so the priors say
            what the metadata is worth, and the fit is reported (images the attitude contradicts named).
        ba_loss: robust loss of the bundle adjustments.
        global_ba_growth: after the model has grown by this fraction of images since the last full
            adjustment, run one (every registration while the model has at most
            ``small_model_images``); in between, a local adjustment of the new image and its
            ``local_ba_num_images - 1`` best-connected neighbours.
        min_model_images: a model needs this many images to be kept.
        max_deregistrations: an image de-registered this many times (its pose failed the checks after a
            global adjustment) is not tried again.
        merge_models: a new model may register images of the earlier models and is merged into one it
            shares at least ``merge_min_common_images`` images with (Sim3, then a global round).
        cycle_consistency: before mapping, pairs whose relative rotation breaks the triangles of the view
            graph they close are removed (:func:`photogram.sfm.view_graph.check_cycle_consistency`;
            Zach et al. 2010); None: every verified pair is used.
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
    abs_pose_min_num_inliers_weak: int = 15
    abs_pose_max_pair_rotation_deg: float = 5.0
    abs_pose_pair_check_max_inliers: int = 50
    tri_min_angle_deg: float = 1.5
    max_reproj_error_px: float = 4.0
    refine_focal: bool = True
    refine_extra: bool = True
    refine_principal_point: bool = False
    flat_nadir_focal: str = "prior"
    flat_nadir_focal_sigma: float = 0.02
    attitude_priors: bool = True
    ba_loss: RobustLoss = field(default_factory=lambda: RobustLoss("cauchy", 1.0))
    global_ba_growth: float = 0.1
    small_model_images: int = 30
    min_model_images: int = 2
    max_deregistrations: int = 2
    merge_models: bool = True
    merge_min_common_images: int = 3
    cycle_consistency: CycleConsistencyOptions | None = field(default_factory=CycleConsistencyOptions)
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
    attempts: dict[int, RegistrationAttempt] = field(default_factory=dict)  # best attempt of unregistered images
    merges: list[str] = field(default_factory=list)  # one line per merge of two models
    cycle_check: CycleConsistencyReport | None = None  # the pairs refused before mapping, and the cycle each broke
    focal_held: dict[int, str] = field(default_factory=dict)  # model index -> why its focal lengths were held
    attitude: dict[int, dict] = field(default_factory=dict)  # model index -> XMP attitude fit (photogram.attitude)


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
        rng: seeded generator for the RANSAC steps (default seed ``options.seed``).
        position_priors: :class:`photogram.geo.PositionPriors` (GPS): once a model's registered images
            with priors constrain a similarity, each global adjustment maps it onto them and adds their
            prior residuals (:meth:`photogram.sfm.mapper.IncrementalMapper.adjust_global`); such models
            come out in the priors' metric frame.
    Returns:
        (models, largest first; report of registered / unregistered images with reasons).
    """
    options = options or MapperOptions()
    rng = rng if rng is not None else np.random.default_rng(options.seed)
    report = MappingReport()
    if options.cycle_consistency is not None:  # refuse the pairs whose rotation breaks the cycles they close
        report.cycle_check = check_cycle_consistency(geometries, options.cycle_consistency)
        geometries = report.cycle_check.filter(geometries)
        for line in report.cycle_check.lines()[:20]:
            logger.info("mapping: %s", line)
    _fill_triangulation_angles(cameras, images, geometries)
    image_ids = np.array(sorted(images), dtype=np.int64)
    tracks = build_tracks(image_ids, np.array([len(images[int(i)].keypoints) for i in image_ids]),
                          {pair: g.inlier_matches for pair, g in geometries.items() if g.num_inliers},
                          pair_weights={pair: g.num_inliers for pair, g in geometries.items() if g.num_inliers})
    rotations = pair_rotations(geometries)
    mappers: list[IncrementalMapper] = []
    available = set(int(i) for i in image_ids)
    tried_pairs: set[tuple[int, int]] = set()
    while True:
        mapper = None
        for pair in _initial_pair_candidates(geometries, available, options, tried_pairs):
            tried_pairs.add(pair)
            candidate = IncrementalMapper(cameras, images, tracks, options, rotations, position_priors)
            if candidate.initialize(pair, initial_pair_geometry(pair, geometries, cameras, images)
                                    if options.init_from_homography else geometries[pair]):
                mapper = candidate
                break
        if mapper is None:
            break
        with ProgressBar(len(available), desc="mapping", unit="img") as bar:
            bar.update(len(mapper.order))
            mapper.grow(available, rng, bar)
        if len(mapper.order) < options.min_model_images:
            break
        merged_into = _merge_with_earlier(mapper, mappers, available, options, rng, report) \
            if options.merge_models and mappers else None
        if merged_into is None:
            mappers.append(mapper)
            merged_into = mapper
        available -= set(merged_into.order)
    models = [m.rec for m in mappers]
    by_size = sorted(range(len(models)), key=lambda k: -len(models[k].registered_image_ids()))
    mappers, models = [mappers[k] for k in by_size], [models[k] for k in by_size]
    for k, (mapper, rec) in enumerate(zip(mappers, models, strict=True)):
        for image_id in rec.registered_image_ids():
            report.registered[image_id] = k
        report.registration_order[k] = [i for i in mapper.order if rec.images[i].registered]
        if mapper.focal_held:
            report.focal_held[k] = mapper.focal_held
        if mapper.attitude_fit is not None:
            report.attitude[k] = mapper.attitude_fit.to_dict()
    connected = {i for pair, g in geometries.items() if g.num_inliers for i in pair}
    for image_id in map(int, image_ids):
        if image_id in report.registered:
            continue
        num_features = len(images[image_id].keypoints)
        attempts = [m.attempts[image_id] for m in mappers if image_id in m.attempts]
        if num_features < MIN_FEATURES_TO_MATCH:
            report.unregistered_reasons[image_id] = (f"too few features ({num_features}): a blank, uniform or "
                                                     "featureless image")
        elif image_id not in connected:
            report.unregistered_reasons[image_id] = "no verified image pair (no overlap with the other images)"
        elif attempts:
            best = max(attempts, key=lambda a: (a.inliers, a.pairs_agreeing))
            report.attempts[image_id] = best
            report.unregistered_reasons[image_id] = best.describe()
        else:
            report.unregistered_reasons[image_id] = "not enough 2D-3D correspondences to register"
    return models, report


def _merge_with_earlier(mapper: IncrementalMapper, earlier: list[IncrementalMapper], available: set[int],
                        options: MapperOptions, rng: np.random.Generator,
                        report: MappingReport) -> IncrementalMapper | None:
    """Let a new model register images of the earlier models, then merge it with the one it shares enough
    images with (the larger absorbs the smaller) and grow the result over the images still available.

    Returns:
        the model that absorbed the new one (already in ``earlier``), or None when no merge happened;
        then the new model is back to the images it registered on its own.
    """
    own = set(mapper.order)
    elsewhere = {i: k for k, m in enumerate(earlier) for i in m.order}
    counts: dict[int, int] = {}

    def enough_in_common(image_id: int) -> bool:
        k = elsewhere.get(image_id)
        if k is None:
            return False
        counts[k] = counts.get(k, 0) + 1
        return counts[k] >= options.merge_min_common_images

    mapper.grow(set(elsewhere), rng, stop=enough_in_common)
    for k in sorted(counts, key=lambda k: -counts[k]):
        if counts[k] < options.merge_min_common_images:
            continue
        big, small = (earlier[k], mapper) if len(earlier[k].order) >= len(mapper.order) else (mapper, earlier[k])
        size = (len(big.order), len(small.order))
        if big.merge(small, options.merge_min_common_images):
            line = (f"merged a model of {size[1]} images into one of {size[0]} ({counts[k]} images in common): "
                    f"{len(big.order)} images")
            report.merges.append(line)
            logger.info("mapping: %s", line)
            if big is mapper:
                earlier[k] = mapper
            big.grow(available - set(big.order), rng)
            return big
    for image_id in [i for i in mapper.order if i not in own]:  # no merge: the models stay apart
        mapper.deregister(image_id, "registered only to try a merge with an earlier model")
        mapper.attempts.pop(image_id, None)
    return None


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
