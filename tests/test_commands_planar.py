"""The planar commands: ``photogram homography``, ``photogram mosaic`` and ``photogram orthophoto``, on a
rendered textured wall with known homographies (the Oxford images are in tests/real/test_oxford_planar.py)."""

from __future__ import annotations

import argparse
import json

import cv2
import numpy as np
import pytest
from tests.test_mosaic import CAMERA, apply, plane_scene

from photogram.commands import homography as homography_command
from photogram.commands import mosaic as mosaic_command
from photogram.io.colmap_model import read_model, write_model
from photogram.scene.reconstruction import Image, Reconstruction


def run(module, argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="photogram")
    module.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.fixture(scope="module")
def wall(tmp_path_factory):
    images, truth, _, poses = plane_scene()
    folder = tmp_path_factory.mktemp("wall")
    for k, image in enumerate(images):
        cv2.imwrite(str(folder / f"view_{k}.png"), image)
    (folder / "camera.txt").write_text("1 PINHOLE 480 360 420 420 240 180\n")
    return folder, truth, poses


def test_homography_json_with_decompositions(wall, capsys):
    folder, truth, poses = wall
    assert run(homography_command, ["homography", str(folder / "view_0.png"), str(folder / "view_2.png"),
                                    "--camera", str(folder / "camera.txt"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    H = np.array(report["H"])
    H_true = np.linalg.inv(truth[2])  # view 0 -> view 2
    grid = np.c_[np.meshgrid(np.linspace(0, 480, 9), np.linspace(0, 360, 7))[0].ravel(),
                 np.meshgrid(np.linspace(0, 480, 9), np.linspace(0, 360, 7))[1].ravel()]
    assert np.median(np.linalg.norm(apply(H, grid) - apply(H_true, grid), axis=1)) < 0.3
    assert report["num_inliers"] > 100 and report["median_transfer_error_px"] < 0.5
    shift = np.array([[1.0, 0, 0.5], [0, 1.0, 0.5], [0, 0, 1.0]])
    H_cv = np.linalg.inv(shift) @ H @ shift
    np.testing.assert_allclose(np.array(report["H_opencv"]), H_cv / H_cv[2, 2], rtol=1e-9, atol=1e-9)
    assert len(report["decompositions"]) == 4 and not report["pure_rotation"]
    best = [d for d in report["decompositions"] if d["best"]]
    assert len(best) == 1
    rel = poses[2] * poses[0].inverse()
    from photogram.geometry.rotation import relative_rotation_error_deg

    assert relative_rotation_error_deg(np.array(best[0]["rotation"]), rel.rotation) < 0.5
    t = np.array(best[0]["translation_over_d"])
    assert np.degrees(np.arccos(t @ rel.translation / np.linalg.norm(t) / np.linalg.norm(rel.translation))) < 3.0


def test_homography_text_output_and_bad_input(wall, tmp_path, capsys):
    folder, _, _ = wall
    assert run(homography_command, ["homography", str(folder / "view_0.png"), str(folder / "view_1.png")]) == 0
    out = capsys.readouterr().out
    assert "inliers" in out and "H (pixels of A -> pixels of B" in out
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((360, 480), 128, np.uint8))
    with pytest.raises(ValueError, match="0 matches; a homography needs at least 4"):
        run(homography_command, ["homography", str(folder / "view_0.png"), str(blank)])
    noise = tmp_path / "noise.png"
    cv2.imwrite(str(noise), np.random.default_rng(0).integers(0, 255, (360, 480), dtype=np.uint8))
    with pytest.raises(ValueError, match=r"fit one homography|at least 4|collinear|near-singular|infinity"):
        run(homography_command, ["homography", str(folder / "view_0.png"), str(noise)])
    with pytest.raises(ValueError, match="--camera-b needs --camera"):
        run(homography_command, ["homography", str(folder / "view_0.png"), str(folder / "view_1.png"),
                                 "--camera-b", str(folder / "camera.txt")])
    wrong_size = tmp_path / "cam.txt"
    wrong_size.write_text("1 PINHOLE 500 500 420 420 250 250\n")  # another aspect ratio
    with pytest.raises(ValueError):
        run(homography_command, ["homography", str(folder / "view_0.png"), str(folder / "view_1.png"),
                                 "--camera", str(wrong_size), "--json"])


def test_mosaic_command_writes_the_mosaic_and_the_seam_check(wall, tmp_path, capsys):
    folder, _, _ = wall
    out_png, report_json = tmp_path / "mosaic.png", tmp_path / "mosaic.json"
    assert run(mosaic_command, ["mosaic", str(folder), "-o", str(out_png), "--reference", "0", "--quiet",
                                "--min-inliers", "20", "--report", str(report_json)]) == 0
    text = capsys.readouterr().out
    assert "4/4 images" in text and "seam check" in text
    mosaic = cv2.imread(str(out_png))
    report = json.loads(report_json.read_text())
    assert mosaic is not None and list(mosaic.shape[1::-1]) == report["size"]
    assert all(o["median_abs"] < 2.0 for o in report["overlaps"])
    with pytest.raises(ValueError, match="at least 2 images"):
        run(mosaic_command, ["mosaic", str(folder / "view_0.png"), "-o", str(out_png)])
    with pytest.raises(ValueError, match="--reference"):
        run(mosaic_command, ["mosaic", str(folder), "-o", str(out_png), "--reference", "7"])
    with pytest.raises(FileNotFoundError):
        run(mosaic_command, ["mosaic", str(folder / "missing.png"), str(folder), "-o", str(out_png)])


def test_orthophoto_command_and_plane_model(wall, tmp_path, capsys):
    folder, _, poses = wall
    rec = Reconstruction()
    rec.add_camera(CAMERA.copy(), 1)
    rng = np.random.default_rng(0)
    xyz = np.c_[rng.uniform(-2.5, 2.5, (300, 2)), np.full(300, 5.0)]
    for k, pose in enumerate(poses):
        rec.add_image(Image(k + 1, f"view_{k}.png", 1, pose, CAMERA.img_from_cam(pose.apply(xyz))))
    for idx, p in enumerate(xyz):
        rec.add_point3d(p, np.arange(1, len(poses) + 1), np.full(len(poses), idx))
    model = tmp_path / "model"
    write_model(rec, model)
    ortho, plane_model = tmp_path / "ortho.png", tmp_path / "plane"
    assert run(mosaic_command, ["orthophoto", str(model), "--images", str(folder), "-o", str(ortho), "--gsd", "0.02",
                                "--plane-model", str(plane_model), "--report", str(tmp_path / "o.json")]) == 0
    assert "GSD 0.02" in capsys.readouterr().out
    image = cv2.imread(str(ortho))
    info = json.loads((tmp_path / "o.json").read_text())
    assert image is not None and list(image.shape[1::-1]) == info["size"]
    assert info["plane_inliers"] == 300
    moved = read_model(plane_model)
    z = np.array([p.xyz[2] for p in moved.points3d.values()])
    assert np.max(np.abs(z)) < 1e-6
    assert all(moved.images[i].cam_from_world.projection_center()[2] > 0 for i in moved.registered_image_ids())


def test_registered_in_the_cli(wall, tmp_path, capsys):
    from photogram.cli import COMMAND_MODULES, main

    assert {"homography", "mosaic"} <= set(COMMAND_MODULES)
    folder, _, _ = wall
    assert main(["homography", str(folder / "view_0.png"), str(folder / "view_1.png"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["num_inliers"] > 100
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.zeros((360, 480), np.uint8))
    assert main(["homography", str(folder / "view_0.png"), str(blank)]) == 1
    assert "photogram homography: error:" in capsys.readouterr().err
