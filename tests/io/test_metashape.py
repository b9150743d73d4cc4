"""Metashape cameras export: poses in the world frame (chunk transform applied), markers, measurements;
and the leave-one-out control-point check of photogram.evaluation on a synthetic scene."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import shared_data_dir
from photogram.evaluation import GroundTruthCamera, control_point_errors, evaluate, read_ground_truth
from photogram.geometry.rigid import Rigid3, Sim3
from photogram.geometry.rotation import so3_exp
from photogram.io.metashape import read_metashape_cameras
from photogram.scene.reconstruction import Image, Reconstruction

F = 700.0


def _xml(path, chunk_from_cams, world_from_chunk: Sim3, markers, measurements):
    cams = "\n".join(
        f'<camera id="{k}" sensor_id="0" label="img{k}"><transform>'
        + " ".join(f"{v:.17g}" for v in np.vstack([np.c_[T.rotation, T.translation], [0, 0, 0, 1]]).ravel())
        + "</transform></camera>" for k, T in enumerate(chunk_from_cams))
    cams += '\n<camera id="99" sensor_id="0" label="not-aligned"/>'
    marks = "\n".join(f'<marker id="{k}" label="{label}"><reference x="{float(x)!r}" y="{float(y)!r}" z="{float(z)!r}" '
                      f'enabled="{"true" if k % 2 == 0 else "false"}"/></marker>'
                      for k, (label, (x, y, z)) in enumerate(markers.items()))
    locs = "\n".join(f'<marker marker_id="{k}">' + "".join(
        f'<location camera_id="{cam}" x="{float(uv[0])!r}" y="{float(uv[1])!r}"/>' for cam, uv in measurements[label])
        + "</marker>" for k, label in enumerate(markers))
    R = " ".join(f"{v:.17g}" for v in world_from_chunk.rotation.ravel())
    t = " ".join(f"{v:.17g}" for v in world_from_chunk.translation)
    path.write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<document version="1.2.0"><chunk label="c">
<sensors><sensor id="0" type="frame"><calibration type="frame"><f>{F}</f></calibration></sensor></sensors>
<components><component id="0"><transform><rotation locked="true">{R}</rotation><translation>{t}</translation>
<scale>{world_from_chunk.scale!r}</scale></transform></component></components>
<cameras>{cams}</cameras><markers>{marks}</markers>
<frames><frame id="0"><markers>{locs}</markers></frame></frames></chunk></document>""")


def _scene(rng, num_cams=6):
    world_from_chunk = Sim3(2.5, so3_exp(np.array([0.3, -0.2, 0.9])), np.array([1000.0, 2000.0, 100.0]))
    cam_from_world = [Rigid3(so3_exp(rng.normal(0, 0.05, 3)), np.array([-0.8 * k + 2.0, 0.1, 8.0]))
                      for k in range(num_cams)]
    markers = {f"P{k}": rng.uniform([-3, -2, -1], [3, 2, 1]) for k in range(6)}
    return world_from_chunk, cam_from_world, markers


def test_poses_markers_and_measurements_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    world_from_chunk, cam_from_world, markers_world = _scene(rng)
    chunk_from_world = world_from_chunk.inverse()
    # chunk_from_cam of a camera whose cam_from_world is known: centre and rotation in the chunk frame
    chunk_from_cams = [Rigid3(chunk_from_world.rotation @ p.rotation.T, chunk_from_world.apply(p.projection_center()))
                       for p in cam_from_world]
    cam = Camera("SIMPLE_PINHOLE", 640, 480, [F, 320, 240])
    meas = {label: [(k, cam.img_from_cam(p.apply(X[None]))[0]) for k, p in enumerate(cam_from_world)]
            for label, X in markers_world.items()}
    _xml(tmp_path / "c.xml", chunk_from_cams, world_from_chunk, markers_world, meas)
    doc = read_metashape_cameras(tmp_path / "c.xml")
    assert sorted(doc.cam_from_world) == [f"img{k}" for k in range(6)]  # the unaligned camera is left out
    for k, pose in enumerate(cam_from_world):
        got = doc.cam_from_world[f"img{k}"]
        np.testing.assert_allclose(got.rotation, pose.rotation, atol=1e-9)
        np.testing.assert_allclose(got.translation, pose.translation, atol=1e-7)
    assert doc.focal_length["img0"] == F and doc.world_from_chunk.scale == pytest.approx(2.5)
    assert doc.markers["P0"].enabled and not doc.markers["P1"].enabled
    np.testing.assert_allclose(doc.markers["P3"].reference, markers_world["P3"])
    np.testing.assert_allclose(doc.markers["P2"].measurements["img4"], meas["P2"][4][1])
    truth = read_ground_truth(f"metashape:{tmp_path / 'c.xml'}")
    assert set(truth) == set(doc.cam_from_world) and truth["img2"].focal_length == F


def test_evaluate_matches_image_names_to_labels_and_control_points_check_out(tmp_path):
    rng = np.random.default_rng(1)
    _world_from_chunk, cam_from_world, markers_world = _scene(rng)
    cam = Camera("SIMPLE_PINHOLE", 640, 480, [F, 320, 240])
    # our model: the world seen through an arbitrary similarity (its own gauge)
    model_from_world = Sim3(0.3, so3_exp(np.array([1.0, 0.4, -0.3])), np.array([5.0, -2.0, 1.0]))
    rec = Reconstruction()
    rec.add_camera(cam.copy(), 1)
    for k, pose in enumerate(cam_from_world):
        rec.add_image(Image(k + 1, f"img{k}.tiff", 1, model_from_world.transform_pose(pose)))
    truth = {f"img{k}": GroundTruthCamera(p, F) for k, p in enumerate(cam_from_world)}
    result = evaluate(rec, truth)
    assert result.num_evaluated == 6 and result.relative_rotation_error_median_deg < 1e-6
    noise = 0.3
    meas = {label: {f"img{k}": cam.img_from_cam(p.apply(X[None]))[0] + rng.normal(0, noise, 2)
                    for k, p in enumerate(cam_from_world)} for label, X in markers_world.items()}
    meas["P9"] = {"img0": np.array([10.0, 10.0])}  # one view only: skipped with the reason
    refs = dict(markers_world)
    refs["P9"] = np.zeros(3)
    check = control_point_errors(rec, refs, meas)
    assert check.labels == [f"P{k}" for k in range(6)] and "P9" in check.skipped
    assert check.scale == pytest.approx(1 / 0.3, rel=0.01)
    assert check.loo_rmse < 0.05 and np.all(check.reprojection_error_px < 1.0)
    # a wrong survey coordinate shows up as that point's check-point error
    refs["P2"] = refs["P2"] + np.array([0.5, 0.0, 0.0])
    bad = control_point_errors(rec, refs, meas)
    assert int(np.argmax(bad.loo_norm)) == 2 and bad.loo_norm[2] > 0.4
    assert "check-point RMSE" in bad.table()


def test_thermitage_reference_reprojects_the_markers():
    """The check of SOURCE.md: marker references through chunk + camera transforms with the file's
    f and the image centre reproduce the 60 marker measurements to ~3 px."""
    path = shared_data_dir() / "thermitage-DUNR-TIR" / "Geometric Control" / "DUNR-ImgCoords-TIR.xml"
    if not path.is_file():
        pytest.skip(f"Thermitage data not found: {path}")
    doc = read_metashape_cameras(path)
    assert len(doc.cam_from_world) == 45 and len(doc.markers) == 6
    errors = []
    for marker in doc.markers.values():
        for label, xy in marker.measurements.items():
            p = doc.cam_from_world[label].apply(marker.reference[None])[0]
            f = doc.focal_length[label]
            errors.append(np.linalg.norm(np.array([320 + f * p[0] / p[2], 256 + f * p[1] / p[2]]) - xy))
    assert len(errors) == 60 and np.median(errors) < 3.5 and np.max(errors) < 5.0
