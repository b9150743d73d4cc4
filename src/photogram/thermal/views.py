"""Radiometric values seen through another camera: the original files' values resampled into the
undistorted (and possibly scaled) pinhole views of the dense products.

The dense stage works on undistorted 8-bit copies of the images; their grey levels are only good for
matching. The values a thermal product carries (fused points, the float texture) are sampled from
the ORIGINAL radiometric files instead: for every pixel centre of the pinhole view, the ray is
projected into the original camera (its distortion model included) and the file's values are
interpolated bilinearly there (:func:`photogram.camera.pixels.sample_bilinear`, exact float
weights). Where one view pixel lands on a file pixel centre, the value is that pixel's own value.

Drift: the thermal stage fits per-image offsets o_i and the camera's radial fall-off
(``v = point value + o_i + a1 r² + a2 r⁴``, :class:`photogram.thermal.temperatures.ValueDrift`,
``reports/thermal.json``); a :class:`RadiometricSource` with ``offsets`` and ``falloff`` returns the
values with both removed, otherwise the values as measured.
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
from photogram.thermal.temperatures import falloff_radius2, falloff_value
from photogram.undistort import source_pixels

__all__ = ["RadiometricSource", "falloff_image", "read_image_drift", "resample_to_camera"]

logger = logging.getLogger(__name__)


def falloff_image(coefficients: tuple[float, float], width: int, height: int) -> np.ndarray:
    """(H, W) float64 the radial fall-off a1 r² + a2 r⁴ at every pixel centre of a W x H image."""
    ys, xs = np.mgrid[0:height, 0:width]
    r2 = falloff_radius2(np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5]), width, height)
    return falloff_value(coefficients, r2).reshape(height, width)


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


def read_image_drift(thermal_report: str | os.PathLike, model_index: int
                     ) -> tuple[dict[str, float], dict[str, tuple[float, float]]]:
    """The drift of model ``model_index`` in ``reports/thermal.json``: {image name: offset} and
    {image name: (a1, a2) of its camera's radial fall-off} (empty when the report has none: made before
    the fall-off was fitted, or a camera whose fall-off the points did not constrain).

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
            drift = model.get("image_offsets") or {}
            offsets = drift.get("offsets")
            if not offsets:
                raise ValueError(f"{path}: model {model_index} has no per-image offsets")
            falloff = drift.get("falloff") or {}
            cameras = {cid: (float(c["a1"]), float(c["a2"])) for cid, c in (falloff.get("cameras") or {}).items()
                       if c.get("fitted")}
            by_image = {str(name): cameras[str(cid)] for name, cid in (falloff.get("image_camera") or {}).items()
                        if str(cid) in cameras}
            return {str(name): float(value) for name, value in offsets.items()}, by_image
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
        falloff: {image name: (a1, a2)} of its camera's radial fall-off, a1 r² + a2 r⁴ subtracted from
            each file pixel (r: :func:`photogram.thermal.temperatures.falloff_radius2`), or None.
    """

    image_dir: Path
    calibration: RadiometricCalibration | None = None
    offsets: Mapping[str, float] | None = None
    falloff: Mapping[str, tuple[float, float]] | None = None

    @property
    def offsets_applied(self) -> bool:
        return self.offsets is not None

    @property
    def falloff_applied(self) -> bool:
        return bool(self.falloff)

    @property
    def unit(self) -> str:
        return (self.calibration or RadiometricCalibration()).unit

    def describe(self) -> dict:
        """What the values are, for the reports and the stage digests."""
        calibration = self.calibration or RadiometricCalibration()
        return {"image_dir": str(self.image_dir), "calibration": calibration.to_dict(),
                "offsets_applied": self.offsets_applied,
                "offsets": dict(sorted(self.offsets.items())) if self.offsets is not None else None,
                "falloff_applied": self.falloff_applied,
                "falloff": ({name: list(c) for name, c in sorted(self.falloff.items())} if self.falloff_applied
                            else None)}

    def values(self, name: str, camera: Camera, view_camera: Camera) -> tuple[np.ndarray, str]:
        """Image ``name``'s values in ``view_camera`` (:func:`resample_to_camera`), with its offset and
        its camera's fall-off subtracted when given (the fall-off at the file's pixels, before the
        resampling), as float32 (H', W'), and their unit.

        Raises:
            ImageReadError / OSError / FlirFormatError: the file cannot be read;
            ValueError: the file's size is not ``camera``'s.
        """
        image = read_radiometric(self.image_dir / name, self.calibration)
        if image.values.shape != (camera.height, camera.width):
            raise ValueError(f"{image.path}: {image.values.shape[1]}x{image.values.shape[0]} values, but its camera "
                             f"is {camera.width}x{camera.height}")
        values = image.values
        if self.falloff and name in self.falloff:
            values = values - falloff_image(self.falloff[name], camera.width, camera.height)
        out = resample_to_camera(values, camera, view_camera)
        if self.offsets is not None:
            out -= float(self.offsets.get(name, 0.0))
        return out.astype(np.float32), image.unit
