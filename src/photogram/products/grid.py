"""The ground grid of the aerial rasters: north-up cells of ``gsd`` metres in a projected CRS.

Cell (row r, column c) covers easting ``[x0 + c·gsd, x0 + (c+1)·gsd)`` and northing
``(y1 − (r+1)·gsd, y1 − r·gsd]``; its centre is at ``(x0 + (c + ½)·gsd, y1 − (r + ½)·gsd)``, the same
half-cell convention as photogram's pixels (centre of the top-left pixel at (0.5, 0.5)) and GDAL's
"area" rasters, whose affine transform is ``(gsd, 0, x0, 0, −gsd, y1)`` (:meth:`GroundGrid.transform`).

:class:`GridToWorld` maps cells (with a height) to the model's world frame: the exact transform
(pyproj, :meth:`photogram.products.source.GeoreferencedModel.world_from_crs`) evaluated on a coarse
lattice at two heights and interpolated (bilinear in the plane, linear in height). The map is smooth on
a scale of the Earth's radius, so on a lattice of ``step`` cells the interpolation error is below
``(step·gsd)² / (8 R)`` (R the Earth's radius: under a micrometre for 2 m lattice cells), against
seconds per million points for the exact call.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["GridToWorld", "GroundGrid"]


@dataclass(frozen=True)
class GroundGrid:
    """A north-up raster grid.

    Attributes:
        x0: easting of the west edge (metres).
        y1: northing of the north edge (metres).
        gsd: cell size (metres).
        width, height: columns and rows.
        epsg: EPSG code of the projected CRS.
    """

    x0: float
    y1: float
    gsd: float
    width: int
    height: int
    epsg: int

    def __post_init__(self) -> None:
        if not (math.isfinite(self.gsd) and self.gsd > 0):
            raise ValueError(f"ground grid: the GSD must be a positive number of metres, got {self.gsd!r}")
        if self.width < 1 or self.height < 1:
            raise ValueError(f"ground grid: empty grid {self.width}x{self.height}")

    @classmethod
    def covering(cls, lo: np.ndarray, hi: np.ndarray, gsd: float, epsg: int, margin: float = 0.0) -> GroundGrid:
        """The grid of cells ``gsd`` wide, edges on multiples of ``gsd``, covering the easting/northing
        box ``[lo, hi]`` (each (2,) metres) widened by ``margin`` metres."""
        lo = np.floor((np.asarray(lo, dtype=np.float64)[:2] - margin) / gsd) * gsd
        hi = np.ceil((np.asarray(hi, dtype=np.float64)[:2] + margin) / gsd) * gsd
        width, height = (max(1, round(v)) for v in (hi - lo) / gsd)
        return cls(float(lo[0]), float(hi[1]), float(gsd), int(width), int(height), int(epsg))

    @property
    def shape(self) -> tuple[int, int]:
        return self.height, self.width

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(west, south, east, north) metres."""
        return self.x0, self.y1 - self.height * self.gsd, self.x0 + self.width * self.gsd, self.y1

    def transform(self):
        """The rasterio (GDAL) affine transform of the grid."""
        from rasterio.transform import Affine

        return Affine(self.gsd, 0.0, self.x0, 0.0, -self.gsd, self.y1)

    def centres(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(easting, northing) metres of the centres of cells (rows, cols) (arrays of any one shape)."""
        return (self.x0 + (np.asarray(cols, dtype=np.float64) + 0.5) * self.gsd,
                self.y1 - (np.asarray(rows, dtype=np.float64) + 0.5) * self.gsd)

    def fractional(self, east: np.ndarray, north: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Continuous (row, col) of points: cell (r, c) spans [r, r+1) x [c, c+1)."""
        return ((self.y1 - np.asarray(north, dtype=np.float64)) / self.gsd,
                (np.asarray(east, dtype=np.float64) - self.x0) / self.gsd)

    def index(self, east: np.ndarray, north: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, cols, inside): the cells holding the points, and which points fall in the grid."""
        r, c = self.fractional(east, north)
        rows, cols = np.floor(r).astype(np.int64), np.floor(c).astype(np.int64)
        inside = (rows >= 0) & (rows < self.height) & (cols >= 0) & (cols < self.width)
        return rows, cols, inside


class GridToWorld:
    """World points of grid cells with heights, interpolated from an exact lattice (module docstring).

    Args:
        grid: the raster grid.
        world_from_crs: the exact map, (N, 3) easting, northing, height -> (N, 3) world points.
        height_range: (low, high) metres; heights outside are extrapolated linearly (still exact to
            the same order: the map is affine in height to well below a millimetre over kilometres).
        step: lattice spacing in cells.
    """

    def __init__(self, grid: GroundGrid, world_from_crs: Callable[[np.ndarray], np.ndarray],
                 height_range: tuple[float, float], step: int = 32) -> None:
        self.grid = grid
        self.step = int(step)
        lo, hi = float(height_range[0]), float(height_range[1])
        self.h0, self.h1 = lo, hi if hi > lo + 1.0 else lo + 1.0
        rows = np.arange(0, grid.height + self.step, self.step, dtype=np.float64)
        cols = np.arange(0, grid.width + self.step, self.step, dtype=np.float64)
        rr, cc = np.meshgrid(rows, cols, indexing="ij")
        east, north = grid.x0 + cc * grid.gsd, grid.y1 - rr * grid.gsd  # lattice nodes at cell corners
        flat = np.column_stack([east.ravel(), north.ravel()])
        n = len(flat)
        world = world_from_crs(np.vstack([np.column_stack([flat, np.full(n, self.h0)]),
                                          np.column_stack([flat, np.full(n, self.h1)])]))
        self.low = world[:n].reshape(len(rows), len(cols), 3)
        self.high = world[n:].reshape(len(rows), len(cols), 3)

    def __call__(self, rows: np.ndarray, cols: np.ndarray, heights: np.ndarray) -> np.ndarray:
        """(N, 3) world points of the centres of cells (rows, cols) (N,) at (N,) heights (metres)."""
        r = (np.asarray(rows, dtype=np.float64).ravel() + 0.5) / self.step
        c = (np.asarray(cols, dtype=np.float64).ravel() + 0.5) / self.step
        i = np.clip(np.floor(r).astype(np.int64), 0, self.low.shape[0] - 2)
        j = np.clip(np.floor(c).astype(np.int64), 0, self.low.shape[1] - 2)
        fr, fc = (r - i)[:, None], (c - j)[:, None]

        def bilinear(a: np.ndarray) -> np.ndarray:
            return ((1 - fr) * ((1 - fc) * a[i, j] + fc * a[i, j + 1])
                    + fr * ((1 - fc) * a[i + 1, j] + fc * a[i + 1, j + 1]))

        t = ((np.asarray(heights, dtype=np.float64).ravel() - self.h0) / (self.h1 - self.h0))[:, None]
        return (1 - t) * bilinear(self.low) + t * bilinear(self.high)
