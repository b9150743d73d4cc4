"""photogram radiance render of poses without images (a camera path): every frame renders, only the
frames whose image exists are scored; training still refuses a missing image (issue 22, item 4)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

from photogram.cli import main
from photogram.radiance.dataset import load_transforms_views, load_workspace_views, ray_table
from photogram.radiance.rays import opengl_from_cam_from_world, read_transforms

from .synthetic import sphere_views
from .test_radiance_cli import FAST, _write_transforms, _write_workspace

SIZE = 24  # the training images' side (and the checkpoint's max_size)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A tiny grid field trained 40 steps on six 24x24 views of the synthetic sphere."""
    folder = tmp_path_factory.mktemp("ckpt")
    path = _write_transforms(folder, sphere_views(count=8, size=SIZE))
    ckpt = folder / "model.pt"
    assert main(["radiance", "train", str(path), "-o", str(ckpt), "--frames", "v_0..v_5", "--max-size", str(SIZE),
                 *FAST]) == 0
    return ckpt


def _render(checkpoint, out, *options) -> int:
    return main(["radiance", "render", str(checkpoint), "-o", str(out), "--threads", "1", "--no-depth", *options])


def _camera_path(tmp_path, count: int = 4, size: dict | None = None, angle: bool = False):
    """A transforms.json of ``count`` sphere poses whose images do not exist (``size``: top-level keys)."""
    views = sphere_views(count=count, size=SIZE, offset=0.5)
    doc = {"frames": [{"file_path": f"./path/f_{i}", "transform_matrix": opengl_from_cam_from_world(v.cam_from_world)
                       .tolist()} for i, v in enumerate(views.views)], **(size or {})}
    if angle:
        doc["camera_angle_x"] = 2 * np.arctan(0.5)  # focal = image width, as the training views
    path = tmp_path / "path.json"
    path.write_text(json.dumps(doc))
    return path


def test_frames_without_images_are_rendered_and_not_scored(checkpoint, tmp_path, capsys) -> None:
    path = _write_transforms(tmp_path, sphere_views(count=8, size=SIZE))
    for name in ("v_6.png", "v_7.png"):
        (tmp_path / "train" / name).unlink()
    out = tmp_path / "renders"
    assert _render(checkpoint, out, "--transforms", str(path), "--frames", "v_4..v_7") == 0
    for stem in ("v_4", "v_5", "v_6", "v_7"):
        assert cv2.imread(str(out / f"{stem}.png")).shape == (SIZE, SIZE, 3), stem
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["per_view"]) == {"v_4.png", "v_5.png"} and metrics["unscored"] == ["v_6.png", "v_7.png"]
    assert metrics["mean"]["psnr"] == pytest.approx(np.mean([m["psnr"] for m in metrics["per_view"].values()]))
    printed = capsys.readouterr().out
    assert "v_6.png: rendered (no image to compare)" in printed and "v_4.png: PSNR" in printed
    assert "2 views, PSNR" in printed and "2 more rendered without an image" in printed

    # no --frames: every frame of the file, with or without its image
    assert _render(checkpoint, tmp_path / "all", "--transforms", str(path)) == 0
    metrics = json.loads((tmp_path / "all" / "metrics.json").read_text())
    assert len(metrics["per_view"]) == 6 and metrics["unscored"] == ["v_6.png", "v_7.png"]
    assert all((tmp_path / "all" / f"v_{i}.png").is_file() for i in range(8))

    # --max-size scales a frame without its image (size from the other frames) as it scales an image
    assert _render(checkpoint, tmp_path / "small", "--transforms", str(path), "--frames", "v_5,v_6",
                   "--max-size", "12") == 0
    for stem in ("v_5", "v_6"):
        assert cv2.imread(str(tmp_path / "small" / f"{stem}.png")).shape == (12, 12, 3), stem
    assert set(json.loads((tmp_path / "small" / "metrics.json").read_text())["per_view"]) == {"v_5.png"}


def test_training_still_refuses_a_missing_image(tmp_path, capsys) -> None:
    path = _write_transforms(tmp_path, sphere_views(count=4, size=SIZE))
    (tmp_path / "train" / "v_3.png").unlink()
    assert load_transforms_views(path).names() == ["v_0.png", "v_1.png", "v_2.png"]  # default: frames with images
    with pytest.raises(FileNotFoundError, match=r"image .*v_3.png of frame v_3.png does not exist"):
        load_transforms_views(path, ["v_2.png", "v_3.png"])
    assert main(["radiance", "train", str(path), "-o", str(tmp_path / "m.pt"), "--frames", "v_0..v_3", *FAST]) == 1
    err = capsys.readouterr().err
    assert "v_3.png" in err and "does not exist" in err
    # views without an image (as the renderer loads them) refuse what needs pixels, naming the view
    views = load_transforms_views(path, ["v_2.png", "v_3.png"], require_images=False)
    assert [v.has_image for v in views.views] == [True, False] and views.names_without_image() == ["v_3.png"]
    with pytest.raises(ValueError, match=r"cannot be trained on: v_3\.png"):
        ray_table(views)
    with pytest.raises(ValueError, match=r"view v_3\.png: no image"):
        views.views[1].rgb(np.ones(3))


def test_camera_path_without_any_image(checkpoint, tmp_path, capsys) -> None:
    path = _camera_path(tmp_path, size={"w": 48, "h": 48, "fl_x": 48.0, "fl_y": 48.0})
    assert _render(checkpoint, tmp_path / "r", "--transforms", str(path), "--orbit", "2") == 0
    for i in range(4):  # at the training size (the checkpoint's max_size 24), from the file's 48x48
        assert cv2.imread(str(tmp_path / "r" / f"f_{i}.png")).shape == (SIZE, SIZE, 3)
    assert (tmp_path / "r" / "orbit.gif").is_file()
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert metrics["mean"] is None and metrics["per_view"] == {} and metrics["unscored"] == [f"f_{i}.png"
                                                                                          for i in range(4)]
    printed = capsys.readouterr().out
    assert "PSNR" not in printed and "4 views rendered, none scored" in printed
    assert _render(checkpoint, tmp_path / "s", "--transforms", str(path), "--frames", "f_1", "--max-size", "16") == 0
    assert cv2.imread(str(tmp_path / "s" / "f_1.png")).shape == (16, 16, 3)
    # per-frame w, h without images are read too
    doc = json.loads(path.read_text())
    for k in ("w", "h"):
        del doc[k]
    for frame in doc["frames"]:
        frame.update(w=32, h=20)
    path.write_text(json.dumps(doc))
    assert {(f.camera.width, f.camera.height) for f in read_transforms(path)} == {(32, 20)}


def test_a_frame_whose_size_is_known_from_nothing_is_a_clear_error(checkpoint, tmp_path, capsys) -> None:
    path = _camera_path(tmp_path, angle=True)  # camera_angle_x, no w/h, no image at all
    with pytest.raises(FileNotFoundError, match=r"frame 0 \(f_0.png\): no image size"):
        read_transforms(path)
    assert _render(checkpoint, tmp_path / "r", "--transforms", str(path)) == 1
    err = capsys.readouterr().err
    assert "frame 0 (f_0.png)" in err and "give w and h" in err and str(path) in err


def test_workspace_image_without_its_file_is_rendered_not_scored(checkpoint, tmp_path, capsys) -> None:
    root = _write_workspace(tmp_path, sphere_views(count=5, size=SIZE))
    (tmp_path / "images" / "v_4.png").unlink()
    out = tmp_path / "renders"
    assert _render(checkpoint, out, "--workspace", str(root), "--images", str(tmp_path / "images")) == 0
    assert all((out / f"v_{i}.png").is_file() for i in range(5))
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["per_view"]) == {f"v_{i}.png" for i in range(4)} and metrics["unscored"] == ["v_4.png"]
    assert "v_4.png: rendered (no image to compare)" in capsys.readouterr().out
    # no image folder known (none recorded, no --images): every view renders, none is scored, a note says why
    assert _render(checkpoint, tmp_path / "blind", "--workspace", str(root), "--frames", "v_0") == 0
    printed = capsys.readouterr().out
    assert "pass --images" in printed and "none scored" in printed
    # training refuses the missing file, naming it
    with pytest.raises(FileNotFoundError, match=r"v_4.png of registered image v_4.png does not exist"):
        load_workspace_views(root, image_dir=tmp_path / "images")
    assert main(["radiance", "train", str(root), "--images", str(tmp_path / "images"), *FAST]) == 1
    err = capsys.readouterr().err
    assert "v_4.png" in err and "does not exist" in err
    # --images belongs to --workspace
    assert _render(checkpoint, tmp_path / "x", "--transforms", str(tmp_path / "t.json"), "--images", "i") == 1
    assert "--images is for --workspace" in capsys.readouterr().err
