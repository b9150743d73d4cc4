"""Radiometric values seen through another camera: the original files' values resampled into the
undistorted (and possibly scaled) pinhole views of the dense products.

The dense stage works on undistorted 8-bit copies of the images; their grey levels are only good for
matching. The values a thermal product carries (fused points, the float texture) are sampled from
the ORIGINAL radiometric files instead: for every pixel centre of the pinhole view, the ray is
projected into the original camera (its distortion model included) and the file's values are
interpolated bilinearly there (:func:`photogram.camera.pixels.sample_bilinear`, exact float
weights). Where one view pixel lands on a file pixel centre, the value is that pixel's own value.

Offsets: the thermal stage fits per-image drift offsets o_i (``v = point value + o_i``,
:func:`photogram.thermal.temperatures.per_image_offsets`, ``reports/thermal.json``); a
:class:`RadiometricSource` with ``offsets`` returns ``v - o_i``, otherwise the values as measured.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.camera import Camera
from photogram.camera.pixels import sample_bilinear
from photogram.thermal.radiometric import RadiometricCalibration, read_radiometric
from photogram.undistort import source_pixels

__all__ = ["RadiometricSource", "read_image_offsets", "resample_to_camera"]

logger = logging.getLogger(__name__)


def resample_to_camera(values: np.ndarray, camera: Camera, view_camera: Camera) -> np.ndarray:
    """An image of ``camera`` resampled into ``view_camera`` (same centre and orientation).

    Args:
        values: (H, W) float values of an image of ``camera`` (its size).
        camera: the image's own camera model (distortion included).
        view_camera: the target camera (e.g. the undistorted pinhole at the depth maps' size).
    Returns:
        (H', W') float64 of ``view_camera``'s size: bilinear samples of ``values`` at the projections of
        the view's pixel-centre rays (COLMAP pixel convention), NaN where a ray falls outside the image.
    Raises:
        ValueError: ``values`` is not (H, W) of ``camera``'s size.

    A view smaller than the image point-samples it (no box filter): values stay measured values, at
    the cost of aliasing on fine detail.
    """
    img = np.asarray(values, dtype=np.float64)
    if img.ndim != 2 or img.shape != (camera.height, camera.width):
        raise ValueError(f"values must be ({camera.height}, {camera.width}) for a {camera.width}x{camera.height} "
                         f"camera, got {img.shape}")
    src = source_pixels(camera, view_camera)
    # unproject-then-project leaves ~1e-13 px of round-off: a position that IS a file pixel centre gets
    # that pixel's value, not a 1e-13 mix with its neighbour
    grid = np.rint(src - 0.5) + 0.5
    src = np.where(np.abs(src - grid) < 1e-6, grid, src)
    inside = (np.all(np.isfinite(src), axis=1) & (src[:, 0] >= 0) & (src[:, 0] <= camera.width)
              & (src[:, 1] >= 0) & (src[:, 1] <= camera.height))
    out = np.full(len(src), np.nan)
    out[inside] = sample_bilinear(img, src[inside])
    return out.reshape(view_camera.height, view_camera.width)


def read_image_offsets(thermal_report: str | os.PathLike, model_index: int) -> dict[str, float]:
    """The per-image offsets {image name: offset} of model ``model_index`` in ``reports/thermal.json``.

    Raises:
        FileNotFoundError: no report; ValueError: unreadable, or no offsets for that model.
    """
    path = Path(thermal_report)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no thermal report (the thermal stage has not run)")
    try:
        document = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise ValueError(f"{path}: unreadable thermal report: {err}") from err
    for model in document.get("models", []):
        if model.get("model") == model_index:
            offsets = (model.get("image_offsets") or {}).get("offsets")
            if not offsets:
                raise ValueError(f"{path}: model {model_index} has no per-image offsets")
            return {str(name): float(value) for name, value in offsets.items()}
    raise ValueError(f"{path}: no model {model_index} in the thermal report")


@dataclass(frozen=True)
class RadiometricSource:
    """Where a thermal product's values come from.

    Attributes:
        image_dir: folder of the original radiometric files (names as in the model).
        calibration: raw-count conversion (None: values as stored, e.g. counts; see
            :func:`photogram.thermal.radiometric.read_radiometric`).
        offsets: {image name: drift offset} subtracted from that image's values, or None (values as
            measured). An image without an offset gets none subtracted.
    """

    image_dir: Path
    calibration: RadiometricCalibration | None = None
    offsets: Mapping[str, float] | None = None

    @property
    def offsets_applied(self) -> bool:
        return self.offsets is not None

    @property
    def unit(self) -> str:
        return (self.calibration or RadiometricCalibration()).unit

    def describe(self) -> dict:
        """What the values are, for the reports and the stage digests."""
        calibration = self.calibration or RadiometricCalibration()
        return {"image_dir": str(self.image_dir), "calibration": calibration.to_dict(),
                "offsets_applied": self.offsets_applied,
                "offsets": dict(sorted(self.offsets.items())) if self.offsets is not None else None}

    def values(self, name: str, camera: Camera, view_camera: Camera) -> tuple[np.ndarray, str]:
        """Image ``name``'s values in ``view_camera`` (:func:`resample_to_camera`), offset subtracted
        when offsets are given, as float32 (H', W'), and their unit.

        Raises:
            ImageReadError / OSError / FlirFormatError: the file cannot be read;
            ValueError: the file's size is not ``camera``'s.
        """
        image = read_radiometric(self.image_dir / name, self.calibration)
        if image.values.shape != (camera.height, camera.width):
            raise ValueError(f"{image.path}: {image.values.shape[1]}x{image.values.shape[0]} values, but its camera "
                             f"is {camera.width}x{camera.height}")
        out = resample_to_camera(image.values, camera, view_camera)
        if self.offsets is not None:
            out -= float(self.offsets.get(name, 0.0))
        return out.astype(np.float32), image.unit
