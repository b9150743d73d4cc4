"""Ground-truth evaluation: similarity-invariant figures, and the OpenGL (nerf) pose converter."""

from __future__ import annotations

import json

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.evaluation import GroundTruthCamera, evaluate, read_nerf_transforms
from photogram.geometry.rigid import Rigid3, Sim3
from photogram.geometry.rotation import so3_exp
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.synthetic import default_camera, look_at


def _reconstruction(poses: list[Rigid3]) -> Reconstruction:
    rec = Reconstruction()
    rec.add_camera(default_camera(), 1)
    for k, pose in enumerate(poses):
        rec.add_image(Image(k + 1, f"{k}.png", 1, pose, np.zeros((0, 2))))
    return rec


def test_evaluation_is_invariant_to_a_similarity_and_sees_errors() -> None:
    rng = np.random.default_rng(0)
    truth = [look_at(rng.normal(size=3) * 3 + [0, 0, -6], np.zeros(3)) for _ in range(6)]
    sim = Sim3(2.5, so3_exp(np.array([0.3, -0.2, 0.1])), np.array([1.0, 2.0, 3.0]))
    moved = [sim.inverse().transform_pose(p) for p in truth]  # the same cameras in another frame
    gt = {f"{k}.png": GroundTruthCamera(p) for k, p in enumerate(truth)}
    result = evaluate(_reconstruction(moved), gt)
    assert result.centre_rmse < 1e-9 and result.relative_rotation_error_median_deg < 1e-6
    assert np.isclose(result.scale, 2.5)
    # perturb one rotation by 1 degree: the relative errors see it
    bad = list(moved)
    bad[2] = Rigid3(so3_exp(np.radians([1.0, 0, 0])) @ bad[2].rotation, bad[2].translation)
    assert evaluate(_reconstruction(bad), gt).relative_rotation_error_max_deg == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="at least 3"):
        evaluate(_reconstruction(moved[:2]), gt)


def test_nerf_transforms_converter(tmp_path) -> None:
    # a camera at (0, 0, 4) looking at the origin in OpenGL convention: z backwards, y up
    c2w = np.eye(4)
    c2w[:3, 3] = [0.0, 0.0, 4.0]
    path = tmp_path / "transforms.json"
    path.write_text(json.dumps({"camera_angle_x": 0.7, "w": 800,
                                "frames": [{"file_path": "./train/r_0", "transform_matrix": c2w.tolist()}]}))
    cams = read_nerf_transforms(path)
    pose = cams["r_0.png"].cam_from_world
    assert np.allclose(pose.projection_center(), [0, 0, 4])
    # the origin is in front of the camera (positive depth) and a point up (+y world) is up in the image (−y)
    assert pose.apply(np.zeros(3))[2] == pytest.approx(4.0)
    assert pose.apply(np.array([0.0, 1.0, 0.0]))[1] < 0
    assert cams["r_0.png"].focal_length == pytest.approx(400 / np.tan(0.35))


# ------------------------------------------------------------------------------------ image sizes


def _truth_and_model(model_width: int, model_height: int, focal: float, **gt_fields):
    """Six views; the model's camera is ``model_width`` x ``model_height`` with ``focal``; the truth's focal
    is 1000, with ``gt_fields`` (width, height, principal_point, source)."""
    width, height = model_width, model_height
    rng = np.random.default_rng(1)
    poses = [look_at(rng.normal(size=3) * 3 + [0, 0, -6], np.zeros(3)) for _ in range(6)]
    rec = Reconstruction()
    rec.add_camera(Camera("PINHOLE", width, height, [focal, focal, width / 2, height / 2]), 1)
    for k, pose in enumerate(poses):
        rec.add_image(Image(k + 1, f"{k}.png", 1, pose, np.zeros((0, 2))))
    gt = {f"{k}.png": GroundTruthCamera(p, 1000.0, **gt_fields) for k, p in enumerate(poses)}
    return rec, gt


def test_focal_error_at_the_model_image_size() -> None:
    rec, gt = _truth_and_model(500, 375, 252.5, width=2000, height=1500, source="gt.txt")
    result = evaluate(rec, gt)
    assert result.focal_error_median_rel == pytest.approx(0.01)
    assert result.notes == ["ground truth 2000x1500 rescaled to 500x375"]
    assert "note: ground truth 2000x1500 rescaled to 500x375" in result.table()
    rec, gt = _truth_and_model(2000, 1500, 1010.0, width=2000, height=1500)  # same size: no note
    result = evaluate(rec, gt)
    assert result.focal_error_median_rel == pytest.approx(0.01) and result.notes == []
    rec, gt = _truth_and_model(400, 400, 200.0, width=2000, height=1500, source="gt.txt")
    with pytest.raises(ValueError, match=r"^gt.txt: the ground truth of 0.png is for 2000x1500 images, the "
                                         r"model's camera for 400x400: another aspect ratio"):
        evaluate(rec, gt)
    rec, gt = _truth_and_model(500, 375, 252.5, width=2000)  # only the width known
    result = evaluate(rec, gt)
    assert result.focal_error_median_rel == pytest.approx(0.01)
    assert result.notes == ["ground truth width 2000 rescaled to 500 (its height is unknown)"]


def test_ground_truth_without_a_size_is_checked_by_its_principal_point() -> None:
    rec, gt = _truth_and_model(500, 375, 1010.0, principal_point=(1000.0, 750.0), source="x_par.txt")
    with pytest.raises(ValueError, match=r"^x_par.txt: the ground-truth principal point \(1000, 750\) of 0.png lies "
                                         r"outside the model's 500x375 images: .* \(about 2000x1500 px\)"):
        evaluate(rec, gt)
    rec, gt = _truth_and_model(500, 375, 1010.0, principal_point=(250.0, 190.0))
    result = evaluate(rec, gt)
    assert result.focal_error_median_rel == pytest.approx(0.01)
    assert result.notes[0].startswith("ground truth image size unknown: focal lengths compared unscaled")


def test_readers_give_the_image_size(tmp_path) -> None:
    import cv2

    from photogram.evaluation import read_ground_truth

    line = "{} 1520.4 0 302.32 0 1525.9 246.87 0 0 1 1 0 0 0 -1 0 0 0 -1 0.01 0.02 0.5\n"
    par = tmp_path / "x_par.txt"
    par.write_text("2\n" + line.format("a.png") + line.format("b.png"))
    gt = read_ground_truth(f"middlebury:{par}")["a.png"]
    assert (gt.width, gt.height, gt.principal_point) == (None, None, (302.32, 246.87))
    assert gt.focal_length == pytest.approx(0.5 * (1520.4 + 1525.9)) and gt.source == str(par)
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((480, 640), np.uint8))  # an image beside the file
    assert (read_ground_truth(f"middlebury:{par}")["a.png"].width, read_ground_truth(f"middlebury:{par}")[
        "a.png"].height) == (640, 480)
    (tmp_path / "train").mkdir()
    cv2.imwrite(str(tmp_path / "train" / "r_0.png"), np.zeros((60, 80), np.uint8))
    transforms = tmp_path / "transforms.json"
    transforms.write_text(json.dumps({"camera_angle_x": 0.7, "frames": [
        {"file_path": "./train/r_0", "transform_matrix": np.eye(4).tolist()}]}))
    nerf = read_nerf_transforms(transforms)["r_0.png"]  # no w: the size of the image beside it
    assert (nerf.width, nerf.height) == (80, 60) and nerf.focal_length == pytest.approx(40 / np.tan(0.35))
    xml = tmp_path / "cameras.xml"
    xml.write_text('<document version="1.2.0"><chunk><sensors><sensor id="0" type="frame">'
                   '<resolution width="640" height="512"/><calibration type="frame" class="adjusted">'
                   '<resolution width="640" height="512"/><f>773.7</f></calibration></sensor></sensors>'
                   '<cameras><camera id="0" sensor_id="0" label="a"><transform>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1'
                   '</transform></camera></cameras></chunk></document>')
    ms = read_ground_truth(f"metashape:{xml}")["a"]
    assert (ms.width, ms.height, ms.focal_length) == (640, 512, 773.7)
