"""Two-view stereo: rectification from poses, disparity checks, depth in the reference view."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.dense.stereo import (
    StereoOptions,
    compute_disparity,
    fill_invalid_disparity,
    left_right_check,
    rectify_pair,
    refine_subpixel,
    two_view_depth,
)
from photogram.scene.render import box_room_scene, random_texture, render, render_depth
from photogram.scene.synthetic import look_at


@pytest.fixture(scope="module")
def room():
    return box_room_scene(np.random.default_rng(3))


@pytest.mark.parametrize("offset, layout", [((0.25, 0, 0), "identity"), ((-0.25, 0, 0), "mirror"),
                                            ((0, 0.25, 0), "transpose"), ((0, -0.25, 0), "transpose_mirror")])
def test_two_view_depth_matches_true_depth(room, offset, layout) -> None:
    camera = Camera("PINHOLE", 320, 240, [260.0, 260.0, 160.0, 120.0])
    c1 = np.array([0.3, -0.5, -2.5])
    target = np.array([0.2, 0.6, 2.0])
    pose1 = look_at(c1, target)
    # the second centre moves along the first camera's x (or y) axis: a horizontal (vertical) baseline
    c2 = c1 + pose1.rotation.T @ np.array(offset)
    pose2 = look_at(c2, target + pose1.rotation.T @ np.array(offset))
    img1, img2 = render(room, camera, pose1), render(room, camera, pose2)
    truth = render_depth(room, camera, pose1)
    depth, pair = two_view_depth(img1, img2, camera, pose1, camera, pose2, StereoOptions(),
                                 (np.nanmin(truth), np.nanmax(truth)))
    assert pair.layout == layout
    ok = np.isfinite(depth) & np.isfinite(truth)
    rel = np.abs(depth[ok] - truth[ok]) / truth[ok]
    assert ok.mean() > 0.6
    assert np.median(rel) < 0.01


def test_rectification_aligns_rows(room) -> None:
    camera = Camera("PINHOLE", 320, 240, [260.0, 260.0, 160.0, 120.0])
    pose1 = look_at(np.array([0.0, -0.5, -2.5]), np.array([0.2, 0.6, 2.0]))
    pose2 = look_at(np.array([0.4, -0.45, -2.4]), np.array([0.3, 0.6, 2.0]))
    pair = rectify_pair(camera, pose1, camera, pose2)
    # a world point seen by both lands on the same rectified row
    X = np.array([[0.1, 0.2, 3.0], [-1.0, 1.0, 3.5], [0.5, -0.5, 4.0]])
    rows = []
    for pose, R, P in ((pose1, pair.R1, pair.P1), (pose2, pair.R2, pair.P2)):
        xc = pose.apply(X) @ R.T
        px = xc @ P[:, :3].T + P[:, 3]
        rows.append(px[:, 1] / px[:, 2])
    np.testing.assert_allclose(rows[0], rows[1], atol=1e-6)


def test_no_baseline_is_an_error() -> None:
    camera = Camera("PINHOLE", 64, 48, [50.0, 50.0, 32.0, 24.0])
    pose = look_at(np.zeros(3), np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="no baseline"):
        rectify_pair(camera, pose, camera, pose)


def test_left_right_check_removes_inconsistent_pixels() -> None:
    left = np.full((2, 10), 2.0, dtype=np.float32)
    right = np.full((2, 10), 2.0, dtype=np.float32)
    right[0, 3] = 6.0  # the match of left (0, 5) disagrees
    out = left_right_check(left, right, 1.0)
    assert np.isnan(out[0, 5]) and np.isnan(out[:, :2]).all()  # x - d outside the right image
    assert np.isfinite(out[1, 2:]).all() and np.isfinite(out[0, 6:]).all()


def test_subpixel_disparity_of_a_shifted_texture() -> None:
    texture = cv2.cvtColor(random_texture(np.random.default_rng(1), 320, 160), cv2.COLOR_BGR2GRAY)
    texture = cv2.GaussianBlur(texture, (0, 0), 1.0)
    shift = 7.3
    M = np.array([[1.0, 0.0, -shift], [0.0, 1.0, 0.0]])
    right = cv2.warpAffine(texture, M, (320, 160), flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
    disp = compute_disparity(texture, right, StereoOptions(num_disparities=32, speckle_window=0))
    inner = disp[10:-10, 40:-10]
    assert np.isfinite(inner).mean() > 0.9
    assert abs(np.nanmedian(inner) - shift) < 0.15
    refined = refine_subpixel(texture, right, disp)
    assert abs(np.nanmedian(refined[10:-10, 40:-10]) - shift) < 0.15


def test_fill_invalid_takes_the_background_side() -> None:
    d = np.array([[5.0, np.nan, np.nan, 9.0, np.nan]], dtype=np.float32)
    np.testing.assert_array_equal(fill_invalid_disparity(d), [[5.0, 5.0, 5.0, 9.0, 9.0]])
