"""Cached depth, normal and confidence maps are checked on load (issue 17): a corrupt one is recomputed
with a warning that names the file, never used, and never reported as numpy's ``allow_pickle`` message."""

from __future__ import annotations

import logging
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
from tests.dense.conftest import make_dense_scene

from photogram.dense.fusion import load_map
from photogram.dense.pipeline import DenseConfig, check_depth_files, dense_reconstruct

WIDTH, HEIGHT = 160, 120
VICTIM = "view_01.png"
CONFIG = DenseConfig(num_workers=1, make_mesh=False, method="sweep")  # the cache is the subject, not the method


@pytest.fixture(scope="module")
def small_dense(tmp_path_factory):
    """A 3-view 160x120 scene and its dense folder, computed once."""
    root = tmp_path_factory.mktemp("dense-cache")
    scene = make_dense_scene(root / "scene", num_views=3, width=WIDTH, height=HEIGHT, num_points=1500)
    report = dense_reconstruct(scene.reconstruction, scene.image_dir, root / "dense", CONFIG)
    assert set(report.depth_maps.values()) == {"computed"}
    return scene, root / "dense", report


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _random_bytes(path: Path) -> None:
    path.write_bytes(np.random.default_rng(0).integers(0, 256, path.stat().st_size, dtype=np.uint8).tobytes())


def _pickle(path: Path) -> None:  # what gave numpy's "allow_pickle=False" message
    np.save(path, np.array([{"not": "a depth map"}], dtype=object), allow_pickle=True)


def _wrong_shape(path: Path) -> None:
    np.save(path, np.load(path)[:-1])


def _float64(path: Path) -> None:
    np.save(path, np.load(path).astype(np.float64))


def _nan_where_valid(path: Path) -> None:
    conf = np.load(path)
    conf[np.isfinite(conf)] = np.nan
    np.save(path, conf)


def _inf_depth(path: Path) -> None:
    depth = np.load(path)
    depth[depth.shape[0] // 2, :] = np.inf
    np.save(path, depth)


def _zero_normals(path: Path) -> None:
    normal = np.load(path)
    normal[np.isfinite(normal)] = 0.0
    np.save(path, normal)


CASES = [
    ("depth", _truncate, "unreadable"),
    ("depth", _random_bytes, "unreadable"),
    ("depth", _pickle, "unreadable"),
    ("depth", _float64, "dtype float64"),
    ("depth", _inf_depth, "positive or NaN"),
    ("normal", _wrong_shape, "shape (119, 160, 3)"),
    ("normal", _zero_normals, "unit vectors"),
    ("conf", _nan_where_valid, "finite exactly where"),
    ("conf", _truncate, "unreadable"),
    ("conf", lambda p: p.unlink(), "missing"),
]


@pytest.mark.parametrize(("kind", "corrupt", "problem"), CASES,
                         ids=[f"{k}-{c.__name__.strip('_') if c.__name__ != '<lambda>' else 'deleted'}"
                              for k, c, _ in CASES])
def test_corrupt_cached_map_is_recomputed_with_a_warning_naming_it(small_dense, tmp_path, kind, corrupt,
                                                                   problem, caplog) -> None:
    scene, base, first = small_dense
    dense = tmp_path / "dense"
    shutil.copytree(base, dense)
    path = dense / "depth_maps" / f"{VICTIM}.{kind}.npy"
    original = {k: np.load(dense / "depth_maps" / f"{VICTIM}.{k}.npy") for k in ("depth", "normal", "conf")}
    corrupt(path)
    assert check_depth_files(dense / "depth_maps" / VICTIM, WIDTH, HEIGHT) is not None
    with caplog.at_level(logging.WARNING):
        report = dense_reconstruct(scene.reconstruction, scene.image_dir, dense, CONFIG)
    message = next(r.getMessage() for r in caplog.records if str(path) in r.getMessage())
    assert problem in message and f"recomputing the depth map of {VICTIM}" in message
    assert message.startswith(f"dense: {path}: ")  # the file first, then the problem
    assert report.depth_maps[VICTIM] == "computed" and VICTIM in report.recomputed
    assert all(v == "reused" for name, v in report.depth_maps.items() if name != VICTIM)
    # the recomputed maps are sound and the same as the first run's (the sweep is deterministic)
    assert check_depth_files(dense / "depth_maps" / VICTIM, WIDTH, HEIGHT) is None
    for k, before in original.items():
        assert np.array_equal(np.load(dense / "depth_maps" / f"{VICTIM}.{k}.npy"), before, equal_nan=True), k
    assert report.num_points == first.num_points


def test_sound_cache_is_reused_without_a_warning(small_dense, tmp_path, caplog) -> None:
    scene, base, first = small_dense
    shutil.copytree(base, tmp_path / "dense")
    with warnings.catch_warnings(), caplog.at_level(logging.WARNING):
        warnings.simplefilter("error")
        report = dense_reconstruct(scene.reconstruction, scene.image_dir, tmp_path / "dense", CONFIG)
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING], caplog.text
    assert set(report.depth_maps.values()) == {"reused"} and not report.recomputed
    assert report.num_points == first.num_points


def test_fusion_names_an_unreadable_map(tmp_path) -> None:
    path = tmp_path / "x.depth.npy"
    _pickle(path)
    with pytest.raises(ValueError, match=re.escape(str(path)) + ": not a readable depth map"):
        load_map(path, 2, "depth map")
    np.save(path, np.zeros((4, 5, 3), dtype=np.float32))
    with pytest.raises(ValueError, match=re.escape(str(path)) + ": a depth map must be a 2-D float array"):
        load_map(path, 2, "depth map")
