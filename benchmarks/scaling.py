"""Scaling of the aerial pipeline with the number of images: pairs, time per stage and peak memory on
synthetic lawn-mower surveys of N = 50 … 800 images, with the fitted growth exponents, and the
georegistration error at the largest N with and without GPS priors in bundle adjustment.

Features are synthetic tracks (:func:`photogram.scene.aerial.write_synthetic_features`: terrain points
projected into each camera with 0.5 px noise, per-point RootSIFT-like descriptors, 20 % distractor
keypoints) so that 800 images fit this machine; matching, verification, GPS pairing (``gps:K``),
incremental mapping with GPS priors and georeferencing run exactly as on real images. Each N runs in
its own process, so its peak resident memory (the process and its worker processes) is its own.

Camera-centre error: the georeferenced model's centres (ENU of the priors' frame, taken through
WGS84 into the survey's frame) against the true centres, RMS in metres, no alignment to the truth.
"Without priors": the same matches mapped without priors, then a robust Sim3 onto the GPS.

Run: ``python benchmarks/scaling.py`` (about 15 minutes on 2 cores; ``--sizes 50,100`` for fewer).
The last line is ``RESULT pairs_exponent=… time_exponent=… peak_rss_mb_at_max_n=…
georef_centre_error_m=… georef_centre_error_no_prior_m=… cpu_time_exponent=…`` (the time exponent from
wall-clock time; the CPU-time one from this process and its workers, steadier on a shared machine);
the figures also go to
``reports/scaling.json`` (``--report`` elsewhere) for the HTML report.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

K_NEIGHBOURS = 6
POINTS_PER_IMAGE = 300


def centre_error(models, survey, frame) -> float:
    """RMS camera-centre error (m) of the largest model against the survey's truth, in the survey frame."""
    rec = models[0]
    names = {im.name: im for im in rec.images.values() if im.registered}
    idx = [survey.names.index(n) for n in names]
    est = np.array([names[survey.names[i]].cam_from_world.projection_center() for i in idx])
    est = survey.frame().enu_from_wgs84(frame.wgs84_from_enu(est))
    return float(np.sqrt(np.mean(np.sum((est - survey.true_centres[idx]) ** 2, axis=1))))


def cpu_seconds() -> float:
    """CPU seconds (user + system) of this process and its finished worker processes."""
    import resource

    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def one(n: int, root: Path, compare: bool) -> dict:
    from photogram.config import MappingConfig, MatchConfig, PipelineConfig
    from photogram.executor import peak_rss_mb
    from photogram.geo import read_position_priors
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_georeferencing, run_mapping, run_matching
    from photogram.progress import set_progress
    from photogram.scene.aerial import SurveyOptions, write_synthetic_features

    set_progress(False)
    out = {"n": n}
    with Workspace(root / "ws") as ws:
        start, cpu = time.perf_counter(), cpu_seconds()
        survey = write_synthetic_features(ws.db, SurveyOptions(num_images=n, seed=n), POINTS_PER_IMAGE)
        out["features_s"], out["features_cpu_s"] = time.perf_counter() - start, cpu_seconds() - cpu
        start, cpu = time.perf_counter(), cpu_seconds()
        config = PipelineConfig(matching=MatchConfig(pairs=f"gps:{K_NEIGHBOURS}", num_workers=2),
                                mapping=MappingConfig(intrinsics="exif", mapper="incremental"))  # the global
        # mapper, the default for GPS surveys since issue 21, is measured on these surveys by global_sfm.py
        report = run_matching(ws, config)
        out["matching_s"], out["matching_cpu_s"] = time.perf_counter() - start, cpu_seconds() - cpu
        out["pairs"] = report.processed
        start, cpu = time.perf_counter(), cpu_seconds()
        models = run_mapping(ws, config).models
        run_georeferencing(ws, config, models=models)
        out["mapping_s"], out["mapping_cpu_s"] = time.perf_counter() - start, cpu_seconds() - cpu
        out["registered"] = len(models[0].registered_image_ids()) if models else 0
        frame = read_position_priors(ws.db).frame
        out["georef_centre_error_m"] = centre_error(models, survey, frame)
        out["peak_rss_mb"] = peak_rss_mb()
        if compare:
            plain = config.override({"georeferencing.gps_priors": False})
            models = run_mapping(ws, plain).models
            run_georeferencing(ws, plain, models=models)
            out["georef_centre_error_no_prior_m"] = centre_error(models, survey, frame)
    out["total_s"] = out["features_s"] + out["matching_s"] + out["mapping_s"]
    out["total_cpu_s"] = out["features_cpu_s"] + out["matching_cpu_s"] + out["mapping_cpu_s"]
    return out


def fit_exponent(x, y) -> float:
    """Slope of log y against log x (least squares): y ∝ x^slope."""
    return float(np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="50,100,200,400,800")
    parser.add_argument("--report", default=None, help="JSON for the report (default reports/scaling.json)")
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--compare", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        with tempfile.TemporaryDirectory(prefix="photogram-scaling-") as tmp:
            print(json.dumps(one(args.one, Path(tmp), args.compare)))
        return
    sizes = [int(s) for s in args.sizes.split(",")]
    rows = []
    print(f"{'N':>5} {'pairs':>6} {'features s':>10} {'matching s':>10} {'mapping s':>9} {'total s':>8} "
          f"{'peak MB':>8} {'registered':>10} {'centre err m':>12}")
    for n in sizes:
        cmd = [sys.executable, __file__, "--one", str(n)] + (["--compare"] if n == max(sizes) else [])
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"scaling: N={n} failed:\n{done.stderr[-3000:]}")
        row = json.loads(done.stdout.strip().splitlines()[-1])
        rows.append(row)
        print(f"{n:>5} {row['pairs']:>6} {row['features_s']:>10.1f} {row['matching_s']:>10.1f} "
              f"{row['mapping_s']:>9.1f} {row['total_s']:>8.1f} {row['peak_rss_mb']:>8.0f} "
              f"{row['registered']:>5}/{n:<4} "
              f"{row['georef_centre_error_m']:>12.3f}", flush=True)
    ns = [r["n"] for r in rows]
    keys = ("pairs", "matching_s", "mapping_s", "total_s", "matching_cpu_s", "mapping_cpu_s", "total_cpu_s")
    exps = {key: fit_exponent(ns, [r[key] for r in rows]) for key in keys}
    last = rows[-1]
    print(f"growth exponents (wall time): pairs {exps['pairs']:.2f}, matching {exps['matching_s']:.2f}, mapping "
          f"{exps['mapping_s']:.2f}, total {exps['total_s']:.2f}; CPU time (the machine is shared): matching "
          f"{exps['matching_cpu_s']:.2f}, mapping {exps['mapping_cpu_s']:.2f}, total {exps['total_cpu_s']:.2f}")
    print(f"georegistration at N={last['n']}: centre RMSE {last['georef_centre_error_m']:.3f} m with GPS priors in BA, "
          f"{last.get('georef_centre_error_no_prior_m', float('nan')):.3f} m without (Sim3 to GPS)")
    report = Path(args.report) if args.report else Path(__file__).resolve().parents[1] / "reports" / "scaling.json"
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text(json.dumps({
        "title": f"Aerial scaling (synthetic lawn-mower surveys, gps:{K_NEIGHBOURS} pairs, GPS priors)",
        "pairs_exponent": exps["pairs"], "matching_time_exponent": exps["matching_s"],
        "mapping_time_exponent": exps["mapping_s"], "time_exponent": exps["total_s"],
        "cpu_time_exponent": exps["total_cpu_s"],
        "peak_rss_mb_at_max_n": last["peak_rss_mb"], "georef_centre_error_m": last["georef_centre_error_m"],
        "georef_centre_error_no_prior_m": last.get("georef_centre_error_no_prior_m"),
        "curve": {"x": ns, "seconds": [r["total_s"] for r in rows], "matching_s": [r["matching_s"] for r in rows],
                  "mapping_s": [r["mapping_s"] for r in rows], "cpu_seconds": [r["total_cpu_s"] for r in rows],
                  "xlabel": "images", "ylabel": "s"},
        "pairs_curve": {"x": ns, "pairs": [r["pairs"] for r in rows], "xlabel": "images", "ylabel": "pairs"},
        "memory_curve": {"x": ns, "peak_rss_mb": [r["peak_rss_mb"] for r in rows], "xlabel": "images",
                         "ylabel": "MB"},
        "rows": rows}, indent=1))
    print(f"RESULT pairs_exponent={exps['pairs']:.3f} time_exponent={exps['total_s']:.3f} "
          f"peak_rss_mb_at_max_n={last['peak_rss_mb']:.0f} georef_centre_error_m={last['georef_centre_error_m']:.3f} "
          f"georef_centre_error_no_prior_m={last.get('georef_centre_error_no_prior_m', float('nan')):.3f} "
          f"cpu_time_exponent={exps['total_cpu_s']:.3f}")


if __name__ == "__main__":
    main()
