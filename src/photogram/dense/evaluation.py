"""Accuracy and completeness of a dense cloud against true depth maps (synthetic scenes, renderers).

For every view with a true depth map, the points are projected into it (pixel containing the
projection, COLMAP convention) and compared with the true depth there:

* accuracy: the median of |z - z_true| / z_true over the projections that lie on the visible surface
  (within ``visible_tolerance``; a point hidden in a view is not that view's surface);
* completeness: the share of ``cell`` x ``cell`` pixel cells of the visible surface (cells mostly
  covered by true depth) that hold at least one point within ``tolerance`` of the true depth, over
  all views.

Helpers of the dense benchmark (``benchmarks/dense.py``), pure numpy / scipy / OpenCV:

* surfaces: :func:`point_triangle_distances`, :func:`distance_to_mesh` (exact point-to-mesh
  distances), :func:`sample_surface` (uniform by area), and :func:`cloud_scores`: ETH3D's accuracy,
  completeness and F1 of a cloud at tolerances τ;
* depth maps: :func:`relative_depth_errors` against a true map, :func:`backproject`,
  :func:`depth_lookup` (a map's depth where world points fall) and :func:`consistent_view_counts`
  (how many other maps agree with each pixel);
* images: :func:`masked_psnr` and :func:`masked_ssim` over a foreground mask (a rendered mesh's
  coverage), numpy versions of :mod:`photogram.radiance.metrics` (which needs torch).
"""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = ["backproject", "cloud_scores", "consistent_view_counts", "depth_accuracy", "depth_lookup",
           "distance_to_mesh", "masked_psnr", "masked_ssim", "point_triangle_distances", "relative_depth_errors",
           "sample_surface"]


def depth_accuracy(points: np.ndarray, cameras: Mapping[int, Camera], poses: Mapping[int, Rigid3],
                   true_depths: Mapping[int, np.ndarray], tolerance: float = 0.01, cell: int = 4,
                   visible_tolerance: float = 0.05) -> tuple[float, float]:
    """(median relative depth error, completeness) of ``points`` (N, 3) against the true depth maps.

    Args:
        points: (N, 3) world points (the frame of ``poses``).
        cameras, poses, true_depths: per view id: the camera, cam_from_world and (H, W) true depth
            (NaN where no surface).
        tolerance: relative depth error within which a point covers its cell.
        cell: completeness cell size, pixels.
        visible_tolerance: projections farther than this (relative) from the true depth are taken as
            hidden in that view and left out of the accuracy.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    errors, covered, total = [], 0, 0
    for vid, truth in true_depths.items():
        cam, pose = cameras[vid], poses[vid]
        xc = pose.apply(pts)
        front = xc[:, 2] > 0
        px = np.full((len(pts), 2), -1.0)
        px[front] = cam.img_from_cam(xc[front])
        c, r = np.floor(px[:, 0]).astype(np.int64), np.floor(px[:, 1]).astype(np.int64)
        ok = front & (c >= 0) & (c < cam.width) & (r >= 0) & (r < cam.height)
        gt = truth[r[ok], c[ok]]
        with np.errstate(invalid="ignore"):
            rel = np.abs(xc[ok, 2] - gt) / gt
            errors.append(rel[rel < visible_tolerance])
            good = rel < tolerance
        gh, gw = cam.height // cell, cam.width // cell
        hit = np.zeros((gh, gw), dtype=bool)
        hit[np.minimum(r[ok][good] // cell, gh - 1), np.minimum(c[ok][good] // cell, gw - 1)] = True
        has_truth = np.isfinite(truth[:gh * cell, :gw * cell]).reshape(gh, cell, gw, cell).mean(axis=(1, 3)) > 0.5
        covered += int(np.sum(hit & has_truth))
        total += int(has_truth.sum())
    err = np.concatenate(errors) if errors else np.zeros(0)
    return (float(np.median(err)) if err.size else float("nan")), (covered / total if total else 0.0)


# ------------------------------------------------------------------ surfaces, clouds, depth maps, images


def point_triangle_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Euclidean distance of each point to its triangle, row by row (exact).

    The closest point of a triangle to p is the projection of p onto the triangle's plane when that
    projection lies inside the triangle, else a point of one of its three edges (Ericson, "Real-Time
    Collision Detection", 2005, §5.1.5); degenerate (zero-area) triangles are measured by their edges.

    Args:
        points: (N, 3) points; a, b, c: (N, 3) the corners of each point's triangle.
    Returns:
        (N,) float64 distances.
    """
    p, a, b, c = (np.asarray(x, dtype=np.float64).reshape(-1, 3) for x in (points, a, b, c))
    if not (len(p) == len(a) == len(b) == len(c)):
        raise ValueError(f"points and corners must have the same length, got {len(p)}, {len(a)}, {len(b)}, {len(c)}")
    ab, ac, ap = b - a, c - a, p - a
    n = np.cross(ab, ac)
    nn = np.einsum("ij,ij->i", n, n)
    ok = nn > 1e-300
    safe = np.where(ok, nn, 1.0)
    # barycentrics of the projection of p onto the plane
    w2 = np.einsum("ij,ij->i", np.cross(ab, ap), n) / safe  # weight of c
    w1 = np.einsum("ij,ij->i", np.cross(ap, ac), n) / safe  # weight of b
    inside = ok & (w1 >= 0) & (w2 >= 0) & (w1 + w2 <= 1)
    plane = np.abs(np.einsum("ij,ij->i", ap, n)) / np.sqrt(safe)

    def segment(x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        d = x1 - x0
        dd = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", p - x0, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
        return np.linalg.norm(p - x0 - t[:, None] * d, axis=1)

    edges = np.minimum(np.minimum(segment(a, b), segment(b, c)), segment(c, a))
    return np.where(inside, plane, edges)


def distance_to_mesh(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, k: int = 8,
                     chunk: int = 200_000) -> np.ndarray:
    """Distance of each point to a triangle mesh: the least exact point–triangle distance
    (:func:`point_triangle_distances`) over the ``k`` faces whose centroids are nearest
    (``scipy.spatial.cKDTree``).

    Exact when the nearest face is among those ``k``, which holds for meshes of small, evenly sized
    triangles (tessellate large faces first); otherwise an upper bound.

    Args:
        points: (N, 3) points; vertices: (V, 3); faces: (F, 3) integer vertex indices.
        k: candidate faces per point.
        chunk: points per batch (bounds the memory to about ``chunk * k * 100`` bytes).
    Returns:
        (N,) float64 distances (inf for an empty mesh).
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    out = np.full(len(pts), np.inf)
    if not len(f) or not len(pts):
        return out
    tree = cKDTree(v[f].mean(axis=1))
    k = int(min(k, len(f)))
    for start in range(0, len(pts), chunk):
        p = pts[start:start + chunk]
        _, idx = tree.query(p, k=k)
        idx = idx.reshape(len(p), k)
        tri = f[idx.ravel()]
        d = point_triangle_distances(np.repeat(p, k, axis=0), v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]])
        out[start:start + chunk] = d.reshape(len(p), k).min(axis=1)
    return out


def sample_surface(vertices: np.ndarray, faces: np.ndarray, count: int, rng: np.random.Generator
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Points drawn uniformly by area from a triangle mesh.

    Args:
        vertices: (V, 3); faces: (F, 3) integer vertex indices; count: number of samples;
        rng: the random generator.
    Returns:
        (count, 3) float64 points and (count,) int64 index of each one's face.
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if not len(f) or area.sum() <= 0:
        raise ValueError("sample_surface: the mesh has no area")
    which = rng.choice(len(f), size=int(count), p=area / area.sum())
    r1, r2 = rng.random(int(count)), rng.random(int(count))
    s = np.sqrt(r1)  # Osada et al. 2002: uniform in a triangle
    pts = ((1 - s)[:, None] * a[which] + (s * (1 - r2))[:, None] * b[which] + (s * r2)[:, None] * c[which])
    return pts, which


def depth_lookup(points: np.ndarray, camera: Camera, cam_from_world: Rigid3, depth: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Where world points fall in a depth map: the map's value at the pixel containing each
    projection (COLMAP convention) and the point's own depth in that camera.

    Args:
        points: (N, 3) world points; camera: the depth map's camera ((H, W) = its size);
        cam_from_world: its pose; depth: (H, W) depth map (NaN = none).
    Returns:
        (map_depth (N,), point_depth (N,)) float64; ``map_depth`` is NaN behind the camera, outside
        the image and where the map has no depth.
    """
    d = np.asarray(depth)
    if d.shape != (camera.height, camera.width):
        raise ValueError(f"depth map is {d.shape}, its camera {camera.width}x{camera.height}")
    xc = cam_from_world.apply(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    out = np.full(len(xc), np.nan)
    front = np.flatnonzero(xc[:, 2] > 0)
    if front.size:
        px = camera.img_from_cam(xc[front])
        col, row = np.floor(px[:, 0]), np.floor(px[:, 1])
        ok = (col >= 0) & (col < camera.width) & (row >= 0) & (row < camera.height)
        out[front[ok]] = d[row[ok].astype(np.int64), col[ok].astype(np.int64)]
    return out, xc[:, 2]


def relative_depth_errors(depth: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """|d - d_true| / d_true (1-D) over the pixels where both depth maps (same shape, NaN = none) hold a depth."""
    d, t = np.asarray(depth, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    if d.shape != t.shape:
        raise ValueError(f"depth maps differ in shape: {d.shape} vs {t.shape}")
    ok = np.isfinite(d) & np.isfinite(t) & (t > 0)
    return np.abs(d[ok] - t[ok]) / t[ok]


def backproject(depth: np.ndarray, camera: Camera, cam_from_world: Rigid3) -> tuple[np.ndarray, np.ndarray]:
    """World points of a depth map's valid pixels (pixel centres, COLMAP convention, through the
    camera model).

    Args:
        depth: (H, W) depth (camera-frame z), NaN = none; camera, cam_from_world: its view.
    Returns:
        ((M, 3) float64 world points, (M,) int64 flat pixel indices, row-major).
    """
    d = np.asarray(depth)
    if d.shape != (camera.height, camera.width):
        raise ValueError(f"depth map is {d.shape}, its camera {camera.width}x{camera.height}")
    flat = np.flatnonzero(np.isfinite(d))
    rows, cols = np.divmod(flat, camera.width)
    xy = camera.cam_from_img(np.column_stack([cols + 0.5, rows + 0.5]))
    z = d.ravel()[flat].astype(np.float64)
    xc = np.column_stack([xy * z[:, None], z])
    return cam_from_world.inverse().apply(xc), flat


def consistent_view_counts(depths: Mapping[int, np.ndarray], cameras: Mapping[int, Camera],
                           poses: Mapping[int, Rigid3], tolerance: float = 0.01) -> dict[int, np.ndarray]:
    """For every valid pixel of every depth map, how many *other* depth maps agree with it.

    A pixel's point (:func:`backproject`) agrees with view j when it projects inside j, in front, onto
    a pixel with a depth D_j and its own depth z_j in j satisfies |z_j - D_j| / D_j <= ``tolerance``
    (the fusion's geometric test without the backward reprojection). Occluded pixels disagree, as they
    do in the fusion.

    Args:
        depths: {view id: (H, W) depth map}; cameras, poses: per view id, the map's camera and pose.
        tolerance: relative depth agreement.
    Returns:
        {view id: (H, W) int16 counts}, -1 where the view's own map has no depth.
    """
    out = {}
    for i, depth in depths.items():
        pts, flat = backproject(depth, cameras[i], poses[i])
        count = np.zeros(len(flat), dtype=np.int16)
        for j, other in depths.items():
            if j == i:
                continue
            dj, zj = depth_lookup(pts, cameras[j], poses[j], other)
            with np.errstate(invalid="ignore"):
                count += (np.abs(zj - dj) <= tolerance * dj).astype(np.int16)
        full = np.full(np.asarray(depth).size, -1, dtype=np.int16)
        full[flat] = count
        out[i] = full.reshape(np.asarray(depth).shape)
    return out


def cloud_scores(point_distances: np.ndarray, sample_distances: np.ndarray, tolerances
                 ) -> dict[float, tuple[float, float, float]]:
    """Accuracy, completeness and F1 of a point cloud at each tolerance (ETH3D's definitions, Schöps et
    al., "A multi-view stereo benchmark with high-resolution images and multi-camera videos", CVPR 2017).

    Args:
        point_distances: (N,) distance of each reconstructed point to the true surface.
        sample_distances: (M,) distance of each true-surface sample to the reconstruction.
        tolerances: the τ values (same unit).
    Returns:
        {τ: (accuracy, completeness, F1)}: accuracy = share of points within τ of the surface,
        completeness = share of surface samples within τ of the points, F1 = their harmonic mean (0 when
        both are 0); accuracy is NaN without points.
    """
    pd, sd = np.asarray(point_distances, dtype=np.float64), np.asarray(sample_distances, dtype=np.float64)
    out = {}
    for tau in tolerances:
        acc = float(np.mean(pd <= tau)) if pd.size else float("nan")
        comp = float(np.mean(sd <= tau)) if sd.size else float("nan")
        f1 = 2 * acc * comp / (acc + comp) if acc + comp > 0 else 0.0
        out[float(tau)] = (acc, comp, float(f1))
    return out


def _as_unit(image: np.ndarray, peak: float) -> np.ndarray:
    a = np.asarray(image, dtype=np.float64) / peak
    return a[..., None] if a.ndim == 2 else a


def _check_images(image: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> np.ndarray:
    if np.shape(image) != np.shape(reference):
        raise ValueError(f"image shapes differ: {np.shape(image)} vs {np.shape(reference)}")
    m = np.asarray(mask, dtype=bool)
    if m.shape != np.shape(image)[:2]:
        raise ValueError(f"mask is {m.shape}, the images {np.shape(image)[:2]}")
    return m


def masked_psnr(image: np.ndarray, reference: np.ndarray, mask: np.ndarray, peak: float = 255.0) -> float:
    """PSNR (dB) of two (H, W[, C]) images over the pixels of ``mask`` (all channels):
    10 log10(peak² / MSE); NaN for an empty mask, inf when equal there."""
    m = _check_images(image, reference, mask)
    if not m.any():
        return float("nan")
    a, b = _as_unit(image, peak), _as_unit(reference, peak)
    mse = float(np.mean((a[m] - b[m]) ** 2))
    return float("inf") if mse <= 0 else -10.0 * float(np.log10(mse))


def masked_ssim(image: np.ndarray, reference: np.ndarray, mask: np.ndarray, peak: float = 255.0,
                window: int = 11, sigma: float = 1.5) -> float:
    """Mean SSIM of two (H, W[, C]) images over the windows that lie wholly in ``mask``.

    Wang, Bovik, Sheikh & Simoncelli 2004, eq. 13, K₁ = 0.01, K₂ = 0.03, an 11×11 Gaussian window of
    σ = 1.5 (the constants of :func:`photogram.radiance.metrics.ssim`, numpy/OpenCV here so that the
    dense stage needs no torch), per channel then averaged. The SSIM map is averaged over the pixels
    whose whole window lies in the mask and in the image (the mask eroded by the window), so pixels
    outside the mask (the background a render leaves empty) never enter a window; with a full mask
    this is the 'valid' SSIM of the radiance metrics.

    Returns:
        the mean SSIM, NaN when no window fits in the mask.
    """
    m = _check_images(image, reference, mask)
    inner = cv2.erode(m.astype(np.uint8), np.ones((window, window), np.uint8), borderType=cv2.BORDER_CONSTANT,
                      borderValue=0).astype(bool)
    if not inner.any():
        return float("nan")
    a, b = _as_unit(image, peak), _as_unit(reference, peak)
    c1, c2 = 0.01 ** 2, 0.03 ** 2

    def blur(z: np.ndarray) -> np.ndarray:
        return cv2.GaussianBlur(z, (window, window), sigma, borderType=cv2.BORDER_REFLECT)

    values = []
    for ch in range(a.shape[2]):
        x, y = np.ascontiguousarray(a[..., ch]), np.ascontiguousarray(b[..., ch])
        mx, my = blur(x), blur(y)
        sxx, syy, sxy = blur(x * x) - mx ** 2, blur(y * y) - my ** 2, blur(x * y) - mx * my
        s = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx ** 2 + my ** 2 + c1) * (sxx + syy + c2))
        values.append(s[inner])
    return float(np.mean(np.concatenate(values)))
