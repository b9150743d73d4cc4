"""nerf-synthetic lego (25 sparse views on a hemisphere, K from camera_angle_x): what the mapper reaches.

The issue's target is all 25 views in one model. Reached so far (DSP-SIFT, guided matching, the default
IVF search and RANSAC bounded by the minimum inlier count): the largest model holds 17 views at the default
seed, RRE max 0.37 degrees, and the other 8 form two correct models of 5 and 3 (with the exact search and
no bound it was 15-16 depending on the seed). Before the mapper checked a weakly supported PnP pose
against the image's verified pairs (``MapperOptions.abs_pose_max_pair_rotation_deg``), seeds 1 and 2
brought in view r_4 rotated by about 180 degrees from 30 PnP inliers on the symmetric parts. The views
left out sit 38-51 degrees from any view of that model, where the few correct matches are outnumbered by
matches on the model's repeated and symmetric parts: looser matching (ratio 0.9) joins 19 views but 4 of
them come in rotated by about 180 degrees, and COLMAP's matching (the ratio test both ways) leaves r_4's
only pairs to the model all symmetric mismatches, so r_4 comes in rotated by 180 degrees from 103 inliers
and 7 more views follow it (COLMAP's own mapper on its own matches takes r_4, r_15 and r_22 rotated by 180
degrees too). This test guards the reached level and, above all, that no view is registered with a wrong
pose.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from photogram.cli import main
from photogram.datasets.strecha import shared_data_dir
from photogram.evaluation import evaluate, read_ground_truth
from photogram.io.colmap_model import read_model

pytestmark = pytest.mark.slow


def test_lego_largest_model_is_correct(tmp_path, capsys) -> None:
    folder = shared_data_dir() / "nerf-synthetic-lego-subset" / "lego"
    if not folder.is_dir():
        pytest.skip(f"real dataset {folder} not found (set PHOTOGRAM_DATA)")
    transforms = folder / "transforms_train.json"
    focal = 400.0 / math.tan(0.5 * json.loads(transforms.read_text())["camera_angle_x"])
    camera = tmp_path / "camera.txt"
    camera.write_text(f"1 PINHOLE 800 800 {focal} {focal} 400 400\n")
    code = main(["reconstruct", str(folder / "train"), "-o", str(tmp_path / "ws"), "--camera", str(camera),
                 "--dsp", "--guided-matching", "--quiet"])
    print(capsys.readouterr().out)
    assert code == 0
    model = read_model(tmp_path / "ws" / "sparse" / "0")
    result = evaluate(model, read_ground_truth(f"nerf:{transforms}"))
    print(result.table())
    assert len(model.registered_image_ids()) >= 15
    assert result.relative_rotation_error_median_deg <= 1.0
    assert result.relative_rotation_error_max_deg <= 2.0  # no view posed upside down or mirrored
    assert np.isfinite(model.mean_reprojection_error()) and model.mean_reprojection_error() < 1.0
