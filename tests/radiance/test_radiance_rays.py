"""Rays of our cameras, the one OpenGL<->OpenCV converter, transforms.json, scene bounds, orbits."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

from photogram.camera import Camera
from photogram.evaluation import read_nerf_transforms
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import so3_exp
from photogram.radiance.rays import (
    bounds_from_cameras,
    bounds_from_points,
    cam_from_world_from_opengl,
    camera_rays,
    canonical_world_from_world,
    composite_background,
    look_at,
    opengl_from_cam_from_world,
    orbit_poses,
    read_transforms,
)


def _pose(seed: int) -> Rigid3:
    rng = np.random.default_rng(seed)
    return Rigid3.from_rotvec(rng.normal(size=3), rng.normal(size=3) * 3)


@pytest.mark.parametrize("camera", [
    Camera("PINHOLE", 64, 48, [50.0, 52.0, 31.0, 25.0]),
    Camera("OPENCV", 64, 48, [50.0, 52.0, 33.5, 22.0, -0.2, 0.05, 0.001, -0.002]),
    Camera("SIMPLE_RADIAL", 64, 48, [50.0, 32.0, 24.0, 0.1]),
])
def test_ray_through_the_principal_point_is_the_optical_axis(camera: Camera) -> None:
    pose = _pose(1)
    o, d, z = camera_rays(camera, pose, camera.principal_point[None])
    np.testing.assert_allclose(o[0], pose.projection_center(), atol=1e-12)
    np.testing.assert_allclose(d[0], pose.rotation[2], atol=1e-9)  # camera z in the world
    assert z[0] == pytest.approx(1.0)


def test_rays_project_back_to_their_pixels() -> None:
    camera = Camera("OPENCV", 40, 30, [35.0, 36.0, 20.5, 14.0, -0.1, 0.02, 0.0, 0.001])
    pose = _pose(2)
    o, d, _ = camera_rays(camera, pose)
    assert o.shape == d.shape == (1200, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    points = o + 2.5 * d
    px = camera.img_from_cam(pose.apply(points))
    ys, xs = np.mgrid[0:30, 0:40]
    np.testing.assert_allclose(px, np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5]), atol=1e-6)


def test_opengl_opencv_round_trip_and_axes() -> None:
    for seed in range(5):
        pose = _pose(seed)
        back = cam_from_world_from_opengl(opengl_from_cam_from_world(pose))
        np.testing.assert_allclose(back.matrix(), pose.matrix(), atol=1e-12)
    # a Blender camera at z = 4 looking down -z at the origin (identity rotation in OpenGL)
    c2w = np.eye(4)
    c2w[2, 3] = 4.0
    pose = cam_from_world_from_opengl(c2w)
    np.testing.assert_allclose(pose.apply(np.zeros(3)), [0, 0, 4])  # in front, on the axis
    np.testing.assert_allclose(pose.apply(np.array([0.0, 1.0, 0.0])), [0, -1, 4])  # world up is image up (y down)
    with pytest.raises(ValueError, match="orthonormal"):
        cam_from_world_from_opengl(np.diag([2.0, 1.0, 1.0, 1.0]))


def _write_transforms(tmp_path, extra: dict, frames: list[dict]):
    path = tmp_path / "transforms.json"
    path.write_text(json.dumps({**extra, "frames": frames}))
    return path


def test_transforms_json_through_the_one_converter(tmp_path) -> None:
    poses = [_pose(s) for s in range(3)]
    frames = [{"file_path": f"./train/r_{i}", "transform_matrix": opengl_from_cam_from_world(p).tolist()}
              for i, p in enumerate(poses)]
    path = _write_transforms(tmp_path, {"camera_angle_x": 0.6911112070083618, "w": 800, "h": 800}, frames)
    got = read_transforms(path)
    assert [f.name for f in got] == ["r_0.png", "r_1.png", "r_2.png"]
    assert got[0].camera.model == "PINHOLE"
    assert got[0].camera.focal_length == pytest.approx(1111.111, abs=1e-3)
    np.testing.assert_allclose(got[0].camera.principal_point, [400, 400])
    gt = read_nerf_transforms(path)
    for f, p in zip(got, poses, strict=True):
        np.testing.assert_allclose(f.cam_from_world.matrix(), p.matrix(), atol=1e-12)
        np.testing.assert_allclose(gt[f.name].cam_from_world.matrix(), p.matrix(), atol=1e-12)
    # nerfstudio intrinsics
    ns = _write_transforms(tmp_path, {"fl_x": 500.0, "fl_y": 510.0, "cx": 320.0, "cy": 240.0, "w": 640, "h": 480,
                                      "k1": -0.1}, frames[:1])
    cam = read_transforms(ns)[0].camera
    assert cam.model == "OPENCV" and cam.params[:4].tolist() == [500.0, 510.0, 320.0, 240.0]


def test_transforms_without_a_focal_length_is_an_error(tmp_path) -> None:
    frames = [{"file_path": "a.png", "transform_matrix": np.eye(4).tolist()}]
    path = _write_transforms(tmp_path, {"w": 100, "h": 100}, frames)
    with pytest.raises(ValueError, match="camera_angle_x or fl_x"):
        read_transforms(path)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not a JSON file"):
        read_transforms(bad)


def test_scene_bounds_from_cameras_and_points() -> None:
    cam = Camera("PINHOLE", 800, 800, [1111.111, 1111.111, 400, 400])
    eyes = [4.0 * np.array([np.cos(a) * np.cos(e), np.sin(a) * np.cos(e), np.sin(e)])
            for a, e in zip(np.linspace(0, 6, 12), np.linspace(0.2, 1.2, 12), strict=True)]
    poses = [look_at(eye + np.array([1.0, -2.0, 0.5]), np.array([1.0, -2.0, 0.5]), np.array([0, 0, 1.0]))
             for eye in eyes]
    box = bounds_from_cameras([cam] * len(poses), poses)
    np.testing.assert_allclose(box.centre, [1.0, -2.0, 0.5], atol=1e-9)
    np.testing.assert_allclose(box.hi - box.centre, 4.0 * 400 / 1111.111, rtol=1e-6)  # half-width of the view
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 1, size=(2000, 3)) * [1, 2, 3]
    pts[:10] = 1e6  # stray points do not move the box
    b = bounds_from_points(pts, percentile=1.0, margin=0.0)
    np.testing.assert_allclose(b.hi, [1, 2, 3], atol=0.1)
    np.testing.assert_allclose(b.lo, [-1, -2, -3], atol=0.1)
    with pytest.raises(ValueError, match="at least 10"):
        bounds_from_points(pts[:5])


def test_compositing_and_orbit() -> None:
    rgb = np.full((2, 2, 3), 0.2, np.float32)
    alpha = np.array([[0.0, 1.0], [0.5, 0.25]], np.float32)
    out = composite_background(rgb, alpha, 1.0)
    np.testing.assert_allclose(out[0, 0], 1.0)
    np.testing.assert_allclose(out[0, 1], 0.2)
    np.testing.assert_allclose(out[1, 0], 0.6)
    poses = [look_at(np.array([3.0 * np.cos(a), 3.0 * np.sin(a), 1.0]), np.zeros(3), np.array([0, 0, 1.0]))
             for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)]  # a ring: the mean up is the ring's axis
    orbit = orbit_poses(poses, np.zeros(3), 8)
    assert len(orbit) == 8
    for p in orbit:
        c = p.projection_center()
        assert np.hypot(c[0], c[1]) == pytest.approx(3.0) and c[2] == pytest.approx(1.0)
        np.testing.assert_allclose(p.apply(np.zeros(3))[:2], 0, atol=1e-9)  # the target on the optical axis


def test_canonical_frame_puts_up_on_z_for_a_tilted_object_capture_and_a_nadir_survey() -> None:
    rng = np.random.default_rng(3)
    tilt = Rigid3(so3_exp(np.array([0.7, -0.4, 1.9])), np.zeros(3))  # a reconstruction's arbitrary frame
    up = np.array([0.0, 0.0, 1.0])
    # hemisphere around an object elongated along the world x axis
    azimuth, elevation = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0.2, 1.2, 20)
    centres = 4.0 * np.stack([np.cos(azimuth) * np.cos(elevation), np.sin(azimuth) * np.cos(elevation),
                              np.sin(elevation)], axis=1)
    poses = [look_at(c, np.zeros(3), up) * tilt.inverse() for c in centres]
    points = rng.normal(size=(500, 3)) * np.array([2.0, 0.5, 0.3]) @ tilt.rotation.T
    canonical = canonical_world_from_world(poses, points)
    R = canonical.rotation @ tilt.rotation  # canonical_from_true
    assert np.allclose(R @ up, up, atol=0.02)
    assert abs(abs((R @ np.array([1.0, 0.0, 0.0]))[0]) - 1.0) < 0.02  # the long axis on +-x
    # look_at keeps the image upright: the camera's down axis is −up
    assert np.allclose(look_at(np.array([0.0, -4.0, 0.0]), np.zeros(3), up).rotation[1], -up)
    # nadir survey, flight lines both ways: up is against the viewing direction
    nadir = []
    for k, x in enumerate(np.linspace(-50, 50, 12)):
        heading = np.array([0.0, 1.0 if k % 2 else -1.0, 0.0])
        centre = np.array([x, 0.0, 100.0])
        nadir.append(look_at(centre, centre - np.array([0.0, 0.0, 1.0]), heading) * tilt.inverse())
    canonical = canonical_world_from_world(nadir)
    assert np.allclose(canonical.rotation @ tilt.rotation @ up, up, atol=1e-6)
