"""Camera attitude from a drone's XMP (senseFly, DJI) in the local ENU frame, the camera's mounting
(boresight) rotation, and rotation priors for bundle adjustment.

Conventions (ENU world: x east, y north, z up; cameras x right, y down, z forward):

* **Gimbal** angles (DJI ``GimbalYaw/Pitch/RollDegree``): yaw ψ clockwise from north, pitch θ up from
  the horizon (−90° straight down), roll φ about the viewing axis. At (0, 0, 0) the camera looks north
  with x east: ``world_from_cam = Rz(−ψ) · R0 · Rx(θ) · Rz(φ)`` with R0 = [e, −u, n] (columns).
* **Airframe** angles (senseFly ``Heading``/``PitchAngle``/``RollAngle``, DJI ``Flight…Degree``): the
  aircraft's yaw-pitch-roll (aerospace ZYX: ``ned_from_body = Rz(ψ) Ry(θ) Rx(φ)``, body x forward,
  y right wing, z down). A camera without a gimbal is bolted to the airframe looking down; its nominal
  frame here has the image top towards the nose (x_cam = right wing, y_cam = −forward, z_cam = down).
  The true mounting differs by a fixed rotation (a quarter turn, a few degrees of tilt), which
  :func:`estimate_boresight` finds from the registered images (robust L1 mean, Hartley et al. 2011).

With the model in the ENU frame (GPS-georeferenced), the rotation prior of image k is
``cam_from_world_k ≈ (nominal_k · boresight)ᵀ`` with a standard deviation measured from the
residuals of the boresight fit (the autopilot's attitude is not the camera's exact one: vibration,
timing), entered as a pose prior whose position part is uninformative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from photogram.geometry.rotation import relative_rotation_error_deg, so3_exp, so3_log

#: ENU from NED (and back: it is its own inverse).
ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: The nominal camera of an airframe: image right = right wing, image down = aft, optical axis = down.
BODY_FROM_NOMINAL_CAM = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
#: The gimbal camera at yaw = pitch = roll = 0: x east, y down (−up), z north.
WORLD_FROM_LEVEL_CAM = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def world_from_gimbal_camera(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """(3, 3) ENU ``world_from_cam`` of a gimbal camera (see the module docstring)."""
    yaw, pitch, roll = np.radians([yaw_deg, pitch_deg, roll_deg])
    return _rz(-yaw) @ WORLD_FROM_LEVEL_CAM @ _rx(pitch) @ _rz(roll)


def world_from_airframe_camera(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """(3, 3) ENU ``world_from_cam`` of the nominal camera of an airframe (see the module docstring)."""
    yaw, pitch, roll = np.radians([yaw_deg, pitch_deg, roll_deg])
    return ENU_FROM_NED @ _rz(yaw) @ _ry(pitch) @ _rx(roll) @ BODY_FROM_NOMINAL_CAM


@dataclass(frozen=True)
class Attitude:
    """An image's attitude from its metadata: ``world_from_nominal`` (3, 3) in ENU and its source
    ("gimbal": the camera's own angles, "airframe": the aircraft's, up to the mounting rotation)."""

    world_from_nominal: np.ndarray
    source: str


def attitude_from_exif(exif) -> Attitude | None:
    """The :class:`Attitude` of an :class:`~photogram.io.images.ExifInfo` (gimbal angles first), or None."""
    gimbal = (exif.gimbal_yaw_deg, exif.gimbal_pitch_deg, exif.gimbal_roll_deg)
    if all(v is not None for v in gimbal):
        return Attitude(world_from_gimbal_camera(*gimbal), "gimbal")
    airframe = (getattr(exif, "airframe_yaw_deg", None), getattr(exif, "airframe_pitch_deg", None),
                getattr(exif, "airframe_roll_deg", None))
    if all(v is not None for v in airframe):
        return Attitude(world_from_airframe_camera(*airframe), "airframe")
    return None


def robust_mean_rotation(rotations: np.ndarray, iterations: int = 50) -> np.ndarray:
    """(3, 3) L1 mean (geodesic median) of (N, 3, 3) rotations by Weiszfeld iterations on SO(3)
    (Hartley, Aftab, Trumpf, "L1 rotation averaging using the Weiszfeld algorithm", CVPR 2011), from
    the chordal mean projected onto SO(3)."""
    rotations = np.asarray(rotations, dtype=np.float64).reshape(-1, 3, 3)
    u, _, vt = np.linalg.svd(rotations.sum(axis=0))
    mean = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    for _ in range(iterations):
        v = so3_log(rotations @ mean.T)  # (N, 3) in the tangent space at the mean
        norms = np.linalg.norm(v, axis=1)
        if np.any(norms < 1e-12):
            break
        step = (v / norms[:, None]).sum(axis=0) / np.sum(1.0 / norms)
        mean = so3_exp(step) @ mean
        if np.linalg.norm(step) < 1e-10:
            break
    return mean


@dataclass(frozen=True)
class Boresight:
    """The mounting rotation of the cameras relative to their metadata attitude, and how well the
    metadata predicts the registered rotations.

    Attributes:
        nominal_from_cam: (3, 3) the fixed rotation (camera frame in the nominal frame).
        residual_deg: (N,) angle between each registered rotation and its prediction, degrees.
        sigma_deg: robust standard deviation of those residuals (1.4826 × their median), degrees.
        names: the images measured.
    """

    nominal_from_cam: np.ndarray
    residual_deg: np.ndarray
    sigma_deg: float
    names: list[str]

    def to_dict(self) -> dict:
        rotvec = np.degrees(so3_log(self.nominal_from_cam))
        return {"mounting_rotation_deg": float(np.linalg.norm(rotvec)), "mounting_rotvec_deg": rotvec.tolist(),
                "attitude_sigma_deg": self.sigma_deg,
                "attitude_residual_median_deg": float(np.median(self.residual_deg)),
                "attitude_residual_max_deg": float(np.max(self.residual_deg)), "images": len(self.names)}


def estimate_boresight(world_from_nominal: np.ndarray, cam_from_world: np.ndarray, names: list[str]) -> Boresight:
    """The mounting rotation from images with both a metadata attitude and a registered rotation.

    Args:
        world_from_nominal: (N, 3, 3) metadata attitudes (ENU).
        cam_from_world: (N, 3, 3) registered rotations of the same images, in the same ENU frame.
        names: the N image names.
    """
    world_from_nominal = np.asarray(world_from_nominal, dtype=np.float64).reshape(-1, 3, 3)
    cam_from_world = np.asarray(cam_from_world, dtype=np.float64).reshape(-1, 3, 3)
    if len(world_from_nominal) != len(cam_from_world) or len(world_from_nominal) < 3:
        raise ValueError(f"estimate_boresight: needs >= 3 images with both attitudes, got {len(world_from_nominal)}")
    samples = np.transpose(world_from_nominal, (0, 2, 1)) @ np.transpose(cam_from_world, (0, 2, 1))
    nominal_from_cam = robust_mean_rotation(samples)
    predicted = np.transpose(world_from_nominal @ nominal_from_cam, (0, 2, 1))  # cam_from_world
    residual = relative_rotation_error_deg(predicted, cam_from_world)
    return Boresight(nominal_from_cam, residual, float(1.4826 * np.median(residual)), list(names))


def predicted_cam_from_world(world_from_nominal: np.ndarray, boresight: Boresight) -> np.ndarray:
    """(N, 3, 3) ``cam_from_world`` rotations the metadata predicts once the mounting is known."""
    return np.transpose(np.asarray(world_from_nominal).reshape(-1, 3, 3) @ boresight.nominal_from_cam, (0, 2, 1))


#: Fewest registered images with an attitude for a mounting fit; the smallest σ a prior gets (degrees).
MIN_FIT_IMAGES, MIN_SIGMA_DEG = 5, 0.5


@dataclass(frozen=True)
class AttitudeFit:
    """The metadata attitudes of a model's images against their registered rotations.

    Attributes:
        boresight: the mounting fit (:class:`Boresight`).
        image_ids: (N,) the images fitted.
        predicted: (N, 3, 3) ``cam_from_world`` the metadata predicts for them.
        sigma_deg: (3,) robust σ of the residual rotation ``log(R Rpredᵀ)`` about the camera's x, y
            (tilt) and z (the optical axis: yaw for a nadir view) axes, at least :data:`MIN_SIGMA_DEG`.
        outliers: names of the images whose residual exceeds 5 σ (the metadata and the registration
            disagree: a wrong attitude record, or a wrong registration).
    """

    boresight: Boresight
    image_ids: np.ndarray
    predicted: np.ndarray
    sigma_deg: np.ndarray
    outliers: list[str]

    def to_dict(self) -> dict:
        return {**self.boresight.to_dict(), "sigma_tilt_deg": float(np.hypot(*self.sigma_deg[:2]) / np.sqrt(2)),
                "sigma_yaw_deg": float(self.sigma_deg[2]), "outliers": self.outliers}


def fit_attitudes(reconstruction, attitudes: dict) -> AttitudeFit | None:
    """:class:`AttitudeFit` of a georeferenced (ENU) model's registered images that have an attitude
    (image id -> :class:`Attitude`), or None with fewer than :data:`MIN_FIT_IMAGES`."""
    ids = [int(i) for i in reconstruction.registered_image_ids() if int(i) in attitudes]
    if len(ids) < MIN_FIT_IMAGES:
        return None
    nominal = np.array([attitudes[i].world_from_nominal for i in ids])
    rotations = np.array([reconstruction.images[i].cam_from_world.rotation for i in ids])
    names = [reconstruction.images[i].name for i in ids]
    boresight = estimate_boresight(nominal, rotations, names)
    predicted = predicted_cam_from_world(nominal, boresight)
    residual = so3_log(rotations @ np.transpose(predicted, (0, 2, 1)))  # (N, 3), camera axes
    sigma = np.maximum(np.degrees(1.4826 * np.median(np.abs(residual), axis=0)), MIN_SIGMA_DEG)
    normalised = np.degrees(np.abs(residual)) / sigma
    outliers = [n for n, r in zip(names, normalised.max(axis=1), strict=True) if r > 5.0]
    return AttitudeFit(boresight, np.array(ids, dtype=np.int64), predicted, sigma, outliers)
