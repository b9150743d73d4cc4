"""Harris corners (OpenCV ``goodFeaturesToTrack``) described by SIFT descriptors at a fixed scale.

Harris & Stephens, "A combined corner and edge detector", 1988; Shi & Tomasi, "Good features to
track", CVPR 1994. Corners suit low-texture or thermal images where the DoG detector finds little;
they have no scale of their own, so the descriptor is computed at ``descriptor_size`` pixels (of the
detection image) with the dominant gradient orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from photogram.camera.pixels import pixels_from_opencv
from photogram.features.sift import Features, SiftOptions, describe_sift, dsp_scales_of, to_gray_uint8
from photogram.io.images import downscale_for_features


@dataclass(frozen=True)
class HarrisOptions:
    """Options of :func:`extract_harris`.

    Attributes:
        max_image_size: longest side used for detection (0: full size).
        max_num_features: at most this many corners, strongest first.
        quality_level: corners weaker than this fraction of the strongest are dropped.
        min_distance: minimum distance between corners (detection pixels).
        block_size: neighbourhood of the structure tensor.
        harris_k: Harris' k (with ``use_harris``; otherwise Shi–Tomasi's minimum eigenvalue).
        descriptor_size: SIFT patch size in detection pixels.
        root_sift: RootSIFT descriptors.
        domain_size_pooling: DSP-SIFT descriptors with :class:`SiftOptions`' default window scales.
    """

    max_image_size: int = 1600
    max_num_features: int = 8192
    quality_level: float = 0.001
    min_distance: float = 4.0
    block_size: int = 5
    use_harris: bool = True
    harris_k: float = 0.04
    descriptor_size: float = 12.0
    root_sift: bool = True
    domain_size_pooling: bool = False


def extract_harris(image: np.ndarray, options: HarrisOptions | None = None) -> Features:
    """Detect Harris corners and describe them with SIFT.

    Args:
        image: (H, W) or (H, W, C), any depth (scaled to 8 bits for detection only).
        options: detection options.
    Returns:
        :class:`Features` with full-resolution keypoints in the COLMAP pixel convention; the
        keypoint scale is the descriptor size at full resolution.
    """
    options = options or HarrisOptions()
    gray = to_gray_uint8(image)
    small_from_full = np.ones(2)
    if options.max_image_size:
        gray, small_from_full = downscale_for_features(gray, options.max_image_size)
    corners = cv2.goodFeaturesToTrack(gray, maxCorners=options.max_num_features, qualityLevel=options.quality_level,
                                      minDistance=options.min_distance, blockSize=options.block_size,
                                      useHarrisDetector=options.use_harris, k=options.harris_k)
    if corners is None or len(corners) == 0:
        return Features(np.zeros((0, 4)), np.zeros((0, 128), dtype=np.float32))
    corners = cv2.cornerSubPix(gray, corners.astype(np.float32), (3, 3), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.01))
    keypoints = [cv2.KeyPoint(float(x), float(y), options.descriptor_size) for x, y in corners.reshape(-1, 2)]
    # upright descriptors (angle -1): corners have no reliable orientation of their own
    dsp = dsp_scales_of(SiftOptions(domain_size_pooling=True)) if options.domain_size_pooling else None
    keypoints, desc = describe_sift(gray, keypoints, cv2.SIFT_create(), options.root_sift, dsp)
    if desc is None or len(keypoints) == 0:
        return Features(np.zeros((0, 4)), np.zeros((0, 128), dtype=np.float32))
    xy = pixels_from_opencv(np.array([kp.pt for kp in keypoints], dtype=np.float64)) / small_from_full
    size = np.full(len(keypoints), options.descriptor_size / float(np.mean(small_from_full)))
    angle = np.zeros(len(keypoints))
    return Features(np.column_stack([xy, size, angle]), desc)
