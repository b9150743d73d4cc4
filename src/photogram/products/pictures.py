"""PNG previews of the aerial rasters: the DSM as a colour-mapped hillshade with a colour bar in
metres, and the orthophoto with the camera positions drawn on it.

The rasters are read decimated (rasterio picks the internal overview closest to the preview size),
drawn with matplotlib in the raster's CRS (axes in metres) and written as a 256-colour PNG (Pillow's
fast octree quantisation), small enough for a README or the HTML report.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["dsm_picture", "hillshade", "orthophoto_picture"]


def hillshade(heights: np.ndarray, cell: float, azimuth_deg: float = 315.0, altitude_deg: float = 45.0) -> np.ndarray:
    """(H, W) float shading in [0, 1] of a height grid (metres, ``cell`` metres apart; NaN = none, shaded
    0.5), lit from ``azimuth_deg`` (clockwise from north) at ``altitude_deg`` above the horizon (the
    usual GIS formula, e.g. Burrough & McDonnell, "Principles of GIS", 1998, §8.4)."""
    z = np.asarray(heights, dtype=np.float64)
    fill = np.where(np.isfinite(z), z, np.nanmedian(z) if np.isfinite(z).any() else 0.0)
    dz_dy, dz_dx = np.gradient(fill, cell)  # rows go south
    slope = np.arctan(np.hypot(dz_dx, dz_dy))
    aspect = np.arctan2(-dz_dx, dz_dy)  # downhill direction, from north (row axis points south)
    az, alt = np.radians(azimuth_deg), np.radians(altitude_deg)
    shade = np.sin(alt) * np.cos(slope) + np.cos(alt) * np.sin(slope) * np.cos(az - aspect)
    return np.where(np.isfinite(z), np.clip(shade, 0.0, 1.0), 0.5)


def _read(path: Path, max_size: int):
    """(bands (C, h, w) decimated, extent (west, east, south, north), nodata, cell size of the read)."""
    import rasterio
    from rasterio.enums import Resampling

    with rasterio.open(path) as ds:
        f = max(1.0, max(ds.width, ds.height) / max_size)
        shape = (ds.count, max(1, round(ds.height / f)), max(1, round(ds.width / f)))
        data = ds.read(out_shape=shape, resampling=Resampling.average if ds.count == 1 else Resampling.nearest)
        b = ds.bounds
        return data, (b.left, b.right, b.bottom, b.top), ds.nodata, (b.right - b.left) / shape[2], ds.crs


def _save(fig, path: Path, max_kb: float = 300.0) -> Path:
    """Render ``fig`` and write it as a 256-colour PNG under ``max_kb`` (scaled down until it fits)."""
    import io

    import matplotlib.pyplot as plt
    from PIL import Image

    from photogram.io.atomic import atomic_write_bytes

    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    plt.close(fig)
    image = Image.fromarray(rgba[:, :, :3].copy())
    data = b""
    for _ in range(6):
        buf = io.BytesIO()
        image.quantize(256, method=Image.Quantize.FASTOCTREE).save(buf, "PNG", optimize=True)
        data = buf.getvalue()
        if len(data) <= max_kb * 1024:
            break
        image = image.resize((int(image.width * 0.85), int(image.height * 0.85)), Image.Resampling.LANCZOS)
    atomic_write_bytes(path, data)
    return path


def _axes_in_km(ax, crs) -> None:
    name = crs.to_string() if crs is not None else "projected CRS"
    ax.set_xlabel(f"easting (m, {name})")
    ax.set_ylabel("northing (m)")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.tick_params(labelsize=7)


def dsm_picture(dsm_path: str | Path, png: str | Path, max_size: int = 900, title: str | None = None,
                cameras: np.ndarray | None = None, max_kb: float = 300.0) -> Path:
    """A colour-mapped hillshade of a DSM GeoTIFF with a colour bar (metres), optionally with (N, 2)
    camera positions (easting, northing); written to ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data, extent, nodata, cell, crs = _read(Path(dsm_path), max_size)
    z = data[0].astype(np.float64)
    if nodata is not None:
        z[z == nodata] = np.nan
    valid = np.isfinite(z)
    lo, hi = (np.percentile(z[valid], [1, 99]) if valid.any() else (0.0, 1.0))
    hi = hi if hi > lo else lo + 1.0
    cmap = plt.get_cmap("terrain")
    colour = cmap(np.clip((np.nan_to_num(z, nan=lo) - lo) / (hi - lo), 0, 1) * 0.85 + 0.1)[:, :, :3]
    shade = hillshade(z, cell)[:, :, None]
    rgb = np.clip(colour * (0.45 + 0.75 * shade), 0, 1)
    rgba = np.dstack([rgb, valid.astype(np.float64)])
    aspect = z.shape[1] / max(z.shape[0], 1)
    fig, ax = plt.subplots(figsize=(min(9.0, 5.5 * aspect + 1.6), 5.5), dpi=110)
    ax.set_facecolor("#f4f4f4")
    ax.imshow(rgba, extent=extent, interpolation="nearest")
    if cameras is not None and len(cameras):
        ax.plot(cameras[:, 0], cameras[:, 1], "o", ms=3, mfc="white", mec="black", mew=0.6, label="cameras")
        ax.legend(loc="lower right", fontsize=7)
    norm = matplotlib.colors.Normalize(lo, hi)
    mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap=matplotlib.colors.LinearSegmentedColormap.from_list(
        "dsm", cmap(np.linspace(0.1, 0.95, 64))))
    bar = fig.colorbar(mappable, ax=ax, fraction=0.04, pad=0.02)
    bar.set_label("height above the WGS84 ellipsoid (m)", fontsize=8)
    bar.ax.tick_params(labelsize=7)
    _axes_in_km(ax, crs)
    ax.set_title(title or f"DSM, {cell:.2g} m preview cells (hillshade)", fontsize=9)
    fig.tight_layout()
    return _save(fig, Path(png), max_kb)


def orthophoto_picture(ortho_path: str | Path, png: str | Path, cameras: np.ndarray | None = None,
                       gps: np.ndarray | None = None, max_size: int = 900, title: str | None = None,
                       max_kb: float = 300.0) -> Path:
    """The orthophoto GeoTIFF with (N, 2) camera centres (easting, northing; white dots, in capture
    order joined by a line) and optionally (M, 2) GPS positions (crosses); written to ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data, extent, _, cell, crs = _read(Path(ortho_path), max_size)
    image = np.moveaxis(data, 0, -1)
    if image.shape[2] == 3:
        image = np.dstack([image, np.full(image.shape[:2], 255, dtype=np.uint8)])
    aspect = image.shape[1] / max(image.shape[0], 1)
    fig, ax = plt.subplots(figsize=(min(9.0, 5.5 * aspect + 0.6), 5.5), dpi=110)
    ax.set_facecolor("#f4f4f4")
    ax.imshow(image, extent=extent, interpolation="bilinear")
    if gps is not None and len(gps):
        ax.plot(gps[:, 0], gps[:, 1], "x", ms=4, color="#00e5ff", mew=1.0, label="EXIF GPS")
    if cameras is not None and len(cameras):
        ax.plot(cameras[:, 0], cameras[:, 1], "-", lw=0.6, color="white", alpha=0.7)
        ax.plot(cameras[:, 0], cameras[:, 1], "o", ms=3.5, mfc="yellow", mec="black", mew=0.6,
                label=f"camera centres ({len(cameras)})")
    if (cameras is not None and len(cameras)) or (gps is not None and len(gps)):
        ax.legend(loc="lower right", fontsize=7)
    _axes_in_km(ax, crs)
    ax.set_title(title or f"true orthophoto, {cell:.2g} m preview cells", fontsize=9)
    fig.tight_layout()
    return _save(fig, Path(png), max_kb)
