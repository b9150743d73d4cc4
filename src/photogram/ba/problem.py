"""The bundle adjustment problem: parameter blocks, observations, what is held fixed.

Parameter blocks (COLMAP's layout):
* one pose per image, ``cam_from_world`` = (R, t); the local update is R ← exp([δω]ₓ) R, t ← t + δt
  (6 parameters, δω first);
* one 3D point per track (3 parameters);
* one set of intrinsics per camera, shared by every image that uses the camera; each parameter group
  (focal, principal point, extra/distortion) can be held fixed.
Any image pose (or single pose coordinates, for gauge fixing) and any point can be held fixed.
Besides the reprojection residuals (each whitened by its observation's pixel σ, default 1 px), priors
enter as residual kinds: on camera centres (GPS), on whole poses, and on points' positions (ground
control points: :mod:`photogram.ba.control_points`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from photogram.camera import Camera

INTRINSIC_GROUPS = ("focal", "principal_point", "extra")


@dataclass
class BundleProblem:
    """State and structure of a bundle adjustment.

    Attributes:
        cameras: the C cameras (intrinsics); their ``params`` are the initial values.
        image_camera: (I,) int index of each image's camera.
        rotations: (I, 3, 3) ``cam_from_world`` rotations.
        translations: (I, 3) ``cam_from_world`` translations.
        points: (P, 3) world points.
        image_index: (M,) int image of each observation.
        point_index: (M,) int point of each observation.
        observations: (M, 2) observed pixels (COLMAP convention).
        fixed_pose: (I, 6) bool, True where a pose coordinate is held fixed (δω₀₋₂, δt₀₋₂).
        fixed_points: (P,) bool.
        fixed_intrinsics: per camera, the set of groups held fixed (names in INTRINSIC_GROUPS).
        prior_image: (Q,) images with a position prior (see :meth:`add_position_prior`).
        prior_center: (Q, 3) prior camera centres, world units.
        prior_sqrt_information: (Q, 3, 3) L with LᵀL = Σ⁻¹ of each prior's covariance.
        pose_prior_image, pose_prior_rotation (Q', 3, 3), pose_prior_center (Q', 3),
        pose_prior_sqrt_information (Q', 6, 6): full pose priors (see :meth:`add_pose_prior`).
        observation_sigma: (M,) standard deviation of each observation in pixels (its residual is
            divided by it), or None: 1 px for all.
        point_prior_point: (R,) points with a position prior (see :meth:`add_point_priors`).
        point_prior_position: (R, 3) prior positions, world units.
        point_prior_sqrt_information: (R, 3, 3) L with LᵀL = Σ⁻¹ of each point prior's covariance.
        intrinsic_prior_sigma: per camera, None or (n,) standard deviations of a Gaussian prior on
            each of its ``params`` about their initial values (``inf``: no prior on that one), see
            :meth:`add_focal_prior`; only free parameters take part.
    """

    cameras: list[Camera]
    image_camera: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    points: np.ndarray
    image_index: np.ndarray
    point_index: np.ndarray
    observations: np.ndarray
    fixed_pose: np.ndarray = field(default=None)  # type: ignore[assignment]
    fixed_points: np.ndarray = field(default=None)  # type: ignore[assignment]
    fixed_intrinsics: list[set[str]] = field(default=None)  # type: ignore[assignment]
    prior_image: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    prior_center: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    prior_sqrt_information: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    pose_prior_image: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    pose_prior_rotation: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    pose_prior_center: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    pose_prior_sqrt_information: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 6)))
    observation_sigma: np.ndarray | None = None
    point_prior_point: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    point_prior_position: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    point_prior_sqrt_information: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    intrinsic_prior_sigma: list[np.ndarray | None] = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        self.image_camera = np.asarray(self.image_camera, dtype=np.int64).reshape(-1)
        self.rotations = np.array(self.rotations, dtype=np.float64).reshape(-1, 3, 3)
        self.translations = np.array(self.translations, dtype=np.float64).reshape(-1, 3)
        self.points = np.array(self.points, dtype=np.float64).reshape(-1, 3)
        self.image_index = np.asarray(self.image_index, dtype=np.int64).reshape(-1)
        self.point_index = np.asarray(self.point_index, dtype=np.int64).reshape(-1)
        self.observations = np.asarray(self.observations, dtype=np.float64).reshape(-1, 2)
        self.cameras = [c.copy() for c in self.cameras]
        num_images = len(self.rotations)
        if len(self.translations) != num_images or len(self.image_camera) != num_images:
            raise ValueError(f"BundleProblem: {num_images} rotations, {len(self.translations)} translations and "
                             f"{len(self.image_camera)} image cameras must agree")
        m = len(self.observations)
        if len(self.image_index) != m or len(self.point_index) != m:
            raise ValueError(f"BundleProblem: {m} observations but {len(self.image_index)} image and "
                             f"{len(self.point_index)} point indices")
        for name, idx, bound in (("image_index", self.image_index, num_images),
                                 ("point_index", self.point_index, len(self.points)),
                                 ("image_camera", self.image_camera, len(self.cameras))):
            if idx.size and (idx.min() < 0 or idx.max() >= bound):
                raise ValueError(f"BundleProblem: {name} outside [0, {bound})")
        if self.observation_sigma is not None:
            self.observation_sigma = np.asarray(self.observation_sigma, dtype=np.float64).reshape(-1)
            if len(self.observation_sigma) != m or not np.all(self.observation_sigma > 0):
                raise ValueError(f"BundleProblem: observation_sigma needs {m} positive values (pixels)")
        if self.fixed_pose is None:
            self.fixed_pose = np.zeros((num_images, 6), dtype=bool)
        self.fixed_pose = np.asarray(self.fixed_pose, dtype=bool).reshape(num_images, 6)
        if self.fixed_points is None:
            self.fixed_points = np.zeros(len(self.points), dtype=bool)
        self.fixed_points = np.asarray(self.fixed_points, dtype=bool).reshape(len(self.points))
        if self.fixed_intrinsics is None:
            self.fixed_intrinsics = [set() for _ in self.cameras]
        if len(self.fixed_intrinsics) != len(self.cameras):
            raise ValueError("BundleProblem: fixed_intrinsics needs one set per camera")
        for groups in self.fixed_intrinsics:
            unknown = set(groups) - set(INTRINSIC_GROUPS)
            if unknown:
                raise ValueError(f"BundleProblem: unknown intrinsic groups {sorted(unknown)}; use {INTRINSIC_GROUPS}")
        if self.intrinsic_prior_sigma is None:
            self.intrinsic_prior_sigma = [None for _ in self.cameras]
        self.intrinsic_prior_mean = [c.params.copy() for c in self.cameras]  # the priors' means: the initial values

    @property
    def num_images(self) -> int:
        return len(self.rotations)

    @property
    def num_points(self) -> int:
        return len(self.points)

    @property
    def num_observations(self) -> int:
        return len(self.observations)

    def add_position_prior(self, image: int, center: np.ndarray, covariance: np.ndarray) -> None:
        """A prior on the centre of ``image`` (e.g. GPS): mean ``center`` (3,), ``covariance`` (3, 3)."""
        from photogram.ba.priors import sqrt_information

        if not 0 <= image < self.num_images:
            raise ValueError(f"add_position_prior: image {image} outside [0, {self.num_images})")
        center = np.asarray(center, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(center)):
            raise ValueError(f"add_position_prior: non-finite centre {center} for image {image}")
        self.prior_image = np.append(self.prior_image, image).astype(np.int64)
        self.prior_center = np.vstack([self.prior_center, center])
        self.prior_sqrt_information = np.concatenate([self.prior_sqrt_information,
                                                      sqrt_information(covariance)[None]])

    def add_pose_prior(self, image: int, cam_from_world, covariance: np.ndarray) -> None:
        """A prior on the whole pose of ``image``: a :class:`~photogram.geometry.rigid.Rigid3`
        ``cam_from_world`` and a (6, 6) covariance of (rotation error log(R R̄ᵀ) in radians, camera
        centre in world units)."""
        from photogram.ba.priors import sqrt_information

        if not 0 <= image < self.num_images:
            raise ValueError(f"add_pose_prior: image {image} outside [0, {self.num_images})")
        L = sqrt_information(covariance, size=6)
        self.pose_prior_image = np.append(self.pose_prior_image, image).astype(np.int64)
        self.pose_prior_rotation = np.concatenate([self.pose_prior_rotation, cam_from_world.rotation[None]])
        self.pose_prior_center = np.vstack([self.pose_prior_center, cam_from_world.projection_center()])
        self.pose_prior_sqrt_information = np.concatenate([self.pose_prior_sqrt_information, L[None]])

    def add_point_priors(self, points: np.ndarray, positions: np.ndarray, covariances: np.ndarray) -> None:
        """Position priors on points (e.g. surveyed ground control points).

        Args:
            points: (R,) indices of the points.
            positions: (R, 3) prior positions, world units.
            covariances: (R, 3, 3) or (3, 3) covariances of the positions (world units squared).
        """
        from photogram.ba.priors import sqrt_information_batch

        points = np.asarray(points, dtype=np.int64).reshape(-1)
        positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        if len(positions) != len(points):
            raise ValueError(f"add_point_priors: {len(points)} points but {len(positions)} positions")
        if points.size and (points.min() < 0 or points.max() >= self.num_points):
            raise ValueError(f"add_point_priors: point index outside [0, {self.num_points})")
        if not np.all(np.isfinite(positions)):
            raise ValueError("add_point_priors: non-finite prior positions")
        cov = np.broadcast_to(np.asarray(covariances, dtype=np.float64), (len(points), 3, 3))
        self.point_prior_point = np.concatenate([self.point_prior_point, points]).astype(np.int64)
        self.point_prior_position = np.vstack([self.point_prior_position, positions])
        self.point_prior_sqrt_information = np.concatenate([self.point_prior_sqrt_information,
                                                            sqrt_information_batch(np.array(cov))])

    def add_focal_prior(self, camera: int, relative_sigma: float, focal: float | None = None) -> None:
        """A Gaussian prior on camera ``camera``'s focal length(s): mean ``focal`` pixels (default: the
        initial value), standard deviation ``relative_sigma`` × the mean (e.g. 0.02: an EXIF focal
        known to 2 %)."""
        if not 0 <= camera < len(self.cameras):
            raise ValueError(f"add_focal_prior: camera {camera} outside [0, {len(self.cameras)})")
        if not relative_sigma > 0:
            raise ValueError(f"add_focal_prior: relative_sigma must be positive, got {relative_sigma}")
        if focal is not None and not focal > 0:
            raise ValueError(f"add_focal_prior: the focal length must be positive, got {focal}")
        cam = self.cameras[camera]
        sigma = self.intrinsic_prior_sigma[camera]
        sigma = np.full(len(cam.params), np.inf) if sigma is None else np.asarray(sigma, dtype=np.float64).copy()
        index = list(cam.focal_idxs)
        if focal is not None:
            self.intrinsic_prior_mean[camera][index] = focal
        sigma[index] = relative_sigma * np.abs(self.intrinsic_prior_mean[camera][index])
        self.intrinsic_prior_sigma[camera] = sigma

    def free_intrinsic_indices(self, camera: int) -> np.ndarray:
        """Indices into camera ``camera``'s params that are optimised."""
        cam = self.cameras[camera]
        fixed: set[int] = set()
        groups = {"focal": cam.focal_idxs, "principal_point": cam.principal_point_idxs, "extra": cam.extra_idxs}
        for name in self.fixed_intrinsics[camera]:
            fixed.update(groups[name])
        return np.array([i for i in range(len(cam.params)) if i not in fixed], dtype=np.int64)

    def fix_gauge(self, method: str = "pose_and_scale") -> None:
        """Remove the 7-dof gauge freedom of a free network (similarity of the whole scene).

        Args:
            method: "pose_and_scale" fixes the pose of the first image and the largest translation
                coordinate of the second image's centre offset (scale); "two_centers" fixes the first
                image's pose and the second image's translation (all three coordinates).
        """
        if self.num_images < 2:
            self.fixed_pose[:] = True
            return
        self.fixed_pose[0] = True
        if method == "pose_and_scale":
            axis = int(np.argmax(np.abs(self.translations[1])))
            self.fixed_pose[1, 3 + axis] = True
        elif method == "two_centers":
            self.fixed_pose[1, 3:] = True
        else:
            raise ValueError(f"unknown gauge method {method!r}; use 'pose_and_scale' or 'two_centers'")
