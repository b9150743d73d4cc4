"""report.html: content gathered from a workspace, self-contained page, failed runs explained."""

from __future__ import annotations

import base64
import json
import re
import shutil

import numpy as np

from photogram.cli import main
from photogram.io.workspace import Workspace
from photogram.report import gather_report_data, write_report


def _scene(page: str) -> dict:
    block = re.search(r'<script type="application/json" id="photogram-scene">(.*?)</script>', page, re.S)
    assert block, "the page has no viewer scene"
    return json.loads(block.group(1).replace("<\\/", "</"))


def test_report_data_matches_the_workspace(room_workspace) -> None:
    data = gather_report_data(room_workspace)
    assert len(data.images) == 5 and data.num_registered == 5 and not data.problems
    rows = sorted(data.images.values(), key=lambda r: r.name)
    assert sorted(r.order for r in rows) == [1, 2, 3, 4, 5]
    model = data.models[0]
    assert sum(r.observations for r in rows) == model.num_observations
    with Workspace(room_workspace, readonly=True) as ws:
        for row in rows:
            assert row.features == len(ws.db.read_keypoints(row.image_id))
    # the heat map is symmetric and holds the verified inliers of every pair
    assert np.array_equal(data.pair_inliers, data.pair_inliers.T)
    assert np.count_nonzero(np.triu(data.pair_inliers, 1)) == data.summary()["verified pairs"] >= 4


def test_page_is_self_contained_with_plots_and_viewer(room_workspace, tmp_path) -> None:
    path = write_report(room_workspace, tmp_path / "report.html")
    page = path.read_text()
    # nothing is loaded from elsewhere (the xmlns URIs of the inline SVGs are names, not loads)
    assert not re.search(r'(src|href)\s*=\s*["\']?(https?:)?//', page) and "<link" not in page
    assert page.count("<svg") >= 6  # stage times, memory, reprojection, tracks, top view, per-image, heat map
    scene = _scene(page)
    points = scene["layers"][0]
    xyz = np.frombuffer(base64.b64decode(points["positions"]), dtype="<f4").reshape(-1, 3)
    model = gather_report_data(room_workspace).models[0]
    assert len(xyz) == points["count"] == len(model.points3d)
    assert len(scene["cameras"]) == 5 and all(c["thumbnail"].startswith("data:image/jpeg") for c in scene["cameras"])
    centre = np.array(scene["cameras"][0]["center"])
    assert np.isfinite(centre).all()
    assert "photogramViewer" in page  # the bundled viewer is inlined


def test_report_without_a_model_says_why(room_workspace, tmp_path, capsys) -> None:
    broken = tmp_path / "ws"
    shutil.copytree(room_workspace, broken)
    shutil.rmtree(broken / "sparse")
    (broken / "reports" / "mapping.json").unlink()
    with Workspace(broken) as ws:
        ws.db.clear("two_view_geometries")
    assert main(["report", str(broken)]) == 0
    page = (broken / "report.html").read_text()
    assert "no image pair passed geometric verification" in page
    assert "features and matches per image" in page and "photogram-scene" not in page
    assert "report.html" in capsys.readouterr().out
