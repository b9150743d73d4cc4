"""Agisoft Metashape "cameras" XML exports (document version 1.x): adjusted camera poses, markers
(ground control points) and their image measurements.

Layout read here (the file ``File > Export > Cameras`` writes; Metashape manual, "Camera calibration
export"):

- ``chunk/cameras/camera[@id, @label]/transform``: 16 numbers, a row-major 4x4 CAMERA-TO-CHUNK matrix
  (camera frame x right, y down, z forward, as ours);
- ``chunk/components/component/transform`` (or ``chunk/transform``): the chunk-to-world similarity
  ``X_world = scale · R · X_chunk + translation`` (``rotation`` 9 numbers row-major);
- ``chunk/markers/marker[@id, @label]/reference[@x, @y, @z, @enabled]``: a marker's world coordinates
  (``enabled="false"``: a check point, not used as control in Metashape's adjustment);
- ``chunk/frames/frame/markers/marker[@marker_id]/location[@camera_id, @x, @y]``: image measurements
  in pixels. Metashape's image frame has the top-left pixel centre at (0.5, 0.5), which is photogram's
  (COLMAP) convention, so they are used as they are.

Cameras without a transform (not aligned in Metashape) are left out.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.geometry.rigid import Rigid3, Sim3

__all__ = ["MetashapeDocument", "MetashapeMarker", "read_metashape_cameras"]

PathLike = str | os.PathLike


@dataclass
class MetashapeMarker:
    """A marker: its label, world reference (or None), whether Metashape used it as control, and its
    image measurements by camera label (pixels, photogram convention)."""

    label: str
    reference: np.ndarray | None
    enabled: bool
    measurements: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class MetashapeDocument:
    """The poses and markers of a Metashape cameras export.

    Attributes:
        cam_from_world: camera label -> pose in the WORLD frame (metres of the reference system), the
            chunk transform applied; the rotation is orthonormal (the similarity's scale only moves
            the camera centres).
        cam_from_chunk: camera label -> pose in the chunk frame (the raw transforms, inverted).
        world_from_chunk: the chunk-to-world similarity (identity when the file has none).
        focal_length: label -> focal length in pixels of the camera's sensor (adjusted calibration).
        markers: label -> :class:`MetashapeMarker`.
    """

    cam_from_world: dict[str, Rigid3]
    cam_from_chunk: dict[str, Rigid3]
    world_from_chunk: Sim3
    focal_length: dict[str, float]
    markers: dict[str, MetashapeMarker]


def _numbers(text: str | None, count: int, where: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in (text or "").split()], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{where}: expected {count} numbers, got {text!r}") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise ValueError(f"{where}: expected {count} finite numbers, got {values.size}")
    return values


def _similarity(node: ET.Element | None, where: str) -> Sim3:
    if node is None:
        return Sim3()
    rotation = node.findtext("rotation")
    translation = node.findtext("translation")
    scale = node.findtext("scale")
    R = _numbers(rotation, 9, f"{where}: <rotation>").reshape(3, 3) if rotation is not None else np.eye(3)
    t = _numbers(translation, 3, f"{where}: <translation>") if translation is not None else np.zeros(3)
    s = float(_numbers(scale, 1, f"{where}: <scale>")[0]) if scale is not None else 1.0
    return Sim3(s, R, t)


def read_metashape_cameras(path: PathLike) -> MetashapeDocument:
    """Read a Metashape cameras XML export (see the module docstring).

    World poses: with chunk_from_cam = [R_c | t_c] and world_from_chunk = (s, R, t), a camera centre
    is C = s R t_c + t and cam_from_world = (R_c^T R^T, −R_c^T R^T C).

    Raises:
        ValueError: naming the file: invalid XML, no ``<chunk>``, malformed numbers.
    """
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise ValueError(f"{path}: invalid XML: {err}") from None
    chunk = root.find("chunk") if root.tag == "document" else (root if root.tag == "chunk" else None)
    if chunk is None:
        raise ValueError(f"{path}: not a Metashape cameras export (no <chunk>; root <{root.tag}>)")
    component = chunk.find("components/component/transform")
    world_from_chunk = _similarity(component if component is not None else chunk.find("transform"), str(path))
    sensors = {}
    for sensor in chunk.findall("sensors/sensor"):
        f = sensor.findtext("calibration/f")
        if f is not None:
            sensors[sensor.get("id")] = float(f)
    cam_from_chunk, cam_from_world, focal, labels = {}, {}, {}, {}
    s, R, t = world_from_chunk.scale, world_from_chunk.rotation, world_from_chunk.translation
    for camera in chunk.findall("cameras/camera"):
        label = camera.get("label")
        labels[camera.get("id")] = label
        text = camera.findtext("transform")
        if label is None or text is None:
            continue
        M = _numbers(text, 16, f"{path}: camera {label!r} <transform>").reshape(4, 4)
        Rc = M[:3, :3]
        # Metashape stores orthonormal rotations; re-orthonormalise against print rounding
        U, _, Vt = np.linalg.svd(Rc)
        Rc = U @ Vt
        chunk_from_cam = Rigid3(Rc, M[:3, 3])
        cam_from_chunk[label] = chunk_from_cam.inverse()
        centre = s * (R @ M[:3, 3]) + t
        R_cw = Rc.T @ R.T
        cam_from_world[label] = Rigid3(R_cw, -R_cw @ centre)
        if camera.get("sensor_id") in sensors:
            focal[label] = sensors[camera.get("sensor_id")]
    markers: dict[str, MetashapeMarker] = {}
    ids = {}
    for marker in chunk.findall("markers/marker"):
        label = marker.get("label") or marker.get("id")
        ref = marker.find("reference")
        xyz = None
        enabled = True
        if ref is not None and all(ref.get(k) is not None for k in "xyz"):
            xyz = np.array([float(ref.get(k)) for k in "xyz"])
            enabled = ref.get("enabled", "true").lower() != "false"
        markers[label] = MetashapeMarker(label, xyz, enabled)
        ids[marker.get("id")] = label
    for frame_marker in chunk.findall("frames/frame/markers/marker"):
        label = ids.get(frame_marker.get("marker_id"))
        if label is None:
            continue
        for loc in frame_marker.findall("location"):
            camera_label = labels.get(loc.get("camera_id"))
            if camera_label is None or loc.get("x") is None or loc.get("y") is None:
                continue
            if loc.get("valid", "true").lower() == "false":
                continue
            markers[label].measurements[camera_label] = np.array([float(loc.get("x")), float(loc.get("y"))])
    return MetashapeDocument(cam_from_world, cam_from_chunk, world_from_chunk, focal, markers)
