"""The thermal float texture and the fused points' values come from the original radiometric files:
resampling through the original camera (distortion included), exact file values where a view pixel
is a file pixel, per-image offsets applied only when asked, and the mesh stage's thermal files."""

from __future__ import annotations

import json
import shutil

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.config import FeatureConfig, PipelineConfig
from photogram.dense.pipeline import DenseConfig, dense_reconstruct
from photogram.io.colmap_model import read_model, write_model
from photogram.io.images import write_image
from photogram.io.workspace import Workspace
from photogram.pipeline import run_mesh
from photogram.thermal.preprocess import PreprocessOptions
from photogram.thermal.views import RadiometricSource, falloff_image, read_image_drift, resample_to_camera
from photogram.undistort import undistort_image, undistorted_camera

THERMAL_FILES = ("textured_thermal.npy", "textured_thermal.tif", "textured_thermal_preview.png",
                 "textured_thermal.json")


def test_resample_agrees_with_the_undistortion_remap() -> None:
    rng = np.random.default_rng(3)
    camera = Camera("OPENCV", 160, 120, [150.0, 148.0, 81.0, 59.0, -0.18, 0.05, 0.001, -0.002])
    values = cv2.GaussianBlur(rng.uniform(7000, 9000, (120, 160)), (0, 0), 3)
    pinhole = undistorted_camera(camera)
    ours = resample_to_camera(values, camera, pinhole)
    theirs = undistort_image(values.astype(np.float32), camera, pinhole)  # cv2.remap, 1/32-pixel weights
    inside = np.isfinite(ours)
    assert inside.mean() > 0.9
    # the two differ only by remap's quantised weights (the image's gradient is < 60 counts per pixel)
    assert np.median(np.abs(ours[inside] - theirs[inside])) < 1.0
    # a view of the same camera is the file itself, value for value
    same = Camera("PINHOLE", 160, 120, [150.0, 148.0, 81.0, 59.0])
    assert np.array_equal(resample_to_camera(values, same, same), values)
    # rays outside the image are NaN, not border values
    wide = Camera("PINHOLE", 160, 120, [60.0, 60.0, 80.0, 60.0])
    assert np.isnan(resample_to_camera(values, same, wide)[0, 0])
    with pytest.raises(ValueError, match="must be"):
        resample_to_camera(values[:10], same, same)


def test_read_image_drift(tmp_path) -> None:
    report = tmp_path / "thermal.json"
    with pytest.raises(FileNotFoundError, match="thermal stage"):
        read_image_drift(report, 0)
    falloff = {"cameras": {"1": {"a1": 40.0, "a2": -5.0, "fitted": True}, "2": {"a1": 0.0, "a2": 0.0, "fitted": False}},
               "image_camera": {"a.tif": 1, "b.tif": 2}}
    report.write_text(json.dumps({"models": [
        {"model": 0, "image_offsets": {"offsets": {"a.tif": 3.5, "b.tif": -3.5}, "falloff": falloff}},
        {"model": 1, "image_offsets": None}, {"model": 3, "image_offsets": {"offsets": {"a.tif": 1.0}}}]}))
    # the camera whose fall-off the points did not constrain gives none
    assert read_image_drift(report, 0) == ({"a.tif": 3.5, "b.tif": -3.5}, {"a.tif": (40.0, -5.0)})
    assert read_image_drift(report, 3) == ({"a.tif": 1.0}, {})  # a report from before the fall-off
    with pytest.raises(ValueError, match="no per-image offsets"):
        read_image_drift(report, 1)
    with pytest.raises(ValueError, match="no model 2"):
        read_image_drift(report, 2)


@pytest.fixture(scope="module")
def thermal_workspace(dense_scene, tmp_path_factory):
    """A workspace whose images are 16-bit "radiometric" TIFFs (smooth values + a per-image offset), the
    original model in sparse/0, and dense/0/ as the dense stage leaves it (8-bit copies for matching)."""
    root = tmp_path_factory.mktemp("thermal-texture")
    dense_reconstruct(dense_scene.reconstruction, dense_scene.image_dir, root / "dense",
                      DenseConfig(num_workers=1, make_mesh=False, method="sweep"))  # the texture is the subject
    ws_root = root / "ws"
    out = ws_root / "dense" / "0"
    out.mkdir(parents=True)
    shutil.copy(root / "dense" / "fused.ply", out / "fused.ply")
    write_model(dense_scene.reconstruction, out / "sparse")
    shutil.copytree(dense_scene.image_dir, out / "images")
    tiffs = root / "radiometric"
    tiffs.mkdir()
    counts = {}
    for iid, image in dense_scene.images.items():
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY).astype(np.int64)
        counts[iid] = (7000 + 10 * grey + 25 * iid).astype(np.uint16)
        name = dense_scene.reconstruction.images[iid].name
        write_image(tiffs / name.replace(".png", ".tif"), counts[iid])
    for im in dense_scene.reconstruction.images.values():  # the model names the original files
        im.name = im.name.replace(".png", ".tif")
    with Workspace(ws_root) as ws:
        write_model(dense_scene.reconstruction, ws.sparse_dir(0))
    for im in dense_scene.reconstruction.images.values():  # the fixture is shared: restore it
        im.name = im.name.replace(".tif", ".png")
    # the undistorted model keeps the original's ids; its images are the 8-bit copies, named as there
    dense_model_dir = out / "sparse"
    undistorted = read_model(dense_model_dir)
    for im in undistorted.images.values():
        im.name = im.name.replace(".png", ".tif")
        shutil.copy(out / "images" / im.name.replace(".tif", ".png"), out / "images" / im.name)
    write_model(undistorted, dense_model_dir)
    return ws_root, tiffs, counts


def test_mesh_stage_writes_the_thermal_texture(thermal_workspace, dense_scene) -> None:
    ws_root, tiffs, counts = thermal_workspace
    out = ws_root / "dense" / "0"
    config = PipelineConfig(features=FeatureConfig(thermal=PreprocessOptions())).override(
        {"dense.options.mesh.method": "sdf"})
    with Workspace(ws_root) as ws:
        report = run_mesh(ws, config, images=tiffs).mesh
    tex = report.texture
    assert tex is not None and "error" not in tex, tex
    for name in THERMAL_FILES:
        assert (out / name).is_file(), name
    thermal = tex["thermal"]
    assert thermal["unit"] == "counts" and thermal["offsets_applied"] is False and thermal["texels"] > 0
    atlas = np.load(out / "textured_thermal.npy")
    colour = cv2.imread(str(out / "textured.png"))
    assert atlas.shape == colour.shape[:2] and atlas.dtype == np.float32
    assert np.array_equal(cv2.imread(str(out / "textured_thermal.tif"), cv2.IMREAD_UNCHANGED), atlas, equal_nan=True)
    # every chart's texels are the counts of its view's file, exactly (the cameras have no distortion)
    from photogram.dense.texture import TextureOptions, texture_mesh
    from photogram.io.ply import read_ply

    ply = read_ply(out / "meshed.ply")
    textured = texture_mesh(ply["points"], ply["faces"], {i: dense_scene.camera for i in counts},
                            dense_scene.poses, dense_scene.images, TextureOptions())
    charts = textured.charts
    assert textured.atlas.shape == colour.shape and len(charts) > 1
    checked = 0
    for c in np.flatnonzero(charts.view_ids >= 0):
        iid = int(charts.view_ids[c])
        block = atlas[charts.atlas_y[c]:charts.atlas_y[c] + charts.height[c],
                      charts.atlas_x[c]:charts.atlas_x[c] + charts.width[c]]
        source = counts[iid][charts.src_y[c]:charts.src_y[c] + charts.height[c],
                             charts.src_x[c]:charts.src_x[c] + charts.width[c]]
        assert np.array_equal(block, source.astype(np.float32)), c
        checked += 1
    assert checked == tex["charts"]
    document = json.loads((out / "textured_thermal.json").read_text())
    assert document["unit"] == "counts" and document["offsets_applied"] is False
    assert document["min"] == thermal["min"] and document["max"] == thermal["max"]
    assert any("thermal texture" in line and "as measured" in line for line in report.lines())
    stored = json.loads((ws_root / "reports" / "mesh.json").read_text())
    assert stored["files"]["textured_thermal_npy"] == str(out / "textured_thermal.npy")

    # the same again: reused; with the offsets: the values minus each image's offset
    with Workspace(ws_root) as ws:
        assert run_mesh(ws, config, images=tiffs).mesh.texture["reused"]
        offsets = {dense_scene.reconstruction.images[i].name.replace(".png", ".tif"): 25.0 * i for i in counts}
        (ws.reports_dir / "thermal.json").write_text(json.dumps(
            {"models": [{"model": 0, "image_offsets": {"offsets": offsets}}]}))
        shifted = run_mesh(ws, config.override({"dense.options.thermal_offsets": True}), images=tiffs).mesh
    assert not shifted.texture["reused"] and shifted.texture["thermal"]["offsets_applied"] is True
    corrected = np.load(out / "textured_thermal.npy")
    expected = atlas.copy()
    for c in np.flatnonzero(charts.view_ids >= 0):
        rect = np.s_[charts.atlas_y[c]:charts.atlas_y[c] + charts.height[c],
                     charts.atlas_x[c]:charts.atlas_x[c] + charts.width[c]]
        expected[rect] -= 25.0 * int(charts.view_ids[c])
    assert np.array_equal(corrected, expected, equal_nan=True)
    assert json.loads((out / "textured_thermal.json").read_text())["offsets_applied"] is True
    assert any("per-image offsets removed" in line for line in shifted.lines())


def test_radiometric_source_refuses_a_file_of_another_size(tmp_path) -> None:
    write_image(tmp_path / "a.tif", np.full((10, 12), 7000, np.uint16))
    camera = Camera("PINHOLE", 16, 10, [10.0, 10.0, 8.0, 5.0])
    with pytest.raises(ValueError, match="12x10 values"):
        RadiometricSource(tmp_path).values("a.tif", camera, camera)
    small = Camera("PINHOLE", 12, 10, [10.0, 10.0, 6.0, 5.0])
    values, unit = RadiometricSource(tmp_path, offsets={"a.tif": 100.0}).values("a.tif", small, small)
    assert unit == "counts" and values.dtype == np.float32 and np.all(values == 6900)


def test_radiometric_source_removes_the_radial_falloff_at_the_file_pixels(tmp_path) -> None:
    camera = Camera("PINHOLE", 40, 30, [40.0, 40.0, 20.0, 15.0])
    falloff = falloff_image((60.0, -10.0), 40, 30)
    assert falloff.shape == (30, 40) and falloff.min() >= 0 and falloff[0, 0] == pytest.approx(50.0, abs=3.0)
    assert falloff[14:16, 19:21].max() < 0.2  # r = 0 at the centre
    write_image(tmp_path / "a.tif", np.round(7000 + falloff).astype(np.uint16))
    source = RadiometricSource(tmp_path, offsets={"a.tif": 20.0}, falloff={"a.tif": (60.0, -10.0)})
    values, _ = source.values("a.tif", camera, camera)
    assert np.abs(values - 6980).max() <= 0.5  # flat after the fall-off: only the file's rounding is left
    assert source.describe()["falloff_applied"] and source.describe()["falloff"] == {"a.tif": [60.0, -10.0]}
    as_measured, _ = RadiometricSource(tmp_path).values("a.tif", camera, camera)
    assert as_measured.max() - as_measured.min() > 40


def test_dense_temperature_hook_reads_the_original_files(thermal_workspace, dense_scene) -> None:
    from photogram.pipeline import _radiometric_source, _temperature_hook

    ws_root, tiffs, counts = thermal_workspace
    config = PipelineConfig(features=FeatureConfig(thermal=PreprocessOptions()))
    with Workspace(ws_root) as ws:
        assert _radiometric_source(ws, PipelineConfig(), tiffs) is None  # not a thermal workspace
        source = _radiometric_source(ws, config, tiffs)
        hook = _temperature_hook(ws, 0, source)
        for iid in (1, 3):
            name = dense_scene.reconstruction.images[iid].name.replace(".png", ".tif")
            assert np.array_equal(hook(name), counts[iid].astype(np.float32))
        assert hook("no-such-image.tif") is None
