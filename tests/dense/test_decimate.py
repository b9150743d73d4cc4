"""Mesh clean-up before texturing: small pieces dropped for every method, then quadric-error decimation
to a face budget (``MeshOptions.max_faces``, ``--mesh-faces``, ``photogram mesh --faces``)."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from scipy.spatial import cKDTree

from photogram.cli import build_parser, main
from photogram.commands.pipeline_options import config_from_args
from photogram.config import ConfigError, PipelineConfig
from photogram.dense import mesh as mesh_module
from photogram.dense.mesh import Mesh, MeshOptions, decimate_mesh, mesh_from_points
from photogram.io.ply import read_ply, write_ply

RADIUS = 3.0
CENTRE = np.array([10.0, -4.0, 2.5])


def icosphere(level: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) on the unit sphere, faces (F, 3) counter-clockwise seen from outside), F = 20·4^level."""
    t = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(level):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = v[unique].mean(axis=1)
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        ab, bc, ca = (len(v) + inverse.reshape(3, -1)).astype(np.int64)
        a, b, c = f.T
        v = np.vstack([v, mid])
        f = np.concatenate([np.stack(tri, axis=1) for tri in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    return v, f


def _colour_of(points: np.ndarray) -> np.ndarray:
    """A smooth colour field: RGB from the direction seen from the sphere's centre, (N, 3) float 0..255."""
    d = (points - CENTRE) / np.linalg.norm(points - CENTRE, axis=1, keepdims=True)
    return 127.5 * (d + 1.0)


def _sphere_mesh(level: int = 5):
    v, f = icosphere(level)
    v = CENTRE + RADIUS * v
    return v, f, np.clip(np.rint(_colour_of(v)), 0, 255).astype(np.uint8)


def _face_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _surface_samples(v: np.ndarray, f: np.ndarray, per_face: int, rng: np.random.Generator) -> np.ndarray:
    """(F·per_face, 3) points spread uniformly over each triangle (plus its corners)."""
    u = rng.random((len(f), per_face, 2))
    flip = u.sum(axis=2) > 1
    u[flip] = 1 - u[flip]
    tri = v[f]
    a, b, c = tri[:, None, 0], tri[:, None, 1], tri[:, None, 2]
    pts = a + u[..., :1] * (b - a) + u[..., 1:] * (c - a)
    return np.vstack([pts.reshape(-1, 3), v[np.unique(f)]])


def test_decimate_sphere_to_budget_keeps_surface_orientation_and_colours(caplog) -> None:
    v, f, colours = _sphere_mesh(5)  # 20480 faces
    budget = 2000
    with caplog.at_level(logging.DEBUG, logger="photogram.dense.mesh"):
        dv, df, dc = decimate_mesh(v, f, budget, colours)
    assert "does not match" not in caplog.text  # the colours came through the collapse history
    assert dv.dtype == np.float64 and dv.shape[1] == 3 and df.dtype == np.int32 and df.shape[1] == 3
    assert budget - 10 <= len(df) <= budget
    assert np.array_equal(np.unique(df), np.arange(len(dv)))  # every vertex used, indices dense
    # the surface stays close: symmetric nearest-sample distance between dense samples of the two surfaces
    # (Hausdorff-ish; the sample spacing adds ~1% of the radius), and the exact distance to the sphere
    rng = np.random.default_rng(0)
    original, decimated = _surface_samples(v, f, 10, rng), _surface_samples(dv, df, 200, rng)
    there = cKDTree(original).query(decimated)[0]
    back = cKDTree(decimated).query(original)[0]
    assert max(there.max(), back.max()) < 0.025 * RADIUS and max(there.mean(), back.mean()) < 0.006 * RADIUS
    assert np.max(np.abs(np.linalg.norm(decimated - CENTRE, axis=1) - RADIUS)) < 0.01 * RADIUS
    # orientation kept: every face still counter-clockwise from outside, and agrees with the input's
    # normal at the nearest input face
    dn = _face_normals(dv, df)
    centroids = dv[df].mean(axis=1)
    assert np.all(np.sum(dn * (centroids - CENTRE), axis=1) > 0)
    nearest_face = cKDTree(v[f].mean(axis=1)).query(centroids)[1]
    assert np.min(np.sum(dn * _face_normals(v, f)[nearest_face], axis=1)) > 0.5
    # colours carried: each vertex's colour (mean of the vertices merged into it) is the field's colour
    # near its position
    assert dc is not None and dc.dtype == np.uint8 and dc.shape == (len(dv), 3)
    error = np.abs(dc.astype(np.float64) - _colour_of(dv))
    assert np.median(error) < 4.0 and error.max() < 25.0


def test_decimation_does_not_depend_on_the_length_unit() -> None:
    v, f, _ = _sphere_mesh(4)
    dv, df, _ = decimate_mesh(v, f, 1000)
    mv, mf, _ = decimate_mesh(v * 1000.0, f, 1000)  # the same mesh in millimetres
    assert np.array_equal(df, mf)
    np.testing.assert_allclose(mv / 1000.0, dv, rtol=0, atol=1e-6 * RADIUS)


def test_decimation_of_an_open_surface_keeps_its_border_and_orientation() -> None:
    v, f, colours = _sphere_mesh(5)
    up = (v[f].mean(axis=1) - CENTRE)[:, 2] > 0.0
    f = f[up]  # a hemisphere (the unused vertices stay: they must be dropped)
    dv, df, dc = decimate_mesh(v, f, 1500, colours)
    assert 1490 <= len(df) <= 1500 and len(dv) == len(np.unique(df)) and len(dc) == len(dv)
    dn = _face_normals(dv, df)
    assert np.all(np.sum(dn * (dv[df].mean(axis=1) - CENTRE), axis=1) > 0)
    assert np.min(dv[:, 2] - CENTRE[2]) > -0.01 * RADIUS  # nothing beyond the cut
    # the rim of the cut is still there: the decimated border spans the full circle
    edges = np.sort(np.concatenate([df[:, [0, 1]], df[:, [1, 2]], df[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    rim = dv[np.unique(unique[counts == 1])]
    assert len(rim) >= 16 and np.allclose(np.linalg.norm((rim - CENTRE)[:, :2], axis=1), RADIUS, atol=0.02 * RADIUS)


def test_no_decimation_under_the_budget_or_without_one() -> None:
    v, f, colours = _sphere_mesh(2)  # 320 faces
    for budget in (None, 0, 320, 10_000):
        dv, df, dc = decimate_mesh(v, f, budget, colours)
        assert np.array_equal(dv, v) and np.array_equal(df, f) and np.array_equal(dc, colours)
        assert df.dtype == np.int32
    assert decimate_mesh(v, f, 100)[2] is None  # no colours in, none out


@pytest.mark.parametrize("budget", [1, 3, -5, 2.5, True])
def test_a_bad_budget_is_refused(budget) -> None:
    v, f, _ = _sphere_mesh(1)
    with pytest.raises(ValueError, match=r"max_faces .* must be an integer >= 4, or 0 or None"):
        decimate_mesh(v, f, budget)
    with pytest.raises(ValueError, match="max_faces"):
        MeshOptions(max_faces=budget)


def test_decimate_checks_its_arrays() -> None:
    v, f, colours = _sphere_mesh(1)
    with pytest.raises(ValueError, match="faces must be integer indices"):
        decimate_mesh(v, f + len(v), 10)
    with pytest.raises(ValueError, match=r"colors must be \(V, 3\)"):
        decimate_mesh(v, f, 10, colours[:-1])
    with pytest.raises(ValueError, match=r"vertices \(V, 3\) and faces \(F, 3\)"):
        decimate_mesh(v[:, :2], f, 10)


def _noisy_sphere(n: int = 20000):
    rng = np.random.default_rng(0)
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = CENTRE + RADIUS * normals + rng.normal(scale=0.003, size=normals.shape)
    return points, normals, np.clip(np.rint(_colour_of(points)), 0, 255).astype(np.uint8)


def test_mesh_from_points_cleans_up_then_decimates() -> None:
    points, normals, colours = _noisy_sphere()
    full = mesh_from_points(points, normals, colours, MeshOptions(method="sdf"))
    assert full.decimated_from is None
    budget = len(full.faces) // 5
    small = mesh_from_points(points, normals, colours, MeshOptions(method="sdf", max_faces=budget))
    assert small.decimated_from == len(full.faces) and small.method == "sdf"
    assert len(small.faces) <= budget and small.colors.shape == (len(small.vertices), 3)
    assert np.median(np.abs(np.linalg.norm(small.vertices - CENTRE, axis=1) - RADIUS)) < 0.01 * RADIUS
    dn = _face_normals(small.vertices, small.faces)
    assert np.mean(np.sum(dn * (small.vertices[small.faces].mean(axis=1) - CENTRE), axis=1) > 0) > 0.99


def test_clean_up_applies_to_the_poisson_mesh_too(monkeypatch) -> None:
    """The Poisson mesher (Open3D, not installed here) is replaced by one returning a sphere plus a stray
    two-face piece: the piece is dropped and the sphere decimated, as for the sdf method."""
    v, f, colours = _sphere_mesh(4)  # 5120 faces
    stray_v = np.array([[30.0, 0, 0], [31, 0, 0], [30, 1, 0], [31, 1, 0]])
    stray_f = len(v) + np.array([[0, 1, 2], [1, 3, 2]])
    raw = Mesh(np.vstack([v, stray_v]), np.vstack([f, stray_f]).astype(np.int32),
               np.vstack([colours, np.zeros((4, 3), np.uint8)]), "poisson")
    monkeypatch.setattr(mesh_module, "open3d_available", lambda: True)
    monkeypatch.setattr(mesh_module, "_poisson", lambda points, normals, cols, options: raw)
    points, normals, _ = _noisy_sphere(100)
    kept = mesh_from_points(points, normals, None, MeshOptions(method="poisson"))
    assert kept.method == "poisson" and len(kept.faces) == len(f) and len(kept.vertices) == len(v)
    assert kept.decimated_from is None and np.all(kept.vertices[:, 0] < 20)
    cut = mesh_from_points(points, normals, None, MeshOptions(method="poisson", max_faces=1000))
    assert cut.decimated_from == len(f) and 990 <= len(cut.faces) <= 1000 and np.all(cut.vertices[:, 0] < 20)
    assert cut.colors.shape == (len(cut.vertices), 3)


def test_mesh_faces_flag_reaches_the_config() -> None:
    parser = build_parser()
    for argv in (["dense", "WS"], ["reconstruct", "IMAGES", "-o", "WS", "--dense"]):
        assert config_from_args(parser.parse_args(argv)).dense.options.mesh.max_faces == 500_000
        config = config_from_args(parser.parse_args([*argv, "--mesh-faces", "50000"]))
        assert config.dense.options.mesh.max_faces == 50000
        assert config_from_args(parser.parse_args([*argv, "--mesh-faces", "0"])).dense.options.mesh.max_faces == 0
        with pytest.raises(ConfigError, match="max_faces"):
            config_from_args(parser.parse_args([*argv, "--mesh-faces", "3"]))
    with pytest.raises(SystemExit):
        parser.parse_args(["dense", "WS", "--mesh-faces", "-1"])
    assert PipelineConfig().override({"dense.options.mesh.max_faces": 8}).dense.options.mesh.max_faces == 8
    with pytest.raises(ConfigError, match="max_faces"):
        PipelineConfig().override({"dense.options.mesh.max_faces": 2})


def test_mesh_command_faces(tmp_path, capsys) -> None:
    points, normals, colours = _noisy_sphere(12000)
    cloud = tmp_path / "fused.ply"
    write_ply(cloud, points, colours, normals)
    out = tmp_path / "small.ply"
    assert main(["mesh", str(cloud), "--method", "sdf", "--faces", "3000", "-o", str(out)]) == 0
    assert "(decimated from" in capsys.readouterr().out
    mesh = read_ply(out)
    assert 2900 <= len(mesh["faces"]) <= 3000
    assert main(["mesh", str(cloud), "--method", "sdf", "--faces", "2", "-o", str(out)]) != 0
    assert "max_faces" in capsys.readouterr().err
