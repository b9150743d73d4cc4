"""Source views and depth ranges from the sparse model; plane-sweep depth and normal maps."""

from __future__ import annotations

import numpy as np

from photogram.dense.neighbours import NeighbourOptions, depth_ranges, select_neighbours, view_selection_scores
from photogram.dense.planesweep import PlaneSweepOptions, normals_from_depth, plane_sweep_depth, sweep_depths
from photogram.geometry.rigid import Rigid3
from photogram.scene.reconstruction import Image


def test_neighbours_prefer_nearby_views_and_skip_isolated_images(dense_scene) -> None:
    rec = dense_scene.reconstruction
    neighbours = select_neighbours(rec, NeighbourOptions(max_neighbours=2))
    assert all(len(v) == 2 for v in neighbours.values())
    assert set(neighbours[3]) == {2, 4}  # the middle view's nearest on both sides
    _, scores = view_selection_scores(rec)
    assert np.all(np.diag(scores) == 0) and np.all(scores >= 0)
    # an image that shares no sparse point with the others gets no neighbour
    rec2 = type(rec)(dict(rec.cameras), dict(rec.images), dict(rec.points3d))
    rec2.add_image(Image(99, "alone.png", 1, Rigid3(np.eye(3), np.array([0.0, 0.0, 50.0])), np.zeros((0, 2))))
    assert select_neighbours(rec2)[99] == []


def test_depth_ranges_bracket_the_true_depth(dense_scene) -> None:
    ranges = depth_ranges(dense_scene.reconstruction, margin=0.2)
    for iid, (near, far) in ranges.items():
        truth = dense_scene.depths[iid]
        assert near <= np.nanpercentile(truth, 2) and far >= np.nanpercentile(truth, 98)


def test_plane_sweep_depth_and_normals(dense_scene) -> None:
    sc = dense_scene
    ref, sources = 3, [2, 4, 1, 5]
    truth = sc.depths[ref]
    depth_range = (0.8 * np.nanmin(truth), 1.2 * np.nanmax(truth))
    planes = sweep_depths(sc.camera, sc.poses[ref], [sc.camera] * 4, [sc.poses[s] for s in sources], depth_range)
    assert np.all(np.diff(planes) > 0) and planes[0] == depth_range[0]
    dm = plane_sweep_depth(sc.images[ref], sc.camera, sc.poses[ref], [sc.images[s] for s in sources],
                           [sc.camera] * 4, [sc.poses[s] for s in sources], depth_range, PlaneSweepOptions())
    ok = np.isfinite(dm.depth) & np.isfinite(truth)
    rel = np.abs(dm.depth[ok] - truth[ok]) / truth[ok]
    assert ok.sum() > 0.7 * np.isfinite(truth).sum()
    assert np.median(rel) < 0.005
    assert np.mean(rel < 0.01) > 0.75  # the raw depth map; fusion removes most of the rest
    # normals of the true depth: every surface of the room is axis-aligned in the world
    n_true = normals_from_depth(truth.astype(np.float32), sc.camera)
    world = n_true.reshape(-1, 3) @ sc.poses[ref].rotation  # camera -> world
    assert np.nanmedian(np.max(np.abs(world), axis=1)) > 0.999
    # the estimated normals agree with the true ones on most valid pixels
    cosine = np.sum(dm.normal * n_true, axis=2)
    assert np.nanmedian(cosine) > 0.9
