"""Fusion of depth maps into one dense point cloud, by geometric consistency across views.

For each reference image r in turn (its depth map and those of its source views memory-mapped from
disk, so memory stays at a few depth maps whatever the number of images), every valid pixel p that no
earlier fused point has used is back-projected to X and checked in every source view n:

* X projects to pixel q of n (inside the image), where n has a depth z_n;
* depth agreement: |z_n - z_n(X)| / z_n(X) <= ``max_depth_error`` (z_n(X): X's depth in n);
* reprojection agreement: the point of n at q with depth z_n, projected back into r, lands within
  ``max_reprojection_px`` of p (the forward–backward check of Galliani et al., ICCV 2015, and
  MVSNet's filter, Yao et al., ECCV 2018).

A pixel agreed on by at least ``min_consistent`` source views becomes a point: the mean of the
agreeing 3D points, their mean colour, mean normal (in world coordinates), mean temperature (when a
temperature image is given) and the list of images that see it (its visibility, the input of
meshing and of the report's 3D viewer). The pixels of the source views that took part are marked as
used, so one surface patch gives one point, not one per view (COLMAP's fusion does the same,
Schönberger et al., ECCV 2016).

Outputs: :func:`write_fused` writes ``fused.ply`` (x y z, nx ny nz, red green blue, ``views`` and,
when present, ``temperature``) and ``fused.ply.vis`` in COLMAP's binary visibility layout (uint64
point count, then per point a uint32 count and that many uint32 image indices into the sorted image
ids of the dense model).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.progress import progress

__all__ = ["FusedPoints", "FusionOptions", "FusionView", "fuse_depth_maps", "read_visibility", "write_fused"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class FusionOptions:
    """Options of the fusion.

    Attributes:
        min_consistent: source views that must agree with a reference pixel (k).
        max_depth_error: largest relative depth difference of an agreeing view.
        max_reprojection_px: largest forward–backward reprojection distance of an agreeing view (pixels).
        max_normal_angle_deg: largest angle between the normals of the two views (180: no check).
    """

    min_consistent: int = 2
    max_depth_error: float = 0.01
    max_reprojection_px: float = 1.0
    max_normal_angle_deg: float = 180.0


@dataclass
class FusionView:
    """One image as the fusion sees it.

    Attributes:
        image_id: id in the model.
        camera: pinhole camera of the depth map's size.
        cam_from_world: pose.
        depth_path: ``.npy`` (H, W) float32 depth (NaN = invalid).
        normal_path: ``.npy`` (H, W, 3) float32 camera-frame normals, or None.
        image: loader of the (H, W, 3) BGR uint8 image at the depth map's size (for colours).
        sources: image ids of the views checked against it.
    """

    image_id: int
    camera: Camera
    cam_from_world: Rigid3
    depth_path: Path
    normal_path: Path | None
    image: Callable[[], np.ndarray]
    sources: Sequence[int]


@dataclass
class FusedPoints:
    """The fused cloud (N points).

    Attributes:
        points: (N, 3) float64 world positions.
        colors: (N, 3) uint8 RGB.
        normals: (N, 3) float32 unit normals (world), NaN where unknown.
        num_views: (N,) int32 images agreeing on the point (reference included).
        reprojection_px: (N,) float32 mean forward–backward reprojection distance of the agreeing
            source views (pixels).
        depth_error: (N,) float32 mean relative depth difference of the agreeing source views.
        vis_offsets, vis_images: visibility in CSR form: the images of point i are
            ``vis_images[vis_offsets[i]:vis_offsets[i + 1]]`` (image ids).
        temperature: (N,) float32 mean temperature of the agreeing views, or None.
    """

    points: np.ndarray
    colors: np.ndarray
    normals: np.ndarray
    num_views: np.ndarray
    reprojection_px: np.ndarray
    depth_error: np.ndarray
    vis_offsets: np.ndarray
    vis_images: np.ndarray
    temperature: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.points)

    def visibility(self, i: int) -> np.ndarray:
        """Image ids that see point i."""
        return self.vis_images[self.vis_offsets[i]:self.vis_offsets[i + 1]]


def _pixel_rays(camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """(P, 3) camera-frame rays with z = 1 through the centres of the given pixels."""
    xy = camera.cam_from_img(np.column_stack([cols + 0.5, rows + 0.5]))
    return np.column_stack([xy, np.ones(len(xy))])


def _project(camera: Camera, pose: Rigid3, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(pixels (P, 2), depth (P,)) of world points in a view; NaN pixels behind the camera."""
    Xc = pose.apply(X)
    z = Xc[:, 2]
    px = np.full((len(X), 2), np.nan)
    front = z > 1e-12
    px[front] = camera.img_from_cam(Xc[front])
    return px, z


def _rgb(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    return img[:, :, 2::-1] if img.shape[2] >= 3 else np.repeat(img[:, :, :1], 3, axis=2)


def load_map(path: Path, ndim: int, what: str) -> np.ndarray:
    """A depth/normal/confidence ``.npy`` memory-mapped (pickles refused).

    Raises:
        ValueError: naming the file, when it cannot be read as a numeric array of ``ndim`` dimensions.
    """
    try:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
    except FileNotFoundError:
        raise
    except Exception as err:  # truncated, random bytes, a pickle...: numpy names no file
        raise ValueError(f"{path}: not a readable {what} (.npy): {type(err).__name__}: {err}") from None
    if not isinstance(array, np.ndarray) or array.ndim != ndim or array.dtype.kind != "f":
        raise ValueError(f"{path}: a {what} must be a {ndim}-D float array, got "
                         f"{getattr(array, 'dtype', type(array).__name__)} {getattr(array, 'shape', '')}")
    return array


def fuse_depth_maps(views: Sequence[FusionView], options: FusionOptions | None = None,
                    temperature: Callable[[int], np.ndarray | None] | None = None) -> FusedPoints:
    """Fuse the depth maps of ``views`` into one point cloud (see the module docstring).

    Args:
        views: the images with depth maps, in the order they are taken as references.
        options: consistency thresholds.
        temperature: optional hook ``image_id -> (H, W) float temperature image at the depth map's
            size, or None`` (thermal sequences): the fused points then carry the mean temperature.
    Returns:
        the :class:`FusedPoints`.
    """
    options = options or FusionOptions()
    by_id = {v.image_id: v for v in views}
    used = {v.image_id: None for v in views}  # bool (H, W) masks, made on first use
    cos_normal = np.cos(np.radians(options.max_normal_angle_deg))
    chunks: list[dict[str, np.ndarray]] = []
    for view in progress(views, total=len(views), desc="fusion", unit="img"):
        depth = load_map(view.depth_path, 2, "depth map")
        h, w = depth.shape
        mask = np.isfinite(depth)
        if used[view.image_id] is not None:
            mask &= ~used[view.image_id]
        rows, cols = np.nonzero(mask)
        if rows.size == 0:
            continue
        z = np.asarray(depth[rows, cols], dtype=np.float64)
        rays = _pixel_rays(view.camera, rows, cols)
        world_from_ref = view.cam_from_world.inverse()
        X = world_from_ref.apply(rays * z[:, None])
        n_ref = None
        if view.normal_path is not None:
            normal = load_map(view.normal_path, 3, "normal map")
            if normal.shape != (h, w, 3):
                raise ValueError(f"{view.normal_path}: a normal map of shape {normal.shape}, the depth map "
                                 f"{view.depth_path.name} is {h}x{w}: expected ({h}, {w}, 3)")
            n_ref = np.asarray(normal[rows, cols], dtype=np.float64)
            n_ref = n_ref @ view.cam_from_world.rotation  # R^T n: camera -> world
        p = len(X)
        pos_sum = X.copy()
        nrm_sum = np.nan_to_num(n_ref) if n_ref is not None else np.zeros((p, 3))
        col_sum = _rgb(view.image())[rows, cols].astype(np.float64)
        temp_img = temperature(view.image_id) if temperature is not None else None
        t_sum = np.zeros(p)
        t_cnt = np.zeros(p)
        if temp_img is not None:
            t = np.asarray(temp_img, dtype=np.float64)[rows, cols]
            t_sum += np.nan_to_num(t)
            t_cnt += np.isfinite(t)
        count = np.ones(p, dtype=np.int32)
        reproj_sum = np.zeros(p)
        derr_sum = np.zeros(p)
        hits = []  # (source id, consistent mask, flat pixel index)
        for sid in view.sources:
            src = by_id.get(sid)
            if src is None:
                continue
            d_src = load_map(src.depth_path, 2, "depth map")
            hs, ws = d_src.shape
            px, z_proj = _project(src.camera, src.cam_from_world, X)
            qc, qr = np.floor(px[:, 0]), np.floor(px[:, 1])
            inside = np.isfinite(qc) & (qc >= 0) & (qc < ws) & (qr >= 0) & (qr < hs)
            qi = np.where(inside, qr, 0).astype(np.int64), np.where(inside, qc, 0).astype(np.int64)
            z_src = np.where(inside, np.asarray(d_src[qi[0], qi[1]], dtype=np.float64), np.nan)
            with np.errstate(invalid="ignore", divide="ignore"):
                rel = np.abs(z_src - z_proj) / z_proj
            ok = inside & np.isfinite(rel) & (rel <= options.max_depth_error)
            if used[sid] is not None:
                ok &= ~used[sid][qi[0], qi[1]]
            if not np.any(ok):
                continue
            idx = np.flatnonzero(ok)
            ray_s = _pixel_rays(src.camera, qi[0][idx], qi[1][idx])
            X_s = src.cam_from_world.inverse().apply(ray_s * z_src[idx, None])
            back, _ = _project(view.camera, view.cam_from_world, X_s)
            dist = np.linalg.norm(back - np.column_stack([cols[idx] + 0.5, rows[idx] + 0.5]), axis=1)
            good = np.isfinite(dist) & (dist <= options.max_reprojection_px)
            n_src = None
            if src.normal_path is not None and (n_ref is not None or options.max_normal_angle_deg < 180):
                n_src = np.asarray(load_map(src.normal_path, 3, "normal map")[qi[0][idx], qi[1][idx]], dtype=np.float64)
                n_src = n_src @ src.cam_from_world.rotation
                if n_ref is not None and options.max_normal_angle_deg < 180:
                    with np.errstate(invalid="ignore"):
                        good &= ~(np.sum(n_src * n_ref[idx], axis=1) < cos_normal)
            idx, dist = idx[good], dist[good]
            if idx.size == 0:
                continue
            sel = np.flatnonzero(good)
            pos_sum[idx] += X_s[sel]
            if n_src is not None:
                nrm_sum[idx] += np.nan_to_num(n_src[sel])
            col_sum[idx] += _rgb(src.image())[qi[0][idx], qi[1][idx]]
            if temperature is not None:
                ts = temperature(sid)
                if ts is not None:
                    t = np.asarray(ts, dtype=np.float64)[qi[0][idx], qi[1][idx]]
                    t_sum[idx] += np.nan_to_num(t)
                    t_cnt[idx] += np.isfinite(t)
            count[idx] += 1
            reproj_sum[idx] += dist
            derr_sum[idx] += rel[idx]
            hit = np.zeros(p, dtype=bool)
            hit[idx] = True
            hits.append((sid, hit, qi[0] * ws + qi[1]))
        keep = count - 1 >= options.min_consistent
        if not np.any(keep):
            continue
        # mark the pixels that went into kept points as used (reference and sources)
        if used[view.image_id] is None:
            used[view.image_id] = np.zeros((h, w), dtype=bool)
        used[view.image_id][rows[keep], cols[keep]] = True
        vis = [np.full(p, view.image_id, dtype=np.int64)[:, None]]
        vis_mask = [np.ones((p, 1), dtype=bool)]
        for sid, hit, flat in hits:
            sel = hit & keep
            src = by_id[sid]
            if used[sid] is None:
                used[sid] = np.zeros((src.camera.height, src.camera.width), dtype=bool)
            used[sid].ravel()[flat[sel]] = True
            vis.append(np.full((p, 1), sid, dtype=np.int64))
            vis_mask.append(hit[:, None])
        vis_ids = np.hstack(vis)[keep]
        vis_ok = np.hstack(vis_mask)[keep]
        nrm = nrm_sum[keep]
        with np.errstate(invalid="ignore", divide="ignore"):
            nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        c = count[keep].astype(np.float64)
        chunk = {"points": pos_sum[keep] / c[:, None],
                 "colors": np.clip(np.rint(col_sum[keep] / c[:, None]), 0, 255).astype(np.uint8),
                 "normals": nrm.astype(np.float32), "num_views": count[keep],
                 "reprojection_px": (reproj_sum[keep] / (c - 1)).astype(np.float32),
                 "depth_error": (derr_sum[keep] / (c - 1)).astype(np.float32),
                 "vis_counts": vis_ok.sum(axis=1), "vis_images": vis_ids[vis_ok]}
        if temperature is not None:
            with np.errstate(invalid="ignore", divide="ignore"):
                chunk["temperature"] = np.where(t_cnt[keep] > 0, t_sum[keep] / t_cnt[keep], np.nan).astype(np.float32)
        chunks.append(chunk)
        logger.debug("fusion: image %d: %d of %d pixels fused", view.image_id, int(keep.sum()), p)

    def cat(key, shape, dtype):
        return np.concatenate([ch[key] for ch in chunks]) if chunks else np.zeros(shape, dtype=dtype)

    counts = cat("vis_counts", (0,), np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    temps = None
    if temperature is not None:
        temps = cat("temperature", (0,), np.float32)
        if not np.any(np.isfinite(temps)):
            temps = None
    return FusedPoints(cat("points", (0, 3), np.float64), cat("colors", (0, 3), np.uint8),
                       cat("normals", (0, 3), np.float32), cat("num_views", (0,), np.int32),
                       cat("reprojection_px", (0,), np.float32), cat("depth_error", (0,), np.float32),
                       offsets, cat("vis_images", (0,), np.int64), temps)


def write_fused(path: str | os.PathLike, fused: FusedPoints, image_ids: Sequence[int] | None = None) -> None:
    """Write ``path`` (PLY) and ``path + '.vis'`` (COLMAP's binary visibility file).

    Args:
        path: the PLY file.
        fused: the cloud.
        image_ids: the sorted image ids the visibility indices refer to (default: the sorted ids
            that occur in the visibility).
    """
    from photogram.io.atomic import atomic_write_bytes
    from photogram.io.ply import write_ply

    path = Path(path)
    extra = {"views": fused.num_views.astype(np.uint8 if fused.num_views.max(initial=0) < 256 else np.int32)}
    if fused.temperature is not None:
        extra["temperature"] = fused.temperature.astype(np.float32)
    normals = np.nan_to_num(fused.normals).astype(np.float32)
    write_ply(path, fused.points.astype(np.float32), fused.colors, normals, extra, coord_dtype=np.float32)
    ids = np.asarray(sorted(set(fused.vis_images.tolist())) if image_ids is None else sorted(image_ids))
    index = np.searchsorted(ids, fused.vis_images)
    counts = np.diff(fused.vis_offsets)
    body = np.empty(len(counts) + len(index), dtype="<u4")
    starts = fused.vis_offsets[:-1] + np.arange(len(counts))  # position of each point's count
    body[starts] = counts
    mask = np.ones(len(body), dtype=bool)
    mask[starts] = False
    body[mask] = index
    atomic_write_bytes(Path(str(path) + ".vis"), np.array([len(counts)], dtype="<u8").tobytes() + body.tobytes())


def read_visibility(path: str | os.PathLike) -> list[np.ndarray]:
    """Read a COLMAP ``fused.ply.vis`` file: per point, the (K,) uint32 image indices that see it."""
    data = Path(path).read_bytes()
    if len(data) < 8:
        raise ValueError(f"{path}: not a visibility file (shorter than its 8-byte count)")
    n = int(np.frombuffer(data, dtype="<u8", count=1)[0])
    words = np.frombuffer(data, dtype="<u4", offset=8)
    out, pos = [], 0
    for _ in range(n):  # a loop over points, only in this reader (tests and tools)
        if pos >= len(words):
            raise ValueError(f"{path}: truncated after {len(out)} of {n} points")
        k = int(words[pos])
        out.append(words[pos + 1:pos + 1 + k].copy())
        pos += 1 + k
    if pos != len(words):
        raise ValueError(f"{path}: {len(words) - pos} words after the last point")
    return out
