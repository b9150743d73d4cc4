"""The bad-input matrix (issue 13): every case with the message or warning a user gets.

Images are rendered from the demo's textured room (known geometry, 480x360), so the cases that must
still reconstruct have something real to reconstruct. The planar scene is covered end to end by
tests/sfm/test_planar_rendered.py; pure rotation by the PANORAMIC checks below.
"""

from __future__ import annotations

import logging
import os
import shutil
import sqlite3

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.cli import main
from photogram.config import FeatureConfig, MappingConfig, MatchConfig, PipelineConfig
from photogram.features.sift import SiftOptions
from photogram.io.colmap_db import ColmapDatabase
from photogram.io.colmap_model import read_model
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features, run_mapping, run_matching
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at
from photogram.scene.two_view_geometry import TwoViewConfiguration
from photogram.sfm.incremental import MapperOptions

CAMERA = Camera("PINHOLE", 480, 360, [390.0, 390.0, 240.0, 180.0])
CAMERA_LINE = "1 PINHOLE 480 360 390 390 240 180\n"
TARGET = np.array([0.2, 0.6, 2.0])


def _room(seed: int):
    return box_room_scene(np.random.default_rng(seed))


def _arc_views(patches, folder, names, spread=0.4, camera=CAMERA, angles=None, bits=8):
    angles = np.linspace(-spread, spread, len(names)) if angles is None else angles
    for name, angle in zip(names, angles, strict=True):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        image = render(patches, camera, look_at(center, TARGET))
        cv2.imwrite(str(folder / name), image.astype(np.uint16) * 257 if bits == 16 else image)


def _reconstruct(images, workspace, camera_file=None, **mapper):
    """Run the three stages in-process; returns (features report, models, mapping report)."""
    with Workspace(workspace) as ws:
        config = PipelineConfig(
            features=FeatureConfig(sift=SiftOptions(max_num_features=1500), camera_file=camera_file, num_workers=1),
            matching=MatchConfig(num_workers=1),
            mapping=MappingConfig(intrinsics="auto" if camera_file else "exif", refine_intrinsics="fixed",
                                  options=MapperOptions(**mapper)))
        report = run_features(ws, config, images)
        run_matching(ws, config)
        done = run_mapping(ws, config, images=images)
        models, mapping = done.models, done.mapping
        names = {i: r.name for i, r in ws.db.images().items()}
    reasons = {names[i]: why for i, why in mapping.unregistered_reasons.items()}
    return report, models, reasons


@pytest.fixture(scope="module")
def messy_folder(tmp_path_factory):
    """Five good views plus every kind of bad file and image, in one folder."""
    folder = tmp_path_factory.mktemp("messy")
    names = ["a view.png", "b-vüe.png", "c 視点.png", "d.png", "e.png"]  # spaces and non-ASCII names
    _arc_views(_room(4), folder, names)
    (folder / "zero.jpg").write_bytes(b"")
    good_jpeg = cv2.imencode(".jpg", cv2.imread(str(folder / "d.png")))[1].tobytes()
    (folder / "truncated.jpg").write_bytes(good_jpeg[: len(good_jpeg) // 2])
    (folder / "notes.jpg").write_text("this is a text file named .jpg\n")
    shutil.copy(folder / "e.png", folder / "e2-copy.png")  # same bytes, another name
    cv2.imwrite(str(folder / "black.png"), np.zeros((360, 480, 3), np.uint8))
    cv2.imwrite(str(folder / "grey.png"), np.full((360, 480, 3), 128, np.uint8))
    # no overlap: another room's texture seen from elsewhere
    other = render(_room(99), CAMERA, look_at(np.array([0.0, -0.6, -3.0]), TARGET))
    cv2.imwrite(str(folder / "elsewhere.png"), other)
    # a 16-bit PNG among the 8-bit ones
    _arc_views(_room(4), folder, ["f16.png"], angles=[0.1], bits=16)
    return folder


def test_messy_folder_reconstructs_and_names_every_problem(messy_folder, tmp_path, caplog) -> None:
    (tmp_path / "camera.txt").write_text(CAMERA_LINE)
    with caplog.at_level(logging.WARNING):
        report, models, reasons = _reconstruct(messy_folder, tmp_path / "ws", str(tmp_path / "camera.txt"))
    said = caplog.text
    assert "zero.jpg" in said and "empty file (0 bytes)" in said
    assert "truncated.jpg" in said and "truncated JPEG" in said
    assert "notes.jpg" in said
    assert "e2-copy.png" in said and "byte-identical copy of e.png" in said
    assert set(report.failed) == {"zero.jpg", "truncated.jpg", "notes.jpg", "e2-copy.png"}
    # the good views (odd names, the 16-bit one included) reconstruct in one model
    registered = {models[0].images[i].name for i in models[0].registered_image_ids()}
    assert {"a view.png", "b-vüe.png", "c 視点.png", "d.png", "e.png", "f16.png"} <= registered
    assert models[0].mean_reprojection_error() < 1.0
    assert reasons["black.png"].startswith("too few features (0)")
    assert reasons["grey.png"].startswith("too few features (0)")
    assert "elsewhere.png" in reasons  # alone: reported with its reason, the rest reconstructs
    assert reasons["elsewhere.png"].startswith(("no verified image pair", "too few features"))
    # the model files hold the non-ASCII names as written
    assert "c 視点.png" in {im.name for im in read_model(tmp_path / "ws" / "sparse" / "0").images.values()}


def test_other_image_size_gets_its_own_camera(tmp_path, caplog) -> None:
    folder = tmp_path / "images"
    folder.mkdir()
    _arc_views(_room(5), folder, ["a.png", "b.png", "c.png", "d.png"])
    big = Camera("PINHOLE", 640, 480, [520.0, 520.0, 320.0, 240.0])
    _arc_views(_room(5), folder, ["z-big.png"], angles=[0.1], camera=big)
    with caplog.at_level(logging.INFO, logger="photogram.pipeline"):
        _, models, _ = _reconstruct(folder, tmp_path / "ws")
    cameras = [r.getMessage() for r in caplog.records if r.getMessage().startswith("camera ")]
    assert len(cameras) == 2, cameras  # said once per camera, not once per image
    assert "480x360" in cameras[0] and "640x480" in cameras[1] and "(first image z-big.png)" in cameras[1]
    with ColmapDatabase(tmp_path / "ws" / "database.db", readonly=True) as db:
        sizes = sorted((c.width, c.height) for c in db.cameras().values())
    assert sizes == [(480, 360), (640, 480)]
    assert len(models[0].registered_image_ids()) >= 4


def test_two_disjoint_scenes_give_two_models(tmp_path) -> None:
    folder = tmp_path / "images"
    folder.mkdir()
    _arc_views(_room(6), folder, [f"a{k}.png" for k in range(4)])
    # the second scene: another texture, far from the first (no match can link them)
    _arc_views(_room(7), folder, [f"b{k}.png" for k in range(4)])
    (tmp_path / "camera.txt").write_text(CAMERA_LINE)
    _, models, _ = _reconstruct(folder, tmp_path / "ws", str(tmp_path / "camera.txt"))
    groups = sorted(sorted({m.images[i].name[0] for i in m.registered_image_ids()}) for m in models[:2])
    assert len(models) >= 2 and groups == [["a"], ["b"]]
    assert all(len(m.registered_image_ids()) == 4 for m in models[:2])


def test_pure_rotation_is_recognised_and_not_triangulated(tmp_path) -> None:
    folder = tmp_path / "images"
    folder.mkdir()
    patches = _room(8)
    center = np.array([0.4, -0.6, -2.9])
    for k, yaw in enumerate((-0.12, 0.0, 0.12)):  # one centre, three directions
        target = TARGET + np.array([4.0 * np.sin(yaw), 0.0, 0.0])
        cv2.imwrite(str(folder / f"r{k}.png"), render(patches, CAMERA, look_at(center, target)))
    (tmp_path / "camera.txt").write_text(CAMERA_LINE)
    _, models, reasons = _reconstruct(folder, tmp_path / "ws", str(tmp_path / "camera.txt"))
    with ColmapDatabase(tmp_path / "ws" / "database.db", readonly=True) as db:
        configs = {g.config for g in db.all_two_view_geometries().values() if g.num_inliers}
    assert configs and configs <= {TwoViewConfiguration.PANORAMIC, TwoViewConfiguration.PLANAR_OR_PANORAMIC}
    assert models == [] and len(reasons) == 3  # no model is triangulated from a rotation


def test_no_images_and_read_only_output_are_clear_errors(tmp_path, capsys) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["reconstruct", str(empty), "-o", str(tmp_path / "ws0"), "--quiet"]) == 1
    assert "no image files" in capsys.readouterr().err
    images = tmp_path / "images"
    images.mkdir()
    _arc_views(_room(9), images, ["a.png", "b.png"])
    blocker = tmp_path / "a-file"
    blocker.write_text("a file where the workspace's parent folder should be")
    assert main(["reconstruct", str(images), "-o", str(blocker / "ws"), "--quiet"]) == 1
    assert "a-file" in capsys.readouterr().err
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who may write anywhere (root): a read-only folder cannot be simulated")
        assert main(["reconstruct", str(images), "-o", str(locked / "ws"), "--quiet"]) == 1
        assert "locked" in capsys.readouterr().err
    finally:
        os.chmod(locked, 0o700)


def test_full_disk_is_a_clear_error_and_keeps_the_database(tmp_path, monkeypatch) -> None:
    """An OSError (ENOSPC) while writing the features of the third image: a clear error, the two images
    already written are intact, and a re-run finishes the job."""
    import errno

    folder = tmp_path / "images"
    folder.mkdir()
    _arc_views(_room(10), folder, [f"v{k}.png" for k in range(4)])
    original = ColmapDatabase.add_descriptors
    calls = {"n": 0}

    def failing(self, image_id, descriptors):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, image_id, descriptors)

    monkeypatch.setattr(ColmapDatabase, "add_descriptors", failing)
    with Workspace(tmp_path / "ws") as ws, pytest.raises(OSError, match="No space left on device"):
        run_features(ws, PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_num_features=500), num_workers=1)),
                             folder)
    monkeypatch.setattr(ColmapDatabase, "add_descriptors", original)
    with ColmapDatabase(tmp_path / "ws" / "database.db", readonly=True) as db:
        db.integrity_check()
        complete = [i for i in db.image_ids() if db.has_keypoints(i)]
        assert len(complete) == 2  # the failed image's transaction was rolled back
    with Workspace(tmp_path / "ws") as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_num_features=500), num_workers=1))
        again = run_features(ws, config, folder)
    assert again.skipped == 2 and again.processed == 2
    with sqlite3.connect(tmp_path / "ws" / "database.db") as con:
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
