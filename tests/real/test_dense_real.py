"""Dense reconstruction on real data (issue 9): Middlebury Aloe (two-view stereo against ground-truth
disparity), Middlebury templeRing with its ground-truth cameras, Strecha fountain-P11 reconstructed by
photogram at reduced size (the session's shared workspace), then ``photogram dense``."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import time

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import shared_data_dir
from photogram.dense.mesh import MeshOptions
from photogram.dense.pipeline import DenseConfig, dense_reconstruct, write_pictures
from photogram.dense.stereo import StereoOptions, compute_disparity, disparity_errors, disparity_range_from_matches
from photogram.features.matching import match_descriptors
from photogram.features.sift import SiftOptions, extract_sift
from photogram.geometry.rigid import Rigid3
from photogram.geometry.triangulation import triangulate_points
from photogram.io.camera_files import read_middlebury_par
from photogram.io.ply import read_ply
from photogram.io.workspace import Workspace
from photogram.scene.reconstruction import Image, Reconstruction

pytestmark = pytest.mark.slow


def _dataset(name: str):
    folder = shared_data_dir() / name
    if not folder.is_dir():
        pytest.skip(f"real dataset {name} not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
    return folder


def test_aloe_two_view_stereo_beats_opencv_sgbm_defaults() -> None:
    root = _dataset("middlebury-aloe")
    left, right = cv2.imread(str(root / "aloeL.jpg")), cv2.imread(str(root / "aloeR.jpg"))
    truth = cv2.imread(str(root / "aloeGT.png"), cv2.IMREAD_GRAYSCALE).astype(np.float32)
    dmin, num = disparity_range_from_matches(left, right)
    ours = disparity_errors(compute_disparity(left, right, StereoOptions(min_disparity=dmin, num_disparities=num)),
                            truth)
    raw = cv2.StereoSGBM_create().compute(left, right).astype(np.float32) / 16.0
    raw[raw < 0] = np.nan
    sgbm = disparity_errors(raw, truth)
    print(f"\n  aloe: ours bad-2.0 {100 * ours['bad']:.2f} %, MAE {ours['mae']:.3f} px (density "
          f"{100 * ours['density']:.1f} %); SGBM defaults {100 * sgbm['bad']:.2f} %, {sgbm['mae']:.3f} px")
    assert ours["bad"] <= sgbm["bad"] and ours["mae"] <= sgbm["mae"]
    assert ours["bad"] < 0.16 and ours["mae"] < 4.0  # measured 13.5 %, 3.1 px


def _model_with_known_poses(folder, names, K, poses) -> Reconstruction:
    """Sparse points of SIFT matches between views i and i+1, i+2, triangulated with the known poses
    (2-view tracks kept under 1 px reprojection error): the depth ranges and view scores of the dense
    stage come from them."""
    h, w = cv2.imread(str(folder / names[0])).shape[:2]
    camera = Camera("PINHOLE", w, h, [K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    rec = Reconstruction()
    rec.add_camera(camera.copy(), 1)
    feats = [extract_sift(cv2.imread(str(folder / n)), SiftOptions(max_num_features=4000)) for n in names]
    for k, name in enumerate(names):
        rec.add_image(Image(k + 1, name, 1, poses[k], feats[k].xy))
    for a, b in itertools.chain(zip(range(len(names)), range(1, len(names)), strict=False),
                                zip(range(len(names)), range(2, len(names)), strict=False)):
        m = match_descriptors(feats[a].descriptors, feats[b].descriptors)
        pixels = np.stack([feats[a].xy[m[:, 0]], feats[b].xy[m[:, 1]]], axis=1)
        X = triangulate_points(camera, [poses[a], poses[b]], pixels, refine=False)
        errors = np.zeros(len(X))
        for v, pose in enumerate((poses[a], poses[b])):
            xc = pose.apply(np.nan_to_num(X))
            errors = np.maximum(errors, np.where(xc[:, 2] > 0, np.linalg.norm(camera.img_from_cam(xc) - pixels[:, v],
                                                                               axis=1), np.inf))
        used_a = set(np.flatnonzero(rec.images[a + 1].point3d_ids >= 0).tolist())
        used_b = set(np.flatnonzero(rec.images[b + 1].point3d_ids >= 0).tolist())
        for i in np.flatnonzero(np.isfinite(errors) & (errors < 1.0)):
            if m[i, 0] in used_a or m[i, 1] in used_b:
                continue
            used_a.add(m[i, 0])
            used_b.add(m[i, 1])
            rec.add_point3d(X[i], np.array([a + 1, b + 1]), m[i])
    return rec


def test_templering_with_ground_truth_cameras(tmp_path) -> None:
    folder = _dataset("middlebury-templeRing-subset") / "templeRing"
    par = read_middlebury_par(folder / "templeR_par.txt")
    names = sorted(n for n in par if (folder / n).is_file())[:10]
    K = par[names[0]][0]
    rec = _model_with_known_poses(folder, names, K, [Rigid3(par[n][1], par[n][2]) for n in names])
    start = time.perf_counter()
    report = dense_reconstruct(rec, folder, tmp_path / "dense", DenseConfig(max_image_size=640, num_workers=2,
                                                                            mesh=MeshOptions(method="sdf"),
                                                                            method="sweep"))
    seconds = time.perf_counter() - start
    ws = Workspace(tmp_path / "ws")
    pictures = write_pictures(report, rec, ws.reports_dir, prefix="templering")
    pts = report.fused.points
    # Middlebury's bounding box of the temple (its README), padded by 5 mm
    lo = np.array([-0.023121, -0.038009, -0.091940]) - 0.005
    hi = np.array([0.078626, 0.121636, -0.017395]) + 0.005
    inside = np.mean(np.all((pts >= lo) & (pts <= hi), axis=1))
    print(f"\n  templeRing ({len(names)} views, GT cameras): {len(rec.points3d)} sparse points; "
          + "; ".join(report.lines()) + f"; {100 * inside:.1f} % of the fused points in the GT box; {seconds:.1f} s")
    assert report.num_points > 20000
    # measured 90 %: the rest is the dark base the temple stands on. (The sweep, for time: PatchMatch, the default,
    # puts 216 803 points in the box against 198 451, and reconstructs more of the base too: 58 500 points about 3 cm
    # outside the box against 21 100, 79 % inside; 45 s against 15 s here.)
    assert inside > 0.85
    assert report.median_reprojection_px < 1.0
    assert report.num_faces > 1000
    assert set(pictures) == {"fused_png", "mesh_png"}


def test_fountain_reconstructed_then_dense(fountain_workspace, tmp_path) -> None:
    """`photogram reconstruct --dense` on fountain-P11. The sparse stages are the session's shared
    reconstruction (tests/conftest.py: 700 px, no intrinsics given); the run on a copy of it finds features
    and matching done (the uncalibrated route maps again, to the same bytes) and runs the dense and mesh
    stages. Changed for time: this test used to reconstruct at 600 px itself, with depth maps at 480 px
    (276k fused points, 0.44 px); depth maps are now at 400 px: 203k fused points, 0.42 px, 106k faces,
    against the same thresholds. The depth maps are the plane sweep's (``--dense-method sweep``): the
    default PatchMatch would add about two minutes here; it is measured on fountain at 1600 px by
    benchmarks/dense.py, and the default route is run end to end by tests/dense/test_dense_pipeline.py."""
    ws = fountain_workspace.copy(tmp_path / "ws")
    model_before = (ws / "sparse" / "0" / "points3D.bin").read_bytes()
    dense_options = ["--dense-size", "400", "--dense-method", "sweep", "--mesh-method", "sdf", "--quiet"]
    run = subprocess.run([sys.executable, "-m", "photogram.cli", "reconstruct", str(fountain_workspace.images), "-o",
                          str(ws), *fountain_workspace.options, "--dense", *dense_options], capture_output=True,
                         text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    print("\n  fountain-P11, reconstructed at 700 px, depth maps at 400 px:\n" + run.stdout)
    assert (ws / "sparse" / "0" / "points3D.bin").read_bytes() == model_before  # mapped again, the same bytes
    report = json.loads((ws / "reports" / "dense.json").read_text())
    assert report["num_points"] > 50000
    assert report["median_reprojection_px"] < 1.0
    mesh_report = json.loads((ws / "reports" / "mesh.json").read_text())
    assert mesh_report["num_faces"] > 1000  # the mesh stage's report
    texture = mesh_report["texture"]  # the mesh stage textures the mesh from the 11 undistorted views
    print(f"  texture: {texture}")
    assert "error" not in texture and texture["views"] == 11, texture
    assert texture["faces_textured"] > 0.8 * mesh_report["num_faces"]
    assert (ws / "dense" / "0" / "textured.glb").stat().st_size > 1000
    assert (ws / "dense" / "0" / "textured.png").is_file() and (ws / "dense" / "0" / "textured.obj").is_file()
    cloud = read_ply(ws / "dense" / "0" / "fused.ply")
    assert len(cloud["points"]) == report["num_points"] and "normals" in cloud
    for name in ("dense_fused.png", "dense_mesh.png"):
        assert (ws / "reports" / name).is_file()
    assert (ws / "dense" / "0" / "meshed.obj").is_file()
    # photogram dense on the same workspace finds every depth map done
    again = subprocess.run([sys.executable, "-m", "photogram.cli", "dense", str(ws), "--no-mesh", *dense_options],
                           capture_output=True, text=True, timeout=900)
    assert again.returncode == 0 and "(0 computed, 11 reused)" in again.stdout, again.stdout + again.stderr
