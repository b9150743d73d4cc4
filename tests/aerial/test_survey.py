"""The rendered aerial survey through the whole pipeline: EXIF GPS priors, gps:K pairs, mapping with
GPS priors in BA and georeferenced output, against the same matches mapped without priors and then
georegistered by a Sim3 (both errors printed). Bad input on the way: two images without GPS (priors only where present)
and one image whose GPS is 100 m off (down-weighted by the robust loss and reported)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from photogram.config import FeatureConfig, MappingConfig, MatchConfig, PipelineConfig
from photogram.features.sift import SiftOptions
from photogram.geo import read_position_priors
from photogram.io.workspace import Workspace
from photogram.pipeline import run_features, run_georeferencing, run_mapping, run_matching
from photogram.scene.aerial import SurveyOptions, render_survey

N, OUTLIER, NO_GPS = 24, 5, (10, 11)


def _centre_rmse(model, survey, frame) -> tuple[float, dict[str, float]]:
    names = {im.name: im for im in model.images.values() if im.registered}
    idx = [survey.names.index(n) for n in names]
    est = np.array([names[survey.names[i]].cam_from_world.projection_center() for i in idx])
    est = survey.frame().enu_from_wgs84(frame.wgs84_from_enu(est))
    err = np.linalg.norm(est - survey.true_centres[idx], axis=1)
    return float(np.sqrt(np.mean(err ** 2))), {survey.names[i]: float(e) for i, e in zip(idx, err, strict=True)}


@pytest.mark.slow
def test_rendered_survey_with_gps_priors(tmp_path):
    survey = render_survey(tmp_path / "images", SurveyOptions(num_images=N, gps_outlier=(OUTLIER, 100.0),
                                                              no_gps=NO_GPS))
    assert (tmp_path / "truth.json").is_file()
    with Workspace(tmp_path / "ws") as ws:
        config = PipelineConfig(features=FeatureConfig(sift=SiftOptions(max_image_size=640, max_num_features=1000)),
                                matching=MatchConfig(pairs="gps:6"), mapping=MappingConfig(intrinsics="exif"))
        run_features(ws, config, tmp_path / "images")
        priors = read_position_priors(ws.db)
        assert len(priors) == N - len(NO_GPS)  # priors only where the EXIF has GPS
        run_matching(ws, config)
        verified = {i for p in ws.db.pairs_with_two_view_geometry(30) for i in p}
        assert all(ws.db.image_id(survey.names[k]) in verified for k in NO_GPS)  # paired by name order
    shutil.copytree(tmp_path / "ws", tmp_path / "ws_no_prior")
    with Workspace(tmp_path / "ws") as ws:
        models = run_mapping(ws, config).models
        run_georeferencing(ws, config, models=models)
    with Workspace(tmp_path / "ws_no_prior") as ws:
        plain_config = config.override({"georeferencing.gps_priors": False})
        plain = run_mapping(ws, plain_config).models
        run_georeferencing(ws, plain_config, models=plain)
    assert len(models[0].registered_image_ids()) == N and len(plain[0].registered_image_ids()) == N
    with_priors, errors = _centre_rmse(models[0], survey, priors.frame)
    without, _ = _centre_rmse(plain[0], survey, priors.frame)
    print(f"\ncamera centre RMSE after georegistration ({N} images, GPS sigma 2/2/4 m): {with_priors:.3f} m with GPS "
          f"priors in BA, {without:.3f} m without (Sim3 to GPS)")
    # the GPS noise averages over N images: sqrt(2² + 2² + 4²) / sqrt(N) ≈ 1 m for the frame; which of the
    # two is lower in one draw is chance at this size (test_priors_ba checks the average, the scaling
    # benchmark N = 800)
    assert with_priors < 2.5 and without < 2.5
    geo = json.loads((tmp_path / "ws" / "sparse" / "0" / "georeference.json").read_text())
    assert geo["georeferenced_by"].startswith("GPS priors in bundle adjustment")
    residuals = {r["name"]: r for r in geo["gps_residuals"]["images"]}
    outlier = survey.names[OUTLIER]
    assert geo["gps_residuals"]["outliers"] == [outlier]
    assert residuals[outlier]["robust_weight"] < 0.01 and 95 < np.linalg.norm(residuals[outlier]["residual_m"]) < 105
    assert errors[outlier] < 3.0  # its camera is where the images put it, not 100 m east
    assert all(survey.names[k] not in residuals for k in NO_GPS)
    summary = json.loads((tmp_path / "ws" / "reports" / "georeference.json").read_text())
    assert outlier in summary["gps_outliers"] and summary["images_with_gps"] == N - len(NO_GPS)
    csv = (tmp_path / "ws" / "sparse" / "0" / "cameras_geo.csv").read_text().splitlines()
    assert csv[0].startswith("name,x_m,y_m,z_m,latitude_deg") and len(csv) == N + 1
    lat = float(csv[1].split(",")[4])
    assert abs(lat - survey.options.origin[0]) < 0.01
