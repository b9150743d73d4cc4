"""FLIR radiometric JPEGs: APP1 segments, FFF records, raw → °C, on public samples and built files.

Real samples (tests/fixtures/flir/README.md): an SC660 R-JPEG (raw little-endian array in 10 APP1
segments) checked against ExifTool's reading and flyr; ExifTool's FLIR i7 test image (real
CameraInfo, a placeholder raw image). Files built here with the documented layout cover the PNG
raw image, big/little-endian data, shuffled segments, a record directory after the records (which
flyr cannot follow) and damaged files.
"""

from __future__ import annotations

import math
import struct
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.thermal.flir import (
    FlirCameraInfo,
    FlirFormatError,
    assemble_fff,
    fff_records,
    flir_app1_segments,
    parse_camera_info,
    raw_to_celsius,
    read_flir,
)
from photogram.thermal.radiometric import RadiometricCalibration, read_radiometric

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "flir"
SC660 = FIXTURES / "thermimage_IR_2412.jpg"
I7 = FIXTURES / "exiftool_FLIR.jpg"
DUO_PRO_R = FIXTURES / "flirpy_duo_pro_r_frame.fff"
T420_LE = FIXTURES / "flirpy_t420_le_frame.fff"


# --- an independent scalar transcription of Thermimage's raw2temp (temperatures in °C, RH in %) ---

def raw2temp(raw, E, OD, RTemp, ATemp, IRWTemp, IRT, RH, PR1, PB, PF, PO, PR2,
             ATA1, ATA2, ATB1, ATB2, ATX):
    emiss_wind = 1 - IRT
    refl_wind = 0
    h2o = (RH / 100) * math.exp(1.5587 + 0.06939 * ATemp - 0.00027816 * ATemp ** 2 + 0.00000068455 * ATemp ** 3)
    tau1 = (ATX * math.exp(-math.sqrt(OD / 2) * (ATA1 + ATB1 * math.sqrt(h2o)))
            + (1 - ATX) * math.exp(-math.sqrt(OD / 2) * (ATA2 + ATB2 * math.sqrt(h2o))))
    tau2 = tau1
    raw_refl1 = PR1 / (PR2 * (math.exp(PB / (RTemp + 273.15)) - PF)) - PO
    raw_refl1_attn = (1 - E) / E * raw_refl1
    raw_atm1 = PR1 / (PR2 * (math.exp(PB / (ATemp + 273.15)) - PF)) - PO
    raw_atm1_attn = (1 - tau1) / E / tau1 * raw_atm1
    raw_wind = PR1 / (PR2 * (math.exp(PB / (IRWTemp + 273.15)) - PF)) - PO
    raw_wind_attn = emiss_wind / E / tau1 / IRT * raw_wind
    raw_refl2_attn = refl_wind / E / tau1 / IRT * raw_refl1
    raw_atm2_attn = (1 - tau2) / E / tau1 / IRT / tau2 * raw_atm1
    raw_obj = (raw / E / tau1 / IRT / tau2 - raw_atm1_attn - raw_atm2_attn - raw_wind_attn - raw_refl1_attn
               - raw_refl2_attn)
    return PB / math.log(PR1 / (PR2 * (raw_obj + PO)) + PF) - 273.15


def reference_celsius(raw: int, c: FlirCameraInfo) -> float:
    return raw2temp(raw, c.emissivity, c.object_distance, c.reflected_temperature - 273.15,
                    c.atmospheric_temperature - 273.15, c.window_temperature - 273.15, c.window_transmission,
                    100 * c.relative_humidity, c.planck_r1, c.planck_b, c.planck_f, c.planck_o, c.planck_r2,
                    c.alpha1, c.alpha2, c.beta1, c.beta2, c.atm_x)


# --- a FLIR R-JPEG built with the documented layout (exiftool FLIR.pm) ---

CAMERA = dict(emissivity=0.9, object_distance=12.5, reflected=288.0, atmospheric=291.0, window=289.0,
              transmission=0.93, humidity=0.62, r1=17096.453, b=1428.0, f=1.0, o=-342, r2=0.046642166,
              alpha1=0.006569, alpha2=0.01262, beta1=-0.002276, beta2=-0.00667, x=1.9)


def camera_record(order: str, humidity_scale: float = 1.0, **overrides) -> bytes:
    c = {**CAMERA, **overrides}
    rec = bytearray(0x380)
    struct.pack_into(order + "H", rec, 0, 2)
    struct.pack_into(order + "6f", rec, 0x20, c["emissivity"], c["object_distance"], c["reflected"],
                     c["atmospheric"], c["window"], c["transmission"])
    struct.pack_into(order + "f", rec, 0x3C, c["humidity"] * humidity_scale)
    struct.pack_into(order + "3f", rec, 0x58, c["r1"], c["b"], c["f"])
    struct.pack_into(order + "5f", rec, 0x70, c["alpha1"], c["alpha2"], c["beta1"], c["beta2"], c["x"])
    struct.pack_into(order + "if", rec, 0x308, c["o"], c["r2"])
    return bytes(rec)


def raw_record(raw: np.ndarray, order: str, png: bool) -> bytes:
    h, w = raw.shape
    head = bytearray(32)
    struct.pack_into(order + "3H", head, 0, 2, w, h)
    if png:  # FLIR writes the 16-bit samples little-endian into the (big-endian) PNG
        ok, data = cv2.imencode(".png", raw.astype(np.uint16).byteswap())
        assert ok
        return bytes(head) + data.tobytes()
    return bytes(head) + raw.astype(order + "u2").tobytes()


def build_fff(records: list[tuple[int, bytes]], order: str = ">", directory_last: bool = False,
              count: int | None = None) -> bytes:
    """FFF header + record directory + records; the directory after the records if ``directory_last``."""
    n = len(records) + 2  # two free entries, as cameras write
    body, entries = bytearray(), []
    start = 64 if directory_last else 64 + 32 * n
    for kind, data in records:
        entries.append((kind, 1, 100, 1, start + len(body), len(data), 0, 0, 0))
        body += data
    directory = b"".join(struct.pack(order + "HHIIIIIII", *e) for e in entries) + bytes(64)
    dir_offset = 64 + len(body) if directory_last else 64
    header = bytearray(64)
    header[:4] = b"FFF\x00"
    struct.pack_into(order + "III", header, 0x14, 100, dir_offset, n if count is None else count)
    return bytes(header) + (bytes(body) + directory if directory_last else directory + bytes(body))


def build_jpeg(fff: bytes, chunk: int = 65000, shuffle: bool = False, drop: int | None = None) -> bytes:
    """A small JPEG with ``fff`` split into APP1 FLIR segments of at most ``chunk`` bytes."""
    ok, jpeg = cv2.imencode(".jpg", np.full((16, 16), 90, dtype=np.uint8))
    assert ok
    jpeg = jpeg.tobytes()
    shares = [fff[i:i + chunk] for i in range(0, len(fff), chunk)]
    segments = [b"\xff\xe1" + (2 + 8 + len(s)).to_bytes(2, "big") + b"FLIR\x00\x01" + bytes([k, len(shares) - 1]) + s
                for k, s in enumerate(shares)]
    if drop is not None:
        del segments[drop]
    if shuffle:
        segments = segments[::-1]
    return jpeg[:2] + b"".join(segments) + jpeg[2:]


def raw_image(seed: int = 0, shape=(24, 32)) -> np.ndarray:
    return np.random.default_rng(seed).integers(9000, 30000, size=shape).astype(np.uint16)


# --- the real samples ---

def test_sc660_sample_matches_exiftool_and_is_plausible():
    thermo = read_flir(SC660)
    assert thermo is not None and thermo.raw_format == "raw little-endian"
    raw = thermo.raw
    # ExifTool's RawThermalImage of this file (tests/fixtures/flir/README.md)
    assert raw.shape == (480, 640) and raw.dtype == np.uint16
    assert (raw.min(), raw.max(), int(raw.astype(np.int64).sum()), raw[240, 320]) == (17917, 20218, 5805881680,
                                                                                       18426)
    c = thermo.camera
    assert c.emissivity == pytest.approx(0.95) and c.object_distance == pytest.approx(1.0)
    assert c.reflected_temperature - 273.15 == pytest.approx(20.0, abs=1e-4)
    assert c.relative_humidity == pytest.approx(0.5) and c.window_transmission == pytest.approx(1.0)
    assert (c.planck_r1, c.planck_b, c.planck_f, c.planck_o) == pytest.approx((21106.77, 1501, 1, -7340))
    assert c.planck_r2 == pytest.approx(0.012545258, rel=1e-7)
    celsius = thermo.celsius()
    assert np.isfinite(celsius).all() and 20 < celsius.min() < celsius.max() < 40  # a warm subject in a room
    for r, k in [(0, 0), (240, 320), (479, 639), (100, 200)]:
        assert celsius[r, k] == pytest.approx(reference_celsius(int(raw[r, k]), c), abs=1e-9)
    image = read_radiometric(SC660)
    assert image.unit == "degC" and image.source == "flir-jpeg" and image.bits == 16
    np.testing.assert_array_equal(image.values, celsius)


@pytest.mark.parametrize("path, shape, stats, pixel, planck, span", [
    # ExifTool's RawThermalImage (min, max, sum) and row 100 column 200; Planck R1, B, O, R2; plausible °C
    (DUO_PRO_R, (512, 640), (2623, 2739, 883630591), 2690, (364058, 1428, -228, 1.0), (0, 30)),  # outdoors, Nov.
    (T420_LE, (240, 320), (17899, 19192, 1383988992), 18087, (16125.788, 1420.1, -5588, 0.010903412), (15, 40)),
])
def test_fff_frames_match_exiftool(path, shape, stats, pixel, planck, span):
    thermo = read_flir(path)
    raw, c = thermo.raw, thermo.camera
    assert raw.shape == shape and thermo.raw_format == "raw little-endian"
    assert (raw.min(), raw.max(), int(raw.astype(np.int64).sum())) == stats and raw[100, 200] == pixel
    assert (c.planck_r1, c.planck_b, c.planck_o, c.planck_r2) == pytest.approx(planck, rel=1e-7)
    celsius = thermo.celsius()
    assert np.isfinite(celsius).all() and span[0] < celsius.min() < celsius.max() < span[1]
    assert celsius[100, 200] == pytest.approx(reference_celsius(pixel, c), abs=1e-9)
    image = read_radiometric(path)
    assert image.source == "flir-fff" and image.unit == "degC"


def test_sc660_sample_equals_flyr():
    flyr = pytest.importorskip("flyr")
    ours = read_flir(SC660).celsius()
    theirs = np.asarray(flyr.unpack(str(SC660)).celsius, dtype=np.float64)
    assert np.abs(ours - theirs).max() < 0.01


def test_exiftool_sample_camera_info_and_placeholder_raw_image():
    data = I7.read_bytes()
    segments = flir_app1_segments(data, I7)
    assert [(k, n) for k, n, _ in segments] == [(0, 1)]
    order, records = fff_records(assemble_fff(segments, I7), I7)
    offset, length = records[32]
    c = parse_camera_info(assemble_fff(segments)[offset:offset + length], order, I7)
    # t/FLIR_2.out of ExifTool
    assert (c.planck_r1, c.planck_b, c.planck_f, c.planck_o) == pytest.approx((13799.269, 1374.5, 1.35, -6646))
    assert c.planck_r2 == pytest.approx(0.022241818, rel=1e-7) and c.emissivity == pytest.approx(0.80)
    assert c.atmospheric_temperature - 273.15 == pytest.approx(20.0, abs=1e-4)
    with pytest.raises(FlirFormatError, match=r"exiftool_FLIR\.jpg: the raw thermal PNG is 8 x 8 8-bit RGB"):
        read_flir(I7)


def test_unreadable_sample_names_file_and_reason_and_blames_no_package():
    with pytest.raises(FlirFormatError) as first:
        read_radiometric(I7)
    message = str(first.value)
    assert "exiftool_FLIR.jpg" in message and "8 x 8 8-bit RGB" in message and "placeholder" in message
    assert "install" not in message  # damaged data: no other reader is tried, none is blamed
    with pytest.raises(FlirFormatError) as again:  # remembered: the same message, no second attempt
        read_radiometric(I7)
    assert str(again.value) == message


def unknown_version_jpeg(raw: np.ndarray, directory_last: bool = False) -> bytes:
    """An FFF container of format version 7 (unknown here; flyr does not look at the version)."""
    fff = bytearray(build_fff([(1, raw_record(raw, "<", False)), (32, camera_record("<"))],
                              directory_last=directory_last))  # FFF big-endian, records little (as SC660)
    struct.pack_into(">I", fff, 0x14, 7)
    return build_jpeg(bytes(fff))


def test_unknown_variant_without_flyr_says_flyr_is_missing(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "flyr", None)  # import flyr raises ImportError
    path = tmp_path / "v7.jpg"
    path.write_bytes(unknown_version_jpeg(raw_image()))
    with pytest.raises(FlirFormatError, match=r"v7\.jpg: unsupported FFF format version 7 .*the optional "
                                              r"fallback reader flyr is not installed"):
        read_radiometric(path)


def test_unknown_variant_goes_to_flyr_once(tmp_path):
    pytest.importorskip("flyr")
    raw = raw_image(2)
    path = tmp_path / "v7.jpg"
    path.write_bytes(unknown_version_jpeg(raw))
    image = read_radiometric(path)
    assert image.source == "flir-jpeg (flyr)" and image.unit == "degC"
    known = tmp_path / "v100.jpg"
    known.write_bytes(build_jpeg(build_fff([(1, raw_record(raw, "<", False)), (32, camera_record("<"))])))
    assert np.abs(image.values - read_radiometric(known).values).max() < 0.01
    broken = tmp_path / "v7_dir_last.jpg"  # flyr cannot follow a directory after the records either
    broken.write_bytes(unknown_version_jpeg(raw, directory_last=True))
    with pytest.raises(FlirFormatError) as err:
        read_radiometric(broken)
    message = str(err.value)
    assert message.startswith(f"{broken}: unsupported FFF format version 7")
    assert "flyr" in message and "(installed) cannot read it either" in message and "not installed" not in message


def _importable(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


# --- built files ---

@pytest.mark.parametrize("fff_order, order, png", [(">", ">", True), (">", ">", False), ("<", "<", True),
                                                    ("<", "<", False), (">", "<", False), (">", "<", True)])
def test_built_file_round_trip(tmp_path, fff_order, order, png):
    raw = raw_image()
    fff = build_fff([(34, bytes(100)), (1, raw_record(raw, order, png)), (32, camera_record(order))], fff_order)
    path = tmp_path / "a.jpg"
    path.write_bytes(build_jpeg(fff, chunk=700, shuffle=True))  # many segments, stored in reverse order
    thermo = read_flir(path)
    np.testing.assert_array_equal(thermo.raw, raw)
    assert thermo.raw_format == ("png" if png else "raw big-endian" if order == ">" else "raw little-endian")
    c = thermo.camera
    assert c.object_distance == pytest.approx(12.5) and c.relative_humidity == pytest.approx(0.62)
    celsius = thermo.celsius()
    for r, k in [(0, 0), (5, 17), (23, 31)]:
        assert celsius[r, k] == pytest.approx(reference_celsius(int(raw[r, k]), c), abs=1e-9)
    image = read_radiometric(path)
    assert image.unit == "degC" and image.source == "flir-jpeg"
    np.testing.assert_allclose(image.values, celsius)


def test_directory_after_the_records_which_flyr_cannot_follow(tmp_path):
    raw = raw_image(1)
    fff = build_fff([(1, raw_record(raw, ">", True)), (32, camera_record(">"))], directory_last=True)
    path = tmp_path / "core.jpg"
    path.write_bytes(build_jpeg(fff))
    np.testing.assert_array_equal(read_flir(path).raw, raw)
    assert read_radiometric(path).source == "flir-jpeg"
    if _importable("flyr"):  # the failure of issue 17: flyr reads the directory from the FFF start
        import flyr

        with pytest.raises(KeyError):
            flyr.unpack(str(path))


def test_blackbody_settings_reduce_to_the_planck_inverse():
    raw = np.array([[8000, 15000, 30000]], dtype=np.uint16)
    fff = build_fff([(1, raw_record(raw, ">", False)),
                     (32, camera_record(">", emissivity=1.0, object_distance=0.0, transmission=1.0))])
    from photogram.thermal.flir import read_flir_bytes

    thermo = read_flir_bytes(build_jpeg(fff))
    planck = RadiometricCalibration.planck(CAMERA["r1"], CAMERA["r2"], CAMERA["b"], CAMERA["f"], CAMERA["o"])
    np.testing.assert_allclose(thermo.celsius(), planck.apply(raw.astype(np.float64)), atol=1e-3)
    # emissivity below 1 raises the object temperature above the blackbody-equivalent one when warm
    warm = camera_record(">", emissivity=0.8, object_distance=0.0, transmission=1.0)
    hot = read_flir_bytes(build_jpeg(build_fff([(1, raw_record(raw, ">", False)), (32, warm)]))).celsius()
    assert hot[0, 2] > thermo.celsius()[0, 2]


def test_humidity_in_percent_and_no_raw_record(tmp_path):
    from photogram.thermal.flir import read_flir_bytes

    fff = build_fff([(1, raw_record(raw_image(), "<", False)), (32, camera_record("<", humidity_scale=100))], "<")
    assert read_flir_bytes(build_jpeg(fff)).camera.relative_humidity == pytest.approx(0.62)
    picture_only = tmp_path / "picture.jpg"
    picture_only.write_bytes(build_jpeg(build_fff([(34, bytes(64)), (32, camera_record(">"))])))
    assert read_flir(picture_only) is None
    image = read_radiometric(picture_only)  # a FLIR JPEG that is only a picture
    assert "not radiometric" in image.unit and image.bits == 8
    plain = tmp_path / "plain.jpg"
    cv2.imwrite(str(plain), np.full((8, 8), 7, dtype=np.uint8))
    assert read_flir(plain) is None


@pytest.mark.parametrize("damage, match", [
    ("truncated", r"declares \d+ bytes, but the file ends"),
    ("missing", r"incomplete: 2 of its 3 APP1 segments"),
    ("count", r"claims 100000000 entries"),
    ("size", r"60000 x 24 raw thermal image"),
    ("short", r"holds \d+ bytes, a 32 x 24 16-bit array needs 1536"),
    ("emissivity", r"emissivity 0 not in \(0, 1\]"),
    ("camera", r"RawData record but no CameraInfo"),
    ("magic", r"does not start with an FFF header"),
    ("version", r"unsupported FFF format version"),
])
def test_damaged_files_say_what_is_wrong(tmp_path, damage, match):
    raw = raw_image()
    rec_raw, rec_cam = raw_record(raw, ">", False), camera_record(">")
    records = [(1, rec_raw), (32, rec_cam)]
    count = None
    if damage == "size":
        rec_raw = bytearray(rec_raw)
        struct.pack_into(">H", rec_raw, 2, 60000)
        records = [(1, bytes(rec_raw)), (32, rec_cam)]
    elif damage == "short":
        records = [(1, rec_raw[:-40]), (32, rec_cam)]
    elif damage == "emissivity":
        records = [(1, rec_raw), (32, camera_record(">", emissivity=0.0))]
    elif damage == "camera":
        records = [(1, rec_raw)]
    elif damage == "count":
        count = 100_000_000
    fff = bytearray(build_fff(records, count=count))
    if damage == "magic":
        fff[:4] = b"XYZ\x00"
    elif damage == "version":
        struct.pack_into(">I", fff, 0x14, 7)
    data = build_jpeg(bytes(fff), chunk=1000, drop=1 if damage == "missing" else None)
    if damage == "truncated":
        data = data[:len(data) // 2]
    path = tmp_path / f"{damage}.jpg"
    path.write_bytes(data)
    with pytest.raises(FlirFormatError, match=rf"{damage}\.jpg: .*{match}"):
        read_flir(path)
    if damage not in ("magic", "version"):  # damaged data: the same error, no other reader tried
        with pytest.raises(FlirFormatError, match=rf"{damage}\.jpg: .*{match}") as err:
            read_radiometric(path)
        assert "flyr" not in str(err.value)


def test_raw_to_celsius_is_vectorised_and_nan_below_range():
    c = read_flir(SC660).camera
    values = raw_to_celsius(np.array([[0, 18426], [65535, 7340]]), c)
    assert values.shape == (2, 2) and np.isnan(values[0, 0]) and np.isfinite(values[0, 1])
    assert values[1, 0] > values[0, 1]
