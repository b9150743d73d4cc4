"""The ground grid and the DSM (issue 21 part 4): cell geometry, the exact-lattice map to the world
frame, DSM heights on a synthetic survey's known terrain with outliers and holes, and the GeoTIFF."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geo import LocalFrame
from photogram.products.dsm import NODATA, fill_holes, make_dsm, remove_spikes, write_dsm
from photogram.products.grid import GridToWorld, GroundGrid
from photogram.scene.aerial import SurveyOptions, make_survey


def test_grid_cells_centres_and_transform() -> None:
    grid = GroundGrid.covering(np.array([500000.3, 4500000.1]), np.array([500010.0, 4500004.9]), 0.5, 32617)
    assert (grid.x0, grid.y1, grid.width, grid.height) == (500000.0, 4500005.0, 20, 10)
    assert grid.bounds == (500000.0, 4500000.0, 500010.0, 4500005.0)
    east, north = grid.centres(np.array([0, 9]), np.array([0, 19]))
    np.testing.assert_allclose(east, [500000.25, 500009.75])
    np.testing.assert_allclose(north, [4500004.75, 4500000.25])
    rows, cols, inside = grid.index(east, north)
    assert rows.tolist() == [0, 9] and cols.tolist() == [0, 19] and inside.all()
    t = grid.transform()  # GDAL's affine: the corner of cell (0, 0) and -gsd along rows
    assert (t.a, t.b, t.c, t.d, t.e, t.f) == (0.5, 0.0, 500000.0, 0.0, -0.5, 4500005.0)
    with pytest.raises(ValueError, match="GSD"):
        GroundGrid(0.0, 0.0, 0.0, 1, 1, 32617)


def test_grid_to_world_matches_the_exact_transform_to_micrometres() -> None:
    frame = LocalFrame(41.036, -83.305, 280.0)
    utm, epsg = frame.utm_from_enu(np.array([[-300.0, -250.0, 0.0], [300.0, 250.0, 0.0]]))
    grid = GroundGrid.covering(utm[0], utm[1], 0.3, epsg)
    to_world = GridToWorld(grid, lambda p: frame.enu_from_utm(p, epsg), (270.0, 300.0))
    rng = np.random.default_rng(0)
    rows, cols = rng.integers(0, grid.height, 500), rng.integers(0, grid.width, 500)
    heights = rng.uniform(265.0, 310.0, 500)  # also a little outside the lattice's heights
    east, north = grid.centres(rows, cols)
    exact = frame.enu_from_utm(np.column_stack([east, north, heights]), epsg)
    assert np.abs(to_world(rows, cols, heights) - exact).max() < 1e-5  # (9.6 m lattice)² / 8R = 2 µm
    back, _ = frame.utm_from_enu(exact, epsg)  # LocalFrame.enu_from_utm inverts utm_from_enu
    np.testing.assert_allclose(back, np.column_stack([east, north, heights]), atol=1e-6)


def _terrain_points(rng, spacing=0.3, outliers=0.01):
    """Points on a synthetic survey's terrain (UTM), a 4 x 3 m hole, and gross outliers."""
    survey, terrain = make_survey(SurveyOptions(num_images=6, width=240, height=180, focal_px=200.0, altitude_m=40.0,
                                                relief_m=6.0, seed=2))
    frame = survey.frame()
    g = np.arange(-40, 40, spacing)
    x, y = (a.ravel() + rng.normal(0, 0.05 * spacing, a.size) for a in np.meshgrid(g, g))
    keep = ~((np.abs(x - 10) < 2) & (np.abs(y + 5) < 1.5))
    x, y = x[keep], y[keep]
    z = terrain.sample(x, y) + rng.normal(0, 0.01, x.size)
    bad = rng.random(x.size) < outliers
    z[bad] += rng.choice([-25.0, 25.0], bad.sum())
    utm, epsg = frame.utm_from_enu(np.column_stack([x, y, z]))
    return utm, epsg, frame, terrain


def test_dsm_recovers_known_terrain_heights_without_outliers_and_fills_small_holes(tmp_path) -> None:
    utm, epsg, frame, terrain = _terrain_points(np.random.default_rng(4))
    dsm = make_dsm(utm, 0.5, epsg)
    assert dsm.grid.epsg == epsg and dsm.grid.gsd == 0.5
    assert dsm.stats["points_rejected_block"] + dsm.stats["points_rejected_cell"] > 0.8 * 0.01 * len(utm)
    rows, cols = np.nonzero(dsm.valid())
    east, north = dsm.grid.centres(rows, cols)
    h = dsm.heights[rows, cols].astype(np.float64)
    enu = frame.enu_from_utm(np.column_stack([east, north, h]), epsg)
    truth_up = terrain.sample(enu[:, 0], enu[:, 1])
    error = np.abs(enu[:, 2] - truth_up)  # the DSM point's ENU height above the true terrain under it
    assert np.median(error) < 0.02 and np.percentile(error, 99.9) < 0.15 and error.max() < 0.5
    # the hole (4 x 3 m, within the fill distance) is filled, smoothly
    hole = (np.abs(enu[:, 0] - 10) < 1.5) & (np.abs(enu[:, 1] + 5) < 1.0)
    assert hole.sum() > 10 and dsm.filled[rows[hole], cols[hole]].all() and error[hole].max() < 0.2
    # heights are ellipsoidal: terrain up + the frame's origin height (minus the Earth's curvature)
    assert abs(np.median(h) - (frame.height + np.median(truth_up))) < 0.5

    path = write_dsm(tmp_path / "dsm.tif", dsm)
    import rasterio

    with rasterio.open(path) as ds:
        assert ds.crs.to_epsg() == epsg and ds.dtypes == ("float32",) and ds.nodata == NODATA
        assert ds.transform == dsm.grid.transform() and (ds.width, ds.height) == (dsm.grid.width, dsm.grid.height)
        assert ds.overviews(1) == [2] or len(ds.overviews(1)) >= 1
        assert ds.compression.name.lower() == "deflate" and ds.profile["tiled"]
        assert "ellipsoid" in ds.tags()["HEIGHTS"] and ds.units == ("metre",)
        data = ds.read(1)
    np.testing.assert_array_equal(data == NODATA, ~dsm.valid())
    np.testing.assert_allclose(data[dsm.valid()], dsm.heights[dsm.valid()])
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary file left


def test_spikes_go_and_edges_stay() -> None:
    z = np.zeros((20, 20), dtype=np.float32)
    z[5:12, 5:12] = 10.0  # a roof: its corners and edges have support
    z[15, 15] = 30.0  # a spike
    z[2, 15] = -20.0  # a pit
    out, removed = remove_spikes(z, 1.0)
    assert removed == 2 and np.isnan(out[15, 15]) and np.isnan(out[2, 15])
    assert np.array_equal(out[5:12, 5:12], z[5:12, 5:12])


def test_fill_holes_up_to_the_distance_only() -> None:
    z = np.full((60, 60), np.nan, dtype=np.float32)
    z[:, :20] = 5.0
    z[30, 40] = 5.0
    out, filled = fill_holes(z, 6.0)
    assert np.isfinite(out[:, :26]).all() and np.isnan(out[:, 50:]).all() and np.isnan(out[:20, 30:]).all()
    assert filled[:, 20:26].all() and not filled[:, :20].any()
    np.testing.assert_allclose(out[np.isfinite(out)], 5.0, atol=1e-4)
