"""The reduced camera system of bundle adjustment as a sparse matrix, solved by sparse LU (Ceres's SPARSE_SCHUR).

:func:`photogram.ba.schur.reduced_camera_system` forms S = U − W V⁻¹ Wᵀ densely: (D, D) memory and a
D³/3 Cholesky, which stops paying beyond a few thousand camera parameters. S is block sparse: the block
of two camera-side nodes (a pose, a camera's intrinsics) is non-zero only when some point is seen through
both. On a survey each image shares points with a bounded number of neighbours, so S holds O(N) blocks,
and a fill-reducing ordering keeps its factor sparse. This module

1. finds the block pattern once per adjustment (:func:`schur_pattern`: the nodes each free point's
   observations touch, every pair of them; each fixed point's observation, its own nodes);
2. fills S into that pattern at every iteration (:func:`sparse_reduced_camera_system`, the same sums as
   the dense kernel, written to CSR slots);
3. solves S δc = −rhs with SuperLU (:func:`sparse_schur_solve`; minimum-degree ordering on Sᵀ + S,
   diagonal pivots, as for a symmetric positive definite matrix).

Agarwal et al., "Bundle adjustment in the large", ECCV 2010 (§3: the Schur complement and its sparsity);
Triggs et al., "Bundle adjustment — a modern synthesis", 2000, §6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from numba import njit

from photogram.ba.schur import point_blocks, point_schur_terms


@dataclass(frozen=True)
class SchurPattern:
    """The CSR pattern of the reduced camera system (D x D, both triangles).

    Attributes:
        indptr, indices: CSR row pointers (D + 1,) and sorted column indices (nnz,).
        node_of: (D,) camera-side node of each parameter; node_start: (K + 1,) first parameter of each node.
        block_ptr, block_cols: the node-level pattern (CSR over the K nodes, sorted columns);
        block_offset: (blocks,) where each block's columns start inside its rows.
        table_ptr, block_table: per free point p with u distinct nodes among its observations, the u x u
            block ids of their pairs at block_table[table_ptr[p]:table_ptr[p + 1]] (row-major);
        obs_local: (M, L) index of each observation parameter's node among its point's nodes (−1: fixed
            parameter or fixed point), so that the fill finds every slot without a search.
    """

    indptr: np.ndarray
    indices: np.ndarray
    node_of: np.ndarray
    node_start: np.ndarray
    block_ptr: np.ndarray
    block_cols: np.ndarray
    block_offset: np.ndarray
    table_ptr: np.ndarray
    block_table: np.ndarray
    obs_local: np.ndarray

    @property
    def nnz(self) -> int:
        return len(self.indices)


@njit(cache=True, inline="always")
def _distinct_nodes(p: int, point_ptr: np.ndarray, point_obs: np.ndarray, cam_index: np.ndarray, node_of: np.ndarray,
                    stamp: np.ndarray, nodes: np.ndarray) -> int:
    """The distinct camera-side nodes of point p's observations into nodes[:u] (in first-seen order); returns
    u. ``stamp`` (K,) marks the nodes seen for p (initially −1, never reset: p differs for each point)."""
    u = 0
    for q in range(point_ptr[p], point_ptr[p + 1]):
        m = point_obs[q]
        for a in range(cam_index.shape[1]):
            i = cam_index[m, a]
            if i >= 0 and stamp[node_of[i]] != p:
                stamp[node_of[i]] = p
                nodes[u] = node_of[i]
                u += 1
    return u


@njit(cache=True)
def _node_pairs(cam_index: np.ndarray, node_of: np.ndarray, obs_point: np.ndarray, point_ptr: np.ndarray,
                point_obs: np.ndarray, num_nodes: int) -> np.ndarray:
    """Codes a·K + b (a ≤ b) of the node pairs that some point couples (with repeats)."""
    M, L = cam_index.shape
    num_points = len(point_ptr) - 1
    max_k = 0
    for p in range(num_points):
        max_k = max(max_k, point_ptr[p + 1] - point_ptr[p])
    nodes = np.empty(max(1, max_k * L), dtype=np.int64)
    stamp = np.full(num_nodes, -1, dtype=np.int64)
    total = 0
    for p in range(num_points):
        u = _distinct_nodes(p, point_ptr, point_obs, cam_index, node_of, stamp, nodes)
        total += u * (u + 1) // 2
    for m in range(M):
        if obs_point[m] < 0:
            total += L * (L + 1) // 2
    out = np.empty(total, dtype=np.int64)
    stamp[:] = -1
    n = 0
    for p in range(num_points):
        u = _distinct_nodes(p, point_ptr, point_obs, cam_index, node_of, stamp, nodes)
        for x in range(u):
            for y in range(x, u):
                a, b = min(nodes[x], nodes[y]), max(nodes[x], nodes[y])
                out[n] = a * num_nodes + b
                n += 1
    for m in range(M):
        if obs_point[m] >= 0:
            continue
        for x in range(L):
            i = cam_index[m, x]
            if i < 0:
                continue
            for y in range(x, L):
                j = cam_index[m, y]
                if j < 0:
                    continue
                a, b = min(node_of[i], node_of[j]), max(node_of[i], node_of[j])
                out[n] = a * num_nodes + b
                n += 1
    return out[:n]


@njit(cache=True)
def _scalar_pattern(block_ptr: np.ndarray, block_cols: np.ndarray, node_start: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Expand the node pattern to scalars: (indptr, indices, block_offset)."""
    K = len(node_start) - 1
    D = node_start[K]
    block_offset = np.empty(len(block_cols), dtype=np.int64)
    row_length = np.zeros(K, dtype=np.int64)
    for a in range(K):
        offset = 0
        for k in range(block_ptr[a], block_ptr[a + 1]):
            block_offset[k] = offset
            b = block_cols[k]
            offset += node_start[b + 1] - node_start[b]
        row_length[a] = offset
    indptr = np.zeros(D + 1, dtype=np.int64)
    for a in range(K):
        for i in range(node_start[a], node_start[a + 1]):
            indptr[i + 1] = row_length[a]
    for i in range(D):
        indptr[i + 1] += indptr[i]
    indices = np.empty(indptr[D], dtype=np.int64)
    for a in range(K):
        for i in range(node_start[a], node_start[a + 1]):
            n = indptr[i]
            for k in range(block_ptr[a], block_ptr[a + 1]):
                b = block_cols[k]
                for j in range(node_start[b], node_start[b + 1]):
                    indices[n] = j
                    n += 1
    return indptr, indices, block_offset


@njit(cache=True, inline="always")
def _find_block(na: int, nb: int, block_ptr: np.ndarray, block_cols: np.ndarray) -> int:
    """The id of block (na, nb) (binary search of nb in node row na)."""
    lo, hi = block_ptr[na], block_ptr[na + 1] - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if block_cols[mid] < nb:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _point_tables(cam_index: np.ndarray, node_of: np.ndarray, point_ptr: np.ndarray, point_obs: np.ndarray,
                  block_ptr: np.ndarray, block_cols: np.ndarray, num_nodes: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(table_ptr, block_table, obs_local) of :class:`SchurPattern`."""
    M, L = cam_index.shape
    P = len(point_ptr) - 1
    max_k = 0
    for p in range(P):
        max_k = max(max_k, point_ptr[p + 1] - point_ptr[p])
    nodes = np.empty(max(1, max_k * L), dtype=np.int64)
    stamp = np.full(num_nodes, -1, dtype=np.int64)
    table_ptr = np.zeros(P + 1, dtype=np.int64)
    for p in range(P):
        u = _distinct_nodes(p, point_ptr, point_obs, cam_index, node_of, stamp, nodes)
        table_ptr[p + 1] = table_ptr[p] + u * u
    block_table = np.empty(table_ptr[P], dtype=np.int64)
    obs_local = np.full((M, L), -1, dtype=np.int32)
    local = np.zeros(num_nodes, dtype=np.int64)
    stamp[:] = -1
    for p in range(P):
        u = _distinct_nodes(p, point_ptr, point_obs, cam_index, node_of, stamp, nodes)
        for x in range(u):
            local[nodes[x]] = x
        for q in range(point_ptr[p], point_ptr[p + 1]):
            m = point_obs[q]
            for a in range(L):
                i = cam_index[m, a]
                if i >= 0:
                    obs_local[m, a] = local[node_of[i]]
        base = table_ptr[p]
        for x in range(u):
            for y in range(u):
                block_table[base + x * u + y] = _find_block(nodes[x], nodes[y], block_ptr, block_cols)
    return table_ptr, block_table, obs_local


def schur_pattern(cam_index: np.ndarray, obs_point: np.ndarray, point_ptr: np.ndarray, point_obs: np.ndarray,
                  block_start: np.ndarray, prior_matrix: scipy.sparse.spmatrix | None = None) -> SchurPattern:
    """The pattern of S for this problem's structure (it does not change between iterations).

    Args:
        cam_index: (M, L) global camera-side parameter indices of each observation (−1: fixed).
        obs_point: (M,) free-point index of each observation (−1: a fixed point).
        point_ptr, point_obs: CSR observation lists of the free points.
        block_start: (K + 1,) the camera-side nodes (each contiguous: a pose, a camera's intrinsics).
        prior_matrix: (D, D) camera-only terms (priors) whose pattern joins S's.
    """
    block_start = np.asarray(block_start, dtype=np.int64)
    K = len(block_start) - 1
    node_of = np.repeat(np.arange(K, dtype=np.int64), np.diff(block_start))
    codes = [_node_pairs(cam_index, node_of, obs_point, point_ptr, point_obs, K),
             np.arange(K, dtype=np.int64) * (K + 1)]  # every diagonal block (damping)
    if prior_matrix is not None and prior_matrix.nnz:
        coo = prior_matrix.tocoo()
        a, b = node_of[coo.row], node_of[coo.col]
        codes.append(np.minimum(a, b) * K + np.maximum(a, b))
    upper = np.unique(np.concatenate(codes))
    a, b = upper // K, upper % K
    rows = np.concatenate([a, b[a != b]])
    cols = np.concatenate([b, a[a != b]])
    order = np.lexsort((cols, rows))
    rows, cols = rows[order], cols[order]
    block_ptr = np.zeros(K + 1, dtype=np.int64)
    np.add.at(block_ptr, rows + 1, 1)
    block_ptr = np.cumsum(block_ptr)
    indptr, indices, block_offset = _scalar_pattern(block_ptr, cols, block_start)
    table_ptr, block_table, obs_local = _point_tables(cam_index, node_of, point_ptr, point_obs, block_ptr, cols, K)
    return SchurPattern(indptr, indices, node_of, block_start, block_ptr, cols, block_offset, table_ptr, block_table,
                        obs_local)


@njit(cache=True, inline="always")
def _slot(ia: int, ib: int, node_of: np.ndarray, node_start: np.ndarray, block_ptr: np.ndarray,
          block_cols: np.ndarray, block_offset: np.ndarray, indptr: np.ndarray) -> int:
    """Index into the CSR data of entry (ia, ib) (binary search of ib's node in ia's node row)."""
    nb = node_of[ib]
    return indptr[ia] + block_offset[_find_block(node_of[ia], nb, block_ptr, block_cols)] + (ib - node_start[nb])


@njit(cache=True)
def _fill(residuals, weights, J_cam, cam_index, J_pt, point_ptr, point_obs, num_points, Vinv, g_p, g_c, damping,
          prior_rows, prior_cols, prior_values, node_of, node_start, block_ptr, block_cols, block_offset, indptr,
          nnz, table_ptr, block_table, obs_local):
    L = J_cam.shape[2]
    data = np.zeros(nnz)
    for k in range(len(prior_rows)):
        data[_slot(prior_rows[k], prior_cols[k], node_of, node_start, block_ptr, block_cols, block_offset,
                   indptr)] += prior_values[k]
    for d in range(len(damping)):
        data[_slot(d, d, node_of, node_start, block_ptr, block_cols, block_offset, indptr)] += damping[d]
    for m in range(residuals.shape[0]):
        w = weights[m]
        if w == 0.0:
            continue
        for a in range(L):
            ia = cam_index[m, a]
            if ia < 0:
                continue
            ja0, ja1 = J_cam[m, 0, a], J_cam[m, 1, a]
            last_node, base = -1, 0
            for b in range(L):
                ib = cam_index[m, b]
                if ib < 0:
                    continue
                if node_of[ib] != last_node:
                    last_node = node_of[ib]
                    base = _slot(ia, ib, node_of, node_start, block_ptr, block_cols, block_offset, indptr) - ib
                data[base + ib] += w * (ja0 * J_cam[m, 0, b] + ja1 * J_cam[m, 1, b])
    rhs = g_c.copy()
    Y = np.empty((64, L, 3))
    Wm = np.empty((64, L, 3))
    for p in range(num_points):
        start, stop = point_ptr[p], point_ptr[p + 1]
        k = stop - start
        if k > Y.shape[0]:
            Y = np.empty((k, L, 3))
            Wm = np.empty((k, L, 3))
        table = table_ptr[p]
        u = int(np.sqrt(table_ptr[p + 1] - table))
        point_schur_terms(p, start, k, point_obs, weights, J_cam, J_pt, cam_index, Vinv, g_p, Wm, Y, rhs)
        for q in range(k):
            mq = point_obs[start + q]
            if weights[mq] == 0.0:
                continue
            for s in range(q, k):  # S is symmetric: each pair once, its transpose mirrored
                ms = point_obs[start + s]
                if weights[ms] == 0.0:
                    continue
                for a in range(L):
                    ia = cam_index[mq, a]
                    if ia < 0:
                        continue
                    y0, y1, y2 = Y[q, a, 0], Y[q, a, 1], Y[q, a, 2]
                    x = obs_local[mq, a]
                    column_a = ia - node_start[node_of[ia]]
                    last_y, base, mirror = -1, 0, 0
                    for b in range(L):
                        ib = cam_index[ms, b]
                        if ib < 0:
                            continue
                        value = y0 * Wm[s, b, 0] + y1 * Wm[s, b, 1] + y2 * Wm[s, b, 2]
                        y = obs_local[ms, b]
                        if y != last_y:  # a node's parameters are contiguous: one lookup per run
                            last_y = y
                            base = indptr[ia] + block_offset[block_table[table + x * u + y]] - node_start[node_of[ib]]
                            mirror = block_offset[block_table[table + y * u + x]] + column_a
                        data[base + ib] -= value
                        if s != q:
                            data[indptr[ib] + mirror] -= value
    return data, rhs


def sparse_reduced_camera_system(residuals: np.ndarray, weights: np.ndarray, J_cam: np.ndarray,
                                 cam_index: np.ndarray, J_pt: np.ndarray, obs_point: np.ndarray,
                                 point_ptr: np.ndarray, point_obs: np.ndarray, num_camera_params: int,
                                 num_points: int, mu_inverse: float, min_diagonal: float, max_diagonal: float,
                                 U0: scipy.sparse.spmatrix, g0: np.ndarray, pattern: SchurPattern,
                                 V0: np.ndarray | None = None, g_p0: np.ndarray | None = None
                                 ) -> tuple[scipy.sparse.csr_matrix, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The damped reduced camera system in ``pattern`` (arguments as
    :func:`photogram.ba.schur.reduced_camera_system`, with ``U0`` sparse; ``V0``, ``g_p0`` default zeros).

    Returns:
        S (D, D) CSR, rhs (D,) with S δc = −rhs, V⁻¹ (P, 3, 3), g_p (P, 3), and the undamped gradient g_c (D,).
    """
    U0 = scipy.sparse.coo_matrix(U0)
    U0_diagonal = U0.diagonal() if U0.nnz else np.zeros(num_camera_params)
    V0 = np.zeros((num_points, 3, 3)) if V0 is None else V0
    g_p0 = np.zeros((num_points, 3)) if g_p0 is None else g_p0
    Vinv, g_p, g_c, damping = point_blocks(residuals, weights, J_cam, cam_index, J_pt, obs_point, num_camera_params,
                                           num_points, mu_inverse, min_diagonal, max_diagonal,
                                           np.ascontiguousarray(U0_diagonal, dtype=np.float64), g0, V0, g_p0)
    data, rhs = _fill(residuals, weights, J_cam, cam_index, J_pt, point_ptr, point_obs, num_points, Vinv, g_p, g_c,
                      damping, U0.row.astype(np.int64), U0.col.astype(np.int64), U0.data.astype(np.float64),
                      pattern.node_of, pattern.node_start, pattern.block_ptr, pattern.block_cols,
                      pattern.block_offset, pattern.indptr, pattern.nnz, pattern.table_ptr, pattern.block_table,
                      pattern.obs_local)
    S = scipy.sparse.csr_matrix((data, pattern.indices, pattern.indptr), shape=(num_camera_params,) * 2)
    return S, rhs, Vinv, g_p, g_c


def sparse_schur_solve(S: scipy.sparse.csr_matrix, rhs: np.ndarray) -> np.ndarray | None:
    """(D,) δc with S δc = −rhs by SuperLU (minimum degree on Sᵀ + S, diagonal pivoting: S is symmetric
    positive definite); None when the factorisation fails or δc is not finite."""
    if len(rhs) == 0:
        return np.zeros(0)
    try:
        factor = scipy.sparse.linalg.splu(S.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                          options={"SymmetricMode": True})
        delta_cam = factor.solve(-rhs)
    except RuntimeError:  # singular
        return None
    return delta_cam if np.all(np.isfinite(delta_cam)) else None
