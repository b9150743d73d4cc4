"""Small dense helpers for numba kernels: Gauss–Jordan reduction and the gathering of a minimal sample.

The minimal solvers (five-point, seven-point, four-point homography) and their compiled RANSAC loops
share these; they run inside ``@njit`` functions, where a LAPACK call per sample would cost more than
the solve (Golub & Van Loan, "Matrix Computations", §3.2 and §3.4 for elimination with partial pivoting).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def gauss_jordan_reduce(M: np.ndarray, rows: int, min_pivot: float) -> bool:
    """Reduce the first ``rows`` columns of ``M`` (rows × C, C ≥ rows) to the identity in place, by
    Gauss–Jordan elimination with partial pivoting, so that the last C − rows columns become
    M[:, :rows]⁻¹ M[:, rows:]. Returns False (``M`` then partly reduced) when a pivot's magnitude is
    below ``min_pivot`` or not finite."""
    cols = M.shape[1]
    for col in range(rows):
        pivot = col
        for r in range(col + 1, rows):
            if abs(M[r, col]) > abs(M[pivot, col]):
                pivot = r
        magnitude = abs(M[pivot, col])
        if magnitude < min_pivot or not np.isfinite(magnitude):
            return False
        if pivot != col:
            for j in range(cols):
                M[col, j], M[pivot, j] = M[pivot, j], M[col, j]
        inv = 1.0 / M[col, col]
        for j in range(col, cols):
            M[col, j] *= inv
        for r in range(rows):
            f = M[r, col]
            if r != col and f != 0.0:
                for j in range(col, cols):
                    M[r, j] -= f * M[col, j]
    return True


@njit(cache=True)
def gather_sample(x1: np.ndarray, x2: np.ndarray, sample: np.ndarray, s1: np.ndarray, s2: np.ndarray) -> None:
    """Copy the correspondences ``sample`` (K,) of x1, x2 (N, 2) into s1, s2 (K, 2)."""
    for k in range(sample.shape[0]):
        s1[k, 0], s1[k, 1] = x1[sample[k], 0], x1[sample[k], 1]
        s2[k, 0], s2[k, 1] = x2[sample[k], 0], x2[sample[k], 1]
