"""Radiance fields: the fast voxel grid (default) and the classic NeRF MLP.

Both map unit-frame positions x (N, 3) and unit view directions d (N, 3) to a density σ (N,) per unit
length of the unit frame, a colour (N, 3) in [0, 1] and optional extra channels (N, E) (temperature,
standardised), and expose ``density(x)`` alone for empty-space skipping and early termination.

:class:`VoxelGridField` — density and spherical-harmonic colour coefficients stored at the vertices of
a grid over the scene box and interpolated trilinearly, in the spirit of Plenoxels (Fridovich-Keil et
al., CVPR 2022) with DVGO's post-activation density (Sun et al., CVPR 2022: interpolate, then
softplus). It is trained coarse to fine: :meth:`VoxelGridField.refined` shrinks the box to the
occupied cells and rebuilds the grid finer, keeping only the vertices near occupied space (a sparse
grid: a dense index map points each vertex to a row of the parameter tables; row 0 is "empty").
Lookups are one gather of 8 rows per point and the gradient one scatter-add — the trilinear
interpolation is a weighted ``embedding_bag`` — so it trains on a CPU in minutes where an MLP needs
hours. (Instant-NGP's hash grid, Müller et al. 2022, and TensoRF's factored grid, Chen et al. 2022, are
the GPU-friendly relatives; on the CPU the gather count per point decides, and the plain grid needs
the fewest.)

:class:`NerfMLP` — Mildenhall et al. 2020: positional encodings γ(x) (L = 10) and γ(d) (L = 4), a
ReLU MLP with a skip connection, density from the position only, colour from a further layer fed
with the view direction.
"""

from __future__ import annotations

import math

from photogram.radiance import require_torch
from photogram.radiance.encoding import encoded_size, positional_encoding, sh_basis, sh_size
from photogram.radiance.sampling import OccupancyGrid

torch = require_torch()
F = torch.nn.functional
nn = torch.nn

__all__ = ["NerfMLP", "VoxelGridField", "field_from_state"]

_EMPTY_RAW = -20.0  # raw density of the empty row: softplus(-20 + shift) ≈ 0


def _softplus_inverse(y: torch.Tensor) -> torch.Tensor:
    return torch.where(y > 20, y, torch.log(torch.expm1(y.clamp(min=1e-12))))


class VoxelGridField:
    """Sparse voxel grid of raw density (1 channel) and features (3·(L+1)² SH coefficients + E extra).

    Args:
        lo, hi: (3,) box in the unit frame.
        voxel_size: vertex spacing (unit frame); the resolution per axis follows from the box.
        sh_degree: 0, 1 or 2 (view dependence of the colour).
        extra_channels: E view-independent channels (e.g. 1 for temperature).
        active: (Rx, Ry, Rz) bool of the vertices to store (None: all).
        density_init: initial σ in voxel units (so that empty space starts nearly transparent).
    Attributes:
        lo, hi: (3,) tensors; resolution: vertex counts (Rx, Ry, Rz); index_map (Rx·Ry·Rz,) long, row
        of each vertex (0: empty); table (M, 1 + C) leaf tensor with grad: column 0 the raw density,
        then the features (one table, so one gather and one scatter per point).
    """

    kind = "grid"

    def __init__(self, lo, hi, voxel_size: float, sh_degree: int = 1, extra_channels: int = 0,
                 active: torch.Tensor | None = None, density_init: float = 0.01) -> None:
        self.lo = torch.as_tensor(lo, dtype=torch.float32).clone()
        self.hi = torch.as_tensor(hi, dtype=torch.float32).clone()
        self.voxel_size = float(voxel_size)
        self.sh_degree = int(sh_degree)
        self.num_sh = sh_size(self.sh_degree)
        self.extra_channels = int(extra_channels)
        extent = (self.hi - self.lo).tolist()
        self.resolution = tuple(max(2, math.ceil(e / self.voxel_size - 1e-6) + 1) for e in extent)
        self.hi = self.lo + torch.tensor([(r - 1) * self.voxel_size for r in self.resolution])
        self.shift = float(_softplus_inverse(torch.tensor(density_init)))
        _rx, ry, rz = self.resolution
        self._strides = (ry * rz, rz, 1)
        self._offsets = torch.tensor([a * ry * rz + b * rz + c for a in (0, 1) for b in (0, 1) for c in (0, 1)])
        if active is None:
            active = torch.ones(self.resolution, dtype=torch.bool)
        self._set_active(active.reshape(-1))
        m = int(self.index_map.max()) + 1
        self.table = torch.zeros(m, 1 + self.num_channels)
        self.table[0, 0] = _EMPTY_RAW
        self.table.requires_grad_(True)

    # ------------------------------------------------------------------ layout

    @property
    def num_channels(self) -> int:
        return 3 * self.num_sh + self.extra_channels

    @property
    def num_active(self) -> int:
        return int(self.table.shape[0]) - 1

    def _set_active(self, active_flat: torch.Tensor) -> None:
        index_map = torch.zeros(active_flat.numel(), dtype=torch.long)
        index_map[active_flat] = torch.arange(1, int(active_flat.sum()) + 1)
        self.index_map = index_map

    def parameters(self) -> list[torch.Tensor]:
        return [self.table]

    def param_groups(self, lr: float) -> list[dict]:
        """One Adam group (density and colour coefficients at the same rate, as DVGO)."""
        return [{"params": [self.table], "lr": lr, "name": "grid"}]

    def zero_empty_grad(self) -> None:
        """Row 0 stands for every inactive vertex and is never trained."""
        for p in self.parameters():
            if p.grad is not None:
                p.grad[0] = 0.0

    # ------------------------------------------------------------------ lookups

    def _corners(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Rows (N, 8) of the 8 vertices around each point and their trilinear weights (N, 8)."""
        res = torch.tensor(self.resolution, dtype=x.dtype)
        u = ((x - self.lo) / self.voxel_size).clamp(min=0.0)
        u = torch.minimum(u, res - 1.0)
        i0 = torch.minimum(u.floor(), res - 2.0)
        f = u - i0
        i0 = i0.long()
        base = i0[:, 0] * self._strides[0] + i0[:, 1] * self._strides[1] + i0[:, 2]
        rows = self.index_map[base[:, None] + self._offsets]
        g = 1.0 - f
        wx = torch.stack([g[:, 0], f[:, 0]], dim=1)
        wy = torch.stack([g[:, 1], f[:, 1]], dim=1)
        wz = torch.stack([g[:, 2], f[:, 2]], dim=1)
        w = ((wx[:, :, None] * wy[:, None, :]).reshape(-1, 4)[:, :, None] * wz[:, None, :]).reshape(-1, 8)
        return rows, w

    def _sigma(self, raw: torch.Tensor) -> torch.Tensor:
        """σ per unit length (unit frame) of interpolated raw densities (softplus in voxel units)."""
        return F.softplus(raw + self.shift) / self.voxel_size

    def density(self, x: torch.Tensor) -> torch.Tensor:
        """(N, 3) -> (N,) σ."""
        rows, w = self._corners(x)
        raw = F.embedding_bag(rows, self.table[:, :1], per_sample_weights=w, mode="sum")[:, 0]
        return self._sigma(raw)

    def __call__(self, x: torch.Tensor, d: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """(N, 3) positions, (N, 3) directions -> σ (N,), rgb (N, 3), extra (N, E) or None."""
        rows, w = self._corners(x)
        values = F.embedding_bag(rows, self.table, per_sample_weights=w, mode="sum")
        raw, feat = values[:, 0], values[:, 1:]
        sh = feat[:, : 3 * self.num_sh].reshape(-1, 3, self.num_sh)
        rgb = torch.sigmoid((sh * sh_basis(d, self.sh_degree)[:, None, :]).sum(-1))
        extra = feat[:, 3 * self.num_sh:] if self.extra_channels else None
        return self._sigma(raw), rgb, extra

    # ------------------------------------------------------------------ occupancy, refinement

    def vertex_density(self) -> torch.Tensor:
        """(Rx, Ry, Rz) σ at every vertex (voxel units; ~0 at inactive vertices)."""
        with torch.no_grad():
            raw = self.table[self.index_map, 0]
            return F.softplus(raw + self.shift).reshape(self.resolution)

    def occupancy(self, step_voxels: float, threshold: float = 1e-3) -> OccupancyGrid:
        """The exact occupancy of the grid's cells: a cell is occupied when the opacity of one step
        at the largest density of its 8 vertices exceeds ``threshold`` (trilinear interpolation of
        raw values then a monotone activation never exceeds the vertex maximum)."""
        dens = self.vertex_density()
        cell_max = F.max_pool3d(dens[None, None], 2, stride=1)[0, 0]
        grid = OccupancyGrid(self.lo, self.hi, tuple(r - 1 for r in self.resolution))
        grid.set_cells(1.0 - torch.exp(-cell_max * step_voxels) > threshold)
        return grid

    @torch.no_grad()
    def refined(self, occupancy: OccupancyGrid, voxel_size: float, margin_cells: int = 2,
                dilation: int = 1) -> VoxelGridField:
        """A finer grid over the occupied part of the box, initialised by interpolating this one.

        Args:
            occupancy: this grid's occupancy (see :meth:`occupancy`).
            voxel_size: the new vertex spacing.
            margin_cells: the new box is the occupied cells' box grown by this many (old) cells.
            dilation: vertices within this many old cells of an occupied cell are stored.
        Returns:
            the new field (densities converted so σ per unit length is unchanged).
        """
        bounds = occupancy.occupied_bounds(margin_cells)
        lo, hi = bounds if bounds is not None else (self.lo, self.hi)
        near = OccupancyGrid(occupancy.lo, occupancy.hi, occupancy.resolution)
        near.set_cells(occupancy.dilated(dilation))
        new = VoxelGridField(lo, hi, voxel_size, self.sh_degree, self.extra_channels, active=torch.zeros(1, dtype=bool)
                             .expand(1), density_init=float(F.softplus(torch.tensor(self.shift))))
        # which new vertices lie in (dilated) occupied old cells
        axes = [torch.arange(r, dtype=torch.float32) * new.voxel_size + new.lo[i] for i, r in enumerate(new.resolution)]
        verts = torch.stack(torch.meshgrid(*axes, indexing="ij"), dim=-1).reshape(-1, 3)
        active = near.query(verts)
        new._set_active(active)
        pts = verts[active]
        rows, w = self._corners(pts)
        values = F.embedding_bag(rows, self.table, per_sample_weights=w, mode="sum")
        raw_old, feats = values[:, :1], values[:, 1:]
        # same σ per unit length: softplus(raw' + s) / v' = softplus(raw + s) / v
        sigma_vox = F.softplus(raw_old + self.shift) * (new.voxel_size / self.voxel_size)
        raw_new = _softplus_inverse(sigma_vox) - new.shift
        empty = torch.zeros(1, 1 + self.num_channels)
        empty[0, 0] = _EMPTY_RAW
        new.table = torch.cat([empty, torch.cat([raw_new, feats], dim=1)]).requires_grad_(True)
        return new

    @torch.no_grad()
    def pruned(self, occupancy: OccupancyGrid, dilation: int = 1) -> tuple[VoxelGridField, torch.Tensor]:
        """This grid without the vertices far from occupied cells.

        Returns:
            the new field and the (M',) long rows of the kept rows in the old tables (row 0 first),
            to carry optimiser state across.
        """
        cells = occupancy.dilated(dilation)[None, None].float()
        near = F.max_pool3d(F.pad(cells, (1, 1, 1, 1, 1, 1)), 2, stride=1)[0, 0] > 0  # vertices of those cells
        keep_vertex = near.reshape(-1) & (self.index_map > 0)
        new = VoxelGridField.__new__(VoxelGridField)
        new.__dict__.update({k: v for k, v in self.__dict__.items() if k != "table"})
        kept_rows = torch.cat([torch.zeros(1, dtype=torch.long), self.index_map[keep_vertex]])
        new._set_active(keep_vertex)
        new.table = self.table[kept_rows].clone().requires_grad_(True)
        return new, kept_rows

    def total_variation(self, num: int, generator: torch.Generator | None = None) -> torch.Tensor:
        """Mean squared difference of ``num`` random active vertices to their +x, +y, +z neighbours
        (active ones), density and features: the TV prior of Plenoxels on a random subset."""
        active = (self.index_map > 0).nonzero()[:, 0]
        if len(active) == 0:
            return self.table.sum() * 0.0
        pick = active[torch.randint(len(active), (num,), generator=generator)]
        rows = self.index_map[pick]
        weight = torch.ones(1 + self.num_channels)
        weight[1:] = 0.1
        total = self.table.new_zeros(())
        for stride in self._strides:
            nb = (pick + stride).clamp(max=len(self.index_map) - 1)
            nrows = self.index_map[nb]
            ok = (nrows > 0).float()[:, None]
            total = total + (ok * weight * (self.table[rows] - self.table[nrows]) ** 2).mean()
        return total

    # ------------------------------------------------------------------ state

    def state_dict(self) -> dict:
        return {"kind": self.kind, "lo": self.lo, "hi": self.hi, "voxel_size": self.voxel_size,
                "sh_degree": self.sh_degree, "extra_channels": self.extra_channels, "shift": self.shift,
                "index_map": self.index_map, "table": self.table.detach()}

    @classmethod
    def from_state_dict(cls, state: dict) -> VoxelGridField:
        new = cls(state["lo"], state["hi"], state["voxel_size"], state["sh_degree"], state["extra_channels"],
                  active=torch.zeros(1, dtype=torch.bool))
        new.shift = float(state["shift"])
        new.index_map = state["index_map"]
        new.table = state["table"].clone().requires_grad_(True)
        return new


class NerfMLP(nn.Module):
    """The NeRF MLP (Mildenhall et al. 2020, Fig. 7), in the unit frame.

    Args:
        lo, hi: (3,) box (unit frame); samples are drawn inside it.
        depth: hidden layers before the density head (8 in the paper); width: their width (256);
            the encoded position is fed again at layer ``depth // 2`` (skip connection).
        pos_frequencies, dir_frequencies: L of γ for x and d (10 and 4).
        extra_channels: E view-independent outputs (temperature) from the position features.
    """

    kind = "mlp"

    def __init__(self, lo, hi, depth: int = 8, width: int = 256, pos_frequencies: int = 10,
                 dir_frequencies: int = 4, extra_channels: int = 0) -> None:
        super().__init__()
        self.register_buffer("lo", torch.as_tensor(lo, dtype=torch.float32).clone())
        self.register_buffer("hi", torch.as_tensor(hi, dtype=torch.float32).clone())
        self.config = {"depth": depth, "width": width, "pos_frequencies": pos_frequencies,
                       "dir_frequencies": dir_frequencies, "extra_channels": extra_channels}
        self.pos_frequencies, self.dir_frequencies = pos_frequencies, dir_frequencies
        self.extra_channels = extra_channels
        in_pos = encoded_size(3, pos_frequencies)
        in_dir = encoded_size(3, dir_frequencies)
        self.skip = depth // 2
        layers = []
        for i in range(depth):
            fan_in = in_pos if i == 0 else width + (in_pos if i == self.skip else 0)
            layers.append(nn.Linear(fan_in, width))
        self.layers = nn.ModuleList(layers)
        self.sigma_head = nn.Linear(width, 1)
        self.feature = nn.Linear(width, width)
        self.colour = nn.Sequential(nn.Linear(width + in_dir, width // 2), nn.ReLU(), nn.Linear(width // 2, 3))
        self.extra_head = nn.Linear(width, extra_channels) if extra_channels else None

    def param_groups(self, lr: float) -> list[dict]:
        return [{"params": list(super().parameters()), "lr": lr, "name": "mlp"}]

    def zero_empty_grad(self) -> None:
        pass

    def _trunk(self, x: torch.Tensor) -> torch.Tensor:
        enc = positional_encoding(x, self.pos_frequencies)
        h = enc
        for i, layer in enumerate(self.layers):
            if i == self.skip and i > 0:
                h = torch.cat([h, enc], dim=-1)
            h = F.relu(layer(h))
        return h

    def _sigma(self, h: torch.Tensor) -> torch.Tensor:
        # softplus keeps a gradient where ReLU would die; ×10 puts σ·δ in a useful range at start
        return F.softplus(self.sigma_head(h)[:, 0] - 1.0) * 10.0

    def density(self, x: torch.Tensor) -> torch.Tensor:
        return self._sigma(self._trunk(x))

    def forward(self, x: torch.Tensor, d: torch.Tensor):
        h = self._trunk(x)
        feat = self.feature(h)
        rgb = torch.sigmoid(self.colour(torch.cat([feat, positional_encoding(d, self.dir_frequencies)], dim=-1)))
        extra = self.extra_head(h) if self.extra_head is not None else None
        return self._sigma(h), rgb, extra

    def state_dict_full(self) -> dict:
        return {"kind": self.kind, "config": self.config, "lo": self.lo, "hi": self.hi,
                "weights": self.state_dict()}

    @classmethod
    def from_state_dict_full(cls, state: dict) -> NerfMLP:
        model = cls(state["lo"], state["hi"], **state["config"])
        model.load_state_dict(state["weights"])
        return model


def field_state(field) -> dict:
    """A field's complete state (for checkpoints)."""
    return field.state_dict_full() if isinstance(field, NerfMLP) else field.state_dict()


def field_from_state(state: dict):
    """Rebuild a field saved by :func:`field_state`."""
    if state["kind"] == "grid":
        return VoxelGridField.from_state_dict(state)
    if state["kind"] == "mlp":
        return NerfMLP.from_state_dict_full(state)
    raise ValueError(f"unknown radiance field kind {state['kind']!r}")
