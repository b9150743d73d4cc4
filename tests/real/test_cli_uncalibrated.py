"""`photogram reconstruct --intrinsics unknown` end to end on the RBE549 Unity Hall images (5 PNG,
800x600, no EXIF), and its refusal of two images."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from photogram.datasets.strecha import shared_data_dir
from photogram.io.camera_files import read_camera_file
from photogram.io.colmap_model import read_model

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def unity_hall():
    folder = shared_data_dir() / "rbe549-unity-hall"
    if not folder.is_dir():
        pytest.skip(f"real dataset {folder} not found (set PHOTOGRAM_DATA)")
    return folder


def _reconstruct(images, workspace, *extra):
    return subprocess.run([sys.executable, "-m", "photogram.cli", "reconstruct", str(images), "-o", str(workspace),
                           "--intrinsics", "unknown", "--quiet", *extra], capture_output=True, text=True, timeout=600)


def test_reconstruct_without_intrinsics(unity_hall, tmp_path) -> None:
    images = tmp_path / "images"
    images.mkdir()
    for name in ("1.png", "2.png", "3.png", "4.png", "5.png"):
        shutil.copy(unity_hall / name, images / name)
    run = _reconstruct(images, tmp_path / "ws")
    assert run.returncode == 0, run.stderr
    print("\n" + run.stdout)
    assert "projective stage: 5 images" in run.stdout and "camera 1:" in run.stdout
    rec = read_model(tmp_path / "ws" / "sparse" / "0")
    assert len(rec.registered_image_ids()) == 5 and rec.mean_reprojection_error() < 1.0
    # the board calibration of this camera says 531 px; 5 views of one building pin the focal length
    # down to a few per cent (the EXIF-less default route lands at the same value)
    known = read_camera_file(str(unity_hall / "calibration.txt"), 800, 600)
    assert abs(rec.cameras[1].focal_length - known.focal_length) / known.focal_length < 0.1
    report = json.loads((tmp_path / "ws" / "reports" / "mapping.json").read_text())
    assert report["route"]["route"] == "projective" and report["route"]["projective"]["images"] == 5


def test_two_images_are_refused_with_the_reason(unity_hall, tmp_path) -> None:
    images = tmp_path / "two"
    images.mkdir()
    for name in ("1.png", "2.png"):
        shutil.copy(unity_hall / name, images / name)
    run = _reconstruct(images, tmp_path / "ws2")
    assert run.returncode == 1
    assert "at least 3 images" in run.stderr and "auto-calibration" in run.stderr
