"""The sparse reconstruction data model: cameras, images (poses + keypoints), 3D points with tracks.

It mirrors COLMAP's model (``Reconstruction`` of cameras, images and points3D) so that the COLMAP text
and binary formats map one to one, with ids that are positive integers and an image's keypoints
indexed by ``point2D_idx``. Heavy numeric work goes through :meth:`Reconstruction.to_arrays`, which
gives flat arrays (poses, points, observations) for vectorised code and bundle adjustment.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3

INVALID_POINT3D_ID = -1



def rows_by_group(keys: np.ndarray, num_groups: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows grouped by an integer key in [0, num_groups): group k is ``order[bounds[k]:bounds[k + 1]]``
    (rows in their original order within a group). One sort, instead of a mask per group, which costs
    groups x rows (800 images x 200 000 observations per call on a survey)."""
    keys = np.asarray(keys, dtype=np.int64)
    order = np.argsort(keys, kind="stable")
    bounds = np.searchsorted(keys[order], np.arange(num_groups + 1))
    return order, bounds

@dataclass
class Image:
    """One image.

    Attributes:
        image_id: positive id.
        name: file name relative to the image folder.
        camera_id: id of its camera.
        cam_from_world: pose, or None while the image is not registered.
        keypoints: (N, 2) keypoint positions in pixels (COLMAP convention).
        point3d_ids: (N,) int64 id of the 3D point each keypoint observes, INVALID_POINT3D_ID if none.
    """

    image_id: int
    name: str
    camera_id: int
    cam_from_world: Rigid3 | None = None
    keypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    point3d_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __post_init__(self) -> None:
        self.keypoints = np.asarray(self.keypoints, dtype=np.float64).reshape(-1, 2)
        if len(self.point3d_ids) == 0:
            self.point3d_ids = np.full(len(self.keypoints), INVALID_POINT3D_ID, dtype=np.int64)
        elif len(self.point3d_ids) != len(self.keypoints):
            raise ValueError(f"image {self.name}: {len(self.point3d_ids)} point3d_ids for {len(self.keypoints)} "
                             "keypoints")
        self.point3d_ids = np.array(self.point3d_ids, dtype=np.int64, copy=True)

    @property
    def registered(self) -> bool:
        return self.cam_from_world is not None

    @property
    def num_points3d(self) -> int:
        """Keypoints that observe a 3D point."""
        return int(np.count_nonzero(self.point3d_ids != INVALID_POINT3D_ID))


@dataclass
class Point3D:
    """A triangulated point and its track.

    Attributes:
        xyz: (3,) world position.
        color: (3,) uint8 RGB.
        error: mean reprojection error of the track, pixels (−1 when unknown).
        image_ids: (K,) int64 image of each observation.
        point2d_idxs: (K,) int64 keypoint index of each observation in its image.
    """

    xyz: np.ndarray
    color: np.ndarray = field(default_factory=lambda: np.zeros(3, dtype=np.uint8))
    error: float = -1.0
    image_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    point2d_idxs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __post_init__(self) -> None:
        self.xyz = np.asarray(self.xyz, dtype=np.float64).reshape(3)
        self.color = np.asarray(self.color, dtype=np.uint8).reshape(3)
        self.image_ids = np.asarray(self.image_ids, dtype=np.int64).reshape(-1)
        self.point2d_idxs = np.asarray(self.point2d_idxs, dtype=np.int64).reshape(-1)
        if len(self.image_ids) != len(self.point2d_idxs):
            raise ValueError("Point3D: image_ids and point2d_idxs must have the same length")

    @property
    def track_length(self) -> int:
        return len(self.image_ids)


@dataclass
class ReconstructionArrays:
    """Flat arrays of a reconstruction (for vectorised work and bundle adjustment).

    Attributes:
        camera_ids: (C,) ids, in the order of ``cameras``; cameras: the C Camera objects.
        image_ids: (I,) ids of the registered images; image_camera (I,) index into cameras.
        rotations (I, 3, 3), translations (I, 3): cam_from_world.
        point3d_ids: (P,) ids; points (P, 3).
        obs_image (M,), obs_point (M,) indices into the arrays above; obs_point2d_idx (M,) keypoint
        index; observations (M, 2) pixels.
    """

    camera_ids: np.ndarray
    cameras: list[Camera]
    image_ids: np.ndarray
    image_camera: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    point3d_ids: np.ndarray
    points: np.ndarray
    obs_image: np.ndarray
    obs_point: np.ndarray
    obs_point2d_idx: np.ndarray
    observations: np.ndarray


@dataclass
class Reconstruction:
    """Cameras, images and 3D points, keyed by COLMAP-style positive ids."""

    cameras: dict[int, Camera] = field(default_factory=dict)
    images: dict[int, Image] = field(default_factory=dict)
    points3d: dict[int, Point3D] = field(default_factory=dict)
    _next_point3d_id: int = 1

    # ----------------------------------------------------------------------------------- editing
    def add_camera(self, camera: Camera, camera_id: int | None = None) -> int:
        camera_id = camera_id if camera_id is not None else (max(self.cameras, default=0) + 1)
        if camera_id in self.cameras:
            raise ValueError(f"camera id {camera_id} already exists")
        camera.camera_id = camera_id
        self.cameras[camera_id] = camera
        return camera_id

    def add_image(self, image: Image) -> int:
        if image.image_id in self.images:
            raise ValueError(f"image id {image.image_id} already exists")
        if image.camera_id not in self.cameras:
            raise ValueError(f"image {image.name}: unknown camera id {image.camera_id}")
        self.images[image.image_id] = image
        return image.image_id

    def add_point3d(self, xyz: np.ndarray, image_ids: np.ndarray, point2d_idxs: np.ndarray,
                    color: np.ndarray | None = None, point3d_id: int | None = None) -> int:
        """Add a point observed by the given keypoints; links the keypoints to it."""
        pid = point3d_id if point3d_id is not None else self._next_point3d_id
        if pid in self.points3d:
            raise ValueError(f"point3D id {pid} already exists")
        point = Point3D(xyz, np.zeros(3, dtype=np.uint8) if color is None else color, -1.0, image_ids, point2d_idxs)
        # validate the whole track before linking anything
        seen = set()
        for image_id, idx in zip(point.image_ids, point.point2d_idxs, strict=True):
            image = self.images.get(int(image_id))
            if image is None:
                raise ValueError(f"point3D {pid}: unknown image id {int(image_id)}")
            if not 0 <= idx < len(image.keypoints):
                raise ValueError(f"point3D {pid}: keypoint {int(idx)} outside image {image.name} "
                                 f"({len(image.keypoints)} keypoints)")
            if image.point3d_ids[idx] != INVALID_POINT3D_ID or (int(image_id), int(idx)) in seen:
                raise ValueError(f"point3D {pid}: keypoint {int(idx)} of image {image.name} is already linked")
            seen.add((int(image_id), int(idx)))
        self._next_point3d_id = max(self._next_point3d_id, pid + 1)
        for image_id, idx in zip(point.image_ids, point.point2d_idxs, strict=True):
            self.images[int(image_id)].point3d_ids[idx] = pid
        self.points3d[pid] = point
        return pid

    def delete_point3d(self, point3d_id: int) -> None:
        point = self.points3d.pop(point3d_id)
        for image_id, idx in zip(point.image_ids, point.point2d_idxs, strict=True):
            self.images[int(image_id)].point3d_ids[idx] = INVALID_POINT3D_ID

    # ------------------------------------------------------------------------------------ queries
    def registered_image_ids(self) -> list[int]:
        return sorted(i for i, im in self.images.items() if im.registered)

    @property
    def num_observations(self) -> int:
        return int(sum(p.track_length for p in self.points3d.values()))

    def mean_track_length(self) -> float:
        return self.num_observations / len(self.points3d) if self.points3d else 0.0

    def reprojection_errors(self) -> np.ndarray:
        """(M,) pixel reprojection error of every observation (order of :meth:`to_arrays`)."""
        a = self.to_arrays()
        errors = np.empty(len(a.observations))
        p_cam = np.einsum("mij,mj->mi", a.rotations[a.obs_image], a.points[a.obs_point]) + a.translations[a.obs_image]
        obs_camera = a.image_camera[a.obs_image]
        for c, camera in enumerate(a.cameras):
            sel = obs_camera == c
            errors[sel] = np.linalg.norm(camera.img_from_cam(p_cam[sel]) - a.observations[sel], axis=1)
        return errors

    def update_point_errors(self) -> None:
        """Set each point's ``error`` to the mean reprojection error of its track (pixels)."""
        if not self.points3d:
            return
        a = self.to_arrays()
        errors = self.reprojection_errors()
        sums = np.bincount(a.obs_point, weights=np.where(np.isfinite(errors), errors, 0.0), minlength=len(a.points))
        counts = np.bincount(a.obs_point, weights=np.isfinite(errors).astype(float), minlength=len(a.points))
        mean = np.where(counts > 0, sums / np.maximum(counts, 1), -1.0)
        for k, pid in enumerate(a.point3d_ids):
            self.points3d[int(pid)].error = float(mean[k])

    def set_point_colors(self, images: dict[int, np.ndarray]) -> None:
        """Colour each point by the mean RGB of its observations in the given images (BGR or gray
        arrays by image id, full resolution; 16-bit and float images are scaled to 8 bits)."""
        if not self.points3d:
            return
        a = self.to_arrays()
        sums = np.zeros((len(a.points), 3))
        counts = np.zeros(len(a.points))
        order, bounds = rows_by_group(a.obs_image, len(a.image_ids))
        for k, image_id in enumerate(a.image_ids):
            pixels = images.get(int(image_id))
            if pixels is None:
                continue
            sel = order[bounds[k]:bounds[k + 1]]
            img = pixels if pixels.ndim == 3 else np.repeat(pixels[:, :, None], 3, axis=2)
            img = img[:, :, :3]
            if img.dtype != np.uint8:
                f = img.astype(np.float64)
                img = (255.0 * (f - f.min()) / max(f.max() - f.min(), 1e-12)).astype(np.uint8)
            # COLMAP convention: pixel (u, v) covers [u, u + 1): the containing pixel is floor(x)
            col = np.clip(np.floor(a.observations[sel, 0]).astype(int), 0, img.shape[1] - 1)
            row = np.clip(np.floor(a.observations[sel, 1]).astype(int), 0, img.shape[0] - 1)
            np.add.at(sums, a.obs_point[sel], img[row, col, ::-1].astype(np.float64))  # BGR -> RGB
            np.add.at(counts, a.obs_point[sel], 1.0)
        colors = np.round(sums / np.maximum(counts, 1)[:, None]).astype(np.uint8)
        for k, pid in enumerate(a.point3d_ids):
            if counts[k]:
                self.points3d[int(pid)].color = colors[k]

    def mean_reprojection_error(self) -> float:
        errors = self.reprojection_errors()
        errors = errors[np.isfinite(errors)]
        return float(errors.mean()) if errors.size else 0.0

    # ----------------------------------------------------------------------------- flat arrays
    def to_arrays(self) -> ReconstructionArrays:
        """Flat arrays of the registered images, the points and the observations between them."""
        camera_ids = np.array(sorted(self.cameras), dtype=np.int64)
        camera_index = {int(c): k for k, c in enumerate(camera_ids)}
        image_ids = np.array(self.registered_image_ids(), dtype=np.int64)
        images = [self.images[int(i)] for i in image_ids]
        rotations = np.array([im.cam_from_world.rotation for im in images]).reshape(-1, 3, 3)
        translations = np.array([im.cam_from_world.translation for im in images]).reshape(-1, 3)
        point3d_ids = np.array(sorted(self.points3d), dtype=np.int64)
        points = np.array([self.points3d[int(p)].xyz for p in point3d_ids]).reshape(-1, 3)
        lengths = np.array([self.points3d[int(p)].track_length for p in point3d_ids], dtype=np.int64)
        obs_point = np.repeat(np.arange(len(point3d_ids)), lengths)
        track_images = np.concatenate([self.points3d[int(p)].image_ids for p in point3d_ids]) \
            if len(point3d_ids) else np.zeros(0, dtype=np.int64)
        track_idx = np.concatenate([self.points3d[int(p)].point2d_idxs for p in point3d_ids]) \
            if len(point3d_ids) else np.zeros(0, dtype=np.int64)
        obs_image = np.searchsorted(image_ids, track_images)  # image_ids is sorted
        if len(track_images) and (np.any(obs_image >= len(image_ids)) or np.any(image_ids[obs_image] != track_images)):
            raise ValueError("to_arrays: a point is observed by an unregistered image")
        observations = np.empty((len(track_images), 2))
        order, bounds = rows_by_group(obs_image, len(images))
        for k, im in enumerate(images):  # a loop over images, not observations
            sel = order[bounds[k]:bounds[k + 1]]
            observations[sel] = im.keypoints[track_idx[sel]]
        return ReconstructionArrays(camera_ids, [self.cameras[int(c)] for c in camera_ids], image_ids,
                                    np.array([camera_index[im.camera_id] for im in images], dtype=np.int64),
                                    rotations, translations, point3d_ids, points, obs_image, obs_point, track_idx,
                                    observations)
