"""Descriptor matching against a brute-force reference and OpenCV's BFMatcher; SIFT coordinates."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.features.matching import MatchingOptions, match_descriptors
from photogram.features.sift import SiftOptions, extract_sift


def _reference(d1, d2, ratio, mutual, max_distance):
    dist = np.linalg.norm(d1[:, None, :].astype(np.float64) - d2[None, :, :], axis=2)
    order = np.argsort(dist, axis=1)
    best, second = dist[np.arange(len(d1)), order[:, 0]], dist[np.arange(len(d1)), order[:, 1]]
    keep = (best < ratio * second) & (best <= max_distance)
    i1 = np.flatnonzero(keep)
    i2 = order[keep, 0]
    if mutual:
        back = np.argmin(dist, axis=0)
        ok = back[i2] == i1
        i1, i2 = i1[ok], i2[ok]
    return np.column_stack([i1, i2])


@pytest.mark.parametrize("mutual", [True, False])
def test_matches_equal_brute_force_reference(mutual: bool) -> None:
    rng = np.random.default_rng(0)
    d2 = rng.random((700, 128)).astype(np.float32)
    d2 /= np.linalg.norm(d2, axis=1, keepdims=True)
    # 300 noisy copies of rows of d2, then 200 unrelated rows
    src = rng.choice(700, 300, replace=False)
    d1 = np.vstack([d2[src] + rng.normal(scale=0.02, size=(300, 128)), rng.random((200, 128))]).astype(np.float32)
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)
    options = MatchingOptions(ratio=0.8, mutual=mutual, max_distance=0.7)
    ours = match_descriptors(d1, d2, options, chunk=128)
    ref = _reference(d1, d2, 0.8, mutual, 0.7)
    assert np.array_equal(ours, ref)
    # tiles of other shapes (ragged last tiles in both directions) give the same matches
    assert np.array_equal(match_descriptors(d1, d2, options, chunk=96, col_chunk=150), ref)
    # the true matches are found
    assert np.mean(ours[:, 1][ours[:, 0] < 300] == src[ours[:, 0][ours[:, 0] < 300]]) == 1.0
    assert np.count_nonzero(ours[:, 0] < 300) > 280


def test_same_as_opencv_bfmatcher() -> None:
    rng = np.random.default_rng(1)
    d2 = rng.random((400, 64)).astype(np.float32)
    d1 = (d2[rng.permutation(400)[:250]] + rng.normal(scale=0.05, size=(250, 64))).astype(np.float32)
    ours = match_descriptors(d1, d2, MatchingOptions(ratio=0.9, mutual=False, max_distance=np.inf))
    knn = cv2.BFMatcher(cv2.NORM_L2).knnMatch(d1, d2, k=2)
    ref = [(i, m[0].trainIdx) for i, m in enumerate(knn) if m[0].distance < 0.9 * m[1].distance]
    assert [tuple(r) for r in ours] == ref


def test_degenerate_inputs() -> None:
    assert match_descriptors(np.zeros((1, 8)), np.zeros((5, 8))).shape == (0, 2)
    with pytest.raises(ValueError, match="same D"):
        match_descriptors(np.zeros((4, 8)), np.zeros((4, 9)))


def test_sift_keypoints_are_full_resolution_colmap_pixels() -> None:
    """A blob at a known place is found there whether detection ran at full size or downscaled."""
    image = np.full((600, 800), 40, dtype=np.uint8)
    cv2.circle(image, (500, 300), 12, 230, -1)  # OpenCV centre (500, 300) -> COLMAP (500.5, 300.5)
    image = cv2.GaussianBlur(image, (0, 0), 2.0)
    for max_size in (0, 400):
        feats = extract_sift(image, SiftOptions(max_image_size=max_size, contrast_threshold=0.01))
        d = np.linalg.norm(feats.xy - np.array([500.5, 300.5]), axis=1)
        assert d.min() < 1.0, f"max_image_size={max_size}: nearest keypoint {d.min():.2f} px away"


def test_harris_corners_are_found_and_match_across_a_shift() -> None:
    from photogram.features.harris import HarrisOptions, extract_harris

    rng = np.random.default_rng(3)
    image = np.zeros((480, 640), dtype=np.uint8)
    for _ in range(150):
        x, y = int(rng.integers(10, 600)), int(rng.integers(10, 440))
        cv2.rectangle(image, (x, y), (x + int(rng.integers(8, 30)), y + int(rng.integers(8, 30))),
                      int(rng.integers(60, 255)), -1)
    shifted = np.roll(image, (7, 11), axis=(0, 1))
    a = extract_harris(image, HarrisOptions(max_image_size=0))
    b = extract_harris(shifted, HarrisOptions(max_image_size=0))
    assert len(a) > 200 and len(b) > 200
    m = match_descriptors(a.descriptors, b.descriptors)
    shift = b.xy[m[:, 1]] - a.xy[m[:, 0]]
    good = np.linalg.norm(shift - np.array([11.0, 7.0]), axis=1) < 0.5
    assert good.sum() > 100 and good.mean() > 0.9


def test_guided_matching_recovers_ratio_test_losses() -> None:
    """Descriptors made ambiguous (a near-duplicate elsewhere in image 2) fail the global ratio test
    but are recovered in the epipolar band, and every guided match is a true one."""
    from photogram.features.guided import guided_matches
    from photogram.geometry.relative_pose import fundamental_from_relative_pose
    from photogram.scene.synthetic import random_two_view_scene

    rng = np.random.default_rng(4)
    scene = random_two_view_scene(rng, 400, noise_px=0.3)
    F = fundamental_from_relative_pose(scene.cam2_from_cam1, scene.camera1, scene.camera2)
    d = rng.random((400, 64)).astype(np.float32)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d1 = d + rng.normal(scale=0.01, size=d.shape).astype(np.float32)
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)
    # image 2: the true descriptors, plus a decoy copy of each of the first 200 at a random place
    decoys = d[:200] + rng.normal(scale=0.001, size=(200, 64)).astype(np.float32)
    decoys /= np.linalg.norm(decoys, axis=1, keepdims=True)
    d2 = np.vstack([d, decoys])
    x2 = np.vstack([scene.points2, rng.uniform(0, [scene.camera2.width, scene.camera2.height], size=(200, 2))])
    plain = match_descriptors(d1, d2)
    assert np.count_nonzero(plain[:, 0] < 200) < 50  # the decoys defeat the ratio test
    guided = guided_matches(scene.points1, x2, d1, d2, F, existing=plain, max_error=2.0)
    assert len(guided) > 120
    assert np.all(guided[:, 0] == guided[:, 1])  # all correct (no decoy, no wrong point)
