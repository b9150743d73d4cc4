"""Writing calibrations: OpenCV FileStorage YAML and COLMAP camera lines.

Both files are read back by :func:`photogram.io.camera_files.read_camera_file` (hence by
``photogram reconstruct --camera``) to the same camera:

* the YAML follows OpenCV's ``calibration`` sample (``camera_matrix``, ``distortion_coefficients``,
  ``image_width``, ``image_height``, ...) in OpenCV's pixel convention (top-left pixel centre at
  (0, 0)), so OpenCV tools read it too;
* the COLMAP ``cameras.txt`` line is in COLMAP's convention (principal point +0.5 px), the one
  photogram uses internally.

All files are written atomically (:mod:`photogram.io.atomic`).
"""

from __future__ import annotations

import datetime
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.io.atomic import atomic_write_text
from photogram.io.colmap_model import cameras_text

__all__ = ["camera_file_paths", "opencv_yaml_text", "write_colmap_camera", "write_opencv_yaml"]


def opencv_yaml_text(entries: Mapping[str, Any]) -> str:
    """An OpenCV FileStorage YAML document of ``entries``.

    Values may be numpy arrays (written as ``!!opencv-matrix``; 1-D arrays as a column), ints,
    floats, strings, or lists of strings; keys must be valid FileStorage names.
    """
    fs = cv2.FileStorage("calibration.yaml", cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY)
    try:
        for key, value in entries.items():
            if isinstance(value, np.ndarray):
                array = np.asarray(value, dtype=np.float64)
                fs.write(key, array.reshape(-1, 1) if array.ndim == 1 else array)
            elif isinstance(value, (bool, np.bool_)):
                fs.write(key, int(value))
            elif isinstance(value, (int, np.integer)):
                fs.write(key, int(value))
            elif isinstance(value, (float, np.floating)):
                fs.write(key, float(value))
            elif isinstance(value, str):
                fs.write(key, value)
            elif isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
                fs.startWriteStruct(key, cv2.FILE_NODE_SEQ)
                for v in value:
                    fs.write("", v)
                fs.endWriteStruct()
            else:
                raise TypeError(f"opencv_yaml_text: cannot write {key!r} of type {type(value).__name__}")
        return fs.releaseAndGetString()
    except BaseException:
        fs.release()
        raise


def write_opencv_yaml(path: str | os.PathLike, camera: Camera, extra: Mapping[str, Any] | None = None,
                      dist_length: int | None = None) -> Path:
    """Write ``camera`` as an OpenCV calibration YAML (OpenCV pixel convention), atomically.

    Args:
        path: the .yaml / .yml file.
        camera: the camera, photogram convention (converted by :meth:`Camera.to_opencv`).
        extra: further entries written after the camera (errors, board, flags, ...).
        dist_length: length of the written distortion vector (4, 5 or 8, as ``cv2.calibrateCamera``
            returns it for the model; default: :meth:`Camera.to_opencv`'s, 5 zeros without distortion).
    Returns:
        the path.
    Raises:
        ValueError: ``dist_length`` would drop a non-zero coefficient.
    """
    K, dist = camera.to_opencv()
    if dist_length is not None:
        if np.any(dist[dist_length:] != 0.0):
            raise ValueError(f"write_opencv_yaml: the {camera.model} camera has non-zero distortion beyond "
                             f"coefficient {dist_length}: {dist.tolist()}")
        dist = np.concatenate([dist, np.zeros(max(0, dist_length - dist.size))])[:dist_length]
    entries: dict[str, Any] = {
        "calibration_time": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "image_width": camera.width,
        "image_height": camera.height,
        "camera_matrix": K,
        "distortion_coefficients": dist if dist.size else np.zeros(5),
        "photogram_model": camera.model,
        "pixel_convention": "opencv (top-left pixel centre at (0, 0))",
    }
    entries.update(extra or {})
    path = Path(path)
    atomic_write_text(path, opencv_yaml_text(entries))
    return path


def write_colmap_camera(path: str | os.PathLike, camera: Camera, camera_id: int = 1) -> Path:
    """Write ``camera`` as a COLMAP ``cameras.txt`` (one line, COLMAP pixel convention), atomically."""
    path = Path(path)
    cam = camera.copy()
    cam.camera_id = camera_id
    atomic_write_text(path, cameras_text({camera_id: cam}))
    return path


def camera_file_paths(output: str | os.PathLike) -> tuple[Path, Path]:
    """(YAML path, COLMAP path) for an output name: ``camera.yaml`` -> (camera.yaml, camera.txt);
    ``camera.txt`` -> (camera.yaml, camera.txt); any other name gets both suffixes added."""
    output = Path(output)
    suffix = output.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return output, output.with_suffix(".txt")
    if suffix == ".txt":
        return output.with_suffix(".yaml"), output
    return output.with_name(output.name + ".yaml"), output.with_name(output.name + ".txt")
