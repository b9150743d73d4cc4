"""View-graph cleaning by rotation cycle consistency: refuse verified pairs whose relative rotation
breaks the triangles (3-cycles) it closes.

The relative rotations of a correct view graph compose to the identity around every cycle: for views
a, b, c with ``R_ab = cam_b_from_cam_a``, ``R_ca R_bc R_ab = I`` up to noise. A pair whose rotation is
wrong (a doppelganger from symmetric or repeated structure, a wrong homography decomposition, an
epipolar geometry fitted to a moving object) breaks every cycle through it, while its correct
neighbours each break only the one cycle they share with it and close their other cycles. Zach, Klopschitz
and Pollefeys (2010, "Disambiguating visual relations using loop constraints", CVPR) infer the bad
edges from which loops are broken; this module does the 3-cycle (triplet) version, made robust and
greedy:

1. :func:`view_graph_triangles` lists the triangles of the view graph, at most ``K`` per pair through
   its strongest third views (strength: the smaller inlier count of the two other pairs), so a dense
   (exhaustive) graph costs ``O(M K)`` triangles, not ``O(N^3)``.
2. :func:`cycle_errors_deg` gives each triangle its cycle error ``angle(R_ca R_bc R_ab)`` in degrees; a
   triangle is *consistent* below ``max_cycle_error_deg``.
3. :func:`filter_cycle_consistency` removes, round by round, the pairs whose triangles are mostly
   inconsistent (more than ``max_inconsistent_fraction``) and of which at least one inconsistent
   triangle is *witnessed*: its two other pairs are each supported (at least ``min_support``
   consistent triangles, and not mostly inconsistent themselves), so the break is this pair's fault.
   In each round a candidate is removed only when no worse candidate shares a triangle with it
   (worst first: highest witnessed fraction), then the triangles through removed pairs are dropped
   and the counts recomputed. One bad pair therefore never condemns
   its good neighbours: once it is gone, their broken triangles are gone too. Pairs in no triangle are
   kept (no evidence); triangles still broken at the end with nobody to blame are reported as
   *unresolved*.

:func:`check_cycle_consistency` runs this on verified two-view geometries (``{(id1, id2):
TwoViewGeometry}``) and says, for every removed pair, which cycle it broke (the third image and the
cycle error). The same functions serve global SfM (rotation averaging wants the same clean graph).

Limits of triplets (measured on 20-view rings, 10 % wrong pairs, 100 seeds each): with random wrong
rotations no correct pair was ever removed; when each view overlaps its 10 nearest views every wrong
pair was found, with 6 or 8 neighbours some wrong pairs whose triangles all die with other removed
pairs stay (no evidence left: kept). Wrong pairs that are *consistent with each other* cannot be told
apart by 3-cycles: two pairs each mirrored by the same symmetry (a doppelganger between two groups of
images, ``R_b S R_a^T`` and ``R_c S R_b^T``) compose to a correct cycle, so several such pairs at one
image can outvote its correct pairs. That needs longer loops or image-level reasoning (Zach et al. 2010;
Heinly et al. 2014, "Correcting for duplicate scene structure in sparse 3D reconstruction"), not
this check.

Threshold: 5 degrees by default. The cycle error of three independent relative rotations with errors
of about ``sigma`` each is about ``sqrt(3) sigma``; essential-matrix rotations of well-matched pairs are
typically good to about a degree, so 5 degrees is about three times the cycle noise of such pairs while
wrong rotations (doppelgangers: ~180 degrees; random: tens of degrees) are far above it. Peers use the
same value: OpenMVG ``GlobalSfM_Rotation_AveragingSolver`` calls ``TripletRotationRejection(5.0, ...)``
(``src/openMVG/sfm/pipelines/global/GlobalSfM_rotation_averaging.cpp``); GTSFM's cycle-consistency
filter uses ``CYCLE_ERROR_THRESHOLD = 5.0``; GLOMAP's ``RelPoseFilter::FilterRotations`` rejects a pair
whose relative rotation disagrees with the averaged rotations by more than ``max_angle = 5.0`` degrees;
Theia's ``FilterViewPairsFromCycles(max_loop_error_degrees, ...)`` documents 2 degrees (stricter; its
rule also drops every pair in no valid triplet, which this module does not). Raise it for noisy
relative poses (small images, short baselines, fisheye without a good model), lower it for very
accurate ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry

Pair = tuple[int, int]

#: Configurations whose ``cam2_from_cam1`` carries a usable relative rotation.
ROTATION_CONFIGS: tuple[TwoViewConfiguration, ...] = (
    TwoViewConfiguration.CALIBRATED,
    TwoViewConfiguration.PLANAR,
    TwoViewConfiguration.PANORAMIC,
    TwoViewConfiguration.CALIBRATED_RIG,
)


@dataclass(frozen=True)
class CycleConsistencyOptions:
    """Options of the triplet (3-cycle) rotation consistency check.

    Attributes:
        max_cycle_error_deg: a triangle is consistent when the angle of its composed rotation
            ``R_ca R_bc R_ab`` is below this, in degrees (5: about three times the cycle noise of
            pairs with ~1 degree rotation error; OpenMVG, GTSFM and GLOMAP use 5, Theia 2; see the
            module docstring).
        max_triangles_per_pair: at most this many triangles per pair, through its strongest third
            views (bounds the work on dense graphs; 15 is ample evidence and keeps an exhaustive graph
            of N views at O(15 N^2 / 2) triangles).
        max_inconsistent_fraction: a pair is a removal candidate when more than this fraction of its
            triangles are inconsistent ("mostly inconsistent": 0.5). A correct pair next to one bad pair
            loses one triangle out of several and stays below it.
        min_support: consistent triangles a pair needs to count as *supported*, i.e. as a trustworthy
            witness against the third pair of a broken triangle (1).
        rotation_configs: configurations of :class:`TwoViewGeometry` whose relative rotation is checked
            (:func:`check_cycle_consistency`); other pairs are passed through unchecked.
    """

    max_cycle_error_deg: float = 5.0
    max_triangles_per_pair: int = 15
    max_inconsistent_fraction: float = 0.5
    min_support: int = 1
    rotation_configs: tuple[TwoViewConfiguration, ...] = ROTATION_CONFIGS

    def __post_init__(self) -> None:
        if not (np.isfinite(self.max_cycle_error_deg) and 0.0 < self.max_cycle_error_deg < 180.0):
            raise ValueError(f"max_cycle_error_deg must be in (0, 180) degrees, got {self.max_cycle_error_deg}")
        if int(self.max_triangles_per_pair) < 1:
            raise ValueError(f"max_triangles_per_pair must be at least 1, got {self.max_triangles_per_pair}")
        if not 0.0 <= self.max_inconsistent_fraction < 1.0:
            raise ValueError(f"max_inconsistent_fraction must be in [0, 1), got {self.max_inconsistent_fraction}")
        if int(self.min_support) < 1:
            raise ValueError(f"min_support must be at least 1, got {self.min_support}")


@dataclass(frozen=True)
class BrokenCycle:
    """A triangle of the view graph whose rotations do not compose to the identity.

    Attributes:
        images: (a, b, c) the three image ids, ascending.
        cycle_error_deg: angle of ``R_ca R_bc R_ab`` in degrees.
    """

    images: tuple[int, int, int]
    cycle_error_deg: float


@dataclass(frozen=True)
class RemovedPair:
    """Why a pair was removed.

    Attributes:
        pair: the pair as given (id1, id2).
        third_image: the third image of the broken cycle that condemned it (of its witnessed broken
            triangles, the one whose other two pairs are best supported).
        cycle_error_deg: the cycle error of that triangle, degrees.
        num_triangles: triangles through the pair when it was removed.
        num_consistent: of those, consistent ones.
        num_witnessed: inconsistent ones whose two other pairs are each supported elsewhere.
        round: the removal round (0 first); later rounds saw the graph without earlier removals.
    """

    pair: Pair
    third_image: int
    cycle_error_deg: float
    num_triangles: int
    num_consistent: int
    num_witnessed: int
    round: int

    def line(self) -> str:
        a, b = self.pair
        return (f"removed pair ({a}, {b}): broke cycle {a}-{b}-{self.third_image} by {self.cycle_error_deg:.1f} deg "
                f"({self.num_triangles - self.num_consistent} of {self.num_triangles} triangles inconsistent, "
                f"{self.num_witnessed} against well-supported pairs; round {self.round})")


@dataclass
class CycleConsistencyReport:
    """Result of the cycle-consistency check.

    Attributes:
        kept: pairs kept (checked ones that passed, and the unchecked ones), as given.
        removed: pair as given -> why it was removed.
        unchecked: pairs without a usable relative rotation (passed through, no evidence either way).
        num_triangles: triangles examined.
        num_inconsistent_triangles: of those, inconsistent before any removal.
        unresolved: triangles among kept pairs still inconsistent at the end, worst first (nobody
            could be blamed: e.g. an isolated triangle, or a pair with too little support).
        support: kept checked pair -> (consistent triangles, triangles) at the end; a low ratio is a
            reason to down-weight the pair. Pairs in no triangle have (0, 0).
        options: the options used.
    """

    kept: list[Pair] = field(default_factory=list)
    removed: dict[Pair, RemovedPair] = field(default_factory=dict)
    unchecked: list[Pair] = field(default_factory=list)
    num_triangles: int = 0
    num_inconsistent_triangles: int = 0
    unresolved: list[BrokenCycle] = field(default_factory=list)
    support: dict[Pair, tuple[int, int]] = field(default_factory=dict)
    options: CycleConsistencyOptions = field(default_factory=CycleConsistencyOptions)

    def filter(self, geometries: Mapping[Pair, TwoViewGeometry]) -> dict[Pair, TwoViewGeometry]:
        """The verified pairs without the removed ones (same keys, same objects)."""
        return {pair: g for pair, g in geometries.items() if pair not in self.removed}

    def summary(self) -> str:
        num_checked = len(self.kept) - len(self.unchecked) + len(self.removed)
        return (f"view-graph cycle check: {num_checked} pairs with a rotation ({len(self.unchecked)} without), "
                f"{self.num_triangles} triangles ({self.num_inconsistent_triangles} inconsistent at "
                f"{self.options.max_cycle_error_deg:g} deg), {len(self.removed)} pairs removed, "
                f"{len(self.unresolved)} cycles unresolved")

    def lines(self, max_unresolved: int = 10) -> list[str]:
        """Human-readable lines for the report: the summary, one line per removed pair (round order),
        and the worst unresolved cycles."""
        out = [self.summary()]
        out += [r.line() for r in sorted(self.removed.values(), key=lambda r: (r.round, -r.cycle_error_deg))]
        for cycle in self.unresolved[:max_unresolved]:
            a, b, c = cycle.images
            out.append(f"unresolved cycle {a}-{b}-{c}: {cycle.cycle_error_deg:.1f} deg (no pair could be blamed)")
        if len(self.unresolved) > max_unresolved:
            out.append(f"... and {len(self.unresolved) - max_unresolved} more unresolved cycles")
        return out


# ----------------------------------------------------------------------------------------- triangles
@njit(cache=True)
def _triangles_kernel(indptr, nbr, nbr_edge, edges, weights, max_per_edge, out):  # pragma: no cover - numba
    """For every edge (i, j) (i < j), merge the sorted neighbour lists of i and j; keep the at most
    ``max_per_edge`` common neighbours k of largest min(w_ik, w_jk) (ties: smaller k first); write rows
    (a, b, c, e_ab, e_bc, e_ac) with a < b < c. Returns the number of rows written."""
    top_s = np.empty(max_per_edge, dtype=np.float64)
    top_k = np.empty(max_per_edge, dtype=np.int64)
    top_ik = np.empty(max_per_edge, dtype=np.int64)
    top_jk = np.empty(max_per_edge, dtype=np.int64)
    pos = 0
    for e in range(edges.shape[0]):
        i = edges[e, 0]
        j = edges[e, 1]
        p, p_end = indptr[i], indptr[i + 1]
        q, q_end = indptr[j], indptr[j + 1]
        count = 0
        while p < p_end and q < q_end:
            if nbr[p] < nbr[q]:
                p += 1
            elif nbr[p] > nbr[q]:
                q += 1
            else:
                strength = min(weights[nbr_edge[p]], weights[nbr_edge[q]])
                if count < max_per_edge or strength > top_s[count - 1]:
                    # insertion into the descending top list
                    m = count if count < max_per_edge else max_per_edge - 1
                    while m > 0 and top_s[m - 1] < strength:
                        top_s[m] = top_s[m - 1]
                        top_k[m] = top_k[m - 1]
                        top_ik[m] = top_ik[m - 1]
                        top_jk[m] = top_jk[m - 1]
                        m -= 1
                    top_s[m] = strength
                    top_k[m] = nbr[p]
                    top_ik[m] = nbr_edge[p]
                    top_jk[m] = nbr_edge[q]
                    if count < max_per_edge:
                        count += 1
                p += 1
                q += 1
        for t in range(count):
            k = top_k[t]
            # sort (i, j, k) with i < j and map the three edges onto ab, bc, ac
            if k < i:  # k < i < j
                a, b, c, e_ab, e_bc, e_ac = k, i, j, top_ik[t], e, top_jk[t]
            elif k < j:  # i < k < j
                a, b, c, e_ab, e_bc, e_ac = i, k, j, top_ik[t], top_jk[t], e
            else:  # i < j < k
                a, b, c, e_ab, e_bc, e_ac = i, j, k, e, top_jk[t], top_ik[t]
            out[pos, 0] = a
            out[pos, 1] = b
            out[pos, 2] = c
            out[pos, 3] = e_ab
            out[pos, 4] = e_bc
            out[pos, 5] = e_ac
            pos += 1
    return pos


def view_graph_triangles(edges: np.ndarray, weights: np.ndarray | None = None,
                         max_per_edge: int = 15) -> tuple[np.ndarray, np.ndarray]:
    """The triangles (3-cycles) of an undirected view graph, bounded per edge.

    Each edge keeps at most ``max_per_edge`` triangles, through the third views k of largest
    ``min(weights[ik], weights[jk])``; the result is the union over edges (so an edge may lie in more
    triangles, selected by its neighbours), without duplicates. Work is O(sum of squared degrees) for
    the merge and O(M max_per_edge) for the output.

    Args:
        edges: (M, 2) int vertex indices in [0, N), each row i < j, no duplicate rows.
        weights: (M,) edge strengths (e.g. inlier counts); default all ones.
        max_per_edge: the per-edge bound K.
    Returns:
        (T, 3) int64 vertices (a, b, c), a < b < c, rows sorted; (T, 3) int64 edge indices of (a, b),
        (b, c), (a, c).
    """
    edges = np.ascontiguousarray(edges, dtype=np.int64)
    if edges.ndim != 2 or edges.shape[1] != 2:
        raise ValueError(f"edges must have shape (M, 2), got {edges.shape}")
    num_edges = len(edges)
    w = np.ones(num_edges) if weights is None else np.ascontiguousarray(weights, dtype=np.float64)
    if w.shape != (num_edges,):
        raise ValueError(f"weights must have shape ({num_edges},), got {w.shape}")
    if num_edges and (np.any(edges[:, 0] >= edges[:, 1]) or edges.min() < 0):
        raise ValueError("edges must be rows (i, j) of non-negative vertex indices with i < j")
    empty = np.zeros((0, 3), dtype=np.int64)
    if num_edges < 3:
        return empty, empty.copy()
    num_vertices = int(edges.max()) + 1
    # CSR adjacency, neighbours sorted per vertex, with the edge index of each entry
    src = np.concatenate([edges[:, 0], edges[:, 1]])
    dst = np.concatenate([edges[:, 1], edges[:, 0]])
    eid = np.concatenate([np.arange(num_edges), np.arange(num_edges)])
    order = np.lexsort((dst, src))
    src, dst, eid = src[order], dst[order], eid[order]
    if np.any((src[1:] == src[:-1]) & (dst[1:] == dst[:-1])):
        raise ValueError("edges contain a duplicate pair")
    degree = np.bincount(src, minlength=num_vertices)
    indptr = np.zeros(num_vertices + 1, dtype=np.int64)
    np.cumsum(degree, out=indptr[1:])
    capacity = np.minimum(np.minimum(degree[edges[:, 0]], degree[edges[:, 1]]) - 1, max_per_edge)
    out = np.empty((int(np.maximum(capacity, 0).sum()), 6), dtype=np.int64)
    count = _triangles_kernel(indptr, np.ascontiguousarray(dst), np.ascontiguousarray(eid), edges, w,
                              int(max_per_edge), out)
    rows = out[:count]
    if count == 0:
        return empty, empty.copy()
    if num_vertices < 2_000_000:  # one int64 key per triangle: a sort of one array
        key = (rows[:, 0] * num_vertices + rows[:, 1]) * num_vertices + rows[:, 2]
        rows = rows[np.unique(key, return_index=True)[1]]
    else:
        rows = rows[np.lexsort((rows[:, 2], rows[:, 1], rows[:, 0]))]
        first = np.ones(len(rows), dtype=bool)
        first[1:] = np.any(rows[1:, :3] != rows[:-1, :3], axis=1)
        rows = rows[first]
    return rows[:, :3].copy(), rows[:, 3:].copy()


def cycle_errors_deg(rotations: np.ndarray, triangle_edges: np.ndarray) -> np.ndarray:
    """Rotation cycle error of each triangle: the angle of ``R_ac^T R_bc R_ab``, degrees.

    Args:
        rotations: (M, 3, 3) relative rotation of each edge (i, j), i < j, as ``cam_j_from_cam_i``.
        triangle_edges: (T, 3) edge indices of (a, b), (b, c), (a, c) with a < b < c
            (from :func:`view_graph_triangles`).
    Returns:
        (T,) angles in [0, 180] degrees (0 for a perfectly consistent triangle).
    """
    R = np.asarray(rotations, dtype=np.float64)
    tri = np.asarray(triangle_edges, dtype=np.int64)
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        raise ValueError(f"rotations must have shape (M, 3, 3), got {R.shape}")
    if tri.ndim != 2 or tri.shape[1] != 3:
        raise ValueError(f"triangle_edges must have shape (T, 3), got {tri.shape}")
    # trace(R_ac^T R_bc R_ab) = sum_ijk R_ac[i, k] R_bc[i, j] R_ab[j, k]
    trace = np.einsum("tik,tij,tjk->t", R[tri[:, 2]], R[tri[:, 1]], R[tri[:, 0]])
    return np.degrees(np.arccos(np.clip(0.5 * (trace - 1.0), -1.0, 1.0)))


# ------------------------------------------------------------------------------------------- the rule
def _canonical_edges(pairs: np.ndarray, rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Map image ids to dense vertex indices and orient every edge i < j (transposing its rotation).
    Returns (ids (N,), edges (M, 2), rotations (M, 3, 3))."""
    ids, inverse = np.unique(pairs, return_inverse=True)
    edges = inverse.reshape(pairs.shape).astype(np.int64)
    if np.any(edges[:, 0] == edges[:, 1]):
        bad = pairs[np.flatnonzero(edges[:, 0] == edges[:, 1])[0]]
        raise ValueError(f"pair ({bad[0]}, {bad[1]}) joins an image to itself")
    swap = edges[:, 0] > edges[:, 1]
    edges[swap] = edges[swap, ::-1]
    keys = edges[:, 0] * len(ids) + edges[:, 1]
    unique, counts = np.unique(keys, return_counts=True)
    if np.any(counts > 1):
        a, b = ids[list(divmod(int(unique[np.argmax(counts > 1)]), len(ids)))]
        raise ValueError(f"pair ({a}, {b}) is given twice (in one or both orders)")
    R = rotations.copy()
    R[swap] = np.swapaxes(R[swap], 1, 2)
    return ids, edges, R


def filter_cycle_consistency(pairs: np.ndarray, rotations: np.ndarray, weights: np.ndarray | None = None,
                             options: CycleConsistencyOptions | None = None) -> CycleConsistencyReport:
    """Remove the pairs whose relative rotation breaks the triangles it closes (see the module doc).

    Args:
        pairs: (M, 2) int image ids (id1, id2) of the pairs, any order, no pair twice (in either order).
        rotations: (M, 3, 3) relative rotation of each pair as ``cam2_from_cam1`` (x_2 = R x_1).
        weights: (M,) pair strengths, e.g. inlier counts (choose the third views of dense graphs and
            break ties: of two equally bad pairs the weaker goes first); default all ones.
        options: thresholds.
    Returns:
        The report; its pairs are tuples of the ids as given in ``pairs``.
    """
    options = options or CycleConsistencyOptions()
    pairs = np.asarray(pairs)
    if pairs.ndim != 2 or pairs.shape[1] != 2 or (pairs.size and not np.issubdtype(pairs.dtype, np.integer)):
        raise ValueError(f"pairs must be an (M, 2) integer array, got shape {pairs.shape} of {pairs.dtype}")
    pairs = pairs.astype(np.int64)
    num_pairs = len(pairs)
    R = np.asarray(rotations, dtype=np.float64)
    if R.shape != (num_pairs, 3, 3):
        raise ValueError(f"rotations must have shape ({num_pairs}, 3, 3), got {R.shape}")
    if not np.all(np.isfinite(R)):
        raise ValueError("rotations contain NaN or infinite values")
    w = np.ones(num_pairs) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != (num_pairs,):
        raise ValueError(f"weights must have shape ({num_pairs},), got {w.shape}")
    given = [(a, b) for a, b in pairs.tolist()]
    report = CycleConsistencyReport(options=options)
    if num_pairs == 0:
        return report
    ids, edges, R = _canonical_edges(pairs, R)
    tri_v, tri_e = view_graph_triangles(edges, w, options.max_triangles_per_pair)
    err = cycle_errors_deg(R, tri_e)
    consistent = err < options.max_cycle_error_deg
    report.num_triangles = len(tri_v)
    report.num_inconsistent_triangles = int(np.count_nonzero(~consistent))
    third = tri_v[:, [2, 0, 1]]  # the vertex opposite each edge slot (ab -> c, bc -> a, ac -> b)

    alive_t = np.ones(len(tri_v), dtype=bool)
    alive_e = np.ones(num_pairs, dtype=bool)
    removed_rows: list[tuple[int, int, float, int, int, int, int]] = []
    for round_ in range(num_pairs):
        te, cons = tri_e[alive_t], consistent[alive_t]
        n, c, s = _support_counts(te, cons, num_pairs, options.min_support, options.max_inconsistent_fraction)
        b = n - c
        cand = alive_e & (n > 0) & (b > options.max_inconsistent_fraction * n) & (s >= 1)
        if not cand.any():
            break
        # worst first: witnessed fraction, inconsistent fraction, witnessed count, weaker pair, index
        with np.errstate(invalid="ignore", divide="ignore"):
            frac_s, frac_b = s / n, b / n
        rank = np.empty(num_pairs, dtype=np.int64)
        rank[np.lexsort((np.arange(num_pairs), w, -s, -frac_b, -frac_s))[::-1]] = np.arange(num_pairs)
        cand_rank = np.where(cand, rank, -1)
        tri_max = cand_rank[te].max(axis=1)
        edge_max = np.full(num_pairs, -1, dtype=np.int64)
        np.maximum.at(edge_max, te.ravel(), np.repeat(tri_max, 3))
        remove = cand & (edge_max == cand_rank)
        removed_rows += _explain(remove, te, cons, err[alive_t], third[alive_t], n, c, s, options, round_)
        alive_e &= ~remove
        alive_t &= ~remove[tri_e].any(axis=1)

    for e, k, cycle_error, num_t, num_c, num_s, round_ in removed_rows:
        report.removed[given[e]] = RemovedPair(given[e], int(ids[k]), cycle_error, num_t, num_c, num_s, round_)
    n, c, _ = _support_counts(tri_e[alive_t], consistent[alive_t], num_pairs, options.min_support,
                              options.max_inconsistent_fraction)
    kept = np.flatnonzero(alive_e).tolist()
    report.kept = [given[e] for e in kept]
    report.support = {given[e]: (ce, ne) for e, ce, ne in zip(kept, c[kept].tolist(), n[kept].tolist(), strict=True)}
    left = np.flatnonzero(alive_t & ~consistent)
    for t in left[np.argsort(-err[left], kind="stable")]:
        report.unresolved.append(BrokenCycle(tuple(int(ids[v]) for v in tri_v[t]), float(err[t])))
    return report


def _support_counts(te: np.ndarray, cons: np.ndarray, num_edges: int, min_support: int,
                    max_inconsistent_fraction: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per edge: triangles n, consistent triangles c, and witnessed inconsistent triangles s (whose two
    other edges have at least ``min_support`` consistent triangles). te: (T, 3); cons: (T,)."""
    flat = te.ravel()
    n = np.bincount(flat, minlength=num_edges)
    c = np.bincount(flat, weights=np.repeat(cons, 3).astype(np.float64), minlength=num_edges).astype(np.int64)
    witnessed = _witnessed(te, cons, n, c, min_support, max_inconsistent_fraction)
    s = np.bincount(flat, weights=witnessed.ravel().astype(np.float64), minlength=num_edges).astype(np.int64)
    return n, c, s


def _witnessed(te: np.ndarray, cons: np.ndarray, n: np.ndarray, c: np.ndarray, min_support: int,
               max_inconsistent_fraction: float) -> np.ndarray:
    """(T, 3) bool: slot (t, s) is an inconsistent triangle whose two other edges are supported: each
    has at least ``min_support`` consistent triangles and is not mostly inconsistent itself."""
    ok = (c >= min_support) & (n - c <= max_inconsistent_fraction * n)
    supported = ok[te]
    return supported[:, [1, 2, 0]] & supported[:, [2, 0, 1]] & ~cons[:, None]


def _explain(remove: np.ndarray, te: np.ndarray, cons: np.ndarray, err: np.ndarray, third: np.ndarray,
             n: np.ndarray, c: np.ndarray, s: np.ndarray, options: CycleConsistencyOptions,
             round_: int) -> list[tuple]:
    """For each removed edge, the witnessed broken triangle whose other two edges are best supported
    (then the largest error): rows (edge, third vertex, error, n, c, s, round)."""
    witnessed = _witnessed(te, cons, n, c, options.min_support, options.max_inconsistent_fraction) & remove[te]
    t_idx, slot = np.nonzero(witnessed)
    if t_idx.size == 0:
        return []
    edge = te[t_idx, slot]
    other_support = np.minimum(c[te[t_idx, (slot + 1) % 3]], c[te[t_idx, (slot + 2) % 3]])
    order = np.lexsort((-err[t_idx], -other_support, edge))
    edge, t_idx, slot = edge[order], t_idx[order], slot[order]
    first = np.ones(len(edge), dtype=bool)
    first[1:] = edge[1:] != edge[:-1]
    return [(int(e), int(third[t, k]), float(err[t]), int(n[e]), int(c[e]), int(s[e]), round_)
            for e, t, k in zip(edge[first], t_idx[first], slot[first], strict=True)]


def check_cycle_consistency(geometries: Mapping[Pair, TwoViewGeometry],
                            options: CycleConsistencyOptions | None = None) -> CycleConsistencyReport:
    """Check the relative rotations of verified pairs against the triangles they close.

    Pairs with inliers and a ``cam2_from_cam1`` whose configuration is in ``options.rotation_configs``
    are checked with :func:`filter_cycle_consistency` (weights: inlier counts); the others are passed
    through unchecked (listed in ``unchecked`` and ``kept``).

    Args:
        geometries: (id1, id2) -> verified two-view geometry, ``cam2_from_cam1`` mapping image id1's
            camera frame to id2's.
        options: thresholds.
    Returns:
        The report; ``report.filter(geometries)`` gives the pairs without the removed ones.
    """
    options = options or CycleConsistencyOptions()
    checked: list[Pair] = []
    unchecked: list[Pair] = []
    for pair, g in geometries.items():
        usable = g.cam2_from_cam1 is not None and g.num_inliers > 0 and g.config in options.rotation_configs
        (checked if usable else unchecked).append((int(pair[0]), int(pair[1])))
    rotations = np.array([geometries[p].cam2_from_cam1.rotation for p in checked]).reshape(-1, 3, 3)
    weights = np.array([geometries[p].num_inliers for p in checked], dtype=np.float64)
    report = filter_cycle_consistency(np.array(checked, dtype=np.int64).reshape(-1, 2), rotations, weights,
                                      options)
    report.unchecked = unchecked
    report.kept = report.kept + unchecked
    return report

