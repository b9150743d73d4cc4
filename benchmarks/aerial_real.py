"""A real drone survey end to end (issue 21): photogram against pycolmap on ``odm-seneca-40``.

40 nadir images of a fixed-wing survey (Canon ELPH 300 HS, 39 at 3600x2700 and one at 3240x2430, EXIF
GPS and senseFly XMP attitude; see ``../shared/data/odm-seneca-40/SOURCE.md``). Both tools start from the
files and the EXIF alone (no known intrinsics: focal from the EXIF, self-calibrated):

- photogram: ``photogram reconstruct IMAGES -o WORK/photogram --pairs gps:8 --max-image-size 1600``
  (the CLI as a user runs it, in a child process);
- pycolmap: SIFT at 1600 px (CameraMode.AUTO, COLMAP's default: one camera per model and size),
  exhaustive matching, incremental mapping with its defaults, 2 threads.

Per tool: the images in the largest model (and in all models), its points and mean reprojection error,
the camera-centre residual to the EXIF GPS after a robust Sim3 (RMSE over the model's images, metres;
the same fit and the same GPS for both: the EXIF fixes in a local ENU frame), the total time, and for
photogram each image left out with its reason. When ``benchmarks/gcp_dunr.py`` is present its
control-point figures on thermitage-DUNR-TIR are added (``--skip-gcp`` to leave them out).

With ``--exhaustive-reference`` photogram also runs with every pair matched, and both tools' camera
centres are compared with that model's (RMS after a Sim3): a check of the model free of the GPS's own
metres of error, which dominate the GPS residual.

Run: ``python benchmarks/aerial_real.py [--work DIR] [--skip-colmap] [--skip-gcp] [--exhaustive-reference]``;
a kept workspace is not reused (each run reconstructs from scratch); photogram's numba kernels are
compiled (or loaded from their cache) before the clock starts. Last line:
``RESULT registered=… colmap_registered=… gps_rmse_m=… colmap_gps_rmse_m=… time_ratio_vs_colmap=…
gcp_check_rmse_m=… dunr_rre_deg=…``.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from photogram.datasets.strecha import shared_data_dir

DATASET = "odm-seneca-40"
MAX_IMAGE_SIZE = 1600
PAIRS = "gps:8"


def _child_colmap(images: str, out: str) -> dict:
    """pycolmap from the files: extraction (EXIF focal, CameraMode.AUTO), exhaustive matching, mapping."""
    import pycolmap

    sys.path.insert(0, str(Path(__file__).parent))
    from colmap_peer import run_colmap

    extraction = pycolmap.FeatureExtractionOptions()
    extraction.max_image_size = MAX_IMAGE_SIZE
    result = run_colmap(images, out, pycolmap.ImageReaderOptions(), extraction, pycolmap.FeatureMatchingOptions(),
                        pycolmap.IncrementalPipelineOptions(), camera_mode=pycolmap.CameraMode.AUTO)
    sparse = Path(out) / "sparse"
    models = []
    for folder in sorted(p for p in sparse.iterdir() if p.is_dir()):
        rec = pycolmap.Reconstruction(str(folder))
        models.append({"images": rec.num_reg_images(), "points": rec.num_points3D(),
                       "mean_reprojection_error_px": rec.compute_mean_reprojection_error(),
                       "centres": {im.name: im.projection_center().tolist() for im in rec.images.values()
                                   if im.has_pose}})
    models.sort(key=lambda m: -m["images"])
    import sqlite3

    with sqlite3.connect(Path(out) / "database.db") as db:
        cameras = db.execute("SELECT COUNT(*) FROM cameras").fetchone()[0]
    return {"times": result["times"], "models": models, "cameras": cameras}


def _run_child(*args: str) -> dict:
    from colmap_peer import run_child  # benchmarks/ is the script's folder, first on sys.path

    return run_child(__file__, *args)


def gps_enu(images: Path) -> dict[str, np.ndarray]:
    """Image name -> (3,) EXIF GPS position in a local ENU frame (metres) at the fixes' median."""
    from photogram.geo import LocalFrame, gps_from_exif
    from photogram.io.images import list_images

    fixes = gps_from_exif(list_images(images))
    names = sorted(fixes)
    wgs84 = np.array([fixes[n] for n in names], dtype=np.float64)
    enu = LocalFrame.around(wgs84).enu_from_wgs84(wgs84)
    return dict(zip(names, enu, strict=True))


def gps_rmse(centres: dict[str, list[float]], target: dict[str, np.ndarray],
             sigmas: tuple[float, float, float] | None = None) -> tuple[float, int]:
    """RMSE (m) of the model's camera centres against ``target`` positions of the same images (the
    EXIF GPS, or another model's centres in that frame) after a robust Sim3 (fitted with
    :func:`photogram.georef.robust_sim3` at ``sigmas`` metres, default the GPS accuracy; scored over
    every image of the model), and the count."""
    from photogram.geo import DEFAULT_GPS_ACCURACY
    from photogram.georef import robust_sim3

    names = [n for n in centres if n in target]
    if len(names) < 3:
        return math.nan, len(names)
    source = np.array([centres[n] for n in names], dtype=np.float64)
    goal = np.array([target[n] for n in names], dtype=np.float64)
    try:
        sim, _ = robust_sim3(source, goal, sigmas=np.asarray(sigmas or DEFAULT_GPS_ACCURACY))
    except ValueError:  # degenerate centres
        return math.nan, len(names)
    residual = sim.apply(source) - goal
    return float(np.sqrt(np.mean(np.sum(residual**2, axis=1)))), len(names)


def run_photogram(images: Path, ws: Path, pairs: str = PAIRS) -> dict:
    """``photogram reconstruct --pairs PAIRS`` as a user runs it; the models read back from the workspace."""
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    shutil.rmtree(ws, ignore_errors=True)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "photogram.cli", "reconstruct", str(images), "-o", str(ws),
                           "--pairs", pairs, "--max-image-size", str(MAX_IMAGE_SIZE), "--quiet"],
                          capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"photogram reconstruct failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    models = []
    with Workspace(ws, readonly=True) as workspace:
        cameras = len(workspace.db.cameras())
        for k in workspace.model_indices():
            rec = read_model(workspace.sparse_dir(k, create=False))
            ids = rec.registered_image_ids()
            models.append({"images": len(ids), "points": len(rec.points3d),
                           "mean_reprojection_error_px": rec.mean_reprojection_error(),
                           "centres": {rec.images[i].name: rec.images[i].cam_from_world.projection_center().tolist()
                                       for i in ids}})
    models.sort(key=lambda m: -m["images"])
    mapping = json.loads((ws / "reports" / "mapping.json").read_text())
    return {"seconds": seconds, "models": models, "cameras": cameras, "unregistered": mapping.get("unregistered", {}),
            "mapping_seconds": mapping.get("seconds", {})}


def _summary(label: str, models: list[dict], seconds: float, gps: dict, total: int) -> dict:
    largest = models[0] if models else {"images": 0, "points": 0, "mean_reprojection_error_px": math.nan,
                                        "centres": {}}
    rmse, _ = gps_rmse(largest["centres"], gps)
    row = {"registered": largest["images"], "in_all_models": sum(m["images"] for m in models),
           "models": len(models), "points": largest["points"],
           "reproj_px": largest["mean_reprojection_error_px"], "gps_rmse_m": rmse, "seconds": seconds}
    print(f"{label:<10} {row['registered']:>4}/{total} {row['in_all_models']:>5} {row['models']:>6} "
          f"{row['points']:>8} {row['reproj_px']:>9.3f} {rmse:>11.3f} {seconds:>9.1f}")
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--work", type=Path, default=None, help="folder for the workspaces (default: a temporary one)")
    parser.add_argument("--skip-colmap", action="store_true", help="photogram only")
    parser.add_argument("--skip-gcp", action="store_true", help="leave out the thermitage control-point figures")
    parser.add_argument("--exhaustive-reference", action="store_true",
                        help="also run photogram with --pairs exhaustive (every pair, the most information its "
                             "features give) and report each model's camera centres against that model's")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(_child_colmap(*args.child[1:])))
        return 0
    images = shared_data_dir() / DATASET / "images"
    if not images.is_dir():
        print(f"SKIP: {images} not found (set PHOTOGRAM_DATA to the shared data folder)")
        return 0
    work = args.work or Path(tempfile.mkdtemp(prefix="aerial-real-"))
    work.mkdir(parents=True, exist_ok=True)
    # the numba kernels compile once per install (cached beside the package); a first run's compile
    # is not what this benchmark measures (benchmarks/first_run.py does)
    subprocess.run([sys.executable, "-c", "from photogram._kernels import KERNEL_GROUPS, warm_kernels; "
                    "warm_kernels(tuple(KERNEL_GROUPS))"], check=True)
    gps = gps_enu(images)
    total = len(gps)
    print(f"{DATASET}: {total} images with GPS; photogram --pairs {PAIRS}, both at {MAX_IMAGE_SIZE} px")
    mine = run_photogram(images, work / "photogram")
    colmap = None
    if not args.skip_colmap:
        out = work / "colmap"
        shutil.rmtree(out, ignore_errors=True)
        start = time.perf_counter()
        colmap = _run_child("colmap", str(images), str(out))
        colmap["seconds"] = time.perf_counter() - start
    print(f"\n{'':<10} {'largest':>9} {'all':>5} {'models':>6} {'points':>8} {'reproj px':>9} "
          f"{'GPS RMSE m':>11} {'time s':>9}")
    row = _summary("photogram", mine["models"], mine["seconds"], gps, total)
    peer = _summary("pycolmap", colmap["models"], colmap["seconds"], gps, total) if colmap else None
    print(f"\nphotogram: {mine['cameras']} camera(s); stage seconds {mine['mapping_seconds']}")
    if colmap:
        print(f"pycolmap: {colmap['cameras']} camera(s); stage seconds "
              f"{ {k: round(v, 1) for k, v in colmap['times'].items()} }")
    in_largest = set(mine["models"][0]["centres"]) if mine["models"] else set()
    left_out = {name: mine["unregistered"].get(name, "registered in another model")
                for name in sorted(gps) if name not in in_largest}
    print(f"photogram: {len(left_out)} image(s) not in the largest model" + (":" if left_out else ""))
    for name, why in left_out.items():
        print(f"  {name}: {why}")
    if args.exhaustive_reference:
        # the GPS residual is mostly the GPS's own error (metres, along the track): a model with more
        # constraints need not fit it better. The model from every pair is a reference free of it.
        reference = run_photogram(images, work / "photogram-exhaustive", "exhaustive")
        ref_centres = reference["models"][0]["centres"] if reference["models"] else {}
        print(f"against photogram --pairs exhaustive ({len(ref_centres)} images, {reference['seconds']:.0f} s; "
              f"its GPS RMSE {gps_rmse(ref_centres, gps)[0]:.3f} m), camera centres after a Sim3, RMS:")
        tools = [("photogram", mine)] + ([("pycolmap", colmap)] if colmap else [])
        for label, result in tools:
            # onto the reference model at 0.5 m (its centres are far better than the GPS's metres)
            rms, count = gps_rmse(result["models"][0]["centres"] if result["models"] else {}, ref_centres,
                                  (0.5, 0.5, 0.5))
            print(f"  {label:<10} {rms:.3f} m over {count} images")
    gcp = {}
    if not args.skip_gcp:
        try:
            sys.path.insert(0, str(Path(__file__).parent))
            import gcp_dunr

            gcp = gcp_dunr.run(work / "gcp-dunr")
        except ImportError as err:
            print(f"control points: not measured ({err})")
        except Exception as err:  # the drone figures stand on their own
            print(f"control points: failed ({type(err).__name__}: {err})")
    ratio = row["seconds"] / peer["seconds"] if peer else math.nan
    print(f"RESULT registered={row['registered']} colmap_registered={peer['registered'] if peer else 'nan'} "
          f"gps_rmse_m={row['gps_rmse_m']:.3f} colmap_gps_rmse_m={peer['gps_rmse_m'] if peer else math.nan:.3f} "
          f"time_ratio_vs_colmap={ratio:.3f} gcp_check_rmse_m={gcp.get('gcp_check_rmse_m', math.nan):.4f} "
          f"dunr_rre_deg={gcp.get('dunr_rre_deg', math.nan):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
