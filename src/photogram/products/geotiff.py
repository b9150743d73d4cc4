"""GeoTIFF rasters of the ground grid: tiled, DEFLATE-compressed, with internal overviews, written atomically.

:func:`geotiff_writer` opens a temporary file beside the target (``.NAME.<random>.tmp.tif``), lets the
caller write whole bands or windows (``dataset.write(array, window=...)``), builds the internal
overviews (factors 2, 4, … down to about 256 pixels, averaged: GDAL's ``BuildOverviews``, which skips
nodata and, for RGBA, masked pixels) and renames the file over the target only when everything
succeeded: a failure leaves the target as it was (absent, or the previous product).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from photogram.products.grid import GroundGrid

__all__ = ["check_writable_folder", "geotiff_writer", "overview_factors"]


def overview_factors(width: int, height: int, smallest: int = 256) -> list[int]:
    """Overview decimation factors 2, 4, 8, … while the overview's longest side stays >= ``smallest``
    (at least one level for rasters larger than ``smallest``)."""
    factors, f = [], 2
    while max(width, height) / f >= smallest:
        factors.append(f)
        f *= 2
    if not factors and max(width, height) > smallest // 2:
        factors = [2]
    return factors


def check_writable_folder(folder: str | Path) -> Path:
    """Create ``folder`` if needed and check that files can be written there.

    Raises:
        NotADirectoryError: it is a file. PermissionError: it cannot be created or is not writable.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"{folder}: is a file, not a folder for the products")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except PermissionError as err:
        raise PermissionError(f"{folder}: cannot create the output folder ({err.strerror})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(f"{folder}: the output folder is not writable")
    return folder


@contextlib.contextmanager
def geotiff_writer(path: str | Path, grid: GroundGrid, count: int, dtype: str, *, nodata: float | None = None,
                   tags: Mapping[str, str] | None = None, descriptions: Sequence[str] | None = None,
                   units: str | None = None, rgba: bool = False, overviews: bool = True,
                   blocksize: int = 256) -> Iterator:
    """An open rasterio dataset of ``grid`` to write into; the file appears at ``path`` when the block ends.

    Args:
        path: the GeoTIFF to write (its folder must exist).
        grid: CRS (EPSG), transform and size.
        count: bands.
        dtype: numpy/rasterio data type name ("float32", "uint8").
        nodata: the nodata value (None: none; use ``rgba`` for an alpha band instead).
        tags: dataset metadata (GDAL tags).
        descriptions: one description per band.
        units: the unit of every band (e.g. "metre").
        rgba: 4 uint8 bands, photometric RGB with the fourth band an (unassociated) alpha.
        overviews: build internal overviews when the block ends.
        blocksize: tile size (pixels, a multiple of 16).
    Yields:
        the rasterio dataset (mode "w").
    Raises:
        FileNotFoundError / PermissionError: the folder is missing or not writable.
    """
    import rasterio
    from rasterio.crs import CRS
    from rasterio.enums import Resampling

    target = Path(path)
    folder = target.parent
    if not folder.is_dir():
        raise FileNotFoundError(f"{target}: cannot write, folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PermissionError(f"{target}: cannot write, folder {folder} is not writable")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp.tif", dir=folder)
    os.close(fd)
    tmp = Path(tmp_name)
    block = int(min(blocksize, 16 * max(1, min(grid.width, grid.height) // 16))) if min(grid.shape) < blocksize \
        else int(blocksize)
    profile = {"driver": "GTiff", "width": grid.width, "height": grid.height, "count": int(count), "dtype": dtype,
               "crs": CRS.from_epsg(grid.epsg), "transform": grid.transform(), "nodata": nodata,
               "compress": "deflate", "zlevel": 6, "predictor": 3 if np.dtype(dtype).kind == "f" else 2,
               "bigtiff": "IF_SAFER", "interleave": "pixel"}
    if block >= 16:
        profile |= {"tiled": True, "blockxsize": block, "blockysize": block}
    if rgba:
        profile |= {"photometric": "RGB", "alpha": "YES"}
    try:
        with rasterio.open(tmp, "w", **profile) as ds:
            if tags:
                ds.update_tags(**{k: str(v) for k, v in tags.items()})
            for b, text in enumerate(descriptions or (), start=1):
                ds.set_band_description(b, text)
            if units:
                ds.units = tuple([units] * int(count))
            yield ds
            factors = overview_factors(grid.width, grid.height) if overviews else []
            if factors:
                ds.build_overviews(factors, Resampling.average)
                ds.update_tags(ns="rio_overview", resampling="average")
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
