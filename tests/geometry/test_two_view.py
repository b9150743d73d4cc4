"""Two-view verification picks the model that explains the pair: E, F, H (planar) or pure rotation."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp
from photogram.geometry.two_view import (
    TwoViewGeometryOptions,
    estimate_two_view_geometry,
    gric,
    rotation_from_correspondences,
)
from photogram.scene.synthetic import random_two_view_scene
from photogram.scene.two_view_geometry import TwoViewConfiguration


def _verify(scene, calibrated: bool = True, **kw):
    n = len(scene.points1)
    matches = np.column_stack([np.arange(n), np.arange(n)])
    cams = (scene.camera1, scene.camera2) if calibrated else (None, None)
    return estimate_two_view_geometry(scene.points1, scene.points2, matches, *cams,
                                      options=TwoViewGeometryOptions(**kw))


SELECTION = pytest.mark.parametrize("selection", ["inlier_ratio", "gric"])


@SELECTION
def test_general_scene_is_calibrated_with_pose(selection) -> None:
    scene = random_two_view_scene(np.random.default_rng(0), 300, noise_px=0.5, outlier_ratio=0.3)
    geometry = _verify(scene, model_selection=selection)
    assert geometry.config == TwoViewConfiguration.CALIBRATED
    assert relative_rotation_error_deg(geometry.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation) < 0.5
    assert geometry.tri_angle > np.radians(1.0)
    inlier_rows = geometry.inlier_matches[:, 0]
    assert np.mean(scene.inlier_mask[inlier_rows]) > 0.97
    assert geometry.E is not None and geometry.F is not None and geometry.H is not None


@SELECTION
def test_general_scene_without_cameras_is_uncalibrated(selection) -> None:
    scene = random_two_view_scene(np.random.default_rng(1), 300, noise_px=0.5, outlier_ratio=0.3)
    geometry = _verify(scene, calibrated=False, model_selection=selection)
    assert geometry.config == TwoViewConfiguration.UNCALIBRATED
    assert geometry.cam2_from_cam1 is None
    assert geometry.num_inliers >= 0.6 * len(scene.points1)


@SELECTION
def test_planar_scene_is_planar_with_pose(selection) -> None:
    scene = random_two_view_scene(np.random.default_rng(2), 300, noise_px=0.5, outlier_ratio=0.2, planar=True)
    geometry = _verify(scene, model_selection=selection)
    assert geometry.config == TwoViewConfiguration.PLANAR
    assert relative_rotation_error_deg(geometry.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation) < 1.0
    t_true = scene.cam2_from_cam1.translation / np.linalg.norm(scene.cam2_from_cam1.translation)
    assert np.degrees(np.arccos(np.clip(geometry.cam2_from_cam1.translation @ t_true, -1, 1))) < 5.0


@SELECTION
def test_pure_rotation_is_panoramic_and_not_triangulated(selection) -> None:
    scene = random_two_view_scene(np.random.default_rng(3), 300, noise_px=0.5, outlier_ratio=0.2, pure_rotation=True)
    geometry = _verify(scene, model_selection=selection)
    assert geometry.config == TwoViewConfiguration.PANORAMIC
    assert geometry.tri_angle == 0.0
    assert np.all(geometry.cam2_from_cam1.translation == 0)
    assert relative_rotation_error_deg(geometry.cam2_from_cam1.rotation, scene.cam2_from_cam1.rotation) < 0.5


def test_random_matches_are_degenerate() -> None:
    rng = np.random.default_rng(4)
    scene = random_two_view_scene(rng, 200)
    p2 = rng.uniform(0, [scene.camera1.width, scene.camera1.height], size=(200, 2))
    matches = np.column_stack([np.arange(200), np.arange(200)])
    geometry = estimate_two_view_geometry(scene.points1, p2, matches, scene.camera1, scene.camera2,
                                          TwoViewGeometryOptions(max_error=1.0))
    assert geometry.config == TwoViewConfiguration.DEGENERATE
    assert geometry.num_inliers == 0


def test_too_few_matches_and_bad_indices() -> None:
    scene = random_two_view_scene(np.random.default_rng(5), 10)
    geometry = _verify(scene)
    assert geometry.config == TwoViewConfiguration.DEGENERATE
    with pytest.raises(ValueError, match="outside the keypoints"):
        estimate_two_view_geometry(scene.points1, scene.points2, np.array([[0, 99]]), scene.camera1, scene.camera2)


def test_inverted_geometry() -> None:
    scene = random_two_view_scene(np.random.default_rng(6), 200, noise_px=0.3)
    geometry = _verify(scene)
    back = geometry.inverted()
    assert np.array_equal(back.inlier_matches, geometry.inlier_matches[:, ::-1])
    composed = back.cam2_from_cam1 * geometry.cam2_from_cam1
    assert np.allclose(composed.rotation, np.eye(3)) and np.allclose(composed.translation, 0, atol=1e-12)


@pytest.mark.parametrize("kind", ["general", "planar", "rotation"])
def test_gric_selection_over_many_scenes(kind) -> None:
    """GRIC picks the generating model (E, H or pure rotation) in at least 19 of 20 random scenes
    (σ = 0.5 px, 20 % outliers; the COLMAP inlier-ratio rule is run alongside for the record)."""
    expected = {"general": {TwoViewConfiguration.CALIBRATED}, "rotation": {TwoViewConfiguration.PANORAMIC},
                "planar": {TwoViewConfiguration.PLANAR, TwoViewConfiguration.PLANAR_OR_PANORAMIC}}[kind]
    hits = {"gric": 0, "inlier_ratio": 0}
    for seed in range(20):
        scene = random_two_view_scene(np.random.default_rng(100 + seed), 150, noise_px=0.5, outlier_ratio=0.2,
                                      planar=kind == "planar", pure_rotation=kind == "rotation")
        for selection in hits:
            hits[selection] += _verify(scene, model_selection=selection).config in expected
    print(f"{kind}: GRIC {hits['gric']}/20, inlier ratio {hits['inlier_ratio']}/20")
    assert hits["gric"] >= 19


def test_gric_formula_and_rotation_fit() -> None:
    # hand computation: N = 3, σ = 1, d = 2, k = 8: ρ = (0.25, 4 (capped 4), 4 (inf, capped))
    value = gric(np.array([0.5, 3.0, np.inf]), 1.0, 2, 8)
    assert value == pytest.approx(0.25 + 4 + 4 + np.log(4) * 2 * 3 + np.log(12) * 8)
    # the cap of F (d = 3) is 2
    assert gric(np.array([10.0]), 1.0, 3, 7) == pytest.approx(2 + np.log(4) * 3 + np.log(4) * 7)
    with pytest.raises(ValueError, match="sigma"):
        gric(np.ones(3), 0.0, 2, 8)
    with pytest.raises(ValueError, match="model_selection"):
        TwoViewGeometryOptions(model_selection="aic")
    rng = np.random.default_rng(0)
    R = so3_exp(np.array([0.1, -0.2, 0.05]))
    b1 = np.c_[rng.uniform(-0.5, 0.5, (50, 2)), np.ones(50)]
    b2 = b1 @ R.T
    R_est = rotation_from_correspondences(b1[:, :2] / b1[:, 2:], b2[:, :2] / b2[:, 2:])
    assert relative_rotation_error_deg(R_est, R) < 1e-8
