"""The report's 3D viewer shows the mesh stage's textured mesh (dense/<k>/textured.glb) with its atlas,
and the thermal atlas when it exists (issue 22)."""

from __future__ import annotations

import base64
import json
import shutil

import cv2
import numpy as np
import pytest
from tests.report.test_report import _scene
from tests.report.textured import add_textured_mesh

from photogram.dense.texture import glb_bytes
from photogram.report import gather_report_data, write_report
from photogram.report.viewer import colormap_gradient, page_texture, read_glb_mesh


@pytest.fixture()
def workspace(room_workspace, tmp_path):
    root = tmp_path / "ws"
    shutil.copytree(room_workspace, root)
    return root


def _decode(b64: str, dtype: str, width: int) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype=dtype).reshape(-1, width)


def _data_url_image(url: str) -> np.ndarray:
    head, data = url.split(",", 1)
    assert head.startswith("data:image/") and head.endswith(";base64")
    return cv2.imdecode(np.frombuffer(base64.b64decode(data), np.uint8), cv2.IMREAD_COLOR)


def test_read_glb_mesh_round_trips_glb_bytes(tmp_path) -> None:
    from tests.report.textured import tiny_textured_mesh

    textured = tiny_textured_mesh()
    (tmp_path / "m.glb").write_bytes(glb_bytes(textured))
    mesh = read_glb_mesh(tmp_path / "m.glb")
    np.testing.assert_allclose(mesh["positions"][mesh["faces"]], textured.vertices[textured.faces], atol=1e-6)
    np.testing.assert_allclose(mesh["uvs"][:, 1], 1.0 - textured.uvs[:, 1], atol=1e-6)  # glTF: origin top-left
    assert mesh["mime"] == "image/png"
    np.testing.assert_array_equal(cv2.imdecode(np.frombuffer(mesh["image"], np.uint8), cv2.IMREAD_COLOR),
                                  textured.atlas)
    (tmp_path / "bad.glb").write_bytes(b"glTF" + b"\0" * 30)
    with pytest.raises(ValueError, match=r"bad\.glb"):
        read_glb_mesh(tmp_path / "bad.glb")


def test_scene_carries_the_textured_mesh(workspace) -> None:
    textured = add_textured_mesh(workspace)
    page = write_report(workspace, workspace / "report.html").read_text()
    scene = _scene(page)
    by_name = {layer["name"]: layer for layer in scene["layers"]}
    layer = by_name["dense: textured mesh"]
    assert layer["kind"] == "textured_mesh" and layer["visible"] and layer["num_faces"] == len(textured.faces)
    positions, uvs = _decode(layer["positions"], "<f4", 3), _decode(layer["uvs"], "<f4", 2)
    faces = _decode(layer["faces"], "<u4", 3)
    # in the world frame as written (no axis flip), the same triangles as the untextured mesh's
    np.testing.assert_allclose(positions[faces], textured.vertices[textured.faces], atol=1e-6)
    np.testing.assert_allclose(uvs[:, 1], 1.0 - textured.uvs[:, 1], atol=1e-6)
    colour = layer["textures"]["colour"]
    np.testing.assert_array_equal(_data_url_image(colour["image"]), textured.atlas)  # the PNG as written
    assert colour["note"] == "" and (colour["width"], colour["height"]) == (64, 48)
    assert "thermal" not in layer["textures"]
    # the untextured mesh is still there, ticked off, and the points stay
    assert by_name["dense: meshed"]["kind"] == "mesh" and not by_name["dense: meshed"]["visible"]
    assert scene["layers"][0]["name"] == "sparse points" and scene["layers"][0]["visible"]
    assert "dense: textured mesh: 32 faces with their 64x48 texture atlas." in page
    assert not gather_report_data(workspace).problems


def test_scene_without_a_textured_mesh_has_no_texture(workspace) -> None:
    add_textured_mesh(workspace)
    (workspace / "dense" / "0" / "textured.glb").unlink()
    scene = _scene(write_report(workspace, workspace / "report.html").read_text())
    assert all(layer["kind"] != "textured_mesh" and "textures" not in layer for layer in scene["layers"])
    meshes = [layer for layer in scene["layers"] if layer["kind"] == "mesh"]
    assert len(meshes) == 1 and meshes[0]["visible"]  # as before: the untextured mesh is shown


def test_scene_carries_the_thermal_texture(workspace) -> None:
    add_textured_mesh(workspace, thermal=True)
    page = write_report(workspace, workspace / "report.html").read_text()
    layer = next(lay for lay in _scene(page)["layers"] if lay["kind"] == "textured_mesh")
    thermal = layer["textures"]["thermal"]
    assert thermal["unit"] == "°C" and thermal["offsets_applied"] is True
    assert thermal["min"] == pytest.approx(20.0) and thermal["max"] == pytest.approx(35.0)
    preview = cv2.imread(str(workspace / "dense" / "0" / "textured_thermal_preview.png"))
    np.testing.assert_array_equal(_data_url_image(thermal["image"]), preview)
    assert thermal["gradient"] == colormap_gradient(cv2.COLORMAP_INFERNO) and len(thermal["gradient"]) == 9
    assert "spans 20 to 35 °C" in page


def test_a_mismatched_thermal_atlas_is_skipped_and_said(workspace) -> None:
    add_textured_mesh(workspace, thermal=True)
    meta_path = workspace / "dense" / "0" / "textured_thermal.json"
    meta = json.loads(meta_path.read_text())
    meta_path.write_text(json.dumps(meta | {"shape": [10, 10]}))
    page = write_report(workspace, workspace / "report.html").read_text()
    layer = next(lay for lay in _scene(page)["layers"] if lay["kind"] == "textured_mesh")
    assert "thermal" not in layer["textures"] and "thermal texture not shown" in page


def test_an_unreadable_glb_is_a_problem_not_a_failure(workspace) -> None:
    add_textured_mesh(workspace)
    (workspace / "dense" / "0" / "textured.glb").write_bytes(b"not a glb")
    page = write_report(workspace, workspace / "report.html").read_text()
    assert "textured.glb: not shown" in page
    assert all(layer["kind"] != "textured_mesh" for layer in _scene(page)["layers"])


def test_large_atlases_are_downscaled_for_the_page() -> None:
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (300, 1000, 3), dtype=np.uint8)  # noise: a PNG too large for a small budget
    png = cv2.imencode(".png", image)[1]
    small = page_texture(png.tobytes(), max_size=500)
    assert (small["width"], small["height"], small["source_width"]) == (500, 150, 1000)
    assert "downscaled for the page from 1000x300 to 500x150" in small["note"]
    assert small["image"].startswith("data:image/png;base64,")
    jpeg = page_texture(png.tobytes(), max_size=2000, budget=len(png) // 2)
    assert jpeg["image"].startswith("data:image/jpeg;base64,") and "JPEG" in jpeg["note"]
    assert (jpeg["width"], jpeg["height"]) == (1000, 300)
    same = page_texture(png.tobytes())
    assert same["note"] == "" and base64.b64decode(same["image"].split(",", 1)[1]) == png.tobytes()
