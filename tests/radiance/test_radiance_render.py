"""Volume rendering on analytic densities (Mildenhall et al. 2020 eq. 3)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

import torch

from photogram.radiance.render import composite, transmittance_weights
from photogram.radiance.sampling import OccupancyGrid, RaySamples, ray_box, stratified_samples


def test_constant_density_transmittance_is_exponential() -> None:
    sigma, delta, k = 0.7, 0.05, 200
    s = torch.full((3, k), sigma, dtype=torch.float64)
    trans, alpha, weights, final = transmittance_weights(s, delta)
    t = torch.arange(k, dtype=torch.float64) * delta  # distance travelled before sample i
    np.testing.assert_allclose(trans[0].numpy(), np.exp(-sigma * t.numpy()), rtol=1e-12)
    np.testing.assert_allclose(alpha[0].numpy(), 1 - np.exp(-sigma * delta), rtol=1e-12)
    expected = np.exp(-sigma * t.numpy()) * (1 - np.exp(-sigma * delta))
    np.testing.assert_allclose(weights[0].numpy(), expected, rtol=1e-12)
    # the light is either absorbed on the way or passes: sum w + T_final = 1, T_final = exp(-sigma L)
    np.testing.assert_allclose(float(weights[0].sum() + final[0]), 1.0, rtol=1e-12)
    np.testing.assert_allclose(float(final[0]), np.exp(-sigma * k * delta), rtol=1e-12)


def test_opaque_slab_puts_all_weight_at_its_front() -> None:
    k, delta = 100, 0.01
    s = torch.zeros(1, k, dtype=torch.float64)
    s[0, 40:] = 1e4  # an opaque wall from sample 40 on
    _, _, w, final = transmittance_weights(s, delta)
    assert float(w[0, 40]) > 0.999 and float(w[0, :40].sum()) == 0.0
    assert float(final[0]) < 1e-12


def test_packed_composite_matches_dense_sum() -> None:
    g = torch.Generator().manual_seed(0)
    b, k = 5, 30
    sigma = torch.rand(b, k, generator=g, dtype=torch.float64) * 3
    mask = torch.rand(b, k, generator=g) > 0.4
    sigma = sigma * mask
    colour = torch.rand(b, k, 3, generator=g, dtype=torch.float64)
    t = (torch.arange(k, dtype=torch.float64) + 0.5) * 0.1
    ray, step = mask.nonzero(as_tuple=True)
    samples = RaySamples(ray, step, t[step], torch.zeros(len(ray), 3), b, k, 0.1)
    w, acc, opacity, depth = composite(samples, sigma[ray, step], colour[ray, step])
    _, _, weights, _ = transmittance_weights(sigma, 0.1)
    np.testing.assert_allclose(w.numpy(), weights[ray, step].numpy(), rtol=1e-12)
    np.testing.assert_allclose(acc.numpy(), (weights[..., None] * colour).sum(1).numpy(), rtol=1e-10)
    np.testing.assert_allclose(opacity.numpy(), weights.sum(1).numpy(), rtol=1e-10)
    np.testing.assert_allclose(depth.numpy(), (weights * t).sum(1).numpy(), rtol=1e-10)


def test_ray_box_and_stratified_samples() -> None:
    lo, hi = -torch.ones(3), torch.ones(3)
    o = torch.tensor([[-3.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 5.0, 0.0]])
    d = torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    t0, t1, hit = ray_box(o, d, lo, hi)
    assert hit.tolist() == [True, True, False]
    np.testing.assert_allclose(t0[:2].numpy(), [2.0, 0.0])
    np.testing.assert_allclose(t1[:2].numpy(), [4.0, 1.0])
    s = stratified_samples(o, d, lo, hi, 0.1, jitter=True, generator=torch.Generator().manual_seed(1))
    assert (s.ray == 0).sum() == 20 and (s.ray == 1).sum() == 10 and (s.ray == 2).sum() == 0
    assert bool(((s.t >= torch.tensor([2.0, 0.0, 0.0])[s.ray]) & (s.t <= torch.tensor([4.0, 1.0, 0.0])[s.ray])).all())
    # one sample in each bin of length delta (stratified)
    bins = ((s.t[s.ray == 0] - 2.0) / 0.1).floor()
    assert bins.tolist() == list(range(20))


def test_occupancy_grid_drops_samples_in_empty_cells() -> None:
    grid = OccupancyGrid(-torch.ones(3), torch.ones(3), (4, 4, 4))
    cells = torch.zeros(4, 4, 4, dtype=torch.bool)
    cells[2:, :, :] = True  # only x > 0 is occupied
    grid.set_cells(cells)
    o = torch.tensor([[-3.0, 0.1, 0.1]])
    d = torch.tensor([[1.0, 0.0, 0.0]])
    s = stratified_samples(o, d, grid.lo, grid.hi, 0.05, occupancy=grid, jitter=False)
    assert len(s.t) == 20 and bool((s.points[:, 0] > 0).all())
    frac = grid.update(lambda p: (p[:, 0] > 0.5).double() * 10, threshold=1.0, decay=0.0)
    assert frac == 0.25
