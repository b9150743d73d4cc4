"""Pair selection that grows linearly with the number of images: GPS neighbours and image retrieval.

Pair specs (``MatchConfig.pairs``, ``--pairs``), joined with ``+`` for a union:

- ``gps:K`` / ``gps:K:R``: each image with a GPS prior is paired with its K nearest neighbours by
  horizontal (east, north) distance, only those within R metres when R is given (a k-d tree,
  O(N log N)); an image without GPS is paired with its K neighbours in name order (flight order), so
  mixed sets stay connected.
- ``retrieval:K``: each image with its K most similar images by a bag of visual words over its SIFT
  descriptors, re-ranked spatially (:mod:`photogram.features.retrieval`).
- ``sequential:W``, ``exhaustive``, ``file``: as before (:func:`photogram.pipeline.image_pairs`).
"""

from __future__ import annotations

import numpy as np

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
    a = np.repeat(ids, kk - 1).reshape(n, kk - 1)[ok]
    b = ids[np.minimum(nbr, n - 1)][ok]
    keep = a != b
    a, b = a[keep], b[keep]
    return set(zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist(), strict=True))


def gps_pairs(images: dict[int, str], priors, k: int, max_distance: float | None = None) -> set[tuple[int, int]]:
    """The ``gps:K[:R]`` pairs (see the module docstring).

    Args:
        images: image id -> name.
        priors: :class:`photogram.geo.PositionPriors` (or None: no image has GPS).
    """
    ids = np.array(sorted(images), dtype=np.int64)
    index = priors.lookup(ids) if priors is not None else np.full(len(ids), -1)
    has = index >= 0
    pairs = knn_pairs(ids[has], priors.centers[index[has], :2], k, max_distance) if has.sum() >= 2 else set()
    if not has.all():  # images without GPS: their neighbours in name (flight) order
        by_name = sorted(images, key=lambda i: images[i])
        position = {image_id: n for n, image_id in enumerate(by_name)}
        for image_id in ids[~has]:
            n = position[int(image_id)]
            for other in by_name[max(0, n - k):n] + by_name[n + 1:n + 1 + k]:
                pairs.add((min(int(image_id), other), max(int(image_id), other)))
    return pairs


def select_pairs(images: dict[int, str], kind: str, args: list[str], db) -> set[tuple[int, int]]:
    """The pairs of one ``gps`` or ``retrieval`` spec part, reading what they need from ``db``."""
    if kind == "gps":
        if not args or len(args) > 2:
            raise ValueError("pairs 'gps' needs K nearest neighbours: gps:K or gps:K:RADIUS_M")
        k = _positive_int(args[0], "gps:K")
        radius = _positive_float(args[1], "gps:K:R") if len(args) == 2 else None
        from photogram.geo import read_position_priors

        priors = read_position_priors(db) if db is not None else None
        if priors is None:
            import logging

            logging.getLogger(__name__).warning("pairs gps:%d: no image has a GPS prior; pairing by name order", k)
        return gps_pairs(images, priors, k, radius)
    if kind == "retrieval":
        if len(args) != 1:
            raise ValueError("pairs 'retrieval' needs K: retrieval:K")
        from photogram.features.retrieval import retrieval_pairs

        return retrieval_pairs(db, _positive_int(args[0], "retrieval:K"), image_ids=sorted(images))
    raise ValueError(f"select_pairs: {kind!r} is not a GPS or retrieval spec")
