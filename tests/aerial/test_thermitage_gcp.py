"""Thermitage DUNR (45 thermal images of a façade) reconstructed, then georegistered to its surveyed
control points P1–P6 (Metashape markers export: references + image measurements) with leave-one-out
check-point errors in metres (photogram.georef.georegister_to_gcps, sharing
photogram.evaluation.control_point_errors with the thermal work)."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.datasets.strecha import shared_data_dir
from photogram.features.sift import SiftOptions
from photogram.georef import georegister_to_gcps, read_gcp_file
from photogram.io.workspace import Workspace
from photogram.pipeline import FeatureConfig, MatchConfig, run_features, run_mapping, run_matching
from photogram.sfm.incremental import MapperOptions

DATA = shared_data_dir() / "thermitage-DUNR-TIR"


@pytest.mark.slow
def test_thermitage_georegistered_to_surveyed_control_points(tmp_path):
    if not DATA.is_dir():
        pytest.skip(f"real dataset thermitage-DUNR-TIR not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
    camera = tmp_path / "camera.txt"  # the lab calibration's focal length and principal point, refined in BA
    camera.write_text("1 SIMPLE_RADIAL 640 512 767.128 312.585 257.755 0\n")
    with Workspace(tmp_path / "ws") as ws:
        sift = SiftOptions(max_image_size=640, max_num_features=3000)
        run_features(ws, DATA / "Datasets" / "TIR" / "RadJPG", FeatureConfig(sift=sift, camera_file=str(camera)))
        run_matching(ws, MatchConfig(pairs="sequential:6"))  # names are capture times along the façade
        models, _ = run_mapping(ws, MapperOptions(refine_focal=True, refine_extra=True))
    assert len(models[0].registered_image_ids()) >= 40
    gcps = read_gcp_file(DATA / "Geometric Control" / "DUNR-ImgCoords-TIR.xml")
    assert sorted(gcps.references) == [f"P{k}" for k in range(1, 7)]
    sim, check = georegister_to_gcps(models[0], gcps)
    print(f"\nThermitage DUNR georegistered to P1-P6 (scale {sim.scale:.4g} m per model unit)\n{check.table()}")
    assert check.labels == [f"P{k}" for k in range(1, 7)]
    assert check.loo_rmse < 0.08  # metres; the façade spans 8 m, the TIR ground sample ~1.5 cm
    assert np.all(check.loo_norm < 0.15)
    # the model is now in the survey frame: the markers triangulate onto their references
    np.testing.assert_allclose(sim.apply(check.model_xyz), check.survey_xyz, atol=0.1)
