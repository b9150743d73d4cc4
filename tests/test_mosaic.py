"""Mosaics: chained and globally adjusted homographies, blending, the seam check, the orthophoto.

Synthetic: a textured plane rendered from a few cameras (photogram.scene.render) with exact ground-truth
homographies; the Oxford graf/boat mosaics against their ground truth are in tests/real/test_oxford_planar.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.geometry.homography import homography_from_plane
from photogram.geometry.rigid import Rigid3
from photogram.mosaic import (
    MosaicOptions,
    PairHomography,
    _adjustment_terms,
    adjust_homographies,
    blend,
    build_mosaic,
    chain_homographies,
    orthophoto,
    overlap_residuals,
    warp_to_canvas,
)
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.render import TexturedPatch, random_texture, render
from photogram.scene.synthetic import look_at
from photogram.sfm.planar import fit_plane, plane_from_world

CAMERA = Camera("PINHOLE", 480, 360, [420.0, 420.0, 240.0, 180.0])


def apply(H: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = x @ H[:, :2].T + H[:, 2]
    return y[:, :2] / y[:, 2:]


def plane_scene(num_views: int = 4, seed: int = 0):
    """A textured wall z = 5 (2 x 2 tiles of 3 m) seen by cameras moving sideways; the true
    reference_from_image homographies (reference: view 0) and the rendered images."""
    rng = np.random.default_rng(seed)
    patches = []
    for i in range(2):
        for j in range(2):
            x0, y0 = -3.0 + 3.0 * i, -3.0 + 3.0 * j
            corners = np.array([[x0, y0, 5.0], [x0 + 3, y0, 5.0], [x0 + 3, y0 + 3, 5.0], [x0, y0 + 3, 5.0]])
            patches.append(TexturedPatch(corners, random_texture(rng, 512, 512)))
    poses = [look_at(np.array([0.5 * k - 0.75, 0.1 * k, 0.2 * np.sin(k)]), np.array([0.3 * k - 0.4, 0.0, 5.0]))
             for k in range(num_views)]
    images = [render(patches, CAMERA, pose, background=(0, 0, 0)) for pose in poses]
    K = CAMERA.calibration_matrix()
    truth = []
    for pose in poses:
        # H_0k for the plane z = 5 in world: in camera-0 coordinates n0ᵀX = d0
        rel = pose * poses[0].inverse()
        n0 = poses[0].rotation @ np.array([0.0, 0.0, 1.0])
        d0 = n0 @ poses[0].apply(np.array([0.0, 0.0, 5.0]))
        H_k_from_0 = homography_from_plane(rel, n0, d0, K, K)
        truth.append(np.linalg.inv(H_k_from_0) / np.linalg.inv(H_k_from_0)[2, 2])
    return images, truth, patches, poses


@pytest.fixture(scope="module")
def scene():
    return plane_scene()


@pytest.fixture(scope="module")
def mosaic(scene):
    images, _, _, _ = scene
    options = MosaicOptions(reference=0, min_inliers=20)
    return build_mosaic(images, options)


def grid_error(H_est: np.ndarray, H_true: np.ndarray) -> float:
    gx, gy = np.meshgrid(np.linspace(0, CAMERA.width, 12), np.linspace(0, CAMERA.height, 9))
    grid = np.c_[gx.ravel(), gy.ravel()]
    return float(np.median(np.linalg.norm(apply(H_est, grid) - apply(H_true, grid), axis=1)))


def test_mosaic_homographies_match_the_truth(scene, mosaic):
    _, truth, _, _ = scene
    assert mosaic.reference == 0 and not mosaic.messages
    errors = [grid_error(np.linalg.inv(H), np.linalg.inv(T)) for H, T in zip(mosaic.homographies, truth, strict=True)]
    print("mosaic grid errors (px):", np.round(errors, 3))
    assert max(errors) < 0.3
    assert mosaic.image.ndim == 3 and mosaic.image.dtype == np.uint8
    assert mosaic.coverage.mean() > 0.5


def test_seam_check_residual_is_at_the_level_of_the_truth_and_sees_a_misregistration(scene, mosaic):
    images, truth, _, _ = scene
    ours = {o.pair: o.median_abs for o in mosaic.overlaps}
    warped, weights, _ = warp_to_canvas(images, truth)
    exact = {o.pair: o.median_abs for o in overlap_residuals(warped, weights)}
    shifted = [truth[0]] + [np.array([[1.0, 0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) @ T for T in truth[1:]]
    warped, weights, _ = warp_to_canvas(images, shifted)
    wrong = {o.pair: o.median_abs for o in overlap_residuals(warped, weights)}
    print("overlap median |ΔI|: ours", ours, "truth", exact, "2 px off", wrong)
    assert set(ours) == set(exact) and len(ours) >= 3
    for pair in ours:
        assert ours[pair] <= 1.1 * exact[pair] + 0.5
        if pair[0] == 0:  # only image 0 stays put in the shifted set
            assert wrong[pair] > 2.0 * exact[pair]


def test_global_adjustment_beats_chaining_on_a_loop():
    """Pairwise homographies with noise around a loop of 5 images: chaining along the tree accumulates
    the noise; the global adjustment uses every pair and lands closer to the truth."""
    rng = np.random.default_rng(1)
    truth = [np.eye(3)]
    for k in range(1, 5):
        H = np.array([[1.0, 0.02 * k, 60.0 * k], [-0.01 * k, 1.0, 15.0 * k], [1e-5 * k, 2e-5, 1.0]])
        truth.append(H)
    pairs = {}
    for a in range(5):
        for b in range(a + 1, 5):
            H_b_from_a = np.linalg.inv(truth[b]) @ truth[a]
            pts = rng.uniform([0, 0], [640, 480], size=(300, 2))
            pb = apply(H_b_from_a, pts)
            inside = np.all((pb > 0) & (pb < [640, 480]), axis=1)
            if inside.sum() < 40:
                continue
            pa = pts[inside] + rng.normal(scale=0.7, size=(inside.sum(), 2))
            pb = pb[inside] + rng.normal(scale=0.7, size=(inside.sum(), 2))
            from photogram.geometry.homography import homography_dlt

            pairs[(a, b)] = PairHomography(homography_dlt(pa, pb), pa, pb, len(pa))
    chained = chain_homographies(5, pairs, 0, min_inliers=30)
    adjusted = adjust_homographies(chained, pairs, 0, min_inliers=30)
    err_chained = [grid_error(np.linalg.inv(c), np.linalg.inv(t)) for c, t in zip(chained, truth, strict=True)]
    err_adjusted = [grid_error(np.linalg.inv(c), np.linalg.inv(t)) for c, t in zip(adjusted, truth, strict=True)]
    print("chained", np.round(err_chained, 3), "adjusted", np.round(err_adjusted, 3))
    assert np.allclose(adjusted[0], np.eye(3))
    assert np.mean(err_adjusted) < np.mean(err_chained)
    assert max(err_adjusted) < 0.4


def test_adjustment_jacobians_match_finite_differences():
    rng = np.random.default_rng(2)
    Hs = np.stack([np.eye(3)] + [np.eye(3) + rng.normal(scale=[[0.05, 0.05, 5], [0.05, 0.05, 5], [1e-4, 1e-4, 0]])
                                 for _ in range(2)])
    pair_index = np.array([[0, 1], [0, 2], [1, 2], [2, 1]])
    xa = rng.uniform(0, 400, (4, 2))
    xb = rng.uniform(0, 400, (4, 2))
    column_of = np.array([-1, 0, 8])
    r0, J = _adjustment_terms(Hs, pair_index, xa, xb, column_of)
    eps = 1e-7
    for col in range(16):
        image, k = (1 if col < 8 else 2), col % 8
        D = np.zeros(9)
        D[k] = eps
        Hp = Hs.copy()
        Hp[image] = Hs[image] @ (np.eye(3) + D.reshape(3, 3))
        rp, _ = _adjustment_terms(Hp, pair_index, xa, xb, column_of)
        np.testing.assert_allclose((rp - r0) / eps, J[:, :, col], rtol=1e-4, atol=1e-5)


def test_blending_methods():
    a = np.full((64, 256, 1), 100.0, dtype=np.float32)
    b = np.full((64, 256, 1), 140.0, dtype=np.float32)
    wa = np.zeros((64, 256), np.float32)
    wb = np.zeros((64, 256), np.float32)
    ramp = np.minimum(np.arange(160) + 1, 160 - np.arange(160)).astype(np.float32)
    wa[:, :160] = ramp[None, :]
    wb[:, 96:] = ramp[None, :]
    for method in ("feather", "multiband", "none"):
        out, coverage = blend([a, b], [wa, wb], method, bands=4)
        assert coverage.all()
        assert abs(out[32, 5, 0] - 100.0) < 0.5 and abs(out[32, 250, 0] - 140.0) < 0.5, method
        profile = out[32, :, 0]
        assert np.all(np.diff(profile) >= -1e-3)  # monotone transition, no ringing
        if method == "none":
            assert np.max(np.diff(profile)) == pytest.approx(40.0)  # a hard seam
        else:
            assert np.max(np.diff(profile)) < 5.0  # a soft one
    # identical images blend to themselves
    out, _ = blend([a, a], [wa, wb], "multiband")
    np.testing.assert_allclose(out, a, atol=0.5)
    with pytest.raises(ValueError, match="blend method"):
        blend([a], [wa], "poisson")


def test_mosaic_bad_input(scene):
    images, _, _, _ = scene
    with pytest.raises(ValueError, match="at least 2"):
        build_mosaic(images[:1])
    noise = [np.random.default_rng(k).integers(0, 255, (120, 160), dtype=np.uint8) for k in range(2)]
    with pytest.raises(ValueError, match="no pair"):
        build_mosaic(noise)
    with pytest.raises(ValueError, match="infinity"):
        warp_to_canvas([images[0]], [np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0.01, -1.0]])])


def test_orthophoto_of_a_reconstructed_plane_matches_the_texture(scene):
    """A 'reconstruction' of the wall (true poses, points on the wall), projected on its fitted plane at
    a chosen GSD: the orthophoto is the wall's texture, resampled (normalised cross-correlation > 0.9)."""
    images, _, patches, poses = scene
    rec = Reconstruction()
    rec.add_camera(CAMERA.copy(), 1)
    for k, pose in enumerate(poses, start=1):
        rec.add_image(Image(k, f"{k}.png", 1, pose, np.zeros((200, 2))))
    rng = np.random.default_rng(0)
    xyz = np.c_[rng.uniform(-2.5, 2.5, (200, 2)), np.full(200, 5.0)]
    for idx, p in enumerate(xyz):
        rec.add_point3d(p, np.array([1], dtype=np.int64), np.array([idx], dtype=np.int64))
    fit = fit_plane(xyz)
    centers = np.stack([p.projection_center() for p in poses])
    T = plane_from_world(fit, xyz, centers)
    gsd = 0.01
    ortho, info = orthophoto(rec, dict(zip(range(1, 5), images, strict=True)), T, gsd=gsd,
                             bounds=(-1.4, 1.4, -1.4, 1.4))
    assert ortho.shape[:2] == (280, 280) and info["gsd"] == gsd
    # expected: the texture of the tile under each orthophoto pixel
    world_from_plane = T.inverse()
    cols, rows = np.meshgrid(np.arange(280) + 0.5, np.arange(280) + 0.5)
    plane_pts = np.stack([-1.4 + cols.ravel() * gsd, 1.4 - rows.ravel() * gsd, np.zeros(cols.size)], axis=1)
    world = world_from_plane.apply(plane_pts)
    expected = np.zeros((world.shape[0], 3))
    for i in range(2):
        for j in range(2):
            x0, y0 = -3.0 + 3.0 * i, -3.0 + 3.0 * j
            sel = (world[:, 0] >= x0) & (world[:, 0] < x0 + 3) & (world[:, 1] >= y0) & (world[:, 1] < y0 + 3)
            u = ((world[sel, 0] - x0) / 3.0 * 512).astype(int).clip(0, 511)
            v = ((world[sel, 1] - y0) / 3.0 * 512).astype(int).clip(0, 511)
            expected[sel] = patches[2 * i + j].texture[v, u]
    got = ortho.reshape(-1, 3).astype(np.float64)
    a, b = got - got.mean(axis=0), expected - expected.mean(axis=0)
    ncc = float(np.sum(a * b) / np.sqrt(np.sum(a * a) * np.sum(b * b)))
    print(f"orthophoto vs texture: NCC {ncc:.3f}")
    assert ncc > 0.9
    with pytest.raises(ValueError, match="no registered image"):
        orthophoto(rec, {}, T, gsd=gsd)
    assert isinstance(T, Rigid3)


def test_mosaic_options_are_checked_when_made():
    assert MosaicOptions(reference=0, bands=1, scale=0.5).bands == 1
    for bad, message in [({"max_error": 0.0}, "max_error must be > 0"),
                         ({"min_inliers": 0}, "min_inliers must be >= 1"),
                         ({"reference": -1}, "reference must be >= 0"), ({"blend": "poisson"}, "blend must be"),
                         ({"bands": 0}, "bands must be >= 1"), ({"scale": -1.0}, "scale must be > 0"),
                         ({"scale": float("nan")}, "scale must be a finite number"),
                         ({"min_inliers": 2.5}, "min_inliers must be an integer"),
                         ({"max_canvas_pixels": 0}, "max_canvas_pixels must be >= 1")]:
        with pytest.raises(ValueError, match=message):
            MosaicOptions(**bad)
