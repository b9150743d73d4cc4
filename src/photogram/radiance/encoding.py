"""Positional encoding γ(p) and the real spherical-harmonic basis of view directions."""

from __future__ import annotations

import math

from photogram.radiance import require_torch

torch = require_torch()

__all__ = ["encoded_size", "positional_encoding", "sh_basis", "sh_size"]


def encoded_size(dims: int, num_frequencies: int, include_input: bool = True) -> int:
    """Length of :func:`positional_encoding` of a ``dims``-vector."""
    return dims * (2 * num_frequencies + (1 if include_input else 0))


def positional_encoding(x: torch.Tensor, num_frequencies: int, include_input: bool = True) -> torch.Tensor:
    """γ(p) = (p, sin 2⁰πp, cos 2⁰πp, …, sin 2^{L−1}πp, cos 2^{L−1}πp) per coordinate
    (Mildenhall et al. 2020, eq. 4), which lets an MLP fit high-frequency detail.

    Args:
        x: (..., D) coordinates (positions in the unit frame [−1, 1], or unit directions).
        num_frequencies: L (10 for positions, 4 for directions in NeRF).
        include_input: prepend p itself (as NeRF's code does).
    Returns:
        (..., D·(2L + 1)) with the input, or (..., 2DL) without; ordered
        [p, sin(2⁰πp), cos(2⁰πp), sin(2¹πp), cos(2¹πp), …], each block D wide.
    """
    if num_frequencies < 0:
        raise ValueError(f"num_frequencies must be >= 0, got {num_frequencies}")
    freqs = (2.0 ** torch.arange(num_frequencies, dtype=x.dtype, device=x.device)) * math.pi  # (L,)
    angles = x[..., None, :] * freqs[:, None]  # (..., L, D)
    enc = torch.stack([torch.sin(angles), torch.cos(angles)], dim=-2)  # (..., L, 2, D)
    enc = enc.reshape(*x.shape[:-1], 2 * num_frequencies * x.shape[-1])
    return torch.cat([x, enc], dim=-1) if include_input else enc


def sh_size(degree: int) -> int:
    """Number of real spherical-harmonic coefficients up to ``degree`` (0..2): (degree + 1)²."""
    if degree not in (0, 1, 2):
        raise ValueError(f"spherical-harmonic degree must be 0, 1 or 2, got {degree}")
    return (degree + 1) ** 2


def sh_basis(directions: torch.Tensor, degree: int) -> torch.Tensor:
    """Real spherical harmonics Y_lm(d) for l <= ``degree`` (the Plenoxels / PlenOctrees basis and constants).

    Args:
        directions: (N, 3) unit vectors.
        degree: 0, 1 or 2.
    Returns:
        (N, (degree + 1)²) basis values; a colour is ``sigmoid(Σ_k coeff_k · Y_k(d))``.
    """
    n = sh_size(degree)
    x, y, z = directions.unbind(-1)
    out = [torch.full_like(x, 0.28209479177387814)]
    if degree >= 1:
        c1 = 0.4886025119029199
        out += [-c1 * y, c1 * z, -c1 * x]
    if degree >= 2:
        out += [1.0925484305920792 * x * y, -1.0925484305920792 * y * z,
                0.31539156525252005 * (2.0 * z * z - x * x - y * y), -1.0925484305920792 * x * z,
                0.5462742152960396 * (x * x - y * y)]
    return torch.stack(out[:n], dim=-1)
