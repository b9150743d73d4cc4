"""Descriptor matching quality against a ground-truth homography (Mikolajczyk & Schmid, "A performance
evaluation of local descriptors", TPAMI 2005): recall = correct matches / ground-truth
correspondences, precision = correct matches / matches."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["MatchingRecall", "homography_correspondences", "matching_recall"]


def _transfer(H: np.ndarray, xy: np.ndarray) -> np.ndarray:
    p = np.c_[xy, np.ones(len(xy))] @ np.asarray(H, dtype=np.float64).T
    with np.errstate(divide="ignore", invalid="ignore"):
        return p[:, :2] / p[:, 2:]


def homography_correspondences(xy1: np.ndarray, xy2: np.ndarray, H: np.ndarray, max_error: float = 3.0) -> np.ndarray:
    """One-to-one ground-truth correspondences: keypoints i of image 1 and j of image 2 that are each
    other's nearest neighbour after mapping by H (image 1 -> image 2 pixels) and within ``max_error``.

    Args:
        xy1: (N1, 2), xy2: (N2, 2) keypoint positions (pixels, one convention for both and for H).
        H: (3, 3) homography mapping image-1 pixels to image-2 pixels.
        max_error: distance limit (pixels of image 2).
    Returns:
        (K, 2) int index pairs (i, j).
    """
    xy1, xy2 = np.asarray(xy1, dtype=np.float64), np.asarray(xy2, dtype=np.float64)
    if len(xy1) == 0 or len(xy2) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    mapped = _transfer(H, xy1)
    ok = np.all(np.isfinite(mapped), axis=1)
    d12, j = cKDTree(xy2).query(np.where(ok[:, None], mapped, 1e18), k=1)
    _, i_back = cKDTree(np.where(ok[:, None], mapped, 1e18)).query(xy2, k=1)
    i = np.arange(len(xy1))
    keep = ok & (d12 <= max_error) & (i_back[j] == i)
    return np.column_stack([i[keep], j[keep]]).astype(np.int64)


@dataclass
class MatchingRecall:
    """Matching quality of one image pair.

    Attributes:
        correspondences: ground-truth one-to-one correspondences among the keypoints.
        matches: matches proposed by the descriptor matcher.
        correct: matches within the distance limit of the ground truth.
    """

    correspondences: int
    matches: int
    correct: int

    @property
    def recall(self) -> float:
        return self.correct / self.correspondences if self.correspondences else 0.0

    @property
    def precision(self) -> float:
        return self.correct / self.matches if self.matches else 0.0


def matching_recall(xy1: np.ndarray, xy2: np.ndarray, matches: np.ndarray, H: np.ndarray,
                    max_error: float = 3.0) -> MatchingRecall:
    """Recall and precision of ``matches`` (M, 2) between keypoints ``xy1`` and ``xy2`` under the
    ground-truth homography ``H`` (see :func:`homography_correspondences`)."""
    corr = homography_correspondences(xy1, xy2, H, max_error)
    m = np.asarray(matches, dtype=np.int64).reshape(-1, 2)
    if len(m) == 0:
        return MatchingRecall(len(corr), 0, 0)
    err = np.linalg.norm(_transfer(H, np.asarray(xy1, dtype=np.float64)[m[:, 0]]) - np.asarray(xy2)[m[:, 1]], axis=1)
    return MatchingRecall(len(corr), len(m), int(np.count_nonzero(err <= max_error)))
