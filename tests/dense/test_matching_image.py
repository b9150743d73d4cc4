"""The depth maps match 16-bit images at full precision: a low-contrast texture beside one hot spot keeps
its detail (an 8-bit min-max copy flattens it), and 8-bit images are matched as before."""

from __future__ import annotations

import numpy as np

from photogram.camera import Camera
from photogram.dense.pipeline import load_view_image, matching_image
from photogram.dense.planesweep import gray_image
from photogram.io.images import write_image


def test_sixteen_bit_images_keep_their_low_contrast_texture(tmp_path) -> None:
    rng = np.random.default_rng(0)
    wall = 7000 + rng.integers(0, 12, (60, 80))  # a 12-count texture
    wall[5:8, 5:8] = 20000  # one hot spot takes an 8-bit min-max stretch's range
    write_image(tmp_path / "t.tif", wall.astype(np.uint16))
    camera = Camera("PINHOLE", 80, 60, [70.0, 70.0, 40.0, 30.0])
    full = matching_image(tmp_path / "t.tif", camera)
    assert full.dtype == np.float32 and full.shape == (60, 80)
    eight = gray_image(load_view_image(tmp_path / "t.tif", camera))
    region = np.s_[20:, 20:]
    # the 8-bit copy leaves the texture about 0.2 grey levels: zero after rounding
    assert np.std(eight[region]) < 0.5
    assert np.std(full[region]) > 30  # 0.5..99.5 percentiles onto 0..255
    # values are an affine map of the counts (no rounding): the NCC of any window is the counts' NCC
    a, b = wall[region].ravel().astype(np.float64), full[region].ravel().astype(np.float64)
    assert np.corrcoef(a, b)[0, 1] > 0.999999
    # smaller camera: area-resized
    half = matching_image(tmp_path / "t.tif", camera.rescaled(0.5))
    assert half.shape == (30, 40)


def test_eight_bit_images_are_matched_as_before(tmp_path) -> None:
    rng = np.random.default_rng(1)
    image = rng.integers(0, 255, (60, 80, 3)).astype(np.uint8)
    write_image(tmp_path / "c.png", image)
    camera = Camera("PINHOLE", 80, 60, [70.0, 70.0, 40.0, 30.0])
    assert np.array_equal(matching_image(tmp_path / "c.png", camera), load_view_image(tmp_path / "c.png", camera))
