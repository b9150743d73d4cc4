"""A small reconstructed workspace (rendered room, 5 views) shared by the report tests."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.features.sift import SiftOptions
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features, run_mapping, run_matching
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at


@pytest.fixture(scope="session")
def room_workspace(tmp_path_factory):
    root = tmp_path_factory.mktemp("report-room")
    images = root / "images"
    images.mkdir()
    patches = box_room_scene(np.random.default_rng(2))
    camera = Camera("PINHOLE", 480, 360, [390.0, 390.0, 240.0, 180.0])
    for k, angle in enumerate(np.linspace(-0.4, 0.4, 5)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        cv2.imwrite(str(images / f"view_{k}.png"), render(patches, camera, look_at(center, np.array([0.2, 0.6, 2.0]))))
    (root / "camera.txt").write_text("1 PINHOLE 480 360 390 390 240 180\n")
    with Workspace(root / "ws") as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_num_features=1500),
                                                       camera_file=str(root / "camera.txt"), num_workers=1),
                                matching=MatchConfig(num_workers=1))  # the camera file's intrinsics are kept
        run_features(ws, config, images)
        run_matching(ws, config)
        models = run_mapping(ws, config, images=images).models
    assert models and len(models[0].registered_image_ids()) == 5
    return root / "ws"
