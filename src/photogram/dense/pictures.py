"""Pictures of dense results for reports: point clouds and meshes splatted into a camera with a z-buffer.

No OpenGL: points (or mesh vertices and face centres, Lambert-shaded) are projected with photogram's
camera model and drawn nearest-last as small squares (``radius`` pixels), vectorised with numpy.
"""

from __future__ import annotations

import os

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = ["mesh_picture", "report_viewpoint", "splat_points", "write_picture"]


def splat_points(points: np.ndarray, colors: np.ndarray, camera: Camera, cam_from_world: Rigid3,
                 radius: int = 1, background: tuple[int, int, int] = (255, 255, 255)) -> np.ndarray:
    """Render points into a (H, W, 3) BGR uint8 picture of ``camera`` (nearest point wins).

    Args:
        points: (N, 3) world points; colors: (N, 3) uint8 RGB.
        camera, cam_from_world: the viewpoint.
        radius: half size of each point's square, pixels (0: one pixel).
    """
    image = np.empty((camera.height, camera.width, 3), dtype=np.uint8)
    image[:] = background
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not len(pts):
        return image
    Xc = cam_from_world.apply(pts)
    front = Xc[:, 2] > 1e-9
    px = camera.img_from_cam(Xc[front])
    z = Xc[front, 2]
    col = np.asarray(colors)[front][:, ::-1]  # RGB -> BGR
    order = np.argsort(-z, kind="stable")  # far first: the nearest is written last and stays
    px, col = px[order], col[order]
    base = np.floor(px).astype(np.int64)
    for dy in range(-radius, radius + 1):  # a loop over the (2r+1)² offsets, not over points
        for dx in range(-radius, radius + 1):
            u, v = base[:, 0] + dx, base[:, 1] + dy
            ok = (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
            image[v[ok], u[ok]] = col[ok]
    return image


def report_viewpoint(camera: Camera, poses: list[Rigid3], points: np.ndarray, width: int = 1024,
                     pull_back: float = 0.35, turn_deg: float = 15.0) -> tuple[Camera, Rigid3]:
    """A viewpoint for a report picture: the middle camera of ``poses``, turned by ``turn_deg`` about
    the points' centroid and pulled back by ``pull_back`` times its distance to it, at ``width`` px."""
    pose = poses[len(poses) // 2]
    centre = np.median(np.asarray(points).reshape(-1, 3), axis=0)
    c = pose.projection_center()
    a = np.radians(turn_deg)
    up = -pose.rotation[1]  # camera -y in world
    up /= np.linalg.norm(up)
    K = np.array([[0, -up[2], up[1]], [up[2], 0, -up[0]], [-up[1], up[0], 0]])
    R_turn = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K  # Rodrigues about the up axis
    c_new = centre + (1.0 + pull_back) * (R_turn @ (c - centre))
    R_new = pose.rotation @ R_turn.T
    new_pose = Rigid3(R_new, -R_new @ c_new)
    cam = camera.rescaled(width / camera.width)
    return cam, new_pose


def mesh_picture(vertices: np.ndarray, faces: np.ndarray, colors: np.ndarray | None, camera: Camera,
                 cam_from_world: Rigid3, radius: int = 1) -> np.ndarray:
    """A Lambert-shaded picture of a mesh (light from the camera), vertices and face centres splatted."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    with np.errstate(invalid="ignore", divide="ignore"):
        vn /= np.linalg.norm(vn, axis=1, keepdims=True)
    centres = v[f].mean(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cn = fn / np.linalg.norm(fn, axis=1, keepdims=True)
    pts = np.vstack([v, centres])
    nrm = np.nan_to_num(np.vstack([vn, cn]))
    base = (np.full((len(v), 3), 200.0) if colors is None else np.asarray(colors, dtype=np.float64))
    base = np.vstack([base, base[f].mean(axis=1)])
    view = cam_from_world.projection_center() - pts
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    shade = 0.25 + 0.75 * np.abs(np.sum(nrm * view, axis=1))
    cols = np.clip(base * shade[:, None], 0, 255).astype(np.uint8)
    return splat_points(pts, cols, camera, cam_from_world, radius)


def write_picture(path: str | os.PathLike, image: np.ndarray, title: str | None = None) -> None:
    """Write a BGR picture as PNG (atomically, :func:`photogram.io.images.write_png`), with an optional
    one-line title drawn on it."""
    from photogram.io.images import write_png

    img = image.copy()
    if title:
        (tw, th), _ = cv2.getTextSize(title, cv2.FONT_HERSHEY_SIMPLEX, 0.6, 1)
        cv2.rectangle(img, (4, 4), (16 + tw, 14 + th), (255, 255, 255), -1)
        cv2.putText(img, title, (10, 9 + th), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    write_png(path, img)
