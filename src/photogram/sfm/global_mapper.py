"""Global structure from motion: all rotations at once, then all positions, then one adjustment.

GLOMAP (Pan, Baráth, Pollefeys & Schönberger, "Global Structure-from-Motion Revisited", ECCV 2024):
instead of registering one image at a time, :func:`global_mapping`

1. cleans the view graph: the verified pairs with a relative pose and at least
   ``min_pair_inliers`` inliers, minus those whose rotation breaks the triangles they close (the
   incremental mapper's cycle check, :func:`photogram.sfm.view_graph.check_cycle_consistency`);
2. averages the rotations of each connected component robustly on SO(3)
   (:func:`photogram.sfm.rotation_averaging.average_rotations`: maximum-spanning-tree start, then IRLS;
   Chatterjee & Govindu 2013/2017), drops the pairs whose relative rotation disagrees with the average by
   more than ``max_rotation_residual_deg`` (GLOMAP: 10°) and averages again on what stays connected;
3. builds the tracks of the kept pairs (:func:`photogram.sfm.tracks.build_tracks`) and chooses the
   longest ones until every image has ``positioning_tracks_per_image`` of them (GLOMAP's track
   selection), whose bearings give camera centres and points jointly
   (:func:`photogram.sfm.global_positioning.global_positions`, BATA-style loss, random start) from the
   bearings alone: GPS priors enter at the first adjustment (a robust Sim3 onto them, then their
   residuals in every adjustment), so the model still comes out in their metric frame; weighing them
   inside positioning made it converge slowly (the priors barely fix the bilinear scale gauge: 78
   iterations against 9 on a 200-image survey, for the same final model);
4. triangulates every track from those poses with the incremental mapper's triangulator, then runs
   ``ba_rounds`` rounds of global bundle adjustment (robust loss) and filtering, retriangulates, and
   adjusts a last time (:class:`photogram.sfm.mapper.IncrementalMapper`'s steps, so both mappers share one
   triangulator, one adjuster and one filter);
5. gives one model per component of at least ``min_model_images`` images, largest first;
6. offers the images no model holds to the models by PnP on the points their verified pairs see, weak
   pairs included (as the incremental mapper registers a view with only 15-30 correct correspondences
   when its pairs confirm the pose), with a local adjustment each.

:func:`global_mapping` has :func:`photogram.sfm.incremental.incremental_mapping`'s signature and returns
its report type, extended by :class:`GlobalMappingReport` (rotation residuals, removed pairs,
positioning convergence).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.progress import ProgressBar
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.global_positioning import PositioningOptions, global_positions
from photogram.sfm.incremental import MIN_FEATURES_TO_MATCH, MapperOptions, MappingReport
from photogram.sfm.mapper import IncrementalMapper, pair_rotations
from photogram.sfm.rotation_averaging import RotationAveragingOptions, average_rotations
from photogram.sfm.tracks import Tracks, build_tracks
from photogram.sfm.view_graph import check_cycle_consistency

logger = logging.getLogger(__name__)

__all__ = ["GlobalMapperOptions", "GlobalMappingReport", "global_mapping", "select_positioning_tracks"]

ROTATION_CONFIGS = (TwoViewConfiguration.CALIBRATED, TwoViewConfiguration.PLANAR)


@dataclass(frozen=True)
class GlobalMapperOptions:
    """Options of :func:`global_mapping` (the adjustment, triangulation and filtering thresholds are the
    :class:`photogram.sfm.incremental.MapperOptions` shared with the incremental mapper).

    Attributes:
        rotation: the rotation averaging's options.
        positioning: the global positioning's options.
        min_pair_inliers: a verified pair enters the view graph with this many inliers (GLOMAP: 30).
        max_rotation_residual_deg: after the first averaging, pairs whose relative rotation is further
            than this from the averaged rotations are removed (GLOMAP: 10°).
        positioning_tracks_per_image: the longest tracks are chosen for positioning until every image
            has this many (GLOMAP's ``track_required_tracks_per_view``); the rest are only triangulated.
        positioning_min_track_length: tracks seen in fewer images do not enter positioning.
        positioning_max_angle_deg: after positioning, observations whose bearing is further than this from
            the direction to their point mark a bad image (reported); GLOMAP filters at 1° (2° without a
            prior focal length).
        ba_rounds: rounds of global adjustment and filtering before the retriangulation.
    """

    rotation: RotationAveragingOptions = field(default_factory=RotationAveragingOptions)
    positioning: PositioningOptions = field(default_factory=PositioningOptions)
    min_pair_inliers: int = 30
    max_rotation_residual_deg: float = 10.0
    positioning_tracks_per_image: int = 100
    positioning_min_track_length: int = 3
    positioning_max_angle_deg: float = 2.0
    ba_rounds: int = 2


@dataclass
class GlobalMappingReport(MappingReport):
    """:class:`photogram.sfm.incremental.MappingReport` and what the global steps did.

    Attributes:
        removed_pairs: (id1, id2) -> why the pair left the view graph (cycle check, rotation residual).
        rotation_averaging: per model (component), the rotation averaging's summary
            (:meth:`photogram.sfm.rotation_averaging.RotationAveragingResult.to_json`).
        positioning: per model, the positioning's summary
            (:meth:`photogram.sfm.global_positioning.PositioningResult.to_json`).
        seconds: wall time per step.
    """

    removed_pairs: dict[tuple[int, int], str] = field(default_factory=dict)
    rotation_averaging: list[dict] = field(default_factory=list)
    positioning: list[dict] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)

    def section(self, names: dict[int, str] | None = None) -> dict:
        """The report section ``reports/global_mapping.json``: residuals, removed pairs, convergence."""
        names = names or {}

        def name(i: int) -> str:
            return names.get(i, str(i))

        removed = [f"{name(a)} - {name(b)}: {why}" for (a, b), why in sorted(self.removed_pairs.items())]
        return {"title": "Global mapping (rotation averaging, global positioning)",
                "rotation averaging": self.rotation_averaging, "global positioning": self.positioning,
                "removed pairs": removed or ["none"], "seconds": {k: round(v, 3) for k, v in self.seconds.items()}}


def _view_graph(geometries: dict[tuple[int, int], TwoViewGeometry], options: MapperOptions,
                global_options: GlobalMapperOptions, report: GlobalMappingReport):
    """The pairs with a relative rotation that enter rotation averaging, after the inlier and cycle checks."""
    kept = {}
    for pair, g in geometries.items():
        if g.num_inliers and g.cam2_from_cam1 is not None and g.config in ROTATION_CONFIGS:
            if g.num_inliers >= global_options.min_pair_inliers:
                kept[pair] = g
    if options.cycle_consistency is not None:
        report.cycle_check = check_cycle_consistency(kept, options.cycle_consistency)
        kept = report.cycle_check.filter(kept)
        for pair, removed in report.cycle_check.removed.items():
            report.removed_pairs[pair] = (f"broke cycle with image {removed.third_image} by "
                                          f"{removed.cycle_error_deg:.1f} deg (view-graph cycle check)")
        for line in report.cycle_check.lines()[:20]:
            logger.info("global mapping: %s", line)
    return kept


def _components(num_images: int, edges: np.ndarray) -> np.ndarray:
    """(N,) connected-component label of each image index under the (E, 2) edges."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(num_images, num_images))
    return connected_components(graph, directed=False)[1]


def _average(index_of: dict[int, int], pairs: list[tuple[int, int]], geometries, global_options, report,
             num_images: int):
    """Rotation averaging of the view graph's component that the spanning tree reaches, twice: once on all
    its pairs, and again after the pairs with a large residual are removed. Returns (result, kept pairs)."""
    edges = np.array([(index_of[a], index_of[b]) for a, b in pairs], dtype=np.int64).reshape(-1, 2)
    relative = np.array([geometries[p].cam2_from_cam1.rotation for p in pairs]).reshape(-1, 3, 3)
    weights = np.array([geometries[p].num_inliers for p in pairs], dtype=np.float64)
    first = average_rotations(num_images, edges, relative, weights, global_options.rotation)
    residual = first.residuals_deg
    bad = np.isfinite(residual) & (residual > global_options.max_rotation_residual_deg)
    for k in np.flatnonzero(bad):
        report.removed_pairs[pairs[k]] = (f"its relative rotation is {residual[k]:.1f} deg from the averaged "
                                          "rotations")
    solved_edges = np.isfinite(residual) & ~bad
    if not np.any(solved_edges):
        return first, []
    kept = [p for p, ok in zip(pairs, solved_edges, strict=True) if ok]
    second = average_rotations(num_images, edges[solved_edges], relative[solved_edges], weights[solved_edges],
                               global_options.rotation, initial=first.rotations)
    return second, [p for p, ok in zip(kept, second.solved[edges[solved_edges]].all(axis=1), strict=True) if ok]


@numba.njit(cache=True)
def _select_tracks_kernel(order, track_ptr, node_image, num_images, required):  # pragma: no cover - numba
    count = np.zeros(num_images, dtype=np.int64)
    chosen = np.zeros(len(track_ptr) - 1, dtype=np.bool_)
    left = num_images
    for t in order:
        need = False
        for k in range(track_ptr[t], track_ptr[t + 1]):
            if count[node_image[k]] < required:
                need = True
                break
        if not need:
            continue
        chosen[t] = True
        for k in range(track_ptr[t], track_ptr[t + 1]):
            i = node_image[k]
            count[i] += 1
            if count[i] == required:
                left -= 1
        if left <= 0:
            break
    return chosen


def select_positioning_tracks(tracks: Tracks, in_model: np.ndarray, required: int, min_length: int = 2) -> np.ndarray:
    """Track ids for positioning: the longest tracks first (by their images in the model), each taken
    while one of its images has fewer than ``required`` chosen tracks (GLOMAP's track selection).

    Args:
        tracks: the tracks of all images.
        in_model: (I,) bool per image index of ``tracks`` (the component being positioned).
        required: tracks wanted per image.
        min_length: tracks with fewer images in the model are not used.
    Returns:
        (T,) chosen track ids.
    """
    node_image, _ = tracks.split(tracks.track_nodes)
    inside = in_model[node_image]
    length = np.add.reduceat(inside.astype(np.int64), tracks.track_ptr[:-1]) if len(inside) else np.zeros(0, int)
    length = np.where(np.diff(tracks.track_ptr) > 0, length, 0)
    usable = np.flatnonzero(length >= min_length)
    order = usable[np.argsort(-length[usable], kind="stable")]
    image_of_node = np.where(inside, node_image, len(in_model))  # outside the model: a sink image
    chosen = _select_tracks_kernel(order.astype(np.int64), tracks.track_ptr.astype(np.int64),
                                   image_of_node.astype(np.int64), len(in_model) + 1, required)
    return np.flatnonzero(chosen)


def _positioning_problem(tracks: Tracks, track_ids: np.ndarray, in_model: np.ndarray, rotations: np.ndarray,
                         cameras: dict[int, Camera], images: dict[int, Image]):
    """(obs_image, obs_point, world bearings) of the chosen tracks' observations in the model's images."""
    lengths = np.diff(tracks.track_ptr)[track_ids]
    offsets = np.repeat(tracks.track_ptr[track_ids] - (np.cumsum(lengths) - lengths), lengths)
    nodes = tracks.track_nodes[offsets + np.arange(lengths.sum())]
    point = np.repeat(np.arange(len(track_ids)), lengths)
    image, keypoint = tracks.split(nodes)
    inside = in_model[image]
    image, keypoint, point = image[inside], keypoint[inside], point[inside]
    bearings = np.empty((len(image), 3))
    for k in np.unique(image):  # one vectorised unprojection per image
        sel = image == k
        record = images[int(tracks.image_ids[k])]
        rays = cameras[record.camera_id].unproject(record.keypoints[keypoint[sel]])
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        bearings[sel] = rays @ rotations[k]  # R^T v for each row: the bearing in the world frame
    return image, point, bearings


def _position_component(mapper: IncrementalMapper, tracks: Tracks, in_model: np.ndarray, rotations: np.ndarray,
                        cameras, images, global_options: GlobalMapperOptions):
    """Camera centres of the model's images by global positioning from the bearings; sets their poses in
    ``mapper`` (the GPS priors enter at its first adjustment)."""
    track_ids = select_positioning_tracks(tracks, in_model, global_options.positioning_tracks_per_image,
                                          global_options.positioning_min_track_length)
    obs_image, obs_point, bearings = _positioning_problem(tracks, track_ids, in_model, rotations, cameras, images)
    result = global_positions(len(tracks.image_ids), len(track_ids), obs_image, obs_point, bearings,
                              global_options.positioning)
    for k in np.flatnonzero(in_model & np.all(np.isfinite(result.centres), axis=1)):
        image_id = int(tracks.image_ids[k])
        rotation = rotations[k]
        mapper.rec.images[image_id].cam_from_world = Rigid3(rotation, -rotation @ result.centres[k])
        mapper.order.append(image_id)
    return result


def global_mapping(cameras: dict[int, Camera], images: dict[int, Image],
                   geometries: dict[tuple[int, int], TwoViewGeometry], options: MapperOptions | None = None,
                   rng: np.random.Generator | None = None, position_priors=None,
                   global_options: GlobalMapperOptions | None = None
                   ) -> tuple[list[Reconstruction], GlobalMappingReport]:
    """Reconstruct every connected part of the view graph globally (see the module docstring).

    Args:
        cameras: camera id -> intrinsics (initial values; refined per ``options``).
        images: image id -> :class:`Image` with keypoints (poses ignored).
        geometries: verified pairs (id1 < id2) with their inlier matches and relative poses.
        options: the shared mapper options (adjustment, triangulation and filtering thresholds, cycle check).
        rng: the PnP RANSAC of the images left out of the view graph's models (default: seeded with 0).
        position_priors: :class:`photogram.geo.PositionPriors` (GPS, local ENU metres): every global
            adjustment maps the model onto them and adds their residuals, so the models come out in their frame.
        global_options: :class:`GlobalMapperOptions`.
    Returns:
        (models, largest first; :class:`GlobalMappingReport`).
    """
    options = options or MapperOptions()
    global_options = global_options or GlobalMapperOptions()
    report = GlobalMappingReport()
    start = time.perf_counter()
    image_ids = np.array(sorted(images), dtype=np.int64)
    index_of = {int(i): k for k, i in enumerate(image_ids)}
    graph = _view_graph(geometries, options, global_options, report)
    report.seconds["view graph"] = time.perf_counter() - start

    models: list[IncrementalMapper] = []
    remaining = sorted(graph)
    with ProgressBar(len(image_ids), desc="global mapping", unit="img") as bar:
        while remaining:
            tick = time.perf_counter()
            edges = np.array([(index_of[a], index_of[b]) for a, b in remaining], dtype=np.int64)
            labels = _components(len(image_ids), edges)
            largest = np.bincount(labels[edges[:, 0]]).argmax()
            component = [p for p, e in zip(remaining, edges, strict=True) if labels[e[0]] == largest]
            if len({i for p in component for i in p}) < max(options.min_model_images, 2):
                break
            averaged, kept = _average(index_of, component, graph, global_options, report, len(image_ids))
            in_component = set(component)
            remaining = [p for p in remaining if p not in in_component]
            report.seconds["rotation averaging"] = report.seconds.get("rotation averaging", 0.0) + \
                time.perf_counter() - tick
            in_model = np.zeros(len(image_ids), dtype=bool)
            for a, b in kept:
                in_model[index_of[a]] = in_model[index_of[b]] = True
            if in_model.sum() < max(options.min_model_images, 2):
                continue
            report.rotation_averaging.append(averaged.to_json())
            mapper = _refine_component(cameras, images, graph, kept, in_model, averaged.rotations, options,
                                       global_options, position_priors, report)
            bar.update(len(mapper.order))
            if len(mapper.order) >= max(options.min_model_images, 2):
                models.append(mapper)
            # pairs between the model's images that were not used stay out of later components
            remaining = [p for p in remaining if not (in_model[index_of[p[0]]] or in_model[index_of[p[1]]])]

    models.sort(key=lambda m: -len(m.rec.registered_image_ids()))
    tick = time.perf_counter()
    pnp_rng = rng if rng is not None else np.random.default_rng(0)
    added = _add_left_out_images(models, images, geometries, report, options, pnp_rng)
    if added:
        logger.info("global mapping: %d images left out of the view graph's models registered by PnP", added)
    report.seconds["left-out images"] = time.perf_counter() - tick
    recs = [m.rec for m in models]
    for k, (mapper, rec) in enumerate(zip(models, recs, strict=True)):
        for image_id in rec.registered_image_ids():
            report.registered[image_id] = k
        report.registration_order[k] = [i for i in mapper.order if rec.images[i].registered]
        if mapper.focal_held:
            report.focal_held[k] = mapper.focal_held
        if mapper.attitude_fit is not None:
            report.attitude[k] = mapper.attitude_fit.to_dict()
    _explain_unregistered(images, geometries, graph, models, report)
    report.seconds["total"] = time.perf_counter() - start
    return recs, report


def _refine_component(cameras, images, graph, kept, in_model, rotations, options: MapperOptions,
                      global_options: GlobalMapperOptions, priors, report: GlobalMappingReport) -> IncrementalMapper:
    """Positioning, triangulation and the adjustment rounds of one component."""
    tick = time.perf_counter()
    image_ids = np.array(sorted(images), dtype=np.int64)
    tracks = build_tracks(image_ids, np.array([len(images[int(i)].keypoints) for i in image_ids]),
                          {pair: graph[pair].inlier_matches for pair in kept},
                          pair_weights={pair: graph[pair].num_inliers for pair in kept})
    mapper = IncrementalMapper(cameras, images, tracks, options, pair_rotations({p: graph[p] for p in kept}), priors)
    positioned = _position_component(mapper, tracks, in_model, rotations, cameras, images, global_options)
    report.positioning.append(positioned.to_json())
    report.seconds["positioning"] = report.seconds.get("positioning", 0.0) + time.perf_counter() - tick
    tick = time.perf_counter()
    mapper.retriangulate()
    for _ in range(global_options.ba_rounds):
        mapper.adjust_global()
        mapper.filter()
        mapper.complete_tracks()
    mapper.retriangulate()
    mapper.complete_tracks()
    mapper.adjust_global(final=True)
    mapper.filter()
    for image_id in list(mapper.order):  # a pose that kept too few points is not a registration
        observations = mapper.rec.images[image_id].num_points3d
        if observations < options.abs_pose_min_num_inliers_weak:
            mapper.deregister(image_id, f"only {observations} of its observations survived the adjustment")
    report.seconds["triangulation and adjustment"] = report.seconds.get("triangulation and adjustment", 0.0) + \
        time.perf_counter() - tick
    logger.info("global mapping: model of %d images, %d points", len(mapper.order), len(mapper.rec.points3d))
    return mapper


def _add_left_out_images(models: list[IncrementalMapper], images, geometries, report: GlobalMappingReport,
                         options: MapperOptions, rng: np.random.Generator) -> int:
    """Register the images that no model holds, as the incremental mapper would, by PnP RANSAC on the
    points that their verified pairs see, including the pairs too weak for the view graph (fewer than
    ``min_pair_inliers`` inliers: a view at the end of a strip, or of feature-poor structure, may have
    only such pairs) but not those the cycle or rotation checks removed. The pose must be strong, or weak
    and confirmed by its pairs' relative rotations (:meth:`IncrementalMapper.register`); it is then
    adjusted locally with its neighbours and kept when enough observations survive. Models are offered the
    images largest first, again until none registers (a new image may bring in the next). The points of
    the global solve are not re-triangulated, so the weak pairs cannot disturb them. Returns how many
    images were registered."""
    pairs_of: dict[int, list[tuple[int, TwoViewGeometry, bool]]] = {}
    for (a, b), g in geometries.items():
        if g.num_inliers and (a, b) not in report.removed_pairs:
            pairs_of.setdefault(a, []).append((b, g, True))
            pairs_of.setdefault(b, []).append((a, g, False))
    rotations = pair_rotations({p: g for p, g in geometries.items() if p not in report.removed_pairs})
    held = {i for m in models for i in m.order}
    added = 0
    for mapper in models:
        progress = True
        while progress:
            progress = False
            in_model = set(mapper.order)
            for image_id in sorted(i for i in pairs_of if i not in held):
                if mapper.deregistered.get(image_id, 0) >= options.max_deregistrations:
                    continue
                visible = np.full(len(images[image_id].keypoints), -1, dtype=np.int64)
                for other, g, first in pairs_of[image_id]:
                    if other not in in_model:
                        continue
                    mine, theirs = (g.inlier_matches[:, 0], g.inlier_matches[:, 1]) if first else \
                        (g.inlier_matches[:, 1], g.inlier_matches[:, 0])
                    pids = mapper.rec.images[other].point3d_ids[theirs]
                    free = (pids >= 0) & (visible[mine] < 0)
                    visible[mine[free]] = pids[free]
                if int((visible >= 0).sum()) < options.abs_pose_min_num_inliers_weak:
                    continue
                mapper.pair_rotations[image_id] = rotations.get(image_id, [])
                if not mapper.register(image_id, rng, visible=visible).success:
                    continue
                mapper.adjust_local(image_id)
                observations = mapper.rec.images[image_id].num_points3d
                if observations < options.abs_pose_min_num_inliers_weak:
                    mapper.deregister(image_id, f"only {observations} of its observations survived the adjustment")
                    continue
                held.add(image_id)
                in_model.add(image_id)
                added += 1
                progress = True
    return added


def _explain_unregistered(images, geometries, graph, models: list[IncrementalMapper], report: GlobalMappingReport):
    """Why each image not in a model is not: no features, no verified pair, no pair left in the view
    graph, or its pose lost its points."""
    connected = {i for pair, g in geometries.items() if g.num_inliers for i in pair}
    in_graph = {i for pair in graph if pair not in report.removed_pairs for i in pair}
    for image_id in sorted(images):
        if image_id in report.registered:
            continue
        num_features = len(images[image_id].keypoints)
        attempts = [m.attempts[image_id] for m in models if image_id in m.attempts]
        if num_features < MIN_FEATURES_TO_MATCH:
            why = f"too few features ({num_features}): a blank, uniform or featureless image"
        elif image_id not in connected:
            why = "no verified image pair (no overlap with the other images)"
        elif attempts:
            why = attempts[0].reason
        elif image_id not in in_graph:
            why = "none of its verified pairs has a relative pose that passed the view-graph checks"
        else:
            why = "its component of the view graph is too small for a model"
        report.unregistered_reasons[image_id] = why
