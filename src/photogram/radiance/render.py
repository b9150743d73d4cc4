"""Volume rendering (Mildenhall et al. 2020 eq. 3, after Max 1995): transmittance, weights, colour,
depth and opacity of rays through a radiance field.

For samples i = 1..K along a ray with densities σᵢ and bin lengths δᵢ::

    αᵢ = 1 − exp(−σᵢ δᵢ),   Tᵢ = exp(−Σ_{j<i} σⱼ δⱼ) = Π_{j<i} (1 − αⱼ),   wᵢ = Tᵢ αᵢ,
    C = Σ wᵢ cᵢ + (1 − Σ wᵢ)·background,   depth = Σ wᵢ tᵢ / Σ wᵢ.

Rays are batched; samples are packed (:class:`~photogram.radiance.sampling.RaySamples`) and the
transmittance is one cumulative sum over a dense (rays, steps) layout, with no Python loop per ray.
Samples behind an opaque surface (T < ``min_transmittance``) are found with a density-only pass and
not evaluated again (early ray termination, as Instant-NGP and nerfacc do).
"""

from __future__ import annotations

from photogram.radiance import require_torch
from photogram.radiance.sampling import OccupancyGrid, RaySamples, stratified_samples

torch = require_torch()

__all__ = ["composite", "render_rays", "transmittance_weights"]


def transmittance_weights(sigma: torch.Tensor, delta: torch.Tensor | float) -> tuple[torch.Tensor, ...]:
    """Transmittance, opacity and weights of samples along rays.

    Args:
        sigma: (B, K) densities σ ≥ 0 (per unit length).
        delta: (B, K) or scalar bin lengths δ (same unit).
    Returns:
        transmittance (B, K) Tᵢ = exp(−Σ_{j<i} σⱼδⱼ) (T₁ = 1), alpha (B, K) αᵢ = 1 − exp(−σᵢδᵢ),
        weights (B, K) wᵢ = Tᵢ αᵢ, and the transmittance past the last sample (B,) exp(−Σ σδ),
        so that Σ wᵢ + T_final = 1.
    """
    tau = sigma * delta
    cum = torch.cumsum(tau, dim=-1)
    transmittance = torch.exp(-(cum - tau))  # exclusive sum
    alpha = 1.0 - torch.exp(-tau)
    return transmittance, alpha, transmittance * alpha, torch.exp(-cum[..., -1])


def composite(samples: RaySamples, sigma: torch.Tensor, values: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Weights of packed samples and the weighted sums of their values per ray.

    Args:
        samples: S packed samples of B rays.
        sigma: (S,) densities; values: (S, V) per-sample values (colour, temperature, ...).
    Returns:
        weights (S,), accumulated values (B, V) Σ wᵢ vᵢ, opacity (B,) Σ wᵢ, depth (B,) Σ wᵢ tᵢ (not
        normalised).
    """
    dense = sigma.new_zeros((samples.num_rays, samples.num_steps))
    dense = dense.index_put((samples.ray, samples.step), sigma)
    _, _, weights, _ = transmittance_weights(dense, samples.delta)
    w = weights[samples.ray, samples.step]
    acc = values.new_zeros((samples.num_rays, values.shape[1])).index_add(0, samples.ray, w[:, None] * values)
    opacity = w.new_zeros(samples.num_rays).index_add(0, samples.ray, w)
    depth = w.new_zeros(samples.num_rays).index_add(0, samples.ray, w * samples.t)
    return w, acc, opacity, depth


def render_rays(field, origins: torch.Tensor, directions: torch.Tensor, background: torch.Tensor,
                occupancy: OccupancyGrid | None, delta: float, near: float = 0.0, jitter: bool = False,
                generator: torch.Generator | None = None, min_transmittance: float = 1e-3,
                min_alpha: float = 1e-4) -> dict:
    """Render a batch of rays through ``field``.

    Args:
        field: a radiance field (``density(x) -> σ`` and ``forward(x, d) -> (σ, rgb, extra)``) in the
            unit frame, with ``lo``/``hi`` box tensors.
        origins, directions: (B, 3) rays, unit frame, unit directions.
        background: (3,) or (B, 3) colour behind the scene.
        occupancy: cells to sample (None: all of the box).
        delta: bin length (unit frame).
        jitter: stratified jitter (training).
        min_transmittance: samples where the light left is below this are skipped (early termination).
        min_alpha: samples less opaque than this are skipped too (they change no pixel visibly).
    Returns:
        dict with "rgb" (B, 3), "opacity" (B,), "depth" (B,) expected distance along the ray of the
        visible surface (unit frame; Σ wᵢtᵢ / Σ wᵢ, 0 where the opacity is 0), "extra" (B, E) or None
        (e.g. temperature, standardised), "num_samples" (int, samples evaluated with colour).
    """
    samples = stratified_samples(origins, directions, field.lo, field.hi, delta, occupancy, near, jitter, generator)
    if len(samples.t) and (min_transmittance > 0 or min_alpha > 0):
        with torch.no_grad():
            sigma0 = field.density(samples.points)
            dense = sigma0.new_zeros((samples.num_rays, samples.num_steps)).index_put(
                (samples.ray, samples.step), sigma0)
            trans, _, _, _ = transmittance_weights(dense, samples.delta)
            alpha0 = 1.0 - torch.exp(-sigma0 * samples.delta)
            keep = (trans[samples.ray, samples.step] > min_transmittance) & (alpha0 > min_alpha)
        samples = samples.select(keep)
    sigma, rgb, extra = field(samples.points, directions[samples.ray])
    values = rgb if extra is None else torch.cat([rgb, extra], dim=-1)
    _, acc, opacity, depth = composite(samples, sigma, values)
    bg = background.expand(len(origins), 3) if background.dim() == 1 else background
    out_rgb = acc[:, :3] + (1.0 - opacity)[:, None] * bg
    depth = torch.where(opacity > 1e-6, depth / opacity.clamp(min=1e-6), torch.zeros_like(depth))
    return {"rgb": out_rgb, "opacity": opacity, "depth": depth,
            "extra": None if extra is None else acc[:, 3:], "num_samples": len(samples.t)}
