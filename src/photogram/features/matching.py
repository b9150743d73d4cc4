"""Descriptor matching: nearest neighbours with Lowe's ratio test and the mutual (cross) check.

Lowe, IJCV 2004 §7.1 (ratio test). Exact brute-force L2 search through BLAS matrix products.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class MatchingOptions:
    """Options of :func:`match_descriptors`.

    Attributes:
        ratio: keep a match when d₁ < ratio · d₂ (nearest over second-nearest L2 distance).
        mutual: keep only matches that are each other's nearest neighbour.
        max_distance: reject matches with L2 descriptor distance above this (unit-norm descriptors).
    """

    ratio: float = 0.8
    mutual: bool = True
    max_distance: float = 0.7


@njit(cache=True)
def _min_of(values: np.ndarray, start: int, stop: int) -> float:
    """Smallest of ``values[start:stop]`` (inf when empty), with eight independent running minima so
    that the loop runs at SIMD throughput instead of one compare's latency (exact in any order)."""
    m0 = m1 = m2 = m3 = m4 = m5 = m6 = m7 = np.inf
    j = start
    while j + 8 <= stop:
        m0 = min(m0, values[j])
        m1 = min(m1, values[j + 1])
        m2 = min(m2, values[j + 2])
        m3 = min(m3, values[j + 3])
        m4 = min(m4, values[j + 4])
        m5 = min(m5, values[j + 5])
        m6 = min(m6, values[j + 6])
        m7 = min(m7, values[j + 7])
        j += 8
    m = min(min(min(m0, m1), min(m2, m3)), min(min(m4, m5), min(m6, m7)))
    while j < stop:
        m = min(m, values[j])
        j += 1
    return m


@njit(cache=True)
def _two_smallest(values: np.ndarray, n: int, block_minima: np.ndarray) -> tuple[float, float, int]:
    """(smallest, second smallest, index of the first smallest) of ``values[:n]``; the second counts
    a repeated smallest value again. One vectorised pass over blocks of 128 (their minima into
    ``block_minima``), then the first smallest is looked for only inside the first block holding it."""
    size = 128
    best, block = np.inf, 0
    for b in range((n + size - 1) // size):
        m = _min_of(values, b * size, min(n, (b + 1) * size))
        block_minima[b] = m
        if m < best:
            best, block = m, b
    stop = min(n, (block + 1) * size)
    first = block * size
    while first < stop - 1 and values[first] != best:
        first += 1
    second = min(_min_of(values, block * size, first), _min_of(values, first + 1, stop))
    for b in range((n + size - 1) // size):
        if b != block:
            second = min(second, block_minima[b])
    return best, second, first


@njit(cache=True)
def _scan_tile(dots: np.ndarray, sq1: np.ndarray, sq2: np.ndarray, row0: int, col0: int, best_j: np.ndarray,
               best_d: np.ndarray, second_d: np.ndarray, col_best: np.ndarray, col_arg: np.ndarray,
               buffer: np.ndarray) -> None:
    """Fold one (R, C) tile of dot products (rows ``row0…``, columns ``col0…``) into the two smallest
    squared distances of each row and the smallest of each column seen so far.

    Per row: the distances ‖a‖² + ‖b‖² − 2 a·b of the tile into ``buffer`` (C,) with the column
    minima (first row wins a tie), then the smallest (first column wins a tie) and the second smallest
    of the buffer, merged with the row's two best of the earlier
    column tiles (:func:`_two_smallest`). Tiles visited in row-major order give exactly the result of
    one pass over the whole matrix.
    """
    num_cols = dots.shape[1]
    block_minima = np.empty((num_cols + 127) // 128)
    tile_best = col_best[col0:col0 + num_cols]  # views: unit-stride loops that LLVM vectorises
    tile_arg = col_arg[col0:col0 + num_cols]
    for r in range(dots.shape[0]):
        s1 = sq1[r]
        row = row0 + r
        products = dots[r]
        for j in range(num_cols):
            d = s1 + sq2[j] - 2.0 * products[j]
            buffer[j] = d
            if d < tile_best[j]:
                tile_best[j] = d
                tile_arg[j] = row
        m1, m2, j1 = _two_smallest(buffer, num_cols, block_minima)
        if m1 < best_d[row]:
            second_d[row] = min(best_d[row], m2)
            best_d[row] = m1
            best_j[row] = col0 + j1
        else:
            second_d[row] = min(second_d[row], m1)


def match_descriptors(descriptors1: np.ndarray, descriptors2: np.ndarray,
                      options: MatchingOptions | None = None, chunk: int = 512, col_chunk: int = 2048) -> np.ndarray:
    """Match two descriptor sets by exact nearest neighbours (brute force through BLAS).

    Squared L2 distances come from one matrix product per (chunk × col_chunk) tile,
    ‖a − b‖² = ‖a‖² + ‖b‖² − 2 a·b (float32 products, distances in float64), which measured several
    times faster than OpenCV's BFMatcher + knnMatch on 8k × 8k SIFT descriptors. Tiles of 512 × 2048
    (4 MB) stay in cache between the product and the scan that folds them into the per-row two best
    and per-column best (twice the GEMM throughput of 512-row strips of 8192 columns on this
    machine's 2 MB L2). The mutual check keeps, for each column, the row with the smallest distance.

    Args:
        descriptors1: (N1, D) float descriptors.
        descriptors2: (N2, D) float descriptors.
        options: ratio, mutual check and distance limit (on the L2 distance).
        chunk, col_chunk: rows and columns per matrix product (memory ~ chunk × col_chunk × 4 bytes).
    Returns:
        (M, 2) int indices (i1, i2) of the matches, sorted by i1.
    """
    options = options or MatchingOptions()
    d1 = np.ascontiguousarray(descriptors1, dtype=np.float32)
    d2 = np.ascontiguousarray(descriptors2, dtype=np.float32)
    if d1.ndim != 2 or d2.ndim != 2 or d1.shape[1] != d2.shape[1]:
        raise ValueError(f"descriptor arrays must be (N, D) with the same D, got {d1.shape} and {d2.shape}")
    n1, n2 = len(d1), len(d2)
    if n1 < 2 or n2 < 2:
        return np.zeros((0, 2), dtype=np.int64)
    sq1 = np.einsum("ij,ij->i", d1, d1)
    sq2 = np.einsum("ij,ij->i", d2, d2)
    d2t = np.ascontiguousarray(d2.T)
    best_j = np.full(n1, -1, dtype=np.int64)
    best_d = np.full(n1, np.inf)
    second_d = np.full(n1, np.inf)
    col_best = np.full(n2, np.inf)
    col_arg = np.full(n2, -1, dtype=np.int64)
    cols = min(col_chunk, n2)
    tile = np.empty(min(chunk, n1) * cols, dtype=np.float32)  # each tile C-contiguous (one kernel type)
    buffer = np.empty(cols)
    for start in range(0, n1, chunk):
        stop = min(start + chunk, n1)
        for col in range(0, n2, cols):
            col_stop = min(col + cols, n2)
            out = tile[:(stop - start) * (col_stop - col)].reshape(stop - start, col_stop - col)
            np.matmul(d1[start:stop], d2t[:, col:col_stop], out=out)
            _scan_tile(out, sq1[start:stop], sq2[col:col_stop], start, col, best_j, best_d, second_d, col_best,
                       col_arg, buffer)
    best = np.sqrt(np.maximum(best_d, 0.0))
    second = np.sqrt(np.maximum(second_d, 0.0))
    keep = (best < options.ratio * second) & (best <= options.max_distance)
    i1 = np.flatnonzero(keep)
    i2 = best_j[keep]
    if options.mutual:
        mutual = col_arg[i2] == i1
        i1, i2 = i1[mutual], i2[mutual]
    return np.column_stack([i1, i2])
