"""The hard rendered scenes of issue 18: deterministic, non-empty views, the documented camera layouts,
and a low-texture scene that really is feature-poor (about 150-400 SIFT features per view)."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.features.sift import SiftOptions, extract_sift
from photogram.scene.hard_scenes import low_texture_object_ring, repeated_windows_facade


@pytest.fixture(scope="module")
def ring():
    return low_texture_object_ring(np.random.default_rng(0))


@pytest.fixture(scope="module")
def facade():
    return repeated_windows_facade(np.random.default_rng(0))


def _optical_axis(pose) -> np.ndarray:
    return pose.rotation[2]  # the camera's z axis in world coordinates


def test_deterministic_from_the_seed(ring, facade) -> None:
    again = low_texture_object_ring(np.random.default_rng(0))
    assert np.array_equal(again.render_view(5), ring.render_view(5))
    assert np.array_equal(repeated_windows_facade(np.random.default_rng(0)).render_view(3), facade.render_view(3))
    other = low_texture_object_ring(np.random.default_rng(1))
    assert not np.array_equal(other.render_view(5), ring.render_view(5))


def test_views_show_the_scene(ring, facade) -> None:
    for scene in (ring, facade):
        for k in (0, len(scene.names) // 2, len(scene.names) - 1):
            image = scene.render_view(k)
            assert image.shape == (scene.camera.height, scene.camera.width, 3) and image.dtype == np.uint8
            off_background = np.any(image != np.array(scene.background, dtype=np.uint8), axis=2).mean()
            assert off_background > 0.2, f"{scene.name} view {k}: only {off_background:.0%} of the image is scene"


def test_ring_layout(ring) -> None:
    assert len(ring.cams_from_world) == len(ring.names) == 48 and len(set(ring.names)) == 48
    centres = np.stack([p.projection_center() for p in ring.cams_from_world])
    radius, height = ring.layout["radius"], ring.layout["height"]
    np.testing.assert_allclose(np.hypot(centres[:, 0], centres[:, 2]), radius, atol=1e-9)
    np.testing.assert_allclose(centres[:, 1], height, atol=1e-9)
    angles = np.unwrap(np.arctan2(centres[:, 0], -centres[:, 2]))
    np.testing.assert_allclose(np.diff(angles), 2 * np.pi / 48, atol=1e-9)  # equal steps, once around
    for pose, c in zip(ring.cams_from_world, centres, strict=True):  # every camera looks at the object centre
        np.testing.assert_allclose(_optical_axis(pose), -c / np.linalg.norm(c), atol=1e-9)
        np.testing.assert_allclose(pose.apply(np.zeros((1, 3)))[0, :2], 0.0, atol=1e-9)


def test_facade_layout(facade) -> None:
    centres = np.stack([p.projection_center() for p in facade.cams_from_world])
    x0, x1 = facade.layout["x_range"]
    np.testing.assert_allclose(centres[:, 0], np.linspace(x0, x1, len(centres)), atol=1e-9)  # walking along
    assert np.all(centres[:, 2] < facade.layout["wall_z"] - facade.layout["distance"] + 1e-9)  # in front
    assert np.all(np.abs(centres[:, 1] - facade.layout["height"]) <= 0.5 + 1e-9)
    for pose in facade.cams_from_world:  # facing the wall (+z), within 10 degrees
        assert _optical_axis(pose)[2] > np.cos(np.radians(10.0))
    # not collinear: a Sim3 alignment to these centres is defined
    spread = np.linalg.svd(centres - centres.mean(axis=0), compute_uv=False)
    assert spread[1] > 0.1 * spread[0] and spread[2] > 0.05 * spread[0], spread
    # the structure repeats: every window is the same texture, every sill the same box
    wall, corners = facade.patches[0].texture, facade.patches[0].corners
    tpm, (w, h) = facade.layout["texels_per_m"], facade.layout["window_size"]
    crops = [wall[round((y - corners[0, 1]) * tpm):round((y + h - corners[0, 1]) * tpm),
                  round((x - corners[0, 0]) * tpm):round((x + w - corners[0, 0]) * tpm)]
             for x, y in facade.layout["windows"]]
    assert len(crops) == 16 and all(np.array_equal(c, crops[0]) for c in crops)
    assert np.std(crops[0]) > 20  # a window, not plain wall
    sills = facade.patches[1:]
    assert len(sills) == 16 * 5 and all(s.texture is sills[0].texture for s in sills)


def test_low_texture_feature_count(ring) -> None:
    counts = [len(extract_sift(ring.render_view(k), SiftOptions(max_image_size=640))) for k in range(0, 48, 8)]
    assert all(150 <= c <= 400 for c in counts), counts
    assert 200 <= np.mean(counts) <= 320, counts
