"""Undistortion: images and models of distorted cameras turned into ideal PINHOLE ones.

Dense matching and radiance fields assume pinhole cameras. :func:`undistorted_camera` gives the
PINHOLE camera that sees what the distorted camera sees (same focal lengths; the image size and
principal point chosen from the undistorted image border, as COLMAP's ``UndistortCamera``);
:func:`undistortion_maps` the ``cv2.remap`` tables from it to the original image, computed with
photogram's own camera models (any model, fisheye included: one vectorised projection per output
pixel, no iteration); :func:`undistort_image` and :func:`undistort_points` apply them.

Two entry points write results to a folder:

* :func:`undistort_images`: a folder (or list) of images taken with one known camera ->
  ``OUT/images/`` and ``OUT/cameras.txt`` (the PINHOLE camera, COLMAP line);
* :func:`undistort_workspace`: a reconstructed workspace -> ``OUT/images/`` and ``OUT/sparse/`` (the
  COLMAP model with PINHOLE cameras and undistorted keypoints: COLMAP's ``image_undistorter`` layout).

The undistorted box: the border of the original image, undistorted, gives an inner box (every pixel
valid) and an outer box (every source pixel kept); ``alpha`` interpolates between them (0: inner,
no blank pixels; 1: outer), like ``cv2.getOptimalNewCameraMatrix``'s alpha and COLMAP's
``blank_pixels``. Pixels follow photogram's convention (COLMAP, top-left pixel centre (0.5, 0.5)).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.io.images import ImageReadError, read_image, write_image

__all__ = [
    "UndistortOptions",
    "source_pixels",
    "undistort_image",
    "undistort_images",
    "undistort_points",
    "undistort_reconstruction",
    "undistort_workspace",
    "undistorted_camera",
    "undistortion_maps",
]

logger = logging.getLogger(__name__)

_INTERPOLATION = {"nearest": cv2.INTER_NEAREST, "linear": cv2.INTER_LINEAR, "cubic": cv2.INTER_CUBIC,
                  "lanczos": cv2.INTER_LANCZOS4}


@dataclass(frozen=True)
class UndistortOptions:
    """Options of the undistortion.

    Attributes:
        alpha: 0 keeps only valid pixels (the inner box), 1 keeps every source pixel (the outer box,
            with blank corners), in between interpolates.
        max_scale: the undistorted image is at most this many times the original size per axis
            (strong fisheye distortion would otherwise make it huge).
        interpolation: "nearest", "linear", "cubic" or "lanczos".
    """

    alpha: float = 0.0
    max_scale: float = 2.0
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        if not 0.0 <= self.alpha <= 1.0:
            raise ValueError(f"undistort alpha must be in [0, 1], got {self.alpha}")
        if not self.max_scale >= 1.0:
            raise ValueError(f"undistort max_scale must be at least 1, got {self.max_scale}")
        if self.interpolation not in _INTERPOLATION:
            raise ValueError(f"unknown interpolation {self.interpolation!r}; use one of {', '.join(_INTERPOLATION)}")


def _border_pixels(width: int, height: int) -> tuple[np.ndarray, ...]:
    xs = np.arange(width) + 0.5
    ys = np.arange(height) + 0.5
    left = np.column_stack([np.full(height, 0.5), ys])
    right = np.column_stack([np.full(height, width - 0.5), ys])
    top = np.column_stack([xs, np.full(width, 0.5)])
    bottom = np.column_stack([xs, np.full(width, height - 0.5)])
    return left, right, top, bottom


def undistorted_camera(camera: Camera, alpha: float = 0.0, max_scale: float = 2.0) -> Camera:
    """The PINHOLE camera of the undistorted image of ``camera``.

    Args:
        camera: any photogram camera.
        alpha: 0 (inner box, no blank pixels) … 1 (outer box, every source pixel), see the module docstring.
        max_scale: cap on the new size per axis relative to the original.
    Returns:
        a PINHOLE camera with the same focal lengths and ``camera_id``; for a camera without
        distortion, the same image (size and principal point unchanged).
    Raises:
        ValueError: the border cannot be undistorted (the model has no inverse there).
    """
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha must be in [0, 1], got {alpha}")
    fx, fy = camera.focal_length_x, camera.focal_length_y
    cx, cy = camera.principal_point
    if camera.model_class.opencv_kind != "fisheye" and not np.any(camera.extra_params):
        return Camera("PINHOLE", camera.width, camera.height, [fx, fy, cx, cy], camera.camera_id)
    f = np.array([fx, fy])
    pp = camera.principal_point

    def ideal(px: np.ndarray) -> np.ndarray:
        out = camera.cam_from_img(px) * f + pp
        if not np.all(np.isfinite(out)):
            raise ValueError(f"cannot undistort the image border of the {camera.model} camera (no inverse there)")
        return out

    left, right, top, bottom = (ideal(b) for b in _border_pixels(camera.width, camera.height))
    inner = np.array([left[:, 0].max(), top[:, 1].max(), right[:, 0].min(), bottom[:, 1].min()])
    outer = np.array([left[:, 0].min(), top[:, 1].min(), right[:, 0].max(), bottom[:, 1].max()])
    box = (1.0 - alpha) * inner + alpha * outer  # x0, y0, x1, y1 in the ideal (pinhole) pixels of the same K
    # the pixel centres 0.5 .. w-0.5 span w-1: extend the box by half a pixel each side
    x0, y0, x1, y1 = box[0] - 0.5, box[1] - 0.5, box[2] + 0.5, box[3] + 0.5
    max_w, max_h = max_scale * camera.width, max_scale * camera.height
    if x1 - x0 > max_w:
        x0, x1 = cx - max_w * (cx - x0) / (x1 - x0), cx + max_w * (x1 - cx) / (x1 - x0)
    if y1 - y0 > max_h:
        y0, y1 = cy - max_h * (cy - y0) / (y1 - y0), cy + max_h * (y1 - cy) / (y1 - y0)
    width, height = max(1, round(x1 - x0)), max(1, round(y1 - y0))
    if width < 2 or height < 2 or x1 <= x0 or y1 <= y0:
        raise ValueError(f"the undistorted {camera.model} image is empty (box {box.tolist()}); try alpha = 1")
    return Camera("PINHOLE", width, height, [fx, fy, cx - x0, cy - y0], camera.camera_id)


def source_pixels(camera: Camera, pinhole: Camera) -> np.ndarray:
    """(H' * W', 2) float64, row-major over ``pinhole``'s pixels: the position (COLMAP convention, pixel
    centres at +0.5) in ``camera``'s image of the ray through each pixel centre of ``pinhole`` (same
    centre and orientation); NaN where the camera model has no projection."""
    ys, xs = np.mgrid[0:pinhole.height, 0:pinhole.width]
    pixels = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    return camera.img_from_cam(pinhole.unproject(pixels))


def undistortion_maps(camera: Camera, pinhole: Camera) -> tuple[np.ndarray, np.ndarray]:
    """``cv2.remap`` tables (map_x, map_y), float32 (H', W') of ``pinhole``'s size: for every pixel of
    the undistorted image, the OpenCV pixel of the original image that sees the same ray
    (:func:`source_pixels`)."""
    src = source_pixels(camera, pinhole) - 0.5  # OpenCV convention for remap
    src = np.where(np.isfinite(src), src, -1e6).astype(np.float32)
    return (src[:, 0].reshape(pinhole.height, pinhole.width), src[:, 1].reshape(pinhole.height, pinhole.width))


def undistort_image(image: np.ndarray, camera: Camera, pinhole: Camera | None = None,
                    maps: tuple[np.ndarray, np.ndarray] | None = None, interpolation: str = "linear") -> np.ndarray:
    """The undistorted image (pixels outside the original are black).

    Args:
        image: (H, W[, C]) image of ``camera`` (any dtype ``cv2.remap`` takes).
        camera: its camera.
        pinhole: the target camera (default :func:`undistorted_camera` with alpha 0).
        maps: precomputed :func:`undistortion_maps` (for many images of one camera).
        interpolation: see :class:`UndistortOptions`.
    Raises:
        ValueError: the image size is not the camera's.
    """
    if (image.shape[1], image.shape[0]) != (camera.width, camera.height):
        raise ValueError(f"undistort_image: the image is {image.shape[1]}x{image.shape[0]}, the camera "
                         f"{camera.width}x{camera.height}")
    if maps is None:
        maps = undistortion_maps(camera, pinhole or undistorted_camera(camera))
    return cv2.remap(image, maps[0], maps[1], _INTERPOLATION[interpolation], borderMode=cv2.BORDER_CONSTANT)


def undistort_points(pixels: np.ndarray, camera: Camera, pinhole: Camera) -> np.ndarray:
    """(N, 2) pixels of ``camera`` -> (N, 2) pixels of the undistorted ``pinhole`` camera (NaN where
    the undistortion has no solution)."""
    return pinhole.img_from_cam(camera.unproject(np.asarray(pixels, dtype=np.float64).reshape(-1, 2)))


def _write_image(path: Path, image: np.ndarray) -> None:
    """Write an undistorted image in the format of its name (PNG for a format not listed; JPEG at quality 95)."""
    ext = path.suffix.lower() if path.suffix.lower() in (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp") else ".png"
    params = [cv2.IMWRITE_JPEG_QUALITY, 95] if ext in (".jpg", ".jpeg") else []
    write_image(path.with_suffix(ext) if ext != path.suffix.lower() else path, image, params, suffix=ext)


class _Undistorter:
    """Undistorted cameras and maps, cached per camera (one set of maps for many images)."""

    def __init__(self, options: UndistortOptions) -> None:
        self.options = options
        self._cache: dict[tuple, tuple[Camera, tuple[np.ndarray, np.ndarray]]] = {}

    def __call__(self, camera: Camera) -> tuple[Camera, tuple[np.ndarray, np.ndarray]]:
        key = (camera.model, camera.width, camera.height, camera.params.tobytes())
        if key not in self._cache:
            pinhole = undistorted_camera(camera, self.options.alpha, self.options.max_scale)
            self._cache[key] = (pinhole, undistortion_maps(camera, pinhole))
        return self._cache[key]


def undistort_images(images: Sequence[str | os.PathLike], camera: Camera, output_dir: str | os.PathLike,
                     options: UndistortOptions | None = None) -> tuple[Camera, dict[str, str]]:
    """Undistort images of one camera into ``output_dir/images`` and write ``output_dir/cameras.txt``.

    The camera is fitted to each image's size (a uniformly resized copy is rescaled, as
    ``read_camera_file`` does); images of another aspect ratio or unreadable ones are skipped with a
    warning in the log and named in the returned dict.

    Returns:
        (the PINHOLE camera of the undistorted images of the calibrated size, {name: why skipped}).
    Raises:
        ValueError: no image could be undistorted.
    """
    from photogram.calibration.output import write_colmap_camera
    from photogram.io.camera_files import fit_to_size

    options = options or UndistortOptions()
    out = Path(output_dir)
    (out / "images").mkdir(parents=True, exist_ok=True)
    undistorter = _Undistorter(options)
    skipped: dict[str, str] = {}
    pinholes: dict[tuple[int, int], Camera] = {}
    for item in images:
        path = Path(item)
        try:
            image = read_image(path)
            cam = fit_to_size(camera, image.shape[1], image.shape[0], path)
        except (ImageReadError, OSError, ValueError) as err:
            skipped[path.name] = str(err)
            logger.warning("undistort: skipping %s: %s", path, err)
            continue
        pinhole, maps = undistorter(cam)
        pinholes[(cam.width, cam.height)] = pinhole
        _write_image(out / "images" / path.name, undistort_image(image, cam, maps=maps,
                                                                  interpolation=options.interpolation))
    if not pinholes:
        raise ValueError(f"undistort: no image could be undistorted ({len(skipped)} skipped)")
    main = pinholes.get((camera.width, camera.height)) or next(iter(pinholes.values()))
    write_colmap_camera(out / "cameras.txt", main)
    return main, skipped


def undistort_reconstruction(reconstruction, image_dir: str | os.PathLike | None, output_dir: str | os.PathLike,
                             options: UndistortOptions | None = None):
    """The model with PINHOLE cameras and undistorted keypoints, written to ``output_dir/sparse`` (COLMAP
    binary), and its registered images undistorted into ``output_dir/images`` (when ``image_dir`` is given).

    Returns:
        (the undistorted :class:`~photogram.scene.reconstruction.Reconstruction`, {image name: why its
        picture was not written}).
    """
    from photogram.io.colmap_model import write_model
    from photogram.scene.reconstruction import Image, Point3D, Reconstruction

    options = options or UndistortOptions()
    out = Path(output_dir)
    undistorter = _Undistorter(options)
    rec = Reconstruction()
    for cid, cam in reconstruction.cameras.items():
        rec.add_camera(undistorter(cam)[0].copy(), cid)
    for iid, im in reconstruction.images.items():
        cam = reconstruction.cameras[im.camera_id]
        keypoints = (undistort_points(im.keypoints, cam, rec.cameras[im.camera_id]) if len(im.keypoints)
                     else im.keypoints)
        rec.add_image(Image(iid, im.name, im.camera_id, im.cam_from_world, keypoints, im.point3d_ids.copy()))
    for pid, point in reconstruction.points3d.items():
        rec.points3d[pid] = Point3D(point.xyz.copy(), point.color.copy(), point.error, point.image_ids.copy(),
                                        point.point2d_idxs.copy())
    rec._next_point3d_id = reconstruction._next_point3d_id
    skipped: dict[str, str] = {}
    if image_dir is not None:
        (out / "images").mkdir(parents=True, exist_ok=True)
        for iid in reconstruction.registered_image_ids():
            im = reconstruction.images[iid]
            path = Path(image_dir) / im.name
            try:
                image = read_image(path)
                _, maps = undistorter(reconstruction.cameras[im.camera_id])
                target = out / "images" / im.name
                target.parent.mkdir(parents=True, exist_ok=True)
                _write_image(target, undistort_image(image, reconstruction.cameras[im.camera_id], maps=maps,
                                                     interpolation=options.interpolation))
            except (ImageReadError, OSError, ValueError) as err:
                skipped[im.name] = str(err)
                logger.warning("undistort: no undistorted picture for %s: %s", im.name, err)
    rec.update_point_errors()
    (out / "sparse").mkdir(parents=True, exist_ok=True)
    write_model(rec, out / "sparse")
    return rec, skipped


def undistort_workspace(workspace: str | os.PathLike, output_dir: str | os.PathLike,
                        image_dir: str | os.PathLike | None = None, model_index: int = 0,
                        options: UndistortOptions | None = None):
    """Undistort model ``sparse/<model_index>`` of a workspace and its images (:func:`undistort_reconstruction`).

    Args:
        workspace: the workspace folder.
        output_dir: where ``images/`` and ``sparse/`` go.
        image_dir: the images (default: the folder the features stage recorded).
        model_index: which model.
    Raises:
        FileNotFoundError: no such model, or no image folder known.
    """
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    ws = Workspace(workspace, readonly=True)
    folder = ws.sparse_dir(model_index, create=False)
    if not folder.is_dir():
        raise FileNotFoundError(f"{ws.root}: no model {model_index} (no {folder}); run 'photogram reconstruct' first")
    if image_dir is None:
        record = ws.stage_record("features") or {}
        image_dir = (record.get("info") or {}).get("image_dir")
        if image_dir is None:
            raise FileNotFoundError(f"{ws.root}: the workspace does not record its image folder; pass --images")
    return undistort_reconstruction(read_model(folder), image_dir, output_dir, options)
