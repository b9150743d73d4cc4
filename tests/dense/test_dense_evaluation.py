"""The dense benchmark's helpers (photogram.dense.evaluation): exact point-to-mesh distances, surface
sampling, ETH3D scores, depth-map lookups and agreement, masked PSNR / SSIM — on cases with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.dense.evaluation import (
    backproject,
    cloud_scores,
    consistent_view_counts,
    depth_lookup,
    distance_to_mesh,
    masked_psnr,
    masked_ssim,
    point_triangle_distances,
    relative_depth_errors,
    sample_surface,
)
from photogram.geometry.rigid import Rigid3


def _grid_plane(n: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """The unit square z = 0, [0, 1]², as 2 n² triangles."""
    u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    vertices = np.column_stack([u.ravel(), v.ravel(), np.zeros(u.size)])
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return vertices, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def test_point_triangle_distances_match_a_dense_sampling_of_each_triangle() -> None:
    rng = np.random.default_rng(0)
    n = 40
    a, b, c = rng.normal(size=(3, n, 3))
    p = 2.0 * rng.normal(size=(n, 3))
    exact = point_triangle_distances(p, a, b, c)
    s, t = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    keep = s + t <= 1
    s, t = s[keep], t[keep]
    samples = a[:, None] + s[None, :, None] * (b - a)[:, None] + t[None, :, None] * (c - a)[:, None]  # (n, S, 3)
    brute = np.linalg.norm(samples - p[:, None], axis=2).min(axis=1)
    assert np.all(exact <= brute + 1e-12)
    assert np.allclose(exact, brute, atol=0.02)


def test_point_triangle_distances_known_cases() -> None:
    a, b, c = np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]])
    cases = {(0.2, 0.2, 0.5): 0.5,             # above the interior: the height
             (-1.0, -1.0, 0.0): np.sqrt(2.0),  # beyond a corner: the corner
             (0.5, -2.0, 0.0): 2.0,            # beside an edge: the edge
             (1.0, 1.0, 0.0): np.sqrt(0.5)}    # beyond the hypotenuse
    for point, expected in cases.items():
        assert point_triangle_distances(np.array([point]), a, b, c)[0] == pytest.approx(expected, abs=1e-12)
    # a degenerate (zero-area) triangle is its segment
    assert point_triangle_distances(np.array([[0.5, 1.0, 0.0]]), a, b, np.array([[0.5, 0.0, 0.0]]))[0] == \
        pytest.approx(1.0)


def test_distance_to_mesh_of_a_tessellated_square() -> None:
    vertices, faces = _grid_plane(20)
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-0.5, 1.5, 2000), rng.uniform(0, 1, 2000), rng.normal(0, 0.05, 2000)])
    outside = np.maximum(np.maximum(-pts[:, 0], pts[:, 0] - 1.0), 0.0)
    expected = np.hypot(outside, pts[:, 2])
    near = outside < 0.05  # within a few faces of the mesh: the nearest face is among the k candidates
    d = distance_to_mesh(pts, vertices, faces, k=8, chunk=300)
    assert np.allclose(d[near], expected[near], atol=1e-12)
    assert np.all(d >= expected - 1e-12)  # never below the truth
    assert np.all(np.isinf(distance_to_mesh(pts[:3], vertices, np.zeros((0, 3), int))))


def test_sample_surface_is_uniform_by_area() -> None:
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0], [2, 0, 1], [5, 0, 1], [2, 2, 1]])
    faces = np.array([[0, 1, 2], [3, 4, 5]])  # areas 1 and 3
    pts, which = sample_surface(vertices, faces, 40000, np.random.default_rng(2))
    assert pts.shape == (40000, 3) and np.mean(which == 1) == pytest.approx(0.75, abs=0.01)
    assert np.allclose(distance_to_mesh(pts, vertices, faces, k=2), 0.0, atol=1e-12)
    first = pts[which == 0]
    assert np.mean(first[:, 0] < 0.5) == pytest.approx(0.75, abs=0.02)  # the share of the triangle's area with x < 1/2
    with pytest.raises(ValueError, match="no area"):
        sample_surface(vertices, np.array([[0, 0, 1]]), 10, np.random.default_rng(0))


def test_cloud_scores_are_the_eth3d_shares() -> None:
    scores = cloud_scores(np.array([0.0, 0.1, 0.3, 1.0]), np.array([0.05, 0.5]), [0.2, 2.0])
    assert scores[0.2] == pytest.approx((0.5, 0.5, 0.5))
    assert scores[2.0] == pytest.approx((1.0, 1.0, 1.0))
    assert cloud_scores(np.array([1.0]), np.array([1.0]), [0.5])[0.5] == (0.0, 0.0, 0.0)


def _plane_views(width: int = 64, height: int = 48) -> tuple[dict, dict, dict]:
    """Two pinhole cameras 0.5 apart along x, looking down +z at the plane z = 5 (true depth 5)."""
    camera = Camera("PINHOLE", width, height, [60.0, 60.0, width / 2, height / 2])
    poses = {1: Rigid3(np.eye(3), np.zeros(3)), 2: Rigid3(np.eye(3), np.array([-0.5, 0.0, 0.0]))}
    depths = {k: np.full((height, width), 5.0, dtype=np.float32) for k in poses}
    return {k: camera for k in poses}, poses, depths


def test_backproject_and_depth_lookup_round_trip() -> None:
    cameras, poses, depths = _plane_views()
    depths[1][:5] = np.nan
    pts, flat = backproject(depths[1], cameras[1], poses[1])
    assert len(pts) == np.isfinite(depths[1]).sum() and np.allclose(pts[:, 2], 5.0)
    found, z = depth_lookup(pts, cameras[1], poses[1], depths[1])
    assert np.allclose(found, 5.0) and np.allclose(z, 5.0)
    assert np.all(flat >= 5 * 64)  # the rows without depth are left out
    found, _ = depth_lookup(np.array([[0.0, 0.0, -1.0], [100.0, 0.0, 5.0]]), cameras[1], poses[1], depths[1])
    assert np.all(np.isnan(found))  # behind the camera, outside the image
    with pytest.raises(ValueError, match="depth map"):
        depth_lookup(pts, cameras[1], poses[1], depths[1][:10])


def test_consistent_view_counts_on_a_plane() -> None:
    cameras, poses, depths = _plane_views()
    counts = consistent_view_counts(depths, cameras, poses, tolerance=0.01)
    # camera 2 stands 0.5 to the right: a point of camera 1's pixel column c lands in column c - 6 of camera 2
    shift = 0.5 * 60.0 / 5.0  # 6 pixels of disparity
    assert np.all(counts[1][:, int(shift):] == 1) and np.all(counts[1][:, :int(shift)] == 0)
    assert np.all(counts[2][:, :64 - int(shift)] == 1)
    depths[2] = depths[2] * 1.05  # 5 % off: no pixel agrees
    depths[1][0, 0] = np.nan
    counts = consistent_view_counts(depths, cameras, poses, tolerance=0.01)
    assert counts[1][0, 0] == -1 and np.all(counts[1].ravel()[1:] == 0) and np.all(counts[2] == 0)


def test_relative_depth_errors() -> None:
    truth = np.array([[1.0, 2.0], [np.nan, 4.0]])
    depth = np.array([[1.1, np.nan], [3.0, 4.0]])
    assert np.allclose(relative_depth_errors(depth, truth), [0.1, 0.0])
    with pytest.raises(ValueError, match="shape"):
        relative_depth_errors(depth[:1], truth)


def test_masked_psnr_counts_only_the_mask() -> None:
    rng = np.random.default_rng(3)
    ref = rng.integers(0, 256, (32, 40, 3)).astype(np.uint8)
    img = ref.copy()
    img[:, 20:] = 0  # wrong outside the mask
    mask = np.zeros((32, 40), bool)
    mask[:, :20] = True
    assert masked_psnr(img, ref, mask) == float("inf")
    noisy = np.clip(ref.astype(int) + 10, 0, 255).astype(np.uint8)
    mse = np.mean(((noisy[mask].astype(float) - ref[mask]) / 255.0) ** 2)
    assert masked_psnr(noisy, ref, mask) == pytest.approx(-10 * np.log10(mse))
    assert np.isnan(masked_psnr(img, ref, np.zeros_like(mask)))
    with pytest.raises(ValueError, match="mask"):
        masked_psnr(img, ref, mask[:10])


def test_masked_ssim_ignores_windows_that_leave_the_mask() -> None:
    rng = np.random.default_rng(4)
    ref = rng.integers(0, 256, (48, 64, 3)).astype(np.uint8)
    img = ref.copy()
    img[:, 40:] = 0
    mask = np.zeros((48, 64), bool)
    mask[:, :40] = True
    assert masked_ssim(img, ref, mask) == pytest.approx(1.0)
    assert masked_ssim(img, ref, np.ones_like(mask)) < 0.8
    assert np.isnan(masked_ssim(img, ref, np.zeros_like(mask)))


def test_masked_ssim_with_a_full_mask_is_the_radiance_ssim() -> None:
    pytest.importorskip("torch")
    from photogram.radiance.metrics import ssim

    rng = np.random.default_rng(5)
    ref = rng.integers(0, 256, (40, 50, 3)).astype(np.uint8)
    img = np.clip(ref.astype(int) + rng.integers(-30, 30, ref.shape), 0, 255).astype(np.uint8)
    expected = ssim(img / 255.0, ref / 255.0)
    assert masked_ssim(img, ref, np.ones((40, 50), bool)) == pytest.approx(expected, abs=1e-6)
    assert masked_ssim(img[..., 0], ref[..., 0], np.ones((40, 50), bool)) == \
        pytest.approx(ssim(img[..., 0] / 255.0, ref[..., 0] / 255.0), abs=1e-6)
