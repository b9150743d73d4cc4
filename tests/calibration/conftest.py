"""Rendered chessboard views with known camera and poses, shared by the calibration tests."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.calibration.chessboard import Board, BoardDetection, detect_board
from photogram.calibration.synthetic import random_board_poses, render_board_view
from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

#: the true camera of the rendered views: 640x480, barrel distortion as OpenCV's sample camera
TRUE_CAMERA = Camera("FULL_OPENCV", 640, 480, [520.0, 522.0, 330.0, 245.0, -0.25, 0.08, 0.001, -0.0005, -0.01,
                                                0.0, 0.0, 0.0])
BOARD = Board.parse("9x6", 0.025)


@dataclass
class RenderedViews:
    camera: Camera
    board: Board
    poses: list[Rigid3]
    images: list[np.ndarray]
    detections: list[BoardDetection]
    folder: Path  # the images written as view00.png ...


@pytest.fixture(scope="session")
def rendered_views(tmp_path_factory) -> RenderedViews:
    rng = np.random.default_rng(7)
    poses = random_board_poses(rng, BOARD, TRUE_CAMERA, 12)
    images = [render_board_view(BOARD, TRUE_CAMERA, p, rng) for p in poses]
    folder = tmp_path_factory.mktemp("rendered-boards")
    detections = []
    for k, image in enumerate(images):
        name = f"view{k:02d}.png"
        cv2.imwrite(str(folder / name), image)
        det = detect_board(image, BOARD, name=name)
        assert det is not None, f"the rendered board of {name} is not detected"
        det.path = folder / name
        detections.append(det)
    return RenderedViews(TRUE_CAMERA, BOARD, poses, images, detections, folder)
