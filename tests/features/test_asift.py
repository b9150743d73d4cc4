"""Affine-simulated SIFT: a plane seen at a grazing angle, where plain SIFT finds (almost) nothing."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.features.asift import AsiftOptions, extract_asift, match_asift, simulated_views
from photogram.features.sift import SiftOptions, extract_sift
from photogram.mosaic import image_homography
from photogram.scene.render import random_texture


def apply(H: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = x @ H[:, :2].T + H[:, 2]
    return y[:, :2] / y[:, 2:]


@pytest.fixture(scope="module")
def tilted_pair():
    """A texture and its image under a 3.2x compression along a 30° direction plus perspective (a view
    ~70° from the normal); H maps texture pixels (photogram convention) to the tilted image."""
    texture = cv2.cvtColor(random_texture(np.random.default_rng(5), 480, 480), cv2.COLOR_BGR2GRAY)
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    A = R.T @ np.diag([1 / 3.2, 1.0, 1.0]) @ R
    P = np.array([[1.0, 0, 0], [0, 1.0, 0], [2e-4, 1e-4, 1.0]])
    H = np.array([[1.0, 0, 170.0], [0, 1.0, 40.0], [0, 0, 1.0]]) @ P @ A
    shift = np.array([[1.0, 0, 0.5], [0, 1.0, 0.5], [0, 0, 1.0]])
    tilted = cv2.warpPerspective(texture, np.linalg.inv(shift) @ H @ shift, (560, 560), flags=cv2.INTER_LINEAR)
    return texture, tilted, H


def test_views_and_options():
    views = simulated_views(AsiftOptions())
    assert views[0] == (1.0, 0.0) and len(views) == 1 + 4 + 5 + 8
    with pytest.raises(ValueError, match="tilts"):
        AsiftOptions(tilts=(0.5,))


def test_asift_registers_a_grazing_view_that_sift_cannot(tilted_pair):
    texture, tilted, H_true = tilted_pair
    plain = image_homography(extract_sift(texture, SiftOptions(max_image_size=0)),
                             extract_sift(tilted, SiftOptions(max_image_size=0)), 2.0)
    simulated = extract_asift(texture, AsiftOptions(max_image_size=0, max_features_per_view=1500))
    affine = image_homography(simulated, extract_sift(tilted, SiftOptions(max_image_size=0)), 2.0, affine=True)
    grid = np.stack(np.meshgrid(np.linspace(40, 440, 9), np.linspace(40, 440, 9)), axis=-1).reshape(-1, 2)
    err = np.median(np.linalg.norm(apply(affine.H, grid) - apply(H_true, grid), axis=1))
    plain_err = (np.inf if plain.H is None else
                 np.median(np.linalg.norm(apply(plain.H, grid) - apply(H_true, grid), axis=1)))
    print(f"plain SIFT: {plain.num_inliers} inliers, error {plain_err:.2f} px; "
          f"ASIFT: {affine.num_inliers} inliers, error {err:.3f} px")
    assert affine.num_inliers >= 50 and err < 1.0
    assert affine.num_inliers > 3 * max(plain.num_inliers, 1)
    # keypoints map back into the image; matches are unique per query
    assert np.all((simulated.xy > -1) & (simulated.xy < 481))
    m = match_asift(simulated, extract_sift(tilted, SiftOptions(max_image_size=0)))
    assert len(np.unique(m[:, 1])) == len(m) and len(np.unique(m[:, 0])) == len(m)
