"""photogram radiance train / render end to end on a small synthetic scene, and bad input."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

from photogram.cli import main
from photogram.io.colmap_model import write_model
from photogram.io.workspace import Workspace
from photogram.radiance.dataset import load_transforms_views, load_workspace_views
from photogram.radiance.rays import opengl_from_cam_from_world
from photogram.scene.reconstruction import Image, Reconstruction

from .synthetic import RADIUS, sphere_views

FAST = ["--steps", "40", "--batch-rays", "512", "--threads", "1", "--quiet", "--resolution", "20,32"]


def _write_images(folder, views) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for v in views.views:
        rgb = np.where(v.alpha[..., None] > 0, v.colour / np.maximum(v.alpha[..., None], 1e-6), 0)
        bgra = np.concatenate([rgb[..., ::-1], v.alpha[..., None]], axis=2)
        cv2.imwrite(str(folder / v.name), (bgra * 255 + 0.5).astype(np.uint8))


def _write_transforms(tmp_path, views, angle: bool = True):
    _write_images(tmp_path / "train", views)
    cam = views.views[0].camera
    doc = {"frames": [{"file_path": f"./train/{v.name[:-4]}",
                       "transform_matrix": opengl_from_cam_from_world(v.cam_from_world).tolist()} for v in views.views]}
    if angle:
        doc["camera_angle_x"] = 2 * np.arctan(0.5 * cam.width / cam.focal_length_x)
    path = tmp_path / "transforms.json"
    path.write_text(json.dumps(doc))
    return path


def _write_workspace(tmp_path, views):
    ws = Workspace(tmp_path / "ws")
    rec = Reconstruction()
    rec.add_camera(views.views[0].camera.copy(), 1)
    rng = np.random.default_rng(0)
    xyz = rng.normal(size=(60, 3))
    xyz = RADIUS * xyz / np.linalg.norm(xyz, axis=1, keepdims=True)
    for i, v in enumerate(views.views, start=1):
        kp = v.camera.img_from_cam(v.cam_from_world.apply(xyz))
        rec.add_image(Image(i, v.name, 1, v.cam_from_world, kp))
    for k in range(len(xyz)):
        rec.add_point3d(xyz[k], np.array([1, 2]), np.array([k, k]))
    write_model(rec, ws.sparse_dir(0))
    ws.close()
    _write_images(tmp_path / "images", views)
    return ws.root


def test_train_and_render_from_transforms(tmp_path, capsys) -> None:
    views = sphere_views(count=8, size=24)
    path = _write_transforms(tmp_path, views)
    ckpt = tmp_path / "out" / "model.pt"
    assert main(["radiance", "train", str(path), "-o", str(ckpt), "--frames", "v_0..v_5", "--eval-frames",
                 "v_6,v_7", "--max-size", "24", *FAST]) == 0
    assert ckpt.is_file()
    out = capsys.readouterr().out
    assert "held-out views: PSNR" in out and "6 views" in out
    render_dir = tmp_path / "renders"
    assert main(["radiance", "render", str(ckpt), "--transforms", str(path), "--frames", "v_6,v_7", "-o",
                 str(render_dir), "--orbit", "3"]) == 0
    for name in ("v_6.png", "v_7.png", "v_6_depth.png", "orbit_000.png", "orbit.gif", "metrics.json"):
        assert (render_dir / name).is_file(), name
    img = cv2.imread(str(render_dir / "v_6.png"))
    assert img.shape == (24, 24, 3)
    metrics = json.loads((render_dir / "metrics.json").read_text())
    assert set(metrics["per_view"]) == {"v_6.png", "v_7.png"} and metrics["mean"]["psnr"] > 12
    # the same command again resumes from the checkpoint (nothing left to do at 40 steps)
    assert main(["radiance", "train", str(path), "-o", str(ckpt), "--frames", "v_0..v_5", "--max-size", "24",
                 *FAST]) == 0
    assert "resuming" in capsys.readouterr().out


def test_train_on_a_workspace_writes_the_report_data(tmp_path) -> None:
    views = sphere_views(count=6, size=24)
    root = _write_workspace(tmp_path, views)
    loaded = load_workspace_views(root, image_dir=tmp_path / "images")
    assert loaded.names() == sorted(v.name for v in views.views) and "sparse points" in loaded.box_from
    assert main(["radiance", "train", str(root), "--images", str(tmp_path / "images"), "--eval-frames", "v_5",
                 "--max-size", "24", "--eval-every", "1", *FAST]) == 0
    doc = json.loads((root / "reports" / "radiance.json").read_text())
    assert doc["title"] == "Radiance field" and doc["steps"] == 40 and doc["views"] == 5
    assert set(doc["curve"]) >= {"x", "psnr", "xlabel", "ylabel"} and len(doc["curve"]["x"]) >= 1
    assert (root / "reports" / "radiance_v_5.png").is_file()
    assert (root / "radiance" / "checkpoint.pt").is_file()


def test_workspace_without_a_model_is_a_clear_error(tmp_path, capsys) -> None:
    ws = Workspace(tmp_path / "empty")
    ws.close()
    with pytest.raises(FileNotFoundError, match="no sparse model"):
        load_workspace_views(ws.root, image_dir=tmp_path)
    assert main(["radiance", "train", str(ws.root), *FAST]) == 1
    assert "no sparse model" in capsys.readouterr().err


def test_images_of_mixed_sizes_are_a_clear_error(tmp_path) -> None:
    views = sphere_views(count=3, size=24)
    path = _write_transforms(tmp_path, views)
    big = cv2.resize(cv2.imread(str(tmp_path / "train" / "v_1.png"), cv2.IMREAD_UNCHANGED), (48, 48))
    cv2.imwrite(str(tmp_path / "train" / "v_1.png"), big)
    with pytest.raises(ValueError, match="mixed sizes"):
        load_transforms_views(path)
    # in a workspace: the image is not its camera's size
    root = _write_workspace(tmp_path, views)
    cv2.imwrite(str(tmp_path / "images" / "v_1.png"), big)
    with pytest.raises(ValueError, match=r"v_1.png: the image is 48x48 but its camera is 24x24"):
        load_workspace_views(root, image_dir=tmp_path / "images")


def test_transforms_without_focal_length_is_a_clear_error(tmp_path, capsys) -> None:
    path = _write_transforms(tmp_path, sphere_views(count=2, size=24), angle=False)
    assert main(["radiance", "train", str(path), *FAST]) == 1
    err = capsys.readouterr().err
    assert "camera_angle_x or fl_x" in err and str(path) in err
