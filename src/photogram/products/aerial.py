"""The aerial products of a georeferenced workspace: ``photogram orthophoto WS --dsm`` and
``photogram export WS --las``.

:func:`make_dsm_and_orthophoto` writes, into ``WS/products/`` by default:

* ``dsm.tif``: the DSM (:mod:`photogram.products.dsm`) of the dense points (else the sparse points,
  with a warning), float32 ellipsoidal heights, nodata −9999, in the survey's UTM zone;
* ``orthophoto.tif``: the true orthophoto on the same grid (:mod:`photogram.products.orthophoto`),
  RGB + alpha uint8, over the DSM with all its holes filled (push-pull interpolation: a smooth surface
  over the fields the dense stage left empty), so it covers the images' ground footprints;

both tiled, DEFLATE-compressed, with internal overviews, each written to a temporary name and renamed.
The grid covers the points and the registered images' footprints on the median ground height.
The HTML report gets the section ``reports/orthophoto.json`` with the pictures
``reports/orthophoto_cameras.png`` (the orthophoto with the camera centres and EXIF GPS positions) and
``reports/orthophoto_dsm.png`` (a colour-mapped hillshade).

The default GSD is the images' ground resolution at the dense stage's working size: the median over
the views of (camera height above the median point) / focal length, times full size / depth-map size
(the depth maps on disk, else the dense default of 1600 px), to two significant digits.

:func:`export_point_cloud` writes the point cloud (dense, else sparse) as LAS/LAZ in the same UTM zone
(:mod:`photogram.products.las`), with RGB and, in thermal workspaces, ``temperature``.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.products.dsm import DSMOptions, SurfaceModel, dsm_grid, fill_holes, make_dsm, write_dsm
from photogram.products.geotiff import check_writable_folder, geotiff_writer
from photogram.products.grid import GridToWorld
from photogram.products.orthophoto import (
    OrthoOptions,
    OrthoResult,
    OrthoView,
    ViewCache,
    ground_footprints,
    plan_views,
    true_orthophoto,
)
from photogram.products.source import GeoreferencedModel, load_georeferenced, load_points

__all__ = ["AerialProducts", "default_gsd", "export_point_cloud", "gps_positions", "make_dsm_and_orthophoto"]

logger = logging.getLogger(__name__)

#: The dense stage's default depth-map size (longest side, pixels), for the default GSD without depth maps.
DENSE_DEFAULT_SIZE = 1600


@dataclass
class AerialProducts:
    """What :func:`make_dsm_and_orthophoto` wrote and measured."""

    dsm_path: Path
    orthophoto_path: Path
    epsg: int
    crs_name: str
    gsd: float
    size: tuple[int, int]
    bounds: tuple[float, float, float, float]
    points_source: str
    num_points: int
    dsm: SurfaceModel
    ortho: OrthoResult
    seconds: dict[str, float] = field(default_factory=dict)
    footprint: dict[str, str] = field(default_factory=dict)
    pictures: list[Path] = field(default_factory=list)

    def lines(self) -> list[str]:
        s = self.dsm.stats
        w, h = self.size
        ortho = self.ortho
        west, south, east, north = self.bounds
        rejected = s["points_rejected_block"] + s["points_rejected_cell"]
        return [f"CRS EPSG:{self.epsg} ({self.crs_name}), GSD {self.gsd:.3g} m, {w} x {h} cells, bounds W {west:.1f} "
                f"S {south:.1f} E {east:.1f} N {north:.1f}",
                f"DSM from {self.num_points} {self.points_source} points: {s['cells_from_points']} cells from points, "
                f"{s['cells_filled']} filled, {s['cells_nodata']} nodata; {rejected} "
                f"outlier points, {s['spikes_removed']} spikes removed -> {self.dsm_path}",
                f"orthophoto: {ortho.coloured} of {ortho.cells} cells coloured from {len(ortho.owners)} views "
                f"({ortho.images_read} image reads, {ortho.occluded_cells} occluded cell-views, {ortho.unseen_cells} "
                f"cells no view sees) -> {self.orthophoto_path}",
                *(f"{k}: {v}" for k, v in self.footprint.items()),
                "time: " + ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items())]

    def to_json(self) -> dict:
        w, h = self.size
        return {"title": "Aerial products: DSM and true orthophoto",
                "crs": f"EPSG:{self.epsg} ({self.crs_name})", "gsd_m": self.gsd, "size": f"{w} x {h} cells",
                "bounds_m": ", ".join(f"{v:.2f}" for v in self.bounds) + " (west, south, east, north)",
                "points": f"{self.num_points} ({self.points_source})",
                "heights": "ellipsoidal (WGS84), metres",
                "orthophoto_cells_coloured": f"{self.ortho.coloured} of {self.ortho.cells}",
                "orthophoto_views_used": len(self.ortho.owners), "orthophoto_image_reads": self.ortho.images_read,
                "orthophoto_cells_no_view_sees": self.ortho.unseen_cells,
                "dsm_file": str(self.dsm_path), "orthophoto_file": str(self.orthophoto_path),
                **self.footprint, "dsm": dict(self.dsm.stats),
                "seconds": {k: round(v, 2) for k, v in self.seconds.items()}}


def _dense_ratio(model: GeoreferencedModel) -> float:
    """Depth-map size / full image size (longest sides), from the dense stage's maps, else its default."""
    rec = model.reconstruction
    full = max(max(c.width, c.height) for c in rec.cameras.values())
    folder = model.root / "dense" / str(model.model_index) / "depth_maps"
    for path in sorted(folder.glob("*.depth.npy"))[:1] if folder.is_dir() else []:
        try:
            return min(1.0, max(np.load(path, mmap_mode="r").shape) / full)
        except (OSError, ValueError):
            break
    return min(1.0, DENSE_DEFAULT_SIZE / full)


def default_gsd(model: GeoreferencedModel, points_world: np.ndarray) -> float:
    """The default GSD (metres; the module docstring)."""
    rec = model.reconstruction
    ids, centres = model.camera_centres()
    ground = float(np.median(points_world[:, 2]))
    focal = np.array([rec.cameras[rec.images[i].camera_id].focal_length for i in ids])
    above = centres[:, 2] - ground
    ok = above > 0
    if not ok.any():
        raise ValueError(f"{model.folder}: no camera is above the median point; give --gsd")
    native = float(np.median(above[ok] / focal[ok])) / _dense_ratio(model)
    return float(f"{native:.2g}")


def gps_positions(model: GeoreferencedModel) -> np.ndarray | None:
    """(M, 2) easting, northing (metres, the model's CRS) of the images' EXIF GPS positions (the
    database's WGS84 pose priors), or None when there are none."""
    from pyproj import Transformer

    from photogram.io.colmap_db import PosePriorCoordinateSystem
    from photogram.io.workspace import Workspace

    try:
        with Workspace(model.root, readonly=True) as ws:
            priors = ws.db.pose_priors()
    except (OSError, ValueError, RuntimeError) as err:
        logger.debug("no GPS positions: %s", err)
        return None
    wgs = np.array([p.position for p in priors.values()
                    if p.coordinate_system == PosePriorCoordinateSystem.WGS84 and np.all(np.isfinite(p.position[:2]))])
    if not len(wgs):
        return None
    to_utm = Transformer.from_crs("EPSG:4326", f"EPSG:{model.epsg}", always_xy=True)
    east, north = to_utm.transform(wgs[:, 1], wgs[:, 0])
    return np.column_stack([east, north])


class _ImageReader:
    """Reads a view's image (one at a time) at its working size; non-8-bit images (thermal) are
    mapped to 8 bits by one range for the whole survey (the 1–99 % of the first image read)."""

    def __init__(self, folder: Path, model: GeoreferencedModel) -> None:
        self.folder = folder
        self.model = model
        self.range: tuple[float, float] | None = None

    def __call__(self, view: OrthoView) -> np.ndarray:
        import cv2

        from photogram.io.images import read_image

        path = self.folder / view.name
        image = read_image(path)
        if image.ndim == 3 and image.shape[2] == 4:
            image = image[:, :, :3]
        if image.dtype != np.uint8:
            f = image.astype(np.float32)
            if self.range is None:
                lo, hi = np.percentile(f[np.isfinite(f)], [1, 99]) if np.isfinite(f).any() else (0.0, 1.0)
                self.range = (float(lo), float(hi) if hi > lo else float(lo) + 1.0)
            lo, hi = self.range
            image = np.clip(np.nan_to_num((f - lo) * (255.0 / (hi - lo))), 0, 255).astype(np.uint8)
        full = self.model.reconstruction.cameras[self.model.reconstruction.images[view.image_id].camera_id]
        h, w = image.shape[:2]
        if abs(w / h - full.width / full.height) > 0.02:
            raise ValueError(f"{path}: {w}x{h} pixels, but the model's camera is {full.width}x{full.height} (another "
                             "image than the one reconstructed?)")
        return cv2.resize(image, (view.camera.width, view.camera.height), interpolation=cv2.INTER_AREA)


def _footprint(ortho_path: Path, grid, cameras: np.ndarray, gps: np.ndarray | None) -> dict[str, str]:
    """How many camera centres and GPS positions lie over coloured orthophoto cells."""
    import rasterio

    out = {}
    with rasterio.open(ortho_path) as ds:
        for label, en in (("cameras_over_orthophoto", cameras), ("gps_positions_over_orthophoto", gps)):
            if en is None or not len(en):
                continue
            inside = grid.index(en[:, 0], en[:, 1])[2]
            alpha = np.zeros(len(en), dtype=bool)
            if inside.any():
                values = np.array([v[0] for v in ds.sample(en[inside].tolist(), indexes=4)])
                alpha[inside] = values > 0
            out[label] = f"{int(alpha.sum())} of {len(en)} ({int(inside.sum())} inside the raster bounds)"
    return out


def make_dsm_and_orthophoto(workspace: str | Path, output_dir: str | Path | None = None, gsd: float | None = None,
                            model_index: int = 0, points: str = "auto", image_dir: str | Path | None = None,
                            dsm_options: DSMOptions | None = None, ortho_options: OrthoOptions | None = None,
                            report: bool = True) -> AerialProducts:
    """Write ``dsm.tif`` and ``orthophoto.tif`` of a georeferenced workspace (module docstring).

    Args:
        workspace: the workspace folder.
        output_dir: where the GeoTIFFs go (default ``WS/products``; created).
        gsd: cell size in metres (default: :func:`default_gsd`).
        model_index: model k of ``sparse/<k>``.
        points: "auto", "dense" or "sparse" (:func:`photogram.products.source.load_points`).
        image_dir: the images (default the workspace's recorded folder).
        dsm_options, ortho_options: the steps' options.
        report: write the report section and pictures into ``WS/reports``.
    Raises:
        NotGeoreferencedError: no GPS/GCP georeference. FileNotFoundError: no model, or no images.
        ValueError: no points. PermissionError: the output folder is not writable.
    """
    times: dict[str, float] = {}
    t0 = time.perf_counter()
    model = load_georeferenced(workspace, model_index)
    folder = Path(image_dir) if image_dir is not None else model.image_dir
    if folder is None or not folder.is_dir():
        raise FileNotFoundError(f"{model.root}: the image folder {folder} is not there; give --images DIR")
    out = check_writable_folder(Path(output_dir) if output_dir is not None else model.root / "products")
    cloud = load_points(model, points)
    enh = model.crs_from_world(cloud.xyz)
    gsd = float(gsd) if gsd is not None else default_gsd(model, cloud.xyz)
    dsm_options = dsm_options or DSMOptions()
    footprints = model.crs_from_world(ground_footprints(model.reconstruction, float(np.median(cloud.xyz[:, 2]))))
    grid = dsm_grid(enh, gsd, model.epsg, dsm_options.max_cells, dsm_options.margin_m, include=footprints)
    times["points"] = time.perf_counter() - t0
    t = time.perf_counter()
    dsm = make_dsm(enh, grid.gsd, model.epsg, dsm_options, grid=grid)
    dsm_path = write_dsm(out / "dsm.tif", dsm, {"POINTS_SOURCE": f"{cloud.source} ({cloud.path})",
                                                "GEOREFERENCED_BY": model.how})
    times["dsm"] = time.perf_counter() - t
    logger.info("DSM: %d x %d cells of %.3g m -> %s", grid.width, grid.height, grid.gsd, dsm_path)
    t = time.perf_counter()
    surface = fill_holes(dsm.heights, math.inf)[0]  # the orthophoto's surface: no holes
    to_world = GridToWorld(grid, model.world_from_crs, (float(np.nanmin(surface)), float(np.nanmax(surface))))
    views = plan_views(model.reconstruction, grid, surface, to_world, model.crs_from_world)
    if not views:
        raise ValueError(f"{model.folder}: no registered view looks at the DSM")
    options = ortho_options or OrthoOptions()
    images = ViewCache(_ImageReader(folder, model), options.cache_mb)
    ortho_path = out / "orthophoto.tif"
    tags = {"PRODUCT": "true orthophoto (occlusions from the DSM, its holes filled by push-pull interpolation)",
            "GSD_M": f"{grid.gsd:.6g}", "SOFTWARE": "photogram",
            "BLEND": options.blend, "DSM": str(dsm_path.name), "GEOREFERENCED_BY": model.how}
    with geotiff_writer(ortho_path, grid, 4, "uint8", rgba=True, tags=tags,
                        descriptions=["red", "green", "blue", "alpha (255: coloured)"]) as ds:
        from rasterio.windows import Window

        def sink(row: int, col: int, rgba: np.ndarray) -> None:
            ds.write(np.moveaxis(rgba, -1, 0), window=Window(col, row, rgba.shape[1], rgba.shape[0]))

        ortho = true_orthophoto(surface, grid, views, to_world, images, sink, options)
        ds.update_tags(CELLS_COLOURED=str(ortho.coloured), VIEWS_USED=str(len(ortho.owners)))
    times["orthophoto"] = time.perf_counter() - t
    t = time.perf_counter()
    ids, centres = model.camera_centres()
    cameras = model.crs_from_world(centres)[:, :2]
    order = np.argsort([model.reconstruction.images[i].name for i in ids], kind="stable")
    cameras = cameras[order]
    gps = gps_positions(model)
    result = AerialProducts(dsm_path, ortho_path, model.epsg, model.crs_name(), grid.gsd, (grid.width, grid.height),
                            grid.bounds, cloud.source, len(cloud), dsm, ortho, times,
                            _footprint(ortho_path, grid, cameras, gps))
    if report:
        reports = model.root / "reports"
        try:
            from photogram.io.atomic import atomic_write_json
            from photogram.products.pictures import dsm_picture, orthophoto_picture

            reports.mkdir(exist_ok=True)
            result.pictures = [orthophoto_picture(ortho_path, reports / "orthophoto_cameras.png", cameras, gps),
                               dsm_picture(dsm_path, reports / "orthophoto_dsm.png", cameras=cameras)]
            result.seconds["pictures"] = time.perf_counter() - t
            atomic_write_json(reports / "orthophoto.json", result.to_json())
        except OSError as err:
            logger.warning("%s: the report section was not written: %s", reports, err)
    return result


@dataclass
class ExportedCloud:
    """What :func:`export_point_cloud` wrote."""

    path: Path
    num_points: int
    source: str
    epsg: int
    extra: list[str]
    bounds: tuple[float, float, float, float, float, float]


def export_point_cloud(workspace: str | Path, output: str | Path | None = None, model_index: int = 0,
                       points: str = "auto") -> ExportedCloud:
    """Write the point cloud of a georeferenced workspace as LAS/LAZ in its UTM zone (module docstring).

    Args:
        workspace: the workspace folder.
        output: the ``.las`` / ``.laz`` file (default ``WS/products/points.laz``).
        model_index: model k.
        points: "auto", "dense" or "sparse".
    Raises:
        NotGeoreferencedError, FileNotFoundError, ValueError (no points, bad extension),
        PermissionError (the folder is not writable).
    """
    from photogram.products.las import write_las

    model = load_georeferenced(workspace, model_index)
    path = Path(output) if output is not None else model.root / "products" / "points.laz"
    if path.suffix.lower() not in (".las", ".laz"):
        raise ValueError(f"{path}: a point cloud file must end in .las or .laz")
    check_writable_folder(path.parent)
    cloud = load_points(model, points)
    enh = model.crs_from_world(cloud.xyz)
    extra = {}
    if cloud.temperature is not None:
        extra["temperature"] = (cloud.temperature.astype(np.float32), f"temperature ({cloud.temperature_unit or '?'})")
    write_las(path, enh, model.epsg, cloud.colors, extra)
    lo, hi = enh.min(axis=0), enh.max(axis=0)
    return ExportedCloud(path, len(cloud), cloud.source, model.epsg, list(extra),
                         (float(lo[0]), float(lo[1]), float(lo[2]), float(hi[0]), float(hi[1]), float(hi[2])))
