"""Descriptor matching: nearest neighbours with Lowe's ratio test and the mutual (cross) check.

Lowe, IJCV 2004 §7.1 (ratio test). Two searches (``MatchingOptions.search``):

* ``"exact"``: brute-force L2 search through BLAS matrix products;
* ``"kdtree"``: approximate nearest neighbours in a forest of randomised kd-trees (OpenCV's FLANN;
  Muja & Lowe, VISAPP 2009), as COLMAP's CPU matcher up to 3.11 (4 trees, 128 leaves checked per
  query);
* ``"ivf"``: an inverted file over k-means cells (Jégou, Douze & Schmid, PAMI 2011, "IVF-flat"), as
  COLMAP's CPU matcher since 3.12 (FAISS ``IndexIVFFlat``, 4 √N cells, 4 cells probed per query): the
  queries are compared with the cell centres by one matrix product, then exactly with the descriptors
  of their ``ivf_probes`` nearest cells only.

In both approximate searches the distances of the returned neighbours are recomputed exactly and the
ratio test, distance limit and mutual check have the semantics of the exact search; each image's index
is built once (:class:`FlannIndex`, :class:`IvfIndex`, cached by :class:`IndexCache`) and queried for
all its pairs.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
from numba import njit

SEARCHES = ("exact", "kdtree", "ivf")


@dataclass(frozen=True)
class MatchingOptions:
    """Options of :func:`match_descriptors`.

    Attributes:
        ratio: keep a match when d₁ < ratio · d₂ (nearest over second-nearest L2 distance).
        mutual: keep only matches that are each other's nearest neighbour.
        max_distance: reject matches with L2 descriptor distance above this (unit-norm descriptors).
        search: "exact" (brute force), "kdtree" (approximate: FLANN randomised kd-trees) or "ivf"
            (approximate: inverted file over k-means cells); see the module docstring.
        ratio_both_ways: also apply the ratio test the other way (COLMAP's matcher): a match (i, j) is
            kept only when j's nearest over second-nearest distance among the first image's
            descriptors is below ``ratio`` too.
        kdtree_trees: with "kdtree", randomised trees per image (COLMAP: 4).
        kdtree_checks: with "kdtree", leaves visited per query (COLMAP: 128); fewer is faster and
            misses more true nearest neighbours.
        ivf_lists: with "ivf", k-means cells per image as a multiple of √N (COLMAP: 4); images of
            fewer than 512 descriptors get one cell (exact search).
        ivf_probes: with "ivf", nearest cells searched per query (COLMAP: 4).
        ivf_iterations: with "ivf", k-means (Lloyd) iterations of each image's cells.
    """

    ratio: float = 0.8
    mutual: bool = True
    max_distance: float = 0.7
    search: str = "exact"
    ratio_both_ways: bool = False
    kdtree_trees: int = 4
    kdtree_checks: int = 128
    ivf_lists: float = 4.0
    ivf_probes: int = 4
    ivf_iterations: int = 5

    def __post_init__(self) -> None:
        if self.search not in SEARCHES:
            raise ValueError(f"MatchingOptions.search must be one of {', '.join(map(repr, SEARCHES))}, "
                             f"got {self.search!r}")
        if not 0.0 < self.ratio <= 1.0:
            raise ValueError(f"MatchingOptions.ratio must be in (0, 1], got {self.ratio}")
        if not self.max_distance > 0.0:
            raise ValueError(f"MatchingOptions.max_distance must be positive, got {self.max_distance}")
        if self.kdtree_trees < 1 or self.kdtree_checks < 1:
            raise ValueError(f"MatchingOptions.kdtree_trees and kdtree_checks must be positive, got "
                             f"{self.kdtree_trees} and {self.kdtree_checks}")
        if not self.ivf_lists > 0.0 or self.ivf_probes < 1 or self.ivf_iterations < 0:
            raise ValueError(f"MatchingOptions: need ivf_lists > 0, ivf_probes >= 1 and ivf_iterations >= 0, got "
                             f"{self.ivf_lists}, {self.ivf_probes} and {self.ivf_iterations}")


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


@njit(cache=True, inline="always")
def _merge_row(buffer: np.ndarray, num_cols: int, block_minima: np.ndarray, row: int, col0: int, best_j: np.ndarray,
               best_d: np.ndarray, second_d: np.ndarray) -> None:
    """Merge the two smallest squared distances of one row's tile (``buffer``, columns ``col0…``) into the
    row's two best of the earlier column tiles (the smallest's column into ``best_j``)."""
    m1, m2, j1 = _two_smallest(buffer, num_cols, block_minima)
    if m1 < best_d[row]:
        second_d[row] = min(best_d[row], m2)
        best_d[row] = m1
        best_j[row] = col0 + j1
    else:
        second_d[row] = min(second_d[row], m1)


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
        _merge_row(buffer, num_cols, block_minima, row, col0, best_j, best_d, second_d)


@njit(cache=True)
def _scan_tile_two_way(dots: np.ndarray, sq1: np.ndarray, sq2: np.ndarray, row0: int, col0: int, best_j: np.ndarray,
                       best_d: np.ndarray, second_d: np.ndarray, col_best: np.ndarray, col_second: np.ndarray,
                       col_arg: np.ndarray, buffer: np.ndarray) -> None:
    """:func:`_scan_tile` that also keeps the second smallest squared distance of each column
    (``col_second``; a repeated smallest value counts again, as for the rows), for the ratio test the
    other way. A separate kernel so that the one-way scan stays as it is."""
    num_cols = dots.shape[1]
    block_minima = np.empty((num_cols + 127) // 128)
    tile_best = col_best[col0:col0 + num_cols]
    tile_second = col_second[col0:col0 + num_cols]
    tile_arg = col_arg[col0:col0 + num_cols]
    for r in range(dots.shape[0]):
        s1 = sq1[r]
        row = row0 + r
        products = dots[r]
        for j in range(num_cols):
            d = s1 + sq2[j] - 2.0 * products[j]
            buffer[j] = d
            if d < tile_second[j]:
                if d < tile_best[j]:
                    tile_second[j] = tile_best[j]
                    tile_best[j] = d
                    tile_arg[j] = row
                else:
                    tile_second[j] = d
        _merge_row(buffer, num_cols, block_minima, row, col0, best_j, best_d, second_d)


class FlannIndex:
    """A forest of randomised kd-trees over one image's descriptors (OpenCV's FLANN), built once and
    queried for every pair of the image; see :func:`match_descriptors` with ``search="kdtree"``.

    The trees are built from OpenCV's random generator seeded with ``seed`` (``cv2.setRNGSeed``, the
    calling thread's generator), so the same descriptors give the same forest in any process and order.

    Args:
        descriptors: (N, D) float descriptors (kept as float32).
        trees: randomised trees.
        seed: seed of the tree construction.
    """

    def __init__(self, descriptors: np.ndarray, trees: int = 4, seed: int = 0) -> None:
        import cv2

        self.descriptors = np.ascontiguousarray(descriptors, dtype=np.float32)
        if self.descriptors.ndim != 2:
            raise ValueError(f"descriptors must be (N, D), got {self.descriptors.shape}")
        self.trees = int(trees)
        self._index = None
        if len(self.descriptors):
            cv2.setRNGSeed(int(seed))
            self._index = cv2.flann_Index(self.descriptors, dict(algorithm=1, trees=self.trees))

    def __len__(self) -> int:
        return len(self.descriptors)

    def knn(self, queries: np.ndarray, k: int, checks: int) -> np.ndarray:
        """(Q, k) int64 indices of (approximately) the k nearest descriptors of each (Q, D) query, -1
        where fewer were found; rows in FLANN's order (re-sort them by exact distance)."""
        queries = np.ascontiguousarray(queries, dtype=np.float32)
        if self._index is None or not len(queries):
            return np.full((len(queries), k), -1, dtype=np.int64)
        k_found = min(k, len(self.descriptors))
        indices, _ = self._index.knnSearch(queries, k_found, params=dict(checks=int(checks)))
        indices = np.asarray(indices, dtype=np.int64).reshape(len(queries), k_found)
        if k_found < k:
            indices = np.hstack([indices, np.full((len(queries), k - k_found), -1, dtype=np.int64)])
        return indices

    def matches_options(self, options: MatchingOptions) -> bool:
        """Whether this index is the one ``options`` asks for."""
        return options.search == "kdtree" and options.kdtree_trees == self.trees

    def neighbours(self, queries: np.ndarray, options: MatchingOptions) -> np.ndarray:
        """(Q, 2) candidate nearest neighbours of the queries (:meth:`knn` with ``options.kdtree_checks``)."""
        return self.knn(queries, 2, options.kdtree_checks)


@njit(cache=True, fastmath={"reassoc", "contract"})
def _ivf_scan(queries: np.ndarray, scores: np.ndarray, num_probes: int, offsets: np.ndarray, data: np.ndarray,
              ids: np.ndarray, out: np.ndarray) -> None:
    """The two nearest descriptors of each (Q, D) query among the descriptors of its ``num_probes``
    cells of lowest ``scores[q]`` (squared L2 in float32, summed in any order: only candidates, whose
    distances are recomputed exactly), as original ids into ``out`` (Q, 2) (-1 where fewer exist).
    ``data`` holds the descriptors grouped by cell (cell c: rows ``offsets[c]:offsets[c + 1]``)."""
    dim = queries.shape[1]
    num_cells = scores.shape[1]
    probe_score = np.empty(num_probes)
    probe_cell = np.empty(num_probes, dtype=np.int64)
    for q in range(queries.shape[0]):
        # the num_probes lowest scores, by insertion into a sorted list
        for p in range(num_probes):
            probe_score[p] = np.inf
            probe_cell[p] = -1
        row_scores = scores[q]
        for c in range(num_cells):
            v = row_scores[c]
            if v < probe_score[num_probes - 1]:
                p = num_probes - 1
                while p > 0 and probe_score[p - 1] > v:
                    probe_score[p] = probe_score[p - 1]
                    probe_cell[p] = probe_cell[p - 1]
                    p -= 1
                probe_score[p] = v
                probe_cell[p] = c
        query = queries[q]
        b1 = b2 = np.inf
        j1 = j2 = -1
        for p in range(num_probes):
            cell = probe_cell[p]
            if cell < 0:
                continue
            for r in range(offsets[cell], offsets[cell + 1]):
                row = data[r]
                acc = np.float32(0.0)
                for k in range(dim):
                    diff = query[k] - row[k]
                    acc += diff * diff
                if acc < b2:
                    if acc < b1:
                        b2, j2 = b1, j1
                        b1, j1 = acc, r
                    else:
                        b2, j2 = acc, r
        out[q, 0] = ids[j1] if j1 >= 0 else -1
        out[q, 1] = ids[j2] if j2 >= 0 else -1


class IvfIndex:
    """An inverted file over k-means cells of one image's descriptors ("IVF-flat", as COLMAP's FAISS
    index): ``lists · √N`` cells from ``iterations`` Lloyd iterations started at descriptors drawn with
    ``seed`` (a cell left empty restarts at a drawn descriptor), the descriptors stored grouped by cell.
    Fewer than ``min_size`` descriptors: one cell, i.e. an exact search.

    Args:
        descriptors: (N, D) float descriptors (kept as float32).
        lists: cells as a multiple of √N.
        iterations: Lloyd iterations.
        seed: seed of the initial centres.
        min_size: below this many descriptors, one cell.
    """

    def __init__(self, descriptors: np.ndarray, lists: float = 4.0, iterations: int = 5, seed: int = 0,
                 min_size: int = 512) -> None:
        d = np.ascontiguousarray(descriptors, dtype=np.float32)
        if d.ndim != 2:
            raise ValueError(f"descriptors must be (N, D), got {d.shape}")
        self.descriptors = d
        self.lists, self.iterations = float(lists), int(iterations)
        n = len(d)
        num_cells = 1 if n < min_size else max(1, min(n, int(self.lists * np.sqrt(n))))
        rng = np.random.default_rng(seed)
        if num_cells == 1:
            centres = d.mean(axis=0, keepdims=True) if n else np.zeros((1, d.shape[1]), np.float32)
            assign = np.zeros(n, dtype=np.int64)
        else:
            centres = d[rng.choice(n, num_cells, replace=False)].copy()
            assign = self._assign(d, centres)
            for _ in range(self.iterations):
                counts = np.bincount(assign, minlength=num_cells)
                sums = np.zeros_like(centres)
                self._sum_by_cell(d, assign, sums)
                empty = counts == 0
                centres = np.where(empty[:, None], centres, sums / np.maximum(counts, 1)[:, None]).astype(np.float32)
                if empty.any():
                    centres[empty] = d[rng.choice(n, int(empty.sum()), replace=False)]
                assign = self._assign(d, centres)
        self.centres = np.ascontiguousarray(centres, dtype=np.float32)
        self._centre_sq = np.einsum("ij,ij->i", self.centres, self.centres)
        order = np.argsort(assign, kind="stable")
        self.ids = order.astype(np.int64)
        self.data = np.ascontiguousarray(d[order])
        self.offsets = np.searchsorted(assign[order], np.arange(len(self.centres) + 1)).astype(np.int64)

    @staticmethod
    def _sum_by_cell(d: np.ndarray, assign: np.ndarray, sums: np.ndarray) -> None:
        order = np.argsort(assign, kind="stable")
        cells, starts = np.unique(assign[order], return_index=True)
        sums[cells] = np.add.reduceat(d[order], starts, axis=0)

    @staticmethod
    def _assign(d: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """The nearest centre of each row (‖c‖² − 2 d·c; ‖d‖² is the same for every centre)."""
        scores = d @ centres.T
        scores *= -2.0
        scores += np.einsum("ij,ij->i", centres, centres)[None, :]
        return np.argmin(scores, axis=1)

    def __len__(self) -> int:
        return len(self.descriptors)

    def knn2(self, queries: np.ndarray, probes: int) -> np.ndarray:
        """(Q, 2) int64 ids of the two nearest descriptors of each query among those of its ``probes``
        nearest cells (-1 where fewer); approximate, as the true neighbours may lie in other cells."""
        queries = np.ascontiguousarray(queries, dtype=np.float32)
        out = np.full((len(queries), 2), -1, dtype=np.int64)
        if not len(queries) or not len(self.descriptors):
            return out
        probes = min(int(probes), len(self.centres))
        scores = queries @ self.centres.T  # ‖c‖² − 2 q·c orders the cells as ‖q − c‖²
        scores *= -2.0
        scores += self._centre_sq[None, :]
        _ivf_scan(queries, scores, probes, self.offsets, self.data, self.ids, out)
        return out

    def matches_options(self, options: MatchingOptions) -> bool:
        """Whether this index is the one ``options`` asks for."""
        return (options.search == "ivf" and options.ivf_lists == self.lists
                and options.ivf_iterations == self.iterations)

    def neighbours(self, queries: np.ndarray, options: MatchingOptions) -> np.ndarray:
        """(Q, 2) candidate nearest neighbours of the queries (:meth:`knn2` with ``options.ivf_probes``)."""
        return self.knn2(queries, options.ivf_probes)


def build_index(descriptors: np.ndarray, options: MatchingOptions) -> FlannIndex | IvfIndex:
    """The approximate-search index that ``options.search`` ("kdtree" or "ivf") asks for."""
    if options.search == "kdtree":
        return FlannIndex(descriptors, options.kdtree_trees)
    if options.search == "ivf":
        return IvfIndex(descriptors, options.ivf_lists, options.ivf_iterations)
    raise ValueError(f"search {options.search!r} uses no index (use 'kdtree' or 'ivf')")


class IndexCache:
    """The search index (:class:`FlannIndex` or :class:`IvfIndex`, by ``options.search``) of each image
    (by key, e.g. the image id), built on first use; at most ``max_size`` kept (all dropped when full,
    as the descriptor cache of the matching workers).

    Attributes:
        builds: indices built so far.
    """

    def __init__(self, max_size: int = 64) -> None:
        self.max_size = int(max_size)
        self.builds = 0
        self._indices: dict[Hashable, FlannIndex | IvfIndex] = {}

    def __len__(self) -> int:
        return len(self._indices)

    def get(self, key: Hashable, descriptors: np.ndarray, options: MatchingOptions) -> FlannIndex | IvfIndex:
        """The index of ``key``'s ``descriptors`` (:func:`build_index` when missing)."""
        index = self._indices.get(key)
        if index is None or not index.matches_options(options) or len(index) != len(descriptors):
            if len(self._indices) >= self.max_size:
                self._indices.clear()
            index = build_index(descriptors, options)
            self._indices[key] = index
            self.builds += 1
        return index


@njit(cache=True)
def _exact_distances(queries: np.ndarray, data: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """(Q, k) float64 L2 distances from each query to its candidate rows of ``data`` (inf for -1),
    summed in float64 in index order (the same value for (a, b) and (b, a))."""
    out = np.empty(candidates.shape)
    for q in range(candidates.shape[0]):
        query = queries[q]
        for c in range(candidates.shape[1]):
            j = candidates[q, c]
            if j < 0:
                out[q, c] = np.inf
                continue
            row = data[j]
            acc = 0.0
            for k in range(queries.shape[1]):
                diff = np.float64(query[k]) - np.float64(row[k])
                acc += diff * diff
            out[q, c] = np.sqrt(acc)
    return out


def _sorted_candidates(candidates: np.ndarray, distances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Candidates (and distances) of each row by increasing distance, ties by increasing index (the
    exact search's first-wins rule), a repeated index counted once (its copies moved last as inf)."""
    key_index = np.where(candidates >= 0, candidates, np.iinfo(np.int64).max)
    rows = np.arange(len(candidates))[:, None]
    order = np.argsort(key_index, axis=1, kind="stable")
    candidates, distances, key_index = candidates[rows, order], distances[rows, order], key_index[rows, order]
    repeated = np.zeros_like(candidates, dtype=bool)
    repeated[:, 1:] = key_index[:, 1:] == key_index[:, :-1]
    distances = np.where(repeated, np.inf, distances)
    candidates = np.where(repeated, -1, candidates)
    order = np.argsort(distances, axis=1, kind="stable")
    return candidates[rows, order], distances[rows, order]


def _match_approximate(d1: np.ndarray, d2: np.ndarray, options: MatchingOptions, index1: FlannIndex | IvfIndex | None,
                       index2: FlannIndex | IvfIndex | None) -> np.ndarray:
    """:func:`match_descriptors` through an approximate index (FLANN kd-trees or IVF; module docstring).

    Forward: the two (approximate) nearest neighbours of every row of ``d1`` in ``d2``, their distances
    recomputed exactly, then the ratio test and distance limit. Backward, only for the columns that
    passed (the mutual check and the reverse ratio test look at nothing else): the two nearest rows of
    each such column, among FLANN's answer and the forward row itself (whose exact distance is known),
    so an approximate miss never breaks a mutual pair that the forward search found.
    """
    if index2 is None:
        index2 = build_index(d2, options)
    forward = index2.neighbours(d1, options)
    cand, dist = _sorted_candidates(forward, _exact_distances(d1, d2, forward))
    best, second = dist[:, 0], dist[:, 1]
    keep = (best < options.ratio * second) & (best <= options.max_distance)
    i1 = np.flatnonzero(keep)
    i2 = cand[keep, 0]
    if not (options.mutual or options.ratio_both_ways) or not len(i1):
        return np.column_stack([i1, i2]).astype(np.int64)
    if index1 is None:
        index1 = build_index(d1, options)
    columns, inverse = np.unique(i2, return_inverse=True)
    backward = index1.neighbours(d2[columns], options)[inverse]  # (M, 2): one row per match
    back = np.column_stack([backward, i1])
    back_dist = np.column_stack([_exact_distances(np.ascontiguousarray(d2[i2]), d1, backward), best[keep]])
    back, back_dist = _sorted_candidates(back, back_dist)
    ok = np.ones(len(i1), dtype=bool)
    if options.mutual:
        ok &= back[:, 0] == i1
    if options.ratio_both_ways:
        ok &= back_dist[:, 0] < options.ratio * back_dist[:, 1]
    return np.column_stack([i1[ok], i2[ok]]).astype(np.int64)


def match_descriptors(descriptors1: np.ndarray, descriptors2: np.ndarray,
                      options: MatchingOptions | None = None, chunk: int = 512, col_chunk: int = 2048, *,
                      index1: FlannIndex | IvfIndex | None = None,
                      index2: FlannIndex | IvfIndex | None = None) -> np.ndarray:
    """Match two descriptor sets by nearest neighbours: exact (brute force through BLAS) or, with
    ``options.search`` "kdtree" or "ivf", approximate (:func:`_match_approximate`).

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
        index1, index2: with "kdtree" or "ivf", the index of each side's descriptors (:func:`build_index`;
            built here when None; pass cached ones to build each image's index once, see :class:`IndexCache`).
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
    if options.search != "exact":
        return _match_approximate(d1, d2, options, index1, index2)
    two_way = options.ratio_both_ways
    sq1 = np.einsum("ij,ij->i", d1, d1)
    sq2 = np.einsum("ij,ij->i", d2, d2)
    d2t = np.ascontiguousarray(d2.T)
    best_j = np.full(n1, -1, dtype=np.int64)
    best_d = np.full(n1, np.inf)
    second_d = np.full(n1, np.inf)
    col_best = np.full(n2, np.inf)
    col_arg = np.full(n2, -1, dtype=np.int64)
    col_second = np.full(n2, np.inf) if two_way else col_best
    cols = min(col_chunk, n2)
    tile = np.empty(min(chunk, n1) * cols, dtype=np.float32)  # each tile C-contiguous (one kernel type)
    buffer = np.empty(cols)
    for start in range(0, n1, chunk):
        stop = min(start + chunk, n1)
        for col in range(0, n2, cols):
            col_stop = min(col + cols, n2)
            out = tile[:(stop - start) * (col_stop - col)].reshape(stop - start, col_stop - col)
            np.matmul(d1[start:stop], d2t[:, col:col_stop], out=out)
            if two_way:
                _scan_tile_two_way(out, sq1[start:stop], sq2[col:col_stop], start, col, best_j, best_d, second_d,
                                   col_best, col_second, col_arg, buffer)
            else:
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
    if two_way:
        back_best = np.sqrt(np.maximum(col_best[i2], 0.0))
        back_second = np.sqrt(np.maximum(col_second[i2], 0.0))
        reverse = back_best < options.ratio * back_second
        i1, i2 = i1[reverse], i2[reverse]
    return np.column_stack([i1, i2])
