"""Drone attitude (photogram.attitude): the gimbal and airframe conventions in ENU, the robust mean
rotation, and the camera's mounting rotation fitted back from registered rotations."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.attitude import (
    estimate_boresight,
    predicted_cam_from_world,
    robust_mean_rotation,
    world_from_airframe_camera,
    world_from_gimbal_camera,
)
from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp

EAST, NORTH, UP = np.eye(3)


def _axes(world_from_cam):
    """(optical axis, image-top direction) in the world."""
    return world_from_cam[:, 2], -world_from_cam[:, 1]


def test_gimbal_convention():
    axis, top = _axes(world_from_gimbal_camera(0.0, -90.0, 0.0))
    np.testing.assert_allclose(axis, -UP, atol=1e-12)  # pitch -90: straight down
    np.testing.assert_allclose(top, NORTH, atol=1e-12)  # the image top towards the yaw
    axis, top = _axes(world_from_gimbal_camera(90.0, 0.0, 0.0))
    np.testing.assert_allclose(axis, EAST, atol=1e-12)  # yaw clockwise from north, horizontal view
    np.testing.assert_allclose(top, UP, atol=1e-12)
    axis, _ = _axes(world_from_gimbal_camera(0.0, -60.0, 0.0))
    assert np.degrees(np.arccos(-axis @ UP)) == pytest.approx(30.0)  # 30 deg from the vertical, ahead
    assert axis @ NORTH > 0


def test_airframe_convention():
    axis, top = _axes(world_from_airframe_camera(0.0, 0.0, 0.0))
    np.testing.assert_allclose(axis, -UP, atol=1e-12)
    np.testing.assert_allclose(top, NORTH, atol=1e-12)  # the image top towards the nose
    _, top = _axes(world_from_airframe_camera(90.0, 0.0, 0.0))
    np.testing.assert_allclose(top, EAST, atol=1e-12)  # heading east
    # banking right (right wing down) turns the belly, and a camera looking out of it, to the left
    axis, _ = _axes(world_from_airframe_camera(0.0, 0.0, 10.0))
    assert axis @ EAST < 0 and np.degrees(np.arccos(-axis @ UP)) == pytest.approx(10.0)
    axis, _ = _axes(world_from_airframe_camera(0.0, 10.0, 0.0))  # nose up: the belly faces ahead
    assert axis @ NORTH > 0 and np.degrees(np.arccos(-axis @ UP)) == pytest.approx(10.0)


def test_robust_mean_rotation_ignores_outliers():
    rng = np.random.default_rng(0)
    centre = so3_exp(np.array([0.3, -0.2, 1.0]))
    good = so3_exp(rng.normal(scale=np.radians(1.0), size=(40, 3))) @ centre
    bad = so3_exp(rng.normal(scale=2.0, size=(10, 3))) @ centre
    mean = robust_mean_rotation(np.concatenate([good, bad]))
    assert relative_rotation_error_deg(mean, centre) < 0.5


def test_mounting_rotation_and_attitude_accuracy_are_recovered():
    """A camera bolted a quarter turn and 3 deg off the airframe; attitudes with 2 deg of noise and two
    wrong records: the mounting, the noise level and the prediction come back."""
    rng = np.random.default_rng(1)
    mount = so3_exp(np.array([0.0, 0.0, np.pi / 2])) @ so3_exp(np.radians([3.0, 0.0, 0.0]))
    n = 30
    nominal = np.array([world_from_airframe_camera(h, p, r) for h, p, r in
                        zip(rng.uniform(0, 360, n), rng.normal(0, 5, n), rng.normal(0, 5, n), strict=True)])
    true_world_from_cam = nominal @ mount
    noise = so3_exp(rng.normal(scale=np.radians(2.0) / np.sqrt(3), size=(n, 3)))
    measured_nominal = noise @ nominal
    measured_nominal[:2] = so3_exp(np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 0.0]])) @ nominal[:2]  # wrong records
    cam_from_world = np.transpose(true_world_from_cam, (0, 2, 1))
    fit = estimate_boresight(measured_nominal, cam_from_world, [f"img{k}" for k in range(n)])
    assert relative_rotation_error_deg(fit.nominal_from_cam, mount) < 1.0
    assert 1.0 < fit.sigma_deg < 4.0
    assert fit.residual_deg[:2].min() > 30
    predicted = predicted_cam_from_world(measured_nominal[2:], fit)
    assert np.median(relative_rotation_error_deg(predicted, cam_from_world[2:])) < 3.0
    with pytest.raises(ValueError, match=">= 3"):
        estimate_boresight(nominal[:2], cam_from_world[:2], ["a", "b"])
