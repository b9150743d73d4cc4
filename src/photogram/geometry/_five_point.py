"""Numba core of the five-point relative pose solver (Stewénius, Engels & Nistér 2006).

Stewénius, Engels, Nistér, "Recent developments on direct relative orientation", ISPRS J. 2006;
Nistér, "An efficient solution to the five-point relative pose problem", TPAMI 2004.

E = x·X + y·Y + z·Z + W spans the 4-dimensional null space of the five epipolar constraints. The
cubic constraints det(E) = 0 and 2 E Eᵀ E − tr(E Eᵀ) E = 0 give 10 equations in the 20 monomials of
degree ≤ 3 in (x, y, z). Gauss–Jordan elimination of the 10 cubic monomials leaves an action matrix
for multiplication by x on the basis [x², xy, xz, y², yz, z², x, y, z, 1]; its real eigenvectors give
the (up to 10) solutions. Polynomial products are computed from index tables, not hard-coded
coefficients, so the construction is readable and checkable.
"""

from __future__ import annotations

import itertools

import llvmlite.binding
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

# LAPACK dgeev through SciPy's Cython export: numba's np.linalg.eig refuses real matrices with
# complex eigenvalues, and its complex path is 3x slower. The symbol is registered by name so that
# compiled functions calling it can be cached on disk (a ctypes pointer could not).
llvmlite.binding.add_symbol("photogram_lapack_dgeev",
                            get_cython_function_address("scipy.linalg.cython_lapack", "dgeev"))
_voidptr = types.voidptr
_dgeev = types.ExternalFunction("photogram_lapack_dgeev", types.void(*([_voidptr] * 14)))


@njit(cache=True)
def real_eig(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Eigen-decomposition of a real square matrix by LAPACK dgeev.

    Returns:
        (real parts (n,), imaginary parts (n,), right eigenvectors as columns (n, n), LAPACK info).
        For a real eigenvalue (imaginary part 0) its column is the real eigenvector.
    """
    n = matrix.shape[0]
    a = matrix.T.copy()  # C-order copy of the transpose = Fortran-order matrix
    jobvl = np.array([ord("N")], dtype=np.int8)
    jobvr = np.array([ord("V")], dtype=np.int8)
    dims = np.array([n, n, 1, n, 8 * n, 0], dtype=np.int32)  # n, lda, ldvl, ldvr, lwork, info
    wr = np.empty(n)
    wi = np.empty(n)
    vl = np.empty(1)
    vr = np.empty((n, n))
    work = np.empty(8 * n)
    _dgeev(jobvl.ctypes, jobvr.ctypes, dims[0:].ctypes, a.ctypes, dims[1:].ctypes, wr.ctypes, wi.ctypes,
           vl.ctypes, dims[2:].ctypes, vr.ctypes, dims[3:].ctypes, work.ctypes, dims[4:].ctypes,
           dims[5:].ctypes)
    return wr, wi, vr.T.copy(), dims[5]

# Monomials x^a y^b z^c in GRevLex order: the 10 cubics, then the basis of the quotient ring.
_CUBICS = [(3, 0, 0), (2, 1, 0), (2, 0, 1), (1, 2, 0), (1, 1, 1), (1, 0, 2), (0, 3, 0), (0, 2, 1), (0, 1, 2), (0, 0, 3)]
_BASIS = [(2, 0, 0), (1, 1, 0), (1, 0, 1), (0, 2, 0), (0, 1, 1), (0, 0, 2), (1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, 0)]
_MONOMIALS = _CUBICS + _BASIS
_MONO_INDEX = {m: i for i, m in enumerate(_MONOMIALS)}
# Degree-1 polynomial coefficients are stored over the 20 monomials too (only x, y, z, 1 non-zero).


def _product_table() -> np.ndarray:
    """(40, 3) rows (i, j, k): monomial i (degree ≤ 2) times monomial j (degree ≤ 1) is monomial k.
    Every product in the construction is of that form (a quadratic or linear factor first)."""
    rows = []
    for (i, a), (j, b) in itertools.product(enumerate(_MONOMIALS), repeat=2):
        if sum(a) <= 2 and sum(b) <= 1:
            rows.append((i, j, _MONO_INDEX[(a[0] + b[0], a[1] + b[1], a[2] + b[2])]))
    return np.array(rows, dtype=np.int64)


#: the monomial product table of :func:`_product_table` (the ``table`` argument of the kernels)
PRODUCT = _product_table()


@njit(cache=True)
def _poly_mul(p: np.ndarray, q: np.ndarray, table: np.ndarray) -> np.ndarray:
    out = np.zeros(20)
    for r in range(table.shape[0]):
        i, j, k = table[r, 0], table[r, 1], table[r, 2]
        if p[i] != 0.0 and q[j] != 0.0:
            out[k] += p[i] * q[j]
    return out


@njit(cache=True)
def _null_space_5x9(Q: np.ndarray) -> np.ndarray:
    """(4, 9) basis of the null space of a (5, 9) matrix of rank 5: Gauss–Jordan elimination with
    partial pivoting (5x cheaper than the SVD); falls back to the SVD when a pivot is tiny."""
    A = Q.copy()
    scale = np.abs(A).max()
    for col in range(5):
        pivot = col + np.argmax(np.abs(A[col:, col]))
        if abs(A[pivot, col]) < 1e-10 * scale:
            _, _, Vt = np.linalg.svd(Q)
            return Vt[5:9].copy()
        if pivot != col:
            tmp = A[col].copy()
            A[col] = A[pivot]
            A[pivot] = tmp
        A[col] /= A[col, col]
        for row in range(5):
            if row != col:
                A[row] -= A[row, col] * A[col]
    basis = np.zeros((4, 9))
    for k in range(4):
        for row in range(5):
            basis[k, row] = -A[row, 5 + k]
        basis[k, 5 + k] = 1.0
        # modified Gram–Schmidt: an orthonormal basis keeps the action matrix well conditioned
        for j in range(k):
            basis[k] -= np.sum(basis[k] * basis[j]) * basis[j]
        basis[k] /= np.sqrt(np.sum(basis[k] * basis[k]))
    return basis


@njit(cache=True)
def five_point_essentials(x1: np.ndarray, x2: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Essential matrices from 5 correspondences in normalised coordinates.

    Args:
        x1, x2: (5, 2) normalised image coordinates (x2ᵀ E x1 = 0).
        table: the monomial product table (pass ``PRODUCT``).
    Returns:
        (M, 3, 3), M ≤ 10 real solutions, each with unit Frobenius norm.
    """
    Q = np.empty((5, 9))
    for i in range(5):
        a0, a1 = x1[i, 0], x1[i, 1]
        b0, b1 = x2[i, 0], x2[i, 1]
        Q[i, 0] = b0 * a0
        Q[i, 1] = b0 * a1
        Q[i, 2] = b0
        Q[i, 3] = b1 * a0
        Q[i, 4] = b1 * a1
        Q[i, 5] = b1
        Q[i, 6] = a0
        Q[i, 7] = a1
        Q[i, 8] = 1.0
    basis = _null_space_5x9(Q)  # X, Y, Z, W rows (9,)
    # entries of E as degree-1 polynomials over the 20 monomials
    E = np.zeros((9, 20))
    for k in range(9):
        E[k, 16] = basis[0, k]  # x
        E[k, 17] = basis[1, k]  # y
        E[k, 18] = basis[2, k]  # z
        E[k, 19] = basis[3, k]  # 1
    M = np.zeros((10, 20))
    # det(E) by the first row's cofactors
    c0 = _poly_mul(E[4], E[8], table) - _poly_mul(E[5], E[7], table)
    c1 = _poly_mul(E[3], E[8], table) - _poly_mul(E[5], E[6], table)
    c2 = _poly_mul(E[3], E[7], table) - _poly_mul(E[4], E[6], table)
    M[0] = _poly_mul(c0, E[0], table) - _poly_mul(c1, E[1], table) + _poly_mul(c2, E[2], table)
    # E Eᵀ (quadratic) and its trace
    EEt = np.zeros((9, 20))
    for i in range(3):
        for j in range(3):
            acc = np.zeros(20)
            for k in range(3):
                acc += _poly_mul(E[3 * i + k], E[3 * j + k], table)  # linear x linear
            EEt[3 * i + j] = acc
    trace = EEt[0] + EEt[4] + EEt[8]
    for i in range(3):
        for j in range(3):
            acc = np.zeros(20)
            for k in range(3):
                acc += _poly_mul(EEt[3 * i + k], E[3 * k + j], table)
            M[1 + 3 * i + j] = 2.0 * acc - _poly_mul(trace, E[3 * i + j], table)
    # Gauss–Jordan: solve for the cubic monomials in terms of the basis
    A = M[:, :10].copy()
    if np.abs(np.linalg.det(A)) < 1e-300:
        return np.zeros((0, 3, 3))
    B = np.linalg.solve(A, M[:, 10:])
    action = np.zeros((10, 10))
    for r in range(6):
        action[r] = -B[r]
    action[6, 0] = 1.0
    action[7, 1] = 1.0
    action[8, 2] = 1.0
    action[9, 6] = 1.0
    _, values_im, vectors, info = real_eig(action)
    out = np.zeros((10, 3, 3))
    if info != 0:
        return out[:0].copy()
    count = 0
    for s in range(10):
        if values_im[s] != 0.0:
            continue
        v = vectors[:, s]
        if abs(v[9]) < 1e-12 * max(1.0, np.abs(v).max()):
            continue
        x, y, z = v[6] / v[9], v[7] / v[9], v[8] / v[9]
        e = x * basis[0] + y * basis[1] + z * basis[2] + basis[3]
        norm = np.sqrt(np.sum(e * e))
        if not np.isfinite(norm) or norm == 0.0:
            continue
        out[count] = (e / norm).reshape(3, 3)
        count += 1
    return out[:count].copy()


def solve_five_point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Python entry point: (5, 2), (5, 2) normalised coordinates -> (M, 3, 3) essential matrices."""
    return five_point_essentials(np.ascontiguousarray(x1, dtype=np.float64),
                                 np.ascontiguousarray(x2, dtype=np.float64), PRODUCT)
