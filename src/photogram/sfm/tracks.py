"""Feature tracks: the connected components of the verified-match graph (union-find).

Each keypoint of each image is a node; each verified match joins two nodes. A component is a track:
the observations of one scene point. A track with two keypoints in the same image is inconsistent (a
wrong match somewhere) and is dropped, as in Moulon & Monasse, "Unordered feature tracking made fast
and easy" (CVMP 2012) and OpenSfM.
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
                 min_length: int = 2) -> Tracks:
    """Tracks from verified matches.

    Args:
        image_ids: (I,) image ids.
        num_keypoints: (I,) keypoint count of each image.
        pair_matches: {(image_id1, image_id2): (M, 2) keypoint indices} of the verified inlier matches.
        min_length: drop tracks with fewer observations.
    Returns:
        :class:`Tracks`; tracks with two keypoints in one image are dropped.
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
    if a_parts:
        _union_all(parent, rank, np.concatenate(a_parts), np.concatenate(b_parts))
    roots = _roots(parent)
    image_of = np.repeat(np.arange(len(image_ids)), np.diff(offset))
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
