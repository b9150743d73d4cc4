"""Radiometric thermal images: raw counts, their conversion to temperature, and the unit of every value.

Inputs (:func:`read_radiometric`):

- 16-bit TIFF / PNG (raw counts from the camera, or values already calibrated by its software): the
  values as stored; converted when a :class:`RadiometricCalibration` is known, kept as raw counts
  (unit "counts") otherwise.
- FLIR radiometric JPEG (``APP1 FLIR`` segments with the FFF records of the raw sensor image and
  the camera's calibration, handheld cameras and the FLIR cores of drone payloads): read by
  :mod:`photogram.thermal.flir` (no third-party reader), converted to object temperatures in °C
  with the file's own Planck constants, emissivity, distance, humidity and reflected / atmospheric
  / window temperatures (unit "degC"). ``flyr`` (the optional extra ``photogram[thermal]``) is
  tried, once per file, only for FFF variants that reader does not know; damaged FLIR data, or
  data neither reads, raises :class:`~photogram.thermal.flir.FlirFormatError` saying which file
  and why. A FLIR JPEG whose FFF data has no raw thermal record is only a picture and is read as
  an 8-bit rendering. Bare FFF frames (``.fff``, as FLIR SDKs and drone cores write them) are
  read the same way.
- plain 8-bit thermal JPEG / PNG (a palette or grey rendering, e.g. the Thermitage RadJPG set): the
  grey levels, unit "gray levels (8-bit rendering, not radiometric)".

Conversions (:class:`RadiometricCalibration`):

- ``linear``: T = gain · S + offset (a per-dataset calibration: the camera vendor's scale, or one
  fitted to reference thermometer readings);
- ``planck``: the FLIR form T = B / ln(R1 / (R2 · (S + O)) + F) − 273.15 °C of the camera's Planck
  constants R1, R2, B, F, O (Vollmer & Möllmann, "Infrared Thermal Imaging", 2nd ed., §2.3; the
  constants FLIR stores in its metadata). Emissivity and atmosphere corrections are not applied
  (unit-emissivity, blackbody-equivalent temperature), which is said in the unit.
- ``counts``: none; the raw values are kept, unit "counts".

Every array of values handed on (:class:`RadiometricImage`, the per-point temperatures) carries its
unit string, so a model never holds numbers of unknown meaning.
"""

from __future__ import annotations

import importlib.metadata
import io
import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.io.images import read_image
from photogram.thermal.flir import FlirFormatError, read_flir_bytes
from photogram.thermal.preprocess import gray_values

__all__ = [
    "FlirFormatError",
    "RadiometricCalibration",
    "RadiometricImage",
    "check_uniform_bit_depth",
    "flyr_available",
    "image_bit_depth",
    "read_radiometric",
]

PathLike = str | os.PathLike

logger = logging.getLogger(__name__)

UNIT_COUNTS = "counts"
UNIT_GRAY8 = "gray levels (8-bit rendering, not radiometric)"


@dataclass(frozen=True)
class RadiometricCalibration:
    """Conversion of raw values S to temperature (see the module docstring).

    Attributes:
        kind: "counts" (no conversion), "linear" or "planck".
        unit: unit of the converted values ("counts", "degC", "K", ...).
        gain, offset: T = gain · S + offset (kind "linear").
        planck_r1, planck_r2, planck_b, planck_f, planck_o: the FLIR Planck constants (kind "planck",
            result in °C).
    """

    kind: str = "counts"
    unit: str = UNIT_COUNTS
    gain: float = 1.0
    offset: float = 0.0
    planck_r1: float = 0.0
    planck_r2: float = 0.0
    planck_b: float = 0.0
    planck_f: float = 1.0
    planck_o: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("counts", "linear", "planck"):
            raise ValueError(f"unknown radiometric calibration {self.kind!r}; use 'counts', 'linear' or 'planck'")
        if self.kind == "planck" and not (self.planck_r1 > 0 and self.planck_r2 > 0 and self.planck_b > 0):
            raise ValueError("a Planck calibration needs positive R1, R2 and B")
        if self.kind == "linear" and not (np.isfinite(self.gain) and self.gain != 0 and np.isfinite(self.offset)):
            raise ValueError(f"a linear calibration needs a finite non-zero gain and a finite offset, got "
                             f"{self.gain}, {self.offset}")

    @classmethod
    def linear(cls, gain: float, offset: float, unit: str = "degC") -> RadiometricCalibration:
        """T = gain · S + offset, in ``unit``."""
        return cls("linear", unit, gain=float(gain), offset=float(offset))

    @classmethod
    def planck(cls, r1: float, r2: float, b: float, f: float, o: float) -> RadiometricCalibration:
        """The FLIR Planck form (°C, unit emissivity)."""
        return cls("planck", "degC (blackbody-equivalent, emissivity 1)", planck_r1=float(r1), planck_r2=float(r2),
                   planck_b=float(b), planck_f=float(f), planck_o=float(o))

    def apply(self, raw: np.ndarray) -> np.ndarray:
        """Converted values of raw values S (any shape), float64. Raw values for which the Planck
        logarithm is undefined give NaN."""
        s = np.asarray(raw, dtype=np.float64)
        if self.kind == "counts":
            return s.copy()
        if self.kind == "linear":
            return self.gain * s + self.offset
        with np.errstate(divide="ignore", invalid="ignore"):
            arg = self.planck_r1 / (self.planck_r2 * (s + self.planck_o)) + self.planck_f
            t = self.planck_b / np.log(arg) - 273.15
        return np.where(np.isfinite(t) & (arg > 0), t, np.nan)

    def to_dict(self) -> dict:
        """JSON-ready description (kind, unit and the constants that apply)."""
        out: dict = {"kind": self.kind, "unit": self.unit}
        if self.kind == "linear":
            out.update(gain=self.gain, offset=self.offset)
        elif self.kind == "planck":
            out.update(R1=self.planck_r1, R2=self.planck_r2, B=self.planck_b, F=self.planck_f, O=self.planck_o)
        return out


@dataclass
class RadiometricImage:
    """The measurement values of one thermal image.

    Attributes:
        values: (H, W) float64 values in ``unit`` (NaN where undefined).
        unit: what the values are ("counts", "degC", "gray levels (...)").
        bits: bits per sample of the stored data (8, 16, 32 for float; 16 for a FLIR JPEG's raw image).
        source: "tiff/png", "flir-jpeg", "flir-fff", "flir-jpeg (flyr)" or "8-bit rendering".
        path: the file.
    """

    values: np.ndarray
    unit: str
    bits: int
    source: str
    path: Path


def flyr_available() -> bool:
    """Whether the optional FLIR reader ``flyr`` can be imported."""
    try:
        import flyr  # noqa: F401
    except ImportError:
        return False
    return True


#: files whose FLIR data could not be read: (path, size, mtime) -> why, so that a stage that reads
#: an image once per model does not pay for (nor log) the same failure again
_FLIR_FAILURES: dict[tuple[str, int, int], str] = {}
_FLIR_FAILURES_MAX = 4096


def _read_flir_jpeg(path: Path) -> RadiometricImage | None:
    """Celsius values of a FLIR radiometric JPEG (:mod:`photogram.thermal.flir`, then ``flyr`` as a
    fallback); None when the file holds no FLIR thermal data (no ``APP1 FLIR`` segment, or FFF data
    without a raw thermal record) or cannot be opened (:func:`read_image` then says why).

    Raises:
        FlirFormatError: FLIR data that cannot be read: names the file and our reader's reason; where
            the FFF data is an unknown variant (not damaged), also what flyr said or that it is not
            installed. Remembered per file (path, size, modification time), so a second read fails at
            once with the same message.
    """
    try:
        stat = path.stat()
        key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
        if key in _FLIR_FAILURES:
            raise FlirFormatError(path, _FLIR_FAILURES[key])
        data = path.read_bytes()
    except OSError:
        return None
    try:
        thermogram = read_flir_bytes(data, path)
    except FlirFormatError as err:
        try:
            if not err.other_reader_may_help:
                raise  # damaged data: no reader can do better, and flyr may loop for minutes on it
            return _read_with_flyr(data, path, err)
        except FlirFormatError as final:
            if len(_FLIR_FAILURES) >= _FLIR_FAILURES_MAX:
                _FLIR_FAILURES.clear()
            _FLIR_FAILURES[key] = final.problem
            raise
    if thermogram is None:
        return None
    source = "flir-fff" if data[:4] in (b"FFF\x00", b"AFF\x00") else "flir-jpeg"
    return RadiometricImage(thermogram.celsius(), "degC", 16, source, path)


def _flyr_version() -> str:
    try:
        return importlib.metadata.version("flyr")
    except importlib.metadata.PackageNotFoundError:
        return "(version unknown)"


def _read_with_flyr(data: bytes, path: Path, own: FlirFormatError) -> RadiometricImage:
    """The fallback: ``flyr`` on the bytes already read (one attempt, any exception it raises caught).

    Raises:
        FlirFormatError: flyr is not installed, fails, or returns no 2-D image; the message carries
            ``own.problem`` (why our reader failed) and flyr's exception.
    """
    try:
        import flyr
    except ImportError:
        raise FlirFormatError(path, f"{own.problem}; the optional fallback reader flyr is not installed "
                                    "(pip install 'photogram[thermal]')") from own
    try:
        celsius = np.asarray(flyr.unpack(io.BytesIO(data)).celsius, dtype=np.float64)
    except Exception as exc:  # flyr raises KeyError, ValueError, OverflowError, ... on files it cannot parse
        raise FlirFormatError(path, f"{own.problem}; the fallback reader flyr {_flyr_version()} (installed) "
                                    f"cannot read it either: {type(exc).__name__}: {exc}") from exc
    if celsius.ndim != 2 or not np.isfinite(celsius).any():
        raise FlirFormatError(path, f"{own.problem}; flyr returned no finite temperature image "
                                    f"(shape {celsius.shape})")
    logger.info("%s: read through flyr (photogram's FLIR reader: %s)", path.name, own.problem)
    return RadiometricImage(celsius, "degC", 16, "flir-jpeg (flyr)", path)


def _bits_of(array: np.ndarray) -> int:
    if array.dtype == np.uint8:
        return 8
    if array.dtype == np.uint16:
        return 16
    return 8 * array.dtype.itemsize


def read_radiometric(path: PathLike, calibration: RadiometricCalibration | None = None) -> RadiometricImage:
    """The measurement values of a thermal image file, with their unit (see the module docstring).

    Args:
        path: a 16-bit TIFF/PNG, a FLIR radiometric JPEG (or bare FLIR ``.fff`` frame) or an
            8-bit image.
        calibration: conversion of the raw values of 16-bit / float files (None: kept as counts).
            Not applied to FLIR JPEGs (converted with the file's own constants) nor to 8-bit
            renderings (their grey levels are not linear in anything known).
    Returns:
        a :class:`RadiometricImage`.
    Raises:
        ImageReadError / OSError: the file cannot be read (see :func:`photogram.io.images.read_image`).
        FlirFormatError: a FLIR radiometric JPEG whose thermal data cannot be read (says why).
    """
    path = Path(path)
    if path.suffix.lower() in (".jpg", ".jpeg", ".fff"):
        flir = _read_flir_jpeg(path)
        if flir is not None:
            return flir
    raw = gray_values(read_image(path))
    bits = _bits_of(raw)
    if raw.dtype == np.uint8:
        return RadiometricImage(raw.astype(np.float64), UNIT_GRAY8, 8, "8-bit rendering", path)
    calibration = calibration or RadiometricCalibration()
    return RadiometricImage(calibration.apply(raw), calibration.unit, bits, "tiff/png", path)


_MODE_BITS = {"1": 1, "L": 8, "P": 8, "RGB": 8, "RGBA": 8, "LA": 8, "CMYK": 8, "YCbCr": 8, "I;16": 16,
              "I;16B": 16, "I;16L": 16, "I;16N": 16, "I": 32, "F": 32}


def image_bit_depth(path: PathLike) -> int:
    """Bits per sample of an image file from its header (Pillow; the full decoder when Pillow cannot
    tell): 8 for 8-bit grey/colour, 16 for 16-bit, 32 for 32-bit integer or float."""
    path = Path(path)
    try:
        from PIL import Image

        with Image.open(path) as im:
            mode = im.mode
        if mode in _MODE_BITS:
            return _MODE_BITS[mode]
    except Exception:  # not a file Pillow knows: decode it
        pass
    return _bits_of(read_image(path))


def check_uniform_bit_depth(paths: Sequence[PathLike]) -> int:
    """The common bit depth of a thermal sequence; mixed depths are an error naming the files.

    A sequence of 16-bit radiometric images with an 8-bit rendering among them (or the other way
    round) would be normalised and sampled inconsistently: the 8-bit grey levels are not the 16-bit
    counts. The files of the minority depth(s) are listed in full, the majority by count.

    Returns:
        the bits per sample shared by all files.
    Raises:
        ValueError: the files do not all have the same bit depth (names the files that differ).
    """
    depths: dict[int, list[str]] = {}
    for p in paths:
        depths.setdefault(image_bit_depth(p), []).append(Path(p).name)
    if len(depths) <= 1:
        return next(iter(depths), 0)
    order = sorted(depths, key=lambda b: -len(depths[b]))
    major = order[0]
    parts = [f"{len(depths[major])} files are {major}-bit (e.g. {depths[major][0]})"]
    for bits in order[1:]:
        parts.append(f"{bits}-bit: {', '.join(depths[bits])}")
    raise ValueError("mixed bit depths in a thermal sequence (radiometric and rendered images cannot be "
                     "combined): " + "; ".join(parts))
