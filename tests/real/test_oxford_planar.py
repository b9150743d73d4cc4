"""Oxford graf (issue 7): homographies 1→k against the ground truth H1tokp, and the mosaic of graf 1-3.

Targets: median transfer error on a 20 x 16 grid of image-1 points ≤ 1 px for 1→2 and 1→3 (plain SIFT,
2 px threshold), and for 1→4…1→6 with affine-simulated SIFT on image 1; the mosaic's seams are
checked by the photometric residual in every overlap against the residual the ground-truth
homographies leave. benchmarks/homography.py has the full table against OpenCV.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.datasets.strecha import shared_data_dir
from photogram.features.asift import AsiftOptions, extract_asift
from photogram.features.sift import SiftOptions, extract_sift
from photogram.io.images import read_image
from photogram.mosaic import MosaicOptions, build_mosaic, image_homography, overlap_residuals, warp_to_canvas

pytestmark = pytest.mark.slow

SHIFT = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])  # the GT is in OpenCV's convention


@pytest.fixture(scope="module")
def graf():
    folder = shared_data_dir() / "oxford-affine-graf-boat" / "graf"
    if not (folder / "H1to2p").is_file():
        pytest.skip(f"Oxford graf data not found under {folder} (see ../shared/data/INDEX.md)")
    images = [read_image(folder / f"img{k}.ppm") for k in range(1, 7)]
    truth = [np.eye(3)] + [SHIFT @ np.loadtxt(folder / f"H1to{k}p") @ np.linalg.inv(SHIFT) for k in range(2, 7)]
    return images, truth


def grid_error(H: np.ndarray, H_true: np.ndarray, width: int = 800, height: int = 640) -> float:
    gx, gy = np.meshgrid(np.linspace(0.5, width - 0.5, 20), np.linspace(0.5, height - 0.5, 16))
    grid = np.c_[gx.ravel(), gy.ravel(), np.ones(gx.size)]
    a, b = grid @ H.T, grid @ H_true.T
    return float(np.median(np.linalg.norm(a[:, :2] / a[:, 2:] - b[:, :2] / b[:, 2:], axis=1)))


def test_graf_1to2_and_1to3_within_a_pixel(graf):
    images, truth = graf
    sift = SiftOptions(max_image_size=0)
    f1 = extract_sift(images[0], sift)
    for k in (2, 3):
        pair = image_homography(f1, extract_sift(images[k - 1], sift), max_error=2.0)
        error = grid_error(pair.H, truth[k - 1])
        print(f"graf 1->{k}: {pair.num_inliers} inliers of {pair.num_matches}, median grid error {error:.3f} px")
        assert not pair.message and error <= 1.0


def test_graf_strong_viewpoints_with_affine_simulation(graf):
    images, truth = graf
    a1 = extract_asift(images[0], AsiftOptions(max_image_size=0))
    for k in (4, 5, 6):
        pair = image_homography(a1, extract_sift(images[k - 1], SiftOptions(max_image_size=0)), 2.0, affine=True)
        error = grid_error(pair.H, truth[k - 1])
        print(f"graf 1->{k} (affine-simulated SIFT): {pair.num_inliers} inliers, median grid error {error:.3f} px")
        assert pair.num_inliers >= 100 and error <= 1.0


def test_graf_mosaic_seams(graf, tmp_path):
    images, truth = graf
    result = build_mosaic(images[:3], MosaicOptions(reference=0))
    assert all(h is not None for h in result.homographies)
    errors = [grid_error(np.linalg.inv(result.homographies[k]), truth[k]) for k in (1, 2)]
    print(f"graf 1-3 mosaic {result.image.shape[1]}x{result.image.shape[0]}: 1->2 {errors[0]:.3f} px, "
          f"1->3 {errors[1]:.3f} px")
    assert max(errors) <= 1.0
    out = tmp_path / "graf_1-3_mosaic.png"
    assert cv2.imwrite(str(out), result.image) and out.stat().st_size > 0
    # seam check: the overlap residual of our registration is that of the ground truth's
    reference_from_image = [np.linalg.inv(T) for T in truth[:3]]
    warped, weights, _ = warp_to_canvas(images[:3], reference_from_image)
    exact = {o.pair: o.median_abs for o in overlap_residuals(warped, weights)}
    ours = {o.pair: o.median_abs for o in result.overlaps}
    print("median |I_i - I_j| in the overlaps: ours", {k: round(v, 2) for k, v in ours.items()},
          "ground truth", {k: round(v, 2) for k, v in exact.items()})
    assert set(ours) == set(exact) == {(0, 1), (0, 2), (1, 2)}
    for pair, value in ours.items():
        assert value <= 1.1 * exact[pair]
