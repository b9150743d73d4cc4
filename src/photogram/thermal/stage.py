"""The thermal stage after mapping: per-point temperatures of every model, their PLY, the consistency
report (``reports/thermal.json``) and its PNG plots (``reports/thermal_model<k>_*.png``)."""

from __future__ import annotations

import logging
import os
from dataclasses import asdict
from pathlib import Path

import numpy as np

from photogram.io.workspace import Workspace, atomic_write_json
from photogram.scene.reconstruction import Reconstruction
from photogram.thermal.consistency import consistency_report, random_pixel_spread, write_consistency_plots
from photogram.thermal.preprocess import PreprocessOptions
from photogram.thermal.radiometric import RadiometricCalibration, RadiometricImage, read_radiometric
from photogram.thermal.temperatures import PointTemperatures, point_temperatures, write_thermal_ply

__all__ = ["THERMAL_PLY", "compute_thermal_products"]

logger = logging.getLogger(__name__)

#: file name of the thermal point cloud in each ``sparse/<k>/`` folder
THERMAL_PLY = "points3D_thermal.ply"


def compute_thermal_products(workspace: Workspace, image_dir: str | os.PathLike, models: list[Reconstruction],
                calibration: RadiometricCalibration | None = None, preprocess: PreprocessOptions | None = None,
                skipped_images: dict[str, str] | None = None, seed: int = 0
                ) -> tuple[list[PointTemperatures], dict]:
    """Temperatures of every model's points, written to ``sparse/<k>/points3D_thermal.ply``, and the
    consistency report ``reports/thermal.json`` with its plots.

    Args:
        workspace: the workspace the models were written to (``sparse/<k>``).
        image_dir: folder of the ORIGINAL radiometric files (the values sampled; the detection images
            of the preprocessing are never used here).
        models: the reconstructions, in the order of their ``sparse/<k>`` folders.
        calibration: raw-count conversion (None: raw values, unit "counts").
        preprocess: the detection preprocessing used (recorded in the report only).
        skipped_images: image name -> reason for images left out before mapping (e.g. nearly uniform).
        seed: seed of the random-pixel sanity check.
    Returns:
        (per-model :class:`PointTemperatures`, the report dict written to ``reports/thermal.json``).
    """
    rng = np.random.default_rng(seed)
    reports, results = [], []
    for k, rec in enumerate(models):
        cache: dict[Path, RadiometricImage] = {}

        def reader(path: Path, cache=cache) -> RadiometricImage:
            if path not in cache:
                cache[path] = read_radiometric(path, calibration)
            return cache[path]

        temps = point_temperatures(rec, image_dir, calibration, reader=reader)
        by_id = {image_id: cache[Path(image_dir) / name].values for image_id, name in temps.images.items()
                 if Path(image_dir) / name in cache}
        spread = random_pixel_spread(temps, by_id, rng)
        folder = workspace.sparse_dir(k)
        write_thermal_ply(folder / THERMAL_PLY, temps)
        report = consistency_report(temps, spread)
        report["model"] = k
        report["ply"] = str(folder / THERMAL_PLY)
        report["plots"] = write_consistency_plots(report, workspace.root / "reports", prefix=f"thermal_model{k}")
        reports.append(report)
        results.append(temps)
        sanity = report.get("sanity") or {}
        logger.info("thermal: model %d: %d points, median spread %.4g %s (random pixels: %.4g)", k,
                    report["points"], report["spread"]["std"].get("median", float("nan")), temps.unit,
                    sanity.get("median_random_pixel_spread") or float("nan"))
    document = {
        "unit": results[0].unit if results else (calibration or RadiometricCalibration()).unit,
        "calibration": (calibration or RadiometricCalibration()).to_dict(),
        "preprocess": asdict(preprocess) if preprocess is not None else None,
        "skipped_images": dict(skipped_images or {}),
        "models": reports,
    }
    atomic_write_json(workspace.root / "reports" / "thermal.json", document)
    return results, document


def thermal_summary_lines(document: dict) -> list[str]:
    """Human-readable lines of a ``reports/thermal.json`` document (per model: points, value range,
    spread across views against the random-pixel spread, best pair's correlation)."""
    unit = document.get("unit", "")
    lines = []
    for model in document.get("models", []):
        spread = model["spread"]["std"]
        sanity = model.get("sanity") or {}
        view = model.get("view_vs_view") or {}
        median = (model.get("value_range") or {}).get("median", float("nan"))
        random = sanity.get("median_random_pixel_spread") or float("nan")
        verdict = "passed" if sanity.get("passed") else "FAILED"
        lines.append(f"thermal model {model['model']}: {model['points_with_samples']} points with temperatures "
                     f"[{unit}], median {median:.5g}; spread across views (std) median "
                     f"{spread.get('median', float('nan')):.4g}, at random pixels {random:.4g} ({verdict} the "
                     "sanity check)")
        drift = model.get("image_offsets") or {}
        if drift:
            lo, hi = drift["offset_range"]
            corrected = sanity.get("offset_corrected") or {}
            lines.append(f"  per-image offsets (drift of the values between images) {lo:.4g} .. {hi:.4g}; spread after "
                         f"removing them: median {drift['spread_std_after'].get('median', float('nan')):.4g}, at "
                         f"random pixels {corrected.get('median_random_pixel_spread', float('nan')):.4g}")
            for cid, fall in sorted(((drift.get("falloff") or {}).get("cameras") or {}).items()):
                lines.append(f"  radial fall-off of camera {cid}: {fall['at_edge']:+.4g} at the left/right edges, "
                             f"{fall['at_corner']:+.4g} at the corners (from the centre)" if fall.get("fitted") else
                             f"  radial fall-off of camera {cid}: not fitted (its points are seen at too similar "
                             "distances from the image centre)")
        if view.get("correlation") is not None:
            lines.append(f"  view vs view: {view['image_a']} / {view['image_b']}: {view['shared_points']} shared "
                         f"points, r = {view['correlation']:.3f}; PLY with temperatures: {model['ply']}")
    for name, why in sorted((document.get("skipped_images") or {}).items()):
        lines.append(f"thermal: {name} left unregistered: {why}")
    return lines
