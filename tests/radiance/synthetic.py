"""A synthetic object scene with exact images: a sphere coloured by its normal, seen from a ring of
cameras, with alpha (and optionally a temperature image that grows with height)."""

from __future__ import annotations

import numpy as np

from photogram.camera import Camera
from photogram.radiance.dataset import View, ViewSet
from photogram.radiance.rays import bounds_from_cameras, camera_rays, look_at

RADIUS = 0.5


def sphere_image(camera: Camera, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rgb (H, W, 3), alpha (H, W), temperature (H, W)) of the unit-coloured sphere at the origin."""
    o, d, _ = camera_rays(camera, pose)
    b = np.sum(o * d, axis=1)
    c = np.sum(o * o, axis=1) - RADIUS**2
    disc = b * b - c
    hit = disc > 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    p = o + t[:, None] * d
    n = p / RADIUS
    rgb = np.where(hit[:, None], 0.5 + 0.45 * n, 0.0).astype(np.float32)
    temp = np.where(hit, 20.0 + 10.0 * p[:, 2], 0.0).astype(np.float32)
    h, w = camera.height, camera.width
    return rgb.reshape(h, w, 3), hit.reshape(h, w).astype(np.float32), temp.reshape(h, w)


def sphere_views(count: int = 8, size: int = 32, distance: float = 2.5, temperature: bool = False,
                 offset: float = 0.0) -> ViewSet:
    """``count`` views on a tilted ring around the sphere (premultiplied colour, alpha, temperature)."""
    camera = Camera("PINHOLE", size, size, [size, size, size / 2, size / 2])
    views = []
    for i in range(count):
        a = 2 * np.pi * (i + offset) / count
        eye = distance * np.array([np.cos(a) * 0.9, np.sin(a) * 0.9, 0.44])
        pose = look_at(eye, np.zeros(3), np.array([0.0, 0.0, 1.0]))
        rgb, alpha, temp = sphere_image(camera, pose)
        views.append(View(f"v_{i}.png", camera, pose, rgb * alpha[..., None], alpha, temp if temperature else None))
    box = bounds_from_cameras([v.camera for v in views], [v.cam_from_world for v in views])
    return ViewSet(views, box, "synthetic sphere", "°C" if temperature else None, "the cameras")
