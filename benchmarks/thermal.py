"""Thermal reconstruction on Thermitage DUNR (issue 8): the preprocessing comparison, the main run with the
lab calibration, the uncalibrated route, and LIOP against SIFT on Oxford graf 1→2.

1. Preprocessing table: for each detection preprocessing (none / normalise / equalise / CLAHE / unsharp)
   one ``photogram reconstruct --thermal`` run with the lab calibration from the Metashape XML held
   fixed, at a reduced cost so that five runs fit on two cores (``--table-features`` 1536 SIFT
   features, sequential pairs within ``--table-window`` 7 images; 0 for exhaustive): features per image,
   verified pairs, registered images and points of the largest model, and its relative rotation error
   against the Metashape reference poses.
2. Main run (``--main``, CLAHE by default) with the command's defaults (8192 features, exhaustive
   pairs): relative rotation errors (all pairs, and pairs that share points), the surveyed control
   points P1–P6 triangulated with our cameras and checked leave-one-out after a Sim3 to the survey
   (metres), and the temperatures: per-point spread across views against the random-pixel spread,
   before and after removing the per-image drift of the raw counts.
3. Without the calibration: ``--intrinsics unknown`` (projective reconstruction, auto-calibration,
   self-calibrating BA) at the main run's cost (``--uncalibrated-cost table``: the table's), registered
   images (against the main run's), the focal length against the lab's 767.128 px, and its rotations.
4. LIOP vs SIFT descriptors on the same DoG keypoints of graf 1→2: recall and precision under the
   ground-truth homography (3 px).

Workspaces live under ``--work`` (default: a folder in the system temp dir) and are reused: a stage
whose configuration did not change is skipped, so a second run only redoes the mapping. The full first
run takes long on two cores (the main run's exhaustive matching of 990 pairs of ~4k features: 10–25 min).

Run: ``python benchmarks/thermal.py [--work DIR]``; the last line is
``RESULT registered=… rre_median_deg=… rre_median_deg_refined_camera=… gcp_checkpoint_rmse_m=…
uncalibrated_focal_error_pct=…`` (``rre_median_deg``: the lab camera held fixed; ``…_refined_camera``:
refined from it in the adjustments, principal point included, observations above 1.5 px dropped).
"""

from __future__ import annotations

import argparse
import itertools
import shutil
import sqlite3
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from photogram.datasets.strecha import shared_data_dir

LAB_FOCAL = 767.12843123113532
METHODS = ("none", "normalise", "equalise", "clahe", "unsharp")


def _paths():
    root = shared_data_dir() / "thermitage-DUNR-TIR"
    return (root / "Datasets" / "TIR" / "RadTIFF", root / "Camera Calibration" / "DUNR-GeoCamCal-TIR.xml",
            root / "Geometric Control" / "DUNR-ImgCoords-TIR.xml")


def _reconstruct(images: Path, workspace: Path, cli_args: list[str]):
    """The stages of ``photogram reconstruct IMAGES -o WORKSPACE <cli_args>`` (same configs, so a
    workspace made by the command is reused), returning (models, mapping report, seconds per stage)."""
    from photogram.cli import build_parser
    from photogram.commands.pipeline_options import config_from_args
    from photogram.io.workspace import Workspace
    from photogram.pipeline import reconstruct

    args = build_parser().parse_args(["reconstruct", str(images), "-o", str(workspace), *cli_args])
    config = config_from_args(args).override({"report": False})
    with Workspace(workspace) as ws:
        result = reconstruct(images, ws, config)
        models, report, seconds = result.models, result.mapping, result.seconds
        db = ws.db
        counts = [db.num_keypoints(i) for i in db.image_ids()]
        from photogram.scene.two_view_geometry import TwoViewConfiguration

        verified = sum(1 for g in db.all_two_view_geometries().values()
                       if g.config not in (TwoViewConfiguration.UNDEFINED, TwoViewConfiguration.DEGENERATE))
    return models, report, seconds, float(np.mean(counts)) if counts else 0.0, verified


def _largest(models):
    return max(models, key=lambda m: len(m.registered_image_ids())) if models else None


def _covisible_rre(rec, truth) -> float:
    """Median relative rotation error over the pairs that share at least 20 points."""
    from photogram.evaluation import _truth_by_image_name
    from photogram.geometry.rotation import relative_rotation_error_deg

    names = {im.name: i for i, im in rec.images.items() if im.registered}
    truth = _truth_by_image_name(names, truth)
    shared: dict[tuple[int, int], int] = {}
    for point in rec.points3d.values():
        for a, b in itertools.combinations(sorted(set(point.image_ids.tolist())), 2):
            shared[(a, b)] = shared.get((a, b), 0) + 1
    errors = []
    for (a, b), count in shared.items():
        na, nb = rec.images[a].name, rec.images[b].name
        if count >= 20 and na in truth and nb in truth:
            pa, pb = rec.images[a].cam_from_world, rec.images[b].cam_from_world
            ga, gb = truth[na].cam_from_world, truth[nb].cam_from_world
            errors.append(relative_rotation_error_deg((pb * pa.inverse()).rotation, (gb * ga.inverse()).rotation))
    return float(np.median(errors)) if errors else float("nan")


def _liop_vs_sift() -> dict | None:
    from photogram.features.liop import describe_liop
    from photogram.features.matching import MatchingOptions, match_descriptors
    from photogram.features.recall import matching_recall
    from photogram.features.sift import SiftOptions, extract_sift, to_gray_uint8
    from photogram.io.images import read_image

    folder = shared_data_dir() / "oxford-affine-graf-boat" / "graf"
    if not (folder / "H1to2p").is_file():
        return None
    shift = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])
    H = shift @ np.loadtxt(folder / "H1to2p") @ np.linalg.inv(shift)
    img1, img2 = read_image(folder / "img1.ppm"), read_image(folder / "img2.ppm")
    options = SiftOptions(max_image_size=0, max_num_features=3000)
    f1, f2 = extract_sift(img1, options), extract_sift(img2, options)
    out = {}
    start = time.perf_counter()
    d1, d2 = describe_liop(to_gray_uint8(img1), f1.keypoints), describe_liop(to_gray_uint8(img2), f2.keypoints)
    liop_seconds = time.perf_counter() - start
    for ratio in (0.8, 1.0):
        opts = MatchingOptions(ratio=ratio, max_distance=2.0)
        out[("SIFT", ratio)] = matching_recall(f1.xy, f2.xy, match_descriptors(f1.descriptors, f2.descriptors, opts), H)
        out[("LIOP", ratio)] = matching_recall(f1.xy, f2.xy, match_descriptors(d1, d2, opts), H)
    out["liop_seconds"] = liop_seconds
    out["keypoints"] = (len(f1), len(f2))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--work", default=str(Path(tempfile.gettempdir()) / "photogram-bench-thermal"),
                        help="workspace root (reused between runs)")
    parser.add_argument("--methods", default=",".join(METHODS), help="preprocessings of the comparison table")
    parser.add_argument("--main", default="clahe", help="the preprocessing of the main run")
    parser.add_argument("--workers", type=int, default=0, help="processes (0: one per core)")
    parser.add_argument("--table-features", type=int, default=1536, help="SIFT features per image in the table runs")
    parser.add_argument("--table-window", type=int, default=7,
                        help="sequential pairs within this many images in the table runs (0: exhaustive)")
    parser.add_argument("--uncalibrated-cost", choices=("main", "table"), default="main",
                        help="features and pairs of the uncalibrated run: the main run's (default) or the table's")
    parser.add_argument("--refined-filter", type=float, default=1.5,
                        help="the refined-camera run's --max-reproj-error (px)")
    parser.add_argument("--skip-uncalibrated", action="store_true")
    args = parser.parse_args()
    images, camera, cameras_xml = _paths()
    if not images.is_dir():
        print(f"benchmarks/thermal.py: Thermitage data not found under {images.parent.parent.parent}")
        return 1
    from photogram.evaluation import control_point_errors, evaluate, read_ground_truth
    from photogram.io.metashape import read_metashape_cameras
    from photogram.io.workspace import Workspace
    from photogram.thermal.preprocess import PreprocessOptions
    from photogram.thermal.stage import compute_thermal_products

    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    truth = read_ground_truth(f"metashape:{cameras_xml}")
    doc = read_metashape_cameras(cameras_xml)
    common = ["--camera", str(camera), "--workers", str(args.workers), "--quiet", "--no-report"]
    methods = [m for m in args.methods.split(",") if m]
    cheap = ["--max-features", str(args.table_features)]
    if args.table_window:
        cheap += ["--pairs", "sequential", "--window", str(args.table_window)]
    rows = {}
    for method in [*methods, "main"]:
        flags = ([*common, "--thermal-preprocess", args.main] if method == "main" else
                 [*common, *cheap, "--thermal-preprocess", method])
        models, _, seconds, features, verified = _reconstruct(images, work / method, flags)
        rec = _largest(models)
        ev = evaluate(rec, truth) if rec is not None and len(rec.registered_image_ids()) >= 3 else None
        rows[method] = {"models": models, "rec": rec, "ev": ev, "seconds": seconds, "features": features,
                        "verified": verified}
    pairs = f"sequential pairs within {args.table_window}" if args.table_window else "exhaustive pairs"
    print(f"Thermitage DUNR, 45 radiometric TIFFs (640x512, raw counts), lab calibration fixed; table: "
          f"{args.table_features} SIFT features, {pairs}; main: {args.main}, 8192 features, exhaustive pairs")
    print(f"  {'preprocessing':13s} {'features/img':>12s} {'verified pairs':>14s} {'registered':>10s} {'points':>7s} "
          f"{'models':>6s} {'RRE median':>10s}   time (features / matching / mapping)")
    for method, r in rows.items():
        rec, ev, t = r["rec"], r["ev"], r["seconds"]
        reg = len(rec.registered_image_ids()) if rec is not None else 0
        pts = len(rec.points3d) if rec is not None else 0
        rre = f"{ev.relative_rotation_error_median_deg:.3f} deg" if ev else "-"
        print(f"  {method:13s} {r['features']:12.0f} {r['verified']:14d} {reg:>7d}/45 {pts:7d} {len(r['models']):6d} "
              f"{rre:>10s}   {t['features']:.0f} / {t['matching']:.0f} / {t['mapping']:.0f} s")

    main = rows["main"]
    rec, ev = main["rec"], main["ev"]
    registered = len(rec.registered_image_ids())
    print(f"\nmain run ({args.main}): {registered}/45 images in the largest of {len(main['models'])} model(s), "
          f"{len(rec.points3d)} points, mean reprojection error {rec.mean_reprojection_error():.3f} px")
    print(f"  relative rotation error vs the Metashape reference: median {ev.relative_rotation_error_median_deg:.3f} "
          f"deg (all {registered * (registered - 1) // 2} pairs), {_covisible_rre(rec, truth):.3f} deg over the pairs "
          f"sharing >= 20 points; max {ev.relative_rotation_error_max_deg:.2f} deg")
    check = control_point_errors(rec, {k: m.reference for k, m in doc.markers.items()},
                                 {k: m.measurements for k, m in doc.markers.items()})
    print("  surveyed control points, triangulated with our cameras, leave-one-out after a Sim3 to the survey:")
    print(check.table())
    with Workspace(work / "main") as ws:
        _, thermal = compute_thermal_products(ws, images, main["models"], preprocess=PreprocessOptions(args.main))
    t0 = thermal["models"][0]
    sanity, drift = t0["sanity"], t0["image_offsets"]
    print(f"  temperatures [{thermal['unit']}] of {t0['points_with_samples']} points: spread across views (std) "
          f"median {t0['spread']['std']['median']:.2f}, at random pixels {sanity['median_random_pixel_spread']:.2f} "
          f"({'passed' if sanity['passed'] else 'FAILED'}); per-image offsets of the raw counts "
          f"{drift['offset_range'][0]:.0f} .. {drift['offset_range'][1]:.0f}, spread after removing them "
          f"{drift['spread_std_after']['median']:.2f} (random pixels "
          f"{(sanity.get('offset_corrected') or {}).get('median_random_pixel_spread', float('nan')):.2f}); best pair "
          f"r = {t0['view_vs_view']['correlation']:.3f}")

    # the lab calibration as the starting point, refined with the poses, and a tighter observation filter:
    # the same database (features and matches are reused), only the mapping is redone
    refined_flags = ["--refine-intrinsics", "--refine-principal-point", "--max-reproj-error", str(args.refined_filter)]
    refined_dir = work / "main-refined"
    if not (refined_dir / "database.db").is_file():
        refined_dir.mkdir(parents=True, exist_ok=True)
        source = sqlite3.connect(work / "main" / "database.db")  # a consistent copy of the WAL-mode database
        source.execute("VACUUM INTO ?", (str(refined_dir / "database.db"),))
        source.close()
        shutil.copy(work / "main" / "stages.json", refined_dir / "stages.json")
    models_r, _, seconds_r, _, _ = _reconstruct(images, refined_dir,
                                                [*common, "--thermal-preprocess", args.main, *refined_flags])
    rec_r = _largest(models_r)
    ev_r = evaluate(rec_r, truth)
    cam_r = rec_r.cameras[rec_r.images[rec_r.registered_image_ids()[0]].camera_id]
    print(f"\nmain run, the lab camera refined ({' '.join(refined_flags)}): "
          f"{len(rec_r.registered_image_ids())}/45, {len(rec_r.points3d)} points, "
          f"{rec_r.mean_reprojection_error():.3f} px; RRE median "
          f"{ev_r.relative_rotation_error_median_deg:.3f} deg (all pairs), "
          f"{_covisible_rre(rec_r, truth):.3f} deg (pairs sharing >= 20 points); f {cam_r.focal_length:.2f} px, "
          f"principal point ({cam_r.principal_point[0]:.1f}, {cam_r.principal_point[1]:.1f}); "
          f"{seconds_r['mapping']:.0f} s mapping")

    focal_error = float("nan")
    if not args.skip_uncalibrated:
        cost = cheap if args.uncalibrated_cost == "table" else []
        models, report, seconds, _, _ = _reconstruct(images, work / f"uncalibrated-{args.uncalibrated_cost}",
                                                     ["--workers", str(args.workers), "--quiet", "--no-report", *cost,
                                                      "--thermal-preprocess", args.main, "--intrinsics", "unknown"])
        best = _largest(models)
        if best is None:
            print("\nuncalibrated route: no model")
        else:
            camera_u = best.cameras[best.images[best.registered_image_ids()[0]].camera_id]
            focal_error = 100.0 * (camera_u.focal_length - LAB_FOCAL) / LAB_FOCAL
            same = len(set(best.registered_image_ids()) & set(rec.registered_image_ids()))
            ev_u = evaluate(best, truth)
            print(f"\nuncalibrated route (--intrinsics unknown, {args.uncalibrated_cost} cost): "
                  f"{len(best.registered_image_ids())}/45 registered "
                  f"({same} of the main run's), focal {camera_u.focal_length:.2f} px = {focal_error:+.2f} % of "
                  f"the lab's {LAB_FOCAL:.3f} px (Metashape's adjusted f: 773.733 px); RRE median "
                  f"{ev_u.relative_rotation_error_median_deg:.3f} deg; {seconds['mapping']:.0f} s mapping")
            for line in getattr(report, "lines", list)():
                print("  " + line)

    liop = _liop_vs_sift()
    if liop is not None:
        print(f"\nOxford graf 1->2, the same {liop['keypoints'][0]}/{liop['keypoints'][1]} DoG keypoints, mutual "
              f"nearest neighbours, correct within 3 px of the ground-truth homography (LIOP described in "
              f"{liop['liop_seconds']:.1f} s):")
        for ratio in (0.8, 1.0):
            for name in ("SIFT", "LIOP"):
                m = liop[(name, ratio)]
                print(f"  {name} ratio {ratio}: recall {m.recall:.3f}, precision {m.precision:.3f} ({m.correct} "
                      f"correct of {m.matches} matches, {m.correspondences} correspondences)")
    print(f"RESULT registered={registered}/45 rre_median_deg={ev.relative_rotation_error_median_deg:.3f} "
          f"rre_median_deg_refined_camera={ev_r.relative_rotation_error_median_deg:.3f} "
          f"gcp_checkpoint_rmse_m={check.loo_rmse:.4f} uncalibrated_focal_error_pct={focal_error:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
