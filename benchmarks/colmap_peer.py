"""The COLMAP peer of the benchmarks, in one place: pycolmap's SIFT (CPU), exhaustive matching and
incremental mapping with the camera known and held fixed, as photogram runs with ``--camera``.

Used by ``pipeline.py``, ``robustness.py`` and ``uncalibrated.py`` (each runs it in a child process).
"""

from __future__ import annotations

import time
from pathlib import Path


def run_colmap_known_camera(images: str, camera: str, out: str, max_image_size: int, max_features: int | None = None,
                            dsp: bool = False, guided: bool = False) -> dict:
    """Reconstruct ``images`` with pycolmap into ``out`` (database.db, sparse/, model0/ = the largest model).

    Args:
        images: the image folder; camera: a photogram camera file (read for the first image's size).
        max_image_size: SIFT's longest image side; max_features: SIFT's feature cap (None: pycolmap's).
        dsp, guided: domain-size pooling in the descriptors; guided matching.
    Returns:
        {"times": {"features", "matching", "mapping"} seconds, "model": model0 folder or None,
        "num_models": models pycolmap made}.
    """
    import pycolmap

    from photogram.io.camera_files import read_camera_file
    from photogram.io.images import image_size, list_images

    width, height = image_size(list_images(images)[0])
    cam = read_camera_file(camera, width, height)
    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = cam.model
    reader.camera_params = ",".join(f"{p:.10g}" for p in cam.params)
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.max_image_size = max_image_size
    if max_features is not None:
        extraction.sift.max_num_features = max_features
    extraction.sift.domain_size_pooling = dsp
    matching = pycolmap.FeatureMatchingOptions()
    matching.guided_matching = guided
    options = pycolmap.IncrementalPipelineOptions()
    options.ba_refine_focal_length = False
    options.ba_refine_extra_params = False
    options.ba_refine_principal_point = False
    options.mapper.abs_pose_refine_focal_length = False
    options.mapper.abs_pose_refine_extra_params = False
    return run_colmap(images, out, reader, extraction, matching, options)


def run_colmap(images: str, out: str, reader, extraction, matching, mapping, camera_mode=None) -> dict:
    """pycolmap's extraction, exhaustive matching and incremental mapping of ``images`` into ``out``
    (database.db, sparse/, model0/ = the largest model), each on the CPU with 2 threads.

    Args:
        reader, extraction, matching, mapping: pycolmap ``ImageReaderOptions``,
            ``FeatureExtractionOptions``, ``FeatureMatchingOptions``, ``IncrementalPipelineOptions``.
        camera_mode: ``pycolmap.CameraMode`` (default SINGLE: one camera for every image).
    Returns:
        as :func:`run_colmap_known_camera`.
    """
    import pycolmap

    database = Path(out) / "database.db"
    Path(out).mkdir(parents=True, exist_ok=True)
    extraction.num_threads = matching.num_threads = mapping.num_threads = 2
    times = {}
    start = time.perf_counter()
    mode = pycolmap.CameraMode.SINGLE if camera_mode is None else camera_mode  # AUTO is 0: no `or`
    pycolmap.extract_features(database, images, camera_mode=mode, reader_options=reader,
                              extraction_options=extraction, device=pycolmap.Device.cpu)
    times["features"] = time.perf_counter() - start
    start = time.perf_counter()
    pycolmap.match_exhaustive(database, matching_options=matching, device=pycolmap.Device.cpu)
    times["matching"] = time.perf_counter() - start
    sparse = Path(out) / "sparse"
    sparse.mkdir(exist_ok=True)
    start = time.perf_counter()
    recs = pycolmap.incremental_mapping(database, images, sparse, mapping)
    times["mapping"] = time.perf_counter() - start
    best = max(recs.values(), key=lambda r: r.num_reg_images()) if recs else None
    model = Path(out) / "model0"
    if best is not None:
        model.mkdir(exist_ok=True)
        best.write_binary(str(model))
    return {"times": times, "model": str(model) if best is not None else None, "num_models": len(recs)}


def run_child(script: str | Path, *args: str) -> dict:
    """Run ``script --child ARGS`` in a fresh Python (its own memory and threads, a clean numba state)
    and return the JSON document its last stdout line holds; a failure raises with its stderr."""
    import json
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(script), "--child", *args], capture_output=True, text=True,
                          cwd=Path(script).parent)
    if proc.returncode != 0:
        raise RuntimeError(f"{args[0]} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])
