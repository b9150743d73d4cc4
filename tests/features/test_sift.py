"""SIFT extraction: coordinates, the feature cap and domain-size pooling."""

from __future__ import annotations

import dataclasses

import numpy as np

from photogram.camera import Camera
from photogram.features.matching import match_descriptors
from photogram.features.sift import SiftOptions, extract_sift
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
