"""Incremental mapping of the Strecha scenes with the ground-truth K (issue 4 targets): every image
registered, median pairwise relative rotation error ≤ 0.1°, camera-centre RMSE after Sim3 ≤ 10 mm."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import STRECHA_SCENES
from photogram.geometry.rigid import umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.reconstruction import Image
from photogram.sfm.incremental import MapperOptions, incremental_mapping

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("scene", STRECHA_SCENES)
def test_incremental_mapping_with_known_intrinsics(scene: str, strecha_views, strecha_matches) -> None:
    views = strecha_views[scene]
    camera = Camera.from_calibration_matrix(views[0].calibration_matrix, views[0].width, views[0].height)
    images = {k + 1: Image(k + 1, v.name, 1, None, v.features.xy) for k, v in enumerate(views)}
    geometries = {}
    for a, b in itertools.combinations(range(len(views)), 2):
        matches = strecha_matches(scene, a, b)
        geometries[(a + 1, b + 1)] = estimate_two_view_geometry(views[a].features.xy, views[b].features.xy, matches,
                                                                camera, camera, TwoViewGeometryOptions(max_error=4.0))
    models, report = incremental_mapping({1: camera}, images, geometries,
                                         MapperOptions(refine_focal=False, refine_extra=False))
    rec = models[0]
    ids = rec.registered_image_ids()
    centers = np.stack([rec.images[i].cam_from_world.projection_center() for i in ids])
    truth = np.stack([views[i - 1].cam_from_world.projection_center() for i in ids])
    sim = umeyama(centers, truth)
    rmse = float(np.sqrt(np.mean(np.sum((sim.apply(centers) - truth) ** 2, axis=1))))
    errors = []
    for i, j in itertools.combinations(ids, 2):
        estimate = rec.images[j].cam_from_world * rec.images[i].cam_from_world.inverse()
        truth_ij = views[j - 1].cam_from_world * views[i - 1].cam_from_world.inverse()
        errors.append(relative_rotation_error_deg(estimate.rotation, truth_ij.rotation))
    print(f"\n  {scene}: {len(ids)}/{len(views)} registered, {len(rec.points3d)} points, mean reprojection "
          f"{rec.mean_reprojection_error():.3f} px, relative rotation median {np.median(errors):.4f} deg, "
          f"centre RMSE {rmse * 1e3:.2f} mm")
    assert len(ids) == len(views), report.unregistered_reasons
    assert np.median(errors) <= 0.1
    assert rmse <= 0.010
