"""FLIR radiometric JPEGs read without third-party readers: APP1 ``FLIR`` segments → FFF records → °C.

A FLIR R-JPEG (handheld cameras, and the FLIR cores of drone payloads) is an ordinary JPEG whose APP1
segments tagged ``FLIR\\0`` carry, split over up to 256 segments, one "FFF" container with the raw
sensor image and the camera's calibration. The layout below is the one documented by exiftool
(``lib/Image/ExifTool/FLIR.pm`` and the JPEG reader of ``ExifTool.pm``, P. Harvey):

- APP1 payload: ``"FLIR\\0"``, one byte (1), the segment index (byte 6, from 0), the number of
  segments minus one (byte 7), then that segment's share of the FFF data (from byte 8). The shares,
  in index order, concatenate to the FFF container.
- FFF header (64 bytes): ``"FFF\\0"`` (or ``"AFF\\0"``), creator (16 bytes), format version (uint32 at
  0x14, 100..199: it fixes the byte order, big-endian in JPEGs), record-directory offset (uint32 at
  0x18) and entry count (uint32 at 0x1c).
- Record directory: 32-byte entries: type (uint16 at 0; 0 free, 1 RawData, 32 CameraInfo), subtype,
  version, index id, then the record's offset (uint32 at 0x0c, from the start of the FFF data) and
  length (uint32 at 0x10).
- RawData (type 1): a uint16 at 0 that reads 2 in the record's byte order (a value >= 0x100 means
  the other order), width and height (uint16 at 2 and 4), and from byte 32 the raw thermal image:
  a 16-bit grey PNG whose samples FLIR writes little-endian (so byte-swapped against the PNG
  standard), or width·height uint16 values in the record's byte order.
- CameraInfo (type 32), same byte-order word at 0; float32 unless said: emissivity 0x20, object
  distance [m] 0x24, reflected apparent temperature [K] 0x28, atmospheric temperature [K] 0x2c, IR
  window temperature [K] 0x30, IR window transmission 0x34, relative humidity 0x3c (a fraction, or
  per cent when > 2), Planck R1 0x58, B 0x5c, F 0x60, atmospheric transmission alpha1 0x70, alpha2
  0x74, beta1 0x78, beta2 0x7c, X 0x80, Planck O (int32) 0x308, Planck R2 0x30c.

Raw values become temperatures with the model of exiftool's FLIR notes (forum topic 4898) as
implemented by ``raw2temp`` of the Thermimage R package (G. Tattersall; atmospheric transmission
after Minkina & Dudzik, "Infrared Thermography: Errors and Uncertainties", the IR window assumed
half-way): :func:`raw_to_celsius`.

Every count and length read from the file is checked against the bytes present before it is used,
and every problem raises :class:`FlirFormatError` naming the file and what is wrong (and whether
another reader could do better: only for FFF variants not known here).
"""

from __future__ import annotations

import os
import struct
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

__all__ = [
    "FlirCameraInfo",
    "FlirFormatError",
    "FlirThermogram",
    "assemble_fff",
    "fff_records",
    "flir_app1_segments",
    "parse_camera_info",
    "parse_raw_data",
    "raw_to_celsius",
    "read_flir",
    "read_flir_bytes",
]

PathLike = str | os.PathLike

RECORD_RAW_DATA = 1
RECORD_CAMERA_INFO = 32
#: largest raw thermal image side accepted (FLIR's largest sensors are 1280 x 1024); bounds what a
#: PNG (whose compression ratio the file does not bound) may decode to: 32 MiB
MAX_SIDE = 4096
#: largest record directory accepted (cameras write about 14 entries)
MAX_RECORDS = 4096
#: bytes of CameraInfo up to and including Planck R2
CAMERA_INFO_MIN_LENGTH = 0x310
FFF_HEADER_LENGTH = 0x40
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_APP1_IDENT = b"FLIR\x00"
_STANDALONE_MARKERS = frozenset([0x01, *range(0xD0, 0xD8)])
_DIRECTORY_FIELDS = [("type", "u2"), ("subtype", "u2"), ("version", "u4"), ("index", "u4"),
                     ("offset", "u4"), ("length", "u4"), ("parent", "u4"), ("object", "u4"),
                     ("checksum", "u4")]


class FlirFormatError(ValueError):
    """A FLIR radiometric JPEG whose thermal data cannot be read; the message names the file.

    Attributes:
        path: the file.
        problem: what is wrong (the message without the file name).
        other_reader_may_help: True only for FFF variants this reader does not know (an unknown
            container id or format version) whose record directory is small enough for another
            reader to walk; False for damaged or self-contradicting data, which no reader can turn
            into temperatures (and on which flyr can loop for minutes or return garbage).
    """

    def __init__(self, path: PathLike, problem: str, other_reader_may_help: bool = False):
        self.path = Path(path)
        self.problem = problem
        self.other_reader_may_help = other_reader_may_help
        super().__init__(f"{path}: {problem}")


@dataclass(frozen=True)
class FlirCameraInfo:
    """The CameraInfo record: object parameters and calibration of the raw → temperature model.

    Attributes:
        emissivity: object emissivity, (0, 1].
        object_distance: metres, >= 0.
        reflected_temperature, atmospheric_temperature, window_temperature: Kelvin.
        window_transmission: IR window transmission, (0, 1] (1: no window).
        relative_humidity: fraction in [0, 1].
        planck_r1, planck_b, planck_f, planck_o, planck_r2: the Planck constants of the camera's
            calibration (raw = R1 / (R2 · (exp(B / T) − F)) − O).
        alpha1, alpha2, beta1, beta2, atm_x: atmospheric transmission constants.
    """

    emissivity: float
    object_distance: float
    reflected_temperature: float
    atmospheric_temperature: float
    window_temperature: float
    window_transmission: float
    relative_humidity: float
    planck_r1: float
    planck_b: float
    planck_f: float
    planck_o: float
    planck_r2: float
    alpha1: float
    alpha2: float
    beta1: float
    beta2: float
    atm_x: float


@dataclass
class FlirThermogram:
    """The thermal content of a FLIR radiometric JPEG.

    Attributes:
        raw: (H, W) uint16 raw sensor values.
        camera: the CameraInfo record.
        raw_format: "png", "raw little-endian" or "raw big-endian".
    """

    raw: np.ndarray
    camera: FlirCameraInfo
    raw_format: str

    def celsius(self) -> np.ndarray:
        """(H, W) float64 object temperatures in °C (:func:`raw_to_celsius` with the file's own
        parameters)."""
        return raw_to_celsius(self.raw, self.camera)


def flir_app1_segments(data: bytes, path: PathLike = "<bytes>") -> list[tuple[int, int, bytes]]:
    """The APP1 ``FLIR\\0`` segments of a JPEG, in file order.

    Only the header segments (before the first start-of-scan) are walked, one marker at a time.

    Args:
        data: the whole file.
        path: the file's name, for messages.
    Returns:
        [(segment index, segment count, FFF share)], empty when the data is not a JPEG or has none.
    Raises:
        FlirFormatError: a FLIR segment runs past the end of the file.
    """
    if data[:2] != b"\xff\xd8":
        return []
    out, pos, n = [], 2, len(data)
    while pos + 4 <= n:
        if data[pos] != 0xFF:
            break  # not a marker: the header is damaged; what was found so far stands
        marker = data[pos + 1]
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        if marker in _STANDALONE_MARKERS:
            pos += 2
            continue
        if marker in (0xD9, 0xDA):  # end of image, start of scan: no more metadata segments
            break
        length = int.from_bytes(data[pos + 2:pos + 4], "big")
        end = pos + 2 + length
        is_flir = marker == 0xE1 and data[pos + 4:pos + 9] == _APP1_IDENT
        if length < 2 or end > n:
            if is_flir:
                raise FlirFormatError(path, f"the FLIR APP1 segment at byte {pos} declares {length} bytes, "
                                            f"but the file ends after {n - pos - 2} (truncated file)")
            break
        if is_flir:
            payload = data[pos + 4:end]
            if len(payload) < 8:
                raise FlirFormatError(path, f"the FLIR APP1 segment at byte {pos} is {len(payload)} bytes, "
                                            "shorter than its 8-byte header")
            out.append((payload[6], payload[7] + 1, payload[8:]))
        pos = end
    return out


def assemble_fff(segments: list[tuple[int, int, bytes]], path: PathLike = "<bytes>") -> bytes:
    """The FFF container from the FLIR APP1 segments (:func:`flir_app1_segments`).

    The shares are joined in segment-index order. Writers that put 0 / 0 in every header (exiftool
    notes some do) get their shares joined in file order.

    Raises:
        FlirFormatError: no segments, inconsistent segment counts, a duplicated or missing segment.
    """
    if not segments:
        raise FlirFormatError(path, "no FLIR APP1 segment")
    counts = sorted({count for _, count, _ in segments})
    if len(counts) > 1:
        raise FlirFormatError(path, f"the FLIR APP1 segments disagree on their number ({counts})")
    indices = [index for index, _, _ in segments]
    if counts[0] == 1 and all(index == 0 for index in indices):
        return b"".join(share for _, _, share in segments)
    total = counts[0]
    seen = set(indices)
    if len(seen) != len(indices):
        duplicated = sorted(i for i, n in Counter(indices).items() if n > 1)
        raise FlirFormatError(path, f"FLIR APP1 segment(s) {duplicated} appear more than once")
    missing = sorted(set(range(total)) - seen)
    if missing:
        shown = ", ".join(map(str, missing[:10])) + (", ..." if len(missing) > 10 else "")
        raise FlirFormatError(path, f"the FLIR data is incomplete: {len(seen)} of its {total} APP1 segments "
                                    f"are present (missing index {shown}); the file was probably "
                                    "truncated or its metadata stripped")
    shares = {index: share for index, _, share in segments}
    return b"".join(shares[i] for i in range(total))


def _small_directory(fff: bytes) -> bool:
    """Whether the directory count, read big-endian as other readers do, is small (see
    :attr:`FlirFormatError.other_reader_may_help`)."""
    return len(fff) >= FFF_HEADER_LENGTH and struct.unpack_from(">I", fff, 0x1C)[0] <= MAX_RECORDS


def _fff_byte_order(header: bytes, path: PathLike) -> str:
    """'>' or '<': the order in which the FFF format version reads 100..199 (exiftool's test)."""
    for order in (">", "<"):
        if 100 <= struct.unpack_from(order + "I", header, 0x14)[0] < 200:
            return order
    version = struct.unpack_from(">I", header, 0x14)[0]
    raise FlirFormatError(path, f"unsupported FFF format version {version} (0x{version:08x}); "
                                "known versions are 100..199", _small_directory(header))


def fff_records(fff: bytes, path: PathLike = "<bytes>") -> tuple[str, dict[int, tuple[int, int]]]:
    """The byte order and record directory of an FFF container.

    Returns:
        (byte order '>' or '<', {record type: (offset, length)} of the first record of each type;
        offsets from the start of ``fff``, each record lying within it).
    Raises:
        FlirFormatError: not an FFF container, unsupported version, a directory or record that runs
            past the end of the data.
    """
    if len(fff) < FFF_HEADER_LENGTH or fff[:4] not in (b"FFF\x00", b"AFF\x00"):
        raise FlirFormatError(path, f"the FLIR APP1 data does not start with an FFF header "
                                    f"(first bytes {fff[:4]!r}, {len(fff)} bytes)", _small_directory(fff))
    order = _fff_byte_order(fff, path)
    dir_offset, count = struct.unpack_from(order + "II", fff, 0x18)
    if count > MAX_RECORDS:
        raise FlirFormatError(path, f"the FFF record directory claims {count} entries (at most {MAX_RECORDS} "
                                    "accepted): damaged header")
    if dir_offset < FFF_HEADER_LENGTH or dir_offset + 32 * count > len(fff):
        raise FlirFormatError(path, f"the FFF record directory ({count} entries at byte {dir_offset}) lies "
                                    f"outside the {len(fff)} bytes of FLIR data (truncated or damaged)")
    entries = np.frombuffer(fff, dtype=np.dtype([(k, order + t) for k, t in _DIRECTORY_FIELDS]), count=count,
                            offset=dir_offset)
    records: dict[int, tuple[int, int]] = {}
    for kind, offset, length in zip(entries["type"].tolist(), entries["offset"].tolist(),
                                    entries["length"].tolist(), strict=True):
        if kind == 0 or kind in records:
            continue
        if offset + length > len(fff):
            if kind in (RECORD_RAW_DATA, RECORD_CAMERA_INFO):
                name = "RawData" if kind == RECORD_RAW_DATA else "CameraInfo"
                raise FlirFormatError(path, f"the FFF {name} record ({length} bytes at byte {offset}) runs past "
                                            f"the {len(fff)} bytes of FLIR data (truncated or damaged)")
            continue
        records[kind] = (offset, length)
    return order, records


def _record_order(record: bytes, order: str) -> str:
    """The byte order of a RawData / CameraInfo record: its first uint16 reads 2 (exiftool)."""
    if struct.unpack_from(order + "H", record, 0)[0] >= 0x100:
        return "<" if order == ">" else ">"
    return order


def parse_raw_data(record: bytes, order: str, path: PathLike = "<bytes>") -> tuple[np.ndarray, str]:
    """The raw thermal image of a RawData record.

    Args:
        record: the record's bytes.
        order: the FFF byte order ('>' or '<').
        path: the file's name, for messages.
    Returns:
        ((H, W) uint16 raw values, "png" / "raw little-endian" / "raw big-endian").
    Raises:
        FlirFormatError: size out of range, a PNG that is not 16-bit grey of the stated size or does
            not decode, too few bytes for the raw array, an unknown payload.
    """
    if len(record) < 32:
        raise FlirFormatError(path, f"the RawData record is {len(record)} bytes, shorter than its 32-byte header")
    order = _record_order(record, order)
    width, height = struct.unpack_from(order + "HH", record, 2)
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise FlirFormatError(path, f"the RawData record gives a {width} x {height} raw thermal image "
                                    f"(1..{MAX_SIDE} per side accepted): damaged record")
    payload = record[32:]
    if payload[:8] == _PNG_SIGNATURE:
        return _decode_png(payload, width, height, path), "png"
    if payload[:3] == b"\xff\xd8\xff":
        raise FlirFormatError(path, "the raw thermal image is JPEG-compressed, which is not supported")
    need = 2 * width * height
    if len(payload) < need:
        raise FlirFormatError(path, f"the raw thermal image holds {len(payload)} bytes, a {width} x {height} "
                                    f"16-bit array needs {need} (and it is not a PNG)")
    raw = np.frombuffer(payload, dtype=order + "u2", count=width * height).reshape(height, width)
    return raw.astype(np.uint16), "raw little-endian" if order == "<" else "raw big-endian"


def _decode_png(png: bytes, width: int, height: int, path: PathLike) -> np.ndarray:
    """(H, W) uint16 values of FLIR's 16-bit grey PNG, bytes swapped back (FLIR writes them
    little-endian). The PNG header is checked before anything is decoded."""
    if len(png) < 33 or png[12:16] != b"IHDR":
        raise FlirFormatError(path, "the raw thermal PNG has no IHDR header (damaged)")
    png_w, png_h = struct.unpack_from(">II", png, 16)
    depth, colour = png[24], png[25]
    if (png_w, png_h) != (width, height) or depth != 16 or colour != 0:
        kinds = {0: "grey", 2: "RGB", 3: "palette", 4: "grey+alpha", 6: "RGBA"}
        raise FlirFormatError(path, f"the raw thermal PNG is {png_w} x {png_h} {depth}-bit "
                                    f"{kinds.get(colour, f'colour type {colour}')}; the RawData record "
                                    f"announces a {width} x {height} 16-bit grey image (a placeholder or "
                                    "damaged thermal image: no temperatures in this file)")
    image = cv2.imdecode(np.frombuffer(png, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None or image.shape != (height, width) or image.dtype != np.uint16:
        raise FlirFormatError(path, "the raw thermal PNG cannot be decoded (damaged data)")
    return image.byteswap()


def parse_camera_info(record: bytes, order: str, path: PathLike = "<bytes>") -> FlirCameraInfo:
    """The CameraInfo record (offsets in the module docstring).

    Raises:
        FlirFormatError: the record is too short, or a value is outside its physical range
            (emissivity or transmission not in (0, 1], non-positive Planck R1 / R2 / B, ...).
    """
    if len(record) < CAMERA_INFO_MIN_LENGTH:
        raise FlirFormatError(path, f"the CameraInfo record is {len(record)} bytes; the Planck constants need "
                                    f"{CAMERA_INFO_MIN_LENGTH}")
    order = _record_order(record, order)

    def f(offset: int) -> float:
        return float(struct.unpack_from(order + "f", record, offset)[0])

    humidity = f(0x3C)
    info = FlirCameraInfo(
        emissivity=f(0x20), object_distance=f(0x24), reflected_temperature=f(0x28),
        atmospheric_temperature=f(0x2C), window_temperature=f(0x30), window_transmission=f(0x34),
        relative_humidity=humidity / 100.0 if humidity > 2 else humidity,
        planck_r1=f(0x58), planck_b=f(0x5C), planck_f=f(0x60),
        planck_o=float(struct.unpack_from(order + "i", record, 0x308)[0]), planck_r2=f(0x30C),
        alpha1=f(0x70), alpha2=f(0x74), beta1=f(0x78), beta2=f(0x7C), atm_x=f(0x80))
    problems = []
    values = vars(info)
    bad = [k for k, v in values.items() if not np.isfinite(v)]
    if bad:
        problems.append("not finite: " + ", ".join(bad))
    if not 0 < info.emissivity <= 1:
        problems.append(f"emissivity {info.emissivity:g} not in (0, 1]")
    if not 0 < info.window_transmission <= 1:
        problems.append(f"IR window transmission {info.window_transmission:g} not in (0, 1]")
    if not info.object_distance >= 0:
        problems.append(f"object distance {info.object_distance:g} m is negative")
    if not 0 <= info.relative_humidity <= 1:
        problems.append(f"relative humidity {humidity:g} out of range")
    for name in ("reflected_temperature", "atmospheric_temperature", "window_temperature"):
        if not values[name] > 0:
            problems.append(f"{name.replace('_', ' ')} {values[name]:g} K is not positive")
    if not (info.planck_r1 > 0 and info.planck_r2 > 0 and info.planck_b > 0):
        problems.append(f"Planck R1 {info.planck_r1:g}, R2 {info.planck_r2:g}, B {info.planck_b:g} must be positive")
    if problems:
        raise FlirFormatError(path, "the CameraInfo record has unusable values: " + "; ".join(problems))
    return info


def _planck_raw(t_kelvin: float, c: FlirCameraInfo) -> float:
    """Raw value of a blackbody at ``t_kelvin``: R1 / (R2 · (exp(B / T) − F)) − O."""
    return c.planck_r1 / (c.planck_r2 * (np.exp(c.planck_b / t_kelvin) - c.planck_f)) - c.planck_o


def raw_to_celsius(raw: np.ndarray, c: FlirCameraInfo) -> np.ndarray:
    """Object temperatures of raw FLIR values (Thermimage ``raw2temp``; exiftool FLIR notes).

    The signal is corrected for the emissivity (reflected surroundings), the atmosphere on both sides
    of the IR window (transmission tau from humidity and distance, OD/2 each side) and the window's
    own emission; the object's raw value then gives T = B / ln(R1 / (R2 · (raw_obj + O)) + F).

    Args:
        raw: raw values, any shape.
        c: the file's CameraInfo.
    Returns:
        float64 °C, same shape; NaN where the logarithm is undefined (signal below the model's range).
    """
    e, irt = c.emissivity, c.window_transmission
    t_atm_c = c.atmospheric_temperature - 273.15
    h2o = c.relative_humidity * np.exp(1.5587 + 0.06939 * t_atm_c - 0.00027816 * t_atm_c ** 2
                                       + 0.00000068455 * t_atm_c ** 3)
    root = np.sqrt(c.object_distance / 2.0)
    tau = (c.atm_x * np.exp(-root * (c.alpha1 + c.beta1 * np.sqrt(h2o)))
           + (1 - c.atm_x) * np.exp(-root * (c.alpha2 + c.beta2 * np.sqrt(h2o))))
    tau1 = tau2 = tau
    raw_refl = _planck_raw(c.reflected_temperature, c)
    raw_atm = _planck_raw(c.atmospheric_temperature, c)
    raw_wind = _planck_raw(c.window_temperature, c)
    emiss_wind, refl_wind = 1.0 - irt, 0.0  # window: anti-reflective, emits what it does not transmit
    background = ((1 - e) / e * raw_refl                                 # reflected, before the window
                  + (1 - tau1) / e / tau1 * raw_atm                      # atmosphere, object side
                  + emiss_wind / e / tau1 / irt * raw_wind               # the window itself
                  + refl_wind / e / tau1 / irt * raw_refl                # reflected by the window
                  + (1 - tau2) / e / tau1 / irt / tau2 * raw_atm)        # atmosphere, camera side
    raw_obj = np.asarray(raw, dtype=np.float64) / (e * tau1 * irt * tau2) - background
    with np.errstate(divide="ignore", invalid="ignore"):
        arg = c.planck_r1 / (c.planck_r2 * (raw_obj + c.planck_o)) + c.planck_f
        t = c.planck_b / np.log(arg) - 273.15
    return np.where(np.isfinite(t) & (arg > 1), t, np.nan)


def read_flir_bytes(data: bytes, path: PathLike = "<bytes>") -> FlirThermogram | None:
    """The thermogram of a FLIR radiometric JPEG, or of a bare FFF container (a ``.fff`` frame as
    FLIR's SDKs and drone cores write them), held in memory.

    Returns:
        the :class:`FlirThermogram`, or None when the data is neither an FFF container nor a JPEG
        with a FLIR APP1 segment, or its FFF container has no RawData record (a FLIR JPEG that is
        only a picture).
    Raises:
        FlirFormatError: FLIR data present but unreadable (the message says why).
    """
    if data[:4] in (b"FFF\x00", b"AFF\x00"):
        fff = data
    else:
        segments = flir_app1_segments(data, path)
        if not segments:
            return None
        fff = assemble_fff(segments, path)
    order, records = fff_records(fff, path)
    if RECORD_RAW_DATA not in records:
        return None
    if RECORD_CAMERA_INFO not in records:
        raise FlirFormatError(path, "the FFF data has a RawData record but no CameraInfo record (no Planck "
                                    f"constants to convert it; record types present: {sorted(records)})")
    offset, length = records[RECORD_RAW_DATA]
    raw, raw_format = parse_raw_data(fff[offset:offset + length], order, path)
    offset, length = records[RECORD_CAMERA_INFO]
    camera = parse_camera_info(fff[offset:offset + length], order, path)
    return FlirThermogram(raw, camera, raw_format)


def read_flir(path: PathLike) -> FlirThermogram | None:
    """The thermogram of a FLIR radiometric JPEG or FFF file (:func:`read_flir_bytes`).

    Raises:
        OSError: the file cannot be read.
        FlirFormatError: FLIR data present but unreadable.
    """
    return read_flir_bytes(Path(path).read_bytes(), path)
