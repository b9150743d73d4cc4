"""The dense stage end to end on the rendered room (true depth known), resumability, bad input, CLI."""

from __future__ import annotations

import logging
import subprocess
import sys
import warnings

import numpy as np
import pytest

from photogram.dense.evaluation import depth_accuracy
from photogram.dense.mesh import MeshOptions
from photogram.dense.pipeline import DenseConfig, dense_reconstruct, densify_workspace, write_pictures
from photogram.geometry.rigid import Rigid3
from photogram.io.ply import read_ply
from photogram.io.workspace import Workspace
from photogram.scene.reconstruction import Image, Reconstruction


def test_dense_reconstruct_reaches_the_true_surface(dense_scene, tmp_path) -> None:
    # the sweep, for time (33 s more with PatchMatch, the default, which test_patchmatch.py runs through this
    # function against the true depth)
    config = DenseConfig(num_workers=2, mesh=MeshOptions(method="sdf"), method="sweep")
    report = dense_reconstruct(dense_scene.reconstruction, dense_scene.image_dir, tmp_path / "dense", config)
    ids = sorted(dense_scene.poses)
    error, completeness = depth_accuracy(report.fused.points, dict.fromkeys(ids, dense_scene.camera),
                                         dense_scene.poses, dense_scene.depths)
    print(f"\n  fused {report.num_points} points: median relative depth error {100 * error:.3f} %, "
          f"completeness {100 * completeness:.1f} %; " + "; ".join(report.lines()))
    assert error <= 0.01
    assert completeness >= 0.80
    assert report.median_reprojection_px < 1.0
    assert report.num_faces > 1000 and report.mesh_method == "sdf"
    for name in ("fused.ply", "fused.ply.vis", "meshed.ply", "meshed.obj"):
        assert (tmp_path / "dense" / name).is_file()
    assert all(v == "computed" for v in report.depth_maps.values()) and len(report.depth_maps) == 5
    pictures = write_pictures(report, dense_scene.reconstruction, tmp_path / "reports")
    assert set(pictures) == {"fused_png", "mesh_png"}
    # a second run finds every depth map on disk with the same configuration
    again = dense_reconstruct(dense_scene.reconstruction, dense_scene.image_dir, tmp_path / "dense",
                              DenseConfig(num_workers=1, make_mesh=False, method="sweep"))
    assert all(v == "reused" for v in again.depth_maps.values())
    assert again.num_points == report.num_points

    # the mesh stage of a workspace meshes the fused points; a re-run on the same points does no work
    import shutil

    from photogram.config import PipelineConfig
    from photogram.io.colmap_model import write_model
    from photogram.pipeline import run_mesh

    dense_dir = tmp_path / "ws" / "dense" / "0"
    dense_dir.mkdir(parents=True)
    shutil.copy(tmp_path / "dense" / "fused.ply", dense_dir / "fused.ply")
    write_model(dense_scene.reconstruction, dense_dir / "sparse")
    config = PipelineConfig().override({"dense.options.mesh.method": "sdf"})
    with Workspace(tmp_path / "ws") as ws:
        first = run_mesh(ws, config)
        second = run_mesh(ws, config)
        coarser = run_mesh(ws, config.override({"dense.options.mesh.voxel_factor": 3.0}))
    assert first.processed == 1 and abs(first.mesh.num_faces - report.num_faces) <= 0.01 * report.num_faces
    assert (dense_dir / "meshed.obj").is_file() and (tmp_path / "ws" / "reports" / "dense_mesh.png").is_file()
    assert second.processed == 0 and second.skipped == 1 and second.mesh.num_faces == first.mesh.num_faces
    assert coarser.processed == 1 and coarser.mesh.num_faces < first.mesh.num_faces


def test_image_without_neighbours_gets_a_warning_and_no_depth_map(dense_scene, tmp_path, caplog) -> None:
    from photogram.dense.fusion import FusionOptions

    rec = dense_scene.reconstruction
    keep = {1, 2, 3}
    sub = Reconstruction(dict(rec.cameras), {i: im for i, im in rec.images.items() if i in keep}, {})
    for pid, p in rec.points3d.items():
        sel = np.isin(p.image_ids, list(keep))
        if sel.sum() >= 2:
            sub.points3d[pid] = type(p)(p.xyz, p.color, p.error, p.image_ids[sel], p.point2d_idxs[sel])
    # far away, looking elsewhere, sharing no sparse point
    sub.add_image(Image(42, "lonely.png", 1, Rigid3(np.eye(3), np.array([30.0, 0.0, 0.0])), np.zeros((0, 2))))
    with caplog.at_level(logging.WARNING):
        report = dense_reconstruct(sub, dense_scene.image_dir, tmp_path / "d",
                                   DenseConfig(num_workers=1, make_mesh=False, method="sweep",
                                               fusion=FusionOptions(min_consistent=1)))
    assert "lonely.png gets no depth map" in caplog.text
    assert list(report.skipped) == ["lonely.png"]
    assert sorted(report.depth_maps) == ["view_00.png", "view_01.png", "view_02.png"]
    assert not list((tmp_path / "d" / "depth_maps").glob("lonely*"))
    assert report.num_points > 1000


def test_workspace_without_a_sparse_model_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="not a photogram workspace"):
        densify_workspace(tmp_path / "nothing")
    Workspace(tmp_path / "ws").close()
    with pytest.raises(FileNotFoundError, match="no sparse model 0"):
        densify_workspace(tmp_path / "ws")
    run = subprocess.run([sys.executable, "-m", "photogram.cli", "dense", str(tmp_path / "ws"), "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1 and "no sparse model 0" in run.stderr


def test_mesh_command(tmp_path) -> None:
    from photogram.dense.fusion import FusedPoints, write_fused

    rng = np.random.default_rng(0)
    n = rng.normal(size=(5000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    ids = np.ones(5000, dtype=np.int64)
    fused = FusedPoints(n, np.full((5000, 3), 128, np.uint8), n.astype(np.float32), np.full(5000, 3, np.int32),
                        np.zeros(5000, np.float32), np.zeros(5000, np.float32), np.arange(5001), ids)
    write_fused(tmp_path / "fused.ply", fused)
    with warnings.catch_warnings():
        run = subprocess.run([sys.executable, "-m", "photogram.cli", "mesh", str(tmp_path / "fused.ply"), "--method",
                              "sdf", "--obj"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    mesh = read_ply(tmp_path / "meshed.ply")
    assert len(mesh["faces"]) > 1000 and (tmp_path / "meshed.obj").is_file()
    assert np.median(np.abs(np.linalg.norm(mesh["points"], axis=1) - 1.0)) < 0.02
