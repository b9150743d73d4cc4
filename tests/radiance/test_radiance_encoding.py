"""Positional encoding and the spherical-harmonic basis."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

import torch

from photogram.radiance.encoding import encoded_size, positional_encoding, sh_basis


def test_positional_encoding_values_and_layout() -> None:
    p = torch.tensor([[0.25, -0.5, 1.0]], dtype=torch.float64)
    enc = positional_encoding(p, 3)
    assert enc.shape == (1, encoded_size(3, 3)) == (1, 21)
    np.testing.assert_allclose(enc[0, :3].numpy(), p[0].numpy())
    for k in range(3):
        sin = enc[0, 3 + 6 * k: 6 + 6 * k].numpy()
        cos = enc[0, 6 + 6 * k: 9 + 6 * k].numpy()
        np.testing.assert_allclose(sin, np.sin(2**k * math.pi * p[0].numpy()), atol=1e-12)
        np.testing.assert_allclose(cos, np.cos(2**k * math.pi * p[0].numpy()), atol=1e-12)
    assert float(enc[0, 3]) == math.sin(math.pi / 4)  # sin(2^0 pi 0.25)
    assert positional_encoding(p, 2, include_input=False).shape == (1, 12)


def test_sh_basis_is_orthonormal_on_the_sphere() -> None:
    g = torch.Generator().manual_seed(0)
    d = torch.randn(200_000, 3, generator=g, dtype=torch.float64)
    d = d / d.norm(dim=1, keepdim=True)
    y = sh_basis(d, 2)
    gram = (y.T @ y) * (4 * math.pi / len(d))  # Monte Carlo integral over the sphere
    np.testing.assert_allclose(gram.numpy(), np.eye(9), atol=0.02)
