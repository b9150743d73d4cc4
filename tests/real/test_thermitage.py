"""Thermitage DUNR (issue 8): 45 radiometric 16-bit TIFFs of a brick façade, end to end in thermal mode.

One workspace per module, at a reduced cost (CLAHE detection images, 1536 SIFT features, sequential
pairs within 7 images), with the lab calibration (Metashape XML) as the camera:

- ≥ 43 of 45 images in one model; relative rotation errors against the Metashape reference poses
  (the full exhaustive run of benchmarks/thermal.py gets 0.72° median; this cheaper one ~1°);
- the surveyed control points P1–P6 triangulated with our cameras, Sim3-aligned to the survey,
  leave-one-out check-point errors in metres;
- temperatures: the sampled values are the raw TIFF counts (whatever the preprocessing), the PLY
  holds them, and the sanity check passes (spread across views below the random-pixel spread);
- without the calibration (the same features, an EXIF-seeded camera), the uncalibrated route
  (``--intrinsics unknown``) registers the images (its focal length within 3 % of 767 px is a strict xfail:
  the route is fragile to the feature set, see the test).
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from photogram.config import FeatureConfig, MatchConfig, PipelineConfig
from photogram.datasets.strecha import shared_data_dir
from photogram.evaluation import control_point_errors, evaluate, read_ground_truth
from photogram.features.sift import SiftOptions
from photogram.io.images import list_images, read_image
from photogram.io.metashape import read_metashape_cameras
from photogram.io.ply import read_ply
from photogram.io.workspace import Workspace
from photogram.pipeline import (
    _camera_for,
    mapping_route,
    run_features,
    run_mapping,
    run_matching,
)
from photogram.thermal.preprocess import PREPROCESS_METHODS, PreprocessOptions, preprocess_for_detection
from photogram.thermal.radiometric import read_radiometric
from photogram.thermal.stage import THERMAL_PLY, compute_thermal_products
from photogram.thermal.temperatures import fit_value_drift, robust_point_statistics, sample_bilinear

ROOT = shared_data_dir() / "thermitage-DUNR-TIR"
TIFFS = ROOT / "Datasets" / "TIR" / "RadTIFF"
CAMERA = ROOT / "Camera Calibration" / "DUNR-GeoCamCal-TIR.xml"
CAMERAS_XML = ROOT / "Geometric Control" / "DUNR-ImgCoords-TIR.xml"
LAB_FOCAL = 767.128


def _need_data():
    if not (TIFFS.is_dir() and CAMERA.is_file() and CAMERAS_XML.is_file()):
        pytest.skip(f"Thermitage DUNR data not found under {ROOT} (see ../shared/data/INDEX.md)")


def _features(camera_file) -> FeatureConfig:
    return FeatureConfig(sift=SiftOptions(max_num_features=1536), camera_file=camera_file,
                         thermal=PreprocessOptions("clahe"), num_workers=2)


MATCHING = MatchConfig(pairs="sequential", sequential_window=7, num_workers=2)


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    _need_data()
    root = tmp_path_factory.mktemp("thermitage")
    digests = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in list_images(TIFFS)}
    with Workspace(root / "ws") as ws:
        config = PipelineConfig(features=_features(str(CAMERA)), matching=MATCHING)  # the lab K is kept
        run_features(ws, config, TIFFS)
        run_matching(ws, config)
        models = run_mapping(ws, config, images=TIFFS).models
        temps, document = compute_thermal_products(ws, TIFFS, models, preprocess=PreprocessOptions("clahe"))
    return root, models, temps, document, digests


pytestmark = pytest.mark.slow


def test_registered_rotations_and_control_points(calibrated):
    _root, models, _, _, _ = calibrated
    rec = max(models, key=lambda m: len(m.registered_image_ids()))
    assert len(rec.registered_image_ids()) >= 43
    ev = evaluate(rec, read_ground_truth(f"metashape:{CAMERAS_XML}"))
    assert ev.num_images_gt == 45 and ev.num_evaluated >= 43
    assert ev.relative_rotation_error_median_deg < 1.5
    doc = read_metashape_cameras(CAMERAS_XML)
    check = control_point_errors(rec, {k: m.reference for k, m in doc.markers.items()},
                                 {k: m.measurements for k, m in doc.markers.items()})
    assert check.labels == ["P1", "P2", "P3", "P4", "P5", "P6"]
    assert check.loo_rmse < 0.08  # metres (exhaustive run: 0.009 m)
    assert np.all(check.reprojection_error_px < 3.0)  # pixels (manual marker measurements)
    # metres per model unit: the model's unit is the initial pair's baseline, which the mapper chooses (17.9 with
    # the IVF search, about 1-5 with the exact one), so only its sign and finiteness are a property
    assert np.isfinite(check.scale) and check.scale > 0


def test_temperatures_are_the_raw_counts_and_track_the_surface(calibrated):
    root, _models, temps, document, digests = calibrated
    # the files were never modified
    assert digests == {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in list_images(TIFFS)}
    t = temps[0]
    assert t.unit == "counts"
    # every sample is the bilinear value of the original TIFF at the observation
    for image_id in list(t.images)[:6]:
        sel = t.obs_image == image_id
        raw = read_image(TIFFS / t.images[image_id]).astype(np.float64)
        np.testing.assert_array_equal(t.samples[sel], sample_bilinear(raw, t.obs_xy[sel]))
    assert 2998 <= np.nanmin(t.median) and np.nanmax(t.median) <= 4417  # the raw range of the set
    ply = read_ply(root / "ws" / "sparse" / "0" / THERMAL_PLY)
    np.testing.assert_allclose(ply["temperature"], t.median.astype(np.float32))
    model = document["models"][0]
    sanity = model["sanity"]
    assert sanity["passed"], sanity
    drift = model["image_offsets"]
    assert drift["spread_std_after"]["median"] < 0.5 * sanity["median_random_pixel_spread"]
    # the camera's response rises towards the frame's edges (measured in the held-out renders before it was
    # modelled: rendered - measured was +24 counts at the centre, -20 at the edges); the fit must see it, and
    # removing it with the offsets must leave less spread than removing the offsets alone
    falloff = drift["falloff"]["cameras"]
    assert len(falloff) == 1 and all(c["fitted"] and c["at_edge"] > 0 for c in falloff.values()), falloff
    offsets_only = fit_value_drift(t.samples, t.obs_point, t.obs_image, len(t.point3d_ids))
    shift = offsets_only.shift(t.obs_image, t.obs_camera, t.obs_radius2)
    alone = robust_point_statistics(t.samples - shift, t.obs_point, len(t.point3d_ids))["std"][t.count >= 2]
    assert drift["spread_std_after"]["median"] < np.median(alone)
    assert model["view_vs_view"]["correlation"] > 0.9
    saved = json.loads((root / "ws" / "reports" / "thermal.json").read_text())
    assert saved["unit"] == "counts" and saved["preprocess"]["method"] == "clahe"
    assert set(model["plots"]) == {"spread_histogram", "view_vs_view"}
    assert all(Path(path).is_file() for path in model["plots"].values())


def test_preprocessing_changes_no_sampled_value():
    """Whatever detection image is made, the values the temperatures are sampled from are the file's."""
    _need_data()
    paths = list_images(TIFFS)[:3]
    rng = np.random.default_rng(0)
    xy = np.column_stack([rng.uniform(0.5, 639.5, 200), rng.uniform(0.5, 511.5, 200)])
    for path in paths:
        raw = read_image(path)
        before = sample_bilinear(read_radiometric(path).values, xy)
        np.testing.assert_array_equal(read_radiometric(path).values, raw.astype(np.float64))
        for method in PREPROCESS_METHODS:
            for scope in ("image", "sequence"):
                opts = PreprocessOptions(method, scope=scope, sequence_range=(2998.0, 4417.0))
                detect = preprocess_for_detection(raw, opts)
                assert detect.dtype == np.uint8
                np.testing.assert_array_equal(raw, read_image(path))  # the array itself untouched
                np.testing.assert_array_equal(sample_bilinear(read_radiometric(path).values, xy), before)


@pytest.fixture(scope="module")
def uncalibrated(calibrated, tmp_path_factory):
    """The calibrated fixture's features without the calibration: an EXIF-seeded camera, matched again,
    mapped by the uncalibrated route (``--intrinsics unknown``); (best model, calibrated image ids)."""
    root, models, _, _, _ = calibrated
    work = tmp_path_factory.mktemp("uncal")
    shutil.copy(root / "ws" / "database.db", work / "database.db")  # the same features, nothing else
    with Workspace(work) as ws:
        ws.db.clear("two_view_geometries", "matches")
        first = list_images(TIFFS)[0]
        camera, prior = _camera_for(first, read_image(first), _features(None))  # as a run without --camera
        for camera_id in ws.db.cameras():
            camera.camera_id = camera_id
            ws.db.update_camera(camera, prior_focal_length=prior)
        run_matching(ws, PipelineConfig(matching=MATCHING))
        route, mapper = mapping_route(ws, "unknown", None)
        assert route == "unknown"
        uncal = run_mapping(ws, PipelineConfig(), write_models=False, mapper=mapper).models
    best = max(uncal, key=lambda m: len(m.registered_image_ids()))
    return best, max(models, key=lambda m: len(m.registered_image_ids())).registered_image_ids()


def test_uncalibrated_route_registers_the_images(uncalibrated):
    best, calibrated_ids = uncalibrated
    assert len(set(best.registered_image_ids()) & set(calibrated_ids)) >= 43


@pytest.mark.xfail(strict=True, reason=(
    "the uncalibrated route on Thermitage depends on the feature set: focal within 3 % of 767 px and relative "
    "rotation error 9.7 deg median with OpenCV's 1536 strongest keypoints; 649 px (-15 %) and 15.3 deg with the "
    "1536 largest-scale locations (COLMAP's rule, the default since issue 21); 805 px (+5 %) with all ~4200. "
    "The metric upgrade leaves 130 of 5992 points reprojecting within 4 px and self-calibration does not "
    "recover. Open: the upgrade's robustness (issue 21 note); strict, so an XPASS fails once it is fixed"))
def test_uncalibrated_route_recovers_the_focal_length(uncalibrated):
    best, _ = uncalibrated
    focal = best.cameras[best.images[best.registered_image_ids()[0]].camera_id].focal_length
    assert abs(focal - LAB_FOCAL) / LAB_FOCAL < 0.03
    # The route's poses at this reduced cost were locally right but globally bent (measured: relative rotation
    # error 0.65 deg over co-visible pairs, 9.7 deg median over all pairs; with exhaustive pairs 0.60 deg): the
    # auto-calibration keeps 27/45 views, its upgrade has |skew|/f up to 0.37, and the images where the
    # sideways passes meet come out yawed by 20-30 deg; bounded so that a worse regression fails.
    ev = evaluate(best, read_ground_truth(f"metashape:{CAMERAS_XML}"))
    assert ev.relative_rotation_error_median_deg < 15.0


def test_thermal_report_opens_in_chromium(calibrated, tmp_path):
    """The thermal workspace's report.html (issue 11): the thermal section, and the viewer coloured by
    temperature with its colour bar, in headless Chromium without console errors."""
    from tests.report.browser import canvas_foreground_fraction, chromium_driver, console_errors, wait_for_viewer

    from photogram.report import write_report

    root, _, _, _, _ = calibrated
    report = write_report(root / "ws", tmp_path / "report.html", image_dir=TIFFS)
    page = report.read_text()
    assert "thermal" in page.lower() and "temperature" in page
    driver = chromium_driver()
    try:
        driver.get(report.resolve().as_uri())
        state = wait_for_viewer(driver)
        assert state["ready"], f"the viewer did not start: {state}"
        driver.execute_script("window.photogramViewer.setColour('temperature')")
        assert driver.find_elements("css selector", ".pg-colourbar"), "no colour bar for the temperature"
        assert canvas_foreground_fraction(driver, tmp_path / "thermal-viewer.png") > 0.003
        assert driver.execute_script("return document.querySelectorAll('.plot svg').length") >= 5
        assert not console_errors(driver), console_errors(driver)
    finally:
        driver.quit()


def test_georegistered_to_surveyed_control_points(calibrated):
    """The model georegistered to P1-P6 through the GCP reader (Metashape markers export) and
    photogram.georef.georegister_to_gcps: leave-one-out check-point errors in metres, the model then in
    the survey frame. (This shares the module's workspace; it had reconstructed the JPEGs on its own.)"""
    import copy

    from photogram.georef import georegister_to_gcps, read_gcp_file

    _root, models, _, _, _ = calibrated
    rec = copy.deepcopy(max(models, key=lambda m: len(m.registered_image_ids())))
    gcps = read_gcp_file(CAMERAS_XML)
    assert sorted(gcps.references) == [f"P{k}" for k in range(1, 7)]
    sim, check = georegister_to_gcps(rec, gcps)
    print(f"\nThermitage DUNR georegistered to P1-P6 (scale {sim.scale:.4g} m per model unit)\n{check.table()}")
    assert check.labels == [f"P{k}" for k in range(1, 7)]
    assert check.loo_rmse < 0.08  # metres; the façade spans 8 m, the TIR ground sample ~1.5 cm
    assert np.all(check.loo_norm < 0.15)
    np.testing.assert_allclose(sim.apply(check.model_xyz), check.survey_xyz, atol=0.1)
    moved = control_point_errors(rec, gcps.references, gcps.measurements)  # the model is in the survey frame now
    np.testing.assert_allclose(moved.model_xyz, check.survey_xyz, atol=0.1)


def test_control_points_in_bundle_adjustment(calibrated):
    """P1, P3, P5 as control points inside bundle adjustment and P2, P4, P6 as check points (the split of
    the Metashape project), with the survey's stated accuracy (3 mm) and the project's 0.5 px for the
    marker measurements: the model ends in the survey frame, the check points within centimetres, and
    the rotations no further from the Metashape reference than before (under 1 s on this fixture)."""
    import copy

    from photogram.ba.control_points import ControlPointOptions, adjust_with_control_points
    from photogram.georef import read_gcp_file

    _root, models, _, _, _ = calibrated
    mapped = max(models, key=lambda m: len(m.registered_image_ids()))
    rec = copy.deepcopy(mapped)
    truth = read_ground_truth(f"metashape:{CAMERAS_XML}")
    before = evaluate(rec, truth).relative_rotation_error_median_deg
    options = ControlPointOptions(sigma_m=(0.003, 0.003, 0.003), pixel_sigma=0.5, checkpoints=("P2", "P4", "P6"))
    report = adjust_with_control_points(rec, read_gcp_file(CAMERAS_XML), options)
    print(f"\nThermitage DUNR, control points in bundle adjustment ({report.method})\n" + "\n".join(report.table()))
    assert report.adjusted and report.roles == ["control", "check"] * 3
    assert report.rmse("check")[1] < 0.05  # metres (measured 0.025; the exhaustive run of benchmarks/gcp_dunr.py 0.006)
    assert report.rmse("control")[1] < 0.01
    assert np.all(report.reprojection_error_px < 3.0)
    assert evaluate(rec, truth).relative_rotation_error_median_deg < before + 0.05
