"""Two-view dense stereo, photogram vs OpenCV StereoSGBM at its documented defaults, on Middlebury Aloe.

``../shared/data/middlebury-aloe`` is a rectified pair (1282 x 1110) with the left view's ground-truth
disparity (``aloeGT.png``, pixels, 0 = unknown). Three matchers see the same images:

* ``photogram``: :func:`photogram.dense.stereo.compute_disparity` with its defaults (SGBM 3-way,
  block 5, P1/P2 = 8/32 · channels · block², uniqueness 5 %, speckle filter, explicit left–right
  check against the mirrored pair, SSD-parabola sub-pixel refinement), its disparity range chosen by
  :func:`~photogram.dense.stereo.disparity_range_from_matches` from SIFT matches (timed with it);
* ``sgbm``: ``cv2.StereoSGBM_create()`` with every parameter at its documented default (minDisparity 0,
  numDisparities 16, blockSize 3, P1 = P2 = 0, no checks) — the figure the issue asks to compare with;
* ``sgbm_tuned`` (printed for context, not in the RESULT line): the same OpenCV SGBM given the
  disparity range we found and OpenCV's recommended P1/P2 for block 5, without our post-processing.

Scoring, the same for all: invalid pixels are filled row by row with the smaller neighbouring valid
disparity (KITTI's background interpolation), then bad-2.0 = share of ground-truth pixels with
|d - d_gt| > 2 and MAE = mean |d - d_gt| over them; the density before filling is printed too. Times
are the best of ``--repeats`` runs.

Run: ``python benchmarks/stereo.py`` (about a minute on two cores). Last line:
``RESULT bad2=… sgbm_bad2=… mae=… sgbm_mae=… time_ratio_vs_sgbm=…``.
"""

from __future__ import annotations

import argparse
import sys
import time

import cv2
import numpy as np

from photogram.datasets.strecha import shared_data_dir
from photogram.dense.stereo import (
    StereoOptions,
    compute_disparity,
    disparity_errors,
    disparity_range_from_matches,
)


def score(disparity: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    """bad-2.0 (share), MAE (px) on ground-truth pixels after filling, and the density before filling."""
    errors = disparity_errors(disparity, truth, 2.0)
    return {"bad2": errors["bad"], "mae": errors["mae"], "density": errors["density"]}


def opencv_default(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    raw = cv2.StereoSGBM_create().compute(left, right).astype(np.float32) / 16.0
    raw[raw < 0] = np.nan  # minDisparity - 1 marks invalid pixels
    return raw


def opencv_tuned(left: np.ndarray, right: np.ndarray, dmin: int, num: int) -> np.ndarray:
    area = 3 * 5 * 5
    raw = cv2.StereoSGBM_create(minDisparity=dmin, numDisparities=num, blockSize=5, P1=8 * area,
                                P2=32 * area).compute(left, right).astype(np.float32) / 16.0
    raw[raw < dmin] = np.nan
    return raw


def best_time(fn, repeats: int):
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return out, best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2, help="runs per matcher, best time kept (default 2)")
    args = parser.parse_args(argv)
    root = shared_data_dir() / "middlebury-aloe"
    if not root.is_dir():
        print(f"middlebury-aloe not found under {shared_data_dir()} (set PHOTOGRAM_DATA)", file=sys.stderr)
        return 1
    left = cv2.imread(str(root / "aloeL.jpg"), cv2.IMREAD_COLOR)
    right = cv2.imread(str(root / "aloeR.jpg"), cv2.IMREAD_COLOR)
    truth = cv2.imread(str(root / "aloeGT.png"), cv2.IMREAD_GRAYSCALE).astype(np.float32)
    print(f"middlebury-aloe {left.shape[1]}x{left.shape[0]}, {int(np.sum(truth > 0))} ground-truth pixels, "
          f"disparity {truth[truth > 0].min():.0f}..{truth.max():.0f}")
    compute_disparity(left[:64, :256], right[:64, :256], StereoOptions(num_disparities=16))  # compile numba

    def ours():
        dmin, num = disparity_range_from_matches(left, right)
        return compute_disparity(left, right, StereoOptions(min_disparity=dmin, num_disparities=num)), (dmin, num)

    (ours_disp, (dmin, num)), t_ours = best_time(ours, args.repeats)
    sgbm_disp, t_sgbm = best_time(lambda: opencv_default(left, right), args.repeats)
    tuned_disp, t_tuned = best_time(lambda: opencv_tuned(left, right, dmin, num), args.repeats)
    rows = {"photogram": (score(ours_disp, truth), t_ours), "sgbm (defaults)": (score(sgbm_disp, truth), t_sgbm),
            "sgbm_tuned": (score(tuned_disp, truth), t_tuned)}
    print(f"our disparity range from SIFT matches: {dmin} .. {dmin + num} ({num} disparities)")
    print(f"{'matcher':<18}{'bad-2.0':>9}{'MAE px':>9}{'density':>9}{'time s':>9}")
    for name, (s, t) in rows.items():
        print(f"{name:<18}{100 * s['bad2']:>8.2f}%{s['mae']:>9.3f}{100 * s['density']:>8.1f}%{t:>9.3f}")
    o, d = rows["photogram"][0], rows["sgbm (defaults)"][0]
    print(f"RESULT bad2={o['bad2']:.4f} sgbm_bad2={d['bad2']:.4f} mae={o['mae']:.3f} sgbm_mae={d['mae']:.3f} "
          f"time_ratio_vs_sgbm={t_ours / t_sgbm:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
