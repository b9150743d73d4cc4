"""EXIF GPS and gimbal angles, the local ENU frame and UTM through pyproj, and GPS pose priors in the
COLMAP database (WGS84 position, covariance in m²), with images without GPS mixed in."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geo import LocalFrame, parse_gps_accuracy, read_position_priors, store_gps_priors, utm_epsg
from photogram.io.colmap_db import ColmapDatabase, PosePriorCoordinateSystem
from photogram.io.images import read_exif
from photogram.scene.aerial import write_jpeg


def test_enu_round_trip_and_utm():
    frame = LocalFrame(47.3769, 8.5417, 420.0)
    enu = np.array([[0.0, 0, 0], [100.0, 0, 0], [0, 250.0, 30.0], [-1234.5, 678.9, -12.0]])
    geo = frame.wgs84_from_enu(enu)
    np.testing.assert_allclose(geo[0], [47.3769, 8.5417, 420.0], atol=1e-9)
    np.testing.assert_allclose(frame.enu_from_wgs84(geo), enu, atol=1e-6)
    # 100 m east: 100 / ((N + h) cos(lat)) rad of longitude, N the prime-vertical radius of WGS84
    e2 = 6.69437999014e-3
    prime = 6378137.0 / np.sqrt(1 - e2 * np.sin(np.radians(47.3769)) ** 2)
    assert abs(geo[1, 1] - 8.5417 - np.degrees(100 / ((prime + 420.0) * np.cos(np.radians(47.3769))))) < 1e-9
    utm, epsg = frame.utm_from_enu(enu)
    assert epsg == 32632 == utm_epsg(47.3769, 8.5417)
    np.testing.assert_allclose(np.linalg.norm(utm[1, :2] - utm[0, :2]), 100.0, rtol=1e-3)  # UTM scale ~0.9996
    assert utm_epsg(-33.9, 18.4) == 32734


def test_gps_accuracy_parsing():
    assert parse_gps_accuracy("3") == (3.0, 3.0, 3.0)
    assert parse_gps_accuracy("2,4") == (2.0, 2.0, 4.0)
    assert parse_gps_accuracy("1,2,3") == (1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="GPS accuracy"):
        parse_gps_accuracy("1,-2")


def test_exif_gps_and_gimbal(tmp_path):
    path = tmp_path / "a.jpg"
    write_jpeg(path, np.zeros((24, 32, 3), np.uint8), np.array([-12.5, -77.25, 312.5]), 24, (123.5, -90.0, 0.5))
    exif = read_exif(path)
    assert exif.gps_latitude == pytest.approx(-12.5, abs=1e-8) and exif.gps_longitude == pytest.approx(-77.25, abs=1e-8)
    assert exif.gps_altitude == pytest.approx(312.5)
    assert (exif.gimbal_yaw_deg, exif.gimbal_pitch_deg, exif.gimbal_roll_deg) == (123.5, -90.0, 0.5)
    assert exif.focal_length_35mm == 24
    write_jpeg(tmp_path / "b.jpg", np.zeros((24, 32, 3), np.uint8), None)
    plain = read_exif(tmp_path / "b.jpg")
    assert not plain.has_gps and plain.gimbal_pitch_deg is None


def test_gps_priors_in_the_database_mixed(tmp_path):
    from photogram.camera import Camera

    frame = LocalFrame(47.0, 8.0, 500.0)
    enu = np.array([[0.0, 0, 80], [30.0, 5, 82], [60.0, -3, 79], [0, 0, 0]])
    geo = frame.wgs84_from_enu(enu)
    db = ColmapDatabase(tmp_path / "database.db")
    cam = db.add_camera(Camera("SIMPLE_RADIAL", 32, 24, [30.0, 16, 12, 0]))
    for k in range(4):
        write_jpeg(tmp_path / f"i{k}.jpg", np.zeros((24, 32, 3), np.uint8), geo[k] if k < 3 else None)
        db.add_image(f"i{k}.jpg", cam)
    assert store_gps_priors(db, tmp_path, (2.0, 2.0, 4.0)) == 3
    stored = db.pose_priors()
    assert sorted(stored) == [1, 2, 3]  # image 4 has no GPS: no prior
    assert stored[1].coordinate_system == PosePriorCoordinateSystem.WGS84
    np.testing.assert_allclose(stored[2].position[:2], geo[1, :2], atol=1e-8)
    assert stored[2].position[2] == pytest.approx(geo[1, 2], abs=1e-3)
    np.testing.assert_allclose(stored[2].position_covariance, np.diag([4.0, 4.0, 16.0]))
    priors = read_position_priors(db, frame)
    np.testing.assert_array_equal(priors.image_ids, [1, 2, 3])
    np.testing.assert_allclose(priors.centers, enu[:3], atol=0.01)  # EXIF rationals: mm-level rounding
    np.testing.assert_allclose(priors.sigmas, [[2, 2, 4]] * 3)
    assert list(priors.lookup([4, 2, 1])) == [-1, 1, 0]
    db.close()


def test_pycolmap_reads_the_gps_priors(tmp_path):
    pycolmap = pytest.importorskip("pycolmap", reason="pycolmap (the COLMAP oracle) is not installed")
    from photogram.camera import Camera

    frame = LocalFrame(47.0, 8.0, 500.0)
    geo = frame.wgs84_from_enu(np.array([[0.0, 0, 80], [30.0, 5, 82]]))
    db = ColmapDatabase(tmp_path / "database.db")
    cam = db.add_camera(Camera("SIMPLE_RADIAL", 32, 24, [30.0, 16, 12, 0]))
    for k in range(3):
        write_jpeg(tmp_path / f"i{k}.jpg", np.zeros((24, 32, 3), np.uint8), geo[k] if k < 2 else None)
        db.add_image(f"i{k}.jpg", cam)
    store_gps_priors(db, tmp_path, (2.0, 2.0, 4.0))
    db.close()
    theirs = pycolmap.Database.open(str(tmp_path / "database.db")).read_all_pose_priors()
    assert len(theirs) == 2
    assert str(theirs[0].coordinate_system).endswith("WGS84")
    np.testing.assert_allclose(np.asarray(theirs[1].position)[:2], geo[1, :2], atol=1e-8)
    np.testing.assert_allclose(np.asarray(theirs[1].position_covariance).reshape(3, 3), np.diag([4.0, 4.0, 16.0]))
