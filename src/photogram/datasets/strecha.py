"""The Strecha fountain-P11 / Herz-Jesu-P8 benchmark scenes as image pairs with ground truth.

Used by tests and benchmarks: SIFT matches of consecutive images at a reduced image size, with the
ground-truth intrinsics rescaled to that size and the ground-truth relative poses.
"""

from __future__ import annotations

import itertools
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.features.matching import MatchingOptions, match_descriptors
from photogram.features.sift import Features, SiftOptions, extract_sift
from photogram.geometry.rigid import Rigid3
from photogram.io.strecha import read_strecha_camera

STRECHA_SCENES = ("strecha-fountain-P11", "strecha-Herz-Jesu-P8")


def shared_data_dir() -> Path:
    """The team's shared data folder: $PHOTOGRAM_DATA, else ``../shared/data`` beside the repository."""
    env = os.environ.get("PHOTOGRAM_DATA")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3].parent / "shared" / "data"


@dataclass
class StrechaView:
    """One image of a scene: its path, features at the working size and ground truth at full size."""

    name: str
    path: Path
    features: Features
    calibration_matrix: np.ndarray
    cam_from_world: Rigid3
    width: int
    height: int


@dataclass
class StrechaPair:
    """Matched consecutive views: keypoint positions (M, 2) in full-resolution pixels."""

    scene: str
    view1: StrechaView
    view2: StrechaView
    points1: np.ndarray
    points2: np.ndarray

    @property
    def cam2_from_cam1(self) -> Rigid3:
        return self.view2.cam_from_world * self.view1.cam_from_world.inverse()


def _load_cached_features(cache: Path) -> Features | None:
    """The features cached in ``cache``, or None (with a warning naming it) when it is unreadable."""
    try:
        with open(cache, "rb") as handle, np.load(handle, allow_pickle=False) as data:
            keypoints, descriptors = np.array(data["keypoints"]), np.array(data["descriptors"])
        if keypoints.ndim != 2 or descriptors.ndim != 2 or len(keypoints) != len(descriptors):
            raise ValueError(f"keypoints {keypoints.shape} and descriptors {descriptors.shape} do not match")
        return Features(keypoints, descriptors)
    except Exception as err:  # a truncated or foreign file: numpy's messages name no file
        warnings.warn(f"{cache}: unreadable feature cache ({type(err).__name__}: {err}); recomputing",
                      UserWarning, stacklevel=3)
        return None


def load_strecha_views(scene: str, sift: SiftOptions | None = None, data_dir: Path | None = None,
                       cache_dir: Path | None = None) -> list[StrechaView]:
    """All views of a Strecha scene with SIFT features (cached as .npz in ``cache_dir`` when given)."""
    root = (data_dir or shared_data_dir()) / scene
    if not root.is_dir():
        raise FileNotFoundError(f"dataset {scene} not found at {root}")
    sift = sift or SiftOptions()
    views = []
    for path in sorted((root / "images").glob("*.jpg")):
        gt = read_strecha_camera(root / "gt_dense_cameras" / f"{path.name}.camera")
        features = None
        cache = None
        if cache_dir is not None:
            key = f"{scene}_{path.stem}_{sift.max_image_size}_{sift.max_num_features}_{int(sift.root_sift)}"
            cache = Path(cache_dir) / f"{key}.npz"
            if cache.exists():
                features = _load_cached_features(cache)
        if features is None:
            image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
            if image is None:
                raise ValueError(f"{path}: could not be read as an image")
            features = extract_sift(image, sift)
            if cache is not None:
                cache.parent.mkdir(parents=True, exist_ok=True)
                tmp = cache.with_suffix(".tmp.npz")
                np.savez(tmp, keypoints=features.keypoints, descriptors=features.descriptors)
                tmp.replace(cache)
        views.append(StrechaView(path.name, path, features, gt.calibration_matrix, gt.cam_from_world,
                                 gt.width, gt.height))
    return views


def consecutive_pairs(scene: str, views: list[StrechaView],
                      matching: MatchingOptions | None = None) -> list[StrechaPair]:
    """SIFT matches between each pair of consecutive views."""
    pairs = []
    for a, b in itertools.pairwise(views):
        m = match_descriptors(a.features.descriptors, b.features.descriptors, matching)
        pairs.append(StrechaPair(scene, a, b, a.features.xy[m[:, 0]], b.features.xy[m[:, 1]]))
    return pairs


def pair_at_working_size(pair: StrechaPair, max_image_size: int) -> tuple[Camera, Camera, np.ndarray, np.ndarray]:
    """The pair's cameras and matched points rescaled to the detection size (longest side
    ``max_image_size``), as a pipeline working at that size sees them (COLMAP pixel convention, so
    pixel coordinates and K scale by the same per-axis factor)."""
    cameras = []
    for view in (pair.view1, pair.view2):
        full = Camera.from_calibration_matrix(view.calibration_matrix, view.width, view.height)
        cameras.append(full.rescaled(max_image_size / max(view.width, view.height)))
    scale1 = np.array([cameras[0].width / pair.view1.width, cameras[0].height / pair.view1.height])
    scale2 = np.array([cameras[1].width / pair.view2.width, cameras[1].height / pair.view2.height])
    return cameras[0], cameras[1], pair.points1 * scale1, pair.points2 * scale2
