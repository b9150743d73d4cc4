"""Rays of posed cameras, the nerfstudio/Blender ``transforms.json`` cameras, scene bounds, compositing.

Conventions (ARCHITECTURE.md): poses are ``cam_from_world`` (x_cam = R·X + t) with OpenCV/COLMAP camera
axes (x right, y down, z forward); pixel centres at (i + 0.5, j + 0.5). The OpenGL/Blender
camera-to-world matrices of ``transforms.json`` (x right, y up, looking along −z) exist only here, in
:func:`cam_from_world_from_opengl` and its inverse :func:`opengl_from_cam_from_world`, the one
converter (``photogram.evaluation.read_nerf_transforms`` uses it too).

NumPy only (no torch), float64 throughout; the dataset turns rays into float32 tensors.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = [
    "GL_FROM_CV",
    "SceneBox",
    "TransformsFrame",
    "bounds_from_cameras",
    "bounds_from_points",
    "cam_from_world_from_opengl",
    "camera_rays",
    "canonical_world_from_world",
    "composite_background",
    "look_at",
    "opengl_from_cam_from_world",
    "orbit_poses",
    "pixel_centres",
    "read_transforms",
    "scene_up",
    "to_float_rgba",
]

#: OpenCV camera axes expressed in OpenGL camera axes (and back: it is its own inverse).
GL_FROM_CV = np.diag([1.0, -1.0, -1.0])


# ------------------------------------------------------------------------------------ the one converter


def cam_from_world_from_opengl(camera_to_world: np.ndarray) -> Rigid3:
    """``cam_from_world`` (OpenCV axes) of an OpenGL/Blender camera-to-world matrix.

    ``world_from_cam_cv = world_from_cam_gl · diag(1, −1, −1)`` (flip y and z), then inverted.

    Args:
        camera_to_world: (4, 4) or (3, 4) OpenGL camera-to-world matrix (``transform_matrix`` of
            ``transforms.json``); the rotation part must be orthonormal.
    Returns:
        the world-to-camera :class:`~photogram.geometry.rigid.Rigid3` in OpenCV axes.
    Raises:
        ValueError: wrong shape, non-finite values, or a rotation that is not orthonormal (scaled
            matrices, as some exporters write, are refused rather than silently mis-read).
    """
    m = np.asarray(camera_to_world, dtype=np.float64)
    if m.shape not in ((4, 4), (3, 4)) or not np.all(np.isfinite(m)):
        raise ValueError(f"camera-to-world matrix must be a finite (4, 4) or (3, 4) array, got shape {m.shape}")
    R_gl = m[:3, :3]
    if np.abs(R_gl.T @ R_gl - np.eye(3)).max() > 1e-4 or np.linalg.det(R_gl) < 0:
        raise ValueError("camera-to-world rotation is not orthonormal with det +1:\n" + np.array2string(R_gl))
    world_from_cam = Rigid3(R_gl @ GL_FROM_CV, m[:3, 3])
    return world_from_cam.inverse()


def opengl_from_cam_from_world(cam_from_world: Rigid3) -> np.ndarray:
    """(4, 4) OpenGL camera-to-world matrix of a ``cam_from_world`` pose: the inverse of
    :func:`cam_from_world_from_opengl`, for writing ``transforms.json``."""
    world_from_cam = cam_from_world.inverse()
    out = np.eye(4)
    out[:3, :3] = world_from_cam.rotation @ GL_FROM_CV
    out[:3, 3] = world_from_cam.translation
    return out


# ------------------------------------------------------------------------------------ transforms.json


@dataclass
class TransformsFrame:
    """One frame of a ``transforms.json``.

    Attributes:
        name: the image file name (``file_path``'s last part, ``.png`` added when it has no extension).
        image_path: the image file, resolved against the JSON's folder.
        camera: its PINHOLE camera (or OPENCV when the file gives k1, k2, p1, p2) at the stored image size.
        cam_from_world: the pose, OpenCV axes.
    """

    name: str
    image_path: Path
    camera: Camera
    cam_from_world: Rigid3


def _frame_image_path(root: Path, file_path: str) -> Path:
    path = (root / file_path).resolve() if not Path(file_path).is_absolute() else Path(file_path)
    if not path.suffix:
        for ext in (".png", ".jpg", ".jpeg", ".PNG", ".JPG"):
            if path.with_suffix(ext).exists():
                return path.with_suffix(ext)
        return path.with_suffix(".png")
    return path


def _camera_of(where: str, entry: dict, defaults: dict, image_path: Path) -> Camera:
    """The camera of one frame from its own keys, falling back on the file's top-level keys.

    The image size is the frame's or the file's ``w``/``h``, else the frame's image header, else (a
    frame without its image) ``defaults["_size"]``, the size of the file's first existing image.

    Raises:
        FileNotFoundError: no ``w``/``h`` and no image to take the size from, naming the frame.
        ValueError: no focal length.
    """
    def get(key):
        return entry.get(key, defaults.get(key))

    w, h = get("w"), get("h")
    if w is None or h is None:
        from photogram.io.images import image_size

        if image_path.is_file():
            w, h = image_size(image_path)
        elif defaults.get("_size") is not None:  # a frame without its image: the size of the others
            w, h = defaults["_size"]
        else:
            raise FileNotFoundError(f"{where} ({image_path.name}): no image size: the file gives no w, h and "
                                    f"the image {image_path} does not exist, nor does any other frame's image; "
                                    "give w and h in the file (or per frame)")
    w, h = int(w), int(h)
    fl_x, fl_y = get("fl_x"), get("fl_y")
    angle_x, angle_y = get("camera_angle_x"), get("camera_angle_y")
    if fl_x is None and angle_x is not None:
        fl_x = 0.5 * w / math.tan(0.5 * float(angle_x))
    if fl_y is None and angle_y is not None:
        fl_y = 0.5 * h / math.tan(0.5 * float(angle_y))
    if fl_x is None and fl_y is None:
        raise ValueError(f"{where}: no focal length: give camera_angle_x or fl_x (per file or per frame)")
    fl_x = float(fl_x if fl_x is not None else fl_y)
    fl_y = float(fl_y if fl_y is not None else fl_x)
    cx = float(get("cx") if get("cx") is not None else 0.5 * w)
    cy = float(get("cy") if get("cy") is not None else 0.5 * h)
    dist = [float(get(k) or 0.0) for k in ("k1", "k2", "p1", "p2")]
    if any(dist):
        return Camera("OPENCV", w, h, [fl_x, fl_y, cx, cy, *dist])
    return Camera("PINHOLE", w, h, [fl_x, fl_y, cx, cy])


def read_transforms(path: str | os.PathLike) -> list[TransformsFrame]:
    """The frames of a nerfstudio / Blender ``transforms.json``.

    Intrinsics come from ``fl_x``/``fl_y``/``cx``/``cy``/``w``/``h`` (nerfstudio) or ``camera_angle_x``
    (Blender: f = W / (2 tan(angle_x / 2))), per frame or for the file; the image size from the image
    header when ``w``/``h`` are absent, and for a frame whose image does not exist (a pose to render
    only), the size of the file's first existing image. Image files need not exist: a camera path
    with ``w``/``h`` and no images at all is read. Poses go through :func:`cam_from_world_from_opengl`.

    Raises:
        FileNotFoundError: no such file, or a frame whose size is known from nothing (no ``w``/``h``,
            no image of its own or of another frame), naming the frame.
        ValueError: not JSON, no ``frames``, a frame without ``transform_matrix``, or no focal length
            (neither ``camera_angle_x`` nor ``fl_x``), each naming the file.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: transforms file does not exist")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a JSON file: {exc}") from exc
    frames = data.get("frames") if isinstance(data, dict) else None
    if not frames:
        raise ValueError(f"{path}: no 'frames' list")
    out = []
    defaults = dict(data)
    for i, frame in enumerate(frames):
        if "file_path" not in frame or "transform_matrix" not in frame:
            raise ValueError(f"{path} frame {i}: needs 'file_path' and 'transform_matrix'")
    if data.get("w") is None or data.get("h") is None:  # the size of the first image there, for frames without one
        from photogram.io.images import image_size

        present = (_frame_image_path(path.parent, f["file_path"]) for f in frames)
        first = next((p for p in present if p.is_file()), None)
        defaults["_size"] = image_size(first) if first is not None else None
    for i, frame in enumerate(frames):
        where = f"{path} frame {i}"
        image_path = _frame_image_path(path.parent, frame["file_path"])
        camera = _camera_of(where, frame, defaults, image_path)
        try:
            pose = cam_from_world_from_opengl(np.asarray(frame["transform_matrix"], dtype=np.float64))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from exc
        out.append(TransformsFrame(image_path.name, image_path, camera, pose))
    return out


# ------------------------------------------------------------------------------------------------ rays


def pixel_centres(width: int, height: int) -> np.ndarray:
    """(H·W, 2) float64 pixel centres (x + 0.5, y + 0.5), row-major (the order of ``image.reshape(-1, C)``)."""
    ys, xs = np.mgrid[0:height, 0:width]
    return np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5]).astype(np.float64)


def camera_rays(camera: Camera, cam_from_world: Rigid3, pixels: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World rays through pixels of a camera (any model: ``Camera.cam_from_img`` undistorts).

    Args:
        camera: the camera (its image size defines the default pixels).
        cam_from_world: the pose.
        pixels: (N, 2) pixel coordinates (COLMAP convention); default every pixel centre, row-major.
    Returns:
        origins: (N, 3) the camera centre, world units.
        directions: (N, 3) unit directions, world frame.
        z_per_t: (N,) the camera-frame depth z per unit of distance along the ray (1 on the optical
            axis), to turn ray distances into depth maps.
        Rays whose pixel cannot be undistorted are NaN.
    """
    if pixels is None:
        pixels = pixel_centres(camera.width, camera.height)
    pixels = np.asarray(pixels, dtype=np.float64)
    if pixels.ndim != 2 or pixels.shape[1] != 2:
        raise ValueError(f"pixels must have shape (N, 2), got {pixels.shape}")
    xy = camera.cam_from_img(pixels)
    rays_cam = np.column_stack([xy, np.ones(len(xy))])
    norm = np.linalg.norm(rays_cam, axis=1)
    rays_cam = rays_cam / norm[:, None]
    directions = rays_cam @ cam_from_world.rotation  # R^T d for each row
    origins = np.broadcast_to(cam_from_world.projection_center(), directions.shape).copy()
    return origins, directions, 1.0 / norm


# ---------------------------------------------------------------------------------------------- bounds


@dataclass(frozen=True)
class SceneBox:
    """An axis-aligned box of the world holding the scene.

    Attributes:
        lo, hi: (3,) corners, world units.
    The renderer works in the unit frame x_u = (x − centre) / scale, scale the largest half-extent, so
    the box becomes a sub-box of [−1, 1]³ whatever the reconstruction's scale.
    """

    lo: np.ndarray
    hi: np.ndarray

    def __post_init__(self) -> None:
        lo = np.asarray(self.lo, dtype=np.float64).reshape(3)
        hi = np.asarray(self.hi, dtype=np.float64).reshape(3)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise ValueError(f"scene box needs finite corners with hi > lo, got {lo} .. {hi}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (self.lo + self.hi)

    @property
    def scale(self) -> float:
        """World units per unit-frame unit (the largest half-extent)."""
        return float(0.5 * np.max(self.hi - self.lo))

    def unit_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of the box in the unit frame (inside [−1, 1]³)."""
        return (self.lo - self.centre) / self.scale, (self.hi - self.centre) / self.scale

    def to_unit(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> unit frame."""
        return (np.asarray(points, dtype=np.float64) - self.centre) / self.scale

    def to_dict(self) -> dict:
        return {"lo": self.lo.tolist(), "hi": self.hi.tolist()}


def bounds_from_points(points: np.ndarray, percentile: float = 1.0, margin: float = 0.15) -> SceneBox:
    """Scene box from sparse 3D points, robust to stray points.

    Args:
        points: (N, 3) world points (N >= 10).
        percentile: the box spans the ``percentile`` .. ``100 − percentile`` percentiles per axis.
        margin: each side grows by this fraction of the extent (sparse points miss untextured parts).
    Raises:
        ValueError: fewer than 10 finite points.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 10:
        raise ValueError(f"scene bounds need at least 10 sparse points, got {len(pts)}")
    lo, hi = np.percentile(pts, [percentile, 100.0 - percentile], axis=0)
    extent = np.maximum(hi - lo, 1e-6 * max(float(np.max(hi - lo)), 1e-9))
    return SceneBox(lo - margin * extent, hi + margin * extent)


def bounds_from_cameras(cameras: list[Camera], poses: list[Rigid3]) -> SceneBox:
    """Scene box from the cameras alone, for object-centred captures (cameras looking inwards).

    The centre is the point nearest (least squares) to every optical axis; the half-size is the
    median over cameras of ``distance · tan(fov / 2)``, the half-width of the view at the centre
    (with fov the narrower of the two fields of view). For the Blender scenes (cameras at radius 4.03,
    fov 39.6°) it gives the cube of half-size 1.45 around the origin that NeRF codes use.

    Raises:
        ValueError: fewer than 2 cameras, or axes too nearly parallel to meet.
    """
    if len(cameras) != len(poses) or len(poses) < 2:
        raise ValueError(f"scene bounds from cameras need at least 2 cameras, got {len(poses)}")
    centres = np.stack([p.projection_center() for p in poses])
    axes = np.stack([p.rotation[2] for p in poses])  # optical axis (camera z) in the world
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for c, a in zip(centres, axes, strict=True):
        P = np.eye(3) - np.outer(a, a)
        A += P
        b += P @ c
    if np.linalg.cond(A) > 1e8:
        raise ValueError("scene bounds from cameras: the optical axes are nearly parallel (no common centre); "
                         "give the bounds from sparse points instead")
    centre = np.linalg.solve(A, b)
    half_fov = [min(math.atan(0.5 * cam.width / cam.focal_length_x), math.atan(0.5 * cam.height / cam.focal_length_y))
                for cam in cameras]
    dist = np.linalg.norm(centres - centre, axis=1)
    half = float(np.median(dist * np.tan(half_fov)))
    return SceneBox(centre - half, centre + half)


def scene_up(poses: list[Rigid3]) -> np.ndarray | None:
    """The world's "up" direction (unit (3,)) seen from the cameras, or None when they do not say.

    It is the normal of the plane the cameras' right (x) axes span: cameras without roll keep x
    horizontal, whatever their azimuth and elevation. When those axes are nearly parallel (one heading,
    or flight lines both ways) it is the cameras' mean up vector (−y) or, when that cancels out (nadir
    surveys), minus the mean viewing direction, made orthogonal to the right axes. The sign follows the
    mean up vector (or the viewing direction).
    """
    rotations = np.stack([p.rotation for p in poses])
    rights = rotations[:, 0, :]
    hint = -rotations[:, 1, :].mean(axis=0)  # camera −y axes in the world
    if np.linalg.norm(hint) < 0.5:
        hint = -rotations[:, 2, :].mean(axis=0)  # against the mean viewing direction
    _, sv, vt = np.linalg.svd(rights)  # full: vt[2] exists with two cameras too
    if len(rights) >= 2 and sv[1] > 0.2 * sv[0]:  # the right axes span a plane: up is its normal
        up = vt[2] * (1.0 if vt[2] @ hint >= 0 else -1.0)
    else:
        up = hint - (hint @ vt[0]) * vt[0]
    norm = np.linalg.norm(up)
    return up / norm if np.isfinite(norm) and norm >= 1e-6 else None


def canonical_world_from_world(poses: list[Rigid3], points: np.ndarray | None = None) -> Rigid3:
    """A rotation of a reconstruction's world (arbitrary orientation) into a canonical frame for the
    axis-aligned scene box: +z is :func:`scene_up`, +x the points' principal horizontal axis.

    An axis-aligned box in the reconstruction's own frame holds a tilted object badly: on
    nerf-synthetic lego, our poses with such a box scored 2.4 dB below the given poses, and 0.1 dB
    below once rotated into the given poses' frame.

    Args:
        poses: cam_from_world of the views (at least one).
        points: (N, 3) sparse points for the horizontal axes (None or fewer than 3: camera centres).
    Returns:
        canonical_from_world, a rotation about the origin (zero translation); the identity when the
        cameras give no up direction.
    """
    z = scene_up(poses)
    if z is None:
        return Rigid3()
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3) if points is not None else np.zeros((0, 3))
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 3:
        pts = np.stack([p.projection_center() for p in poses])
    flat = pts - pts.mean(axis=0)
    flat = flat - np.outer(flat @ z, z)  # horizontal components
    axis = np.linalg.svd(flat, full_matrices=False)[2][0] if np.linalg.norm(flat) > 0 else np.zeros(3)
    axis = axis - (axis @ z) * z
    if np.linalg.norm(axis) < 1e-6:  # no horizontal spread: any horizontal axis
        axis = np.cross(np.eye(3)[int(np.argmin(np.abs(z)))], z)
    x = axis / np.linalg.norm(axis)
    y = np.cross(z, x)
    return Rigid3(np.stack([x, y, z]), np.zeros(3))


# ------------------------------------------------------------------------------------------ compositing


def to_float_rgba(image: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """An image as read by :func:`photogram.io.images.read_image` (OpenCV order) -> RGB in [0, 1].

    Args:
        image: (H, W) gray, (H, W, 3) BGR or (H, W, 4) BGRA; uint8, uint16 or float (taken as [0, 1]).
    Returns:
        rgb: (H, W, 3) float32 RGB in [0, 1]; alpha: (H, W) float32 in [0, 1], or None without alpha.
    """
    img = np.asarray(image)
    if img.dtype == np.uint8:
        f = img.astype(np.float32) / 255.0
    elif img.dtype == np.uint16:
        f = img.astype(np.float32) / 65535.0
    else:
        f = np.clip(img.astype(np.float32), 0.0, 1.0)
    if f.ndim == 2:
        return np.repeat(f[..., None], 3, axis=2), None
    if f.ndim != 3 or f.shape[2] not in (3, 4):
        raise ValueError(f"image must be (H, W), (H, W, 3) or (H, W, 4), got {img.shape}")
    rgb = np.ascontiguousarray(f[..., 2::-1]) if f.shape[2] == 3 else np.ascontiguousarray(f[..., [2, 1, 0]])
    return rgb, (np.ascontiguousarray(f[..., 3]) if f.shape[2] == 4 else None)


def composite_background(rgb: np.ndarray, alpha: np.ndarray | None, background: np.ndarray | float) -> np.ndarray:
    """Straight-alpha RGB over a constant background: ``rgb·α + background·(1 − α)``.

    Args:
        rgb: (..., 3) colours in [0, 1]; alpha: (...) in [0, 1] or None (opaque: rgb returned).
        background: a (3,) colour or a grey level in [0, 1] (NeRF practice for Blender scenes: white).
    Returns:
        (..., 3) float32.
    """
    if alpha is None:
        return np.asarray(rgb, dtype=np.float32)
    bg = np.broadcast_to(np.asarray(background, dtype=np.float32), (3,))
    a = np.asarray(alpha, dtype=np.float32)[..., None]
    return (np.asarray(rgb, dtype=np.float32) * a + bg * (1.0 - a)).astype(np.float32)


# ----------------------------------------------------------------------------------------------- orbits


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> Rigid3:
    """``cam_from_world`` of a camera at ``eye`` looking at ``target`` (OpenCV axes: z forward, y down,
    the image's up along ``up``). Raises ValueError when ``up`` is parallel to the viewing direction."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)  # right = forward × up, so that y (down) = −up
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("look_at: the up vector is parallel to the viewing direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])  # rows: camera axes in the world
    return Rigid3(R, -R @ eye)


def orbit_poses(poses: list[Rigid3], target: np.ndarray, count: int) -> list[Rigid3]:
    """``count`` poses on a circle around ``target`` at the mean distance and elevation of ``poses``,
    around the cameras' up direction (:func:`scene_up`), for an orbit video of the scene."""
    if count < 1 or not poses:
        raise ValueError("orbit needs at least one pose and count >= 1")
    target = np.asarray(target, dtype=np.float64)
    centres = np.stack([p.projection_center() for p in poses])
    up = scene_up(poses)
    if up is None:
        raise ValueError("orbit: the cameras give no up direction")
    rel = centres - target
    height = float(np.mean(rel @ up))
    radial = rel - np.outer(rel @ up, up)
    radius = float(np.mean(np.linalg.norm(radial, axis=1)))
    e1 = radial[0] / max(np.linalg.norm(radial[0]), 1e-12)
    e2 = np.cross(up, e1)
    angles = 2 * np.pi * np.arange(count) / count
    return [look_at(target + radius * (np.cos(a) * e1 + np.sin(a) * e2) + height * up, target, up) for a in angles]
