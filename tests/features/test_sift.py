"""SIFT extraction: coordinates, the feature cap and domain-size pooling."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.features.matching import match_descriptors
from photogram.features.sift import SiftOptions, detect_sift_keypoints, extract_sift, to_gray_uint8
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at


def _view(angle: float) -> np.ndarray:
    patches = box_room_scene(np.random.default_rng(5))
    camera = Camera("PINHOLE", 400, 300, [325.0, 325.0, 200.0, 150.0])
    center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
    return render(patches, camera, look_at(center, np.array([0.2, 0.6, 2.0])))


def test_dsp_with_one_unit_scale_is_plain_sift() -> None:
    image = _view(0.0)
    plain = extract_sift(image, SiftOptions(max_num_features=300))
    pooled = extract_sift(image, SiftOptions(max_num_features=300, domain_size_pooling=True, dsp_min_scale=1.0,
                                             dsp_max_scale=1.0, dsp_num_scales=1))
    np.testing.assert_allclose(pooled.keypoints, plain.keypoints)
    np.testing.assert_allclose(pooled.descriptors, plain.descriptors, atol=1e-6)


def test_dsp_descriptors_are_unit_and_still_match() -> None:
    a, b = _view(-0.1), _view(0.1)
    options = SiftOptions(max_num_features=500, domain_size_pooling=True)
    fa, fb = extract_sift(a, options), extract_sift(b, options)
    np.testing.assert_allclose(np.linalg.norm(fa.descriptors, axis=1), 1.0, atol=1e-5)
    plain = extract_sift(a, dataclasses.replace(options, domain_size_pooling=False))
    assert not np.allclose(plain.descriptors, fa.descriptors)  # pooling changes the descriptors
    assert len(match_descriptors(fa.descriptors, fb.descriptors)) > 100


def _locations(keypoints) -> np.ndarray:
    return np.unique(np.array([(kp.pt[0], kp.pt[1], kp.size) for kp in keypoints]), axis=0)


def test_the_cap_keeps_the_largest_scale_locations_with_at_most_two_orientations() -> None:
    image = _view(0.0)
    gray = to_gray_uint8(image)
    sift = cv2.SIFT_create(nfeatures=0, contrastThreshold=0.02)
    every = detect_sift_keypoints(gray, sift, 0, max_orientations=99)
    all_locations = _locations(every)
    assert len(every) > len(all_locations)  # some locations carry several orientations
    cap = len(all_locations) // 3
    kept = detect_sift_keypoints(gray, sift, cap)
    kept_locations = _locations(kept)
    assert len(kept_locations) == cap
    dropped = {tuple(row) for row in all_locations} - {tuple(row) for row in kept_locations}
    assert kept_locations[:, 2].min() >= max(row[2] for row in dropped)  # coarse first (COLMAP's rule)
    _, copies = np.unique(np.array([(kp.pt[0], kp.pt[1], kp.size) for kp in kept]), axis=0, return_counts=True)
    assert copies.max() <= 2 and len(kept) > cap  # orientations ride on their location, up to two
    features = extract_sift(image, SiftOptions(max_num_features=cap, max_image_size=0))
    assert len(np.unique(features.keypoints[:, :3], axis=0)) == cap
