"""Camera files and ground truth for another image size (issue 17), through the CLI on the Strecha
fountain-P11 images reduced 8 times (384x256; skipped when ../shared/data is absent).

* ``--camera`` with the 3072 px K on 384 px images: refused (the principal point lies outside the
  images), naming the file and the size the K is for; a COLMAP line at 3072x2048 is rescaled (the
  database holds the scaled focal length); a COLMAP line of another aspect ratio is refused.
* ``photogram evaluate`` of a 384 px model against the 3072 px ground truth: the focal lengths are
  compared at one size (not "87 %"), and a model of another aspect ratio is refused.
"""

from __future__ import annotations

import json
import re

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.cli import main
from photogram.datasets.strecha import shared_data_dir
from photogram.io.colmap_db import ColmapDatabase
from photogram.io.colmap_model import write_model
from photogram.io.strecha import read_strecha_camera
from photogram.scene.reconstruction import Image, Reconstruction

SCENE = shared_data_dir() / "strecha-fountain-P11"
FULL = np.array([2759.48, 2764.16, 1520.69, 1006.81])  # fx fy cx cy of the 3072x2048 images


@pytest.fixture(scope="module")
def small_images(tmp_path_factory):
    """Three fountain images reduced 8 times by the JPEG decoder: 384x256, the ground truth / 8."""
    if not (SCENE / "images").is_dir():
        pytest.skip(f"real dataset {SCENE} not found (set PHOTOGRAM_DATA)")
    folder = tmp_path_factory.mktemp("fountain") / "images"
    folder.mkdir()
    for name in ("0004.jpg", "0005.jpg", "0006.jpg"):
        image = cv2.imread(str(SCENE / "images" / name), cv2.IMREAD_REDUCED_COLOR_8)
        assert image.shape[:2] == (256, 384)
        cv2.imwrite(str(folder / name), image)
    return folder


def _features(images, workspace, camera) -> int:
    return main(["features", str(images), "-o", str(workspace), "--camera", str(camera), "--workers", "1", "--quiet"])


def test_k_for_3072_px_images_on_384_px_images_is_refused(small_images, tmp_path, capsys) -> None:
    k_file = SCENE / "images" / "K.txt"  # the K of the full-size images: no size in it
    assert _features(small_images, tmp_path / "ws", k_file) == 1
    err = capsys.readouterr().err
    assert f"photogram features: error: {k_file}: principal point (1520.69, 1006.81) lies outside the 384x256 " \
           "images; this K is for images of about 3041x2014 px" in err
    assert "about 0.1267" in err  # the same aspect ratio: the resize factor is suggested, not guessed silently


def test_colmap_line_for_full_size_is_rescaled(small_images, tmp_path, capsys) -> None:
    camera = tmp_path / "cameras.txt"
    camera.write_text("1 PINHOLE 3072 2048 " + " ".join(map(str, FULL)) + "\n")
    assert _features(small_images, tmp_path / "ws", camera) == 0, capsys.readouterr().err
    with ColmapDatabase(tmp_path / "ws" / "database.db", readonly=True) as db:
        cameras = list(db.cameras().values())
    assert len(cameras) == 1 and (cameras[0].width, cameras[0].height) == (384, 256)
    np.testing.assert_allclose(cameras[0].params, FULL / 8)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("1 PINHOLE 3072 1728 2759.48 2764.16 1520.69 864", "the camera is calibrated for 3072x1728 images, which "
         "cannot be rescaled uniformly to the 384x256 images given (different aspect ratio)"),
        ("1 PINHOLE 384 256 2759.48 2764.16 1520.69 1006.81", "principal point (1520.69, 1006.81) lies outside "
         "the 384x256 images the file states"),
    ],
)
def test_colmap_line_that_does_not_fit_is_refused(small_images, tmp_path, capsys, line, message) -> None:
    camera = tmp_path / "cameras.txt"
    camera.write_text(line + "\n")
    assert _features(small_images, tmp_path / "ws", camera) == 1
    assert f"photogram features: error: {camera}: {message}" in capsys.readouterr().err


def _model(tmp_path, width: int, height: int, focal_factor: float = 1.0):
    """A model of all 11 fountain views at the ground-truth poses, with one camera of ``width`` x
    ``height`` whose focal length is ``focal_factor`` times the ground truth's at that size."""
    if not (SCENE / "gt_dense_cameras").is_dir():
        pytest.skip(f"real dataset {SCENE} not found (set PHOTOGRAM_DATA)")
    s = width / 3072
    rec = Reconstruction()
    rec.add_camera(Camera("PINHOLE", width, height, [FULL[0] * s * focal_factor, FULL[1] * s * focal_factor,
                                                     FULL[2] * s, FULL[3] * height / 2048]), 1)
    for k, path in enumerate(sorted((SCENE / "gt_dense_cameras").glob("*.camera"))):
        pose = read_strecha_camera(path).cam_from_world
        rec.add_image(Image(k + 1, path.name[: -len(".camera")], 1, pose, np.zeros((0, 2))))
    folder = tmp_path / "model"
    write_model(rec, folder)
    return folder


def test_evaluate_rescales_full_size_ground_truth(tmp_path, capsys) -> None:
    model = _model(tmp_path, 384, 256, focal_factor=1.01)
    gt = f"strecha:{SCENE / 'gt_dense_cameras'}"
    assert main(["evaluate", str(model), "--gt", gt]) == 0
    out = capsys.readouterr().out
    assert re.search(r"focal length error, median +1\.000 %", out), out  # 87 % if 384 px is compared with 3072 px
    assert "note: ground truth 3072x2048 rescaled to 384x256" in out
    assert main(["evaluate", str(model), "--gt", gt, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["focal_error_median_rel"] == pytest.approx(0.01, abs=1e-9)
    assert doc["notes"] == ["ground truth 3072x2048 rescaled to 384x256"]
    assert doc["relative_rotation_error_max_deg"] < 1e-4


def test_evaluate_refuses_ground_truth_of_another_aspect_ratio(tmp_path, capsys) -> None:
    model = _model(tmp_path, 384, 288)
    assert main(["evaluate", str(model), "--gt", f"strecha:{SCENE / 'gt_dense_cameras'}"]) == 1
    err = capsys.readouterr().err
    assert (f"photogram evaluate: error: {SCENE / 'gt_dense_cameras' / '0000.jpg.camera'}: the ground truth of "
            "0000.jpg is for 3072x2048 images, the model's camera for 384x288: another aspect ratio") in err
