"""A synthetic aerial survey with ground truth: lawn-mower flight lines over textured terrain.

- Terrain: a smooth heightfield (a few sinusoids and Gaussian hills, ``relief_m`` high) draped with an
  orthophoto texture mosaicked from the demo renderer's procedural textures
  (:func:`photogram.scene.render.random_texture`), ``texel_m`` metres per texel.
- Flight: parallel lines along east, alternating direction (a lawn-mower pattern), spaced for the
  side overlap, images spaced along a line for the forward overlap, at ``altitude_m`` above the
  ground; nadir camera with a little attitude jitter, its image "up" along the flight direction.
- Images (:func:`render_survey`): each pixel's ray (through the camera's distortion) is intersected
  with the heightfield by fixed-point iteration on the height (converges for slopes well below the
  ray angle), and the orthophoto is sampled there (bilinear). JPEGs carry EXIF GPS (the noisy
  positions, WGS84 through :class:`photogram.geo.LocalFrame`), a 35 mm-equivalent focal length and
  DJI-style gimbal angles in XMP.
- Synthetic tracks (:func:`write_synthetic_features`): no images; terrain points projected into every
  camera with pixel noise, each point with its own random RootSIFT-like descriptor (observations
  perturbed), plus distractor keypoints, written to a workspace database as the features stage would,
  so matching, verification and mapping run unchanged on surveys too large to render here.

The world frame is ENU metres of ``LocalFrame(*origin)``; poses are ``cam_from_world``.
GPS noise: independent N(0, diag(σ²)) per image, σ = ``gps_sigma`` (east, north, up).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import so3_exp


@dataclass(frozen=True)
class SurveyOptions:
    """Survey layout and sensor.

    Attributes:
        num_images: images (the lawn-mower grid is cut to this many).
        altitude_m: flying height above the terrain base (metres).
        width, height, focal_px, k1: the camera (SIMPLE_RADIAL; pixels).
        forward_overlap, side_overlap: image overlap along and across the lines.
        relief_m: terrain height range (metres).
        texel_m: orthophoto resolution (metres per texel).
        attitude_sigma_deg: roll/pitch/yaw jitter of the nadir camera (degrees).
        gps_sigma: GPS noise σ (metres) east, north, up.
        origin: (latitude°, longitude°, ellipsoidal height m) of the ENU origin.
        gps_outlier: (image index, east offset metres): that image's GPS is off by this much (None: no outlier).
        no_gps: indices of images written without GPS.
        seed: everything random.
    """

    num_images: int = 50
    altitude_m: float = 80.0
    width: int = 640
    height: int = 480
    focal_px: float = 560.0
    k1: float = -0.02
    forward_overlap: float = 0.8
    side_overlap: float = 0.6
    relief_m: float = 8.0
    texel_m: float = 0.12
    attitude_sigma_deg: float = 1.5
    gps_sigma: tuple[float, float, float] = (2.0, 2.0, 4.0)
    origin: tuple[float, float, float] = (47.3769, 8.5417, 420.0)
    gps_outlier: tuple[int, float] | None = None
    no_gps: tuple[int, ...] = ()
    seed: int = 0


@dataclass
class Survey:
    """A generated survey.

    Attributes:
        names: (N,) image names.
        camera: the true camera.
        cam_from_world: (N,) true poses (ENU metres).
        true_centres: (N, 3) true camera centres.
        gps_centres: (N, 3) the GPS positions written (ENU metres; NaN rows for images without GPS).
        options: how it was made.
    """

    names: list[str]
    camera: Camera
    cam_from_world: list[Rigid3]
    true_centres: np.ndarray
    gps_centres: np.ndarray
    options: SurveyOptions
    terrain: dict = field(default_factory=dict)

    def frame(self):
        from photogram.geo import LocalFrame

        return LocalFrame(*self.options.origin)

    def truth(self) -> dict:
        """Ground truth for :func:`photogram.evaluation.evaluate`: name -> GroundTruthCamera."""
        from photogram.evaluation import GroundTruthCamera

        return {n: GroundTruthCamera(p, self.camera.focal_length) for n, p in zip(self.names, self.cam_from_world,
                                                                                   strict=True)}

    def write_truth(self, path: str | Path) -> None:
        doc = {"origin_wgs84": list(self.options.origin), "frame": "ENU metres",
               "camera": {"model": self.camera.model, "width": self.camera.width, "height": self.camera.height,
                          "params": self.camera.params.tolist()},
               "images": [{"name": n, "cam_from_world": p.matrix().tolist(), "true_centre": c.tolist(),
                           "gps_centre": None if not np.all(np.isfinite(g)) else g.tolist()}
                          for n, p, c, g in zip(self.names, self.cam_from_world, self.true_centres, self.gps_centres,
                                                strict=True)]}
        Path(path).write_text(json.dumps(doc, indent=1))


class Terrain:
    """The heightfield h(x, y) (metres) of the survey: smooth, seeded."""

    def __init__(self, rng: np.random.Generator, extent: tuple[float, float, float, float], relief_m: float) -> None:
        x0, x1, y0, y1 = extent
        self.extent = extent
        size = max(x1 - x0, y1 - y0, 1.0)
        self.waves = [(rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 3.0) * 2 * np.pi / size,
                       rng.uniform(0, 2 * np.pi), rng.uniform(0.3, 1.0)) for _ in range(4)]
        self.hills = [(rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(15, 40), rng.uniform(-1, 1))
                      for _ in range(max(2, int(size / 60)))]
        self.scale = 1.0
        xs, ys = np.meshgrid(np.linspace(x0, x1, 64), np.linspace(y0, y1, 64))
        raw = self(xs, ys)
        span = float(raw.max() - raw.min()) or 1.0
        self.scale = relief_m / span
        self.offset = float(raw.min()) * self.scale

    def sample(self, x: np.ndarray, y: np.ndarray, step_m: float = 0.5) -> np.ndarray:
        """h at (x, y) interpolated bilinearly from a ``step_m`` grid of :meth:`__call__` (fast)."""
        if getattr(self, "_grid", None) is None:
            x0, x1, y0, y1 = self.extent
            gx, gy = np.arange(x0 - 50, x1 + 50, step_m), np.arange(y0 - 50, y1 + 50, step_m)
            self._grid = (self(*np.meshgrid(gx, gy)).astype(np.float32), gx[0], gy[0], step_m)
        grid, gx0, gy0, step = self._grid
        from scipy.ndimage import map_coordinates

        coords = np.stack([(np.ravel(y) - gy0) / step, (np.ravel(x) - gx0) / step])
        return map_coordinates(grid, coords, order=1, mode="nearest").reshape(np.shape(x)).astype(np.float64)

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        h = np.zeros(np.broadcast(x, y).shape)
        for direction, freq, phase, amp in self.waves:
            h += amp * np.sin(freq * (np.cos(direction) * x + np.sin(direction) * y) + phase)
        for cx, cy, r, amp in self.hills:
            h += 2.0 * amp * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * r * r))
        if self.scale != 1.0:
            h = h * self.scale - self.offset
        return h


def _flight_plan(opt: SurveyOptions, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """((N, 3) true centres, (N,) flight headings in radians from east)."""
    across = opt.width / opt.focal_px * opt.altitude_m  # image x: across the line
    along = opt.height / opt.focal_px * opt.altitude_m
    spacing = along * (1.0 - opt.forward_overlap)
    line_gap = across * (1.0 - opt.side_overlap)
    lines = max(1, round(math.sqrt(opt.num_images * spacing / line_gap)))
    per_line = math.ceil(opt.num_images / lines)
    centres, headings = [], []
    for line in range(lines):
        forward = line % 2 == 0
        for k in range(per_line):
            j = k if forward else per_line - 1 - k
            centres.append([j * spacing, line * line_gap, opt.altitude_m])
            headings.append(0.0 if forward else np.pi)
    centres = np.array(centres[:opt.num_images], dtype=np.float64)
    centres[:, :2] -= centres[:, :2].mean(axis=0)
    centres[:, :2] += rng.normal(0.0, 0.5, size=(len(centres), 2))  # the drone does not fly exactly on the plan
    centres[:, 2] += rng.normal(0.0, 0.3, size=len(centres))
    return centres, np.array(headings[:opt.num_images])


def _nadir_pose(centre: np.ndarray, heading: float, jitter: np.ndarray) -> Rigid3:
    """cam_from_world of a camera at ``centre`` looking down, image up along ``heading`` (from east)."""
    forward = np.array([np.cos(heading), np.sin(heading), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    y = -forward
    x = np.cross(y, z)
    R = so3_exp(jitter) @ np.stack([x, y, z])
    return Rigid3(R, -R @ centre)


def make_survey(options: SurveyOptions | None = None) -> tuple[Survey, Terrain]:
    """The survey's cameras, true and GPS positions, and its terrain (no images yet)."""
    opt = options or SurveyOptions()
    rng = np.random.default_rng(opt.seed)
    centres, headings = _flight_plan(opt, rng)
    footprint = max(opt.width, opt.height) / opt.focal_px * opt.altitude_m
    extent = (centres[:, 0].min() - footprint, centres[:, 0].max() + footprint,
              centres[:, 1].min() - footprint, centres[:, 1].max() + footprint)
    terrain = Terrain(rng, extent, opt.relief_m)
    jitter = np.radians(opt.attitude_sigma_deg) * rng.normal(size=(len(centres), 3))
    poses = [_nadir_pose(c, h, j) for c, h, j in zip(centres, headings, jitter, strict=True)]
    gps = centres + rng.normal(size=centres.shape) * np.asarray(opt.gps_sigma)
    if opt.gps_outlier is not None:
        gps[opt.gps_outlier[0], 0] += opt.gps_outlier[1]
    for k in opt.no_gps:
        gps[k] = np.nan
    camera = Camera("SIMPLE_RADIAL", opt.width, opt.height,
                    [opt.focal_px, opt.width / 2.0, opt.height / 2.0, opt.k1])
    names = [f"DJI_{k + 1:04d}.JPG" for k in range(len(centres))]
    return Survey(names, camera, poses, centres, gps, opt), terrain


def orthophoto(rng: np.random.Generator, terrain: Terrain, texel_m: float) -> tuple[np.ndarray, tuple[float, float]]:
    """(H, W, 3) uint8 texture over the terrain's extent, mosaicked from 512² procedural tiles, and
    its (x0, y1) corner: texel (i, j) centre lies at x = x0 + (j + 0.5) texel_m, y = y1 − (i + 0.5) texel_m."""
    from photogram.scene.render import random_texture

    x0, x1, y0, y1 = terrain.extent
    w, h = math.ceil((x1 - x0) / texel_m), math.ceil((y1 - y0) / texel_m)
    tile = 512
    image = np.empty((h, w, 3), dtype=np.uint8)
    for i in range(0, h, tile):
        for j in range(0, w, tile):
            t = random_texture(rng, tile, tile)
            image[i:i + tile, j:j + tile] = t[:min(tile, h - i), :min(tile, w - j)]
    return image, (x0, y1)


def pixel_rays(camera: Camera) -> np.ndarray:
    """(H·W, 3) camera-frame rays (x/z, y/z, 1) of every pixel centre (COLMAP convention), row-major."""
    ys, xs = np.mgrid[0:camera.height, 0:camera.width]
    pixels = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    return np.column_stack([camera.cam_from_img(pixels), np.ones(len(pixels))])


def render_view(camera: Camera, cam_from_world: Rigid3, terrain: Terrain, texture: np.ndarray,
                corner: tuple[float, float], texel_m: float, iterations: int = 5,
                rays_cam: np.ndarray | None = None) -> np.ndarray:
    """(height, width, 3) BGR uint8 view of the textured terrain (see the module docstring);
    ``rays_cam``: :func:`pixel_rays` of the camera, when already computed."""
    rays_cam = pixel_rays(camera) if rays_cam is None else rays_cam
    R = cam_from_world.rotation
    centre = cam_from_world.projection_center()
    rays = rays_cam @ R  # world directions (Rᵀ d)
    height = np.zeros(len(rays))
    for _ in range(iterations):
        t = (height - centre[2]) / rays[:, 2]
        x = centre[0] + t * rays[:, 0]
        y = centre[1] + t * rays[:, 1]
        height = terrain.sample(x, y)
    col = ((x - corner[0]) / texel_m - 0.5).astype(np.float32).reshape(camera.height, camera.width)
    row = ((corner[1] - y) / texel_m - 0.5).astype(np.float32).reshape(camera.height, camera.width)
    return cv2.remap(texture, col, row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


def _dms(value: float) -> tuple[float, float, float]:
    value = abs(value)
    d = int(value)
    m = int((value - d) * 60)
    return float(d), float(m), round((value - d - m / 60.0) * 3600.0, 6)


def write_jpeg(path: Path, image_bgr: np.ndarray, wgs84: np.ndarray | None, focal_35mm: int | None = None,
               gimbal: tuple[float, float, float] | None = None) -> None:
    """A JPEG with EXIF GPS (latitude°, longitude°, altitude m; none when ``wgs84`` is None or NaN), a
    35 mm-equivalent focal length and DJI-style XMP gimbal angles (yaw, pitch, roll degrees)."""
    from PIL import Image

    im = Image.fromarray(cv2.cvtColor(image_bgr, cv2.COLOR_BGR2RGB))
    exif = Image.Exif()
    exif[0x010F], exif[0x0110] = "photogram", "synthetic survey camera"
    if focal_35mm:
        exif.get_ifd(0x8769)[0xA405] = int(focal_35mm)
    if wgs84 is not None and np.all(np.isfinite(wgs84)):
        gps = exif.get_ifd(0x8825)
        gps[1], gps[2] = ("N" if wgs84[0] >= 0 else "S"), _dms(wgs84[0])
        gps[3], gps[4] = ("E" if wgs84[1] >= 0 else "W"), _dms(wgs84[1])
        gps[5], gps[6] = (0 if wgs84[2] >= 0 else 1), round(abs(float(wgs84[2])), 3)
    xmp = None
    if gimbal is not None:
        xmp = ('<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
               '<rdf:Description xmlns:drone-dji="http://www.dji.com/drone-dji/1.0/" '
               f'drone-dji:GimbalYawDegree="{gimbal[0]:+.2f}" drone-dji:GimbalPitchDegree="{gimbal[1]:+.2f}" '
               f'drone-dji:GimbalRollDegree="{gimbal[2]:+.2f}"/></rdf:RDF></x:xmpmeta>').encode()
    im.save(path, exif=exif, quality=95, **({"xmp": xmp} if xmp else {}))


def render_survey(folder: str | Path, options: SurveyOptions | None = None) -> Survey:
    """Render the survey's images into ``folder`` (JPEG with EXIF GPS) and ``truth.json`` beside them."""
    survey, terrain = make_survey(options)
    opt = survey.options
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    texture, corner = orthophoto(np.random.default_rng(opt.seed + 1), terrain, opt.texel_m)
    frame = survey.frame()
    gps_wgs84 = frame.wgs84_from_enu(np.nan_to_num(survey.gps_centres))
    f35 = round(opt.focal_px / max(opt.width, opt.height) * 36.0)
    rays = pixel_rays(survey.camera)
    for k, (name, pose) in enumerate(zip(survey.names, survey.cam_from_world, strict=True)):
        image = render_view(survey.camera, pose, terrain, texture, corner, opt.texel_m, rays_cam=rays)
        fix = gps_wgs84[k] if np.all(np.isfinite(survey.gps_centres[k])) else None
        forward = -pose.rotation[1]
        yaw = (90.0 - np.degrees(np.arctan2(forward[1], forward[0]))) % 360.0  # clockwise from north
        write_jpeg(folder / name, image, fix, f35, (yaw, -90.0, 0.0))
    survey.write_truth(folder.parent / "truth.json" if folder.name == "images" else folder / "truth.json")
    return survey


# ------------------------------------------------------------------------------ synthetic tracks


def write_synthetic_features(db, options: SurveyOptions | None = None, points_per_image: int = 800,
                             noise_px: float = 0.5, distractors: float = 0.2,
                             gps_accuracy: tuple[float, float, float] | None = None) -> Survey:
    """Fill a workspace database with synthetic features of a survey (see the module docstring):
    one camera (the true one with its focal length 2 % off, as an EXIF prior would be), one image per
    view with its keypoints (N, 4) and uint8 RootSIFT-like descriptors, and GPS pose priors.

    Terrain points are drawn uniformly over the flown area at a density giving about
    ``points_per_image`` per view; each observation is the projection plus N(0, ``noise_px``²) and a
    perturbed copy of the point's descriptor; ``distractors`` × that many random keypoints are added.
    """
    from photogram.io.colmap_db import PosePrior, PosePriorCoordinateSystem

    survey, terrain = make_survey(options)
    opt = survey.options
    rng = np.random.default_rng(opt.seed + 2)
    x0, x1, y0, y1 = terrain.extent
    ground_w = opt.width / opt.focal_px * opt.altitude_m
    ground_h = opt.height / opt.focal_px * opt.altitude_m
    num_points = int(points_per_image * (x1 - x0) * (y1 - y0) / (ground_w * ground_h))
    xy = rng.uniform([x0, y0], [x1, y1], size=(num_points, 2))
    points = np.column_stack([xy, terrain(xy[:, 0], xy[:, 1])])
    base = np.abs(rng.normal(size=(num_points, 128))).astype(np.float32)
    prior_camera = Camera("SIMPLE_RADIAL", opt.width, opt.height,
                          [opt.focal_px * 1.02, opt.width / 2.0, opt.height / 2.0, 0.0])
    camera_id = db.add_camera(prior_camera, prior_focal_length=True)
    frame = survey.frame()
    sig = np.asarray(gps_accuracy if gps_accuracy is not None else opt.gps_sigma, dtype=np.float64)
    gps_wgs84 = frame.wgs84_from_enu(np.nan_to_num(survey.gps_centres))
    for k, (name, pose) in enumerate(zip(survey.names, survey.cam_from_world, strict=True)):
        p_cam = pose.apply(points)
        front = p_cam[:, 2] > 1.0
        uv = np.full((num_points, 2), np.nan)
        uv[front] = survey.camera.img_from_cam(p_cam[front])
        inside = front & (uv[:, 0] > 1) & (uv[:, 0] < opt.width - 1) & (uv[:, 1] > 1) & (uv[:, 1] < opt.height - 1)
        seen = np.flatnonzero(inside)
        obs = uv[seen] + rng.normal(0.0, noise_px, size=(len(seen), 2))
        desc = base[seen] + np.abs(rng.normal(0.0, 0.25, size=(len(seen), 128))).astype(np.float32)
        extra = int(distractors * len(seen))
        obs = np.vstack([obs, rng.uniform([0, 0], [opt.width, opt.height], size=(extra, 2))])
        desc = np.vstack([desc, np.abs(rng.normal(size=(extra, 128))).astype(np.float32)])
        order = rng.permutation(len(obs))
        obs, desc = obs[order], desc[order]
        desc = np.sqrt(desc / desc.sum(axis=1, keepdims=True))  # RootSIFT: L1-normalise, square root
        keypoints = np.column_stack([obs, np.full(len(obs), 2.0), np.zeros(len(obs))])
        with db.transaction():
            image_id = db.add_image(name, camera_id)
            db.add_keypoints(image_id, keypoints)
            db.add_descriptors(image_id, desc.astype(np.float32))
            if np.all(np.isfinite(survey.gps_centres[k])):
                db.add_pose_prior(image_id, PosePrior(gps_wgs84[k], np.diag(sig ** 2),
                                                      coordinate_system=PosePriorCoordinateSystem.WGS84))
    return survey
