"""Robust rotation averaging (global mapper, step 1): seeded random view graphs with known true
rotations, noisy relative rotations ``R_ij = R_j R_i^T`` and wrong pairs of known identity."""

from __future__ import annotations

import json

import numpy as np
import pytest

from photogram.geometry.rotation import project_to_so3, relative_rotation_error_deg, rotmat_from_quat, so3_exp
from photogram.sfm.rotation_averaging import (
    RotationAveragingOptions,
    RotationAveragingResult,
    average_rotations,
    spanning_tree_rotations,
)


def random_rotations(rng: np.random.Generator, count: int) -> np.ndarray:
    """Uniformly distributed rotations (normalised Gaussian quaternions)."""
    return rotmat_from_quat(rng.normal(size=(count, 4)))


def random_view_graph(rng: np.random.Generator, num_images: int, num_edges: int, first: int = 0) -> np.ndarray:
    """A connected random graph on images first..first+num_images-1: a random tree plus random extra
    edges, no duplicates, each edge in a random orientation. (num_edges, 2) int."""
    perm = rng.permutation(num_images)
    edges = set()
    for k in range(1, num_images):
        a, b = perm[k], perm[rng.integers(k)]
        edges.add((int(min(a, b)), int(max(a, b))))
    while len(edges) < num_edges:
        a, b = rng.choice(num_images, 2, replace=False)
        edges.add((int(min(a, b)), int(max(a, b))))
    pairs = np.array(sorted(edges)) + first
    flip = rng.random(len(pairs)) < 0.5
    pairs[flip] = pairs[flip, ::-1]
    return pairs


def relative_rotations(rotations: np.ndarray, pairs: np.ndarray, rng: np.random.Generator,
                       noise_deg: float = 0.0) -> np.ndarray:
    """R_ij = R_j R_i^T of each edge, times a rotation about a random axis by N(0, noise_deg) degrees."""
    relative = rotations[pairs[:, 1]] @ np.swapaxes(rotations[pairs[:, 0]], 1, 2)
    if noise_deg == 0.0:
        return relative
    axes = rng.normal(size=(len(pairs), 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    return so3_exp(axes * np.radians(rng.normal(0.0, noise_deg, (len(pairs), 1)))) @ relative


def aligned_errors_deg(estimated: np.ndarray, true: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Errors (degrees) of the estimated rotations of the masked images after the best global rotation:
    R_est_i ≈ R_true_i G, G = chordal mean of R_true_i^T R_est_i."""
    G = project_to_so3(np.einsum("nji,njk->ik", true[mask], estimated[mask]))
    return relative_rotation_error_deg(estimated[mask] @ G.T, true[mask])


def scene(seed: int, num_images: int = 50, num_edges: int = 300, noise_deg: float = 1.0):
    rng = np.random.default_rng(seed)
    true = random_rotations(rng, num_images)
    pairs = random_view_graph(rng, num_images, num_edges)
    relative = relative_rotations(true, pairs, rng, noise_deg)
    weights = rng.integers(30, 300, len(pairs)).astype(float)
    return rng, true, pairs, relative, weights


# ------------------------------------------------------------------------------------------ 1. noise
def test_noisy_graph_is_averaged_better_than_the_spanning_tree():
    _, true, pairs, relative, weights = scene(0)
    result = average_rotations(50, pairs, relative, weights)
    assert isinstance(result, RotationAveragingResult)
    assert result.solved.all() and result.converged
    assert result.rotations.shape == (50, 3, 3) and result.residuals_deg.shape == (300,)
    errors = aligned_errors_deg(result.rotations, true, result.solved)
    tree, reached = spanning_tree_rotations(50, pairs, relative, weights)
    tree_errors = aligned_errors_deg(tree, true, reached)
    assert reached.all()
    assert np.median(errors) < 1.0  # measured: 0.17 deg
    assert np.median(errors) < 0.5 * np.median(tree_errors)  # measured: the tree's median is 1.4 deg
    assert errors.max() < 1.5
    # residuals are about the injected 1 degree noise, none is called an outlier
    assert 0.3 < np.median(result.residuals_deg) < 1.5
    assert not result.outliers().any()
    assert np.all((result.weights > 0) & (result.weights <= 1.0))


def test_losses_and_linear_solvers_agree_on_clean_noisy_data():
    _, true, pairs, relative, weights = scene(1)
    reference = average_rotations(50, pairs, relative, weights)
    for loss in ("geman_mcclure", "huber"):
        result = average_rotations(50, pairs, relative, weights, RotationAveragingOptions(loss=loss))
        assert result.converged and np.median(aligned_errors_deg(result.rotations, true, result.solved)) < 1.0
    for solver in ("direct", "cg"):
        result = average_rotations(50, pairs, relative, weights, RotationAveragingOptions(linear_solver=solver))
        assert relative_rotation_error_deg(result.rotations, reference.rotations).max() < 1e-4


# ---------------------------------------------------------------------------------------- 2. outliers
@pytest.mark.parametrize("seed", [2, 3])
def test_outlier_edges_are_flagged_and_do_not_spoil_the_rotations(seed):
    rng, true, pairs, relative, weights = scene(seed)
    bad = np.zeros(len(pairs), dtype=bool)
    bad[rng.choice(len(pairs), len(pairs) // 5, replace=False)] = True  # 20 % random rotations
    relative[bad] = random_rotations(rng, int(bad.sum()))
    result = average_rotations(50, pairs, relative, weights)
    errors = aligned_errors_deg(result.rotations, true, result.solved)
    assert result.solved.all()
    assert np.median(errors) < 1.5  # measured: 0.21 and 0.23 deg
    flagged = result.outliers()
    assert flagged[bad].mean() >= 0.9  # measured: every outlier edge
    assert flagged[~bad].mean() < 0.05  # measured: none of the inlier edges
    # the wrong edges end with (almost) no weight
    assert np.median(result.weights[bad]) < 0.01 * np.median(result.weights[~bad])
    # the spanning tree alone is spoiled by the wrong edges it picks (measured: 81 and 88 deg)
    tree, reached = spanning_tree_rotations(50, pairs, relative, weights)
    assert np.median(aligned_errors_deg(tree, true, reached)) > 3.0 * np.median(errors)
    # a stricter threshold flags more edges; the report and its JSON form say the same
    assert result.outliers(2.0).sum() >= flagged.sum()
    summary = json.loads(json.dumps(result.to_json()))
    assert summary["num_outlier_edges"] == int(flagged.sum())
    assert summary["num_edges"] == summary["num_edges_used"] == len(pairs)
    assert summary["median_residual_deg"] == pytest.approx(np.median(result.residuals_deg))
    assert summary["iterations"] == result.iterations == result.l1_iterations + result.irls_iterations
    lines = result.lines()
    assert f"{int(flagged.sum())} edges above 5 deg" in lines[1]
    assert any(line.startswith("outlier edge ") for line in lines)


# -------------------------------------------------------------------------------------- 3. components
def test_only_the_component_of_the_heaviest_edge_or_of_the_root_is_solved():
    rng = np.random.default_rng(4)
    true = random_rotations(rng, 50)
    pairs_a = random_view_graph(rng, 30, 120)  # images 0..29
    pairs_b = random_view_graph(rng, 20, 70, first=30)  # images 30..49
    pairs = np.concatenate([pairs_a, pairs_b])
    relative = relative_rotations(true, pairs, rng, noise_deg=0.5)
    weights = np.concatenate([rng.integers(30, 300, len(pairs_a)), rng.integers(30, 300, len(pairs_b))]).astype(float)
    weights[len(pairs_a) + 7] = 1000.0  # the heaviest edge lies in component b
    in_b = np.arange(50) >= 30
    edge_in_b = np.arange(len(pairs)) >= len(pairs_a)

    tree, reached = spanning_tree_rotations(50, pairs, relative, weights)
    np.testing.assert_array_equal(reached, in_b)
    assert np.isnan(tree[~in_b]).all() and np.isfinite(tree[in_b]).all()

    result = average_rotations(50, pairs, relative, weights)
    np.testing.assert_array_equal(result.solved, in_b)
    assert result.root >= 30 and np.allclose(result.rotations[result.root], np.eye(3))
    assert np.isnan(result.rotations[~in_b]).all()
    assert np.isnan(result.residuals_deg[~edge_in_b]).all() and np.isfinite(result.residuals_deg[edge_in_b]).all()
    assert (result.weights[~edge_in_b] == 0).all() and not result.outliers()[~edge_in_b].any()
    assert np.median(aligned_errors_deg(result.rotations, true, in_b)) < 1.0
    assert result.to_json()["num_solved"] == 20 and result.to_json()["num_edges_used"] == len(pairs_b)

    # a given root picks its own component
    result_a = average_rotations(50, pairs, relative, weights, root=3)
    np.testing.assert_array_equal(result_a.solved, ~in_b)
    assert result_a.root == 3 and np.allclose(result_a.rotations[3], np.eye(3))
    assert np.median(aligned_errors_deg(result_a.rotations, true, ~in_b)) < 1.0


def test_an_isolated_root_and_a_graph_without_edges_solve_the_root_alone():
    rng = np.random.default_rng(5)
    true = random_rotations(rng, 6)
    pairs = np.array([[0, 1], [1, 2], [2, 0]])
    result = average_rotations(6, pairs, relative_rotations(true, pairs, rng), root=4)
    np.testing.assert_array_equal(result.solved, np.arange(6) == 4)
    assert np.isnan(result.residuals_deg).all() and result.converged and result.iterations == 0
    empty = average_rotations(3, np.zeros((0, 2), dtype=int), np.zeros((0, 3, 3)))
    np.testing.assert_array_equal(empty.solved, [True, False, False])
    assert empty.to_json()["median_residual_deg"] is None


# ------------------------------------------------------------------------------------- 4. noise-free
def test_noise_free_graph_is_recovered_exactly():
    _, true, pairs, relative, weights = scene(6, noise_deg=0.0)
    tree, reached = spanning_tree_rotations(50, pairs, relative, weights)
    assert aligned_errors_deg(tree, true, reached).max() < 1e-6
    for solver in ("direct", "cg"):
        result = average_rotations(50, pairs, relative, weights, RotationAveragingOptions(linear_solver=solver))
        assert result.solved.all() and result.converged
        assert aligned_errors_deg(result.rotations, true, result.solved).max() < 1e-6
        assert np.nanmax(result.residuals_deg) < 1e-6


def test_noise_free_recovery_from_a_perturbed_start_with_reversed_and_duplicate_edges():
    rng, true, pairs, relative, _ = scene(7, noise_deg=0.0)
    # the same pairs once more, reversed (R_ji = R_ij^T): duplicates of consistent edges
    pairs = np.concatenate([pairs, pairs[:40, ::-1]])
    relative = np.concatenate([relative, np.swapaxes(relative[:40], 1, 2)])
    start = true @ so3_exp(rng.normal(0.0, np.radians(10.0), (50, 3)))  # 10 degree errors per axis
    result = average_rotations(50, pairs, relative, initial=start)
    assert result.converged
    assert aligned_errors_deg(result.rotations, true, result.solved).max() < 1e-6
    # the root keeps its starting rotation (the gauge)
    assert relative_rotation_error_deg(result.rotations[result.root], project_to_so3(start[result.root])) < 1e-9


# ------------------------------------------------------------------------------------ 5. validation
def test_bad_input_is_refused_with_a_clear_message():
    rng = np.random.default_rng(8)
    pairs = np.array([[0, 1], [1, 2]])
    relative = relative_rotations(random_rotations(rng, 3), pairs, rng)
    with pytest.raises(ValueError, match=r"pairs must have shape \(E, 2\)"):
        average_rotations(3, np.array([[0, 1, 2]]), relative[:1])
    with pytest.raises(ValueError, match=r"relative must have shape \(2, 3, 3\)"):
        average_rotations(3, pairs, relative[:1])
    with pytest.raises(ValueError, match=r"relative must have shape"):
        spanning_tree_rotations(3, pairs, relative[:, :2], np.ones(2))
    with pytest.raises(ValueError, match=r"weights must have shape \(2,\)"):
        average_rotations(3, pairs, relative, np.ones(3))
    with pytest.raises(ValueError, match="finite and positive"):
        average_rotations(3, pairs, relative, np.array([1.0, 0.0]))
    with pytest.raises(ValueError, match=r"indices in \[0, 2\)"):
        average_rotations(2, pairs, relative)
    with pytest.raises(ValueError, match="self-loop"):
        average_rotations(3, np.array([[0, 1], [2, 2]]), relative)
    with pytest.raises(ValueError, match="integer image indices"):
        average_rotations(3, pairs.astype(float), relative)
    with pytest.raises(ValueError, match=r"relative\[1\] is not a rotation"):
        average_rotations(3, pairs, np.stack([relative[0], 2.0 * relative[1]]))
    with pytest.raises(ValueError, match="NaN or inf"):
        average_rotations(3, pairs, np.stack([relative[0], np.full((3, 3), np.nan)]))
    with pytest.raises(ValueError, match=r"initial must have shape \(3, 3, 3\)"):
        average_rotations(3, pairs, relative, initial=np.eye(3))
    with pytest.raises(ValueError, match=r"root must be an image index in \[0, 3\)"):
        average_rotations(3, pairs, relative, root=3)
    with pytest.raises(ValueError, match="num_images must be at least 1"):
        average_rotations(0, pairs, relative)
    with pytest.raises(ValueError, match="loss must be one of"):
        RotationAveragingOptions(loss="cauchy")
    with pytest.raises(ValueError, match="linear_solver must be one of"):
        RotationAveragingOptions(linear_solver="qr")
    with pytest.raises(ValueError, match="loss_scale_deg must be a positive number"):
        RotationAveragingOptions(loss_scale_deg=0.0)
    with pytest.raises(ValueError, match="irls_iterations must be a non-negative integer"):
        RotationAveragingOptions(irls_iterations=-1)
