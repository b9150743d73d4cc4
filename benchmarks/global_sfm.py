"""Global SfM (issue 20): photogram ``--mapper global`` against photogram's incremental mapper and
``pycolmap.global_mapping`` (GLOMAP) on the same database contents.

For each real data set the features and matches are made once by photogram (SIFT at 1600 px, exhaustive
pairs, the known intrinsics held fixed) into ``WORK/<name>/ws``; each mapper then runs in its own process
on a copy of that database: photogram's incremental mapper, photogram's global mapper, and pycolmap's
global mapper (intrinsics fixed, 2 threads, seed 0). Registered images, the median relative rotation
error and the camera-centre RMSE after a Sim3 to the ground truth, and the mapping time are printed
per data set. The synthetic surveys of ``benchmarks/scaling.py`` (N images, ``gps:6`` pairs, GPS
priors) add the mapping time at scale and the georeferenced centre error (no alignment to the truth),
beside the error a perfect model would have on the same GPS fixes (``georef_floor_m``).

Data: strecha-fountain-P11, strecha-Herz-Jesu-P8, middlebury-templeRing-subset (ground truth), and
rbe549-unity-hall (K only: registered and time); synthetic surveys at ``--sizes`` (default 50,200,800; the
mapping-time exponents of both photogram mappers are fitted over them).
Workspaces are kept under ``--work`` and reused (a second run only maps again).

Run: ``python benchmarks/global_sfm.py [--work DIR] [--datasets a,b] [--sizes 200,800]``; the last line is
``RESULT fountain_rre_deg=… fountain_centre_mm=… temple_rre_deg=… colmap_global_temple_rre_deg=…
mapping_time_ratio_vs_incremental_n800=… mapping_time_ratio_vs_colmap_global=… georef_centre_error_m_n800=…
georef_floor_m_n800=… mapping_time_exponent_global=…``
(``mapping_time_ratio_vs_colmap_global``: photogram global / pycolmap global, summed over every row where
both ran).
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

from photogram.datasets.strecha import shared_data_dir

DATASETS = {
    # name: (image folder, camera file, ground truth spec or None, short key)
    "strecha-fountain-P11": ("strecha-fountain-P11/images", "strecha-fountain-P11/gt_dense_cameras/0000.jpg.camera",
                             "strecha:strecha-fountain-P11/gt_dense_cameras", "fountain"),
    "strecha-Herz-Jesu-P8": ("strecha-Herz-Jesu-P8/images", "strecha-Herz-Jesu-P8/gt_dense_cameras/0000.jpg.camera",
                             "strecha:strecha-Herz-Jesu-P8/gt_dense_cameras", "herzjesu"),
    "middlebury-templeRing-subset": ("middlebury-templeRing-subset/templeRing",
                                     "middlebury-templeRing-subset/templeRing/templeR_par.txt",
                                     "middlebury:middlebury-templeRing-subset/templeRing/templeR_par.txt", "temple"),
    "rbe549-unity-hall": ("rbe549-unity-hall", "rbe549-unity-hall/calibration.txt", None, "unity"),
}
MAPPERS = ("incremental", "global", "colmap-global")
MAX_IMAGE_SIZE = 1600


# ----------------------------------------------------------------------------------------- children


def _child_prepare(images: str, camera: str, ws: str) -> dict:
    """Features and exhaustive matches of a real data set into ``ws`` (skipped when already there)."""
    from photogram.config import FeatureConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features, run_matching

    with Workspace(ws) as workspace:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=MAX_IMAGE_SIZE),
                                                       camera_file=camera))
        run_features(workspace, config, images)
        run_matching(workspace, config)
        pairs = len(workspace.db.pairs_with_two_view_geometry(1))
    return {"pairs": pairs}


def _child_survey(n: str, ws: str) -> dict:
    """A synthetic survey of ``n`` images (benchmarks/scaling.py's), matched with gps:6 pairs, into ``ws``."""
    from photogram.config import MappingConfig, MatchConfig, PipelineConfig
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_matching
    from photogram.scene.aerial import SurveyOptions, write_synthetic_features
    from scaling import K_NEIGHBOURS, POINTS_PER_IMAGE

    with Workspace(ws) as workspace:
        if not workspace.db.num_images():
            write_synthetic_features(workspace.db, SurveyOptions(num_images=int(n), seed=int(n)), POINTS_PER_IMAGE)
        config = PipelineConfig(matching=MatchConfig(pairs=f"gps:{K_NEIGHBOURS}", num_workers=2),
                                mapping=MappingConfig(intrinsics="exif"))
        report = run_matching(workspace, config)
        floor = _georef_floor(int(n), workspace.db)
    return {"pairs": report.processed + report.skipped, "georef_floor_m": floor}


def _georef_floor(n: int, db) -> float:
    """The georeferenced centre error (RMS, m) of a perfect model: the true camera centres mapped onto the
    survey's noisy GPS fixes by the least-squares similarity. No mapper can do better on average than
    the datum these fixes define (its tilt is set by the vertical GPS noise alone)."""
    import numpy as np

    from photogram.geo import read_position_priors
    from photogram.geometry.rigid import umeyama
    from photogram.scene.aerial import SurveyOptions, make_survey

    survey, _ = make_survey(SurveyOptions(num_images=n, seed=n))
    priors = read_position_priors(db)
    names = db.images()
    index = [survey.names.index(names[int(i)].name) for i in priors.image_ids]
    gps = survey.frame().enu_from_wgs84(priors.frame.wgs84_from_enu(priors.centers))
    truth = survey.true_centres[index]
    fitted = umeyama(truth, gps).apply(truth)
    return float(np.sqrt(np.mean(np.sum((fitted - truth) ** 2, axis=1))))


def _child_map(mapper: str, ws: str, images: str, camera: str, survey: str) -> dict:
    """One photogram mapper on the workspace ``ws`` (a copy of the prepared one): mapping time and model."""
    from photogram.config import FeatureConfig, MappingConfig, MatchConfig, PipelineConfig
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_georeferencing, run_mapping
    from photogram.progress import set_progress

    set_progress(False)
    if survey:
        from scaling import K_NEIGHBOURS

        config = PipelineConfig(matching=MatchConfig(pairs=f"gps:{K_NEIGHBOURS}"),
                                mapping=MappingConfig(intrinsics="exif", mapper=mapper))
    else:
        config = PipelineConfig(features=FeatureConfig(camera_file=camera), mapping=MappingConfig(mapper=mapper))
    from photogram._kernels import warm_kernels

    warm_kernels(("mapping", "global_mapping"))  # a cold kernel cache is compiled before the clock starts
    with Workspace(ws) as workspace:
        start = time.perf_counter()
        report = run_mapping(workspace, config, images=images or None)
        seconds = time.perf_counter() - start
        out = {"seconds": seconds, "models": len(report.models),
               "model": str(Path(ws) / "sparse" / "0") if report.models else None}
        if survey and report.models:
            from photogram.geo import read_position_priors
            from scaling import centre_error

            run_georeferencing(workspace, config, models=report.models)
            out["georef_centre_error_m"] = _survey_error(report.models, int(survey), workspace.db,
                                                         read_position_priors, centre_error)
    return out


def _survey_error(models, n: int, db, read_position_priors, centre_error) -> float:
    from photogram.scene.aerial import SurveyOptions, make_survey

    survey, _ = make_survey(SurveyOptions(num_images=n, seed=n))  # the survey the features were made from
    return centre_error(models, survey, read_position_priors(db).frame)


def _child_colmap(database: str, images: str, out: str, fixed_intrinsics: str) -> dict:
    """pycolmap's global mapper (GLOMAP) on a copy of photogram's database."""
    import pycolmap

    options = pycolmap.GlobalPipelineOptions()
    options.num_threads = 2
    options.random_seed = 0
    if fixed_intrinsics == "1":
        ba = options.mapper.bundle_adjustment
        ba.refine_focal_length = False
        ba.refine_extra_params = False
        ba.refine_principal_point = False
    Path(out).mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    models = pycolmap.global_mapping(database, images or ".", out, options)
    seconds = time.perf_counter() - start
    if not models:
        return {"seconds": seconds, "models": 0, "model": None}
    largest = max(models.values(), key=lambda r: r.num_reg_images())
    folder = Path(out) / "largest"
    folder.mkdir(exist_ok=True)
    largest.write(str(folder))
    return {"seconds": seconds, "models": len(models), "model": str(folder)}


def _run_child(*args: str) -> dict:
    from colmap_peer import run_child  # benchmarks/ is the script's folder, first on sys.path

    return run_child(__file__, *args)


# ----------------------------------------------------------------------------------------- the runs


def _copy_workspace(prepared: Path, target: Path) -> Path:
    """A fresh copy of the prepared workspace's database and records (no models) for one mapper."""
    shutil.rmtree(target, ignore_errors=True)
    target.mkdir(parents=True)
    for name in ("database.db", "stages.json", "project.json", "metadata.json"):
        if (prepared / name).exists():
            shutil.copy2(prepared / name, target / name)
    (target / "reports").mkdir()
    return target


def _evaluate(model: str | None, truth) -> dict:
    from photogram.evaluation import evaluate
    from photogram.io.colmap_model import read_model

    if model is None:
        return {"registered": 0}
    rec = read_model(model)
    out = {"registered": len(rec.registered_image_ids())}
    if truth is not None:
        try:
            ev = evaluate(rec, truth)
            out.update(rre_deg=ev.relative_rotation_error_median_deg, centre_rmse=ev.centre_rmse)
        except ValueError as err:
            out["eval_error"] = str(err)
    return out


def run_dataset(name: str, work: Path) -> dict | None:
    from photogram.evaluation import read_ground_truth
    from photogram.io.images import list_images

    data = shared_data_dir()
    images_rel, camera_rel, gt_spec, _ = DATASETS[name]
    images, camera = data / images_rel, data / camera_rel
    if not images.is_dir():
        print(f"  {name}: skipped, {images} not found (set PHOTOGRAM_DATA)")
        return None
    truth = None
    if gt_spec:
        kind, _, rel = gt_spec.partition(":")
        truth = read_ground_truth(f"{kind}:{data / rel}")
    prepared = work / name / "ws"
    _run_child("prepare", str(images), str(camera), str(prepared))
    row = {"images": len(list_images(images))}
    for mapper in MAPPERS:
        ws = _copy_workspace(prepared, work / name / mapper)
        if mapper == "colmap-global":
            result = _run_child("colmap", str(ws / "database.db"), str(images), str(ws / "colmap"), "1")
        else:
            result = _run_child("map", mapper, str(ws), str(images), str(camera), "")
        row[mapper] = {**result, **_evaluate(result["model"], truth)}
    return row


def run_survey(n: int, work: Path) -> dict:
    prepared = work / f"survey-{n}" / "ws"
    row = {"images": n, **_run_child("survey", str(n), str(prepared))}
    for mapper in MAPPERS:
        ws = _copy_workspace(prepared, work / f"survey-{n}" / mapper)
        if mapper == "colmap-global":
            result = _run_child("colmap", str(ws / "database.db"), "", str(ws / "colmap"), "0")
        else:
            result = _run_child("map", mapper, str(ws), "", "", str(n))
        row[mapper] = {**result, **_evaluate(result["model"], None)}
    return row


def _print_row(label: str, row: dict) -> None:
    print(f"{label} ({row['images']} images)")
    for mapper in MAPPERS:
        r = row[mapper]
        text = f"  {mapper:14s} registered {r['registered']:4d}/{row['images']:<4d} models {r['models']}"
        if "rre_deg" in r:
            text += f"  rel. rotation median {r['rre_deg']:.4f} deg  centre RMSE {r['centre_rmse'] * 1e3:.2f} mm"
        if "georef_centre_error_m" in r:
            text += f"  georeferenced centre error {r['georef_centre_error_m']:.3f} m"
            if "georef_floor_m" in row:
                text += f" (a perfect model on these GPS fixes: {row['georef_floor_m']:.3f} m)"
        if "eval_error" in r:
            text += f"  (not evaluated: {r['eval_error']})"
        print(text + f"  mapping {r['seconds']:.1f} s", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--work", default=str(Path(tempfile.gettempdir()) / "photogram-bench-global"))
    parser.add_argument("--datasets", default=",".join(DATASETS))
    parser.add_argument("--sizes", default="50,200,800", help="synthetic survey sizes ('' for none)")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, rest = args.child[0], args.child[1:]
        result = {"prepare": _child_prepare, "survey": _child_survey, "map": _child_map,
                  "colmap": _child_colmap}[kind](*rest)
        result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(json.dumps(result))
        return 0

    work = Path(args.work)
    rows = {}
    for name in [d for d in args.datasets.split(",") if d]:
        row = run_dataset(name, work)
        if row is not None:
            rows[DATASETS[name][3]] = row
            _print_row(name, row)
    for n in [int(s) for s in args.sizes.split(",") if s]:
        rows[f"n{n}"] = run_survey(n, work)
        _print_row(f"synthetic survey N={n} (gps:6, GPS priors)", rows[f"n{n}"])

    def get(key: str, mapper: str, field: str, scale: float = 1.0) -> str:
        value = rows.get(key, {}).get(mapper, {}).get(field)
        return "nan" if value is None else f"{value * scale:.4f}"

    both = [r for r in rows.values() if r["global"].get("model") and r["colmap-global"].get("model")]
    ratio_colmap = (sum(r["global"]["seconds"] for r in both) / sum(r["colmap-global"]["seconds"] for r in both)
                    if both else float("nan"))
    n800 = rows.get("n800")
    ratio_incremental = n800["global"]["seconds"] / n800["incremental"]["seconds"] if n800 else float("nan")
    print(f"mapping time photogram global / pycolmap global (summed over {len(both)} rows): {ratio_colmap:.2f} "
          "(target <= 1.5)")
    surveys = sorted((r["images"], r) for key, r in rows.items() if key.startswith("n"))
    exponents = {}
    if len(surveys) >= 2:
        from scaling import fit_exponent

        sizes = [n for n, _ in surveys]
        for mapper in ("incremental", "global"):
            exponents[mapper] = fit_exponent(sizes, [r[mapper]["seconds"] for _, r in surveys])
        print(f"mapping-time exponent over N = {sizes}: global {exponents['global']:.2f} (target <= 1.15), "
              f"incremental {exponents['incremental']:.2f}")
    print(f"RESULT fountain_rre_deg={get('fountain', 'global', 'rre_deg')} "
          f"fountain_centre_mm={get('fountain', 'global', 'centre_rmse', 1e3)} "
          f"temple_rre_deg={get('temple', 'global', 'rre_deg')} "
          f"colmap_global_temple_rre_deg={get('temple', 'colmap-global', 'rre_deg')} "
          f"mapping_time_ratio_vs_incremental_n800={ratio_incremental:.3f} "
          f"mapping_time_ratio_vs_colmap_global={ratio_colmap:.3f} "
          f"georef_centre_error_m_n800={get('n800', 'global', 'georef_centre_error_m')} "
          f"georef_floor_m_n800={rows.get('n800', {}).get('georef_floor_m', float('nan')):.4f} "
          f"mapping_time_exponent_global={exponents.get('global', float('nan')):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
