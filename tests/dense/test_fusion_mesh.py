"""Fusion of depth maps by geometric consistency, the visibility file, and meshing."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.dense.fusion import FusionOptions, FusionView, fuse_depth_maps, read_visibility, write_fused
from photogram.dense.mesh import MeshOptions, mesh_from_points, open3d_available, write_mesh
from photogram.dense.planesweep import normals_from_depth
from photogram.io.ply import read_ply


def _views(scene, folder, corrupt: bool):
    rng = np.random.default_rng(0)
    views = []
    ids = sorted(scene.poses)
    for iid in ids:
        depth = scene.depths[iid].astype(np.float32)
        if corrupt:  # 10 % of the pixels get a wrong depth
            bad = rng.random(depth.shape) < 0.1
            depth = np.where(bad, depth * rng.uniform(0.6, 1.4, depth.shape), depth).astype(np.float32)
        np.save(folder / f"{iid}.depth.npy", depth)
        np.save(folder / f"{iid}.normal.npy", normals_from_depth(depth, scene.camera))
        image = scene.images[iid]
        views.append(FusionView(iid, scene.camera, scene.poses[iid], folder / f"{iid}.depth.npy",
                                folder / f"{iid}.normal.npy", lambda image=image: image,
                                [s for s in ids if s != iid]))
    return views


def test_fusion_keeps_consistent_points_and_drops_outliers(dense_scene, tmp_path) -> None:
    views = _views(dense_scene, tmp_path, corrupt=True)
    fused = fuse_depth_maps(views, FusionOptions(min_consistent=2), temperature=lambda iid: np.full(
        (dense_scene.camera.height, dense_scene.camera.width), 20.0 + iid))
    assert len(fused) > 20000
    # every point lies on the true surface of its first view
    ref = views[0]
    xc = ref.cam_from_world.apply(fused.points)
    px = ref.camera.img_from_cam(xc)
    c, r = np.floor(px[:, 0]).astype(int), np.floor(px[:, 1]).astype(int)
    inside = (c >= 0) & (c < ref.camera.width) & (r >= 0) & (r < ref.camera.height) & (xc[:, 2] > 0)
    truth = dense_scene.depths[ref.image_id][r[inside], c[inside]]
    rel = np.abs(xc[inside, 2] - truth) / truth
    assert np.nanmedian(rel) < 0.005
    assert np.all(fused.num_views >= 3)
    assert np.nanmedian(fused.reprojection_px) < 1.0
    # temperatures: the mean of the agreeing views' constant images, between 21 and 25
    assert fused.temperature is not None and np.all((fused.temperature >= 21) & (fused.temperature <= 25))
    # visibility: the reference view first, then the agreeing sources
    assert fused.visibility(0)[0] in dense_scene.poses and len(fused.visibility(0)) == fused.num_views[0]
    write_fused(tmp_path / "fused.ply", fused, sorted(dense_scene.poses))
    cloud = read_ply(tmp_path / "fused.ply")
    assert len(cloud["points"]) == len(fused) and "normals" in cloud and "temperature" in cloud
    vis = read_visibility(tmp_path / "fused.ply.vis")
    assert len(vis) == len(fused)
    np.testing.assert_array_equal(vis[5], np.searchsorted(sorted(dense_scene.poses), fused.visibility(5)))


def test_fusion_requires_k_agreeing_views(dense_scene, tmp_path) -> None:
    views = _views(dense_scene, tmp_path, corrupt=False)
    few = fuse_depth_maps(views, FusionOptions(min_consistent=4))
    many = fuse_depth_maps(views, FusionOptions(min_consistent=1))
    assert 0 < len(few) < len(many)
    assert np.all(few.num_views == 5)


def _sphere(n=10000, radius=2.0):
    rng = np.random.default_rng(0)
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = radius * normals + rng.normal(scale=0.003, size=normals.shape)
    colors = (np.abs(normals) * 255).astype(np.uint8)
    return points, normals, colors


@pytest.mark.parametrize("method", ["sdf", "poisson"])
def test_mesh_of_a_sphere(method, tmp_path) -> None:
    if method == "poisson" and not open3d_available():
        pytest.skip("Open3D is not installed (pip install 'photogram[mesh]')")
    points, normals, colors = _sphere()
    mesh = mesh_from_points(points, normals, colors, MeshOptions(method=method, poisson_depth=7))
    r = np.linalg.norm(mesh.vertices, axis=1)
    assert len(mesh.faces) > 5000
    assert np.median(np.abs(r - 2.0)) < 0.01
    v, f = mesh.vertices, mesh.faces
    face_normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.mean(np.sum(face_normals * v[f].mean(axis=1), axis=1) > 0) > 0.95  # outward
    assert mesh.colors is not None and mesh.colors.shape == (len(v), 3)
    write_mesh(tmp_path / "m.ply", mesh)
    write_mesh(tmp_path / "m.obj", mesh)
    back = read_ply(tmp_path / "m.ply")
    assert back["faces"].shape == f.shape and len(back["points"]) == len(v)
    lines = (tmp_path / "m.obj").read_text().splitlines()
    assert sum(line.startswith("v ") for line in lines) == len(v)
    assert sum(line.startswith("f ") for line in lines) == len(f)


def test_mesh_needs_oriented_points() -> None:
    with pytest.raises(ValueError, match="at least 20"):
        mesh_from_points(np.zeros((5, 3)), np.ones((5, 3)))
