"""Tests of photogram.io.images: decoding and its errors, sizes, folders, EXIF and the focal prior,
downscaling, and video frame sampling (on a video written here)."""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import shared_data_dir
from photogram.io.images import (
    SENSOR_WIDTHS_MM,
    ExifInfo,
    ImageReadError,
    VideoFrames,
    default_focal_px,
    downscale_for_features,
    focal_length_px_from_exif,
    image_size,
    list_images,
    lookup_sensor_width_mm,
    read_exif,
    read_image,
    write_image,
    write_png,
)

DATA = shared_data_dir()
try:
    from PIL import Image as PIL
except ImportError:  # pragma: no cover
    PIL = None
needs_pillow = pytest.mark.skipif(PIL is None, reason="Pillow is not installed (EXIF reading needs it)")


def _data_file(*parts: str) -> Path:
    path = DATA.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"real data file {path} not present (see ../shared/data/INDEX.md)")
    return path


def _thermitage_tiff() -> Path:
    folder = DATA / "thermitage-DUNR-TIR" / "Datasets" / "TIR" / "RadTIFF"
    files = sorted(folder.glob("*.tiff")) if folder.is_dir() else []
    if not files:
        pytest.skip(f"Thermitage radiometric TIFFs not present in {folder}")
    return files[0]


def _write(path: Path, image: np.ndarray, params: list[int] | None = None) -> Path:
    ok, buf = cv2.imencode(path.suffix, image, params or [])
    assert ok
    path.write_bytes(buf.tobytes())
    return path


RNG = np.random.default_rng(7)
GRAY8 = RNG.integers(0, 256, (30, 40), dtype=np.uint8)
BGR8 = RNG.integers(0, 256, (30, 40, 3), dtype=np.uint8)
GRAY16 = RNG.integers(0, 65536, (30, 40), dtype=np.uint16)
BGR16 = RNG.integers(0, 65536, (30, 40, 3), dtype=np.uint16)


# ----------------------------------------------------------------------------------- read_image


@pytest.mark.parametrize(
    ("name", "image"),
    [
        ("g8.png", GRAY8), ("c8.png", BGR8), ("g16.png", GRAY16), ("c16.png", BGR16),
        ("g8.tif", GRAY8), ("g16.tiff", GRAY16), ("c16.tif", BGR16),
        ("f32.tif", RNG.random((30, 40)).astype(np.float32)),
        ("c8.ppm", BGR8), ("g8.pgm", GRAY8), ("g16.pgm", GRAY16), ("c8.bmp", BGR8),
    ],
)
def test_read_image_lossless_round_trip_keeps_shape_and_dtype(tmp_path, name, image):
    path = _write(tmp_path / name, image)
    out = read_image(path)
    assert out.dtype == image.dtype
    assert out.shape == image.shape
    np.testing.assert_array_equal(out, image)


def test_read_image_jpeg_gray_and_colour(tmp_path):
    smooth = cv2.GaussianBlur(BGR8, (7, 7), 2)
    colour = read_image(_write(tmp_path / "c.jpg", smooth, [cv2.IMWRITE_JPEG_QUALITY, 98]))
    gray = read_image(_write(tmp_path / "g.JPEG", smooth[..., 1], [cv2.IMWRITE_JPEG_QUALITY, 98]))
    assert colour.shape == (30, 40, 3) and colour.dtype == np.uint8
    assert gray.shape == (30, 40) and gray.dtype == np.uint8
    assert np.abs(colour.astype(int) - smooth).mean() < 4  # BGR order kept, not swapped


def test_read_image_non_ascii_path(tmp_path):
    folder = tmp_path / "Bilder – été 日本"
    folder.mkdir()
    path = _write(folder / "façade_ü.png", BGR8)
    np.testing.assert_array_equal(read_image(path), BGR8)
    assert image_size(path) == (40, 30)


def test_read_image_empty_file(tmp_path):
    path = tmp_path / "empty.jpg"
    path.write_bytes(b"")
    with pytest.raises(ImageReadError, match="empty file") as info:
        read_image(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, ValueError)
    assert info.value.path == path


def test_read_image_text_file_named_jpg(tmp_path):
    path = tmp_path / "notes.jpg"
    path.write_text("these are not pixels\n")
    with pytest.raises(ImageReadError, match="not an image") as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_read_image_unknown_binary(tmp_path):
    path = tmp_path / "noise.png"
    path.write_bytes(bytes(RNG.integers(0, 256, 300, dtype=np.uint8)))
    with pytest.raises(ImageReadError, match="not an image or an unsupported format"):
        read_image(path)


@pytest.mark.parametrize("fraction", [0.2, 0.6, 0.99])
def test_read_image_truncated_jpeg(tmp_path, fraction):
    data = cv2.imencode(".jpg", BGR8)[1].tobytes()
    path = tmp_path / "cut.jpg"
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(ImageReadError, match="truncated") as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_read_image_truncated_png(tmp_path):
    data = cv2.imencode(".png", BGR8)[1].tobytes()
    path = tmp_path / "cut.png"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ImageReadError, match="truncated PNG"):
        read_image(path)


def test_read_image_corrupt_png(tmp_path):
    data = bytearray(cv2.imencode(".png", BGR8)[1].tobytes())
    start = data.find(b"IDAT") + 4
    data[start : start + 200] = bytes(200)  # pixel data destroyed, structure (IEND) intact
    path = tmp_path / "bad.png"
    path.write_bytes(bytes(data))
    with pytest.raises(ImageReadError, match="corrupt PNG"):
        read_image(path)


def test_read_image_truncated_tiff(tmp_path):
    data = cv2.imencode(".tif", BGR16)[1].tobytes()
    path = tmp_path / "cut.tif"
    path.write_bytes(data[: len(data) // 3])
    with pytest.raises(ImageReadError, match="truncated or corrupt TIFF"):
        read_image(path)


def test_read_image_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_image(tmp_path / "nope.png")


def test_read_real_images():
    strecha = read_image(_data_file("strecha-fountain-P11", "images", "0000.jpg"))
    assert strecha.shape == (2048, 3072, 3) and strecha.dtype == np.uint8
    boat = read_image(_data_file("oxford-affine-graf-boat", "boat", "img1.pgm"))
    assert boat.shape == (680, 850) and boat.dtype == np.uint8


@needs_pillow
def test_read_thermitage_16bit_tiff_that_opencv_rejects():
    """The radiometric TIFFs lack PhotometricInterpretation: OpenCV fails, the Pillow fallback reads them."""
    path = _thermitage_tiff()
    image = read_image(path)
    assert image.shape == (512, 640) and image.dtype == np.uint16
    assert 2998 <= image.min() <= image.max() <= 4417  # the documented range of the set
    np.testing.assert_array_equal(image, np.asarray(PIL.open(path)))
    jpg = read_image(path.parents[1] / "RadJPG" / path.name.replace(".tiff", ".jpg"))
    assert jpg.shape == (512, 640) and jpg.dtype == np.uint8


# ----------------------------------------------------------------------------------- image_size


def test_image_size_header_and_errors(tmp_path):
    assert image_size(_write(tmp_path / "a.png", BGR16)) == (40, 30)
    assert image_size(_write(tmp_path / "b.pgm", GRAY8)) == (40, 30)
    empty = tmp_path / "e.png"
    empty.write_bytes(b"")
    with pytest.raises(ImageReadError, match="empty file"):
        image_size(empty)
    text = tmp_path / "t.jpg"
    text.write_text("hello")
    with pytest.raises(ImageReadError, match="not an image"):
        image_size(text)
    with pytest.raises(FileNotFoundError):
        image_size(tmp_path / "missing.png")


def test_image_size_reads_only_the_header(tmp_path):
    data = cv2.imencode(".jpg", BGR8)[1].tobytes()
    path = tmp_path / "cut.jpg"
    path.write_bytes(data[: int(len(data) * 0.7)])
    assert image_size(path) == (40, 30)  # documented: the header is intact, pixels are not checked


def test_image_size_real():
    assert image_size(_data_file("strecha-fountain-P11", "images", "0000.jpg")) == (3072, 2048)
    assert image_size(_thermitage_tiff()) == (640, 512)


# ---------------------------------------------------------------------------------- list_images


def _make_folder(tmp_path: Path) -> Path:
    root = tmp_path / "imgs"
    (root / "sub").mkdir(parents=True)
    (root / ".cache").mkdir()
    for name in ("b.PNG", "a.JPG", "c.tiff", "._a.JPG", "z.jpeg"):
        _write(root / name, BGR8) if not name.startswith(".") else (root / name).write_bytes(b"\x00\x05")
    (root / "notes.txt").write_text("x")
    _write(root / "sub" / "d.png", BGR8)
    _write(root / ".cache" / "e.png", BGR8)
    return root


def test_list_images_sorted_case_insensitive_no_hidden(tmp_path):
    root = _make_folder(tmp_path)
    assert [p.name for p in list_images(root)] == ["a.JPG", "b.PNG", "c.tiff", "z.jpeg"]
    rec = list_images(root, recursive=True)
    assert [p.relative_to(root).as_posix() for p in rec] == ["a.JPG", "b.PNG", "c.tiff", "sub/d.png", "z.jpeg"]
    assert all(p.is_file() for p in rec)


def test_list_images_errors(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "readme.txt").write_text("no images")
    with pytest.raises(ValueError, match="no image files") as info:
        list_images(empty)
    assert str(empty) in str(info.value)
    with pytest.raises(FileNotFoundError):
        list_images(tmp_path / "absent")
    with pytest.raises(NotADirectoryError):
        list_images(empty / "readme.txt")


def test_list_images_validate_skips_bad_files_with_warning(tmp_path, caplog):
    root = _make_folder(tmp_path)
    (root / "broken.jpg").write_bytes(b"")
    (root / "fake.png").write_text("not an image")
    with caplog.at_level(logging.WARNING):
        paths = list_images(root, validate=True)
    assert [p.name for p in paths] == ["a.JPG", "b.PNG", "c.tiff", "z.jpeg"]
    messages = caplog.text
    assert "broken.jpg" in messages and "empty file" in messages and "fake.png" in messages
    only_bad = tmp_path / "bad"
    only_bad.mkdir()
    (only_bad / "x.jpg").write_bytes(b"")
    caplog.clear()
    with caplog.at_level(logging.WARNING), pytest.raises(ValueError, match="no readable image"):
        list_images(only_bad, validate=True)
    assert "x.jpg" in caplog.text


# ----------------------------------------------------------------------------------------- EXIF


def _jpeg_with_exif(path: Path, make: str, model: str, f_mm: float, f35: int | None, size=(60, 40)) -> Path:
    image = PIL.fromarray(np.zeros((size[1], size[0], 3), np.uint8))
    exif = PIL.Exif()
    exif[0x010F], exif[0x0110], exif[0x0112] = make, model, 6
    sub = exif.get_ifd(0x8769)
    sub[0x920A] = f_mm
    if f35 is not None:
        sub[0xA405] = f35
    sub[0xA002], sub[0xA003] = 7360, 4912
    sub[0x9003], sub[0x9291] = "2024:01:02 03:04:05", "25"
    gps = exif.get_ifd(0x8825)
    gps[1], gps[2], gps[3], gps[4] = "S", (50.0, 52.0, 17.5), "W", (4.0, 41.0, 49.14)
    gps[5], gps[6] = b"\x01", 12.5
    image.save(path, exif=exif)
    return path


@needs_pillow
def test_read_exif_written_fields(tmp_path):
    exif = read_exif(_jpeg_with_exif(tmp_path / "e.jpg", "NIKON CORPORATION", "NIKON D800", 24.0, 24))
    assert exif.make == "NIKON CORPORATION" and exif.model == "NIKON D800"
    assert exif.focal_length_mm == pytest.approx(24.0) and exif.focal_length_35mm == pytest.approx(24.0)
    assert (exif.width, exif.height, exif.orientation) == (7360, 4912, 6)
    assert exif.gps_latitude == pytest.approx(-(50 + 52 / 60 + 17.5 / 3600))
    assert exif.gps_longitude == pytest.approx(-(4 + 41 / 60 + 49.14 / 3600))
    assert exif.gps_altitude == pytest.approx(-12.5)  # AltitudeRef 1 = below sea level
    assert exif.has_gps
    assert exif.datetime_original == "2024:01:02 03:04:05.25"


@needs_pillow
def test_read_exif_none_and_errors(tmp_path):
    assert read_exif(_write(tmp_path / "plain.png", BGR8)) == ExifInfo()
    assert not ExifInfo().has_gps
    empty = tmp_path / "e.jpg"
    empty.write_bytes(b"")
    with pytest.raises(ImageReadError, match="empty file"):
        read_exif(empty)
    text = tmp_path / "t.jpg"
    text.write_text("hello")
    with pytest.raises(ImageReadError, match="not an image"):
        read_exif(text)


@needs_pillow
def test_read_exif_broken_block_warns_naming_the_file(tmp_path):
    data = cv2.imencode(".jpg", BGR8)[1].tobytes()
    payload = b"Exif\x00\x00II*\x00\x08\x00\x00\x00\xff\xff" + b"\x01" * 20  # 65535 entries announced
    path = tmp_path / "bad_exif.jpg"
    path.write_bytes(data[:2] + b"\xff\xe1" + (len(payload) + 2).to_bytes(2, "big") + payload + data[2:])
    with pytest.warns(UserWarning, match="bad_exif.jpg"):
        exif = read_exif(path)
    assert exif.make is None and exif.focal_length_mm is None
    assert read_image(path).shape == (30, 40, 3)  # the pixels are fine


@needs_pillow
def test_exif_of_the_datasets():
    """What the real data's EXIF gives (see the report): Strecha none, Leuven an iPhone 6 with GPS,
    Thermitage TIFF the camera, 13 mm and the 17 µm pixel pitch."""
    strecha = _data_file("strecha-fountain-P11", "images", "0000.jpg")
    assert read_exif(strecha) == ExifInfo()
    assert focal_length_px_from_exif(read_exif(strecha), 3072, 2048) is None
    assert default_focal_px(3072, 2048) == pytest.approx(3686.4)

    leuven = read_exif(_data_file("opencv-leuven-two-view", "leuvenA.jpg"))
    assert (leuven.make, leuven.model) == ("Apple", "iPhone 6")
    assert leuven.focal_length_mm == pytest.approx(4.15) and leuven.focal_length_35mm == 29
    assert (leuven.width, leuven.height) == (3264, 2448)  # the original size; the file is 751x563
    assert leuven.gps_latitude == pytest.approx(50.8715, abs=1e-4)
    assert leuven.gps_longitude == pytest.approx(4.6970, abs=1e-4)
    fx_calibrated = 651.45  # essential_mat_data.txt
    diag = focal_length_px_from_exif(leuven, 751, 563)
    width_rule = focal_length_px_from_exif(leuven, 751, 563, equivalent_35mm="width")
    table = focal_length_px_from_exif(replace(leuven, focal_length_35mm=None), 751, 563)
    assert diag == pytest.approx(29 / 43.27 * math.hypot(751, 563))
    assert width_rule == pytest.approx(29 / 36 * 751)
    assert abs(table / fx_calibrated - 1) < 0.01 < abs(diag / fx_calibrated - 1) < abs(width_rule / fx_calibrated - 1)

    tiff = read_exif(_thermitage_tiff())
    assert (tiff.make, tiff.model) == ("Workswell", "WIRIS Pro")
    assert tiff.focal_length_mm == pytest.approx(13.0)
    assert 1 / tiff.focal_plane_x_res == pytest.approx(0.017, rel=1e-3)  # 17 µm pixels
    f_px = focal_length_px_from_exif(tiff, 640, 512)
    assert f_px == pytest.approx(13.0 / 0.017, rel=1e-3)
    assert abs(f_px / 767.128 - 1) < 0.005  # the lab calibration (DUNR-GeoCamCal-TIR.xml)


# ------------------------------------------------------------------------------ focal length prior


def test_focal_rules_and_their_order():
    exif = ExifInfo(make="Canon", model="Canon EOS D60", focal_length_mm=20.4, focal_length_35mm=33.0)
    # 1. a sensor width given by the user wins
    assert focal_length_px_from_exif(exif, 3072, 2048, sensor_width_mm=22.7) == pytest.approx(20.4 / 22.7 * 3072)
    # 2. then the 35 mm equivalent (both rules agree on 3:2 images)
    d = focal_length_px_from_exif(exif, 3072, 2048)
    w = focal_length_px_from_exif(exif, 3072, 2048, equivalent_35mm="width")
    assert d == pytest.approx(w, rel=1e-3) and w == pytest.approx(33 / 36 * 3072)
    # portrait image: the long side counts
    assert focal_length_px_from_exif(exif, 2048, 3072, equivalent_35mm="width") == pytest.approx(w)
    # 4. then the table (the Strecha camera: 22.7 mm, the GT focal 2759.5 px means a 20.4 mm lens)
    no35 = replace(exif, focal_length_35mm=None)
    assert focal_length_px_from_exif(no35, 3072, 2048) == pytest.approx(20.4 / 22.7 * 3072)
    assert abs(focal_length_px_from_exif(no35, 3072, 2048) / 2759.48 - 1) < 0.001
    # nothing known
    assert focal_length_px_from_exif(replace(no35, model="Mystery 3000"), 3072, 2048) is None
    assert focal_length_px_from_exif(ExifInfo(), 100, 50) is None
    assert focal_length_px_from_exif(ExifInfo(focal_length_mm=5.0), 100, 50, sensor_width_mm=None) is None
    with pytest.raises(ValueError, match="equivalent_35mm"):
        focal_length_px_from_exif(exif, 10, 10, equivalent_35mm="height")
    with pytest.raises(ValueError, match="sensor_width_mm"):
        focal_length_px_from_exif(exif, 10, 10, sensor_width_mm=0.0)


def test_focal_plane_resolution_scales_with_a_resized_image():
    exif = ExifInfo(focal_length_mm=13.0, focal_plane_x_res=1 / 0.017, width=640, height=512)
    full = focal_length_px_from_exif(exif, 640, 512)
    assert full == pytest.approx(764.70588, rel=1e-6)
    assert focal_length_px_from_exif(exif, 320, 256) == pytest.approx(full / 2)


def test_sensor_table_lookup_normalises_names():
    assert lookup_sensor_width_mm("NIKON CORPORATION", "NIKON D800") == 35.9
    assert lookup_sensor_width_mm("Canon", "Canon EOS D60") == lookup_sensor_width_mm("canon", "EOS-D60") == 22.7
    assert lookup_sensor_width_mm("DJI", "FC6310") == 13.2
    assert lookup_sensor_width_mm("SONY", "ILCE-7RM2") == 35.9
    assert lookup_sensor_width_mm(None, "D800") is None
    assert lookup_sensor_width_mm("Canon", "EOS 1") is None
    assert all(w > 0 for w in SENSOR_WIDTHS_MM.values())


def test_default_focal():
    assert default_focal_px(640, 480) == pytest.approx(768.0)
    assert default_focal_px(480, 640) == pytest.approx(768.0)


# ---------------------------------------------------------------------------------- downscaling


def test_downscale_exact_scale_matches_camera_rescaled():
    image = np.zeros((2048, 3072, 3), np.uint8)
    small, scale_xy = downscale_for_features(image, 1000)
    assert small.shape == (667, 1000, 3)
    np.testing.assert_allclose(scale_xy, [1000 / 3072, 667 / 2048])
    camera = Camera.from_calibration_matrix(np.array([[2759.48, 0, 1520.69], [0, 2764.16, 1006.81], [0, 0, 1]]),
                                            3072, 2048)
    rescaled = camera.rescaled(1000 / 3072)
    assert (rescaled.width, rescaled.height) == (small.shape[1], small.shape[0])
    np.testing.assert_allclose(rescaled.principal_point, camera.principal_point * scale_xy)
    # a 3D point projects to the scaled pixel exactly (COLMAP convention: no ±0.5 terms)
    X = np.array([[0.3, -0.2, 4.0]])
    np.testing.assert_allclose(rescaled.project(X), camera.project(X) * scale_xy, rtol=1e-12)


def test_downscale_maps_image_content_by_the_scale():
    """A bright square centred at a COLMAP coordinate lands at that coordinate times scale_xy."""
    image = np.zeros((300, 400), np.float32)
    image[100:140, 200:240] = 1.0  # centre (220, 120) in COLMAP pixels (edges at integer coordinates)
    small, scale_xy = downscale_for_features(image, 100)
    ys, xs = np.nonzero(small > 0)
    weights = small[ys, xs]
    centre = np.array([np.sum((xs + 0.5) * weights), np.sum((ys + 0.5) * weights)]) / weights.sum()
    np.testing.assert_allclose(centre, np.array([220.0, 120.0]) * scale_xy, atol=1e-6)


def test_downscale_small_image_is_returned_as_is_and_dtype_kept():
    image = np.ones((30, 40), np.uint16)
    small, scale_xy = downscale_for_features(image, 40)
    assert small is image and np.array_equal(scale_xy, [1.0, 1.0])
    small16, _ = downscale_for_features(np.ones((300, 400), np.uint16) * 1000, 100)
    assert small16.dtype == np.uint16 and small16.shape == (75, 100)
    with pytest.raises(ValueError, match="max_size"):
        downscale_for_features(image, 0)
    with pytest.raises(ValueError, match="shape"):
        downscale_for_features(np.zeros(5), 10)


# ---------------------------------------------------------------------------------------- video

FPS = 10.0
N_FRAMES = 40
STEP_PX = 2  # frames 0..19 move 2 px each, frames 19..39 are still


@pytest.fixture(scope="module")
def video(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("video") / "pan.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), FPS, (160, 120))
    if not writer.isOpened():
        pytest.skip("this OpenCV build cannot write MJPG AVI files")
    texture = cv2.GaussianBlur(np.random.default_rng(0).integers(0, 256, (200, 400, 3), dtype=np.uint8), (5, 5), 1.5)
    for i in range(N_FRAMES):
        x = STEP_PX * min(i, 19)
        writer.write(np.ascontiguousarray(texture[40:160, x : x + 160]))
    writer.release()
    return path


def test_video_all_frames(video):
    frames = list(VideoFrames(video))
    assert [i for i, _, _ in frames] == list(range(N_FRAMES))
    np.testing.assert_allclose([t for _, t, _ in frames], np.arange(N_FRAMES) / FPS, atol=1e-6)
    assert frames[0][2].shape == (120, 160, 3) and frames[0][2].dtype == np.uint8
    vf = VideoFrames(video)
    assert (vf.fps, vf.frame_count, vf.width, vf.height) == (FPS, N_FRAMES, 160, 120)


def test_video_every_n(video):
    assert [i for i, _, _ in VideoFrames(video, every_n=5)] == list(range(0, N_FRAMES, 5))
    assert [i for i, _, _ in VideoFrames(video, every_n=1)] == list(range(N_FRAMES))


def test_video_every_seconds(video):
    assert [i for i, _, _ in VideoFrames(video, every_seconds=0.5)] == list(range(0, N_FRAMES, 5))
    kept = list(VideoFrames(video, every_seconds=1.0))
    assert [i for i, _, _ in kept] == [0, 10, 20, 30]
    np.testing.assert_allclose([t for _, t, _ in kept], [0.0, 1.0, 2.0, 3.0], atol=1e-6)
    # a period that is not a multiple of the frame interval: first frame at or after 0, .25, .5, ...
    assert [i for i, _, _ in VideoFrames(video, every_seconds=0.25)][:5] == [0, 3, 5, 8, 10]


def test_video_min_motion(video):
    # 2 px per frame: 6 px since the last kept frame first exceeds 5 px; no motion after frame 19
    kept = [i for i, _, _ in VideoFrames(video, min_motion_px=5.0)]
    assert kept == [0, 3, 6, 9, 12, 15, 18]
    assert [i for i, _, _ in VideoFrames(video, min_motion_px=100.0)] == [0]
    # the motion is measured in full-resolution pixels even when the flow runs on a smaller copy
    assert [i for i, _, _ in VideoFrames(video, min_motion_px=5.0, motion_max_size=80)] == kept


def test_video_errors(tmp_path, video):
    with pytest.raises(FileNotFoundError):
        VideoFrames(tmp_path / "missing.avi")
    fake = tmp_path / "fake.avi"
    fake.write_text("not a video at all")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="cannot open") as info:
            VideoFrames(fake)
    assert str(fake) in str(info.value)
    empty = tmp_path / "empty.avi"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty file"):
        VideoFrames(empty)
    with pytest.raises(ValueError, match="at most one"):
        VideoFrames(video, every_n=2, every_seconds=1.0)
    with pytest.raises(ValueError, match="positive"):
        VideoFrames(video, every_n=0)
    with pytest.raises(ValueError, match="positive"):
        VideoFrames(video, min_motion_px=-1.0)
    with pytest.raises(ValueError, match="integer"):
        VideoFrames(video, every_n=2.5)


# ------------------------------------------------------------------------------------------ writing


@pytest.mark.parametrize("image", [np.arange(12 * 9, dtype=np.uint8).reshape(9, 12),
                                   np.random.default_rng(0).integers(0, 255, (9, 12, 3), dtype=np.uint8),
                                   np.random.default_rng(1).integers(0, 65535, (9, 12), dtype=np.uint16)])
def test_write_png_round_trip_is_lossless_and_atomic(tmp_path, image):
    path = tmp_path / "picture.png"
    assert write_png(path, image) == path
    back = read_image(path)
    assert back.dtype == image.dtype and np.array_equal(back, image)
    assert path.read_bytes() == cv2.imencode(".png", image)[1].tobytes()  # the bytes cv2.imwrite writes
    assert [p.name for p in tmp_path.iterdir()] == ["picture.png"]  # no temporary file left


def test_write_png_encodes_png_whatever_the_name(tmp_path):
    image = np.full((4, 5), 7, dtype=np.uint8)
    write_png(tmp_path / "frame", image, fsync=False)
    assert (tmp_path / "frame").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_write_image_picks_the_format_by_extension(tmp_path):
    image = np.random.default_rng(2).integers(0, 255, (16, 16, 3), dtype=np.uint8)
    write_image(tmp_path / "a.JPG", image, [cv2.IMWRITE_JPEG_QUALITY, 95])
    assert (tmp_path / "a.JPG").read_bytes()[:2] == b"\xff\xd8"
    write_image(tmp_path / "b.tif", image)
    assert np.array_equal(read_image(tmp_path / "b.tif"), image)
    write_image(tmp_path / "c", image)  # no extension: PNG
    assert np.array_equal(read_image(tmp_path / "c"), image)


def test_write_image_errors_name_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"x\.jpg: OpenCV cannot encode this float64 image"):
        write_image(tmp_path / "x.jpg", np.zeros((4, 4, 7)))
    with pytest.raises(ValueError, match=r"y\.nosuchformat: OpenCV cannot encode"):
        write_image(tmp_path / "y.nosuchformat", np.zeros((4, 4), dtype=np.uint8))
    with pytest.raises(FileNotFoundError, match="missing"):
        write_png(tmp_path / "missing" / "z.png", np.zeros((4, 4), dtype=np.uint8))
    assert sorted(p.name for p in tmp_path.iterdir()) == []
