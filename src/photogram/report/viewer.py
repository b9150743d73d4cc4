"""The 3D viewer's scene: point clouds, mesh and camera frusta packed for ``assets/viewer.js``.

The viewer is three.js (npm ``three``) with our viewer code, bundled by esbuild at build time into
``assets/viewer.js`` (sources and the build command in the repository's ``viewer/`` folder), and
inlined into the report, so the page needs no network. The scene is one JSON document in a
``<script type="application/json" id="photogram-scene">`` block: arrays are base64 of little-endian
float32 (positions, scalar fields), uint8 (RGB) and uint32 (mesh faces).
"""

from __future__ import annotations

import base64
import json
import logging
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from photogram.scene.reconstruction import Reconstruction

logger = logging.getLogger(__name__)

SCALAR_FIELDS = ("temperature", "temperature_std", "temperature_offset_corrected")  # PLY fields shown as colour maps


def _ply_unit(path: Path) -> str:
    """The unit of the temperature fields, from the header comment "temperature unit: ..." (thermal stage)."""
    import re

    with open(path, "rb") as fh:
        head = fh.read(8192).decode("latin-1")
    match = re.search(r"comment temperature unit: ([^\r\n]*)", head)
    return match.group(1).strip() if match else ""


def _b64(array: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=np.dtype(dtype).newbyteorder("<")).tobytes()).decode()


@dataclass
class Layer:
    """One drawable: ``kind`` "points" or "mesh"; positions (N, 3), colours (N, 3) uint8, faces (F, 3),
    scalar fields by name with their unit."""

    name: str
    positions: np.ndarray
    colors: np.ndarray
    kind: str = "points"
    faces: np.ndarray | None = None
    scalars: dict[str, tuple[np.ndarray, str]] = field(default_factory=dict)
    visible: bool = True

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "kind": self.kind, "count": len(self.positions),
                               "visible": self.visible, "positions": _b64(self.positions, "f4"),
                               "colors": _b64(self.colors, "u1")}
        if self.faces is not None:
            out["faces"] = _b64(self.faces, "u4")
        if self.scalars:
            out["scalars"] = {k: {"values": _b64(v, "f4"), "unit": unit} for k, (v, unit) in self.scalars.items()}
        return out


def layer_from_ply(path: Path, name: str, max_points: int = 2_000_000) -> Layer:
    """A viewer layer from a PLY file (a mesh when it has faces; points subsampled to ``max_points``)."""
    from photogram.io.ply import read_ply

    ply = read_ply(path)
    points = ply["points"]
    colors = ply.get("colors")
    colors = colors[:, :3] if colors is not None else np.full((len(points), 3), 200, dtype=np.uint8)
    unit = _ply_unit(path) if any(k in ply for k in SCALAR_FIELDS) else ""
    scalars = {k: (np.asarray(ply[k], dtype=np.float32), unit) for k in SCALAR_FIELDS if k in ply}
    faces = ply.get("faces")
    if faces is not None and len(faces) and faces.shape[1] == 3:
        return Layer(name, points, colors, kind="mesh", faces=faces, scalars=scalars)
    if len(points) > max_points:
        keep = np.random.default_rng(0).choice(len(points), size=max_points, replace=False)
        points, colors = points[keep], colors[keep]
        scalars = {k: (v[keep], unit) for k, (v, unit) in scalars.items()}
    return Layer(name, points, colors, scalars=scalars)


def model_layer(model: Reconstruction, ply: Path | None = None) -> Layer:
    """The sparse points of ``model`` (from its ``points3D.ply`` when given, or the thermal stage's
    ``points3D_thermal.ply`` beside it, which carries the temperatures)."""
    if ply is not None and (ply.parent / "points3D_thermal.ply").is_file():
        ply = ply.parent / "points3D_thermal.ply"
    if ply is not None and ply.is_file():
        try:
            return layer_from_ply(ply, "sparse points")
        except (OSError, ValueError) as err:
            logger.warning("report: %s unreadable (%s); using the model's points", ply, err)
    points = np.array([p.xyz for p in model.points3d.values()]).reshape(-1, 3)
    colors = np.array([p.color for p in model.points3d.values()], dtype=np.uint8).reshape(-1, 3)
    return Layer("sparse points", points, colors)


def _thumbnail(path: Path, size: int) -> str | None:
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        return None
    if image.dtype != np.uint8:  # 16-bit (thermal): stretch for display only
        f = image.astype(np.float64)
        lo, hi = np.percentile(f, [1, 99])
        image = np.clip((f - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    h, w = image.shape[:2]
    scale = size / max(h, w)
    image = cv2.resize(image, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 80])
    return "data:image/jpeg;base64," + base64.b64encode(data.tobytes()).decode() if ok else None


def camera_entries(model: Reconstruction, image_dir: Path | None, thumbnail_size: int = 192,
                   max_thumbnails: int = 400, info: dict[str, dict[str, Any]] | None = None) -> list[dict]:
    """One entry per registered image: centre, world_from_cam rotation, pinhole part, thumbnail, info."""
    ids = model.registered_image_ids()
    with_thumbnails = image_dir is not None and len(ids) <= max_thumbnails
    out = []
    for image_id in ids:
        image = model.images[image_id]
        camera = model.cameras[image.camera_id]
        K = camera.calibration_matrix()
        pose = image.cam_from_world
        entry = {"name": image.name, "center": pose.projection_center().tolist(),
                 "world_from_cam": pose.rotation.T.reshape(-1).tolist(), "width": camera.width,
                 "height": camera.height, "focal": float(K[0, 0]), "cx": float(K[0, 2]), "cy": float(K[1, 2]),
                 "info": (info or {}).get(image.name, {})}
        if with_thumbnails:
            thumb = _thumbnail(image_dir / image.name, thumbnail_size)
            if thumb:
                entry["thumbnail"] = thumb
        out.append(entry)
    return out


def up_direction(model: Reconstruction) -> np.ndarray:
    """World 'up' of a model: minus the mean of the cameras' y axes (image rows point down)."""
    ys = [model.images[i].cam_from_world.rotation[1] for i in model.registered_image_ids()]
    up = -np.mean(ys, axis=0) if ys else np.array([0.0, -1.0, 0.0])
    norm = np.linalg.norm(up)
    return up / norm if norm > 1e-9 else np.array([0.0, -1.0, 0.0])


def scene_json(layers: list[Layer], cameras: list[dict], up: np.ndarray, title: str) -> str:
    """The viewer's scene document (see the module docstring), with robust bounds of the points."""
    visible = [layer.positions for layer in layers if len(layer.positions)]
    bounds = None
    if visible:
        allp = np.concatenate(visible)
        bounds = [np.percentile(allp, 2, axis=0).tolist(), np.percentile(allp, 98, axis=0).tolist()]
    doc = {"title": title, "up": np.asarray(up, dtype=float).tolist(), "layers": [lay.to_json() for lay in layers],
           "cameras": cameras, "bounds": bounds}
    # "</" cannot appear inside a <script> block
    return json.dumps(doc, separators=(",", ":")).replace("</", "<\\/")


def viewer_script() -> str:
    """The bundled viewer (three.js + ours), to inline in the page."""
    return resources.files("photogram.report").joinpath("assets/viewer.js").read_text(encoding="utf-8")


VIEWER_CSS = """
#photogram-viewer { position: relative; width: 100%; height: 560px; background: #101418; border-radius: 6px;
  overflow: hidden; }
#photogram-viewer canvas { display: block; }
.pg-panel { position: absolute; top: 8px; left: 8px; background: rgba(255,255,255,0.88); padding: 8px 10px;
  border-radius: 6px; font: 12px system-ui, sans-serif; line-height: 1.6; }
.pg-info { position: absolute; top: 8px; right: 8px; width: 220px; background: rgba(255,255,255,0.92);
  padding: 8px; border-radius: 6px; font: 12px system-ui, sans-serif; }
.pg-info img { width: 100%; margin: 4px 0; border-radius: 3px; }
.pg-error { position: absolute; top: 40%; left: 10%; right: 10%; color: #f3c9c9; text-align: center;
  font: 14px system-ui, sans-serif; }
.pg-colourbar { display: flex; align-items: center; gap: 6px; }
.pg-gradient { display: inline-block; width: 90px; height: 10px;
  background: linear-gradient(90deg, #440154, #3b528b, #21918c, #5ec962, #fde725); }
"""
