"""Is a model a flat scene seen from straight above? Then its focal length cannot be told from its height.

Over flat ground photographed from above, every image measures only the ratio of focal length to
flying height: a longer focal with a higher camera (and the ground pushed down) reprojects the same up
to second-order perspective terms, which scale with the terrain relief over the flying height and
with the obliquity of the views. A self-calibrating bundle adjustment then lets the focal drift with
the noise (COLMAP's focal drifts by tens of percent on such strips; photogram's by 4-7 %), and the
flying height and every elevation drift with it. The cure photogrammetry uses is to keep the focal at
its metadata value (fixed, or as a prior with its uncertainty) when the configuration cannot determine
it (e.g. OpenSfM keeps an EXIF focal prior in every adjustment; Metashape fixes the focal of nadir
blocks without control). This module tells the configuration from the model:

* the points' plane by a robust total-least-squares fit (SVD of the points inside 3 MAD of a first fit);
* ``relief_ratio``: the robust spread of the points about that plane (1.4826 MAD) over the median
  height of the cameras above it;
* the angle between each camera's optical axis and the plane's normal (towards the ground).

The model is *flat nadir* when the relief is a small fraction of the flying height and nearly every
view looks straight down (:data:`MAX_RELIEF_RATIO`, :data:`MAX_VIEW_ANGLE_DEG`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relief (robust σ of the points about their plane) at most this fraction of the flying height.
MAX_RELIEF_RATIO = 0.05
#: The 90th percentile of the view angles (optical axis to plane normal) at most this, in degrees.
MAX_VIEW_ANGLE_DEG = 20.0
#: Fewer registered images or points than these: no verdict.
MIN_IMAGES, MIN_POINTS = 3, 50


@dataclass(frozen=True)
class ViewingConfiguration:
    """The geometry of a model's views of its points (see the module docstring).

    Attributes:
        relief_ratio: robust σ of the points' distances to their plane / median camera height above it.
        view_angle_p90_deg: 90th percentile of the angles between the optical axes and the plane
            normal pointing away from the cameras (degrees; 0 = straight down).
        height: median camera height above the plane (model units).
        num_images, num_points: what was measured.
        flat_nadir: relief_ratio ≤ :data:`MAX_RELIEF_RATIO` and view_angle_p90_deg ≤ :data:`MAX_VIEW_ANGLE_DEG`.
    """

    relief_ratio: float
    view_angle_p90_deg: float
    height: float
    num_images: int
    num_points: int
    flat_nadir: bool

    def describe(self) -> str:
        """One sentence for logs and reports."""
        kind = "flat and seen from above" if self.flat_nadir else "not a flat nadir block"
        return (f"{kind}: terrain relief {100 * self.relief_ratio:.1f} % of the flying height, 90 % of the "
                f"{self.num_images} views within {self.view_angle_p90_deg:.1f} deg of the vertical")


def _plane(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid (3,), unit normal (3,)) of the total-least-squares plane of (N, 3) points."""
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    return centroid, vt[2]


def viewing_configuration(points: np.ndarray, centres: np.ndarray, optical_axes: np.ndarray,
                          max_relief_ratio: float = MAX_RELIEF_RATIO,
                          max_view_angle_deg: float = MAX_VIEW_ANGLE_DEG) -> ViewingConfiguration | None:
    """The viewing configuration of a model, or None when it has too few images or points to say.

    Args:
        points: (P, 3) 3D points (world).
        centres: (I, 3) camera centres (world).
        optical_axes: (I, 3) unit viewing directions (world; row 3 of each ``cam_from_world`` rotation).
        max_relief_ratio, max_view_angle_deg: the flat-nadir thresholds.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    axes = np.asarray(optical_axes, dtype=np.float64).reshape(-1, 3)
    if len(centres) < MIN_IMAGES or len(points) < MIN_POINTS or len(axes) != len(centres):
        return None
    centroid, normal = _plane(points)
    distance = (points - centroid) @ normal
    mad = np.median(np.abs(distance - np.median(distance)))
    inside = np.abs(distance - np.median(distance)) <= 3.0 * 1.4826 * max(mad, 1e-12)
    if inside.sum() >= MIN_POINTS:  # refit without the outliers (trees, spurious points)
        centroid, normal = _plane(points[inside])
        distance = (points - centroid) @ normal
    heights = (centres - centroid) @ normal
    if np.median(heights) < 0:  # the normal points towards the cameras
        normal, heights, distance = -normal, -heights, -distance
    height = float(np.median(heights))
    if not height > 0:
        return None
    relief = 1.4826 * float(np.median(np.abs(distance - np.median(distance))))
    cosines = np.clip(axes @ -normal / np.linalg.norm(axes, axis=1), -1.0, 1.0)
    angle_p90 = float(np.degrees(np.percentile(np.arccos(cosines), 90)))
    ratio = relief / height
    return ViewingConfiguration(ratio, angle_p90, height, len(centres), len(points),
                                bool(ratio <= max_relief_ratio and angle_p90 <= max_view_angle_deg))


def model_viewing_configuration(reconstruction) -> ViewingConfiguration | None:
    """:func:`viewing_configuration` of a :class:`~photogram.scene.reconstruction.Reconstruction`'s
    registered images and points."""
    ids = reconstruction.registered_image_ids()
    if len(ids) < MIN_IMAGES or len(reconstruction.points3d) < MIN_POINTS:
        return None
    poses = [reconstruction.images[int(i)].cam_from_world for i in ids]
    centres = np.array([pose.projection_center() for pose in poses])
    axes = np.array([pose.rotation[2] for pose in poses])
    points = np.array([p.xyz for p in reconstruction.points3d.values()])
    return viewing_configuration(points, centres, axes)
