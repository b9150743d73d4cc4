"""Homography estimation, photogram vs OpenCV, on the Oxford graf and boat sequences (issue 7).

For every pair 1→k (k = 2…6) of ``../shared/data/oxford-affine-graf-boat/{graf,boat}``: features of
both images, matches, then the same matches go to ``estimate_homography`` (LO-MSAC + refinement of the
symmetric transfer error) and to ``cv2.findHomography(USAC_MAGSAC)``, both with the same inlier
threshold (``--threshold``, default 2 px) and 10 000 iterations at confidence 0.9999. The error is the
median, over a 20 x 16 grid of image-1 points, of the distance between the point mapped by the
estimate and by the ground-truth H1tokp (the data's convention is OpenCV's; it is converted with the
half-pixel shift, checked in tests/geometry/test_homography.py). Times are the fastest of
``--repeats`` runs of each estimator on the same matches.

Two feature sets: plain SIFT on both images (full resolution, 8192 features, RootSIFT, mutual ratio
test 0.8), and affine-simulated SIFT on image 1 (``photogram.features.asift``: tilts up to 2√2, the
matcher's ratio test against spatially distinct competitors) for the strong viewpoint changes of graf
1→4…1→6, where plain SIFT has (almost) no correct match.

Why 2 px and not COLMAP's 4: in graf 1→3 about 150 matches lie on the strip of wall below a ledge (a
second plane, 4-10 px off the ground-truth H); at 4 px both estimators take them in and land 1.27 px
(ours) and 1.28 px (OpenCV) from the truth; ``--threshold 4`` shows it.

Run: ``python benchmarks/homography.py`` (about two minutes on two cores). The last line, for graf:
``RESULT transfer_median_px_1to2=… transfer_median_px_1to3=… opencv_transfer_median_px_1to3=… …``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from photogram.datasets.strecha import shared_data_dir
from photogram.features.asift import AsiftOptions, extract_asift, match_asift
from photogram.features.matching import match_descriptors
from photogram.features.sift import SiftOptions, extract_sift
from photogram.geometry.homography import estimate_homography
from photogram.io.images import read_image
from photogram.robust.ransac import RansacOptions

SEQUENCES = (("graf", "ppm"), ("boat", "pgm"))
# photogram pixel = OpenCV pixel + 0.5
SHIFT = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])


def apply(H: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = x @ H[:, :2].T + H[:, 2]
    return y[:, :2] / y[:, 2:]


def grid_error(H: np.ndarray | None, H_true: np.ndarray, width: int, height: int) -> float:
    """Median |H x − H_true x| over a 20 x 16 grid of image-1 pixels (inf without an estimate)."""
    if H is None or not np.all(np.isfinite(H)):
        return float("inf")
    gx, gy = np.meshgrid(np.linspace(0.5, width - 0.5, 20), np.linspace(0.5, height - 0.5, 16))
    grid = np.c_[gx.ravel(), gy.ravel()]
    with np.errstate(all="ignore"):
        d = np.linalg.norm(apply(H, grid) - apply(H_true, grid), axis=1)
    d = np.where(np.isfinite(d), d, np.inf)
    return float(np.median(d))


def fastest(fn, repeats: int):
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return out, best


def ours(x1: np.ndarray, x2: np.ndarray, threshold: float) -> np.ndarray | None:
    return estimate_homography(x1, x2, RansacOptions(max_error=threshold, max_iterations=10_000),
                               np.random.default_rng(0)).H


def opencv(x1: np.ndarray, x2: np.ndarray, threshold: float) -> np.ndarray | None:
    if len(x1) < 4:
        return None
    H, _ = cv2.findHomography(x1 - 0.5, x2 - 0.5, cv2.USAC_MAGSAC, threshold, maxIters=10_000, confidence=0.9999)
    return None if H is None else SHIFT @ H @ np.linalg.inv(SHIFT)


def run(folder: Path, threshold: float, repeats: int, feature_sets: list[str]) -> dict:
    results = {}
    for seq, ext in SEQUENCES:
        img1 = read_image(folder / seq / f"img1.{ext}")
        height, width = img1.shape[:2]
        sift = SiftOptions(max_image_size=0, max_num_features=8192)
        f1 = extract_sift(img1, sift)
        a1 = extract_asift(img1, AsiftOptions(max_image_size=0)) if "asift" in feature_sets else None
        for k in range(2, 7):
            H_true = SHIFT @ np.loadtxt(folder / seq / f"H1to{k}p") @ np.linalg.inv(SHIFT)
            fk = extract_sift(read_image(folder / seq / f"img{k}.{ext}"), sift)
            for features in feature_sets:
                if features == "sift":
                    m = match_descriptors(f1.descriptors, fk.descriptors)
                    x1, x2 = f1.xy[m[:, 0]], fk.xy[m[:, 1]]
                else:
                    m = match_asift(a1, fk)
                    x1, x2 = a1.xy[m[:, 0]], fk.xy[m[:, 1]]
                correct = int(np.count_nonzero(np.linalg.norm(apply(H_true, x1) - x2, axis=1) < 3.0)) if len(x1) else 0
                H_ours, t_ours = fastest(lambda x1=x1, x2=x2: ours(x1, x2, threshold), repeats)
                H_cv, t_cv = fastest(lambda x1=x1, x2=x2: opencv(x1, x2, threshold), repeats)
                results[(seq, k, features)] = {
                    "matches": len(x1), "correct": correct,
                    "ours": grid_error(H_ours, H_true, width, height),
                    "opencv": grid_error(H_cv, H_true, width, height), "t_ours": t_ours, "t_cv": t_cv}
                r = results[(seq, k, features)]
                print(f"{seq:4s} 1->{k}  {features:5s}  {r['matches']:5d} matches ({r['correct']:5d} within 3 px of "
                      f"the truth)  ours {r['ours']:8.3f} px  OpenCV {r['opencv']:8.3f} px   time ours "
                      f"{1e3 * t_ours:6.1f} ms  OpenCV {1e3 * t_cv:6.1f} ms", flush=True)
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threshold", type=float, default=2.0, help="inlier threshold, pixels (default 2)")
    parser.add_argument("--repeats", type=int, default=3, help="runs per estimator; the fastest counts")
    parser.add_argument("--features", choices=("sift", "asift", "both"), default="both")
    args = parser.parse_args(argv)
    folder = shared_data_dir() / "oxford-affine-graf-boat"
    if not (folder / "graf" / "H1to2p").is_file():
        print(f"Oxford graf/boat data not found under {folder} (see ../shared/data/INDEX.md)")
        print("RESULT skipped=1")
        return 0
    feature_sets = ["sift", "asift"] if args.features == "both" else [args.features]
    print(f"threshold {args.threshold} px; median transfer error on a 20x16 grid of image 1 vs the ground truth")
    results = run(folder, args.threshold, args.repeats, feature_sets)
    times_ours = sum(r["t_ours"] for r in results.values())
    times_cv = sum(r["t_cv"] for r in results.values())
    print(f"total estimation time: ours {times_ours:.2f} s, OpenCV {times_cv:.2f} s "
          f"(ratio {times_ours / times_cv:.2f})")
    first = feature_sets[0]
    fields = [f"transfer_median_px_1to2={results[('graf', 2, first)]['ours']:.3f}",
              f"transfer_median_px_1to3={results[('graf', 3, first)]['ours']:.3f}",
              f"opencv_transfer_median_px_1to3={results[('graf', 3, first)]['opencv']:.3f}",
              f"opencv_transfer_median_px_1to2={results[('graf', 2, first)]['opencv']:.3f}"]
    if "asift" in feature_sets:
        fields += [f"asift_transfer_median_px_1to{k}={results[('graf', k, 'asift')]['ours']:.3f}" for k in (4, 5, 6)]
        fields += [f"asift_opencv_transfer_median_px_1to{k}={results[('graf', k, 'asift')]['opencv']:.3f}"
                   for k in (4, 5, 6)]
    fields.append(f"time_ratio_vs_opencv={times_ours / times_cv:.2f}")
    print("RESULT " + " ".join(fields))
    return 0


if __name__ == "__main__":
    sys.exit(main())
