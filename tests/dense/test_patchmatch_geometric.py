"""PatchMatch's geometric consistency (issue 22; Schönberger et al. 2016 §4.3, COLMAP's geom_consistency):
the forward-backward error, the geometric round against the photometric one on the rendered room with
true depth, determinism, bad input, and the dense stage's resumable two rounds."""

from __future__ import annotations

import dataclasses
import json
import logging

import numba
import numpy as np
import pytest
from tests.dense.conftest import make_dense_scene

from photogram.dense.neighbours import NeighbourOptions, select_neighbours
from photogram.dense.patchmatch import PatchMatchOptions, forward_backward_error, patchmatch_depth

WIDTH, HEIGHT = 160, 120


def _arguments(scene, ref, sources):
    truth = scene.depths[ref]
    depth_range = (0.8 * np.nanmin(truth), 1.2 * np.nanmax(truth))
    return (scene.images[ref], scene.camera, scene.poses[ref], [scene.images[s] for s in sources],
            [scene.camera] * len(sources), [scene.poses[s] for s in sources], depth_range)


def _scores(maps: dict, scene) -> tuple[float, float, float]:
    """(median relative depth error, share of the true pixels within 1 %, valid share) pooled over ``maps``."""
    rel, total, valid = [], 0, 0
    for iid, dm in maps.items():
        truth = scene.depths[iid]
        ok = np.isfinite(dm.depth) & np.isfinite(truth)
        rel.append(np.abs(dm.depth[ok] - truth[ok]) / truth[ok])
        total += int(np.isfinite(truth).sum())
        valid += int(ok.sum())
    rel = np.concatenate(rel)
    return float(np.median(rel)), float(np.sum(rel < 0.01) / total), valid / total


def test_forward_backward_error_vanishes_on_the_true_surface(tmp_path) -> None:
    scene = make_dense_scene(tmp_path / "s", num_views=3, width=WIDTH, height=HEIGHT, num_points=300)
    cam, poses, truth = scene.camera, scene.poses, scene.depths
    true = forward_backward_error(truth[2], cam, poses[2], truth[1], cam, poses[1])
    wrong = forward_backward_error(1.2 * truth[2], cam, poses[2], truth[1], cam, poses[1])
    assert true.shape == (HEIGHT, WIDTH) and np.array_equal(np.isnan(true), ~np.isfinite(truth[2]))
    assert np.nanmin(true) >= 0 and np.nanmax(true) <= 3.0 and np.nanmax(wrong) <= 3.0
    print(f"\n  forward-backward error: true depth median {np.nanmedian(true):.4f} px, 20 % too far "
          f"{np.nanmedian(wrong):.3f} px")
    # nearest-pixel reads of a slanted surface: a few hundredths of a pixel; the rest is occlusion and
    # points outside the source (max cost)
    assert np.nanmedian(true) < 0.1 and np.nanmean(true < 0.25) > 0.75
    assert np.nanmedian(wrong) > 1.0 and np.nanmedian(wrong) > 20 * np.nanmedian(true)
    # an invalid source map costs the maximum everywhere; the truncation is the given one
    nothing = forward_backward_error(truth[2], cam, poses[2], np.full_like(truth[1], np.nan), cam, poses[1])
    assert np.all(nothing[np.isfinite(truth[2])] == 3.0)
    capped = forward_backward_error(1.2 * truth[2], cam, poses[2], truth[1], cam, poses[1], max_cost=0.5)
    assert np.nanmax(capped) == 0.5
    with pytest.raises(ValueError, match="source depth map 0 has shape"):
        forward_backward_error(truth[2], cam, poses[2], truth[1][:-1], cam, poses[1])


@pytest.fixture(scope="module")
def rounds(tmp_path_factory):
    """The room at 160 x 120, 5 views: photometric maps of all, geometric maps of views 2-4 from them,
    the same iterations without the geometric term (λ = 0), and from the true source depths."""
    scene = make_dense_scene(tmp_path_factory.mktemp("pm-geo"), num_views=5, width=WIDTH, height=HEIGHT,
                             num_points=1500)
    ids = sorted(scene.poses)
    sources = {i: [j for j in ids if j != i] for i in ids}
    options = PatchMatchOptions(coarse_iterations=3)
    photometric = {i: patchmatch_depth(*_arguments(scene, i, sources[i]), options=options) for i in ids}
    refs = [2, 3, 4]

    def geometric(opts, true_sources=False):
        return {i: patchmatch_depth(*_arguments(scene, i, sources[i]), options=opts, initial=photometric[i],
                                    source_depths=[scene.depths[s].astype(np.float32) if true_sources
                                                   else photometric[s].depth for s in sources[i]]) for i in refs}

    return (scene, {i: photometric[i] for i in refs}, geometric(options),
            geometric(dataclasses.replace(options, geom_consistency_regularizer=0.0)), geometric(options, True))


def test_geometric_consistency_makes_the_depth_maps_more_accurate(rounds) -> None:
    scene, photometric, geometric, no_term, from_truth = rounds
    med_p, within_p, valid_p = _scores(photometric, scene)
    med_g, within_g, valid_g = _scores(geometric, scene)
    med_0, within_0, _ = _scores(no_term, scene)
    med_t, within_t, _ = _scores(from_truth, scene)
    print(f"\n  room {WIDTH}x{HEIGHT}, views 2-4: median relative error / within 1 % / valid: photometric "
          f"{100 * med_p:.3f} % / {100 * within_p:.1f} % / {100 * valid_p:.1f} %, geometric {100 * med_g:.3f} % / "
          f"{100 * within_g:.1f} % / {100 * valid_g:.1f} %; λ = 0: {100 * med_0:.3f} % / {100 * within_0:.1f} %; "
          f"true sources: {100 * med_t:.3f} % / {100 * within_t:.1f} %")
    # measured: 0.56 % / 65.5 % / 94.5 % -> 0.43 % / 73.8 % / 94.2 %
    assert med_g <= med_p and within_g >= within_p + 0.04 and valid_g >= valid_p - 0.02
    # the gain is the geometric term's, not the two more iterations' (λ = 0 measured 0.57 % / 65.3 %)
    assert within_g >= within_0 + 0.04 and med_g < med_0
    # consistent source maps pull the reference onto them (measured 0.12 % / 90.9 %)
    assert med_t < 0.5 * med_p and within_t > within_g + 0.1
    for dm in geometric.values():  # the maps keep DepthMap's conventions; confidence = photometric NCC
        valid = np.isfinite(dm.depth)
        assert np.array_equal(valid, np.isfinite(dm.confidence))
        assert np.array_equal(valid, np.isfinite(dm.normal).all(2))
        assert np.all(dm.confidence[valid] >= PatchMatchOptions().min_ncc) and np.all(dm.confidence[valid] <= 1.0)
        assert dm.num_depths == 0


def test_geometric_round_is_deterministic_and_independent_of_the_thread_count(tmp_path) -> None:
    scene = make_dense_scene(tmp_path / "small", num_views=3, width=WIDTH, height=HEIGHT, num_points=500)
    options = PatchMatchOptions(coarse_iterations=1, geom_iterations=1, seed=3)
    sources = {1: [2, 3], 2: [1, 3], 3: [1, 2]}
    photometric = {i: patchmatch_depth(*_arguments(scene, i, s), options=options) for i, s in sources.items()}
    args = _arguments(scene, 2, sources[2])
    kwargs = {"initial": photometric[2], "source_depths": [photometric[1].depth, photometric[3].depth]}
    first = patchmatch_depth(*args, options=options, **kwargs)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        single = patchmatch_depth(*args, options=options, **kwargs)
    finally:
        numba.set_num_threads(threads)
    for other in (single, patchmatch_depth(*args, options=options, **kwargs)):
        for a, b in ((first.depth, other.depth), (first.normal, other.normal), (first.confidence, other.confidence)):
            assert a.tobytes() == b.tobytes()
    assert first.depth.tobytes() != photometric[2].depth.tobytes()
    reseeded = patchmatch_depth(*args, options=dataclasses.replace(options, seed=4), **kwargs)
    assert reseeded.depth.tobytes() != first.depth.tobytes()
    # without ``initial`` the photometric round runs first, with the same options: the same maps
    again = patchmatch_depth(*args, options=options, source_depths=kwargs["source_depths"])
    assert again.depth.tobytes() == first.depth.tobytes() and again.num_depths > 0


def test_bad_geometric_input_is_a_clear_error(tmp_path) -> None:
    scene = make_dense_scene(tmp_path / "s", num_views=3, width=WIDTH, height=HEIGHT, num_points=300)
    args = _arguments(scene, 2, [1, 3])
    with pytest.raises(ValueError, match="1 source depth maps for 2 source images"):
        patchmatch_depth(*args, source_depths=[scene.depths[1]])
    with pytest.raises(ValueError, match=r"source depth map 1 has shape \(60, 80\), its camera is 160x120"):
        patchmatch_depth(*args, source_depths=[scene.depths[1], scene.depths[3][::2, ::2]])
    for field, value in (("geom_consistency_regularizer", -0.1), ("geom_consistency_max_cost", 0.0),
                         ("geom_iterations", -1)):
        with pytest.raises(ValueError, match=field):
            PatchMatchOptions(**{field: value})


# ---------------------------------------------------------------------------- the dense stage's two rounds


def _fast(**changes) -> PatchMatchOptions:
    return PatchMatchOptions(**({"coarse_iterations": 1, "geom_iterations": 1, "geom_consistency": True} | changes))


def _config(**changes):
    from photogram.dense.fusion import FusionOptions
    from photogram.dense.pipeline import DenseConfig

    # one source per image, so that a source's map has dependants and non-dependants
    return DenseConfig(**({"method": "patchmatch", "patchmatch": _fast(), "num_workers": 1, "make_mesh": False,
                          "neighbours": NeighbourOptions(max_neighbours=1), "fusion": FusionOptions(min_consistent=1)}
                          | changes))


def test_dense_stage_runs_two_resumable_rounds(tmp_path) -> None:
    from photogram.dense.pipeline import check_depth_files, dense_reconstruct

    scene = make_dense_scene(tmp_path / "scene", num_views=4, width=WIDTH, height=HEIGHT, num_points=1000)
    out, config = tmp_path / "dense", _config()
    folder = out / "depth_maps"
    report = dense_reconstruct(scene.reconstruction, scene.image_dir, out, config)
    names = sorted(report.depth_maps)
    assert len(names) == 4 and set(report.depth_maps.values()) == {"computed"}
    assert sorted(report.photometric_maps) == names and set(report.photometric_maps.values()) == {"computed"}
    sources = {}
    for name in names:
        assert check_depth_files(folder / name, WIDTH, HEIGHT) is None
        assert check_depth_files(folder / f"{name}.photometric", WIDTH, HEIGHT) is None
        info = json.loads((folder / f"{name}.json").read_text())
        assert info["round"] == "geometric" and not info.get("fallback")
        sources[name] = info["sources"]
        final, photometric = (np.load(folder / f"{name}{suffix}.depth.npy") for suffix in ("", ".photometric"))
        assert final.tobytes() != photometric.tobytes()
    assert "photometric round: 4 computed, 0 reused" in report.lines()[0]
    assert report.num_points > 0 and "depth_maps_geometric" in report.seconds

    again = dense_reconstruct(scene.reconstruction, scene.image_dir, out, config)
    assert set(again.depth_maps.values()) == {"reused"} and set(again.photometric_maps.values()) == {"reused"}
    assert again.num_points == report.num_points

    # a source's changed photometric map (still sound): its own geometric map and those of the images
    # that use it are recomputed, the photometric maps reused
    victim = sources[names[0]][0]
    stem = folder / f"{victim}.photometric"
    for kind in ("depth", "normal", "conf"):
        array = np.load(stem.with_name(f"{stem.name}.{kind}.npy"))
        array[: HEIGHT // 3] = np.nan
        np.save(stem.with_name(f"{stem.name}.{kind}.npy"), array)
    assert check_depth_files(stem, WIDTH, HEIGHT) is None
    changed = dense_reconstruct(scene.reconstruction, scene.image_dir, out, config)
    dependent = {victim} | {name for name in names if victim in sources[name]}
    assert dependent != set(names)  # (one source per image: the test can tell)
    assert set(changed.photometric_maps.values()) == {"reused"}
    assert {n for n, v in changed.depth_maps.items() if v == "computed"} == dependent

    # the geometric options change only the second round; the photometric ones both
    lighter = dense_reconstruct(scene.reconstruction, scene.image_dir, out,
                                _config(patchmatch=_fast(geom_consistency_regularizer=0.2)))
    assert set(lighter.photometric_maps.values()) == {"reused"} and set(lighter.depth_maps.values()) == {"computed"}
    reseeded = dense_reconstruct(scene.reconstruction, scene.image_dir, out, _config(patchmatch=_fast(seed=1)))
    assert set(reseeded.photometric_maps.values()) == {"computed"}
    assert set(reseeded.depth_maps.values()) == {"computed"}
    # without geometric consistency: one round, the final maps are the photometric ones
    single = dense_reconstruct(scene.reconstruction, scene.image_dir, out,
                               _config(patchmatch=_fast(geom_consistency=False)))
    assert not single.photometric_maps and set(single.depth_maps.values()) == {"computed"}
    assert json.loads((folder / f"{names[0]}.json").read_text()).get("round") is None


def test_image_whose_sources_have_no_photometric_map_keeps_its_own(tmp_path, monkeypatch, caplog) -> None:
    import photogram.dense.pipeline as pipeline

    scene = make_dense_scene(tmp_path / "scene", num_views=3, width=WIDTH, height=HEIGHT, num_points=800)
    rec, config = scene.reconstruction, _config()
    neighbours = select_neighbours(rec, config.neighbours)
    ref = next(iid for iid in sorted(neighbours) if neighbours[iid])
    lost = neighbours[ref][0]  # ref's only source: it gets no depth range, so no depth map
    real = pipeline.depth_ranges
    monkeypatch.setattr(pipeline, "depth_ranges", lambda *a, **k: {i: r for i, r in real(*a, **k).items() if i != lost})
    with caplog.at_level(logging.WARNING):
        report = pipeline.dense_reconstruct(rec, scene.image_dir, tmp_path / "dense", config)
    name = rec.images[ref].name
    assert rec.images[lost].name in report.skipped and name in report.photometric_only
    assert f"dense: {name}: none of its source views has a photometric depth map" in caplog.text
    folder = tmp_path / "dense" / "depth_maps"
    for kind in ("depth", "normal", "conf"):
        assert (folder / f"{name}.{kind}.npy").read_bytes() == (folder / f"{name}.photometric.{kind}.npy").read_bytes()
    assert json.loads((folder / f"{name}.json").read_text())["fallback"] is True
    again = pipeline.dense_reconstruct(rec, scene.image_dir, tmp_path / "dense", config)
    assert again.depth_maps[name] == "reused"
