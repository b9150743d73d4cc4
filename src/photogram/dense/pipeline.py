"""The dense stage: undistortion → depth maps → fusion → mesh, resumable and parallel over images.

:func:`densify_workspace` works on a workspace (``photogram dense WORKSPACE``): model ``sparse/<k>`` is
undistorted into ``dense/<k>/`` (``images/``, ``sparse/``: :func:`photogram.undistort.undistort_workspace`),
then :func:`dense_reconstruct` writes there (depth maps by the plane sweep or, with
``DenseConfig.method = "patchmatch"``, by PatchMatch)::

    dense/<k>/depth_maps/<name>.depth.npy    (H, W) float32 depth, NaN = invalid
              <name>.normal.npy              (H, W, 3) float32 camera-frame normals
              <name>.conf.npy                (H, W) float32 aggregated NCC
              <name>.json                    config hash, sources, depth range, time (written last)
              <name>.photometric.{depth,normal,conf}.npy, .json
                                             PatchMatch with geometric consistency: the first round's maps
    dense/<k>/fused.ply, fused.ply.vis       fused points (:mod:`photogram.dense.fusion`)
    dense/<k>/meshed.ply, meshed.obj         the mesh (:mod:`photogram.dense.mesh`)
    dense/<k>/textured.obj (+ .mtl, .png)    the textured mesh (:mod:`photogram.dense.texture`; mesh stage)
    dense/<k>/textured.glb                   the same as binary glTF 2.0

and the workspace gets ``reports/dense.json`` and the pictures ``reports/dense_fused.png`` and
``reports/dense_mesh.png``. In the pipeline the mesh is its own stage: :func:`mesh_workspace` meshes
``fused.ply`` (``reports/mesh.json``), skipped when the points and its options are unchanged, then
textures the mesh (``DenseConfig.texture``) from the undistorted images at the depth maps' size
(:func:`texture_workspace_mesh`); a texturing failure is a warning that keeps the mesh.

A depth map whose ``.json`` holds the same hash (same options, cameras, poses, sources and depth range)
and sound maps (:func:`check_depth_files`: readable, float32, the right shapes, valid values) is not
recomputed, so an interrupted run resumes; a cached map that fails the check is recomputed with a
warning naming the file; depth maps are computed in ``num_workers`` processes (one per core by default,
each with one OpenCV thread), and the fusion memory-maps them from disk. An image with no usable source
view gets no depth map and a warning; a workspace without a sparse model is an error that says so.

PatchMatch (``DenseConfig.method``, the default) with geometric consistency
(``DenseConfig.patchmatch.geom_consistency``, off by default; COLMAP's
``geom_consistency``) runs two rounds, each resumable in the same way: a photometric map of every image
(``<name>.photometric.*``, its hash blind to the geometric options), then a geometric map of every image
from its own photometric map and its sources' (:func:`photogram.dense.patchmatch.patchmatch_depth` with
``source_depths``), written as the final ``<name>.depth/.normal/.conf.npy``; the geometric hash holds
the photometric hash and the digests of the photometric maps it reads, so a source's changed map
recomputes the maps that use it. An image none of whose sources has a photometric map keeps its
photometric map (copied, with a warning: ``DenseReport.photometric_only``). The fusion reads the final maps.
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
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.dense.fusion import FusedPoints, FusionOptions, FusionView, fuse_depth_maps, write_fused
from photogram.dense.mesh import Mesh, MeshOptions, mesh_from_points, write_mesh
from photogram.dense.neighbours import NeighbourOptions, depth_ranges, select_neighbours
from photogram.dense.patchmatch import PatchMatchOptions, patchmatch_depth
from photogram.dense.planesweep import DepthMap, PlaneSweepOptions, plane_sweep_depth
from photogram.dense.texture import TextureOptions
from photogram.executor import peak_rss_mb
from photogram.geometry.rigid import Rigid3
from photogram.io.workspace import atomic_write_bytes, atomic_write_json, config_hash
from photogram.progress import progress
from photogram.scene.reconstruction import Reconstruction

if TYPE_CHECKING:
    from photogram.thermal.views import RadiometricSource

__all__ = ["DENSE_METHODS", "DenseConfig", "DenseReport", "MeshReport", "check_depth_files", "dense_reconstruct",
           "densify_workspace", "depth_map_cameras", "load_view_image", "mesh_workspace", "texture_workspace_mesh"]

logger = logging.getLogger(__name__)

DENSE_METHODS = ("sweep", "patchmatch")


@dataclass(frozen=True)
class DenseConfig:
    """Configuration of the dense stage.

    Attributes:
        max_image_size: depth maps are computed at this longest side (images are downscaled, never
            enlarged).
        depth_margin: the sparse points' depth range is widened by this fraction.
        method: how the depth maps are computed: "patchmatch" (default; slanted planes started from
            the sweep at a coarse size, :mod:`photogram.dense.patchmatch`; with
            ``patchmatch.geom_consistency`` (off by default) in two rounds: photometric maps of all
            images, then each map refined for geometric consistency with its sources' photometric maps)
            or "sweep" (fronto-parallel plane sweep, :mod:`photogram.dense.planesweep`: a fast preview,
            5-6x faster). benchmarks/dense.py at 1600 px: PatchMatch's fused F1 at 0.5 % of the scene
            depth 92.6 % against 91.1 %, median depth error 0.015 % against 0.076 %, fountain-P11
            held-out PSNR 28.2 dB against 27.4 dB, fountain end to end 389 s against 125 s.
        neighbours, sweep, patchmatch, fusion, mesh: the options of each step.
        make_mesh: mesh the fused points.
        texture: texture the mesh in the mesh stage (:func:`mesh_workspace`: ``textured.obj/.mtl/.png``
            and ``textured.glb``), from the undistorted images at the depth maps' size
            (``max_image_size``). :func:`dense_reconstruct`'s own mesh is not textured.
        texture_options: the texturing's options (:class:`photogram.dense.texture.TextureOptions`).
        thermal_offsets: thermal workspaces: remove the thermal stage's drift (``reports/thermal.json``:
            per-image offsets and the camera's radial fall-off) from the values of the fused points and
            the float texture; False (default): the values as measured in the files.
        num_workers: depth-map processes (0: one per core; 1: in this process).
    """

    max_image_size: int = 1600
    depth_margin: float = 0.2
    method: str = "patchmatch"
    neighbours: NeighbourOptions = field(default_factory=NeighbourOptions)
    sweep: PlaneSweepOptions = field(default_factory=PlaneSweepOptions)
    patchmatch: PatchMatchOptions = field(default_factory=PatchMatchOptions)
    fusion: FusionOptions = field(default_factory=FusionOptions)
    mesh: MeshOptions = field(default_factory=MeshOptions)
    make_mesh: bool = True
    texture: bool = True
    texture_options: TextureOptions = field(default_factory=TextureOptions)
    thermal_offsets: bool = False
    num_workers: int = 0

    def __post_init__(self) -> None:
        if self.method not in DENSE_METHODS:
            raise ValueError(f"dense method must be one of {', '.join(DENSE_METHODS)}, got {self.method!r}")


@dataclass
class DenseReport:
    """What the dense stage did (times in seconds, memory in MiB)."""

    depth_maps: dict[str, str] = field(default_factory=dict)  # name -> "computed" | "reused" (the final maps)
    photometric_maps: dict[str, str] = field(default_factory=dict)  # the first round's, with geometric consistency
    photometric_only: dict[str, str] = field(default_factory=dict)  # name -> why its final map is the photometric one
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
                f"reused), {len(self.skipped)} images without one"
                + (f"; photometric round: {sum(v == 'computed' for v in self.photometric_maps.values())} computed, "
                   f"{sum(v == 'reused' for v in self.photometric_maps.values())} reused"
                   if self.photometric_maps else ""),
                f"fused points: {self.num_points}" + (
                    f", median reprojection consistency {self.median_reprojection_px:.3f} px, median relative "
                    f"depth disagreement {100 * self.median_depth_error:.3f} %" if self.num_points else "")]
        if self.mesh_method:
            rows.append(f"mesh ({self.mesh_method}): {self.num_vertices} vertices, {self.num_faces} faces")
        rows.append("time: " + ", ".join(f"{k} {v:.1f} s" for k, v in self.seconds.items())
                    + f"; peak memory {self.peak_memory_mib:.0f} MiB")
        rows += [f"  {name}: no depth map ({why})" for name, why in sorted(self.skipped.items())]
        rows += [f"  {name}: recomputed ({why})" for name, why in sorted(self.recomputed.items())]
        rows += [f"  {name}: photometric depth map only ({why})" for name, why in sorted(self.photometric_only.items())]
        return rows


def _safe_name(name: str) -> str:
    return name.replace("/", "__").replace("\\", "__")


def _scaled(camera: Camera, max_size: int) -> Camera:
    scale = min(1.0, max_size / max(camera.width, camera.height))
    return camera.copy() if scale >= 1.0 else camera.rescaled(scale)


def depth_map_cameras(reconstruction: Reconstruction, max_image_size: int) -> dict[int, Camera]:
    """{registered image id: PINHOLE camera} at the depth maps' size: each image's (undistorted, pinhole)
    camera downscaled to ``max_image_size`` on its longest side (never enlarged)."""
    out = {}
    for iid in reconstruction.registered_image_ids():
        c = _scaled(reconstruction.cameras[reconstruction.images[iid].camera_id], max_image_size)
        out[iid] = Camera("PINHOLE", c.width, c.height, [c.focal_length_x, c.focal_length_y, *c.principal_point])
    return out


def load_view_image(path: str | os.PathLike, camera: Camera) -> np.ndarray:
    """An undistorted image as the dense stage and the texturing use it: (H, W, 3) BGR uint8 at the
    camera's size (grey expanded to 3 channels; a 16-bit or float image stretched from its minimum to its
    maximum, for matching only — measured values come from :mod:`photogram.thermal.views`; resized with
    area averaging when the camera is smaller)."""
    from photogram.io.images import read_image

    return _view_image(read_image(path), camera)


def _view_image(image: np.ndarray, camera: Camera) -> np.ndarray:
    """:func:`load_view_image` of an image already read."""
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    if image.dtype != np.uint8:
        f = image.astype(np.float64)
        image = np.clip(255 * (f - f.min()) / max(f.max() - f.min(), 1e-12), 0, 255).astype(np.uint8)
    image = image[:, :, :3]
    if (image.shape[1], image.shape[0]) != (camera.width, camera.height):
        image = cv2.resize(image, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    return image


def matching_image(path: str | os.PathLike, camera: Camera) -> np.ndarray:
    """An undistorted image as the depth maps match it, at the camera's size: 8-bit images as
    :func:`load_view_image` gives them (BGR uint8); 16-bit and float images (thermal, radiometric) as
    (H, W) float32 grey levels, their 0.5-99.5 percentile range mapped onto 0..255 without rounding.

    Quantising such an image to 8 bits after a min-max stretch leaves a plain wall a few grey levels
    (one hot lamp in the view takes the range), below the NCC's texture threshold: on Thermitage's
    16-bit TIFFs the sweep found a depth for 6 % of the pixels from the 8-bit copies and for 56-66 %
    from these. The percentiles keep the 0..255 scale of the thresholds (``min_texture``,
    ``sigma_color``) meaningful whatever the sensor's range; NCC itself does not depend on the scale.
    """
    from photogram.io.images import read_image

    image = read_image(path)
    if image.dtype == np.uint8:
        return _view_image(image, camera)
    grey = image.astype(np.float32)
    if grey.ndim == 3:
        grey = grey[:, :, :3].mean(axis=2)
    finite = np.isfinite(grey)
    lo, hi = np.percentile(grey[finite], [0.5, 99.5]) if finite.any() else (0.0, 1.0)
    grey = np.where(finite, (grey - lo) * np.float32(255.0 / max(hi - lo, 1e-12)), 0.0).astype(np.float32)
    if (grey.shape[1], grey.shape[0]) != (camera.width, camera.height):
        grey = cv2.resize(grey, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    return grey


def _bits(path: Path) -> int:
    """Bits per sample of an image file (8 when it cannot be read: the depth task then says why)."""
    from photogram.thermal.radiometric import image_bit_depth

    try:
        return image_bit_depth(path)
    except (OSError, ValueError):
        return 8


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


def _load_maps(stem: Path) -> DepthMap:
    """The depth, normal and confidence maps ``<stem>.depth/.normal/.conf.npy``."""
    return DepthMap(*(np.load(stem.with_name(f"{stem.name}.{kind}.npy"), allow_pickle=False) for kind in _MAP_KINDS),
                    0)


def _depth_task(task: dict[str, Any]) -> dict[str, Any]:
    """Compute and write one depth map (runs in a worker process).

    ``task["round"]`` "geometric": PatchMatch's geometric round from the photometric maps at
    ``task["initial"]`` (a stem) and the sources' photometric depth maps (``source["depth"]``, a path, or
    None: no map, all invalid); with ``task["fallback"]`` the photometric maps are copied unchanged."""
    start = time.perf_counter()
    pose = Rigid3(np.reshape(task["pose"][:9], (3, 3)), task["pose"][9:])
    geometric = task.get("round") == "geometric"
    if geometric and task.get("fallback"):
        dm = _load_maps(Path(task["initial"]))
    else:
        ref_cam = Camera("PINHOLE", *task["camera"])
        ref = matching_image(Path(task["image"]), ref_cam)
        cams, imgs, poses = [], [], []
        for src in task["sources"]:
            cam = Camera("PINHOLE", *src["camera"])
            cams.append(cam)
            imgs.append(matching_image(Path(src["image"]), cam))
            poses.append(Rigid3(np.reshape(src["pose"][:9], (3, 3)), src["pose"][9:]))
        if geometric:
            source_depths = [np.load(src["depth"], allow_pickle=False) if src.get("depth")
                             else np.full((cam.height, cam.width), np.nan, dtype=np.float32)
                             for src, cam in zip(task["sources"], cams, strict=True)]
            dm = patchmatch_depth(ref, ref_cam, pose, imgs, cams, poses, tuple(task["depth_range"]),
                                  PatchMatchOptions(**task["patchmatch"]), initial=_load_maps(Path(task["initial"])),
                                  source_depths=source_depths)
        elif task.get("method", "sweep") == "patchmatch":
            dm = patchmatch_depth(ref, ref_cam, pose, imgs, cams, poses, tuple(task["depth_range"]),
                                  PatchMatchOptions(**task["patchmatch"]),
                                  sweep_options=PlaneSweepOptions(**task["sweep"]))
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
    if "round" in task:
        info["round"] = task["round"]
    if task.get("fallback"):
        info["fallback"] = True
    atomic_write_json(stem.with_name(stem.name + ".json"), info, fsync=False)
    return {"name": task["name"], **info}


def _worker_init() -> None:
    import numba

    cv2.setNumThreads(1)
    numba.set_num_threads(1)  # one process per core already


_PHOTOMETRIC = ".photometric"  # the first round's maps with geometric consistency: <name>.photometric.*
_GEOMETRIC_OPTIONS = ("geom_consistency", "geom_consistency_regularizer", "geom_consistency_max_cost",
                      "geom_iterations")


def _file_digest(path: Path) -> str:
    import hashlib

    return hashlib.blake2b(path.read_bytes(), digest_size=16).hexdigest()


def _reusable(stem: Path, expected_hash: str, camera: Camera, name: str, report: DenseReport) -> bool:
    """Whether the maps at ``stem`` were written with ``expected_hash`` (their ``.json``) and are sound
    (:func:`check_depth_files`; when not, a warning naming the file and ``report.recomputed[name]``)."""
    marker = stem.with_name(stem.name + ".json")
    done = False
    if marker.is_file():
        try:
            done = json.loads(marker.read_text()).get("hash") == expected_hash
        except (OSError, ValueError, AttributeError):
            logger.warning(f"dense: {marker} is unreadable; recomputing the depth map of {name}")
    if done:
        problem = check_depth_files(stem, camera.width, camera.height)
        if problem:
            logger.warning(f"dense: {problem}; recomputing the depth map of {name}")
            report.recomputed[name] = problem
            done = False
    return done


def _geometric_tasks(have: dict[int, dict[str, Any]], neighbours: dict[int, list[int]], images, cameras,
                     depth_dir: Path, config: DenseConfig, report: DenseReport) -> list[dict[str, Any]]:
    """The geometric round's tasks (PatchMatch's geometric consistency) of the images with a photometric
    map (``have``: their photometric tasks); the maps already on disk with the same hash are reused.

    The hash covers the image's photometric task (options, cameras, poses, sources), the geometric
    options, and the bytes of the photometric maps it reads: its own depth and normal maps (the start)
    and each source's depth map (blake2b digests), so a source's changed photometric map recomputes the
    maps that depend on it. A source without a photometric map (it got none) counts as all-invalid; an
    image none of whose sources has one keeps its photometric maps as the final ones, with a warning.
    """
    options = dataclasses.asdict(config.patchmatch)
    digests = {}
    for iid, task in have.items():
        stem = Path(task["stem"])
        digests[iid] = {kind: _file_digest(stem.with_name(f"{stem.name}.{kind}.npy")) for kind in ("depth", "normal")}
    out = []
    for iid, task in have.items():
        name = images[iid].name
        ids = neighbours[iid]
        sources = [dict(src, depth=str(Path(have[s]["stem"]).with_name(Path(have[s]["stem"]).name + ".depth.npy"))
                        if s in have else None) for src, s in zip(task["sources"], ids, strict=True)]
        fallback = not any(s in have for s in ids)
        final = depth_dir / _safe_name(name)
        geo = {k: v for k, v in task.items() if k != "hash"} | {
            "stem": str(final), "round": "geometric", "initial": task["stem"], "patchmatch": options,
            "sources": sources, "fallback": fallback}
        geo["hash"] = config_hash({"round": "geometric", "photometric": task["hash"], "initial": digests[iid],
                                   "patchmatch": options, "fallback": fallback,
                                   "sources": [{"name": images[s].name, "photometric": have[s]["hash"],
                                                "depth": digests[s]["depth"]} if s in have else None for s in ids]})
        if fallback:
            why = "none of its source views has a photometric depth map"
            report.photometric_only[name] = why
            logger.warning(f"dense: {name}: {why}; its depth map stays the photometric one")
        if _reusable(final, geo["hash"], cameras[iid], name, report):
            report.depth_maps[name] = "reused"
        else:
            out.append(geo)
    return out


def _warm_depth_kernels(method: str, workers: int) -> None:
    """Compile the depth maps' kernels once, here, before ``workers`` processes would each compile them
    (:mod:`photogram._kernels`; nothing when cached; never fatal)."""
    try:
        from photogram._kernels import kernel_groups_for, warm_kernels

        groups = kernel_groups_for(_depth_task)
        warm_kernels(groups if method == "patchmatch" else tuple(g for g in groups if g != "patchmatch"),
                     processes=workers)
    except Exception as err:  # the workers then compile at first use
        logger.debug("kernels: warm-up skipped: %s", err)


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
    cameras = depth_map_cameras(reconstruction, config.max_image_size)
    images = reconstruction.images
    sweep = dataclasses.asdict(config.sweep)
    geometric = config.method == "patchmatch" and config.patchmatch.geom_consistency
    # the first round's options: without those of the geometric round (changing them keeps its maps)
    pm_photometric = {k: v for k, v in dataclasses.asdict(config.patchmatch).items() if k not in _GEOMETRIC_OPTIONS}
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
        stem = depth_dir / (_safe_name(im.name) + (_PHOTOMETRIC if geometric else ""))
        task = {"name": im.name, "image": str(Path(image_dir) / im.name), "stem": str(stem),
                "camera": [cam.width, cam.height, cam.params.tolist()], "pose": _pose(im.cam_from_world),
                "sources": sources, "depth_range": [float(v) for v in ranges[iid]], "sweep": sweep}
        if config.method != "sweep":  # (the sweep's tasks, and so its cached maps' hashes, are unchanged)
            task |= {"method": config.method, "patchmatch": pm_photometric}
        if _bits(Path(image_dir) / im.name) > 8:  # matched at full precision (matching_image)
            task["values"] = "full precision"
        task["hash"] = config_hash({k: v for k, v in task.items() if k not in ("image", "stem")}
                                   | {"sources": [{k: v for k, v in s.items() if k != "image"} for s in sources]})
        have[iid] = task
        if _reusable(stem, task["hash"], cam, im.name + (" (photometric)" if geometric else ""), report):
            (report.photometric_maps if geometric else report.depth_maps)[im.name] = "reused"
        else:
            tasks.append(task)
    workers = min(config.num_workers or (os.cpu_count() or 1), max(len(have), 1))
    pool = None

    def run(round_tasks: list[dict[str, Any]], desc: str):
        nonlocal pool
        if workers <= 1 or len(round_tasks) <= 1:
            return progress(map(_depth_task, round_tasks), total=len(round_tasks), desc=desc, unit="img")
        if pool is None:
            _warm_depth_kernels(config.method, workers)
            pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                       initializer=_worker_init)
        return progress(pool.map(_depth_task, round_tasks), total=len(round_tasks), desc=desc, unit="img")

    try:
        for result in run(tasks, "depth maps (photometric)" if geometric else "depth maps"):
            (report.photometric_maps if geometric else report.depth_maps)[result["name"]] = "computed"
            logger.info("depth map %s: %d planes, %.0f %% valid, %.1f s", result["name"], result["num_depths"],
                        100 * result["valid_fraction"], result["seconds"])
        if geometric:
            start_geometric = time.perf_counter()
            for result in run(_geometric_tasks(have, neighbours, images, cameras, depth_dir, config, report),
                              "depth maps (geometric)"):
                report.depth_maps[result["name"]] = "computed"
                logger.info("depth map %s (geometric): %.0f %% valid, %.1f s", result["name"],
                            100 * result["valid_fraction"], result["seconds"])
            report.seconds["depth_maps_geometric"] = time.perf_counter() - start_geometric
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
                cache[iid] = load_view_image(Path(image_dir) / images[iid].name, cameras[iid])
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
    """What the mesh stage did: ``reports/mesh.json``.

    ``texture`` is None when texturing is off; else the texturing's figures (``charts``, ``atlas_size``
    [width, height], ``faces_textured``, ``faces_untextured``, ``views``, ``seconds``, ``reused``, and
    ``missing_images`` when some were not found; for thermal workspaces ``thermal``: ``unit``,
    ``offsets_applied``, ``texels``, ``min``, ``max``, ``median`` of the float texture), or
    ``{"error": why}`` when it failed (the mesh stays). ``faces_before_decimation``: the face count
    before the mesh was decimated to ``MeshOptions.max_faces`` (None: not decimated).
    """

    method: str | None = None
    num_points: int = 0
    num_vertices: int = 0
    num_faces: int = 0
    seconds: float = 0.0
    reused: bool = False
    files: dict[str, str] = field(default_factory=dict)
    texture: dict[str, Any] | None = None
    faces_before_decimation: int | None = None

    def to_json(self) -> dict[str, Any]:
        return {"title": "Mesh", **json.loads(json.dumps(dataclasses.asdict(self), default=float))}

    def lines(self) -> list[str]:
        decimated = (f" (decimated from {self.faces_before_decimation})" if self.faces_before_decimation
                     else "")
        rows = [f"mesh ({self.method}): {self.num_points} fused points -> {self.num_vertices} vertices, "
                f"{self.num_faces} faces{decimated}" + (" (reused)" if self.reused else f", {self.seconds:.1f} s")]
        tex = self.texture
        if tex is not None and "error" in tex:
            rows.append(f"texture: none ({tex['error']})")
        elif tex is not None:
            width, height = tex.get("atlas_size", (0, 0))
            rows.append(f"texture: {tex.get('charts', 0)} charts from {tex.get('views', 0)} views, atlas "
                        f"{width}x{height}, {tex.get('faces_textured', 0)} faces textured, "
                        f"{tex.get('faces_untextured', 0)} untextured"
                        + (" (reused)" if tex.get("reused") else f", {tex.get('seconds', 0.0):.1f} s"))
            thermal = tex.get("thermal")
            if thermal:
                rows.append(f"  thermal texture: {thermal.get('texels', 0)} texels in {thermal.get('unit', '?')}, "
                            f"{thermal.get('min') or 0:.5g}..{thermal.get('max') or 0:.5g}, "
                            + (("per-image offsets and radial fall-off removed" if thermal.get("falloff_applied")
                                else "per-image offsets removed") if thermal.get("offsets_applied")
                               else "as measured (no drift removed)"))
            if tex.get("missing_images"):
                rows.append(f"  texture: {len(tex['missing_images'])} images not found, e.g. "
                            f"{tex['missing_images'][0]}")
        return rows


TEXTURE_FILES = ("textured.obj", "textured.mtl", "textured.png", "textured.glb")
#: the float texture of thermal workspaces (:func:`photogram.dense.texture.write_float_texture`)
THERMAL_TEXTURE_FILES = ("textured_thermal.npy", "textured_thermal.tif", "textured_thermal_preview.png",
                         "textured_thermal.json")
_TEXTURE_KEYS = {name: name.replace(".", "_") for name in TEXTURE_FILES + THERMAL_TEXTURE_FILES}  # report.files keys


def _thermal_texture(out: Path, textured, cameras: dict[int, Camera], names: dict[int, str],
                     thermal: RadiometricSource, thermal_cameras: dict[int, Camera]) -> tuple[dict, dict[str, str]]:
    """The float atlas of a textured mesh from the original radiometric files
    (:func:`photogram.dense.texture.float_atlas` of :meth:`RadiometricSource.values`), written as
    ``textured_thermal.npy/.tif/_preview.png/.json``; returns (its figures, {file key: path})."""
    from photogram.dense.texture import float_atlas, write_float_texture

    units: set[str] = set()

    def loader(iid: int):
        def load():
            values, unit = thermal.values(names[iid], thermal_cameras[iid], cameras[iid])
            units.add(unit)
            return values
        return load

    views = [int(i) for i in textured.image_sizes]
    missing = [names[i] for i in views if i not in thermal_cameras]
    if missing:
        raise ValueError(f"thermal texture: no original camera for {', '.join(missing[:5])}")
    atlas = float_atlas(textured, {iid: loader(iid) for iid in views})
    if len(units) > 1:
        raise ValueError(f"thermal texture: the images' values have different units ({', '.join(sorted(units))})")
    unit = units.pop() if units else thermal.unit
    what = ("values of the original radiometric files, bilinear at the texels' source pixels"
            + (", minus each image's drift offset" if thermal.offsets_applied else "")
            + (" and its camera's radial fall-off" if thermal.falloff_applied else "")
            + (" (reports/thermal.json)" if thermal.offsets_applied else ", as measured (no drift removed)"))
    paths = write_float_texture(out / "textured_thermal", atlas, info={
        "unit": unit, "offsets_applied": thermal.offsets_applied, "falloff_applied": thermal.falloff_applied,
        "source": thermal.describe(), "what": what})
    finite = atlas[np.isfinite(atlas)]
    stats = {"unit": unit, "offsets_applied": thermal.offsets_applied, "falloff_applied": thermal.falloff_applied,
             "texels": int(finite.size),
             "min": float(finite.min()) if finite.size else None, "max": float(finite.max()) if finite.size else None,
             "median": float(np.median(finite)) if finite.size else None}
    files = {_TEXTURE_KEYS[p.name]: str(p) for p in paths.values()}
    return stats, files


def texture_workspace_mesh(dense_dir: str | os.PathLike, vertices: np.ndarray, faces: np.ndarray,
                           max_image_size: int = DenseConfig.max_image_size,
                           options: TextureOptions | None = None, thermal: RadiometricSource | None = None,
                           thermal_cameras: dict[int, Camera] | None = None) -> tuple[dict[str, Any], dict[str, str]]:
    """Texture a mesh of ``dense/<k>/`` with its model's registered images and write ``textured.obj``
    (+ ``.mtl``, ``.png`` atlas) and ``textured.glb`` there (:func:`photogram.dense.texture.texture_mesh`).

    The views are those of the depth maps: the undistorted model ``dense_dir/sparse`` and images
    ``dense_dir/images``, cameras downscaled to ``max_image_size`` (:func:`depth_map_cameras`), each
    image read (BGR uint8, resized to its camera) only when the texturing asks for it. Images not
    found are left out with a warning naming them.

    Args:
        dense_dir: the dense folder ``WORKSPACE/dense/<k>``.
        vertices: (V, 3) float world positions; faces: (F, 3) int, counter-clockwise from outside.
        max_image_size: the depth maps' longest side, pixels.
        options: the texturing's options.
        thermal: for thermal workspaces, where the measured values come from: the same atlas is then
            filled with them (``textured_thermal.*``, figures under ``thermal`` in the statistics).
        thermal_cameras: {image id: camera of the ORIGINAL file} (distortion included), needed with
            ``thermal``.
    Returns:
        (statistics, {file key: path}) — see :class:`MeshReport` for the statistics.
    Raises:
        FileNotFoundError: no undistorted model, or none of its images found.
        ValueError: from :func:`~photogram.dense.texture.texture_mesh` (e.g. the atlas exceeds
            ``options.max_atlas_size``).
    """
    from photogram.dense.texture import texture_mesh, write_glb, write_textured_obj
    from photogram.io.colmap_model import read_model

    out = Path(dense_dir)
    if not (out / "sparse").is_dir():
        raise FileNotFoundError(f"{out / 'sparse'}: no undistorted model to texture from")
    start = time.perf_counter()
    rec = read_model(out / "sparse")
    cameras = depth_map_cameras(rec, max_image_size)
    image_dir = out / "images"
    missing, loaders = [], {}
    for iid in list(cameras):
        path = image_dir / rec.images[iid].name
        if not path.is_file():
            missing.append(str(path))
            del cameras[iid]
            continue
        loaders[iid] = (lambda p=path, c=cameras[iid]: load_view_image(p, c))
    if not cameras:
        raise FileNotFoundError(f"none of the {len(missing)} images of the model was found in {image_dir} "
                                f"(e.g. {missing[0] if missing else 'no registered image'})")
    if missing:
        logger.warning("texture: %d of %d images not found, textured without them: %s", len(missing),
                       len(missing) + len(cameras), ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else ""))
    poses = {iid: rec.images[iid].cam_from_world for iid in cameras}
    textured = texture_mesh(vertices, faces, cameras, poses, loaders, options or TextureOptions())
    obj, mtl, png = write_textured_obj(out / "textured.obj", textured)
    glb = write_glb(out / "textured.glb", textured)
    untextured = int(np.sum(textured.face_views < 0))
    stats = {"charts": int(textured.stats.get("charts", 0)),
             "atlas_size": [int(v) for v in textured.atlas.shape[1::-1]],
             "faces_textured": len(textured.faces) - untextured, "faces_untextured": untextured,
             "views": len(np.unique(textured.face_views[textured.face_views >= 0])),
             "seconds": time.perf_counter() - start, "reused": False}
    if missing:
        stats["missing_images"] = missing
    files = {"textured_obj": str(obj), "textured_mtl": str(mtl), "textured_png": str(png), "textured_glb": str(glb)}
    if thermal is not None:
        names = {iid: rec.images[iid].name for iid in cameras}
        stats["thermal"], thermal_files = _thermal_texture(out, textured, cameras, names, thermal,
                                                           dict(thermal_cameras or {}))
        files.update(thermal_files)
    stats["seconds"] = time.perf_counter() - start
    return stats, files


def _file_stamp(path: Path) -> list[int] | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns]


def mesh_workspace(workspace: str | os.PathLike, options: MeshOptions | None = None, model_index: int = 0, *,
                   texture: bool = True, texture_options: TextureOptions | None = None,
                   max_image_size: int = DenseConfig.max_image_size,
                   thermal: RadiometricSource | None = None) -> MeshReport:
    """The mesh stage of a workspace: a surface of ``dense/<model_index>/fused.ply``
    (:func:`photogram.dense.mesh.mesh_from_ply`) written as ``meshed.ply`` and ``meshed.obj`` beside it,
    with ``reports/mesh.json`` and the picture ``reports/dense_mesh.png``. Skipped when it already ran
    with the same options on the same fused points (and its files are there).

    With ``texture``, the mesh is then textured (:func:`texture_workspace_mesh`, the depth maps' image
    size ``max_image_size``): ``textured.obj`` (+ ``.mtl``, ``.png``) and ``textured.glb`` beside it,
    the figures under ``texture`` in the report; skipped when done with the same options on the same
    mesh, model and images. A texturing failure is a warning naming the problem; the mesh and its
    report stay, with ``texture: {"error": ...}``.

    With ``thermal`` (thermal workspaces), the texture's atlas is also filled with the measured values
    of the original radiometric files (``textured_thermal.npy/.tif/_preview.png/.json``, through the
    cameras of model ``sparse/<model_index>``), with or without the per-image offsets as ``thermal`` says.

    Raises:
        FileNotFoundError: no fused points (run the dense stage first).
        ValueError: the fused points have too few oriented points to mesh.
    """
    from photogram.dense.mesh import mesh_from_ply
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    options = options or MeshOptions()
    texture_options = texture_options or TextureOptions()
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
    report, mesh = None, None
    if ws.is_done(stage, digest) and report_path.is_file() and (out / "meshed.ply").is_file():
        try:
            fields = {k: v for k, v in json.loads(report_path.read_text()).items() if k != "title"}
            report = dataclasses.replace(MeshReport(**fields), reused=True)
        except (OSError, ValueError, TypeError):
            pass  # an unreadable report: meshed again
    if report is None:
        ws.mark_started(stage, digest)
        for name in TEXTURE_FILES + THERMAL_TEXTURE_FILES:  # a texture of an earlier mesh must not outlive it
            (out / name).unlink(missing_ok=True)
        start = time.perf_counter()
        mesh, cloud = mesh_from_ply(fused, options)
        report = MeshReport(mesh.method, len(cloud["points"]), len(mesh.vertices), len(mesh.faces),
                            faces_before_decimation=mesh.decimated_from)
        for ext in ("ply", "obj"):
            write_mesh(out / f"meshed.{ext}", mesh)
            report.files[f"mesh_{ext}"] = str(out / f"meshed.{ext}")
        report.seconds = time.perf_counter() - start
        if len(mesh.faces):
            report.files["mesh_png"] = write_mesh_picture(mesh, read_model(out / "sparse"), cloud["points"],
                                                          ws.reports_dir / "dense_mesh.png")
        atomic_write_json(report_path, report.to_json())  # the mesh is safe before the texturing starts
        ws.mark_done(stage, digest, {"faces": report.num_faces})
    before = _stored(report)
    for key in _TEXTURE_KEYS.values():
        report.files.pop(key, None)
    if not texture or not report.num_faces:
        report.texture = None
    else:
        report.texture = _texture_step(ws, out, model_index, mesh, report.texture, texture_options, max_image_size,
                                       report.files, thermal)
    after = _stored(report)
    if after != before:
        atomic_write_json(report_path, after)
    return report


def _stored(report: MeshReport) -> dict[str, Any]:
    """The report as ``reports/mesh.json`` holds it: "reused" says what the run that wrote it did, and
    a reused mesh or texture was not recomputed, so the stored flags stay False."""
    out = report.to_json() | {"reused": False}
    if out.get("texture") and "reused" in out["texture"]:
        out["texture"] = out["texture"] | {"reused": False}
    return out


def _texture_step(ws, out: Path, model_index: int, mesh: Mesh | None, previous: dict | None,
                  options: TextureOptions, max_image_size: int, files: dict[str, str],
                  thermal: RadiometricSource | None = None) -> dict[str, Any]:
    """The texturing of :func:`mesh_workspace`: its figures (``files`` gets the textured files), reused
    when done with the same inputs; ``{"error": why}`` with a warning when it fails."""
    stage = f"texture_{model_index}"
    image_dir = out / "images"
    try:
        names = sorted(os.listdir(image_dir)) if image_dir.is_dir() else []
    except OSError:
        names = []
    digest = config_hash({"texture": dataclasses.asdict(options), "max_image_size": int(max_image_size),
                          "mesh": _file_stamp(out / "meshed.ply"),
                          "sparse": [[f, _file_stamp(out / "sparse" / f)] for f in sorted(os.listdir(out / "sparse"))]
                          if (out / "sparse").is_dir() else None,
                          "images": [[n, _file_stamp(image_dir / n)] for n in names],
                          "thermal": thermal.describe() if thermal is not None else None})
    wanted = TEXTURE_FILES + (THERMAL_TEXTURE_FILES if thermal is not None else ())
    if (ws.is_done(stage, digest) and previous and "error" not in previous
            and all((out / name).is_file() for name in wanted)):
        files.update({_TEXTURE_KEYS[name]: str(out / name) for name in wanted})
        return previous | {"reused": True}
    ws.mark_started(stage, digest)
    for name in THERMAL_TEXTURE_FILES:  # no thermal texture of other values or of another mesh
        (out / name).unlink(missing_ok=True)
    try:
        if mesh is None:
            from photogram.io.ply import read_ply

            ply = read_ply(out / "meshed.ply")
            vertices, faces = ply["points"], ply["faces"]
        else:
            vertices, faces = mesh.vertices, mesh.faces
        thermal_cameras = None
        if thermal is not None:
            from photogram.io.colmap_model import read_model

            original = read_model(ws.sparse_dir(model_index, create=False))
            thermal_cameras = {iid: original.cameras[im.camera_id] for iid, im in original.images.items()}
        stats, written = texture_workspace_mesh(out, vertices, faces, max_image_size, options, thermal,
                                                thermal_cameras)
    except Exception as err:  # an optional product: the mesh is written and stays
        why = f"{type(err).__name__}: {err}"
        logger.warning("texture: no textured mesh of %s (the mesh is kept): %s", out, why)
        for name in TEXTURE_FILES + THERMAL_TEXTURE_FILES:
            (out / name).unlink(missing_ok=True)
        return {"error": why}
    files.update(written)
    ws.mark_done(stage, digest, {"charts": stats["charts"], "faces_textured": stats["faces_textured"]})
    return stats
