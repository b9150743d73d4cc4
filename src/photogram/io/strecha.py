"""Reader for Strecha et al.'s ``.camera`` ground-truth files (EPFL multi-view benchmark, CVPR 2008).

Format (whitespace-separated, 26 numbers): K (3x3, pixels), 3 radial distortion terms (zero in the
published data), R (3x3, camera-to-world: its columns are the camera axes in world coordinates),
C (3, the camera centre in world coordinates), width, height. Projection: P = K [Rᵀ | −Rᵀ C].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import project_to_so3
from photogram.io.limits import check_image_size


@dataclass(frozen=True)
class StrechaCamera:
    """One ground-truth camera: K (3,3) pixels, cam_from_world, image size, radial terms (3,)."""

    calibration_matrix: np.ndarray
    cam_from_world: Rigid3
    width: int
    height: int
    radial: np.ndarray


def read_strecha_camera(path: str | Path) -> StrechaCamera:
    """Read one ``.camera`` file.

    Raises:
        ValueError: naming the file, when it does not hold exactly 26 numbers, a number is not finite,
            the width or height is not an integer in 1..:data:`~photogram.io.limits.MAX_IMAGE_SIDE`,
            or R is not a rotation.
    """
    path = Path(path)
    try:
        values = np.array(path.read_text(encoding="utf-8").split(), dtype=np.float64)
    except ValueError as err:
        raise ValueError(f"{path}: not a Strecha .camera file (non-numeric content)") from err
    if values.size != 26:
        raise ValueError(f"{path}: a Strecha .camera file holds 26 numbers, found {values.size}")
    if not np.all(np.isfinite(values)):
        # non-finite numbers must stop here: LAPACK's SVD (project_to_so3 below) loops forever on inf
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ValueError(f"{path}: number {bad + 1} of 26 is not finite ({values[bad]})")
    K = values[0:9].reshape(3, 3)
    radial = values[9:12]
    world_from_cam_rotation = values[12:21].reshape(3, 3)
    center = values[21:24]
    width, height = check_image_size(values[24], values[25], str(path))
    with np.errstate(over="ignore", invalid="ignore"):
        deviation = np.abs(world_from_cam_rotation @ world_from_cam_rotation.T - np.eye(3)).max()
    if not deviation <= 1e-4:  # also refuses NaN (an overflow of huge entries)
        raise ValueError(f"{path}: the rotation block is not orthonormal (|R Rᵀ - I| = {deviation:.3g})")
    # the file gives 6 decimals: project onto SO(3) so the pose is exactly rigid
    rotation = project_to_so3(world_from_cam_rotation.T)
    cam_from_world = Rigid3(rotation, -rotation @ center)
    return StrechaCamera(K, cam_from_world, width, height, radial)
