"""Drone-survey metadata (issue 21): the EXIF focal length of resized files, one camera per camera model,
lens focal and image size, senseFly / DJI XMP attitude, and the focal length of a flat block seen from
above (detection, and the EXIF prior in bundle adjustment)."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.ba import BundleProblem, bundle_adjust
from photogram.camera import Camera
from photogram.datasets.strecha import shared_data_dir
from photogram.geometry.rotation import so3_exp
from photogram.io.images import ExifInfo, _xmp_fields, exif_focal, lookup_sensor_width_mm, read_exif
from photogram.pipeline import camera_group_key
from photogram.scene.synthetic import default_camera, random_multi_view_scene
from photogram.sfm.flat_nadir import viewing_configuration

SENECA = shared_data_dir() / "odm-seneca-40" / "images"

SENSEFLY_XMP = b"""<x:xmpmeta xmlns:x='adobe:ns:meta/'><rdf:RDF xmlns:rdf='http://www.w3.org/1999/02/22-rdf-syntax-ns#'>
 <rdf:Description rdf:about='' xmlns:sensefly='http://ns.sensefly.com/sensefly/1.0/'>
  <sensefly:Heading>59.152000430000001</sensefly:Heading>
  <sensefly:PitchAngle>6.935231209000000</sensefly:PitchAngle>
  <sensefly:RollAngle>-5.474256992000000</sensefly:RollAngle>
  <sensefly:Height>64.316711429999998</sensefly:Height>
 </rdf:Description></rdf:RDF></x:xmpmeta>"""

DJI_XMP = b"""<rdf:Description rdf:about="DJI Meta Data" xmlns:drone-dji="http://www.dji.com/drone-dji/1.0/"
   drone-dji:FlightRollDegree="+1.20" drone-dji:FlightYawDegree="-104.30" drone-dji:FlightPitchDegree="-3.10"
   drone-dji:GimbalRollDegree="+0.00" drone-dji:GimbalYawDegree="-104.50" drone-dji:GimbalPitchDegree="-89.90"
   drone-dji:AbsoluteAltitude="+120.31" drone-dji:RelativeAltitude="+70.20"/>"""


def test_xmp_attitude_and_height_sensefly_elements_and_dji_attributes():
    assert _xmp_fields(SENSEFLY_XMP) == pytest.approx(
        {"airframe_yaw_deg": 59.15200043, "airframe_pitch_deg": 6.935231209, "airframe_roll_deg": -5.474256992,
         "height_above_ground_m": 64.31671143})
    dji = _xmp_fields(DJI_XMP.decode())
    assert dji == pytest.approx({"airframe_roll_deg": 1.2, "airframe_yaw_deg": -104.3, "airframe_pitch_deg": -3.1,
                                 "gimbal_roll_deg": 0.0, "gimbal_yaw_deg": -104.5, "gimbal_pitch_deg": -89.9,
                                 "height_above_ground_m": 70.2})
    assert _xmp_fields(b"<x:xmpmeta/>") == {} and _xmp_fields(None) == {}


def test_focal_plane_tags_of_a_resized_file_are_scaled_and_said():
    # the ODM Seneca camera: 4.3 mm, focal plane 16393.44 px/inch describing the original 4000x3000 frame
    exif = ExifInfo(make="Canon", model="Canon PowerShot ELPH 300 HS", focal_length_mm=4.3,
                    focal_plane_x_res=16393.44 / 25.4, width=4000, height=3000)
    found = exif_focal(exif, 3600, 2700)
    assert found.rule == "focal-plane" and found.focal_px == pytest.approx(4.3 / 6.198 * 3600, rel=1e-3)
    assert "4000x3000" in found.note and "3600x2700" in found.note and "crop" not in found.note
    assert exif_focal(exif, 3240, 2430).focal_px == pytest.approx(2248.0, rel=1e-3)  # the set's odd one
    assert exif_focal(exif, 4000, 3000).note == ""  # the file is the frame the tags describe
    cropped = exif_focal(exif, 3600, 2025)  # 16:9 out of a 4:3 frame: the scaling cannot know
    assert "aspect ratios differ" in cropped.note
    # without focal-plane tags the built-in table knows the camera (1/2.3", 6.16 mm wide)
    table = exif_focal(ExifInfo(make="Canon", model="Canon PowerShot ELPH 300 HS", focal_length_mm=4.3), 3600, 2700)
    assert table.rule == "sensor-database" and table.focal_px == pytest.approx(4.3 / 6.16 * 3600)
    assert lookup_sensor_width_mm("DJI", "FC6310R") == 13.2
    # a user sensor width comes first
    assert exif_focal(exif, 3600, 2700, sensor_width_mm=6.0).focal_px == pytest.approx(4.3 / 6.0 * 3600)


@pytest.mark.skipif(not SENECA.is_dir(), reason=f"real dataset {SENECA} not found (set PHOTOGRAM_DATA)")
def test_seneca_exif_focal_and_attitude():
    big, small = read_exif(SENECA / "IMG_0450.jpg"), read_exif(SENECA / "IMG_0446.jpg")
    assert exif_focal(big, 3600, 2700).focal_px == pytest.approx(2498, abs=2)
    assert exif_focal(small, 3240, 2430).focal_px == pytest.approx(2248, abs=2)
    assert big.airframe_yaw_deg == pytest.approx(59.152, abs=1e-3)
    assert big.airframe_roll_deg == pytest.approx(5.474, abs=1e-3)
    assert big.height_above_ground_m == pytest.approx(69.689, abs=1e-3)  # sensefly:Height
    assert camera_group_key(big, Camera("SIMPLE_RADIAL", 3600, 2700, [2498, 1800, 1350, 0])) != camera_group_key(
        small, Camera("SIMPLE_RADIAL", 3240, 2430, [2248, 1620, 1215, 0]))


def test_camera_groups_by_model_lens_and_size():
    cam = Camera("SIMPLE_RADIAL", 3600, 2700, [2498, 1800, 1350, 0])
    canon = ExifInfo(make="Canon", model="Canon PowerShot ELPH 300 HS", focal_length_mm=4.3)
    assert camera_group_key(canon, cam) == camera_group_key(ExifInfo(**{**canon.__dict__}), cam.copy())
    assert camera_group_key(canon, cam) != camera_group_key(ExifInfo(make="Canon", model="Canon PowerShot ELPH 300 HS",
                                                                     focal_length_mm=8.6), cam)  # zoomed in
    assert camera_group_key(canon, cam) != camera_group_key(ExifInfo(make="DJI", model="FC6310", focal_length_mm=4.3),
                                                            cam)
    assert camera_group_key(ExifInfo(), cam) == ("", "", None, 3600, 2700)


def _nadir_block(relief: float, tilt_deg: float, rng: np.random.Generator):
    """Points on a 200 m square with terrain relief σ ``relief`` metres, cameras at 70 m on a grid,
    looking down with ``tilt_deg`` of random tilt."""
    xy = rng.uniform(-100, 100, size=(3000, 2))
    points = np.column_stack([xy, rng.normal(0.0, relief, size=len(xy))])
    gx, gy = np.meshgrid(np.linspace(-60, 60, 5), np.linspace(-60, 60, 4))
    centres = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 70.0)])
    down = np.array([0.0, 0.0, -1.0])
    axes = []
    for _ in centres:
        tilt = so3_exp(rng.normal(size=3) * np.radians(tilt_deg) / np.sqrt(3))
        axes.append(tilt @ down)
    return points, centres, np.array(axes)


def test_flat_nadir_detection():
    rng = np.random.default_rng(0)
    flat = viewing_configuration(*_nadir_block(0.5, 5.0, rng))
    assert flat.flat_nadir and flat.relief_ratio < 0.02 and flat.view_angle_p90_deg < 12
    assert flat.height == pytest.approx(70.0, rel=0.02)
    hilly = viewing_configuration(*_nadir_block(10.0, 5.0, rng))  # relief 14 % of the flying height
    assert not hilly.flat_nadir and hilly.relief_ratio > 0.1
    oblique = viewing_configuration(*_nadir_block(0.5, 35.0, rng))
    assert not oblique.flat_nadir and oblique.view_angle_p90_deg > 20
    points, centres, axes = _nadir_block(0.5, 5.0, rng)
    points[:300, 2] += 25.0  # 10 % of the points on trees and roofs: still a flat block
    assert viewing_configuration(points, centres, axes).flat_nadir
    assert viewing_configuration(points[:10], centres, axes) is None  # too few points to say
    assert "relief" in flat.describe() and "flat" in flat.describe()


def test_focal_prior_in_bundle_adjustment_holds_an_undetermined_focal():
    """Gaussian prior on the focal length: a tight one keeps the EXIF value, a loose one leaves the data
    free; the prior's residual enters the cost (the final cost with a wrong prior is larger)."""
    rng = np.random.default_rng(3)
    scene = random_multi_view_scene(rng, 6, 300, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    truth = scene.camera.params[0]

    def solve(relative_sigma: float | None, prior_focal: float) -> tuple[float, float]:
        camera = scene.camera.copy()
        camera.params[0] = prior_focal
        problem = BundleProblem([camera], np.zeros(len(scene.cams_from_world), dtype=int),
                                np.stack([p.rotation for p in scene.cams_from_world]),
                                np.stack([p.translation for p in scene.cams_from_world]), scene.points3d.copy(),
                                scene.image_index, scene.point_index, scene.observations)
        problem.fix_gauge()
        if relative_sigma is not None:
            problem.add_focal_prior(0, relative_sigma)
        summary = bundle_adjust(problem)
        return problem.cameras[0].params[0], summary.final_cost

    free, free_cost = solve(None, truth * 1.05)
    loose, _ = solve(1.0, truth * 1.05)
    tight, tight_cost = solve(1e-5, truth * 1.05)
    assert abs(free / truth - 1) < 0.01 and abs(loose / truth - 1) < 0.01  # the data determine this focal
    assert tight == pytest.approx(truth * 1.05, rel=1e-4)  # the prior holds it
    assert tight_cost > free_cost
    with pytest.raises(ValueError, match="positive"):
        BundleProblem([scene.camera.copy()], [0], np.eye(3)[None], np.zeros((1, 3)), np.zeros((1, 3)), [0], [0],
                      [[0.0, 0.0]]).add_focal_prior(0, 0.0)
