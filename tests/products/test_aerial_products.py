"""``photogram orthophoto WS --dsm`` and ``photogram export WS --las`` on a small georeferenced workspace
(issue 21 part 4): the GeoTIFFs and the LAS/LAZ reopen with their CRS, grid, nodata, overviews and
values; the errors name the problem."""

from __future__ import annotations

import json

import laspy
import numpy as np
import pytest
import rasterio

from photogram.cli import main
from photogram.products.las import write_las

from .conftest import survey_workspace


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    return survey_workspace(tmp_path_factory.mktemp("survey"))


def _main(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_orthophoto_dsm_writes_georeferenced_geotiffs_and_the_report_section(survey, capsys) -> None:
    code, out, err = _main(["orthophoto", str(survey.root), "--dsm", "--gsd", "0.25"], capsys)
    assert code == 0, err
    products = survey.root / "products"
    epsg = survey.frame.to_dict()["utm_epsg"]
    with rasterio.open(products / "dsm.tif") as dsm, rasterio.open(products / "orthophoto.tif") as ortho:
        assert dsm.crs.to_epsg() == epsg == ortho.crs.to_epsg() and 32601 <= epsg <= 32660
        assert dsm.transform == ortho.transform and dsm.transform.a == 0.25 and dsm.transform.e == -0.25
        assert (dsm.width, dsm.height) == (ortho.width, ortho.height)
        assert dsm.nodata == -9999.0 and dsm.dtypes == ("float32",) and dsm.overviews(1)
        assert ortho.count == 4 and ortho.dtypes == ("uint8",) * 4 and ortho.overviews(1)
        assert ortho.colorinterp[3].name == "alpha" and ortho.compression.name.lower() == "deflate"
        heights = dsm.read(1)
        alpha = ortho.read(4)
        rgb = ortho.read([1, 2, 3])
        transform = dsm.transform
    valid = heights != -9999.0
    # the DSM lies on the known terrain where the points are (|x|, |y| < 30 m); the grid also covers the
    # images' footprints, where the DSM is nodata beyond its fill distance and the orthophoto goes on
    rows, cols = np.nonzero(valid)
    east, north = rasterio.transform.xy(transform, rows, cols)
    enu = survey.frame.enu_from_utm(np.column_stack([east, north, heights[rows, cols]]), epsg)
    inside = np.all(np.abs(enu[:, :2]) < 29.5, axis=1)
    assert inside.sum() > 0.98 * (59 / 0.25) ** 2
    error = np.abs(enu[inside, 2] - survey.terrain.sample(enu[inside, 0], enu[inside, 1]))
    assert np.median(error) < 0.03 and np.percentile(error, 99) < 0.2
    assert (alpha == 255).mean() > 0.7  # the union of the 6 footprints is not the rectangle
    # the orthophoto is the terrain's texture: the rendered images' colours, not black or garbage
    assert rgb[:, alpha == 255].std() > 10 and 30 < rgb[:, alpha == 255].mean() < 230
    assert "EPSG:" in out and "orthophoto" in out
    section = json.loads((survey.root / "reports" / "orthophoto.json").read_text())
    assert section["crs"].startswith(f"EPSG:{epsg}") and section["gsd_m"] == 0.25
    assert section["cameras_over_orthophoto"].startswith("6 of 6")
    for name in ("orthophoto_cameras.png", "orthophoto_dsm.png"):
        path = survey.root / "reports" / name
        assert path.is_file() and 1000 < path.stat().st_size < 300_000


def test_export_las_and_laz_round_trip_with_crs_colours_and_temperature(survey, tmp_path, capsys) -> None:
    epsg = survey.frame.to_dict()["utm_epsg"]
    expected, _ = survey.frame.utm_from_enu(survey.dense_points)
    for name in ("points.las", "points.laz"):
        code, out, err = _main(["export", str(survey.root), "--las", "-o", str(tmp_path / name)], capsys)
        assert code == 0, err
        las = laspy.read(tmp_path / name)
        assert las.header.parse_crs().to_epsg() == epsg and las.header.version.minor == 4
        assert tuple(las.header.scales) == (0.001, 0.001, 0.001) and len(las.points) == len(expected)
        xyz = np.column_stack([las.x, las.y, las.z])
        assert np.abs(xyz - expected).max() <= 0.0005 + 1e-9  # millimetre integers
        np.testing.assert_array_equal(np.column_stack([las.red, las.green, las.blue]) // 257, survey.dense_colors)
        np.testing.assert_allclose(las.temperature, survey.dense_temperature)
        assert "dense points" in out and "temperature" in out


def test_sparse_fallback_warns_and_exports_the_model_points(tmp_path, capsys) -> None:
    ws = survey_workspace(tmp_path, dense=False)
    code, out, err = _main(["export", str(ws.root), "--las"], capsys)
    assert code == 0, err
    assert "no dense cloud" in err and "sparse points" in out
    las = laspy.read(ws.root / "products" / "points.laz")
    assert len(las.points) == len(ws.rec.points3d) and not hasattr(las, "temperature")


def test_errors_name_the_problem(tmp_path, capsys) -> None:
    ws = survey_workspace(tmp_path, dense=False, georeferenced=False)
    for argv in (["orthophoto", str(ws.root), "--dsm"], ["export", str(ws.root), "--las"]):
        code, _, err = _main(argv, capsys)
        assert code == 1 and "no GPS/GCP georeference" in err and "photogram georegister" in err
    code, _, err = _main(["orthophoto", str(ws.root)], capsys)  # planar route, no images
    assert code == 1 and "needs --images" in err
    (ws.root / "blocked").write_text("a file")
    code, _, err = _main(["orthophoto", str(ws.root), "--dsm", "-o", str(ws.root / "blocked" / "out")], capsys)
    assert code == 1 and "no GPS/GCP georeference" in err  # checked first: nothing is written
    with pytest.raises(SystemExit):
        main(["export", str(ws.root), "--las", "-o", str(tmp_path / "points.ply")])
    assert "give a .las or .laz file name" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no point"):
        write_las(tmp_path / "empty.las", np.zeros((0, 3)), 32632)


def test_an_unwritable_output_folder_is_refused_before_any_work(survey, capsys) -> None:
    (survey.root / "blocked").write_text("a file")
    code, _, err = _main(["orthophoto", str(survey.root), "--dsm", "-o", str(survey.root / "blocked")], capsys)
    assert code == 1 and "is a file, not a folder" in err
    code, _, err = _main(["export", str(survey.root), "--las", "-o", str(survey.root / "blocked" / "p.las")], capsys)
    assert code == 1 and "does not exist" in err
