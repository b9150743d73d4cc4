"""Tracks of images without any keypoint (e.g. thermal images seen through 'none' preprocessing)."""

from __future__ import annotations

import numpy as np

from photogram.sfm.tracks import build_tracks


def test_no_keypoints_at_all_gives_no_tracks():
    tracks = build_tracks(np.array([1, 2, 3]), np.array([0, 0, 0]), {(1, 2): np.zeros((0, 2), dtype=np.int64)})
    assert len(tracks.track_ptr) == 1 and tracks.track_nodes.size == 0 and tracks.track_of.size == 0
