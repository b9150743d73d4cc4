"""Ground control points inside bundle adjustment (photogram.ba.control_points) on a seeded synthetic
block with known truth: a model bent away from the truth (and in an arbitrary similarity frame) is
pulled onto it by the control points, check points held out get small errors where the Sim3 of the
old method leaves large ones; fixed points stay fixed; fewer than 3 control points fall back to the
Sim3 with a clear warning; bad input is named; the pipeline stage and the CLI options."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from photogram.ba.control_points import ControlPointOptions, adjust_with_control_points, fixes_gauge
from photogram.ba.problem import BundleProblem
from photogram.ba.solver import BundleOptions, bundle_adjust
from photogram.camera import Camera
from photogram.evaluation import control_point_errors
from photogram.geometry.rigid import Rigid3, Sim3
from photogram.geometry.rotation import so3_exp
from photogram.georef import GroundControl, camera_centres, read_gcp_file, transform_reconstruction
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.synthetic import default_camera, random_multi_view_scene

CAMERA = Camera("SIMPLE_RADIAL", 640, 480, [800.0, 320.0, 240.0, 0.0])
GCP_XY = np.array([[-28.0, -8.0], [-12.0, 7.0], [6.0, -9.0], [26.0, 6.0], [-20.0, 9.0], [0.0, -1.0],
                   [14.0, 9.0], [30.0, -7.0]])


def _terrain(xy: np.ndarray) -> np.ndarray:
    return 1.5 * np.sin(xy[:, 0] / 13.0) + np.cos(xy[:, 1] / 9.0)


def _nadir(centre: np.ndarray, jitter: np.ndarray) -> Rigid3:
    R = so3_exp(jitter) @ np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    return Rigid3(R, -R @ centre)


def _block(seed: int = 0, noise_px: float = 0.3):
    """(truth Reconstruction, GroundControl of the 8 markers G0..G7): three strips of 9 nadir images
    at 30 m over a rolling ground (x along the strips, metres), tie points observed where they project."""
    rng = np.random.default_rng(seed)
    centres = np.array([[8.0 * c - 32.0, 10.0 * r - 10.0, 30.0] for r in range(3) for c in range(9)])
    poses = [_nadir(c, rng.normal(0, 0.01, 3)) for c in centres]
    xy = rng.uniform([-45, -22], [45, 22], size=(1500, 2))
    points = np.column_stack([xy, _terrain(xy)])
    rec = Reconstruction()
    rec.add_camera(CAMERA.copy(), 1)
    observed: list[list[tuple[int, int]]] = [[] for _ in range(len(points))]
    gcp_xyz = np.column_stack([GCP_XY, _terrain(GCP_XY)])
    measurements: dict[str, dict[str, np.ndarray]] = {f"G{k}": {} for k in range(len(gcp_xyz))}
    for k, pose in enumerate(poses):
        uv = CAMERA.img_from_cam(pose.apply(points))
        inside = np.flatnonzero((uv[:, 0] > 1) & (uv[:, 0] < 639) & (uv[:, 1] > 1) & (uv[:, 1] < 479))
        name = f"img{k:02d}.jpg"
        rec.add_image(Image(k + 1, name, 1, pose, uv[inside] + rng.normal(0, noise_px, (len(inside), 2))))
        for j, p in enumerate(inside):
            observed[p].append((k + 1, j))
        g = CAMERA.img_from_cam(pose.apply(gcp_xyz))
        for m in np.flatnonzero((g[:, 0] > 5) & (g[:, 0] < 635) & (g[:, 1] > 5) & (g[:, 1] < 475)):
            measurements[f"G{m}"][name[:-4] if k % 2 else name] = g[m] + rng.normal(0, noise_px, 2)  # name or stem
    for p, obs in enumerate(observed):
        if len(obs) >= 2:
            rec.add_point3d(points[p], np.array([o[0] for o in obs]), np.array([o[1] for o in obs]))
    survey = gcp_xyz + rng.normal(0, 0.002, gcp_xyz.shape)
    return rec, GroundControl({f"G{k}": survey[k] for k in range(len(survey))}, measurements, "LOCAL")


def _bent(truth: Reconstruction, seed: int = 1, bow: float = 1.5) -> Reconstruction:
    """The truth bent along the strips (z += bow·(x/32)², points and camera centres; rotations kept),
    with noise on the points, then put in an arbitrary similarity frame: what an SfM run drifting in
    one direction gives. The images' keypoints are still the truth's projections."""
    rng = np.random.default_rng(seed)
    out = copy.deepcopy(truth)

    def bend(x: np.ndarray) -> np.ndarray:
        return x + np.column_stack([np.zeros(len(x)), np.zeros(len(x)), bow * (x[:, 0] / 32.0) ** 2])

    for image in out.images.values():
        c = bend(image.cam_from_world.projection_center()[None])[0]
        image.cam_from_world = Rigid3(image.cam_from_world.rotation, -image.cam_from_world.rotation @ c)
    for point in out.points3d.values():
        point.xyz = bend(point.xyz[None])[0] + rng.normal(0, 0.05, 3)
    transform_reconstruction(out, Sim3(0.031, so3_exp(np.array([0.3, -1.1, 2.2])), np.array([4.0, -2.0, 7.0])))
    return out


@pytest.fixture(scope="module")
def scene():
    truth, gcps = _block()
    return truth, gcps, _bent(truth)


def test_control_points_pull_a_bent_model_onto_the_truth(scene) -> None:
    truth, gcps, bent = scene
    checks = ("G1", "G5", "G7")
    # the old method: triangulate in the bent model, Sim3 onto the control points, check the others
    old = control_point_errors(bent, gcps.references, gcps.measurements)
    old_check = np.sqrt(np.mean(old.loo_norm[[old.labels.index(c) for c in checks]] ** 2))
    rec = copy.deepcopy(bent)
    report = adjust_with_control_points(rec, gcps, ControlPointOptions(checkpoints=checks, leave_one_out=True))
    assert report.adjusted and report.method.startswith("control points in bundle adjustment (5 weighted")
    assert report.labels == [f"G{k}" for k in range(8)] and not report.warnings
    assert [report.roles[report.labels.index(c)] for c in checks] == ["check"] * 3
    axes, total = report.rmse("check")
    assert old_check > 0.25  # the bend is left in by a Sim3 (metres)
    assert total < 0.1 and total < 0.25 * old_check and np.all(axes < 0.08), report.table()
    assert report.rmse("control")[1] < 0.03
    # the cameras are back where they were, in the survey frame
    ids = sorted(truth.images)
    centre_error = np.linalg.norm(camera_centres(rec, ids) - camera_centres(truth, ids), axis=1)
    assert np.sqrt(np.mean(centre_error ** 2)) < 0.2  # (the bend: 1.5 m)
    assert np.all(report.reprojection_error_px < 1.0)
    # leave-one-out over the 5 control points, each from the bent model: small too; the Sim3 figures large
    assert sorted(report.leave_one_out) == ["G0", "G2", "G3", "G4", "G6"]
    assert report.leave_one_out_rmse()[1] < 0.1 < 0.25 < report.leave_one_out_rmse(sim3=True)[1]
    doc = report.to_dict()
    assert doc["check_points"] == 3 and doc["check_rmse_m"] == pytest.approx(total)
    assert {"label", "role", "views", "dx_m", "dy_m", "dz_m", "norm_m"} <= set(doc["points"][0])
    json.dumps(doc)  # a JSON report section


def test_fixed_control_points_stay_fixed(scene) -> None:
    _, gcps, bent = scene
    rec = copy.deepcopy(bent)
    report = adjust_with_control_points(rec, gcps, ControlPointOptions(fixed=True, checkpoints=("G1", "G5")))
    assert report.adjusted and "6 fixed" in report.method
    control = np.array([r == "control" for r in report.roles])
    np.testing.assert_array_equal(report.residual_m[control], 0.0)  # adjusted position == survey, exactly
    assert report.rmse("check")[1] < 0.06


def test_fewer_than_three_control_points_fall_back_to_the_sim3(scene, caplog) -> None:
    truth, gcps, bent = scene
    rec = copy.deepcopy(bent)
    report = adjust_with_control_points(rec, gcps, ControlPointOptions(checkpoints=tuple(f"G{k}" for k in range(2, 8))))
    assert not report.adjusted and report.method.startswith("Sim3 to control and check points (fallback")
    assert any("at least 3 non-collinear control points" in w and "got 2 (G0, G1)" in w for w in report.warnings)
    assert "at least 3 non-collinear" in caplog.text
    assert set(report.roles) == {"sim3"} and len(report.labels) == 8
    # the model is still brought into the survey frame (metres), bend and all
    ids = sorted(truth.images)
    err = np.linalg.norm(camera_centres(rec, ids) - camera_centres(truth, ids), axis=1)
    assert np.median(err) < 2.0
    # not even a Sim3: two usable points in all
    two = GroundControl({k: gcps.references[k] for k in ("G0", "G1")},
                        {k: gcps.measurements[k] for k in ("G0", "G1")})
    untouched = copy.deepcopy(bent)
    report = adjust_with_control_points(untouched, two)
    assert report.method.startswith("not georeferenced") and report.world_from_model is None
    np.testing.assert_array_equal(camera_centres(untouched, ids), camera_centres(bent, ids))


def test_gauge_needs_three_points_off_one_line() -> None:
    line = np.array([[0.0, 0, 0], [1, 1, 0], [2, 2, 0], [3, 3.001, 0]])
    options = ControlPointOptions()
    assert not fixes_gauge(line[:2], options) and not fixes_gauge(line, options)
    assert fixes_gauge(np.vstack([line, [0.0, 3.0, 0.5]]), options)
    assert fixes_gauge(line, ControlPointOptions(fixed=True))  # 1 mm off the line is enough when fixed


def test_bad_measurements_are_named(scene) -> None:
    _, gcps, bent = scene
    refs = dict(gcps.references)
    meas = {k: dict(v) for k, v in gcps.measurements.items()}
    meas["G0"]["nowhere.jpg"] = np.array([10.0, 10.0])
    refs["LONE"] = np.array([0.0, 0.0, 0.0])
    meas["LONE"] = {"img00.jpg": np.array([100.0, 100.0])}
    report = adjust_with_control_points(copy.deepcopy(bent), GroundControl(refs, meas),
                                        ControlPointOptions(checkpoints=("G1", "NOPE")))
    assert report.adjusted
    assert "control point G0: image nowhere.jpg is not an image of the model; its measurement is not used" \
        in report.warnings
    assert report.skipped["LONE"] == "measured in 1 registered image(s); 2 needed"
    assert any(w.startswith("check point NOPE is not in the GCP file") for w in report.warnings)
    assert "LONE" not in report.labels


def test_malformed_gcp_file_names_file_and_line(tmp_path) -> None:
    path = tmp_path / "gcp_list.txt"
    path.write_text("EPSG:32632\n1 2 3 10 20 a.jpg P1\n1 2 x 10 20 b.jpg P1\n")
    with pytest.raises(ValueError, match=r"gcp_list\.txt:3: non-numeric"):
        read_gcp_file(path)
    path.write_text("EPSG:32632\n1 2 3 10 20 a.jpg P1\n1 2 3 10\n")
    with pytest.raises(ValueError, match=r"gcp_list\.txt:3: expected 'X Y Z px py image \[name\]'"):
        read_gcp_file(path)


def test_point_priors_in_every_linear_solver() -> None:
    """A position prior on a point: the dense, sparse and iterative Schur solvers agree, and a tight
    prior holds the point where a loose one lets the observations decide."""
    rng = np.random.default_rng(4)
    scene = random_multi_view_scene(rng, 5, 120, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.3)

    def solve(solver: str, sigma: float) -> BundleProblem:
        problem = BundleProblem([scene.camera], np.zeros(5, dtype=np.int64),
                                np.array([p.rotation for p in scene.cams_from_world]),
                                np.array([p.translation for p in scene.cams_from_world]),
                                scene.points3d + rng.normal(0, 0.02, scene.points3d.shape), scene.image_index,
                                scene.point_index, scene.observations,
                                observation_sigma=np.full(len(scene.observations), 0.5))
        problem.fixed_intrinsics = [{"focal", "principal_point", "extra"}]
        target = scene.points3d[:4] + 0.05
        problem.add_point_priors(np.arange(4), target, np.eye(3) * sigma ** 2)
        problem.fixed_pose[0] = True
        problem.fixed_pose[1, 3] = True
        bundle_adjust(problem, BundleOptions(linear_solver=solver, max_iterations=30))
        return problem

    dense = solve("dense_schur", 1e-4)
    for solver in ("sparse_schur", "iterative_schur"):
        np.testing.assert_allclose(solve(solver, 1e-4).points, dense.points, atol=2e-4)
    np.testing.assert_allclose(dense.points[:4], scene.points3d[:4] + 0.05, atol=1e-3)  # held by the prior
    loose = solve("dense_schur", 10.0)
    assert np.max(np.abs(loose.points[:4] - (scene.points3d[:4] + 0.05))) > 0.02  # the observations decide


def test_pipeline_stage_and_cli_options(scene, tmp_path) -> None:
    """run_georeferencing with a GCP file: the model moved into the survey frame and adjusted, the
    reports written, the mapping's model kept; another run with other check points starts from it."""
    from photogram.cli import build_parser
    from photogram.commands.pipeline_options import config_from_args
    from photogram.config import PipelineConfig
    from photogram.io.colmap_model import read_model, write_model
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_georeferencing, write_sparse_models

    truth, gcps, bent = scene
    lines = ["LOCAL"] + [f"{x:.4f} {y:.4f} {z:.4f} {uv[0]:.3f} {uv[1]:.3f} {name} {label}"
                         for label, (x, y, z) in gcps.references.items()
                         for name, uv in gcps.measurements[label].items()]
    gcp_file = tmp_path / "gcp_list.txt"
    gcp_file.write_text("\n".join(lines) + "\n")
    args = build_parser().parse_args(["map", str(tmp_path / "ws"), "--gcp", str(gcp_file), "--gcp-sigma", "0.02,0.04",
                                      "--checkpoints", "G1,G5", "--gcp-pixel-sigma", "0.5", "--gcp-leave-one-out",
                                      "--gcp-refine-intrinsics", "fixed"])
    config = config_from_args(args)
    cp = config.georeferencing.control_points
    assert config.georeferencing.gcp_file == str(gcp_file.resolve())
    assert (cp.sigma_m, cp.checkpoints, cp.pixel_sigma, cp.leave_one_out, cp.refine_intrinsics, cp.fixed) == (
        (0.02, 0.02, 0.04), ("G1", "G5"), 0.5, True, "fixed", False)
    assert config_from_args(build_parser().parse_args(["map", "ws", "--gcp-fixed"])).georeferencing.control_points.fixed
    with Workspace(tmp_path / "ws") as ws:
        write_sparse_models(ws, [copy.deepcopy(bent)], "mapping")
        report = run_georeferencing(ws, config)
        assert report.processed == 1 and report.summary["check_points"] == 2
        assert report.summary["check_rmse_m"] < 0.06 and "leave_one_out_rmse_m" in report.summary
        section = json.loads((ws.reports_dir / "gcp.json").read_text())
        assert section["title"] == "Ground control points" and len(section["points"]) == 8
        geo = json.loads((ws.sparse_dir(0) / "georeference.json").read_text())
        assert geo["control_points"]["check_rmse_m"] == pytest.approx(report.summary["check_rmse_m"])
        np.testing.assert_allclose(camera_centres(read_model(ws.sparse_dir(0)), sorted(truth.images)),
                                   camera_centres(truth, sorted(truth.images)), atol=0.15)
        mapped = read_model(ws.root / "gcp" / "mapped" / "0")  # the mapping's model, kept
        np.testing.assert_allclose(camera_centres(mapped, sorted(truth.images)),
                                   camera_centres(bent, sorted(truth.images)), atol=1e-9)
        assert run_georeferencing(ws, config).skipped == 1  # the same file, settings and models
        # other check points: from the mapping's model again, as a direct adjustment of it gives
        other = config.override({"georeferencing.control_points.checkpoints": ["G3"],
                                 "georeferencing.control_points.leave_one_out": False})
        again = run_georeferencing(ws, other)
        direct = adjust_with_control_points(read_model(ws.root / "gcp" / "mapped" / "0"), read_gcp_file(gcp_file),
                                            other.georeferencing.control_points, refine_focal=True, refine_extra=True)
        assert again.summary["check_rmse_m"] == pytest.approx(direct.rmse("check")[1], abs=1e-6)
    from photogram.report import write_report

    page = write_report(tmp_path / "ws", tmp_path / "report.html").read_text()
    assert "<h2>Ground control points</h2>" in page and "<th>label</th><th>role</th><th>dx_m</th>" in page
    # a malformed file is refused before anything changes
    bad = tmp_path / "bad.txt"
    bad.write_text("LOCAL\n1 2 3 4\n")
    write_model(bent, tmp_path / "ws2" / "sparse" / "0")
    with Workspace(tmp_path / "ws2") as ws, pytest.raises(ValueError, match=r"bad\.txt:2"):
        run_georeferencing(ws, PipelineConfig().override({"georeferencing.gcp_file": str(bad)}))
