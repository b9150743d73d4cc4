"""Ground control points inside bundle adjustment on Thermitage DUNR (issue 21 part 3), through the CLI.

45 radiometric TIFFs of a brick façade (640x512) with the lab calibration (``--camera``, the Metashape
calibration XML) and the surveyed markers P1–P6 with their image measurements (the Metashape cameras
XML, ``--gcp``); see ``../shared/data/thermitage-DUNR-TIR/SOURCE.md``. One workspace, made by

    photogram reconstruct TIFFS -o WORK/ws --camera CAL.xml --thermal-preprocess clahe \\
        --gcp MARKERS.xml --gcp-leave-one-out --gcp-sigma 0.003 --gcp-pixel-sigma 0.5 \\
        --gcp-refine-intrinsics refine

(the thermal benchmark's main run: 8192 SIFT features, exhaustive pairs), then ``photogram map WS --gcp
…`` with the other settings of the table (the mapping is reused; each adjustment starts from the
mapping's model, kept in ``WS/gcp/mapped/0``). The main row's weights are the data set's own stated
accuracies, not tuned: 3 mm for the total-station survey (``DUNR-GeomControl.csv``, "Accuracy 0.003 m")
and 0.5 px for the marker measurements (the Metashape project's ``accuracy_projections``); the
intrinsics are refined with the control points, as Metashape's "Optimize cameras" does. The other rows:
photogram's defaults (0.01/0.01/0.02 m, 1 px), the same weights with the lab camera held fixed, and
Metashape's own split (P1, P3, P5 control; P2, P4, P6 check, the markers it disabled).

Per row: the leave-one-out check-point RMSE (each control point held out of its own adjustment,
triangulated with the adjusted cameras; metres), the same figure of the old method (the mapping's
model, triangulate then Sim3 of the other points: ``georef.georegister_to_gcps``), the check-point RMSE
of a fixed split, and the median relative rotation error against the Metashape reference poses
before (the mapping's model) and after the adjustment. The reference itself reprojects the surveyed
markers to 3.2 px median (its camera has f only, no principal point offset or distortion), so it
bounds how closely any better-fitting model can agree with it.

Run: ``python benchmarks/gcp_dunr.py [--work DIR]`` (a kept workspace is reused: a second run only
redoes the adjustments). ``run(work)`` is what ``benchmarks/aerial_real.py`` calls. Last line:
``RESULT gcp_check_rmse_m=… dunr_rre_deg=…`` (the main row).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from photogram.datasets.strecha import shared_data_dir

DATASET = "thermitage-DUNR-TIR"
STATED = ["--gcp-sigma", "0.003", "--gcp-pixel-sigma", "0.5"]  # the survey's and the marker measurements' accuracy
MAIN = "stated accuracies, intrinsics refined"
VARIANTS = {  # row -> the control-point options of `photogram map WS --gcp FILE ...`
    MAIN: [*STATED, "--gcp-refine-intrinsics", "refine", "--gcp-leave-one-out"],
    "defaults (0.01/0.02 m, 1 px), lab camera": ["--gcp-sigma", "0.01,0.02", "--gcp-pixel-sigma", "1",
                                                 "--gcp-refine-intrinsics", "mapping", "--gcp-leave-one-out"],
    "stated accuracies, lab camera": [*STATED, "--gcp-refine-intrinsics", "mapping", "--gcp-leave-one-out"],
    "Metashape split P1,P3,P5 / P2,P4,P6": [*STATED, "--gcp-refine-intrinsics", "refine", "--checkpoints",
                                            "P2,P4,P6", "--no-gcp-leave-one-out"],
}


def _paths() -> tuple[Path, Path, Path]:
    root = shared_data_dir() / DATASET
    return (root / "Datasets" / "TIR" / "RadTIFF", root / "Camera Calibration" / "DUNR-GeoCamCal-TIR.xml",
            root / "Geometric Control" / "DUNR-ImgCoords-TIR.xml")


def _cli(*args: str) -> float:
    """Run ``photogram ARGS`` in a child process (as a user does); returns its seconds."""
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "photogram.cli", *args], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"photogram {args[0]} failed ({proc.returncode}):\n{(proc.stdout + proc.stderr)[-3000:]}")
    return time.perf_counter() - start


def _figures(ws: Path, truth) -> dict:
    """The control-point report and the rotation errors of the workspace's model 0, before and after."""
    from photogram.evaluation import evaluate
    from photogram.io.colmap_model import read_model

    section = json.loads((ws / "reports" / "gcp.json").read_text())
    after = evaluate(read_model(ws / "sparse" / "0"), truth)
    before = evaluate(read_model(ws / "gcp" / "mapped" / "0"), truth)
    return {"method": section["method"], "loo_rmse_m": section.get("leave_one_out_rmse_m", math.nan),
            "sim3_loo_rmse_m": section.get("sim3_leave_one_out_rmse_m", math.nan),
            "check_rmse_m": section.get("check_rmse_m", math.nan), "control_rmse_m": section.get("control_rmse_m"),
            "rre_before_deg": before.relative_rotation_error_median_deg,
            "rre_after_deg": after.relative_rotation_error_median_deg,
            "registered": after.num_evaluated, "points": section["points"],
            "leave_one_out": section.get("leave_one_out", [])}


def reference_marker_rmse(markers: Path) -> float:
    """RMSE (metres) of the markers triangulated with the Metashape reference poses and its camera
    (f only, principal point at the centre) against their surveyed positions: how well the reference
    the rotation errors are measured against fits the survey itself."""
    import numpy as np

    from photogram.camera import Camera
    from photogram.geometry.triangulation import triangulate_points
    from photogram.io.metashape import read_metashape_cameras

    doc = read_metashape_cameras(markers)
    errors = []
    for marker in doc.markers.values():
        views = [(label, xy) for label, xy in marker.measurements.items() if label in doc.cam_from_world]
        if marker.reference is None or len(views) < 2:
            continue
        f = doc.focal_length.get(views[0][0], 773.7327)
        camera = Camera("PINHOLE", 640, 512, [f, f, 320.0, 256.0])
        poses = [doc.cam_from_world[label] for label, _ in views]
        X = triangulate_points(camera, poses, np.array([xy for _, xy in views])[None])[0]
        errors.append(X - marker.reference)
    return float(np.sqrt(np.mean(np.sum(np.square(errors), axis=1))))


def run(work: Path, workers: int = 0) -> dict:
    """Reconstruct DUNR with its control points through the CLI (workspace ``work/ws``, reused) and
    measure every row of :data:`VARIANTS`. Returns {"gcp_check_rmse_m", "gcp_check_rmse_m_sim3",
    "dunr_rre_deg", "dunr_rre_deg_before", "gcp_check_rmse_m_split", "reference_marker_rmse_m", "rows",
    "seconds"}; {"skipped": why} when the data are absent."""
    from photogram.evaluation import read_ground_truth

    images, camera, markers = _paths()
    if not (images.is_dir() and camera.is_file() and markers.is_file()):
        return {"skipped": f"Thermitage DUNR data not found under {images.parents[2]} (set PHOTOGRAM_DATA)"}
    work = Path(work)
    ws = work / "ws"
    work.mkdir(parents=True, exist_ok=True)
    truth = read_ground_truth(f"metashape:{markers}")
    common = ["--quiet", "--gcp", str(markers)]
    seconds = {"reconstruct": _cli("reconstruct", str(images), "-o", str(ws), "--camera", str(camera),
                                   "--thermal-preprocess", "clahe", "--workers", str(workers), "--no-report",
                                   *common, *VARIANTS[MAIN])}
    rows = {MAIN: _figures(ws, truth)}
    for name, flags in VARIANTS.items():
        if name != MAIN:
            seconds[name] = _cli("map", str(ws), *common, *flags)
            rows[name] = _figures(ws, truth)
    main = rows[MAIN]
    return {"gcp_check_rmse_m": main["loo_rmse_m"], "gcp_check_rmse_m_sim3": main["sim3_loo_rmse_m"],
            "dunr_rre_deg": main["rre_after_deg"], "dunr_rre_deg_before": main["rre_before_deg"],
            "gcp_check_rmse_m_split": rows["Metashape split P1,P3,P5 / P2,P4,P6"]["check_rmse_m"],
            "reference_marker_rmse_m": reference_marker_rmse(markers), "rows": rows, "seconds": seconds}


def table(result: dict) -> str:
    """The rows of :func:`run` as text."""
    lines = [f"  {'setting':<40} {'LOO BA m':>9} {'LOO Sim3 m':>10} {'check m':>8} {'RRE before':>10} "
             f"{'RRE after':>9}"]
    for name, r in result["rows"].items():
        lines.append(f"  {name:<40} {r['loo_rmse_m']:>9.4f} {r['sim3_loo_rmse_m']:>10.4f} {r['check_rmse_m']:>8.4f} "
                     f"{r['rre_before_deg']:>8.3f}° {r['rre_after_deg']:>8.3f}°")
    main = result["rows"][MAIN]
    lines.append(f"\n  main row ({MAIN}), leave-one-out errors (m):")
    for p in main["leave_one_out"]:
        sim3 = f"   (Sim3 only {p['sim3_norm_m']:.4f})" if "sim3_norm_m" in p else ""
        lines.append(f"    {p['label']:<4} dx {p['dx_m']:+.4f} dy {p['dy_m']:+.4f} dz {p['dz_m']:+.4f} "
                     f"|d| {p['norm_m']:.4f}{sim3}")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "photogram-bench-gcp-dunr",
                        help="workspace root (reused between runs)")
    parser.add_argument("--workers", type=int, default=0, help="processes (0: one per core)")
    args = parser.parse_args()
    result = run(args.work, args.workers)
    if "skipped" in result:
        print(f"SKIP: {result['skipped']}")
        return 0
    print(f"Thermitage DUNR, 45 TIFFs, control points P1-P6 in bundle adjustment ({result['rows'][MAIN]['registered']}"
          f" images evaluated against the Metashape reference); LOO: each control point held out of its own "
          f"adjustment; RRE: median relative rotation error vs Metashape")
    print(table(result))
    print(f"  the Metashape reference itself: markers triangulated with its poses and camera, RMSE "
          f"{result['reference_marker_rmse_m']:.4f} m against the survey (control and check points alike)")
    print("  seconds: " + ", ".join(f"{k} {v:.0f}" for k, v in result["seconds"].items()))
    print(f"RESULT gcp_check_rmse_m={result['gcp_check_rmse_m']:.4f} dunr_rre_deg={result['dunr_rre_deg']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
