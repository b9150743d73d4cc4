"""Pair selection linear in N: GPS k-nearest (with a radius), images without GPS by name order, spec unions."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.features.pairs import gps_pairs, knn_pairs, parse_pair_spec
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
