"""Uncalibrated reconstruction of the Strecha scenes (issue 6 targets), no intrinsics given: every
image registered, focal length within 0.5 % of the ground-truth K, camera-centre RMSE after Sim3
≤ 10 mm, median relative rotation error ≤ 0.2°.

SIFT runs on images downscaled to 1600 px, but the keypoints are stored in full-resolution pixels
(3072 x 2048), so the recovered focal length is compared with the full-resolution K directly. The
camera handed in carries only the image size: its focal length (COLMAP's 1.2 x max(w, h) guess) is
wrong by 34 % and the projective route must not use it.
"""

from __future__ import annotations

import itertools

import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import STRECHA_SCENES
from photogram.evaluation import GroundTruthCamera, evaluate
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.reconstruction import Image
from photogram.sfm.projective import uncalibrated_mapping

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("scene", STRECHA_SCENES)
def test_uncalibrated_reconstruction(scene: str, strecha_views, strecha_matches) -> None:
    views = strecha_views[scene]
    w, h = views[0].width, views[0].height
    guess = Camera("SIMPLE_RADIAL", w, h, [1.2 * max(w, h), w / 2, h / 2, 0.0])
    images = {k + 1: Image(k + 1, v.name, 1, None, v.features.xy) for k, v in enumerate(views)}
    geometries, matches = {}, {}
    # both scenes are sequences along an arc: each image with its next 4 (far pairs share few points)
    for a, b in itertools.combinations(range(len(views)), 2):
        if b - a > 4:
            continue
        m = strecha_matches(scene, a, b)
        matches[(a + 1, b + 1)] = m
        geometries[(a + 1, b + 1)] = estimate_two_view_geometry(views[a].features.xy, views[b].features.xy, m,
                                                                None, None, TwoViewGeometryOptions(max_error=4.0))
    models, report = uncalibrated_mapping({1: guess}, images, geometries, matches=matches)
    truth = {v.name: GroundTruthCamera(v.cam_from_world, float(v.calibration_matrix[0, 0])) for v in views}
    result = evaluate(models[0], truth)
    print(f"\n  {scene} without intrinsics:\n" + "\n".join("  " + line for line in report.lines()) + "\n"
          + result.table())
    assert report.route == "projective", report.fallback_reason
    assert result.num_registered == len(views)
    assert result.focal_error_median_rel <= 0.005
    assert result.centre_rmse <= 0.010
    assert result.relative_rotation_error_median_deg <= 0.2
