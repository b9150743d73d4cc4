"""The georeferencing stage (issue 19): a model in an arbitrary frame is brought onto its GPS priors by
``run_georeferencing``, written back with its georeference files, and a re-run does no work until the
models change."""

from __future__ import annotations

import json

import numpy as np

from photogram.geo import LocalFrame, read_position_priors
from photogram.georef import camera_centres
from photogram.io.colmap_model import read_model, write_model
from photogram.io.workspace import Workspace
from photogram.pipeline import run_georeferencing

from .conftest import gps_workspace, nadir_block, scrambled


def _centres_in(frame: LocalFrame, ws_root, priors_frame) -> np.ndarray:
    model = read_model(ws_root / "sparse" / "0")
    return frame.enu_from_wgs84(priors_frame.wgs84_from_enu(camera_centres(model, sorted(model.images))))


def test_georeferencing_stage_places_the_model_and_reruns_only_when_it_changes(tmp_path) -> None:
    truth, centres = nadir_block(np.random.default_rng(8))
    frame = LocalFrame(46.5, 7.0, 600.0)
    root = gps_workspace(tmp_path, scrambled(truth), centres, frame)
    with Workspace(root) as ws:
        first = run_georeferencing(ws)
        priors_frame = read_position_priors(ws.db).frame
        assert first.processed == 1 and first.skipped == 0 and first.failed == {}
        assert first.summary["method"] == "Sim3 to GPS (robust)" and first.summary["gps_outliers"] == "none"
        np.testing.assert_allclose(_centres_in(frame, root, priors_frame), centres, atol=0.2)
        for name in ("georeference.json", "cameras_geo.csv", "points3D.ply"):
            assert (root / "sparse" / "0" / name).is_file(), name
        assert json.loads((root / "reports" / "georeference.json").read_text()) == first.summary
        stamp = (root / "sparse" / "0" / "images.bin").stat().st_mtime_ns

        again = run_georeferencing(ws)  # the models it wrote, the same priors: nothing to do
        assert again.processed == 0 and again.skipped == 1 and again.summary == first.summary
        assert (root / "sparse" / "0" / "images.bin").stat().st_mtime_ns == stamp

        write_model(scrambled(truth), root / "sparse" / "0")  # the model changed by hand: georeferenced again
        redone = run_georeferencing(ws)
        assert redone.processed == 1
        np.testing.assert_allclose(_centres_in(frame, root, priors_frame), centres, atol=0.2)


def test_no_gps_means_nothing_to_do(tmp_path) -> None:
    truth, _ = nadir_block(np.random.default_rng(8))
    root = tmp_path / "ws"
    write_model(truth, root / "sparse" / "0")
    with Workspace(root) as ws:
        report = run_georeferencing(ws)
    assert report.processed == 0 and report.skipped == 0 and report.summary == {}
    assert not (root / "reports" / "georeference.json").exists()
