"""View-graph cleaning by triplet rotation consistency (issue 18): seeded rings of views with known
rotations, 0.5 degree noise on every relative rotation, and wrong pairs of known identity."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import rotmat_from_quat, so3_exp
from photogram.scene.synthetic import look_at
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry
from photogram.sfm.view_graph import (
    CycleConsistencyOptions,
    check_cycle_consistency,
    cycle_errors_deg,
    filter_cycle_consistency,
    view_graph_triangles,
)

FLIP_Y = so3_exp(np.array([0.0, np.pi, 0.0]))  # 180 degrees about the world vertical (y)


def ring(num_views: int, hops: int, rng: np.random.Generator, noise_deg: float = 0.5):
    """Cameras on a circle looking at its centre (cam_from_world rotations, slightly jittered); pairs
    (i, i + h mod N) for h = 1..hops; relative rotations cam2_from_cam1 with ``noise_deg`` noise.
    Returns (rotations (N, 3, 3), pairs (M, 2), relative rotations (M, 3, 3))."""
    angles = 2 * np.pi * np.arange(num_views) / num_views
    rotations = np.array([look_at(np.array([4 * np.sin(a), 0.3 * np.cos(3 * a), -4 * np.cos(a)]), np.zeros(3)).rotation
                          for a in angles]) @ so3_exp(rng.normal(0.0, 0.05, (num_views, 3)))
    pairs = np.array([(i, (i + h) % num_views) for i in range(num_views) for h in range(1, hops + 1)])
    relative = rotations[pairs[:, 1]] @ np.swapaxes(rotations[pairs[:, 0]], 1, 2)
    axes = rng.normal(size=(len(pairs), 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    noise = so3_exp(axes * np.radians(rng.normal(0.0, noise_deg, (len(pairs), 1))))
    return rotations, pairs, noise @ relative


def random_rotations(rng: np.random.Generator, count: int) -> np.ndarray:
    q = rng.normal(size=(count, 4))
    return rotmat_from_quat(q / np.linalg.norm(q, axis=1, keepdims=True))


def as_set(pairs) -> set[tuple[int, int]]:
    return {(int(a), int(b)) for a, b in pairs}


def test_correct_graph_keeps_every_pair():
    rng = np.random.default_rng(0)
    _, pairs, relative = ring(20, 3, rng)
    report = filter_cycle_consistency(pairs, relative, rng.integers(50, 500, len(pairs)))
    assert not report.removed and not report.unresolved
    assert as_set(report.kept) == as_set(pairs)
    assert report.num_triangles == 60 and report.num_inconsistent_triangles == 0
    assert all(c == n and n >= 2 for c, n in report.support.values())


def test_doppelganger_pair_is_removed_and_its_neighbours_kept():
    rng = np.random.default_rng(1)
    rotations, pairs, relative = ring(20, 3, rng)
    bad = 25  # pair (8, 10)
    a, b = pairs[bad]
    relative[bad] = rotations[b] @ FLIP_Y @ rotations[a].T  # symmetric structure: the mirrored view
    report = filter_cycle_consistency(pairs, relative)
    assert set(report.removed) == {(int(a), int(b))}
    assert as_set(report.kept) == as_set(pairs) - {(int(a), int(b))}
    why = report.removed[(int(a), int(b))]
    assert why.cycle_error_deg > 170 and why.third_image in {7, 9, 11, 12}
    assert why.num_consistent == 0 and why.num_triangles == 3
    assert not report.unresolved  # its broken triangles went with it
    lines = report.lines()
    assert "1 pairs removed" in lines[0] and f"removed pair ({a}, {b}): broke cycle {a}-{b}-" in lines[1]


@pytest.mark.parametrize("seed", range(5))
def test_ten_percent_wrong_pairs_all_removed_and_no_good_pair_lost(seed):
    rng = np.random.default_rng(seed)
    _, pairs, relative = ring(20, 5, rng)  # each view overlaps its ten nearest ones
    bad = rng.choice(len(pairs), len(pairs) // 10, replace=False)
    relative[bad] = random_rotations(rng, len(bad))
    report = filter_cycle_consistency(pairs, relative, rng.integers(50, 500, len(pairs)))
    assert set(report.removed) == as_set(pairs[bad])
    assert as_set(report.kept) == as_set(pairs) - as_set(pairs[bad])
    assert all(r.cycle_error_deg > report.options.max_cycle_error_deg for r in report.removed.values())


def test_several_separate_doppelgangers_removed():
    rng = np.random.default_rng(2)
    rotations, pairs, relative = ring(30, 4, rng)
    bad = np.array([k for k, (a, b) in enumerate(pairs) if (a, b) in {(0, 2), (10, 13), (20, 21)}])
    relative[bad] = rotations[pairs[bad, 1]] @ FLIP_Y @ np.swapaxes(rotations[pairs[bad, 0]], 1, 2)
    report = filter_cycle_consistency(pairs, relative)
    assert set(report.removed) == as_set(pairs[bad])


def test_pair_in_no_triangle_is_kept_even_when_wrong():
    rng = np.random.default_rng(3)
    _, pairs, relative = ring(12, 2, rng)
    pairs = np.vstack([pairs, [[5, 99]]])  # image 99 is seen only with image 5: no cycle, no evidence
    relative = np.concatenate([relative, random_rotations(rng, 1)])
    report = filter_cycle_consistency(pairs, relative)
    assert not report.removed and (5, 99) in report.kept and report.support[(5, 99)] == (0, 0)


def test_isolated_broken_triangle_is_unresolved_not_guessed():
    rng = np.random.default_rng(4)
    pairs = np.array([[1, 2], [2, 3], [1, 3]])
    relative = random_rotations(rng, 3)
    report = filter_cycle_consistency(pairs, relative)
    assert not report.removed and len(report.kept) == 3
    assert len(report.unresolved) == 1 and report.unresolved[0].images == (1, 2, 3)
    assert "unresolved cycle 1-2-3" in report.lines()[-1]


def test_triangles_match_brute_force_and_respect_the_bound():
    rng = np.random.default_rng(5)
    num_views = 25
    all_pairs = np.array(list(itertools.combinations(range(num_views), 2)))
    edges = all_pairs[rng.random(len(all_pairs)) < 0.4]
    weights = rng.integers(10, 1000, len(edges)).astype(float)
    vertices, tri_edges = view_graph_triangles(edges, weights, max_per_edge=num_views)
    edge_set = as_set(edges)
    truth = [t for t in itertools.combinations(range(num_views), 3)
             if {(t[0], t[1]), (t[1], t[2]), (t[0], t[2])} <= edge_set]
    assert [tuple(v) for v in vertices] == truth
    np.testing.assert_array_equal(edges[tri_edges[:, 0]], vertices[:, [0, 1]])
    np.testing.assert_array_equal(edges[tri_edges[:, 1]], vertices[:, [1, 2]])
    np.testing.assert_array_equal(edges[tri_edges[:, 2]], vertices[:, [0, 2]])
    # bounded: every edge keeps min(K, its triangles) of its own, the union is at most K per edge
    k = 3
    bounded, bounded_edges = view_graph_triangles(edges, weights, max_per_edge=k)
    assert len(bounded) <= k * len(edges) and set(map(tuple, bounded)) <= set(truth)
    per_edge_all = np.bincount(tri_edges.ravel(), minlength=len(edges))
    per_edge = np.bincount(bounded_edges.ravel(), minlength=len(edges))
    assert np.all(per_edge >= np.minimum(per_edge_all, k))


def test_cycle_error_is_the_composed_angle():
    rng = np.random.default_rng(6)
    world = random_rotations(rng, 3)  # cam_from_world of views 0, 1, 2
    edges = np.array([[0, 1], [1, 2], [0, 2]])
    relative = world[edges[:, 1]] @ np.swapaxes(world[edges[:, 0]], 1, 2)
    assert cycle_errors_deg(relative, np.array([[0, 1, 2]]))[0] < 1e-6
    relative[1] = so3_exp(np.array([0.0, 0.0, np.radians(7.0)])) @ relative[1]
    np.testing.assert_allclose(cycle_errors_deg(relative, np.array([[0, 1, 2]])), [7.0], atol=1e-9)


def test_two_view_geometries_any_orientation_and_unchecked_pairs():
    rng = np.random.default_rng(7)
    rotations, pairs, relative = ring(16, 3, rng)
    ids = np.arange(16) * 10 + 3  # database-like image ids
    geometries: dict[tuple[int, int], TwoViewGeometry] = {}
    for k, ((i, j), R) in enumerate(zip(pairs, relative, strict=True)):
        key, R = ((int(ids[i]), int(ids[j])), R) if k % 2 else ((int(ids[j]), int(ids[i])), R.T)
        geometries[key] = TwoViewGeometry(config=TwoViewConfiguration.CALIBRATED,
                                          inlier_matches=np.zeros((100 + k, 2), dtype=np.int64),
                                          cam2_from_cam1=Rigid3(R, np.array([1.0, 0.0, 0.0])))
    bad_key = next(iter(geometries))
    g = geometries[bad_key]
    a, b = bad_key
    wrong = rotations[(b - 3) // 10] @ FLIP_Y @ rotations[(a - 3) // 10].T
    geometries[bad_key] = TwoViewGeometry(config=g.config, inlier_matches=g.inlier_matches,
                                          cam2_from_cam1=Rigid3(wrong, g.cam2_from_cam1.translation))
    geometries[(3, 1000)] = TwoViewGeometry(config=TwoViewConfiguration.UNCALIBRATED,
                                            inlier_matches=np.zeros((50, 2), dtype=np.int64))
    report = check_cycle_consistency(geometries)
    assert set(report.removed) == {bad_key}
    assert report.unchecked == [(3, 1000)] and (3, 1000) in report.kept
    assert set(report.filter(geometries)) == set(geometries) - {bad_key}
    assert len(report.kept) == len(geometries) - 1


def test_bad_input_is_refused_clearly():
    R = np.repeat(np.eye(3)[None], 2, axis=0)
    with pytest.raises(ValueError, match="itself"):
        filter_cycle_consistency(np.array([[1, 1], [1, 2]]), R)
    with pytest.raises(ValueError, match="given twice"):
        filter_cycle_consistency(np.array([[1, 2], [2, 1], [2, 3]]), np.repeat(np.eye(3)[None], 3, axis=0))
    with pytest.raises(ValueError, match="rotations must have shape"):
        filter_cycle_consistency(np.array([[1, 2], [2, 3]]), np.eye(3))
    with pytest.raises(ValueError, match="max_cycle_error_deg"):
        CycleConsistencyOptions(max_cycle_error_deg=0.0)
    empty = filter_cycle_consistency(np.zeros((0, 2), dtype=np.int64), np.zeros((0, 3, 3)))
    assert not empty.kept and not empty.removed and "0 pairs removed" in empty.summary()
