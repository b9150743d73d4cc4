"""The incremental mapper's public steps on seeded synthetic scenes with known truth (issue 18): track
splitting, track completion, weak registrations confirmed by verified pairs, de-registration of a wrong
pose, and the merge of two models that share images."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from test_incremental import _synthetic_inputs

from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.scene.reconstruction import INVALID_POINT3D_ID
from photogram.sfm.incremental import MapperOptions
from photogram.sfm.mapper import IncrementalMapper, pair_rotations, visibility_score
from photogram.sfm.tracks import build_tracks

OPTIONS = MapperOptions(init_min_tri_angle_deg=4.0, refine_focal=False, refine_extra=False)


def _mapper(seed: int = 0, num_views: int = 6, options: MapperOptions = OPTIONS):
    scene, cameras, images, geometries = _synthetic_inputs(seed, num_views=num_views)
    ids = np.array(sorted(images))
    tracks = build_tracks(ids, np.array([len(images[int(i)].keypoints) for i in ids]),
                          {p: g.inlier_matches for p, g in geometries.items() if g.num_inliers},
                          pair_weights={p: g.num_inliers for p, g in geometries.items()})
    return scene, geometries, lambda: IncrementalMapper(cameras, images, tracks, options, pair_rotations(geometries))


def _rotation_errors(rec, scene) -> list[float]:
    ids = rec.registered_image_ids()
    return [float(relative_rotation_error_deg(
        (rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()).rotation,
        (scene.cams_from_world[j - 1] * scene.cams_from_world[i - 1].inverse()).rotation))
        for i, j in itertools.combinations(ids, 2)]


def test_inconsistent_track_keeps_its_consistent_part() -> None:
    # images 1, 2, 3: keypoint 0 is one scene point seen by all; the weak pair (1, 3) also matches
    # image 1's keypoint 0 with image 3's keypoint 1 (repeated structure), which joins two keypoints of
    # image 3 in one component
    matches = {(1, 2): np.array([[0, 0]]), (2, 3): np.array([[0, 0]]), (1, 3): np.array([[0, 1]])}
    dropped = build_tracks(np.array([1, 2, 3]), np.array([2, 2, 2]), matches)
    assert dropped.num_tracks == 0  # the old rule loses the whole point
    weights = {(1, 2): 200, (2, 3): 180, (1, 3): 20}
    split = build_tracks(np.array([1, 2, 3]), np.array([2, 2, 2]), matches, pair_weights=weights)
    assert split.num_tracks == 1
    images, keypoints = split.split(split.track_nodes[split.track_ptr[0]:split.track_ptr[1]])
    assert sorted(zip(images.tolist(), keypoints.tolist(), strict=True)) == [(0, 0), (1, 0), (2, 0)]
    assert split.track_of[split.node(2, 1)] == -1  # the wrong match is left out


def test_visibility_score_prefers_spread_points() -> None:
    rng = np.random.default_rng(0)
    corner = rng.uniform(0, 100, (200, 2))
    spread = rng.uniform(0, 1000, (200, 2))
    assert visibility_score(spread, 1000, 1000) > 3 * visibility_score(corner, 1000, 1000)
    assert visibility_score(np.zeros((0, 2)), 1000, 1000) == 0


def test_track_completion_links_observations_without_raising_the_error() -> None:
    _scene, geometries, make = _mapper(0)
    mapper = make()
    assert mapper.initialize((1, 2), geometries[(1, 2)])
    mapper.grow(set(range(1, 7)), np.random.default_rng(0))
    rec = mapper.rec
    assert len(rec.registered_image_ids()) == 6
    before_obs, before_error = rec.num_observations, rec.mean_reprojection_error()
    # unlink a third of image 4's observations, as a registration that linked only some inliers leaves them
    image = rec.images[4]
    linked = np.flatnonzero(image.point3d_ids != INVALID_POINT3D_ID)[::3]
    for kp in linked:
        point = rec.points3d[int(image.point3d_ids[kp])]
        keep = point.image_ids != 4
        point.image_ids, point.point2d_idxs = point.image_ids[keep], point.point2d_idxs[keep]
        image.point3d_ids[kp] = INVALID_POINT3D_ID
    assert rec.num_observations == before_obs - len(linked)
    added = mapper.complete_tracks()
    assert added >= 0.95 * len(linked)
    assert rec.num_observations >= before_obs - 0.05 * len(linked)
    assert rec.mean_reprojection_error() <= before_error + 0.05


def test_wrongly_posed_image_is_deregistered_and_comes_back_right() -> None:
    scene, geometries, make = _mapper(1)
    mapper = make()
    assert mapper.initialize((1, 2), geometries[(1, 2)])
    rng = np.random.default_rng(0)
    mapper.grow(set(range(1, 7)), rng)
    assert len(mapper.order) == 6
    # image 5 turned upside down about its optical axis: what symmetric structure gives
    flip = Rigid3.from_rotvec(np.array([0.0, 0.0, np.pi]), np.zeros(3))
    image = mapper.rec.images[5]
    image.cam_from_world = flip * image.cam_from_world
    removed = mapper.refine_model()
    assert removed == [5] and not mapper.rec.images[5].registered
    assert "de-registered" in mapper.attempts[5].reason
    mapper.grow(set(range(1, 7)), rng)
    assert len(mapper.order) == 6
    assert max(_rotation_errors(mapper.rec, scene)) < 0.3


def test_weak_registration_needs_the_pairs_to_agree() -> None:
    # every registration counts as weak (30-inlier rule out of reach): the pairs confirm the true poses
    weak = MapperOptions(init_min_tri_angle_deg=4.0, refine_focal=False, refine_extra=False,
                         abs_pose_min_num_inliers=10**6, abs_pose_pair_check_max_inliers=10**6)
    scene, geometries, make = _mapper(2, options=weak)
    mapper = make()
    assert mapper.initialize((1, 2), geometries[(1, 2)])
    mapper.grow(set(range(1, 7)), np.random.default_rng(0))
    assert len(mapper.order) == 6 and max(_rotation_errors(mapper.rec, scene)) < 0.3
    # the same with every pair of image 6 claiming a rotation 30 degrees off: unconfirmed, left out
    twist = Rigid3.from_rotvec(np.radians([0.0, 30.0, 0.0]), np.zeros(3))
    for pair, g in geometries.items():
        if 6 in pair:
            g.cam2_from_cam1 = twist * g.cam2_from_cam1
    mapper = IncrementalMapper(mapper.rec.cameras, {i: im for i, im in mapper.rec.images.items()}, mapper.tracks,
                               weak, pair_rotations(geometries))
    assert mapper.initialize((1, 2), geometries[(1, 2)])
    mapper.grow(set(range(1, 7)), np.random.default_rng(0))
    assert 6 not in mapper.order and len(mapper.order) == 5
    assert mapper.attempts[6].reason.startswith("a weakly supported pose that its verified pairs do not confirm")


def _two_overlapping_models(seed: int):
    """(scene, a model of views 1-5, a model of views 3-7) of one 7-view scene: three views in common."""
    scene, geometries, make = _mapper(seed, num_views=7)
    rng = np.random.default_rng(0)
    first, second = make(), make()
    assert first.initialize((1, 2), geometries[(1, 2)])
    first.grow({1, 2, 3, 4, 5}, rng)
    assert second.initialize((5, 6), geometries[(5, 6)])
    second.grow({3, 4, 5, 6, 7}, rng)
    return scene, first, second


@pytest.mark.parametrize("seed", [0, 3])
def test_two_models_sharing_images_merge_into_one(seed) -> None:
    scene, first, second = _two_overlapping_models(seed)
    assert set(first.order) == {1, 2, 3, 4, 5} and set(second.order) == {3, 4, 5, 6, 7}
    assert first.merge(second)
    rec = first.rec
    assert rec.registered_image_ids() == [1, 2, 3, 4, 5, 6, 7]
    assert rec.mean_reprojection_error() < 1.0
    assert max(_rotation_errors(rec, scene)) < 0.3
    # every point seen by the merged-in images reaches the first model's images too
    assert sum(p.track_length for p in rec.points3d.values()) > 1.2 * len(rec.points3d) * 2


def test_models_that_disagree_are_not_merged() -> None:
    _scene, first, second = _two_overlapping_models(0)
    flip = Rigid3.from_rotvec(np.array([0.0, 0.0, np.pi]), np.zeros(3))
    second.rec.images[4].cam_from_world = flip * second.rec.images[4].cam_from_world  # one common view wrong
    assert not first.merge(second)
    assert first.rec.registered_image_ids() == [1, 2, 3, 4, 5]


def test_a_pair_that_breaks_its_cycles_is_refused_before_mapping() -> None:
    from photogram.sfm.incremental import incremental_mapping

    scene, cameras, images, geometries = _synthetic_inputs(0, num_views=7)
    flip = Rigid3.from_rotvec(np.array([0.0, np.pi, 0.0]), np.zeros(3))  # what symmetric structure gives
    geometries[(2, 5)].cam2_from_cam1 = flip * geometries[(2, 5)].cam2_from_cam1
    models, report = incremental_mapping(cameras, images, geometries, OPTIONS)
    assert set(report.cycle_check.removed) == {(2, 5)}
    assert report.cycle_check.removed[(2, 5)].cycle_error_deg > 90
    assert any("removed pair (2, 5)" in line for line in report.cycle_check.lines())
    assert len(models) == 1 and len(models[0].registered_image_ids()) == 7
    assert max(_rotation_errors(models[0], scene)) < 0.3
