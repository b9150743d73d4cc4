"""Numba core of the five-point relative pose solver (Stewénius, Engels & Nistér 2006).

Stewénius, Engels, Nistér, "Recent developments on direct relative orientation", ISPRS J. 2006;
Nistér, "An efficient solution to the five-point relative pose problem", TPAMI 2004.

E = x·X + y·Y + z·Z + W spans the 4-dimensional null space of the five epipolar constraints. The
cubic constraints det(E) = 0 and 2 E Eᵀ E − tr(E Eᵀ) E = 0 give 10 equations in the 20 monomials of
degree ≤ 3 in (x, y, z). Gauss–Jordan elimination of the 10 cubic monomials leaves an action matrix
for multiplication by x on the basis [x², xy, xz, y², yz, z², x, y, z, 1]; its real eigenvalues
(:func:`real_eigenvalues`) and the eigenvector solved for each give the (up to 10) solutions.
Polynomial products are computed from index tables, not hard-coded coefficients, so the
construction is readable and checkable.
"""

from __future__ import annotations

import itertools

import numpy as np
from numba import njit

from photogram.geometry._small_linalg import gauss_jordan_reduce


@njit(cache=True)
def _sign(a: float, b: float) -> float:
    return abs(a) if b >= 0.0 else -abs(a)


@njit(cache=True)
def real_eigenvalues(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Eigenvalues of a small real square matrix (the 10 × 10 action matrix, a 3 × 3 companion):
    reduction to upper Hessenberg form by stabilised elementary similarity transforms, then Francis'
    double-shift QR iteration with deflation (EISPACK ``elmhes`` + ``hqr``, Martin, Peters &
    Wilkinson, Numer. Math. 1968/1970; the formulation of Press et al., Numerical Recipes §11.5–11.6).

    A real eigenvalue is returned with an imaginary part exactly 0. Written out for small fixed
    sizes: LAPACK's dgeev, with its workspace queries and balancing, took 17–30 µs on a 10 × 10 matrix
    here, which was most of a five-point solve; this takes a few.

    Args:
        matrix: (n, n) real matrix (not modified).
    Returns:
        (real parts (n,), imaginary parts (n,), converged: False when an eigenvalue took more than
        30 QR iterations).
    """
    n = matrix.shape[0]
    a = np.zeros((n + 1, n + 1))  # 1-based, as the published algorithm
    for i in range(n):
        for j in range(n):
            a[i + 1, j + 1] = matrix[i, j]
    # elmhes: Gaussian elimination with pivoting, column by column, as similarity transforms
    for m in range(2, n):
        x = 0.0
        i = m
        for j in range(m, n + 1):
            if abs(a[j, m - 1]) > abs(x):
                x = a[j, m - 1]
                i = j
        if i != m:
            for j in range(m - 1, n + 1):
                a[i, j], a[m, j] = a[m, j], a[i, j]
            for j in range(1, n + 1):
                a[j, i], a[j, m] = a[j, m], a[j, i]
        if x != 0.0:
            for i in range(m + 1, n + 1):
                y = a[i, m - 1]
                if y != 0.0:
                    y /= x
                    a[i, m - 1] = 0.0  # eliminated
                    for j in range(m, n + 1):
                        a[i, j] -= y * a[m, j]
                    for j in range(1, n + 1):
                        a[j, m] += y * a[j, i]
    # hqr
    wr = np.zeros(n + 1)
    wi = np.zeros(n + 1)
    anorm = 0.0
    for i in range(1, n + 1):
        for j in range(max(i - 1, 1), n + 1):
            anorm += abs(a[i, j])
    nn = n
    t = 0.0
    x = y = z = w = p = q = r = 0.0
    while nn >= 1:
        its = 0
        while True:
            el = 1  # the top of the active block: a negligible subdiagonal element splits it
            for ll in range(nn, 1, -1):
                s = abs(a[ll - 1, ll - 1]) + abs(a[ll, ll])
                if s == 0.0:
                    s = anorm
                if abs(a[ll, ll - 1]) + s == s:
                    a[ll, ll - 1] = 0.0
                    el = ll
                    break
            x = a[nn, nn]
            if el == nn:  # one root
                wr[nn] = x + t
                wi[nn] = 0.0
                nn -= 1
            else:
                y = a[nn - 1, nn - 1]
                w = a[nn, nn - 1] * a[nn - 1, nn]
                if el == nn - 1:  # two roots
                    p = 0.5 * (y - x)
                    q = p * p + w
                    z = np.sqrt(abs(q))
                    x += t
                    if q >= 0.0:
                        z = p + _sign(z, p)
                        wr[nn - 1] = wr[nn] = x + z
                        if z != 0.0:
                            wr[nn] = x - w / z
                        wi[nn - 1] = wi[nn] = 0.0
                    else:
                        wr[nn - 1] = wr[nn] = x + p
                        wi[nn] = z
                        wi[nn - 1] = -z
                    nn -= 2
                else:
                    if its == 30:
                        return wr[1:].copy(), wi[1:].copy(), False
                    if its == 10 or its == 20:  # exceptional shift
                        t += x
                        for i in range(1, nn + 1):
                            a[i, i] -= x
                        s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                        x = y = 0.75 * s
                        w = -0.4375 * s * s
                    its += 1
                    m = nn - 2
                    while m >= el:  # look for two consecutive small subdiagonal elements
                        z = a[m, m]
                        r = x - z
                        s = y - z
                        p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                        q = a[m + 1, m + 1] - z - r - s
                        r = a[m + 2, m + 1]
                        s = abs(p) + abs(q) + abs(r)
                        p /= s
                        q /= s
                        r /= s
                        if m == el:
                            break
                        u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                        v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                        if u + v == v:
                            break
                        m -= 1
                    for i in range(m + 2, nn + 1):
                        a[i, i - 2] = 0.0
                        if i != m + 2:
                            a[i, i - 3] = 0.0
                    for k in range(m, nn):  # double QR step on rows el..nn, columns m..nn
                        if k != m:
                            p = a[k, k - 1]
                            q = a[k + 1, k - 1]
                            r = 0.0
                            if k != nn - 1:
                                r = a[k + 2, k - 1]
                            x = abs(p) + abs(q) + abs(r)
                            if x != 0.0:
                                p /= x
                                q /= x
                                r /= x
                        s = _sign(np.sqrt(p * p + q * q + r * r), p)
                        if s != 0.0:
                            if k == m:
                                if el != m:
                                    a[k, k - 1] = -a[k, k - 1]
                            else:
                                a[k, k - 1] = -s * x
                            p += s
                            x = p / s
                            y = q / s
                            z = r / s
                            q /= p
                            r /= p
                            for j in range(k, nn + 1):
                                p = a[k, j] + q * a[k + 1, j]
                                if k != nn - 1:
                                    p += r * a[k + 2, j]
                                    a[k + 2, j] -= p * z
                                a[k + 1, j] -= p * y
                                a[k, j] -= p * x
                            mmin = nn if nn < k + 3 else k + 3
                            for i in range(el, mmin + 1):
                                p = x * a[i, k] + y * a[i, k + 1]
                                if k != nn - 1:
                                    p += z * a[i, k + 2]
                                    a[i, k + 2] -= p * r
                                a[i, k + 1] -= p * q
                                a[i, k] -= p
            if el >= nn - 1:
                break
    return wr[1:].copy(), wi[1:].copy(), True


@njit(cache=True)
def _null_vector_last_one(matrix: np.ndarray, shift: float, out: np.ndarray) -> bool:
    """The vector v with v[n-1] = 1 and (matrix − shift·I) v = 0 for an (n, n) matrix whose
    eigenvalue ``shift`` is simple: Gaussian elimination with row pivoting of the n equations in the
    n − 1 unknowns (the dependent equation is left over), then back substitution, into ``out`` (n,).
    False when a pivot vanishes (a repeated eigenvalue or a solution at infinity, v[n-1] = 0)."""
    n = matrix.shape[0]
    A = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            A[i, j] = matrix[i, j] - (shift if i == j else 0.0)
    scale = np.abs(A).max()
    for col in range(n - 1):
        pivot = col
        for i in range(col + 1, n):
            if abs(A[i, col]) > abs(A[pivot, col]):
                pivot = i
        if abs(A[pivot, col]) <= 1e-14 * scale:
            return False
        if pivot != col:
            for j in range(n):
                A[col, j], A[pivot, j] = A[pivot, j], A[col, j]
        for i in range(col + 1, n):
            f = A[i, col] / A[col, col]
            if f != 0.0:
                for j in range(col, n):
                    A[i, j] -= f * A[col, j]
    out[n - 1] = 1.0
    for col in range(n - 2, -1, -1):
        acc = A[col, n - 1]
        for j in range(col + 1, n - 1):
            acc += A[col, j] * out[j]
        out[col] = -acc / A[col, col]
    for j in range(n):
        if not np.isfinite(out[j]):
            return False
    return True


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
def _poly_mul_add(p: np.ndarray, q: np.ndarray, table: np.ndarray, sign: float, out: np.ndarray) -> None:
    """out += sign · p · q for polynomials over the 20 monomials (p of degree ≤ 2, q of degree ≤ 1)."""
    for r in range(table.shape[0]):
        i, j, k = table[r, 0], table[r, 1], table[r, 2]
        if p[i] != 0.0 and q[j] != 0.0:
            out[k] += sign * (p[i] * q[j])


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
    linear = table[table[:, 0] >= 16]  # the products of two linear polynomials
    # det(E) by the first row's cofactors
    c = np.zeros((3, 20))
    _poly_mul_add(E[4], E[8], linear, 1.0, c[0])
    _poly_mul_add(E[5], E[7], linear, -1.0, c[0])
    _poly_mul_add(E[3], E[8], linear, 1.0, c[1])
    _poly_mul_add(E[5], E[6], linear, -1.0, c[1])
    _poly_mul_add(E[3], E[7], linear, 1.0, c[2])
    _poly_mul_add(E[4], E[6], linear, -1.0, c[2])
    _poly_mul_add(c[0], E[0], table, 1.0, M[0])
    _poly_mul_add(c[1], E[1], table, -1.0, M[0])
    _poly_mul_add(c[2], E[2], table, 1.0, M[0])
    # E Eᵀ (quadratic) and its trace
    EEt = np.zeros((9, 20))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                _poly_mul_add(E[3 * i + k], E[3 * j + k], linear, 1.0, EEt[3 * i + j])
    trace = EEt[0] + EEt[4] + EEt[8]
    for i in range(3):
        for j in range(3):
            row = M[1 + 3 * i + j]
            for k in range(3):
                _poly_mul_add(EEt[3 * i + k], E[3 * k + j], table, 2.0, row)
            _poly_mul_add(trace, E[3 * i + j], table, -1.0, row)
    # Gauss–Jordan with partial pivoting: the cubic monomials in terms of the basis, B = M[:, :10]⁻¹ M[:, 10:]
    if not gauss_jordan_reduce(M, 10, 1e-300):
        return np.zeros((0, 3, 3))
    action = np.zeros((10, 10))
    for r in range(6):
        for j in range(10):
            action[r, j] = -M[r, 10 + j]
    action[6, 0] = 1.0
    action[7, 1] = 1.0
    action[8, 2] = 1.0
    action[9, 6] = 1.0
    # the action matrix of multiplication by x on [x², xy, xz, y², yz, z², x, y, z, 1]: its eigenvalues
    # are the x of the solutions, its eigenvectors (scaled to a last entry 1) the monomial values
    values_re, values_im, ok = real_eigenvalues(action)
    out = np.zeros((10, 3, 3))
    if not ok:
        return out[:0].copy()
    v = np.empty(10)
    count = 0
    for s in range(10):
        if values_im[s] != 0.0 or not _null_vector_last_one(action, values_re[s], v):
            continue
        if max(abs(v[6]), abs(v[7]), abs(v[8])) > 1e12:  # a solution at infinity
            continue
        x, y, z = v[6], v[7], v[8]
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
