"""A small renderer for synthetic test scenes: textured planar patches seen by pinhole cameras.

Each patch is a 3D quadrilateral with a procedurally generated texture (random discs, bars and
noise at several scales, so SIFT finds many distinctive features). A view is rendered by warping
each texture with the homography from its texture corners to the projected 3D corners (exact for a
plane and a pinhole camera), painting the patches from far to near (painter's algorithm, right for
the convex, non-interpenetrating patches used here). No data files, no downloads.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.camera.pixels import pixel_centers, pixels_to_opencv
from photogram.geometry.rigid import Rigid3


@dataclass
class TexturedPatch:
    """A planar quadrilateral: corners (4, 3) in world coordinates, in order around the quad, and a
    texture (H, W, 3) uint8 whose corners (0,0), (W,0), (W,H), (0,H) map to them."""

    corners: np.ndarray
    texture: np.ndarray


def random_texture(rng: np.random.Generator, width: int = 512, height: int = 512) -> np.ndarray:
    """A colourful, non-repetitive texture with structure at several scales (BGR uint8)."""
    base = rng.integers(60, 200, size=3)
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = base
    area = width * height
    for _ in range(area // 1500):
        center = (int(rng.integers(0, width)), int(rng.integers(0, height)))
        radius = int(rng.integers(3, max(4, width // 12)))
        color = tuple(int(c) for c in rng.integers(0, 256, size=3))
        if rng.random() < 0.6:
            cv2.circle(image, center, radius, color, -1, lineType=cv2.LINE_AA)
        else:
            end = (center[0] + int(rng.integers(-radius * 3, radius * 3)),
                   center[1] + int(rng.integers(-radius, radius)))
            cv2.line(image, center, end, color, int(rng.integers(1, 6)), lineType=cv2.LINE_AA)
    noise = rng.normal(0.0, 12.0, size=(height // 8, width // 8, 3))
    noise = cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)
    return np.clip(image.astype(np.float64) + noise, 0, 255).astype(np.uint8)


def box_room_scene(rng: np.random.Generator) -> list[TexturedPatch]:
    """A room corner (floor, back wall, left wall) with a box standing in it: 7 textured patches."""
    def quad(*points) -> np.ndarray:
        return np.array(points, dtype=np.float64)

    patches = [
        quad([-3, 1.5, 4], [3, 1.5, 4], [3, -2.5, 4], [-3, -2.5, 4]),      # back wall z = 4 (y down)
        quad([-3, 1.5, -1], [-3, 1.5, 4], [-3, -2.5, 4], [-3, -2.5, -1]),  # left wall x = -3
        quad([-3, 1.5, -1], [3, 1.5, -1], [3, 1.5, 4], [-3, 1.5, 4]),      # floor y = 1.5
    ]
    # a box 1.2 x 1.0 x 1.2 on the floor
    x0, x1, y0, y1, z0, z1 = -0.4, 0.8, 0.5, 1.5, 1.0, 2.2
    patches += [
        quad([x0, y1, z0], [x1, y1, z0], [x1, y0, z0], [x0, y0, z0]),      # front z = z0
        quad([x1, y1, z0], [x1, y1, z1], [x1, y0, z1], [x1, y0, z0]),      # right x = x1
        quad([x0, y1, z1], [x0, y1, z0], [x0, y0, z0], [x0, y0, z1]),      # left x = x0
        quad([x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]),      # top y = y0
    ]
    return [TexturedPatch(corners, random_texture(rng)) for corners in patches]


def _opencv_texture_warp(height: int, width: int, pixels: np.ndarray) -> np.ndarray:
    """(3, 3) ``cv2.warpPerspective`` matrix that maps a (height, width) texture's corners (0, 0),
    (width, 0), (width, height), (0, height) onto ``pixels`` (4, 2); both in photogram/COLMAP pixels,
    converted to OpenCV's for the warp."""
    corners = np.array([[0, 0], [width, 0], [width, height], [0, height]], dtype=np.float64)
    return cv2.getPerspectiveTransform(pixels_to_opencv(corners).astype(np.float32),
                                       pixels_to_opencv(pixels).astype(np.float32))


def render(patches: list[TexturedPatch], camera: Camera, cam_from_world: Rigid3,
           background: tuple[int, int, int] = (40, 40, 40)) -> np.ndarray:
    """Render the patches into a (height, width, 3) BGR uint8 image (pinhole part of ``camera``)."""
    image = np.empty((camera.height, camera.width, 3), dtype=np.uint8)
    image[:] = background
    K = camera.calibration_matrix()
    order = sorted(range(len(patches)), key=lambda k: -cam_from_world.apply(patches[k].corners)[:, 2].mean())
    for k in order:
        patch = patches[k]
        p_cam = cam_from_world.apply(patch.corners)
        if np.any(p_cam[:, 2] <= 0.05):
            continue  # (partly) behind the camera: the test scenes keep every patch in front
        pixels = (p_cam @ K.T)[:, :2] / p_cam[:, 2:]
        h, w = patch.texture.shape[:2]
        H = _opencv_texture_warp(h, w, pixels)
        warped = cv2.warpPerspective(patch.texture, H, (camera.width, camera.height), flags=cv2.INTER_LINEAR)
        mask = cv2.warpPerspective(np.full((h, w), 255, dtype=np.uint8), H, (camera.width, camera.height),
                                   flags=cv2.INTER_NEAREST)
        image[mask > 0] = warped[mask > 0]
    return image


def render_depth(patches: list[TexturedPatch], camera: Camera, cam_from_world: Rigid3) -> np.ndarray:
    """The true depth of :func:`render`'s image: (height, width) float64 z in the camera frame of the
    surface seen at each pixel centre (COLMAP pixels, the centre of pixel (i, j) at (j + 0.5, i + 0.5)),
    NaN on the background. Patches are painted far to near with the same coverage masks as
    :func:`render`, so the depth belongs to the colour drawn there."""
    depth = np.full((camera.height, camera.width), np.nan)
    K = camera.calibration_matrix()
    xs, ys = np.meshgrid(pixel_centers(camera.width), pixel_centers(camera.height))
    rays = np.stack([xs, ys, np.ones_like(xs)], axis=-1) @ np.linalg.inv(K).T
    order = sorted(range(len(patches)), key=lambda k: -cam_from_world.apply(patches[k].corners)[:, 2].mean())
    for k in order:
        patch = patches[k]
        p_cam = cam_from_world.apply(patch.corners)
        if np.any(p_cam[:, 2] <= 0.05):
            continue
        pixels = (p_cam @ K.T)[:, :2] / p_cam[:, 2:]
        h, w = patch.texture.shape[:2]
        H = _opencv_texture_warp(h, w, pixels)
        mask = cv2.warpPerspective(np.full((h, w), 255, dtype=np.uint8), H, (camera.width, camera.height),
                                   flags=cv2.INTER_NEAREST) > 0
        normal = np.cross(p_cam[1] - p_cam[0], p_cam[3] - p_cam[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            z = (normal @ p_cam[0]) / (rays[mask] @ normal)
        depth[mask] = z
    return depth
