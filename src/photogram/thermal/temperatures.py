"""Temperatures in the 3D model: every observation of every 3D point sampled in its radiometric image.

For each point the measurement values at its observations (bilinear interpolation at the keypoint
position in the ORIGINAL radiometric file, never the detection image) give the per-point median,
standard deviation, median absolute deviation and count; these are written as PLY scalar fields with
a colour-mapped RGB (:func:`write_thermal_ply`), in the unit of the values (raw counts when no
conversion is known; see :mod:`photogram.thermal.radiometric`).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from photogram.camera.pixels import sample_bilinear
from photogram.scene.reconstruction import Reconstruction
from photogram.thermal.radiometric import RadiometricCalibration, RadiometricImage, read_radiometric

__all__ = [
    "PointTemperatures",
    "ValueDrift",
    "colour_map",
    "falloff_radius2",
    "falloff_value",
    "fit_value_drift",
    "point_temperatures",
    "robust_point_statistics",
    "sample_bilinear",
    "write_thermal_ply",
]

logger = logging.getLogger(__name__)


def robust_point_statistics(samples: np.ndarray, obs_point: np.ndarray, num_points: int) -> dict[str, np.ndarray]:
    """Per-point median, std (population, ddof 0), MAD (median |v − median|) and count of samples.

    Vectorised by sorting the observations by (point, value) once: medians are read at the middle
    of each point's run, the MAD from a second sort of the absolute deviations.

    Args:
        samples: (M,) sampled values (NaN samples are left out).
        obs_point: (M,) index 0..P−1 of the point of each sample.
        num_points: P.
    Returns:
        dict of (P,) arrays "median", "std", "mad" (float64; NaN for points without a sample) and
        "count" (int64).
    """
    v = np.asarray(samples, dtype=np.float64)
    p = np.asarray(obs_point, dtype=np.int64)
    if v.shape != p.shape or v.ndim != 1:
        raise ValueError(f"samples and obs_point must be (M,) arrays of one length, got {v.shape} and {p.shape}")
    keep = np.isfinite(v)
    v, p = v[keep], p[keep]
    count = np.bincount(p, minlength=num_points).astype(np.int64)
    median = _grouped_median(v, p, count)
    sums = np.bincount(p, weights=v, minlength=num_points)
    mean = np.divide(sums, count, out=np.full(num_points, np.nan), where=count > 0)
    dev2 = np.bincount(p, weights=(v - mean[p]) ** 2, minlength=num_points)
    std = np.sqrt(np.divide(dev2, count, out=np.full(num_points, np.nan), where=count > 0))
    mad = _grouped_median(np.abs(v - median[p]), p, count)
    return {"median": median, "std": std, "mad": mad, "count": count}


def _grouped_median(v: np.ndarray, p: np.ndarray, count: np.ndarray) -> np.ndarray:
    """(P,) median of the values v of each group p (count[p] of them; NaN for empty groups)."""
    order = np.lexsort((v, p))
    sorted_v = v[order]
    starts = np.concatenate([[0], np.cumsum(count)[:-1]])
    out = np.full(len(count), np.nan)
    has = count > 0
    lo = starts[has] + (count[has] - 1) // 2
    hi = starts[has] + count[has] // 2
    out[has] = 0.5 * (sorted_v[lo] + sorted_v[hi])
    return out


def falloff_radius2(xy: np.ndarray, width: int, height: int) -> np.ndarray:
    """(M,) squared normalised distance of pixel positions from the image centre: r² = |x − c|² / |c|²
    with c = (W/2, H/2), so r = 0 at the centre and 1 at the corners (COLMAP pixel convention).

    Args:
        xy: (M, 2) pixel positions; width, height: the image's size in pixels.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    half = np.array([0.5 * width, 0.5 * height])
    return np.sum((xy - half) ** 2, axis=1) / float(half @ half)


@dataclass(frozen=True)
class ValueDrift:
    """The drift model of a radiometric camera's values, fitted to the shared 3D points:

        v_observed = v_point + offset[image] + a1[camera] r² + a2[camera] r⁴,

    r the normalised distance from the image centre (:func:`falloff_radius2`).

    - ``offsets``: raw counts of a microbolometer drift with the camera's own temperature and jump at
      each shutter (non-uniformity) correction, so the same surface gives different counts in images
      taken minutes apart (gauge: mean offset 0).
    - ``falloff``: the camera's radial response: the same surface reads differently at the centre and
      at the edge of the frame (the cos⁴ law of vignetting; for a microbolometer also the radiation of
      its own housing, which reaches the pixels at the edge at other angles). It is zero at the
      centre, so it does not mix with the offsets. Points seen at one radius only say nothing about
      it: along short tracks of neighbouring images it is nearly invisible, but a view rendered from
      a texture made of other images' centres and edges carries all of it.

    Attributes:
        image_ids: (I,) image ids; offsets: (I,) their offsets.
        camera_ids: (C,) camera ids; falloff: (C, 2) their (a1, a2), zero where not fitted.
        falloff_fitted: (C,) whether the observations of that camera constrained its fall-off.
    """

    image_ids: np.ndarray
    offsets: np.ndarray
    camera_ids: np.ndarray
    falloff: np.ndarray
    falloff_fitted: np.ndarray

    def shift(self, obs_image: np.ndarray, obs_camera: np.ndarray, radius2: np.ndarray) -> np.ndarray:
        """(M,) the drift of observations (image id, camera id, r²); 0 for unknown images / cameras."""
        return (_lookup(self.image_ids, self.offsets, obs_image)
                + falloff_value(_lookup(self.camera_ids, self.falloff, obs_camera), radius2))


def _lookup(ids: np.ndarray, values: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """values[i] (a scalar or a row) of each key's position in the sorted ``ids``; 0 for unknown keys."""
    keys = np.asarray(keys).reshape(-1)
    if len(ids) == 0:
        return np.zeros((len(keys), *values.shape[1:]))
    pos = np.clip(np.searchsorted(ids, keys), 0, len(ids) - 1)
    found = (ids[pos] == keys).reshape(-1, *([1] * (values.ndim - 1)))
    return np.where(found, values[pos], 0.0)


def falloff_value(coefficients: np.ndarray, radius2: np.ndarray) -> np.ndarray:
    """a1 r² + a2 r⁴ of (..., 2) coefficients (a1, a2) at r² ``radius2`` (broadcast)."""
    coefficients = np.asarray(coefficients, dtype=np.float64)
    r2 = np.asarray(radius2, dtype=np.float64)
    return coefficients[..., 0] * r2 + coefficients[..., 1] * r2 * r2


def fit_value_drift(samples: np.ndarray, obs_point: np.ndarray, obs_image: np.ndarray, num_points: int,
                    obs_camera: np.ndarray | None = None, radius2: np.ndarray | None = None,
                    iterations: int = 300, tolerance: float = 1e-6,
                    min_radius_spread: float = 0.05) -> ValueDrift:
    """The least-squares fit of :class:`ValueDrift` to the samples of the points.

    Block coordinate descent on the linear least squares (point values, image offsets, per-camera
    fall-off, each block in closed form; converges to the minimum), vectorised with bincount. Without
    ``radius2`` only the offsets are fitted.

    Args:
        samples: (M,) values (NaN left out).
        obs_point: (M,) point index 0..P−1; obs_image: (M,) image id of each sample.
        num_points: P.
        obs_camera: (M,) camera id of each sample (None: one camera); radius2: (M,) r² of each sample
            (:func:`falloff_radius2`; None: no fall-off term).
        iterations, tolerance: at most this many sweeps; stop when no unknown moves by more than
            ``tolerance`` times the spread of the samples.
        min_radius_spread: a camera's fall-off is fitted only when its samples' r², taken relative to
            their point's mean r², spread by at least this much (std); otherwise it stays 0.
    Returns:
        :class:`ValueDrift`.
    """
    v = np.asarray(samples, dtype=np.float64)
    keep = np.isfinite(v)
    v, p, im = v[keep], np.asarray(obs_point)[keep], np.asarray(obs_image)[keep]
    cam = np.zeros(len(v), dtype=np.int64) if obs_camera is None else np.asarray(obs_camera)[keep]
    ids, camera_ids = np.unique(im), np.unique(cam)
    col, cam_col = np.searchsorted(ids, im), np.searchsorted(camera_ids, cam)
    offsets = np.zeros(len(ids))
    falloff = np.zeros((len(camera_ids), 2))
    fitted = np.zeros(len(camera_ids), dtype=bool)
    if v.size == 0:
        return ValueDrift(ids, offsets, camera_ids, falloff, fitted)
    point_count = np.maximum(np.bincount(p, minlength=num_points), 1)
    image_count = np.maximum(np.bincount(col, minlength=len(ids)), 1)
    if radius2 is not None:
        r2 = np.asarray(radius2, dtype=np.float64)[keep]
        basis = np.column_stack([r2, r2 * r2])
        # only the r² variation within a track informs the fall-off (the point value absorbs the rest)
        within = r2 - (np.bincount(p, weights=r2, minlength=num_points) / point_count)[p]
        spread = np.sqrt(np.bincount(cam_col, weights=within ** 2, minlength=len(camera_ids))
                         / np.maximum(np.bincount(cam_col, minlength=len(camera_ids)), 1))
        fitted = spread >= min_radius_spread
        normal = np.stack([np.stack([np.bincount(cam_col, weights=basis[:, i] * basis[:, j],
                                                 minlength=len(camera_ids)) for j in range(2)], axis=-1)
                           for i in range(2)], axis=-2)  # (C, 2, 2)
        normal += 1e-9 * np.trace(normal, axis1=1, axis2=2)[:, None, None] * np.eye(2) + 1e-12 * np.eye(2)
    step_limit = tolerance * max(float(np.std(v)), 1e-12)
    radial = np.zeros(len(v))
    for _ in range(iterations):
        means = np.bincount(p, weights=v - offsets[col] - radial, minlength=num_points) / point_count
        new = np.bincount(col, weights=v - means[p] - radial, minlength=len(ids)) / image_count
        new -= new.mean()
        moved = float(np.max(np.abs(new - offsets)))
        offsets = new
        if radius2 is not None and fitted.any():
            residual = v - means[p] - offsets[col]
            rhs = np.stack([np.bincount(cam_col, weights=basis[:, i] * residual, minlength=len(camera_ids))
                            for i in range(2)], axis=-1)
            new_falloff = np.where(fitted[:, None], np.linalg.solve(normal, rhs[..., None])[..., 0], 0.0)
            moved = max(moved, float(np.max(np.abs(new_falloff - falloff))))
            falloff = new_falloff
            radial = falloff_value(falloff[cam_col], r2)
        if moved < step_limit:
            break
    return ValueDrift(ids, offsets, camera_ids, falloff, fitted)


@dataclass
class PointTemperatures:
    """Temperatures of the points of one reconstruction.

    Attributes:
        point3d_ids: (P,) point ids (order of :meth:`Reconstruction.to_arrays`).
        xyz: (P, 3) point positions.
        median, std, mad: (P,) per-point statistics of the samples, in ``unit``.
        count: (P,) number of samples (observations in a readable radiometric image).
        samples: (M,) the value at every observation (NaN where its image could not be read).
        obs_point: (M,) index into the P points of each observation.
        obs_image: (M,) image id of each observation.
        obs_xy: (M, 2) keypoint position of each observation (pixels).
        unit: unit of all values.
        images: image id -> file name of the images sampled.
        image_offsets: image id -> offset of its values (the raw-count drift of :class:`ValueDrift`).
        median_corrected, std_corrected: (P,) per-point median and std of the samples after removing the
            drift (per-image offsets and the camera's radial fall-off; the raw values stay in ``samples``
            / ``median``).
        drift: the fitted :class:`ValueDrift` (None: not fitted).
        obs_camera: (M,) camera id of each observation; obs_radius2: (M,) its r² (:func:`falloff_radius2`).
        image_cameras: image id -> camera id; image_sizes: image id -> (width, height) in pixels.
    """

    point3d_ids: np.ndarray
    xyz: np.ndarray
    median: np.ndarray
    std: np.ndarray
    mad: np.ndarray
    count: np.ndarray
    samples: np.ndarray
    obs_point: np.ndarray
    obs_image: np.ndarray
    obs_xy: np.ndarray
    unit: str
    images: dict[int, str]
    image_offsets: dict[int, float] = field(default_factory=dict)
    median_corrected: np.ndarray | None = None
    std_corrected: np.ndarray | None = None
    drift: ValueDrift | None = None
    obs_camera: np.ndarray | None = None
    obs_radius2: np.ndarray | None = None
    image_cameras: dict[int, int] = field(default_factory=dict)
    image_sizes: dict[int, tuple[int, int]] = field(default_factory=dict)

    def drift_of(self, obs_xy: np.ndarray | None = None) -> np.ndarray:
        """(M,) the fitted drift of every observation (at ``obs_xy`` instead of the keypoints when given,
        e.g. random pixels of the same images); zeros when no drift was fitted."""
        if self.drift is None:
            return np.zeros(len(self.samples))
        radius2 = self.obs_radius2 if obs_xy is None else self._radius2(obs_xy)
        return self.drift.shift(self.obs_image, self.obs_camera, radius2)

    def _radius2(self, obs_xy: np.ndarray) -> np.ndarray:
        out = np.zeros(len(obs_xy))
        for image_id in np.unique(self.obs_image):
            sel = self.obs_image == image_id
            width, height = self.image_sizes[int(image_id)]
            out[sel] = falloff_radius2(obs_xy[sel], width, height)
        return out


Reader = Callable[[Path], RadiometricImage]


def point_temperatures(reconstruction: Reconstruction, image_dir: str | os.PathLike,
                       calibration: RadiometricCalibration | None = None,
                       reader: Reader | None = None) -> PointTemperatures:
    """Sample every observation of every 3D point in its radiometric image (bilinear, COLMAP pixel
    convention) and reduce per point (:func:`robust_point_statistics`).

    One image is read at a time (a loop over images, the observations of each sampled in one batch).

    Args:
        reconstruction: the model (registered images, points with tracks).
        image_dir: the folder of the original image files (``image.name`` relative to it).
        calibration: raw-count conversion (None: raw values, unit "counts").
        reader: path -> :class:`RadiometricImage` (default :func:`read_radiometric` with
            ``calibration``); for tests or other containers.
    Returns:
        :class:`PointTemperatures`.
    Raises:
        ValueError: the images hold values of different units.
    """
    reader = reader or (lambda path: read_radiometric(path, calibration))
    arrays = reconstruction.to_arrays()
    samples = np.full(len(arrays.observations), np.nan)
    obs_image_id = arrays.image_ids[arrays.obs_image] if len(arrays.obs_image) else np.zeros(0, dtype=np.int64)
    units: dict[str, str] = {}
    names = {}
    for k, image_id in enumerate(arrays.image_ids):
        sel = np.flatnonzero(arrays.obs_image == k)
        name = reconstruction.images[int(image_id)].name
        names[int(image_id)] = name
        if sel.size == 0:
            continue
        try:
            image = reader(Path(image_dir) / name)
        except (OSError, ValueError) as err:
            logger.warning("no temperatures from %s: %s", name, err)
            continue
        units.setdefault(image.unit, name)
        samples[sel] = sample_bilinear(image.values, arrays.observations[sel])
    if len(units) > 1:
        raise ValueError("the images hold values of different units: " +
                         "; ".join(f"{unit!r} (e.g. {name})" for unit, name in units.items()))
    stats = robust_point_statistics(samples, arrays.obs_point, len(arrays.points))
    image_cameras = {int(i): int(reconstruction.images[int(i)].camera_id) for i in arrays.image_ids}
    sizes = {i: (reconstruction.cameras[c].width, reconstruction.cameras[c].height) for i, c in image_cameras.items()}
    camera_of = np.array([image_cameras[int(i)] for i in arrays.image_ids], dtype=np.int64)
    obs_camera = camera_of[arrays.obs_image] if len(arrays.obs_image) else np.zeros(0, dtype=np.int64)
    radius2 = np.zeros(len(samples))
    for k, image_id in enumerate(arrays.image_ids):
        sel = arrays.obs_image == k
        radius2[sel] = falloff_radius2(arrays.observations[sel], *sizes[int(image_id)])
    drift = fit_value_drift(samples, arrays.obs_point, obs_image_id, len(arrays.points), obs_camera, radius2)
    by_image = dict(zip(drift.image_ids.tolist(), drift.offsets.tolist(), strict=True))
    shift = drift.shift(obs_image_id, obs_camera, radius2)
    corrected = robust_point_statistics(samples - shift, arrays.obs_point, len(arrays.points))
    return PointTemperatures(arrays.point3d_ids, arrays.points, stats["median"], stats["std"], stats["mad"],
                             stats["count"], samples, arrays.obs_point, obs_image_id, arrays.observations,
                             next(iter(units), "counts"), names, by_image, corrected["median"], corrected["std"],
                             drift, obs_camera, radius2, image_cameras, sizes)


def colour_map(values: np.ndarray, lo: float | None = None, hi: float | None = None,
               colormap: int = cv2.COLORMAP_INFERNO) -> np.ndarray:
    """RGB colours of scalar values through an OpenCV colour map (inferno by default).

    Args:
        values: (P,) values; NaN gets mid grey.
        lo, hi: the values mapped to the ends of the map (default: the 2nd and 98th percentiles).
        colormap: an OpenCV ``COLORMAP_*`` id.
    Returns:
        (P, 3) uint8 RGB.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    finite = np.isfinite(v)
    out = np.full((len(v), 3), 128, dtype=np.uint8)
    if not finite.any():
        return out
    if lo is None or hi is None:
        p_lo, p_hi = np.percentile(v[finite], [2.0, 98.0])
        lo = p_lo if lo is None else lo
        hi = p_hi if hi is None else hi
    scale = 255.0 / (hi - lo) if hi > lo else 0.0
    levels = np.round(np.clip((v[finite] - lo) * scale, 0, 255)).astype(np.uint8)
    bgr = cv2.applyColorMap(levels.reshape(-1, 1), colormap).reshape(-1, 3)
    out[finite] = bgr[:, ::-1]
    return out


def write_thermal_ply(path: str | os.PathLike, temperatures: PointTemperatures) -> None:
    """The points as PLY with a colour-mapped RGB (of the median) and the scalar fields
    ``temperature`` (median), ``temperature_std``, ``temperature_mad`` (float, in the unit named in
    the header comment), ``temperature_count`` (int) and, when the per-image offsets were estimated,
    ``temperature_offset_corrected`` (the median after removing the drift, :class:`ValueDrift`;
    ``temperature`` stays the measured value). Points without a sample are written with NaN statistics and count 0."""
    from photogram.io.ply import write_ply

    t = temperatures
    extra = {"temperature": t.median.astype(np.float32), "temperature_std": t.std.astype(np.float32),
             "temperature_mad": t.mad.astype(np.float32), "temperature_count": t.count.astype(np.int32)}
    if t.median_corrected is not None:
        extra["temperature_offset_corrected"] = t.median_corrected.astype(np.float32)
    write_ply(path, t.xyz.reshape(-1, 3), colour_map(t.median), extra=extra,
              comments=[f"temperature unit: {t.unit}",
                        "temperature = median over the point's observations (bilinear samples of the radiometric "
                        "images); temperature_std, temperature_mad: spread across views",
                        "temperature_offset_corrected = the median after removing the drift (per-image offsets of "
                        "the raw values and the camera's radial fall-off, fitted to the shared points)"])
