"""The true orthophoto: every DSM cell coloured from the best registered view that actually sees it.

For each tile of the ground grid (``tile`` cells, plus a ``margin`` so the blend's pyramids see past
the tile's edge; only the core is kept):

1. Cell points: the DSM height at every valid cell centre, mapped to the model's world frame
   (:class:`photogram.products.grid.GridToWorld`).
2. Per candidate view (its ground footprint, the image border cast onto the DSM's height range,
   meets the tile): the points in the footprint's box and inside the view's field (the normalised
   coordinates its image border unprojects to, so that a distortion polynomial evaluated beyond its
   range cannot fold far ground back into the image) are projected through the view's pose and camera
   model, distortion included (:meth:`photogram.camera.Camera.img_from_cam`, at the view's working
   size); those inside the image are tested for occlusion by casting the ray from the cell to
   the camera centre through the DSM height field (:func:`occluded`: stepping half a cell along the
   ray's ground track, skipping 16x16 blocks whose highest cell lies below the ray — a two-level
   version of Amanatides & Woo's grid traversal, Eurographics 1987). A cell is occluded in a view
   when some cell along the ray stands more than ``occlusion_tolerance_m`` above it: the classic
   "true orthophoto" visibility test (Habib, Kim & Kim, "New methodologies for true orthophoto
   generation", PE&RS 73(1), 2007), which a plain orthorectification lacks (it would paint the ground
   behind a building with the building's facade — double mapping).
3. Score of a visible cell in a view: ``cos θ · (1 − ½ ρ²) · b``: θ the angle of the ray from the
   vertical (most nadir), ρ the distance of the pixel from the image centre over the half diagonal
   (closest to the centre: least distortion and vignetting), b a ramp from 0 at the image border to 1
   at ``border_fraction`` of the image size inward. The best view of a cell has the highest score.
   A cell that no view sees (every view it falls in has it occluded: a pit of the DSM, ground under an
   overhang) takes the best of those views, as a plain orthophoto would (``fill_unseen``).
4. Sampling and seams: each view that is best somewhere in the tile is sampled (bilinear) at its
   cells and :func:`photogram.mosaic.blend` combines them with the scores as weights: multi-band
   (seams where the best view changes, Burt & Adelson 1983), feathered, or hard seams ("none").

Images are read one at a time at their working size (downscaled so a pixel is about one cell; a few
are kept in a small cache for the next tiles), never all at full resolution. Pixels follow photogram's
convention (centre of the top-left pixel at (0.5, 0.5)); the shift into ``cv2.remap`` goes through
:func:`photogram.camera.pixels.pixels_to_opencv`.
"""

from __future__ import annotations

import logging
import math
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np
from numba import njit

from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.geometry.rigid import Rigid3
from photogram.products.grid import GridToWorld, GroundGrid

__all__ = ["OrthoOptions", "OrthoResult", "OrthoView", "ViewCache", "ground_footprints", "occluded", "plan_views",
           "true_orthophoto"]

logger = logging.getLogger(__name__)

#: Block size (cells) of the height maximum the ray casting skips with.
SKIP_BLOCK = 16
#: Score factor of a view that has the cell occluded (below any visible view's score: >= 2.5e-4).
UNSEEN_WEIGHT = 1e-6


@dataclass(frozen=True)
class OrthoOptions:
    """Options of :func:`true_orthophoto` (see the module docstring).

    Attributes:
        blend: "multiband", "feather" or "none" (:func:`photogram.mosaic.blend`).
        bands: multi-band pyramid levels.
        tile: tile size (cells).
        margin: cells around a tile that the blend also sees.
        occlusion_tolerance_m: how far (metres) the DSM along a ray may rise above a cell before it
            hides it; None: ``max(0.1, 2 · gsd)``.
        border_fraction: width of the image-border ramp of the score, as a fraction of the image size.
        cache_mb: memory for images kept between tiles (MiB at their working size).
        fill_unseen: a cell that every view it projects into has occluded (a pit or a noisy spot of
            the DSM, ground under an overhang) takes its colour from the best of them, as a plain
            orthophoto would, instead of staying transparent; any view that sees a cell wins over those.
    """

    blend: str = "multiband"
    bands: int = 5
    tile: int = 1024
    margin: int = 128
    occlusion_tolerance_m: float | None = None
    border_fraction: float = 0.05
    cache_mb: float = 256.0
    fill_unseen: bool = True

    def __post_init__(self) -> None:
        if self.blend not in ("multiband", "feather", "none"):
            raise ValueError(f"orthophoto blend must be 'multiband', 'feather' or 'none', got {self.blend!r}")
        if self.tile < 16 or self.margin < 0:
            raise ValueError(f"orthophoto tile {self.tile} (>= 16) and margin {self.margin} (>= 0) cells")


@dataclass
class OrthoView:
    """A registered view as the orthophoto uses it.

    Attributes:
        image_id, name: the image.
        camera: its camera at the working size (distortion kept; :meth:`Camera.rescaled`).
        cam_from_world: its pose.
        centre: (3,) camera centre, world frame.
        grid_position: (row, col, height): the centre in continuous grid coordinates and its height
            (metres, the DSM's heights).
        window: (row0, row1, col0, col1) cells of its ground footprint (half-open).
        scale: working size / full size.
        field: (x_min, x_max, y_min, y_max) normalised coordinates (X/Z, Y/Z) the image border
            unprojects to, widened by 2 %: points outside cannot be in the image, wherever the
            distortion polynomial, evaluated beyond its valid range, would fold them back in.
    """

    image_id: int
    name: str
    camera: Camera
    cam_from_world: Rigid3
    centre: np.ndarray
    grid_position: tuple[float, float, float]
    window: tuple[int, int, int, int]
    scale: float
    field: tuple[float, float, float, float] = (-np.inf, np.inf, -np.inf, np.inf)


@dataclass
class OrthoResult:
    """What :func:`true_orthophoto` made.

    Attributes:
        cells: valid cells (with a DSM height) in the grid.
        coloured: cells that got a colour.
        owners: image id -> cells it was the best view of.
        occluded_cells: cell-view pairs inside an image but hidden by the DSM.
        unseen_cells: cells coloured although no view sees them (``fill_unseen``).
        images_read: image reads (a view read again for a later tile counts again).
        seconds: wall time.
        owner: (H, W) int32 image id of each cell's best view (−1: none), when asked for.
    """

    cells: int = 0
    coloured: int = 0
    owners: dict[int, int] = field(default_factory=dict)
    occluded_cells: int = 0
    unseen_cells: int = 0
    images_read: int = 0
    seconds: float = 0.0
    owner: np.ndarray | None = None


# --------------------------------------------------------------------------------------- visibility


@njit(cache=True)
def _occluded_kernel(dsm, block_max, block, rows, cols, heights, cam_row, cam_col, cam_h, tol, zmax, step):
    n = rows.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    nr, nc = dsm.shape
    for i in range(n):
        r0 = rows[i] + 0.5
        c0 = cols[i] + 0.5
        h0 = heights[i]
        if cam_h <= h0:
            out[i] = True
            continue
        dr = cam_row - r0
        dc = cam_col - c0
        length = math.sqrt(dr * dr + dc * dc)
        if length < 1e-9:
            continue
        rise = (cam_h - h0) / length  # metres of height per cell of ground track
        smax = min(length, (zmax + tol - h0) / rise)  # beyond it the ray is above every cell
        ur = dr / length
        uc = dc / length
        s = step
        while s < smax:
            r = r0 + s * ur
            c = c0 + s * uc
            ir = math.floor(r)
            ic = math.floor(c)
            if ir < 0 or ir >= nr or ic < 0 or ic >= nc:
                break
            zray = h0 + rise * s
            br = ir // block
            bc = ic // block
            if block_max[br, bc] + tol < zray:  # nothing in this block reaches the ray: to its exit
                tr = 1e30
                tc = 1e30
                if ur > 1e-12:
                    tr = ((br + 1) * block - r) / ur
                elif ur < -1e-12:
                    tr = (br * block - r) / ur
                if uc > 1e-12:
                    tc = ((bc + 1) * block - c) / uc
                elif uc < -1e-12:
                    tc = (bc * block - c) / uc
                s += max(min(tr, tc), 0.0) + 1e-3
                continue
            z = dsm[ir, ic]
            if z == z and z > zray + tol:
                out[i] = True
                break
            s += step
    return out


def block_maxima(heights: np.ndarray, block: int = SKIP_BLOCK) -> np.ndarray:
    """(ceil(H/block), ceil(W/block)) float32 highest valid height of each block (−inf: none)."""
    h, w = heights.shape
    padded = np.full((-(-h // block) * block, -(-w // block) * block), -np.inf, dtype=np.float32)
    padded[:h, :w] = np.where(np.isfinite(heights), heights, -np.inf)
    return padded.reshape(padded.shape[0] // block, block, padded.shape[1] // block, block).max(axis=(1, 3))


def occluded(heights: np.ndarray, rows: np.ndarray, cols: np.ndarray, cell_heights: np.ndarray,
             camera_position: tuple[float, float, float], tolerance: float, blocks: np.ndarray | None = None,
             step: float = 0.5) -> np.ndarray:
    """Which cells the DSM hides from a camera (ray casting through the height field; module docstring).

    Args:
        heights: (H, W) float32 DSM heights (metres), NaN = nodata (hides nothing).
        rows, cols: (N,) int cells to test.
        cell_heights: (N,) their heights (metres).
        camera_position: (row, col, height): the camera centre in continuous grid coordinates (cell
            (r, c) spans [r, r+1) x [c, c+1)) and its height in metres.
        tolerance: metres the DSM may rise above the ray before it hides the cell.
        blocks: :func:`block_maxima` of ``heights`` (computed when None).
        step: ray step along the ground track (cells).
    Returns:
        (N,) bool, True where hidden (or the camera is not above the cell).
    """
    z = np.ascontiguousarray(heights, dtype=np.float32)
    blocks = block_maxima(z) if blocks is None else blocks
    finite = blocks[np.isfinite(blocks)]
    zmax = float(finite.max()) if finite.size else -np.inf
    return _occluded_kernel(z, np.ascontiguousarray(blocks, dtype=np.float32), SKIP_BLOCK,
                            np.ascontiguousarray(rows, dtype=np.int64), np.ascontiguousarray(cols, dtype=np.int64),
                            np.ascontiguousarray(cell_heights, dtype=np.float64), float(camera_position[0]),
                            float(camera_position[1]), float(camera_position[2]), float(tolerance), zmax, float(step))


# --------------------------------------------------------------------------------------- views


def plan_views(reconstruction, grid: GroundGrid, heights: np.ndarray, to_world: GridToWorld,
               crs_from_world: Callable[[np.ndarray], np.ndarray], image_ids=None,
               max_image_size: int = 0) -> list[OrthoView]:
    """The :class:`OrthoView` of each registered image: working size, grid position, footprint window.

    Args:
        reconstruction: the model (world frame).
        grid, heights: the DSM's grid and (H, W) heights.
        to_world: cells -> world points.
        crs_from_world: (N, 3) world -> (N, 3) easting, northing, height.
        image_ids: the images to use (default all registered).
        max_image_size: cap on the working size's longest side (0: none). The working size makes an
            image pixel about one cell on the ground (never enlarged).
    """
    valid = np.isfinite(heights)
    if not valid.any():
        return []
    hmin, hmax, hmed = (float(v) for v in (np.nanmin(heights), np.nanmax(heights), np.nanmedian(heights)))
    mid = np.array([grid.height // 2]), np.array([grid.width // 2])
    z_lo, z_hi, z_med = (float(to_world(*mid, np.array([h]))[0, 2]) for h in (hmin - 1.0, hmax + 1.0, hmed))
    ids = reconstruction.registered_image_ids() if image_ids is None else list(image_ids)
    views = []
    for image_id in ids:
        image = reconstruction.images[image_id]
        camera = reconstruction.cameras[image.camera_id]
        pose = image.cam_from_world
        centre = pose.projection_center()
        above = centre[2] - z_med
        if above <= 0:
            logger.warning("orthophoto: %s is not above the surface (%.1f m): left out", image.name, above)
            continue
        native = above / camera.focal_length  # metres per pixel at the image centre, about
        scale = min(1.0, native / grid.gsd)
        if max_image_size:
            scale = min(scale, max_image_size / max(camera.width, camera.height))
        scale = max(scale, 32.0 / max(camera.width, camera.height))
        working = camera if scale >= 1.0 else camera.rescaled(scale)
        # footprint: the image border cast onto the planes of the lowest and highest surface
        k = 16
        t = (np.arange(k) + 0.5) / k
        w, h = camera.width, camera.height
        border = np.concatenate([np.column_stack([t * w, np.zeros(k)]), np.column_stack([t * w, np.full(k, h)]),
                                 np.column_stack([np.zeros(k), t * h]), np.column_stack([np.full(k, w), t * h])])
        normalised = camera.cam_from_img(border)
        lo_n, hi_n = np.nanmin(normalised, axis=0), np.nanmax(normalised, axis=0)
        pad = 0.02 * (hi_n - lo_n)
        field_ = (float(lo_n[0] - pad[0]), float(hi_n[0] + pad[0]), float(lo_n[1] - pad[1]), float(hi_n[1] + pad[1]))
        rays = np.column_stack([normalised, np.ones(len(border))]) @ pose.rotation  # world directions
        window = (0, grid.height, 0, grid.width)
        if np.all(np.isfinite(rays)) and np.all(rays[:, 2] < -1e-6):
            corners = np.vstack([centre + ((z - centre[2]) / rays[:, 2])[:, None] * rays for z in (z_lo, z_hi)])
            east_north = crs_from_world(corners)
            r, c = grid.fractional(east_north[:, 0], east_north[:, 1])
            window = (max(0, int(np.floor(r.min())) - 2), min(grid.height, int(np.ceil(r.max())) + 2),
                      max(0, int(np.floor(c.min())) - 2), min(grid.width, int(np.ceil(c.max())) + 2))
        if window[0] >= window[1] or window[2] >= window[3]:
            continue
        pos = crs_from_world(centre[None])[0]
        row, col = grid.fractional(pos[:1], pos[1:2])
        views.append(OrthoView(image_id, image.name, working, pose, centre, (float(row[0]), float(col[0]),
                                                                             float(pos[2])), window, scale, field_))
    return views


def ground_footprints(reconstruction, ground_z: float, image_ids=None, max_range: float = 3.0) -> np.ndarray:
    """(M, 3) world points of the registered images' borders cast on the plane z = ``ground_z``
    (16 points per side); a ray that misses the plane, or meets it farther than ``max_range`` times the
    camera's height above it from the nadir point, is cut there (oblique views do not reach the horizon)."""
    ids = reconstruction.registered_image_ids() if image_ids is None else list(image_ids)
    out = []
    k = 16
    t = (np.arange(k) + 0.5) / k
    for image_id in ids:
        image = reconstruction.images[image_id]
        camera = reconstruction.cameras[image.camera_id]
        pose = image.cam_from_world
        centre = pose.projection_center()
        height = centre[2] - ground_z
        if height <= 0:
            continue
        w, h = camera.width, camera.height
        border = np.concatenate([np.column_stack([t * w, np.zeros(k)]), np.column_stack([t * w, np.full(k, h)]),
                                 np.column_stack([np.zeros(k), t * h]), np.column_stack([np.full(k, w), t * h])])
        rays = np.column_stack([camera.cam_from_img(border), np.ones(len(border))]) @ pose.rotation
        rays = rays[np.all(np.isfinite(rays), axis=1)]
        horizontal = np.linalg.norm(rays[:, :2], axis=1)
        down = -rays[:, 2]
        reach = np.where(down > 1e-9, height * horizontal / np.maximum(down, 1e-9), np.inf)  # ground distance
        reach = np.minimum(reach, max_range * height)
        direction = rays[:, :2] / np.maximum(horizontal, 1e-12)[:, None]
        xy = centre[:2] + direction * reach[:, None]
        out.append(np.column_stack([xy, np.full(len(xy), ground_z)]))
    return np.vstack(out) if out else np.zeros((0, 3))


class ViewCache:
    """Images at their working size, read on demand by ``load(view)``, the most recently used kept
    within ``capacity_mb`` (at least one)."""

    def __init__(self, load: Callable[[OrthoView], np.ndarray], capacity_mb: float = 256.0) -> None:
        self.load = load
        self.capacity = float(capacity_mb) * 2 ** 20
        self.items: OrderedDict[int, np.ndarray] = OrderedDict()
        self.reads = 0

    def __call__(self, view: OrthoView) -> np.ndarray:
        if view.image_id in self.items:
            self.items.move_to_end(view.image_id)
            return self.items[view.image_id]
        image = self.load(view)
        self.reads += 1
        expected = (view.camera.height, view.camera.width)
        if image.shape[:2] != expected:
            image = cv2.resize(image, expected[::-1], interpolation=cv2.INTER_AREA)
        self.items[view.image_id] = image
        while len(self.items) > 1 and sum(a.nbytes for a in self.items.values()) > self.capacity:
            self.items.popitem(last=False)
        return image


# --------------------------------------------------------------------------------------- the orthophoto


def _scores(view: OrthoView, px: np.ndarray, world: np.ndarray, border_fraction: float) -> np.ndarray:
    """(K,) float32 score (module docstring, step 3) of K visible cells at pixels px (K, 2)."""
    cam = view.camera
    ray = view.centre[None, :] - world
    cos_nadir = np.clip(ray[:, 2] / np.maximum(np.linalg.norm(ray, axis=1), 1e-12), 0.0, 1.0)
    half = np.array([cam.width, cam.height], dtype=np.float64) / 2.0
    rho2 = np.sum(np.square(px - half), axis=1) / float(np.sum(half * half))
    edge = np.minimum(np.minimum(px[:, 0], cam.width - px[:, 0]), np.minimum(px[:, 1], cam.height - px[:, 1]))
    ramp = np.clip(edge / max(border_fraction * min(cam.width, cam.height), 1e-9), 1e-3, 1.0)
    return (cos_nadir * (1.0 - 0.5 * rho2) * ramp).astype(np.float32)


def true_orthophoto(heights: np.ndarray, grid: GroundGrid, views: list[OrthoView], to_world: GridToWorld,
                    images: Callable[[OrthoView], np.ndarray],
                    sink: Callable[[int, int, np.ndarray], None], options: OrthoOptions | None = None,
                    keep_owner: bool = False) -> OrthoResult:
    """Make the true orthophoto of a DSM tile by tile (module docstring).

    Args:
        heights: (H, W) DSM heights (metres), NaN = nodata (no colour there).
        grid: its grid.
        views: :func:`plan_views`.
        to_world: cells -> world points.
        images: view -> its (h, w, 3) BGR (or (h, w) grey) uint8 image at the working size
            (e.g. a :class:`ViewCache`).
        sink: called with (row0, col0, (h, w, 4) uint8 RGBA) for each tile, in row-major order; alpha
            255 where the cell got a colour, 0 elsewhere (RGB 0 there).
        options: see :class:`OrthoOptions`.
        keep_owner: also return the (H, W) owner map.
    Returns:
        the :class:`OrthoResult`.
    """
    from photogram.mosaic import blend

    options = options or OrthoOptions()
    start = time.perf_counter()
    z = np.ascontiguousarray(heights, dtype=np.float32)
    blocks = block_maxima(z)
    tol = options.occlusion_tolerance_m if options.occlusion_tolerance_m is not None else max(0.1, 2.0 * grid.gsd)
    result = OrthoResult(cells=int(np.isfinite(z).sum()))
    if keep_owner:
        result.owner = np.full(grid.shape, -1, dtype=np.int32)
    reads_before = getattr(images, "reads", 0)
    T, M = options.tile, options.margin
    for tr in range(0, grid.height, T):
        for tc in range(0, grid.width, T):
            core = (tr, min(tr + T, grid.height), tc, min(tc + T, grid.width))
            ext = (max(core[0] - M, 0), min(core[1] + M, grid.height), max(core[2] - M, 0),
                   min(core[3] + M, grid.width))
            eh, ew = ext[1] - ext[0], ext[3] - ext[2]
            rgba = np.zeros((core[1] - core[0], core[3] - core[2], 4), dtype=np.uint8)
            sub = z[ext[0]:ext[1], ext[2]:ext[3]]
            lr, lc = np.nonzero(np.isfinite(sub))
            if len(lr):
                _ortho_tile(z, blocks, grid, views, to_world, images, options, tol, ext, core, sub, lr, lc, rgba,
                            result, blend)
            sink(core[0], core[2], rgba)
            if len(lr):
                logger.debug("orthophoto tile %d,%d: %dx%d cells", tr, tc, eh, ew)
    result.images_read = getattr(images, "reads", 0) - reads_before
    result.seconds = time.perf_counter() - start
    return result


def _ortho_tile(z, blocks, grid, views, to_world, images, options, tol, ext, core, sub, lr, lc, rgba, result,
                blend) -> None:
    eh, ew = ext[1] - ext[0], ext[3] - ext[2]
    rows, cols = lr + ext[0], lc + ext[2]
    cell_h = sub[lr, lc].astype(np.float64)
    world = to_world(rows, cols, cell_h)
    seen = np.zeros((eh, ew), dtype=bool)
    candidates = []
    for view in views:
        r0, r1, c0, c1 = view.window
        if r1 <= ext[0] or r0 >= ext[1] or c1 <= ext[2] or c0 >= ext[3]:
            continue
        near = np.flatnonzero((rows >= r0) & (rows < r1) & (cols >= c0) & (cols < c1))  # its footprint's box
        pc = view.cam_from_world.apply(world[near])
        depth = pc[:, 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            nx, ny = pc[:, 0] / depth, pc[:, 1] / depth
            in_field = (depth > 1e-6) & (nx >= view.field[0]) & (nx <= view.field[1]) & (ny >= view.field[2]) \
                & (ny <= view.field[3])
        near, pc = near[in_field], pc[in_field]
        if not len(near):
            continue
        px_near = view.camera.img_from_cam(pc)
        with np.errstate(invalid="ignore"):
            inside = (px_near[:, 0] >= 0) & (px_near[:, 0] <= view.camera.width) & (px_near[:, 1] >= 0) \
                & (px_near[:, 1] <= view.camera.height)
        idx = near[inside]
        if not len(idx):
            continue
        px = np.empty((len(world), 2))
        px[idx] = px_near[inside]
        hidden = occluded(z, rows[idx], cols[idx], cell_h[idx], view.grid_position, tol, blocks)
        result.occluded_cells += int(hidden.sum())
        values = _scores(view, px[idx], world[idx], options.border_fraction)
        seen[lr[idx[~hidden]], lc[idx[~hidden]]] = True
        if options.fill_unseen:
            values[hidden] *= UNSEEN_WEIGHT  # a last resort: only where no view sees the cell
        else:
            idx, values = idx[~hidden], values[~hidden]
        if not len(idx):
            continue
        score = np.zeros((eh, ew), dtype=np.float32)
        score[lr[idx], lc[idx]] = values
        pixel = np.full((eh, ew, 2), -1e6, dtype=np.float32)
        pixel[lr[idx], lc[idx]] = pixels_to_opencv(px[idx]).astype(np.float32)  # what cv2.remap takes
        candidates.append((view, score, pixel))
    if not candidates:
        return
    stack = np.stack([s for _, s, _ in candidates])
    best = np.argmax(stack, axis=0)
    has = stack.max(axis=0) > 0
    del stack
    owners = set(np.unique(best[has]).tolist())
    cr0, cr1, cc0, cc1 = core[0] - ext[0], core[1] - ext[0], core[2] - ext[2], core[3] - ext[2]
    core_best, core_has = best[cr0:cr1, cc0:cc1], has[cr0:cr1, cc0:cc1]
    result.unseen_cells += int(np.count_nonzero(core_has & ~seen[cr0:cr1, cc0:cc1]))
    for k in np.unique(core_best[core_has]).tolist():
        iid = candidates[k][0].image_id
        result.owners[iid] = result.owners.get(iid, 0) + int(np.count_nonzero(core_best[core_has] == k))
    if result.owner is not None:
        ids = np.array([v.image_id for v, _, _ in candidates], dtype=np.int32)
        result.owner[core[0]:core[1], core[2]:core[3]] = np.where(core_has, ids[core_best], -1)
    use = [k for k in range(len(candidates)) if options.blend == "feather" or k in owners]
    warped, weights = [], []
    for k in use:
        view, score, pixel = candidates[k]
        image = images(view)
        if image.ndim == 2:
            image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
        sample = cv2.remap(image[:, :, :3], pixel[:, :, 0], pixel[:, :, 1], cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_CONSTANT)
        warped.append(sample.astype(np.float32))
        weights.append(score)
    out, coverage = blend(warped, weights, options.blend, options.bands)
    colour = np.clip(np.round(out[cr0:cr1, cc0:cc1]), 0, 255).astype(np.uint8)
    alpha = coverage[cr0:cr1, cc0:cc1]
    rgba[..., :3] = np.where(alpha[:, :, None], colour[:, :, ::-1], 0)  # BGR -> RGB
    rgba[..., 3] = np.where(alpha, 255, 0)
    result.coloured += int(alpha.sum())
