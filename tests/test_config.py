"""photogram.config: the one PipelineConfig, its YAML form, and the pipeline run from it (issue 19)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from photogram.camera import Camera
from photogram.cli import main
from photogram.config import (
    CONFIG_FILE,
    ConfigError,
    PipelineConfig,
    config_from_dict,
    dump_config,
    load_config,
    read_workspace_config,
)
from photogram.io.workspace import Workspace
from photogram.pipeline import reconstruct, run_thermal
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at
from photogram.scene.two_view_geometry import TwoViewConfiguration


def test_yaml_round_trip_of_defaults_and_of_changed_fields(tmp_path) -> None:
    assert load_config(_write(tmp_path / "d.yaml", dump_config(PipelineConfig()))) == PipelineConfig()
    changed = PipelineConfig().override({
        "features.sift.max_image_size": 800, "features.thermal.scope": "sequence", "thermal.linear": (0.04, -273.15),
        "matching.pairs": "sequential:5", "mapping.options.cycle_consistency.rotation_configs": ("CALIBRATED",),
        "georeferencing.gps_accuracy": (1.0, 1.0, 3.0), "dense.enabled": True, "radiance.train.max_steps": 50,
        "radiance.eval_frames": "r_0..r_4", "report": False})
    assert changed.features.sift.max_image_size == 800 and changed.features.thermal.scope == "sequence"
    assert changed.mapping.options.cycle_consistency.rotation_configs == (TwoViewConfiguration.CALIBRATED,)
    assert changed.radiance.train.max_steps == 50 and changed.radiance.train.batch_rays == 4096
    again = load_config(_write(tmp_path / "c.yaml", dump_config(changed)))
    assert again == changed and again != PipelineConfig()


def test_a_file_gives_only_what_differs_and_keeps_the_other_defaults(tmp_path) -> None:
    config = load_config(_write(tmp_path / "c.yaml", "matching:\n  verification:\n    min_num_inliers: 30\n"))
    assert config.matching.verification.min_num_inliers == 30
    assert config.matching.verification.max_error == PipelineConfig().matching.verification.max_error == 4.0
    assert dataclasses.replace(config, matching=PipelineConfig().matching) == PipelineConfig()


@pytest.mark.parametrize("text,message", [
    ("features:\n  sift:\n    max_imag_size: 800\n",
     "unknown key 'features.sift.max_imag_size'; did you mean 'features.sift.max_image_size'?"),
    ("mapping:\n  optoins: {}\n", "unknown key 'mapping.optoins'; did you mean 'mapping.options'?"),
    ("features:\n  sift:\n    max_image_size: big\n", "features.sift.max_image_size: expected an integer, got 'big'"),
    ("matching:\n  guided: 1\n", "matching.guided: expected true or false, got 1"),
    ("mapping:\n  intrinsics: guess\n", "mapping.intrinsics: 'guess' is not one of auto, unknown, exif"),
    ("matching:\n  pairs: sequential:abc\n", "matching.pairs:"),
    ("georeferencing:\n  gps_accuracy: [1, 2]\n", "georeferencing.gps_accuracy: expected a list of 3 values, got 2"),
    ("features: [1, 2]\n", "features: expected a mapping"),
    ("features:\n  sift: {max_image_size: 3\n", "not valid YAML"),
])
def test_bad_files_are_errors_naming_the_file_and_the_key(tmp_path, text, message) -> None:
    path = _write(tmp_path / "bad.yaml", text)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert message in str(err.value) and str(path) in str(err.value)


def test_ints_are_numbers_but_bools_are_not() -> None:
    config = config_from_dict({"mapping": {"options": {"max_reproj_error_px": 2}}})
    assert config.mapping.options.max_reproj_error_px == 2.0
    with pytest.raises(ConfigError, match="expected a number, got True"):
        config_from_dict({"mapping": {"options": {"max_reproj_error_px": True}}})
    with pytest.raises(ConfigError, match="must be positive"):
        config_from_dict({"mapping": {"options": {"max_reproj_error_px": -1}}})


def test_cli_refuses_a_bad_config_before_making_a_workspace(tmp_path, capsys) -> None:
    images = tmp_path / "images"
    images.mkdir()
    bad = _write(tmp_path / "bad.yaml", "features:\n  detecter: sift\n")
    assert main(["reconstruct", str(images), "-o", str(tmp_path / "ws"), "--config", str(bad), "--quiet"]) == 1
    assert "unknown key 'features.detecter'; did you mean 'features.detector'?" in capsys.readouterr().err
    assert not (tmp_path / "ws").exists()
    assert main(["config", str(tmp_path)]) == 1
    assert "no config.yaml" in capsys.readouterr().err


# ------------------------------------------------------------------------ the pipeline from a config

OPTIONS = ["--camera", "CAMERA", "--max-image-size", "320", "--max-features", "1500", "--pairs", "exhaustive",
           "--seed", "2", "--workers", "1", "--no-report", "--quiet"]
YAML = """features:
  sift: {max_image_size: 320, max_num_features: 1500}
  harris: {max_image_size: 320, max_num_features: 1500}
  camera_file: CAMERA
  num_workers: 1
matching: {seed: 2, num_workers: 1}
mapping:
  options: {seed: 2}
dense:
  options: {num_workers: 1}
report: false
"""


@pytest.fixture(scope="module")
def room(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("room")
    patches = box_room_scene(np.random.default_rng(1))
    camera = Camera("PINHOLE", 320, 240, [260.0, 260.0, 160.0, 120.0])
    images = folder / "images"
    images.mkdir()
    for k, angle in enumerate(np.linspace(-0.35, 0.35, 5)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        cv2.imwrite(str(images / f"v{k}.png"), render(patches, camera, look_at(center, np.array([0.2, 0.6, 2.0]))))
    camera_file = folder / "camera.txt"
    camera_file.write_text("1 PINHOLE 320 240 260 260 160 120\n")
    return images, camera_file


def test_cli_and_yaml_give_the_same_config_and_byte_identical_models(room, tmp_path, capsys) -> None:
    images, camera = room
    options = [str(camera) if o == "CAMERA" else o for o in OPTIONS]
    assert main(["reconstruct", str(images), "-o", str(tmp_path / "cli"), *options]) == 0
    config_file = _write(tmp_path / "run.yaml", YAML.replace("CAMERA", str(camera)))
    assert main(["reconstruct", str(images), "-o", str(tmp_path / "yaml"), "--config", str(config_file),
                 "--quiet"]) == 0
    saved_cli, saved_yaml = read_workspace_config(tmp_path / "cli"), read_workspace_config(tmp_path / "yaml")
    assert saved_cli == saved_yaml and saved_cli.features.camera_file == str(camera)
    assert not saved_cli.mapper_options().refine_focal  # a known camera is kept
    for name in ("cameras.bin", "images.bin", "points3D.bin"):
        assert (tmp_path / "cli" / "sparse" / "0" / name).read_bytes() == \
            (tmp_path / "yaml" / "sparse" / "0" / name).read_bytes(), name
    capsys.readouterr()
    assert main(["config", str(tmp_path / "cli")]) == 0
    assert yaml.safe_load(capsys.readouterr().out) == yaml.safe_load((tmp_path / "cli" / CONFIG_FILE).read_text())


def test_reconstruct_from_python_and_a_rerun_does_no_work(room, tmp_path) -> None:
    images, camera = room
    config = load_config(_write(tmp_path / "run.yaml", YAML.replace("CAMERA", str(camera))))
    with Workspace(tmp_path / "ws") as ws:
        first = reconstruct(images, ws, config)
    assert len(first.models) == 1 and len(first.models[0].registered_image_ids()) == 5
    assert first.features.processed == 5 and first.matching.processed == 10
    model = {n: (tmp_path / "ws" / "sparse" / "0" / n).read_bytes() for n in ("images.bin", "points3D.bin")}
    stamp = (tmp_path / "ws" / "sparse" / "0" / "images.bin").stat().st_mtime_ns
    with Workspace(tmp_path / "ws") as ws:
        second = reconstruct(images, ws, config)
    assert second.features.processed == 0 and second.features.skipped == 5
    assert second.matching.processed == 0 and second.matching.skipped == 10
    assert (tmp_path / "ws" / "sparse" / "0" / "images.bin").stat().st_mtime_ns == stamp  # mapping not re-run
    assert second.models[0].registered_image_ids() == first.models[0].registered_image_ids()
    assert {n: (tmp_path / "ws" / "sparse" / "0" / n).read_bytes() for n in model} == model
    changed = config.override({"mapping.options.max_reproj_error_px": 2.0})
    with Workspace(tmp_path / "ws") as ws:
        reconstruct(images, ws, changed)
    assert (tmp_path / "ws" / "sparse" / "0" / "images.bin").stat().st_mtime_ns != stamp  # a changed option maps again
    assert read_workspace_config(tmp_path / "ws") == changed
    from photogram.io.colmap_model import read_model, write_model

    mapped = read_model(tmp_path / "ws" / "sparse" / "0")
    edited = read_model(tmp_path / "ws" / "sparse" / "0")
    edited.delete_point3d(next(iter(edited.points3d)))
    write_model(edited, tmp_path / "ws" / "sparse" / "0")  # a model changed by hand is not the mapping's result
    with Workspace(tmp_path / "ws") as ws:
        remapped = reconstruct(images, ws, changed)
    assert len(remapped.models[0].points3d) == len(mapped.points3d) == len(edited.points3d) + 1
    glob = changed.override({"mapping.mapper": "global"})  # the global mapper on the same matches (issue 20)
    with Workspace(tmp_path / "ws") as ws:
        global_run = reconstruct(images, ws, glob)
    assert len(global_run.models) == 1 and len(global_run.models[0].registered_image_ids()) == 5
    section = json.loads((tmp_path / "ws" / "reports" / "global_mapping.json").read_text())
    assert section["rotation averaging"][0]["converged"] and section["global positioning"]
    assert read_workspace_config(tmp_path / "ws").mapping.mapper == "global"


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_thermal_stage_from_the_config_and_its_rerun_does_no_work(room, tmp_path) -> None:
    images, camera = room
    thermal_images = tmp_path / "thermal"
    thermal_images.mkdir()
    for path in sorted(images.iterdir()):  # 16-bit "radiometric" copies: counts = 3000 + 4 * grey
        grey = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2GRAY).astype(np.uint16)
        cv2.imwrite(str(thermal_images / f"{path.stem}.tiff"), 3000 + 4 * grey)
    config = load_config(_write(tmp_path / "run.yaml", YAML.replace("CAMERA", str(camera))))
    config = config.override({"features.thermal.method": "clahe", "thermal.linear": (0.01, -10.0)})
    with Workspace(tmp_path / "ws") as ws:
        first = reconstruct(thermal_images, ws, config)
        again = run_thermal(ws, config)  # the same models and settings: read back, not computed again
        changed = run_thermal(ws, config.override({"thermal.linear": (0.02, -10.0)}))
    assert first.thermal is not None and first.thermal["unit"] == "degC"
    assert first.thermal["models"][0]["points"] > 100
    assert again.processed == 0 and again.skipped == first.thermal["models"][0]["points"]
    assert again.document == first.thermal
    assert changed.processed == again.skipped and changed.document != first.thermal
    assert (tmp_path / "ws" / "sparse" / "0" / "points3D_thermal.ply").is_file()
