"""Pair selection that grows linearly with the number of images: GPS neighbours and image retrieval.

Pair specs (``MatchConfig.pairs``, ``--pairs``), joined with ``+`` for a union:

- ``gps:K`` / ``gps:K:R``: each image with a GPS prior is paired with its K nearest neighbours by
  horizontal (east, north) distance, only those within R metres when R is given (a k-d tree,
  O(N log N)); an image without GPS is paired with its K neighbours in name order (flight order), so
  mixed sets stay connected. When the metadata also give every GPS image's attitude and height above
  the ground (drone XMP), the K neighbours are instead the images whose ground footprints overlap it
  most (:func:`footprint_pairs`): a tilted camera looks tens of metres away from where it is, so the
  nearest cameras are not the nearest views.
- ``retrieval:K``: each image with its K most similar images by a bag of visual words over its SIFT
  descriptors, re-ranked spatially (:mod:`photogram.features.retrieval`).
- ``sequential:W``, ``exhaustive``, ``file``: as before (:func:`photogram.pipeline.image_pairs`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

logger = logging.getLogger(__name__)

PAIR_KINDS = ("exhaustive", "sequential", "file", "gps", "retrieval")


# kind -> (the most arguments it takes, the least, the spelling for messages)
_PAIR_ARGUMENTS = {"exhaustive": (0, 0, "exhaustive"), "file": (0, 0, "file"),
                   "sequential": (1, 0, "sequential[:W]"), "gps": (2, 1, "gps:K[:R]"),
                   "retrieval": (1, 1, "retrieval:K")}


def parse_pair_spec(spec: str) -> list[tuple[str, list[str]]]:
    """``"gps:10+retrieval:5"`` -> [("gps", ["10"]), ("retrieval", ["5"])].

    Every part is checked here, before any work: unknown kinds, a wrong number of arguments, and
    arguments that are not positive (W, K: integers >= 1; R: metres > 0) are errors naming the part.
    """
    parts = []
    for part in str(spec).split("+"):
        kind, *args = part.strip().split(":")
        if kind not in PAIR_KINDS:
            raise ValueError(f"unknown pair pattern {part!r} in {spec!r}; use exhaustive, sequential[:W], file, "
                             "gps:K[:R] or retrieval:K, joined with '+'")
        most, least, spelling = _PAIR_ARGUMENTS[kind]
        if not least <= len(args) <= most:
            raise ValueError(f"pair pattern {part!r}: expected {spelling}")
        for k, text in enumerate(args):
            if kind == "gps" and k == 1:
                _positive_float(text, f"pair pattern {part!r}: R (metres)")
            else:
                _positive_int(text, f"pair pattern {part!r}: {'W' if kind == 'sequential' else 'K'}")
        parts.append((kind, args))
    return parts


def _positive_float(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{what}: expected a positive number, got {text!r}")
    return value


def _positive_int(text: str, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"{what}: expected a positive integer, got {text!r}")
    return value


def knn_pairs(ids: np.ndarray, points: np.ndarray, k: int, max_distance: float | None = None) -> set[tuple[int, int]]:
    """Pairs (id1 < id2) of each point with its ``k`` nearest others (within ``max_distance``).

    Args:
        ids: (N,) image ids.
        points: (N, D) positions (metres).
    """
    from scipy.spatial import cKDTree

    ids = np.asarray(ids, dtype=np.int64)
    n = len(ids)
    if n < 2:
        return set()
    kk = min(k + 1, n)
    dist, nbr = cKDTree(points).query(points, k=kk, distance_upper_bound=np.inf if max_distance is None
                                      else float(max_distance))
    dist, nbr = np.atleast_2d(dist)[:, 1:], np.atleast_2d(nbr)[:, 1:]
    ok = np.isfinite(dist) & (nbr < n)
    return _unordered_pairs(np.repeat(ids, kk - 1).reshape(n, kk - 1)[ok], ids[np.minimum(nbr, n - 1)][ok])


def _unordered_pairs(a: np.ndarray, b: np.ndarray) -> set[tuple[int, int]]:
    """The pairs (min, max) of the ids ``a[i]``, ``b[i]``, without self-pairs."""
    keep = a != b
    a, b = a[keep], b[keep]
    return set(zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist(), strict=True))


#: pixels per side of the grid of rays that samples each footprint (:func:`ground_footprints`)
FOOTPRINT_GRID = 8
#: the farthest a footprint reaches, in flying heights (rays nearer the horizon are shortened to this)
FOOTPRINT_MAX_RANGE = 10.0


def ground_footprints(centres: np.ndarray, world_from_cam: np.ndarray, heights: np.ndarray,
                      calibrations: np.ndarray, sizes: np.ndarray,
                      grid: int = FOOTPRINT_GRID) -> tuple[np.ndarray, np.ndarray]:
    """Where each image looks on flat ground: its four corner rays and a grid of rays through the image
    intersected with the plane ``height`` below the camera (pinhole, distortion ignored).

    Args:
        centres: (N, 3) camera centres, ENU metres.
        world_from_cam: (N, 3, 3) ENU ``world_from_cam`` rotations (metadata attitude).
        heights: (N,) height of each camera above the ground, metres (> 0).
        calibrations: (N, 3, 3) pinhole calibration matrices (pixels).
        sizes: (N, 2) image width, height (pixels).
        grid: rays per image side for the samples.
    Returns:
        corners (N, 4, 2) east, north of the footprint's corners (in order around it) and samples
        (N, grid², 2) ground points of the grid. A ray within ~6° of the horizon or above it is cut at
        :data:`FOOTPRINT_MAX_RANGE` flying heights.
    """
    n = len(centres)
    t = (np.arange(grid) + 0.5) / grid
    unit = np.concatenate([np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
                           np.stack(np.meshgrid(t, t), axis=-1).reshape(-1, 2)])  # (4 + G², 2) of the frame
    pixels = unit[None] * np.asarray(sizes, dtype=np.float64)[:, None, :]
    homogeneous = np.concatenate([pixels, np.ones((n, len(unit), 1))], axis=2)
    rays_cam = np.einsum("nij,nkj->nki", np.linalg.inv(calibrations), homogeneous)
    rays = np.einsum("nij,nkj->nki", world_from_cam, rays_cam)
    norm = np.linalg.norm(rays, axis=2)
    down = np.maximum(-rays[..., 2], norm / FOOTPRINT_MAX_RANGE)  # cut rays near or above the horizon
    ground = centres[:, None, :2] + rays[..., :2] * (np.asarray(heights, dtype=np.float64)[:, None] / down)[..., None]
    return ground[:, :4], ground[:, 4:]


def _share_inside(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """(P,) share of each row's points (P, S, 2) inside the convex quadrilateral (P, 4, 2) of that row."""
    edges = np.roll(quads, -1, axis=1) - quads  # (P, 4, 2)
    rel = points[:, None, :, :] - quads[:, :, None, :]  # (P, 4, S, 2)
    cross = edges[:, :, None, 0] * rel[..., 1] - edges[:, :, None, 1] * rel[..., 0]
    inside = np.all(cross >= 0, axis=1) | np.all(cross <= 0, axis=1)
    return inside.mean(axis=1)


def footprint_pairs(ids: np.ndarray, corners: np.ndarray, samples: np.ndarray, k: int,
                    positions: np.ndarray | None = None, max_distance: float | None = None) -> set[tuple[int, int]]:
    """Pairs (id1 < id2) of each image with the ``k`` images whose ground footprints overlap it most.

    The overlap of two footprints is the larger of the two shares of one's samples inside the other
    (1 when one covers the other). Candidates are the 4k nearest footprints by their centres (a k-d
    tree); ranks break ties, and images with no overlapping neighbour, by footprint-centre distance, so
    every image keeps k neighbours even when its metadata are wrong.

    Args:
        ids: (N,) image ids.
        corners, samples: from :func:`ground_footprints`.
        positions: (N, 2) camera positions for ``max_distance`` (metres; None: no limit).
    """
    from scipy.spatial import cKDTree

    ids = np.asarray(ids, dtype=np.int64)
    n = len(ids)
    if n < 2:
        return set()
    centres = samples.mean(axis=1)
    kk = min(4 * k + 1, n)
    dist, nbr = cKDTree(centres).query(centres, k=kk)
    dist, nbr = np.atleast_2d(dist)[:, 1:], np.atleast_2d(nbr)[:, 1:]
    rows = np.repeat(np.arange(n), kk - 1)
    cols = nbr.ravel()
    overlap = np.maximum(_share_inside(samples[rows], corners[cols]), _share_inside(samples[cols], corners[rows]))
    overlap = overlap.reshape(n, kk - 1)
    order = np.lexsort((dist, -overlap), axis=1)[:, :k]  # most overlap first, then nearest
    chosen = np.take_along_axis(nbr, order, axis=1)
    a = np.repeat(np.arange(n), chosen.shape[1])
    b = chosen.ravel()
    if max_distance is not None and positions is not None:
        near = np.linalg.norm(positions[a] - positions[b], axis=1) <= float(max_distance)
        a, b = a[near], b[near]
    return _unordered_pairs(ids[a], ids[b])


@dataclass(frozen=True)
class ViewMetadata:
    """What an image's metadata say about where it looks, for :func:`gps_pairs`.

    Attributes:
        world_from_cam: (3, 3) ENU rotation of the camera (:func:`photogram.attitude.attitude_from_exif`).
        height_m: height above the ground (or the take-off point), metres.
        calibration: (3, 3) pinhole calibration (pixels), from the image's camera.
        size: (width, height) pixels.
    """

    world_from_cam: np.ndarray
    height_m: float
    calibration: np.ndarray
    size: tuple[int, int]


def gps_pairs(images: dict[int, str], priors, k: int, max_distance: float | None = None,
              views: dict[int, ViewMetadata] | None = None) -> set[tuple[int, int]]:
    """The ``gps:K[:R]`` pairs (see the module docstring).

    Args:
        images: image id -> name.
        priors: :class:`photogram.geo.PositionPriors` (or None: no image has GPS).
        views: image id -> :class:`ViewMetadata`; when every image with GPS has one (a positive
            height), neighbours are chosen by footprint overlap (:func:`footprint_pairs`).
    """
    ids = np.array(sorted(images), dtype=np.int64)
    index = priors.lookup(ids) if priors is not None else np.full(len(ids), -1)
    has = index >= 0
    with_gps = ids[has]
    centres = priors.centers[index[has]] if has.any() else np.zeros((0, 3))
    views = views or {}
    if len(with_gps) >= 2 and all(int(i) in views and views[int(i)].height_m > 0 for i in with_gps):
        chosen = [views[int(i)] for i in with_gps]
        corners, samples = ground_footprints(
            centres, np.stack([v.world_from_cam for v in chosen]), np.array([v.height_m for v in chosen]),
            np.stack([v.calibration for v in chosen]), np.array([v.size for v in chosen], dtype=np.float64))
        pairs = footprint_pairs(with_gps, corners, samples, k, centres[:, :2], max_distance)
        logger.info("pairs gps:%d: neighbours by ground-footprint overlap (metadata attitude and height of %d "
                    "images)", k, len(with_gps))
    else:
        pairs = knn_pairs(with_gps, centres[:, :2], k, max_distance) if len(with_gps) >= 2 else set()
    if not has.all():  # images without GPS: their neighbours in name (flight) order
        by_name = sorted(images, key=lambda i: images[i])
        position = {image_id: n for n, image_id in enumerate(by_name)}
        for image_id in ids[~has]:
            n = position[int(image_id)]
            for other in by_name[max(0, n - k):n] + by_name[n + 1:n + 1 + k]:
                pairs.add((min(int(image_id), other), max(int(image_id), other)))
    return pairs


def select_pairs(images: dict[int, str], kind: str, args: list[str], db,
                 views: dict[int, ViewMetadata] | None = None) -> set[tuple[int, int]]:
    """The pairs of one ``gps`` or ``retrieval`` spec part, reading what they need from ``db``
    (``views``: see :func:`gps_pairs`)."""
    if kind == "gps":
        if not args or len(args) > 2:
            raise ValueError("pairs 'gps' needs K nearest neighbours: gps:K or gps:K:RADIUS_M")
        k = _positive_int(args[0], "gps:K")
        radius = _positive_float(args[1], "gps:K:R") if len(args) == 2 else None
        from photogram.geo import read_position_priors

        priors = read_position_priors(db) if db is not None else None
        if priors is None:
            logger.warning("pairs gps:%d: no image has a GPS prior; pairing by name order", k)
        return gps_pairs(images, priors, k, radius, views)
    if kind == "retrieval":
        if len(args) != 1:
            raise ValueError("pairs 'retrieval' needs K: retrieval:K")
        from photogram.features.retrieval import retrieval_pairs

        return retrieval_pairs(db, _positive_int(args[0], "retrieval:K"), image_ids=sorted(images))
    raise ValueError(f"select_pairs: {kind!r} is not a GPS or retrieval spec")
