"""Surface meshes from fused, oriented points: screened Poisson (Open3D) or a signed-distance surface.

Two methods, both trimmed to where the points are and coloured from them:

* ``"poisson"``: screened Poisson surface reconstruction (Kazhdan & Hoppe, "Screened Poisson surface
  reconstruction", ACM TOG 32(3), 2013) through Open3D's
  ``TriangleMesh.create_from_point_cloud_poisson`` (the optional extra ``photogram[mesh]``). The
  vertices whose Poisson density (how many samples support them) is in the lowest
  ``density_quantile`` are removed — the usual trimming of the closed surface Poisson produces
  around the data. Colours come from Open3D's interpolation of the point colours.
* ``"sdf"`` (the default when Open3D is not installed): the signed distance to tangent planes of the
  points (Hoppe et al., "Surface reconstruction from unorganized points", SIGGRAPH 1992), averaged over
  the ``k`` nearest planes with Gaussian weights (the weighted average of signed distances along the
  normals of Curless & Levoy, "A volumetric method for building complex models from range images",
  SIGGRAPH 1996), then marching cubes (``skimage.measure.marching_cubes``: Lorensen & Cline 1987 with
  the topology of Lewiner et al. 2003). The voxel is ``voxel_factor`` x the points' median spacing; the
  signed distance is evaluated only in a band of ``band`` voxels around the data, block by block
  (``_BLOCK``³ cubes), and the blocks' meshes are stitched on their shared grid edges: time and memory go
  with the surface's area (the band voxels, capped by ``max_voxels``), not with the volume of the
  points' bounding box, so a few stray points cost nothing and decide nothing (points with fewer than
  ``min_neighbours`` others near them are dropped first). Each tangent plane averages the points and
  normals of the 5 x 5 x 5 cells around its cell, which puts one zero crossing in the middle of a noisy
  layer instead of a foam of small sheets, and a cube is meshed only where the signed distance grows
  along the normals (no sheet facing backwards) and its corners are near the data: no surface is
  invented far from the data (that is this method's trimming). Vertex colours are the mean of the 4
  nearest points' colours.

``"auto"`` picks Poisson when Open3D imports, else ``"sdf"``.

Whatever the method, the mesh is then cleaned up (before texturing): connected pieces with fewer than
``min_component_faces`` faces are dropped, and a mesh with more than ``max_faces`` faces is decimated to
that budget by :func:`decimate_mesh` — edge collapses ordered by the quadric error metric (Garland &
Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997) in Sven Forstmann's
Fast-Quadric-Mesh-Simplification (the ``fast-simplification`` package). :func:`write_mesh` writes PLY (binary,
vertex colours) and OBJ (``v x y z r g b`` with colours in 0..1, the common vertex-colour extension
that MeshLab, Blender and Open3D read; no texture atlas).
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Mesh", "MeshOptions", "decimate_mesh", "mesh_from_ply", "mesh_from_points", "open3d_available",
           "write_mesh", "write_obj"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class MeshOptions:
    """Options of the meshing.

    Attributes:
        method: "auto", "poisson" or "sdf".
        poisson_depth: octree depth of the Poisson solver (9: 512³ finest cells).
        density_quantile: Poisson vertices of the lowest density quantile are removed.
        voxel_factor: "sdf" voxel size as a multiple of the median nearest-neighbour spacing of the points;
            the voxel grows beyond it only to keep the band within ``max_voxels``.
        max_voxels: cap on the number of "sdf" band voxels: the grid points where the signed distance is
            evaluated, which go as the surface's area / voxel² (not as its bounding box's volume);
            time goes with them (about 5 µs of CPU each, all steps included: 4 million take about 20 s
            on 2 cores) and, block by block, memory stays small. While the band would have more, the voxel
            grows. (Before the band was sparse, this capped the dense grid over the bounding box.)
        band: "sdf" band half-width, in voxels (Chebyshev), around the cells holding a tangent plane's
            centre; a surface reaches at most ``band + 1`` voxels beyond the data.
        k: "sdf": tangent planes averaged in the signed distance at a grid point.
        min_neighbours: "sdf": a point with fewer other points in the 5 x 5 x 5 voxels around its own is
            a stray point: it seeds no tangent plane, no band and no colour.
        min_component_faces: connected pieces with fewer faces are dropped (every method).
        max_faces: face budget: a mesh with more faces is decimated to at most this many
            (:func:`decimate_mesh`); None or 0: no decimation; else at least 4. The default, half a
            million, bounds what comes after the mesh rather than its detail (the texture adds that): the
            texturing rasterises every face in every view (about 5 s per million faces and view on this
            2-core machine), and the OBJ, the glTF and the report's viewer grow with the faces. The sdf
            mesh of 45 thermal views at 640 px had 2.7 million faces (texturing: 10 minutes), fountain-P11
            at 400 px 0.73 million.
    """

    method: str = "auto"
    poisson_depth: int = 9
    density_quantile: float = 0.05
    voxel_factor: float = 1.5
    max_voxels: int = 4_000_000
    band: int = 2
    k: int = 8
    min_neighbours: int = 3
    min_component_faces: int = 50
    max_faces: int | None = 500_000

    def __post_init__(self) -> None:
        if self.method not in ("auto", "poisson", "sdf"):
            raise ValueError(f"unknown mesh method {self.method!r}; use auto, poisson or sdf")
        if not 0.0 <= self.density_quantile < 1.0:
            raise ValueError(f"density_quantile must be in [0, 1), got {self.density_quantile}")
        for name, low in (("max_voxels", 1), ("band", 0), ("k", 1), ("min_neighbours", 0)):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
                raise ValueError(f"mesh option {name} must be an integer >= {low}, got {value!r}")
        if not self.voxel_factor > 0:
            raise ValueError(f"mesh option voxel_factor must be > 0, got {self.voxel_factor!r}")
        _check_face_budget(self.max_faces)


def _check_face_budget(max_faces) -> None:
    if max_faces is None:
        return
    integer = isinstance(max_faces, (int, np.integer)) and not isinstance(max_faces, bool)
    if not integer or not (max_faces == 0 or max_faces >= 4):
        raise ValueError(f"max_faces (the mesh's face budget) must be an integer >= 4, or 0 or None for no "
                         f"decimation, got {max_faces!r}")


@dataclass
class Mesh:
    """A triangle mesh: vertices (V, 3) float64, faces (F, 3) int32, colors (V, 3) uint8 RGB or None,
    the method that made it, and ``decimated_from``: the face count before :func:`decimate_mesh` cut it
    to the ``max_faces`` budget (after the small pieces were dropped), None when it was not decimated."""

    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray | None
    method: str
    decimated_from: int | None = None


def open3d_available() -> bool:
    """Whether Open3D can be imported (the ``photogram[mesh]`` extra)."""
    try:
        import open3d  # noqa: F401
    except Exception:  # ImportError, or a broken binary install
        return False
    return True


def _check(points: np.ndarray, normals: np.ndarray, colors: np.ndarray | None):
    pts = np.asarray(points, dtype=np.float64)
    nrm = np.asarray(normals, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or nrm.shape != pts.shape:
        raise ValueError(f"mesh: points and normals must be two (N, 3) arrays, got {pts.shape} and {nrm.shape}")
    ok = np.all(np.isfinite(pts), axis=1) & np.all(np.isfinite(nrm), axis=1) & (np.linalg.norm(nrm, axis=1) > 0)
    cols = None if colors is None else np.asarray(colors)[ok]
    if ok.sum() < 20:
        raise ValueError(f"mesh: only {int(ok.sum())} points with a normal; at least 20 are needed")
    nrm = nrm[ok] / np.linalg.norm(nrm[ok], axis=1, keepdims=True)
    return pts[ok], nrm, cols


def _poisson(points, normals, colors, options: MeshOptions) -> Mesh:
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.normals = o3d.utility.Vector3dVector(normals)
    if colors is not None:
        pcd.colors = o3d.utility.Vector3dVector(np.asarray(colors, dtype=np.float64) / 255.0)
    mesh, densities = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=options.poisson_depth)
    densities = np.asarray(densities)
    if options.density_quantile > 0 and len(densities):
        mesh.remove_vertices_by_mask(densities < np.quantile(densities, options.density_quantile))
    # the Poisson surface is closed around the data: also cut what lies outside the points' box
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.02 * (hi - lo)
    mesh = mesh.crop(o3d.geometry.AxisAlignedBoundingBox(lo - pad, hi + pad))
    vertices = np.asarray(mesh.vertices)
    faces = np.asarray(mesh.triangles, dtype=np.int32)
    cols = None
    if colors is not None and mesh.has_vertex_colors():
        cols = np.clip(np.rint(np.asarray(mesh.vertex_colors) * 255.0), 0, 255).astype(np.uint8)
    return Mesh(vertices, faces, cols, "poisson")


def _drop_small_components(vertices, faces, min_faces: int):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if len(faces) == 0 or min_faces <= 1:
        return vertices, faces, np.arange(len(vertices))
    n = len(vertices)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    face_label = label[faces[:, 0]]
    sizes = np.bincount(face_label, minlength=label.max() + 1)
    faces = faces[sizes[face_label] >= min_faces]
    keep = np.unique(faces)
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    return vertices[keep], remap[faces].astype(np.int32), keep


_BLOCK = 64  # cubes per side of a marching-cubes block: a (65, 65, 65) float32 volume, 1.1 MB
_PLANE_RADIUS = 2  # cells: a tangent plane averages the points of the 5 x 5 x 5 cells around its cell
_SAMPLE_BLOCKS = 32  # blocks whose band is counted to guess the whole band's size (see _sdf)
_LEVEL_GAP = 1e-3  # voxels: signed distances are kept at least this far from the level 0 (see _march_block)
_CHUNK = 65536  # positions per k-d tree query (bounds the (chunk, k, 3) temporaries)
_WORKERS = -1  # threads of the k-d tree queries: every core


def _median_spacing(tree, points: np.ndarray) -> float:
    """Median distance from a point to its nearest other point (duplicates skipped), over up to 20000
    evenly spread points. Raises ValueError when they all coincide."""
    sample = points[np.linspace(0, len(points) - 1, min(len(points), 20000)).astype(np.int64)]
    dist = tree.query(sample, k=min(len(points), 8), workers=_WORKERS)[0]
    dist = np.where(dist > 0, dist, np.inf).min(axis=1)
    if not np.isfinite(dist).any():
        raise ValueError("mesh: the points all coincide; no surface to mesh")
    return float(np.median(dist[np.isfinite(dist)]))


def _cell_planes(points: np.ndarray, normals: np.ndarray, origin: np.ndarray, voxel: float, min_neighbours: int):
    """Tangent planes (Hoppe et al. 1992, §3.2), one per grid cell holding points, and the seed points.

    A cell's plane is the mean position and the mean unit normal of the points in the 5 x 5 x 5 cells
    around it (``_PLANE_RADIUS`` = 2): a box filter over the noisy layer's thickness, which is what puts
    a single zero crossing of the signed distance at the layer's middle. The sums run over a sparse
    grid: ``np.bincount`` per occupied cell, then, for each of the 25 (dx, dy), the run of 5 keys along
    z as a difference of prefix sums over the sorted cell keys. Averaging the signed distances of the raw
    points instead (``n_i·(x - p_i)`` over the k nearest points) makes, inside a layer thicker than the
    k-neighbourhood, a signed distance near 0 with a random sign: a foam of small sheets at random
    angles. Hoppe takes the PCA normal; here the mean of the input normals keeps their orientation
    (fused normals face the cameras that saw them) and is *not* renormalised: its length in [0, 1] is
    the neighbours' agreement, the plane's weight in :func:`_signed_distance` (a neighbourhood of opposed
    normals carries no orientation and no weight).

    A point seeds (its cell has a plane, and it enters the colours) when at least ``min_neighbours``
    other points lie in those 125 cells: stray points far from everything decide nothing.

    Args:
        points: (N, 3) positions, normals: (N, 3) unit normals; origin: (3,) the grid origin, at least
        ``_PLANE_RADIUS`` voxels below every point; voxel: the cell size, world units.
    Returns:
        (centres (M, 3) relative to ``origin``, normals (M, 3) of length <= 1, seed (N,) bool), or None
        when the cell indices, even compressed per axis, do not fit one int64 key.
    """
    r = _PLANE_RADIUS
    rel = points - origin
    cells = np.floor(rel / voxel).astype(np.int64)
    index = cells.copy()  # what the keys are made of
    span = index.max(axis=0) + r + 1
    if float(np.prod(span.astype(np.float64))) >= 2.0 ** 62:
        # far-apart points (a stray one far away): each axis compressed to the ranks of the values its
        # cells and their neighbours within r take, which keeps every offset within r and no more
        for axis in range(3):
            values = np.unique(index[:, axis][:, None] + np.arange(-r, r + 1))
            index[:, axis] = np.searchsorted(values, index[:, axis]) + r
        span = index.max(axis=0) + r + 1
        if float(np.prod(span.astype(np.float64))) >= 2.0 ** 62:
            return None
    key = (index[:, 0] * span[1] + index[:, 1]) * span[2] + index[:, 2]
    ukey, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    m = len(ukey)
    # per cell: the count and count x the cell index exactly (int64), the positions within their cells and
    # the normals (float64, small): prefix sums over a million cells lose nothing, however far the origin
    count = np.bincount(inverse, minlength=m)
    whole = np.column_stack([count, count[:, None] * cells[first]])
    frac = rel - cells * voxel
    part = np.column_stack([np.bincount(inverse, weights=frac[:, j], minlength=m) for j in range(3)]
                           + [np.bincount(inverse, weights=normals[:, j], minlength=m) for j in range(3)])
    # box sums: for each (dx, dy) the cells (c0 + dx, c1 + dy, c2 - r .. c2 + r) are one run of keys, summed
    # as a difference of prefix sums over the sorted keys
    prefix_whole = np.vstack([np.zeros((1, 4), dtype=np.int64), np.cumsum(whole, axis=0)])
    prefix_part = np.vstack([np.zeros((1, 6)), np.cumsum(part, axis=0)])
    box_whole, box_part = np.zeros_like(whole), np.zeros_like(part)
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            base = ukey + (dx * span[1] + dy) * span[2]
            hi, lo = np.searchsorted(ukey, base + r, side="right"), np.searchsorted(ukey, base - r)
            box_whole += prefix_whole[hi] - prefix_whole[lo]
            box_part += prefix_part[hi] - prefix_part[lo]
    strong = box_whole[:, 0] - 1 >= min_neighbours
    n = box_whole[strong, :1].astype(np.float64)
    centres = voxel * (box_whole[strong, 1:] / n) + box_part[strong, :3] / n
    return centres, box_part[strong, 3:] / n, strong[inverse]


@dataclass(frozen=True)
class _Planes:
    """Tangent planes for :func:`_signed_distance`: a cKDTree of their (N, 3) centres (grid coordinates
    relative to the grid origin, world units), their (N, 3) normals (mean normals, length in [0, 1]),
    (N,) ``offsets`` n_i·o_i and (N,) ``weights`` |n_i|."""

    tree: object
    normals: np.ndarray
    offsets: np.ndarray
    weights: np.ndarray

    @classmethod
    def of(cls, centres: np.ndarray, normals: np.ndarray) -> _Planes:
        from scipy.spatial import cKDTree

        return cls(cKDTree(centres), normals, np.einsum("nj,nj->n", normals, centres), np.linalg.norm(normals, axis=1))


def _signed_distance(planes: _Planes, positions: np.ndarray, voxel: float, k: int, reach: float):
    """The signed distance to the tangent planes near each position (Hoppe et al. 1992; the weighted
    average of signed distances of Curless & Levoy, SIGGRAPH 1996).

    ``f(x) = sum_i w_i n_i·(x - o_i) / sum_i w_i |n_i|`` over the ``k`` plane centres ``o_i`` nearest x,
    ``w_i = exp(-(|x - o_i| / 2 voxel)^2)``, ``n_i`` the planes' (mean) normals, whose length is their
    agreement (see :func:`_cell_planes`). The numerator is computed as ``x·(sum w n) - sum w n·o``;
    positions and centres are relative to the grid origin, so nothing large cancels.

    Args:
        planes: the tangent planes; positions: (M, 3) where to evaluate, relative to the grid origin,
        world units; voxel: the grid step; k: planes averaged; reach: world units.
    Returns:
        (sdf (M,) float64 in voxels, positive on the normals' side; direction (M, 3) float32, the
        weighted mean normal, unit or zero; near (M,) bool: the nearest centre within ``reach`` and
        the planes there carry weight).
    """
    k = min(k, planes.tree.n)
    sdf = np.empty(len(positions))
    direction = np.empty((len(positions), 3), dtype=np.float32)
    near = np.empty(len(positions), dtype=bool)
    for start in range(0, len(positions), _CHUNK):
        x = positions[start:start + _CHUNK]
        dist, nn = planes.tree.query(x, k=k, workers=_WORKERS)
        dist, nn = dist.reshape(len(x), k), nn.reshape(len(x), k)
        wts = np.exp(-(dist / (2.0 * voxel)) ** 2)
        mean = np.einsum("mk,mkj->mj", wts, planes.normals[nn])
        den = np.einsum("mk,mk->m", wts, planes.weights[nn])
        num = np.einsum("mj,mj->m", x, mean) - np.einsum("mk,mk->m", wts, planes.offsets[nn])
        strong = den > 1e-3 * wts.sum(axis=1)
        sdf[start:start + _CHUNK] = np.where(strong, num / np.maximum(den, 1e-300), 0.0) / voxel
        length = np.linalg.norm(mean, axis=1, keepdims=True)
        direction[start:start + _CHUNK] = np.where(length > 1e-12, mean / np.maximum(length, 1e-12), 0.0)
        near[start:start + _CHUNK] = strong & (dist[:, 0] <= reach)
    return sdf, direction, near


def _cube_corners(a: np.ndarray):
    """The 8 corner views (each (B, B, B, ...)) of a (B + 1, B + 1, B + 1, ...) vertex array, corner
    (dx, dy, dz) at index 4 dx + 2 dy + dz."""
    b = a.shape[0] - 1
    return [a[dx:b + dx, dy:b + dy, dz:b + dz] for dx in (0, 1) for dy in (0, 1) for dz in (0, 1)]


def _band_blocks(cells: np.ndarray, band: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """The blocks the band may reach and, for each, the rows of ``cells`` near it: (blocks (K, 3) int64
    block indices, K index arrays, none empty). ``cells``: (C, 3) int64 cell indices, at least 0."""
    from scipy.spatial import cKDTree

    B = _BLOCK
    first = _unique_rows(np.floor_divide(cells, B))[0]
    steps = np.array([[i, j, l] for i in (-1, 0, 1) for j in (-1, 0, 1) for l in (-1, 0, 1)])
    blocks = _unique_rows((first[:, None, :] + steps[None]).reshape(-1, 3))[0]
    # the cells whose band reaches a block's vertices lo .. lo + B: lo - band - 1 .. lo + B + band (Chebyshev)
    members = cKDTree(cells.astype(np.float64)).query_ball_point(blocks * B + (B - 1) / 2.0, r=(B + 1) / 2.0 + band,
                                                                 p=np.inf)
    keep = [i for i, idx in enumerate(members) if idx]
    return blocks[keep], [np.asarray(members[i], dtype=np.int64) for i in keep]


def _block_band(block: np.ndarray, cells: np.ndarray, band: int) -> np.ndarray:
    """The band vertices of one block: (V, 3) uint8 indices in ``0 .. _BLOCK`` of the grid vertices of
    the block (``lo .. lo + _BLOCK`` per axis, ``lo = _BLOCK`` x ``block``; neighbouring blocks share a
    plane of vertices) within ``band`` voxels (Chebyshev) of a corner of one of ``cells`` ((C, 3) global
    cell indices, those near the block). A dilation (``scipy.ndimage.maximum_filter``) of a small dense
    grid: nothing is ever allocated over the whole grid."""
    from scipy import ndimage

    B, m = _BLOCK, band + 1
    local = cells - block * B + m  # in 0 .. B + 2m - 1
    grid = np.zeros((B + 1 + 2 * m,) * 3, dtype=bool)
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                grid[local[:, 0] + dx, local[:, 1] + dy, local[:, 2] + dz] = True
    grid = ndimage.maximum_filter(grid, size=2 * band + 1, mode="constant")
    return np.argwhere(grid[m:m + B + 1, m:m + B + 1, m:m + B + 1]).astype(np.uint8)


def _march_block(lo: np.ndarray, vidx: np.ndarray, ctx: dict):
    """Marching cubes on one block of ``_BLOCK``³ cubes (grid vertices ``lo .. lo + _BLOCK``, shared with
    the neighbouring blocks), whose band vertices are ``vidx`` ((V, 3) indices in the block, :func:`_block_band`).

    The signed distance is evaluated at the band vertices only (:func:`_signed_distance`). A cube is
    meshed when its 8 corners are near the data and the signed distance grows along the planes' normals
    inside it (finite-difference gradient · mean normal > 0): a signed distance has gradient n, so a
    zero crossing where it decreases along n is the back of a sheet (Hoppe et al. 1992 and Curless &
    Levoy 1996 both rely on f growing along n) — the second crossing that averaging over a two-sided or
    layered neighbourhood makes behind a surface — not a surface.

    Signed distances are clipped to ±2 (band + 1) voxels and kept at least ``_LEVEL_GAP`` voxels off 0,
    which moves no vertex by more than 1e-3 voxel and makes every edge vertex's interpolated coordinate
    a strict fraction, exact in float32 up to 128: its grid edge is then read back exactly from its
    position, whichever block computed it, which is what :func:`_sdf` stitches on.

    Returns:
        None when no face, else (rows (V, 4) int64: the global grid edge of each vertex — lower
        vertex (3) and axis — or (-1, -1, -1, -1) for a vertex inside a cube (Lewiner's extra vertex),
        vertices (V, 3) float64 in global grid units, faces (F, 3) int64 into them).
    """
    from skimage.measure import marching_cubes

    B, band = _BLOCK, ctx["band"]
    vidx = vidx.astype(np.int64)
    sdf, direction, near = _signed_distance(ctx["planes"], (lo + vidx) * ctx["voxel"], ctx["voxel"], ctx["k"],
                                            ctx["reach"])
    if not near.any():
        return None
    lim = 2.0 * (band + 1)
    sdf = np.clip(sdf, -lim, lim)
    sdf = np.where(np.abs(sdf) < _LEVEL_GAP, np.where(sdf < 0, -_LEVEL_GAP, _LEVEL_GAP), sdf)
    if not (sdf[near].min() < 0 < sdf[near].max()):
        return None
    volume = np.full((B + 1,) * 3, lim, dtype=np.float32)
    volume[vidx[:, 0], vidx[:, 1], vidx[:, 2]] = sdf
    ok = np.zeros((B + 1,) * 3, dtype=bool)
    ok[vidx[near, 0], vidx[near, 1], vidx[near, 2]] = True
    normal = np.zeros((B + 1,) * 3 + (3,), dtype=np.float32)
    normal[vidx[:, 0], vidx[:, 1], vidx[:, 2]] = direction
    corner_ok = _cube_corners(ok)
    cube = np.logical_and.reduce(corner_ok)
    f = _cube_corners(volume)
    n = sum(_cube_corners(normal))
    gradient_dot_normal = sum(0.25 * n[..., axis] * sum(f[c] - f[c - (4 >> axis)] for c in range(8) if c & (4 >> axis))
                              for axis in range(3))
    cube &= gradient_dot_normal > 0
    ctx["back_cubes"] += int(np.count_nonzero(np.logical_and.reduce(corner_ok) & ~cube))
    if not cube.any():
        return None
    mask = np.zeros((B + 1,) * 3, dtype=bool)
    mask[1:, 1:, 1:] = cube  # skimage's mask[i, j, l] enables the cube whose upper corner is (i, j, l)
    try:
        verts, faces, _, _ = marching_cubes(volume, level=0.0, mask=mask, gradient_direction="descent")
    except RuntimeError:  # no zero crossing in the meshed cubes
        return None
    if not len(faces):
        return None
    frac = np.abs(verts - np.round(verts))
    on_edge = np.count_nonzero(frac > 0, axis=1) == 1
    rows = np.full((len(verts), 4), -1, dtype=np.int64)
    rows[on_edge, :3] = np.floor(verts[on_edge]).astype(np.int64) + lo
    rows[on_edge, 3] = np.argmax(frac[on_edge], axis=1)
    return rows, verts.astype(np.float64) + lo, faces.astype(np.int64)


def _unique_rows(rows: np.ndarray, return_inverse: bool = False):
    """``np.unique(rows, axis=0, return_index=True[, return_inverse=True])`` for (R, C) int64 rows whose
    entries are >= -1, through one int64 key per row (lexicographic order kept) when the key fits:
    (unique rows, index of each one's first row[, (R,) inverse])."""
    span = rows.max(axis=0).astype(np.float64) + 2 if len(rows) else np.ones(rows.shape[1])
    if float(np.prod(span)) >= 2.0 ** 62:
        out = np.unique(rows, axis=0, return_index=True, return_inverse=return_inverse)
        return out if not return_inverse else (out[0], out[1], out[2].reshape(-1))
    key = np.zeros(len(rows), dtype=np.int64)
    for c in range(rows.shape[1]):
        key = key * int(span[c]) + (rows[:, c] + 1)
    out = np.unique(key, return_index=True, return_inverse=return_inverse)
    return (rows[out[1]], *out[1:])


def _sdf(points, normals, colors, options: MeshOptions) -> Mesh:
    """The ``"sdf"`` mesh (see the module docstring): band voxels only, evaluated and meshed block by block.

    Steps: (1) the voxel is ``voxel_factor`` x the median nearest-neighbour spacing; (2) tangent planes
    per cell and the seed points (:func:`_cell_planes`: points with fewer than ``min_neighbours`` others
    in the 125 cells around them are dropped, so stray points neither seed the band nor decide anything);
    (3) the band: grid vertices within ``band`` voxels of the cells holding a plane's centre (the
    layer's middle, thinner than the noisy points), block by block (:func:`_band_blocks`,
    :func:`_block_band`). It is counted — guessed from an even sample of ``_SAMPLE_BLOCKS`` blocks first
    when there are many, then exactly — and while it has more than ``max_voxels`` vertices the voxel
    grows (the count goes as voxel^-a: a = 2 on a clean surface, less on a layer thick in voxels or on
    strips; a = 1.75 until two exact counts measure it) and (2)-(3) are redone;
    (4) each block is meshed on its own (:func:`_march_block`) and the blocks are stitched: a vertex on
    a grid edge is the same vertex in every block that computed it (its global grid edge), so the union
    has no duplicate vertices and no cracks — the mesh one marching cubes over the whole grid would give.
    """
    from scipy.spatial import cKDTree

    band, need, cap = int(options.band), int(options.min_neighbours), int(options.max_voxels)
    tree = cKDTree(points)
    spacing = _median_spacing(tree, points)
    voxel = max(options.voxel_factor * spacing, 1e-12)
    tried: dict[bool, list[tuple[float, float]]] = {True: [], False: []}  # exact / guessed: (voxel, count)

    def grow(count: float, exact: bool) -> float:
        # the band's vertex count goes as voxel^-a: a = 2 on a clean surface, less where the layer is thick
        # in voxels or the data are strips; a = 1.75 unless two counts of the same kind measure it
        a, last = 1.75, tried[exact]
        if last and last[-1][1] > count and last[-1][0] < voxel:
            a = float(np.clip(np.log(last[-1][1] / count) / np.log(voxel / last[-1][0]), 1.0, 3.0))
        last.append((voxel, count))
        return voxel * max(1.05, 1.02 * (count / cap) ** (1.0 / a))

    for _ in range(200):
        # a lattice of multiples of the voxel: where the points' box starts (a stray point) moves no grid point
        origin = (np.floor(points.min(axis=0) / voxel) - (band + 2)) * voxel
        planes = _cell_planes(points, normals, origin, voxel, need)
        if planes is None:  # more than 2^62 cells even compressed: far-apart points and a tiny voxel
            voxel *= 2.0
            continue
        centres, plane_normals, seed = planes
        if not seed.any():
            raise ValueError(f"mesh: no point has {need} neighbours in the 125 cells of {voxel:.4g} around it "
                             f"(voxel_factor {options.voxel_factor:g} x the median spacing {spacing:.4g})")
        cells = _unique_rows(np.floor(centres / voxel).astype(np.int64))[0]
        blocks, members = _band_blocks(cells, band)
        if len(blocks) > 2 * _SAMPLE_BLOCKS:
            pick = np.linspace(0, len(blocks) - 1, _SAMPLE_BLOCKS).astype(np.int64)
            # ratio estimate: band vertices per member cell on the sample, times all blocks' member cells
            sampled = sum(len(_block_band(blocks[i], cells[members[i]], band)) for i in pick)
            guess = sampled / sum(len(members[i]) for i in pick) * sum(len(idx) for idx in members)
            if guess > 1.1 * cap:
                voxel = grow(guess, exact=False)
                continue
        band_vertices = [_block_band(block, cells[idx], band) for block, idx in zip(blocks, members, strict=True)]
        count = sum(len(v) for v in band_vertices)
        if count <= cap:
            break
        voxel = grow(count, exact=True)
    else:
        raise ValueError(f"mesh: no voxel size keeps the band under max_voxels={cap}")
    ctx = {"planes": _Planes.of(centres, plane_normals), "voxel": voxel, "band": band, "k": int(options.k),
           "reach": (band + 1.0) * voxel, "back_cubes": 0}
    parts = [part for block, vidx in zip(blocks, band_vertices, strict=True)
             for part in [_march_block(block * _BLOCK, vidx, ctx)] if part is not None]
    logger.info("mesh sdf: voxel %.4g (%.2f x the median spacing %.4g), %d of %d points seed %d planes, "
                "%d band voxels in %d blocks (%d with faces), %d cubes at the back of a sheet left out", voxel,
                voxel / spacing, spacing, int(seed.sum()), len(points), len(centres), count, len(blocks), len(parts),
                ctx["back_cubes"])
    cols_in = None if colors is None else np.asarray(colors)[seed]
    if not parts:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32),
                    None if cols_in is None else np.zeros((0, 3), dtype=np.uint8), "sdf")
    rows = np.concatenate([p[0] for p in parts])
    inside = rows[:, 0] < 0  # a vertex inside a cube is its own: a row of its own
    rows[inside, 0] = np.arange(np.count_nonzero(inside))  # (i, -1, -1, -1): no edge row has axis -1
    offsets = np.cumsum([0] + [len(p[1]) for p in parts])
    _, first_seen, inverse = _unique_rows(rows, return_inverse=True)
    verts = origin + np.concatenate([p[1] for p in parts])[first_seen] * voxel
    local_faces = np.concatenate([p[2] + o for p, o in zip(parts, offsets[:-1], strict=True)])
    faces = inverse.reshape(-1)[local_faces].astype(np.int32)
    cols = None
    if cols_in is not None:  # the mean colour of the 4 nearest seed points
        if not seed.all():
            tree = cKDTree(points[seed])
        vn = tree.query(verts, k=min(4, len(cols_in)), workers=_WORKERS)[1].reshape(len(verts), -1)
        cols = np.clip(np.rint(np.asarray(cols_in, dtype=np.float64)[vn].mean(axis=1)), 0, 255).astype(np.uint8)
    return Mesh(verts, faces, cols, "sdf")


_AGGRESSIVENESS = 7.0  # Fast-Quadric-Mesh-Simplification's default: collapse threshold 1e-9 (iteration + 3)^7
_MAX_PASSES = 4  # a pass that stops above the budget is followed by another on its result (fresh quadrics)


def _collapse_roots(num_vertices: int, collapses: np.ndarray) -> np.ndarray:
    """(V,) for each input vertex the vertex it was finally collapsed into (itself when it was never
    collapsed), from the (C, 2) collapse history ``[i0, i1]``: i1 merged into i0. A merged vertex never
    takes part in a later collapse, so the history is a forest; pointer jumping finds the roots."""
    root = np.arange(num_vertices, dtype=np.int64)
    if len(collapses):
        root[collapses[:, 1]] = collapses[:, 0]
    for _ in range(64):  # each pass halves the depth of the chains
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    return root


def _simplify_pass(verts: np.ndarray, faces: np.ndarray, target: int):
    """One run of fast_simplification: (vertices (V', 3), faces (F', 3) int32, (V,) index of the output
    vertex each input vertex went into, -1 for none, or None when the history does not reproduce the
    output faces)."""
    import fast_simplification

    out, out_faces, collapses = fast_simplification.simplify(verts, faces, target_count=target,
                                                             agg=_AGGRESSIVENESS, return_collapses=True)
    out = np.asarray(out, dtype=np.float64).reshape(-1, 3)
    out_faces = np.asarray(out_faces, dtype=np.int32).reshape(-1, 3)
    # a collapse i1 -> i0 deletes exactly the faces holding both, and the library keeps the surviving
    # vertices and faces in their input order: the history maps the input onto the output exactly
    root = _collapse_roots(len(verts), np.asarray(collapses, dtype=np.int64).reshape(-1, 2))
    mapped = root[faces]
    mapped = mapped[(mapped[:, 0] != mapped[:, 1]) & (mapped[:, 1] != mapped[:, 2]) & (mapped[:, 2] != mapped[:, 0])]
    survivors = np.unique(mapped)
    if len(survivors) != len(out) or not np.array_equal(np.searchsorted(survivors, mapped), out_faces):
        return out, out_faces, None
    if not len(survivors):
        return out, out_faces, np.full(len(verts), -1, dtype=np.int64)
    where = np.minimum(np.searchsorted(survivors, root), len(survivors) - 1)
    return out, out_faces, np.where(survivors[where] == root, where, -1)


def decimate_mesh(vertices: np.ndarray, faces: np.ndarray, max_faces: int | None,
                  colors: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Decimate a triangle mesh to a face budget by quadric-error edge collapses (Garland & Heckbert,
    "Surface simplification using quadric error metrics", SIGGRAPH 1997).

    The collapses are done by Sven Forstmann's Fast-Quadric-Mesh-Simplification (``fast_simplification``):
    each edge collapse moves the kept vertex to the point of least quadric error (the sum of squared
    distances to the planes of the faces merged into it) and is refused when it would turn a face by
    more than about 78° from its input normal, so the faces keep their orientation (counter-clockwise
    seen from outside stays so). The library's collapse thresholds are absolute squared lengths, so the
    mesh is centred and scaled to a unit bounding-box diagonal while it is decimated: the result does
    not depend on the length unit. Edges between an open border and the inside are not collapsed; a
    run that stops above the budget (many holes) is followed by up to three more on its result.

    Colours: fast_simplification returns the collapse history (which input vertex merged into which),
    which maps every input vertex to the output vertex it went into; each output vertex takes the mean
    colour of the input vertices merged into it (a low-pass over the area it now stands for). Should the
    history not reproduce the output faces (another library version), each output vertex takes the
    colour of its nearest input vertex (``scipy.spatial.cKDTree``) instead.

    Args:
        vertices: (V, 3) positions, any length unit.
        faces: (F, 3) vertex indices of the triangles.
        max_faces: the face budget (at least 4); None or 0: no decimation. A mesh with ``F <= max_faces``
            faces is returned as it is.
        colors: (V, 3) uint8 RGB per vertex, or None.
    Returns:
        (vertices (V', 3) float64, faces (F', 3) int32, colors (V', 3) uint8 or None). ``F' <= max_faces``
        (a collapse removes two faces, so ``F'`` is ``max_faces`` or one less) unless no more edges
        collapse without flipping a face or crossing a border, which is logged as a warning. Vertices
        that no face uses are dropped.
    Raises:
        ValueError: bad shapes, indices out of range, or a budget that is not None, 0 or >= 4.
    """
    _check_face_budget(max_faces)
    verts = np.asarray(vertices, dtype=np.float64)
    tris = np.asarray(faces)
    if verts.ndim != 2 or verts.shape[1] != 3 or tris.ndim != 2 or tris.shape[1] != 3:
        raise ValueError(f"decimate_mesh: vertices (V, 3) and faces (F, 3) expected, got {verts.shape} and "
                         f"{tris.shape}")
    if len(tris) and (not np.issubdtype(tris.dtype, np.integer) or tris.min() < 0 or tris.max() >= len(verts)):
        raise ValueError(f"decimate_mesh: faces must be integer indices into the {len(verts)} vertices")
    cols = None if colors is None else np.asarray(colors)
    if cols is not None and cols.shape != (len(verts), 3):
        raise ValueError(f"decimate_mesh: colors must be (V, 3) = ({len(verts)}, 3), got {cols.shape}")
    if not max_faces or len(tris) <= max_faces:
        return verts, tris.astype(np.int32), cols

    lo, hi = verts.min(axis=0), verts.max(axis=0)
    centre = 0.5 * (lo + hi)
    scale = float(np.linalg.norm(hi - lo)) or 1.0
    out, out_faces = (verts - centre) / scale, tris.astype(np.int32)
    vertex_map: np.ndarray | None = np.arange(len(verts))  # input vertex -> current vertex, -1: gone
    for _ in range(_MAX_PASSES):
        before = len(out_faces)
        out, out_faces, step = _simplify_pass(out, out_faces, int(max_faces))
        if vertex_map is not None and step is not None:
            vertex_map = np.where(vertex_map >= 0, step[np.maximum(vertex_map, 0)], -1)
        else:
            vertex_map = None
        if len(out_faces) <= max_faces or len(out_faces) > 0.99 * before:
            break
    out = out * scale + centre
    if len(out_faces) > max_faces:
        logger.warning("mesh: decimation stopped at %d faces, above the budget of %d (no more edges collapse "
                       "without flipping a face or crossing a border)", len(out_faces), max_faces)
    if cols is None:
        return out, out_faces, None
    if vertex_map is not None:
        member = np.flatnonzero(vertex_map >= 0)
        count = np.bincount(vertex_map[member], minlength=len(out)).astype(np.float64)
        sums = np.stack([np.bincount(vertex_map[member], weights=cols[member, c].astype(np.float64),
                                     minlength=len(out)) for c in range(3)], axis=1)
        out_cols = sums / np.maximum(count, 1.0)[:, None]
    else:
        from scipy.spatial import cKDTree

        logger.debug("mesh: the decimation history does not match its output; colours from the nearest vertex")
        used = np.unique(tris)
        _, nearest = cKDTree(verts[used]).query(out)
        out_cols = cols[used[nearest]].astype(np.float64)
    return out, out_faces, np.clip(np.rint(out_cols), 0, 255).astype(np.uint8)


def _clean_up(mesh: Mesh, options: MeshOptions) -> Mesh:
    """The clean-up of every method's mesh: small pieces dropped, then decimation to ``max_faces``."""
    verts, faces, keep = _drop_small_components(mesh.vertices, mesh.faces, options.min_component_faces)
    cols = None if mesh.colors is None else mesh.colors[keep]
    decimated_from = None
    if options.max_faces and len(faces) > options.max_faces:
        decimated_from = len(faces)
        verts, faces, cols = decimate_mesh(verts, faces, options.max_faces, cols)
        logger.info("mesh: decimated from %d to %d faces (budget %d)", decimated_from, len(faces), options.max_faces)
    return Mesh(np.asarray(verts, dtype=np.float64), np.asarray(faces, dtype=np.int32), cols, mesh.method,
                decimated_from)


def mesh_from_points(points: np.ndarray, normals: np.ndarray, colors: np.ndarray | None = None,
                     options: MeshOptions | None = None) -> Mesh:
    """A triangle mesh of oriented points (see the module docstring for the methods).

    Args:
        points: (N, 3) positions; normals: (N, 3) outward normals (points without one are ignored);
        colors: (N, 3) uint8 RGB or None.
        options: method and its settings.
    Returns:
        the :class:`Mesh`, cleaned up: pieces under ``options.min_component_faces`` faces dropped, then
        decimated to ``options.max_faces`` when it has more faces (:func:`decimate_mesh`).
    Raises:
        ValueError: fewer than 20 oriented points; method "poisson" without Open3D.
    """
    options = options or MeshOptions()
    pts, nrm, cols = _check(points, normals, colors)
    method = options.method
    if method == "auto":
        method = "poisson" if open3d_available() else "sdf"
    if method == "poisson":
        if not open3d_available():
            raise ValueError("mesh method 'poisson' needs Open3D: pip install 'photogram[mesh]' (or use --method sdf)")
        return _clean_up(_poisson(pts, nrm, cols, options), options)
    return _clean_up(_sdf(pts, nrm, cols, options), options)


def mesh_from_ply(path: str | os.PathLike, options: MeshOptions | None = None) -> tuple[Mesh, dict]:
    """(the :func:`mesh_from_points` mesh of a PLY point cloud with normals, e.g. a ``fused.ply``, the
    cloud read: :func:`photogram.io.ply.read_ply`'s dict). Raises ValueError naming the file when the
    points have no normals."""
    from photogram.io.ply import read_ply

    cloud = read_ply(path)
    if "normals" not in cloud:
        raise ValueError(f"{path}: the points have no normals (nx ny nz); meshing needs oriented points")
    colors = cloud["colors"][:, :3] if "colors" in cloud else None
    return mesh_from_points(cloud["points"], cloud["normals"], colors, options), cloud


def write_obj(path: str | os.PathLike, mesh: Mesh) -> None:
    """Write ``mesh`` as Wavefront OBJ (``v x y z [r g b]`` with colours in 0..1, ``f a b c`` 1-based), atomically."""
    import io

    from photogram.io.atomic import atomic_write_bytes

    text = io.StringIO()
    text.write(f"# photogram mesh ({mesh.method}): {len(mesh.vertices)} vertices, {len(mesh.faces)} faces\n")
    if len(mesh.vertices):
        if mesh.colors is not None:
            table = np.hstack([mesh.vertices, mesh.colors.astype(np.float64) / 255.0])
            np.savetxt(text, table, fmt="v %.7g %.7g %.7g %.4f %.4f %.4f")
        else:
            np.savetxt(text, mesh.vertices, fmt="v %.7g %.7g %.7g")
    if len(mesh.faces):
        np.savetxt(text, mesh.faces.astype(np.int64) + 1, fmt="f %d %d %d")
    atomic_write_bytes(path, text.getvalue().encode("ascii"))


def write_mesh(path: str | os.PathLike, mesh: Mesh) -> None:
    """Write ``mesh`` as PLY (``.ply``, binary, vertex colours) or OBJ (``.obj``), by the extension."""
    from photogram.io.ply import write_ply

    path = Path(path)
    if path.suffix.lower() == ".obj":
        write_obj(path, mesh)
    elif path.suffix.lower() == ".ply":
        write_ply(path, mesh.vertices.astype(np.float32), mesh.colors, faces=mesh.faces, coord_dtype=np.float32)
    else:
        raise ValueError(f"{path}: write a mesh as .ply or .obj")
