"""What the aerial products are made from: a workspace's georeferenced model and its point cloud.

A workspace is georeferenced when ``sparse/<k>/georeference.json`` (written by the georeferencing stage
or ``photogram georegister``, :func:`photogram.georef.write_georeference`) says how: either the model
is in a local east-north-up frame in metres at ``origin_wgs84`` (EXIF GPS; :class:`photogram.geo.LocalFrame`)
and the products go to its UTM zone (``utm_epsg``), or the model was mapped onto ground control points
given in a projected CRS (``crs``, e.g. ``EPSG:32632``), whose coordinates it then already has.

The point cloud (:func:`load_points`) is the dense stage's ``dense/<k>/fused.ply`` when there is one
made from the model as it is now, else the sparse points of the model (with a warning); per-point
temperatures of thermal workspaces come with it (the dense ``temperature`` property, or the thermal
stage's ``sparse/<k>/points3D_thermal.ply``), in the unit of ``reports/thermal.json``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.geo import LocalFrame, utm_epsg
from photogram.scene.reconstruction import Reconstruction

__all__ = ["GeoreferencedModel", "NotGeoreferencedError", "PointCloud", "load_georeferenced", "load_points"]

logger = logging.getLogger(__name__)


class NotGeoreferencedError(ValueError):
    """The workspace's model has no GPS or ground-control georeference."""


@dataclass
class GeoreferencedModel:
    """A workspace's model with its map projection.

    Attributes:
        root: the workspace folder.
        model_index: k of ``sparse/<k>``.
        reconstruction: the model (world frame: local ENU metres, or the CRS itself).
        frame: the local ENU frame (None when the world frame is the projected CRS itself).
        epsg: EPSG code of the products' projected CRS (UTM 326zz / 327zz for GPS workspaces).
        how: how the model was georeferenced (``georeferenced_by``).
        image_dir: the workspace's image folder (None when none is recorded).
    """

    root: Path
    model_index: int
    reconstruction: Reconstruction
    frame: LocalFrame | None
    epsg: int
    how: str
    image_dir: Path | None = None

    @property
    def folder(self) -> Path:
        return self.root / "sparse" / str(self.model_index)

    def crs_from_world(self, xyz: np.ndarray) -> np.ndarray:
        """(N, 3) easting, northing, height (metres, CRS :attr:`epsg`) of (N, 3) world points."""
        p = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        if self.frame is None or not len(p):
            return p.copy()
        return self.frame.utm_from_enu(p, self.epsg)[0]

    def world_from_crs(self, enh: np.ndarray) -> np.ndarray:
        """(N, 3) world points of (N, 3) easting, northing, height (the inverse of :meth:`crs_from_world`)."""
        p = np.asarray(enh, dtype=np.float64).reshape(-1, 3)
        if self.frame is None or not len(p):
            return p.copy()
        return self.frame.enu_from_utm(p, self.epsg)

    def camera_centres(self) -> tuple[list[int], np.ndarray]:
        """(registered image ids, (N, 3) their centres in the world frame)."""
        ids = self.reconstruction.registered_image_ids()
        return ids, np.array([self.reconstruction.images[i].cam_from_world.projection_center()
                              for i in ids]).reshape(-1, 3)

    def crs_name(self) -> str:
        from pyproj import CRS

        return CRS.from_epsg(self.epsg).name


def _not_georeferenced(root: Path, why: str) -> NotGeoreferencedError:
    return NotGeoreferencedError(
        f"{root}: no GPS/GCP georeference ({why}): run `photogram reconstruct IMAGES -o {root}` on images with EXIF "
        f"GPS, or `photogram georegister {root} --gps` (or `--gcp gcp_list.txt`) first")


def load_georeferenced(workspace: str | Path, model_index: int = 0) -> GeoreferencedModel:
    """The georeferenced model ``sparse/<model_index>`` of a workspace.

    Raises:
        FileNotFoundError: no such model (run ``photogram reconstruct`` first).
        NotGeoreferencedError: the model has no usable georeference (names the file and what to run).
    """
    from photogram.io.colmap_model import read_model

    root = Path(workspace)
    folder = root / "sparse" / str(model_index)
    if not any((folder / f"images.{ext}").is_file() for ext in ("bin", "txt")):
        raise FileNotFoundError(f"{root}: no sparse model {model_index} (nothing in {folder}); run `photogram "
                                f"reconstruct IMAGES -o {root}` first")
    path = folder / "georeference.json"
    if not path.is_file():
        raise _not_georeferenced(root, f"no {path}")
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise _not_georeferenced(root, f"{path} is unreadable: {err}") from None
    how = str(doc.get("georeferenced_by", "unknown"))
    if how.startswith("not georeferenced"):
        raise _not_georeferenced(root, f"{path}: {how}")
    origin = doc.get("origin_wgs84")
    if isinstance(origin, dict) and all(k in origin for k in ("latitude", "longitude")):
        frame = LocalFrame(float(origin["latitude"]), float(origin["longitude"]), float(origin.get("height", 0.0)))
        epsg = int(doc.get("utm_epsg") or origin.get("utm_epsg") or utm_epsg(frame.latitude, frame.longitude))
    elif doc.get("crs"):
        from pyproj import CRS
        from pyproj.exceptions import CRSError

        try:
            crs = CRS.from_user_input(str(doc["crs"]).strip())
        except CRSError as err:
            raise _not_georeferenced(root, f"{path}: unknown CRS {doc['crs']!r}: {err}") from None
        if not crs.is_projected or crs.to_epsg() is None:
            raise _not_georeferenced(root, f"{path}: the control points' CRS {doc['crs']!r} is not a projected CRS "
                                     "with an EPSG code (give them in UTM metres)")
        frame, epsg = None, int(crs.to_epsg())
    else:
        raise _not_georeferenced(root, f"{path} has neither a WGS84 origin nor a projected CRS")
    rec = read_model(folder)
    if not rec.registered_image_ids():
        raise ValueError(f"{folder}: the model has no registered image")
    image_dir = None
    try:
        project = json.loads((root / "project.json").read_text())
        image_dir = Path(project["image_dir"]) if project.get("image_dir") else None
    except (OSError, ValueError, KeyError, TypeError):
        pass
    return GeoreferencedModel(root, model_index, rec, frame, epsg, how, image_dir)


@dataclass
class PointCloud:
    """A point cloud of a model, in the model's world frame.

    Attributes:
        xyz: (N, 3) float64 points (world frame, metres).
        colors: (N, 3) uint8 RGB, or None.
        temperature: (N,) float32 per-point temperature (NaN where unknown), or None.
        temperature_unit: the unit of ``temperature`` (e.g. "°C"), or None.
        source: "dense" or "sparse".
        path: the file it came from (the model folder for sparse points read from the model).
    """

    xyz: np.ndarray
    colors: np.ndarray | None
    temperature: np.ndarray | None
    temperature_unit: str | None
    source: str
    path: Path

    def __len__(self) -> int:
        return len(self.xyz)


def _thermal_unit(root: Path) -> str | None:
    try:
        unit = json.loads((root / "reports" / "thermal.json").read_text()).get("unit")
    except (OSError, ValueError, AttributeError):
        return None
    return str(unit) if unit else None


def _dense_is_current(model: GeoreferencedModel, dense_model: Path) -> bool:
    """True when the dense model's poses are those of the sparse model now (not from before a
    georegistration moved it)."""
    from photogram.io.colmap_model import read_model

    try:
        dense = read_model(dense_model)
    except (OSError, ValueError):
        return False
    rec = model.reconstruction
    common = [i for i in dense.registered_image_ids() if i in rec.images and rec.images[i].registered]
    if not common:
        return False
    a = np.array([dense.images[i].cam_from_world.projection_center() for i in common])
    b = np.array([rec.images[i].cam_from_world.projection_center() for i in common])
    spread = max(float(np.ptp(b, axis=0).max()), 1.0)
    return float(np.abs(a - b).max()) <= 1e-4 * spread


def load_points(model: GeoreferencedModel, source: str = "auto") -> PointCloud:
    """The point cloud of ``model``: ``"dense"`` (``dense/<k>/fused.ply``), ``"sparse"`` (the model's
    points, with the thermal stage's temperatures when present) or ``"auto"`` (dense when there is a
    current dense cloud, else sparse with a warning).

    Raises:
        FileNotFoundError: ``"dense"`` and no dense cloud.
        ValueError: no points at all (names what to run), or a dense cloud made before the model moved.
    """
    from photogram.io.ply import read_ply

    if source not in ("auto", "dense", "sparse"):
        raise ValueError(f"point source must be 'auto', 'dense' or 'sparse', got {source!r}")
    root, k = model.root, model.model_index
    fused = root / "dense" / str(k) / "fused.ply"
    unit = _thermal_unit(root)
    if source in ("auto", "dense"):
        if fused.is_file():
            if not _dense_is_current(model, root / "dense" / str(k) / "sparse"):
                message = (f"{fused} was made from other poses than sparse/{k} has now (the model was moved or "
                           f"remapped since): run `photogram dense {root}` again")
                if source == "dense":
                    raise ValueError(message)
                logger.warning("%s; using the sparse points", message)
            else:
                cloud = read_ply(fused)
                if len(cloud["points"]):
                    temp = cloud.get("temperature")
                    return PointCloud(cloud["points"], cloud.get("colors", None), None if temp is None else
                                      np.asarray(temp, dtype=np.float32), unit if temp is not None else None,
                                      "dense", fused)
                if source == "dense":
                    raise ValueError(f"{fused}: the dense cloud has no point")
        elif source == "dense":
            raise FileNotFoundError(f"{root}: no dense cloud {fused}; run `photogram dense {root}` first")
        else:
            logger.warning("%s: no dense cloud (%s): using the sparse points (run `photogram dense %s` for a "
                           "denser surface)", root, fused, root)
    rec = model.reconstruction
    ids = sorted(rec.points3d)
    if not ids:
        raise ValueError(f"{model.folder}: the model has no 3D point (and no dense cloud): nothing to make a surface "
                         f"or a point cloud of; run `photogram dense {root}`")
    xyz = np.array([rec.points3d[i].xyz for i in ids], dtype=np.float64).reshape(-1, 3)
    colors = np.array([rec.points3d[i].color for i in ids], dtype=np.uint8).reshape(-1, 3)
    temperature = None
    thermal = model.folder / "points3D_thermal.ply"
    if thermal.is_file():
        try:
            t = read_ply(thermal)
        except (OSError, ValueError) as err:
            logger.warning("%s is unreadable (%s): points exported without temperatures", thermal, err)
        else:
            if "temperature" in t and len(t["points"]) == len(xyz) and np.allclose(t["points"], xyz, atol=1e-4):
                temperature = np.asarray(t["temperature"], dtype=np.float32)
            elif "temperature" in t:
                logger.warning("%s does not hold the model's points (made before the model changed): points "
                               "exported without temperatures; run the thermal stage again", thermal)
    return PointCloud(xyz, colors, temperature, unit if temperature is not None else None, "sparse", model.folder)
