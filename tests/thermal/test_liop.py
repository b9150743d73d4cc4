"""LIOP descriptor: 144 dimensions, invariance to monotonic intensity changes and to patch rotation,
distinctiveness, and keypoint patches that follow the image."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from photogram.features.liop import LiopOptions, describe_liop, extract_liop, liop_from_patches, liop_patches

OPTS = LiopOptions()
SIDE = OPTS.patch_size + 2 * OPTS.margin


def _patch(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.uniform(0, 255, (SIDE, SIDE)), (0, 0), 2.0)


def test_dimension_and_norm():
    d = liop_from_patches(_patch(0))
    assert OPTS.dimension == 144 and d.shape == (144,) and d.dtype == np.float32
    assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-6)
    assert np.all(d >= 0)
    # each ordinal bin holds the same number of pixels: equal (unweighted) mass per bin
    plain = liop_from_patches(_patch(0), LiopOptions(weight_threshold=0.0, smoothing_sigma=0.0))
    mass = plain.reshape(6, 24).sum(axis=1)
    assert mass.max() / mass.min() < 1.02
    assert not np.any(liop_from_patches(np.full((SIDE, SIDE), 7.0)))  # constant: nothing ordered


@pytest.mark.parametrize("transform", [lambda p: 3.0 * p + 11.0, lambda p: np.sqrt(p + 1.0), lambda p: np.exp(p / 60.0),
                                       lambda p: 255.0 - (255.0 - p) ** 1.7 / 255.0**0.7])
def test_invariant_to_monotonic_intensity_changes(transform):
    p = _patch(1)
    # orders only (no weights, no smoothing): the only change comes from near-ties of the bilinear samples
    orders = LiopOptions(smoothing_sigma=0.0, weight_threshold=0.0)
    d0, d1 = liop_from_patches(p, orders), liop_from_patches(transform(p), orders)
    assert float(d0 @ d1) > 0.995
    # with the default weighting (a threshold relative to the patch range) and smoothing
    d0, d1 = liop_from_patches(p), liop_from_patches(transform(p))
    assert float(d0 @ d1) > 0.97
    # far above what a different patch gives
    assert float(liop_from_patches(_patch(9)) @ d0) < 0.9


def test_affine_intensity_change_is_exact_with_weights():
    p = _patch(2)
    opts = LiopOptions(smoothing_sigma=0.0)
    np.testing.assert_allclose(liop_from_patches(0.5 * p + 40.0, opts), liop_from_patches(p, opts), atol=1e-6)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_invariant_to_patch_rotation_by_quarter_turns(k):
    p = _patch(3)
    np.testing.assert_allclose(liop_from_patches(np.rot90(p, k)), liop_from_patches(p), atol=1e-6)


@pytest.mark.parametrize("angle", [17.0, 45.0, 110.0])
def test_nearly_invariant_to_arbitrary_rotation(angle):
    p = _patch(4)
    c = (SIDE - 1) / 2.0
    R = cv2.getRotationMatrix2D((c, c), angle, 1.0)
    rotated = cv2.warpAffine(p.astype(np.float32), R, (SIDE, SIDE), flags=cv2.INTER_CUBIC,
                             borderMode=cv2.BORDER_REFLECT_101)
    same = float(liop_from_patches(rotated) @ liop_from_patches(p))
    other = float(liop_from_patches(_patch(5)) @ liop_from_patches(p))
    assert same > 0.9 and same > other + 0.2


def test_distinctive_between_different_patches():
    descs = liop_from_patches(np.stack([_patch(s) for s in range(10, 30)]))
    sims = descs @ descs.T
    off = sims[~np.eye(len(descs), dtype=bool)]
    assert off.max() < 0.9


def test_keypoint_patches_follow_a_rotated_and_contrast_changed_image():
    """A keypoint's descriptor in an image and in the same image rotated by 30° about the keypoint
    with a gamma change matches it best among all keypoints."""
    rng = np.random.default_rng(6)
    img = cv2.GaussianBlur(rng.uniform(0, 255, (200, 200)).astype(np.float32), (0, 0), 2.5)
    centre = (100.0, 100.0)  # OpenCV convention
    R = cv2.getRotationMatrix2D(centre, 30.0, 1.0)
    warped = cv2.warpAffine(img, R, (200, 200), flags=cv2.INTER_CUBIC)
    warped = 255.0 * (np.clip(warped, 0, 255) / 255.0) ** 0.6
    pts = rng.uniform(70, 130, (25, 2))
    moved = (np.c_[pts, np.ones(len(pts))] @ R.T)
    size = np.full((25, 1), 6.0)
    d1 = describe_liop(img, np.c_[pts + 0.5, size])
    d2 = describe_liop(warped, np.c_[moved + 0.5, size])
    assert np.mean(np.argmax(d1 @ d2.T, axis=1) == np.arange(25)) >= 0.9


def test_patch_sampling_at_pyramid_levels_keeps_the_centre():
    img = np.zeros((300, 300), dtype=np.float32)
    img[150, 150] = 1000.0  # OpenCV (150, 150) = COLMAP (150.5, 150.5)
    img = cv2.GaussianBlur(img, (0, 0), 6.0)
    for size in (4.0, 20.0, 60.0):
        patch = liop_patches(img, np.array([[150.5, 150.5, size]]))[0]
        c = SIDE // 2
        assert np.unravel_index(np.argmax(patch), patch.shape) == (c, c), size


def test_extract_liop_gives_full_resolution_keypoints():
    rng = np.random.default_rng(7)
    img = (cv2.GaussianBlur(rng.uniform(0, 255, (240, 320)), (0, 0), 3.0)).astype(np.uint8)
    img = cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX)
    feats = extract_liop(img, LiopOptions(max_image_size=160))
    assert len(feats) > 10 and feats.descriptors.shape == (len(feats), 144)
    assert feats.keypoints[:, 0].max() > 160  # scaled back to the full image
    assert math.isclose(float(np.linalg.norm(feats.descriptors[0])), 1.0, abs_tol=1e-5)
