"""Tests of the OpenCV <-> COLMAP pixel convention helpers."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.camera import (
    OPENCV_PIXEL_OFFSET,
    calibration_matrix_from_opencv,
    calibration_matrix_to_opencv,
    pixels_from_opencv,
    pixels_to_opencv,
)
from photogram.camera.pixels import homography_from_opencv, homography_to_opencv, pixel_centers, sample_bilinear


def test_top_left_pixel_centre():
    # OpenCV: centre of the top-left pixel is (0, 0); COLMAP/photogram: (0.5, 0.5).
    np.testing.assert_array_equal(pixels_from_opencv(np.array([[0.0, 0.0]])), [[0.5, 0.5]])
    np.testing.assert_array_equal(pixels_to_opencv(np.array([[0.5, 0.5]])), [[0.0, 0.0]])
    assert OPENCV_PIXEL_OFFSET == 0.5


def test_image_centre_and_corners():
    w, h = 640, 480
    # The geometric image centre is (w/2, h/2) in COLMAP and ((w-1)/2, (h-1)/2) in OpenCV.
    np.testing.assert_array_equal(pixels_to_opencv(np.array([w / 2, h / 2])), [(w - 1) / 2, (h - 1) / 2])
    # Centre of the bottom-right pixel: (w-1, h-1) in OpenCV, (w-0.5, h-0.5) in COLMAP.
    np.testing.assert_array_equal(pixels_from_opencv(np.array([w - 1.0, h - 1.0])), [w - 0.5, h - 0.5])


def test_round_trip_and_no_mutation():
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 1000, (100, 2))
    xy_copy = xy.copy()
    np.testing.assert_array_equal(pixels_from_opencv(pixels_to_opencv(xy)), xy)
    np.testing.assert_array_equal(xy, xy_copy)
    assert pixels_to_opencv(xy) is not xy
    # Any leading shape; ints are promoted to float64.
    assert pixels_from_opencv(np.zeros((3, 4, 2), dtype=int)).dtype == np.float64
    assert pixels_from_opencv(np.zeros((3, 4, 2))).shape == (3, 4, 2)


def test_calibration_matrix_conversion():
    K = np.array([[500.0, 0.0, 320.0], [0.0, 510.0, 240.0], [0.0, 0.0, 1.0]])
    K_cv = calibration_matrix_to_opencv(K)
    np.testing.assert_array_equal(K_cv, [[500.0, 0.0, 319.5], [0.0, 510.0, 239.5], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(calibration_matrix_from_opencv(K_cv), K)


def test_conversions_agree_with_cv2_project_points():
    """Projecting with K and shifting equals projecting with the shifted K in OpenCV."""
    K = np.array([[500.0, 0.0, 320.0], [0.0, 510.0, 240.0], [0.0, 0.0, 1.0]])
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-1, 1, (50, 2)), rng.uniform(1, 5, 50)])
    ours = (pts @ K.T)[:, :2] / pts[:, 2:]  # COLMAP pixels
    cv_px, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), calibration_matrix_to_opencv(K), None)
    np.testing.assert_allclose(pixels_from_opencv(cv_px[:, 0]), ours, atol=1e-10)
    np.testing.assert_allclose(pixels_to_opencv(ours), cv_px[:, 0], atol=1e-10)


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((4, 3)), np.float64(1.0)])
def test_bad_pixel_shapes(bad):
    with pytest.raises(ValueError, match=r"\(\.\.\., 2\)"):
        pixels_from_opencv(bad)
    with pytest.raises(ValueError, match=r"\(\.\.\., 2\)"):
        pixels_to_opencv(bad)


def test_bad_calibration_matrix_shape():
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        calibration_matrix_from_opencv(np.eye(4))
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        calibration_matrix_to_opencv(np.eye(2))


def test_homography_conversion_is_the_conjugation_by_the_shift():
    rng = np.random.default_rng(2)
    H = np.eye(3) + 0.1 * rng.normal(size=(3, 3))
    T = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(homography_to_opencv(H), np.linalg.inv(T) @ H @ T)
    np.testing.assert_allclose(homography_from_opencv(homography_to_opencv(H)), H, atol=1e-15)
    with pytest.raises(ValueError, match=r"homography must have shape \(3, 3\)"):
        homography_to_opencv(np.eye(4))


def test_homography_conversion_maps_points_as_the_pixel_conversion():
    """x_b = H x_a in photogram pixels <=> the OpenCV points map by homography_to_opencv(H)."""
    rng = np.random.default_rng(3)
    H = np.array([[0.9, 0.1, 12.0], [-0.05, 1.1, -7.0], [1e-4, -2e-4, 1.0]])
    xa = rng.uniform(0, 500, (20, 2))
    ours = cv2.perspectiveTransform(xa[None], H)[0]
    theirs = cv2.perspectiveTransform(pixels_to_opencv(xa)[None], homography_to_opencv(H))[0]
    np.testing.assert_allclose(pixels_from_opencv(theirs), ours, atol=1e-9)


def test_warp_perspective_with_the_converted_homography_moves_a_pixel_where_h_says():
    """A pure translation by (3, 2) photogram pixels moves the bright pixel by (3, 2) under cv2.warpPerspective."""
    image = np.zeros((20, 30), dtype=np.float32)
    image[5, 7] = 1.0  # centre (7.5, 5.5) in photogram pixels
    H = np.array([[1.0, 0.0, 3.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]])
    warped = cv2.warpPerspective(image, homography_to_opencv(H), (30, 20), flags=cv2.INTER_LINEAR)
    assert np.unravel_index(np.argmax(warped), warped.shape) == (7, 10)


def test_pixel_centers():
    np.testing.assert_array_equal(pixel_centers(3), [0.5, 1.5, 2.5])
    assert pixel_centers(0).shape == (0,) and pixel_centers(4).dtype == np.float64
    # the OpenCV pixel centres (integer indices) converted
    np.testing.assert_array_equal(pixel_centers(5), pixels_from_opencv(np.c_[np.arange(5), np.zeros(5)])[:, 0])


def test_bilinear_samples_of_a_colour_image_are_those_of_each_channel() -> None:
    rng = np.random.default_rng(3)
    image = rng.integers(0, 256, (7, 9, 3)).astype(np.uint8)
    xy = np.column_stack([rng.uniform(-1, 10, 50), rng.uniform(-1, 8, 50)])
    colour = sample_bilinear(image, xy)
    assert colour.shape == (50, 3) and colour.dtype == np.float64
    for c in range(3):
        np.testing.assert_allclose(colour[:, c], sample_bilinear(image[:, :, c], xy), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(sample_bilinear(image, [[2.5, 3.5]])[0], image[3, 2])  # a pixel centre
    with pytest.raises(ValueError, match="values must be"):
        sample_bilinear(np.zeros((2, 2, 2, 2)), xy)
