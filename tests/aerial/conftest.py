"""Shared builders of the aerial tests: a small nadir block with known truth as a Reconstruction."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geo import PositionPriors
from photogram.geometry.rigid import Sim3
from photogram.geometry.rotation import so3_exp
from photogram.scene.aerial import _nadir_pose
from photogram.scene.reconstruction import Image, Reconstruction


def nadir_block(rng: np.random.Generator, rows: int = 3, cols: int = 5, altitude: float = 60.0,
                noise_px: float = 0.3, num_points: int = 600):
    """(truth Reconstruction, true centres (N, 3)): a rows x cols grid of nadir cameras over a gently
    rolling ground, every point observed where it projects inside the image."""
    camera = Camera("SIMPLE_RADIAL", 640, 480, [500.0, 320.0, 240.0, 0.0])
    centres = np.array([[20.0 * c, 25.0 * r, altitude] for r in range(rows) for c in range(cols)])
    centres[:, :2] += rng.normal(0, 0.5, size=(len(centres), 2))
    poses = [_nadir_pose(c, 0.0, rng.normal(0, 0.01, 3)) for c in centres]
    lo, hi = centres[:, :2].min(axis=0) - 25, centres[:, :2].max(axis=0) + 25
    xy = rng.uniform(lo, hi, size=(num_points, 2))
    points = np.column_stack([xy, 2.0 * np.sin(xy[:, 0] / 15.0) + 1.5 * np.cos(xy[:, 1] / 11.0)])
    rec = Reconstruction()
    rec.add_camera(camera, 1)
    observed: list[list[tuple[int, int]]] = [[] for _ in range(num_points)]
    for k, pose in enumerate(poses):
        uv = camera.img_from_cam(pose.apply(points))
        inside = np.flatnonzero((uv[:, 0] > 0) & (uv[:, 0] < 640) & (uv[:, 1] > 0) & (uv[:, 1] < 480))
        kp = uv[inside] + rng.normal(0, noise_px, size=(len(inside), 2))
        rec.add_image(Image(k + 1, f"img{k:03d}.jpg", 1, pose, kp))
        for j, p in enumerate(inside):
            observed[p].append((k + 1, j))
    for p, obs in enumerate(observed):
        if len(obs) >= 2:
            rec.add_point3d(points[p], np.array([o[0] for o in obs]), np.array([o[1] for o in obs]))
    return rec, centres


@pytest.fixture
def block():
    return nadir_block(np.random.default_rng(3))


def scrambled(rec: Reconstruction) -> Reconstruction:
    """The model in an arbitrary similarity frame (as SfM gives it)."""
    import copy

    from photogram.georef import transform_reconstruction

    out = copy.deepcopy(rec)
    transform_reconstruction(out, Sim3(0.037, so3_exp(np.array([0.4, -1.2, 2.0])), np.array([3.0, -7.0, 1.0])))
    return out


def gps_priors(rng, centres, sigma=(2.0, 2.0, 4.0), outlier: int | None = None) -> tuple[PositionPriors, np.ndarray]:
    """Priors for images 1..N: truth + N(0, σ²), one image 100 m off east when ``outlier`` is given."""
    gps = centres + rng.normal(size=centres.shape) * np.asarray(sigma)
    if outlier is not None:
        gps[outlier, 0] += 100.0
    cov = np.repeat(np.diag(np.square(sigma))[None], len(centres), axis=0)
    return PositionPriors(np.arange(1, len(centres) + 1), gps, cov), gps
