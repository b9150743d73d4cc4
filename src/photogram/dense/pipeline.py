"""The dense stage: undistortion → depth maps → fusion → mesh, resumable and parallel over images.

:func:`densify_workspace` works on a workspace (``photogram dense WORKSPACE``): model ``sparse/<k>`` is
undistorted into ``dense/<k>/`` (``images/``, ``sparse/``: :func:`photogram.undistort.undistort_workspace`),
then :func:`dense_reconstruct` writes there (depth maps by the plane sweep or, with
``DenseConfig.method = "patchmatch"``, by PatchMatch)::

    dense/<k>/depth_maps/<name>.depth.npy    (H, W) float32 depth, NaN = invalid
              <name>.normal.npy              (H, W, 3) float32 camera-frame normals
              <name>.conf.npy                (H, W) float32 aggregated NCC
              <name>.json                    config hash, sources, depth range, time (written last)
    dense/<k>/fused.ply, fused.ply.vis       fused points (:mod:`photogram.dense.fusion`)
    dense/<k>/meshed.ply, meshed.obj         the mesh (:mod:`photogram.dense.mesh`)

and the workspace gets ``reports/dense.json`` and the pictures ``reports/dense_fused.png`` and
``reports/dense_mesh.png``. In the pipeline the mesh is its own stage: :func:`mesh_workspace` meshes
``fused.ply`` (``reports/mesh.json``), skipped when the points and its options are unchanged.

A depth map whose ``.json`` holds the same hash (same options, cameras, poses, sources and depth range)
and sound maps (:func:`check_depth_files`: readable, float32, the right shapes, valid values) is not
recomputed, so an interrupted run resumes; a cached map that fails the check is recomputed with a
warning naming the file; depth maps are computed in ``num_workers`` processes (one per core by default,
each with one OpenCV thread), and the fusion memory-maps them from disk. An image with no usable source
view gets no depth map and a warning; a workspace without a sparse model is an error that says so.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.dense.fusion import FusedPoints, FusionOptions, FusionView, fuse_depth_maps, write_fused
from photogram.dense.mesh import Mesh, MeshOptions, mesh_from_points, write_mesh
from photogram.dense.neighbours import NeighbourOptions, depth_ranges, select_neighbours
from photogram.dense.patchmatch import PatchMatchOptions, patchmatch_depth
from photogram.dense.planesweep import PlaneSweepOptions, plane_sweep_depth
from photogram.executor import peak_rss_mb
from photogram.geometry.rigid import Rigid3
from photogram.io.workspace import atomic_write_bytes, atomic_write_json, config_hash
from photogram.progress import progress
from photogram.scene.reconstruction import Reconstruction

__all__ = ["DENSE_METHODS", "DenseConfig", "DenseReport", "MeshReport", "check_depth_files", "dense_reconstruct",
           "densify_workspace", "mesh_workspace"]

logger = logging.getLogger(__name__)

DENSE_METHODS = ("sweep", "patchmatch")


@dataclass(frozen=True)
class DenseConfig:
    """Configuration of the dense stage.

    Attributes:
        max_image_size: depth maps are computed at this longest side (images are downscaled, never
            enlarged).
        depth_margin: the sparse points' depth range is widened by this fraction.
        method: how the depth maps are computed: "sweep" (fronto-parallel plane sweep,
            :mod:`photogram.dense.planesweep`) or "patchmatch" (slanted planes started from the sweep
            at a coarse size, :mod:`photogram.dense.patchmatch`).
        neighbours, sweep, patchmatch, fusion, mesh: the options of each step.
        make_mesh: mesh the fused points.
        num_workers: depth-map processes (0: one per core; 1: in this process).
    """

    max_image_size: int = 1600
    depth_margin: float = 0.2
    method: str = "sweep"
    neighbours: NeighbourOptions = field(default_factory=NeighbourOptions)
    sweep: PlaneSweepOptions = field(default_factory=PlaneSweepOptions)
    patchmatch: PatchMatchOptions = field(default_factory=PatchMatchOptions)
    fusion: FusionOptions = field(default_factory=FusionOptions)
    mesh: MeshOptions = field(default_factory=MeshOptions)
    make_mesh: bool = True
    num_workers: int = 0

    def __post_init__(self) -> None:
        if self.method not in DENSE_METHODS:
            raise ValueError(f"dense method must be one of {', '.join(DENSE_METHODS)}, got {self.method!r}")


@dataclass
class DenseReport:
    """What the dense stage did (times in seconds, memory in MiB)."""

    depth_maps: dict[str, str] = field(default_factory=dict)  # name -> "computed" | "reused"
    skipped: dict[str, str] = field(default_factory=dict)  # name -> why no depth map
    recomputed: dict[str, str] = field(default_factory=dict)  # name -> why its cached maps were not used
    num_points: int = 0
    num_vertices: int = 0
    num_faces: int = 0
    mesh_method: str | None = None
    median_reprojection_px: float | None = None
    median_depth_error: float | None = None
    seconds: dict[str, float] = field(default_factory=dict)
    peak_memory_mib: float = 0.0
    files: dict[str, str] = field(default_factory=dict)
    fused: FusedPoints | None = None
    mesh: Mesh | None = None

    def to_json(self) -> dict[str, Any]:
        out = {k: v for k, v in dataclasses.asdict(self).items() if k not in ("fused", "mesh")}
        return json.loads(json.dumps(out, default=float))

    def lines(self) -> list[str]:
        computed = sum(v == "computed" for v in self.depth_maps.values())
        rows = [f"depth maps: {len(self.depth_maps)} ({computed} computed, {len(self.depth_maps) - computed} "
                f"reused), {len(self.skipped)} images without one",
                f"fused points: {self.num_points}" + (
                    f", median reprojection consistency {self.median_reprojection_px:.3f} px, median relative "
                    f"depth disagreement {100 * self.median_depth_error:.3f} %" if self.num_points else "")]
        if self.mesh_method:
            rows.append(f"mesh ({self.mesh_method}): {self.num_vertices} vertices, {self.num_faces} faces")
        rows.append("time: " + ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items())
                    + f"; peak memory {self.peak_memory_mib:.0f} MiB")
        rows += [f"  {name}: no depth map ({why})" for name, why in sorted(self.skipped.items())]
        rows += [f"  {name}: recomputed ({why})" for name, why in sorted(self.recomputed.items())]
        return rows


def _safe_name(name: str) -> str:
    return name.replace("/", "__").replace("\\", "__")


def _scaled(camera: Camera, max_size: int) -> Camera:
    scale = min(1.0, max_size / max(camera.width, camera.height))
    return camera.copy() if scale >= 1.0 else camera.rescaled(scale)


def _load_image(path: Path, camera: Camera) -> np.ndarray:
    from photogram.io.images import read_image

    image = read_image(path)
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    if image.dtype != np.uint8:
        f = image.astype(np.float64)
        image = np.clip(255 * (f - f.min()) / max(f.max() - f.min(), 1e-12), 0, 255).astype(np.uint8)
    image = image[:, :, :3]
    if (image.shape[1], image.shape[0]) != (camera.width, camera.height):
        image = cv2.resize(image, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    return image


def _pose(pose: Rigid3) -> list[float]:
    return [*pose.rotation.ravel().tolist(), *pose.translation.tolist()]


def _save_npy(path: Path, array: np.ndarray) -> None:
    import io

    buf = io.BytesIO()
    np.save(buf, array)
    atomic_write_bytes(path, buf.getvalue(), fsync=False)


_MAP_KINDS = ("depth", "normal", "conf")


def check_depth_files(stem: Path, width: int, height: int) -> str | None:
    """Why the cached maps ``<stem>.depth/.normal/.conf.npy`` of a ``width`` x ``height`` depth map
    cannot be used, naming the file; None when all three are sound.

    Checks: each file readable as a float32 ``.npy`` (no pickle) of shape (H, W), (H, W, 3), (H, W);
    depth positive where finite, NaN elsewhere (no inf); normals all-finite or all-NaN per pixel, unit
    length where finite; confidence (aggregated NCC) in [-1, 1] exactly where the depth is valid.
    """
    shapes = {"depth": (height, width), "normal": (height, width, 3), "conf": (height, width)}
    arrays = {}
    for kind in _MAP_KINDS:
        path = stem.with_name(f"{stem.name}.{kind}.npy")
        if not path.is_file():
            return f"{path}: missing"
        try:
            array = np.load(path, allow_pickle=False)
        except Exception as err:  # truncated, random bytes, a pickle...: numpy names no file
            return f"{path}: unreadable ({type(err).__name__}: {err})"
        if not isinstance(array, np.ndarray) or array.dtype != np.float32:
            return f"{path}: dtype {getattr(array, 'dtype', type(array).__name__)}, expected float32"
        if array.shape != shapes[kind]:
            return f"{path}: shape {array.shape}, expected {shapes[kind]} for a {width}x{height} depth map"
        arrays[kind] = array
    depth, normal, conf = arrays["depth"], arrays["normal"], arrays["conf"]
    valid = np.isfinite(depth)
    name = stem.name
    if np.any(np.isinf(depth)) or np.any(depth[valid] <= 0):
        return f"{stem.with_name(name + '.depth.npy')}: depths must be positive or NaN (invalid)"
    finite = np.isfinite(normal)
    norms = np.linalg.norm(normal[finite.all(axis=2)], axis=1)
    if (np.any(np.isinf(normal)) or np.any(finite.any(axis=2) != finite.all(axis=2))
            or np.any(np.abs(norms - 1.0) > 1e-3)):
        return f"{stem.with_name(name + '.normal.npy')}: normals must be unit vectors or NaN"
    if np.any(np.isfinite(conf) != valid):
        return f"{stem.with_name(name + '.conf.npy')}: the confidence must be finite exactly where the depth is valid"
    if np.any(np.abs(conf[valid]) > 1.0 + 1e-4):
        return f"{stem.with_name(name + '.conf.npy')}: confidence (NCC) values outside [-1, 1]"
    return None


def _depth_task(task: dict[str, Any]) -> dict[str, Any]:
    """Compute and write one depth map (runs in a worker process)."""
    start = time.perf_counter()
    ref_cam = Camera("PINHOLE", *task["camera"])
    ref = _load_image(Path(task["image"]), ref_cam)
    cams, imgs, poses = [], [], []
    for src in task["sources"]:
        cam = Camera("PINHOLE", *src["camera"])
        cams.append(cam)
        imgs.append(_load_image(Path(src["image"]), cam))
        poses.append(Rigid3(np.reshape(src["pose"][:9], (3, 3)), src["pose"][9:]))
    pose = Rigid3(np.reshape(task["pose"][:9], (3, 3)), task["pose"][9:])
    if task.get("method", "sweep") == "patchmatch":
        dm = patchmatch_depth(ref, ref_cam, pose, imgs, cams, poses, tuple(task["depth_range"]),
                              PatchMatchOptions(**task["patchmatch"]), sweep_options=PlaneSweepOptions(**task["sweep"]))
    else:
        dm = plane_sweep_depth(ref, ref_cam, pose, imgs, cams, poses, tuple(task["depth_range"]),
                               PlaneSweepOptions(**task["sweep"]))
    stem = Path(task["stem"])
    _save_npy(stem.with_name(stem.name + ".depth.npy"), dm.depth)
    _save_npy(stem.with_name(stem.name + ".normal.npy"), dm.normal)
    _save_npy(stem.with_name(stem.name + ".conf.npy"), dm.confidence)
    seconds = time.perf_counter() - start
    info = {"hash": task["hash"], "sources": [s["name"] for s in task["sources"]],
            "depth_range": task["depth_range"], "num_depths": dm.num_depths,
            "valid_fraction": float(np.mean(np.isfinite(dm.depth))), "seconds": seconds}
    atomic_write_json(stem.with_name(stem.name + ".json"), info, fsync=False)
    return {"name": task["name"], **info}


def _worker_init() -> None:
    import numba

    cv2.setNumThreads(1)
    numba.set_num_threads(1)  # one process per core already


def dense_reconstruct(reconstruction: Reconstruction, image_dir: str | os.PathLike, output_dir: str | os.PathLike,
                      config: DenseConfig | None = None, temperature=None) -> DenseReport:
    """Depth maps, fused points and a mesh of a model with pinhole (undistorted) cameras.

    Args:
        reconstruction: the model (PINHOLE or SIMPLE_PINHOLE cameras, e.g. from
            :func:`photogram.undistort.undistort_workspace`), with sparse points (they give the
            source views and the depth ranges).
        image_dir: its images.
        output_dir: where ``depth_maps/``, ``fused.ply(.vis)`` and ``meshed.ply/.obj`` go.
        config: the options.
        temperature: optional hook ``image_name -> (H, W) temperature image at the image's size or
            None`` (thermal sequences); it is resampled to the depth maps' size.
    Returns:
        the :class:`DenseReport` (with the fused points and the mesh).
    Raises:
        ValueError: a camera is not a pinhole camera; no image has a depth map.
    """
    config = config or DenseConfig()
    out = Path(output_dir)
    depth_dir = out / "depth_maps"
    depth_dir.mkdir(parents=True, exist_ok=True)
    report = DenseReport()
    for cam in reconstruction.cameras.values():
        if cam.model not in ("PINHOLE", "SIMPLE_PINHOLE"):
            raise ValueError(f"dense: camera {cam.camera_id} is {cam.model}; the dense stage needs undistorted "
                             "PINHOLE cameras (run photogram undistort first)")
    start = time.perf_counter()
    neighbours = select_neighbours(reconstruction, config.neighbours)
    ranges = depth_ranges(reconstruction, config.depth_margin)
    cameras = {iid: _scaled(reconstruction.cameras[reconstruction.images[iid].camera_id], config.max_image_size)
               for iid in reconstruction.registered_image_ids()}
    cameras = {iid: Camera("PINHOLE", c.width, c.height, [c.focal_length_x, c.focal_length_y, *c.principal_point])
               for iid, c in cameras.items()}
    images = reconstruction.images
    sweep = dataclasses.asdict(config.sweep)
    tasks, have = [], {}
    for iid in reconstruction.registered_image_ids():
        im = images[iid]
        why = None
        if not neighbours.get(iid):
            why = "no neighbouring image shares enough sparse points at a usable angle"
        elif iid not in ranges:
            why = "too few sparse points to bound its depth range"
        if why:
            report.skipped[im.name] = why
            logger.warning(f"dense: {im.name} gets no depth map: {why}")
            continue
        cam = cameras[iid]
        sources = [{"name": images[s].name, "image": str(Path(image_dir) / images[s].name),
                    "camera": [cameras[s].width, cameras[s].height, cameras[s].params.tolist()],
                    "pose": _pose(images[s].cam_from_world)} for s in neighbours[iid]]
        task = {"name": im.name, "image": str(Path(image_dir) / im.name), "stem": str(depth_dir / _safe_name(im.name)),
                "camera": [cam.width, cam.height, cam.params.tolist()], "pose": _pose(im.cam_from_world),
                "sources": sources, "depth_range": [float(v) for v in ranges[iid]], "sweep": sweep}
        if config.method != "sweep":  # (the sweep's tasks, and so its cached maps' hashes, are unchanged)
            task |= {"method": config.method, "patchmatch": dataclasses.asdict(config.patchmatch)}
        task["hash"] = config_hash({k: v for k, v in task.items() if k not in ("image", "stem")}
                                   | {"sources": [{k: v for k, v in s.items() if k != "image"} for s in sources]})
        have[iid] = task
        marker = depth_dir / f"{_safe_name(im.name)}.json"
        done = False
        if marker.is_file():
            try:
                done = json.loads(marker.read_text()).get("hash") == task["hash"]
            except (OSError, ValueError, AttributeError):
                logger.warning(f"dense: {marker} is unreadable; recomputing the depth map of {im.name}")
        if done:
            problem = check_depth_files(depth_dir / _safe_name(im.name), cam.width, cam.height)
            if problem:
                logger.warning(f"dense: {problem}; recomputing the depth map of {im.name}")
                report.recomputed[im.name] = problem
                done = False
        if done:
            report.depth_maps[im.name] = "reused"
        else:
            tasks.append(task)
    workers = min(config.num_workers or (os.cpu_count() or 1), max(len(tasks), 1))
    if workers <= 1:
        results = map(_depth_task, tasks)
        pool = None
    else:
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init)
        results = pool.map(_depth_task, tasks)
    try:
        for result in progress(results, total=len(tasks), desc="depth maps", unit="img"):
            report.depth_maps[result["name"]] = "computed"
            logger.info("depth map %s: %d planes, %.0f %% valid, %.1f s", result["name"], result["num_depths"],
                        100 * result["valid_fraction"], result["seconds"])
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    report.seconds["depth_maps"] = time.perf_counter() - start
    if not have:
        raise ValueError(f"dense: no image of the model has a depth map ({len(report.skipped)} without a usable "
                         "neighbour)")

    start = time.perf_counter()
    cache: dict[int, np.ndarray] = {}

    def loader(iid: int):
        def load() -> np.ndarray:
            if iid not in cache:
                if len(cache) >= 8:
                    cache.pop(next(iter(cache)))
                cache[iid] = _load_image(Path(image_dir) / images[iid].name, cameras[iid])
            return cache[iid]
        return load

    views = [FusionView(iid, cameras[iid], images[iid].cam_from_world,
                        depth_dir / f"{_safe_name(images[iid].name)}.depth.npy",
                        depth_dir / f"{_safe_name(images[iid].name)}.normal.npy", loader(iid),
                        [s for s in neighbours[iid] if s in have]) for iid in have]
    temp_hook = None
    if temperature is not None:
        def temp_hook(iid: int):
            t = temperature(images[iid].name)
            if t is None:
                return None
            cam = cameras[iid]
            return cv2.resize(np.asarray(t, dtype=np.float32), (cam.width, cam.height), interpolation=cv2.INTER_LINEAR)
    fused = fuse_depth_maps(views, config.fusion, temp_hook)
    write_fused(out / "fused.ply", fused, sorted(images))
    report.fused = fused
    report.num_points = len(fused)
    report.files["fused"] = str(out / "fused.ply")
    if len(fused):
        report.median_reprojection_px = float(np.median(fused.reprojection_px))
        report.median_depth_error = float(np.median(fused.depth_error))
    report.seconds["fusion"] = time.perf_counter() - start
    if config.make_mesh and len(fused) >= 20:
        start = time.perf_counter()
        mesh = mesh_from_points(fused.points, fused.normals, fused.colors, config.mesh)
        for ext in ("ply", "obj"):
            write_mesh(out / f"meshed.{ext}", mesh)
            report.files[f"mesh_{ext}"] = str(out / f"meshed.{ext}")
        report.mesh, report.mesh_method = mesh, mesh.method
        report.num_vertices, report.num_faces = len(mesh.vertices), len(mesh.faces)
        report.seconds["mesh"] = time.perf_counter() - start
    report.peak_memory_mib = peak_rss_mb()
    return report


def _report_camera(reconstruction: Reconstruction, points: np.ndarray, width: int):
    """The camera and pose of the report's pictures: framing ``points`` from the model's cameras' side."""
    from photogram.dense.pictures import report_viewpoint

    ids = reconstruction.registered_image_ids()
    cam = reconstruction.cameras[reconstruction.images[ids[0]].camera_id]
    return report_viewpoint(cam, [reconstruction.images[i].cam_from_world for i in ids], points, width)


def write_mesh_picture(mesh: Mesh, reconstruction: Reconstruction, points: np.ndarray, path: str | os.PathLike,
                       width: int = 1024) -> str:
    """A Lambert-shaded PNG of ``mesh`` from the viewpoint of the fused ``points``' picture; returns its path."""
    from photogram.dense.pictures import mesh_picture, write_picture

    camera, pose = _report_camera(reconstruction, points, width)
    write_picture(Path(path), mesh_picture(mesh.vertices, mesh.faces, mesh.colors, camera, pose),
                  f"mesh ({mesh.method}): {len(mesh.faces)} faces")
    return str(path)


def write_pictures(report: DenseReport, reconstruction: Reconstruction, folder: str | os.PathLike,
                   prefix: str = "dense", width: int = 1024) -> dict[str, str]:
    """PNG pictures of the fused cloud and the mesh (``<prefix>_fused.png``, ``<prefix>_mesh.png``)."""
    from photogram.dense.pictures import splat_points, write_picture

    if report.fused is None or not len(report.fused):
        return {}
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    camera, pose = _report_camera(reconstruction, report.fused.points, width)
    files = {}
    path = folder / f"{prefix}_fused.png"
    write_picture(path, splat_points(report.fused.points, report.fused.colors, camera, pose, radius=1),
                  f"fused points: {report.num_points}")
    files["fused_png"] = str(path)
    if report.mesh is not None and len(report.mesh.faces):
        files["mesh_png"] = write_mesh_picture(report.mesh, reconstruction, report.fused.points,
                                               folder / f"{prefix}_mesh.png", width)
    return files


def densify_workspace(workspace: str | os.PathLike, config: DenseConfig | None = None, model_index: int = 0,
              image_dir: str | os.PathLike | None = None, temperature=None) -> DenseReport:
    """The dense stage of a workspace: undistort model ``model_index``, then :func:`dense_reconstruct`
    into ``dense/<model_index>/``; ``reports/dense.json`` and the pictures are written.

    ``temperature`` is :func:`dense_reconstruct`'s hook (image name -> temperature image of the
    undistorted image, or None): the thermal stage passes it to give the fused points temperatures.

    Raises:
        FileNotFoundError: not a workspace, or it has no sparse model ``model_index`` (run
            ``photogram reconstruct`` first), or the image folder is unknown.
    """
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace
    from photogram.undistort import UndistortOptions, undistort_workspace

    config = config or DenseConfig()
    root = Path(workspace)
    ws = Workspace(root, must_exist=True)
    model = ws.sparse_dir(model_index, create=False)
    if not any((model / f"images.{ext}").is_file() for ext in ("bin", "txt")):
        raise FileNotFoundError(f"{root}: no sparse model {model_index} (nothing in {model}); run 'photogram "
                                "reconstruct' (or 'photogram map') first")
    out = root / "dense" / str(model_index)
    start = time.perf_counter()
    digest = config_hash({"model": [(model / f).stat().st_mtime_ns for f in sorted(os.listdir(model))],
                          "image_dir": str(image_dir)})
    if not ws.is_done(f"dense_undistort_{model_index}", digest) or not (out / "sparse").is_dir():
        ws.mark_started(f"dense_undistort_{model_index}", digest)
        undistort_workspace(root, out, image_dir, model_index, UndistortOptions())
        ws.mark_done(f"dense_undistort_{model_index}", digest)
    undistort_seconds = time.perf_counter() - start
    rec = read_model(out / "sparse")
    report = dense_reconstruct(rec, out / "images", out, config, temperature)
    report.seconds = {"undistort": undistort_seconds, **report.seconds}
    report.files.update(write_pictures(report, rec, ws.reports_dir))
    atomic_write_json(ws.reports_dir / "dense.json", report.to_json())
    ws.mark_done(f"dense_{model_index}", config_hash(dataclasses.replace(config, num_workers=0)),
                 {"points": report.num_points, "faces": report.num_faces})
    return report


@dataclass
class MeshReport:
    """What the mesh stage did: ``reports/mesh.json``."""

    method: str | None = None
    num_points: int = 0
    num_vertices: int = 0
    num_faces: int = 0
    seconds: float = 0.0
    reused: bool = False
    files: dict[str, str] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"title": "Mesh", **dataclasses.asdict(self)}

    def lines(self) -> list[str]:
        return [f"mesh ({self.method}): {self.num_points} fused points -> {self.num_vertices} vertices, "
                f"{self.num_faces} faces" + (" (reused)" if self.reused else f", {self.seconds:.1f} s")]


def mesh_workspace(workspace: str | os.PathLike, options: MeshOptions | None = None,
                   model_index: int = 0) -> MeshReport:
    """The mesh stage of a workspace: a surface of ``dense/<model_index>/fused.ply``
    (:func:`photogram.dense.mesh.mesh_from_ply`) written as ``meshed.ply`` and ``meshed.obj`` beside it,
    with ``reports/mesh.json`` and the picture ``reports/dense_mesh.png``. Skipped when it already ran
    with the same options on the same fused points (and its files are there).

    Raises:
        FileNotFoundError: no fused points (run the dense stage first).
        ValueError: the fused points have too few oriented points to mesh.
    """
    from photogram.dense.mesh import mesh_from_ply
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    options = options or MeshOptions()
    root = Path(workspace)
    ws = Workspace(root, must_exist=True)
    out = root / "dense" / str(model_index)
    fused = out / "fused.ply"
    if not fused.is_file():
        raise FileNotFoundError(f"{root}: no fused points {fused}; run 'photogram dense {root}' first")
    import hashlib

    with open(fused, "rb") as handle:  # the bytes, not the time: a dense re-run with the same result keeps the mesh
        points_digest = hashlib.file_digest(handle, "sha256").hexdigest()
    digest = config_hash({"mesh": dataclasses.asdict(options), "fused": points_digest})
    report_path = ws.reports_dir / "mesh.json"
    stage = f"mesh_{model_index}"
    if ws.is_done(stage, digest) and report_path.is_file() and (out / "meshed.ply").is_file():
        try:
            fields = {k: v for k, v in json.loads(report_path.read_text()).items() if k != "title"}
            return dataclasses.replace(MeshReport(**fields), reused=True)
        except (OSError, ValueError, TypeError):
            pass  # an unreadable report: meshed again
    ws.mark_started(stage, digest)
    start = time.perf_counter()
    mesh, cloud = mesh_from_ply(fused, options)
    report = MeshReport(mesh.method, len(cloud["points"]), len(mesh.vertices), len(mesh.faces))
    for ext in ("ply", "obj"):
        write_mesh(out / f"meshed.{ext}", mesh)
        report.files[f"mesh_{ext}"] = str(out / f"meshed.{ext}")
    report.seconds = time.perf_counter() - start
    if len(mesh.faces):
        report.files["mesh_png"] = write_mesh_picture(mesh, read_model(out / "sparse"), cloud["points"],
                                                      ws.reports_dir / "dense_mesh.png")
    atomic_write_json(report_path, report.to_json())
    ws.mark_done(stage, digest, {"faces": report.num_faces})
    return report
