"""LIOP on Oxford graf 1→2 (issue 8): matching recall and precision against the ground-truth
homography, next to SIFT on the same DoG keypoints (benchmarks/thermal.py prints the figures)."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.datasets.strecha import shared_data_dir
from photogram.features.liop import describe_liop
from photogram.features.matching import MatchingOptions, match_descriptors
from photogram.features.recall import matching_recall
from photogram.features.sift import SiftOptions, extract_sift, to_gray_uint8
from photogram.io.images import read_image

pytestmark = pytest.mark.slow

SHIFT = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]])  # the GT is in OpenCV's convention


def test_liop_recall_on_graf_1to2_next_to_sift():
    folder = shared_data_dir() / "oxford-affine-graf-boat" / "graf"
    if not (folder / "H1to2p").is_file():
        pytest.skip(f"Oxford graf data not found under {folder}")
    img1, img2 = read_image(folder / "img1.ppm"), read_image(folder / "img2.ppm")
    H = SHIFT @ np.loadtxt(folder / "H1to2p") @ np.linalg.inv(SHIFT)
    options = SiftOptions(max_image_size=0, max_num_features=3000)
    f1, f2 = extract_sift(img1, options), extract_sift(img2, options)
    ratio = MatchingOptions(ratio=0.8, max_distance=2.0)
    sift = matching_recall(f1.xy, f2.xy, match_descriptors(f1.descriptors, f2.descriptors, ratio), H)
    d1 = describe_liop(to_gray_uint8(img1), f1.keypoints)
    d2 = describe_liop(to_gray_uint8(img2), f2.keypoints)
    liop = matching_recall(f1.xy, f2.xy, match_descriptors(d1, d2, ratio), H)
    assert sift.correspondences == liop.correspondences > 500
    # measured: SIFT recall 0.94 / precision 0.94; LIOP recall 0.62 / precision 0.96 (no affine adaptation)
    assert liop.recall > 0.4 and liop.precision > 0.85
    assert sift.recall > 0.8
