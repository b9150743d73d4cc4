"""Bundle adjustment on seeded synthetic scenes with known truth."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.ba import BundleOptions, BundleProblem, bundle_adjust
from photogram.ba.residuals import build_layout, linearize
from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3, umeyama
from photogram.geometry.rotation import so3_exp, so3_log
from photogram.robust.losses import RobustLoss
from photogram.scene.synthetic import default_camera, random_multi_view_scene


def _problem(scene, camera: Camera, perturb: float, rng: np.random.Generator) -> BundleProblem:
    rotations = np.stack([so3_exp(rng.normal(scale=perturb * 0.01, size=3)) @ p.rotation
                          for p in scene.cams_from_world])
    translations = np.stack([p.translation + rng.normal(scale=perturb * 0.05, size=3) for p in scene.cams_from_world])
    points = scene.points3d + rng.normal(scale=perturb * 0.05, size=scene.points3d.shape)
    return BundleProblem([camera], np.zeros(len(rotations), dtype=int), rotations, translations, points,
                         scene.image_index, scene.point_index, scene.observations)


@pytest.mark.parametrize("model", ["SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV", "FULL_OPENCV",
                                   "OPENCV_FISHEYE"])
def test_jacobians_match_finite_differences(model: str) -> None:
    rng = np.random.default_rng(0)
    scene = random_multi_view_scene(rng, 3, 20, camera=default_camera(model))
    problem = _problem(scene, scene.camera.copy(), 1.0, rng)
    layout = build_layout(problem)
    base = linearize(problem, layout, problem.rotations, problem.translations, problem.points,
                     [problem.cameras[0].params])
    h = 1e-6
    # pose columns of image 1
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        def at(delta):
            R = problem.rotations.copy()
            t = problem.translations.copy()
            R[1] = so3_exp(delta[:3]) @ R[1]
            t[1] = t[1] + delta[3:]
            return linearize(problem, layout, R, t, problem.points, [problem.cameras[0].params], False).residuals
        numeric = (at(d) - at(-d)) / (2 * h)
        sel = problem.image_index == 1
        assert np.allclose(base.camera_jacobian[sel, :, k], numeric[sel], rtol=1e-5, atol=1e-4)
    # point columns
    for k in range(3):
        P1, P2 = problem.points.copy(), problem.points.copy()
        P1[:, k] += h
        P2[:, k] -= h
        numeric = (linearize(problem, layout, problem.rotations, problem.translations, P1,
                             [problem.cameras[0].params], False).residuals
                   - linearize(problem, layout, problem.rotations, problem.translations, P2,
                               [problem.cameras[0].params], False).residuals) / (2 * h)
        assert np.allclose(base.point_jacobian[:, :, k], numeric, rtol=1e-5, atol=1e-4)
    # intrinsics columns
    params = problem.cameras[0].params
    for j, k in enumerate(layout.free_intrinsics[0]):
        p1, p2 = params.copy(), params.copy()
        step = h * max(1.0, abs(params[k]))
        p1[k] += step
        p2[k] -= step
        numeric = (linearize(problem, layout, problem.rotations, problem.translations, problem.points, [p1],
                             False).residuals
                   - linearize(problem, layout, problem.rotations, problem.translations, problem.points, [p2],
                               False).residuals) / (2 * step)
        assert np.allclose(base.camera_jacobian[:, :, 6 + j], numeric, rtol=1e-5, atol=1e-4)


def test_recovers_truth_to_noise_level() -> None:
    rng = np.random.default_rng(1)
    scene = random_multi_view_scene(rng, 6, 300, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    camera = scene.camera.copy()
    camera.params[0] *= 1.03  # focal 3 % off
    problem = _problem(scene, camera, 1.0, rng)
    problem.fix_gauge()
    summary = bundle_adjust(problem)
    assert summary.final_cost < summary.initial_cost
    rms = np.sqrt(2 * summary.final_cost / problem.num_observations / 2)
    assert rms < 0.6  # pixel noise level (σ = 0.5 per coordinate)
    assert abs(problem.cameras[0].params[0] / scene.camera.params[0] - 1) < 0.005
    # structure matches the truth up to a similarity
    sim = umeyama(problem.points, scene.points3d)
    assert np.median(np.linalg.norm(sim.apply(problem.points) - scene.points3d, axis=1)) < 0.01


def test_fixed_blocks_stay_fixed() -> None:
    rng = np.random.default_rng(2)
    scene = random_multi_view_scene(rng, 5, 200, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem = _problem(scene, scene.camera.copy(), 1.0, rng)
    problem.fixed_pose[0] = True
    problem.fixed_pose[2, 3:] = True
    problem.fixed_points[:10] = True
    problem.fixed_intrinsics[0] = {"focal", "extra"}
    before = (problem.rotations[0].copy(), problem.translations[[0, 2]].copy(), problem.points[:10].copy(),
              problem.cameras[0].params.copy())
    summary = bundle_adjust(problem)
    assert summary.num_successful_steps > 0
    assert np.array_equal(problem.rotations[0], before[0])
    assert np.array_equal(problem.translations[[0, 2]], before[1])
    assert np.array_equal(problem.points[:10], before[2])
    assert np.array_equal(problem.cameras[0].params[[0, 3]], before[3][[0, 3]])
    assert not np.array_equal(problem.cameras[0].params[1:3], before[3][1:3])  # principal point was free


def test_robust_loss_beats_trivial_with_outliers() -> None:
    errors = {}
    for name in ("trivial", "cauchy"):
        rng = np.random.default_rng(3)
        scene = random_multi_view_scene(rng, 6, 300, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
        obs = scene.observations.copy()
        bad = rng.choice(len(obs), len(obs) // 10, replace=False)
        obs[bad] += rng.uniform(-40, 40, size=(len(bad), 2))
        scene.observations = obs
        problem = _problem(scene, scene.camera.copy(), 1.0, rng)
        problem.fix_gauge()
        bundle_adjust(problem, BundleOptions(loss=RobustLoss(name, 1.0)))
        sim = umeyama(problem.points, scene.points3d)
        errors[name] = np.median(np.linalg.norm(sim.apply(problem.points) - scene.points3d, axis=1))
    assert errors["cauchy"] < 0.5 * errors["trivial"]


def test_nan_observations_are_excluded_not_fatal() -> None:
    rng = np.random.default_rng(9)
    scene = random_multi_view_scene(rng, 4, 100, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    scene.observations[[3, 17]] = np.nan
    problem = _problem(scene, scene.camera.copy(), 0.5, rng)
    problem.fix_gauge()
    summary = bundle_adjust(problem)
    assert summary.num_invalid_observations == 2
    assert np.isfinite(summary.final_cost) and summary.final_cost < summary.initial_cost
    assert np.all(np.isfinite(problem.points))


def test_points_behind_camera_are_excluded_not_fatal() -> None:
    rng = np.random.default_rng(4)
    scene = random_multi_view_scene(rng, 4, 100, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem = _problem(scene, scene.camera.copy(), 0.5, rng)
    # move one point behind the first camera
    first = problem.point_index[problem.image_index == 0][0]
    pose = Rigid3(problem.rotations[0], problem.translations[0])
    c = pose.projection_center()
    problem.points[first] = c - 2.0 * (pose.rotation.T @ np.array([0, 0, 1.0]))
    problem.fix_gauge()
    summary = bundle_adjust(problem)
    assert summary.num_invalid_observations >= 1
    assert np.isfinite(summary.final_cost) and summary.final_cost < summary.initial_cost


def test_position_prior_jacobian_finite_differences() -> None:
    from photogram.ba.priors import position_prior_terms, sqrt_information

    rng = np.random.default_rng(5)
    R = so3_exp(rng.normal(size=(3, 3)))
    t = rng.normal(size=(3, 3))
    L = np.stack([sqrt_information(np.diag(rng.uniform(0.1, 2.0, 3))) for _ in range(3)])
    centers = rng.normal(size=(3, 3))
    images = np.array([0, 2, 1])
    _, J = position_prior_terms(R, t, images, centers, L)
    h = 1e-7
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        def at(delta):
            R2 = so3_exp(np.tile(delta[:3], (3, 1))) @ R
            return position_prior_terms(R2, t + delta[3:], images, centers, L, False)[0]
        assert np.allclose(J[:, :, k], (at(d) - at(-d)) / (2 * h), atol=1e-6)


def test_position_priors_georeference_a_free_network() -> None:
    rng = np.random.default_rng(6)
    scene = random_multi_view_scene(rng, 6, 200, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem = _problem(scene, scene.camera.copy(), 1.0, rng)
    true_centers = np.stack([p.projection_center() for p in scene.cams_from_world])
    for i, c in enumerate(true_centers):
        problem.add_position_prior(i, c + rng.normal(scale=0.01, size=3), np.eye(3) * 0.01**2)
    summary = bundle_adjust(problem)  # no gauge fixing: the priors fix it
    centers = np.stack([Rigid3(R, t).projection_center() for R, t in zip(problem.rotations, problem.translations,
                                                                        strict=True)])
    assert summary.final_cost < summary.initial_cost
    assert np.max(np.linalg.norm(centers - true_centers, axis=1)) < 0.05
    # georeferenced without any alignment: the datum (and scale, to 1 %) comes from the 1 cm priors
    assert np.median(np.linalg.norm(problem.points - scene.points3d, axis=1)) < 0.05
    assert abs(umeyama(problem.points, scene.points3d).scale - 1.0) < 0.01
    with pytest.raises(ValueError, match="positive definite"):
        problem.add_position_prior(0, np.zeros(3), -np.eye(3))


@pytest.mark.parametrize("solver", ["iterative_schur", "sparse_schur"])
def test_other_linear_solvers_match_dense(solver: str) -> None:
    results = {}
    for name in ("dense_schur", solver):
        rng = np.random.default_rng(7)
        scene = random_multi_view_scene(rng, 6, 300, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
        problem = _problem(scene, scene.camera.copy(), 1.0, rng)
        problem.fix_gauge()
        problem.add_position_prior(3, scene.cams_from_world[3].projection_center(), np.eye(3))
        summary = bundle_adjust(problem, BundleOptions(linear_solver=name, eta=1e-4, function_tolerance=1e-12,
                                                       max_iterations=200))
        results[name] = (summary.final_cost, problem.points.copy())
    assert np.isclose(results["dense_schur"][0], results[solver][0], rtol=1e-6)
    assert np.median(np.abs(results["dense_schur"][1] - results[solver][1])) < 1e-3


def test_sparse_reduced_camera_system_equals_dense() -> None:
    """The sparse S (pattern from the structure, priors coupling two poses, a fixed point, a zero weight)
    holds exactly the dense kernel's entries, and nothing outside its pattern is non-zero in the dense one."""
    import scipy.sparse

    from photogram.ba.residuals import sorted_by_camera
    from photogram.ba.schur import point_observation_lists, reduced_camera_system
    from photogram.ba.solver import _camera_blocks
    from photogram.ba.sparse_schur import schur_pattern, sparse_reduced_camera_system

    rng = np.random.default_rng(9)
    scene = random_multi_view_scene(rng, 7, 80, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem, _ = sorted_by_camera(_problem(scene, scene.camera.copy(), 1.0, rng))
    problem.fixed_pose[0] = True
    problem.fixed_points[:5] = True
    # images see only some of the points (images 0-2 the first half, 4-6 the second), so S has empty blocks
    half = problem.point_index < problem.num_points // 2
    keep = ((problem.image_index <= 3) & half) | ((problem.image_index >= 3) & ~half)
    problem = BundleProblem(problem.cameras, problem.image_camera, problem.rotations, problem.translations,
                            problem.points, problem.image_index[keep], problem.point_index[keep],
                            problem.observations[keep], fixed_pose=problem.fixed_pose,
                            fixed_points=problem.fixed_points)
    layout = build_layout(problem)
    lin = linearize(problem, layout, problem.rotations, problem.translations, problem.points,
                    [problem.cameras[0].params])
    w = rng.uniform(0.5, 1.0, problem.num_observations)
    w[3] = 0.0
    obs_point = layout.point_index[problem.point_index]
    free = int((layout.point_index >= 0).sum())
    ptr, obs = point_observation_lists(np.where(obs_point >= 0, obs_point, free), free + 1)
    ptr = ptr[:free + 1]
    D = layout.num_camera_params
    U0 = np.zeros((D, D))
    a, b = layout.pose_index[2, :3], layout.pose_index[5, :3]  # a prior that couples two poses
    block = rng.normal(size=(3, 3))
    U0[np.ix_(a, b)] = block
    U0[np.ix_(b, a)] = block.T
    g0 = rng.normal(size=D)
    A = rng.normal(size=(free, 3, 3))  # point-only prior terms (point position priors)
    V0, g_p0 = np.einsum("pki,pkj->pij", A, A), rng.normal(size=(free, 3))
    dense, rhs, Vinv, g_p, g_c = reduced_camera_system(lin.residuals, w, lin.camera_jacobian, layout.obs_index,
                                                       lin.point_jacobian, obs_point, ptr, obs, D, free, 1e-3, 1e-6,
                                                       1e32, U0, g0, V0, g_p0)
    pattern = schur_pattern(layout.obs_index, obs_point, ptr, obs, _camera_blocks(layout)[0],
                            scipy.sparse.csr_matrix(U0))
    S, rhs2, Vinv2, g_p2, g_c2 = sparse_reduced_camera_system(
        lin.residuals, w, lin.camera_jacobian, layout.obs_index, lin.point_jacobian, obs_point, ptr, obs, D, free,
        1e-3, 1e-6, 1e32, scipy.sparse.csr_matrix(U0), g0, pattern, V0, g_p0)
    assert pattern.nnz < D * D  # some blocks are structurally empty
    assert np.allclose(S.toarray(), dense, rtol=1e-10, atol=1e-10 * np.abs(dense).max())
    assert np.allclose(rhs2, rhs) and np.allclose(Vinv2, Vinv) and np.allclose(g_p2, g_p) and np.allclose(g_c2, g_c)


def test_schur_matvec_equals_dense_reduced_system() -> None:
    from photogram.ba.residuals import sorted_by_camera
    from photogram.ba.schur import point_blocks, point_observation_lists, reduced_camera_system, schur_matvec

    rng = np.random.default_rng(8)
    scene = random_multi_view_scene(rng, 4, 60, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem, _ = sorted_by_camera(_problem(scene, scene.camera.copy(), 1.0, rng))
    problem.fixed_pose[0] = True
    layout = build_layout(problem)
    lin = linearize(problem, layout, problem.rotations, problem.translations, problem.points,
                    [problem.cameras[0].params])
    w = rng.uniform(0.5, 1.0, problem.num_observations)
    obs_point = layout.point_index[problem.point_index]
    ptr, obs = point_observation_lists(obs_point, problem.num_points)
    D = layout.num_camera_params
    S, _, Vinv, _, _ = reduced_camera_system(lin.residuals, w, lin.camera_jacobian, layout.obs_index,
                                             lin.point_jacobian, obs_point, ptr, obs, D, problem.num_points, 1e-3,
                                             1e-6, 1e32, np.zeros((D, D)), np.zeros(D),
                                             np.zeros((problem.num_points, 3, 3)), np.zeros((problem.num_points, 3)))
    Vinv2, _, _, damping = point_blocks(lin.residuals, w, lin.camera_jacobian, layout.obs_index, lin.point_jacobian,
                                        obs_point, D, problem.num_points, 1e-3, 1e-6, 1e32, np.zeros(D), np.zeros(D),
                                        np.zeros((problem.num_points, 3, 3)), np.zeros((problem.num_points, 3)))
    assert np.allclose(Vinv, Vinv2)
    x = rng.normal(size=D)
    y = schur_matvec(x, w, lin.camera_jacobian, layout.obs_index, lin.point_jacobian, obs_point, Vinv2, damping)
    assert np.allclose(S @ x, y, rtol=1e-8, atol=1e-8 * np.abs(S).max())


def test_pose_prior_jacobian_finite_differences() -> None:
    from photogram.ba.priors import pose_prior_terms, sqrt_information

    rng = np.random.default_rng(10)
    R = so3_exp(rng.normal(size=(2, 3)))
    t = rng.normal(size=(2, 3))
    prior_R = so3_exp(rng.normal(scale=0.3, size=(2, 3))) @ R
    A = rng.normal(size=(6, 6))
    L = np.stack([sqrt_information(A @ A.T + 6 * np.eye(6), size=6)] * 2)
    images = np.array([1, 0])
    centers = rng.normal(size=(2, 3))
    _, J = pose_prior_terms(R, t, images, prior_R, centers, L)
    h = 1e-7
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        def at(delta):
            return pose_prior_terms(so3_exp(np.tile(delta[:3], (2, 1))) @ R, t + delta[3:], images, prior_R,
                                    centers, L, False)[0]
        assert np.allclose(J[:, :, k], (at(d) - at(-d)) / (2 * h), atol=1e-6)


def test_pose_priors_hold_the_gauge_and_pull_towards_the_prior() -> None:
    rng = np.random.default_rng(11)
    scene = random_multi_view_scene(rng, 5, 200, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem = _problem(scene, scene.camera.copy(), 1.0, rng)
    # tight priors on two whole poses fix rotation, translation and scale of the free network
    for i in (0, 4):
        problem.add_pose_prior(i, scene.cams_from_world[i], np.diag([1e-8] * 3 + [1e-6] * 3))
    summary = bundle_adjust(problem)
    assert summary.final_cost < summary.initial_cost
    for i in (0, 4):
        pose = Rigid3(problem.rotations[i], problem.translations[i])
        assert np.degrees(np.linalg.norm(so3_log(pose.rotation @ scene.cams_from_world[i].rotation.T))) < 0.05
        assert np.linalg.norm(pose.projection_center() - scene.cams_from_world[i].projection_center()) < 0.01
    assert np.median(np.linalg.norm(problem.points - scene.points3d, axis=1)) < 0.02
    with pytest.raises(ValueError, match=r"\(6, 6\)"):
        problem.add_pose_prior(0, scene.cams_from_world[0], np.eye(3))


def test_verbose_logs_one_line_per_iteration_and_summary_has_phases(caplog) -> None:
    import logging

    rng = np.random.default_rng(12)
    scene = random_multi_view_scene(rng, 4, 100, camera=default_camera("SIMPLE_RADIAL"), noise_px=0.5)
    problem = _problem(scene, scene.camera.copy(), 1.0, rng)
    problem.fix_gauge()
    with caplog.at_level(logging.INFO, logger="photogram.ba.solver"):
        summary = bundle_adjust(problem, BundleOptions(verbose=True))
    lines = [r.getMessage() for r in caplog.records if r.name == "photogram.ba.solver"]
    assert len(lines) == len(summary.iterations) > 0
    assert all("cost" in line and "radius" in line for line in lines)
    assert summary.seconds_total >= summary.seconds_linearize + summary.seconds_schur
    assert "iterations" in str(summary) and summary.termination in str(summary)
    # quiet by default
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="photogram.ba.solver"):
        bundle_adjust(_problem(scene, scene.camera.copy(), 1.0, rng))
    assert not [r for r in caplog.records if r.name == "photogram.ba.solver" and r.levelno == logging.INFO]
