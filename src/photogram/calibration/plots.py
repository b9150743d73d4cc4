"""Pictures of a calibration, drawn with OpenCV (no plotting library needed): the detected corners of
every view, the lens distortion field and the per-view reprojection errors. All written as PNG."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from photogram.calibration.chessboard import Board, BoardDetection
from photogram.calibration.intrinsics import CalibrationResult
from photogram.camera import Camera
from photogram.camera.pixels import pixels_to_opencv
from photogram.io.images import ImageReadError, read_image, write_png

__all__ = ["distortion_displacement", "draw_corners_mosaic", "draw_distortion_field", "draw_view_errors",
           "write_png"]

_GREEN, _RED, _WHITE, _BLACK = (60, 200, 60), (40, 40, 230), (255, 255, 255), (0, 0, 0)


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float = 0.5, color=_WHITE) -> None:
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, _BLACK, 3, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, color, 1, cv2.LINE_AA)


def _bgr(image: np.ndarray) -> np.ndarray:
    if image.dtype != np.uint8:
        image = cv2.normalize(image, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    return image[:, :, :3].copy()


def draw_corners_mosaic(detections: Sequence[BoardDetection], board: Board, result: CalibrationResult | None,
                        path: str | os.PathLike, columns: int = 4, thumb_width: int = 320) -> Path:
    """A mosaic of every view with its detected corners (OpenCV's coloured chessboard drawing), the
    view name and its RMS error; rejected views are framed in red. Images are re-read from
    ``detection.path`` (views without a path are drawn on black)."""
    errors = dict(zip(result.view_names, result.per_view_errors, strict=True)) if result else {}
    rejected = result.rejected if result else {}
    tiles = []
    for det in detections:
        width, height = det.image_size
        try:
            image = _bgr(read_image(det.path)) if det.path is not None else np.zeros((height, width, 3), np.uint8)
        except (ImageReadError, OSError):
            image = np.zeros((height, width, 3), np.uint8)
        corners = pixels_to_opencv(det.corners).astype(np.float32).reshape(-1, 1, 2)
        cv2.drawChessboardCorners(image, board.pattern_size, corners, True)
        scale = thumb_width / width
        tile = cv2.resize(image, (thumb_width, max(1, round(height * scale))), interpolation=cv2.INTER_AREA)
        bad = det.name in rejected
        label = f"{det.name}: " + (f"rejected {rejected[det.name]:.2f} px" if bad else
                                   f"{errors[det.name]:.3f} px" if det.name in errors else det.method)
        _text(tile, label, (6, 18), 0.45, _RED if bad else _WHITE)
        if bad:
            cv2.rectangle(tile, (0, 0), (tile.shape[1] - 1, tile.shape[0] - 1), _RED, 4)
        tiles.append(tile)
    if not tiles:
        raise ValueError("draw_corners_mosaic: no detections to draw")
    tile_h = max(t.shape[0] for t in tiles)
    rows = -(-len(tiles) // columns)
    mosaic = np.zeros((rows * tile_h, min(columns, len(tiles)) * thumb_width, 3), np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, columns)
        mosaic[r * tile_h:r * tile_h + tile.shape[0], c * thumb_width:(c + 1) * thumb_width] = tile
    return write_png(path, mosaic)


def distortion_displacement(camera: Camera, pixels: np.ndarray) -> np.ndarray:
    """(N, 2) lens displacement at ideal pinhole pixels: where the lens images the ray that a distortion-free
    camera with the same focal lengths and principal point would image at ``pixels`` (N, 2), minus
    ``pixels`` (photogram convention, pixels)."""
    px = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    f = np.array([camera.focal_length_x, camera.focal_length_y])
    rays = np.column_stack([(px - camera.principal_point) / f, np.ones(len(px))])
    return camera.img_from_cam(rays) - px


def draw_distortion_field(camera: Camera, path: str | os.PathLike, max_side: int = 800, step: int = 40) -> Path:
    """The distortion field: its magnitude (colour, contour lines) and direction (arrows) over the image.

    Arrows start at ideal pinhole pixels and point to where the lens moves them (scaled so that the
    longest fits the grid step; the scale is printed). Drawn at most ``max_side`` pixels on the long side.
    """
    scale = min(1.0, max_side / max(camera.width, camera.height))
    w, h = max(1, round(camera.width * scale)), max(1, round(camera.height * scale))
    xs = (np.arange(w) + 0.5) / scale
    ys = (np.arange(h) + 0.5) / scale
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    disp = distortion_displacement(camera, grid).reshape(h, w, 2)
    mag = np.linalg.norm(disp, axis=2)
    finite = np.isfinite(mag)
    top = float(mag[finite].max()) if np.any(finite) else 0.0
    norm = np.zeros((h, w), np.uint8)
    if top > 0:
        norm[finite] = np.clip(255.0 * mag[finite] / top, 0, 255).astype(np.uint8)
    canvas = cv2.applyColorMap(norm, cv2.COLORMAP_VIRIDIS)
    canvas[~finite] = 0
    if top > 0:
        steps = (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100)
        spacing = next((s for s in steps if top / s <= 8), 10 ** np.ceil(np.log10(top)))
        level = np.where(finite, np.floor(mag / spacing), -1)
        edge = np.zeros((h, w), bool)
        edge[:, 1:] |= level[:, 1:] != level[:, :-1]
        edge[1:, :] |= level[1:, :] != level[:-1, :]
        canvas[edge] = _WHITE
        arrow_scale = 0.9 * step / (top * scale)
        for y in range(step // 2, h, step):
            for x in range(step // 2, w, step):
                d = disp[y, x]
                if np.all(np.isfinite(d)):
                    tip = (round(x + arrow_scale * d[0] * scale), round(y + arrow_scale * d[1] * scale))
                    cv2.arrowedLine(canvas, (x, y), tip, _WHITE, 1, cv2.LINE_AA, tipLength=0.25)
        legend = (f"{camera.model}: max displacement {top:.1f} px, contours every {spacing:g} px, "
                  f"arrows x{arrow_scale:.2g}")
    else:
        legend = f"{camera.model}: no distortion"
    _text(canvas, legend, (8, h - 10), 0.45)
    return write_png(path, canvas)


def draw_view_errors(result: CalibrationResult, path: str | os.PathLike, width: int = 640,
                     bar_height: int = 22) -> Path:
    """A horizontal bar chart of the per-view RMS errors (green used, red rejected), with the overall RMS."""
    items = [(n, float(e), False) for n, e in zip(result.view_names, result.per_view_errors, strict=True)]
    items += [(n, e, True) for n, e in result.rejected.items()]
    top = max([e for _, e, _ in items] + [1e-9])
    label_w, margin = 160, 10
    height = margin * 2 + bar_height * (len(items) + 1)
    img = np.full((height, width, 3), 30, np.uint8)
    for k, (name, err, bad) in enumerate(items):
        y = margin + k * bar_height
        length = int((width - label_w - 80) * err / top)
        cv2.rectangle(img, (label_w, y + 3), (label_w + length, y + bar_height - 3), _RED if bad else _GREEN, -1)
        _text(img, name[:22], (6, y + bar_height - 7), 0.42)
        _text(img, f"{err:.3f}", (label_w + length + 6, y + bar_height - 7), 0.42)
    _text(img, f"RMS {result.rms:.4f} px over {len(result.view_names)} views", (6, height - margin), 0.5)
    return write_png(path, img)
