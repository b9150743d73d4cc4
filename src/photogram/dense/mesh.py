"""Surface meshes from fused, oriented points: screened Poisson (Open3D) or a signed-distance surface.

Two methods, both trimmed to where the points are and coloured from them:

* ``"poisson"``: screened Poisson surface reconstruction (Kazhdan & Hoppe, "Screened Poisson surface
  reconstruction", ACM TOG 32(3), 2013) through Open3D's
  ``TriangleMesh.create_from_point_cloud_poisson`` (the optional extra ``photogram[mesh]``). The
  vertices whose Poisson density (how many samples support them) is in the lowest
  ``density_quantile`` are removed — the usual trimming of the closed surface Poisson produces
  around the data. Colours come from Open3D's interpolation of the point colours.
* ``"sdf"`` (the default when Open3D is not installed): the signed distance to the tangent planes of
  the nearest oriented points (Hoppe et al., "Surface reconstruction from unorganized points",
  SIGGRAPH 1992), averaged over the ``k`` nearest points with Gaussian weights, on a voxel grid that
  is only evaluated in a band of ``band`` voxels around the points, then marching cubes
  (``skimage.measure.marching_cubes``, Lorensen & Cline 1987) inside that band: no surface is
  invented far from the data (that is this method's trimming). Vertex colours are the mean of the
  ``k`` nearest points' colours.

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
        voxel_factor: "sdf" voxel size as a multiple of the median nearest-neighbour spacing of the points.
        max_voxels: cap on the "sdf" grid's voxel count (the voxel grows to fit).
        band: "sdf" band half-width around the points, in voxels.
        k: neighbours averaged for the signed distance and the colours.
        min_component_faces: connected pieces with fewer faces are dropped (every method).
        max_faces: face budget: a mesh with more faces is decimated to at most this many
            (:func:`decimate_mesh`); None or 0: no decimation; else at least 4.
    """

    method: str = "auto"
    poisson_depth: int = 9
    density_quantile: float = 0.05
    voxel_factor: float = 1.5
    max_voxels: int = 200 ** 3
    band: int = 2
    k: int = 8
    min_component_faces: int = 50
    max_faces: int | None = None

    def __post_init__(self) -> None:
        if self.method not in ("auto", "poisson", "sdf"):
            raise ValueError(f"unknown mesh method {self.method!r}; use auto, poisson or sdf")
        if not 0.0 <= self.density_quantile < 1.0:
            raise ValueError(f"density_quantile must be in [0, 1), got {self.density_quantile}")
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


def _sdf(points, normals, colors, options: MeshOptions) -> Mesh:
    from scipy import ndimage
    from scipy.spatial import cKDTree
    from skimage.measure import marching_cubes

    tree = cKDTree(points)
    sample = points[np.linspace(0, len(points) - 1, min(len(points), 20000)).astype(np.int64)]
    spacing = float(np.median(tree.query(sample, k=2)[0][:, 1]))
    lo, hi = points.min(axis=0), points.max(axis=0)
    voxel = max(options.voxel_factor * spacing, 1e-12)
    extent = hi - lo
    while np.prod(np.ceil(extent / voxel) + 2 * options.band + 3) > options.max_voxels:
        voxel *= 1.25
    origin = lo - (options.band + 1) * voxel
    shape = tuple((np.ceil(extent / voxel) + 2 * options.band + 3).astype(np.int64))
    occupied = np.zeros(shape, dtype=bool)
    cells = np.floor((points - origin) / voxel).astype(np.int64)
    occupied[cells[:, 0], cells[:, 1], cells[:, 2]] = True
    band = ndimage.binary_dilation(occupied, iterations=options.band)
    idx = np.argwhere(band)
    centres = origin + idx * voxel  # grid vertices (marching cubes samples at the grid points)
    k = min(options.k, len(points))
    dist, nn = tree.query(centres, k=k)
    dist, nn = dist.reshape(len(centres), k), nn.reshape(len(centres), k)
    sigma = 2.0 * voxel
    wts = np.exp(-(dist / sigma) ** 2)
    signed = np.einsum("mkj,mkj->mk", centres[:, None, :] - points[nn], normals[nn])
    sdf_band = np.sum(wts * signed, axis=1) / np.maximum(wts.sum(axis=1), 1e-300)
    # voxels whose nearest point is far are outside the data: masked out
    near = dist[:, 0] <= (options.band + 0.5) * voxel
    volume = np.zeros(shape, dtype=np.float32)
    volume[idx[:, 0], idx[:, 1], idx[:, 2]] = sdf_band.astype(np.float32)
    # outside the band, every voxel takes the value of the nearest band voxel: no false zero crossing
    # between the band and a constant fill
    _, nearest = ndimage.distance_transform_edt(~band, return_indices=True)
    volume = volume[nearest[0], nearest[1], nearest[2]]
    del nearest
    near_grid = np.zeros(shape, dtype=bool)
    near_grid[idx[near, 0], idx[near, 1], idx[near, 2]] = True
    # a cube is meshed only when all its 8 corners are near the data (no faces at the band's edge)
    mask = near_grid.copy()
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                mask[:-1, :-1, :-1] &= near_grid[dx:shape[0] - 1 + dx, dy:shape[1] - 1 + dy, dz:shape[2] - 1 + dz]
    verts, faces, _, _ = marching_cubes(volume, level=0.0, spacing=(voxel, voxel, voxel), mask=mask,
                                     gradient_direction="descent")
    verts = verts + origin
    faces = faces.astype(np.int32)
    cols = None
    if colors is not None and len(verts):
        _, vn = tree.query(verts, k=min(4, len(points)))
        vn = vn.reshape(len(verts), -1)
        cols = np.clip(np.rint(np.asarray(colors, dtype=np.float64)[vn].mean(axis=1)), 0, 255).astype(np.uint8)
    return Mesh(verts.astype(np.float64), faces, cols, "sdf")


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
