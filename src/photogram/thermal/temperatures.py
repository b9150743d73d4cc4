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
    "colour_map",
    "per_image_offsets",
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


def per_image_offsets(samples: np.ndarray, obs_point: np.ndarray, obs_image: np.ndarray, num_points: int,
                      iterations: int = 100, tolerance: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Per-image offsets of the values: the least-squares fit of v_obs = m_point + o_image.

    Raw counts of a microbolometer drift with the camera's own temperature and jump at each shutter
    (non-uniformity) correction, so the same surface gives different counts in images taken minutes
    apart; the offsets o_image measure that drift (gauge: mean offset 0). Solved by alternating the
    two closed-form updates (block coordinate descent on the linear least squares; converges to its
    minimum), vectorised with bincount.

    Args:
        samples: (M,) values (NaN left out).
        obs_point: (M,) point index 0..P−1; obs_image: (M,) image id of each sample.
        num_points: P.
        iterations, tolerance: at most this many sweeps; stop when no offset moves by more than
            ``tolerance`` times the spread of the samples.
    Returns:
        (image ids (I,), offsets (I,)) in the unit of the samples.
    """
    v = np.asarray(samples, dtype=np.float64)
    keep = np.isfinite(v)
    v, p, im = v[keep], np.asarray(obs_point)[keep], np.asarray(obs_image)[keep]
    ids = np.unique(im)
    col = np.searchsorted(ids, im)
    offsets = np.zeros(len(ids))
    if v.size == 0:
        return ids, offsets
    point_count = np.maximum(np.bincount(p, minlength=num_points), 1)
    image_count = np.maximum(np.bincount(col, minlength=len(ids)), 1)
    step_limit = tolerance * max(float(np.std(v)), 1e-12)
    for _ in range(iterations):
        means = np.bincount(p, weights=v - offsets[col], minlength=num_points) / point_count
        new = np.bincount(col, weights=v - means[p], minlength=len(ids)) / image_count
        new -= new.mean()
        moved = float(np.max(np.abs(new - offsets)))
        offsets = new
        if moved < step_limit:
            break
    return ids, offsets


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
        image_offsets: image id -> offset of its values (:func:`per_image_offsets`, the raw-count drift).
        median_corrected, std_corrected: (P,) per-point median and std of the samples after removing the
            per-image offsets (the raw values stay in ``samples`` / ``median``).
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
    ids, offsets = per_image_offsets(samples, arrays.obs_point, obs_image_id, len(arrays.points))
    by_image = dict(zip(ids.tolist(), offsets.tolist(), strict=True))
    shift = np.array([by_image.get(int(i), 0.0) for i in obs_image_id]) if len(obs_image_id) else np.zeros(0)
    corrected = robust_point_statistics(samples - shift, arrays.obs_point, len(arrays.points))
    return PointTemperatures(arrays.point3d_ids, arrays.points, stats["median"], stats["std"], stats["mad"],
                             stats["count"], samples, arrays.obs_point, obs_image_id, arrays.observations,
                             next(iter(units), "counts"), names, by_image, corrected["median"], corrected["std"])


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
    ``temperature_offset_corrected`` (the median after removing them; ``temperature`` stays the
    measured value). Points without a sample are written with NaN statistics and count 0."""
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
                        "temperature_offset_corrected = the median after removing per-image offsets (drift of the "
                        "raw values between images, fitted to the shared points)"])
