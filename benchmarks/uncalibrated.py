"""Reconstruction without intrinsics, photogram vs pycolmap side by side (issue 6).

Both get the same images (no camera file, no EXIF focal length in the Strecha files), SIFT on the CPU
at the same max image size and exhaustive matching. photogram takes its uncalibrated route
(``photogram reconstruct --intrinsics unknown``: projective SfM, auto-calibration, self-calibrating
BA); pycolmap its own (camera model SIMPLE_RADIAL seeded with the default focal guess 1.2 max(w, h),
focal length and distortion refined by its bundle adjustments, COLMAP's defaults). Each runs in its
own process and is evaluated against the ground truth with :mod:`photogram.evaluation` (focal length
against the full-resolution K: keypoints are in full-resolution pixels whatever the detection size).

Run: ``python benchmarks/uncalibrated.py [strecha-fountain-P11|strecha-Herz-Jesu-P8]``; the last line is
``RESULT focal_error=… centre_rmse=… rre_median_deg=… colmap_centre_rmse=… colmap_rre_median_deg=…
colmap_focal_error=…`` (focal errors relative, centre RMSE in metres after Sim3 alignment).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from photogram.datasets.strecha import shared_data_dir

DATASETS = {
    # name: (image folder, ground truth spec)
    "strecha-fountain-P11": ("strecha-fountain-P11/images", "strecha:strecha-fountain-P11/gt_dense_cameras"),
    "strecha-Herz-Jesu-P8": ("strecha-Herz-Jesu-P8/images", "strecha:strecha-Herz-Jesu-P8/gt_dense_cameras"),
}


def _child_photogram(images: str, out: str, max_size: int) -> dict:
    from photogram.config import FeatureConfig, MappingConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features, run_mapping, run_matching

    times = {}
    with Workspace(out) as ws:
        start = time.perf_counter()
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=max_size)),
                                mapping=MappingConfig(intrinsics="unknown"))
        run_features(ws, config, images)
        times["features"] = time.perf_counter() - start
        start = time.perf_counter()
        run_matching(ws, config)
        times["matching"] = time.perf_counter() - start
        start = time.perf_counter()
        done = run_mapping(ws, config, images=images)  # the projective route, then auto-calibration
        models, report = done.models, done.mapping
        times["mapping"] = time.perf_counter() - start
    return {"times": times, "model": str(Path(out) / "sparse" / "0"), "num_models": len(models),
            "report": report.lines()}


def _child_colmap(images: str, out: str, max_size: int) -> dict:
    import pycolmap

    from colmap_peer import run_colmap

    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = "SIMPLE_RADIAL"
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.max_image_size = max_size
    # focal length and extra parameters refined (the defaults)
    result = run_colmap(images, out, reader, extraction, pycolmap.FeatureMatchingOptions(),
                        pycolmap.IncrementalPipelineOptions())
    return {**result, "model": str(Path(out) / "model0"), "report": []}


def _run_child(kind: str, images: Path, out: Path, max_size: int) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--child", kind, str(images), str(out), str(max_size)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset", nargs="?", default="strecha-fountain-P11", choices=sorted(DATASETS))
    parser.add_argument("--max-image-size", type=int, default=1600)
    parser.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, images, out, max_size = args.child
        result = (_child_photogram if kind == "photogram" else _child_colmap)(images, out, int(max_size))
        print(json.dumps(result))
        return 0

    from photogram.evaluation import evaluate, read_ground_truth
    from photogram.io.colmap_model import read_model

    data = shared_data_dir()
    images_rel, gt_spec = DATASETS[args.dataset]
    images = data / images_rel
    if not images.is_dir():
        print(f"skipped: {images} not found (set PHOTOGRAM_DATA)")
        print("RESULT skipped=1")
        return 0
    kind, _, rel = gt_spec.partition(":")
    truth = read_ground_truth(f"{kind}:{data / rel}")
    focal_true = next(iter(truth.values())).focal_length
    rows = {}
    with tempfile.TemporaryDirectory(prefix="photogram-uncalibrated-") as tmp:
        for name in ("photogram", "colmap"):
            result = _run_child(name, images, Path(tmp) / name, args.max_image_size)
            rec = read_model(result["model"])
            cameras = sorted(rec.cameras.values(), key=lambda c: c.camera_id)
            result.update(total=sum(result["times"].values()), eval=evaluate(rec, truth), points=len(rec.points3d),
                          reproj=rec.mean_reprojection_error(), camera=cameras[0])
            rows[name] = result
    print(f"{args.dataset}, SIFT at {args.max_image_size} px, exhaustive matching, no intrinsics given "
          f"(ground-truth fx {focal_true:.2f} px at full resolution)")
    for line in rows["photogram"]["report"]:
        print(f"  photogram: {line}")
    for name, r in rows.items():
        ev, t, cam = r["eval"], r["times"], r["camera"]
        print(f"  {name:10s} registered {ev.num_registered}/{ev.num_images_gt}  points {r['points']:6d}  "
              f"reproj {r['reproj']:.3f} px  focal {cam.focal_length:.2f} px (error "
              f"{100 * ev.focal_error_median_rel:.3f} %)  principal point ({cam.principal_point[0]:.1f}, "
              f"{cam.principal_point[1]:.1f})  rel. rotation median {ev.relative_rotation_error_median_deg:.4f} deg  "
              f"centre RMSE {ev.centre_rmse * 1e3:.2f} mm  | features {t['features']:.1f} s  matching "
              f"{t['matching']:.1f} s  mapping {t['mapping']:.1f} s  total {r['total']:.1f} s")
    ours, theirs = rows["photogram"]["eval"], rows["colmap"]["eval"]
    print(f"  ratios photogram/COLMAP: centre RMSE {ours.centre_rmse / theirs.centre_rmse:.2f}, relative rotation "
          f"{ours.relative_rotation_error_median_deg / theirs.relative_rotation_error_median_deg:.2f}, focal error "
          f"{ours.focal_error_median_rel / max(theirs.focal_error_median_rel, 1e-12):.2f}, total time "
          f"{rows['photogram']['total'] / rows['colmap']['total']:.2f}")
    print(f"RESULT focal_error={ours.focal_error_median_rel:.5f} centre_rmse={ours.centre_rmse:.5f} "
          f"rre_median_deg={ours.relative_rotation_error_median_deg:.4f} colmap_centre_rmse={theirs.centre_rmse:.5f} "
          f"colmap_rre_median_deg={theirs.relative_rotation_error_median_deg:.4f} "
          f"colmap_focal_error={theirs.focal_error_median_rel:.5f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
