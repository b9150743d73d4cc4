"""Thermal mode of the features stage: bad input (nearly uniform image, mixed bit depths) and the
detection preprocessing that never reaches the measured values."""

from __future__ import annotations

import hashlib
import logging

import cv2
import numpy as np
import pytest

from photogram.config import FeatureConfig, PipelineConfig
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features
from photogram.thermal.preprocess import PreprocessOptions


def _textured(seed: int, shape=(120, 160)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.uniform(0, 1, shape), (0, 0), 2.0)
    img = (img - img.min()) / (img.max() - img.min())
    return (3500 + 400 * img + rng.normal(0, 2, shape)).astype(np.uint16)


def _config(method: str = "clahe") -> PipelineConfig:
    return PipelineConfig(features=FeatureConfig(thermal=PreprocessOptions(method), num_workers=1))


def test_nearly_uniform_image_is_warned_about_by_name_and_left_out(tmp_path, caplog):
    images = tmp_path / "images"
    images.mkdir()
    for k in range(3):
        cv2.imwrite(str(images / f"frame{k}.tiff"), _textured(k))
    rng = np.random.default_rng(9)
    cv2.imwrite(str(images / "lens_cap.tiff"), (4000 + rng.normal(0, 3, (120, 160))).astype(np.uint16))
    with Workspace(tmp_path / "ws") as ws, caplog.at_level(logging.WARNING):
        report = run_features(ws, _config(), images)
        names = {r.name for r in ws.db.images().values()}
    assert "lens_cap.tiff" in report.failed and "nearly uniform" in report.failed["lens_cap.tiff"]
    assert any("lens_cap.tiff" in r.getMessage() and "nearly uniform" in r.getMessage() for r in caplog.records)
    assert names == {"frame0.tiff", "frame1.tiff", "frame2.tiff"}  # never registered: not in the model's input
    assert report.processed == 3


def test_mixed_8_and_16_bit_inputs_are_an_error_naming_the_files(tmp_path):
    images = tmp_path / "images"
    images.mkdir()
    for k in range(3):
        cv2.imwrite(str(images / f"frame{k}.tiff"), _textured(k))
    cv2.imwrite(str(images / "preview.jpg"), cv2.normalize(_textured(5), None, 0, 255, cv2.NORM_MINMAX,
                                                           dtype=cv2.CV_8U))
    with Workspace(tmp_path / "ws") as ws, pytest.raises(ValueError, match=r"mixed bit depths.*8-bit: preview\.jpg"):
        run_features(ws, _config(), images)
    # without thermal mode the visible-light pipeline does not impose one depth
    with Workspace(tmp_path / "ws2") as ws:
        assert run_features(ws, PipelineConfig(features=FeatureConfig(num_workers=1)), images).processed == 4


@pytest.mark.parametrize("method", ["normalise", "equalise", "clahe", "unsharp"])
def test_preprocessing_finds_features_and_leaves_the_files_untouched(tmp_path, method):
    images = tmp_path / "images"
    images.mkdir()
    for k in range(2):
        cv2.imwrite(str(images / f"frame{k}.tiff"), _textured(k))
    digests = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in images.iterdir()}
    with Workspace(tmp_path / "ws") as ws:
        run_features(ws, _config(method), images)
        counts = [ws.db.num_keypoints(i) for i in ws.db.image_ids()]
    assert min(counts) > 20
    assert digests == {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in images.iterdir()}


def test_none_preprocessing_of_16_bit_counts_finds_little(tmp_path):
    images = tmp_path / "images"
    images.mkdir()
    cv2.imwrite(str(images / "frame0.tiff"), _textured(0))
    with Workspace(tmp_path / "ws") as ws:
        run_features(ws, _config("none"), images)
        none = ws.db.num_keypoints(ws.db.image_ids()[0])
    with Workspace(tmp_path / "ws2") as ws:
        run_features(ws, _config("normalise"), images)
        normalised = ws.db.num_keypoints(ws.db.image_ids()[0])
    assert none < normalised / 5


def test_per_sequence_normalisation_uses_the_range_of_all_images(tmp_path):
    from photogram.io.images import list_images
    from photogram.pipeline import _thermal_feature_config

    images = tmp_path / "images"
    images.mkdir()
    frames = [_textured(k) + 100 * k for k in range(2)]
    for k, frame in enumerate(frames):
        cv2.imwrite(str(images / f"frame{k}.tiff"), frame)
    config = FeatureConfig(thermal=PreprocessOptions("normalise", scope="sequence", clip_percent=0.0), num_workers=1)
    filled = _thermal_feature_config(list_images(images), config)
    assert filled.thermal.sequence_range == (float(min(f.min() for f in frames)), float(max(f.max() for f in frames)))
    with Workspace(tmp_path / "ws") as ws:
        assert run_features(ws, PipelineConfig(features=config), images).processed == 2


def test_liop_detector_in_the_features_stage(tmp_path):
    images = tmp_path / "images"
    images.mkdir()
    cv2.imwrite(str(images / "frame0.tiff"), _textured(0))
    with Workspace(tmp_path / "ws") as ws:
        liop = FeatureConfig(detector="liop", thermal=PreprocessOptions("normalise"), num_workers=1)
        run_features(ws, PipelineConfig(features=liop), images)
        image_id = ws.db.image_ids()[0]
        descriptors = ws.db.read_descriptors(image_id)
    assert descriptors.shape[1] == 144 and len(descriptors) > 20
    np.testing.assert_allclose(np.linalg.norm(descriptors, axis=1), 1.0, atol=0.02)
    with pytest.raises(ValueError, match="unknown detector"):
        orb = PipelineConfig(features=FeatureConfig(detector="orb", num_workers=1))
        run_features(Workspace(tmp_path / "ws2"), orb, images)
