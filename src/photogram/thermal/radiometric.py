"""Radiometric thermal images: raw counts, their conversion to temperature, and the unit of every value.

Inputs (:func:`read_radiometric`):

- 16-bit TIFF / PNG (raw counts from the camera, or values already calibrated by its software): the
  values as stored; converted when a :class:`RadiometricCalibration` is known, kept as raw counts
  (unit "counts") otherwise.
- FLIR radiometric JPEG (an ``APP1 FLIR`` block with the raw sensor image and the camera's Planck
  constants): decoded through ``flyr`` when it is installed (an optional dependency,
  ``pip install flyr``), which returns degrees Celsius; without ``flyr`` the file is read as the
  8-bit picture it also is, and that is said in the unit.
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

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.io.images import read_image
from photogram.thermal.preprocess import gray_values

__all__ = [
    "RadiometricCalibration",
    "RadiometricImage",
    "check_uniform_bit_depth",
    "flyr_available",
    "image_bit_depth",
    "read_radiometric",
]

PathLike = str | os.PathLike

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
        bits: bits per sample of the stored data (8, 16, 32 for float), or 0 for a FLIR JPEG's raw block.
        source: "tiff/png", "flir-jpeg (flyr)" or "8-bit rendering".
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


def _has_flir_block(path: Path) -> bool:
    """A JPEG with an APP1 segment whose identifier is ``FLIR`` (FLIR's radiometric container)."""
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)
    except OSError:
        return False
    return head[:2] == b"\xff\xd8" and b"FLIR\x00" in head


def _read_flir_jpeg(path: Path) -> RadiometricImage | None:
    """Celsius values of a FLIR radiometric JPEG through ``flyr``; None when flyr is missing or
    the file has no thermal data it can decode."""
    try:
        import flyr
    except ImportError:
        return None
    try:
        thermogram = flyr.unpack(str(path))
        celsius = np.asarray(thermogram.celsius, dtype=np.float64)
    except Exception:  # flyr raises many kinds of error for non-FLIR or damaged files
        return None
    return RadiometricImage(celsius, "degC", 0, "flir-jpeg (flyr)", path)


def _bits_of(array: np.ndarray) -> int:
    if array.dtype == np.uint8:
        return 8
    if array.dtype == np.uint16:
        return 16
    return 8 * array.dtype.itemsize


def read_radiometric(path: PathLike, calibration: RadiometricCalibration | None = None) -> RadiometricImage:
    """The measurement values of a thermal image file, with their unit (see the module docstring).

    Args:
        path: a 16-bit TIFF/PNG, a FLIR radiometric JPEG (needs ``flyr``) or an 8-bit image.
        calibration: conversion of the raw values of 16-bit / float files (None: kept as counts).
            Not applied to FLIR JPEGs (flyr converts them with the file's own constants) nor to
            8-bit renderings (their grey levels are not linear in anything known).
    Returns:
        a :class:`RadiometricImage`.
    Raises:
        ImageReadError / OSError: the file cannot be read (see :func:`photogram.io.images.read_image`).
    """
    path = Path(path)
    if path.suffix.lower() in (".jpg", ".jpeg") and _has_flir_block(path):
        flir = _read_flir_jpeg(path)
        if flir is not None:
            return flir
    raw = gray_values(read_image(path))
    bits = _bits_of(raw)
    if raw.dtype == np.uint8:
        unit = UNIT_GRAY8
        if _has_flir_block(path):
            unit += "; a FLIR radiometric JPEG: install flyr to read its temperatures"
        return RadiometricImage(raw.astype(np.float64), unit, 8, "8-bit rendering", path)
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
