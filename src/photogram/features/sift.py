"""SIFT keypoints and descriptors through OpenCV, in photogram's pixel convention.

Lowe, "Distinctive image features from scale-invariant keypoints", IJCV 2004; RootSIFT from
Arandjelović & Zisserman, "Three things everyone should know to improve object retrieval", CVPR 2012.

Keypoint coordinates are returned at full image resolution in the COLMAP convention (centre of the
top-left pixel at (0.5, 0.5)), even when detection ran on a downscaled copy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from photogram.camera.pixels import pixels_from_opencv
from photogram.io.images import downscale_for_features


@dataclass(frozen=True)
class SiftOptions:
    """Options of :func:`extract_sift`.

    Attributes:
        max_image_size: longest image side used for detection (pixels); larger images are downscaled
            with area interpolation. 0 keeps the full size.
        max_num_features: keep at most this many keypoint locations, the largest scales first, each
            with up to ``max_num_orientations`` orientations (:func:`detect_sift_keypoints`; 0: no limit).
        max_num_orientations: descriptors per location at most, one per dominant gradient orientation.
        root_sift: describe with RootSIFT (L1-normalise, square root) instead of plain SIFT.
        contrast_threshold: OpenCV's contrastThreshold (lower finds more, weaker features).
        edge_threshold: OpenCV's edgeThreshold.
        domain_size_pooling: average each descriptor over several support-window sizes (DSP-SIFT,
            Dong & Soatto, CVPR 2015; COLMAP's ``domain_size_pooling``). Costs one descriptor pass per
            scale; measured on nerf-synthetic lego, it raises the correct-match fraction of 30–40° wide
            baseline pairs from 0.24 to 0.45 at ratio 0.8.
        dsp_min_scale, dsp_max_scale, dsp_num_scales: the window sizes, as multiples of the keypoint
            size, spaced linearly (COLMAP's defaults).
    """

    max_image_size: int = 1600
    max_num_features: int = 8192
    max_num_orientations: int = 2
    root_sift: bool = True
    contrast_threshold: float = 0.02
    edge_threshold: float = 10.0
    domain_size_pooling: bool = False
    dsp_min_scale: float = 1.0 / 6.0
    dsp_max_scale: float = 3.0
    dsp_num_scales: int = 10


@dataclass
class Features:
    """Keypoints and descriptors of one image.

    Attributes:
        keypoints: (N, 4) x, y (pixels, full resolution, COLMAP convention), scale (pixels, full
            resolution), orientation (radians).
        descriptors: (N, 128) float32, L2-normalised (RootSIFT or SIFT).
    """

    keypoints: np.ndarray
    descriptors: np.ndarray

    @property
    def xy(self) -> np.ndarray:
        """(N, 2) keypoint positions, float64."""
        return self.keypoints[:, :2].astype(np.float64)

    def __len__(self) -> int:
        return int(self.keypoints.shape[0])


def to_gray_uint8(image: np.ndarray) -> np.ndarray:
    """8-bit single-channel copy of a (H, W) or (H, W, 3|4) image of any integer or float depth.

    Colour images are taken as BGR(A), OpenCV's order. 16-bit and float images are scaled from their
    own min..max to 0..255 (for detection only; the measurement values are never touched).
    """
    img = np.asarray(image)
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = img[:, :, :3]
        if img.shape[2] == 3:
            img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        elif img.shape[2] == 1:
            img = img[:, :, 0]
    if img.ndim != 2:
        raise ValueError(f"expected a (H, W) or (H, W, C) image, got shape {image.shape}")
    if img.dtype == np.uint8:
        return img
    f = img.astype(np.float64)
    lo, hi = np.nanmin(f), np.nanmax(f)
    if not np.isfinite(lo) or hi <= lo:
        return np.zeros(img.shape, dtype=np.uint8)
    return np.round((f - lo) * (255.0 / (hi - lo))).astype(np.uint8)


def normalise_descriptors(descriptors: np.ndarray, root_sift: bool) -> np.ndarray:
    """(N, D) float32 unit-L2 descriptors: RootSIFT (L1-normalise, then square root; Arandjelović &
    Zisserman 2012) or plain SIFT L2-normalised."""
    desc = np.asarray(descriptors, dtype=np.float32).copy()
    if root_sift:
        desc /= np.maximum(desc.sum(axis=1, keepdims=True), 1e-12)
        return np.sqrt(desc)
    desc /= np.maximum(np.linalg.norm(desc, axis=1, keepdims=True), 1e-12)
    return desc


def detect_sift_keypoints(gray: np.ndarray, sift: cv2.SIFT, max_locations: int, max_orientations: int = 2) -> list:
    """DoG keypoints of ``gray``, at most ``max_locations`` locations, the largest scales first.

    OpenCV's own cap (``nfeatures``) keeps the strongest responses, and on images with fine texture or
    noise those are nearly all in the upsampled first octave: on a 1600 px aerial image 5301 of its
    8192 keypoints had the smallest scale, and half the matches of the next image were lost against
    the same count taken coarse-first. COLMAP (``SiftExtractionOptions::max_num_features``, "keeping
    larger-scale features") keeps whole DoG levels from the coarsest down; this keeps locations by
    decreasing size, which is that order within the rounding of the interpolated scale. OpenCV
    duplicates a keypoint once per orientation peak (at ≥ 80 % of the largest); a location keeps its
    first ``max_orientations`` of them (COLMAP: 2), and they count as one location.

    Args:
        gray: (H, W) uint8 detection image.
        sift: a ``cv2.SIFT`` made with ``nfeatures=0`` (every extremum).
        max_locations: the most locations to keep (0: all).
        max_orientations: descriptors per location at most (≥ 1).
    Returns:
        ``cv2.KeyPoint`` list, coarse to fine, a location's orientations next to each other.
    """
    keypoints = sift.detect(gray, None)
    if not keypoints:
        return []
    frame = np.array([(kp.pt[0], kp.pt[1], kp.size) for kp in keypoints], dtype=np.float64)
    # a location's orientation copies are exact copies of its (x, y, size): group them
    _, first, location = np.unique(frame, axis=0, return_index=True, return_inverse=True)
    location = location.ravel()
    sizes = frame[first, 2]
    rank_of_location = np.empty(len(first), dtype=np.int64)
    rank_of_location[np.lexsort((first, -sizes))] = np.arange(len(first))  # largest first, ties by detection order
    rank = rank_of_location[location]
    order = np.lexsort((np.arange(len(keypoints)), rank))
    ranked = rank[order]
    starts = np.flatnonzero(np.r_[True, ranked[1:] != ranked[:-1]])
    copy_index = np.arange(len(order)) - np.repeat(starts, np.diff(np.r_[starts, len(order)]))
    keep = copy_index < max(int(max_orientations), 1)
    if max_locations:
        keep &= ranked < int(max_locations)
    return [keypoints[i] for i in order[keep]]


def _octave_field_for_scale(octave_fields: np.ndarray, scale: float, layers_per_octave: int = 3) -> np.ndarray:
    """OpenCV ``KeyPoint.octave`` fields (octave in the low byte, signed; layer in the next; the
    interpolation offset above) moved by ``log2(scale)`` octaves, rounded to a layer, for copies of the
    keypoints ``scale`` times larger; never below OpenCV's first (upsampled) octave, layers 1..3."""
    octave = octave_fields & 255
    octave = np.where(octave < 128, octave, octave - 256)
    layer = (octave_fields >> 8) & 255
    level = octave * layers_per_octave + layer + round(layers_per_octave * math.log2(scale))
    level = np.maximum(level, 1 - layers_per_octave)  # octave -1, layer 1
    new_octave = (level - 1) // layers_per_octave
    new_layer = level - layers_per_octave * new_octave
    return (octave_fields & ~0xFFFF) | (new_octave & 255) | (new_layer << 8)


def describe_sift(gray: np.ndarray, keypoints: list, sift: cv2.SIFT, root_sift: bool,
                  dsp_scales: np.ndarray | None = None) -> tuple[list, np.ndarray | None]:
    """SIFT descriptors of given OpenCV keypoints, optionally domain-size pooled.

    Args:
        gray: (H, W) uint8 detection image.
        keypoints: OpenCV ``cv2.KeyPoint`` list (detection-image pixels).
        sift: the ``cv2.SIFT`` instance to describe with.
        root_sift: RootSIFT instead of L2-normalised SIFT.
        dsp_scales: (S,) window-size multipliers for DSP-SIFT (Dong & Soatto 2015); the raw descriptors
            over all scales are averaged before normalisation, as COLMAP does. None: plain SIFT.
    Returns:
        (keypoints kept by OpenCV, (N, 128) float32 unit descriptors, or None when there are none).
    """
    if dsp_scales is None or not len(dsp_scales):
        keypoints, desc = sift.compute(gray, keypoints)
        if desc is None or len(keypoints) == 0:
            return keypoints, None
    else:
        # one compute call over all scaled copies: OpenCV builds the scale pyramid once. Each copy is
        # described on the pyramid level of its own size, as a keypoint detected at that size would be:
        # on the keypoint's level the window of a 3x copy covers 9x the pixels (DSP cost 3x lower)
        octaves = np.array([kp.octave for kp in keypoints], dtype=np.int64)
        scaled = []
        for scale in dsp_scales:
            moved = _octave_field_for_scale(octaves, float(scale))
            scaled += [cv2.KeyPoint(kp.pt[0], kp.pt[1], kp.size * float(scale), kp.angle, kp.response, int(octave),
                                    kp.class_id) for kp, octave in zip(keypoints, moved, strict=True)]
        scaled, desc = sift.compute(gray, scaled)
        if desc is None or len(scaled) != len(dsp_scales) * len(keypoints):
            raise RuntimeError("OpenCV dropped keypoints while computing domain-size pooled descriptors")
        desc = desc.reshape(len(dsp_scales), len(keypoints), -1).astype(np.float64).sum(axis=0)
    return keypoints, normalise_descriptors(desc, root_sift)


def dsp_scales_of(options: SiftOptions) -> np.ndarray | None:
    """The DSP window-size multipliers of ``options`` (None when pooling is off)."""
    if not options.domain_size_pooling:
        return None
    return np.linspace(options.dsp_min_scale, options.dsp_max_scale, max(int(options.dsp_num_scales), 1))


def extract_sift(image: np.ndarray, options: SiftOptions | None = None) -> Features:
    """Detect and describe SIFT features.

    Args:
        image: (H, W) or (H, W, C) image, any depth (see :func:`to_gray_uint8`).
        options: detection options.
    Returns:
        :class:`Features` with full-resolution keypoints in the COLMAP pixel convention.
    """
    options = options or SiftOptions()
    gray = to_gray_uint8(image)
    if options.max_image_size:
        gray, small_from_full = downscale_for_features(gray, options.max_image_size)
    else:
        small_from_full = np.ones(2)
    scale_xy = 1.0 / small_from_full
    sift = cv2.SIFT_create(nfeatures=0, contrastThreshold=options.contrast_threshold,
                           edgeThreshold=options.edge_threshold)
    kps = detect_sift_keypoints(gray, sift, options.max_num_features, options.max_num_orientations)
    kps, desc = describe_sift(gray, kps, sift, options.root_sift, dsp_scales_of(options))
    if desc is None or len(kps) == 0:
        return Features(np.zeros((0, 4)), np.zeros((0, 128), dtype=np.float32))
    xy_small = np.array([kp.pt for kp in kps], dtype=np.float64)
    # COLMAP convention in the small image, then scale about the image corner (exact for this convention).
    xy = pixels_from_opencv(xy_small) * scale_xy
    size = np.array([kp.size for kp in kps]) * float(np.mean(scale_xy))
    angle = np.radians(np.array([kp.angle for kp in kps]))
    return Features(np.column_stack([xy, size, angle]), desc)
