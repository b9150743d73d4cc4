"""Multi-view dense stereo: PatchMatch (``DenseConfig(method="patchmatch")``) against the plane sweep
(``method="sweep"``), side by side, on a rendered scene with true geometry, on Strecha fountain-P11 and
Herz-Jesu-P8 with their ground-truth cameras, and on held-out views of fountain (issue 22's checks).

Every method runs :func:`photogram.dense.pipeline.dense_reconstruct` (depth maps in ``--workers``
processes, one core each, then the fusion) on a :class:`Reconstruction` holding the *true* cameras, so
only the dense stage is measured. Times: seconds per depth map (inside its worker, image loading
included; the mean over the maps) and the wall-clock seconds of each stage and in total. Each run
computes afresh (the method's output folder is cleared first); the numba kernels are compiled before
any timing.

**synthetic** (``--synthetic-size``, default 1600 px wide, 4:3, ``--synthetic-views`` views): a scene
built here from :mod:`photogram.dense.raster` (the z-buffer rasteriser) and the procedural texture of
:func:`photogram.scene.render.random_texture` — a slanted floor, a back wall turned 25° away from the
cameras, a sphere, a capped cylinder and a box turned 35°, all finely tessellated (the package's
patch renderer draws planar quads with the painter's algorithm, which cannot do curved, occluding
objects). Images are rendered at twice the size and area-downsampled (anti-aliasing), with Lambert
shading (view-independent); the true depth is the z-buffer at the pixel centres. The sparse model
holds the true poses and surface points seen in >= 2 views (their exact projections), which give the
dense stage its source views and depth ranges. Measured:

* the *scene depth* D: the median true depth over every surface pixel of every view; τ = 0.2 %, 0.5 %
  and 1 % of D;
* fused cloud, ETH3D's definitions (:func:`photogram.dense.evaluation.cloud_scores`): accuracy = share
  of fused points within τ of the true surface (exact point-to-mesh distance), completeness = share of
  true-surface samples within τ of a fused point (``--surface-samples`` points uniform by area, kept
  where seen by >= 2 views: true depth within 2 % at the pixel containing the projection), F1 their
  harmonic mean; every fused point counts (no "unobserved space" mask as ETH3D has);
* depth maps: median of |d - d_true| / d_true over the pixels where both hold a depth, all views
  pooled, and the density (share of true-surface pixels with a depth).

Targets: PatchMatch's F1 at 0.5 % >= the sweep's + 10 points; PatchMatch's median depth error <= 0.1 %.

**real** (``--datasets``, ``--real-size`` default 1600 px): the Strecha scenes under
``photogram.datasets.strecha.shared_data_dir()`` with their ground-truth K, R, C (full-size cameras,
downscaled by the dense stage). Sparse points as in ``tests/real/test_dense_real.py``: SIFT
(``--sift-size``, 4000 features, cached under ``--work``) matched between views i and i+1, i+2,
triangulated with the true poses, two-view tracks under 1 px reprojection error. Measured: fused
points; multi-view agreement = share of valid depth-map pixels whose point (pixel centre
back-projected) agrees within 1 % in depth with >= 2 *other* depth maps (pixel containing its
projection; :func:`~photogram.dense.evaluation.consistent_view_counts`), with the maps' density; the
depth error at the sparse points: median |d - d_sparse| / d_sparse over every observation of a sparse
point whose pixel has a depth (d_sparse the point's depth in that view; the SIFT points carry their
own triangulation error). Fountain also runs end to end: depth maps + fusion + mesh (the dense stage's
mesh) + texture (:func:`photogram.dense.texture.texture_mesh` from the views at the depth maps' size,
written as OBJ): its total seconds are ``fountain_seconds`` (PatchMatch's; target <= 20 min on 2 cores).

**heldout** (the key check): fountain without every 5th image (the 5th and 10th, 0004 and 0009): sparse
points, depth maps, fusion, mesh and texture from the 9 others; the held-out views are rendered from
the textured mesh (:func:`photogram.dense.texture.render_textured`, true cameras at the depth maps'
size) and compared with their images (area-downscaled to that size) on the pixels the mesh covers:
PSNR and SSIM (:func:`~photogram.dense.evaluation.masked_psnr`, :func:`~photogram.dense.evaluation.masked_ssim`:
windows wholly inside the covered pixels), the mean over the held-out views, with the covered share.
Target: PatchMatch's PSNR >= 22 dB (``heldout_psnr``).

**thermal** (thermitage-DUNR-TIR, the thermal key check): the 45 radiometric TIFFs reconstructed by the
pipeline as ``photogram reconstruct --thermal-preprocess clahe`` with the lab calibration, at the cost of
the real-data test (1536 SIFT features, sequential pairs within 7 images; the workspace under ``--work``
is reused), then every 5th registered image (name order) left out: the thermal stage, depth maps,
fusion, mesh and texture run on the model of the others through the workspace stages (``run_thermal``,
``run_dense``, ``run_mesh``: the float texture of the original files' values, ``textured_thermal.npy``),
and each held-out view is rendered from it (:func:`photogram.dense.texture.render_textured` with the float
atlas, the undistorted camera at the depth maps' size) and compared with the same file's values in that
camera (:meth:`photogram.thermal.views.RadiometricSource.values`) on the pixels the mesh covers with a
value: the median absolute difference in counts (``thermal_mad_counts``, values as measured), and the
same with the drift removed (``--thermal-offsets``: the texture built without each image's offset and
its camera's radial fall-off; the held-out image without that fall-off and shifted by its own median
difference, its offset), against the spread the thermal stage reports for the training model's points
(median std across views, raw and after the drift): the targets.

Run: ``python benchmarks/dense.py [--parts synthetic,real,heldout] [--synthetic-size 1600]
[--real-size 1600] [--work DIR]``. On the shared 2-core machine ``--synthetic-size 400 --real-size 400``
took 16 min (PatchMatch about 20-35 s per 400 px depth map on one core, the sweep 2-7 s); PatchMatch's
time grows about with the pixels, so the 1600 px run takes hours. Memory: the depth maps are written
to disk by the workers and memory-mapped by the fusion; the agreement holds one scene's maps as float32
(11 × 1600 × 1067 × 4 B = 75 MB for fountain); each method's fused points and mesh are dropped once
measured; the synthetic renders are shaded in batches (under 1 GB at 1600 px). The texturing's memory
grows with the mesh's faces (1.5 GB for 650k faces at 400 px): ``--mesh-max-faces`` sets the meshes'
face budget (``MeshOptions.max_faces``) where that matters. Last line: ``RESULT f1_patchmatch=… f1_sweep=…
depth_err_pct=… fountain_seconds=… heldout_psnr=… thermal_mad_counts=…`` (F1 at τ = 0.5 %,
depth_err_pct PatchMatch's median on the synthetic scene; nan for parts not run).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.camera.pixels import sample_bilinear
from photogram.datasets.strecha import shared_data_dir
from photogram.dense.evaluation import (
    cloud_scores,
    consistent_view_counts,
    depth_lookup,
    distance_to_mesh,
    masked_psnr,
    masked_ssim,
    relative_depth_errors,
    sample_surface,
)
from photogram.dense.pipeline import DenseConfig, dense_reconstruct, depth_map_cameras
from photogram.dense.raster import rasterize
from photogram.geometry.rigid import Rigid3
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.render import random_texture
from photogram.scene.synthetic import look_at

TOLERANCES = (0.002, 0.005, 0.01)  # of the scene depth
DATASETS = {"fountain": "strecha-fountain-P11", "herzjesu": "strecha-Herz-Jesu-P8"}
METHODS = ("patchmatch", "sweep")
PARTS = ("synthetic", "real", "heldout", "thermal")
THERMITAGE = "thermitage-DUNR-TIR"


# ------------------------------------------------------------------------------------ synthetic scene


@dataclass
class Part:
    """One textured surface of the scene: a tessellated parametric patch with its own texture."""

    vertices: np.ndarray  # (V, 3)
    faces: np.ndarray  # (F, 3), counter-clockwise seen from the cameras' side
    uvs: np.ndarray  # (V, 2) in [0, 1]
    texture: np.ndarray  # (h, w, 3) uint8 BGR


def _grid(surface, nu: int, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices, faces and uvs of a parametric surface ``surface(u, v) -> (..., 3)`` on [0, 1]²."""
    u, v = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="ij")
    vertices = surface(u, v).reshape(-1, 3)
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return vertices, faces, np.column_stack([u.ravel(), v.ravel()])


def _part(rng: np.random.Generator, surface, extent: tuple[float, float], spacing: float = 0.08,
          texels_per_unit: float = 400.0) -> Part:
    """A :class:`Part` of ``surface`` (extent: its size along u and v, scene units), triangles of about
    ``spacing`` and a texture of about ``texels_per_unit`` texels per unit."""
    nu, nv = (max(2, int(np.ceil(e / spacing))) for e in extent)
    vertices, faces, uvs = _grid(surface, nu, nv)
    return Part(vertices, faces, uvs, _tiled_texture(rng, *(max(int(e * texels_per_unit), 64) for e in extent)))


def _tiled_texture(rng: np.random.Generator, width: int, height: int, tile: int = 512) -> np.ndarray:
    """A (height, width, 3) texture of independent :func:`~photogram.scene.render.random_texture` tiles, so
    that its structure has the same scale on every part whatever its size."""
    ny, nx = -(-height // tile), -(-width // tile)
    rows = [np.concatenate([random_texture(rng, tile, tile) for _ in range(nx)], axis=1) for _ in range(ny)]
    return np.ascontiguousarray(np.concatenate(rows, axis=0)[:height, :width])


def _plane(origin, du, dv):
    o, du, dv = (np.asarray(x, dtype=np.float64) for x in (origin, du, dv))
    return lambda u, v: o + u[..., None] * du + v[..., None] * dv


def synthetic_scene(seed: int = 0) -> list[Part]:
    """The benchmark's scene (world y down, cameras on the -z side): a floor y = 1, a back wall turned 25°
    about the vertical, a sphere (radius 0.8), a capped cylinder (radius 0.6) and a box turned 35°."""
    rng = np.random.default_rng(seed)
    parts = [_part(rng, _plane([-3.5, 1.0, 1.0], [7, 0, 0], [0, 0, 10]), (7.0, 10.0), spacing=0.15)]  # floor
    axis = np.array([np.cos(np.radians(25)), 0.0, np.sin(np.radians(25))])
    parts.append(_part(rng, _plane(np.array([0, -2.5, 7.0]) - 3.8 * axis, 7.6 * axis, [0, 3.5, 0]), (7.6, 3.5),
                       spacing=0.15))  # back wall
    centre, r = np.array([-1.1, 0.2, 4.3]), 0.8

    def sphere(u, v):  # u: azimuth (seam at the back, +z), v: from the top (y = -r) to the bottom
        az, pol = 2 * np.pi * u + np.pi / 2, np.pi * v
        return centre + r * np.stack([np.sin(pol) * np.cos(az), -np.cos(pol), np.sin(pol) * np.sin(az)], axis=-1)

    parts.append(_part(rng, sphere, (2 * np.pi * r, np.pi * r), spacing=0.05))
    base, rc, top, bottom = np.array([1.1, 0.0, 4.8]), 0.6, -0.5, 1.0

    def cylinder(u, v):
        az = 2 * np.pi * u + np.pi / 2
        return np.stack([base[0] + rc * np.cos(az), top + (bottom - top) * v, base[2] + rc * np.sin(az)], axis=-1)

    def cap(u, v):
        az = -2 * np.pi * u + np.pi / 2
        rr = rc * v
        return np.stack([base[0] + rr * np.cos(az), np.full_like(u, top), base[2] + rr * np.sin(az)], axis=-1)

    parts += [_part(rng, cylinder, (2 * np.pi * rc, bottom - top), spacing=0.05),
              _part(rng, cap, (2 * np.pi * rc, rc), spacing=0.05)]
    c, s = np.cos(np.radians(35)), np.sin(np.radians(35))
    ex, ez = np.array([c, 0, -s]), np.array([s, 0, c])  # the box's axes, turned 35° about y
    lo = np.array([0.0, 0.35, 2.9]) - 0.35 * ex - 0.35 * ez  # a 0.7 x 0.65 x 0.7 box standing on the floor
    ey, hx, hy, hz = np.array([0, 1.0, 0]), 0.7 * ex, 0.65, 0.7 * ez
    for origin, du, dv in ((lo, hx, hy * ey), (lo, hy * ey, hz), (lo + hx, hz, hy * ey), (lo + hz, hy * ey, hx),
                           (lo, hz, hx)):  # front, left, right, back, top (the bottom rests on the floor)
        parts.append(_part(rng, _plane(origin, du, dv), (np.linalg.norm(du), np.linalg.norm(dv)), spacing=0.05))
    return parts


def scene_mesh(parts: list[Part]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3), uvs (V, 2), face_part (F,)) of all parts merged."""
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts])
    faces = np.concatenate([p.faces + o for p, o in zip(parts, offsets[:-1], strict=True)])
    face_part = np.concatenate([np.full(len(p.faces), k) for k, p in enumerate(parts)])
    return (np.concatenate([p.vertices for p in parts]), faces, np.concatenate([p.uvs for p in parts]), face_part)


def render_scene(parts: list[Part], camera: Camera, pose: Rigid3, supersample: int = 2,
                 light=(0.3, -0.8, -0.5), background: int = 40, chunk: int = 1 << 20) -> tuple[np.ndarray, np.ndarray]:
    """(BGR uint8 image, true depth (H, W) float64, NaN on the background) of the scene in a view.

    The image is rasterised at ``supersample`` times the size (bilinear texture lookups at the
    perspective-correct uvs, Lambert shading ``0.35 + 0.65 max(0, ±n·l)`` with the smooth normal facing the
    camera) and area-downsampled; the depth is the z-buffer at the pixel centres of ``camera``. Pixels are
    shaded ``chunk`` at a time."""
    vertices, faces, uvs, face_part = scene_mesh(parts)
    fn = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    vn = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(vn, faces[:, k], fn)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-12)
    light = np.asarray(light, dtype=np.float64) / np.linalg.norm(light)
    big = camera.rescaled(float(supersample))
    raster = rasterize(vertices, faces, big, pose)
    view = pose.inverse().apply(np.zeros((1, 3)))[0]  # the camera centre
    image = np.full((big.height, big.width, 3), float(background), dtype=np.float32)
    covered = np.flatnonzero(raster.mask.ravel())
    bary = raster.barycentrics.reshape(-1, 3)
    for start in range(0, len(covered), chunk):  # pixels in batches: bounded memory at any size
        flat = covered[start:start + chunk]
        face = raster.face_ids.ravel()[flat]
        corners = faces[face]
        b = bary[flat].astype(np.float64)
        uv = np.einsum("nk,nkj->nj", b, uvs[corners])
        normal = np.einsum("nk,nkj->nj", b, vn[corners])
        point = np.einsum("nk,nkj->nj", b, vertices[corners])
        normal *= np.sign(np.einsum("nj,nj->n", normal, view - point))[:, None]
        shade = 0.35 + 0.65 * np.clip(normal @ light, 0.0, None) / np.maximum(np.linalg.norm(normal, axis=1), 1e-12)
        part = face_part[face]
        out = np.empty((len(flat), 3))
        for k, p in enumerate(parts):  # one lookup per part (its own texture)
            sel = np.flatnonzero(part == k)
            if sel.size:
                h, w = p.texture.shape[:2]
                out[sel] = sample_bilinear(p.texture, uv[sel] * np.array([w, h])) * shade[sel, None]
        image.reshape(-1, 3)[flat] = out
    del raster
    image = cv2.resize(image, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    depth = rasterize(vertices, faces, camera, pose).depth
    return np.clip(np.rint(image), 0, 255).astype(np.uint8), depth


def synthetic_views(parts: list[Part], width: int, num_views: int) -> tuple[Camera, dict[int, Rigid3]]:
    """A 4:3 pinhole camera (focal 0.9 width) and ``num_views`` poses on an arc 5 units from the scene's
    middle, looking at it from slightly above."""
    height = round(0.75 * width)
    f = 0.9 * width
    camera = Camera("PINHOLE", width, height, [f, f, width / 2, height / 2])
    target = np.array([0.0, 0.3, 4.6])
    poses = {}
    for k, angle in enumerate(np.linspace(-0.3, 0.3, num_views)):
        centre = target + np.array([5.0 * np.sin(angle), -1.6 - 0.2 * np.cos(3 * angle), -5.0 * np.cos(angle)])
        poses[k + 1] = look_at(centre, target)
    return camera, poses


def synthetic_reconstruction(parts: list[Part], camera: Camera, poses: dict[int, Rigid3],
                             depths: dict[int, np.ndarray], names: dict[int, str], rng: np.random.Generator,
                             num_points: int = 6000) -> Reconstruction:
    """The true cameras and poses, with surface points seen (true depth within 1 %) in >= 2 views as
    sparse points, their exact projections as keypoints."""
    vertices, faces, _, _ = scene_mesh(parts)
    pts, _ = sample_surface(vertices, faces, num_points, rng)
    seen, pixels = [], []
    for iid, pose in poses.items():
        found, z = depth_lookup(pts, camera, pose, depths[iid])
        with np.errstate(invalid="ignore"):
            seen.append(np.abs(found - z) < 0.01 * z)
        xc = pose.apply(pts)
        pixels.append(camera.img_from_cam(np.where(xc[:, 2:] > 0, xc, 1.0)))
    seen = np.stack(seen)  # (V, N)
    rec = Reconstruction()
    rec.add_camera(camera.copy(), 1)
    ids = list(poses)
    for k, iid in enumerate(ids):
        rec.add_image(Image(iid, names[iid], 1, poses[iid], pixels[k]))  # keypoint p = point p
    for p in np.flatnonzero(seen.sum(axis=0) >= 2):  # one call per sparse point (the model's API)
        views = np.flatnonzero(seen[:, p])
        rec.add_point3d(pts[p], np.array(ids)[views], np.full(len(views), p))
    return rec


# ------------------------------------------------------------------------------------------ real data


def strecha_views(scene: str, sift_size: int, cache: Path) -> list:
    """The scene's views (:func:`photogram.datasets.strecha.load_strecha_views`: ground truth and SIFT at
    ``sift_size``, 4000 features, cached in ``cache``)."""
    from photogram.datasets.strecha import load_strecha_views
    from photogram.features.sift import SiftOptions

    return load_strecha_views(scene, SiftOptions(max_image_size=sift_size, max_num_features=4000), cache_dir=cache)


def ground_truth_model(views: list) -> Reconstruction:
    """A model of the views with their ground-truth cameras (full size, PINHOLE from K) and poses, their
    SIFT keypoints, no points; image ids 1.. in the order given."""
    rec = Reconstruction()
    for k, v in enumerate(views):
        K = v.calibration_matrix
        rec.add_camera(Camera("PINHOLE", v.width, v.height, [K[0, 0], K[1, 1], K[0, 2], K[1, 2]]), k + 1)
        rec.add_image(Image(k + 1, v.name, k + 1, v.cam_from_world, v.features.xy))
    return rec


def strecha_reconstruction(views: list) -> Reconstruction:
    """:func:`ground_truth_model` with two-view SIFT points, the route of ``tests/real/test_dense_real.py``:
    matches between views i and i+1, i+2 (in the order given), triangulated with the true poses (DLT),
    kept under 1 px reprojection error in both views, each keypoint in at most one point."""
    from photogram.features.matching import match_descriptors
    from photogram.geometry.triangulation import triangulate_points

    rec = ground_truth_model(views)
    used = [np.zeros(len(v.features), dtype=bool) for v in views]
    n = len(views)
    for a, b in itertools.chain(zip(range(n), range(1, n), strict=False), zip(range(n), range(2, n), strict=False)):
        m = match_descriptors(views[a].features.descriptors, views[b].features.descriptors)
        m = m[~used[a][m[:, 0]] & ~used[b][m[:, 1]]]
        pixels = np.stack([views[a].features.xy[m[:, 0]], views[b].features.xy[m[:, 1]]], axis=1)
        cams = [rec.cameras[a + 1], rec.cameras[b + 1]]
        poses = [views[a].cam_from_world, views[b].cam_from_world]
        X = triangulate_points(cams, poses, pixels, refine=False)
        error = np.zeros(len(X))
        for k in range(2):
            xc = poses[k].apply(np.nan_to_num(X))
            px = cams[k].img_from_cam(np.where(xc[:, 2:] > 0, xc, 1.0))
            error = np.maximum(error, np.where(xc[:, 2] > 0, np.linalg.norm(px - pixels[:, k], axis=1), np.inf))
        keep = np.flatnonzero(np.isfinite(error) & (error < 1.0))
        keep = keep[np.unique(m[keep, 0], return_index=True)[1]]
        keep = keep[np.unique(m[keep, 1], return_index=True)[1]]
        used[a][m[keep, 0]] = True
        used[b][m[keep, 1]] = True
        for i in keep:  # one call per sparse point (the model's API)
            rec.add_point3d(X[i], np.array([a + 1, b + 1]), m[i])
    return rec


# ------------------------------------------------------------------------------------- running dense


@dataclass
class DenseRun:
    """One method's dense run: the report, per-map worker seconds, and where its files are."""

    report: object
    map_seconds: list[float]
    out: Path
    cameras: dict[int, Camera]
    peak_mib: float = float("nan")

    def release(self) -> None:
        """Drop the fused points and the mesh (kept on disk) once measured, and note the peak memory."""
        from photogram.executor import peak_rss_mb

        self.report.fused = self.report.mesh = None
        self.peak_mib = peak_rss_mb()

    def depth(self, rec: Reconstruction, iid: int) -> np.ndarray | None:
        path = self.out / "depth_maps" / f"{rec.images[iid].name.replace('/', '__')}.depth.npy"
        return np.load(path) if path.is_file() else None

    @property
    def total(self) -> float:
        return float(sum(self.report.seconds.values()))


def run_dense(rec: Reconstruction, image_dir: Path, out: Path, method: str, size: int, workers: int,
              make_mesh: bool, max_faces: int | None = None) -> DenseRun:
    """:func:`dense_reconstruct` with ``method`` at ``size`` px into a fresh ``out`` (the dense stage's
    defaults otherwise; ``max_faces``: the mesh's face budget, None for the default)."""
    shutil.rmtree(out, ignore_errors=True)
    config = DenseConfig(max_image_size=size, method=method, num_workers=workers, make_mesh=make_mesh)
    if max_faces is not None:
        config = dataclasses.replace(config, mesh=dataclasses.replace(config.mesh, max_faces=max_faces))
    report = dense_reconstruct(rec, image_dir, out, config)
    per_image: dict[str, float] = {}  # an image's rounds (PatchMatch's photometric + geometric) add up
    for path in sorted((out / "depth_maps").glob("*.json")):
        image = path.name.removesuffix(".json").removesuffix(".photometric")
        per_image[image] = per_image.get(image, 0.0) + float(json.loads(path.read_text())["seconds"])
    seconds = list(per_image.values())
    return DenseRun(report, seconds, out, depth_map_cameras(rec, size))


def _warm_up(folder: Path) -> None:
    """Compile (or load from numba's disk cache) the kernels of both methods, the rasteriser and the
    texturing on a tiny scene, so that no timing holds a compilation."""
    from photogram.dense.texture import render_textured, texture_mesh

    parts = synthetic_scene(seed=1)
    camera, poses = synthetic_views(parts, 96, 3)
    renders = {iid: render_scene(parts, camera, pose) for iid, pose in poses.items()}
    names = {iid: f"w{iid}.png" for iid in poses}
    for iid, (image, _) in renders.items():
        cv2.imwrite(str(folder / names[iid]), image)
    rec = synthetic_reconstruction(parts, camera, poses, {i: d for i, (_, d) in renders.items()}, names,
                                   np.random.default_rng(0), 1500)
    for method in METHODS:
        run = run_dense(rec, folder, folder / method, method, 96, 1, make_mesh=True)
        mesh = run.report.mesh
    if mesh is not None and len(mesh.faces):
        textured = texture_mesh(mesh.vertices, mesh.faces, {i: camera for i in poses}, poses,
                                {i: renders[i][0] for i in poses})
        render_textured(textured, camera, poses[1])


def _fmt(value: float, digits: int = 2, unit: str = "") -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.{digits}f}{unit}"


def _table(title: str, rows: list[tuple[str, list[str]]], methods: list[str]) -> None:
    width = max([44, *(len(name) + 1 for name, _ in rows)])
    print(title)
    print(f"  {'':<{width}}" + "".join(f"{m:>16}" for m in methods))
    for name, values in rows:
        print(f"  {name:<{width}}" + "".join(f"{v:>16}" for v in values))


def _time_rows(runs: dict[str, DenseRun]) -> list[tuple[str, list[str]]]:
    order = ["depth_maps", "fusion", "mesh", "texture"]
    keys = sorted({k for r in runs.values() for k in r.report.seconds},
                  key=lambda k: (order.index(k) if k in order else len(order), k))
    rows = [("s per depth map (one core, mean)", [_fmt(np.mean(r.map_seconds) if r.map_seconds else np.nan, 1)
                                                  for r in runs.values()])]
    rows += [(f"s {k} (wall)", [_fmt(r.report.seconds.get(k, np.nan), 1) for r in runs.values()]) for k in keys]
    rows.append(("s total (wall)", [_fmt(r.total, 1) for r in runs.values()]))
    rows.append(("peak memory so far, MiB (process or a worker)", [_fmt(r.peak_mib, 0) for r in runs.values()]))
    return rows


# ------------------------------------------------------------------------------------------ the parts


def part_synthetic(args, work: Path) -> dict[str, dict]:
    """Accuracy, completeness, F1 of the fused clouds and the depth maps' error on the rendered scene."""
    from scipy.spatial import cKDTree

    folder = work / "synthetic"
    images = folder / "images"
    shutil.rmtree(images, ignore_errors=True)
    images.mkdir(parents=True)
    start = time.perf_counter()
    parts = synthetic_scene(args.seed)
    camera, poses = synthetic_views(parts, args.synthetic_size, args.synthetic_views)
    names = {iid: f"view_{iid:02d}.png" for iid in poses}
    depths = {}
    for iid, pose in poses.items():
        image, depths[iid] = render_scene(parts, camera, pose)
        cv2.imwrite(str(images / names[iid]), image)
    rng = np.random.default_rng(args.seed)
    rec = synthetic_reconstruction(parts, camera, poses, depths, names, rng)
    vertices, faces, _, _ = scene_mesh(parts)
    scene_depth = float(np.median(np.concatenate([d[np.isfinite(d)] for d in depths.values()])))
    samples, _ = sample_surface(vertices, faces, args.surface_samples, rng)
    seen = np.zeros(len(samples), dtype=np.int64)
    for iid, pose in poses.items():
        found, z = depth_lookup(samples, camera, pose, depths[iid])
        with np.errstate(invalid="ignore"):
            seen += np.abs(found - z) < 0.02 * z
    samples = samples[seen >= 2]
    taus = [t * scene_depth for t in TOLERANCES]
    print(f"synthetic: {len(parts)} parts, {len(faces)} triangles; {len(poses)} views {camera.width}x{camera.height} "
          f"(focal {camera.focal_length:.0f} px); {len(rec.points3d)} sparse points; scene depth D = {scene_depth:.3f} "
          f"(median true depth over all views' surface pixels); {len(samples)} surface samples seen by >= 2 views; "
          f"rendered in {time.perf_counter() - start:.1f} s", flush=True)
    runs, results = {}, {}
    for method in args.methods:
        run = run_dense(rec, images, folder / method, method, args.synthetic_size, args.workers, make_mesh=False)
        runs[method] = run
        errors, valid, surface = [], 0, 0
        for iid in poses:
            d = run.depth(rec, iid)
            truth = depths[iid]
            surface += int(np.isfinite(truth).sum())
            if d is not None:
                errors.append(relative_depth_errors(d, truth))
                valid += int((np.isfinite(d) & np.isfinite(truth)).sum())
        err = np.concatenate(errors) if errors else np.zeros(0)
        pts = run.report.fused.points
        point_d = distance_to_mesh(pts, vertices, faces)
        sample_d = (cKDTree(pts).query(samples, distance_upper_bound=max(taus) * 1.01)[0] if len(pts)
                    else np.full(len(samples), np.inf))
        scores = cloud_scores(point_d, sample_d, taus)
        results[method] = {"scores": {t: scores[t * scene_depth] for t in TOLERANCES},
                           "depth_err": float(np.median(err)) if err.size else float("nan"),
                           "within_1pct": float(np.mean(err < 0.01)) if err.size else float("nan"),
                           "density": valid / max(surface, 1), "points": len(pts)}
        run.release()
        print(f"  {method}: done in {run.total:.1f} s", flush=True)
    methods = list(results)
    rows = []
    for t in TOLERANCES:
        for k, label in enumerate(("accuracy", "completeness", "F1")):
            rows.append((f"{label} at τ = {100 * t:.1f} % D (%)",
                         [_fmt(100 * results[m]["scores"][t][k], 1) for m in methods]))
    rows += [("fused points", [str(results[m]["points"]) for m in methods]),
             ("depth maps: median |d - d_true|/d_true (%)",
              [_fmt(100 * results[m]["depth_err"], 3) for m in methods]),
             ("depth maps: within 1 % (%)", [_fmt(100 * results[m]["within_1pct"], 1) for m in methods]),
             ("depth maps: density on the true surface (%)", [_fmt(100 * results[m]["density"], 1) for m in methods])]
    _table(f"synthetic scene, {camera.width}x{camera.height}, {len(poses)} views:", rows + _time_rows(runs), methods)
    if "patchmatch" in results:
        pm = results["patchmatch"]
        print(f"  target: PatchMatch median depth error <= 0.100 %: {_fmt(100 * pm['depth_err'], 3)} % "
              f"({'met' if pm['depth_err'] <= 0.001 else 'NOT met'})")
        if "sweep" in results:
            gain = 100 * (pm["scores"][0.005][2] - results["sweep"]["scores"][0.005][2])
            print(f"  target: PatchMatch F1 at 0.5 % >= sweep's + 10 points: {gain:+.1f} points "
                  f"({'met' if gain >= 10 else 'NOT met'})")
    return results


def _sparse_depth_errors(rec: Reconstruction, run: DenseRun) -> tuple[float, float]:
    """(median |d - d_sparse| / d_sparse, share of observations with a depth) over every observation
    of every sparse point."""
    a = rec.to_arrays()
    errors, total = [], 0
    for k, iid in enumerate(a.image_ids):
        obs = np.flatnonzero(a.obs_image == k)
        total += len(obs)
        depth = run.depth(rec, int(iid))
        if depth is None or not len(obs):
            continue
        found, z = depth_lookup(a.points[a.obs_point[obs]], run.cameras[int(iid)], rec.images[int(iid)].cam_from_world,
                                depth)
        ok = np.isfinite(found) & (z > 0)
        errors.append(np.abs(found[ok] - z[ok]) / z[ok])
    err = np.concatenate(errors) if errors else np.zeros(0)
    return (float(np.median(err)) if err.size else float("nan")), err.size / max(total, 1)


def _texture(rec: Reconstruction, image_dir: Path, run: DenseRun, out: Path):
    """Texture the run's mesh from the model's views at the depth maps' size and write it as OBJ;
    the textured mesh (None without a mesh), seconds added to the run's report as "texture"."""
    from photogram.dense.texture import texture_mesh, write_textured_obj

    mesh = run.report.mesh
    if mesh is None or not len(mesh.faces):
        return None
    start = time.perf_counter()
    cams = run.cameras
    loaders = {iid: (lambda p=image_dir / rec.images[iid].name, c=cams[iid]: _read_image(p, c)) for iid in cams}
    poses = {iid: rec.images[iid].cam_from_world for iid in cams}
    textured = texture_mesh(mesh.vertices, mesh.faces, cams, poses, loaders)
    write_textured_obj(out / "textured.obj", textured)
    run.report.seconds["texture"] = time.perf_counter() - start
    return textured


def _read_image(path: Path, camera: Camera) -> np.ndarray:
    """An image as the dense stage reads it: BGR uint8, area-resized to its camera's size."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise FileNotFoundError(f"{path}: not readable as an image")
    if (image.shape[1], image.shape[0]) != (camera.width, camera.height):
        image = cv2.resize(image, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    return image


def part_real(args, work: Path) -> dict[str, dict]:
    """Fused points, multi-view agreement, depth error at the sparse points; fountain end to end."""
    results = {}
    for key in args.datasets:
        scene = DATASETS[key]
        folder = work / key
        start = time.perf_counter()
        image_dir = shared_data_dir() / scene / "images"
        rec = strecha_reconstruction(strecha_views(scene, args.sift_size, work / "features"))
        print(f"{scene}: {len(rec.images)} views with ground-truth cameras, {len(rec.points3d)} sparse points "
              f"(SIFT at {args.sift_size} px, {time.perf_counter() - start:.1f} s)", flush=True)
        end_to_end = key == "fountain"
        runs, rows = {}, {}
        for method in args.methods:
            run = run_dense(rec, image_dir, folder / method, method, args.real_size, args.workers, end_to_end,
                            args.mesh_max_faces)
            if end_to_end:
                _texture(rec, image_dir, run, folder / method)
            runs[method] = run
            maps = {iid: d for iid in rec.images if (d := run.depth(rec, iid)) is not None}
            counts = consistent_view_counts(maps, run.cameras, {i: rec.images[i].cam_from_world for i in maps}, 0.01)
            valid = sum(int((c >= 0).sum()) for c in counts.values())
            agree = sum(int((c >= 2).sum()) for c in counts.values())
            pixels = sum(c.size for c in counts.values())
            sparse_err, sparse_cover = _sparse_depth_errors(rec, run)
            rows[method] = {"points": len(run.report.fused), "agree": agree / max(valid, 1),
                            "density": valid / max(pixels, 1), "sparse_err": sparse_err,
                            "sparse_cover": sparse_cover, "faces": run.report.num_faces, "total": run.total}
            run.release()
        print(f"  {method}: done in {run.total:.1f} s", flush=True)
        methods = list(rows)
        cam = next(iter(next(iter(runs.values())).cameras.values()))
        table = [("fused points", [str(rows[m]["points"]) for m in methods]),
                 ("pixels agreeing with >= 2 other maps, 1 % (%)", [_fmt(100 * rows[m]["agree"], 1) for m in methods]),
                 ("depth-map density (%)", [_fmt(100 * rows[m]["density"], 1) for m in methods]),
                 ("sparse points: median |d - d_sp|/d_sp (%)",
                  [_fmt(100 * rows[m]["sparse_err"], 3) for m in methods]),
                 ("sparse observations with a depth (%)", [_fmt(100 * rows[m]["sparse_cover"], 1) for m in methods])]
        if end_to_end:
            table.append(("mesh faces", [str(rows[m]["faces"]) for m in methods]))
        _table(f"{scene}, depth maps {cam.width}x{cam.height}, ground-truth cameras:", table + _time_rows(runs),
               methods)
        if end_to_end and "patchmatch" in rows:
            t = rows["patchmatch"]["total"]
            print(f"  target: fountain end to end (depth maps + fusion + mesh + texture) with PatchMatch <= 1200 s: "
                  f"{t:.0f} s ({'met' if t <= 1200 else 'NOT met'})")
        results[key] = rows
    return results


def part_heldout(args, work: Path) -> dict[str, dict]:
    """Fountain without every 5th image: textured mesh from the rest, rendered into the held-out views."""
    from photogram.dense.texture import render_textured

    scene = DATASETS["fountain"]
    image_dir = shared_data_dir() / scene / "images"
    views = strecha_views(scene, args.sift_size, work / "features")  # in name order
    held = [v.name for k, v in enumerate(views) if k % 5 == 4]  # the 5th, the 10th, ...
    rec = strecha_reconstruction([v for v in views if v.name not in held])
    full = ground_truth_model(views)
    folder = work / "heldout"
    full_cams = depth_map_cameras(full, args.real_size)
    held_ids = [iid for iid, im in full.images.items() if im.name in held]
    print(f"{scene} held-out views {', '.join(held)}: {len(rec.images)} training views, {len(rec.points3d)} sparse "
          "points", flush=True)
    runs, rows = {}, {}
    for method in args.methods:
        run = run_dense(rec, image_dir, folder / method, method, args.real_size, args.workers, make_mesh=True,
                        max_faces=args.mesh_max_faces)
        textured = _texture(rec, image_dir, run, folder / method)
        runs[method] = run
        psnrs, ssims, cover = [], [], []
        for iid in held_ids:
            cam, pose = full_cams[iid], full.images[iid].cam_from_world
            truth = _read_image(image_dir / full.images[iid].name, cam)
            if textured is None:
                psnrs.append(np.nan)
                ssims.append(np.nan)
                cover.append(0.0)
                continue
            image, mask = render_textured(textured, cam, pose)
            cv2.imwrite(str(folder / method / f"heldout_{full.images[iid].name}.png"),
                        np.concatenate([image, truth], axis=1))
            psnrs.append(masked_psnr(image, truth, mask))
            ssims.append(masked_ssim(image, truth, mask))
            cover.append(float(mask.mean()))
        rows[method] = {"psnr": float(np.mean(psnrs)), "ssim": float(np.mean(ssims)), "cover": float(np.mean(cover)),
                        "per_view": psnrs, "faces": run.report.num_faces}
        run.release()
        print(f"  {method}: done in {run.total:.1f} s", flush=True)
    methods = list(rows)
    table = [("held-out PSNR, covered pixels (dB)", [_fmt(rows[m]["psnr"], 2) for m in methods]),
             ("held-out SSIM, covered pixels", [_fmt(rows[m]["ssim"], 4) for m in methods]),
             ("held-out pixels the mesh covers (%)", [_fmt(100 * rows[m]["cover"], 1) for m in methods])]
    table += [(f"  PSNR {n} (dB)", [_fmt(rows[m]["per_view"][k], 2) for m in methods]) for k, n in enumerate(held)]
    table.append(("mesh faces", [str(rows[m]["faces"]) for m in methods]))
    cam = full_cams[held_ids[0]]
    _table(f"{scene} held-out views, {cam.width}x{cam.height} (renders beside the images in {folder}/<method>/):",
           table + _time_rows(runs), methods)
    if "patchmatch" in rows:
        p = rows["patchmatch"]["psnr"]
        print(f"  target: held-out PSNR with PatchMatch >= 22 dB: {_fmt(p, 2)} dB "
              f"({'met' if np.isfinite(p) and p >= 22 else 'NOT met'})")
    return rows


def _without_images(rec: Reconstruction, drop: set[int]) -> Reconstruction:
    """A copy of a model without the images ``drop`` (their observations removed; points left with fewer
    than 2 observations dropped)."""
    from photogram.scene.reconstruction import Point3D

    out = Reconstruction()
    for cid, cam in rec.cameras.items():
        out.add_camera(cam.copy(), cid)
    for iid, im in rec.images.items():
        if iid not in drop:
            out.add_image(Image(iid, im.name, im.camera_id, im.cam_from_world, im.keypoints, im.point3d_ids.copy()))
    dropped = np.fromiter(drop, dtype=np.int64, count=len(drop))
    for pid, point in rec.points3d.items():
        keep = ~np.isin(point.image_ids, dropped)
        if keep.sum() >= 2:
            out.points3d[pid] = Point3D(point.xyz.copy(), point.color.copy(), point.error, point.image_ids[keep],
                                        point.point2d_idxs[keep])
    kept = np.fromiter(out.points3d, dtype=np.int64, count=len(out.points3d))
    for im in out.images.values():
        im.point3d_ids[(im.point3d_ids >= 0) & ~np.isin(im.point3d_ids, kept)] = -1
    out._next_point3d_id = rec._next_point3d_id
    return out


def part_thermal(args, work: Path) -> dict[str, dict]:
    """Thermitage without every 5th image: the float texture of the rest rendered into the held-out views."""
    from photogram.cli import build_parser
    from photogram.commands.pipeline_options import config_from_args
    from photogram.dense.pipeline import _scaled
    from photogram.dense.texture import read_textured_obj, render_textured
    from photogram.io.colmap_model import read_model, write_model
    from photogram.io.workspace import Workspace
    from photogram.pipeline import reconstruct, run_mesh, run_thermal
    from photogram.pipeline import run_dense as run_dense_stage
    from photogram.thermal.views import RadiometricSource
    from photogram.undistort import UndistortOptions, undistorted_camera

    root = shared_data_dir() / THERMITAGE
    tiffs = root / "Datasets" / "TIR" / "RadTIFF"
    camera_file = root / "Camera Calibration" / "DUNR-GeoCamCal-TIR.xml"
    full_ws = work / "thermal" / "reconstruction"
    args_cli = build_parser().parse_args(
        ["reconstruct", str(tiffs), "-o", str(full_ws), "--camera", str(camera_file), "--thermal-preprocess", "clahe",
         "--max-features", "1536", "--pairs", "sequential", "--window", "7", "--quiet", "--no-report",
         "--workers", str(args.workers)])
    config = config_from_args(args_cli)
    start = time.perf_counter()
    with Workspace(full_ws) as ws:
        models = reconstruct(tiffs, ws, config).models
    if not models:
        raise RuntimeError(f"{THERMITAGE}: no model")
    full = max(models, key=lambda m: len(m.registered_image_ids()))
    ids = sorted(full.registered_image_ids(), key=lambda i: full.images[i].name)
    held = ids[::5]
    train = _without_images(full, set(held))
    print(f"{THERMITAGE}: {len(ids)} registered images ({time.perf_counter() - start:.0f} s), held out "
          f"{len(held)}: {', '.join(full.images[i].name for i in held)}", flush=True)
    source = RadiometricSource(tiffs)
    options = UndistortOptions()
    rows: dict[str, dict] = {}
    for method in args.methods:
        folder = work / "thermal" / method
        shutil.rmtree(folder, ignore_errors=True)
        cfg = config.override({"dense.options.method": method, "dense.options.max_image_size": args.real_size,
                               "dense.options.num_workers": args.workers})
        if args.mesh_max_faces:
            cfg = cfg.override({"dense.options.mesh.max_faces": args.mesh_max_faces})
        t0 = time.perf_counter()
        with Workspace(folder) as ws:
            write_model(train, ws.sparse_dir(0))
            document = run_thermal(ws, cfg, images=tiffs, models=[read_model(ws.sparse_dir(0))]).document
            run_dense_stage(ws, cfg, images=tiffs)
            seconds = time.perf_counter() - t0
            result = {"seconds": seconds}
            for offsets in (False, True):
                mesh = run_mesh(ws, cfg.override({"dense.options.thermal_offsets": offsets}), images=tiffs).mesh
                if mesh is None or not mesh.texture or "thermal" not in mesh.texture:
                    result["offsets" if offsets else "raw"] = {"mad": np.nan, "cover": 0.0, "per_view": []}
                    continue
                textured = read_textured_obj(folder / "dense" / "0" / "textured.obj")
                atlas = np.load(folder / "dense" / "0" / "textured_thermal.npy")
                diffs, cover = [], []
                falloff = ((document["models"][0].get("image_offsets") or {}).get("falloff") or {}).get("cameras", {})
                for iid in held:
                    im = full.images[iid]
                    cam = full.cameras[im.camera_id]
                    view = _scaled(undistorted_camera(cam, options.alpha, options.max_scale), args.real_size)
                    rendered, mask = render_textured(textured, view, im.cam_from_world, atlas=atlas)
                    # with the drift removed from the texture, the held-out image is compared without its
                    # camera's fall-off (fitted on the training views) and its own offset (the median below)
                    own = falloff.get(str(im.camera_id)) or {}
                    shown = (RadiometricSource(tiffs, falloff={im.name: (own["a1"], own["a2"])})
                             if offsets and own.get("fitted") else source)
                    measured, _ = shown.values(im.name, cam, view)
                    ok = mask & np.isfinite(rendered) & np.isfinite(measured)
                    d = (rendered - measured)[ok].astype(np.float64)
                    if offsets and d.size:
                        d -= np.median(d)
                    diffs.append(d)
                    cover.append(float(ok.mean()))
                pooled = np.concatenate(diffs) if diffs else np.zeros(0)
                result["offsets" if offsets else "raw"] = {
                    "mad": float(np.median(np.abs(pooled))) if pooled.size else np.nan, "cover": float(np.mean(cover)),
                    "per_view": [float(np.median(np.abs(d))) if d.size else np.nan for d in diffs],
                    "faces": mesh.num_faces, "faces_textured": mesh.texture.get("faces_textured")}
            model = document["models"][0]
            result["spread_raw"] = model["spread"]["std"]["median"]
            result["spread_offsets"] = ((model.get("image_offsets") or {}).get("spread_std_after") or {}).get("median",
                                                                                                              np.nan)
            result["fused"] = json.loads((ws.reports_dir / "dense.json").read_text()).get("num_points")
        rows[method] = result
        print(f"  {method}: done in {time.perf_counter() - t0:.1f} s", flush=True)
    methods = list(rows)
    table = [
        ("held-out MAD, values as measured (counts)", [_fmt(rows[m]["raw"]["mad"], 2) for m in methods]),
        ("  target: the points' spread across views (counts)", [_fmt(rows[m]["spread_raw"], 2) for m in methods]),
        ("held-out MAD, drift removed (offsets, fall-off) (counts)", [_fmt(rows[m]["offsets"]["mad"], 2)
                                                                      for m in methods]),
        ("  target: the spread after the drift (counts)", [_fmt(rows[m]["spread_offsets"], 2) for m in methods]),
        ("held-out pixels with a rendered value (%)", [_fmt(100 * rows[m]["raw"]["cover"], 1) for m in methods]),
        ("fused points", [str(rows[m]["fused"]) for m in methods]),
        ("mesh faces (textured)", [f"{rows[m]['raw'].get('faces')} ({rows[m]['raw'].get('faces_textured')})"
                                   for m in methods]),
        ("thermal + depth maps + fusion (s)", [_fmt(rows[m]["seconds"], 1) for m in methods]),
    ]
    _table(f"{THERMITAGE} held-out thermal views ({len(held)} of {len(ids)}), renders in {work / 'thermal'}:", table,
           methods)
    return rows


def _choices(text: str, allowed, what: str) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    bad = [s for s in items if s not in allowed]
    if bad or not items:
        raise argparse.ArgumentTypeError(f"{what}: choose from {', '.join(allowed)}; got {text!r}")
    return items


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     epilog="See the module docstring for what each part measures.")
    parser.add_argument("--parts", type=lambda s: _choices(s, PARTS, "--parts"), default=list(PARTS),
                        help="comma-separated: synthetic, real, heldout, thermal (default all)")
    parser.add_argument("--datasets", type=lambda s: _choices(s, DATASETS, "--datasets"), default=list(DATASETS),
                        help="real part: fountain, herzjesu (default both)")
    parser.add_argument("--methods", type=lambda s: _choices(s, METHODS, "--methods"), default=list(METHODS),
                        help="patchmatch, sweep (default both)")
    parser.add_argument("--work", default=None, help="keep the images, depth maps, clouds, meshes here "
                                                     "(default: a temporary folder, removed)")
    parser.add_argument("--synthetic-size", type=int, default=1600, help="synthetic image width, px (default 1600)")
    parser.add_argument("--synthetic-views", type=int, default=7, help="synthetic views (default 7)")
    parser.add_argument("--surface-samples", type=int, default=400_000,
                        help="true-surface samples drawn for the completeness (default 400000)")
    parser.add_argument("--real-size", type=int, default=1600, help="real depth maps' longest side, px (default 1600)")
    parser.add_argument("--sift-size", type=int, default=1600, help="SIFT detection size for the sparse points "
                                                                    "(default 1600)")
    parser.add_argument("--mesh-max-faces", type=int, default=None,
                        help="face budget of the meshes of the real and heldout parts (default: the dense stage's, "
                             "no decimation); texturing memory grows with the faces")
    parser.add_argument("--workers", type=int, default=0, help="depth-map processes (default 0: one per core)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    needed = (args.datasets if "real" in args.parts else []) + (["fountain"] if "heldout" in args.parts else [])
    missing = [DATASETS[k] for k in needed if not (shared_data_dir() / DATASETS[k] / "images").is_dir()]
    if "thermal" in args.parts and not (shared_data_dir() / THERMITAGE / "Datasets" / "TIR" / "RadTIFF").is_dir():
        missing.append(THERMITAGE)
    if missing:
        print(f"{', '.join(sorted(set(missing)))} not found under {shared_data_dir()} (set PHOTOGRAM_DATA)",
              file=sys.stderr)
        return 1
    tmp = None
    if args.work is None:
        tmp = tempfile.TemporaryDirectory(prefix="photogram-dense-bench-")
        work = Path(tmp.name)
    else:
        work = Path(args.work)
        work.mkdir(parents=True, exist_ok=True)
    try:
        start = time.perf_counter()
        warm = work / "warm-up"
        shutil.rmtree(warm, ignore_errors=True)
        warm.mkdir()
        _warm_up(warm)
        print(f"kernels ready ({time.perf_counter() - start:.1f} s); methods {', '.join(args.methods)}, "
              f"{args.workers or 'one per core'} depth-map workers", flush=True)
        nan = float("nan")
        f1 = {m: nan for m in METHODS}
        depth_err = fountain = heldout = thermal_mad = nan
        if "synthetic" in args.parts:
            syn = part_synthetic(args, work)
            f1 |= {m: r["scores"][0.005][2] for m, r in syn.items()}
            depth_err = 100 * syn["patchmatch"]["depth_err"] if "patchmatch" in syn else nan
        if "real" in args.parts:
            real = part_real(args, work)
            if "fountain" in real and "patchmatch" in real["fountain"]:
                fountain = real["fountain"]["patchmatch"]["total"]
        if "heldout" in args.parts:
            held = part_heldout(args, work)
            heldout = held["patchmatch"]["psnr"] if "patchmatch" in held else nan
        if "thermal" in args.parts:
            thermal = part_thermal(args, work)
            method = "patchmatch" if "patchmatch" in thermal else next(iter(thermal))
            thermal_mad = thermal[method]["raw"]["mad"]
        print(f"total {time.perf_counter() - start:.0f} s")
        print(f"RESULT f1_patchmatch={f1['patchmatch']:.4f} f1_sweep={f1['sweep']:.4f} depth_err_pct={depth_err:.4f} "
              f"fountain_seconds={fountain:.1f} heldout_psnr={heldout:.2f} "
              f"thermal_mad_counts={thermal_mad:.2f}")
    finally:
        if tmp is not None:
            tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
