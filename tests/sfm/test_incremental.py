"""Tracks and incremental mapping on seeded synthetic scenes with known truth."""

from __future__ import annotations

import itertools

import numpy as np

from photogram.geometry.rigid import Rigid3, umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.reconstruction import Image
from photogram.scene.synthetic import default_camera, random_multi_view_scene
from photogram.sfm.incremental import MapperOptions, incremental_mapping
from photogram.sfm.tracks import build_tracks


def test_tracks_union_find_and_inconsistent_tracks_dropped() -> None:
    # image 0 kp 0 -- image 1 kp 0 -- image 2 kp 0 : one track of 3
    # image 0 kp 1 -- image 1 kp 1 and image 1 kp 2 -- image 0 kp 1 ... kp1/kp2 of image 1 in one track: dropped
    matches = {(1, 2): np.array([[0, 0], [1, 1], [1, 2]]), (2, 3): np.array([[0, 0]])}
    tracks = build_tracks(np.array([1, 2, 3]), np.array([3, 3, 3]), matches)
    assert tracks.num_tracks == 1
    nodes = tracks.track_nodes[tracks.track_ptr[0]:tracks.track_ptr[1]]
    images, keypoints = tracks.split(nodes)
    assert sorted(zip(images.tolist(), keypoints.tolist(), strict=True)) == [(0, 0), (1, 0), (2, 0)]
    assert tracks.track_of[tracks.node(0, 1)] == -1


def _synthetic_inputs(seed: int, num_views: int = 6, noise: float = 0.5):
    rng = np.random.default_rng(seed)
    camera = default_camera("SIMPLE_RADIAL")
    scene = random_multi_view_scene(rng, num_views, 400, camera=camera, noise_px=noise)
    images, keypoint_of_point = {}, []
    for k in range(num_views):
        sel = scene.image_index == k
        order = rng.permutation(int(sel.sum()))  # keypoints in random order
        pts = scene.point_index[sel][order]
        images[k + 1] = Image(k + 1, f"{k:03d}.png", 1, None, scene.observations[sel][order])
        keypoint_of_point.append({int(p): i for i, p in enumerate(pts)})
    geometries = {}
    for a, b in itertools.combinations(range(num_views), 2):
        common = sorted(set(keypoint_of_point[a]) & set(keypoint_of_point[b]))
        matches = np.array([[keypoint_of_point[a][p], keypoint_of_point[b][p]] for p in common]).reshape(-1, 2)
        geometries[(a + 1, b + 1)] = estimate_two_view_geometry(images[a + 1].keypoints, images[b + 1].keypoints,
                                                                matches, camera, camera,
                                                                TwoViewGeometryOptions(max_error=2.0))
    return scene, {1: camera.copy()}, images, geometries


def test_incremental_mapping_registers_all_and_matches_truth() -> None:
    scene, cameras, images, geometries = _synthetic_inputs(0)
    models, report = incremental_mapping(cameras, images, geometries,
                                         MapperOptions(init_min_tri_angle_deg=4.0, refine_focal=False,
                                                       refine_extra=False))
    assert len(models) == 1 and not report.unregistered_reasons
    rec = models[0]
    assert len(rec.registered_image_ids()) == 6
    assert rec.mean_reprojection_error() < 1.0
    ids = rec.registered_image_ids()
    centers = np.stack([rec.images[i].cam_from_world.projection_center() for i in ids])
    truth = np.stack([scene.cams_from_world[i - 1].projection_center() for i in ids])
    sim = umeyama(centers, truth)
    assert np.sqrt(np.mean(np.sum((sim.apply(centers) - truth) ** 2, axis=1))) < 0.02
    for i, j in itertools.combinations(ids, 2):
        est = rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()
        gt = scene.cams_from_world[j - 1] * scene.cams_from_world[i - 1].inverse()
        assert relative_rotation_error_deg(est.rotation, gt.rotation) < 0.2


def test_disconnected_image_is_reported() -> None:
    _, cameras, images, geometries = _synthetic_inputs(1, num_views=4)
    images[9] = Image(9, "lonely.png", 1, None, np.random.default_rng(0).uniform(0, 500, (50, 2)))
    models, report = incremental_mapping(cameras, images, geometries, MapperOptions(init_min_tri_angle_deg=4.0))
    assert report.unregistered_reasons[9].startswith("no verified image pair")
    assert len(models[0].registered_image_ids()) == 4
    images[10] = Image(10, "blank.png", 1, None, np.zeros((3, 2)))
    _, report = incremental_mapping(cameras, images, geometries, MapperOptions(init_min_tri_angle_deg=4.0))
    assert report.unregistered_reasons[10].startswith("too few features (3)")
    assert isinstance(models[0].images[1].cam_from_world, Rigid3)


def test_local_bundle_adjustment_path() -> None:
    """With global BA only every 50 % of growth, the local adjustments keep the model accurate."""
    scene, cameras, images, geometries = _synthetic_inputs(2, num_views=8)
    models, _ = incremental_mapping(cameras, images, geometries,
                                    MapperOptions(init_min_tri_angle_deg=4.0, refine_focal=False, refine_extra=False,
                                                  small_model_images=3, global_ba_growth=0.5))
    rec = models[0]
    assert len(rec.registered_image_ids()) == 8
    assert rec.mean_reprojection_error() < 1.0
    ids = rec.registered_image_ids()
    for i, j in itertools.combinations(ids, 2):
        est = rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()
        gt = scene.cams_from_world[j - 1] * scene.cams_from_world[i - 1].inverse()
        assert relative_rotation_error_deg(est.rotation, gt.rotation) < 0.3


def test_pose_that_contradicts_every_verified_pair_is_not_registered(caplog) -> None:
    # image 6's pairs all claim a relative rotation 30 degrees away from the truth (what matches on
    # symmetric structure give): its PnP pose, taken as weak (below 10**6 inliers), contradicts each, so
    # it stays out; with the check off (180 degrees), or its pose taken as strong, it is registered
    _, cameras, images, geometries = _synthetic_inputs(0)
    twist = Rigid3.from_rotvec(np.radians([0.0, 30.0, 0.0]), np.zeros(3))
    for pair, g in geometries.items():
        if 6 in pair:
            g.cam2_from_cam1 = twist * g.cam2_from_cam1
    options = dict(init_min_tri_angle_deg=4.0, refine_focal=False, refine_extra=False)
    weak = dict(abs_pose_pair_check_max_inliers=10**6)
    caplog.set_level("INFO", logger="photogram.sfm.mapper")
    models, report = incremental_mapping(cameras, images, geometries, MapperOptions(**weak, **options))
    assert 6 not in report.registered and len(models[0].registered_image_ids()) == 5
    assert "image 6 not registered: its pose disagrees with each of its verified pairs" in caplog.text
    why = report.unregistered_reasons[6]  # the report says why, with the best attempt's figures
    assert why.startswith("its pose disagrees with each of its verified pairs") and "0 of 5 pairs agree" in why
    models, report = incremental_mapping(cameras, images, geometries,
                                         MapperOptions(abs_pose_max_pair_rotation_deg=180.0, **weak, **options))
    assert 6 in report.registered
    models, report = incremental_mapping(cameras, images, geometries, MapperOptions(**options))
    assert 6 in report.registered
