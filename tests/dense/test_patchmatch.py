"""PatchMatch stereo (issue 22): slanted-plane depth and normal maps on rendered scenes with true depth,
against the plane sweep; determinism; bad input."""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest
from tests.dense.conftest import make_dense_scene

from photogram.camera import Camera
from photogram.dense.patchmatch import PatchMatchOptions, patchmatch_depth
from photogram.dense.planesweep import DepthMap, normals_from_depth, plane_sweep_depth
from photogram.scene.render import TexturedPatch, random_texture, render, render_depth
from photogram.scene.synthetic import look_at

REF, SOURCES = 3, [2, 4, 1, 5]


def _arguments(scene, ref=REF, sources=SOURCES):
    truth = scene.depths[ref]
    depth_range = (0.8 * np.nanmin(truth), 1.2 * np.nanmax(truth))
    return (scene.images[ref], scene.camera, scene.poses[ref], [scene.images[s] for s in sources],
            [scene.camera] * len(sources), [scene.poses[s] for s in sources], depth_range)


def _relative_error(dm: DepthMap, truth: np.ndarray) -> np.ndarray:
    ok = np.isfinite(dm.depth) & np.isfinite(truth)
    return np.abs(dm.depth[ok] - truth[ok]) / truth[ok]


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    """The dense tests' room (slanted floor and walls) at 320 x 240: sweep and PatchMatch maps."""
    scene = make_dense_scene(tmp_path_factory.mktemp("pm-room"))
    args = _arguments(scene)
    return scene, plane_sweep_depth(*args), patchmatch_depth(*args, options=PatchMatchOptions(coarse_iterations=3))


def test_patchmatch_is_more_accurate_than_the_sweep_on_slanted_surfaces(room) -> None:
    scene, sweep, pm = room
    truth = scene.depths[REF]
    assert pm.depth.shape == truth.shape and pm.depth.dtype == np.float32
    assert np.isfinite(pm.depth).sum() > 0.8 * np.isfinite(truth).sum()
    rel_pm, rel_sweep = _relative_error(pm, truth), _relative_error(sweep, truth)
    print(f"\n  room 320x240: median relative depth error sweep {100 * np.median(rel_sweep):.3f} %, "
          f"PatchMatch {100 * np.median(rel_pm):.3f} %")
    assert np.median(rel_pm) < 0.004
    assert np.median(rel_pm) < 0.8 * np.median(rel_sweep)
    assert np.mean(rel_pm < 0.01) > 0.85
    # the maps follow DepthMap's conventions: NaN together, confidence = NCC in [min_ncc, 1]
    valid = np.isfinite(pm.depth)
    assert np.array_equal(valid, np.isfinite(pm.confidence)) and np.array_equal(valid, np.isfinite(pm.normal).all(2))
    assert np.all(pm.confidence[valid] >= PatchMatchOptions().min_ncc) and np.all(pm.confidence[valid] <= 1.0)


def test_patchmatch_normals_agree_with_the_true_normals(room) -> None:
    scene, sweep, pm = room
    truth = scene.depths[REF]
    n_true = normals_from_depth(truth.astype(np.float32), scene.camera)
    valid = np.isfinite(pm.depth)
    assert np.allclose(np.linalg.norm(pm.normal[valid], axis=1), 1.0, atol=1e-5)
    ys, xs = np.mgrid[0:truth.shape[0], 0:truth.shape[1]]
    rays_xy = scene.camera.cam_from_img(np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5]))
    rays = np.dstack([rays_xy.reshape((*truth.shape, 2)), np.ones(truth.shape)])
    assert np.all(np.sum(pm.normal[valid] * rays[valid], axis=1) < 0)  # facing the camera
    cosine = np.sum(pm.normal * n_true, axis=2)
    cos_sweep = np.sum(sweep.normal * n_true, axis=2)
    assert np.nanmedian(cosine) > 0.98
    assert np.nanmean(cosine > 0.95) > 2 * np.nanmean(cos_sweep > 0.95)  # the sweep's normals are finite differences


def _cylinder_scene(width: int = 320, height: int = 240, views: int = 4, seed: int = 1):
    """A textured cylinder (axis vertical, radius 1, 24 facets) in front of a slanted textured floor."""
    rng = np.random.default_rng(seed)
    patches = [TexturedPatch(np.array([[-3, 1.2, 0.5], [3, 1.2, 0.5], [3, 1.2, 6], [-3, 1.2, 6]], float),
                             random_texture(rng))]
    facets, center, radius = 24, np.array([0.0, 0.0, 3.5]), 1.0
    half_height = np.array([0.0, 1.2, 0.0])
    for i in range(facets):  # the half facing the cameras (the painter's algorithm needs no back faces)
        a0, a1 = np.pi * i / facets + np.pi, np.pi * (i + 1) / facets + np.pi
        p0 = center + radius * np.array([np.cos(a0), 0, np.sin(a0)])
        p1 = center + radius * np.array([np.cos(a1), 0, np.sin(a1)])
        quad = np.array([p0 + half_height, p1 + half_height, p1 - half_height, p0 - half_height])
        patches.append(TexturedPatch(quad, random_texture(rng, 64, 256)))
    f = 0.9 * width
    camera = Camera("PINHOLE", width, height, [f, f, width / 2, height / 2])
    images, depths, poses = {}, {}, {}
    for k, angle in enumerate(np.linspace(-0.25, 0.25, views)):
        eye = np.array([3.0 * np.sin(angle), -0.8, 3.5 - 3.2 * np.cos(angle)])
        pose = look_at(eye, center + np.array([0.0, 0.3, 0.0]))
        images[k], depths[k], poses[k] = render(patches, camera, pose), render_depth(patches, camera, pose), pose
    return camera, images, depths, poses


def test_patchmatch_on_a_curved_surface() -> None:
    camera, images, depths, poses = _cylinder_scene()
    ref, sources = 1, [0, 2, 3]
    truth = depths[ref]
    depth_range = (0.8 * np.nanmin(truth), 1.2 * np.nanmax(truth))
    args = (images[ref], camera, poses[ref], [images[s] for s in sources], [camera] * 3, [poses[s] for s in sources],
            depth_range)
    sweep = plane_sweep_depth(*args)
    pm = patchmatch_depth(*args, options=PatchMatchOptions(coarse_iterations=3))
    rel_pm, rel_sweep = _relative_error(pm, truth), _relative_error(sweep, truth)
    print(f"\n  cylinder 320x240: median relative depth error sweep {100 * np.median(rel_sweep):.3f} %, "
          f"PatchMatch {100 * np.median(rel_pm):.3f} %")
    assert np.isfinite(pm.depth).sum() > 0.7 * np.isfinite(truth).sum()
    assert np.median(rel_pm) < 0.005 and np.median(rel_pm) < np.median(rel_sweep)
    n_true = normals_from_depth(truth.astype(np.float32), camera)
    assert np.nanmedian(np.sum(pm.normal * n_true, axis=2)) > 0.97


def test_patchmatch_is_deterministic_and_independent_of_the_thread_count(tmp_path) -> None:
    scene = make_dense_scene(tmp_path / "small", num_views=4, width=160, height=120, num_points=500)
    args = _arguments(scene, ref=2, sources=[1, 3, 4])
    options = PatchMatchOptions(coarse_iterations=2, seed=7)
    first = patchmatch_depth(*args, options=options)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        single = patchmatch_depth(*args, options=options)
    finally:
        numba.set_num_threads(threads)
    for a, b in ((first, single), (first, patchmatch_depth(*args, options=options))):
        assert a.depth.tobytes() == b.depth.tobytes() and a.normal.tobytes() == b.normal.tobytes()
        assert a.confidence.tobytes() == b.confidence.tobytes()
    other = patchmatch_depth(*args, options=dataclasses.replace(options, seed=8))
    assert other.depth.tobytes() != first.depth.tobytes()
    # a start given at the coarsest size is used as is (no sweep)
    started = patchmatch_depth(*args, options=options, initial=first)
    assert started.num_depths == 0 and np.isfinite(started.depth).sum() > 0.5 * np.isfinite(first.depth).sum()


def test_bad_input_is_a_clear_error(dense_scene) -> None:
    image, camera, pose, images, cameras, poses, depth_range = _arguments(dense_scene)
    with pytest.raises(ValueError, match="need S >= 1 source images"):
        patchmatch_depth(image, camera, pose, [], [], [], depth_range)
    with pytest.raises(ValueError, match="as many cameras and poses"):
        patchmatch_depth(image, camera, pose, images, cameras[:1], poses, depth_range)
    for bad in ((2.0, 2.0), (3.0, 1.0), (0.0, 1.0), (1.0, float("nan"))):
        with pytest.raises(ValueError, match="0 < near < far"):
            patchmatch_depth(image, camera, pose, images, cameras, poses, bad)
    with pytest.raises(ValueError, match="reference image 320x240, camera 160x120"):
        patchmatch_depth(image, camera.rescaled(0.5), pose, images, cameras, poses, depth_range)
    for field, value in (("window_radius", 0), ("window_step", 9), ("sigma_color", 0.0), ("best_k", 0),
                         ("coarse_iterations", -1), ("min_ncc", 2.0), ("min_cos_view", 1.0), ("fine_first_random", 4)):
        with pytest.raises(ValueError, match=field):
            PatchMatchOptions(**{field: value})


def test_dense_stage_switch_writes_sound_maps_and_keys_the_cache_on_the_method(tmp_path) -> None:
    from photogram.dense.pipeline import DenseConfig, check_depth_files, dense_reconstruct

    assert DenseConfig().method == "patchmatch"  # the default since it won benchmarks/dense.py at 1600 px
    scene = make_dense_scene(tmp_path / "scene", num_views=3, width=160, height=120, num_points=800)
    fast = PatchMatchOptions(coarse_iterations=1)
    config = DenseConfig(method="patchmatch", patchmatch=fast, num_workers=1, make_mesh=False)
    out = tmp_path / "dense"
    report = dense_reconstruct(scene.reconstruction, scene.image_dir, out, config)
    assert report.depth_maps and all(v == "computed" for v in report.depth_maps.values())
    for name in report.depth_maps:
        assert check_depth_files(out / "depth_maps" / name, 160, 120) is None
    again = dense_reconstruct(scene.reconstruction, scene.image_dir, out, config)
    assert all(v == "reused" for v in again.depth_maps.values())
    for other in (dataclasses.replace(config, method="sweep"),
                  dataclasses.replace(config, patchmatch=dataclasses.replace(fast, seed=1))):
        rerun = dense_reconstruct(scene.reconstruction, scene.image_dir, out, other)
        assert all(v == "computed" for v in rerun.depth_maps.values())
    with pytest.raises(ValueError, match="dense method must be one of sweep, patchmatch"):
        DenseConfig(method="sgm")
