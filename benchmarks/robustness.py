"""Robustness on hard inputs, photogram vs pycolmap, side by side (issue 18).

Both get the same images and known intrinsics (held fixed), SIFT on the CPU with the same maximum image
size and feature count, exhaustive matching and incremental mapping; each engine runs in its own
process, as in ``benchmarks/pipeline.py``. Rows:

- ``lego``: nerf-synthetic lego, 25 views, K from ``camera_angle_x``; the RGBA renders are composited on
  black (``--lego-background``; their transparent pixels are black already, which is what photogram
  reads from the raw files); DSP-SIFT and guided matching for both (as tests/real/test_lego.py).
- ``temple``, ``temple-250``: Middlebury templeRing, 19 views, 640x480, all features / at most 250.
- ``fountain-300``, ``herzjesu-300``: Strecha fountain-P11 and Herz-Jesu-P8 at 1600 px with at most
  300 features per image (feature-poor versions of real scenes).
- ``low-texture``: :func:`photogram.scene.hard_scenes.low_texture_object_ring`, a plain object on a dark
  background, 48 views on a ring, about 250 features per view.
- ``repeated``: :func:`photogram.scene.hard_scenes.repeated_windows_facade`, a façade of identical
  windows and sills, 24 views walking along it.

Per row and engine: images registered in the largest model (and the number of models), images
correctly posed (rotation error ≤ 2° and camera centre within 15 % of the true centres' spread, after
a Sim3 alignment of the camera centres to the truth made robust to wrongly posed views by RANSAC over
triples of images: see :func:`correctly_posed`), the count by the rotation condition alone, the median
rotation error after the plain (all-images) alignment of :func:`photogram.evaluation.evaluate`, the
median relative rotation error of all registered pairs (alignment-free, from the same function) and the
mapping time.

Run: ``python benchmarks/robustness.py [--rows lego,temple] [--work DIR] [--max-image-size PX]``;
with ``--work`` the workspaces are kept and a finished engine run with the same options is reused
(rendered scenes are reused too: empty DIR after changing :mod:`photogram.scene.hard_scenes`).
``--max-images N`` and ``--num-views N`` make quick checks on fewer images.
The last line is ``RESULT lego_registered=… lego_correct=… rows_at_least_colmap=… rows=…
colmap_lego_registered=…`` (rows_at_least_colmap: rows where photogram's correctly posed count is at
least COLMAP's).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROWS = ("lego", "temple", "temple-250", "fountain-300", "herzjesu-300", "low-texture", "repeated")
MAX_ROTATION_ERROR_DEG = 2.0


@dataclass(frozen=True)
class Row:
    """One benchmark row: where its images come from and the options both engines get."""

    name: str
    source: str  # "lego", "middlebury", "strecha:<folder>", "scene:<builder>"
    max_image_size: int
    max_features: int = 8192
    dsp: bool = False
    guided: bool = False
    num_views: int | None = None  # synthetic scenes
    background: str = "black"  # lego: composite the RGBA renders on "black" or "white"


def row_spec(name: str) -> Row:
    return {
        "lego": Row("lego", "lego", 800, dsp=True, guided=True),
        "temple": Row("temple", "middlebury", 640),
        "temple-250": Row("temple-250", "middlebury", 640, max_features=250),
        "fountain-300": Row("fountain-300", "strecha:strecha-fountain-P11", 1600, max_features=300),
        "herzjesu-300": Row("herzjesu-300", "strecha:strecha-Herz-Jesu-P8", 1600, max_features=300),
        "low-texture": Row("low-texture", "scene:low_texture_object_ring", 640, num_views=48),
        "repeated": Row("repeated", "scene:repeated_windows_facade", 640, num_views=24),
    }[name]


# ----------------------------------------------------------------------------------------- inputs


def _scene(row: Row):
    from photogram.scene import hard_scenes

    builder = getattr(hard_scenes, row.source.partition(":")[2])
    return builder(np.random.default_rng(0), num_views=row.num_views)


def prepare_inputs(row: Row, folder: Path, max_images: int | None):
    """(image folder, camera file, ground truth keyed by image name) of ``row``, writing what is needed
    (composited lego views, rendered scenes, camera files, a subset of links) under ``folder``; None
    when the dataset is absent."""
    from photogram.datasets.strecha import shared_data_dir
    from photogram.evaluation import GroundTruthCamera, read_ground_truth
    from photogram.io.images import list_images

    data = shared_data_dir()
    folder.mkdir(parents=True, exist_ok=True)
    if row.source == "lego":
        lego = data / "nerf-synthetic-lego-subset" / "lego"
        if not lego.is_dir():
            return None
        transforms = lego / "transforms_train.json"
        images = folder / "images"
        _composite_rgba(lego / "train", images, row.background)
        focal = 400.0 / math.tan(0.5 * json.loads(transforms.read_text())["camera_angle_x"])
        camera = folder / "camera.txt"
        camera.write_text(f"1 PINHOLE 800 800 {focal:.10g} {focal:.10g} 400 400\n")
        truth = read_ground_truth(f"nerf:{transforms}")
    elif row.source == "middlebury":
        images = data / "middlebury-templeRing-subset" / "templeRing"
        if not images.is_dir():
            return None
        camera = images / "templeR_par.txt"
        truth = read_ground_truth(f"middlebury:{camera}")
    elif row.source.startswith("strecha:"):
        root = data / row.source.partition(":")[2]
        images = root / "images"
        if not images.is_dir():
            return None
        camera = root / "gt_dense_cameras" / "0000.jpg.camera"
        truth = read_ground_truth(f"strecha:{root / 'gt_dense_cameras'}")
    else:
        scene = _scene(row)
        images, camera = folder / "images", folder / "camera.txt"
        if not all((images / n).is_file() for n in scene.names) or not camera.is_file():
            scene.write(folder)
        truth = {n: GroundTruthCamera(p, scene.camera.focal_length, scene.camera.width, scene.camera.height)
                 for n, p in zip(scene.names, scene.cams_from_world, strict=True)}
    files = list_images(images)
    if max_images:
        subset = folder / f"first-{max_images}"
        subset.mkdir(exist_ok=True)
        for f in files[:max_images]:
            if not (subset / f.name).exists():
                (subset / f.name).symlink_to(f.resolve())
        images, files = subset, files[:max_images]
    names = {f.name for f in files}
    return images, camera, {n: gt for n, gt in truth.items() if n in names}


def _composite_rgba(src: Path, dst: Path, background: str) -> None:
    """RGBA PNGs of ``src`` composited on white or black into 8-bit RGB PNGs in ``dst`` (same names)."""
    import cv2

    dst.mkdir(parents=True, exist_ok=True)
    marker = dst / ".background"
    if marker.is_file() and marker.read_text() == background:
        return
    bg = 255.0 if background == "white" else 0.0
    for f in sorted(src.glob("*.png")):
        im = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
        if im.ndim == 3 and im.shape[2] == 4:
            a = im[..., 3:4].astype(np.float64) / 255.0
            im = np.clip(im[..., :3] * a + bg * (1.0 - a) + 0.5, 0, 255).astype(np.uint8)
        cv2.imwrite(str(dst / f.name), im)
    marker.write_text(background)


# ----------------------------------------------------------------------------------------- engines


def _child_photogram(images: str, camera: str, out: str, opts: dict) -> dict:
    from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
    from photogram.features.sift import SiftOptions
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features, run_mapping, run_matching

    times = {}
    sift = SiftOptions(max_image_size=opts["max_image_size"], max_num_features=opts["max_features"],
                       domain_size_pooling=opts["dsp"])
    with Workspace(out) as ws:
        start = time.perf_counter()
        config = PipelineConfig(features=FeatureConfig(sift=sift, camera_file=camera),
                                matching=MatchConfig(guided=opts["guided"]))  # the known K is kept
        run_features(ws, config, images)
        times["features"] = time.perf_counter() - start
        start = time.perf_counter()
        run_matching(ws, config)
        times["matching"] = time.perf_counter() - start
        start = time.perf_counter()
        models = run_mapping(ws, config, images=images).models
        times["mapping"] = time.perf_counter() - start
    sizes = [len(m.registered_image_ids()) for m in models]
    best = int(np.argmax(sizes)) if sizes else None
    return {"times": times, "model": None if best is None else str(Path(out) / "sparse" / str(best)),
            "num_models": len(models)}


def _child_colmap(images: str, camera: str, out: str, opts: dict) -> dict:
    from colmap_peer import run_colmap_known_camera

    return run_colmap_known_camera(images, camera, out, opts["max_image_size"], opts["max_features"], opts["dsp"],
                                   opts["guided"])


def run_engine(kind: str, images: Path, camera: Path, out: Path, opts: dict, reuse: bool) -> dict:
    """Run one engine in a child process (or reuse its finished run in ``out`` with the same options);
    returns the child's result, with ``error`` set when it failed."""
    result_file = out / "result.json"
    key = {"images": str(images), "camera": str(camera), **opts}
    if reuse and result_file.is_file():
        old = json.loads(result_file.read_text())
        if old.get("key") == key and not old.get("error"):
            old["reused"] = True
            return old
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    log = out / "log.txt"
    with log.open("w") as f:
        proc = subprocess.run([sys.executable, __file__, "--child", kind, str(images), str(camera), str(out),
                               json.dumps(opts)], stdout=f, stderr=subprocess.STDOUT, text=True)
    if proc.returncode != 0 or not result_file.is_file():
        tail = log.read_text(errors="replace")[-1500:]
        result = {"error": f"{kind} exited with {proc.returncode}: {tail}", "times": {}, "model": None,
                  "num_models": 0}
    else:
        result = json.loads(result_file.read_text())
    result["key"] = key
    result_file.write_text(json.dumps(result, indent=2))
    return result


# ----------------------------------------------------------------------------------------- evaluation


def correctly_posed(rec, truth: dict, max_deg: float = MAX_ROTATION_ERROR_DEG, max_centre_rel: float = 0.15,
                    max_triples: int = 3000) -> tuple[int, int]:
    """(correctly posed, rotation-only) counts of the registered images of ``rec`` after a robust Sim3
    alignment of the camera centres to ``truth``; (0, 0) with fewer than 3 registered images with
    ground truth.

    Correctly posed: rotation error at most ``max_deg`` and centre error at most ``max_centre_rel``
    times the RMS spread of the true centres about their mean. Rotation-only: the rotation condition
    alone. The rotation condition alone misses the typical repeated-structure failure: on the façade
    every view faces the wall with nearly the same rotation, and a view registered one window along
    has the right rotation and a centre 1.6 m off.

    The alignment, robust to wrongly posed views (lego's views flipped by 180 degrees would tilt a
    least-squares fit for all the others): Umeyama on every registered image (as
    :func:`photogram.evaluation.evaluate`), and RANSAC over triples of images (every triple, or
    ``max_triples`` drawn with a fixed seed) scored by the correctly posed count and refitted on its
    consensus; each count is the largest any of these alignments gives.
    """
    from photogram.geometry.rigid import umeyama

    names = sorted(n for n in (rec.images[i].name for i in rec.registered_image_ids()) if n in truth)
    by_name = {rec.images[i].name: rec.images[i] for i in rec.registered_image_ids()}
    if len(names) < 3:
        return 0, 0
    poses = [by_name[n].cam_from_world for n in names]
    gt = [truth[n].cam_from_world for n in names]
    rotations = np.stack([p.rotation for p in poses])
    gt_rotations = np.stack([g.rotation for g in gt])
    centers = np.stack([p.projection_center() for p in poses])
    gt_centers = np.stack([g.projection_center() for g in gt])
    max_centre_error = max_centre_rel * np.sqrt(np.mean(np.sum((gt_centers - gt_centers.mean(axis=0)) ** 2, axis=1)))
    cos_max = math.cos(math.radians(max_deg))
    n = len(names)

    def inliers(subset) -> tuple[np.ndarray, np.ndarray]:
        """(rotation within max_deg, also centre within max_centre_error) after Umeyama on ``subset``."""
        try:
            sim = umeyama(centers[subset], gt_centers[subset])
        except (ValueError, np.linalg.LinAlgError):  # collinear or coincident centres
            return np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        aligned = rotations @ sim.rotation.T  # the rotation of Sim3.transform_pose
        cos = 0.5 * (np.einsum("nij,nij->n", aligned, gt_rotations) - 1.0)
        rotation_ok = cos >= cos_max
        centre_ok = np.linalg.norm(sim.apply(centers) - gt_centers, axis=1) <= max_centre_error
        return rotation_ok, rotation_ok & centre_ok

    rotation_only, correct = (int(m.sum()) for m in inliers(np.arange(n)))
    if correct == n:
        return correct, rotation_only
    triples = list(itertools.combinations(range(n), 3))
    if len(triples) > max_triples:
        rng = np.random.default_rng(0)
        triples = [tuple(rng.choice(n, size=3, replace=False)) for _ in range(max_triples)]
    for t in triples:
        rotation_ok, joint = inliers(list(t))
        rotation_only = max(rotation_only, int(rotation_ok.sum()))
        while joint.sum() > max(correct, 2):  # a larger consensus: keep it, refit on it (local optimisation)
            correct = int(joint.sum())
            rotation_ok, joint = inliers(np.flatnonzero(joint))
            rotation_only = max(rotation_only, int(rotation_ok.sum()))
    return correct, rotation_only


@dataclass
class EngineRow:
    registered: int = 0
    num_models: int = 0
    correct: int = 0
    rotation_ok: int = 0
    rre_median_deg: float = float("nan")
    rotation_median_deg: float = float("nan")
    mapping_s: float = float("nan")
    total_s: float = float("nan")
    error: str | None = None
    notes: list[str] = field(default_factory=list)


def evaluate_engine(result: dict, truth: dict) -> EngineRow:
    from photogram.evaluation import evaluate
    from photogram.io.colmap_model import read_model

    out = EngineRow(num_models=result.get("num_models", 0), error=result.get("error"))
    times = result.get("times", {})
    out.mapping_s = times.get("mapping", float("nan"))
    out.total_s = sum(times.values()) if times else float("nan")
    if not result.get("model"):
        return out
    rec = read_model(result["model"])
    out.registered = len(rec.registered_image_ids())
    out.correct, out.rotation_ok = correctly_posed(rec, truth)
    try:
        ev = evaluate(rec, truth)
        out.rre_median_deg = ev.relative_rotation_error_median_deg
        out.rotation_median_deg = ev.rotation_error_median_deg
    except ValueError as err:  # fewer than 3 registered images with ground truth
        out.notes.append(str(err))
    return out


# ----------------------------------------------------------------------------------------- report


def _fmt(v: float, digits: int = 2) -> str:
    return "-" if v is None or not np.isfinite(v) else f"{v:.{digits}f}"


def _engine_cells(e: EngineRow, n: int) -> str:
    if e.error and not e.registered:
        return f"{'failed':>11} {'':>7} {'':>5} {'':>7} {'':>8} {'':>7}"
    reg = f"{e.registered}/{n} ({e.num_models})"
    return (f"{reg:>11} {e.correct:>7} {e.rotation_ok:>5} {_fmt(e.rotation_median_deg, 2):>7} "
            f"{_fmt(e.rre_median_deg, 3):>8} {_fmt(e.mapping_s, 1):>7}")


def print_table(results: list[tuple[Row, int, EngineRow, EngineRow]]) -> None:
    cols = f"{'reg(models)':>11} {'correct':>7} {'rot<2':>5} {'rot med':>7} {'RRE med':>8} {'map s':>7}"
    print(f"\n{'':<13} {'':>5} {'':>5} {'':>5} | {'photogram':<{len(cols)}} | {'COLMAP':<{len(cols)}}")
    print(f"{'row':<13} {'views':>5} {'size':>5} {'feat':>5} | {cols} | {cols}")
    for row, n, ours, theirs in results:
        print(f"{row.name:<13} {n:>5} {row.max_image_size:>5} {row.max_features:>5} | {_engine_cells(ours, n)} | "
              f"{_engine_cells(theirs, n)}")
    print(f"  reg: images in the largest model (number of models); correct: rotation error <= "
          f"{MAX_ROTATION_ERROR_DEG:g} deg and centre error <= 15 % of the true centres' spread after a robust "
          "Sim3 alignment; rot<2: the rotation condition alone; rot med: median rotation error (deg) after the "
          "Sim3 alignment of all registered images; RRE med: median relative rotation error (deg) of registered "
          "pairs; map s: mapping time")
    for row, _, ours, theirs in results:
        for who, e in (("photogram", ours), ("COLMAP", theirs)):
            if e.error:
                print(f"  {row.name} {who}: {e.error.strip().splitlines()[-1][:300]}")
            for note in e.notes:
                print(f"  {row.name} {who}: {note}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rows", default=",".join(ROWS), help=f"comma-separated rows (default all: {','.join(ROWS)})")
    parser.add_argument("--work", default=None, help="keep the workspaces here and reuse finished runs")
    parser.add_argument("--max-image-size", type=int, default=None,
                        help="detection size for every row (default: each row's own, see the docstring)")
    parser.add_argument("--max-images", type=int, default=None,
                        help="only the first N images of each row (quick checks)")
    parser.add_argument("--num-views", type=int, default=None, help="views of the rendered scenes (default 48 / 24)")
    parser.add_argument("--lego-background", choices=("black", "white"), default="black")
    parser.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, images, camera, out, opts = args.child
        result = (_child_photogram if kind == "photogram" else _child_colmap)(images, camera, out, json.loads(opts))
        (Path(out) / "result.json").write_text(json.dumps(result))
        return 0

    names = [r.strip() for r in args.rows.split(",") if r.strip()]
    unknown = [r for r in names if r not in ROWS]
    if unknown:
        parser.error(f"unknown rows {unknown}; choose from {', '.join(ROWS)}")
    tmp = None
    if args.work is None:
        tmp = tempfile.TemporaryDirectory(prefix="photogram-robustness-")
        work = Path(tmp.name)
    else:
        work = Path(args.work)
    results = []
    try:
        for name in names:
            row = row_spec(name)
            if args.max_image_size:
                row = dataclasses.replace(row, max_image_size=args.max_image_size)
            if args.num_views and row.num_views:
                row = dataclasses.replace(row, num_views=args.num_views)
            tag = row.name + (f"-v{row.num_views}" if row.num_views else "")
            if row.source == "lego":
                row = dataclasses.replace(row, background=args.lego_background)
                tag += f"-{row.background}"
            folder = work / tag
            inputs = prepare_inputs(row, folder, args.max_images)
            if inputs is None:
                print(f"{name}: skipped, dataset not found (set PHOTOGRAM_DATA)", flush=True)
                continue
            images, camera, truth = inputs
            opts = {"max_image_size": row.max_image_size, "max_features": row.max_features, "dsp": row.dsp,
                    "guided": row.guided}
            evals = []
            for kind in ("photogram", "colmap"):
                result = run_engine(kind, images, camera, folder / kind, opts, reuse=args.work is not None)
                evals.append(evaluate_engine(result, truth))
            results.append((row, len(truth), *evals))
            ours, theirs = evals
            print(f"{name}: photogram {ours.registered}/{len(truth)} registered, {ours.correct} correct, "
                  f"RRE {_fmt(ours.rre_median_deg, 3)} deg, mapping {_fmt(ours.mapping_s, 1)} s | COLMAP "
                  f"{theirs.registered}/{len(truth)} ({theirs.num_models} models), {theirs.correct} correct, RRE "
                  f"{_fmt(theirs.rre_median_deg, 3)} deg, mapping {_fmt(theirs.mapping_s, 1)} s", flush=True)
    finally:
        if tmp is not None:
            tmp.cleanup()
    print_table(results)
    lego = next(((o, t) for r, _, o, t in results if r.name == "lego"), None)
    at_least = sum(o.correct >= t.correct for _, _, o, t in results)
    lego_reg, lego_ok, colmap_reg = (("na",) * 3 if lego is None else
                                     (lego[0].registered, lego[0].correct, lego[1].registered))
    print(f"RESULT lego_registered={lego_reg} lego_correct={lego_ok} rows_at_least_colmap={at_least} "
          f"rows={len(results)} colmap_lego_registered={colmap_reg}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
