"""Whole reconstruction, photogram vs pycolmap, side by side on one dataset (issue 4).

Both get the same images, SIFT on the CPU at the same max image size, exhaustive matching, incremental
mapping, and the known intrinsics held fixed. Each runs in its own process (so peak memory is its own)
and is evaluated against the dataset's ground truth with :mod:`photogram.evaluation`.

Run: ``python benchmarks/pipeline.py [strecha-fountain-P11]``; the last line is
``RESULT time_ratio_vs_colmap=… rre_median_deg=… colmap_rre_median_deg=… centre_rmse=…
colmap_centre_rmse=… peak_rss_mb=…``.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from photogram.datasets.strecha import shared_data_dir

DATASETS = {
    # name: (image folder, camera file, ground truth spec)
    "strecha-fountain-P11": ("strecha-fountain-P11/images", "strecha-fountain-P11/gt_dense_cameras/0000.jpg.camera",
                             "strecha:strecha-fountain-P11/gt_dense_cameras"),
    "strecha-Herz-Jesu-P8": ("strecha-Herz-Jesu-P8/images", "strecha-Herz-Jesu-P8/gt_dense_cameras/0000.jpg.camera",
                             "strecha:strecha-Herz-Jesu-P8/gt_dense_cameras"),
    "middlebury-templeRing-subset": ("middlebury-templeRing-subset/templeRing",
                                     "middlebury-templeRing-subset/templeRing/templeR_par.txt",
                                     "middlebury:middlebury-templeRing-subset/templeRing/templeR_par.txt"),
}


def _child_photogram(images: str, camera: str, out: str, max_size: int) -> dict:
    from photogram.config import FeatureConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features, run_mapping, run_matching

    times = {}
    with Workspace(out) as ws:
        start = time.perf_counter()
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=max_size), camera_file=camera))
        run_features(ws, config, images)  # the camera file's intrinsics are kept
        times["features"] = time.perf_counter() - start
        start = time.perf_counter()
        run_matching(ws, config)
        times["matching"] = time.perf_counter() - start
        start = time.perf_counter()
        models = run_mapping(ws, config, images=images).models
        times["mapping"] = time.perf_counter() - start
    return {"times": times, "model": str(Path(out) / "sparse" / "0"), "num_models": len(models)}


def _child_colmap(images: str, camera: str, out: str, max_size: int) -> dict:
    from colmap_peer import run_colmap_known_camera

    return run_colmap_known_camera(images, camera, out, max_size)


def _run_child(kind: str, images: Path, camera: Path, out: Path, max_size: int) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--child", kind, str(images), str(camera), str(out),
                           str(max_size)], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset", nargs="?", default="strecha-fountain-P11", choices=sorted(DATASETS))
    parser.add_argument("--max-image-size", type=int, default=1600)
    parser.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, images, camera, out, max_size = args.child
        result = (_child_photogram if kind == "photogram" else _child_colmap)(images, camera, out, int(max_size))
        result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(json.dumps(result))
        return 0

    from photogram.evaluation import evaluate, read_ground_truth
    from photogram.io.colmap_model import read_model

    data = shared_data_dir()
    images_rel, camera_rel, gt_spec = DATASETS[args.dataset]
    images, camera = data / images_rel, data / camera_rel
    if not images.is_dir():
        print(f"skipped: {images} not found (set PHOTOGRAM_DATA)")
        print("RESULT skipped=1")
        return 0
    kind, _, rel = gt_spec.partition(":")
    truth = read_ground_truth(f"{kind}:{data / rel}")
    rows = {}
    with tempfile.TemporaryDirectory(prefix="photogram-pipeline-") as tmp:
        for name in ("photogram", "colmap"):
            result = _run_child(name, images, camera, Path(tmp) / name, args.max_image_size)
            rec = read_model(result["model"])
            ev = evaluate(rec, truth)
            result.update(total=sum(result["times"].values()), eval=ev, points=len(rec.points3d),
                          reproj=rec.mean_reprojection_error())
            rows[name] = result
    print(f"{args.dataset}, SIFT at {args.max_image_size} px, exhaustive matching, known intrinsics fixed")
    for name, r in rows.items():
        t = r["times"]
        ev = r["eval"]
        print(f"  {name:10s} registered {ev.num_registered}/{ev.num_images_gt}  points {r['points']:6d}  "
              f"reproj {r['reproj']:.3f} px  rel. rotation median {ev.relative_rotation_error_median_deg:.4f} deg  "
              f"centre RMSE {ev.centre_rmse * 1e3:.2f} mm  | features {t['features']:.1f} s  matching "
              f"{t['matching']:.1f} s  mapping {t['mapping']:.1f} s  total {r['total']:.1f} s  "
              f"peak RSS {r['peak_rss_mb']:.0f} MB")
    ratio = rows["photogram"]["total"] / rows["colmap"]["total"]
    ours, theirs = rows["photogram"]["eval"], rows["colmap"]["eval"]
    print(f"  total time ratio photogram/COLMAP {ratio:.2f} (target <= 1.5)")
    print(f"RESULT time_ratio_vs_colmap={ratio:.2f} rre_median_deg={ours.relative_rotation_error_median_deg:.4f} "
          f"colmap_rre_median_deg={theirs.relative_rotation_error_median_deg:.4f} centre_rmse={ours.centre_rmse:.5f} "
          f"colmap_centre_rmse={theirs.centre_rmse:.5f} peak_rss_mb={rows['photogram']['peak_rss_mb']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
