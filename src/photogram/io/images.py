"""Reading images, their size and EXIF metadata, listing image folders, sampling video frames, and
writing images.

Everything here is I/O at the edge of the pipeline:

- :func:`read_image` decodes JPEG / PNG / TIFF / PPM / PGM / BMP / WebP files with OpenCV, 8 or 16 bit
  or float, exactly as stored (no colour conversion, no EXIF rotation), and turns every failure into
  an :class:`ImageReadError` that names the file and says what is wrong with it.
- :func:`image_size` reads only the header where it can (Pillow), :func:`list_images` lists a folder.
- :func:`read_exif` and :func:`focal_length_px_from_exif` give the focal-length prior COLMAP derives
  from EXIF (:func:`default_focal_px` when there is none), and the GPS position for aerial work.
- :func:`downscale_for_features` shrinks an image for detection with the exact per-axis scale.
- :class:`VideoFrames` samples frames of a video by time, by count or by image motion.
- :func:`write_image` (and :func:`write_png`) is the one image writer: OpenCV encoding, atomic write, an
  error naming the file.

Pixel coordinates follow COLMAP (centre of the top-left pixel at (0.5, 0.5)); with that convention a
resize maps every coordinate by a plain per-axis multiplication (see :func:`downscale_for_features`).
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import re
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.io.atomic import atomic_write_bytes

__all__ = [
    "IMAGE_EXTENSIONS",
    "SENSOR_WIDTHS_MM",
    "ExifInfo",
    "ImageReadError",
    "VideoFrames",
    "default_focal_px",
    "downscale_for_features",
    "focal_length_px_from_exif",
    "image_size",
    "list_images",
    "lookup_sensor_width_mm",
    "read_exif",
    "read_image",
    "to_gray_u8",
    "write_image",
    "write_png",
]

logger = logging.getLogger(__name__)

#: File name extensions (lower case) that :func:`list_images` treats as images; all are decoded by
#: OpenCV's bundled codecs.
IMAGE_EXTENSIONS = frozenset(
    {".jpg", ".jpeg", ".jpe", ".png", ".tif", ".tiff", ".ppm", ".pgm", ".pbm", ".pnm", ".bmp", ".dib",
     ".webp", ".jp2", ".pfm"}
)

PathLike = str | os.PathLike


class ImageReadError(ValueError):
    """An image file could not be read. ``str(err)`` is ``"<path>: <problem>"``.

    Attributes:
        path: the file.
        problem: what is wrong with it, e.g. ``"empty file (0 bytes)"``.
    """

    def __init__(self, path: PathLike, problem: str) -> None:
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


# ----------------------------------------------------------------------------------------- decoding


def _sniff_format(data: bytes) -> str | None:
    """Name of the image format of ``data`` from its magic bytes, or None if not recognised."""
    if data[:3] == b"\xff\xd8\xff":
        return "JPEG"
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return "PNG"
    if data[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"):
        return "TIFF"
    if data[:2] == b"BM":
        return "BMP"
    if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        return "WebP"
    if data[:12] == b"\x00\x00\x00\x0cjP  \r\n\x87\n" or data[:4] == b"\xff\x4f\xff\x51":
        return "JPEG 2000"
    if len(data) > 2 and data[:1] == b"P" and data[2:3] in (b" ", b"\t", b"\n", b"\r"):
        if data[1:2] in b"123456":
            return "PNM"
        if data[1:2] in (b"F", b"f"):
            return "PFM"
    return None


def _jpeg_is_truncated(data: bytes) -> bool:
    """True when the JPEG stream ends before its end-of-image marker.

    Walks the marker segments (skipping APPn blocks, which may hold a thumbnail with its own markers)
    to the first start-of-scan, then looks for the end-of-image marker FF D9 after it: entropy-coded
    data never contains FF D9 (0xFF bytes there are stuffed as FF 00), so its absence means the scan
    data was cut. Some OpenCV builds decode such files silently with grey rows at the bottom.
    """
    i, n = 2, len(data)
    while i + 4 <= n:
        if data[i] != 0xFF:
            return False  # not a marker where one should be: let the decoder judge
        marker = data[i + 1]
        if marker == 0xFF:  # fill byte
            i += 1
            continue
        if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:  # markers without a length
            i += 2
            continue
        if marker == 0xD9:
            return False
        length = int.from_bytes(data[i + 2 : i + 4], "big")
        if marker == 0xDA:  # start of scan
            return data.find(b"\xff\xd9", i + 2 + length) < 0
        i += 2 + length
    return True  # the headers themselves are cut


def _describe_unknown(data: bytes) -> str:
    head = data[:16]
    text = None
    for cut in range(4):  # the 512-byte window may end inside a multi-byte character
        try:
            text = data[: 512 - cut].decode("utf-8")
            break
        except UnicodeDecodeError:
            continue
    if text is not None and all(c.isprintable() or c in "\r\n\t" for c in text):
        return f"not an image: the file holds text (starts with {head!r})"
    return f"not an image or an unsupported format (first bytes {head!r})"


@contextlib.contextmanager
def _quiet_opencv() -> Iterator[None]:
    """Silence OpenCV's own log while decoding (its messages name no file; ours do)."""
    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is None:  # pragma: no cover - old builds
        yield
        return
    previous = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    try:
        yield
    finally:
        logging.setLogLevel(previous)


def _decode(data: bytes, path: Path) -> np.ndarray:
    if len(data) == 0:
        raise ImageReadError(path, "empty file (0 bytes)")
    fmt = _sniff_format(data)
    if fmt is None:
        raise ImageReadError(path, _describe_unknown(data))
    if fmt == "JPEG" and _jpeg_is_truncated(data):
        raise ImageReadError(path, f"truncated JPEG: the end-of-image marker is missing ({len(data)} bytes)")
    if fmt == "PNG" and data.rfind(b"IEND") < 0:
        raise ImageReadError(path, f"truncated PNG: the IEND chunk is missing ({len(data)} bytes)")
    image = None
    with _quiet_opencv():  # a failure is reported below, naming the file
        try:
            image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
        except cv2.error:
            image = None
    if image is None or image.size == 0:
        # OpenCV rejects some valid files that Pillow reads, e.g. the Thermitage 16-bit radiometric
        # TIFFs, which lack the (required) PhotometricInterpretation tag.
        image = _decode_with_pillow(data)
    if image is None or image.size == 0:
        raise ImageReadError(path, f"truncated or corrupt {fmt} data: neither OpenCV nor Pillow could decode it "
                                   f"({len(data)} bytes)")
    return image


def _decode_with_pillow(data: bytes) -> np.ndarray | None:
    """Decode with Pillow into OpenCV's layout (BGR / BGRA, uint8 / uint16 / float32); None on failure."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a failure returns None and is reported, naming the file
            with Image.open(io.BytesIO(data)) as im:
                im.load()
                mode = im.mode
                if mode in ("1", "LA", "PA") or mode.startswith("P") or mode in ("CMYK", "YCbCr", "LAB", "HSV"):
                    im = im.convert("RGBA" if mode in ("LA", "PA") or "transparency" in im.info else
                                    ("L" if mode == "1" else "RGB"))
                    mode = im.mode
                arr = np.asarray(im)
    except Exception:  # any failure means "cannot decode"
        return None
    if mode.startswith("I;16"):
        arr = arr.astype(np.uint16)
    elif mode == "I":
        arr = arr.astype(np.uint16) if arr.size and arr.min() >= 0 and arr.max() <= 0xFFFF else arr.astype(np.float32)
    elif mode == "F":
        arr = arr.astype(np.float32)
    elif mode == "RGB":
        arr = np.ascontiguousarray(arr[..., ::-1])
    elif mode == "RGBA":
        arr = np.ascontiguousarray(arr[..., [2, 1, 0, 3]])
    elif mode != "L":
        return None
    return np.array(arr)  # writable, native byte order


def read_image(path: PathLike) -> np.ndarray:
    """Read an image file exactly as stored.

    The bytes are read in Python and decoded with ``cv2.imdecode(..., cv2.IMREAD_UNCHANGED)``, so
    paths with non-ASCII characters work on every platform.

    Args:
        path: a JPEG, PNG, TIFF, PPM/PGM/PBM, PFM, BMP, WebP or JPEG 2000 file.
    Returns:
        (H, W) for grayscale, (H, W, 3) BGR or (H, W, 4) BGRA for colour (OpenCV channel order);
        dtype uint8, uint16 (16-bit PNG/TIFF/PGM) or float32 (float TIFF, PFM). The EXIF orientation
        is NOT applied (as COLMAP: pixels are used as stored; see :attr:`ExifInfo.orientation`).
    Raises:
        FileNotFoundError / IsADirectoryError / PermissionError: the file cannot be opened.
        ImageReadError (a ValueError), naming the file and the problem: empty file; not an image
            (text, or an unknown format); truncated (JPEG without end-of-image marker, PNG without
            IEND); corrupt data the decoder rejects.
    """
    path = Path(path)
    return _decode(path.read_bytes(), path)


def image_size(path: PathLike) -> tuple[int, int]:
    """(width, height) of an image as stored, reading only its header where possible.

    Uses Pillow's lazy ``Image.open`` (header only) when Pillow is installed and knows the format,
    otherwise decodes the whole image with :func:`read_image`. The header path does not validate the
    pixel data: a truncated file may still report its size here and fail in :func:`read_image`.

    Raises:
        FileNotFoundError: no such file.
        ImageReadError: empty file, or not a readable image.
    """
    path = Path(path)
    if path.stat().st_size == 0:
        raise ImageReadError(path, "empty file (0 bytes)")
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow is a dependency, but stay usable without it
        Image = None
    if Image is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # header only; read_image reports real problems
                with Image.open(path) as im:
                    width, height = im.size
            if width > 0 and height > 0:
                return int(width), int(height)
        except Exception:  # any Pillow failure: let the full decoder decide
            pass
    image = read_image(path)
    return int(image.shape[1]), int(image.shape[0])


def list_images(folder: PathLike, recursive: bool = False, validate: bool = False) -> list[Path]:
    """The image files of a folder, sorted by name.

    A file is an image when its extension (case-insensitive) is in :data:`IMAGE_EXTENSIONS`. Hidden
    files and folders (name starting with ".", e.g. macOS "._IMG_1.JPG" resource forks) are ignored.

    Args:
        folder: the folder.
        recursive: also list sub-folders; the result is then sorted by the path relative to
            ``folder`` (POSIX form), so "a/2.jpg" comes before "b/1.jpg".
        validate: read each file's header (:func:`image_size`) and skip unreadable files with a
            ``UserWarning`` naming the file and the problem.
    Returns:
        Paths ``folder / relative_path`` in sorted order.
    Raises:
        FileNotFoundError: ``folder`` does not exist. NotADirectoryError: it is a file.
        ValueError: naming the folder, when it holds no (readable) image.
    """
    folder = Path(folder)
    if not folder.exists():
        raise FileNotFoundError(f"{folder}: image folder does not exist")
    if not folder.is_dir():
        raise NotADirectoryError(f"{folder}: not a folder")
    candidates = folder.rglob("*") if recursive else folder.iterdir()
    found = []
    for path in candidates:
        rel = path.relative_to(folder)
        if any(part.startswith(".") for part in rel.parts):
            continue
        if path.suffix.lower() in IMAGE_EXTENSIONS and path.is_file():
            found.append(path)
    found.sort(key=lambda p: p.relative_to(folder).as_posix())
    if validate:
        kept = []
        for path in found:
            try:
                image_size(path)
            except (ImageReadError, OSError) as err:
                logger.warning(f"skipping {path}: {getattr(err, 'problem', err)}")
                continue
            kept.append(path)
        found = kept
    if not found:
        what = "readable image" if validate else "image"
        exts = ", ".join(sorted(IMAGE_EXTENSIONS))
        raise ValueError(f"{folder}: no {what} files{' (searched recursively)' if recursive else ''}; "
                         f"looked for extensions {exts}")
    return found


# ------------------------------------------------------------------------------------------ writing


def write_image(path: PathLike, image: np.ndarray, params: Sequence[int] = (), *, suffix: str | None = None,
                fsync: bool = True) -> Path:
    """Encode an image with OpenCV and write it atomically (a temporary file renamed over ``path``).

    The one image writer of photogram (:func:`write_png` is this with ``suffix=".png"``).

    Args:
        path: the file to write; its folder must exist.
        image: (H, W), (H, W, 3) BGR or (H, W, 4) BGRA array in OpenCV channel order, of a depth the
            format takes (uint8 everywhere; uint16 for PNG and TIFF; float32 for TIFF, ...).
        params: ``cv2.imencode`` parameters, e.g. ``[cv2.IMWRITE_JPEG_QUALITY, 95]``.
        suffix: the format, e.g. ``".png"``; by default the extension of ``path`` (PNG when it has none).
        fsync: make the file durable before returning (False for many files made durable otherwise).
    Returns:
        ``path`` as a :class:`~pathlib.Path`.
    Raises:
        ValueError, naming the file: OpenCV cannot encode this image in this format.
        FileNotFoundError / PermissionError: the folder does not exist or is not writable.
    """
    path = Path(path)
    image = np.asarray(image)
    suffix = (suffix or path.suffix or ".png").lower()
    try:
        ok, data = cv2.imencode(suffix, image, list(params))
    except cv2.error as err:
        raise ValueError(f"{path}: OpenCV cannot encode this {image.dtype} image with {image.ndim} dimension(s) "
                         f"as {suffix}: {' '.join(str(err).split())}") from None
    if not ok:
        raise ValueError(f"{path}: OpenCV cannot encode a {suffix} image")
    atomic_write_bytes(path, data.tobytes(), fsync=fsync)
    return path


def write_png(path: PathLike, image: np.ndarray, *, fsync: bool = True) -> Path:
    """Write ``image`` as a PNG file atomically (:func:`write_image` with ``suffix=".png"``; lossless,
    uint8 or uint16, 1, 3 (BGR) or 4 (BGRA) channels)."""
    return write_image(path, image, suffix=".png", fsync=fsync)


# --------------------------------------------------------------------------------------------- EXIF


@dataclass(frozen=True)
class ExifInfo:
    """The EXIF fields photogram uses. Every field is None when the file does not have it.

    Attributes:
        make, model: camera maker and model, stripped (e.g. "Apple", "iPhone 6").
        lens_model: lens description, if any.
        focal_length_mm: EXIF FocalLength (mm, the real focal length of the lens).
        focal_length_35mm: EXIF FocalLengthIn35mmFilm (mm, the 35 mm-film equivalent).
        width, height: image size the EXIF block describes (PixelX/YDimension, or the TIFF
            ImageWidth/ImageLength); may differ from the stored image when it was resized later.
        focal_plane_x_res, focal_plane_y_res: sensor pixels per millimetre at ``width`` x ``height``
            (EXIF FocalPlaneX/YResolution converted with FocalPlaneResolutionUnit).
        orientation: EXIF Orientation 1..8 (1 = as stored; photogram never rotates the pixels).
        gps_latitude, gps_longitude: WGS84 degrees, positive north / east.
        gps_altitude: metres above sea level (negative below, from GPSAltitudeRef).
        datetime_original: DateTimeOriginal as written ("YYYY:MM:DD HH:MM:SS"), with the sub-second
            field appended after a "." when present.
        gimbal_yaw_deg, gimbal_pitch_deg, gimbal_roll_deg: camera gimbal angles in degrees from the
            XMP packet drones write (DJI ``drone-dji:GimbalYawDegree`` etc.: yaw clockwise from north,
            pitch −90 looking straight down), when present.
        airframe_yaw_deg, airframe_pitch_deg, airframe_roll_deg: the aircraft's attitude in degrees
            from the autopilot's XMP (senseFly ``sensefly:Heading``/``PitchAngle``/``RollAngle``, DJI
            ``drone-dji:FlightYawDegree`` etc.): heading clockwise from north, pitch nose up, roll
            right wing down. A camera fixed to the airframe (no gimbal) looks along it up to an unknown
            mounting rotation (:mod:`photogram.attitude` estimates it).
        height_above_ground_m: the aircraft's height above the ground or the take-off point in metres
            from the autopilot's XMP (senseFly ``sensefly:Height``, DJI ``drone-dji:RelativeAltitude``);
            with the attitude it places the image's footprint on the ground (pair selection).
    """

    make: str | None = None
    model: str | None = None
    lens_model: str | None = None
    focal_length_mm: float | None = None
    focal_length_35mm: float | None = None
    width: int | None = None
    height: int | None = None
    focal_plane_x_res: float | None = None
    focal_plane_y_res: float | None = None
    orientation: int | None = None
    gps_latitude: float | None = None
    gps_longitude: float | None = None
    gps_altitude: float | None = None
    datetime_original: str | None = None
    gimbal_yaw_deg: float | None = None
    gimbal_pitch_deg: float | None = None
    gimbal_roll_deg: float | None = None
    airframe_yaw_deg: float | None = None
    airframe_pitch_deg: float | None = None
    airframe_roll_deg: float | None = None
    height_above_ground_m: float | None = None

    @property
    def has_gps(self) -> bool:
        """True when latitude and longitude are both present."""
        return self.gps_latitude is not None and self.gps_longitude is not None


# EXIF tag numbers (CIPA DC-008); Pillow's names for them differ between versions, numbers do not.
_TAG_IMAGE_WIDTH, _TAG_IMAGE_LENGTH = 0x0100, 0x0101
_TAG_MAKE, _TAG_MODEL, _TAG_ORIENTATION = 0x010F, 0x0110, 0x0112
_TAG_EXIF_IFD, _TAG_GPS_IFD = 0x8769, 0x8825
_TAG_DATETIME_ORIGINAL, _TAG_SUBSEC_ORIGINAL = 0x9003, 0x9291
_TAG_FOCAL_LENGTH, _TAG_FOCAL_35MM = 0x920A, 0xA405
_TAG_PIXEL_X, _TAG_PIXEL_Y = 0xA002, 0xA003
_TAG_FP_XRES, _TAG_FP_YRES, _TAG_FP_UNIT = 0xA20E, 0xA20F, 0xA210
_TAG_LENS_MODEL = 0xA434
_GPS_LAT_REF, _GPS_LAT, _GPS_LON_REF, _GPS_LON, _GPS_ALT_REF, _GPS_ALT = 1, 2, 3, 4, 5, 6
#: FocalPlaneResolutionUnit -> millimetres per unit (2 inch, 3 cm, 4 mm, 5 µm).
_MM_PER_UNIT = {2: 25.4, 3: 10.0, 4: 1.0, 5: 1e-3}


def _as_str(value: object) -> str | None:
    if isinstance(value, bytes):
        value = value.decode("latin-1")
    if not isinstance(value, str):
        return None
    value = value.replace("\x00", "").strip()
    return value or None


def _as_float(value: object) -> float | None:
    if isinstance(value, (tuple, list)):
        if len(value) == 2 and all(isinstance(v, int) for v in value):  # raw (numerator, denominator)
            return value[0] / value[1] if value[1] else None
        value = value[0] if len(value) == 1 else None
    try:
        out = float(value)  # ints, floats, Pillow's IFDRational
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    return out if math.isfinite(out) else None


def _as_int(value: object) -> int | None:
    if isinstance(value, bytes) and len(value) == 1:
        return value[0]
    out = _as_float(value)
    return int(out) if out is not None and out.is_integer() else None


def _dms_to_degrees(value: object, ref: object) -> float | None:
    if isinstance(value, (tuple, list)) and len(value) == 3:
        parts = [_as_float(v) for v in value]
        if any(p is None for p in parts):
            return None
        degrees = parts[0] + parts[1] / 60.0 + parts[2] / 3600.0
    else:
        degrees = _as_float(value)
        if degrees is None:
            return None
    ref_str = (_as_str(ref) or "").upper()
    return -abs(degrees) if ref_str in ("S", "W") else degrees


#: Version of what :func:`read_exif` extracts; a workspace's EXIF records of another version are read
#: again (a record made before the XMP attitude was read lacks it).
EXIF_READER_VERSION = 3

#: XMP tags -> ExifInfo field: DJI gimbal and flight angles, senseFly autopilot angles, height above ground.
_XMP_FIELD_TAGS = {
    b"drone-dji:GimbalYawDegree": "gimbal_yaw_deg", b"drone-dji:GimbalPitchDegree": "gimbal_pitch_deg",
    b"drone-dji:GimbalRollDegree": "gimbal_roll_deg", b"drone-dji:FlightYawDegree": "airframe_yaw_deg",
    b"drone-dji:FlightPitchDegree": "airframe_pitch_deg", b"drone-dji:FlightRollDegree": "airframe_roll_deg",
    b"sensefly:Heading": "airframe_yaw_deg", b"sensefly:PitchAngle": "airframe_pitch_deg",
    b"sensefly:RollAngle": "airframe_roll_deg", b"sensefly:Height": "height_above_ground_m",
    b"drone-dji:RelativeAltitude": "height_above_ground_m",
}
_XMP_FIELDS = re.compile(rb"(" + b"|".join(re.escape(t) for t in _XMP_FIELD_TAGS) +
                           rb")\s*(?:=\s*[\"']|>)\s*([-+0-9.eE]+)")


def _xmp_fields(xmp: object) -> dict[str, float]:
    """Attitude angles (degrees) and height above ground (m) of a drone's XMP packet, attribute
    (``tag="1.5"``) or element (``<tag>1.5</tag>``) form: the :data:`_XMP_FIELD_TAGS` fields found."""
    if isinstance(xmp, str):
        xmp = xmp.encode("utf-8", "replace")
    if not isinstance(xmp, bytes):
        return {}
    out = {}
    for tag, value in _XMP_FIELDS.findall(xmp):
        number = _as_float(value.decode("ascii", "replace"))
        if number is not None:
            out.setdefault(_XMP_FIELD_TAGS[tag], number)
    return out


def _positive(value: float | None) -> float | None:
    return value if value is not None and value > 0 else None


def read_exif(path: PathLike) -> ExifInfo:
    """Read the EXIF fields of :class:`ExifInfo` from an image file (JPEG, TIFF, PNG eXIf, WebP).

    Uses Pillow (``Image.getexif()`` and its Exif / GPS sub-IFDs). A file without EXIF gives an
    all-None :class:`ExifInfo`. An EXIF block Pillow cannot parse is ignored with a ``UserWarning``
    naming the file (the pixels may still be fine).

    Raises:
        FileNotFoundError: no such file.
        ImageReadError: empty file or not an image Pillow can open.
        ImportError: Pillow is not installed.
    """
    path = Path(path)
    try:
        from PIL import Image, UnidentifiedImageError
    except ImportError as err:  # pragma: no cover
        raise ImportError("photogram.io.images.read_exif needs Pillow (pip install pillow)") from err
    if path.stat().st_size == 0:
        raise ImageReadError(path, "empty file (0 bytes)")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with Image.open(path) as im:
                broken = None
                try:
                    exif = im.getexif()
                    ifd0 = dict(exif)
                    exif_ifd = dict(exif.get_ifd(_TAG_EXIF_IFD))
                    gps_ifd = dict(exif.get_ifd(_TAG_GPS_IFD))
                    xmp_fields = _xmp_fields(im.info.get("xmp") or im.info.get("XML:com.adobe.xmp"))
                except Exception as err:  # a broken EXIF block must not lose the image
                    broken = err
    except UnidentifiedImageError as err:
        with open(path, "rb") as f:
            head = f.read(512)
        raise ImageReadError(path, _describe_unknown(head)) from err
    for w in caught:  # Pillow's warnings do not name the file
        if not issubclass(w.category, Image.DecompressionBombWarning):
            warnings.warn(f"{path}: {w.message}", UserWarning, stacklevel=2)
    if broken is not None:
        warnings.warn(f"{path}: unreadable EXIF block ignored ({broken})", UserWarning, stacklevel=2)
        return ExifInfo()

    def get(key: int) -> object:
        return exif_ifd.get(key, ifd0.get(key))

    width = _as_int(exif_ifd.get(_TAG_PIXEL_X)) or _as_int(ifd0.get(_TAG_IMAGE_WIDTH))
    height = _as_int(exif_ifd.get(_TAG_PIXEL_Y)) or _as_int(ifd0.get(_TAG_IMAGE_LENGTH))
    mm_per_unit = _MM_PER_UNIT.get(_as_int(get(_TAG_FP_UNIT)) or 2)  # EXIF default unit: inch
    fp_x = _positive(_as_float(get(_TAG_FP_XRES)))
    fp_y = _positive(_as_float(get(_TAG_FP_YRES)))
    dt = _as_str(get(_TAG_DATETIME_ORIGINAL))
    subsec = _as_str(get(_TAG_SUBSEC_ORIGINAL))
    if dt and subsec:
        dt = f"{dt}.{subsec}"
    altitude = _as_float(gps_ifd.get(_GPS_ALT))
    if altitude is not None and _as_int(gps_ifd.get(_GPS_ALT_REF)) == 1:
        altitude = -abs(altitude)
    return ExifInfo(
        make=_as_str(ifd0.get(_TAG_MAKE)),
        model=_as_str(ifd0.get(_TAG_MODEL)),
        lens_model=_as_str(get(_TAG_LENS_MODEL)),
        focal_length_mm=_positive(_as_float(get(_TAG_FOCAL_LENGTH))),
        focal_length_35mm=_positive(_as_float(get(_TAG_FOCAL_35MM))),
        width=width if width and width > 0 else None,
        height=height if height and height > 0 else None,
        focal_plane_x_res=fp_x / mm_per_unit if fp_x and mm_per_unit else None,
        focal_plane_y_res=fp_y / mm_per_unit if fp_y and mm_per_unit else None,
        orientation=_as_int(ifd0.get(_TAG_ORIENTATION)),
        gps_latitude=_dms_to_degrees(gps_ifd.get(_GPS_LAT), gps_ifd.get(_GPS_LAT_REF)),
        gps_longitude=_dms_to_degrees(gps_ifd.get(_GPS_LON), gps_ifd.get(_GPS_LON_REF)),
        gps_altitude=altitude,
        datetime_original=dt,
        **xmp_fields,
    )


# ------------------------------------------------------------------------------- focal-length prior


def _normalise_name(text: str) -> str:
    return re.sub(r"[^0-9a-z]", "", text.lower())


def _camera_key(make: str, model: str) -> tuple[str, str]:
    """("canon", "eosd60") from ("Canon", "Canon EOS D60"): lower case, alphanumerics only, the make
    reduced to its first word ("NIKON CORPORATION" -> "nikon") and removed from the front of the model."""
    words = make.split()
    make_key = _normalise_name(words[0]) if words else ""
    model_key = _normalise_name(model)
    if make_key and model_key.startswith(make_key) and len(model_key) > len(make_key):
        model_key = model_key[len(make_key) :]
    return make_key, model_key


_SENSOR_WIDTHS = [
    # (make, model, sensor width in mm along the long image side)
    ("Canon", "EOS D60", 22.7),  # the camera of the Strecha benchmark (CVPR 2008); its JPEGs carry no EXIF
    ("Canon", "EOS 5D", 35.8),
    ("Canon", "EOS 5D Mark II", 36.0),
    ("Canon", "EOS 5D Mark III", 36.0),
    ("Canon", "EOS 5D Mark IV", 36.0),
    ("Canon", "EOS 6D", 35.8),
    ("Canon", "EOS 7D", 22.3),
    ("Canon", "EOS 60D", 22.3),
    ("Canon", "EOS 550D", 22.3),
    ("Canon", "EOS 600D", 22.3),
    ("NIKON", "D700", 36.0),
    ("NIKON", "D800", 35.9),
    ("NIKON", "D800E", 35.9),
    ("NIKON", "D810", 35.9),
    ("NIKON", "D850", 35.9),
    ("NIKON", "D90", 23.6),
    ("NIKON", "D7000", 23.6),
    ("SONY", "ILCE-7RM2", 35.9),  # Sony α7R II (the Thermitage RGB camera)
    ("SONY", "ILCE-7RM3", 35.9),
    ("SONY", "ILCE-7M3", 35.6),
    ("SONY", "ILCE-6000", 23.5),
    ("SONY", "DSC-RX100", 13.2),
    ("Apple", "iPhone 6", 4.8),  # 1/3" sensor; agrees with the Leuven calibration to 0.3 %
    ("DJI", "FC6310", 13.2),  # Phantom 4 Pro, 1"
    ("DJI", "FC6310S", 13.2),
    ("DJI", "L1D-20c", 13.2),  # Mavic 2 Pro, 1"
    ("DJI", "FC330", 6.17),  # Phantom 4, 1/2.3"
    ("DJI", "FC300X", 6.17),  # Phantom 3 Professional
    ("DJI", "FC220", 6.17),  # Mavic Pro
    ("DJI", "FC6520", 17.3),  # Zenmuse X5S, micro four thirds
    ("DJI", "FC6310R", 13.2),  # Phantom 4 RTK, 1"
    ("DJI", "FC2103", 6.17),  # Mavic Air, 1/2.3"
    ("DJI", "FC7203", 6.17),  # Mavic Mini, 1/2.3"
    ("DJI", "FC3411", 13.2),  # Air 2S, 1"
    ("DJI", "L2D-20c", 17.3),  # Mavic 3 (Hasselblad), four thirds
    ("DJI", "M3E", 17.3),  # Mavic 3 Enterprise, four thirds
    ("DJI", "ZenmuseP1", 35.9),  # full frame survey camera
    ("senseFly", "S.O.D.A.", 13.2),  # eBee survey camera, 1"
    ("Canon", "PowerShot ELPH 300 HS", 6.16),  # = IXUS 220 HS, 1/2.3" (the ODM Seneca survey camera)
    ("Canon", "IXUS 220 HS", 6.16),
    ("GoPro", "HERO4 Black", 6.17),  # 1/2.3"
    ("GoPro", "HERO5 Black", 6.17),
    ("SONY", "DSC-RX1RM2", 35.9),
    ("SONY", "DSC-WX220", 6.17),  # 1/2.3"
    ("Workswell", "WIRIS Pro", 10.88),  # 640 px x 17 µm microbolometer (Thermitage TIR)
]

#: Built-in sensor widths (mm) keyed by the normalised (make, model) of :func:`lookup_sensor_width_mm`.
SENSOR_WIDTHS_MM: dict[tuple[str, str], float] = {_camera_key(mk, md): w for mk, md, w in _SENSOR_WIDTHS}


def lookup_sensor_width_mm(make: str | None, model: str | None) -> float | None:
    """Sensor width (mm) of a camera from the small built-in table, or None if unknown.

    Matching ignores case, spaces and punctuation and a repeated make ("Canon" / "Canon EOS D60"
    matches "canon" / "eos d60"; "NIKON CORPORATION" / "NIKON D800" matches "nikon" / "d800").
    """
    if not make or not model:
        return None
    return SENSOR_WIDTHS_MM.get(_camera_key(make, model))


def default_focal_px(width: int, height: int) -> float:
    """COLMAP's focal-length prior without EXIF: ``1.2 * max(width, height)`` pixels (~45° field of view)."""
    return 1.2 * max(width, height)


@dataclass(frozen=True)
class ExifFocal:
    """A focal length from EXIF and how it was found.

    Attributes:
        focal_px: focal length in pixels of the image as used.
        rule: "sensor-width" (the user's), "35mm-equivalent", "focal-plane" or "sensor-database".
        note: a sentence for the log when the EXIF describes another frame than the file (the
            focal-plane tags of a resized image: scaled), else "".
    """

    focal_px: float
    rule: str
    note: str = ""


def exif_focal(exif: ExifInfo, width: int, height: int, sensor_width_mm: float | None = None,
               equivalent_35mm: str = "diagonal") -> ExifFocal | None:
    """Focal length in pixels of an image from its EXIF, with the rule used; None when EXIF cannot tell.

    The first rule that applies wins (COLMAP ``Bitmap::ExifFocalLength``, with a user sensor width
    put first because it is the most specific information):

    1. ``sensor_width_mm`` given and FocalLength present: ``f_mm / sensor_width_mm * max(width, height)``.
    2. FocalLengthIn35mmFilm present: with ``equivalent_35mm="diagonal"`` (the CIPA DC-004 definition
       and current COLMAP) ``f35 / 43.27 * hypot(width, height)`` (43.27 mm = diagonal of the 36 x 24
       frame); with ``"width"`` (older COLMAP/openMVG) ``f35 / 36 * max(width, height)``. The two agree
       for 3:2 images; for 4:3 phone images the diagonal rule is closer (Leuven, iPhone 6: 629 px
       vs 605 px for a calibrated 651 px). Note f35 is an integer in EXIF, so this rule is ~2 % coarse.
    3. FocalLength and FocalPlaneXResolution present: ``f_mm * px_per_mm``, where the focal-plane
       resolution describes the frame of the EXIF ``width`` x ``height`` (PixelX/YDimension): when the
       file is another size (resized after capture, e.g. 4000x3000 -> 3600x2700 by the geotagging
       software) the result is scaled by ``max(width, height) / max(exif.width, exif.height)``, and
       the note says so (and warns when the aspect ratios differ: a crop, whose focal the scaling
       cannot know). Without the EXIF size the file is taken as the sensor's frame.
    4. FocalLength and the camera in :data:`SENSOR_WIDTHS_MM` (or a user database, see
       :func:`lookup_sensor_width_mm`): ``f_mm / sensor_width * max(width, height)``.

    Args:
        exif: from :func:`read_exif`.
        width, height: the size of the image as it will be used (pixels).
        sensor_width_mm: the sensor width along the long image side, if known.
        equivalent_35mm: "diagonal" or "width", see rule 2.
    """
    if equivalent_35mm not in ("diagonal", "width"):
        raise ValueError(f"equivalent_35mm must be 'diagonal' or 'width', got {equivalent_35mm!r}")
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    max_size = float(max(width, height))
    f_mm = exif.focal_length_mm
    if sensor_width_mm is not None:
        if not sensor_width_mm > 0:
            raise ValueError(f"sensor_width_mm must be positive, got {sensor_width_mm}")
        if f_mm:
            return ExifFocal(f_mm / sensor_width_mm * max_size, "sensor-width")
    if exif.focal_length_35mm:
        if equivalent_35mm == "diagonal":
            return ExifFocal(exif.focal_length_35mm / 43.27 * math.hypot(width, height), "35mm-equivalent")
        return ExifFocal(exif.focal_length_35mm / 36.0 * max_size, "35mm-equivalent")
    if f_mm and exif.focal_plane_x_res:
        scale, note = 1.0, ""
        if exif.width and exif.height and (exif.width, exif.height) != (width, height):
            scale = max_size / max(exif.width, exif.height)
            note = (f"the EXIF focal-plane resolution describes a {exif.width}x{exif.height} frame, not the "
                    f"file's {width}x{height} (resized after capture): focal scaled by {scale:.4g}")
            if abs(exif.width / exif.height - width / height) > 0.01 * (width / height):
                note += (" (the aspect ratios differ: if the file is a crop, not a resize, this focal is wrong;"
                         " give --camera or --sensor-width)")
        return ExifFocal(f_mm * exif.focal_plane_x_res * scale, "focal-plane", note)
    table_width = lookup_sensor_width_mm(exif.make, exif.model)
    if f_mm and table_width:
        return ExifFocal(f_mm / table_width * max_size, "sensor-database")
    return None


def focal_length_px_from_exif(
    exif: ExifInfo,
    width: int,
    height: int,
    sensor_width_mm: float | None = None,
    equivalent_35mm: str = "diagonal",
) -> float | None:
    """Focal length in pixels of an image from its EXIF (:func:`exif_focal`'s rules), or None when EXIF
    cannot tell; use :func:`default_focal_px` then."""
    found = exif_focal(exif, width, height, sensor_width_mm, equivalent_35mm)
    return found.focal_px if found is not None else None


# ---------------------------------------------------------------------------------------- resizing


def downscale_for_features(image: np.ndarray, max_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Shrink an image so that its longest side is at most ``max_size`` pixels (INTER_AREA).

    The new size is ``floor(s * W + 0.5) x floor(s * H + 0.5)`` with ``s = max_size / max(W, H)``,
    the rounding of :meth:`photogram.camera.Camera.rescaled`, so
    ``camera.rescaled(s)`` describes the returned image.

    Args:
        image: (H, W) or (H, W, C) array of any dtype OpenCV resizes (uint8, uint16, float32).
        max_size: the longest side allowed (pixels, >= 1).
    Returns:
        small: the resized image (the input itself, not a copy, when it is small enough).
        scale_xy: (2,) float64 ``(new_W / W, new_H / H)``, the exact per-axis scale. In the COLMAP
            pixel convention coordinates map exactly by ``xy_small = xy_full * scale_xy`` and back by
            ``xy_full = xy_small / scale_xy`` (no ±0.5 terms).
    Raises:
        ValueError: ``max_size`` < 1 or an image that is not 2-D / 3-D.
    """
    if max_size < 1:
        raise ValueError(f"max_size must be >= 1, got {max_size}")
    image = np.asarray(image)
    if image.ndim not in (2, 3) or image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {image.shape}")
    height, width = image.shape[:2]
    if max(width, height) <= max_size:
        return image, np.ones(2)
    scale = max_size / max(width, height)
    new_w = max(1, math.floor(scale * width + 0.5))
    new_h = max(1, math.floor(scale * height + 0.5))
    small = cv2.resize(image, (new_w, new_h), interpolation=cv2.INTER_AREA)
    return small, np.array([new_w / width, new_h / height])


# ------------------------------------------------------------------------------------------- video


def to_gray_u8(image: np.ndarray) -> np.ndarray:
    """An image as one 8-bit channel: colour (BGR, BGRA) to grey, other depths stretched min..max to
    0..255 (``cv2.NORM_MINMAX``); an 8-bit grey image is returned as it is."""
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY if image.shape[2] == 4 else cv2.COLOR_BGR2GRAY)
    if image.dtype != np.uint8:
        image = cv2.normalize(image, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    return image


class VideoFrames:
    """The frames of a video file, sampled by time, by count or by image motion.

    Iterating yields ``(index, timestamp_s, image)``: the 0-based frame index in the file, its
    presentation time in seconds (``CAP_PROP_POS_MSEC``, or ``index / fps`` where the backend gives
    none) and the decoded (H, W, 3) BGR uint8 frame. Each iteration re-opens the file and starts at
    the first frame; the first frame is always yielded. At most one sampling rule may be given; with
    none, every frame is yielded.

    Args:
        path: a video file OpenCV can open (cv2.VideoCapture).
        every_seconds: keep the first frame at or after each multiple of this period
            (t = 0, T, 2T, ...; a grid, so there is no drift).
        every_n: keep frames 0, n, 2n, ...
        min_motion_px: keep a frame when the median image motion since the last kept frame exceeds
            this many pixels (full-resolution pixels). Shi-Tomasi corners of the last kept frame (a
            regular grid where it has too few) are tracked frame to frame with pyramidal
            Lucas-Kanade optical flow (``cv2.calcOpticalFlowPyrLK``, forward-backward checked), on
            copies downscaled to at most ``motion_max_size`` pixels; the motion is the median
            distance of the surviving points from their place in the kept frame. When fewer than a
            quarter of the points survive the view has changed too much to measure, and the frame
            is kept.
        motion_max_size: longest side of the images the flow is computed on.
    Raises:
        FileNotFoundError: no such file.
        ValueError: naming the file, when OpenCV cannot open it as a video; more than one rule, or a
            non-positive rule value.
    """

    def __init__(
        self,
        path: PathLike,
        every_seconds: float | None = None,
        every_n: int | None = None,
        min_motion_px: float | None = None,
        motion_max_size: int = 640,
    ) -> None:
        self.path = Path(path)
        rules = {"every_seconds": every_seconds, "every_n": every_n, "min_motion_px": min_motion_px}
        given = [name for name, value in rules.items() if value is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one of every_seconds, every_n, min_motion_px (got {', '.join(given)})")
        for name in given:
            value = rules[name]
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if every_n is not None and int(every_n) != every_n:
            raise ValueError(f"every_n must be a positive integer, got {every_n!r}")
        if motion_max_size < 16:
            raise ValueError(f"motion_max_size must be >= 16, got {motion_max_size}")
        self.every_seconds = None if every_seconds is None else float(every_seconds)
        self.every_n = None if every_n is None else int(every_n)
        self.min_motion_px = None if min_motion_px is None else float(min_motion_px)
        self.motion_max_size = int(motion_max_size)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: video file does not exist")
        cap = self._open()
        try:
            self.fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
            self.frame_count = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
            self.width = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH) or 0)
            self.height = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT) or 0)
        finally:
            cap.release()

    def _open(self) -> cv2.VideoCapture:
        if self.path.stat().st_size == 0:
            raise ValueError(f"{self.path}: empty file (0 bytes), not a video")
        cap = cv2.VideoCapture(str(self.path))
        if not cap.isOpened():
            cap.release()
            raise ValueError(f"{self.path}: OpenCV cannot open this file as a video (unknown format or codec)")
        return cap

    def _timestamp(self, cap: cv2.VideoCapture, index: int) -> float:
        msec = cap.get(cv2.CAP_PROP_POS_MSEC)
        if msec is not None and math.isfinite(msec) and (msec > 0 or index == 0):
            return msec / 1000.0
        return index / self.fps if self.fps > 0 else 0.0

    def __iter__(self) -> Iterator[tuple[int, float, np.ndarray]]:
        cap = self._open()
        try:
            if self.min_motion_px is not None:
                yield from self._iter_motion(cap)
                return
            next_time = 0.0
            index = -1
            while cap.grab():
                index += 1
                t = self._timestamp(cap, index)
                if self.every_n is not None:
                    keep = index % self.every_n == 0
                elif self.every_seconds is not None:
                    keep = t >= next_time - 1e-6
                    if keep:
                        next_time = (math.floor(t / self.every_seconds + 1e-6) + 1) * self.every_seconds
                else:
                    keep = True
                if not keep:
                    continue
                ok, frame = cap.retrieve()
                if not ok or frame is None:
                    raise ValueError(f"{self.path}: frame {index} could not be decoded")
                yield index, t, frame
        finally:
            cap.release()

    def _iter_motion(self, cap: cv2.VideoCapture) -> Iterator[tuple[int, float, np.ndarray]]:
        # KLT: points of the last kept frame are tracked frame to frame (small steps track reliably);
        # the motion is the median distance from where the surviving points were in the kept frame.
        prev = start_pts = pts = None
        scale = 1.0
        n_start = 0
        index = -1
        while True:
            ok, frame = cap.read()
            if not ok or frame is None:
                return
            index += 1
            t = self._timestamp(cap, index)
            small, scale_xy = downscale_for_features(to_gray_u8(frame), self.motion_max_size)
            if prev is not None:
                new_pts, good = self._track(prev, small, pts)
                start_pts, pts = start_pts[good], new_pts[good]
                prev = small
                if len(pts) >= max(4, n_start // 4):
                    motion = float(np.median(np.linalg.norm((pts - start_pts).reshape(-1, 2), axis=1))) / scale
                    if motion <= self.min_motion_px:
                        continue
            prev, scale = small, float(np.mean(scale_xy))
            start_pts = pts = self._track_points(small)
            n_start = len(pts)
            yield index, t, frame

    @staticmethod
    def _track_points(gray: np.ndarray) -> np.ndarray:
        """(N, 1, 2) float32 Shi-Tomasi corners, or a 16 x 12 grid where there are fewer than 16."""
        h, w = gray.shape
        pts = cv2.goodFeaturesToTrack(gray, maxCorners=400, qualityLevel=0.01, minDistance=max(3.0, max(h, w) / 50))
        if pts is None or len(pts) < 16:
            xs = (np.arange(16) + 0.5) * w / 16
            ys = (np.arange(12) + 0.5) * h / 12
            pts = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 1, 2)
        return pts.astype(np.float32)

    @staticmethod
    def _track(prev: np.ndarray, cur: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pyramidal LK from ``prev`` to ``cur``: new positions and a mask of the points tracked both
        ways (forward-backward error under 1 px)."""
        if len(pts) == 0:
            return pts, np.zeros(0, dtype=bool)
        lk = {"winSize": (21, 21), "maxLevel": 3,
              "criteria": (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01)}
        fwd, st1, _ = cv2.calcOpticalFlowPyrLK(prev, cur, pts, None, **lk)
        back, st2, _ = cv2.calcOpticalFlowPyrLK(cur, prev, fwd, None, **lk)
        good = (st1.ravel() == 1) & (st2.ravel() == 1)
        good &= np.linalg.norm((back - pts).reshape(-1, 2), axis=1) < 1.0
        return fwd, good
