"""Matching + geometric verification, photogram vs pycolmap, on the same keypoints and descriptors (issue 20).

photogram extracts SIFT once (:func:`photogram.pipeline.run_features`, known intrinsics from a camera
file) into a workspace; its database is a COLMAP database, so both engines match the same features:

- photogram: :func:`photogram.pipeline.run_matching` on a copy of the workspace (exhaustive pairs,
  mutual nearest neighbours + ratio test, E/F/H verification, ``num_workers`` 2);
- pycolmap: :func:`pycolmap.match_exhaustive` on a copy of the database with its ``matches`` and
  ``two_view_geometries`` tables emptied (its CPU brute-force matcher, cross check, LO-RANSAC E/F/H
  verification, 2 threads).

Each runs in its own process (one after the other, on the same machine, so the ratio is measured in one
run). Reported per data set and engine: matching + verification time (total and per pair), verified
pairs (a two-view geometry other than undefined/degenerate with at least one inlier match) and their
total inliers. Data: ``nerf-synthetic-lego-subset`` (25 views, 800x800, 300 pairs) and
``strecha-fountain-P11`` (11 views at 1600 px, 55 pairs); a data set that is absent is skipped.

photogram runs once per variant of ``--search`` (comma-separated ``SEARCH[@N][+2way][+bound|+nobound]``:
``exact`` brute force, ``kdtree`` FLANN kd-trees as COLMAP up to 3.11, ``ivf`` an inverted file over k-means
cells as COLMAP since 3.12 (pycolmap 4's FAISS IVF-flat), ``@N`` leaves checked per kd-tree query or cells
probed per IVF query, ``+2way`` the ratio test both ways, ``+bound`` / ``+nobound`` RANSAC bounded by the
minimum inlier count or not (``TwoViewGeometryOptions.bound_by_min_inliers``, on by default); default
``exact,kdtree,ivf``); the product default variant (:class:`~photogram.config.MatchConfig` defaults) always runs,
and a variant with the same options as another runs once.

Run: ``python benchmarks/matching.py [--datasets lego,fountain] [--search exact,kdtree,ivf] [--guided] [--work DIR]``;
with ``--work`` the feature workspaces are kept and reused. The last line is ``RESULT
matching_time_ratio_vs_colmap_lego=… matching_time_ratio_vs_colmap_fountain=… lego_pairs=… lego_inliers=…
colmap_lego_pairs=… colmap_lego_inliers=… fountain_pairs=… …`` (ratio: photogram time / pycolmap time) for the
product default variant, then the same keys of each other variant with its name as a suffix
(``matching_time_ratio_vs_colmap_lego_kdtree=…``, ``lego_pairs_kdtree=…``; ``@`` and ``+`` written ``_``).
The variants run one after the other, so their times are comparable within one run only.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATASETS = ("lego", "fountain")
NUM_THREADS = 2


def prepare(name: str, folder: Path) -> tuple[Path, Path, int] | None:
    """(image folder, camera file, max image size) of a data set, writing the camera file under ``folder``;
    None when the data are absent."""
    from photogram.datasets.strecha import shared_data_dir

    data = shared_data_dir()
    folder.mkdir(parents=True, exist_ok=True)
    if name == "lego":
        lego = data / "nerf-synthetic-lego-subset" / "lego"
        if not (lego / "train").is_dir():
            return None
        focal = 400.0 / math.tan(0.5 * json.loads((lego / "transforms_train.json").read_text())["camera_angle_x"])
        camera = folder / "lego-camera.txt"
        camera.write_text(f"1 PINHOLE 800 800 {focal:.10g} {focal:.10g} 400 400\n")
        return lego / "train", camera, 800  # the RGBA renders: transparent pixels read as black
    root = data / "strecha-fountain-P11"
    if not (root / "images").is_dir():
        return None
    return root / "images", root / "gt_dense_cameras" / "0000.jpg.camera", 1600


def _child_features(images: str, camera: str, out: str, max_size: int, guided: bool, variant: str) -> dict:
    from photogram.config import FeatureConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features

    with Workspace(out) as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=max_size), camera_file=camera))
        run_features(ws, config, images)
    return {}


def parse_variant(name: str) -> tuple:
    """(:class:`~photogram.features.matching.MatchingOptions`,
    :class:`~photogram.geometry.two_view.TwoViewGeometryOptions`) of a variant name
    ``SEARCH[@N][+2way][+bound|+nobound]`` (ValueError on anything else)."""
    from dataclasses import replace

    from photogram.config import MatchConfig
    from photogram.features.matching import MatchingOptions

    base, *flags = name.split("+")
    unknown = [f for f in flags if f not in ("2way", "bound", "nobound")]
    if unknown:
        raise ValueError(f"variant {name!r}: unknown suffix '+{unknown[0]}' (use +2way, +bound, +nobound)")
    search, at, checks = base.partition("@")
    extra = {}
    if at:
        if search not in ("kdtree", "ivf") or not checks.isdigit():
            raise ValueError(f"variant {name!r}: '@N' takes a positive integer, after 'kdtree' or 'ivf' only")
        extra["kdtree_checks" if search == "kdtree" else "ivf_probes"] = int(checks)
    verification = MatchConfig().verification
    if "bound" in flags or "nobound" in flags:
        verification = replace(verification, bound_by_min_inliers="bound" in flags)
    return MatchingOptions(search=search, ratio_both_ways="2way" in flags, **extra), verification


def default_variant() -> str:
    """The name of the product default (``MatchConfig()``) as a variant."""
    from photogram.config import MatchConfig

    config = MatchConfig()
    options = config.matching
    name = options.search + {"kdtree": f"@{options.kdtree_checks}", "ivf": f"@{options.ivf_probes}"}.get(
        options.search, "")
    return (name + ("+2way" if options.ratio_both_ways else "")
            + ("+bound" if getattr(config.verification, "bound_by_min_inliers", False) else ""))


def _warm_variant(variant: str) -> None:
    """Compile the matching kernels of a variant that :func:`photogram._kernels.warm_kernels` does not
    list (the two-way scan, the IVF scan, the exact distances of an approximate search) into the disk
    cache before the clock starts, by matching small random sets with its options."""
    import numpy as np

    from photogram.features.matching import match_descriptors

    rng = np.random.default_rng(0)
    d = rng.random((600, 128)).astype(np.float32)
    match_descriptors(d, (d + rng.normal(scale=0.01, size=d.shape)).astype(np.float32), parse_variant(variant)[0])


def _child_photogram(images: str, camera: str, out: str, max_size: int, guided: bool, variant: str) -> dict:
    from photogram._kernels import warm_kernels
    from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_matching

    warm_kernels(("matching", "two_view"))  # a cold numba cache is not matching time
    _warm_variant(variant)
    with Workspace(out) as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=max_size), camera_file=camera),
                                matching=MatchConfig(guided=guided, num_workers=NUM_THREADS,
                                                     matching=parse_variant(variant)[0],
                                                     verification=parse_variant(variant)[1]))
        start = time.perf_counter()
        run_matching(ws, config)
        seconds = time.perf_counter() - start
    return {"seconds": seconds}


def _child_colmap(images: str, camera: str, out: str, max_size: int, guided: bool, variant: str) -> dict:
    import pycolmap

    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = NUM_THREADS
    matching.guided_matching = guided
    start = time.perf_counter()
    pycolmap.match_exhaustive(Path(out) / "database.db", matching_options=matching, device=pycolmap.Device.cpu)
    return {"seconds": time.perf_counter() - start}


CHILDREN = {"features": _child_features, "photogram": _child_photogram, "colmap": _child_colmap}


def _run_child(kind: str, images: Path, camera: Path, out: Path, max_size: int, guided: bool,
               variant: str = "") -> dict:
    proc = subprocess.run([sys.executable, __file__, "--child", kind, str(images), str(camera), str(out),
                           str(max_size), str(int(guided)), variant], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def verified_pairs(database: Path) -> tuple[int, int, int]:
    """(pairs with a two-view geometry row, verified pairs, their total inliers) of a COLMAP database:
    verified = configuration other than UNDEFINED (0) / DEGENERATE (1) with at least one inlier."""
    with sqlite3.connect(database) as conn:
        rows = conn.execute("SELECT rows, config FROM two_view_geometries").fetchall()
    verified = [r for r, c in rows if c not in (0, 1) and r > 0]
    return len(rows), len(verified), int(sum(verified))


def _copy_for_colmap(workspace: Path, out: Path) -> None:
    """The workspace's database (features only) as ``out/database.db`` for pycolmap."""
    out.mkdir(parents=True, exist_ok=True)
    target = out / "database.db"
    with sqlite3.connect(workspace / "database.db") as src, sqlite3.connect(target) as dst:
        src.backup(dst)
    with sqlite3.connect(target) as conn:
        conn.execute("DELETE FROM matches")
        conn.execute("DELETE FROM two_view_geometries")
        conn.commit()


def run_dataset(name: str, work: Path, guided: bool, reuse: bool, variants: list[str]) -> dict | None:
    """Features once, then photogram's (each variant) and pycolmap's matching + verification on copies; None
    when absent. Rows keyed ``photogram-VARIANT`` and ``colmap``."""
    inputs = prepare(name, work)
    if inputs is None:
        return None
    images, camera, max_size = inputs
    features = work / f"{name}-features"
    marker = features / ".features-done"
    if not (reuse and marker.is_file() and marker.read_text() == f"{images} {camera} {max_size}"):
        if features.exists():
            shutil.rmtree(features)
        _run_child("features", images, camera, features, max_size, guided)
        marker.write_text(f"{images} {camera} {max_size}")
    rows = {}
    for kind, variant in [("photogram", v) for v in variants] + [("colmap", "")]:
        label = f"{kind}-{variant}" if variant else kind
        out = work / f"{name}-{label.replace('+', '_').replace('@', '_')}"
        if out.exists():
            shutil.rmtree(out)
        if kind == "photogram":
            shutil.copytree(features, out)
        else:
            _copy_for_colmap(features, out)
        result = _run_child(kind, images, camera, out, max_size, guided, variant)
        result["rows"], result["pairs"], result["inliers"] = verified_pairs(out / "database.db")
        rows[label] = result
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--datasets", default=",".join(DATASETS), help="comma-separated subset of lego,fountain")
    parser.add_argument("--guided", action="store_true", help="guided matching for both engines")
    parser.add_argument("--work", default=None, help="keep (and reuse) the feature workspaces in this folder")
    parser.add_argument("--search", default="exact,kdtree,ivf",
                        help="comma-separated photogram variants SEARCH[@N][+2way][+bound|+nobound]: "
                             "exact (brute force), kdtree (FLANN kd-trees), ivf (inverted file over k-means "
                             "cells), @N leaves per kd-tree query or cells probed per IVF query, +2way ratio "
                             "test both ways, +bound or +nobound RANSAC bounded by the minimum inlier count or "
                             "not (bounded by default); default exact,kdtree,ivf; the product default always runs")
    parser.add_argument("--child", nargs=7, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, images, camera, out, max_size, guided, variant = args.child
        print(json.dumps(CHILDREN[kind](images, camera, out, int(max_size), bool(int(guided)), variant)))
        return 0

    names = [n for n in args.datasets.split(",") if n]
    unknown = [n for n in names if n not in DATASETS]
    if unknown:
        parser.error(f"unknown data set {unknown[0]!r}; choose from {', '.join(DATASETS)}")
    default = default_variant()
    variants, seen = [], []
    for variant in [default] + [v.strip() for v in args.search.split(",") if v.strip()]:
        try:
            options = parse_variant(variant)
        except ValueError as exc:
            parser.error(str(exc))
        if options not in seen:  # a variant with the default's options (e.g. "exact" = "exact+bound") runs once
            variants.append(variant)
            seen.append(options)
    keys, extra_keys = [], []
    with tempfile.TemporaryDirectory(prefix="photogram-matching-") as tmp:
        work = Path(args.work) if args.work else Path(tmp)
        for name in names:
            rows = run_dataset(name, work, args.guided, reuse=args.work is not None, variants=variants)
            if rows is None:
                print(f"{name}: skipped, its data set is not under the shared data folder (set PHOTOGRAM_DATA)")
                keys.append(f"{name}_skipped=1")
                continue
            num_pairs = rows["colmap"]["rows"] or rows[f"photogram-{default}"]["rows"]
            print(f"{name}: exhaustive, {num_pairs} pairs, the same SIFT features, guided={args.guided}, "
                  f"{NUM_THREADS} workers each")
            colmap = rows["colmap"]
            for label, r in rows.items():
                ratio = "" if label == "colmap" else f"  time ratio vs pycolmap {r['seconds'] / colmap['seconds']:5.2f}"
                print(f"  {label:22s} {r['seconds']:7.1f} s  ({1e3 * r['seconds'] / max(r['rows'], 1):6.1f} ms/pair)  "
                      f"verified pairs {r['pairs']:4d}  inliers {r['inliers']:7d}{ratio}")
            print("  (target: time ratio <= 1.0 with at least pycolmap's inliers)")
            for variant in variants:
                r = rows[f"photogram-{variant}"]
                tag = "" if variant == default else "_" + variant.replace("+", "_").replace("@", "_")
                out = keys if variant == default else extra_keys
                out += [f"matching_time_ratio_vs_colmap_{name}{tag}={r['seconds'] / colmap['seconds']:.2f}",
                        f"{name}_pairs{tag}={r['pairs']}", f"{name}_inliers{tag}={r['inliers']}"]
                if variant == default:
                    out += [f"colmap_{name}_pairs={colmap['pairs']}", f"colmap_{name}_inliers={colmap['inliers']}"]
    ratios = sorted(keys, key=lambda k: not k.startswith("matching_time_ratio"))
    print("RESULT " + " ".join(ratios + extra_keys))
    return 0


if __name__ == "__main__":
    sys.exit(main())
