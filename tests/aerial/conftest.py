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


def gps_workspace(tmp_path, rec: Reconstruction, centres: np.ndarray, frame, noise_m: float = 0.05):
    """A workspace folder holding ``rec`` as ``sparse/0`` and a database whose images have WGS84 GPS
    priors at ``centres`` (ENU of ``frame``) + N(0, ``noise_m``²)."""
    from photogram.io.colmap_db import ColmapDatabase, PosePrior, PosePriorCoordinateSystem
    from photogram.io.colmap_model import write_model

    ws = tmp_path / "ws"
    write_model(rec, ws / "sparse" / "0")
    (ws / "reports").mkdir(parents=True)
    db = ColmapDatabase(ws / "database.db")
    camera_id = db.add_camera(rec.cameras[1])
    gps = frame.wgs84_from_enu(centres + np.random.default_rng(0).normal(0, noise_m, centres.shape))
    for image_id in sorted(rec.images):
        assert db.add_image(rec.images[image_id].name, camera_id) == image_id
        db.add_pose_prior(image_id, PosePrior(gps[image_id - 1], np.diag([noise_m ** 2] * 3),
                                              coordinate_system=PosePriorCoordinateSystem.WGS84))
    db.close()
    return ws
