"""Stereo calibration and rectification on a rendered rig with a known relative pose."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.calibration.chessboard import Board, detect_board
from photogram.calibration.intrinsics import CalibrationOptions
from photogram.calibration.stereo import StereoOptions, calibrate_stereo, pair_views, rectified_pair_image, rectify_pair
from photogram.calibration.synthetic import random_board_poses, render_board_view
from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp

BOARD = Board.parse("9x6", 0.025)
LEFT_CAMERA = Camera("FULL_OPENCV", 640, 480, [520.0, 522.0, 330.0, 245.0, -0.25, 0.08, 0.001, -0.0005, -0.01, 0, 0, 0])
RIGHT_CAMERA = Camera("FULL_OPENCV", 640, 480, [525.0, 524.0, 318.0, 238.0, -0.2, 0.05, 0.0, 0.0, 0.0, 0, 0, 0])
CAM2_FROM_CAM1 = Rigid3(so3_exp(np.radians([0.5, -2.0, 0.8])), np.array([-0.1, 0.002, 0.003]))


def _inside(camera: Camera, pose: Rigid3, margin: float = 10.0) -> bool:
    corners = BOARD.object_points()[[0, 8, 45, 53]]
    px = camera.img_from_cam(pose.apply(corners))
    return bool(np.all(np.isfinite(px)) and px.min() > margin and px[:, 0].max() < 630 and px[:, 1].max() < 470)


@pytest.fixture(scope="module")
def stereo_views():
    rng = np.random.default_rng(11)
    poses = [p for p in random_board_poses(rng, BOARD, LEFT_CAMERA, 40, fill=(0.3, 0.5))
             if _inside(RIGHT_CAMERA, CAM2_FROM_CAM1 * p, 25.0)][:10]
    assert len(poses) >= 8
    left, right = [], []
    for k, pose in enumerate(poses):
        views = ((LEFT_CAMERA, pose, left, "left"), (RIGHT_CAMERA, CAM2_FROM_CAM1 * pose, right, "right"))
        for cam, p, out, tag in views:
            image = render_board_view(BOARD, cam, p, rng)
            det = detect_board(image, BOARD, name=f"{tag}{k:02d}.png")
            assert det is not None
            out.append((det, image))
    return left, right


def test_stereo_recovers_the_rig_and_rectifies(stereo_views) -> None:
    left, right = stereo_views
    st = calibrate_stereo([d for d, _ in left], [d for d, _ in right], BOARD)
    assert len(st.pairs) == len(left) and st.rms < 0.2
    # ~1 px of principal point error is ~0.1 deg of rotation
    assert relative_rotation_error_deg(st.cam2_from_cam1.rotation, CAM2_FROM_CAM1.rotation) < 0.3
    np.testing.assert_allclose(st.cam2_from_cam1.translation, CAM2_FROM_CAM1.translation, atol=1e-3)
    np.testing.assert_allclose(st.camera2.focal_length_x, 525.0, rtol=5e-3)
    assert np.median(st.vertical_disparity) < 0.1 and np.percentile(st.vertical_disparity, 95) < 0.5
    # E and F agree with the pose and the cameras (photogram pixels)
    det1, det2 = left[0][0], right[0][0]
    x1 = st.camera1.unproject(det1.corners)
    x2 = st.camera2.unproject(det2.corners)
    assert np.abs(np.einsum("ni,ij,nj->n", x2, st.essential_matrix, x1)).max() < 2e-3
    ideal1 = x1 @ st.camera1.calibration_matrix().T
    ideal2 = x2 @ st.camera2.calibration_matrix().T
    e = np.einsum("ni,ij,nj->n", ideal2, st.fundamental_matrix, ideal1)
    assert np.abs(e).max() / np.abs(st.fundamental_matrix).max() < 5e-3
    # the rectified images: the same board corner on the same row
    rect1, rect2 = rectify_pair(st, left[0][1], right[0][1])
    d1, d2 = detect_board(rect1, BOARD), detect_board(rect2, BOARD)
    assert d1 is not None and d2 is not None
    assert np.median(np.abs(d1.corners[:, 1] - d2.corners[:, 1])) < 0.3
    assert rectified_pair_image(rect1, rect2).shape == (480, 1280, 3)


def test_stereo_options(stereo_views) -> None:
    left, right = stereo_views
    same = calibrate_stereo([d for d, _ in left], [d for d, _ in right], BOARD, StereoOptions(same_focal_length=True))
    assert same.camera1.focal_length_x == pytest.approx(same.camera2.focal_length_x)
    fixed = calibrate_stereo([d for d, _ in left], [d for d, _ in right], BOARD,
                             StereoOptions(fix_intrinsics=True, calibration=CalibrationOptions(model="k1-k2")))
    np.testing.assert_allclose(fixed.camera1.params, fixed.left.camera.params)
    with pytest.raises(ValueError, match="at least 20 pairs"):
        calibrate_stereo([d for d, _ in left], [d for d, _ in right], BOARD, StereoOptions(min_pairs=20))


def test_pair_views() -> None:
    assert pair_views(["left01.jpg", "left02.jpg", "left03.jpg"], ["right03.jpg", "right01.jpg"]) == [
        ("left01.jpg", "right01.jpg"), ("left03.jpg", "right03.jpg")]
    assert pair_views(["a.png", "b.png"], ["c.png", "d.png"]) == [("a.png", "c.png"), ("b.png", "d.png")]
    with pytest.raises(ValueError, match="cannot pair"):
        pair_views(["a.png", "b.png"], ["c.png"])


def test_mismatched_corner_order_is_fixed(stereo_views) -> None:
    """A detector that starts the right board from the opposite corner is re-ordered before stereo."""
    import dataclasses

    left, right = stereo_views
    flipped = [dataclasses.replace(d, corners=d.corners[::-1].copy()) if k % 3 == 0 else d
               for k, (d, _) in enumerate(right)]
    st = calibrate_stereo([d for d, _ in left], flipped, BOARD)
    assert st.rms < 0.2 and np.median(st.vertical_disparity) < 0.1
