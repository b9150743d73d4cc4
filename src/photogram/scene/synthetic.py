"""Synthetic scenes with known ground truth, for tests, benchmarks and the demo.

Cameras look at a cloud of points (or a plane) from a ring around it; observations get Gaussian pixel
noise and a chosen fraction of gross outliers (uniform over the image). Every quantity is drawn from
the ``numpy.random.Generator`` passed in, so a seed reproduces the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import so3_exp


@dataclass
class TwoViewScene:
    """Two views of a point set with ground truth.

    Attributes:
        camera1, camera2: intrinsics.
        cam1_from_world, cam2_from_world: poses.
        points3d: (N, 3) world points.
        points1, points2: (N, 2) observed pixels (noise and outliers applied).
        inlier_mask: (N,) True where the observation pair is not a gross outlier.
    """

    camera1: Camera
    camera2: Camera
    cam1_from_world: Rigid3
    cam2_from_world: Rigid3
    points3d: np.ndarray
    points1: np.ndarray
    points2: np.ndarray
    inlier_mask: np.ndarray

    @property
    def cam2_from_cam1(self) -> Rigid3:
        return self.cam2_from_world * self.cam1_from_world.inverse()


def look_at(center: np.ndarray, target: np.ndarray, up: np.ndarray | None = None) -> Rigid3:
    """The pose ``cam_from_world`` of a camera at ``center`` looking at ``target`` (z forward, y down)."""
    up = np.array([0.0, -1.0, 0.0]) if up is None else np.asarray(up, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - np.asarray(center, dtype=np.float64)
    z /= np.linalg.norm(z)
    x = np.cross(-up, z)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(np.array([1.0, 0.0, 0.0]), z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])
    return Rigid3(R, -R @ np.asarray(center, dtype=np.float64))


def default_camera(model: str = "PINHOLE", width: int = 1024, height: int = 768, focal: float = 900.0) -> Camera:
    """A camera of the given COLMAP model with the principal point at the centre and mild distortion."""
    from photogram.camera import camera_model

    cls = camera_model(model)
    params = cls.default_params(width, height, focal)
    distortion = {"SIMPLE_RADIAL": [-0.05], "RADIAL": [-0.05, 0.01], "OPENCV": [-0.05, 0.01, 1e-4, -2e-4],
                  "OPENCV_FISHEYE": [0.02, -0.01, 0.002, -0.001],
                  "FULL_OPENCV": [-0.05, 0.01, 1e-4, -2e-4, 0.001, 0.0, 0.0, 0.0]}.get(cls.name)
    if distortion is not None:
        params[list(cls.extra_idxs)] = distortion
    return Camera(cls.name, width, height, params)


def random_two_view_scene(rng: np.random.Generator, num_points: int = 200, camera: Camera | None = None,
                          noise_px: float = 0.0, outlier_ratio: float = 0.0, planar: bool = False,
                          pure_rotation: bool = False, baseline: float = 1.0, depth: float = 6.0) -> TwoViewScene:
    """Two cameras looking at random points that project inside both images.

    Args:
        rng: the random generator.
        num_points: number of correspondences.
        camera: intrinsics of both views (default :func:`default_camera`).
        noise_px: standard deviation of the Gaussian pixel noise.
        outlier_ratio: fraction of correspondences whose second observation is replaced by a random
            pixel.
        planar: put the points on a random plane instead of in a volume.
        pure_rotation: the second camera only rotates about the first camera's centre.
        baseline: distance between the camera centres (world units).
        depth: distance from the cameras to the middle of the scene.
    """
    camera = camera or default_camera()
    target = np.zeros(3)
    c1 = np.array([0.0, 0.0, -depth])
    direction = rng.normal(size=3)
    direction[2] = 0.0
    direction /= np.linalg.norm(direction)
    c2 = c1 if pure_rotation else c1 + baseline * direction
    cam1 = look_at(c1, target + rng.normal(scale=0.2, size=3))
    cam2 = look_at(c2, target + rng.normal(scale=0.2, size=3))
    if pure_rotation:
        cam2 = Rigid3(so3_exp(rng.normal(scale=0.1, size=3)) @ cam1.rotation, np.zeros(3))
        cam2 = Rigid3(cam2.rotation, -cam2.rotation @ c1)
    points = []
    count = 0
    plane_normal = rng.normal(size=3) * np.array([0.3, 0.3, 1.0])
    plane_normal /= np.linalg.norm(plane_normal)
    while count < num_points:
        batch = rng.uniform(-2.0, 2.0, size=(4 * num_points, 3))
        if planar:
            # project onto the plane through the origin with the chosen normal
            batch -= np.outer(batch @ plane_normal, plane_normal)
        px1 = camera.img_from_cam(cam1.apply(batch))
        px2 = camera.img_from_cam(cam2.apply(batch))
        ok = _inside(px1, camera) & _inside(px2, camera)
        points.append(batch[ok])
        count += int(ok.sum())
    X = np.concatenate(points)[:num_points]
    x1 = camera.img_from_cam(cam1.apply(X)) + rng.normal(scale=noise_px, size=(num_points, 2))
    x2 = camera.img_from_cam(cam2.apply(X)) + rng.normal(scale=noise_px, size=(num_points, 2))
    inlier = np.ones(num_points, dtype=bool)
    num_out = round(outlier_ratio * num_points)
    if num_out:
        out_idx = rng.choice(num_points, num_out, replace=False)
        x2[out_idx] = rng.uniform([0, 0], [camera.width, camera.height], size=(num_out, 2))
        inlier[out_idx] = False
    return TwoViewScene(camera, camera, cam1, cam2, X, x1, x2, inlier)


def _inside(pixels: np.ndarray, camera: Camera, margin: float = 1.0) -> np.ndarray:
    return (np.all(np.isfinite(pixels), axis=1) & (pixels[:, 0] > margin) & (pixels[:, 1] > margin)
            & (pixels[:, 0] < camera.width - margin) & (pixels[:, 1] < camera.height - margin))


@dataclass
class MultiViewScene:
    """N views of a point cloud with ground truth.

    Attributes:
        camera: intrinsics shared by all views.
        cams_from_world: the N poses.
        points3d: (P, 3) world points.
        image_index, point_index: (M,) the observation structure (each point seen by several views).
        observations: (M, 2) pixels with noise.
    """

    camera: Camera
    cams_from_world: list[Rigid3]
    points3d: np.ndarray
    image_index: np.ndarray
    point_index: np.ndarray
    observations: np.ndarray


def random_multi_view_scene(rng: np.random.Generator, num_views: int = 6, num_points: int = 300,
                            camera: Camera | None = None, noise_px: float = 0.0, radius: float = 6.0) -> MultiViewScene:
    """Cameras on an arc around a point cloud, each point observed by every view that sees it."""
    camera = camera or default_camera()
    points = rng.uniform(-1.5, 1.5, size=(num_points, 3))
    poses = []
    for k in range(num_views):
        angle = 0.8 * (k / max(num_views - 1, 1) - 0.5)
        center = radius * np.array([np.sin(angle), 0.2 * rng.normal(), -np.cos(angle)])
        poses.append(look_at(center, rng.normal(scale=0.1, size=3)))
    img, pt, obs = [], [], []
    for k, pose in enumerate(poses):
        px = camera.img_from_cam(pose.apply(points))
        ok = _inside(px, camera)
        img.append(np.full(int(ok.sum()), k))
        pt.append(np.flatnonzero(ok))
        obs.append(px[ok] + rng.normal(scale=noise_px, size=(int(ok.sum()), 2)))
    return MultiViewScene(camera, poses, points, np.concatenate(img), np.concatenate(pt), np.concatenate(obs))


@dataclass
class ViewsScene:
    """V views with their own intrinsics of a point cloud, with ground truth (uncalibrated SfM tests).

    Attributes:
        cameras: the V cameras (PINHOLE, from the given calibration matrices).
        cams_from_world: the V poses.
        points3d: (N, 3) world points.
        pixels: (N, V, 2) observed pixels (noise applied); NaN where the point is behind the camera or
            outside its image.
    """

    cameras: list[Camera]
    cams_from_world: list[Rigid3]
    points3d: np.ndarray
    pixels: np.ndarray


def random_views_scene(rng: np.random.Generator, calibrations: np.ndarray, num_points: int = 400,
                       noise_px: float = 0.0, width: int = 1024, height: int = 768, motion: str = "general",
                       radius: float = 6.0) -> ViewsScene:
    """Views of a cloud in [-1.5, 1.5]³ by cameras with the given (V, 3, 3) calibration matrices.

    ``motion``: "general" (centres spread over a cap of a sphere of ``radius``, each looking at its own
    point near the cloud, so the optical axes do not meet), "orbit" (centres on a circle, all looking
    at the cloud's centre), "translation" (one orientation, centres along a line) or "rotation" (one
    centre, several orientations).
    """
    K = np.asarray(calibrations, dtype=np.float64).reshape(-1, 3, 3)
    V = len(K)
    points = rng.uniform(-1.5, 1.5, size=(num_points, 3))
    poses = []
    for k in range(V):
        angle = 1.2 * (k / max(V - 1, 1) - 0.5)
        if motion == "general":
            center = radius * np.array([np.sin(angle), 0.4 * rng.uniform(-1, 1), -np.cos(angle)])
            poses.append(look_at(center, rng.uniform(-0.8, 0.8, size=3)))
        elif motion == "orbit":
            poses.append(look_at(radius * np.array([np.sin(angle), 0.0, -np.cos(angle)]), np.zeros(3)))
        elif motion == "translation":
            poses.append(look_at(np.array([2.0 * angle, 0.0, -radius]), np.array([2.0 * angle, 0.0, 0.0])))
        elif motion == "rotation":
            poses.append(look_at(np.array([0.0, 0.0, -radius]), np.array([2.0 * angle, 0.5 * angle, 0.0])))
        else:
            raise ValueError(f"unknown motion {motion!r}; use general, orbit, translation or rotation")
    cameras = [Camera.from_calibration_matrix(k, width, height) for k in K]
    pixels = np.full((num_points, V, 2), np.nan)
    for k, (pose, camera) in enumerate(zip(poses, cameras, strict=True)):
        pc = pose.apply(points)
        px = camera.img_from_cam(pc) + rng.normal(scale=noise_px, size=(num_points, 2))
        ok = (pc[:, 2] > 0) & _inside(px, camera)
        pixels[ok, k] = px[ok]
    return ViewsScene(cameras, poses, points, pixels)
