"""Reprojection residuals of a bundle problem and their analytic Jacobians, vectorised per camera.

For an observation x of point X in image i with camera c:  r = π_c(R_i X + t_i) − x  (pixels), with
π_c the camera model of :mod:`photogram.camera`. Jacobians (Hartley & Zisserman §18.1; Triggs et al.
2000 §2): with p = R X + t and the left pose update R ← exp([δω]ₓ) R, t ← t + δt,
    ∂p/∂δω = −[R X]ₓ,   ∂p/∂δt = I,   ∂p/∂X = R,
chained with ∂π/∂p and ∂π/∂params from the camera model.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from numba import njit

from photogram.ba.problem import BundleProblem


@dataclass
class ParameterLayout:
    """Where each optimised camera-side parameter lives in the reduced (Schur) system.

    Attributes:
        num_camera_params: D, the size of the reduced camera system.
        pose_index: (I, 6) global index of each pose coordinate, −1 when fixed.
        intrinsic_index: per camera, (K_c,) global indices of its free intrinsics.
        free_intrinsics: per camera, (K_c,) indices into its params of the free ones.
        max_free_intrinsics: K = max K_c (observations carry 6 + K camera-side columns).
        point_index: (P,) index of each free point, −1 when fixed.
        obs_index: (M, 6 + K) global camera-side index of each Jacobian column, −1 for none.
    """

    num_camera_params: int
    pose_index: np.ndarray
    intrinsic_index: list[np.ndarray]
    free_intrinsics: list[np.ndarray]
    max_free_intrinsics: int
    point_index: np.ndarray
    obs_index: np.ndarray
    camera_slices: list[slice]


def build_layout(problem: BundleProblem) -> ParameterLayout:
    """Number the free camera-side parameters: poses first (image order), then intrinsics.

    The observations must be sorted by camera (:func:`sorted_by_camera`): each camera's observations
    are then one slice, projected by one vectorised call."""
    free_pose = ~problem.fixed_pose
    pose_index = np.full((problem.num_images, 6), -1, dtype=np.int64)
    count = int(free_pose.sum())
    pose_index[free_pose] = np.arange(count)
    intrinsic_index, free_intrinsics = [], []
    for c in range(len(problem.cameras)):
        free = problem.free_intrinsic_indices(c)
        free_intrinsics.append(free)
        intrinsic_index.append(np.arange(count, count + len(free), dtype=np.int64))
        count += len(free)
    max_k = max((len(f) for f in free_intrinsics), default=0)
    point_index = np.full(problem.num_points, -1, dtype=np.int64)
    free_points = ~problem.fixed_points
    point_index[free_points] = np.arange(int(free_points.sum()))
    m = problem.num_observations
    obs_index = np.full((m, 6 + max_k), -1, dtype=np.int64)
    obs_index[:, :6] = pose_index[problem.image_index]
    obs_camera = problem.image_camera[problem.image_index]
    if np.any(np.diff(obs_camera) < 0):
        raise ValueError("build_layout: observations must be sorted by camera (use sorted_by_camera)")
    bounds = np.searchsorted(obs_camera, np.arange(len(problem.cameras) + 1))
    camera_slices = [slice(int(bounds[c]), int(bounds[c + 1])) for c in range(len(problem.cameras))]
    for c, idx in enumerate(intrinsic_index):
        if len(idx):
            obs_index[camera_slices[c], 6:6 + len(idx)] = idx
    return ParameterLayout(count, pose_index, intrinsic_index, free_intrinsics, max_k, point_index, obs_index,
                           camera_slices)


def sorted_by_camera(problem: BundleProblem) -> tuple[BundleProblem, np.ndarray]:
    """The same problem with its observations (and their σ) sorted by camera (stable), and the
    permutation used (sorted[k] = original[order[k]]). Parameter arrays are shared, not copied."""
    order = np.argsort(problem.image_camera[problem.image_index], kind="stable")
    view = copy.copy(problem)
    view.image_index = problem.image_index[order]
    view.point_index = problem.point_index[order]
    view.observations = problem.observations[order]
    if problem.observation_sigma is not None:
        view.observation_sigma = problem.observation_sigma[order]
    return view, order


@njit(cache=True)
def _chain_pose_and_point(J_p: np.ndarray, RX: np.ndarray, R: np.ndarray, valid: np.ndarray, J_cam: np.ndarray,
                          J_pt: np.ndarray) -> None:
    """J_cam[:, :, :3] = −J_p [R X]ₓ, J_cam[:, :, 3:6] = J_p, J_pt = J_p R (zero where invalid)."""
    for m in range(J_p.shape[0]):
        if not valid[m]:
            continue
        x, y, z = RX[m, 0], RX[m, 1], RX[m, 2]
        for r in range(2):
            a, b, c = J_p[m, r, 0], J_p[m, r, 1], J_p[m, r, 2]
            # −(a, b, c) · [RX]ₓ
            J_cam[m, r, 0] = -(b * z - c * y)
            J_cam[m, r, 1] = -(c * x - a * z)
            J_cam[m, r, 2] = -(a * y - b * x)
            J_cam[m, r, 3] = a
            J_cam[m, r, 4] = b
            J_cam[m, r, 5] = c
            for k in range(3):
                J_pt[m, r, k] = a * R[m, 0, k] + b * R[m, 1, k] + c * R[m, 2, k]


@dataclass
class Linearization:
    """Residuals and Jacobians at the current state.

    Attributes:
        residuals: (M, 2) pixels; zero where invalid.
        valid: (M,) bool, False for points behind the camera or non-finite projections.
        camera_jacobian: (M, 2, 6 + K) w.r.t. the pose update and the free intrinsics.
        point_jacobian: (M, 2, 3).
    """

    residuals: np.ndarray
    valid: np.ndarray
    camera_jacobian: np.ndarray | None = None
    point_jacobian: np.ndarray | None = None


def linearize(problem: BundleProblem, layout: ParameterLayout, rotations: np.ndarray, translations: np.ndarray,
              points: np.ndarray, intrinsics: list[np.ndarray], jacobians: bool = True) -> Linearization:
    """Residuals (and Jacobians) of every observation, one vectorised call per camera.

    Args:
        problem: structure (observations, cameras' models).
        layout: from :func:`build_layout`.
        rotations, translations, points: the current state ((I,3,3), (I,3), (P,3)).
        intrinsics: per camera its current (P_c,) params.
        jacobians: also compute the Jacobians.
    """
    img, pt = problem.image_index, problem.point_index
    R = rotations[img]
    RX = np.einsum("mij,mj->mi", R, points[pt])
    p_cam = RX + translations[img]
    m = problem.num_observations
    residuals = np.zeros((m, 2))
    valid = np.zeros(m, dtype=bool)
    K = layout.max_free_intrinsics
    J_cam = np.zeros((m, 2, 6 + K)) if jacobians else None
    J_pt = np.zeros((m, 2, 3)) if jacobians else None
    J_point_cam = np.empty((m, 2, 3)) if jacobians else None
    for c, camera in enumerate(problem.cameras):
        sel = layout.camera_slices[c]
        if sel.stop == sel.start:
            continue
        model = camera.model_class
        if jacobians:
            pix, J_point_cam[sel], J_params = model.img_from_cam_with_jacobian(intrinsics[c], p_cam[sel])
        else:
            pix = model.img_from_cam(intrinsics[c], p_cam[sel])
        observed = problem.observations[sel]
        ok = np.isfinite(pix[:, 0]) & np.isfinite(pix[:, 1]) & np.isfinite(observed[:, 0]) & np.isfinite(observed[:, 1])
        residuals[sel] = pix - observed
        valid[sel] = ok
        free = layout.free_intrinsics[c]
        if jacobians and len(free):
            J_cam[sel, :, 6:6 + len(free)] = J_params[:, :, free]
    residuals[~valid] = 0.0
    if jacobians:
        J_cam[~valid] = 0.0
        _chain_pose_and_point(J_point_cam, RX, R, valid, J_cam, J_pt)
    return Linearization(residuals, valid, J_cam, J_pt)
