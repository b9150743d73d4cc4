"""The approximate searches of match_descriptors (FLANN kd-trees, IVF over k-means cells), the two-way
ratio test, the per-image index cache of the matching workers and the option checks."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.config import MatchConfig
from photogram.features.matching import (
    FlannIndex,
    IndexCache,
    IvfIndex,
    MatchingOptions,
    build_index,
    match_descriptors,
)
from photogram.io.colmap_db import ColmapDatabase


def _reference(d1, d2, ratio=0.8, mutual=True, max_distance=0.7, both_ways=False):
    """Brute-force definition: forward ratio test + distance limit, mutual nearest (first index wins a
    tie), and with ``both_ways`` the ratio test of each matched column over the rows."""
    dist = np.linalg.norm(d1[:, None, :].astype(np.float64) - d2[None, :, :], axis=2)
    order = np.argsort(dist, axis=1, kind="stable")
    rows = np.arange(len(d1))
    best, second = dist[rows, order[:, 0]], dist[rows, order[:, 1]]
    keep = (best < ratio * second) & (best <= max_distance)
    i1, i2 = np.flatnonzero(keep), order[keep, 0]
    back = np.argsort(dist, axis=0, kind="stable")
    if mutual:
        ok = back[0, i2] == i1
        i1, i2 = i1[ok], i2[ok]
    if both_ways:
        ok = dist[back[0, i2], i2] < ratio * dist[back[1, i2], i2]
        i1, i2 = i1[ok], i2[ok]
    return np.column_stack([i1, i2])


def _separated(seed=0, n2=700, true=300, junk=200, noise=0.02):
    """d2: random unit rows; d1: noisy copies of ``true`` rows of d2, then unrelated rows."""
    rng = np.random.default_rng(seed)
    d2 = rng.random((n2, 128)).astype(np.float32)
    d2 /= np.linalg.norm(d2, axis=1, keepdims=True)
    src = rng.choice(n2, true, replace=False)
    d1 = np.vstack([d2[src] + rng.normal(scale=noise, size=(true, 128)), rng.random((junk, 128))]).astype(np.float32)
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)
    return d1, d2, src


@pytest.mark.parametrize("search", ["kdtree", "ivf"])
@pytest.mark.parametrize("mutual", [True, False])
@pytest.mark.parametrize("both_ways", [False, True])
def test_approximate_search_finds_the_exact_matches_on_well_separated_descriptors(search: str, mutual: bool,
                                                                                  both_ways: bool) -> None:
    d1, d2, src = _separated()
    exact = MatchingOptions(mutual=mutual, ratio_both_ways=both_ways)
    approximate = MatchingOptions(mutual=mutual, ratio_both_ways=both_ways, search=search)
    ref = _reference(d1, d2, mutual=mutual, both_ways=both_ways)
    assert np.array_equal(match_descriptors(d1, d2, exact, chunk=128, col_chunk=300), ref)
    ours = match_descriptors(d1, d2, approximate)
    assert ours.dtype == np.int64 and ours.shape[1] == 2
    assert np.array_equal(ours, ref)
    assert np.count_nonzero(ours[:, 0] < 300) > 280
    assert np.all(ours[:, 1][ours[:, 0] < 300] == src[ours[:, 0][ours[:, 0] < 300]])


def _semantics_case():
    """Small hand-made sets (distances 1 to 10; max_distance off) whose every row tests one rule:

    row 0 → col 0: clear match (kept by all);
    row 1: equidistant from cols 1 and 2 (fails the ratio test);
    rows 2, 3 → col 3: both pass the forward ratio test, row 2 is closer (mutual keeps row 2 only);
    row 4 → col 4: forward passes, but col 4 has rows 4 and 5 almost equally near (two-way drops it);
    row 5: its nearest is col 4 too (the forward ratio test passes), row 4 is nearer col 4.
    """
    e = np.eye(8, dtype=np.float32) * 10.0
    d2 = np.stack([e[0], e[1], e[2], e[3], e[4], e[6], e[7]])
    d1 = np.stack([
        e[0] + 0.1 * e[5],
        0.5 * (e[1] + e[2]),
        e[3] + 0.5 * e[5],
        e[3] + 1.0 * e[5],
        e[4] + 1.0 * e[5],
        e[4] + 1.1 * e[5],
    ]).astype(np.float32)
    return d1, d2


@pytest.mark.parametrize("search", ["exact", "kdtree", "ivf"])
def test_ratio_mutual_and_two_way_semantics(search: str) -> None:
    d1, d2 = _semantics_case()

    def run(**kw):
        return [tuple(m) for m in match_descriptors(d1, d2, MatchingOptions(search=search, max_distance=np.inf, **kw))]

    assert run(mutual=False) == [(0, 0), (2, 3), (3, 3), (4, 4), (5, 4)]
    assert run() == [(0, 0), (2, 3), (4, 4)]
    assert run(ratio_both_ways=True) == [(0, 0), (2, 3)]
    assert run(mutual=False, ratio_both_ways=True) == [(0, 0), (2, 3), (3, 3)]  # col 3: rows 2, 3 at 5, 10
    for kw in ({"mutual": False}, {}, {"ratio_both_ways": True}, {"mutual": False, "ratio_both_ways": True}):
        ref = _reference(d1, d2, max_distance=np.inf, mutual=kw.get("mutual", True),
                         both_ways=kw.get("ratio_both_ways", False))
        assert run(**kw) == [tuple(m) for m in ref]
    # the distance limit applies to the nearest neighbour's distance, in both searches
    assert [tuple(m) for m in match_descriptors(d1, d2, MatchingOptions(search=search, max_distance=1.5))] == [(0, 0)]


def test_exact_ties_go_to_the_first_index_in_both_searches() -> None:
    rng = np.random.default_rng(3)
    d2 = rng.random((50, 16)).astype(np.float32)
    d2[7] = d2[3]  # a repeated descriptor: its second-nearest distance is its nearest: no match
    d1 = (d2[[3, 10, 20]] + 1e-3).astype(np.float32)
    for search in ("exact", "kdtree", "ivf"):
        ours = match_descriptors(d1, d2, MatchingOptions(search=search, max_distance=np.inf))
        assert [tuple(m) for m in ours] == [(1, 10), (2, 20)]
    # repeated rows of d1: the column's nearest is the first of them (mutual keeps (0, 3) only)
    d1 = np.vstack([d2[[3]], d2[[3]]]).astype(np.float32) + 1e-3
    d2 = np.delete(d2, 7, axis=0)
    for search in ("exact", "kdtree", "ivf"):
        ours = match_descriptors(d1, d2, MatchingOptions(search=search, max_distance=np.inf))
        assert [tuple(m) for m in ours] == [(0, 3)]


def test_kdtree_uses_given_indices_and_is_deterministic() -> None:
    d1, d2, _ = _separated(seed=1, n2=400, true=150, junk=50, noise=0.1)
    options = MatchingOptions(search="kdtree", kdtree_checks=16)  # few checks: approximate answers
    first = match_descriptors(d1, d2, options)
    FlannIndex(np.random.default_rng(5).random((300, 128)))  # another index in between: same trees again
    index1, index2 = FlannIndex(d1), FlannIndex(d2)
    assert np.array_equal(match_descriptors(d1, d2, options, index1=index1, index2=index2), first)
    assert np.array_equal(index2.knn(d1, 2, 16), FlannIndex(d2).knn(d1, 2, 16))
    # k larger than the data: -1 fills the missing neighbours
    small = FlannIndex(d2[:1])
    assert np.array_equal(small.knn(d1[:2], 2, 16), [[0, -1], [0, -1]])


def test_ivf_index_cells_and_probes() -> None:
    rng = np.random.default_rng(6)
    d = rng.random((900, 32)).astype(np.float32)
    index = IvfIndex(d, lists=4.0, iterations=5)
    assert len(index.centres) == int(4 * np.sqrt(900)) and index.offsets[-1] == 900
    assert sorted(index.ids) == list(range(900))  # every descriptor in exactly one cell
    np.testing.assert_array_equal(index.data, d[index.ids])
    # probing every cell is an exact search; each descriptor finds itself first
    everything = index.knn2(d[:50], probes=len(index.centres))
    np.testing.assert_array_equal(everything[:, 0], np.arange(50))
    dist = np.linalg.norm(d[:50, None, :] - d[None, :, :], axis=2)
    dist[np.arange(50), np.arange(50)] = np.inf
    np.testing.assert_array_equal(everything[:, 1], np.argmin(dist, axis=1))
    # its own cell holds each descriptor: found with one probe too; the index is deterministic
    np.testing.assert_array_equal(index.knn2(d[:50], probes=1)[:, 0], np.arange(50))
    again = IvfIndex(d, lists=4.0, iterations=5)
    np.testing.assert_array_equal(again.ids, index.ids)
    # small sets: one cell (an exact search)
    assert len(IvfIndex(d[:100]).centres) == 1


@pytest.mark.parametrize("search", ["kdtree", "ivf"])
def test_index_cache_builds_one_index_per_image_and_stays_bounded(search: str) -> None:
    rng = np.random.default_rng(2)
    descriptors = {k: rng.random((60, 32)).astype(np.float32) for k in range(5)}
    cache = IndexCache(max_size=3)
    options = MatchingOptions(search=search)
    first = cache.get(0, descriptors[0], options)
    assert isinstance(first, FlannIndex if search == "kdtree" else IvfIndex)
    assert cache.get(0, descriptors[0], options) is first and cache.builds == 1
    for k in range(1, 5):
        cache.get(k, descriptors[k], options)
    assert cache.builds == 5 and len(cache) <= 3
    # other index options: built again
    other = MatchingOptions(search=search, kdtree_trees=2, ivf_iterations=1)
    assert cache.get(4, descriptors[4], other) is not cache.get(4, descriptors[4], options)
    with pytest.raises(ValueError, match="no index"):
        build_index(descriptors[0], MatchingOptions())


@pytest.mark.parametrize("search", ["kdtree", "ivf"])
def test_matching_workers_build_each_image_index_once(tmp_path, search: str) -> None:
    from photogram.features import pair_matching

    rng = np.random.default_rng(4)
    path = tmp_path / "database.db"
    base = rng.random((200, 128)).astype(np.float32)
    with ColmapDatabase(path) as db:
        cam = db.add_camera(Camera("PINHOLE", 640, 480, [500.0, 500.0, 320.0, 240.0]))
        for k in range(4):
            image = db.add_image(f"im{k}.png", cam)
            db.add_keypoints(image, rng.uniform(0, 400, (200, 4)))
            d = base + rng.normal(scale=0.01, size=base.shape)
            db.add_descriptors(image, (0.45 * d / d.max()).astype(np.float32))
        cameras, ids = db.cameras(), sorted(db.image_ids())
    config = MatchConfig(matching=MatchingOptions(search=search), num_workers=1)
    pair_matching.worker_init(str(path), config)
    try:
        pairs = [(a, b) for i, a in enumerate(ids) for b in ids[i + 1:]]
        for pair in pairs:
            _, matches, _ = pair_matching.match_and_verify(pair, (cameras[1], cameras[1]))
            assert len(matches) > 100
        assert pair_matching._WORKER["indices"].builds == len(ids)
        # the exact search builds none
        pair_matching.worker_init(str(path), MatchConfig(matching=MatchingOptions(search="exact"), num_workers=1))
        pair_matching.match_and_verify(pairs[0], (cameras[1], cameras[1]))
        assert pair_matching._WORKER["indices"].builds == 0
    finally:
        pair_matching._WORKER["db"].close()
        pair_matching._WORKER.clear()


def test_matching_options_are_checked() -> None:
    with pytest.raises(ValueError, match="'exact', 'kdtree', 'ivf'"):
        MatchingOptions(search="flann")
    with pytest.raises(ValueError, match="ivf_probes"):
        MatchingOptions(search="ivf", ivf_probes=0)
    with pytest.raises(ValueError, match="kdtree_checks"):
        MatchingOptions(search="kdtree", kdtree_checks=0)
    with pytest.raises(ValueError, match="ratio"):
        MatchingOptions(ratio=0.0)
    with pytest.raises(ValueError, match="max_distance"):
        MatchingOptions(max_distance=0.0)
    assert MatchingOptions().search == "exact" and not MatchingOptions().ratio_both_ways
