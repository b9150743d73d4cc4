"""The true orthophoto (issue 21 part 4): the DSM hides the ground behind a box from the view that would
otherwise be chosen, so those cells are coloured from the other view; visibility by ray casting."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geo import LocalFrame
from photogram.products.dsm import make_dsm
from photogram.products.grid import GridToWorld
from photogram.products.orthophoto import OrthoOptions, ViewCache, occluded, plan_views, true_orthophoto

from .conftest import BOX, box_points, box_views

FRAME = LocalFrame(47.0, 8.0, 400.0)
COLOURS = {1: (0, 0, 255), 2: (0, 255, 0)}  # BGR: view 1 red, view 2 green


@pytest.fixture(scope="module")
def scene():
    utm, epsg = FRAME.utm_from_enu(box_points())
    dsm = make_dsm(utm, 0.25, epsg)
    rec = box_views()
    to_world = GridToWorld(dsm.grid, lambda p: FRAME.enu_from_utm(p, epsg), (0.0, BOX[3]))
    views = plan_views(rec, dsm.grid, dsm.heights, to_world, lambda p: FRAME.utm_from_enu(p, epsg)[0])
    rows, cols = np.mgrid[0:dsm.grid.height, 0:dsm.grid.width]
    east, north = dsm.grid.centres(rows, cols)
    enu = FRAME.enu_from_utm(np.column_stack([east.ravel(), north.ravel(), np.full(east.size, FRAME.height)]),
                             epsg).reshape(*east.shape, 3)
    return dsm, views, to_world, enu


def _run(scene, blend):
    dsm, views, to_world, _ = scene
    out = np.zeros((*dsm.grid.shape, 4), dtype=np.uint8)

    def sink(r, c, rgba):
        out[r:r + rgba.shape[0], c:c + rgba.shape[1]] = rgba

    images = ViewCache(lambda v: np.full((v.camera.height, v.camera.width, 3), COLOURS[v.image_id], np.uint8))
    result = true_orthophoto(dsm.heights, dsm.grid, views, to_world, images, sink,
                             OrthoOptions(blend=blend, tile=96, margin=16), keep_owner=True)
    return out, result


def test_the_dsm_of_the_box_scene_is_right(scene) -> None:
    dsm, _, _, enu = scene
    up = dsm.heights - FRAME.height
    top = (enu[..., 0] > BOX[0] + 0.5) & (enu[..., 0] < BOX[1] - 0.5) & (np.abs(enu[..., 1]) < BOX[2] - 0.5)
    ground = (np.abs(enu[..., 0] - 5) > 4.0) | (np.abs(enu[..., 1]) > BOX[2] + 0.5)
    assert np.abs(up[top] - BOX[3]).max() < 0.01 and np.abs(up[ground & (np.abs(enu[..., 0]) < 20)]).max() < 0.01


def test_cells_hidden_from_the_best_view_are_coloured_from_the_one_that_sees_them(scene) -> None:
    enu = scene[3]
    out, result = _run(scene, "none")
    x, y = enu[..., 0], enu[..., 1]
    # ground just east of the box: view 1 (above x = 0) is closer to nadir there but the box hides it
    behind_1 = (x > BOX[1] + 0.5) & (x < 11.0) & (np.abs(y) < 2.0)
    # ground just west of the box: view 2 (above x = 24) cannot see it
    behind_2 = (x > -5.0) & (x < BOX[0] - 0.5) & (np.abs(y) < 2.0)
    assert behind_1.sum() > 50 and behind_2.sum() > 50
    assert (result.owner[behind_1] == 2).all() and (result.owner[behind_2] == 1).all()
    np.testing.assert_array_equal(np.unique(out[behind_1].reshape(-1, 4), axis=0), [[0, 255, 0, 255]])
    np.testing.assert_array_equal(np.unique(out[behind_2].reshape(-1, 4), axis=0), [[255, 0, 0, 255]])
    # in the open, the more nadir view wins: view 1 at x < 12, view 2 at x > 12
    open_1, open_2 = (x < 0) & (x > -15) & (np.abs(y) > 8), (x > 13) & (x < 30) & (np.abs(y) > 8)
    assert (result.owner[open_1] == 1).all() and (result.owner[open_2] == 2).all()
    assert result.occluded_cells > behind_1.sum() and set(result.owners) == {1, 2}
    assert result.coloured == (out[..., 3] == 255).sum() and result.images_read == 2


def test_occlusion_by_ray_casting() -> None:
    z = np.zeros((40, 40), dtype=np.float32)
    z[10:20, 18:22] = 10.0  # a wall across columns 18..21
    rows = np.array([15, 15, 15, 5])
    cols = np.array([25, 10, 30, 25])
    h = np.zeros(4)
    camera = (15.0, 5.0, 20.0)  # west of the wall, 20 m up (1 m cells)
    hidden = occluded(z, rows, cols, h, camera, 0.1)
    # (15, 25): behind the wall; (15, 10): in front of it; (15, 30): farther behind, the ray rises
    # 0.8 m per cell and is still below the wall's 10 m where it crosses it; (5, 25): beside the wall
    assert hidden.tolist() == [True, False, True, False]
    assert occluded(z, rows[:1], cols[:1], h[:1], (15.0, 5.0, 200.0), 0.1).tolist() == [False]  # high above


def test_multiband_blend_covers_the_same_cells(scene) -> None:
    out, result = _run(scene, "multiband")
    none, _ = _run(scene, "none")
    np.testing.assert_array_equal(out[..., 3], none[..., 3])
    far = result.owner == 2
    assert np.median(out[far][:, 1]) > 200  # green where view 2 is best, away from the seam


def test_points_beyond_the_field_of_view_are_not_folded_back_by_the_distortion() -> None:
    from photogram.camera import Camera
    from photogram.products.grid import GroundGrid
    from photogram.scene.aerial import _nadir_pose
    from photogram.scene.reconstruction import Image, Reconstruction

    # a poor self-calibration, k1 = -0.1: the distortion polynomial r (1 + k1 r²) turns back at r = 1.83
    # (the image corners, r = 1.41 distorted, are beyond its reach, so the footprint's corners are
    # unknown) and sends a ring of ground 90-170 m from the nadir of a camera 50 m up into the image
    rec = Reconstruction()
    camera = Camera("SIMPLE_RADIAL", 200, 200, [100.0, 100.0, 100.0, -0.1])
    rec.add_camera(camera, 1)
    rec.add_image(Image(1, "view.png", 1, _nadir_pose(np.array([0.0, 0.0, 50.0]), 0.0, np.zeros(3))))
    grid = GroundGrid(-200.0, 200.0, 2.0, 200, 200, 32632)  # an identity CRS: world = (easting, northing, h)
    heights = np.zeros(grid.shape, dtype=np.float32)
    to_world = GridToWorld(grid, lambda p: np.asarray(p, dtype=np.float64), (0.0, 1.0))
    views = plan_views(rec, grid, heights, to_world, lambda p: np.asarray(p, dtype=np.float64))
    out = np.zeros((*grid.shape, 4), dtype=np.uint8)

    def sink(r, c, rgba):
        out[r:r + rgba.shape[0], c:c + rgba.shape[1]] = rgba

    images = ViewCache(lambda v: np.full((v.camera.height, v.camera.width, 3), 200, np.uint8))
    true_orthophoto(heights, grid, views, to_world, images, sink, OrthoOptions(blend="none", tile=64, margin=8))
    rows, cols = np.mgrid[0:grid.height, 0:grid.width]
    east, north = grid.centres(rows, cols)
    uv = camera.img_from_cam(rec.images[1].cam_from_world.apply(np.column_stack([east.ravel(), north.ravel(),
                                                                                  np.zeros(east.size)])))
    folded = (np.hypot(east, north) > 120).ravel() & np.all((uv > 0) & (uv < 200), axis=1)
    assert folded.sum() > 100  # the polynomial does fold those cells into the image
    alpha = out[..., 3].ravel()
    assert not alpha[folded].any() and alpha[(np.hypot(east, north) < 40).ravel()].all()


def test_a_cell_no_view_sees_takes_the_best_view_only_when_asked() -> None:
    from photogram.camera import Camera
    from photogram.products.grid import GroundGrid
    from photogram.scene.aerial import _nadir_pose
    from photogram.scene.reconstruction import Image, Reconstruction

    rec = Reconstruction()
    rec.add_camera(Camera("PINHOLE", 200, 200, [100.0, 100.0, 100.0, 100.0]), 1)
    for k, x in enumerate((-60.0, 60.0)):  # both 60 m beside a 10 m deep, 2 m wide pit, 60 m up
        rec.add_image(Image(k + 1, f"v{k}.png", 1, _nadir_pose(np.array([x, 0.0, 60.0]), 0.0, np.zeros(3))))
    grid = GroundGrid(-100.0, 100.0, 2.0, 100, 100, 32632)
    heights = np.zeros(grid.shape, dtype=np.float32)
    heights[50, 50] = -10.0
    identity = lambda p: np.asarray(p, dtype=np.float64)  # noqa: E731
    to_world = GridToWorld(grid, identity, (-10.0, 0.0))
    views = plan_views(rec, grid, heights, to_world, identity)
    for fill, expected in ((True, 255), (False, 0)):
        out = np.zeros((*grid.shape, 4), dtype=np.uint8)

        def sink(r, c, rgba, out=out):
            out[r:r + rgba.shape[0], c:c + rgba.shape[1]] = rgba

        images = ViewCache(lambda v: np.full((v.camera.height, v.camera.width, 3), 90, np.uint8))
        result = true_orthophoto(heights, grid, views, to_world, images, sink,
                                 OrthoOptions(blend="none", tile=64, margin=8, fill_unseen=fill))
        assert out[50, 50, 3] == expected and out[50, 52, 3] == 255
        assert result.unseen_cells == (1 if fill else 0)
