"""Pair selection linear in N: GPS k-nearest (with a radius), images without GPS by name order, ground-footprint
overlap from the metadata attitude and height, spec unions."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.attitude import world_from_airframe_camera
from photogram.features.pairs import ViewMetadata, gps_pairs, ground_footprints, knn_pairs, parse_pair_spec
from photogram.geo import PositionPriors
from photogram.pipeline import MatchConfig, image_pairs


def _grid(n_lines=4, per_line=10):
    xy = np.array([[13.7 * j, 36.6 * i] for i in range(n_lines) for j in range(per_line)])
    return np.column_stack([xy, np.full(len(xy), 80.0)])


def test_knn_pairs_grow_linearly():
    counts = []
    for lines in (2, 4, 8):
        pts = _grid(lines, 20)
        counts.append(len(knn_pairs(np.arange(1, len(pts) + 1), pts[:, :2], 6)))
    per_image = np.array(counts) / (np.array([2, 4, 8]) * 20)
    assert np.all(per_image <= 6) and np.ptp(per_image) < 1.0


def test_knn_radius_and_neighbours():
    pts = _grid(2, 5)
    pairs = knn_pairs(np.arange(1, 11), pts[:, :2], 3, max_distance=20.0)
    assert (1, 2) in pairs and all(abs(a - b) == 1 for a, b in pairs)  # 36.6 m across lines is beyond 20 m
    assert all(a < b for a, b in pairs)


def test_gps_pairs_with_images_without_gps():
    pts = _grid(2, 5)
    images = {k + 1: f"img{k:02d}.jpg" for k in range(10)}
    keep = np.array([k not in (3, 7) for k in range(10)])  # images 4 and 8 have no GPS
    priors = PositionPriors(np.arange(1, 11)[keep], pts[keep], np.repeat(np.eye(3)[None], keep.sum(), 0))
    pairs = gps_pairs(images, priors, 2)
    for lonely in (4, 8):
        assert (lonely - 1, lonely) in pairs and (lonely, lonely + 1) in pairs
    assert all(a < b for a, b in pairs)


def test_spec_union_and_errors():
    assert parse_pair_spec("gps:8+retrieval:5") == [("gps", ["8"]), ("retrieval", ["5"])]
    with pytest.raises(ValueError, match="unknown pair pattern"):
        parse_pair_spec("spiral")
    images = {1: "a", 2: "b", 3: "c", 4: "d", 5: "e"}
    assert image_pairs(images, MatchConfig(pairs="sequential:1")) == [(1, 2), (2, 3), (3, 4), (4, 5)]
    union = image_pairs(images, MatchConfig(pairs="sequential:1+sequential:2"))
    assert union == image_pairs(images, MatchConfig(pairs="sequential", sequential_window=2))
    with pytest.raises(ValueError, match="gps:K"):
        image_pairs(images, MatchConfig(pairs="gps"))


CALIBRATION = np.array([[1000.0, 0.0, 600.0], [0.0, 1000.0, 400.0], [0.0, 0.0, 1.0]])  # 1200 x 800 px


def _view(yaw: float, pitch: float, roll: float, height: float = 70.0) -> ViewMetadata:
    return ViewMetadata(world_from_airframe_camera(yaw, pitch, roll), height, CALIBRATION, (1200, 800))


def test_a_nadir_footprint_is_the_image_frame_scaled_by_height_over_focal():
    corners, samples = ground_footprints(np.array([[5.0, -3.0, 100.0]]), world_from_airframe_camera(0, 0, 0)[None],
                                         np.array([70.0]), CALIBRATION[None], np.array([[1200.0, 800.0]]))
    span = np.ptp(corners[0], axis=0)
    # heading north: the image's long side lies across the track (east), the short side along it
    assert span == pytest.approx([1200 * 70 / 1000, 800 * 70 / 1000])
    assert samples[0].mean(axis=0) == pytest.approx([5.0, -3.0])


def test_tilted_cameras_are_paired_by_where_they_look_not_where_they_are():
    # A, C and E look straight down (C and E 5 m apart, 60 m from A); B flies 10 m from A banked 40 deg
    # to the left (roll -40, heading north: the belly camera looks east), so its footprint lies over
    # C's and E's, about 60 m east of B; D is 200 m away, overlapping nothing
    centres = np.array([[0.0, 0.0, 70.0], [10.0, 0.0, 70.0], [60.0, 0.0, 70.0], [0.0, 200.0, 70.0],
                        [65.0, 0.0, 70.0]])
    images = {1: "a.jpg", 2: "b.jpg", 3: "c.jpg", 4: "d.jpg", 5: "e.jpg"}
    priors = PositionPriors(np.arange(1, 6), centres, np.repeat(np.eye(3)[None], 5, 0))
    views = {1: _view(0, 0, 0), 2: _view(0, 0, -40), 3: _view(0, 0, 0), 4: _view(0, 0, 0), 5: _view(0, 0, 0)}
    corners, _ = ground_footprints(centres[1:2], views[2].world_from_cam[None], np.array([70.0]),
                                   CALIBRATION[None], np.array([[1200.0, 800.0]]))
    assert corners[0, :, 0].mean() > 50.0  # B's footprint is east, over C and E
    by_distance = gps_pairs(images, priors, 1)
    by_footprint = gps_pairs(images, priors, 1, views=views)
    assert (1, 2) in by_distance and (2, 3) not in by_distance and (2, 5) not in by_distance
    assert (2, 3) in by_footprint or (2, 5) in by_footprint
    # every image keeps a neighbour, even the one whose footprint overlaps no other
    assert any(4 in pair for pair in by_footprint)


def test_footprints_need_every_gps_image_described():
    centres = np.array([[0.0, 0.0, 70.0], [10.0, 0.0, 70.0], [60.0, 0.0, 70.0]])
    images = {1: "a.jpg", 2: "b.jpg", 3: "c.jpg"}
    priors = PositionPriors(np.arange(1, 4), centres, np.repeat(np.eye(3)[None], 3, 0))
    partial = {1: _view(0, 0, 0), 2: _view(0, 0, -40)}  # C has no attitude: all by distance
    assert gps_pairs(images, priors, 1, views=partial) == gps_pairs(images, priors, 1)
