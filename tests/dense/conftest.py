"""A rendered scene with known depth for the dense tests: the demo's textured room seen by posed
pinhole cameras, a sparse model with the true poses and visible surface points as tracks."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.render import box_room_scene, render, render_depth
from photogram.scene.synthetic import look_at


@dataclass
class DenseScene:
    reconstruction: Reconstruction
    image_dir: Path
    images: dict[int, np.ndarray]
    depths: dict[int, np.ndarray]
    camera: Camera
    poses: dict[int, Rigid3]


def make_dense_scene(folder: Path, num_views: int = 5, width: int = 320, height: int = 240, seed: int = 0,
                     num_points: int = 3000, spread: float = 0.3) -> DenseScene:
    """Views on an arc in front of the room (as the demo's), true depth for each, and a sparse model."""
    rng = np.random.default_rng(seed)
    patches = box_room_scene(rng)
    f = 0.8125 * width
    camera = Camera("PINHOLE", width, height, [f, f, width / 2, height / 2])
    folder.mkdir(parents=True, exist_ok=True)
    rec = Reconstruction()
    rec.add_camera(camera.copy(), 1)
    images, depths, poses = {}, {}, {}
    # surface points: uniform on the patches
    corners = np.stack([p.corners for p in patches])
    which = rng.integers(0, len(patches), num_points)
    uv = rng.random((num_points, 2))
    c = corners[which]
    pts = (c[:, 0] * (1 - uv[:, :1]) * (1 - uv[:, 1:]) + c[:, 1] * uv[:, :1] * (1 - uv[:, 1:])
           + c[:, 2] * uv[:, :1] * uv[:, 1:] + c[:, 3] * (1 - uv[:, :1]) * uv[:, 1:])
    observations = []
    for k, angle in enumerate(np.linspace(-spread, spread, num_views)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6 - 0.3 * np.cos(3 * angle), 1.6 - 4.5 * np.cos(angle)])
        pose = look_at(center, np.array([0.2, 0.6, 2.0]))
        iid = k + 1
        img, depth = render(patches, camera, pose), render_depth(patches, camera, pose)
        name = f"view_{k:02d}.png"
        cv2.imwrite(str(folder / name), img)
        images[iid], depths[iid], poses[iid] = img, depth, pose
        xc = pose.apply(pts)
        px = camera.img_from_cam(xc)
        col, row = np.floor(px[:, 0]).astype(int), np.floor(px[:, 1]).astype(int)
        inside = (xc[:, 2] > 0) & (col >= 0) & (col < width) & (row >= 0) & (row < height)
        seen = np.zeros(num_points, dtype=bool)
        seen[inside] = np.abs(depth[row[inside], col[inside]] - xc[inside, 2]) < 0.01 * xc[inside, 2]
        observations.append(seen)
        rec.add_image(Image(iid, name, 1, pose, px))
    seen = np.stack(observations)
    for p in np.flatnonzero(seen.sum(axis=0) >= 2):
        views = np.flatnonzero(seen[:, p])
        rec.add_point3d(pts[p], views + 1, np.full(len(views), p))
    return DenseScene(rec, folder, images, depths, camera, poses)


@pytest.fixture(scope="module")
def dense_scene(tmp_path_factory) -> DenseScene:
    return make_dense_scene(tmp_path_factory.mktemp("dense-scene"))
