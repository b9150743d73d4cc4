"""Planar scenes in SfM: initialisation from a homography, the dominant plane and the plane's frame.

Synthetic correspondences of a plane seen by moving cameras (fast); the rendered textured plane through
the whole pipeline is in tests/sfm/test_planar_rendered.py (slow).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.reconstruction import Image
from photogram.scene.synthetic import look_at
from photogram.scene.two_view_geometry import TwoViewConfiguration
from photogram.sfm.incremental import MapperOptions, incremental_mapping
from photogram.sfm.planar import (
    PlaneEstimator,
    fit_plane,
    initial_pair_geometry,
    planar_pair_solutions,
    plane_from_world,
    transform_to_plane_frame,
)

CAMERA = Camera("PINHOLE", 800, 600, [650.0, 650.0, 400.0, 300.0])


def planar_inputs(poses: list[Rigid3], seed: int = 0, num_points: int = 1500, noise: float = 0.5,
                  normal: np.ndarray | None = None):
    """Points on the plane y = 0 (or on the plane n·X = 0 through the origin, within 3 units of it), their
    noisy projections and the verified pairs."""
    rng = np.random.default_rng(seed)
    if normal is None:
        points = np.c_[rng.uniform(-4, 4, num_points), np.zeros(num_points), rng.uniform(-1, 6, num_points)]
    else:
        basis = np.linalg.svd(np.asarray(normal, dtype=np.float64)[None])[2][1:]  # two axes of the plane
        points = rng.uniform(-3, 3, (num_points, 2)) @ basis
    images, keypoint_of_point = {}, []
    for k, pose in enumerate(poses):
        pc = pose.apply(points)
        px = CAMERA.img_from_cam(pc)
        ok = (pc[:, 2] > 0.1) & np.all((px > 1) & (px < [CAMERA.width - 1, CAMERA.height - 1]), axis=1)
        ids = np.flatnonzero(ok)
        images[k + 1] = Image(k + 1, f"{k:02d}.png", 1, None, px[ids] + rng.normal(scale=noise, size=(len(ids), 2)))
        keypoint_of_point.append({int(p): i for i, p in enumerate(ids)})
    geometries = {}
    for a, b in itertools.combinations(range(len(poses)), 2):
        common = sorted(set(keypoint_of_point[a]) & set(keypoint_of_point[b]))
        if len(common) < 50:
            continue
        matches = np.array([[keypoint_of_point[a][p], keypoint_of_point[b][p]] for p in common])
        geometries[(a + 1, b + 1)] = estimate_two_view_geometry(
            images[a + 1].keypoints, images[b + 1].keypoints, matches, CAMERA, CAMERA,
            TwoViewGeometryOptions(max_error=2.0), np.random.default_rng(a * 10 + b))
    return points, {1: CAMERA.copy()}, images, geometries


def strip_poses(num_views: int = 6) -> list[Rigid3]:
    """A camera moving sideways above the plane y = 0 (y down: above is y < 0), looking obliquely down."""
    poses = []
    for k in range(num_views):
        s = k / (num_views - 1) - 0.5
        center = np.array([2.5 * s, -3.0 - 0.3 * np.cos(3 * s), 0.2 + 0.4 * s])
        poses.append(look_at(center, np.array([0.3 * s, 0.0, 2.5])))
    return poses


def max_relative_rotation_error(rec, poses: list[Rigid3]) -> float:
    ids = rec.registered_image_ids()
    errors = []
    for i, j in itertools.combinations(ids, 2):
        est = rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()
        gt = poses[j - 1] * poses[i - 1].inverse()
        errors.append(float(relative_rotation_error_deg(est.rotation, gt.rotation)))
    return max(errors)


def test_planar_scene_initialises_from_the_homography_where_e_only_fails() -> None:
    poses = strip_poses(6)
    _, cameras, images, geometries = planar_inputs(poses)
    configs = {g.config for g in geometries.values()}
    assert configs <= {TwoViewConfiguration.PLANAR}, configs  # every pair is explained by one homography
    options = MapperOptions(refine_focal=False, refine_extra=False)
    models, report = incremental_mapping(cameras, images, geometries, options)
    assert len(models) == 1 and not report.unregistered_reasons
    rec = models[0]
    assert len(rec.registered_image_ids()) == 6
    assert rec.mean_reprojection_error() < 1.0
    error = max_relative_rotation_error(rec, poses)
    print(f"planar scene: 6/6 registered, max relative rotation error {error:.4f} deg")
    assert error <= 0.1
    # the E-only initialiser (CALIBRATED pairs only, the behaviour before planar support) finds no pair
    e_only = MapperOptions(refine_focal=False, refine_extra=False, init_from_homography=False)
    models, report = incremental_mapping(cameras, images, geometries, e_only)
    assert models == [] and len(report.unregistered_reasons) == 6


def test_pure_rotation_pair_never_initialises() -> None:
    center = np.array([0.0, -3.0, 0.0])
    poses = [look_at(center, np.array([x, 0.0, 2.5])) for x in (-0.6, -0.2, 0.2, 0.6)]
    _, cameras, images, geometries = planar_inputs(poses)
    assert {g.config for g in geometries.values()} == {TwoViewConfiguration.PANORAMIC}
    models, _ = incremental_mapping(cameras, images, geometries, MapperOptions())
    assert models == []
    # even a pure-rotation geometry handed over as PLANAR is refused (zero translation)
    pair = next(iter(geometries))
    g = geometries[pair]
    g.config = TwoViewConfiguration.PLANAR
    models, _ = incremental_mapping(cameras, images, {pair: g}, MapperOptions(init_min_num_inliers=10))
    assert models == []


def test_initial_pair_geometry_resolves_the_two_fold_ambiguity_with_other_views() -> None:
    """Four cameras at random positions about 4 units from a plane tilted from them by a random ~0-40°: two
    decompositions often stay valid for a pair; the one the other views agree with is the true pose,
    also where the first-ranked (fronto-parallel tie-break) is wrong."""
    resolved = ambiguous = first_wrong = 0
    for seed in range(12):
        rng = np.random.default_rng(seed)
        normal = np.array([*(rng.normal(size=2) * 0.4), -1.0])
        base = Rigid3(np.eye(3), np.array([0.0, 0.0, 4.0]))  # world origin 4 units in front of the cameras
        poses = [Rigid3(so3_exp(rng.normal(size=3) * 0.15), rng.normal(size=3) * 0.8) * base for _ in range(4)]
        _, cameras, images, geometries = planar_inputs(poses, seed, num_points=600, normal=normal)
        pair = (1, 2)
        g = geometries.get(pair)
        if g is None or g.config != TwoViewConfiguration.PLANAR:
            continue
        solutions = [s for s in planar_pair_solutions(g, CAMERA, CAMERA, images[1].keypoints, images[2].keypoints)
                     if not s.is_pure_rotation]
        if len(solutions) < 2:
            continue
        ambiguous += 1
        truth = poses[1] * poses[0].inverse()
        first_error = relative_rotation_error_deg(solutions[0].cam2_from_cam1.rotation, truth.rotation)
        first_wrong += first_error > 5.0  # the spurious solutions here are 30-60 degrees off
        chosen = initial_pair_geometry(pair, geometries, cameras, images)
        error = relative_rotation_error_deg(chosen.cam2_from_cam1.rotation, truth.rotation)
        resolved += error < 1.0
        assert np.linalg.norm(chosen.cam2_from_cam1.translation) == pytest.approx(1.0)
        assert chosen.tri_angle > 0
    print(f"ambiguous pairs {ambiguous}, first-ranked solution wrong in {first_wrong}, resolved {resolved}")
    assert ambiguous >= 5 and first_wrong >= 1
    assert resolved == ambiguous


def test_non_planar_geometry_is_passed_through() -> None:
    poses = strip_poses(3)
    _, cameras, images, geometries = planar_inputs(poses)
    g = geometries[(1, 2)]
    g.config = TwoViewConfiguration.CALIBRATED
    assert initial_pair_geometry((1, 2), geometries, cameras, images) is g


def test_fit_plane_with_outliers_and_noise() -> None:
    rng = np.random.default_rng(3)
    normal = np.array([0.2, -0.9, 0.3])
    normal /= np.linalg.norm(normal)
    basis = np.linalg.svd(normal[None])[2][1:]
    on = rng.uniform(-5, 5, (800, 2)) @ basis + 2.0 * normal + rng.normal(scale=0.01, size=(800, 1)) * normal
    off = rng.uniform(-5, 5, (300, 3))
    points = np.vstack([on, off, [[np.nan, 0, 0]]])
    fit = fit_plane(points, max_distance=0.05, rng=np.random.default_rng(0))
    assert fit.success and fit.num_inliers >= 790
    assert not fit.inlier_mask[-1]
    assert min(np.linalg.norm(fit.normal - normal), np.linalg.norm(fit.normal + normal)) < 5e-3
    assert abs(abs(fit.offset) - 2.0) < 5e-3
    assert fit.rms < 0.02
    assert np.mean(fit.inlier_mask[800:1100]) < 0.05
    np.testing.assert_allclose(np.abs(fit.distances(on)), np.abs(on @ fit.normal - fit.offset))
    # the default threshold (1 % of the spread) finds the same plane
    assert fit_plane(points).num_inliers >= 700


def test_fit_plane_bad_input() -> None:
    assert "needs 3" in fit_plane(np.zeros((2, 3))).message
    line = np.c_[np.linspace(0, 1, 20), np.linspace(0, 2, 20), np.zeros(20)]
    assert "collinear" in fit_plane(line).message
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        fit_plane(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="finite"):
        PlaneEstimator(np.full((4, 3), np.inf))
    with pytest.raises(ValueError, match="no plane"):
        plane_from_world(fit_plane(line))


def test_reconstruction_in_the_plane_frame() -> None:
    """Points of the reconstructed plane at z ≈ 0, cameras above it (z > 0), reprojections unchanged."""
    poses = strip_poses(4)
    _, cameras, images, geometries = planar_inputs(poses)
    models, _ = incremental_mapping(cameras, images, geometries, MapperOptions(refine_focal=False, refine_extra=False))
    rec = models[0]
    xyz = np.array([p.xyz for p in rec.points3d.values()])
    centers = np.array([rec.images[i].cam_from_world.projection_center() for i in rec.registered_image_ids()])
    fit = fit_plane(xyz)
    assert fit.success and fit.num_inliers > 0.95 * len(xyz)
    errors_before = rec.reprojection_errors()
    T = plane_from_world(fit, xyz, centers)
    transform_to_plane_frame(rec, T)
    xyz_plane = np.array([p.xyz for p in rec.points3d.values()])
    spread = np.ptp(xyz_plane[:, :2], axis=0).max()
    assert np.median(np.abs(xyz_plane[:, 2])) < 1e-3 * spread
    assert abs(np.mean(xyz_plane[fit.inlier_mask, :2], axis=0)).max() < 1e-9 * spread + 1e-12
    new_centers = np.array([rec.images[i].cam_from_world.projection_center() for i in rec.registered_image_ids()])
    assert np.all(new_centers[:, 2] > 0)
    np.testing.assert_allclose(rec.reprojection_errors(), errors_before, atol=1e-9)
