"""Robust rotation averaging: the first step of the global mapper (global rotations from the relative
rotations of the verified pairs).

Given the relative rotations ``R_ij`` of the edges (i, j) of a view graph, find the absolute rotations
``R_i`` (``cam_from_world``, world -> camera) that agree with them best, ``R_ij ≈ R_j R_i^T``, while some
relative rotations are plain wrong (repeated structure, bad epipolar geometry). The scheme is the one of
Chatterjee & Govindu, as used by GLOMAP (Pan, Barath, Pollefeys, Schönberger, "Global structure-from-
motion revisited", ECCV 2024, ``glomap/estimators/global_rotation_averaging.cc``):

1. :func:`spanning_tree_rotations`: compose the relative rotations along a *maximum* spanning tree of the
   view graph (edge weight: inlier count), from a root held at the identity. Cheap, exact without noise,
   but the noise accumulates along the tree's paths and one wrong tree edge rotates a whole subtree.
2. L1 stage (Chatterjee & Govindu, "Efficient and robust large-scale rotation averaging", ICCV 2013,
   Alg. 2): relinearise around the current rotations and minimise the sum of the residual *norms*
   (L1 on the Lie algebra so(3)); each step is one iteratively reweighted least-squares (IRLS) step
   with weights ``1 / max(|r_e|, eps)``. L1 is convex in the linearised problem and is not pulled far
   by a minority of wrong edges: it repairs a bad spanning-tree start.
3. IRLS stage (Chatterjee & Govindu, "Robust relative rotation averaging", TPAMI 2017, §4): the same
   relinearised least squares with the weights of a non-convex robust loss, the L1/2 norm by default
   (``rho(x) = |x|^(1/2)``, weight ``∝ |x|^(-3/2)``) or Geman-McClure
   (``rho(x) = x² σ² / (x² + σ²)``, weight ``(σ² / (x² + σ²))²``), or Huber. Wrong edges end with almost
   no weight, and the correct ones are averaged as in least squares.

Linearisation (the exact convention). The residual rotation of edge (i, j) is

    ΔR_ij = R_j^T R_ij R_i,

the identity when ``R_ij = R_j R_i^T`` exactly; its rotation vector ``r_ij = log(ΔR_ij)`` (radians) is the
residual. Perturb every rotation on the right (a small rotation of the world frame as camera i sees
it), ``R_i <- R_i exp([w_i]x)``. Then

    R_j'^T R_ij R_i' = exp(-[w_j]x) R_j^T R_ij R_i exp([w_i]x) = exp(-[w_j]x) exp([r_ij]x) exp([w_i]x),

whose logarithm is, to first order (Baker-Campbell-Hausdorff, small r, w), ``r_ij + w_i - w_j``. Driving
the new residual to zero gives one linear equation per edge,

    w_j - w_i = r_ij,                                                                   (3 rows per edge)

i.e. ``(B ⊗ I_3) w = r`` with ``B`` the (E, N) oriented incidence matrix (+1 at j, -1 at i). The weighted
least-squares step ``min Σ_e c_e |w_j - w_i - r_e|²`` has the normal equations
``(B^T C B ⊗ I_3) w = (B^T C ⊗ I_3) r``: since every edge weight is a scalar times I_3, the 3N system is
three copies of one weighted graph Laplacian ``L = B^T C B`` with three right-hand sides (the x, y and z
columns of r), so one sparse factorisation of an (N-1, N-1) matrix solves it. The gauge (one global
rotation) is fixed by holding the root's rotation constant (its column of B is dropped, which makes L
positive definite on a connected component). The update is ``R_i <- R_i exp([w_i]x)``; a stage stops
when the root-mean-square update angle ``sqrt(mean_i |w_i|²)`` falls below ``tolerance_deg`` (GLOMAP
stops on the average step too: one weakly constrained image, e.g. one whose edges are almost all
wrong, may keep moving by small amounts long after the rest has settled).

Weights of the edges: the input weights (inlier counts) enter as ``(n_e / max n)^edge_weight_power``
multiplying the robust IRLS weight. The default power 1/2 (square root) is a compromise: a rotation
estimated from n independent matches has a variance about ∝ 1/n (power 1), but matches are not
independent (they cluster, and share one calibration and one rolling-shutter/short-baseline bias), so
counts overstate the differences in accuracy; power 0 ignores them.

Only the connected component reached by the spanning tree is solved (that of the heaviest edge, or of a
given root); the other images are reported unsolved (NaN rotations).
"""

from __future__ import annotations

import operator
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, minimum_spanning_tree
from scipy.sparse.linalg import splu

from photogram.geometry.rotation import project_to_so3, relative_rotation_error_deg, so3_exp, so3_log

LOSSES: tuple[str, ...] = ("l_half", "geman_mcclure", "huber")
LINEAR_SOLVERS: tuple[str, ...] = ("auto", "direct", "cg")


@dataclass(frozen=True)
class RotationAveragingOptions:
    """Options of :func:`average_rotations`.

    Attributes:
        l1_iterations: at most this many relinearised IRLS steps of the L1 stage (Chatterjee & Govindu
            2013, Alg. 2); 0 skips the stage. It stops earlier when the update is below
            ``tolerance_deg``. L1 converges slowly near the optimum, but its job is only a robust start.
        irls_iterations: at most this many steps of the robust IRLS stage (TPAMI 2017); 0 skips it.
        loss: robust loss of the IRLS stage: ``"l_half"`` (the L1/2 norm, ``rho(x) = sqrt(x)``, from
            TPAMI 2017; GLOMAP's ``HALF_NORM``), ``"geman_mcclure"`` (``rho(x) = x² σ² / (x² + σ²)``, from
            ICCV 2013; GLOMAP's default) or ``"huber"`` (quadratic below σ, linear above; convex, the
            least robust: with 20 % random wrong edges its median error is several times L1/2's).
        loss_scale_deg: σ of the loss, degrees (5: GLOMAP's ``irls_loss_parameter_sigma``). Geman-McClure
            and Huber change behaviour there; the L1/2 weights do not depend on it apart from a constant
            factor (weight 1 at x = σ).
        min_residual_deg: residual norms below this (degrees) are raised to it in the L1 and L1/2
            weights ``1/x`` and ``x^(-3/2)``, which are unbounded at 0 (and would let the few edges
            that happen to fit exactly dominate). About a tenth of the relative-rotation noise: 0.1
            degree. Measured with 1 degree noise: 0.01 gives the same accuracy, 0.5 converges in about
            half the IRLS steps with ~10 % larger errors.
        tolerance_deg: a stage stops when the root-mean-square rotation update over the images is
            below this, degrees.
        edge_weight_power: the input edge weights (e.g. inlier counts) enter as ``(n / max n)^power``
            multiplying the robust weights; 0.5 (square root, see the module docstring), 1 as given,
            0 ignored. The maximum spanning tree always uses the weights as given.
        max_residual_deg: an edge whose final residual is above this (degrees) is classified an outlier
            by :meth:`RotationAveragingResult.outliers` and in the report (5: the cycle check's and
            GLOMAP's ``RelPoseFilter`` threshold).
        linear_solver: how each step's weighted Laplacian system is solved: ``"direct"`` (SuperLU with a
            symmetric minimum-degree ordering, as GLOMAP's sparse Cholesky), ``"cg"`` (Jacobi-
            preconditioned conjugate gradients), or ``"auto"``: direct while the factors stay sparse
            (view graphs with spatial structure, sequences), CG when they fill in (expander-like graphs:
            random or exhaustive pairs, where CG needs few iterations). Same answer to ~1e-8.
    """

    l1_iterations: int = 50
    irls_iterations: int = 100
    loss: str = "l_half"
    loss_scale_deg: float = 5.0
    min_residual_deg: float = 0.1
    tolerance_deg: float = 1e-3
    edge_weight_power: float = 0.5
    max_residual_deg: float = 5.0
    linear_solver: str = "auto"

    def __post_init__(self) -> None:
        for name in ("l1_iterations", "irls_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver must be one of {LINEAR_SOLVERS}, got {self.linear_solver!r}")
        if self.loss not in LOSSES:
            raise ValueError(f"loss must be one of {LOSSES}, got {self.loss!r}")
        for name in ("loss_scale_deg", "min_residual_deg", "tolerance_deg", "max_residual_deg"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of degrees, got {value!r}")
        if not (np.isfinite(self.edge_weight_power) and self.edge_weight_power >= 0):
            raise ValueError(f"edge_weight_power must be a non-negative number, got {self.edge_weight_power!r}")


@dataclass
class RotationAveragingResult:
    """Result of :func:`average_rotations`.

    Attributes:
        rotations: (N, 3, 3) ``cam_from_world`` rotations of the images; NaN for images not solved.
            Defined up to one global rotation: the root keeps its starting rotation (identity from the
            spanning tree, or ``initial[root]``).
        solved: (N,) bool, the images of the solved component.
        residuals_deg: (E,) angle in degrees of ``R_j R_i^T`` against ``R_ij`` for each input edge, in
            the input order; NaN for edges touching unsolved images.
        weights: (E,) weight of each edge in the final IRLS step (robust weight times the input-weight
            factor), divided by the largest so it lies in [0, 1]; 0 for edges touching unsolved images.
        iterations: steps done, both stages together (``l1_iterations + irls_iterations``).
        converged: the last stage that ran stopped on ``tolerance_deg`` rather than on its iteration
            limit (True when no stage ran or there was nothing to solve).
        root: index of the image whose rotation was held constant (the gauge).
        l1_iterations: steps of the L1 stage.
        irls_iterations: steps of the robust IRLS stage.
        outlier_threshold_deg: default threshold of :meth:`outliers` (the options' ``max_residual_deg``),
            degrees.
        loss: the robust loss of the IRLS stage.
    """

    rotations: np.ndarray
    solved: np.ndarray
    residuals_deg: np.ndarray
    weights: np.ndarray
    iterations: int
    converged: bool
    root: int = 0
    l1_iterations: int = 0
    irls_iterations: int = 0
    outlier_threshold_deg: float = 5.0
    loss: str = "l_half"

    def outliers(self, threshold_deg: float | None = None) -> np.ndarray:
        """(E,) bool: edges whose residual is above ``threshold_deg`` (default ``outlier_threshold_deg``);
        False for edges touching unsolved images (their residual is NaN)."""
        threshold = self.outlier_threshold_deg if threshold_deg is None else float(threshold_deg)
        with np.errstate(invalid="ignore"):
            return np.asarray(self.residuals_deg > threshold)

    def _stats(self) -> tuple[int, float, float, float]:
        used = self.residuals_deg[np.isfinite(self.residuals_deg)]
        if used.size == 0:
            return 0, float("nan"), float("nan"), float("nan")
        return used.size, float(np.median(used)), float(np.percentile(used, 90)), float(used.max())

    def lines(self, max_edges: int = 10) -> list[str]:
        """Human-readable report: the summary (images, edges, median / 90th percentile / largest
        residual, outliers above ``outlier_threshold_deg``, iterations) and the ``max_edges`` worst edges."""
        num_used, median, p90, largest = self._stats()
        outliers = self.outliers()
        status = "converged" if self.converged else "not converged"
        out = [f"rotation averaging: {int(self.solved.sum())} of {self.solved.size} images solved (root "
               f"{self.root}), {num_used} of {self.residuals_deg.size} edges used",
               f"residuals: median {median:.3g} deg, 90th percentile {p90:.3g} deg, max {largest:.3g} deg; "
               f"{int(outliers.sum())} edges above {self.outlier_threshold_deg:g} deg",
               f"{self.l1_iterations} L1 + {self.irls_iterations} IRLS ({self.loss}) iterations, {status}"]
        worst = np.flatnonzero(outliers)
        worst = worst[np.argsort(-self.residuals_deg[worst], kind="stable")]
        out += [f"outlier edge {int(e)}: residual {self.residuals_deg[e]:.1f} deg, weight {self.weights[e]:.2g}"
                for e in worst[:max_edges]]
        if worst.size > max_edges:
            out.append(f"... and {worst.size - max_edges} more outlier edges")
        return out

    def to_json(self) -> dict:
        """JSON-able summary: counts, residual statistics (degrees; None when no edge was used; the key
        ``max_residual_deg`` is the largest residual), outliers above ``outlier_threshold_deg``,
        iterations and convergence."""
        num_used, median, p90, largest = self._stats()

        def number(value: float) -> float | None:
            return None if not np.isfinite(value) else float(value)

        return {"num_images": int(self.solved.size), "num_solved": int(self.solved.sum()), "root": int(self.root),
                "num_edges": int(self.residuals_deg.size), "num_edges_used": int(num_used),
                "median_residual_deg": number(median), "p90_residual_deg": number(p90),
                "max_residual_deg": number(largest), "outlier_threshold_deg": float(self.outlier_threshold_deg),
                "num_outlier_edges": int(self.outliers().sum()), "iterations": int(self.iterations),
                "l1_iterations": int(self.l1_iterations), "irls_iterations": int(self.irls_iterations),
                "loss": self.loss, "converged": bool(self.converged)}


# ------------------------------------------------------------------------------------------ checks
def _check_graph(num_images, pairs, relative, weights) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Validated (N, pairs (E, 2) int64, relative (E, 3, 3) rotations, weights (E,) float64)."""
    try:
        n = operator.index(num_images)
    except TypeError:
        raise ValueError(f"num_images must be an integer, got {num_images!r}") from None
    if n < 1:
        raise ValueError(f"num_images must be at least 1, got {n}")
    pairs = np.asarray(pairs)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f"pairs must have shape (E, 2), got {pairs.shape}")
    num_edges = pairs.shape[0]
    if num_edges and not np.issubdtype(pairs.dtype, np.integer):
        raise ValueError(f"pairs must hold integer image indices, got dtype {pairs.dtype}")
    pairs = pairs.astype(np.int64)
    if num_edges and (pairs.min() < 0 or pairs.max() >= n):
        raise ValueError(f"pairs must hold image indices in [0, {n}), got values in [{pairs.min()}, {pairs.max()}]")
    if np.any(pairs[:, 0] == pairs[:, 1]):
        raise ValueError(f"pairs must join two different images; edge {int(np.argmax(pairs[:, 0] == pairs[:, 1]))} "
                         "is a self-loop")
    relative = np.asarray(relative, dtype=np.float64)
    if relative.shape != (num_edges, 3, 3):
        raise ValueError(f"relative must have shape ({num_edges}, 3, 3) (one rotation per edge), got {relative.shape}")
    if not np.all(np.isfinite(relative)):
        raise ValueError("relative rotations hold NaN or inf")
    if num_edges:
        gram_error = np.abs(relative @ np.swapaxes(relative, 1, 2) - np.eye(3)).max(axis=(1, 2))
        bad = (gram_error > 1e-4) | (np.linalg.det(relative) <= 0)
        if np.any(bad):
            raise ValueError(f"relative[{int(np.argmax(bad))}] is not a rotation matrix ({int(bad.sum())} edges are "
                             "not orthonormal with det +1)")
        relative = project_to_so3(relative)
    if weights is None:
        weights = np.ones(num_edges)
    weights = np.asarray(weights, dtype=np.float64)
    if weights.shape != (num_edges,):
        raise ValueError(f"weights must have shape ({num_edges},) (one per edge), got {weights.shape}")
    if not np.all(np.isfinite(weights) & (weights > 0)):
        raise ValueError("weights must be finite and positive")
    return n, pairs, relative, weights


def _check_root(root, n: int) -> int | None:
    if root is None:
        return None
    try:
        r = operator.index(root)
    except TypeError:
        raise ValueError(f"root must be an image index, got {root!r}") from None
    if not 0 <= r < n:
        raise ValueError(f"root must be an image index in [0, {n}), got {r}")
    return r


# ------------------------------------------------------------------------------------ spanning tree
def _spanning_tree(n: int, pairs: np.ndarray, relative: np.ndarray, weights: np.ndarray,
                   root: int | None) -> tuple[np.ndarray, np.ndarray, int]:
    """Validated inputs -> (rotations (N, 3, 3), reached (N,) bool, root)."""
    rotations = np.full((n, 3, 3), np.nan)
    reached = np.zeros(n, dtype=bool)
    if len(pairs) == 0:
        root = 0 if root is None else root
        rotations[root], reached[root] = np.eye(3), True
        return rotations, reached, root
    lo, hi = pairs.min(axis=1), pairs.max(axis=1)
    key = lo * n + hi
    # one edge per unordered pair (the heaviest of duplicates); sorted by key for the look-up below
    order = np.lexsort((-weights, key))
    first = np.ones(len(order), dtype=bool)
    first[1:] = key[order[1:]] != key[order[:-1]]
    chosen = order[first]
    chosen_key = key[chosen]
    # positive costs in the order of decreasing weight (ranks): a minimum spanning tree of them is a
    # maximum spanning tree of the weights (csgraph treats 0 as "no edge", hence ranks from 1)
    cost = np.empty(len(chosen))
    cost[np.argsort(-weights[chosen], kind="stable")] = np.arange(1, len(chosen) + 1)
    graph = sp.csr_matrix((cost, (lo[chosen], hi[chosen])), shape=(n, n))
    if root is None:
        _, labels = connected_components(graph, directed=False)
        heaviest = int(np.argmax(weights))
        degree = np.bincount(pairs.ravel(), weights=np.repeat(weights, 2), minlength=n)
        degree[labels != labels[pairs[heaviest, 0]]] = -np.inf
        root = int(np.argmax(degree))  # the best-connected image of the heaviest edge's component
    tree = minimum_spanning_tree(graph)
    bfs, parent = breadth_first_order(tree, root, directed=False, return_predecessors=True)
    children = bfs[1:]
    parents = parent[children]
    edges = chosen[np.searchsorted(chosen_key, np.minimum(children, parents) * n + np.maximum(children, parents))]
    # child_from_parent: R_ij for the edge (parent, child), R_ij^T for (child, parent)
    forward = pairs[edges, 0] == parents
    step = np.where(forward[:, None, None], relative[edges], np.swapaxes(relative[edges], 1, 2))
    rotations[root] = np.eye(3)
    for child, par, child_from_parent in zip(children, parents, step, strict=True):  # BFS: parents first
        rotations[child] = child_from_parent @ rotations[par]
    reached[bfs] = True
    return rotations, reached, root


def spanning_tree_rotations(num_images: int, pairs: np.ndarray, relative: np.ndarray, weights: np.ndarray,
                            *, root: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Initial rotations from a maximum spanning tree of the view graph.

    The relative rotations are composed from the root along the tree of largest total weight (Kruskal
    on the weights' ranks, ``scipy.sparse.csgraph.minimum_spanning_tree``), in breadth-first order:
    for a tree edge (i, j) with i solved, ``R_j = R_ij R_i``; for (j, i), ``R_j = R_ji^T R_i``. Of
    duplicate edges between the same two images the heaviest is used.

    Args:
        num_images: N, images are indices 0..N-1.
        pairs: (E, 2) int image indices (i, j) of the edges, i != j.
        relative: (E, 3, 3) relative rotation ``R_ij = R_j R_i^T`` (``cam_j_from_cam_i``) of each edge.
        weights: (E,) positive edge weights (inlier counts): the tree maximises their sum.
        root: image held at the identity; default the image of largest total edge weight in the
            connected component of the heaviest edge.
    Returns:
        (N, 3, 3) ``cam_from_world`` rotations, root = identity, NaN for images not reached; (N,) bool
        mask of the images reached (the root's connected component). With no edges only the root
        (default image 0) is reached.
    Raises:
        ValueError: bad shapes, indices out of range, self-loops, non-rotations, non-positive weights.
    """
    n, pairs, relative, weights = _check_graph(num_images, pairs, relative, weights)
    rotations, reached, _ = _spanning_tree(n, pairs, relative, weights, _check_root(root, n))
    return rotations, reached


# -------------------------------------------------------------------------------------------- IRLS
def _robust_weights(x: np.ndarray, loss: str, scale: float, floor: float) -> np.ndarray:
    """IRLS weights ``rho'(x) / x`` (up to a constant) of residual norms x (radians)."""
    if loss == "l1":
        return scale / np.maximum(x, floor)
    if loss == "l_half":
        return (scale / np.maximum(x, floor)) ** 1.5
    if loss == "geman_mcclure":
        return (scale**2 / (x**2 + scale**2)) ** 2
    if loss == "huber":
        return np.minimum(1.0, scale / np.maximum(x, 1e-300))
    raise ValueError(f"unknown loss {loss!r}")  # pragma: no cover - options are checked


#: "auto" keeps the sparse Cholesky-like factorisation when its factors hold at most this many times the
#: entries of the Laplacian (view graphs with spatial structure: 1 for sequences, 4-8 for 2D/3D
#: neighbourhoods), else switches to conjugate gradients (expander-like graphs: random or exhaustive
#: pairs, where the factors fill in to a dense matrix but CG converges in tens of iterations).
_DIRECT_MAX_FILL = 16.0
_CG_RTOL = 1e-8


def _pcg(A: sp.csr_matrix, b: np.ndarray, rtol: float, max_iter: int) -> np.ndarray:
    """Jacobi-preconditioned conjugate gradients on the SPD matrix A (M, M) for the K columns of b (M, K)
    at once (each column its own step lengths); stops when every column's residual is below
    ``rtol * |b_k|``."""
    inv_diag = 1.0 / A.diagonal()
    x = np.zeros_like(b)
    r = b.copy()
    target = rtol * np.linalg.norm(b, axis=0)
    z = r * inv_diag[:, None]
    p = z.copy()
    rz = np.einsum("mk,mk->k", r, z)
    for _ in range(max_iter):
        if np.all(np.linalg.norm(r, axis=0) <= target):
            break
        Ap = A @ p
        pAp = np.einsum("mk,mk->k", p, Ap)
        alpha = np.divide(rz, pAp, out=np.zeros_like(rz), where=pAp > 0)
        x += alpha * p
        r -= alpha * Ap
        z = r * inv_diag[:, None]
        rz_new = np.einsum("mk,mk->k", r, z)
        beta = np.divide(rz_new, rz, out=np.zeros_like(rz), where=rz > 0)
        p = z + beta * p
        rz = rz_new
    return x


class _LaplacianSolver:
    """Solves the grounded weighted Laplacian systems of the iterations; its sparsity pattern is the same
    in every iteration, so the choice of "auto" (by the fill of the first factorisation) is made once."""

    def __init__(self, mode: str) -> None:
        self.mode = mode

    def solve(self, laplacian: sp.csr_matrix, rhs: np.ndarray) -> np.ndarray:
        """(M, M) SPD matrix, (M, 3) right-hand sides -> (M, 3) solution."""
        if self.mode == "cg":
            return _pcg(laplacian, rhs, _CG_RTOL, max_iter=max(100, 4 * laplacian.shape[0]))
        lu = splu(laplacian.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
        if self.mode == "auto":
            self.mode = "direct" if lu.L.nnz + lu.U.nnz <= _DIRECT_MAX_FILL * laplacian.nnz else "cg"
        return lu.solve(rhs)


def average_rotations(num_images: int, pairs: np.ndarray, relative: np.ndarray, weights: np.ndarray | None = None,
                      options: RotationAveragingOptions | None = None, initial: np.ndarray | None = None,
                      *, root: int | None = None) -> RotationAveragingResult:
    """Robust rotation averaging (Chatterjee & Govindu, ICCV 2013 and TPAMI 2017; GLOMAP, ECCV 2024).

    The rotations start from the maximum spanning tree (:func:`spanning_tree_rotations`) unless
    ``initial`` is given; then an L1 stage (IRLS approximation of L1 on so(3), Chatterjee & Govindu 2013
    Alg. 2) and an IRLS stage with the robust loss of ``options`` refine them. Each step takes the
    residuals ``r_ij = log(R_j^T R_ij R_i)``, linearises them under the update ``R_i <- R_i exp([w_i]x)``
    as ``r_ij + w_i - w_j`` (see the module docstring for the derivation), solves the weighted sparse
    least squares ``w_j - w_i = r_ij`` (one weighted graph Laplacian, root's rotation held constant,
    three right-hand sides) and stops when the root-mean-square update is below
    ``options.tolerance_deg``. Only the connected component reached by the spanning tree (that of the
    heaviest edge, or of ``root``) is solved.

    Args:
        num_images: N, images are indices 0..N-1 (the caller maps image ids to indices).
        pairs: (E, 2) int image indices (i, j) of the edges, i != j.
        relative: (E, 3, 3) relative rotation ``R_ij = R_j R_i^T`` of each edge (``cam2_from_cam1`` of a
            pair stored as (id1, id2)).
        weights: (E,) positive edge weights (inlier counts); default all ones. They choose the spanning
            tree and multiply the IRLS weights as ``(w / max w)^options.edge_weight_power``.
        options: :class:`RotationAveragingOptions`; default options.
        initial: (N, 3, 3) starting ``cam_from_world`` rotations (projected onto SO(3)); only the rows of
            the solved component are used (they must be finite). Default: the spanning tree's.
        root: image whose rotation is held constant (gauge) and whose component is solved; default the
            best-connected image of the heaviest edge's component.
    Returns:
        :class:`RotationAveragingResult`: rotations (N, 3, 3) (NaN where not solved), the solved mask,
        per-edge residuals (degrees) and final weights, iterations and convergence.
    Raises:
        ValueError: bad shapes, indices out of range, self-loops, non-rotations, non-positive weights,
            a bad ``initial`` or ``root``.
    """
    options = RotationAveragingOptions() if options is None else options
    n, pairs, relative, weights = _check_graph(num_images, pairs, relative, weights)
    rotations, solved, root = _spanning_tree(n, pairs, relative, weights, _check_root(root, n))
    if initial is not None:
        start = np.asarray(initial, dtype=np.float64)
        if start.shape != (n, 3, 3):
            raise ValueError(f"initial must have shape ({n}, 3, 3), got {start.shape}")
        if not np.all(np.isfinite(start[solved])):
            raise ValueError("initial rotations of the solved component hold NaN or inf")
        rotations[solved] = project_to_so3(start[solved])

    num_edges = len(pairs)
    active = solved[pairs[:, 0]] & solved[pairs[:, 1]] if num_edges else np.zeros(0, dtype=bool)
    ei, ej = pairs[active, 0], pairs[active, 1]
    rel = relative[active]
    free = np.flatnonzero(solved)
    free = free[free != root]
    column = np.full(n, -1)
    column[free] = np.arange(free.size)
    # oriented incidence matrix B (E_a, N-1), built once: +1 at j, -1 at i, the root's column dropped
    rows = np.concatenate([np.arange(ei.size), np.arange(ej.size)])
    cols = np.concatenate([column[ei], column[ej]])
    vals = np.concatenate([-np.ones(ei.size), np.ones(ej.size)])
    keep = cols >= 0
    B = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(ei.size, free.size))
    Bt = B.T.tocsr()
    edge_factor = (weights[active] / weights[active].max()) ** options.edge_weight_power if ei.size else np.ones(0)
    scale = np.radians(options.loss_scale_deg)
    floor = np.radians(options.min_residual_deg)
    tolerance = np.radians(options.tolerance_deg)

    def residuals() -> np.ndarray:  # (E_a, 3) log(R_j^T R_ij R_i), radians
        return so3_log(np.swapaxes(rotations[ej], 1, 2) @ rel @ rotations[ei])

    solver = _LaplacianSolver(options.linear_solver)

    def run_stage(loss: str, max_steps: int) -> tuple[int, bool]:
        for step in range(max_steps):
            r = residuals()
            c = edge_factor * _robust_weights(np.linalg.norm(r, axis=1), loss, scale, floor)
            laplacian = (Bt @ sp.diags(c) @ B).tocsr()
            update = solver.solve(laplacian, Bt @ (c[:, None] * r))
            rotations[free] = rotations[free] @ so3_exp(update)
            if np.sqrt(np.mean(np.einsum("ni,ni->n", update, update))) < tolerance:
                return step + 1, True
        return max_steps, max_steps == 0

    l1_steps, irls_steps, converged = 0, 0, True
    if free.size and ei.size:
        if options.l1_iterations:
            l1_steps, converged = run_stage("l1", options.l1_iterations)
        if options.irls_iterations:
            irls_steps, converged = run_stage(options.loss, options.irls_iterations)
        rotations[free] = project_to_so3(rotations[free])

    residuals_deg = np.full(num_edges, np.nan)
    final_weights = np.zeros(num_edges)
    if ei.size:
        residuals_deg[active] = relative_rotation_error_deg(rotations[ej] @ np.swapaxes(rotations[ei], 1, 2), rel)
        last_loss = options.loss if irls_steps else "l1"
        c = edge_factor * _robust_weights(np.radians(residuals_deg[active]), last_loss, scale, floor)
        final_weights[active] = c / c.max()
    return RotationAveragingResult(rotations=rotations, solved=solved, residuals_deg=residuals_deg,
                                   weights=final_weights, iterations=l1_steps + irls_steps, converged=bool(converged),
                                   root=int(root), l1_iterations=l1_steps, irls_iterations=irls_steps,
                                   outlier_threshold_deg=float(options.max_residual_deg), loss=options.loss)
