"""The one place where pixel conventions are converted at the OpenCV boundary.

photogram follows COLMAP: the image plane runs from the top-left *corner* of the image at (0, 0) to
the bottom-right corner at (width, height), so the centre of the top-left pixel is (0.5, 0.5) and the
centre of the bottom-right pixel is (width - 0.5, height - 0.5).

OpenCV puts the centre of the top-left pixel at (0, 0) (the image spans (-0.5, -0.5) to
(width - 0.5, height - 0.5)). The two conventions differ by a constant half-pixel shift::

    xy_photogram = xy_opencv + 0.5          (pixels_from_opencv)
    xy_opencv    = xy_photogram - 0.5       (pixels_to_opencv)

and, since ``xy = K @ (u, v, 1)`` in homogeneous coordinates, the calibration matrices differ only in
their principal point::

    K_photogram = T @ K_opencv,   T = [[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1]]
    (cx, cy)_photogram = (cx, cy)_opencv + 0.5

and a homography between two images (``cv2.warpPerspective``, ``cv2.getPerspectiveTransform``) is
conjugated by the same shift: ``H_opencv = T⁻¹ @ H_photogram @ T``. The centre of pixel (column i,
row j) is (i + 0.5, j + 0.5) (:func:`pixel_centers` gives them along one axis).

Focal lengths, distortion coefficients and normalised camera coordinates are the same in both
conventions. Every call into OpenCV (``cv2.projectPoints``, ``cv2.undistortPoints``, ``cv2.fisheye``,
feature detectors returning keypoints, ...) should convert with these helpers and nowhere else.

Reference: COLMAP ``src/colmap/sensor/models.h`` (pixel convention note); OpenCV calib3d docs.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "OPENCV_PIXEL_OFFSET",
    "calibration_matrix_from_opencv",
    "calibration_matrix_to_opencv",
    "homography_from_opencv",
    "homography_to_opencv",
    "pixel_centers",
    "pixels_from_opencv",
    "pixels_to_opencv",
    "sample_bilinear",
]

#: Offset added to an OpenCV pixel coordinate to get the photogram/COLMAP coordinate (pixels).
OPENCV_PIXEL_OFFSET = 0.5

#: T, photogram pixels from OpenCV pixels in homogeneous coordinates, and its inverse.
_FROM_OPENCV = np.array([[1.0, 0.0, OPENCV_PIXEL_OFFSET], [0.0, 1.0, OPENCV_PIXEL_OFFSET], [0.0, 0.0, 1.0]])
_TO_OPENCV = np.array([[1.0, 0.0, -OPENCV_PIXEL_OFFSET], [0.0, 1.0, -OPENCV_PIXEL_OFFSET], [0.0, 0.0, 1.0]])


def _as_pixels(xy: np.ndarray) -> np.ndarray:
    arr = np.asarray(xy, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"pixel coordinates must have shape (..., 2), got {arr.shape}")
    return arr


def _as_calibration_matrix(K: np.ndarray, what: str = "calibration matrix") -> np.ndarray:
    arr = np.asarray(K, dtype=np.float64)
    if arr.shape != (3, 3):
        raise ValueError(f"{what} must have shape (3, 3), got {arr.shape}")
    return arr


def pixels_from_opencv(xy: np.ndarray) -> np.ndarray:
    """Convert OpenCV pixel coordinates to photogram/COLMAP pixel coordinates.

    Args:
        xy: (..., 2) pixel coordinates with the centre of the top-left pixel at (0, 0) (OpenCV).
    Returns:
        (..., 2) float64 pixel coordinates with the centre of the top-left pixel at (0.5, 0.5),
        i.e. ``xy + 0.5``. A new array; the input is not modified.
    """
    return _as_pixels(xy) + OPENCV_PIXEL_OFFSET


def pixels_to_opencv(xy: np.ndarray) -> np.ndarray:
    """Convert photogram/COLMAP pixel coordinates to OpenCV pixel coordinates.

    Args:
        xy: (..., 2) pixel coordinates with the centre of the top-left pixel at (0.5, 0.5) (COLMAP).
    Returns:
        (..., 2) float64 pixel coordinates with the centre of the top-left pixel at (0, 0),
        i.e. ``xy - 0.5``. A new array; the input is not modified.
    """
    return _as_pixels(xy) - OPENCV_PIXEL_OFFSET


def calibration_matrix_from_opencv(K: np.ndarray) -> np.ndarray:
    """Convert an OpenCV calibration matrix to the photogram/COLMAP pixel convention.

    Args:
        K: (3, 3) calibration matrix whose principal point is in OpenCV pixels.
    Returns:
        (3, 3) float64 matrix ``T @ K`` with ``T = [[1, 0, .5], [0, 1, .5], [0, 0, 1]]``: for the
        usual ``K`` with last row (0, 0, 1) this adds 0.5 to cx and cy and leaves the rest unchanged.
    """
    return _FROM_OPENCV @ _as_calibration_matrix(K)


def calibration_matrix_to_opencv(K: np.ndarray) -> np.ndarray:
    """Convert a photogram/COLMAP calibration matrix to the OpenCV pixel convention.

    Args:
        K: (3, 3) calibration matrix whose principal point is in photogram/COLMAP pixels.
    Returns:
        (3, 3) float64 matrix ``T^-1 @ K``: for the usual ``K`` with last row (0, 0, 1) this subtracts
        0.5 from cx and cy and leaves the rest unchanged.
    """
    return _TO_OPENCV @ _as_calibration_matrix(K)


def homography_to_opencv(H: np.ndarray) -> np.ndarray:
    """Convert a homography between photogram/COLMAP pixel coordinates to the OpenCV convention.

    Args:
        H: (3, 3) ``x_dst ~ H x_src``, both images in photogram/COLMAP pixels.
    Returns:
        (3, 3) float64 ``T^-1 @ H @ T``: the same map between OpenCV pixels (what
        ``cv2.warpPerspective`` takes); not rescaled.
    """
    return _TO_OPENCV @ _as_calibration_matrix(H, "homography") @ _FROM_OPENCV


def homography_from_opencv(H: np.ndarray) -> np.ndarray:
    """Convert a homography between OpenCV pixel coordinates to the photogram/COLMAP convention.

    Args:
        H: (3, 3) ``x_dst ~ H x_src``, both images in OpenCV pixels (e.g. ``cv2.findHomography``).
    Returns:
        (3, 3) float64 ``T @ H @ T^-1``; not rescaled.
    """
    return _FROM_OPENCV @ _as_calibration_matrix(H, "homography") @ _TO_OPENCV


def pixel_centers(count: int) -> np.ndarray:
    """The photogram/COLMAP coordinates of the centres of ``count`` pixels along one image axis.

    Args:
        count: number of pixels (the image width for x, its height for y).
    Returns:
        (count,) float64 ``[0.5, 1.5, ..., count - 0.5]``: pixel index (the OpenCV centre) + 0.5.
    """
    return np.arange(count) + OPENCV_PIXEL_OFFSET


def sample_bilinear(values: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of an image at sub-pixel positions.

    Pixel convention of COLMAP / photogram: the centre of pixel (column c, row r) is at
    (c + 0.5, r + 0.5), so a position exactly on a pixel centre returns that pixel's value. Positions
    outside the image centres are clamped to the border pixels (a keypoint lies inside its image);
    NaN neighbours give NaN. The weights are exact (float64), unlike ``cv2.remap``'s 1/32-pixel
    fixed-point weights, so radiometric values are interpolated without quantisation.

    Args:
        values: (H, W) or (H, W, C) image values (any real dtype; computed in float64).
        xy: (M, 2) positions (x right, y down) in pixels.
    Returns:
        (M,) or (M, C) float64 interpolated values.
    """
    img = np.asarray(values)
    pts = np.asarray(xy, dtype=np.float64)
    if img.ndim not in (2, 3):
        raise ValueError(f"values must be (H, W) or (H, W, C), got {img.shape}")
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"xy must be (M, 2), got {pts.shape}")
    h, w = img.shape[:2]
    x = np.clip(pts[:, 0] - OPENCV_PIXEL_OFFSET, 0.0, w - 1.0)
    y = np.clip(pts[:, 1] - OPENCV_PIXEL_OFFSET, 0.0, h - 1.0)
    x0 = np.minimum(np.floor(x).astype(np.int64), max(w - 2, 0))
    y0 = np.minimum(np.floor(y).astype(np.int64), max(h - 2, 0))
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    if img.ndim == 3:
        fx, fy = fx[:, None], fy[:, None]

    def at(rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        return img[rows, cols].astype(np.float64)  # only the samples' neighbours are converted

    top = at(y0, x0) * (1.0 - fx) + at(y0, x1) * fx
    bottom = at(y1, x0) * (1.0 - fx) + at(y1, x1) * fx
    return top * (1.0 - fy) + bottom * fy
