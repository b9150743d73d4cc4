"""Extraction and matching on a Dask LocalCluster of 2 worker processes write the same database as
the default local process pool (every table, byte for byte), on a small real set (RBE549 Unity Hall)."""

from __future__ import annotations

import sqlite3

import pytest

from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.datasets.strecha import shared_data_dir
from photogram.features.sift import SiftOptions
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features, run_matching

pytest.importorskip("distributed", reason="dask.distributed is not installed (pip install 'photogram[dask]')")

TABLES = ("cameras", "images", "keypoints", "descriptors", "matches", "two_view_geometries", "pose_priors")


def _dump(path) -> dict:
    con = sqlite3.connect(path)
    try:
        return {t: con.execute(f"SELECT * FROM {t} ORDER BY 1").fetchall() for t in TABLES}
    finally:
        con.close()


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_database(tmp_path):
    from photogram.executor import DaskExecutor, LocalExecutor

    images = shared_data_dir() / "rbe549-unity-hall"
    if not images.is_dir():
        pytest.skip(f"real dataset rbe549-unity-hall not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
    config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=640, max_num_features=2000),
                                                   num_workers=2), matching=MatchConfig(num_workers=2))
    with Workspace(tmp_path / "local") as ws:
        local = LocalExecutor(2)
        run_features(ws, config, images, executor=local)
        done = run_matching(ws, config, executor=local)
    with DaskExecutor(local_workers=2) as dask, Workspace(tmp_path / "dask") as ws:
        assert dask.num_workers() == 2
        run_features(ws, config, images, executor=dask)
        report = run_matching(ws, config, executor=dask)
    assert done.processed == report.processed == 10  # 5 images, exhaustive
    a, b = _dump(tmp_path / "local" / "database.db"), _dump(tmp_path / "dask" / "database.db")
    assert len(a["keypoints"]) == 5 and sum(r[1] > 0 for r in a["two_view_geometries"]) >= 4
    for table in TABLES:
        assert a[table] == b[table], f"table {table} differs between the local pool and Dask"
    # the command line: retrieval pairs matched on a 2-worker local cluster
    from photogram.cli import main

    assert main(["match", str(tmp_path / "dask"), "--pairs", "retrieval:2", "--dask-local", "2", "--quiet"]) == 0
    with Workspace(tmp_path / "dask") as ws:
        pairs = ws.db.pairs_with_two_view_geometry(15)
        assert 4 <= len(ws.db.num_inliers_per_pair()) <= 10 and len(pairs) >= 4
