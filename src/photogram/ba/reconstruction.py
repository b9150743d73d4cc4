"""Bundle adjustment of a :class:`~photogram.scene.reconstruction.Reconstruction`."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from photogram.ba.problem import BundleProblem
from photogram.ba.solver import BundleOptions, BundleSummary, bundle_adjust
from photogram.geometry.rigid import Rigid3
from photogram.scene.reconstruction import Reconstruction


def adjust_reconstruction(reconstruction: Reconstruction, options: BundleOptions | None = None,
                          refine_focal: bool = True, refine_principal_point: bool = False,
                          refine_extra: bool = True, fixed_image_ids: Iterable[int] = (),
                          fix_gauge: bool = True, local_image_ids: Iterable[int] | None = None,
                          position_priors=None, focal_priors: dict[int, tuple[float, float]] | None = None,
                          rotation_priors: dict[int, tuple[np.ndarray, np.ndarray]] | None = None) -> BundleSummary:
    """Adjust the registered images, the points and (optionally) the intrinsics, in place.

    Args:
        reconstruction: the model; its poses, points and cameras are updated.
        options: solver options.
        refine_focal, refine_principal_point, refine_extra: which intrinsic groups are optimised.
        fixed_image_ids: images whose pose is held fixed.
        fix_gauge: when no pose is fixed, fix the first registered image and the scale (one
            translation coordinate of the second).
        local_image_ids: a local adjustment (COLMAP's local BA): only these images' poses and the
            points they see are optimised; the other images observing those points take part with
            fixed poses, and the intrinsics are held fixed.
        position_priors: position priors (e.g. GPS; :class:`photogram.geo.PositionPriors`: ``lookup``,
            ``centers``, ``covariances``, optional ``loss``) for a global adjustment: each registered image
            with a prior gets a position prior residual with the priors' covariance and ``priors.loss``
            (default: the options' ``prior_loss``), and the gauge is left to the priors (``fix_gauge`` is
            not used). The model must already be in the priors' frame and the priors must constrain it:
            that is the caller's decision (the mapper's global adjustment checks
            :func:`photogram.georef.priors_apply` and maps the model by
            :func:`photogram.georef.align_to_priors` first, and passes no priors when either fails).
            Not used in a local adjustment.
        focal_priors: camera id -> (focal px, relative σ): a Gaussian prior on that camera's focal
            length (:meth:`BundleProblem.add_focal_prior`) when it is refined.
        rotation_priors: with ``position_priors``: image id -> ((3, 3) prior ``cam_from_world`` rotation,
            (3,) σ in radians about the camera's x, y, z axes): pose priors whose position part says
            nothing (e.g. a drone's XMP attitude, :func:`photogram.attitude.fit_attitudes`), under the
            priors' robust loss.
    """
    if position_priors is not None and local_image_ids is None:
        return _adjust_with_priors(reconstruction, options, position_priors, refine_focal, refine_principal_point,
                                   refine_extra, fixed_image_ids, focal_priors, rotation_priors)
    a = reconstruction.to_arrays()
    if len(a.image_ids) == 0 or len(a.points) == 0:
        raise ValueError("adjust_reconstruction: nothing to adjust (no registered image or no point)")
    if local_image_ids is not None:
        a, fixed_image_ids = _local_subset(a, {int(i) for i in local_image_ids})
        refine_focal = refine_principal_point = refine_extra = False
        fix_gauge = False
    fixed_groups = set()
    if not refine_focal:
        fixed_groups.add("focal")
    if not refine_principal_point:
        fixed_groups.add("principal_point")
    if not refine_extra:
        fixed_groups.add("extra")
    problem = BundleProblem(a.cameras, a.image_camera, a.rotations, a.translations, a.points, a.obs_image,
                            a.obs_point, a.observations, fixed_intrinsics=[set(fixed_groups) for _ in a.cameras])
    _add_focal_priors(problem, a.camera_ids, focal_priors)
    fixed = {int(i) for i in fixed_image_ids}
    for k, image_id in enumerate(a.image_ids):
        if int(image_id) in fixed:
            problem.fixed_pose[k] = True
    if fix_gauge and not fixed:
        problem.fix_gauge()
    summary = bundle_adjust(problem, options)
    write_back(reconstruction, a, problem)
    return summary


def write_back(reconstruction: Reconstruction, arrays, solved) -> None:
    """Copy a solved problem's poses, points and intrinsics (anything with ``rotations``, ``translations``,
    ``points`` and ``cameras`` in the order of ``arrays``, the model's :meth:`Reconstruction.to_arrays`)
    back into ``reconstruction``."""
    for k, image_id in enumerate(arrays.image_ids):
        reconstruction.images[int(image_id)].cam_from_world = Rigid3(solved.rotations[k], solved.translations[k])
    for k, point_id in enumerate(arrays.point3d_ids):
        reconstruction.points3d[int(point_id)].xyz = solved.points[k].copy()
    for camera, adjusted in zip(arrays.cameras, solved.cameras, strict=True):
        camera.params = adjusted.params.copy()


def _add_rotation_priors(problem: BundleProblem, a, rotation_priors) -> None:
    """Pose priors of the images in ``rotation_priors`` (image id -> (R, (3,) σ rad)), all at once: the
    rotation part with those σ, the centre part at the current centre with σ 10⁶ model units (it says
    nothing); the covariance is diagonal, so its square-root information is diag(1/σ)."""
    if not rotation_priors:
        return
    rows = [k for k, i in enumerate(a.image_ids) if int(i) in rotation_priors]
    if not rows:
        return
    rows = np.asarray(rows, dtype=np.int64)
    ids = [int(a.image_ids[k]) for k in rows]
    rotation = np.array([rotation_priors[i][0] for i in ids], dtype=np.float64)
    sigma = np.array([rotation_priors[i][1] for i in ids], dtype=np.float64).reshape(-1, 3)
    centre = -np.einsum("qji,qj->qi", a.rotations[rows], a.translations[rows])  # −Rᵀt
    information = np.zeros((len(rows), 6, 6))
    information[:, [0, 1, 2], [0, 1, 2]] = 1.0 / sigma
    information[:, [3, 4, 5], [3, 4, 5]] = 1e-6
    problem.pose_prior_image = np.concatenate([problem.pose_prior_image, rows]).astype(np.int64)
    problem.pose_prior_rotation = np.concatenate([problem.pose_prior_rotation, rotation])
    problem.pose_prior_center = np.vstack([problem.pose_prior_center, centre])
    problem.pose_prior_sqrt_information = np.concatenate([problem.pose_prior_sqrt_information, information])


def _add_focal_priors(problem: BundleProblem, camera_ids, focal_priors) -> None:
    for k, camera_id in enumerate(camera_ids):
        prior = (focal_priors or {}).get(int(camera_id))
        if prior is not None and "focal" not in problem.fixed_intrinsics[k]:
            problem.add_focal_prior(k, prior[1], focal=prior[0])


def _adjust_with_priors(reconstruction, options, priors, refine_focal, refine_principal_point, refine_extra,
                        fixed_image_ids, focal_priors=None, rotation_priors=None) -> BundleSummary:
    """A global adjustment with position priors on every registered image that has one (see
    :func:`adjust_reconstruction`); the priors fix the gauge."""
    import dataclasses

    from photogram.ba.priors import sqrt_information_batch

    a = reconstruction.to_arrays()
    fixed_groups = {g for g, refine in (("focal", refine_focal), ("principal_point", refine_principal_point),
                                        ("extra", refine_extra)) if not refine}
    problem = BundleProblem(a.cameras, a.image_camera, a.rotations, a.translations, a.points, a.obs_image,
                            a.obs_point, a.observations, fixed_intrinsics=[set(fixed_groups) for _ in a.cameras])
    _add_focal_priors(problem, a.camera_ids, focal_priors)
    index = priors.lookup(a.image_ids)
    has = np.flatnonzero(index >= 0)
    if len(has) == 0:
        raise ValueError("adjust_reconstruction: no registered image has a position prior (the priors would leave "
                         "the gauge free); pass position_priors=None")
    problem.prior_image = has.astype(np.int64)
    problem.prior_center = priors.centers[index[has]].copy()
    problem.prior_sqrt_information = sqrt_information_batch(priors.covariances[index[has]])
    _add_rotation_priors(problem, a, rotation_priors)
    fixed = {int(i) for i in fixed_image_ids}
    problem.fixed_pose[np.isin(a.image_ids, list(fixed))] = True
    loss = getattr(priors, "loss", None)
    options = options or BundleOptions()
    if loss is not None:
        options = dataclasses.replace(options, prior_loss=loss)
    summary = bundle_adjust(problem, options)
    write_back(reconstruction, a, problem)
    return summary


def _local_subset(a, local: set[int]):
    """The arrays restricted to the points seen by the ``local`` images (and all their observations);
    the other images involved are returned as fixed."""
    import dataclasses

    local_index = np.flatnonzero(np.isin(a.image_ids, list(local)))
    points = np.unique(a.obs_point[np.isin(a.obs_image, local_index)])
    obs = np.isin(a.obs_point, points)
    images = np.unique(a.obs_image[obs])
    image_map = np.full(len(a.image_ids), -1, dtype=np.int64)
    image_map[images] = np.arange(len(images))
    point_map = np.full(len(a.points), -1, dtype=np.int64)
    point_map[points] = np.arange(len(points))
    sub = dataclasses.replace(
        a, image_ids=a.image_ids[images], image_camera=a.image_camera[images], rotations=a.rotations[images],
        translations=a.translations[images], point3d_ids=a.point3d_ids[points], points=a.points[points],
        obs_image=image_map[a.obs_image[obs]], obs_point=point_map[a.obs_point[obs]],
        obs_point2d_idx=a.obs_point2d_idx[obs], observations=a.observations[obs])
    fixed = [int(i) for i in sub.image_ids if int(i) not in local]
    return sub, fixed


def observation_errors(reconstruction: Reconstruction) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point3d_ids (M,), image_ids (M,), reprojection errors (M,) px) of every observation."""
    a = reconstruction.to_arrays()
    return a.point3d_ids[a.obs_point], a.image_ids[a.obs_image], reconstruction.reprojection_errors()
