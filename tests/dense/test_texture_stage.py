"""The mesh stage textures its mesh: textured.obj/.mtl/.png and textured.glb in dense/<k>/, the figures in
reports/mesh.json; dense.options.texture (--no-texture) turns it off; a failure keeps the mesh."""

from __future__ import annotations

import json
import logging
import shutil
import struct

import pytest

from photogram.cli import build_parser
from photogram.commands.pipeline_options import config_from_args
from photogram.config import ConfigError, PipelineConfig
from photogram.dense.pipeline import DenseConfig, MeshReport, dense_reconstruct
from photogram.io.colmap_model import write_model
from photogram.io.workspace import Workspace
from photogram.pipeline import run_mesh

TEXTURED = ("textured.obj", "textured.mtl", "textured.png", "textured.glb")


@pytest.fixture(scope="module")
def texture_workspace(dense_scene, tmp_path_factory):
    """A workspace with dense/0/ as the dense stage leaves it: fused.ply, the (undistorted) model and images."""
    root = tmp_path_factory.mktemp("texture-stage")
    dense_reconstruct(dense_scene.reconstruction, dense_scene.image_dir, root / "dense",
                      DenseConfig(num_workers=1, make_mesh=False, method="sweep"))  # the texture is the subject
    out = root / "ws" / "dense" / "0"
    out.mkdir(parents=True)
    shutil.copy(root / "dense" / "fused.ply", out / "fused.ply")
    write_model(dense_scene.reconstruction, out / "sparse")
    shutil.copytree(dense_scene.image_dir, out / "images")
    return root / "ws"


def _parse_obj(path):
    counts = {"v": 0, "vt": 0, "f": 0}
    mtllib = None
    for line in path.read_text().splitlines():
        head, _, rest = line.partition(" ")
        if head in counts:
            counts[head] += 1
            if head == "f":
                assert all(len(corner.split("/")) == 2 for corner in rest.split())
        elif head == "mtllib":
            mtllib = rest.strip()
    return counts, mtllib


def test_mesh_stage_writes_the_textured_mesh(texture_workspace, caplog) -> None:
    ws_root = texture_workspace
    out = ws_root / "dense" / "0"
    base = PipelineConfig().override({"dense.options.mesh.method": "sdf"})
    with Workspace(ws_root) as ws:
        # texturing off: the mesh only
        plain = run_mesh(ws, base.override({"dense.options.texture": False})).mesh
        assert plain.texture is None and not any((out / name).exists() for name in TEXTURED)
        assert "texture" not in " ".join(plain.lines())
        assert json.loads((ws_root / "reports" / "mesh.json").read_text())["texture"] is None
        # on (the default): the same mesh (reused), now textured
        stage = run_mesh(ws, base)
        report = stage.mesh
        assert report.reused and report.num_faces == plain.num_faces
        again = run_mesh(ws, base).mesh
    for name in TEXTURED:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    tex = report.texture
    assert tex is not None and "error" not in tex, tex
    assert tex["charts"] >= 1 and tex["views"] >= 2 and not tex["reused"]
    assert tex["faces_textured"] + tex["faces_untextured"] == report.num_faces
    assert tex["faces_textured"] > 0.7 * report.num_faces
    counts, mtllib = _parse_obj(out / "textured.obj")
    assert mtllib == "textured.mtl" and "map_Kd textured.png" in (out / "textured.mtl").read_text()
    assert counts["v"] == report.num_vertices and counts["f"] == report.num_faces and counts["vt"] >= counts["v"]
    import cv2

    atlas = cv2.imread(str(out / "textured.png"))
    assert [atlas.shape[1], atlas.shape[0]] == tex["atlas_size"]
    glb = (out / "textured.glb").read_bytes()
    magic, version, length = struct.unpack("<III", glb[:12])
    assert magic == 0x46546C67 and version == 2 and length == len(glb)
    stored = json.loads((ws_root / "reports" / "mesh.json").read_text())
    assert stored["texture"]["charts"] == tex["charts"] and stored["texture"]["atlas_size"] == tex["atlas_size"]
    assert stored["files"]["textured_glb"] == str(out / "textured.glb")
    assert any(line.startswith("texture: ") and "charts" in line for line in report.lines())
    # a re-run finds the texture done
    assert again.texture["reused"] and again.texture["charts"] == tex["charts"]
    assert MeshReport(**{k: v for k, v in stored.items() if k != "title"}).texture == stored["texture"]

    # no images: a warning naming the problem; the mesh and its report stay
    shutil.move(out / "images", out / "images-away")
    try:
        with Workspace(ws_root) as ws, caplog.at_level(logging.WARNING):
            failed = run_mesh(ws, base).mesh
    finally:
        shutil.move(out / "images-away", out / "images")
    assert "error" in failed.texture and "images" in failed.texture["error"]
    assert "texture: no textured mesh" in caplog.text and str(out / "images") in caplog.text
    assert (out / "meshed.ply").is_file() and (out / "meshed.obj").is_file() and failed.num_faces == report.num_faces
    assert not any((out / name).exists() for name in TEXTURED)
    assert "error" in json.loads((ws_root / "reports" / "mesh.json").read_text())["texture"]
    assert any(line.startswith("texture: none") for line in failed.lines())


def test_no_texture_flag_and_config_keys() -> None:
    parser = build_parser()
    for argv in (["dense", "WS"], ["reconstruct", "IMAGES", "-o", "WS", "--dense"]):
        assert config_from_args(parser.parse_args(argv)).dense.options.texture is True
        assert config_from_args(parser.parse_args([*argv, "--no-texture"])).dense.options.texture is False
    config = PipelineConfig().override({"dense.options.texture_options.max_atlas_size": 4096,
                                        "dense.options.texture_options.untextured_color": [0, 0, 0]})
    assert config.dense.options.texture_options.max_atlas_size == 4096
    assert config.dense.options.texture_options.untextured_color == (0, 0, 0)
    with pytest.raises(ConfigError, match="max_atlas_size"):
        PipelineConfig().override({"dense.options.texture_options.max_atlas_size": 4})
    with pytest.raises(ConfigError, match="did you mean"):
        PipelineConfig().override({"dense.options.texture_option.margin": 3})
    assert DenseConfig().texture is True


def test_mesh_stage_decimates_to_the_face_budget_before_texturing(texture_workspace) -> None:
    config = PipelineConfig().override({"dense.options.mesh.method": "sdf", "dense.options.texture": False})
    with Workspace(texture_workspace) as ws:
        full = run_mesh(ws, config).mesh
        budget = full.num_faces // 4
        small = run_mesh(ws, config.override({"dense.options.mesh.max_faces": budget,
                                              "dense.options.texture": True})).mesh
    assert not small.reused and small.num_faces <= budget and small.faces_before_decimation == full.num_faces
    assert f"decimated from {full.num_faces}" in small.lines()[0]
    assert small.texture["faces_textured"] + small.texture["faces_untextured"] == small.num_faces
    stored = json.loads((texture_workspace / "reports" / "mesh.json").read_text())
    assert stored["faces_before_decimation"] == full.num_faces
