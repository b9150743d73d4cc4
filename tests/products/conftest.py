"""Builders of the aerial-product tests: a box on flat ground seen by two nadir views, and a small
georeferenced workspace of a rendered synthetic survey (:mod:`photogram.scene.aerial`) with known terrain."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.camera import Camera
from photogram.geo import LocalFrame
from photogram.scene.aerial import SurveyOptions, Terrain, _nadir_pose, make_survey, render_survey
from photogram.scene.reconstruction import Image, Reconstruction

#: The box of :func:`box_scene`: x in (2, 8), |y| < 3 (ENU metres), 15 m high on ground at 0.
BOX = (2.0, 8.0, 3.0, 15.0)


def box_points(extent: float = 25.0, spacing: float = 0.125) -> np.ndarray:
    """(N, 3) ENU points every ``spacing`` metres on flat ground (z = 0) with the :data:`BOX` on it."""
    xs = np.arange(-extent, extent, spacing) + spacing / 2
    x, y = np.meshgrid(xs, xs)
    top = (x > BOX[0]) & (x < BOX[1]) & (np.abs(y) < BOX[2])
    return np.column_stack([x.ravel(), y.ravel(), np.where(top, BOX[3], 0.0).ravel()])


def box_views() -> Reconstruction:
    """Two nadir PINHOLE views 50 m up: image 1 above (0, 0), image 2 above (24, 0) (ENU)."""
    rec = Reconstruction()
    rec.add_camera(Camera("PINHOLE", 200, 200, [100.0, 100.0, 100.0, 100.0]), 1)
    for k, centre in enumerate([(0.0, 0.0, 50.0), (24.0, 0.0, 50.0)]):
        rec.add_image(Image(k + 1, f"view{k + 1}.png", 1, _nadir_pose(np.array(centre), 0.0, np.zeros(3))))
    return rec


@dataclass
class SurveyWorkspace:
    """A georeferenced workspace of a rendered survey: ``root`` with ``sparse/0`` (true poses),
    ``dense/0/fused.ply`` (points on the true terrain, with temperatures) and the images."""

    root: Path
    images: Path
    frame: LocalFrame
    terrain: Terrain
    rec: Reconstruction
    dense_points: np.ndarray  # (N, 3) ENU of fused.ply (float32-rounded as written)
    dense_colors: np.ndarray
    dense_temperature: np.ndarray


def survey_workspace(tmp_path: Path, dense: bool = True, georeferenced: bool = True) -> SurveyWorkspace:
    """Build a :class:`SurveyWorkspace` (6 rendered 240x180 images of 4 m relief, 40 m up)."""
    from photogram.georef import write_georeference
    from photogram.io.colmap_db import PosePrior, PosePriorCoordinateSystem
    from photogram.io.colmap_model import write_model
    from photogram.io.ply import write_ply
    from photogram.io.workspace import Workspace

    options = SurveyOptions(num_images=6, width=240, height=180, focal_px=200.0, altitude_m=40.0, relief_m=4.0,
                            texel_m=0.1, attitude_sigma_deg=1.0, gps_sigma=(1.0, 1.0, 2.0), seed=5)
    images = tmp_path / "images"
    survey = render_survey(images, options)
    _, terrain = make_survey(options)
    frame = survey.frame()
    rng = np.random.default_rng(1)
    rec = Reconstruction()
    rec.add_camera(survey.camera, 1)
    # sparse points on the terrain, observed where they project inside each image
    xy = rng.uniform(-30, 30, size=(400, 2))
    points = np.column_stack([xy, terrain.sample(xy[:, 0], xy[:, 1])])
    observed: list[list[tuple[int, int]]] = [[] for _ in range(len(points))]
    for k, (name, pose) in enumerate(zip(survey.names, survey.cam_from_world, strict=True)):
        uv = survey.camera.img_from_cam(pose.apply(points))
        inside = np.flatnonzero((uv[:, 0] > 0) & (uv[:, 0] < options.width) & (uv[:, 1] > 0)
                                & (uv[:, 1] < options.height))
        rec.add_image(Image(k + 1, name, 1, pose, uv[inside]))
        for j, p in enumerate(inside):
            observed[p].append((k + 1, j))
    for p, obs in enumerate(observed):
        if len(obs) >= 2:
            pid = rec.add_point3d(points[p], np.array([o[0] for o in obs]), np.array([o[1] for o in obs]))
            rec.points3d[pid].color = np.array([120, 130, 140], dtype=np.uint8)
    root = tmp_path / "ws"
    with Workspace(root) as ws:
        ws.record_image_source(images, {n: (images / n).stat().st_size for n in survey.names})
        camera_id = ws.db.add_camera(survey.camera)
        gps = frame.wgs84_from_enu(survey.gps_centres)
        for k, name in enumerate(survey.names):
            image_id = ws.db.add_image(name, camera_id)
            ws.db.add_pose_prior(image_id, PosePrior(gps[k], np.diag([1.0, 1.0, 4.0]),
                                                     coordinate_system=PosePriorCoordinateSystem.WGS84))
    model = root / "sparse" / "0"
    write_model(rec, model)
    if georeferenced:
        write_georeference(model, rec, frame, "test: true poses")
    dense_points = np.zeros((0, 3))
    colors = np.zeros((0, 3), dtype=np.uint8)
    temperature = np.zeros(0, dtype=np.float32)
    if dense:
        g = np.arange(-30, 30, 0.25) + 0.125
        x, y = np.meshgrid(g, g)
        x, y = x.ravel() + rng.normal(0, 0.05, x.size), y.ravel() + rng.normal(0, 0.05, x.size)
        dense_points = np.column_stack([x, y, terrain.sample(x, y) + rng.normal(0, 0.01, x.size)])
        dense_points = dense_points.astype(np.float32).astype(np.float64)
        colors = rng.integers(0, 256, size=(len(dense_points), 3)).astype(np.uint8)
        temperature = (20.0 + dense_points[:, 2]).astype(np.float32)
        out = root / "dense" / "0"
        write_model(rec, out / "sparse")
        write_ply(out / "fused.ply", dense_points, colors, np.tile([0.0, 0.0, 1.0], (len(dense_points), 1)),
                  {"temperature": temperature}, coord_dtype=np.float32)
    return SurveyWorkspace(root, images, frame, terrain, rec, dense_points, colors, temperature)
