"""``photogram render WORKSPACE``: views of the textured mesh (colour, mask, thermal, renders.json), and
:func:`photogram.dense.texture.read_textured_obj`, the reader it loads the mesh stage's OBJ with.

The workspace is made cheaply: the wall-and-cube mesh of ``test_texture.py`` rendered exactly into four
small posed cameras, written as the undistorted model and images of ``dense/0/`` and textured by the mesh
stage's own :func:`photogram.dense.pipeline.texture_workspace_mesh` (no depth maps, no meshing).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from tests.dense.test_texture import CENTRES, FOCAL, HEIGHT, WIDTH, render_scene, wall_and_cube

from photogram.camera import Camera
from photogram.cli import main
from photogram.dense.pipeline import texture_workspace_mesh
from photogram.dense.texture import read_textured_obj, render_textured, write_float_texture, write_textured_obj
from photogram.io.colmap_model import write_model
from photogram.io.images import read_image
from photogram.io.workspace import Workspace
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.synthetic import look_at

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    """A workspace whose dense/0/ holds the undistorted model, its images and the textured mesh."""
    root = tmp_path_factory.mktemp("render") / "ws"
    Workspace(root).close()
    vertices, faces, _ = wall_and_cube()
    camera = Camera("PINHOLE", WIDTH, HEIGHT, [FOCAL, FOCAL, WIDTH / 2, HEIGHT / 2])
    rec = Reconstruction()
    rec.add_camera(camera.copy(), 1)
    dense = root / "dense" / "0"
    (dense / "images").mkdir(parents=True)
    for iid, centre in CENTRES.items():
        pose = look_at(np.array(centre), np.array([0.0, 0.0, 5.0]))
        image, _ = render_scene(vertices, faces, camera, pose)
        cv2.imwrite(str(dense / "images" / f"view_{iid}.png"), image)
        rec.add_image(Image(iid, f"view_{iid}.png", 1, pose))
    write_model(rec, dense / "sparse")
    texture_workspace_mesh(dense, vertices, faces)
    return root


def _render(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["render", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# ---------------------------------------------------------------------------------------------- reader


def test_read_textured_obj_round_trips_the_mesh_stage_output(workspace, tmp_path) -> None:
    obj = workspace / "dense" / "0" / "textured.obj"
    mesh = read_textured_obj(obj)
    assert mesh.vertices.shape[1] == 3 and mesh.faces.shape == mesh.face_uvs.shape and mesh.atlas.dtype == np.uint8
    assert mesh.stats["faces"] == len(mesh.faces) and len(mesh.charts) == 0 and np.all(mesh.face_views == -1)
    assert 0 < mesh.stats["untextured_faces"] < len(mesh.faces)
    # written again and read back: the same mesh (9 significant digits, 8 decimals of uv, lossless PNG)
    write_textured_obj(tmp_path / "again.obj", mesh)
    again = read_textured_obj(tmp_path / "again.obj")
    np.testing.assert_allclose(again.vertices, mesh.vertices, rtol=1e-8)
    np.testing.assert_allclose(again.uvs, mesh.uvs, atol=1e-8)
    assert np.array_equal(again.faces, mesh.faces) and np.array_equal(again.face_uvs, mesh.face_uvs)
    assert np.array_equal(again.atlas, mesh.atlas) and again.stats["untextured_faces"] == mesh.stats["untextured_faces"]
    assert np.array_equal(mesh.uv_vertex[mesh.face_uvs], mesh.faces)
    # the read mesh renders like the one the texturing made: the view of image 1 from the atlas
    camera = Camera("PINHOLE", WIDTH, HEIGHT, [FOCAL, FOCAL, WIDTH / 2, HEIGHT / 2])
    image, mask = render_textured(again, camera, look_at(np.array(CENTRES[1]), np.array([0.0, 0.0, 5.0])))
    assert mask.mean() > 0.5 and image.shape == (HEIGHT, WIDTH, 3)


def test_read_textured_obj_accepts_normals_and_vertex_colours(tmp_path) -> None:
    cv2.imwrite(str(tmp_path / "a.png"), np.full((4, 4, 3), 7, np.uint8))
    (tmp_path / "m.mtl").write_text("newmtl x\nmap_Kd -s 1 1 1 a.png\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0 1 0 0\nv 1 0 0 1 0 0\n\tv 0 1 0 1 0 0\nvt 0 0\nvt 1 0\n"
                                    "vt 0 1\nvn 0 0 1\nusemtl x\nf 1/1/1 2/2/1 3/3/1\n")
    mesh = read_textured_obj(tmp_path / "m.obj")
    assert np.array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert mesh.faces.tolist() == [[0, 1, 2]] and mesh.face_uvs.tolist() == [[0, 1, 2]]
    assert mesh.atlas.shape == (4, 4, 3) and int(mesh.atlas[0, 0, 0]) == 7


@pytest.mark.parametrize("body,problem", [
    ("v 0 0 0\nv 1 0 x\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n", "line 3: a vertex has a value that is not a number"),
    ("v 0 0 0\nv 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n", "line 3: a vertex needs 3 values"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1/1 2/1 3/1 1/1\n", "line 7: a face must be a triangle"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 4/1\n", "line 6: vertex index out of range 1..3"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", "line 6: texture coordinate index out of range 1..1"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf -3/1 -2/1 -1/1\n", "line 6: relative (negative) indices"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1//1 2//1 3//1\n", "line 6: a face without texture coordinates"),
    ("v 0 0 0\nvt 0 0\nf 1/1/1 1/1/1\n", "line 4: a face must be a triangle"),
])
def test_read_textured_obj_names_the_bad_line(tmp_path, body: str, problem: str) -> None:
    cv2.imwrite(str(tmp_path / "a.png"), np.zeros((4, 4, 3), np.uint8))
    (tmp_path / "m.mtl").write_text("newmtl x\nmap_Kd a.png\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\n" + body)
    with pytest.raises(ValueError, match="m.obj: " + problem.replace("(", r"\(").replace(")", r"\)")):
        read_textured_obj(tmp_path / "m.obj")


def test_read_textured_obj_missing_material_or_atlas(tmp_path) -> None:
    obj = tmp_path / "m.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n")
    with pytest.raises(ValueError, match="no 'mtllib' line"):
        read_textured_obj(obj)
    obj.write_text("mtllib m.mtl\n" + obj.read_text())
    with pytest.raises(FileNotFoundError, match="material file"):
        read_textured_obj(obj)
    (tmp_path / "m.mtl").write_text("newmtl x\nKd 1 1 1\n")
    with pytest.raises(ValueError, match=r"m\.mtl: no 'map_Kd' line"):
        read_textured_obj(obj)
    (tmp_path / "m.mtl").write_text("newmtl x\nmap_Kd a.png\n")
    with pytest.raises(FileNotFoundError, match=r"a\.png named by map_Kd does not exist"):
        read_textured_obj(obj)
    with pytest.raises(FileNotFoundError, match="no such OBJ file"):
        read_textured_obj(tmp_path / "none.obj")


# ---------------------------------------------------------------------------------------------- command


def test_render_from_training_cameras_reproduces_the_images(workspace, capsys) -> None:
    code, out, err = _render(capsys, str(workspace), "--camera-from", "view_1.png,view_3")
    assert code == 0, err
    renders = workspace / "renders"
    assert "[1/2] view_1" in out and "[2/2] view_3" in out and "PSNR" in out
    document = json.loads((renders / "renders.json").read_text())
    assert document["thermal"] is None and document["size"] == WIDTH
    assert [v["name"] for v in document["views"]] == ["view_1", "view_3"]
    for view in document["views"]:
        assert set(view["files"]) == {"colour", "mask"}
        colour, mask = read_image(renders / view["files"]["colour"]), read_image(renders / view["files"]["mask"])
        assert colour.shape == (HEIGHT, WIDTH, 3) and mask.shape == (HEIGHT, WIDTH)
        covered = mask == 255
        assert view["covered"] == pytest.approx(covered.mean()) and view["covered"] > 0.5
        assert np.all(colour[~covered] == 0)  # background and untextured faces: black
        assert view["psnr"] > 25.0, view
        # the PSNR is the one of the written files on the covered pixels
        reference = read_image(workspace / "dense" / "0" / "images" / view["image"])
        mse = np.mean((colour[covered].astype(float) - reference[covered]) ** 2)
        assert view["psnr"] == pytest.approx(10 * np.log10(255**2 / mse), abs=1e-3)
    # --size: the longest side; the images are compared at that size
    code, _, err = _render(capsys, str(workspace), "--camera-from", "view_2", "--size", "80", "-o",
                           str(workspace / "small"))
    assert code == 0, err
    small = json.loads((workspace / "small" / "renders.json").read_text())["views"][0]
    assert (small["width"], small["height"]) == (80, 60) and small["psnr"] > 20.0
    assert read_image(workspace / "small" / "view_2.png").shape == (60, 80, 3)


def test_render_orbit_without_torch(workspace, tmp_path) -> None:
    """--orbit 4: four views around the mesh with non-empty masks; the command never imports torch."""
    out = tmp_path / "orbit"
    child = ("import sys\nfrom photogram.cli import main\n"
             f"code = main(['render', {str(workspace)!r}, '--orbit', '4', '-o', {str(out)!r}])\n"
             "assert 'torch' not in sys.modules, 'photogram render imported torch'\nsys.exit(code)\n")
    done = subprocess.run([sys.executable, "-c", child], cwd=REPO, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PHOTOGRAM_PROGRESS": "0"})
    assert done.returncode == 0, done.stderr[-3000:]
    document = json.loads((out / "renders.json").read_text())
    assert [v["name"] for v in document["views"]] == [f"orbit_{k:03d}" for k in range(4)]
    for view in document["views"]:
        assert view["image"] is None and view["psnr"] is None and view["covered"] > 0.05
        mask = read_image(out / view["files"]["mask"])
        assert mask.shape == (HEIGHT, WIDTH) and (mask == 255).any()
    assert sorted(p.name for p in out.glob("orbit_*.png")) == sorted(
        [f"orbit_{k:03d}.png" for k in range(4)] + [f"orbit_{k:03d}_mask.png" for k in range(4)])
    # four different views
    images = [read_image(out / f"orbit_{k:03d}.png") for k in range(4)]
    assert all(not np.array_equal(images[0], other) for other in images[1:])


def _write_thermal(dense: Path, atlas: np.ndarray) -> None:
    write_float_texture(dense / "textured_thermal", atlas, info={"unit": "degC", "offsets_applied": True})


def test_render_thermal(workspace, capsys) -> None:
    dense = workspace / "dense" / "0"
    colour_atlas = read_image(dense / "textured.png")
    try:
        # a constant float atlas: the rendered values are that constant, exactly, on every covered pixel
        _write_thermal(dense, np.full(colour_atlas.shape[:2], 31.25, np.float32))
        code, out, err = _render(capsys, str(workspace), "--camera-from", "view_4", "-o", str(workspace / "th"))
        assert code == 0, err
        assert "thermal in degC" in out
        document = json.loads((workspace / "th" / "renders.json").read_text())
        assert document["thermal"]["unit"] == "degC" and document["thermal"]["offsets_applied"] is True
        view = document["views"][0]
        assert view["files"]["thermal"] == "view_4_thermal.tif"
        values = read_image(workspace / "th" / view["files"]["thermal"])
        mask = read_image(workspace / "th" / view["files"]["mask"]) == 255
        assert values.dtype == np.float32 and values.shape == (HEIGHT, WIDTH)
        assert np.all(values[mask] == np.float32(31.25)) and np.all(np.isnan(values[~mask]))
        preview = read_image(workspace / "th" / view["files"]["thermal_preview"])
        assert preview.shape == (HEIGHT, WIDTH, 3) and np.all(preview[~mask] == 0) and np.all(preview[mask].any(axis=1))
        # a float atlas that follows the colour atlas: the same lookup as the colours (within their rounding)
        _write_thermal(dense, colour_atlas[..., 1].astype(np.float32) + 0.25)
        code, _, err = _render(capsys, str(workspace), "--camera-from", "view_4", "-o", str(workspace / "th"))
        assert code == 0, err
        values = read_image(workspace / "th" / "view_4_thermal.tif")
        green = read_image(workspace / "th" / "view_4.png")[..., 1]
        assert np.max(np.abs(values[mask] - 0.25 - green[mask])) <= 0.5 + 1e-4
        # a float atlas of another texturing is refused
        _write_thermal(dense, np.zeros((5, 7), np.float32))
        code, _, err = _render(capsys, str(workspace), "--camera-from", "view_4", "-o", str(workspace / "th"))
        assert code == 1 and "textured_thermal.npy" in err and "not of the same texturing" in err
    finally:
        for name in ("textured_thermal.npy", "textured_thermal.tif", "textured_thermal_preview.png",
                     "textured_thermal.json"):
            (dense / name).unlink(missing_ok=True)


def test_render_bad_inputs(workspace, tmp_path, capsys) -> None:
    code, _, err = _render(capsys, str(tmp_path / "nothing"), "--orbit", "2")
    assert code == 1 and "not a photogram workspace" in err
    empty = tmp_path / "empty"
    Workspace(empty).close()
    code, _, err = _render(capsys, str(empty), "--orbit", "2")
    assert code == 1 and "no dense model 0" in err and f"photogram dense {empty}" in err
    (empty / "dense" / "0").mkdir(parents=True)
    code, _, err = _render(capsys, str(empty), "--orbit", "2")
    assert code == 1 and "no textured mesh" in err and "texturing on" in err
    code, _, err = _render(capsys, str(workspace), "--camera-from", "view_1,nope.png")
    assert code == 1 and "no registered image nope.png" in err and "view_1.png" in err and "view_4.png" in err
    code, _, err = _render(capsys, str(workspace), "--orbit", "2", "--model", "3")
    assert code == 1 and "no dense model 3 (dense models here: 0)" in err
    for argv in (["--orbit", "0"], ["--orbit", "2", "--camera-from", "view_1"], [], ["--orbit", "2", "--size", "0"]):
        with pytest.raises(SystemExit) as exc:
            main(["render", str(workspace), *argv])
        assert exc.value.code == 2
    capsys.readouterr()
