"""Where along each ray the field is evaluated: box clipping, stratified samples with jitter, and the
occupancy grid that skips empty space (Müller et al. 2022, Instant-NGP §4; Plenoxels' sparse grid).

Every function works in the unit frame of :class:`~photogram.radiance.rays.SceneBox` (the scene box
inside [−1, 1]³), batched over rays; no per-ray Python loops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from photogram.radiance import require_torch

torch = require_torch()
F = torch.nn.functional

__all__ = ["OccupancyGrid", "RaySamples", "ray_box", "stratified_samples"]


def ray_box(origins: torch.Tensor, directions: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor
            ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Entry and exit distances of rays through an axis-aligned box (the slab method).

    Args:
        origins, directions: (B, 3) rays (directions need not be unit; t is in their units).
        lo, hi: (3,) box corners.
    Returns:
        t_near (B,) clamped at 0 (origins inside the box enter at once), t_far (B,), hit (B,) bool
        (t_far > t_near).
    """
    inv = 1.0 / torch.where(directions.abs() < 1e-12, torch.full_like(directions, 1e-12), directions)
    t0 = (lo - origins) * inv
    t1 = (hi - origins) * inv
    t_near = torch.minimum(t0, t1).amax(dim=-1).clamp(min=0.0)
    t_far = torch.maximum(t0, t1).amin(dim=-1)
    return t_near, t_far, t_far > t_near


@dataclass
class RaySamples:
    """Samples of a batch of rays, packed: only those in occupied space are kept.

    Attributes:
        ray: (S,) long, the ray of each sample; step: (S,) long, its index along the ray.
        t: (S,) distance along the ray (unit frame); points: (S, 3) positions (unit frame).
        num_rays, num_steps: the dense (B, K) layout the samples come from (for the transmittance cumsum).
        delta: the step length δ (unit frame).
    """

    ray: torch.Tensor
    step: torch.Tensor
    t: torch.Tensor
    points: torch.Tensor
    num_rays: int
    num_steps: int
    delta: float

    def select(self, keep: torch.Tensor) -> RaySamples:
        return RaySamples(self.ray[keep], self.step[keep], self.t[keep], self.points[keep], self.num_rays,
                          self.num_steps, self.delta)


def stratified_samples(origins: torch.Tensor, directions: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
                       delta: float, occupancy: OccupancyGrid | None = None, near: float = 0.0,
                       jitter: bool = True, generator: torch.Generator | None = None,
                       max_steps: int = 4096) -> RaySamples:
    """Stratified samples t_k = t_near + (k + u_k)·δ inside the box, u_k ~ U(0, 1) with jitter (the
    stratified sampling of Mildenhall et al. 2020 eq. 2, on bins of fixed length δ) or 0.5 without;
    those in unoccupied cells of ``occupancy`` are dropped.

    Args:
        origins, directions: (B, 3) rays in the unit frame, unit directions.
        lo, hi: (3,) the box (unit frame).
        delta: bin length δ (unit frame; half a voxel is usual).
        occupancy: cells to keep (None: keep all).
        near: minimum distance from the origin.
        jitter: random offsets in each bin (training) or bin centres (rendering).
        max_steps: cap on the bins per ray.
    Returns:
        :class:`RaySamples` (packed, ordered by ray then by distance).
    """
    with torch.no_grad():  # sample distances carry no gradient; the points do, through the rays
        t_near, t_far, hit = ray_box(origins, directions, lo, hi)
    t_near = t_near.clamp(min=near)
    hit = hit & (t_far > t_near)
    length = torch.where(hit, t_far - t_near, torch.zeros_like(t_far))
    num_steps = int(min(max_steps, max(1, math.ceil(float(length.max()) / delta)))) if len(length) else 1
    k = torch.arange(num_steps, dtype=origins.dtype, device=origins.device)
    if jitter:
        u = torch.rand((len(origins), num_steps), generator=generator, dtype=origins.dtype, device=origins.device)
    else:
        u = torch.full((len(origins), num_steps), 0.5, dtype=origins.dtype, device=origins.device)
    t = t_near[:, None] + (k[None] + u) * delta  # (B, K)
    valid = hit[:, None] & (t < t_far[:, None])
    ray, step = valid.nonzero(as_tuple=True)
    ts = t[ray, step]
    points = origins[ray] + ts[:, None] * directions[ray]
    samples = RaySamples(ray, step, ts, points, len(origins), num_steps, float(delta))
    if occupancy is not None:
        samples = samples.select(occupancy.query(points))
    return samples


class OccupancyGrid:
    """A boolean grid of cells over the box: False where the density is known to be (near) zero.

    Two ways to fill it: from a voxel field's own density (exact, :meth:`from_cell_density`) or by
    evaluating any field's density at jittered points of every cell with an exponential moving maximum
    (:meth:`update`, Instant-NGP's occupancy grid), for the MLP.

    Attributes:
        lo, hi: (3,) box (unit frame); cells: (Rx, Ry, Rz) bool; values: (Rx, Ry, Rz) float running
        density estimate (used by :meth:`update`).
    """

    def __init__(self, lo: torch.Tensor, hi: torch.Tensor, resolution: tuple[int, int, int]) -> None:
        self.lo = torch.as_tensor(lo, dtype=torch.float32)
        self.hi = torch.as_tensor(hi, dtype=torch.float32)
        self.resolution = tuple(int(r) for r in resolution)
        self.values = torch.full(self.resolution, 1e3)  # unknown: occupied
        self.cells = torch.ones(self.resolution, dtype=torch.bool)
        self.mask: torch.Tensor | None = None  # cells known to be empty stay so (e.g. outside the visual hull)

    def restrict(self, mask: torch.Tensor) -> float:
        """Keep only the cells of ``mask`` ((Rx, Ry, Rz) bool) from now on; returns the occupied fraction."""
        if tuple(mask.shape) != self.resolution:
            raise ValueError(f"occupancy mask must have shape {self.resolution}, got {tuple(mask.shape)}")
        self.mask = mask.bool()
        self.cells = self.cells & self.mask
        return float(self.cells.float().mean())

    def query(self, points: torch.Tensor) -> torch.Tensor:
        """(S,) bool: is the cell holding each (S, 3) point occupied (False outside the box)."""
        res = torch.tensor(self.resolution, dtype=points.dtype)
        u = (points - self.lo) / (self.hi - self.lo) * res
        inside = ((u >= 0) & (u < res)).all(dim=-1)
        i = u.long().clamp(min=0)
        i = torch.minimum(i, (res - 1).long())
        return inside & self.cells[i[:, 0], i[:, 1], i[:, 2]]

    def cell_centres(self, jitter: bool = False, generator: torch.Generator | None = None) -> torch.Tensor:
        """(Rx·Ry·Rz, 3) cell centres (or uniform random points of each cell), C order."""
        axes = [torch.arange(r, dtype=torch.float32) for r in self.resolution]
        grid = torch.stack(torch.meshgrid(*axes, indexing="ij"), dim=-1).reshape(-1, 3)
        offset = torch.rand(grid.shape, generator=generator) if jitter else 0.5
        res = torch.tensor(self.resolution, dtype=torch.float32)
        return self.lo + (grid + offset) / res * (self.hi - self.lo)

    @torch.no_grad()
    def update(self, density_fn, threshold: float, decay: float = 0.95, chunk: int = 1 << 16,
               generator: torch.Generator | None = None) -> float:
        """Evaluate ``density_fn`` ((S, 3) -> (S,) σ) at one jittered point per cell; the running value
        is max(decay · old, new), a cell is occupied while its value exceeds ``threshold``.

        Returns:
            the fraction of occupied cells.
        """
        pts = self.cell_centres(jitter=True, generator=generator)
        sigma = torch.cat([density_fn(pts[i:i + chunk]) for i in range(0, len(pts), chunk)])
        self.values = torch.maximum(self.values * decay, sigma.reshape(self.resolution))
        self.cells = self.values > threshold
        if self.mask is not None:
            self.cells &= self.mask
        return float(self.cells.float().mean())

    def set_cells(self, cells: torch.Tensor) -> float:
        """Replace the occupancy (a (Rx, Ry, Rz) bool tensor); returns the occupied fraction."""
        if tuple(cells.shape) != self.resolution:
            raise ValueError(f"occupancy cells must have shape {self.resolution}, got {tuple(cells.shape)}")
        self.cells = cells.bool()
        self.values = torch.where(self.cells, 1e3, 0.0)
        return float(self.cells.float().mean())

    def dilated(self, cells: int = 1) -> torch.Tensor:
        """The occupied cells grown by ``cells`` in every direction (a (Rx, Ry, Rz) bool tensor)."""
        k = 2 * cells + 1
        return F.max_pool3d(self.cells[None, None].float(), k, stride=1, padding=cells)[0, 0] > 0

    def occupied_bounds(self, margin_cells: int = 2) -> tuple[torch.Tensor, torch.Tensor] | None:
        """(lo, hi) of the occupied cells grown by ``margin_cells``, clipped to the box; None when empty."""
        idx = self.cells.nonzero()
        if len(idx) == 0:
            return None
        res = torch.tensor(self.resolution, dtype=torch.float32)
        size = (self.hi - self.lo) / res
        lo = self.lo + (idx.amin(0).float() - margin_cells) * size
        hi = self.lo + (idx.amax(0).float() + 1 + margin_cells) * size
        return torch.maximum(lo, self.lo), torch.minimum(hi, self.hi)

    def state_dict(self) -> dict:
        return {"lo": self.lo, "hi": self.hi, "resolution": list(self.resolution), "values": self.values,
                "cells": self.cells, "mask": self.mask}

    @classmethod
    def from_state_dict(cls, state: dict) -> OccupancyGrid:
        grid = cls(state["lo"], state["hi"], tuple(state["resolution"]))
        grid.values = state["values"]
        grid.cells = state["cells"]
        grid.mask = state.get("mask")
        return grid
