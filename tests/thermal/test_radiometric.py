"""Radiometric input: units always recorded, conversions, bit-depth checks, FLIR JPEG without flyr."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.thermal.radiometric import (
    FlirFormatError,
    RadiometricCalibration,
    check_uniform_bit_depth,
    image_bit_depth,
    read_radiometric,
)


def test_16bit_counts_are_kept_with_their_unit(tmp_path):
    raw = (3000 + np.arange(200).reshape(10, 20)).astype(np.uint16)
    cv2.imwrite(str(tmp_path / "a.tiff"), raw)
    image = read_radiometric(tmp_path / "a.tiff")
    assert image.unit == "counts" and image.bits == 16
    np.testing.assert_array_equal(image.values, raw.astype(np.float64))


def test_linear_and_planck_conversions(tmp_path):
    raw = np.array([[3000, 4000]], dtype=np.uint16)
    cv2.imwrite(str(tmp_path / "a.png"), raw)
    lin = read_radiometric(tmp_path / "a.png", RadiometricCalibration.linear(0.04, -273.15, "degC"))
    assert lin.unit == "degC"
    np.testing.assert_allclose(lin.values, [[0.04 * 3000 - 273.15, 0.04 * 4000 - 273.15]])
    # Planck: T = B / ln(R1 / (R2 (S + O)) + F) - 273.15, inverse S = R1 / (R2 (exp(B / T) - F)) - O
    r1, r2, b, f, o = 17096.453, 0.046642166, 1428.0, 1.0, -342.0
    t_kelvin = np.array([273.15, 300.0, 350.0])
    s = r1 / (r2 * (np.exp(b / t_kelvin) - f)) - o
    cal = RadiometricCalibration.planck(r1, r2, b, f, o)
    np.testing.assert_allclose(cal.apply(s), t_kelvin - 273.15, atol=1e-9)
    assert "degC" in cal.unit and cal.to_dict()["B"] == b
    with pytest.raises(ValueError):
        RadiometricCalibration("planck", "degC")
    with pytest.raises(ValueError):
        RadiometricCalibration.linear(0.0, 1.0)


def test_8bit_rendering_says_it_is_not_radiometric(tmp_path):
    cv2.imwrite(str(tmp_path / "a.jpg"), np.full((8, 8), 100, dtype=np.uint8))
    image = read_radiometric(tmp_path / "a.jpg", RadiometricCalibration.linear(2.0, 0.0))
    assert "not radiometric" in image.unit and image.bits == 8
    assert np.all(np.abs(image.values - 100) <= 1)  # the calibration is not applied to grey levels


def test_incomplete_flir_jpeg_raises_and_names_the_file(tmp_path):
    _ok, jpeg = cv2.imencode(".jpg", np.full((8, 8), 50, dtype=np.uint8))
    data = jpeg.tobytes()
    app1 = b"\xff\xe1" + (4 + 5 + 8).to_bytes(2, "big") + b"FLIR\x00" + b"\x01" * 10  # segment 1 of 2 only
    path = tmp_path / "flir.jpg"
    path.write_bytes(data[:2] + app1 + data[2:])
    with pytest.raises(FlirFormatError, match=r"flir\.jpg: the FLIR data is incomplete") as err:
        read_radiometric(path)
    assert "install" not in str(err.value)  # never blames a package, present or not


def test_mixed_bit_depths_name_the_files(tmp_path):
    for k in range(3):
        cv2.imwrite(str(tmp_path / f"t{k}.tiff"), np.full((4, 4), 3000 + k, dtype=np.uint16))
    cv2.imwrite(str(tmp_path / "render.jpg"), np.full((4, 4), 9, dtype=np.uint8))
    assert image_bit_depth(tmp_path / "t0.tiff") == 16 and image_bit_depth(tmp_path / "render.jpg") == 8
    paths = sorted(tmp_path.iterdir())
    with pytest.raises(ValueError, match=r"mixed bit depths.*3 files are 16-bit.*8-bit: render\.jpg"):
        check_uniform_bit_depth(paths)
    assert check_uniform_bit_depth([p for p in paths if p.suffix == ".tiff"]) == 16
