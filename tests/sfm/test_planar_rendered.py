"""A rendered textured plane seen by a moving camera, through the whole pipeline (issue 7).

The demo renderer (photogram.scene.render) paints a 6 x 4 m textured floor from 8 cameras moving
sideways and looking obliquely down at it; features, matching and verification run as in
``photogram reconstruct``. Every pair is explained by one homography (PLANAR), so the E-only
initialiser (CALIBRATED pairs only) finds no pair, while the homography initialiser registers all
images with relative rotation errors ≤ 0.1°. The orthophoto of the reconstructed floor is then made.
"""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.features.sift import SiftOptions
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.io.workspace import Workspace
from photogram.mosaic import orthophoto
from photogram.pipeline import run_features, run_mapping, run_matching
from photogram.scene.render import TexturedPatch, random_texture, render
from photogram.scene.synthetic import look_at
from photogram.scene.two_view_geometry import TwoViewConfiguration
from photogram.sfm.planar import fit_plane, plane_from_world

pytestmark = pytest.mark.slow

CAMERA = Camera("PINHOLE", 800, 600, [650.0, 650.0, 400.0, 300.0])


def floor_scene(folder, num_views: int = 8):
    rng = np.random.default_rng(0)
    patches = []
    for i, j in itertools.product(range(3), range(2)):  # the floor y = 0 (y down), 3 x 2 tiles of 2 m
        x0, z0 = -3.0 + 2.0 * i, 2.0 * j
        corners = np.array([[x0, 0, z0 + 2], [x0 + 2, 0, z0 + 2], [x0 + 2, 0, z0], [x0, 0, z0]], dtype=np.float64)
        patches.append(TexturedPatch(corners, random_texture(rng, 512, 512)))
    poses = []
    for k in range(num_views):
        s = k / (num_views - 1) - 0.5
        pose = look_at(np.array([2.2 * s, -3.0 - 0.3 * np.cos(3 * s), 0.3 + 0.4 * s]), np.array([0.3 * s, 0.0, 2.0]))
        cv2.imwrite(str(folder / f"view_{k:02d}.png"), render(patches, CAMERA, pose))
        poses.append(pose)
    return poses


def test_rendered_plane_reconstructs_from_homographies(tmp_path):
    images = tmp_path / "images"
    images.mkdir()
    poses = floor_scene(images)
    (tmp_path / "camera.txt").write_text("1 PINHOLE 800 600 650 650 400 300\n")
    with Workspace(tmp_path / "workspace") as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=800, max_num_features=4096),
                                                       camera_file=str(tmp_path / "camera.txt")),
                                matching=MatchConfig(num_workers=1))  # the camera file's intrinsics are kept
        run_features(ws, config, images)
        run_matching(ws, config)
        configs = {g.config for g in ws.db.all_two_view_geometries().values() if g.num_inliers}
        assert configs == {TwoViewConfiguration.PLANAR}
        e_only = run_mapping(ws, config.override({"mapping.options.init_from_homography": False}), write_models=False)
        assert e_only.models == [] and len(e_only.mapping.unregistered_reasons) == 8
        done = run_mapping(ws, config, images=images)
        models, report = done.models, done.mapping
    assert len(models) == 1 and not report.unregistered_reasons
    rec = models[0]
    by_name = {rec.images[i].name: i for i in rec.registered_image_ids()}
    assert len(by_name) == 8
    errors = []
    for a, b in itertools.combinations(range(8), 2):
        ia, ib = by_name[f"view_{a:02d}.png"], by_name[f"view_{b:02d}.png"]
        est = rec.images[ib].cam_from_world * rec.images[ia].cam_from_world.inverse()
        gt = poses[b] * poses[a].inverse()
        errors.append(float(relative_rotation_error_deg(est.rotation, gt.rotation)))
    print(f"rendered plane: 8/8 registered, {len(rec.points3d)} points, reprojection error "
          f"{rec.mean_reprojection_error():.3f} px, relative rotation error median {np.median(errors):.4f} deg, "
          f"max {max(errors):.4f} deg")
    assert max(errors) <= 0.1
    # the orthophoto of the floor: its plane holds the points, the cameras are above it
    xyz = np.array([p.xyz for p in rec.points3d.values()])
    plane = fit_plane(xyz)
    extent = np.ptp(xyz, axis=0).max()
    print(f"plane: {plane.num_inliers}/{len(xyz)} inliers (3 sigma), rms {plane.rms / extent:.2e} of the extent, "
          f"median |distance| {np.median(np.abs(plane.distances(xyz))) / extent:.2e} of the extent")
    assert plane.num_inliers > 0.8 * len(xyz)  # depth noise grows with distance: a tail beyond 3 sigma
    assert np.median(np.abs(plane.distances(xyz))) < 1e-3 * extent
    centers = np.array([rec.images[i].cam_from_world.projection_center() for i in rec.registered_image_ids()])
    T = plane_from_world(plane, xyz, centers)
    pixels = {i: cv2.imread(str(images / rec.images[i].name)) for i in rec.registered_image_ids()}
    ortho, info = orthophoto(rec, pixels, T)
    print(f"orthophoto {info['size']} px at GSD {info['gsd']:.4g} (model units), coverage {info['coverage']:.0%}")
    assert ortho.ndim == 3 and info["coverage"] > 0.5
