"""A tiny textured mesh in the room workspace's frame (tests/report/conftest.py), written as the mesh
stage writes it (``dense/0/textured.glb`` + ``meshed.ply``), optionally with a thermal float atlas
(``textured_thermal.*``) as the thermal texturing writes it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from photogram.dense.texture import ChartTable, TexturedMesh, write_float_texture, write_glb
from photogram.io.ply import write_ply

ATLAS_W, ATLAS_H = 64, 48


def quad_grid(n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) vertices, (F, 3) faces of an n x n grid on the plane z = 2 the room's cameras look at
    (x in [-0.8, 1.2], y in [-0.4, 1.6]; photogram's y-down world)."""
    s, t = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    vertices = np.stack([-0.8 + 2.0 * s.ravel(), -0.4 + 2.0 * t.ravel(), np.full(s.size, 2.0)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return vertices, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)


def tiny_textured_mesh(width: int = ATLAS_W, height: int = ATLAS_H) -> TexturedMesh:
    """One chart covering the whole atlas: a red/green checkerboard (BGR) mapped onto :func:`quad_grid`."""
    vertices, faces = quad_grid()
    span = vertices[:, :2].max(axis=0) - vertices[:, :2].min(axis=0)
    uvs = (vertices[:, :2] - vertices[:, :2].min(axis=0)) / span  # OBJ convention (v up)
    rows, cols = np.mgrid[0:height, 0:width]
    checker = ((rows // 8 + cols // 8) % 2).astype(bool)
    atlas = np.zeros((height, width, 3), np.uint8)
    atlas[checker] = (0, 0, 230)  # red
    atlas[~checker] = (0, 200, 0)  # green
    one = np.zeros(1, np.int64)
    return TexturedMesh(
        vertices=vertices, faces=faces, uvs=uvs, face_uvs=faces.copy(),
        uv_vertex=np.arange(len(vertices), dtype=np.int32), uv_chart=np.zeros(len(vertices), np.int32),
        uv_source=np.full((len(vertices), 2), np.nan), atlas=atlas,
        charts=ChartTable(one + 1, one, one, one + width, one + height, one, one),
        face_charts=np.zeros(len(faces), np.int32), face_views=np.ones(len(faces), np.int64),
        image_sizes={1: (width, height)})


def add_textured_mesh(workspace: Path, thermal: bool = False, width: int = ATLAS_W,
                      height: int = ATLAS_H) -> TexturedMesh:
    """Write ``dense/0/meshed.ply`` and ``dense/0/textured.glb`` (and with ``thermal`` the
    ``textured_thermal`` float atlas: 20..35 °C across the atlas) into ``workspace``."""
    folder = workspace / "dense" / "0"
    folder.mkdir(parents=True, exist_ok=True)
    textured = tiny_textured_mesh(width, height)
    write_ply(folder / "meshed.ply", textured.vertices, np.full((len(textured.vertices), 3), 180, np.uint8),
              faces=textured.faces)
    write_glb(folder / "textured.glb", textured)
    if thermal:
        values = np.linspace(20.0, 35.0, width, dtype=np.float32)[None, :].repeat(height, axis=0)
        # the keys the thermal texturing records
        write_float_texture(folder / "textured_thermal", values, info={"unit": "°C", "offsets_applied": True})
    return textured
