"""Synthetic calibration views with known truth: a chessboard rendered through any camera model.

:func:`render_board_view` draws the board as a pinhole camera with the same focal lengths and
principal point would see it (one exact homography warp of a high-resolution board texture), then
moves every pixel through the camera's distortion (``cv2.remap`` with the map from
:meth:`Camera.cam_from_img`), so the corners sit where the camera model puts them. Slight blur and
noise make the detector work as on real photographs. :func:`random_board_poses` draws board poses
that keep the whole board inside the image. Used by the calibration tests and demos; no data files.
"""

from __future__ import annotations

import functools

import cv2
import numpy as np

from photogram.calibration.chessboard import Board
from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import so3_exp

__all__ = ["board_texture", "projected_corners", "random_board_poses", "render_board_view"]


def board_texture(board: Board, pixels_per_square: int = 40, margin_squares: float = 0.75) -> tuple[np.ndarray, float]:
    """(texture (H, W) uint8, texture x = y of the first inner corner in OpenCV pixels).

    The chessboard has (columns + 1) x (rows + 1) squares (black in the top-left one) inside a white
    margin of ``margin_squares`` squares."""
    if board.kind != "chessboard":
        raise ValueError("board_texture draws chessboards only")
    p = int(pixels_per_square)
    m = round(margin_squares * p)
    w, h = (board.columns + 1) * p + 2 * m, (board.rows + 1) * p + 2 * m
    v, u = np.mgrid[0:h, 0:w]
    sx, sy = (u - m) // p, (v - m) // p
    inside = (u >= m) & (u < w - m) & (v >= m) & (v < h - m)
    texture = np.where(inside & ((sx + sy) % 2 == 0), 25, 235).astype(np.uint8)
    return texture, m + p - 0.5


@functools.lru_cache(maxsize=4)
def _ideal_pixels(model: str, width: int, height: int, params: bytes) -> np.ndarray:
    """(H·W, 2) where each pixel of the camera looks, in the pinhole image of the same K (OpenCV pixels);
    cached because undistorting every pixel is the expensive part of rendering."""
    camera = Camera(model, width, height, np.frombuffer(params, dtype=np.float64))
    ys, xs = np.mgrid[0:height, 0:width]
    pix = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    f = np.array([camera.focal_length_x, camera.focal_length_y])
    ideal = camera.cam_from_img(pix) * f + camera.principal_point - 0.5
    ideal = np.where(np.isfinite(ideal), ideal, -1e6)
    ideal.flags.writeable = False
    return ideal


def render_board_view(board: Board, camera: Camera, cam_from_board: Rigid3, rng: np.random.Generator | None = None,
                      noise: float = 2.0, blur: float = 0.7, background: int = 110) -> np.ndarray:
    """Render the chessboard seen by ``camera`` at ``cam_from_board``.

    Args:
        board: the chessboard (its square size is the unit of ``cam_from_board``).
        camera: any photogram camera (distortion included).
        cam_from_board: board pose; the board must be in front of the camera.
        rng: noise generator (default seed 0).
        noise: Gaussian noise sigma, grey levels.
        blur: Gaussian blur sigma in pixels before the noise (0: none).
        background: grey level around the board.
    Returns:
        (height, width) uint8 image.
    Raises:
        ValueError: the board is (partly) behind the camera.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    texture, origin = board_texture(board)
    p = 40.0
    corners_board = np.array([[-1.5, -1.5, 0.0], [board.columns + 0.5, -1.5, 0.0],
                              [board.columns + 0.5, board.rows + 0.5, 0.0], [-1.5, board.rows + 0.5, 0.0]])
    if np.any(cam_from_board.apply(corners_board * board.square_size)[:, 2] <= 0):
        raise ValueError("render_board_view: the board is behind the camera")
    # texture pixel (OpenCV) -> board plane (x, y, 1), in board units
    S = np.array([[board.square_size / p, 0.0, -origin * board.square_size / p],
                  [0.0, board.square_size / p, -origin * board.square_size / p], [0.0, 0.0, 1.0]])
    R, t = cam_from_board.rotation, cam_from_board.translation
    plane = np.column_stack([R[:, 0], R[:, 1], t])  # board (x, y, 1) -> camera ray
    f = np.array([camera.focal_length_x, camera.focal_length_y])
    pp = camera.principal_point
    ideal = _ideal_pixels(camera.model, camera.width, camera.height, camera.params.tobytes())
    lo = np.floor(np.clip(ideal.min(axis=0), -camera.width, None)) - 2
    hi = np.ceil(np.clip(ideal.max(axis=0), None, 2 * max(camera.width, camera.height))) + 2
    size = (int(hi[0] - lo[0]), int(hi[1] - lo[1]))
    K_cv = np.array([[f[0], 0.0, pp[0] - 0.5 - lo[0]], [0.0, f[1], pp[1] - 0.5 - lo[1]], [0.0, 0.0, 1.0]])
    H = K_cv @ plane @ S
    pinhole = cv2.warpPerspective(texture, H, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                  borderValue=background)
    map_xy = (ideal - lo).astype(np.float32).reshape(camera.height, camera.width, 2)
    image = cv2.remap(pinhole, map_xy[:, :, 0], map_xy[:, :, 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                      borderValue=background).astype(np.float64)
    if blur > 0:
        image = cv2.GaussianBlur(image, (0, 0), blur)
    if noise > 0:
        image = image + rng.normal(0.0, noise, image.shape)
    return np.clip(np.round(image), 0, 255).astype(np.uint8)


def random_board_poses(rng: np.random.Generator, board: Board, camera: Camera, count: int,
                       max_tilt_deg: float = 40.0, fill: tuple[float, float] = (0.35, 0.7),
                       margin: float = 10.0) -> list[Rigid3]:
    """``count`` board poses ``cam_from_board`` that show the whole board inside the image.

    The board centre is put on a random ray through the image, at the distance where the board spans
    a random fraction ``fill`` of the image width, and tilted up to ``max_tilt_deg`` about random axes in
    its plane (tilt is what makes the focal length observable, Zhang 2000 §3.1).
    """
    obj = board.object_points()
    centre = obj.mean(axis=0)
    extent = np.ptp(obj[:, 0]) + 2 * board.square_size
    poses: list[Rigid3] = []
    attempts = 0
    while len(poses) < count:
        attempts += 1
        if attempts > 1000 * count:
            raise RuntimeError("random_board_poses: cannot place the board inside the image; lower fill")
        axis = rng.normal(size=2)
        axis = np.array([axis[0], axis[1], 0.0]) / max(np.linalg.norm(axis), 1e-12)
        tilt = np.radians(rng.uniform(10.0, max_tilt_deg))
        spin = rng.uniform(-0.4, 0.4)
        R = so3_exp(axis * tilt) @ so3_exp(np.array([0.0, 0.0, spin]))
        depth = camera.focal_length * extent / (rng.uniform(*fill) * camera.width)
        target = rng.uniform([0.25 * camera.width, 0.25 * camera.height], [0.75 * camera.width, 0.75 * camera.height])
        ray = np.append(camera.cam_from_img(target[None])[0], 1.0)
        t = ray * depth - R @ centre
        pose = Rigid3(R, t)
        cam_pts = pose.apply(obj)
        if np.any(cam_pts[:, 2] <= 0):
            continue
        px = camera.img_from_cam(cam_pts)
        outline = np.array([[-1, -1], [board.columns, -1], [board.columns, board.rows], [-1, board.rows]], float)
        px_outline = camera.img_from_cam(pose.apply(np.column_stack([outline * board.square_size, np.zeros(4)])))
        allpx = np.vstack([px, px_outline])
        if (np.all(np.isfinite(allpx)) and allpx[:, 0].min() > margin and allpx[:, 1].min() > margin
                and allpx[:, 0].max() < camera.width - margin and allpx[:, 1].max() < camera.height - margin):
            poses.append(pose)
    return poses


def projected_corners(board: Board, camera: Camera, cam_from_board: Rigid3, opencv: bool = False) -> np.ndarray:
    """(N, 2) true corner pixels of a rendered view (photogram convention, or OpenCV's with ``opencv``)."""
    px = camera.img_from_cam(cam_from_board.apply(board.object_points()))
    return pixels_to_opencv(px) if opencv else px
