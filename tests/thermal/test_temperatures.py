"""Per-point temperatures: bilinear sampling convention, per-point statistics, PLY fields, the
consistency report and its sanity check, on a synthetic model with known values."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.io.ply import read_ply
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.thermal.consistency import (
    consistency_report,
    random_pixel_spread,
    shared_point_pairs,
    write_consistency_plots,
)
from photogram.thermal.radiometric import RadiometricCalibration
from photogram.thermal.stage import thermal_summary_lines
from photogram.thermal.temperatures import (
    colour_map,
    falloff_radius2,
    fit_value_drift,
    point_temperatures,
    robust_point_statistics,
    sample_bilinear,
    write_thermal_ply,
)


def test_bilinear_sampling_follows_the_colmap_pixel_convention():
    img = np.arange(12, dtype=np.float64).reshape(3, 4)  # value = 4 r + c
    centres = np.array([[0.5, 0.5], [3.5, 2.5], [1.5, 1.5]])
    np.testing.assert_allclose(sample_bilinear(img, centres), [0, 11, 5])
    np.testing.assert_allclose(sample_bilinear(img, [[1.0, 0.5], [1.5, 1.0]]), [0.5, 3.0])  # half-way
    np.testing.assert_allclose(sample_bilinear(img, [[-3.0, 0.5], [9.0, 9.0]]), [0, 11])  # clamped
    # agrees with OpenCV's remap once the half-pixel shift is made (the one conversion)
    rng = np.random.default_rng(0)
    big = rng.uniform(0, 100, (30, 40))
    xy = rng.uniform(1, 29, (50, 2))
    ref = cv2.remap(big.astype(np.float32), (xy[:, 0] - 0.5).astype(np.float32).reshape(1, -1),
                    (xy[:, 1] - 0.5).astype(np.float32).reshape(1, -1), cv2.INTER_LINEAR)[0]
    np.testing.assert_allclose(sample_bilinear(big, xy), ref, atol=1e-3)


def test_point_statistics_match_numpy():
    rng = np.random.default_rng(1)
    counts = rng.integers(1, 7, 50)
    obs_point = np.repeat(np.arange(50), counts)
    samples = rng.normal(20, 2, obs_point.size)
    perm = rng.permutation(obs_point.size)  # order must not matter
    stats = robust_point_statistics(samples[perm], obs_point[perm], 52)
    for p in range(50):
        v = samples[obs_point == p]
        assert stats["median"][p] == pytest.approx(np.median(v))
        assert stats["std"][p] == pytest.approx(np.std(v))
        assert stats["mad"][p] == pytest.approx(np.median(np.abs(v - np.median(v))))
        assert stats["count"][p] == len(v)
    assert stats["count"][50] == 0 and np.isnan(stats["median"][51])


def _scene(tmp_path, noise: float = 0.0, seed: int = 0):
    """Three cameras looking at a plane z = 5 whose 'temperature' is T(X, Y) = 3000 + 40 X + 25 Y;
    each view's 16-bit image is that field rendered through the camera (plus noise)."""
    rng = np.random.default_rng(seed)
    w, h, f = 160, 120, 150.0
    cam = Camera("PINHOLE", w, h, [f, f, w / 2, h / 2])
    rec = Reconstruction()
    rec.add_camera(cam, 1)
    poses = [Rigid3(np.eye(3), np.array([tx, 0.0, 0.0])) for tx in (0.0, -0.4, -0.8)]
    uu, vv = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    pts = np.column_stack([rng.uniform(-1.0, 2.0, 60), rng.uniform(-1.0, 1.0, 60), np.full(60, 5.0)])
    keypoints = []
    for k, pose in enumerate(poses):
        # the plane point seen at each pixel: X = x z + C
        X = (uu - w / 2) / f * 5.0 - pose.translation[0]
        Y = (vv - h / 2) / f * 5.0
        values = 3000 + 40 * X + 25 * Y + rng.normal(0, noise, X.shape)
        cv2.imwrite(str(tmp_path / f"v{k}.png"), np.clip(np.round(values), 0, 65535).astype(np.uint16))
        keypoints.append(cam.img_from_cam(pose.apply(pts)))
        rec.add_image(Image(k + 1, f"v{k}.png", 1, pose, keypoints[-1]))
    for j, X in enumerate(pts):
        seen = [k for k in range(3) if np.all((keypoints[k][j] > 0) & (keypoints[k][j] < [w, h]))]
        if len(seen) >= 2:
            rec.add_point3d(X, np.array(seen) + 1, np.full(len(seen), j))
    truth = {pid: 3000 + 40 * p.xyz[0] + 25 * p.xyz[1] for pid, p in rec.points3d.items()}
    return rec, truth


def test_point_temperatures_track_the_surface(tmp_path):
    rec, truth = _scene(tmp_path)
    temps = point_temperatures(rec, tmp_path)
    assert temps.unit == "counts"
    assert len(temps.point3d_ids) == len(rec.points3d) > 20
    expected = np.array([truth[int(p)] for p in temps.point3d_ids])
    np.testing.assert_allclose(temps.median, expected, atol=0.6)  # rounding of the 16-bit image
    assert np.all(temps.std < 0.6) and np.all(temps.count >= 2)
    # a linear calibration converts, and the unit says so
    cal = RadiometricCalibration.linear(0.01, -30.0, "degC")
    converted = point_temperatures(rec, tmp_path, cal)
    assert converted.unit == "degC"
    np.testing.assert_allclose(converted.median, 0.01 * temps.median - 30.0, atol=1e-9)


def test_unreadable_image_is_left_out_not_fatal(tmp_path):
    rec, _ = _scene(tmp_path)
    (tmp_path / "v2.png").write_bytes(b"")
    temps = point_temperatures(rec, tmp_path)
    assert np.all(np.isnan(temps.samples[temps.obs_image == 3]))
    assert np.all(np.isfinite(temps.median[temps.count > 0]))


def test_thermal_ply_fields_round_trip(tmp_path):
    rec, _ = _scene(tmp_path)
    temps = point_temperatures(rec, tmp_path)
    write_thermal_ply(tmp_path / "t.ply", temps)
    ply = read_ply(tmp_path / "t.ply")
    np.testing.assert_allclose(ply["temperature"], temps.median.astype(np.float32))
    np.testing.assert_array_equal(ply["temperature_count"], temps.count)
    assert {"temperature_std", "temperature_mad"} <= set(ply)
    assert b"temperature unit: counts" in (tmp_path / "t.ply").read_bytes()[:600]
    colours = colour_map(temps.median)
    np.testing.assert_array_equal(ply["colors"][:, :3], colours)
    order = np.argsort(temps.median)
    assert colours[order[-1]].sum() > colours[order[0]].sum()  # inferno: hot is bright


def test_consistency_report_and_sanity_check(tmp_path):
    rec, _ = _scene(tmp_path, noise=1.0)
    temps = point_temperatures(rec, tmp_path)
    images = {i: cv2.imread(str(tmp_path / f"v{i - 1}.png"), cv2.IMREAD_UNCHANGED).astype(float) for i in (1, 2, 3)}
    spread = random_pixel_spread(temps, images, np.random.default_rng(0))
    report = consistency_report(temps, spread, num_worst=5)
    sanity = report["sanity"]
    assert sanity["passed"] and sanity["median_point_spread"] < 0.2 * sanity["median_random_pixel_spread"]
    view = report["view_vs_view"]
    assert view["correlation"] > 0.99 and view["shared_points"] == len(view["values_a"])
    pairs = shared_point_pairs(temps)
    assert [len(p[2]) for p in pairs] == sorted((len(p[2]) for p in pairs), reverse=True)
    assert len(report["worst_points"]) == 5
    assert report["worst_points"][0]["std"] >= report["worst_points"][-1]["std"]
    assert sum(report["spread"]["histogram_of_std"]["counts"]) == report["points_seen_twice"]
    json.dumps(report)  # JSON-ready
    plots = write_consistency_plots(report, tmp_path / "reports")
    for path in plots.values():
        img = cv2.imread(path)
        assert img is not None and img.shape[2] == 3
    assert set(plots) == {"spread_histogram", "view_vs_view"}


def test_a_wrong_sampling_fails_the_sanity_check(tmp_path):
    rec, _ = _scene(tmp_path, noise=1.0)
    temps = point_temperatures(rec, tmp_path)
    images = {i: cv2.imread(str(tmp_path / f"v{i - 1}.png"), cv2.IMREAD_UNCHANGED).astype(float) for i in (1, 2, 3)}
    shuffled = temps.samples.copy()
    np.random.default_rng(3).shuffle(shuffled)  # samples that do not follow the points
    stats = robust_point_statistics(shuffled, temps.obs_point, len(temps.point3d_ids))
    temps.std, temps.median, temps.mad = stats["std"], stats["median"], stats["mad"]
    report = consistency_report(temps, random_pixel_spread(temps, images, np.random.default_rng(0)))
    assert not report["sanity"]["passed"] or report["sanity"]["ratio"] > 0.5


def test_per_image_offsets_recover_a_raw_count_drift(tmp_path):
    rec, _truth = _scene(tmp_path)
    drift = {1: -60.0, 2: 15.0, 3: 45.0}  # e.g. the counts of each frame after a shutter correction
    for image_id, offset in drift.items():
        path = tmp_path / f"v{image_id - 1}.png"
        img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED).astype(float) + offset
        cv2.imwrite(str(path), img.astype(np.uint16))
    temps = point_temperatures(rec, tmp_path)
    got = np.array([temps.image_offsets[i] for i in (1, 2, 3)])
    want = np.array(list(drift.values()))
    np.testing.assert_allclose(got, want - want.mean(), atol=0.6)
    assert np.median(temps.std[temps.count >= 2]) > 20  # the raw values disagree across views ...
    assert np.median(temps.std_corrected[temps.count >= 2]) < 0.6  # ... by the drift only
    images = {i: cv2.imread(str(tmp_path / f"v{i - 1}.png"), cv2.IMREAD_UNCHANGED).astype(float) for i in (1, 2, 3)}
    report = consistency_report(temps, random_pixel_spread(temps, images, np.random.default_rng(1)))
    assert report["image_offsets"]["offset_std"] == pytest.approx(np.std(want), abs=0.6)
    corrected = report["sanity"]["offset_corrected"]
    assert corrected["passed"] and corrected["median_point_spread"] < 0.1 * corrected["median_random_pixel_spread"]
    write_thermal_ply(tmp_path / "t.ply", temps)
    ply = read_ply(tmp_path / "t.ply")
    np.testing.assert_allclose(ply["temperature"], temps.median.astype(np.float32))  # measured values unchanged
    assert "temperature_offset_corrected" in ply


def test_fit_value_drift_recovers_offsets_and_a_radial_falloff():
    rng = np.random.default_rng(4)
    num_points, num_images, views = 400, 8, 4
    point_value = rng.uniform(7000, 7600, num_points)
    offsets = rng.normal(0, 30, num_images)
    obs_point = np.repeat(np.arange(num_points), views)
    obs_image = np.concatenate([rng.choice(num_images, views, replace=False) for _ in range(num_points)]) + 10
    radius2 = rng.uniform(0, 1, obs_point.size)
    a1, a2 = 55.0, -12.0
    samples = (point_value[obs_point] + offsets[obs_image - 10] + a1 * radius2 + a2 * radius2 ** 2
               + rng.normal(0, 0.5, obs_point.size))
    drift = fit_value_drift(samples, obs_point, obs_image, num_points, np.ones_like(obs_point), radius2)
    assert drift.camera_ids.tolist() == [1] and drift.falloff_fitted.tolist() == [True]
    np.testing.assert_allclose(drift.falloff[0], [a1, a2], atol=1.5)
    np.testing.assert_allclose(drift.offsets, offsets - offsets.mean(), atol=0.5)
    residual = samples - drift.shift(obs_image, np.ones_like(obs_point), radius2)
    per_point = residual.reshape(num_points, views)
    assert np.median(per_point.std(axis=1)) < 0.6  # only the noise is left
    # without radii only the offsets are fitted (the old model), and they absorb the fall-off's mean
    plain = fit_value_drift(samples, obs_point, obs_image, num_points)
    assert not plain.falloff_fitted.any() and np.all(plain.falloff == 0)
    # points seen at one radius each say nothing about the fall-off: it stays 0, not a guess
    same_radius = np.repeat(rng.uniform(0, 1, num_points), views)
    flat = fit_value_drift(samples, obs_point, obs_image, num_points, None, same_radius)
    assert not flat.falloff_fitted.any() and np.all(flat.falloff == 0)


def test_falloff_radius2_is_zero_at_the_centre_and_one_at_the_corners():
    np.testing.assert_allclose(falloff_radius2([[80, 60], [0, 0], [160, 120], [160, 60]], 160, 120),
                               [0.0, 1.0, 1.0, 0.64])


def test_point_temperatures_remove_the_camera_falloff(tmp_path):
    rec, _truth = _scene(tmp_path)
    a1 = 80.0  # values rise towards the edges of every frame
    for k in range(3):
        path = tmp_path / f"v{k}.png"
        img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED).astype(float)
        ys, xs = np.mgrid[0:120, 0:160]
        r2 = falloff_radius2(np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5]), 160, 120).reshape(120, 160)
        cv2.imwrite(str(path), np.round(img + a1 * r2 + 20.0 * k).astype(np.uint16))
    temps = point_temperatures(rec, tmp_path)
    assert temps.drift.falloff_fitted.tolist() == [True]
    assert temps.drift.falloff[0].sum() == pytest.approx(a1, abs=8.0)  # at the corners
    multi = temps.count >= 2
    assert np.median(temps.std[multi]) > 10 and np.median(temps.std_corrected[multi]) < 1.0
    images = {i: cv2.imread(str(tmp_path / f"v{i - 1}.png"), cv2.IMREAD_UNCHANGED).astype(float) for i in (1, 2, 3)}
    report = consistency_report(temps, random_pixel_spread(temps, images, np.random.default_rng(2)))
    falloff = report["image_offsets"]["falloff"]
    assert falloff["cameras"]["1"]["fitted"] and falloff["image_camera"] == {"v0.png": 1, "v1.png": 1, "v2.png": 1}
    assert report["sanity"]["offset_corrected"]["passed"]
    lines = thermal_summary_lines({"unit": "counts", "models": [report | {"model": 0, "ply": "p.ply"}]})
    assert any("radial fall-off of camera 1" in line and "at the corners" in line for line in lines)
    json.dumps(report)  # the report is plain JSON
