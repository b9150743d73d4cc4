"""Accuracy and completeness of a dense cloud against true depth maps (synthetic scenes, renderers).

For every view with a true depth map, the points are projected into it (pixel containing the
projection, COLMAP convention) and compared with the true depth there:

* accuracy: the median of |z - z_true| / z_true over the projections that lie on the visible surface
  (within ``visible_tolerance``; a point hidden in a view is not that view's surface);
* completeness: the share of ``cell`` x ``cell`` pixel cells of the visible surface (cells mostly
  covered by true depth) that hold at least one point within ``tolerance`` of the true depth, over
  all views.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

__all__ = ["depth_accuracy"]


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
