"""Matching and geometric verification of one image pair: the matching stage's task in its workers,
and the stage's configuration (:class:`MatchConfig`).

A worker process (:class:`photogram.executor.LocalExecutor`, a Dask worker) is set up once by
:func:`worker_init` (a read-only database, the options, a cache of each image's keypoints, descriptors
and search index), then runs :func:`match_and_verify` per pair: descriptor matching
(:func:`~photogram.features.matching.match_descriptors`), E/F/H verification
(:func:`~photogram.geometry.two_view.estimate_two_view_geometry`) and, when asked, guided matching
(:func:`~photogram.features.guided.guided_matches`). The stage itself (pair selection, writing the
results) is :func:`photogram.pipeline.run_matching`.

This module imports only what a pair needs (about 0.35 s in a new process, where the whole pipeline
with its bundle adjuster, dense and radiance options takes about 0.9 s): a ``spawn`` worker imports the
module of its task function and of the classes it unpickles, and that time is paid before its first pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from photogram.camera import Camera
from photogram.features.guided import guided_matches
from photogram.features.matching import IndexCache, MatchingOptions, match_descriptors
from photogram.geometry.relative_pose import fundamental_from_relative_pose
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry, ideal_pixels
from photogram.scene.two_view_geometry import TwoViewConfiguration


@dataclass(frozen=True)
class MatchConfig:
    """Pair selection, matching and verification.

    Attributes:
        pairs: "exhaustive", "sequential", "file", "gps:K[:R]" (K nearest by GPS, within R metres),
            "retrieval:K" (K most similar by visual words), or a "+"-joined union (:func:`image_pairs`).
        sequential_window: with "sequential", each image is matched with the next this many.
        pairs_file: with "file", a text file of image-name pairs, one pair per line (COLMAP's
            match_list format: ``name1 name2``; ``#`` comments).
        num_workers: processes matching and verifying pairs (0: one per CPU core; 1: in process).
        guided: after verification, search the unmatched keypoints again inside the epipolar band
            (``guided_max_error`` pixels) of the pair's E or F, and add those matches to the inliers.
        matching: ratio test, mutual check, nearest-neighbour search: by default the inverted file over
            k-means cells ("ivf", as COLMAP's default CPU matcher, FAISS IVF-flat), about twice as fast as
            the brute force on 10 000 descriptors per image for about 4 % fewer verified inliers on
            fountain-P11 (``benchmarks/matching.py``); ``MatchingOptions(search="exact")`` for brute force.
        verification: two-view geometry options.
        seed: RANSAC seed; each pair draws from its own generator seeded by (seed, id1, id2), so the
            result of a pair does not depend on the order or the process it ran in.
    """

    pairs: str = "exhaustive"
    sequential_window: int = 10
    pairs_file: str | None = None
    matching: MatchingOptions = field(default_factory=lambda: MatchingOptions(search="ivf"))
    verification: TwoViewGeometryOptions = field(default_factory=lambda: TwoViewGeometryOptions(max_error=4.0))
    num_workers: int = 0
    guided: bool = False
    guided_max_error: float = 2.0
    seed: int = 0



# the state of a worker process, set by worker_init
_WORKER: dict = {}


def worker_init(database: str, config: MatchConfig, blas_threads: int | None = None) -> None:
    """Set this process up for :func:`match_and_verify`: the database at ``database`` opened read-only,
    ``config``, empty feature and index caches; ``blas_threads``: limit BLAS to this many threads (one
    per worker when several share the cores)."""
    from photogram.io.colmap_db import ColmapDatabase

    if blas_threads is not None:  # several matching processes: one BLAS thread each, no oversubscription
        from threadpoolctl import threadpool_limits

        _WORKER["blas_limit"] = threadpool_limits(limits=blas_threads, user_api="blas")
    _WORKER["db"] = ColmapDatabase(database, readonly=True)
    _WORKER["config"] = config
    _WORKER["cache"] = {}
    _WORKER["indices"] = IndexCache(max_size=65)  # as many images as the descriptor cache holds


def _worker_load(image_id: int, index: bool = False) -> tuple:
    """(keypoints, descriptors) of an image, read once per worker (at most 65 images kept); with
    ``index`` also its search index (:func:`~photogram.features.matching.build_index`), built once."""
    cache = _WORKER["cache"]
    if image_id not in cache:
        if len(cache) > 64:
            cache.clear()
        db = _WORKER["db"]
        cache[image_id] = (db.read_keypoints(image_id)[:, :2].astype(np.float64), db.read_descriptors(image_id))
    if not index:
        return cache[image_id]
    return (*cache[image_id], _WORKER["indices"].get(image_id, cache[image_id][1], _WORKER["config"].matching))


def match_and_verify(pair: tuple[int, int], cameras: tuple[Camera, Camera]):
    """(pair, (M, 2) matches, :class:`~photogram.scene.two_view_geometry.TwoViewGeometry`) of one image
    pair (id1, id2) with their cameras, in a process set up by :func:`worker_init`. The RANSAC generator
    is seeded by (seed, id1, id2), so the result does not depend on the worker or the order."""
    config = _WORKER["config"]
    if config.matching.search != "exact":  # an approximate search: each image's index built once
        (k1, d1, index1), (k2, d2, index2) = _worker_load(pair[0], True), _worker_load(pair[1], True)
        matches = match_descriptors(d1, d2, config.matching, index1=index1, index2=index2)
    else:
        (k1, d1), (k2, d2) = _worker_load(pair[0]), _worker_load(pair[1])
        matches = match_descriptors(d1, d2, config.matching)
    rng = np.random.default_rng([config.seed, *pair])
    geometry = estimate_two_view_geometry(k1, k2, matches, cameras[0], cameras[1], config.verification, rng)
    if config.guided and geometry.config in (TwoViewConfiguration.CALIBRATED, TwoViewConfiguration.UNCALIBRATED):
        F = (fundamental_from_relative_pose(geometry.cam2_from_cam1, cameras[0], cameras[1])
             if geometry.config == TwoViewConfiguration.CALIBRATED else geometry.F)
        u1, u2 = ideal_pixels(cameras[0], k1), ideal_pixels(cameras[1], k2)
        extra = guided_matches(u1, u2, d1, d2, F, geometry.inlier_matches, config.guided_max_error,
                               config.matching.ratio, config.matching.max_distance)
        if len(extra):
            geometry.inlier_matches = np.vstack([geometry.inlier_matches, extra])
            matches = np.vstack([matches, extra])
    return pair, matches, geometry
