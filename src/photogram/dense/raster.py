"""A small z-buffer rasteriser of triangle meshes into a posed camera (CPU, numba).

:func:`rasterize` projects the mesh vertices with the camera model *as given* (distortion
included, :meth:`photogram.camera.Camera.img_from_cam`) and fills every pixel whose centre lies in a
projected triangle with the nearest face: its index, its depth and its perspective-correct
barycentric coordinates. Pixel centres follow COLMAP: the centre of pixel ``(row, col)`` is
``(col + 0.5, row + 0.5)``.

Depth is interpolated as ``1/z`` linearly in screen space, which is exact for a pinhole camera
(a plane's inverse depth is an affine function of the image coordinates; Heckbert & Moreton,
"Interpolation for polygon texture mapping and shading", 1991). With lens distortion the projected
edges are drawn straight between the distorted vertex projections, so the result is exact at the
vertices and an approximation inside triangles that are large compared with the distortion's
curvature (fine for the dense meshes of :mod:`photogram.dense.mesh`).

Triangles with a vertex behind the camera (or closer than ``near``) are skipped, not clipped.
Both sides of a triangle are drawn (no back-face culling); visibility is decided by depth only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = ["Raster", "check_mesh", "project_vertices", "rasterize", "rasterize_projected"]


@dataclass
class Raster:
    """A rasterised view of a mesh.

    Attributes:
        face_ids: (H, W) int32 index of the nearest face whose projection covers the pixel centre;
            -1 where no face does.
        depth: (H, W) float64 depth (camera-frame Z, the mesh's length unit) of that face at the pixel
            centre; NaN where empty.
        barycentrics: (H, W, 3) float32 perspective-correct barycentric coordinates of the pixel's
            surface point in its face (weights of ``faces[face_id, 0..2]``, summing to 1): the surface
            point is ``sum_i b_i * vertices[faces[f, i]]``. Zero where empty.
    """

    face_ids: np.ndarray
    depth: np.ndarray
    barycentrics: np.ndarray

    @property
    def mask(self) -> np.ndarray:
        """(H, W) bool: pixels covered by a face."""
        return self.face_ids >= 0


@numba.njit(cache=True, inline="always")
def triangle_pixel_box(xa, ya, xb, yb, xc, yc, width, height):  # pragma: no cover - numba
    """(col0, col1, row0, row1): the pixels whose centres (col + 0.5, row + 0.5) may lie in the 2-D
    triangle a, b, c, clipped to a ``width`` x ``height`` image (empty when col0 > col1 or row0 > row1)."""
    col0 = max(int(np.floor(min(xa, min(xb, xc)) - 0.5)), 0)
    col1 = min(int(np.ceil(max(xa, max(xb, xc)) - 0.5)), width - 1)
    row0 = max(int(np.floor(min(ya, min(yb, yc)) - 0.5)), 0)
    row1 = min(int(np.ceil(max(ya, max(yb, yc)) - 0.5)), height - 1)
    return col0, col1, row0, row1


@numba.njit(cache=True, inline="always")
def screen_weights(xa, ya, xb, yb, xc, yc, inv_area, qx, qy):  # pragma: no cover - numba
    """(w0, w1, w2): the 2-D barycentric coordinates of the point (qx, qy) in the triangle a, b, c,
    with ``inv_area`` = 1 / ((b − a) × (c − a)); all three are ≥ 0 inside the triangle."""
    w0 = ((xb - qx) * (yc - qy) - (xc - qx) * (yb - qy)) * inv_area
    w1 = ((xc - qx) * (ya - qy) - (xa - qx) * (yc - qy)) * inv_area
    return w0, w1, 1.0 - w0 - w1


@numba.njit(cache=True)
def _raster_kernel(px, z, faces, width, height, near, face_ids, depth, bary):  # pragma: no cover - numba
    for f in range(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        za, zb, zc = z[a], z[b], z[c]
        if not (za > near and zb > near and zc > near):
            continue
        xa, ya = px[a, 0], px[a, 1]
        xb, yb = px[b, 0], px[b, 1]
        xc, yc = px[c, 0], px[c, 1]
        area = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya)
        if not np.isfinite(area) or area == 0.0:
            continue
        inv_area = 1.0 / area
        col0, col1, row0, row1 = triangle_pixel_box(xa, ya, xb, yb, xc, yc, width, height)
        iza, izb, izc = 1.0 / za, 1.0 / zb, 1.0 / zc
        for row in range(row0, row1 + 1):
            py = row + 0.5
            for col in range(col0, col1 + 1):
                qx = col + 0.5
                w0, w1, w2 = screen_weights(xa, ya, xb, yb, xc, yc, inv_area, qx, py)
                if w0 < 0.0 or w1 < 0.0 or w2 < 0.0:
                    continue
                inv_z = w0 * iza + w1 * izb + w2 * izc
                if inv_z <= 0.0:
                    continue
                zz = 1.0 / inv_z
                if zz < depth[row, col]:
                    depth[row, col] = zz
                    face_ids[row, col] = f
                    bary[row, col, 0] = w0 * iza * zz
                    bary[row, col, 1] = w1 * izb * zz
                    bary[row, col, 2] = w2 * izc * zz


def check_mesh(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) float64 vertices and (F, 3) int64 faces of a triangle mesh, checked (shapes, integer
    indices within 0..V-1); raises ValueError naming the problem."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (V, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and not np.issubdtype(f.dtype, np.integer)):
        raise ValueError(f"faces must be an integer array of shape (F, 3), got {f.shape} {f.dtype}")
    f = f.astype(np.int64)
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise ValueError(f"faces index vertices 0..{len(v) - 1}, got indices {f.min()}..{f.max()}")
    return v, f


def project_vertices(vertices: np.ndarray, camera: Camera, cam_from_world: Rigid3) -> tuple[np.ndarray, np.ndarray]:
    """Project world points into a camera.

    Args:
        vertices: (V, 3) world points.
        camera: the camera model (distortion included).
        cam_from_world: world-to-camera pose, x_cam = R·X + t.
    Returns:
        pixels: (V, 2) float64 pixel coordinates, COLMAP convention; NaN behind the camera.
        depth: (V,) float64 camera-frame Z.
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    xc = v @ cam_from_world.rotation.T + cam_from_world.translation
    if len(xc) == 0:
        return np.zeros((0, 2)), np.zeros(0)
    return camera.img_from_cam(xc), xc[:, 2].copy()


def rasterize_projected(pixels: np.ndarray, depth: np.ndarray, faces: np.ndarray, width: int, height: int,
                        near: float = 1e-9) -> Raster:
    """Rasterise triangles whose vertices are already projected (see :func:`rasterize`).

    Args:
        pixels: (V, 2) vertex pixel coordinates (COLMAP convention; NaN rows are skipped).
        depth: (V,) vertex depths (camera Z); faces with a vertex at depth <= ``near`` are skipped.
        faces: (F, 3) integer vertex indices.
        width, height: image size in pixels.
    Returns:
        the :class:`Raster`.
    """
    px = np.ascontiguousarray(pixels, dtype=np.float64)
    z = np.ascontiguousarray(depth, dtype=np.float64)
    if px.ndim != 2 or px.shape[1] != 2 or z.shape != (len(px),):
        raise ValueError(f"pixels must be (V, 2) and depth (V,), got {px.shape} and {z.shape}")
    _, f = check_mesh(np.zeros((len(px), 3)), faces)
    face_ids = np.full((height, width), -1, dtype=np.int32)
    zbuf = np.full((height, width), np.inf, dtype=np.float64)
    bary = np.zeros((height, width, 3), dtype=np.float32)
    if len(f):
        _raster_kernel(px, z, np.ascontiguousarray(f), int(width), int(height), float(near), face_ids, zbuf, bary)
    zbuf[face_ids < 0] = np.nan
    return Raster(face_ids, zbuf, bary)


def rasterize(vertices: np.ndarray, faces: np.ndarray, camera: Camera, cam_from_world: Rigid3,
              near: float = 1e-9) -> Raster:
    """Z-buffer rasterisation of a triangle mesh into a posed camera.

    Args:
        vertices: (V, 3) float world coordinates.
        faces: (F, 3) integer vertex indices.
        camera: the camera (``width`` x ``height`` image; its model projects, distortion included).
        cam_from_world: world-to-camera pose, x_cam = R·X + t.
        near: faces with a vertex at camera depth <= near are skipped (no clipping).
    Returns:
        the :class:`Raster` (face index, depth and barycentrics per pixel).
    Raises:
        ValueError: bad shapes or face indices out of range.
    """
    v, f = check_mesh(vertices, faces)
    pixels, depth = project_vertices(v, camera, cam_from_world)
    return rasterize_projected(pixels, depth, f, camera.width, camera.height, near)
