"""Texture-mapped meshes from a reconstruction's images, after Waechter, Moehrle & Goesele.

M. Waechter, N. Moehrle, M. Goesele, "Let there be color! Large-scale texturing of 3D
reconstructions", ECCV 2014. The steps and what is simplified here:

1. **Candidate views** (§3): a view is a candidate for a face when the face's centroid and its
   three vertices project inside the image, in front of the camera, the face is front-facing
   (``n · (C - centroid) > 0``, normal from the counter-clockwise winding ``(v1-v0) x (v2-v0)``) and
   the face is *visible* in that view's z-buffer (:func:`photogram.dense.raster.rasterize`): at the
   centroid and at three points shrunk 20 % from the vertices towards it, the z-buffer holds the face
   itself or a depth within ``depth_tolerance`` (relative) of the sample's depth. Partly occluded
   faces are therefore rejected, not only those occluded at their centre.
2. **Data term**: Waechter integrates the gradient magnitude over the face's projection; here the
   quality is the projected area in pixels times the cosine of the viewing angle (resolution and
   obliqueness, no image content), normalised per face into a cost ``1 - q / max_views(q)`` in [0, 1].
   **Photo-consistency** (Waechter's check against moving occluders, §3.1, simplified): with at
   least three candidates, a view whose mean colour on the face (mean of the four sample points)
   lies more than ``photo_threshold`` (8-bit levels, Euclidean in BGR) from the per-channel median of
   the candidates is dropped (Waechter uses a mean-shift mode and a Gaussian model instead of the
   median).
3. **Smoothness**: a Potts penalty ``smoothness`` for every pair of edge-adjacent faces with
   different views. Waechter minimises the MRF with alpha-expansion graph cuts; here a few sweeps of
   iterated conditional modes (ICM, Besag 1986) start from the best view of each face — a local
   minimum, good enough to merge faces into large charts.
4. **Atlas**: connected faces with the same view form a chart; its UVs are the projections of its
   vertices in that view, and the chart's bounding box (plus ``margin`` pixels) is copied
   pixel-aligned into the atlas by a shelf packer (charts sorted by height). Faces without a
   candidate view share a small flat patch of ``untextured_color``.
5. **Seam levelling** (global colour adjustment, §4.2, simplified): per-(chart, vertex) additive
   corrections ``g`` minimise ``sum_seam_samples (f_A + g_A - f_B - g_B)^2 + (1/lambda)
   sum_chart_edges (g_i - g_j)^2`` (sparse linear least squares solved by its normal equations with
   a sparse LU, ``scipy.sparse.linalg.factorized``; Waechter's lambda = 0.1), where a seam sample is
   a point at t = 1/6, 1/2, 5/6 along an edge shared by faces of charts A and B, ``f`` its colour in
   each chart (bilinear in the atlas, moved 10 % towards the face's centroid so that a chart ending
   at an occlusion border does not read the occluder) and ``g`` there the linear interpolation of
   the edge's two vertex corrections (Waechter samples the seam edges and averages them per vertex).
   The corrections are interpolated barycentrically over each chart's triangles in atlas space and
   spread to its margin from the nearest covered pixel. Waechter's local Poisson editing of seams
   (§4.3) is not done.

Float textures (thermal radiometric values) use the same charts: the chart rectangles are
pixel-aligned copies of the source images, so :func:`float_atlas` copies each chart's rectangle
from the float images — exactly what bilinear sampling at the source pixel centres would return —
with no levelling unless asked (levelling changes measured values).

UV conventions: :attr:`TexturedMesh.uvs` follow OBJ (origin at the bottom-left of the atlas,
``v = 1 - y / H`` with ``y`` the atlas pixel coordinate, COLMAP convention); the glTF writer stores
``1 - v`` (glTF's origin is the top-left). Coordinates are written as they are (photogram's world
frame, no y-up conversion for glTF).
"""

from __future__ import annotations

import io
import json
import os
import struct
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numba
import numpy as np

from photogram.camera import Camera
from photogram.camera.pixels import sample_bilinear
from photogram.dense.raster import (
    Raster,
    check_mesh,
    project_vertices,
    rasterize,
    screen_weights,
    triangle_pixel_box,
)
from photogram.geometry.rigid import Rigid3

__all__ = [
    "ChartTable",
    "TextureOptions",
    "TexturedMesh",
    "face_adjacency",
    "float_atlas",
    "glb_bytes",
    "read_textured_obj",
    "render_textured",
    "select_views",
    "texture_mesh",
    "write_float_texture",
    "write_glb",
    "write_textured_obj",
]

ImageSource = Mapping[int, np.ndarray] | Mapping[int, Callable[[], np.ndarray]]


@dataclass(frozen=True)
class TextureOptions:
    """Options of :func:`texture_mesh`.

    Attributes:
        max_atlas_size: largest atlas side in pixels; a larger atlas is an error (downscale the
            images and cameras with :meth:`Camera.rescaled`, or raise this).
        margin: pixels copied around each chart's bounding box (bilinear sampling and mip-maps read
            beyond the triangles).
        smoothness: Potts penalty per pair of adjacent faces with different views, in units of the
            per-face data cost (which is in [0, 1]).
        icm_sweeps: sweeps of iterated conditional modes (0 keeps each face's best view).
        depth_tolerance: relative depth difference under which a z-buffer sample counts as the face
            itself (occlusion test).
        photo_consistency: drop photo-inconsistent candidate views (faces with >= 3 candidates).
        photo_threshold: distance in 8-bit BGR levels from the candidates' median colour above which
            a view is photo-inconsistent.
        level_seams: global seam levelling of the colour atlas.
        seam_lambda: Waechter's lambda: the within-chart smoothness of the corrections has weight
            1 / seam_lambda.
        untextured_color: BGR colour of faces seen by no view.
    """

    max_atlas_size: int = 8192
    margin: int = 2
    smoothness: float = 0.3
    icm_sweeps: int = 5
    depth_tolerance: float = 0.01
    photo_consistency: bool = True
    photo_threshold: float = 40.0
    level_seams: bool = True
    seam_lambda: float = 0.1
    untextured_color: tuple[int, int, int] = (128, 128, 128)

    def __post_init__(self) -> None:
        if int(self.max_atlas_size) < 16:
            raise ValueError(f"max_atlas_size must be >= 16 pixels, got {self.max_atlas_size}")
        if int(self.margin) < 1:
            raise ValueError(f"margin must be >= 1 pixel, got {self.margin}")
        if not (np.isfinite(self.smoothness) and self.smoothness >= 0):
            raise ValueError(f"smoothness must be finite and >= 0, got {self.smoothness}")
        if int(self.icm_sweeps) < 0:
            raise ValueError(f"icm_sweeps must be >= 0, got {self.icm_sweeps}")
        if not (0 < self.depth_tolerance < 1):
            raise ValueError(f"depth_tolerance must be in (0, 1), got {self.depth_tolerance}")
        if not self.photo_threshold > 0:
            raise ValueError(f"photo_threshold must be > 0, got {self.photo_threshold}")
        if not self.seam_lambda > 0:
            raise ValueError(f"seam_lambda must be > 0, got {self.seam_lambda}")
        if len(self.untextured_color) != 3 or not all(0 <= int(c) <= 255 for c in self.untextured_color):
            raise ValueError(f"untextured_color must be three values in 0..255, got {self.untextured_color}")


@dataclass
class ChartTable:
    """Where each chart's pixels come from and where they went, one row per chart (C,).

    Attributes:
        view_ids: (C,) int64 image id of the chart's view; -1 for the untextured patch.
        src_x, src_y: (C,) int64 top-left pixel (column, row) of the copied rectangle in the view.
        width, height: (C,) int64 rectangle size in pixels.
        atlas_x, atlas_y: (C,) int64 top-left pixel of the rectangle in the atlas.
    Atlas pixel ``(atlas_y + i, atlas_x + j)`` is a copy of view pixel ``(src_y + i, src_x + j)``.
    """

    view_ids: np.ndarray
    src_x: np.ndarray
    src_y: np.ndarray
    width: np.ndarray
    height: np.ndarray
    atlas_x: np.ndarray
    atlas_y: np.ndarray

    def __len__(self) -> int:
        return len(self.view_ids)


@dataclass
class TexturedMesh:
    """A mesh with a texture atlas.

    Attributes:
        vertices: (V, 3) float64 positions; faces: (F, 3) int32 vertex indices.
        uvs: (T, 2) float64 texture coordinates in [0, 1], OBJ convention (v up). One per
            (chart, vertex) "wedge".
        face_uvs: (F, 3) int32 indices into ``uvs`` of each face corner.
        uv_vertex: (T,) int32 vertex of each wedge; uv_chart: (T,) int32 chart of each wedge.
        uv_source: (T, 2) float64 pixel coordinates (COLMAP) of each wedge in its chart's view
            (NaN for the untextured patch).
        atlas: (H, W, 3) uint8 BGR atlas.
        charts: the :class:`ChartTable`; face_charts: (F,) int32 chart of each face.
        face_views: (F,) int64 image id chosen for each face, -1 where none saw it.
        image_sizes: {image id: (width, height)} of the views used.
        stats: counts and diagnostics (faces, charts, untextured faces, seam residuals).
    """

    vertices: np.ndarray
    faces: np.ndarray
    uvs: np.ndarray
    face_uvs: np.ndarray
    uv_vertex: np.ndarray
    uv_chart: np.ndarray
    uv_source: np.ndarray
    atlas: np.ndarray
    charts: ChartTable
    face_charts: np.ndarray
    face_views: np.ndarray
    image_sizes: dict[int, tuple[int, int]]
    stats: dict = field(default_factory=dict)

    def atlas_pixels(self) -> np.ndarray:
        """(T, 2) wedge positions in atlas pixels (COLMAP convention, y down)."""
        h, w = self.atlas.shape[:2]
        return np.stack([self.uvs[:, 0] * w, (1.0 - self.uvs[:, 1]) * h], axis=1)


# ---------------------------------------------------------------------------------------------- helpers


def _get_image(images: ImageSource, image_id: int, camera: Camera, kind: str = "colour") -> np.ndarray:
    if image_id not in images:
        raise ValueError(f"texture: no image for view {image_id}")
    item = images[image_id]
    img = np.asarray(item() if callable(item) else item)
    expected = (camera.height, camera.width)
    if kind == "colour":
        if img.ndim == 2:
            img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.dtype == np.uint8 else img
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            raise ValueError(f"texture: image {image_id} must be BGR uint8 (H, W, 3), got {img.dtype} {img.shape}")
    elif img.ndim != 2:
        raise ValueError(f"texture: float image {image_id} must be (H, W), got shape {img.shape}")
    if img.shape[:2] != expected:
        raise ValueError(f"texture: image {image_id} is {img.shape[1]}x{img.shape[0]} but its camera is "
                         f"{camera.width}x{camera.height}")
    return img


def face_adjacency(faces: np.ndarray, num_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """Edge adjacency of faces: faces sharing an (undirected) edge are neighbours.

    Args:
        faces: (F, 3) int vertex indices; num_vertices: V.
    Returns:
        (indptr (F+1,), indices) CSR neighbour lists (int64). A non-manifold edge links its faces in
        a chain.
    """
    f = np.asarray(faces, dtype=np.int64)
    nf = len(f)
    if nf == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e.sort(axis=1)
    key = e[:, 0] * np.int64(num_vertices) + e[:, 1]
    owner = np.tile(np.arange(nf, dtype=np.int64), 3)
    order = np.argsort(key, kind="stable")
    key, owner = key[order], owner[order]
    same = key[1:] == key[:-1]
    a, b = owner[:-1][same], owner[1:][same]
    keep = a != b
    a, b = a[keep], b[keep]
    src = np.concatenate([a, b])
    dst = np.concatenate([b, a])
    order = np.lexsort((dst, src))
    src, dst = src[order], dst[order]
    indptr = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=nf), out=indptr[1:])
    return indptr, dst


@numba.njit(cache=True)
def _icm_kernel(labels, cand_ptr, cand_view, cand_cost, adj_ptr, adj, weight, sweeps):  # pragma: no cover
    for _ in range(sweeps):
        changed = 0
        for f in range(labels.shape[0]):
            s, e = cand_ptr[f], cand_ptr[f + 1]
            if s == e:
                continue
            best = np.inf
            best_label = labels[f]
            for k in range(s, e):
                lab = cand_view[k]
                energy = cand_cost[k]
                for j in range(adj_ptr[f], adj_ptr[f + 1]):
                    if labels[adj[j]] != lab:
                        energy += weight
                if energy < best - 1e-12:
                    best = energy
                    best_label = lab
            if best_label != labels[f]:
                labels[f] = best_label
                changed += 1
        if changed == 0:
            break
    return labels


@numba.njit(cache=True)
def _raster_values_kernel(tri_px, tri_val, out, mask):  # pragma: no cover - numba
    """Affine interpolation of per-corner values over 2-D triangles into an (h, w, C) image."""
    h, w, nc = out.shape
    for t in range(tri_px.shape[0]):
        xa, ya = tri_px[t, 0, 0], tri_px[t, 0, 1]
        xb, yb = tri_px[t, 1, 0], tri_px[t, 1, 1]
        xc, yc = tri_px[t, 2, 0], tri_px[t, 2, 1]
        area = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya)
        if area == 0.0 or not np.isfinite(area):
            continue
        inv = 1.0 / area
        c0, c1, r0, r1 = triangle_pixel_box(xa, ya, xb, yb, xc, yc, w, h)
        for r in range(r0, r1 + 1):
            py = r + 0.5
            for c in range(c0, c1 + 1):
                qx = c + 0.5
                w0, w1, w2 = screen_weights(xa, ya, xb, yb, xc, yc, inv, qx, py)
                if w0 < -1e-9 or w1 < -1e-9 or w2 < -1e-9:
                    continue
                for k in range(nc):
                    out[r, c, k] = w0 * tri_val[t, 0, k] + w1 * tri_val[t, 1, k] + w2 * tri_val[t, 2, k]
                mask[r, c] = True


# ---------------------------------------------------------------------------------------------- views


@dataclass
class _Candidates:
    """Per-face candidate views in CSR form (sorted by face, then view order)."""

    ptr: np.ndarray  # (F+1,)
    view: np.ndarray  # (K,) view index (into the sorted view id list)
    quality: np.ndarray  # (K,) projected area * cos
    colour: np.ndarray  # (K, 3) mean colour on the face


def _face_geometry(vertices: np.ndarray, faces: np.ndarray):
    tri = vertices[faces]  # (F, 3, 3)
    centroid = tri.mean(axis=1)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    unit = normal / np.maximum(length, 1e-300)[:, None]
    samples = np.concatenate([centroid[:, None, :], centroid[:, None, :] + 0.8 * (tri - centroid[:, None, :])], axis=1)
    return centroid, unit, length > 0, samples  # samples (F, 4, 3)


def _view_candidates(vertices, faces, geometry, camera: Camera, pose: Rigid3, image, depth_tolerance: float):
    """Candidate mask, quality and mean colour of every face in one view, and the view's raster."""
    centroid, unit, nondegenerate, samples = geometry
    nf = len(faces)
    raster = rasterize(vertices, faces, camera, pose)
    vpx, vz = project_vertices(vertices, camera, pose)
    w, h = camera.width, camera.height
    fpx = vpx[faces]  # (F, 3, 2)
    inside_v = np.all(np.isfinite(fpx), axis=(1, 2)) & np.all(vz[faces] > 0, axis=1)
    inside_v &= np.all((fpx[..., 0] >= 0) & (fpx[..., 0] <= w) & (fpx[..., 1] >= 0) & (fpx[..., 1] <= h), axis=1)
    spx, sz = project_vertices(samples.reshape(-1, 3), camera, pose)
    spx, sz = spx.reshape(nf, 4, 2), sz.reshape(nf, 4)
    col = np.floor(np.nan_to_num(spx[..., 0], nan=-1.0)).astype(np.int64)
    row = np.floor(np.nan_to_num(spx[..., 1], nan=-1.0)).astype(np.int64)
    inside_s = (sz > 0) & (col >= 0) & (col < w) & (row >= 0) & (row < h)
    colc, rowc = np.clip(col, 0, w - 1), np.clip(row, 0, h - 1)
    buf_id = raster.face_ids[rowc, colc]
    buf_z = raster.depth[rowc, colc]
    own = buf_id == np.arange(nf)[:, None]
    with np.errstate(invalid="ignore"):
        near = np.abs(buf_z - sz) <= depth_tolerance * sz
    visible = np.all(inside_s & (own | near), axis=1)
    centre = pose.projection_center()
    to_cam = centre - centroid
    cos = np.einsum("ij,ij->i", unit, to_cam) / np.maximum(np.linalg.norm(to_cam, axis=1), 1e-300)
    mask = inside_v & visible & nondegenerate & (cos > 0)
    d1, d2 = fpx[:, 1] - fpx[:, 0], fpx[:, 2] - fpx[:, 0]
    area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    quality = np.where(mask, area * cos, 0.0)
    idx = np.flatnonzero(mask)
    colour = sample_bilinear(image, spx[idx].reshape(-1, 2)).reshape(len(idx), 4, -1).mean(axis=1)
    return idx, quality[idx], colour, raster


def _photo_consistency(cand_face, cand_colour, threshold: float) -> np.ndarray:
    """Keep-mask of candidates: False for views far from their face's median colour (>= 3 views)."""
    k = len(cand_face)
    if k == 0:
        return np.zeros(0, dtype=bool)
    count = np.bincount(cand_face)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    n = count[cand_face]
    rank_lo = start[cand_face] + (n - 1) // 2
    rank_hi = start[cand_face] + n // 2
    median = np.empty((k, cand_colour.shape[1]))
    for c in range(cand_colour.shape[1]):
        order = np.lexsort((cand_colour[:, c], cand_face))
        vals = cand_colour[order, c]
        median[:, c] = 0.5 * (vals[rank_lo] + vals[rank_hi])
    dist = np.linalg.norm(cand_colour - median, axis=1)
    return (n < 3) | (dist <= threshold)


def select_views(vertices: np.ndarray, faces: np.ndarray, cameras: Mapping[int, Camera],
                 poses: Mapping[int, Rigid3], images: ImageSource, options: TextureOptions | None = None,
                 keep_rasters: bool = False) -> tuple[np.ndarray, dict]:
    """Choose a view for every face (candidates, data term, photo-consistency, Potts ICM).

    Args:
        vertices: (V, 3) world positions; faces: (F, 3) int vertex indices (counter-clockwise seen
            from outside).
        cameras, poses, images: per image id, its :class:`Camera`, ``cam_from_world`` and BGR uint8
            (H, W, 3) image (or a zero-argument callable returning it), at the camera's size.
        options: see :class:`TextureOptions`.
        keep_rasters: also return each view's :class:`~photogram.dense.raster.Raster` in the info.
    Returns:
        face_views: (F,) int64 chosen image id per face, -1 where no view qualifies.
        info: {"candidates": (F,) number of candidate views, "rasters": {id: Raster} if asked}.
    """
    options = options or TextureOptions()
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    ids = sorted(int(i) for i in poses if i in cameras)
    if not ids:
        raise ValueError("texture: no view has both a camera and a pose")
    geometry = _face_geometry(v, f)
    parts_face, parts_view, parts_q, parts_col = [], [], [], []
    rasters: dict[int, Raster] = {}
    for k, iid in enumerate(ids):
        image = _get_image(images, iid, cameras[iid])
        idx, q, col, raster = _view_candidates(v, f, geometry, cameras[iid], poses[iid], image, options.depth_tolerance)
        parts_face.append(idx)
        parts_view.append(np.full(len(idx), k, dtype=np.int64))
        parts_q.append(q)
        parts_col.append(col)
        if keep_rasters:
            rasters[iid] = raster
    cface = np.concatenate(parts_face)
    cview = np.concatenate(parts_view)
    cq = np.concatenate(parts_q)
    ccol = np.concatenate(parts_col) if parts_col else np.zeros((0, 3))
    order = np.lexsort((cview, cface))
    cface, cview, cq, ccol = cface[order], cview[order], cq[order], ccol[order]
    if options.photo_consistency:
        keep = _photo_consistency(cface, ccol, options.photo_threshold)
        cface, cview, cq = cface[keep], cview[keep], cq[keep]
    nf = len(f)
    count = np.bincount(cface, minlength=nf)
    ptr = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(count, out=ptr[1:])
    qmax = np.zeros(nf)
    np.maximum.at(qmax, cface, cq)
    cost = 1.0 - cq / np.maximum(qmax[cface], 1e-300)
    labels = np.full(nf, -1, dtype=np.int64)
    if len(cface):
        best = np.lexsort((cost, cface))
        first = np.concatenate([[True], cface[best][1:] != cface[best][:-1]])
        labels[cface[best][first]] = cview[best][first]
    adj_ptr, adj = face_adjacency(f, len(v))
    if options.icm_sweeps > 0 and options.smoothness > 0 and len(cface):
        labels = _icm_kernel(labels, ptr, cview, cost, adj_ptr, adj, float(options.smoothness), int(options.icm_sweeps))
    id_arr = np.asarray(ids, dtype=np.int64)
    face_views = np.where(labels >= 0, id_arr[np.maximum(labels, 0)], -1)
    info: dict = {"candidates": count}
    if keep_rasters:
        info["rasters"] = rasters
    return face_views, info


# ---------------------------------------------------------------------------------------------- atlas


def _charts(face_views: np.ndarray, adj_ptr: np.ndarray, adj: np.ndarray) -> np.ndarray:
    """(F,) chart index: connected components of edge-adjacent faces with the same view; all faces
    with no view (-1) form the last chart."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nf = len(face_views)
    src = np.repeat(np.arange(nf), np.diff(adj_ptr))
    same = (face_views[src] == face_views[adj]) & (face_views[src] >= 0)
    graph = coo_matrix((np.ones(int(same.sum())), (src[same], adj[same])), shape=(nf, nf))
    _, comp = connected_components(graph, directed=False)
    textured = face_views >= 0
    out = np.full(nf, -1, dtype=np.int64)
    if textured.any():
        _, out[textured] = np.unique(comp[textured], return_inverse=True)
    n_tex = int(out.max()) + 1 if textured.any() else 0
    out[~textured] = n_tex
    return out


def _shelf_pack(widths: np.ndarray, heights: np.ndarray, max_size: int) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Shelf packing of rectangles sorted by height: (x, y, atlas width, atlas height), sizes
    multiples of 4. Raises ValueError when the atlas would exceed ``max_size``."""
    n = len(widths)
    total = float(np.sum(widths * heights))
    width = int(max(widths.max(initial=1), np.ceil(np.sqrt(total) * 1.15)))
    width = (width + 3) // 4 * 4
    if width > max_size:
        raise ValueError(f"texture atlas would need {width} pixels across (> max_atlas_size {max_size}); "
                         "downscale the images and cameras or raise max_atlas_size")
    x = np.zeros(n, dtype=np.int64)
    y = np.zeros(n, dtype=np.int64)
    order = np.lexsort((-widths, -heights))
    cx = cy = shelf = 0
    for i in order:  # one iteration per chart (not per point)
        if cx + widths[i] > width:
            cy += shelf
            cx = shelf = 0
        x[i], y[i] = cx, cy
        cx += int(widths[i])
        shelf = max(shelf, int(heights[i]))
    height = (cy + shelf + 3) // 4 * 4
    if height > max_size:
        raise ValueError(f"texture atlas would need {width}x{height} pixels (> max_atlas_size {max_size}); "
                         "downscale the images and cameras or raise max_atlas_size")
    return x, y, width, height


def _level_seams(atlas: np.ndarray, textured: TexturedMesh, seam_lambda: float) -> tuple[np.ndarray, dict]:
    """Global seam levelling (module docstring, step 5) of an (H, W, C) or (H, W) atlas; returns the
    levelled float32 atlas and residual statistics."""
    from scipy import ndimage
    from scipy.sparse import coo_matrix, identity
    from scipy.sparse.linalg import factorized

    charts = textured.charts
    values = atlas.astype(np.float32, copy=True)
    squeeze = values.ndim == 2
    if squeeze:
        values = values[..., None]
    nc = values.shape[2]
    tex_chart = charts.view_ids >= 0
    nt = len(textured.uvs)
    apx = textured.atlas_pixels()
    # seam edges: edge-adjacent faces of different textured charts; samples at t = 1/6, 1/2, 5/6
    # along the shared edge, moved 10 % towards each face's centroid (away from occlusion borders)
    adj_ptr, adj = face_adjacency(textured.faces, len(textured.vertices))
    fa = np.repeat(np.arange(len(textured.faces)), np.diff(adj_ptr))
    fb = adj
    ca, cb = textured.face_charts[fa], textured.face_charts[fb]
    keep = (fa < fb) & (ca != cb) & tex_chart[ca] & tex_chart[cb]
    fa, fb = fa[keep], fb[keep]
    stats = {"seam_edges": len(fa)}
    if len(fa) == 0:
        stats.update(seam_rms_before=0.0, seam_rms_after=0.0)
        return values[..., 0] if squeeze else values, stats
    va, vb = textured.faces[fa], textured.faces[fb]
    shared = (va[:, :, None] == vb[:, None, :]).any(axis=2)  # (E, 3) corners of fa on the edge
    ka = np.argsort(~shared, axis=1, kind="stable")[:, :2]  # the two shared corners of fa
    vi = np.take_along_axis(va, ka, axis=1)  # (E, 2) the edge's vertices
    kb = np.stack([np.argmax(vb == vi[:, :1], axis=1), np.argmax(vb == vi[:, 1:], axis=1)], axis=1)
    wa = np.take_along_axis(textured.face_uvs[fa], ka, axis=1).astype(np.int64)  # (E, 2) wedges in chart A
    wb = np.take_along_axis(textured.face_uvs[fb], kb, axis=1).astype(np.int64)
    cen_a = apx[textured.face_uvs[fa]].mean(axis=1)
    cen_b = apx[textured.face_uvs[fb]].mean(axis=1)
    t = np.array([1.0 / 6.0, 0.5, 5.0 / 6.0])

    def sample(w, cen, chart):
        p = (1 - t)[None, :, None] * apx[w[:, :1]] + t[None, :, None] * apx[w[:, 1:]]  # (E, 3, 2)
        p = p + 0.1 * (cen[:, None, :] - p)
        lo = np.stack([charts.atlas_x, charts.atlas_y], axis=1)[chart][:, None, :] + 0.5
        hi = lo + np.stack([charts.width, charts.height], axis=1)[chart][:, None, :] - 1.0
        return sample_bilinear(np.nan_to_num(values), np.clip(p, lo, hi).reshape(-1, 2))

    f_a = sample(wa, cen_a, textured.face_charts[fa])
    f_b = sample(wb, cen_b, textured.face_charts[fb])
    ns = len(f_a)
    tt = np.tile(t, len(fa))
    cols_s = np.stack([np.repeat(wa[:, 0], 3), np.repeat(wa[:, 1], 3), np.repeat(wb[:, 0], 3),
                       np.repeat(wb[:, 1], 3)], axis=1)
    vals_s = np.stack([1 - tt, tt, -(1 - tt), -tt], axis=1)
    # smoothness equations along the edges of textured faces (wedges of one chart)
    ftex = tex_chart[textured.face_charts]
    fu = textured.face_uvs[ftex].astype(np.int64)
    ea = np.concatenate([fu[:, 0], fu[:, 1], fu[:, 2]])
    eb = np.concatenate([fu[:, 1], fu[:, 2], fu[:, 0]])
    ws = 1.0 / np.sqrt(seam_lambda)
    ne = len(ea)
    rows = np.concatenate([np.repeat(np.arange(ns), 4), ns + np.arange(ne), ns + np.arange(ne)])
    cols = np.concatenate([cols_s.ravel(), ea, eb])
    vals = np.concatenate([vals_s.ravel(), np.full(ne, ws), np.full(ne, -ws)])
    A = coo_matrix((vals, (rows, cols)), shape=(ns + ne, nt)).tocsr()
    rhs = np.zeros((ns + ne, nc))
    rhs[:ns] = f_b - f_a
    # normal equations (A^T A + damp^2 I) g = A^T rhs, one sparse LU for all channels (lsqr converges
    # slowly on the large charts' Laplacians); the tiny damping fixes the free global offset
    normal = (A.T @ A + 1e-6 * identity(nt, format="csr")).tocsc()
    g = np.asarray(factorized(normal)(np.asarray(A.T @ rhs)), dtype=np.float64).reshape(nt, nc)
    residual = A[:ns] @ g - rhs[:ns]
    before = np.sqrt(np.mean(np.sum(rhs[:ns] ** 2, axis=1)))
    after = np.sqrt(np.mean(np.sum(residual ** 2, axis=1)))
    stats.update(seam_rms_before=float(before), seam_rms_after=float(after))
    # apply: barycentric interpolation over each chart's triangles in atlas space, nearest fill
    face_order = np.argsort(textured.face_charts, kind="stable")
    fc_sorted = textured.face_charts[face_order]
    bounds = np.searchsorted(fc_sorted, np.arange(len(charts) + 1))
    for c in np.flatnonzero(tex_chart):  # one iteration per chart
        fs = face_order[bounds[c]:bounds[c + 1]]
        if len(fs) == 0:
            continue
        x0, y0, w, h = int(charts.atlas_x[c]), int(charts.atlas_y[c]), int(charts.width[c]), int(charts.height[c])
        corners = textured.face_uvs[fs].astype(np.int64)
        tri_px = apx[corners] - np.array([x0, y0], dtype=np.float64)
        tri_val = g[corners]
        corr = np.zeros((h, w, nc))
        mask = np.zeros((h, w), dtype=bool)
        _raster_values_kernel(np.ascontiguousarray(tri_px), np.ascontiguousarray(tri_val), corr, mask)
        if not mask.any():
            continue
        if not mask.all():
            _, (ri, ci) = ndimage.distance_transform_edt(~mask, return_indices=True)
            corr = corr[ri, ci]
        values[y0:y0 + h, x0:x0 + w] += corr.astype(np.float32)
    return values[..., 0] if squeeze else values, stats


def texture_mesh(vertices: np.ndarray, faces: np.ndarray, cameras: Mapping[int, Camera],
                 poses: Mapping[int, Rigid3], images: ImageSource,
                 options: TextureOptions | None = None) -> TexturedMesh:
    """A texture atlas for a mesh from posed images (Waechter et al. 2014; see the module docstring).

    Args:
        vertices: (V, 3) float world positions.
        faces: (F, 3) int vertex indices, counter-clockwise seen from outside (front faces).
        cameras: {image id: Camera}, each with the size of its image; projection uses the model as
            given (distortion included).
        poses: {image id: cam_from_world}.
        images: {image id: BGR uint8 (H, W, 3) array, or a zero-argument callable returning one}
            (callables are called twice: view selection, then atlas copy — nothing is cached).
        options: :class:`TextureOptions`.
    Returns:
        the :class:`TexturedMesh`.
    Raises:
        ValueError: bad shapes, an image missing or of the wrong size, the atlas larger than
            ``options.max_atlas_size``.
    """
    options = options or TextureOptions()
    v, f = check_mesh(vertices, faces)
    nf = len(f)
    face_views, _ = select_views(v, f, cameras, poses, images, options)
    adj_ptr, adj = face_adjacency(f, len(v))
    face_charts = _charts(face_views, adj_ptr, adj)
    n_charts = int(face_charts.max()) + 1 if nf else 0
    chart_view = np.full(n_charts, -1, dtype=np.int64)
    chart_view[face_charts] = face_views
    # wedges: one per (chart, vertex)
    corner_chart = np.repeat(face_charts, 3)
    corner_vertex = f.ravel()
    key = corner_chart * np.int64(len(v)) + corner_vertex
    ukey, corner_wedge = np.unique(key, return_inverse=True)
    uv_chart = (ukey // len(v)).astype(np.int64)
    uv_vertex = (ukey % len(v)).astype(np.int64)
    nt = len(ukey)
    uv_source = np.full((nt, 2), np.nan)
    for iid in np.unique(chart_view[chart_view >= 0]):  # one iteration per view
        sel = np.flatnonzero(chart_view[uv_chart] == iid)
        uv_source[sel] = project_vertices(v[uv_vertex[sel]], cameras[int(iid)], poses[int(iid)])[0]
    # chart rectangles in their views
    m = int(options.margin)
    src_x = np.zeros(n_charts, dtype=np.int64)
    src_y = np.zeros(n_charts, dtype=np.int64)
    widths = np.full(n_charts, 4, dtype=np.int64)
    heights = np.full(n_charts, 4, dtype=np.int64)
    tex = np.flatnonzero(chart_view >= 0)
    if len(tex):
        lo = np.full((n_charts, 2), np.inf)
        hi = np.full((n_charts, 2), -np.inf)
        ok = chart_view[uv_chart] >= 0
        np.minimum.at(lo, uv_chart[ok], uv_source[ok])
        np.maximum.at(hi, uv_chart[ok], uv_source[ok])
        size = np.array([[cameras[int(i)].width, cameras[int(i)].height] for i in chart_view[tex]], dtype=np.int64)
        x0 = np.clip(np.floor(lo[tex]).astype(np.int64) - m, 0, size - 1)
        x1 = np.clip(np.ceil(hi[tex]).astype(np.int64) + m, x0 + 1, size)
        src_x[tex], src_y[tex] = x0[:, 0], x0[:, 1]
        widths[tex], heights[tex] = x1[:, 0] - x0[:, 0], x1[:, 1] - x0[:, 1]
    ax, ay, aw, ah = _shelf_pack(widths, heights, int(options.max_atlas_size))
    charts = ChartTable(chart_view, src_x, src_y, widths, heights, ax, ay)
    atlas = np.zeros((ah, aw, 3), dtype=np.uint8)
    for iid in np.unique(chart_view[chart_view >= 0]):  # one image load per view
        image = _get_image(images, int(iid), cameras[int(iid)])
        for c in np.flatnonzero(chart_view == iid):  # one copy per chart
            atlas[ay[c]:ay[c] + heights[c], ax[c]:ax[c] + widths[c]] = \
                image[src_y[c]:src_y[c] + heights[c], src_x[c]:src_x[c] + widths[c]]
    untex = np.flatnonzero(chart_view < 0)
    for c in untex:
        atlas[ay[c]:ay[c] + heights[c], ax[c]:ax[c] + widths[c]] = np.asarray(options.untextured_color, dtype=np.uint8)
    # UVs: atlas pixel = source pixel - rectangle origin + atlas origin; untextured: patch centre
    apx = np.empty((nt, 2))
    offset = np.stack([ax - src_x, ay - src_y], axis=1).astype(np.float64)
    apx[:] = uv_source + offset[uv_chart]
    for c in untex:
        apx[uv_chart == c] = [ax[c] + 0.5 * widths[c], ay[c] + 0.5 * heights[c]]
    uvs = np.stack([apx[:, 0] / aw, 1.0 - apx[:, 1] / ah], axis=1)
    textured = TexturedMesh(
        vertices=v, faces=f.astype(np.int32), uvs=uvs, face_uvs=corner_wedge.reshape(nf, 3).astype(np.int32),
        uv_vertex=uv_vertex.astype(np.int32), uv_chart=uv_chart.astype(np.int32), uv_source=uv_source, atlas=atlas,
        charts=charts, face_charts=face_charts.astype(np.int32), face_views=face_views,
        image_sizes={int(i): (cameras[int(i)].width, cameras[int(i)].height)
                     for i in np.unique(chart_view[chart_view >= 0])},
        stats={"faces": nf, "charts": len(tex), "untextured_faces": int(np.sum(face_views < 0)),
               "atlas_size": [aw, ah]},
    )
    if options.level_seams and len(tex) > 1:
        levelled, seam = _level_seams(atlas, textured, options.seam_lambda)
        textured.atlas = np.clip(np.rint(levelled), 0, 255).astype(np.uint8)
        for c in untex:  # the flat patch stays as it was
            rect = np.s_[ay[c]:ay[c] + heights[c], ax[c]:ax[c] + widths[c]]
            textured.atlas[rect] = atlas[rect]
        textured.stats.update(seam)
    return textured


def float_atlas(textured: TexturedMesh, images: Mapping[int, np.ndarray] | Mapping[int, Callable[[], np.ndarray]],
                level_seams: bool = False, seam_lambda: float = 0.1, fill: float = np.nan) -> np.ndarray:
    """The atlas of ``textured`` filled from float images (e.g. radiometric temperatures).

    The chart rectangles are pixel-aligned, so every atlas pixel is the value of its source pixel —
    what bilinear sampling at the source pixel centre returns — never an 8-bit copy.

    Args:
        textured: a :func:`texture_mesh` result whose views are the keys of ``images``.
        images: {image id: (H, W) float array at the size of the camera used for texturing, or a
            callable returning it}.
        level_seams: apply the seam levelling (changes measured values; off by default).
        seam_lambda: Waechter's lambda when levelling.
        fill: value of atlas pixels outside every chart and of the untextured patch.
    Returns:
        (H_atlas, W_atlas) float32 atlas.
    Raises:
        ValueError: an image missing, not 2-D, or not of the size the view had.
    """
    charts = textured.charts
    out = np.full(textured.atlas.shape[:2], fill, dtype=np.float32)
    for iid in np.unique(charts.view_ids[charts.view_ids >= 0]):  # one image load per view
        w, h = textured.image_sizes[int(iid)]
        image = _get_image(images, int(iid), Camera("PINHOLE", w, h, [1.0, 1.0, 0.0, 0.0]), kind="float")
        for c in np.flatnonzero(charts.view_ids == iid):
            sy, sx, ay, ax = charts.src_y[c], charts.src_x[c], charts.atlas_y[c], charts.atlas_x[c]
            out[ay:ay + charts.height[c], ax:ax + charts.width[c]] = \
                image[sy:sy + charts.height[c], sx:sx + charts.width[c]]
    if level_seams:
        out = _level_seams(out, textured, seam_lambda)[0].astype(np.float32)
    return out


def render_textured(textured: TexturedMesh, camera: Camera, cam_from_world: Rigid3,
                    atlas: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Render a textured mesh into a posed camera (z-buffer, bilinear atlas lookup).

    UVs are interpolated with the pixel's perspective-correct barycentrics.

    Args:
        textured: the mesh; camera, cam_from_world: the view.
        atlas: an atlas to sample instead of ``textured.atlas`` (e.g. :func:`float_atlas`'s), (H, W)
            or (H, W, C), same size.
    Returns:
        image: (h, w[, C]) samples in the atlas's dtype (0 where empty);
        mask: (h, w) bool covered pixels.
    """
    atlas = textured.atlas if atlas is None else atlas
    if atlas.shape[:2] != textured.atlas.shape[:2]:
        raise ValueError(f"atlas must be {textured.atlas.shape[:2]}, got {atlas.shape[:2]}")
    raster = rasterize(textured.vertices, textured.faces, camera, cam_from_world)
    mask = raster.mask
    rows, cols = np.nonzero(mask)
    corners = textured.face_uvs[raster.face_ids[rows, cols]]  # (N, 3)
    apx = textured.atlas_pixels()
    b = raster.barycentrics[rows, cols].astype(np.float64)
    uv = np.einsum("nk,nkj->nj", b, apx[corners])
    samples = sample_bilinear(atlas, uv)
    shape = (camera.height, camera.width, *atlas.shape[2:])
    image = np.zeros(shape, dtype=atlas.dtype)
    if np.issubdtype(atlas.dtype, np.integer):
        samples = np.clip(np.rint(samples), np.iinfo(atlas.dtype).min, np.iinfo(atlas.dtype).max)
    image[rows, cols] = samples.reshape((len(rows), *atlas.shape[2:])).astype(atlas.dtype)
    return image, mask


# ---------------------------------------------------------------------------------------------- writers


def _encode_png(image: np.ndarray) -> bytes:
    """The PNG bytes of an atlas, for embedding in a .glb (files go through :func:`photogram.io.images.write_png`)."""
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError("could not encode the atlas as PNG")
    return buf.tobytes()


def write_textured_obj(path: str | os.PathLike, textured: TexturedMesh) -> tuple[Path, Path, Path]:
    """Write Wavefront OBJ + MTL + PNG atlas, atomically.

    ``NAME.obj`` (``v``, ``vt``, ``f a/a b/b c/c``, ``mtllib``, ``usemtl``), ``NAME.mtl``
    (``map_Kd NAME.png``) and ``NAME.png`` beside it.

    Returns:
        the three paths (obj, mtl, png).
    """
    from photogram.io.atomic import atomic_write_bytes
    from photogram.io.images import write_png

    obj = Path(path)
    mtl, png = obj.with_suffix(".mtl"), obj.with_suffix(".png")
    write_png(png, textured.atlas)
    atomic_write_bytes(mtl, (f"# photogram texture material\nnewmtl photogram_texture\nKa 1 1 1\nKd 1 1 1\n"
                             f"Ks 0 0 0\nd 1\nillum 1\nmap_Kd {png.name}\n").encode("ascii"))
    text = io.StringIO()
    text.write(f"# photogram textured mesh: {len(textured.vertices)} vertices, {len(textured.uvs)} texture "
               f"coordinates, {len(textured.faces)} faces\nmtllib {mtl.name}\n")
    if len(textured.vertices):
        np.savetxt(text, textured.vertices, fmt="v %.9g %.9g %.9g")
    if len(textured.uvs):
        np.savetxt(text, textured.uvs, fmt="vt %.8f %.8f")
    text.write("usemtl photogram_texture\n")
    if len(textured.faces):
        fv = textured.faces.astype(np.int64) + 1
        ft = textured.face_uvs.astype(np.int64) + 1
        table = np.stack([fv[:, 0], ft[:, 0], fv[:, 1], ft[:, 1], fv[:, 2], ft[:, 2]], axis=1)
        np.savetxt(text, table, fmt="f %d/%d %d/%d %d/%d")
    atomic_write_bytes(obj, text.getvalue().encode("ascii"))
    return obj, mtl, png


def _pad4(data: bytes, pad: bytes = b"\x00") -> bytes:
    return data + pad * (-len(data) % 4)


def glb_bytes(textured: TexturedMesh) -> bytes:
    """The binary glTF 2.0 (``.glb``) of a textured mesh: one mesh, one primitive (POSITION,
    TEXCOORD_0, uint32 indices), one material whose baseColorTexture is the embedded PNG atlas.
    Vertices are the wedges (a vertex is repeated once per chart that uses it)."""
    positions = textured.vertices[textured.uv_vertex].astype(np.float32)
    texcoords = np.stack([textured.uvs[:, 0], 1.0 - textured.uvs[:, 1]], axis=1).astype(np.float32)
    indices = textured.face_uvs.astype(np.uint32).ravel()
    png = _encode_png(textured.atlas)
    blobs = [positions.tobytes(), texcoords.tobytes(), indices.tobytes(), png]
    views, offset, binary = [], 0, b""
    targets = [34962, 34962, 34963, None]
    for blob, target in zip(blobs, targets, strict=True):
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(blob)}
        if target is not None:
            view["target"] = target
        views.append(view)
        padded = _pad4(blob)
        binary += padded
        offset += len(padded)
    if len(positions):
        pmin, pmax = positions.min(axis=0).tolist(), positions.max(axis=0).tolist()
    else:
        pmin, pmax = [0.0] * 3, [0.0] * 3
    gltf = {
        "asset": {"version": "2.0", "generator": "photogram.dense.texture"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2,
                                    "material": 0, "mode": 4}]}],
        "materials": [{"name": "photogram_texture", "doubleSided": True,
                       "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
                                                "roughnessFactor": 1.0}}],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}],
        "images": [{"bufferView": 3, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3", "min": pmin, "max": pmax},
            {"bufferView": 1, "componentType": 5126, "count": len(texcoords), "type": "VEC2"},
            {"bufferView": 2, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    js = _pad4(json.dumps(gltf, separators=(",", ":")).encode("utf-8"), b" ")
    total = 12 + 8 + len(js) + 8 + len(binary)
    return (struct.pack("<III", 0x46546C67, 2, total) + struct.pack("<II", len(js), 0x4E4F534A) + js
            + struct.pack("<II", len(binary), 0x004E4942) + binary)


def write_glb(path: str | os.PathLike, textured: TexturedMesh) -> Path:
    """Write the binary glTF 2.0 of :func:`glb_bytes` to ``path``, atomically; returns the path."""
    from photogram.io.atomic import atomic_write_bytes

    path = Path(path)
    atomic_write_bytes(path, glb_bytes(textured))
    return path


def write_float_texture(path: str | os.PathLike, atlas: np.ndarray, vmin: float | None = None,
                        vmax: float | None = None, colormap: int = cv2.COLORMAP_INFERNO,
                        info: Mapping | None = None) -> dict[str, Path]:
    """Write a float atlas: ``NAME.npy`` (float32), ``NAME.tif`` (32-bit float TIFF), a colour-mapped
    ``NAME_preview.png`` and ``NAME.json`` with the preview's scale.

    Args:
        path: any of the names (the suffix is replaced).
        atlas: (H, W) float atlas (NaN = no data, black in the preview).
        vmin, vmax: preview scale; default the finite minimum and maximum.
        colormap: an OpenCV colormap id.
        info: more entries for ``NAME.json`` (e.g. the values' unit and where they come from).
    Returns:
        {"npy", "tif", "png", "json"}: the paths written.
    """
    from photogram.io.atomic import atomic_write_bytes, atomic_write_json
    from photogram.io.images import write_image, write_png

    a = np.asarray(atlas, dtype=np.float32)
    if a.ndim != 2:
        raise ValueError(f"float atlas must be (H, W), got {a.shape}")
    base = Path(path)
    base = base.with_name(base.stem if base.suffix else base.name)
    paths = {"npy": base.with_suffix(".npy"), "tif": base.with_suffix(".tif"),
             "png": base.with_name(base.name + "_preview.png"), "json": base.with_suffix(".json")}
    buf = io.BytesIO()
    np.save(buf, a)
    atomic_write_bytes(paths["npy"], buf.getvalue())
    write_image(paths["tif"], a)
    finite = np.isfinite(a)
    if vmin is None:
        vmin = float(np.min(a[finite])) if finite.any() else 0.0
    if vmax is None:
        vmax = float(np.max(a[finite])) if finite.any() else 1.0
    from photogram.thermal.temperatures import colour_map

    lo, hi = float(vmin), float(vmax)
    preview = np.ascontiguousarray(colour_map(a.ravel(), lo, hi, colormap)[:, ::-1].reshape(*a.shape, 3))
    preview[~finite] = 0
    write_png(paths["png"], preview)
    atomic_write_json(paths["json"], {"min": lo, "max": hi, "colormap": int(colormap), "shape": list(a.shape),
                                      "no_data": "NaN", "preview": paths["png"].name, **dict(info or {})})
    return paths


def _obj_rows(path: Path, lines: list[str], numbers: np.ndarray, prefix: str, columns: tuple[int, ...] | None,
              dtype: type, what: str) -> np.ndarray:
    """The values of the OBJ lines that start with ``prefix`` as one (N, K) array: the lines joined,
    their prefixes dropped, parsed by one :func:`numpy.loadtxt` call. ``columns``: the columns kept
    (more are allowed, e.g. vertex colours); None (faces, ``/`` read as a separator): every line has
    the same count, 6 (``a/at``) or 9 (``a/at/an``) values. On failure the first bad line is looked
    for (the slow path) and named with its line number in the file."""
    text = "\n".join(lines)[len(prefix):].replace("\n" + prefix, "\n")
    if columns is None:
        text = text.replace("/", " ")
    try:
        rows = np.loadtxt(io.StringIO(text), dtype=dtype, usecols=columns, comments=None, ndmin=2)
        if columns is None and rows.shape[1] not in (6, 9):
            raise ValueError(f"{rows.shape[1]} values per face")
        return rows
    except ValueError as err:
        width = None
        for k, line in enumerate(lines):
            try:
                values = [dtype(t) for t in line[len(prefix):].replace("/", " ").split()]
            except ValueError:
                raise ValueError(f"{path}: line {numbers[k]}: {what} has a value that is not "
                                 f"{'an integer' if dtype is int else 'a number'}: {line.strip()!r}") from None
            if columns is not None and len(values) <= max(columns):
                raise ValueError(f"{path}: line {numbers[k]}: {what} needs {max(columns) + 1} values, got "
                                 f"{len(values)}: {line.strip()!r}") from None
            width = len(values) if width is None else width
            if columns is None and (len(values) != width or width not in (6, 9)):
                raise ValueError(f"{path}: line {numbers[k]}: a face must be a triangle 'f v/vt v/vt v/vt' (or "
                                 f"v/vt/vn), got {line.strip()!r}") from None
        raise ValueError(f"{path}: cannot read its {what} lines: {err}") from None


def read_textured_obj(path: str | os.PathLike) -> TexturedMesh:
    """Read a textured Wavefront OBJ (as :func:`write_textured_obj` writes it) into a :class:`TexturedMesh`
    that :func:`render_textured` (and the writers) can use.

    Reads ``v x y z`` (extra values such as vertex colours are ignored), ``vt u v`` (OBJ convention,
    v up), triangles ``f a/at b/bt c/ct`` (or ``a/at/an``; normals ignored; 1-based indices), the
    ``mtllib`` material file and its ``map_Kd`` atlas (read with :func:`photogram.io.images.read_image`,
    converted to BGR uint8). The big arrays are parsed with one :func:`numpy.loadtxt` per kind of line.

    Not restored (the OBJ does not hold them): the chart table (``charts`` is empty, ``face_charts``
    and ``uv_chart`` are -1), which view textured each face (``face_views`` is -1 for every face),
    the wedges' source pixels (``uv_source`` is NaN), ``image_sizes`` ({}) and the statistics but
    ``faces``, ``atlas_size`` and ``untextured_faces`` (faces whose three texture coordinates
    coincide: :func:`texture_mesh` maps faces no view saw to the centre of a flat patch).
    ``uv_vertex`` is the vertex of each wedge's last use (0 for a wedge no face uses).

    Args:
        path: the ``.obj`` file.
    Returns:
        the :class:`TexturedMesh`: vertices (V, 3) float64, faces (F, 3) int32, uvs (T, 2) float64,
        face_uvs (F, 3) int32, atlas (H, W, 3) uint8 BGR.
    Raises:
        FileNotFoundError: the OBJ, its material file or the atlas is missing.
        ValueError: a malformed file, naming it and the line: a value that is not a number, a face that
            is not a triangle with texture coordinates, an index out of range, relative (negative)
            indices, several materials, no ``mtllib`` or no ``map_Kd``.
    """
    from photogram.io.images import read_image

    obj = Path(path)
    try:
        text = obj.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise FileNotFoundError(f"{obj}: no such OBJ file") from None
    text = text.replace("\t", " ")
    lines = text.splitlines()
    if text.startswith(" ") or "\n " in text:
        lines = [line.lstrip() for line in lines]
    heads = np.array([line[:3] for line in lines], dtype="<U3")  # one pass; the rest is vectorised

    def select(prefix: str) -> tuple[list[str], np.ndarray]:
        """The lines that start with ``prefix`` and their (1-based) line numbers."""
        picked = np.flatnonzero(np.char.startswith(heads, prefix[:3]))
        if len(prefix) > 3:
            picked = picked[[lines[i].startswith(prefix) for i in picked]]
        return [lines[i] for i in picked], picked + 1

    v_lines, v_numbers = select("v ")
    vt_lines, vt_numbers = select("vt ")
    f_lines, f_numbers = select("f ")
    mtllibs, mtl_numbers = select("mtllib ")
    materials = {line[7:].strip() for line in select("usemtl ")[0]}
    if len(materials) > 1:
        raise ValueError(f"{obj}: {len(materials)} materials ({', '.join(sorted(materials)[:4])}); only OBJ files "
                         "with one textured material are read")
    if not mtllibs:
        raise ValueError(f"{obj}: no 'mtllib' line: the OBJ names no material file, so it has no texture atlas")
    vertices = (_obj_rows(obj, v_lines, v_numbers, "v ", (0, 1, 2), float, "a vertex") if v_lines
                else np.zeros((0, 3)))
    uvs = (_obj_rows(obj, vt_lines, vt_numbers, "vt ", (0, 1), float, "a texture coordinate") if vt_lines
           else np.zeros((0, 2)))
    if f_lines:
        joined = "\n".join(f_lines)
        slashes = joined.count("/")
        step = 3 if slashes == 6 * len(f_lines) else 2
        if slashes != 3 * (step - 1) * len(f_lines) or "//" in joined:  # find the first bad face
            bad = next((k for k, line in enumerate(f_lines) if "//" in line or line.count("/") != 3 * (step - 1)), 0)
            no_uv = "//" in f_lines[bad] or "/" not in f_lines[bad]
            why = ("a face without texture coordinates" if no_uv else
                   "a face must be a triangle 'f v/vt v/vt v/vt' (or v/vt/vn), got")
            raise ValueError(f"{obj}: line {f_numbers[bad]}: {why}: {f_lines[bad].strip()!r}")
        table = _obj_rows(obj, f_lines, f_numbers, "f ", None, int, "a face")
        fv, ft = table[:, 0::step].astype(np.int64), table[:, 1::step].astype(np.int64)
        for name, idx, count in (("vertex", fv, len(vertices)), ("texture coordinate", ft, len(uvs))):
            bad = np.flatnonzero(np.any((idx < 1) | (idx > count), axis=1))
            if len(bad):
                row = int(bad[0])
                why = ("relative (negative) indices are not read" if idx[row].min() < 0 else
                       f"{name} index out of range 1..{count}")
                raise ValueError(f"{obj}: line {f_numbers[row]}: {why}: {f_lines[row].strip()!r} "
                                 f"({len(bad)} faces like it)")
        faces, face_uvs = (fv - 1).astype(np.int32), (ft - 1).astype(np.int32)
    else:
        faces, face_uvs = np.zeros((0, 3), np.int32), np.zeros((0, 3), np.int32)

    mtl = obj.parent / mtllibs[0][len("mtllib "):].strip()
    if not mtl.is_file():
        raise FileNotFoundError(f"{obj}: line {mtl_numbers[0]}: the material file {mtl} does not exist")
    maps = [line.split(None, 1) for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines()
            if line.strip().startswith("map_Kd")]
    if not maps or len(maps[0]) < 2:
        raise ValueError(f"{mtl}: no 'map_Kd' line: the material has no texture atlas")
    name = maps[0][1].strip()
    if name.startswith("-"):  # map_Kd options (-s 1 1 1 ...): the file name is the last word
        name = name.split()[-1]
    png = mtl.parent / name
    if not png.is_file():
        raise FileNotFoundError(f"{mtl}: the atlas {png} named by map_Kd does not exist")
    atlas = read_image(png)
    if atlas.dtype == np.uint16:
        atlas = (atlas >> 8).astype(np.uint8)
    elif atlas.dtype != np.uint8:
        atlas = np.clip(np.rint(255 * atlas.astype(np.float64)), 0, 255).astype(np.uint8)
    if atlas.ndim == 2:
        atlas = cv2.cvtColor(atlas, cv2.COLOR_GRAY2BGR)
    atlas = np.ascontiguousarray(atlas[:, :, :3])

    uv_vertex = np.zeros(len(uvs), dtype=np.int32)
    uv_vertex[face_uvs.ravel()] = faces.ravel()
    corners = uvs[face_uvs] if len(faces) else np.zeros((0, 3, 2))
    untextured = int(np.sum(np.all(corners == corners[:, :1], axis=(1, 2)))) if len(faces) else 0
    empty = np.zeros(0, dtype=np.int64)
    return TexturedMesh(
        vertices=vertices.astype(np.float64), faces=faces, uvs=uvs.astype(np.float64), face_uvs=face_uvs,
        uv_vertex=uv_vertex, uv_chart=np.full(len(uvs), -1, dtype=np.int32), uv_source=np.full((len(uvs), 2), np.nan),
        atlas=atlas, charts=ChartTable(empty, empty, empty, empty, empty, empty, empty),
        face_charts=np.full(len(faces), -1, dtype=np.int32), face_views=np.full(len(faces), -1, dtype=np.int64),
        image_sizes={}, stats={"faces": len(faces), "atlas_size": [int(atlas.shape[1]), int(atlas.shape[0])],
                               "untextured_faces": untextured, "source": str(obj)})
