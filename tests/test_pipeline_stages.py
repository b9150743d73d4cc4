"""The features and matching stages on real image files: parallel = serial, resume, config changes."""

from __future__ import annotations

import logging
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.features.sift import SiftOptions
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features, run_matching, run_metadata
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at


@pytest.fixture(scope="module")
def image_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("room")
    patches = box_room_scene(np.random.default_rng(1))
    camera = Camera("PINHOLE", 400, 300, [325.0, 325.0, 200.0, 150.0])
    for k, angle in enumerate(np.linspace(-0.3, 0.3, 4)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        cv2.imwrite(str(folder / f"v{k}.png"), render(patches, camera, look_at(center, np.array([0.2, 0.6, 2.0]))))
    (folder / "broken.jpg").write_bytes(b"not a jpeg")
    return folder


def _features(root) -> dict[str, np.ndarray]:
    with Workspace(root) as ws:
        db = ws.db
        return {r.name: db.read_keypoints(i) for i, r in db.images().items()}


def test_parallel_extraction_equals_serial_and_skips_unreadable(image_dir, tmp_path, caplog) -> None:
    sift = SiftOptions(max_num_features=500)
    for workers, name in ((1, "serial"), (2, "parallel")):
        caplog.clear()
        with Workspace(tmp_path / name) as ws, caplog.at_level(logging.WARNING):
            report = run_features(ws, PipelineConfig(features=FeatureConfig(sift=sift, num_workers=workers)), image_dir)
        assert report.processed == 4 and set(report.failed) == {"broken.jpg"}
        assert "skipping" in caplog.text and "broken.jpg" in caplog.text
    serial, parallel = _features(tmp_path / "serial"), _features(tmp_path / "parallel")
    assert sorted(serial) == sorted(parallel) == [f"v{k}.png" for k in range(4)]
    for name in serial:
        np.testing.assert_array_equal(serial[name], parallel[name])


def test_rerun_resumes_and_a_changed_config_recomputes(image_dir, tmp_path, caplog) -> None:
    config = FeatureConfig(sift=SiftOptions(max_num_features=300), num_workers=1)
    with Workspace(tmp_path / "ws") as ws:
        with caplog.at_level(logging.WARNING):  # broken.jpg is named again
            run_features(ws, PipelineConfig(features=config), image_dir)
        run_matching(ws, PipelineConfig(matching=MatchConfig(num_workers=1)))
        assert len(ws.db.all_two_view_geometries()) == 6
        # same config (the worker count is not part of it): nothing is redone
        with caplog.at_level(logging.WARNING):  # broken.jpg is named again
            again = run_features(ws, PipelineConfig(features=FeatureConfig(sift=config.sift, num_workers=2)), image_dir)
        assert again.processed == 0 and again.skipped == 4
        assert run_matching(ws, PipelineConfig(matching=MatchConfig(num_workers=2))).skipped == 6
        # another matching config: every pair again, the features stay
        redone = run_matching(ws, PipelineConfig(matching=MatchConfig(num_workers=1, guided=True)))
        assert redone.processed == 6 and redone.skipped == 0
        # another feature config: features recomputed, the matches of the old features dropped
        with caplog.at_level(logging.WARNING):  # broken.jpg is named again
            changed = run_features(ws, PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_num_features=150),
                                                                                 num_workers=1)), image_dir)
        assert changed.processed == 4
        assert len(ws.db.all_two_view_geometries()) == 0
        assert ws.stage_record("matching") is None and ws.stage_record("mapping") is None
        # the cap counts locations (x, y, scale); each may carry two orientations
        assert max(len(np.unique(k[:, :3], axis=0)) for k in _features(tmp_path / "ws").values()) <= 150
    assert "broken.jpg" in caplog.text  # named at every run


def test_exif_is_read_once_per_file_by_the_metadata_stage(image_dir, tmp_path, monkeypatch) -> None:
    import json

    import photogram.io.images
    import photogram.pipeline

    calls: list[str] = []
    original = photogram.io.images.read_exif

    def counting(path, *args, **kwargs):
        calls.append(Path(path).name)
        return original(path, *args, **kwargs)

    monkeypatch.setattr(photogram.io.images, "read_exif", counting)
    monkeypatch.setattr(photogram.pipeline, "read_exif", counting)
    config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_num_features=200), num_workers=1))
    with Workspace(tmp_path / "ws") as ws:
        run_features(ws, config, image_dir)  # the metadata stage runs first, then the cameras come from its record
        assert sorted(calls) == sorted(p.name for p in image_dir.iterdir())  # each file once, broken.jpg too
        calls.clear()
        assert run_metadata(ws, config).skipped == 5 and calls == []  # unchanged files are not read again
        run_features(ws, config, image_dir)
        assert calls == []
    record = json.loads((tmp_path / "ws" / "metadata.json").read_text())
    assert set(record) == {p.name for p in image_dir.iterdir()} and record["v0.png"]["exif"] is not None
