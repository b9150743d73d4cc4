"""Feature tracks: the connected components of the verified-match graph (union-find).

Each keypoint of each image is a node; each verified match joins two nodes. A component is a track:
the observations of one scene point. A component with two keypoints in the same image is inconsistent
(a wrong match somewhere: repeated or symmetric structure). Moulon & Monasse, "Unordered feature
tracking made fast and easy" (CVMP 2012) and OpenSfM drop it whole; on feature-poor or repeated
structure that loses long, mostly correct tracks for one wrong match. Given pair weights, such a
component is rebuilt instead: its matches are joined strongest pair first, and a match that would put
two keypoints of one image in a track is left out (a greedy maximum-weight consistent forest, as
COLMAP's correspondence graph keeps one observation per image and point).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True)
def _find(parent: np.ndarray, x: int) -> int:
    root = x
    while parent[root] != root:
        root = parent[root]
    while parent[x] != root:  # path compression
        nxt = parent[x]
        parent[x] = root
        x = nxt
    return root


@njit(cache=True)
def _union_all(parent: np.ndarray, rank: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    for k in range(a.shape[0]):
        ra, rb = _find(parent, a[k]), _find(parent, b[k])
        if ra == rb:
            continue
        if rank[ra] < rank[rb]:
            ra, rb = rb, ra
        parent[rb] = ra
        if rank[ra] == rank[rb]:
            rank[ra] += 1


@njit(cache=True)
def _union_consistent(parent: np.ndarray, a: np.ndarray, b: np.ndarray, image_of: np.ndarray,
                      num_images: int) -> int:
    """Join the matches (a[k], b[k]) in order, skipping those that would give a set two keypoints of
    one image; every node starts as its own set. Returns the number of matches skipped."""
    following = np.arange(parent.shape[0])  # circular member lists, one per set
    size = np.ones(parent.shape[0], dtype=np.int64)
    mark = np.full(num_images, -1, dtype=np.int64)
    skipped = 0
    for k in range(a.shape[0]):
        ra, rb = _find(parent, a[k]), _find(parent, b[k])
        if ra == rb:
            continue
        if size[ra] < size[rb]:
            ra, rb = rb, ra
        x = ra  # mark the images of the larger set, then look for one of them in the smaller
        while True:
            mark[image_of[x]] = k
            x = following[x]
            if x == ra:
                break
        clash = False
        x = rb
        while True:
            if mark[image_of[x]] == k:
                clash = True
                break
            x = following[x]
            if x == rb:
                break
        if clash:
            skipped += 1
            continue
        parent[rb] = ra
        size[ra] += size[rb]
        following[ra], following[rb] = following[rb], following[ra]  # splice the two circles
    return skipped


@njit(cache=True)
def _roots(parent: np.ndarray) -> np.ndarray:
    out = np.empty(parent.shape[0], dtype=np.int64)
    for x in range(parent.shape[0]):
        out[x] = _find(parent, x)
    return out


@dataclass
class Tracks:
    """Tracks over a set of images.

    Attributes:
        image_ids: (I,) the images, in the order of the global keypoint numbering.
        keypoint_offset: (I + 1,) global index of each image's first keypoint.
        track_of: (K,) track id of each global keypoint, −1 when it belongs to no (valid) track.
        track_ptr, track_nodes: CSR lists: track t's global keypoints are
            track_nodes[track_ptr[t]:track_ptr[t + 1]].
    """

    image_ids: np.ndarray
    keypoint_offset: np.ndarray
    track_of: np.ndarray
    track_ptr: np.ndarray
    track_nodes: np.ndarray

    @property
    def num_tracks(self) -> int:
        return int(len(self.track_ptr) - 1)

    def node(self, image_index: int, keypoint: np.ndarray | int) -> np.ndarray | int:
        """Global index of keypoint(s) of the image at ``image_index``."""
        return self.keypoint_offset[image_index] + keypoint

    def split(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(image index, keypoint index) of global keypoint indices."""
        image = np.searchsorted(self.keypoint_offset, nodes, side="right") - 1
        return image, nodes - self.keypoint_offset[image]

    def track_lengths(self) -> np.ndarray:
        return np.diff(self.track_ptr)


def build_tracks(image_ids: np.ndarray, num_keypoints: np.ndarray, pair_matches: dict[tuple[int, int], np.ndarray],
                 min_length: int = 2, pair_weights: dict[tuple[int, int], float] | None = None) -> Tracks:
    """Tracks from verified matches.

    Args:
        image_ids: (I,) image ids.
        num_keypoints: (I,) keypoint count of each image.
        pair_matches: {(image_id1, image_id2): (M, 2) keypoint indices} of the verified inlier matches.
        min_length: drop tracks with fewer observations.
        pair_weights: {pair: weight} (e.g. the pair's inliers): an inconsistent component (two keypoints
            of one image) is rebuilt from its matches, heaviest pair first, leaving out the matches that
            would make it inconsistent (see the module). None: inconsistent components are dropped.
    Returns:
        :class:`Tracks`: every track has at most one keypoint per image.
    """
    image_ids = np.asarray(image_ids, dtype=np.int64)
    index_of = {int(i): k for k, i in enumerate(image_ids)}
    offset = np.concatenate([[0], np.cumsum(np.asarray(num_keypoints, dtype=np.int64))])
    total = int(offset[-1])
    a_parts, b_parts = [], []
    for (id1, id2), matches in pair_matches.items():
        m = np.asarray(matches, dtype=np.int64).reshape(-1, 2)
        if len(m) == 0:
            continue
        a_parts.append(offset[index_of[int(id1)]] + m[:, 0])
        b_parts.append(offset[index_of[int(id2)]] + m[:, 1])
    parent = np.arange(total, dtype=np.int64)
    rank = np.zeros(total, dtype=np.int64)
    a_all = np.concatenate(a_parts) if a_parts else np.zeros(0, np.int64)
    b_all = np.concatenate(b_parts) if b_parts else np.zeros(0, np.int64)
    if a_parts:
        _union_all(parent, rank, a_all, b_all)
    roots = _roots(parent)
    image_of = np.repeat(np.arange(len(image_ids)), np.diff(offset))
    if pair_weights is not None and a_parts:
        roots = _split_inconsistent(parent, roots, image_of, len(image_ids), a_all, b_all, np.concatenate(
            [np.full(len(np.asarray(m).reshape(-1, 2)), float(pair_weights.get(pair, 0.0)))
             for pair, m in pair_matches.items() if len(np.asarray(m).reshape(-1, 2))]))
    # component sizes and consistency (one keypoint per image)
    order = np.lexsort((image_of, roots))
    r_sorted, img_sorted = roots[order], image_of[order]
    first = np.zeros(min(total, 1), dtype=bool)  # no keypoints at all: empty arrays, no tracks
    same_root = np.concatenate([first, r_sorted[1:] == r_sorted[:-1]])
    duplicate_image = same_root & np.concatenate([first, img_sorted[1:] == img_sorted[:-1]])
    bad_roots = np.unique(r_sorted[duplicate_image])
    unique_roots, counts = np.unique(roots, return_counts=True)
    good = (counts >= min_length) & ~np.isin(unique_roots, bad_roots)
    track_id_of_root = np.full(total, -1, dtype=np.int64)
    track_id_of_root[unique_roots[good]] = np.arange(int(good.sum()))
    track_of = track_id_of_root[roots]
    nodes = np.flatnonzero(track_of >= 0)
    nodes = nodes[np.argsort(track_of[nodes], kind="stable")]
    ptr = np.concatenate([[0], np.cumsum(np.bincount(track_of[nodes], minlength=int(good.sum())))])
    return Tracks(image_ids, offset, track_of, ptr.astype(np.int64), nodes.astype(np.int64))


def _duplicate_roots(roots: np.ndarray, image_of: np.ndarray) -> np.ndarray:
    """Roots of the components with two keypoints in one image."""
    order = np.lexsort((image_of, roots))
    r_sorted, img_sorted = roots[order], image_of[order]
    same = (r_sorted[1:] == r_sorted[:-1]) & (img_sorted[1:] == img_sorted[:-1])
    return np.unique(r_sorted[1:][same])


def _split_inconsistent(parent: np.ndarray, roots: np.ndarray, image_of: np.ndarray, num_images: int,
                        a: np.ndarray, b: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Rebuild the inconsistent components from their matches, heaviest first (see the module)."""
    bad = _duplicate_roots(roots, image_of)
    if bad.size == 0:
        return roots
    in_bad = np.isin(roots, bad)
    nodes = np.flatnonzero(in_bad)
    parent[nodes] = nodes
    edges = np.flatnonzero(in_bad[a])  # both ends share the component
    edges = edges[np.argsort(-weights[edges], kind="stable")]
    _union_consistent(parent, a[edges], b[edges], image_of, num_images)
    return _roots(parent)
