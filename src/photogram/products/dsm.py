"""The digital surface model (DSM): the top surface of a point cloud on a north-up ground grid.

Steps of :func:`make_dsm` (points in a projected CRS: easting, northing, height in metres):

1. Grid: the cells of ``gsd`` metres covering the points (their 0.05–99.95 % range, so a few stray far
   points do not stretch it), coarsened when it would exceed ``max_cells``.
2. Outliers, in two scales: a point farther than ``max(outlier_m, 4 · 1.4826 · MAD)`` from the median
   height of its coarse block (about 4 point spacings wide; the MAD keeps slopes) that hardly any other
   point of the block comes within ``outlier_m`` of (isolated: a roof filling part of a block is kept)
   is dropped, then a point farther than ``outlier_m`` from its cell's ``quantile`` order statistic
   (noise spikes, and on an edge the other surface: a cell keeps the roof, not a mix of roof and ground).
3. Per-cell height: the ``quantile`` of the remaining heights (0.75 by default: a robust maximum, the
   top surface of roofs and canopy without its noisiest points; 0.5 is the median).
4. Spikes: a cell whose height no more than one of its (at least four) valid 8-neighbours comes within
   ``outlier_m`` of is removed (an isolated peak or pit; edges and corners of roofs keep their support),
   twice.
5. Holes within ``fill_distance_m`` of a valid cell are filled by push-pull interpolation (a normalised
   Gaussian pyramid: Gortler et al., "The Lumigraph", SIGGRAPH 1996, §3.3 — a smooth inverse-distance-like
   fill); farther cells stay nodata.

Heights are those of the input: ellipsoidal (WGS84) for a GPS workspace converted through
:meth:`photogram.geo.LocalFrame.utm_from_enu` — as ellipsoidal as the EXIF GPS altitudes were.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from photogram.products.grid import GroundGrid

__all__ = ["NODATA", "DSMOptions", "SurfaceModel", "dsm_grid", "fill_holes", "make_dsm", "point_spacing",
           "rasterize_points", "remove_spikes", "write_dsm"]

logger = logging.getLogger(__name__)

#: The nodata value written in the DSM GeoTIFF (NaN in memory).
NODATA = -9999.0


@dataclass(frozen=True)
class DSMOptions:
    """Options of :func:`make_dsm` (see the module docstring).

    Attributes:
        quantile: per-cell height quantile in [0, 1] (0.75: robust maximum; 0.5: median).
        outlier_m: outlier and spike threshold (metres); None: ``max(0.5, 5 · gsd)``.
        fill_distance_m: holes up to this far from a valid cell are filled (metres); None:
            ``max(2, 20 · gsd, 4 · point spacing)``.
        max_cells: the GSD is coarsened (with a warning) so the grid has at most this many cells.
        margin_m: the grid extends this far beyond the points.
    """

    quantile: float = 0.75
    outlier_m: float | None = None
    fill_distance_m: float | None = None
    max_cells: int = 60_000_000
    margin_m: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.quantile <= 1.0:
            raise ValueError(f"DSM quantile must be in [0, 1], got {self.quantile}")


@dataclass
class SurfaceModel:
    """A DSM.

    Attributes:
        heights: (H, W) float32 heights (metres), NaN = nodata.
        grid: its ground grid.
        counts: (H, W) int32 points that made each cell (0: filled or nodata).
        filled: (H, W) bool cells filled by interpolation.
        stats: what was done (points used and rejected, spikes, filled cells, thresholds).
    """

    heights: np.ndarray
    grid: GroundGrid
    counts: np.ndarray
    filled: np.ndarray
    stats: dict = field(default_factory=dict)

    def valid(self) -> np.ndarray:
        """(H, W) bool cells with a height."""
        return np.isfinite(self.heights)


def point_spacing(east_north: np.ndarray) -> float:
    """Mean horizontal spacing (metres) of (N, 2+) points: sqrt(occupied area / N), the area counted
    in cells twice the spacing wide (three refinements from the bounding box)."""
    p = np.asarray(east_north, dtype=np.float64)[:, :2]
    n = len(p)
    if n < 2:
        return float("nan")
    if n > 200_000:  # a regular subsample is as sparse by sqrt(n / m)
        step = n // 100_000
        return point_spacing(p[::step]) * math.sqrt(len(p[::step]) / n)
    lo, hi = p.min(axis=0), p.max(axis=0)
    spacing = math.sqrt(max(float(np.prod(np.maximum(hi - lo, 1e-6))), 1e-12) / n)
    for _ in range(3):
        cell = 2.0 * spacing
        keys = np.floor((p - lo) / cell).astype(np.int64)
        flat = np.sort(keys[:, 0] * (int(keys[:, 1].max()) + 1) + keys[:, 1])
        occupied = 1 + int(np.count_nonzero(flat[1:] != flat[:-1]))
        spacing = math.sqrt(occupied * cell * cell / n)
    return spacing


def _groups(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(starts, counts) of the runs of equal values in a sorted key array."""
    if not len(keys):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    return starts, np.diff(np.r_[starts, len(keys)])


def _order(keys: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The permutation sorting by (integer key, value): ``np.lexsort((values, keys))``, done as one
    float64 argsort of ``key · span + value`` when that resolves the values to 1e-6 of their unit."""
    if not len(keys):
        return np.zeros(0, dtype=np.int64)
    lo, span = float(values.min()), float(np.ptp(values)) + 1.0
    if np.spacing(float(keys.max()) * span + span) < 1e-6:
        return np.argsort(keys * span + (values - lo))
    return np.lexsort((values, keys))


def _sorted_median(values: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per-group medians of values sorted within each group."""
    return 0.5 * (values[starts + (counts - 1) // 2] + values[starts + counts // 2])


def _block_filter(east: np.ndarray, north: np.ndarray, h: np.ndarray, block: float, threshold: float) -> np.ndarray:
    """(N,) bool: False for the isolated outliers of each ``block``-wide square: points farther than
    ``max(threshold, 4 · 1.4826 · MAD)`` from the block's median height that at most
    ``max(2, 5 %)`` of the block's points come within ``threshold`` of (so the points of a roof or
    a tree that fills part of a block keep each other)."""
    bx = np.floor((east - east.min()) / block).astype(np.int64)
    by = np.floor((north - north.min()) / block).astype(np.int64)
    key = bx * (int(by.max()) + 1) + by
    lo = float(h.min())
    span = float(np.ptp(h)) + 2.0 * threshold + 1.0  # blocks apart by more than any height difference
    composite = key * span + (h - lo)
    order = np.argsort(composite)
    ks, hs, cs = key[order], h[order], composite[order]
    starts, counts = _groups(ks)
    size = np.repeat(counts, counts)
    med = np.repeat(_sorted_median(hs, starts, counts), counts)
    dev = np.abs(hs - med)
    dev_order = _order(ks, dev)  # the MAD: median of the sorted deviations per block
    mad = np.repeat(_sorted_median(dev[dev_order], starts, counts), counts)
    support = np.searchsorted(cs, cs + threshold, "right") - np.searchsorted(cs, cs - threshold, "left") - 1
    outlier = (dev > np.maximum(threshold, 4.0 * 1.4826 * mad)) & (support <= np.maximum(2, 0.05 * size))
    keep = np.empty(len(h), dtype=bool)
    keep[order] = ~outlier
    return keep


def rasterize_points(points: np.ndarray, grid: GroundGrid, quantile: float = 0.75,
                     outlier_m: float = 0.5) -> tuple[np.ndarray, np.ndarray, int]:
    """Per-cell robust heights of points (steps 2b and 3 of the module docstring).

    Args:
        points: (N, 3) easting, northing, height (metres, the grid's CRS).
        grid: the cells.
        quantile: per-cell height quantile (linear interpolation between order statistics).
        outlier_m: points farther than this from their cell's ``quantile`` order statistic are dropped
            first (on an edge the cell keeps one surface: the upper one for quantiles above ½).
    Returns:
        ((H, W) float32 heights, NaN where no point; (H, W) int32 points used per cell; points dropped).
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    rows, cols, inside = grid.index(p[:, 0], p[:, 1])
    inside &= np.isfinite(p[:, 2])
    cell = rows[inside] * grid.width + cols[inside]
    h = p[inside, 2]
    order = _order(cell, h)
    cs, hs = cell[order], h[order]
    starts, counts = _groups(cs)
    reference = np.repeat(hs[starts + np.round(quantile * (counts - 1)).astype(np.int64)], counts)
    keep = np.abs(hs - reference) <= outlier_m
    cs, hs = cs[keep], hs[keep]  # still sorted by (cell, height)
    starts, counts = _groups(cs)
    pos = starts + quantile * (counts - 1)
    lo = np.floor(pos).astype(np.int64)
    hi = np.minimum(lo + 1, starts + counts - 1)
    value = hs[lo] + (pos - lo) * (hs[hi] - hs[lo])
    heights = np.full(grid.height * grid.width, np.nan, dtype=np.float32)
    num = np.zeros(grid.height * grid.width, dtype=np.int32)
    heights[cs[starts]] = value
    num[cs[starts]] = counts
    return heights.reshape(grid.shape), num.reshape(grid.shape), int((~keep).sum())


_NEIGHBOURS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


def remove_spikes(heights: np.ndarray, threshold: float, passes: int = 2, min_neighbours: int = 4
                  ) -> tuple[np.ndarray, int]:
    """Remove isolated peaks and pits: a cell with at least ``min_neighbours`` valid 8-neighbours of
    which at most one lies within ``threshold`` metres of it (step 4 of the module docstring).

    Args:
        heights: (H, W) float heights, NaN = nodata (not changed).
        threshold: metres.
        passes: repetitions (a second pass catches what the first one uncovered).
        min_neighbours: cells with fewer valid neighbours (borders of the data) are kept.
    Returns:
        (the filtered copy, cells removed).
    """
    z = np.array(heights, dtype=np.float32, copy=True)
    removed = 0
    for _ in range(passes):
        padded = np.pad(z, 1, constant_values=np.nan)
        valid_n = np.zeros(z.shape, dtype=np.int8)
        support = np.zeros(z.shape, dtype=np.int8)
        h, w = z.shape
        for dr, dc in _NEIGHBOURS:
            nb = padded[1 + dr:1 + dr + h, 1 + dc:1 + dc + w]
            ok = np.isfinite(nb)
            valid_n += ok
            with np.errstate(invalid="ignore"):
                support += ok & (np.abs(nb - z) <= threshold)
        spikes = np.isfinite(z) & (valid_n >= min_neighbours) & (support <= 1)
        count = int(spikes.sum())
        if not count:
            break
        z[spikes] = np.nan
        removed += count
    return z, removed


def _push_pull(values: np.ndarray, valid: np.ndarray, levels: int) -> np.ndarray:
    """(H, W) float32: ``values`` where valid, elsewhere a smooth fill from the valid cells (a
    normalised Gaussian pyramid: reduce (v·m, m), then expand into the cells of small weight)."""
    m = valid.astype(np.float32)
    stack = [(np.where(valid, values, 0.0).astype(np.float32), m)]
    for _ in range(levels):
        v, w = stack[-1]
        if min(w.shape) < 2:
            break
        stack.append((cv2.pyrDown(v), cv2.pyrDown(w)))
    filled = stack[-1][0] / np.maximum(stack[-1][1], 1e-12)
    for v, w in reversed(stack[:-1]):
        up = cv2.pyrUp(filled, dstsize=(v.shape[1], v.shape[0]))
        own = v / np.maximum(w, 1e-12)
        alpha = np.clip(w, 0.0, 1.0)
        filled = alpha * own + (1.0 - alpha) * up
    return np.where(valid, values, filled).astype(np.float32)


def _median_fill(z: np.ndarray, passes: int = 2, min_valid: int = 4) -> np.ndarray:
    """Fill the nodata cells with at least ``min_valid`` valid 8-neighbours by their median (in place;
    the single empty cells of a sparse sampling, edges kept sharp: the median takes the majority side)."""
    h, w = z.shape
    for _ in range(passes):
        padded = np.pad(z, 1, constant_values=np.nan)
        valid_n = np.zeros(z.shape, dtype=np.int8)
        for dr, dc in _NEIGHBOURS:
            valid_n += np.isfinite(padded[1 + dr:1 + dr + h, 1 + dc:1 + dc + w])
        rows, cols = np.nonzero(~np.isfinite(z) & (valid_n >= min_valid))
        if not len(rows):
            break
        gathered = np.stack([padded[rows + 1 + dr, cols + 1 + dc] for dr, dc in _NEIGHBOURS])
        z[rows, cols] = np.nanmedian(gathered, axis=0)
    return z


def fill_holes(heights: np.ndarray, max_cells: float) -> tuple[np.ndarray, np.ndarray]:
    """Fill the nodata cells within ``max_cells`` cells of a valid one (step 5 of the module docstring).

    Args:
        heights: (H, W) float heights, NaN = nodata.
        max_cells: the largest distance (cells, Euclidean) to the nearest valid cell that is filled
            (``math.inf``: all).
    Returns:
        ((H, W) float32 filled copy, (H, W) bool cells filled).
    """
    from scipy.ndimage import distance_transform_edt

    original = np.isfinite(np.asarray(heights))
    none = np.zeros(original.shape, dtype=bool)
    if original.all() or not original.any() or max_cells <= 0:
        return np.array(heights, dtype=np.float32, copy=True), none
    z = _median_fill(np.array(heights, dtype=np.float32, copy=True))
    valid = np.isfinite(z)
    if valid.all():
        return z, ~original
    dist = distance_transform_edt(~valid)
    target = ~valid & (dist <= max_cells)
    if not target.any():
        return z, valid & ~original
    max_cells = min(float(max_cells), float(math.hypot(*z.shape)))  # inf: every cell
    rows, cols = np.nonzero(target | valid)
    pad = math.ceil(max_cells) + 2
    r0, r1 = max(int(rows.min()) - pad, 0), min(int(rows.max()) + pad + 1, z.shape[0])
    c0, c1 = max(int(cols.min()) - pad, 0), min(int(cols.max()) + pad + 1, z.shape[1])
    base = float(np.median(z[valid]))
    window = z[r0:r1, c0:c1] - base
    levels = math.ceil(math.log2(max(max_cells, 1.0))) + 2
    filled = _push_pull(np.nan_to_num(window), valid[r0:r1, c0:c1], levels) + base
    out = z.copy()
    sub = target[r0:r1, c0:c1]
    out[r0:r1, c0:c1][sub] = filled[sub]
    return out, (valid & ~original) | target


def dsm_grid(points: np.ndarray, gsd: float, epsg: int, max_cells: int = 60_000_000,
             margin_m: float = 0.0, include: np.ndarray | None = None) -> GroundGrid:
    """The grid covering (N, 3+) points (0.05–99.95 % of their range; step 1 of the module docstring)
    and the (M, 2+) easting/northing positions ``include`` (e.g. the images' ground footprints)."""
    p = np.asarray(points, dtype=np.float64)
    lo = np.percentile(p[:, :2], 0.05, axis=0) if len(p) > 2000 else p[:, :2].min(axis=0)
    hi = np.percentile(p[:, :2], 99.95, axis=0) if len(p) > 2000 else p[:, :2].max(axis=0)
    if include is not None and len(include):
        extra = np.asarray(include, dtype=np.float64)[:, :2]
        lo, hi = np.minimum(lo, extra.min(axis=0)), np.maximum(hi, extra.max(axis=0))
    area = float(np.prod(np.maximum(hi - lo + 2 * margin_m, gsd)))
    if area / (gsd * gsd) > max_cells:
        coarser = math.sqrt(area / max_cells)
        logger.warning("DSM: %.3g m cells over %.0f x %.0f m would make %.0f M cells (more than %d M): using %.3g m",
                       gsd, hi[0] - lo[0], hi[1] - lo[1], area / gsd / gsd / 1e6, max_cells // 1_000_000, coarser)
        gsd = float(coarser)
    return GroundGrid.covering(lo, hi, gsd, epsg, margin_m)


def make_dsm(points: np.ndarray, gsd: float, epsg: int, options: DSMOptions | None = None,
             grid: GroundGrid | None = None) -> SurfaceModel:
    """The DSM of a point cloud (the module docstring's steps).

    Args:
        points: (N, 3) easting, northing, height (metres) in the CRS ``epsg``.
        gsd: cell size (metres).
        epsg: the points' projected CRS.
        options: thresholds.
        grid: the grid to use (default: :func:`dsm_grid` of the points).
    Returns:
        the :class:`SurfaceModel`.
    Raises:
        ValueError: no finite point, or none inside the grid.
    """
    options = options or DSMOptions()
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if not len(p):
        raise ValueError("DSM: no point with finite coordinates")
    grid = grid or dsm_grid(p, gsd, epsg, options.max_cells, options.margin_m)
    gsd = grid.gsd
    outlier = options.outlier_m if options.outlier_m is not None else max(0.5, 5.0 * gsd)
    spacing = point_spacing(p)
    block = max(4.0 * spacing, 4.0 * gsd) if math.isfinite(spacing) else 4.0 * gsd
    keep = _block_filter(p[:, 0], p[:, 1], p[:, 2], block, outlier) if len(p) > 8 else np.ones(len(p), dtype=bool)
    heights, counts, dropped = rasterize_points(p[keep], grid, options.quantile, outlier)
    if not np.isfinite(heights).any():
        raise ValueError(f"DSM: no point falls inside the {grid.width}x{grid.height} grid")
    heights, spikes = remove_spikes(heights, outlier)
    counts[~np.isfinite(heights)] = 0
    fill_m = options.fill_distance_m if options.fill_distance_m is not None else \
        max(2.0, 20.0 * gsd, 4.0 * spacing if math.isfinite(spacing) else 0.0)
    heights, filled = fill_holes(heights, fill_m / gsd)
    stats = {"points": len(p), "points_rejected_block": int((~keep).sum()), "points_rejected_cell": dropped,
             "point_spacing_m": float(spacing), "gsd_m": float(gsd), "outlier_threshold_m": float(outlier),
             "quantile": float(options.quantile), "spikes_removed": spikes, "fill_distance_m": float(fill_m),
             "cells": int(heights.size), "cells_from_points": int((counts > 0).sum()),
             "cells_filled": int(filled.sum()), "cells_nodata": int((~np.isfinite(heights)).sum())}
    return SurfaceModel(heights, grid, counts, filled, stats)


def write_dsm(path: str | Path, dsm: SurfaceModel, tags: dict | None = None) -> Path:
    """Write the DSM as a float32 GeoTIFF (nodata :data:`NODATA`, tiled, DEFLATE, overviews; atomic)."""
    from photogram.products.geotiff import geotiff_writer

    data = np.where(np.isfinite(dsm.heights), dsm.heights, NODATA).astype(np.float32)
    all_tags = {"PRODUCT": "DSM (digital surface model)", "HEIGHTS": "ellipsoidal heights above the WGS84 ellipsoid "
                "(metres), as the GPS altitudes given", "VERTICAL_DATUM": "WGS84 ellipsoid (EPSG:4979 heights)",
                "UNITS": "metre", "GSD_M": f"{dsm.grid.gsd:.6g}", "SOFTWARE": "photogram",
                **{f"DSM_{k.upper()}": v for k, v in dsm.stats.items()}, **(tags or {})}
    with geotiff_writer(path, dsm.grid, 1, "float32", nodata=NODATA, tags=all_tags,
                        descriptions=["height above the WGS84 ellipsoid (m)"], units="metre") as ds:
        ds.write(data, 1)
    return Path(path)
