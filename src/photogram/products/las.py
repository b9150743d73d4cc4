"""LAS / LAZ point clouds in a projected CRS (ASPRS LAS 1.4, R15), written with laspy.

:func:`write_las` writes point data record format 7 (x y z, intensity, return numbers, classification
0 "never classified", GPS time 0, 16-bit RGB), LAS version 1.4, with:

* the CRS as an OGC WKT (WKT1, GDAL flavour) coordinate-system VLR and the header's WKT bit (what LAS 1.4
  requires for formats 6-10; the GeoTIFF keys are for formats 0-5);
* scales of 1 mm on every axis and offsets at whole kilometres below the points (so the integers stay
  small and the offsets readable);
* RGB scaled from 8 to 16 bits by 257 (255 -> 65535, so ``value // 257`` gives the bytes back);
* extra dimensions (Extra Bytes VLR, e.g. ``temperature`` float32) with their descriptions.

``.laz`` files are compressed with LASzip (the lazrs backend). The file is written to a temporary name
and renamed (:func:`photogram.io.atomic.atomic_writer`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["LAS_SCALE", "write_las"]

#: Coordinate resolution of the written files (metres).
LAS_SCALE = 0.001


def write_las(path: str | Path, points: np.ndarray, epsg: int, colors: np.ndarray | None = None,
              extra: Mapping[str, tuple[np.ndarray, str]] | None = None) -> Path:
    """Write a LAS (``.las``) or LAZ (``.laz``) file.

    Args:
        path: the file; its extension picks compression.
        points: (N, 3) easting, northing, height (metres) in the CRS ``epsg``.
        epsg: EPSG code of the points' CRS (stored as WKT).
        colors: (N, 3) uint8 RGB, or None.
        extra: name -> ((N,) values, description up to 32 characters): extra dimensions, stored with
            the values' dtype (float32 for temperatures; NaN allowed).
    Returns:
        the path.
    Raises:
        ValueError: no point, non-finite coordinates, wrong shapes, an unknown extension, or a
            coordinate range that 1 mm integers cannot hold.
    """
    import laspy
    from laspy.vlrs.known import WktCoordinateSystemVlr
    from pyproj import CRS
    from pyproj.enums import WktVersion

    from photogram import __version__
    from photogram.io.atomic import atomic_writer

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".las", ".laz"):
        raise ValueError(f"{path}: a point cloud file must end in .las or .laz")
    xyz = np.asarray(points, dtype=np.float64)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f"write_las: points must be (N, 3), got {xyz.shape}")
    if not len(xyz):
        raise ValueError(f"{path}: no point to write")
    if not np.all(np.isfinite(xyz)):
        raise ValueError(f"{path}: {int((~np.all(np.isfinite(xyz), axis=1)).sum())} points with non-finite coordinates")
    offsets = np.floor(xyz.min(axis=0) / 1000.0) * 1000.0
    if np.any((xyz.max(axis=0) - offsets) / LAS_SCALE >= 2 ** 31 - 1):
        raise ValueError(f"{path}: the points span more than 2147 km: 1 mm integers cannot hold them")
    header = laspy.LasHeader(point_format=7, version="1.4")
    header.scales = np.full(3, LAS_SCALE)
    header.offsets = offsets
    header.system_identifier = "photogram (photogrammetry)"
    header.generating_software = f"photogram {__version__}"[:32]
    for name, (values, description) in (extra or {}).items():
        values = np.asarray(values)
        if values.shape != (len(xyz),):
            raise ValueError(f"write_las: extra dimension {name!r} has shape {values.shape}, expected ({len(xyz)},)")
        header.add_extra_dim(laspy.ExtraBytesParams(name=name, type=values.dtype, description=description[:32]))
    wkt = CRS.from_epsg(int(epsg)).to_wkt(WktVersion.WKT1_GDAL)
    header.vlrs.append(WktCoordinateSystemVlr(wkt))
    header.global_encoding.wkt = True
    las = laspy.LasData(header)
    las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    if colors is not None:
        rgb = np.asarray(colors)
        if rgb.shape != (len(xyz), 3):
            raise ValueError(f"write_las: colors must be ({len(xyz)}, 3), got {rgb.shape}")
        rgb16 = rgb.astype(np.uint16) * np.uint16(257) if rgb.dtype == np.uint8 else rgb.astype(np.uint16)
        las.red, las.green, las.blue = rgb16[:, 0], rgb16[:, 1], rgb16[:, 2]
    for name, (values, _) in (extra or {}).items():
        las[name] = np.asarray(values)
    las.update_header()
    if any(math.isnan(v) for v in las.header.mins):
        raise ValueError(f"{path}: the header bounds are not finite")
    with atomic_writer(path, "wb") as fh:
        las.write(fh, do_compress=suffix == ".laz")
    return path
