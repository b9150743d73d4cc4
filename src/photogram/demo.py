"""The embedded demos, with known ground truth and no data files.

* :func:`run_reconstruction_demo` (``photogram demo``): renders a textured room with a box from
  several cameras (:mod:`photogram.scene.render`), runs the whole pipeline on the rendered images
  (features, matching, verification, incremental mapping) and evaluates the cameras against the truth.
* :func:`run_demo` (``photogram demo --two-view``): two cameras with lens distortion, noisy matches and
  gross outliers; verifies the pair, recovers the pose, triangulates, and reports the errors.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from photogram.geometry.rigid import Rigid3, umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.geometry.triangulation import triangulate_points
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.synthetic import default_camera, random_two_view_scene


@dataclass
class DemoReport:
    """Figures of one demo run (angles in degrees, distances in scene units, pixels in px)."""

    configuration: str
    num_matches: int
    num_true_inliers: int
    num_inliers: int
    inlier_precision: float
    rotation_error_deg: float
    translation_direction_error_deg: float
    median_reprojection_error_px: float
    median_point_error: float
    seconds: float

    def lines(self) -> list[str]:
        return [
            f"model chosen             {self.configuration}",
            f"matches / true inliers   {self.num_matches} / {self.num_true_inliers}",
            f"inliers found            {self.num_inliers} (precision {self.inlier_precision:.1%})",
            f"rotation error           {self.rotation_error_deg:.4f} deg",
            f"translation dir. error   {self.translation_direction_error_deg:.4f} deg",
            f"reprojection error       {self.median_reprojection_error_px:.3f} px (median)",
            f"3D point error           {self.median_point_error:.4f} (median, after similarity alignment)",
            f"time                     {self.seconds * 1e3:.0f} ms",
        ]


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)))


def run_demo(seed: int = 0, num_points: int = 500, noise_px: float = 0.5, outlier_ratio: float = 0.4) -> DemoReport:
    """Run the synthetic two-view demo and measure it against the ground truth."""
    rng = np.random.default_rng(seed)
    camera = default_camera("OPENCV", 1280, 960, 1100.0)
    scene = random_two_view_scene(rng, num_points, camera=camera, noise_px=noise_px, outlier_ratio=outlier_ratio,
                                  baseline=1.5)
    matches = np.column_stack([np.arange(num_points), np.arange(num_points)])
    start = time.perf_counter()
    geometry = estimate_two_view_geometry(scene.points1, scene.points2, matches, camera, camera,
                                          TwoViewGeometryOptions(max_error=2.0), rng)
    if geometry.cam2_from_cam1 is None:
        raise RuntimeError(f"demo: two-view verification failed ({geometry.config.name})")
    inliers = geometry.inlier_matches[:, 0]
    pixels = np.stack([scene.points1[inliers], scene.points2[inliers]], axis=1)
    points = triangulate_points(camera, [Rigid3(), geometry.cam2_from_cam1], pixels)
    seconds = time.perf_counter() - start

    truth = scene.cam2_from_cam1
    projected = np.stack([camera.img_from_cam(points),
                          camera.img_from_cam(geometry.cam2_from_cam1.apply(points))], axis=1)
    reprojection = np.linalg.norm(projected - pixels, axis=2)
    ok = np.all(np.isfinite(points), axis=1)
    truth_points = scene.cam1_from_world.apply(scene.points3d[inliers])  # in camera-1 coordinates
    alignment = umeyama(points[ok], truth_points[ok])
    point_error = np.linalg.norm(alignment.apply(points[ok]) - truth_points[ok], axis=1)
    return DemoReport(
        configuration=geometry.config.name,
        num_matches=num_points,
        num_true_inliers=int(scene.inlier_mask.sum()),
        num_inliers=geometry.num_inliers,
        inlier_precision=float(np.mean(scene.inlier_mask[inliers])),
        rotation_error_deg=float(relative_rotation_error_deg(geometry.cam2_from_cam1.rotation, truth.rotation)),
        translation_direction_error_deg=_angle_deg(geometry.cam2_from_cam1.translation, truth.translation),
        median_reprojection_error_px=float(np.nanmedian(reprojection)),
        median_point_error=float(np.median(point_error)),
        seconds=seconds,
    )


def run_reconstruction_demo(workspace: str | None = None, num_views: int = 10, seed: int = 0):
    """Render the synthetic room, reconstruct it and evaluate against the truth.

    Args:
        workspace: folder for the images and the workspace (a temporary folder, removed afterwards,
            when None).
        num_views: cameras on an arc in front of the scene.
        seed: texture seed.
    Returns:
        (Evaluation, the largest Reconstruction, seconds per stage, the folder or None). On a cold numba
        cache the kernels are compiled first, once, over the cores ("compiling kernels, first run only",
        with its time on stderr), so that no worker process compiles them again.
    """
    import tempfile

    if workspace is None:
        with tempfile.TemporaryDirectory(prefix="photogram-demo-") as tmp:
            evaluation, rec, seconds, _ = run_reconstruction_demo(tmp, num_views, seed)
        return evaluation, rec, seconds, None
    from pathlib import Path

    from photogram._kernels import RECONSTRUCTION_GROUPS, warm_kernels
    from photogram.camera import Camera
    from photogram.config import FeatureConfig, PipelineConfig
    from photogram.evaluation import GroundTruthCamera, evaluate
    from photogram.features.sift import SiftOptions
    from photogram.io.images import write_png
    from photogram.io.workspace import Workspace
    from photogram.pipeline import reconstruct
    from photogram.scene.render import box_room_scene, render
    from photogram.scene.synthetic import look_at

    warm_kernels(RECONSTRUCTION_GROUPS)  # a cold cache: compiled once here, not in every worker
    rng = np.random.default_rng(seed)
    patches = box_room_scene(rng)
    camera = Camera("PINHOLE", 800, 600, [650.0, 650.0, 400.0, 300.0])
    root = Path(workspace)
    images = root / "images"
    images.mkdir(parents=True, exist_ok=True)
    truth = {}
    for k, angle in enumerate(np.linspace(-0.55, 0.55, num_views)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6 - 0.3 * np.cos(3 * angle), 1.6 - 4.5 * np.cos(angle)])
        pose = look_at(center, np.array([0.2, 0.6, 2.0]))
        name = f"view_{k:02d}.png"
        write_png(images / name, render(patches, camera, pose))
        truth[name] = GroundTruthCamera(pose, camera.focal_length, camera.width, camera.height)
    camera_file = root / "camera.txt"
    camera_file.write_text("1 PINHOLE 800 600 650 650 400 300\n")
    config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=800, max_num_features=4096),
                                                   camera_file=str(camera_file)), report=False)
    with Workspace(root / "workspace") as ws:
        result = reconstruct(images, ws, config)  # the camera file is known: its intrinsics are kept
    models, seconds = result.models, result.seconds
    if not models:
        raise RuntimeError("demo: no model was reconstructed")
    return evaluate(models[0], truth), models[0], seconds, root
