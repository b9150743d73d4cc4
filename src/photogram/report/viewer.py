"""The 3D viewer's scene: point clouds, mesh and camera frusta packed for ``assets/viewer.js``.

The viewer is three.js (npm ``three``) with our viewer code, bundled by esbuild at build time into
``assets/viewer.js`` (sources and the build command in the repository's ``viewer/`` folder), and
inlined into the report, so the page needs no network. The scene is one JSON document in a
``<script type="application/json" id="photogram-scene">`` block: arrays are base64 of little-endian
float32 (positions, scalar fields, texture coordinates), uint8 (RGB) and uint32 (mesh faces).

A textured mesh (the mesh stage's ``dense/<k>/textured.glb``, :func:`textured_layer`) is a layer of
kind ``"textured_mesh"``: the glTF's wedge positions (T, 3), its ``TEXCOORD_0`` (T, 2) (glTF
convention: origin at the top-left of the atlas, so the viewer loads the texture with ``flipY``
off), its faces (F, 3) and ``textures``: ``{"colour": {...}}`` with the atlas as an image data URL
and, when the thermal float atlas exists (``textured_thermal.json`` and its colour-mapped
``textured_thermal_preview.png``), ``"thermal": {...}`` with its scale (min, max, unit, colour-map
gradient). Positions are photogram's world frame (y down, COLMAP), as every other layer's.

Page size: a textured mesh adds ``4/3 * (12 T + 8 T + 12 F)`` bytes of geometry and each texture
``4/3`` of its image: the atlas PNG as the mesh stage wrote it when its longer side is at most
:data:`MAX_TEXTURE_SIZE` and it is at most :data:`TEXTURE_BUDGET_BYTES`; otherwise it is downscaled
to that side (INTER_AREA) and re-encoded, as JPEG (quality :data:`TEXTURE_JPEG_QUALITY`) when the
PNG would still exceed the budget. The viewer's legend says when that happened.
"""

from __future__ import annotations

import base64
import json
import logging
import struct
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from photogram.scene.reconstruction import Reconstruction

logger = logging.getLogger(__name__)

MAX_TEXTURE_SIZE = 4096  # longest side in pixels of a texture embedded in the page (WebGL-safe)
TEXTURE_BUDGET_BYTES = 4_000_000  # a texture larger than this (encoded) is re-encoded as JPEG for the page
TEXTURE_JPEG_QUALITY = 90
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
    """One drawable: ``kind`` "points", "mesh" or "textured_mesh"; positions (N, 3), colours (N, 3)
    uint8 ((0, 3) for a textured mesh), faces (F, 3), scalar fields by name with their unit; a textured
    mesh has ``uvs`` (N, 2) in [0, 1] (glTF convention, origin top-left) and ``textures`` by name
    ("colour", "thermal"), each a dict with ``image`` (a data URL) and what the legend shows."""

    name: str
    positions: np.ndarray
    colors: np.ndarray
    kind: str = "points"
    faces: np.ndarray | None = None
    scalars: dict[str, tuple[np.ndarray, str]] = field(default_factory=dict)
    visible: bool = True
    uvs: np.ndarray | None = None
    textures: dict[str, dict[str, Any]] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "kind": self.kind, "count": len(self.positions),
                               "visible": self.visible, "positions": _b64(self.positions, "f4"),
                               "colors": _b64(self.colors, "u1")}
        if self.faces is not None:
            out["faces"] = _b64(self.faces, "u4")
        if self.scalars:
            out["scalars"] = {k: {"values": _b64(v, "f4"), "unit": unit} for k, (v, unit) in self.scalars.items()}
        if self.uvs is not None:
            out["uvs"] = _b64(self.uvs, "f4")
        if self.textures:
            out["textures"] = self.textures
        if self.faces is not None:
            out["num_faces"] = len(self.faces)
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


_GLB_COMPONENTS = {5126: np.dtype("<f4"), 5125: np.dtype("<u4"), 5123: np.dtype("<u2"), 5121: np.dtype("u1")}
_GLB_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}


def read_glb_mesh(path: Path) -> dict[str, Any]:
    """The first primitive of a binary glTF 2.0 file as :func:`photogram.dense.texture.glb_bytes`
    writes it (triangles, POSITION, TEXCOORD_0, indices, a baseColorTexture embedded in the BIN chunk).

    Returns:
        {"positions": (T, 3) float32, "uvs": (T, 2) float32 (glTF convention, origin top-left),
        "faces": (F, 3) uint32, "image": the texture's encoded bytes, "mime": its media type}.
    Raises:
        ValueError: not such a file (the message names it and the problem).
    """
    data = Path(path).read_bytes()
    try:
        magic, version, length = struct.unpack_from("<III", data, 0)
        if magic != 0x46546C67 or version != 2 or length > len(data):
            raise ValueError("not a binary glTF 2.0 file")
        json_len, json_type = struct.unpack_from("<II", data, 12)
        bin_len, bin_type = struct.unpack_from("<II", data, 20 + json_len)
        if json_type != 0x4E4F534A or bin_type != 0x004E4942:
            raise ValueError("missing JSON or BIN chunk")
        gltf = json.loads(data[20:20 + json_len])
        binary = data[28 + json_len:28 + json_len + bin_len]
        primitive = gltf["meshes"][0]["primitives"][0]
        if primitive.get("mode", 4) != 4:
            raise ValueError("the primitive is not a triangle list")

        def view_bytes(index: int) -> bytes:
            view = gltf["bufferViews"][index]
            start = view.get("byteOffset", 0)
            if view.get("buffer", 0) != 0 or start + view["byteLength"] > len(binary):
                raise ValueError(f"buffer view {index} is outside the BIN chunk")
            return binary[start:start + view["byteLength"]]

        def accessor(index: int) -> np.ndarray:
            acc = gltf["accessors"][index]
            dtype, width = _GLB_COMPONENTS[acc["componentType"]], _GLB_WIDTHS[acc["type"]]
            view = gltf["bufferViews"][acc["bufferView"]]
            if view.get("byteStride", dtype.itemsize * width) != dtype.itemsize * width or acc.get("normalized"):
                raise ValueError(f"accessor {index}: interleaved or normalised data is not supported")
            raw = view_bytes(acc["bufferView"])
            start, count = acc.get("byteOffset", 0), acc["count"]
            return np.frombuffer(raw, dtype=dtype, count=count * width, offset=start).reshape(count, width)

        positions = accessor(primitive["attributes"]["POSITION"]).astype(np.float32)
        uvs = accessor(primitive["attributes"]["TEXCOORD_0"]).astype(np.float32)
        faces = accessor(primitive["indices"]).astype(np.uint32).reshape(-1, 3)
        material = gltf["materials"][primitive["material"]]
        texture = gltf["textures"][material["pbrMetallicRoughness"]["baseColorTexture"]["index"]]
        image = gltf["images"][texture["source"]]
        encoded = view_bytes(image["bufferView"])
    except (KeyError, IndexError, TypeError, struct.error) as err:
        raise ValueError(f"{path}: not a textured glTF mesh photogram can read ({type(err).__name__}: {err})") from err
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from err
    if len(positions) != len(uvs) or (len(faces) and int(faces.max()) >= len(positions)):
        raise ValueError(f"{path}: inconsistent mesh ({len(positions)} positions, {len(uvs)} texture "
                         f"coordinates, indices up to {int(faces.max()) if len(faces) else 0})")
    return {"positions": positions, "uvs": uvs, "faces": faces, "image": encoded,
            "mime": image.get("mimeType", "image/png")}


def page_texture(encoded: bytes, mime: str = "image/png", max_size: int = MAX_TEXTURE_SIZE,
                 budget: int = TEXTURE_BUDGET_BYTES) -> dict[str, Any]:
    """An encoded texture image made fit for the page (see the module docstring: at most ``max_size``
    pixels on its longer side, re-encoded as JPEG when over ``budget`` bytes).

    Returns:
        {"image": data URL, "width", "height": the embedded size in pixels, "source_width",
        "source_height": the file's, "note": what was changed ("" when embedded as it is)}.
    Raises:
        ValueError: the bytes are not an image OpenCV can decode.
    """
    image = cv2.imdecode(np.frombuffer(encoded, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise ValueError("the texture image cannot be decoded")
    h, w = image.shape[:2]
    out: dict[str, Any] = {"source_width": w, "source_height": h}
    if max(h, w) <= max_size and len(encoded) <= budget:
        return out | {"image": f"data:{mime};base64," + base64.b64encode(encoded).decode(), "width": w,
                      "height": h, "note": ""}
    notes = []
    if max(h, w) > max_size:
        scale = max_size / max(h, w)
        image = cv2.resize(image, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)
        notes.append(f"downscaled for the page from {w}x{h} to {image.shape[1]}x{image.shape[0]}")
    ok, buf = cv2.imencode(".png", image)
    mime = "image/png"
    if not ok or len(buf) > budget:
        ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, TEXTURE_JPEG_QUALITY])
        mime = "image/jpeg"
        notes.append(f"JPEG quality {TEXTURE_JPEG_QUALITY} (the PNG is over {budget / 1e6:.0f} MB)")
    if not ok:
        raise ValueError("the texture image cannot be re-encoded")
    return out | {"image": f"data:{mime};base64," + base64.b64encode(buf.tobytes()).decode(),
                  "width": image.shape[1], "height": image.shape[0], "note": "; ".join(notes)}


def colormap_gradient(colormap: int | str, stops: int = 9) -> list[str]:
    """``stops`` CSS colours (#rrggbb, low to high) of an OpenCV colour map, given by id
    (``cv2.COLORMAP_*``) or name ("inferno"); [] when unknown."""
    cmap = getattr(cv2, f"COLORMAP_{colormap.upper()}", None) if isinstance(colormap, str) else colormap
    if isinstance(cmap, bool) or not isinstance(cmap, (int, np.integer)):
        return []
    try:
        ramp = cv2.applyColorMap(np.linspace(0, 255, stops).round().astype(np.uint8).reshape(-1, 1), int(cmap))
    except cv2.error:
        return []
    return [f"#{r:02x}{g:02x}{b:02x}" for b, g, r in ramp.reshape(-1, 3)]


def _thermal_texture(folder: Path, atlas_hw: tuple[int, int], problems: list[str]) -> dict[str, Any] | None:
    """The thermal texture of ``folder/textured.glb``: the colour-mapped preview of the float atlas
    (``textured_thermal.json`` + its preview PNG), or None when absent or unusable (why in ``problems``)."""
    meta_path = folder / "textured_thermal.json"
    if not meta_path.is_file():
        return None
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        if not isinstance(meta, dict):
            raise ValueError("not a JSON object")
        preview = folder / str(meta.get("preview") or "textured_thermal_preview.png")
        shape = meta.get("shape")
        if shape is not None and tuple(int(v) for v in shape[:2]) != tuple(atlas_hw):
            raise ValueError(f"its atlas is {shape[1]}x{shape[0]}, the mesh's {atlas_hw[1]}x{atlas_hw[0]} "
                             "(from an earlier texturing?)")
        texture = page_texture(preview.read_bytes())
        lo, hi = float(meta["min"]), float(meta["max"])
    except (OSError, ValueError, KeyError, TypeError, IndexError) as err:
        problems.append(f"{meta_path.name} in {folder}: thermal texture not shown ({err})")
        return None
    colormap = meta.get("colormap", cv2.COLORMAP_INFERNO)
    out = texture | {"min": lo, "max": hi, "unit": str(meta.get("unit") or ""), "colormap": colormap,
                     "gradient": colormap_gradient(colormap)}
    if "offsets_applied" in meta:
        out["offsets_applied"] = meta["offsets_applied"]
    if meta.get("falloff_applied"):
        out["note"] = "; ".join(filter(None, [out.get("note"), "the camera's radial fall-off removed as well"]))
    return out


def textured_layer(folder: Path, name: str, problems: list[str] | None = None) -> Layer | None:
    """The textured mesh of a dense folder (``folder/textured.glb``) as a viewer layer, with its colour
    atlas and, when present, the thermal one (see the module docstring); None without a ``textured.glb``.

    Args:
        folder: a ``dense/<k>/`` folder.
        name: the layer's name in the viewer.
        problems: gets a line for a thermal texture that exists but cannot be shown.
    Raises:
        OSError, ValueError: the ``.glb`` or its texture cannot be read.
    """
    path = Path(folder) / "textured.glb"
    if not path.is_file():
        return None
    mesh = read_glb_mesh(path)
    try:
        colour = page_texture(mesh["image"], mesh["mime"])
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from err
    textures = {"colour": colour}
    thermal = _thermal_texture(Path(folder), (colour["source_height"], colour["source_width"]),
                               problems if problems is not None else [])
    if thermal is not None:
        textures["thermal"] = thermal
    return Layer(name, mesh["positions"], np.zeros((0, 3), dtype=np.uint8), kind="textured_mesh",
                 faces=mesh["faces"], uvs=mesh["uvs"], textures=textures)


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
    from photogram.io.images import ImageReadError, read_image

    try:  # the package's reader: OpenCV alone rejects (loudly, on stderr) TIFFs that Pillow reads
        image = read_image(path)
    except (ImageReadError, OSError):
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
.pg-note { max-width: 260px; color: #495057; font-size: 11px; line-height: 1.35; }
"""
