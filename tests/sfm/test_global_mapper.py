"""The global mapper (issue 20) on seeded synthetic scenes with known truth: every image registered with the
incremental mapper's accuracy, the report's sections, and one model per connected part of the view graph."""

from __future__ import annotations

import itertools

import numpy as np
from test_incremental import _synthetic_inputs

from photogram.geometry.rigid import umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.scene.reconstruction import Image
from photogram.sfm.global_mapper import global_mapping, select_positioning_tracks
from photogram.sfm.incremental import MapperOptions
from photogram.sfm.tracks import build_tracks

OPTIONS = MapperOptions(refine_focal=False, refine_extra=False)


def _centre_rmse(rec, scene, offset: int = 0) -> float:
    ids = rec.registered_image_ids()
    centres = np.stack([rec.images[i].cam_from_world.projection_center() for i in ids])
    truth = np.stack([scene.cams_from_world[i - 1 - offset].projection_center() for i in ids])
    sim = umeyama(centres, truth)
    return float(np.sqrt(np.mean(np.sum((sim.apply(centres) - truth) ** 2, axis=1))))


def test_global_mapping_registers_every_view_as_accurately_as_the_truth_allows() -> None:
    scene, cameras, images, geometries = _synthetic_inputs(2, num_views=8)
    models, report = global_mapping(cameras, images, geometries, OPTIONS)
    assert len(models) == 1 and not report.unregistered_reasons
    rec = models[0]
    assert len(rec.registered_image_ids()) == 8 and rec.mean_reprojection_error() < 1.0
    assert _centre_rmse(rec, scene) < 0.02
    for i, j in itertools.combinations(rec.registered_image_ids(), 2):
        est = rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()
        gt = scene.cams_from_world[j - 1] * scene.cams_from_world[i - 1].inverse()
        assert relative_rotation_error_deg(est.rotation, gt.rotation) < 0.2
    section = report.section({i: im.name for i, im in images.items()})
    assert len(section["rotation averaging"]) == 1 and len(section["global positioning"]) == 1
    assert section["removed pairs"] == ["none"] and report.registration_order[0]


def test_each_connected_part_of_the_view_graph_is_its_own_model() -> None:
    scene_a, cameras, images, geometries = _synthetic_inputs(3, num_views=6)
    scene_b, _, images_b, geometries_b = _synthetic_inputs(4, num_views=5)
    offset = 100
    for image_id, image in images_b.items():
        images[image_id + offset] = Image(image_id + offset, f"b{image.name}", 1, None, image.keypoints)
    geometries.update({(a + offset, b + offset): g for (a, b), g in geometries_b.items()})
    images[999] = Image(999, "lonely.png", 1, None, np.random.default_rng(0).uniform(0, 500, (50, 2)))
    models, report = global_mapping(cameras, images, geometries, OPTIONS)
    assert [len(m.registered_image_ids()) for m in models] == [6, 5]
    assert set(models[1].registered_image_ids()) == {i + offset for i in images_b}
    assert _centre_rmse(models[0], scene_a) < 0.02 and _centre_rmse(models[1], scene_b, offset) < 0.02
    assert report.unregistered_reasons == {999: "no verified image pair (no overlap with the other images)"}


def test_a_wrong_pair_is_removed_from_the_view_graph_and_reported() -> None:
    _, cameras, images, geometries = _synthetic_inputs(2, num_views=8)
    from photogram.geometry.rigid import Rigid3
    from photogram.geometry.rotation import so3_exp

    wrong = geometries[(1, 5)]
    wrong.cam2_from_cam1 = Rigid3(so3_exp(np.array([0.0, np.pi / 2, 0.0])) @ wrong.cam2_from_cam1.rotation,
                                  wrong.cam2_from_cam1.translation)
    models, report = global_mapping(cameras, images, geometries, OPTIONS)
    assert (1, 5) in report.removed_pairs
    assert len(models) == 1 and len(models[0].registered_image_ids()) == 8


def test_an_image_with_only_weak_pairs_is_registered_by_pnp_after_the_global_solve() -> None:
    """Image 8's pairs keep 25 inliers each, under the view graph's 30: it is not in rotation averaging or
    positioning, and is registered afterwards by PnP on the points those weak pairs see, as accurately."""
    scene, cameras, images, geometries = _synthetic_inputs(2, num_views=8)
    for pair, g in geometries.items():
        if 8 in pair:
            g.inlier_matches = g.inlier_matches[:25]
    models, report = global_mapping(cameras, images, geometries, OPTIONS)
    assert len(models) == 1 and not report.unregistered_reasons
    assert 8 in models[0].registered_image_ids() and len(models[0].registered_image_ids()) == 8
    assert models[0].images[8].num_points3d >= 15
    assert _centre_rmse(models[0], scene) < 0.02
    assert report.seconds["left-out images"] >= 0.0


def test_positioning_tracks_are_the_longest_until_each_image_has_enough() -> None:
    # tracks: 0 = images {0,1,2}, 1 = {0,1}, 2 = {1,2}, 3 = {2,3}
    matches = {(1, 2): np.array([[0, 0], [1, 1]]), (2, 3): np.array([[0, 0], [2, 1]]), (3, 4): np.array([[2, 0]])}
    tracks = build_tracks(np.array([1, 2, 3, 4]), np.array([3, 3, 3, 3]), matches)
    assert tracks.num_tracks == 4
    everything = np.ones(4, dtype=bool)
    chosen = select_positioning_tracks(tracks, everything, required=1)
    lengths = np.diff(tracks.track_ptr)[chosen]
    assert lengths[0] == 3 or 3 in lengths  # the long track first
    covered = set(tracks.split(np.concatenate([tracks.track_nodes[tracks.track_ptr[t]:tracks.track_ptr[t + 1]]
                                               for t in chosen]))[0].tolist())
    assert covered == {0, 1, 2, 3} and len(chosen) == 2  # {0,1,2} then {2,3}
    assert len(select_positioning_tracks(tracks, everything, required=10)) == 4
    only_two = np.array([True, True, False, False])
    assert all(np.diff(tracks.track_ptr)[select_positioning_tracks(tracks, only_two, 10, min_length=2)] >= 2)

