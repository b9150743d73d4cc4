"""The reconstruction stages, in order: features → matching (+ verification) → mapping.

Each stage is ``run_<stage>(workspace, config)``: it reads its inputs from the workspace (the
COLMAP-compatible database), writes its outputs there, and skips work already done, so an
interrupted run resumes. Per-item work is committed in its own transaction (an image's features, a
pair's matches and geometry), so a crash loses at most the item in progress.
"""

from __future__ import annotations

import itertools
import json
import logging
import shutil
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from photogram.camera import Camera, camera_model
from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.executor import Executor, peak_rss_mb, resolve_executor
from photogram.features.harris import extract_harris
from photogram.features.pair_matching import match_and_verify, worker_init
from photogram.features.pairs import ViewMetadata, parse_pair_spec, select_pairs
from photogram.features.sift import extract_sift
from photogram.io.camera_files import read_camera_file
from photogram.io.images import (
    EXIF_READER_VERSION,
    ExifInfo,
    ImageReadError,
    default_focal_px,
    exif_focal,
    focal_length_px_from_exif,
    list_images,
    read_exif,
    read_image,
)
from photogram.io.workspace import Workspace, atomic_write_json, config_hash
from photogram.progress import progress
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.sfm.incremental import MapperOptions, MappingReport, incremental_mapping

logger = logging.getLogger(__name__)


@dataclass
class StageReport:
    """What a stage did (every ``run_<stage>`` returns one; stages that make more say so in a subclass).

    Attributes:
        stage: the stage's name.
        processed: items done now (images, pairs, registered images).
        skipped: items already done by an earlier run with the same config.
        failed: item name -> why it was left out.
        seconds: wall time.
    """

    stage: str = ""
    processed: int = 0
    skipped: int = 0
    failed: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0

    def to_json(self) -> dict:
        return {"stage": self.stage, "processed": self.processed, "skipped": self.skipped,
                "failed": dict(self.failed), "seconds": self.seconds}


@dataclass
class MappingStageReport(StageReport):
    """:func:`run_mapping`'s report: the models (largest first), the mapper's report and the route taken
    ("known", "exif", "unknown", or "given" for a mapper passed in)."""

    models: list[Reconstruction] = field(default_factory=list)
    mapping: MappingReport | None = None
    route: str = ""


def _camera_for(path: Path, image: np.ndarray, config: FeatureConfig,
                exif: ExifInfo | None = None) -> tuple[Camera, bool]:
    """The camera of one image: from the camera file (fitted to the image size; a K-only file takes
    it from the image), else seeded from the EXIF focal length (``exif``, the metadata stage's record;
    read from the file when not given) or COLMAP's default focal length."""
    height, width = image.shape[:2]
    if config.camera_file:
        return read_camera_file(config.camera_file, width, height), True
    focal = None
    try:
        focal = focal_length_px_from_exif(exif if exif is not None else read_exif(path), width, height,
                                          sensor_width_mm=config.sensor_width_mm)
    except (OSError, ValueError):
        focal = None
    prior = focal is not None
    focal = focal if focal is not None else default_focal_px(width, height)
    cls = camera_model(config.camera_model)
    return Camera(cls.name, width, height, cls.default_params(width, height, focal)), prior


def camera_group_key(exif: ExifInfo, camera: Camera) -> tuple:
    """The images that share one camera (single-camera mode): the same maker, model, EXIF focal length
    (a zoom lens changes the intrinsics) and image size, as OpenDroneMap groups its cameras; images without
    EXIF are grouped by size only."""
    focal_mm = round(exif.focal_length_mm, 2) if exif.focal_length_mm else None
    return (exif.make or "", exif.model or "", focal_mm, camera.width, camera.height)


def _describe_camera(key: tuple, camera: Camera, prior: bool, from_file: bool = False) -> str:
    make, model, focal_mm, width, height = key
    name = " ".join(part for part in (make, model if not model.startswith(make) else model[len(make):].strip())
                    if part) or "no EXIF make/model"
    lens = f", {focal_mm:g} mm" if focal_mm else ""
    where = (" from the camera file" if from_file else " from EXIF" if prior else
             ", a default guess (no EXIF focal length)")
    return f"{name}{lens}, {width}x{height}, f = {camera.focal_length:.1f} px{where}"


def duplicate_files(paths: list[Path]) -> dict[Path, Path]:
    """Files whose bytes equal an earlier file's in ``paths``: {copy: first}. Only files of equal size
    are hashed (SHA-256), so a folder without duplicates costs one ``stat`` per file."""
    import hashlib

    by_size: dict[int, list[Path]] = {}
    for path in paths:
        try:
            by_size.setdefault(path.stat().st_size, []).append(path)
        except OSError:
            continue  # unreadable: the reader names it
    copies: dict[Path, Path] = {}
    for group in by_size.values():
        if len(group) < 2 or group[0].stat().st_size == 0:
            continue
        first: dict[str, Path] = {}
        for path in group:
            try:
                digest = hashlib.sha256(path.read_bytes()).hexdigest()
            except OSError:
                continue
            if digest in first:
                copies[path] = first[digest]
            else:
                first[digest] = path
    return copies


_FEATURE_TABLES = ("two_view_geometries", "matches", "descriptors", "keypoints", "pose_priors", "frame_data",
                   "frames", "images", "rig_sensors", "rigs", "cameras")


def stage_hash(config) -> str:
    """Config hash of a stage's dataclass config; ``num_workers`` is left out (it changes no result)."""
    fields = asdict(config)
    fields.pop("num_workers", None)
    return config_hash(fields)


def _begin_stage(workspace: Workspace, stage: str, digest: str, tables: tuple[str, ...],
                 downstream: tuple[str, ...]) -> None:
    """Start ``stage``: when its last run used another config, its outputs (``tables``) and the
    records of the ``downstream`` stages are dropped first, so nothing mixes two configs."""
    record = workspace.stage_record(stage)
    if record is not None and record.get("config_hash") != digest:
        logger.warning("%s: the configuration changed since the last run; recomputing the %s stage and "
                       "everything after it", workspace.root, stage)
        workspace.db.clear(*tables)
        for later in downstream:
            workspace.invalidate(later)
    workspace.mark_started(stage, digest)


_FEATURE_WORKER: dict = {}


def _feature_worker_init(config: FeatureConfig, single_thread: bool) -> None:
    import cv2

    if single_thread:  # several extraction processes: no OpenCV thread pools fighting for the cores
        cv2.setNumThreads(1)
    _FEATURE_WORKER["config"] = config


def _extract_image(path: Path, exif: ExifInfo):
    """Read one image and extract its features (runs in a worker process); ``exif``: its EXIF record
    from the metadata stage (the file's EXIF is not read again).

    Returns:
        (name, keypoints (N, 4) | None, descriptors (N, 128) | None, (width, height), camera,
        prior_focal_length, error message | None).
    """
    config = _FEATURE_WORKER["config"]
    try:
        image = read_image(path)
    except ImageReadError as err:
        return path.name, None, None, None, None, False, str(getattr(err, "problem", err))
    detect = image
    if config.thermal is not None:  # detection on a contrast-stretched copy; the file's values stay as they are
        from photogram.thermal.preprocess import is_nearly_uniform, preprocess_for_detection

        uniform, why = is_nearly_uniform(image, config.thermal.min_contrast_to_noise)
        if uniform:
            return (path.name, None, None, None, None, False,
                    f"nearly uniform thermal image ({why}): no features, left unregistered")
        detect = preprocess_for_detection(image, config.thermal)
    if config.detector == "liop":  # intensity-order descriptors: invariant to monotonic contrast changes
        from photogram.features.liop import LiopOptions, extract_liop

        features = extract_liop(detect, LiopOptions(max_image_size=config.sift.max_image_size,
                                                    max_num_features=config.sift.max_num_features,
                                                    contrast_threshold=config.sift.contrast_threshold))
    else:
        features = extract_harris(detect, config.harris) if config.detector == "harris" else extract_sift(
            detect, config.sift)
    camera, prior = _camera_for(path, image, config, exif)
    return (path.name, features.keypoints, features.descriptors, (image.shape[1], image.shape[0]), camera, prior,
            None)


def _thermal_feature_config(paths: list[Path], config: FeatureConfig) -> FeatureConfig:
    """Thermal input checks before extraction: one bit depth for all files (else an error naming the
    files that differ), and the sequence's value range when normalising per sequence."""

    from photogram.thermal.preprocess import sequence_range
    from photogram.thermal.radiometric import check_uniform_bit_depth

    check_uniform_bit_depth(paths)
    if config.thermal.scope == "sequence" and config.thermal.sequence_range is None:
        found = sequence_range([read_image(p) for p in paths], config.thermal.clip_percent)
        config = replace(config, thermal=replace(config.thermal, sequence_range=found))
    return config


def _file_sizes(paths: list[Path]) -> dict[str, int]:
    sizes = {}
    for path in paths:
        try:
            sizes[path.name] = path.stat().st_size
        except OSError:
            sizes[path.name] = -1  # unreadable now: the reader names it
    return sizes


def reconcile_image_source(workspace: Workspace, image_dir: str | Path, paths: list[Path],
                           overwrite: bool = False) -> list[str]:
    """Make sure the workspace belongs to these images before any work is done on them.

    A workspace records its image folder and images (:meth:`Workspace.image_source`). Another folder is
    refused (``ValueError`` naming both) unless ``overwrite``, which empties the workspace first; a folder
    that holds at least half of the recorded images (same names, same sizes in bytes) and no recorded name
    with another size is the same project moved, accepted, and the new folder recorded. Images that left
    the folder leave the database (features, matches, priors), so they leave the model too.

    Returns:
        the names of the images removed from the workspace.
    """
    folder = Path(image_dir).resolve()
    db = workspace.db
    recorded = workspace.image_source()
    if recorded is None and db.num_images():  # a workspace from before the record: the features stage's folder
        info = (workspace.stage_record("features") or {}).get("info") or {}
        recorded = {"image_dir": info.get("image_dir") or str(folder),
                    "images": {r.name: None for r in db.images().values()}}
    sizes = _file_sizes(paths)
    if recorded is not None and recorded["image_dir"] != str(folder):
        old = recorded["images"]
        shared = [name for name in old if name in sizes]
        same_images = 2 * len(shared) >= len(old) > 0 and all(old[n] is None or old[n] == sizes[n] for n in shared)
        if overwrite:
            logger.warning("%s: --overwrite: the project of %s is replaced by %s", workspace.root,
                           recorded["image_dir"], folder)
            workspace.reset()
        elif same_images:
            logger.info("%s: the project's images moved from %s to %s (%d of %d found, same sizes)", workspace.root,
                        recorded["image_dir"], folder, len(shared), len(old))
        else:
            raise ValueError(f"{workspace.root} is the workspace of {recorded['image_dir']} ({len(old)} images); "
                             f"{folder} is another folder ({len(sizes) - len(shared)} of its {len(sizes)} images "
                             "are not in this workspace). Give another -o folder, or --overwrite to replace the "
                             "old project")
    removed = sorted(name for name in {r.name for r in db.images().values()} if name not in sizes)
    if removed:
        by_name = {r.name: i for i, r in db.images().items()}
        db.delete_images([by_name[name] for name in removed])
        shown = ", ".join(removed[:5]) + (f" and {len(removed) - 5} more" if len(removed) > 5 else "")
        logger.warning("%s: %d image(s) no longer in %s leave the workspace and its models: %s", workspace.root,
                       len(removed), folder, shown)
    workspace.record_image_source(folder, sizes)
    return removed


METADATA_FILE = "metadata.json"  # in the workspace: the EXIF record of every image file


@dataclass
class ImageMetadata:
    """The metadata stage's record: image name -> {"bytes": file size, "exif": the
    :class:`~photogram.io.images.ExifInfo` fields, or None and "error": why not readable}."""

    records: dict[str, dict] = field(default_factory=dict)
    read: int = 0  # files whose EXIF was read now (the others were known, same name and size)

    def exif(self, name: str) -> ExifInfo:
        fields = (self.records.get(name) or {}).get("exif")
        known = ExifInfo.__dataclass_fields__
        return ExifInfo(**{k: v for k, v in fields.items() if k in known}) if fields else ExifInfo()

    def gps(self) -> dict[str, tuple[float, float, float]]:
        """Image name -> (latitude°, longitude°, altitude m or NaN) of the images with an EXIF GPS fix."""
        from photogram.geo import gps_fix

        fixes = {name: gps_fix(self.exif(name)) for name in self.records}
        return {name: fix for name, fix in fixes.items() if fix is not None}


def _recorded_metadata(workspace: Workspace) -> ImageMetadata:
    """The metadata stage's record as it is in the workspace (empty when there is none)."""
    try:
        records = json.loads((workspace.root / METADATA_FILE).read_text())
    except (OSError, ValueError):
        records = {}
    return ImageMetadata(records if isinstance(records, dict) else {}, 0)


def current_metadata(workspace: Workspace, image_dir: str | Path | None, stage: str) -> ImageMetadata:
    """The workspace's metadata record, read again from the files when it was made by an older
    :func:`~photogram.io.images.read_exif` (it then lacks fields such as the XMP attitude and height);
    when the files cannot be read the old record is used and ``stage`` says so."""
    metadata = _recorded_metadata(workspace)
    if image_dir is not None and any(r.get("reader") != EXIF_READER_VERSION for r in metadata.records.values()):
        try:
            metadata = image_metadata(workspace, image_dir)
        except (OSError, ValueError) as err:
            logger.warning("%s: the images' metadata could not be read again (%s); using the older record without "
                           "the XMP attitude and height", stage, err)
    return metadata


def view_metadata(workspace: Workspace, images: dict, cameras: dict) -> dict:
    """Image id -> :class:`photogram.features.pairs.ViewMetadata` of the images whose metadata give an
    attitude and a height above ground (drone XMP), for footprint-based ``gps:K`` pairs."""
    from photogram.attitude import attitude_from_exif

    metadata = current_metadata(workspace, _recorded_image_dir(workspace, required=False), "matching")
    views = {}
    for image_id, record in images.items():
        exif = metadata.exif(record.name)
        attitude = attitude_from_exif(exif)
        height = exif.height_above_ground_m
        if attitude is None or height is None or not height > 0:
            continue
        camera = cameras[record.camera_id]
        views[image_id] = ViewMetadata(attitude.world_from_nominal, float(height), camera.calibration_matrix(),
                                       (camera.width, camera.height))
    return views


def image_metadata(workspace: Workspace, image_dir: str | Path, paths: list[Path] | None = None,
                   overwrite: bool = False) -> ImageMetadata:
    """The EXIF of every image of the folder, each file read once: the workspace's ``metadata.json``
    keeps the record of every file (by name and size in bytes) and only new or changed files are read
    (:func:`photogram.io.images.read_exif`, the header only). The workspace must belong to the folder
    (:func:`reconcile_image_source`; ``overwrite`` replaces another project)."""
    paths = list_images(image_dir) if paths is None else paths
    reconcile_image_source(workspace, image_dir, paths, overwrite)
    try:
        known = json.loads((workspace.root / METADATA_FILE).read_text())
    except (OSError, ValueError):
        known = {}
    known = known if isinstance(known, dict) else {}
    sizes = _file_sizes(paths)
    records, read = {}, 0
    for path in paths:
        size = sizes[path.name]
        entry = known.get(path.name)
        if (isinstance(entry, dict) and entry.get("bytes") == size and size >= 0
                and entry.get("reader") == EXIF_READER_VERSION):
            records[path.name] = entry
            continue
        read += 1
        try:
            records[path.name] = {"bytes": size, "reader": EXIF_READER_VERSION, "exif": asdict(read_exif(path))}
        except (OSError, ImageReadError) as err:  # the features stage names an unreadable file
            records[path.name] = {"bytes": size, "reader": EXIF_READER_VERSION, "exif": None,
                                  "error": str(getattr(err, "problem", err))}
    if read or set(records) != set(known):
        atomic_write_json(workspace.root / METADATA_FILE, records)
    logger.debug("metadata: %d images, %d read now", len(records), read)
    return ImageMetadata(records, read)


def run_metadata(workspace: Workspace, config: PipelineConfig | None = None, images: str | Path | None = None, *,
                 overwrite: bool = False) -> StageReport:
    """The metadata stage: the EXIF (focal length, GPS, gimbal attitude) of every image, read once into
    the workspace's ``metadata.json`` (:func:`image_metadata`); the features stage makes the cameras and
    the GPS pose priors from it. Writes ``reports/metadata.json`` (images, with a focal length, with GPS)."""
    start = time.perf_counter()
    image_dir = images if images is not None else _recorded_image_dir(workspace)
    metadata = image_metadata(workspace, image_dir, overwrite=overwrite)
    report = StageReport("metadata", metadata.read, len(metadata.records) - metadata.read,
                         {n: r["error"] for n, r in metadata.records.items() if r.get("error")},
                         time.perf_counter() - start)
    exifs = [metadata.exif(n) for n in metadata.records]
    atomic_write_json(workspace.reports_dir / "metadata.json", {
        **report.to_json(), "images": len(exifs),
        "with_focal_length": sum(e.focal_length_mm is not None or e.focal_length_35mm is not None for e in exifs),
        "with_gps": sum(e.has_gps for e in exifs),
        "cameras": sorted({f"{e.make or '?'} {e.model or '?'}" for e in exifs if e.make or e.model})})
    return report


def run_features(workspace: Workspace, config: PipelineConfig | None = None, images: str | Path | None = None, *,
                 overwrite: bool = False, executor: Executor | None = None) -> StageReport:
    """The features stage: detect and describe features of every image of the folder ``images`` (default:
    the folder the workspace records) into the workspace database, with ``config.features``.

    Images are read and described by ``executor`` (default: ``config.num_workers`` local processes, 0:
    one per core; see :mod:`photogram.executor`) and written here, one transaction per image, in image
    order as they finish; images that already have keypoints are skipped. The cameras start from the
    EXIF the metadata stage read (:func:`run_metadata`, run here first when it has not run on these
    files). The EXIF GPS position of each image that has one becomes its pose prior
    (:func:`photogram.geo.store_gps_priors`, covariance from
    ``config.georeferencing.gps_accuracy``, σ east, north, up in metres). A changed config recomputes the
    features and drops the matches (see :func:`_begin_stage`). Unreadable images are skipped with a
    warning naming the file and the reason. The workspace must belong to the folder
    (:func:`reconcile_image_source`; ``overwrite`` replaces another project). Writes
    ``reports/features.json``.
    """
    pipeline_config = config if config is not None else PipelineConfig()
    image_dir = images if images is not None else _recorded_image_dir(workspace)
    gps_accuracy = pipeline_config.georeferencing.gps_accuracy
    config = pipeline_config.features
    config.check()  # a config built by hand has not been checked
    start = time.perf_counter()
    report = StageReport("features")
    paths = list_images(image_dir)  # raises on a folder without images
    metadata = image_metadata(workspace, image_dir, paths, overwrite)
    if config.thermal is not None:
        config = _thermal_feature_config(paths, config)
    digest = stage_hash(config)
    _begin_stage(workspace, "features", digest, _FEATURE_TABLES, ("matching", "mapping"))
    db = workspace.db
    shared: dict[tuple, int] = {}  # camera_group_key -> camera id (single-camera mode)
    known_cameras = db.cameras()
    for image in db.images().values():
        shared.setdefault(camera_group_key(metadata.exif(image.name), known_cameras[image.camera_id]), image.camera_id)
    todo = []
    copies = duplicate_files(paths)
    for path in paths:
        if path in copies:
            why = f"a byte-identical copy of {copies[path].name} (a duplicate adds no view)"
            logger.warning(f"skipping {path}: {why}")
            report.failed[path.name] = why
            continue
        try:
            if db.has_keypoints(db.image_id(path.name)):
                report.skipped += 1
                continue
        except KeyError:
            pass
        todo.append(path)

    def store(name, keypoints, descriptors, size, camera, prior, error) -> None:
        if error is not None:
            logger.warning(f"skipping {Path(image_dir) / name}: {error}")
            report.failed[name] = error
            return
        with db.transaction():
            try:
                image_id = db.image_id(name)
            except KeyError:
                key = camera_group_key(metadata.exif(name), camera)
                camera_id = shared.get(key) if config.single_camera else None
                if camera_id is None:
                    camera_id = db.add_camera(camera, prior_focal_length=prior)
                    if config.single_camera:
                        shared[key] = camera_id
                        described = _describe_camera(key, camera, prior, bool(config.camera_file))
                        logger.info(f"camera {camera_id}: {described} (first image {name})")
                    found = None if config.camera_file else exif_focal(metadata.exif(name), camera.width, camera.height,
                                                                       sensor_width_mm=config.sensor_width_mm)
                    if found is not None and found.note:
                        logger.info(f"camera {camera_id}: {found.note}")
                image_id = db.add_image(name, camera_id)
            db.add_keypoints(image_id, keypoints)
            if config.detector == "liop":  # float32 as stored (the SIFT uint8 rule clips entries above 0.5)
                from photogram.io.colmap_db import DescriptorType

                db.add_descriptors(image_id, descriptors, descriptor_type=DescriptorType.UNDEFINED)
            else:
                db.add_descriptors(image_id, descriptors)
        report.processed += 1
        logger.debug("features: %s: %d keypoints", name, len(keypoints))

    runner = resolve_executor(executor, config.num_workers, len(todo))
    exifs = [metadata.exif(path.name) for path in todo]
    results = runner.map(_extract_image, todo, exifs, initializer=_feature_worker_init,
                         initargs=(config, runner.parallel))
    try:
        for result in progress(results, total=len(todo), desc="features", unit="img"):
            store(*result)
    finally:
        getattr(results, "close", lambda: None)()  # stops a pool whose results were not all consumed
    if db.images():
        from photogram.geo import store_gps_priors

        store_gps_priors(db, metadata.gps(), gps_accuracy)
    if report.processed + report.skipped == 0:
        raise ValueError(f"{image_dir}: no readable image ({len(report.failed)} unreadable)")
    report.seconds = time.perf_counter() - start
    logger.info("features: %d images described, %d already done, %d unreadable, %.1f s", report.processed,
                report.skipped, len(report.failed), report.seconds)
    workspace.mark_done("features", digest, {"images": report.processed + report.skipped,
                                             "image_dir": str(Path(image_dir).resolve()),
                                             "camera_file": config.camera_file,
                                             "seconds": report.seconds, "peak_rss_mb": peak_rss_mb()})
    atomic_write_json(workspace.reports_dir / "features.json", report.to_json())
    return report


def _recorded_image_dir(workspace: Workspace, required: bool = True) -> Path | None:
    """The image folder the workspace belongs to (``project.json``, or the features stage's record); None
    when none is recorded and not ``required``."""
    recorded = workspace.image_source() or {}
    folder = recorded.get("image_dir") or ((workspace.stage_record("features") or {}).get("info") or {}).get(
        "image_dir")
    if not folder and not required:
        return None
    if not folder:
        raise ValueError(f"{workspace.root}: no image folder recorded; give the images (`photogram features IMAGES "
                         f"-o {workspace.root}`)")
    return Path(folder)


def image_pairs(images: dict[int, str], config: MatchConfig, db=None,
                views: dict | None = None) -> list[tuple[int, int]]:
    """The pairs to match (id1 < id2): exhaustive, each image with the next ``sequential_window`` (in
    name order), the pairs listed in ``pairs_file``, GPS neighbours (``gps:K[:R]``), retrieval
    (``retrieval:K``), or a ``+``-joined union of these (see :mod:`photogram.features.pairs`).

    Args:
        images: image id -> name.
        db: the workspace database (GPS priors, descriptors), for ``gps`` and ``retrieval``.
        views: for ``gps``, image id -> :class:`~photogram.features.pairs.ViewMetadata` (see
            :func:`view_metadata`): neighbours by ground-footprint overlap when every GPS image has one.
    """
    spec = parse_pair_spec(config.pairs)
    if len(spec) > 1 or spec[0][0] in ("gps", "retrieval") or spec[0][1]:
        from dataclasses import replace

        pairs: set[tuple[int, int]] = set()
        for kind, args in spec:
            if kind in ("gps", "retrieval"):
                pairs |= select_pairs(images, kind, args, db, views)
            else:
                window = int(args[0]) if kind == "sequential" and args else config.sequential_window
                pairs |= set(image_pairs(images, replace(config, pairs=kind, sequential_window=window)))
        return sorted(pairs)
    ids = sorted(images, key=lambda i: images[i])
    if config.pairs == "exhaustive":
        return sorted((min(a, b), max(a, b)) for a, b in itertools.combinations(ids, 2))
    if config.pairs == "sequential":
        return sorted({(min(a, b), max(a, b)) for k, a in enumerate(ids)
                       for b in ids[k + 1:k + 1 + config.sequential_window]})
    if config.pairs == "file":
        if not config.pairs_file:
            raise ValueError("pairs 'file' needs a pairs_file")
        by_name = {name: image_id for image_id, name in images.items()}
        pairs = set()
        for line_no, line in enumerate(Path(config.pairs_file).read_text().splitlines(), start=1):
            text = line.split("#", 1)[0].strip()
            if not text:
                continue
            parts = text.split()
            if len(parts) != 2:
                raise ValueError(f"{config.pairs_file}:{line_no}: expected two image names, got {line!r}")
            missing = [n for n in parts if n not in by_name]
            if missing:
                raise ValueError(f"{config.pairs_file}:{line_no}: unknown image {missing[0]!r}")
            a, b = by_name[parts[0]], by_name[parts[1]]
            if a != b:
                pairs.add((min(a, b), max(a, b)))
        return sorted(pairs)
    raise ValueError(f"unknown pair pattern {config.pairs!r}; use 'exhaustive', 'sequential' or 'file'")


def run_matching(workspace: Workspace, config: PipelineConfig | None = None, *,
                 executor: Executor | None = None) -> StageReport:
    """The matching stage: match the selected pairs and verify each geometrically (``config.matching``);
    both are stored per pair, in pair order as they finish (``executor``: where the pairs run, default
    ``config.matching.num_workers`` local processes). Writes ``reports/matching.json``.

    Pairs already verified are skipped; a changed config recomputes every pair (see :func:`_begin_stage`).
    """
    config = (config if config is not None else PipelineConfig()).matching
    start = time.perf_counter()
    report = StageReport("matching")
    digest = stage_hash(config)
    _begin_stage(workspace, "matching", digest, ("two_view_geometries", "matches"), ("mapping",))
    db = workspace.db
    images = db.images()
    cameras = db.cameras()
    todo = []
    uses_gps = any(kind == "gps" for kind, _ in parse_pair_spec(config.pairs))
    views = view_metadata(workspace, images, cameras) if uses_gps else None
    for id1, id2 in image_pairs({i: r.name for i, r in images.items()}, config, db, views):
        if db.has_two_view_geometry(id1, id2):
            report.skipped += 1
        else:
            todo.append((id1, id2))

    def store(pair, matches, geometry) -> None:
        with db.transaction():
            db.add_matches(pair[0], pair[1], matches, replace=True)
            db.add_two_view_geometry(pair[0], pair[1], geometry, replace=True)
        report.processed += 1
        logger.debug("matching: %d-%d: %d matches, %d inliers (%s)", pair[0], pair[1], len(matches),
                     geometry.num_inliers, geometry.config.name)

    pair_cameras = [(cameras[images[p[0]].camera_id], cameras[images[p[1]].camera_id]) for p in todo]
    # each worker reads the (committed) features itself; results come back here to be written
    runner = resolve_executor(executor, config.num_workers, len(todo), min_parallel=4)
    results = runner.map(match_and_verify, todo, pair_cameras, initializer=worker_init,
                         initargs=(str(db.path), config, 1 if runner.parallel else None), chunksize=4)
    try:
        for result in progress(results, total=len(todo), desc="matching", unit="pair"):
            store(*result)
    finally:
        getattr(results, "close", lambda: None)()
    report.seconds = time.perf_counter() - start
    logger.info("matching: %d pairs matched and verified, %d already done, %.1f s", report.processed,
                report.skipped, report.seconds)
    workspace.mark_done("matching", digest, {"pairs": report.processed + report.skipped, "seconds": report.seconds,
                                             "peak_rss_mb": peak_rss_mb()})
    atomic_write_json(workspace.reports_dir / "matching.json", report.to_json())
    return report


def require_stages(workspace: Workspace, stage: str) -> None:
    """Refuse to run ``stage`` ("matching" or "mapping") on a workspace whose earlier stages never ran,
    with the command that runs them (rather than a misleading result such as "no overlap")."""
    def done(name: str) -> bool:
        return bool((workspace.stage_record(name) or {}).get("done"))

    if not done("features") or not workspace.db.num_images():
        raise ValueError(f"{workspace.root}: no features yet; run `photogram features IMAGES -o {workspace.root}` "
                         "first (or `photogram reconstruct IMAGES -o ...` for every stage)")
    if stage == "mapping" and not (done("matching") or done("given_matches")):
        raise ValueError(f"{workspace.root}: the images are not matched yet; run `photogram match "
                         f"{workspace.root}` first")


# reports that describe a model: they go when the models change (re-run the command to make them again)
MODEL_DEPENDENT_REPORTS = ("evaluation.json", "thermal.json")


def _models_digest(workspace: Workspace) -> str:
    """A hash of the bytes of every model file under ``sparse/`` (the models a later stage describes)."""
    import hashlib

    digest = hashlib.sha256()
    for k in workspace.model_indices():
        folder = workspace.sparse_dir(k, create=False)
        for name in ("cameras.bin", "images.bin", "points3D.bin"):
            try:
                digest.update(f"{k}/{name}".encode() + (folder / name).read_bytes())
            except OSError:
                digest.update(f"{k}/{name}: missing".encode())
    return digest.hexdigest()


def _drop_model_dependent_reports(workspace: Workspace) -> None:
    dropped = []
    for name in MODEL_DEPENDENT_REPORTS:
        path = workspace.reports_dir / name
        if path.exists():
            path.unlink()
            dropped.append(name)
    if dropped:
        logger.info("%s: the models changed; dropped reports/%s, which described the old ones (run `photogram "
                    "evaluate` again for a new evaluation)", workspace.root, ", reports/".join(dropped))


def run_mapping(workspace: Workspace, config: PipelineConfig | None = None, *, images: str | Path | None = None,
                write_models: bool = True, mapper=None) -> MappingStageReport:
    """The mapping stage: the models of the verified pairs in the database, written to ``sparse/<k>/``
    with a PLY cloud (points coloured from the images of ``images``, default the workspace's folder).

    The route comes from ``config.mapping.intrinsics`` and the camera file (:func:`mapping_route`: the
    calibrated mapper for "known" and "exif", the projective route for "unknown"); the calibrated mapper is
    ``config.mapping.mapper`` (:func:`resolve_mapper`): the incremental one (:func:`incremental_mapping`) or
    the global one (:func:`photogram.sfm.global_mapper.global_mapping`, which also writes
    ``reports/global_mapping.json``);
    ``mapper`` replaces it (same signature as :func:`incremental_mapping`, e.g.
    :func:`photogram.sfm.projective.uncalibrated_mapper`; its report's ``summary()`` goes into the mapping
    report). The mapper's options are :meth:`PipelineConfig.mapper_options`. With pose priors in the database
    (EXIF GPS), the calibrated mapper adjusts with them (unless ``config.georeferencing.gps_priors`` is False),
    so its models come out in the priors' local ENU frame; :func:`run_georeferencing` then georeferences every
    model. The calibrated route is skipped when it already ran with the same options on the same database and
    ``sparse/`` holds the models the pipeline wrote. Writes ``reports/mapping.json``.
    """
    pipeline_config = config if config is not None else PipelineConfig()
    options = pipeline_config.mapper_options()
    gps_priors = pipeline_config.georeferencing.gps_priors
    image_dir = images if images is not None else _recorded_image_dir(workspace, required=False)  # for colours
    start = time.perf_counter()
    from photogram._kernels import warm_kernels
    from photogram.ba.solver import SINGLE_THREAD_BLAS_BELOW

    chosen, why = resolve_mapper(pipeline_config.mapping.mapper, workspace.db, gps_priors)
    if mapper is None:
        logger.info("mapping: %s mapper (%s)", chosen, why)
    mapping_config = replace(pipeline_config.mapping, mapper=chosen)
    global_route = chosen == "global"
    groups = ["mapping", "global_mapping"] if global_route else ["mapping"]
    if 6 * workspace.db.num_images() >= SINGLE_THREAD_BLAS_BELOW:  # the adjustments will be sparse
        groups.append("large_ba")
    warm_kernels(tuple(groups))  # nothing to do when cached
    route = "given"
    if mapper is None:
        route, mapper = mapping_route(workspace, pipeline_config.mapping.intrinsics,
                                      pipeline_config.features.camera_file)
    db = workspace.db
    calibrated_mapper = incremental_mapping
    if global_route:
        from functools import partial

        from photogram.sfm.global_mapper import global_mapping

        calibrated_mapper = partial(global_mapping, global_options=pipeline_config.mapping.global_mapper)
    digest = _mapping_digest(workspace, options, gps_priors, image_dir, mapping_config)
    if write_models and mapper is None and workspace.is_done("mapping", digest) and _models_as_written(workspace):
        done = _finished_mapping(workspace)  # the same options on the same database: the models are on disk
        if done is not None:
            logger.info("mapping: done with the same options and inputs; %d model(s) read from %s", len(done[0]),
                        workspace.sparse_root)
            return _mapping_stage_report(*done, route, db, time.perf_counter() - start, skipped=True)
    models_before = _models_digest(workspace) if write_models else None
    cameras = db.cameras()
    images = {image_id: Image(image_id, record.name, record.camera_id, None,
                              db.read_keypoints(image_id)[:, :2].astype(np.float64))
              for image_id, record in db.images().items() if db.has_keypoints(image_id)}
    geometries = db.all_two_view_geometries()
    from photogram.geo import attach_attitudes, read_position_priors

    priors = read_position_priors(db)
    if priors is not None and options.attitude_priors:
        metadata = current_metadata(workspace, image_dir, "mapping")
        priors = attach_attitudes(priors, {i: metadata.exif(im.name) for i, im in images.items()})
    with_priors = {"position_priors": priors} if gps_priors and priors is not None and mapper is None else {}
    models, report = (mapper or calibrated_mapper)(cameras, images, geometries, options, **with_priors)
    if write_models:
        for rec in models:
            rec.update_point_errors()
            if image_dir is not None:
                pixels = {}
                for image_id in rec.registered_image_ids():
                    try:
                        pixels[image_id] = read_image(Path(image_dir) / rec.images[image_id].name)
                    except (ImageReadError, OSError) as err:
                        logger.warning("no colours from %s: %s", rec.images[image_id].name, err)
                rec.set_point_colors(pixels)
        write_sparse_models(workspace, models, "mapping")
        if _models_digest(workspace) != models_before:
            _drop_model_dependent_reports(workspace)
        infos = {name: (workspace.stage_record(name) or {}).get("info") or {} for name in ("features", "matching")}
        stage_seconds = {name: info.get("seconds") for name, info in infos.items()}
        stage_seconds["mapping"] = time.perf_counter() - start
        stage_memory = {name: info.get("peak_rss_mb") for name, info in infos.items()}
        stage_memory["mapping"] = peak_rss_mb()
        _write_refused_evidence(workspace, report)
        section = workspace.reports_dir / "global_mapping.json"
        if hasattr(report, "section"):  # the global mapper's steps
            atomic_write_json(section, report.section({i: im.name for i, im in images.items()}))
        else:
            section.unlink(missing_ok=True)
        order = getattr(report, "registration_order", {})
        atomic_write_json(workspace.root / "reports" / "mapping.json", {
            "seconds": stage_seconds,
            "peak_rss_mb": stage_memory,
            "registration_order": {str(k): [images[i].name for i in ids] for k, ids in order.items()},
            "models": [{"images": len(m.registered_image_ids()), "points": len(m.points3d),
                        "mean_track_length": m.mean_track_length(),
                        "mean_reprojection_error_px": m.mean_reprojection_error()} for m in models],
            "unregistered": {images[i].name: reason for i, reason in report.unregistered_reasons.items()},
            **({"focal_held": {str(k): why for k, why in report.focal_held.items()}}
               if getattr(report, "focal_held", None) else {}),
            **({"attitude": {str(k): fit for k, fit in report.attitude.items()}}
               if getattr(report, "attitude", None) else {}),
            **({"route": report.summary()} if hasattr(report, "summary") else {}),
        })
        workspace.mark_done("mapping", digest, {"adjusted_with_priors": bool(with_priors)})
    return _mapping_stage_report(models, report, route, db, time.perf_counter() - start)


def write_sparse_models(workspace: Workspace, models: list[Reconstruction], stage: str) -> None:
    """Write ``models`` (largest first) to ``sparse/<k>/`` (COLMAP binary and a coloured ``points3D.ply``),
    remove the folders of an earlier run's extra models, and record the bytes written (the
    ``sparse_models`` record: a later run tells the pipeline's models from models changed by hand)."""
    from photogram.io.colmap_model import write_model
    from photogram.io.ply import write_ply

    for k, rec in enumerate(models):
        folder = workspace.sparse_dir(k)
        write_model(rec, folder)
        points = np.array([p.xyz for p in rec.points3d.values()]).reshape(-1, 3)
        colors = np.array([p.color for p in rec.points3d.values()], dtype=np.uint8).reshape(-1, 3)
        write_ply(folder / "points3D.ply", points, colors)
    for stale in workspace.model_indices():  # models of an earlier run beyond this run's count
        if stale >= len(models):
            shutil.rmtree(workspace.sparse_dir(stale, create=False), ignore_errors=True)
    workspace.mark_done("sparse_models", _models_digest(workspace), {"written_by": stage})


def _models_as_written(workspace: Workspace) -> bool:
    """True when ``sparse/`` holds the bytes the pipeline last wrote there (mapping or georeferencing)."""
    return workspace.is_done("sparse_models", _models_digest(workspace))


@dataclass
class GeoreferencingStageReport(StageReport):
    """:func:`run_georeferencing`'s report: the section written to ``reports/georeference.json`` (empty
    when the images carry no GPS)."""

    summary: dict = field(default_factory=dict)


def _georeferencing_done(workspace: Workspace, digest: str, report_path: Path, start: float):
    """The georeferencing stage's report when it already ran with ``digest`` and its report reads back
    (None: run it again)."""
    if workspace.is_done("georeferencing", digest) and report_path.is_file():
        try:
            summary = json.loads(report_path.read_text())
            return GeoreferencingStageReport("georeferencing", 0, len(workspace.model_indices()), {},
                                             time.perf_counter() - start, summary)
        except ValueError:
            pass  # an unreadable report: georeferenced again
    return None


def run_georeferencing(workspace: Workspace, config: PipelineConfig | None = None, *,
                       models: list[Reconstruction] | None = None) -> GeoreferencingStageReport:
    """The georeferencing stage: every model of ``sparse/`` (or ``models``, the mapping stage's, changed in
    place) brought into the GPS priors' local ENU frame in metres and measured against them
    (:func:`photogram.georef.georeference_models`: already there when the mapper adjusted with the
    priors, else a robust Sim3), written back to ``sparse/<k>/`` with ``georeference.json`` (how, GPS
    residuals, outliers) and ``cameras_geo.csv`` (WGS84, UTM) beside each model, and
    ``reports/georeference.json``. Nothing to do when the database holds no position priors. Skipped
    when it already ran on the models now on disk with the same priors and settings. With
    ``config.georeferencing.gcp_file`` the models are georeferenced by their ground control points
    instead (:func:`_georeference_with_gcps`).
    """
    from photogram.geo import read_position_priors
    from photogram.georef import georeference_models, georeference_summary, write_georeference

    config = config if config is not None else PipelineConfig()
    start = time.perf_counter()
    if config.georeferencing.gcp_file:  # ground control points: their frame, inside bundle adjustment
        return _georeference_with_gcps(workspace, config, models, start)
    report_path = workspace.reports_dir / "georeference.json"
    priors = read_position_priors(workspace.db)
    if priors is None:
        report_path.unlink(missing_ok=True)  # from images that carried GPS before
        return GeoreferencingStageReport("georeferencing", 0, 0, {}, time.perf_counter() - start)
    adjusted = bool(((workspace.stage_record("mapping") or {}).get("info") or {}).get("adjusted_with_priors"))

    def digest() -> str:
        return config_hash({"georeferencing": asdict(config.georeferencing), "priors": workspace.db.counts(),
                            "adjusted_with_priors": adjusted, "models": _models_digest(workspace)})

    done = _georeferencing_done(workspace, digest(), report_path, start)
    if done is not None:
        return done
    models = models if models is not None else _read_models(workspace)
    models_before = _models_digest(workspace)
    georeferenced = georeference_models(models, priors, adjusted)
    if any(how.startswith("Sim3") for how, _ in georeferenced):  # the models moved: written again
        write_sparse_models(workspace, models, "georeferencing")
        if _models_digest(workspace) != models_before:
            _drop_model_dependent_reports(workspace)
    failed = {}
    for k, rec in enumerate(models):
        write_georeference(workspace.sparse_dir(k), rec, priors.frame, *georeferenced[k])
        if georeferenced[k][1] is None:
            failed[f"model {k}"] = georeferenced[k][0]
    summary = georeference_summary(georeferenced, priors.frame)
    atomic_write_json(report_path, summary)
    workspace.mark_done("georeferencing", digest(), {"method": summary.get("method")})
    return GeoreferencingStageReport("georeferencing", len(models) - len(failed), 0, failed,
                                     time.perf_counter() - start, summary)


GCP_WRITER = "georeferencing (control points)"


def _georeference_with_gcps(workspace: Workspace, config: PipelineConfig, models: list[Reconstruction] | None,
                            start: float) -> GeoreferencingStageReport:
    """Georeferencing by ground control points (``config.georeferencing.gcp_file``): each model measuring
    them is brought into their frame by a Sim3 and adjusted with them
    (:func:`photogram.ba.control_points.adjust_with_control_points`; check points reported), written to
    ``sparse/<k>/`` with ``georeference.json`` (the control-point report in ``control_points``), plus
    ``reports/gcp.json`` (model 0's per-point table) and ``reports/georeference.json`` (the summary).

    The adjustment always starts from the mapping's models: they are kept in ``gcp/mapped/<k>/`` and
    used again when ``sparse/`` holds models this stage wrote (a re-run with other check points or
    weights must not start from a model the old control points already pulled). A model that cannot be
    adjusted keeps the mapping's result (the reason is in the report). ``models`` (the mapping stage's)
    is updated in place. Skipped when it already ran with the same file, settings and models.
    """
    import copy
    import hashlib

    from photogram.ba.control_points import adjust_with_control_points
    from photogram.ba.solver import BundleOptions
    from photogram.georef import read_gcp_file, write_georeference
    from photogram.io.colmap_model import read_model, write_model

    geo = config.georeferencing
    gcp_path = Path(geo.gcp_file)
    report_path, section_path = workspace.reports_dir / "georeference.json", workspace.reports_dir / "gcp.json"
    gcps = read_gcp_file(gcp_path)  # a malformed file: ValueError naming the file and line, nothing changed
    file_digest = hashlib.sha256(gcp_path.read_bytes()).hexdigest()

    def digest() -> str:
        return config_hash({"georeferencing": asdict(geo), "gcp_file": file_digest, "models": _models_digest(workspace),
                            "mapping": asdict(config.mapper_options())})

    done = _georeferencing_done(workspace, digest(), report_path, start)
    if done is not None:
        return done
    mapped_root = workspace.root / "gcp" / "mapped"
    written_by = ((workspace.stage_record("sparse_models") or {}).get("info") or {}).get("written_by")
    indices = workspace.model_indices()
    if (written_by == GCP_WRITER and _models_as_written(workspace) and indices
            and all((mapped_root / str(k) / "images.bin").is_file() for k in indices)):
        mapped = [read_model(mapped_root / str(k)) for k in indices]  # the mapping's, before any control point
    else:
        mapped = models if models is not None else _read_models(workspace)
        shutil.rmtree(mapped_root, ignore_errors=True)
        for k, rec in enumerate(mapped):
            write_model(rec, mapped_root / str(k))
    options = config.mapper_options()
    stems = {Path(name).stem for m in gcps.measurements.values() for name in m} | {
        name for m in gcps.measurements.values() for name in m}
    adjusted, reports, failed = [], [], {}
    for k, rec in enumerate(mapped):
        rec = copy.deepcopy(rec)
        names = {rec.images[i].name for i in rec.registered_image_ids()}
        if not (names | {Path(n).stem for n in names}) & stems:
            reports.append(None)
            failed[f"model {k}"] = "no control point is measured in its images"
        else:
            try:
                reports.append(adjust_with_control_points(
                    rec, gcps, geo.control_points, BundleOptions(loss=options.ba_loss),
                    refine_focal=options.refine_focal, refine_principal_point=options.refine_principal_point,
                    refine_extra=options.refine_extra))
                rec.update_point_errors()
            except (ValueError, np.linalg.LinAlgError) as err:  # the mapping's model is kept
                rec = copy.deepcopy(mapped[k])
                reports.append(None)
                failed[f"model {k}"] = f"control points: {err}"
                logger.warning("model %d: not georeferenced by the control points: %s", k, err)
            if reports[-1] is not None and reports[-1].world_from_model is None:  # not even a Sim3
                failed[f"model {k}"] = reports[-1].method
        adjusted.append(rec)
    models_before = _models_digest(workspace)
    write_sparse_models(workspace, adjusted, GCP_WRITER)
    if _models_digest(workspace) != models_before:
        _drop_model_dependent_reports(workspace)
    for k, (rec, rep) in enumerate(zip(adjusted, reports, strict=True)):
        how = rep.method if rep is not None else f"not georeferenced: {failed.get(f'model {k}')}"
        write_georeference(workspace.sparse_dir(k), rec, None, how, None, {
            "gcp_file": str(gcp_path), "crs": gcps.crs, **({"control_points": rep.to_dict()} if rep else {})})
    if models is not None:
        models[:] = adjusted
    first = reports[0] if reports else None
    summary: dict = {"title": "Georeference (ground control points)", "gcp_file": str(gcp_path), "crs": gcps.crs,
                     "method": first.method if first is not None else failed.get("model 0", "no model")}
    if first is not None:
        section = first.to_dict()
        summary.update({k: section[k] for k in ("control_points", "check_points", "check_rmse_m",
                                                "leave_one_out_rmse_m", "sim3_leave_one_out_rmse_m") if k in section})
        summary["table"] = section.pop("table")  # the report's section has the points as a table instead
        atomic_write_json(section_path, section)
    else:
        section_path.unlink(missing_ok=True)
    atomic_write_json(report_path, summary)
    workspace.mark_done("georeferencing", digest(), {"method": summary.get("method")})
    return GeoreferencingStageReport("georeferencing", len(adjusted) - len(failed), 0, failed,
                                     time.perf_counter() - start, summary)


def resolve_mapper(mapper: str, db, gps_priors: bool = True) -> tuple[str, str]:
    """("incremental" | "global", why) for ``mapping.mapper`` (see :class:`photogram.config.MappingConfig`):
    "auto" is global when GPS priors are on and at least :data:`photogram.config.GLOBAL_WHEN_GPS_SHARE` of
    the images (3 or more) have a GPS prior in the database."""
    from photogram.config import GLOBAL_WHEN_GPS_SHARE

    if mapper != "auto":
        return mapper, "chosen"
    images = db.num_images()
    with_gps = sum(1 for p in db.pose_priors().values() if np.all(np.isfinite(p.position[:2])))
    if gps_priors and images >= 3 and with_gps >= GLOBAL_WHEN_GPS_SHARE * images:
        return "global", f"auto: {with_gps} of {images} images carry GPS, a survey"
    reason = "GPS priors off" if not gps_priors and with_gps else f"{with_gps} of {images} images carry GPS"
    return "incremental", f"auto: {reason}"


def _mapping_digest(workspace: Workspace, options: MapperOptions, gps_priors: bool, image_dir, mapping=None) -> str:
    """What decides whether mapping must run again: its options, the database's contents (counts of
    images, keypoints, matches, geometries, priors) and the colour source (and, checked beside it by
    :func:`_models_as_written`, that the models on disk are those the pipeline wrote)."""
    chosen = {} if mapping is None or mapping.mapper == "incremental" else {
        "mapper": mapping.mapper, "global_mapper": asdict(mapping.global_mapper)}  # the incremental digest as before
    return config_hash({"options": asdict(options), "gps_priors": gps_priors, "inputs": workspace.db.counts(),
                        "image_dir": None if image_dir is None else str(image_dir), **chosen})


def _mapping_stage_report(models: list[Reconstruction], mapping: MappingReport, route: str, db, seconds: float,
                          skipped: bool = False) -> MappingStageReport:
    names = {image_id: record.name for image_id, record in db.images().items()}
    registered = sum(len(m.registered_image_ids()) for m in models)
    return MappingStageReport("mapping", 0 if skipped else registered, registered if skipped else 0,
                              {names.get(i, str(i)): why for i, why in mapping.unregistered_reasons.items()},
                              seconds, models, mapping, route)


def _finished_mapping(workspace: Workspace) -> tuple[list[Reconstruction], MappingReport] | None:
    """The models of a finished mapping run and its report (registered images, the reasons of the others,
    from ``reports/mapping.json``); None when something is missing."""
    try:
        summary = json.loads((workspace.reports_dir / "mapping.json").read_text())
        models = _read_models(workspace)
    except (OSError, ValueError):
        return None
    by_name = {record.name: image_id for image_id, record in workspace.db.images().items()}
    report = MappingReport()
    for k, rec in enumerate(models):
        for image_id in rec.registered_image_ids():
            report.registered[image_id] = k
    report.unregistered_reasons = {by_name[name]: reason for name, reason in summary.get("unregistered", {}).items()
                                   if name in by_name}
    report.registration_order = {int(k): [by_name[n] for n in names if n in by_name]
                                 for k, names in summary.get("registration_order", {}).items()}
    return models, report


def _write_refused_evidence(workspace: Workspace, report) -> None:
    """``reports/view_graph.json`` (a report section): the pairs the cycle check removed before mapping,
    with the cycle each broke, and the merges of models; removed when this mapping had no such step."""
    path = workspace.reports_dir / "view_graph.json"
    check = getattr(report, "cycle_check", None)
    if check is None:
        path.unlink(missing_ok=True)
        return
    atomic_write_json(path, {"title": "Evidence refused before and during mapping", "cycle check": check.lines(),
                             "merges": list(getattr(report, "merges", [])) or ["no models merged"]})


def mapping_route(workspace: Workspace, intrinsics: str = "auto", camera_file: str | None = None):
    """The mapping route for ``--intrinsics`` (see :func:`photogram.sfm.projective.choose_intrinsics_route`):
    ("known" | "exif" | "unknown", the ``mapper`` for :func:`run_mapping` (None: the calibrated mapper))."""
    from photogram.sfm.projective import choose_intrinsics_route, uncalibrated_mapper

    db = workspace.db
    cameras = db.cameras()
    exif = bool(cameras) and all(db.prior_focal_length(camera_id) for camera_id in cameras)
    route = choose_intrinsics_route(intrinsics, camera_file is not None, exif, len(db.image_ids()))
    logger.info("mapping: intrinsics %s (%s)", route, {"known": "from the camera file", "exif": "EXIF or default focal "
                "length, refined by bundle adjustment", "unknown": "projective reconstruction, auto-calibration, "
                "self-calibrating bundle adjustment"}[route])
    return route, (uncalibrated_mapper(db.all_matches()) if route == "unknown" else None)


@dataclass
class ThermalStageReport(StageReport):
    """:func:`run_thermal`'s report: the document written to ``reports/thermal.json``."""

    document: dict = field(default_factory=dict)


@dataclass
class DenseStageReport(StageReport):
    """:func:`run_dense`'s report: the dense pipeline's :class:`photogram.dense.pipeline.DenseReport`."""

    dense: object | None = None


def _read_models(workspace: Workspace) -> list[Reconstruction]:
    from photogram.io.colmap_model import read_model

    return [read_model(workspace.sparse_dir(k, create=False)) for k in workspace.model_indices()]


def run_thermal(workspace: Workspace, config: PipelineConfig | None = None, *, images: str | Path | None = None,
                models: list[Reconstruction] | None = None) -> ThermalStageReport:
    """The thermal stage: per-point values of every model sampled from the original radiometric files
    (:func:`photogram.thermal.stage.compute_thermal_products`: ``sparse/<k>/points3D_thermal.ply``, the
    consistency report ``reports/thermal.json`` and its plots), with ``config.thermal.linear`` as the
    raw-count conversion. ``models`` default to those on disk; the images to the workspace's folder.
    It is skipped when it already ran on the same models (the bytes of ``sparse/``) with the same settings.
    """
    from photogram.thermal.radiometric import RadiometricCalibration
    from photogram.thermal.stage import compute_thermal_products

    config = config if config is not None else PipelineConfig()
    start = time.perf_counter()
    image_dir = images if images is not None else _recorded_image_dir(workspace)
    models = models if models is not None else _read_models(workspace)
    linear = config.thermal.linear
    try:  # the images the features stage left out (e.g. nearly uniform), for the report
        skipped = json.loads((workspace.reports_dir / "features.json").read_text()).get("failed", {})
    except (OSError, ValueError):
        skipped = {}
    digest = config_hash({"thermal": asdict(config.thermal), "preprocess": config.features.thermal,
                          "images": str(image_dir), "models": _models_digest(workspace), "skipped": skipped})
    document_path = workspace.reports_dir / "thermal.json"
    if workspace.is_done("thermal", digest) and document_path.is_file():  # same models, same settings
        try:
            document = json.loads(document_path.read_text())
            points = sum(m.get("points", 0) for m in document.get("models", []))
            return ThermalStageReport("thermal", 0, points, dict(skipped), time.perf_counter() - start, document)
        except ValueError:
            pass  # an unreadable report: computed again
    workspace.mark_started("thermal", digest)
    _, document = compute_thermal_products(workspace, image_dir, models,
                                           RadiometricCalibration.linear(*linear) if linear else None,
                                           config.features.thermal, skipped)
    workspace.mark_done("thermal", digest)
    return ThermalStageReport("thermal", sum(m.get("points", 0) for m in document.get("models", [])), 0,
                              dict(skipped), time.perf_counter() - start, document)


def _radiometric_source(workspace: Workspace, config: PipelineConfig, images: str | Path | None = None):
    """Where the dense products of a thermal workspace take their values from
    (:class:`photogram.thermal.views.RadiometricSource`): the original files, ``config.thermal.linear``'s
    conversion, and the thermal stage's drift (per-image offsets and the camera's radial fall-off) when
    ``config.dense.options.thermal_offsets`` (a warning, and the values as measured, when the thermal
    report has none). None when the workspace
    is not thermal."""
    if not config.thermal_enabled:
        return None
    from photogram.thermal.radiometric import RadiometricCalibration
    from photogram.thermal.views import RadiometricSource, read_image_drift

    image_dir = Path(images) if images is not None else _recorded_image_dir(workspace)
    linear = config.thermal.linear
    offsets = falloff = None
    if config.dense.options.thermal_offsets:
        try:
            offsets, falloff = read_image_drift(workspace.reports_dir / "thermal.json", config.dense.model)
        except (OSError, ValueError) as err:
            logger.warning("thermal offsets asked for but not available, the dense products keep the measured "
                           "values: %s", err)
        else:
            if not falloff:
                logger.warning("the thermal report has no radial fall-off of the camera (an older report, or "
                               "points seen at too similar distances from the image centre): only the per-image "
                               "offsets are removed")
    return RadiometricSource(image_dir, RadiometricCalibration.linear(*linear) if linear else None, offsets,
                             falloff)


def _temperature_hook(workspace: Workspace, model_index: int, source):
    """The dense stage's ``temperature`` hook for a thermal workspace: image name -> its values in the
    undistorted camera of ``dense/<k>/sparse`` (:meth:`RadiometricSource.values`), None when unreadable."""
    from photogram.io.colmap_model import read_model

    models: dict[str, object] = {}  # read on the first call: the dense stage undistorts the model first

    def values(name: str):
        if not models:
            models["original"] = read_model(workspace.sparse_dir(model_index, create=False))
            models["undistorted"] = read_model(workspace.root / "dense" / str(model_index) / "sparse")
            models["ids"] = {im.name: iid for iid, im in models["original"].images.items()}
        original, undistorted = models["original"], models["undistorted"]
        iid = models["ids"].get(name)
        if iid is None or iid not in undistorted.images:
            return None
        try:
            return source.values(name, original.cameras[original.images[iid].camera_id],
                                 undistorted.cameras[undistorted.images[iid].camera_id])[0]
        except (OSError, ValueError) as err:  # ImageReadError and FlirFormatError are OSError / ValueError
            logger.warning("dense: no temperatures from %s: %s", name, err)
            return None
    return values


def run_dense(workspace: Workspace, config: PipelineConfig | None = None, *,
              images: str | Path | None = None) -> DenseStageReport:
    """The dense stage: depth maps and fused points of model ``config.dense.model``
    (:func:`photogram.dense.pipeline.densify_workspace` with ``config.dense.options``, without the mesh:
    that is :func:`run_mesh`; ``reports/dense.json``). In a thermal workspace the fused points carry the
    values of the original radiometric files (:func:`_radiometric_source`)."""
    from photogram.dense.pipeline import densify_workspace

    config = config if config is not None else PipelineConfig()
    start = time.perf_counter()
    options = replace(config.dense.options, make_mesh=False)
    source = _radiometric_source(workspace, config, images)
    hook = _temperature_hook(workspace, config.dense.model, source) if source is not None else None
    dense = densify_workspace(workspace.root, options, config.dense.model, images, temperature=hook)
    computed = sum(v == "computed" for v in dense.depth_maps.values())
    return DenseStageReport("dense", computed, len(dense.depth_maps) - computed, dict(dense.skipped),
                            time.perf_counter() - start, dense)


@dataclass
class MeshStageReport(StageReport):
    """:func:`run_mesh`'s report: :class:`photogram.dense.pipeline.MeshReport` (``reports/mesh.json``), or
    None when there was nothing to mesh."""

    mesh: object | None = None


def run_mesh(workspace: Workspace, config: PipelineConfig | None = None, *,
             images: str | Path | None = None) -> MeshStageReport:
    """The mesh stage: a surface of the fused points of model ``config.dense.model``
    (:func:`photogram.dense.pipeline.mesh_workspace` with ``config.dense.options.mesh``: ``meshed.ply``,
    ``meshed.obj``, ``reports/mesh.json``), skipped when it already ran on the same points with the same
    options; then, with ``config.dense.options.texture``, its texture (``textured.obj/.mtl/.png``,
    ``textured.glb``; ``config.dense.options.texture_options``, images at ``dense.options.max_image_size``),
    and in a thermal workspace its float texture of the measured values (``textured_thermal.*``; the
    original files from ``images`` or the recorded folder, offsets per ``dense.options.thermal_offsets``).
    Too few oriented points to mesh is a warning (the fused points stay), not an error; so is a failed
    texturing (the mesh stays)."""
    from photogram.dense.pipeline import mesh_workspace

    config = config if config is not None else PipelineConfig()
    dense = config.dense.options
    start = time.perf_counter()
    try:
        thermal = _radiometric_source(workspace, config, images) if dense.texture else None
        mesh = mesh_workspace(workspace.root, dense.mesh, config.dense.model, texture=dense.texture,
                              texture_options=dense.texture_options, max_image_size=dense.max_image_size,
                              thermal=thermal)
    except ValueError as err:
        logger.warning("mesh: no mesh of dense/%d: %s", config.dense.model, err)
        return MeshStageReport("mesh", 0, 0, {f"dense/{config.dense.model}": str(err)}, time.perf_counter() - start)
    return MeshStageReport("mesh", 0 if mesh.reused else 1, 1 if mesh.reused else 0, {},
                           time.perf_counter() - start, mesh)


@dataclass
class RadianceStageReport(StageReport):
    """:func:`run_radiance`'s report: the training run (:class:`photogram.radiance.stage.RadianceRun`) and
    the report data written (``reports/radiance.json``)."""

    run: object | None = None
    report_path: Path | None = None


def run_radiance(workspace: Workspace, config: PipelineConfig | None = None, *,
                 checkpoint: str | Path | None = None, images: str | Path | None = None,
                 fresh: bool = False) -> RadianceStageReport:
    """The radiance stage: a radiance field trained on model ``config.radiance.model`` (default the largest)
    with ``config.radiance`` (:func:`photogram.radiance.stage.train_radiance`), checkpointed to
    ``radiance/checkpoint.pt`` (resumed from when it exists, unless ``fresh``), with
    ``reports/radiance.json`` and its render panels. Needs torch (``photogram[radiance]``)."""
    from photogram.radiance.stage import train_radiance, write_radiance_report

    config = (config if config is not None else PipelineConfig()).radiance
    start = time.perf_counter()
    out = Path(checkpoint) if checkpoint is not None else workspace.root / "radiance" / "checkpoint.pt"
    run = train_radiance(workspace.root, out, config.train, config.max_size, config.frames, config.eval_frames,
                         config.temperature_dir, config.model, images, fresh)
    report = write_radiance_report(workspace.reports_dir, run.trainer, run.evaluation)
    return RadianceStageReport("radiance", run.result.steps - run.start_step, run.start_step, {},
                               time.perf_counter() - start, run, report)


@dataclass
class ReconstructResult:
    """What :func:`reconstruct` did, stage by stage.

    Attributes:
        models: the sparse models written to ``sparse/<k>``, largest first.
        mapping: the mapping report (registered images, why the others were not).
        features, matching: the reports of those stages.
        route: the intrinsics route ("known", "exif" or "unknown").
        georeference: the georeferencing section (``reports/georeference.json``) or None (no GPS).
        thermal: the thermal stage's document (``reports/thermal.json``) or None when it did not run.
        dense: the dense stage's :class:`photogram.dense.pipeline.DenseReport` or None.
        mesh: the mesh stage's :class:`photogram.dense.pipeline.MeshReport` or None.
        radiance: the radiance stage's report, or None when it did not run.
        report_path: the HTML report written, or None; ``report_error`` why none was written.
        seconds: wall time per stage.
    """

    models: list[Reconstruction]
    mapping: MappingReport
    features: StageReport
    matching: StageReport
    route: str
    georeference: dict | None = None
    thermal: dict | None = None
    dense: object | None = None
    mesh: object | None = None
    radiance: RadianceStageReport | None = None
    report_path: Path | None = None
    report_error: str | None = None
    seconds: dict[str, float] = field(default_factory=dict)


def reconstruct(images: str | Path, workspace: Workspace, config: PipelineConfig | None = None,
                overwrite: bool = False) -> ReconstructResult:
    """Every stage of ``photogram reconstruct``, in order, on the folder ``images`` into ``workspace``.

    The order is decided here: metadata → features → matching → mapping (the intrinsics route of
    ``config.mapping.intrinsics``) → georeferencing (when the images carry GPS) → thermal (when
    ``config.features.thermal`` is set) → dense and mesh (when ``config.dense.enabled``) → radiance (when
    ``config.radiance.enabled``) → report (when ``config.report``). Each stage is
    ``run_<stage>(workspace, config)`` and returns a :class:`StageReport`. The resolved config is saved
    first as ``WORKSPACE/config.yaml``. Every stage skips the work it already did with the same config,
    so a re-run resumes and a second run with the same config does no work.

    Args:
        images: folder of images.
        workspace: an open :class:`Workspace`.
        config: a :class:`photogram.config.PipelineConfig` (default: the defaults).
        overwrite: the workspace belongs to another image folder: empty it first.
    Returns:
        :class:`ReconstructResult`.
    """
    from photogram.config import save_config

    config = config if config is not None else PipelineConfig()
    save_config(workspace.root, config)
    metadata = run_metadata(workspace, config, images, overwrite=overwrite)
    features = run_features(workspace, config, images)
    matching = run_matching(workspace, config)
    mapping = run_mapping(workspace, config, images=images)
    models = mapping.models
    seconds = {"metadata": metadata.seconds, "features": features.seconds, "matching": matching.seconds,
               "mapping": mapping.seconds}
    result = ReconstructResult(models, mapping.mapping, features, matching, mapping.route, seconds=seconds)
    if models:  # into the GPS frame, when the images carry GPS
        georeferencing = run_georeferencing(workspace, config, models=models)
        if georeferencing.summary:
            result.georeference, seconds["georeferencing"] = georeferencing.summary, georeferencing.seconds
    if config.thermal_enabled and models:  # per-point temperatures, reports/thermal.json
        thermal = run_thermal(workspace, config, images=images, models=models)
        result.thermal, seconds["thermal"] = thermal.document, thermal.seconds
    if config.dense.enabled and models:  # depth maps and fused points of one model, then its mesh
        dense = run_dense(workspace, config, images=images)
        result.dense, seconds["dense"] = dense.dense, dense.seconds
        if config.dense.options.make_mesh and dense.dense.num_points:
            mesh = run_mesh(workspace, config, images=images)
            result.mesh, seconds["mesh"] = mesh.mesh, mesh.seconds
    if config.radiance.enabled and models:  # a radiance field of the largest model
        result.radiance = run_radiance(workspace, config, images=images)
        seconds["radiance"] = result.radiance.seconds
    if config.report:
        from photogram.report import write_report

        try:
            result.report_path = Path(write_report(workspace.root, image_dir=images))
        except (OSError, ValueError) as err:  # the model is written; a failed report loses nothing
            result.report_error = str(err)
            logger.info("no report: %s", err)
    return result
