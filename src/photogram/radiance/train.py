"""Training and rendering of a radiance field on posed views.

:class:`Trainer` runs Adam (Kingma & Ba 2015) on the photometric loss ‖Ĉ(r) − C(r)‖² of random batches
of rays (Mildenhall et al. 2020 eq. 6), with an exponential learning-rate decay over the run; the run
ends after ``max_steps`` or when the training time reaches ``time_budget_s`` (evaluation and
checkpoint time are not counted), and the schedule follows whichever comes first, so a short budget
still decays fully. For the voxel grid the run is coarse to fine: a coarse grid over the scene box,
then at ``refine_at`` of the run a finer grid over the occupied part (:meth:`VoxelGridField.refined`),
pruned again at ``prune_at``. The occupancy grid is refreshed every ``occupancy_every`` steps.

A checkpoint (``torch.save`` of one dict, written atomically) holds the field, the optimiser state, the
occupancy grid, the step, the training time, the random state and the curve, so a run stopped at any
point resumes where it was (``Trainer.resume``). A progress bar shows the loss and the training PSNR.
"""

from __future__ import annotations

import dataclasses
import io
import logging
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.io.atomic import atomic_write_bytes
from photogram.progress import ProgressBar
from photogram.radiance import require_torch
from photogram.radiance.dataset import View, ViewSet, ray_table, view_rays, visual_hull
from photogram.radiance.fields import NerfMLP, VoxelGridField, field_from_state, field_state
from photogram.radiance.metrics import mse_to_psnr, psnr, ssim
from photogram.radiance.options import BACKGROUNDS, TrainConfig
from photogram.radiance.rays import SceneBox
from photogram.radiance.render import render_rays
from photogram.radiance.sampling import OccupancyGrid

torch = require_torch()
logger = logging.getLogger(__name__)

__all__ = ["CHECKPOINT_VERSION", "RenderedView", "TrainConfig", "Trainer", "background_color", "evaluate_views",
           "load_checkpoint", "render_view"]

CHECKPOINT_VERSION = 1


@dataclass
class RenderedView:
    """A rendered view: rgb (H, W, 3) in [0, 1], depth (H, W) camera z in world units (0 where empty),
    opacity (H, W), extra (H, W, E) in the data's units or None."""

    rgb: np.ndarray
    depth: np.ndarray
    opacity: np.ndarray
    extra: np.ndarray | None = None


def _rotation(omega: torch.Tensor) -> torch.Tensor:
    """(N, 3) rotation vectors -> (N, 3, 3) matrices (Rodrigues)."""
    theta = omega.norm(dim=-1, keepdim=True).clamp(min=1e-12)
    k = omega / theta
    kx, ky, kz = k.unbind(-1)
    zero = torch.zeros_like(kx)
    K = torch.stack([zero, -kz, ky, kz, zero, -kx, -ky, kx, zero], dim=-1).reshape(-1, 3, 3)
    th = theta[..., None]
    return torch.eye(3, dtype=omega.dtype) + torch.sin(th) * K + (1 - torch.cos(th)) * (K @ K)


def apply_pose_delta(origins: torch.Tensor, directions: torch.Tensor, delta: torch.Tensor
                     ) -> tuple[torch.Tensor, torch.Tensor]:
    """Rays of corrected cameras: each camera turned by exp(ω) about its centre and moved by τ
    (unit frame), ``delta`` = (ω, τ) per ray (N, 6)."""
    R = _rotation(delta[:, :3])
    return origins + delta[:, 3:], (R @ directions[:, :, None])[:, :, 0]


def corrected_pose(cam_from_world, delta: torch.Tensor, scale: float):
    """The ``cam_from_world`` of a camera after :func:`apply_pose_delta`'s correction (world units)."""
    from photogram.geometry.rigid import Rigid3

    R = _rotation(delta[None, :3].double())[0].numpy()
    centre = cam_from_world.projection_center() + scale * delta[3:].double().numpy()
    rotation = cam_from_world.rotation @ R.T
    return Rigid3(rotation, -rotation @ centre)


def background_color(name: str) -> torch.Tensor:
    """The (3,) float32 RGB of a named background ("white" or "black")."""
    return torch.tensor(BACKGROUNDS[name], dtype=torch.float32)


@torch.no_grad()
def render_view(field, occupancy: OccupancyGrid | None, view: View, box: SceneBox, background: torch.Tensor,
                delta: float, extra_stats: tuple[float, float] | None = None, chunk: int = 16384) -> RenderedView:
    """Render every pixel of a view's camera (chunks of rays, no gradient)."""
    o, d, z = view_rays(view, box)
    h, w = view.camera.height, view.camera.width
    rgb, depth, opacity, extra = [], [], [], []
    for i in range(0, len(o), chunk):
        out = render_rays(field, o[i:i + chunk], d[i:i + chunk], background, occupancy, delta)
        rgb.append(out["rgb"])
        depth.append(out["depth"])
        opacity.append(out["opacity"])
        if out["extra"] is not None:
            extra.append(out["extra"])
    depth_world = (torch.cat(depth) * z * box.scale).reshape(h, w).numpy()
    ex = None
    if extra:
        ex = torch.cat(extra).reshape(h, w, -1).numpy()
        if extra_stats is not None:
            op = torch.cat(opacity).reshape(h, w, 1).numpy()
            ex = np.where(op > 1e-3, ex / np.maximum(op, 1e-3), 0.0) * extra_stats[1] + extra_stats[0]
    return RenderedView(torch.cat(rgb).clamp(0, 1).reshape(h, w, 3).numpy(), depth_world,
                        torch.cat(opacity).reshape(h, w).numpy(), ex)


def evaluate_views(field, occupancy, views: ViewSet, background: torch.Tensor, delta: float,
                   extra_stats: tuple[float, float] | None = None) -> dict:
    """PSNR and SSIM of every view against its image over ``background``.

    Returns:
        {"psnr": mean over views, "ssim": mean, "per_view": {name: {"psnr", "ssim"}}, "renders": {name:
        RenderedView}}.
    """
    per_view, renders = {}, {}
    bg = background.numpy()
    for v in views.views:
        r = render_view(field, occupancy, v, views.box, background, delta, extra_stats)
        ref = v.rgb(bg)
        per_view[v.name] = {"psnr": psnr(r.rgb, ref), "ssim": ssim(r.rgb, ref)}
        renders[v.name] = r
    return {"psnr": float(np.mean([p["psnr"] for p in per_view.values()])),
            "ssim": float(np.mean([p["ssim"] for p in per_view.values()])), "per_view": per_view, "renders": renders}


def load_checkpoint(path: str | os.PathLike) -> dict:
    """A checkpoint written by :class:`Trainer` (a dict; see :meth:`Trainer.checkpoint`).

    Raises:
        FileNotFoundError, ValueError (not a photogram radiance checkpoint, or another version).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: checkpoint does not exist")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # torch raises many types for a bad file
        raise ValueError(f"{path}: not a readable checkpoint: {exc}") from exc
    if not isinstance(state, dict) or state.get("format") != "photogram-radiance":
        raise ValueError(f"{path}: not a photogram radiance checkpoint")
    if state.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"{path}: checkpoint version {state.get('version')}, this photogram reads "
                         f"{CHECKPOINT_VERSION}")
    return state


@dataclass
class TrainResult:
    """What a run reached: steps, training seconds, the curve (training seconds, PSNR on the held-out
    views, SSIM), the last training-batch PSNR."""

    steps: int
    train_seconds: float
    curve: list[tuple[float, float, float]] = field(default_factory=list)
    train_psnr: float = float("nan")


class Trainer:
    """Fits a radiance field to a :class:`ViewSet`.

    Args:
        views: training views (their box is the scene box).
        config: :class:`TrainConfig`.
        eval_views: held-out views for the curve (optional).
    """

    def __init__(self, views: ViewSet, config: TrainConfig | None = None, eval_views: ViewSet | None = None) -> None:
        self.config = config or TrainConfig()
        self.views = views
        self.eval_views = eval_views
        self.box = views.box
        torch.set_num_threads(max(1, int(self.config.threads)))
        self.generator = torch.Generator().manual_seed(int(self.config.seed))
        self.rays = ray_table(views)
        if len(self.rays["origins"]) == 0:
            raise ValueError(f"{views.source}: no training rays (no views, or none with valid pixels)")
        temp = self.rays.get("temperature")
        self.extra_stats = None
        if temp is not None:
            mean, std = float(temp.mean()), float(temp.std())
            self.extra_stats = (mean, std if std > 0 else 1.0)
        self.step = 0
        self.train_seconds = 0.0
        self.curve: list[tuple[float, float, float]] = []
        self.phase = "coarse"
        self.field = self._new_field()
        self.occupancy: OccupancyGrid | None = None
        self.hull_fraction: float | None = None
        if self.config.carve:
            self._carve()
        self.optimizer = self._new_optimizer()
        self.pose_delta = torch.zeros(len(views.views), 6, requires_grad=True)
        self.pose_optimizer = torch.optim.Adam([self.pose_delta], lr=self.config.pose_lr)
        self._last_psnr = float("nan")
        self.last_samples = 0
        self.meta: dict = {}  # saved with the checkpoint (e.g. the training image size)

    # ------------------------------------------------------------------ construction

    def _new_field(self):
        cfg = self.config
        lo, hi = (torch.tensor(b, dtype=torch.float32) for b in self.box.unit_bounds())
        extra = 1 if self.extra_stats is not None else 0
        if cfg.model == "grid":
            voxel = float((hi - lo).max()) / (cfg.coarse_resolution - 1)
            return VoxelGridField(lo, hi, voxel, cfg.sh_degree, extra)
        torch.manual_seed(cfg.seed)
        return NerfMLP(lo, hi, cfg.mlp_depth, cfg.mlp_width, extra_channels=extra)

    def _carve(self) -> None:
        """Start from the visual hull of the views with alpha: the grid stores only the vertices of
        hull cells, the MLP's occupancy grid never opens cells outside it."""
        if isinstance(self.field, VoxelGridField):
            cells = tuple(r - 1 for r in self.field.resolution)
        else:
            cells = (32, 32, 32)
        hull = visual_hull(self.views, self.field.lo.numpy(), self.field.hi.numpy(), cells)
        if hull is None:
            return
        hull_t = torch.from_numpy(hull)
        self.hull_fraction = float(hull.mean())
        if isinstance(self.field, VoxelGridField):
            occ = OccupancyGrid(self.field.lo, self.field.hi, cells)
            occ.set_cells(hull_t)
            self.field, _ = self.field.pruned(occ, dilation=1)
        else:
            self.occupancy = OccupancyGrid(self.field.lo, self.field.hi, cells)
            self.occupancy.restrict(hull_t)
        logger.info("radiance: visual hull keeps %.1f %% of the box", 100 * self.hull_fraction)

    def _new_optimizer(self):
        eps = 1e-15 if self.config.model == "grid" else 1e-8
        return torch.optim.Adam(self.field.param_groups(self.config.learning_rate), betas=(0.9, 0.99), eps=eps,
                                fused=True)

    @property
    def delta(self) -> float:
        """Sample spacing along rays (unit frame)."""
        if isinstance(self.field, VoxelGridField):
            return self.config.step_voxels * self.field.voxel_size
        return float((self.field.hi - self.field.lo).max()) / self.config.mlp_samples

    # ------------------------------------------------------------------ schedule

    def progress(self) -> float:
        """Fraction of the run done: by steps or by training time, whichever is further."""
        p = self.step / self.config.max_steps
        if self.config.time_budget_s:
            p = max(p, self.train_seconds / self.config.time_budget_s)
        return min(1.0, p)

    def _set_lr(self) -> float:
        scale = self.config.lr_final_ratio ** self.progress()
        base = self.config.learning_rate
        for g in self.optimizer.param_groups:
            g["lr"] = base * scale
        for g in self.pose_optimizer.param_groups:
            g["lr"] = self.config.pose_lr * scale
        return base * scale

    def _update_occupancy(self) -> None:
        cfg = self.config
        if isinstance(self.field, VoxelGridField):
            self.occupancy = self.field.occupancy(cfg.step_voxels, cfg.occupancy_threshold)
            return
        if self.occupancy is None:
            lo, hi = self.field.lo, self.field.hi
            self.occupancy = OccupancyGrid(lo, hi, (32, 32, 32))
        threshold = -math.log(1.0 - cfg.occupancy_threshold) / self.delta
        self.field.eval()
        self.occupancy.update(self.field.density, threshold, generator=self.generator)
        self.field.train()

    def _carry_state(self, new_field, rows: torch.Tensor | None) -> None:
        """A new optimiser for ``new_field``; with ``rows``, the Adam moments of the kept rows carried over."""
        old = self.optimizer
        self.optimizer = self._new_optimizer()
        if rows is None:
            return
        for g_old, g_new in zip(old.param_groups, self.optimizer.param_groups, strict=True):
            for p_old, p_new in zip(g_old["params"], g_new["params"], strict=True):
                st = old.state.get(p_old)
                if st:
                    self.optimizer.state[p_new] = {"step": st["step"], "exp_avg": st["exp_avg"][rows].clone(),
                                                   "exp_avg_sq": st["exp_avg_sq"][rows].clone()}

    def _phase_changes(self) -> None:
        cfg = self.config
        if not isinstance(self.field, VoxelGridField):
            return
        p = self.progress()
        if self.phase == "coarse" and p >= cfg.refine_at:
            occ = self.field.occupancy(cfg.step_voxels, cfg.occupancy_threshold)
            bounds = occ.occupied_bounds(2)
            extent = float((bounds[1] - bounds[0]).max()) if bounds is not None else float((self.field.hi -
                                                                                            self.field.lo).max())
            self.field = self.field.refined(occ, extent / (cfg.fine_resolution - 1))
            self._carry_state(self.field, None)
            self.phase = "fine"
            self._update_occupancy()
            logger.info("radiance: refined to %s vertices, %d stored", self.field.resolution, self.field.num_active)
        elif self.phase == "fine" and p >= cfg.prune_at:
            occ = self.field.occupancy(cfg.step_voxels, cfg.occupancy_threshold)
            self.field, rows = self.field.pruned(occ)
            self._carry_state(self.field, rows)
            self.phase = "pruned"
            self._update_occupancy()
            logger.info("radiance: pruned to %d stored vertices", self.field.num_active)

    # ------------------------------------------------------------------ one step

    def train_step(self) -> float:
        """One Adam step on a random batch; returns the batch loss (colour MSE)."""
        cfg = self.config
        n = len(self.rays["origins"])
        idx = torch.randint(n, (cfg.batch_rays,), generator=self.generator)
        o, d = self.rays["origins"][idx], self.rays["directions"][idx]
        if cfg.refine_poses:
            o, d = apply_pose_delta(o, d, self.pose_delta[self.rays["view"][idx]])
        colour, alpha = self.rays["colour"][idx], self.rays["alpha"][idx]
        if cfg.background == "random":
            bg = torch.rand((len(idx), 3), generator=self.generator)
        else:
            bg = background_color(cfg.background).expand(len(idx), 3)
        target = colour + bg * (1.0 - alpha[:, None])
        out = render_rays(self.field, o, d, bg, self.occupancy, self.delta, jitter=True, generator=self.generator)
        mse = torch.mean((out["rgb"] - target) ** 2)
        loss = mse
        if out["extra"] is not None and "temperature" in self.rays:
            t = (self.rays["temperature"][idx] - self.extra_stats[0]) / self.extra_stats[1]
            loss = loss + cfg.extra_weight * torch.mean(alpha * (out["extra"][:, 0] - t * out["opacity"].detach()) ** 2)
        if cfg.tv_weight > 0 and isinstance(self.field, VoxelGridField):
            loss = loss + cfg.tv_weight * self.field.total_variation(cfg.tv_samples, self.generator)
        self.optimizer.zero_grad(set_to_none=True)
        self.pose_optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.field.zero_empty_grad()
        self.optimizer.step()
        if cfg.refine_poses and self.pose_delta.grad is not None:
            self.pose_delta.grad[0] = 0.0  # the gauge
            self.pose_optimizer.step()
        self.last_samples = out["num_samples"]
        return float(mse.detach())

    # ------------------------------------------------------------------ the loop

    def done(self) -> bool:
        return self.progress() >= 1.0

    def evaluate(self) -> dict | None:
        if self.eval_views is None:
            return None
        self._eval_mode(True)
        try:
            views = self.eval_views
            if self.config.eval_pose_steps > 0:
                views = self.refined_eval_views()
            return evaluate_views(self.field, self.occupancy, views,
                                  background_color(self.config.render_background), self.delta, self.extra_stats)
        finally:
            self._eval_mode(False)

    def refined_eval_views(self) -> ViewSet:
        """The held-out views with their camera corrections fitted to their images, field frozen."""
        cfg = self.config
        rays = ray_table(self.eval_views)
        delta = torch.zeros(len(self.eval_views.views), 6, requires_grad=True)
        opt = torch.optim.Adam([delta], lr=cfg.pose_lr * 2)
        params = self.field.parameters() if isinstance(self.field, VoxelGridField) else list(self.field.parameters())
        for p in params:
            p.requires_grad_(False)
        g = torch.Generator().manual_seed(cfg.seed + 1)
        bg = background_color(cfg.render_background)
        try:
            for k in range(cfg.eval_pose_steps):
                for group in opt.param_groups:
                    group["lr"] = cfg.pose_lr * 2 * cfg.lr_final_ratio ** (k / cfg.eval_pose_steps)
                idx = torch.randint(len(rays["origins"]), (cfg.batch_rays,), generator=g)
                o, d = apply_pose_delta(rays["origins"][idx], rays["directions"][idx], delta[rays["view"][idx]])
                out = render_rays(self.field, o, d, bg, self.occupancy, self.delta, jitter=True, generator=g)
                target = rays["colour"][idx] + bg * (1.0 - rays["alpha"][idx][:, None])
                loss = torch.mean((out["rgb"] - target) ** 2)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
        finally:
            for p in params:
                p.requires_grad_(True)
        views = [dataclasses.replace(v, cam_from_world=corrected_pose(v.cam_from_world, delta[i].detach(),
                                                                      self.box.scale))
                 for i, v in enumerate(self.eval_views.views)]
        return ViewSet(views, self.eval_views.box, self.eval_views.source, self.eval_views.temperature_unit,
                       self.eval_views.box_from)

    def _eval_mode(self, on: bool) -> None:
        if isinstance(self.field, NerfMLP):
            self.field.train(not on)

    def run(self, checkpoint_path: str | os.PathLike | None = None, quiet: bool = False) -> TrainResult:
        """Train until the step or time budget is spent, evaluating every ``eval_every_s`` (when there
        are held-out views) and checkpointing every ``checkpoint_every_s`` (when a path is given)."""
        cfg = self.config
        total = math.ceil(cfg.time_budget_s) if cfg.time_budget_s else cfg.max_steps
        bar = ProgressBar(total, desc=f"radiance {cfg.model}", unit="s" if cfg.time_budget_s else "step")
        shown = self.train_seconds if cfg.time_budget_s else self.step
        bar.update(int(shown))
        next_eval = None
        if cfg.eval_every_s:
            next_eval = (math.floor(self.train_seconds / cfg.eval_every_s) + 1) * cfg.eval_every_s
        next_ckpt = self.train_seconds + cfg.checkpoint_every_s
        try:
            while not self.done():
                t0 = time.perf_counter()
                self._phase_changes()
                if self.occupancy is None or self.step % cfg.occupancy_every == 0:
                    self._update_occupancy()
                lr = self._set_lr()
                mse = self.train_step()
                self.step += 1
                self.train_seconds += time.perf_counter() - t0
                self._last_psnr = mse_to_psnr(mse)
                now = self.train_seconds if cfg.time_budget_s else self.step
                if int(now) > int(shown):
                    bar.update(int(now) - int(shown))
                    shown = now
                if self.step % 10 == 0:
                    bar.set_postfix(step=self.step, loss=f"{mse:.4f}", psnr=f"{self._last_psnr:.2f}", lr=f"{lr:.3g}")
                if next_eval is not None and self.train_seconds >= next_eval and self.eval_views is not None:
                    self._record_curve()
                    next_eval += cfg.eval_every_s
                if checkpoint_path is not None and self.train_seconds >= next_ckpt:
                    self.save(checkpoint_path)
                    next_ckpt = self.train_seconds + cfg.checkpoint_every_s
        finally:
            bar.close()
        stale = not self.curve or self.curve[-1][0] < round(self.train_seconds, 3)
        if self.eval_views is not None and cfg.eval_every_s and stale:
            self._record_curve()
        if checkpoint_path is not None:
            self.save(checkpoint_path)
        return TrainResult(self.step, self.train_seconds, list(self.curve), self._last_psnr)

    def _record_curve(self) -> dict | None:
        ev = self.evaluate()
        if ev is not None:
            self.curve.append((round(self.train_seconds, 3), ev["psnr"], ev["ssim"]))
            logger.info("radiance: %.1f s, step %d: held-out PSNR %.2f dB, SSIM %.3f", self.train_seconds,
                        self.step, ev["psnr"], ev["ssim"])
        return ev

    # ------------------------------------------------------------------ checkpoints

    def checkpoint(self) -> dict:
        """The complete training state (see the module docstring)."""
        return {"format": "photogram-radiance", "version": CHECKPOINT_VERSION,
                "config": dataclasses.asdict(self.config), "field": field_state(self.field),
                "optimizer": self.optimizer.state_dict(),
                "occupancy": None if self.occupancy is None else self.occupancy.state_dict(),
                "step": self.step, "train_seconds": self.train_seconds, "curve": list(self.curve),
                "phase": self.phase, "rng": self.generator.get_state(), "box": self.box.to_dict(),
                "extra_stats": self.extra_stats, "temperature_unit": self.views.temperature_unit,
                "train_views": self.views.names(), "source": self.views.source, "delta": self.delta,
                "meta": dict(self.meta), "pose_delta": self.pose_delta.detach().clone(),
                "pose_optimizer": self.pose_optimizer.state_dict()}

    def save(self, path: str | os.PathLike) -> None:
        """Write the checkpoint atomically (a crash leaves the previous one)."""
        buf = io.BytesIO()
        torch.save(self.checkpoint(), buf)
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, buf.getvalue())

    @classmethod
    def resume(cls, path: str | os.PathLike, views: ViewSet, eval_views: ViewSet | None = None,
               config: TrainConfig | None = None) -> Trainer:
        """A trainer in the state of checkpoint ``path``; ``config`` may extend the budget (time, steps)."""
        state = load_checkpoint(path)
        saved = TrainConfig(**state["config"])
        if config is not None:
            saved = dataclasses.replace(saved, time_budget_s=config.time_budget_s, max_steps=config.max_steps,
                                        eval_every_s=config.eval_every_s, eval_pose_steps=config.eval_pose_steps,
                                        checkpoint_every_s=config.checkpoint_every_s)
        box = SceneBox(np.array(state["box"]["lo"]), np.array(state["box"]["hi"]))
        views = ViewSet(views.views, box, views.source, views.temperature_unit, views.box_from)
        if eval_views is not None:
            eval_views = ViewSet(eval_views.views, box, eval_views.source, eval_views.temperature_unit, "checkpoint")
        trainer = cls(views, saved, eval_views)
        trainer.field = field_from_state(state["field"])
        trainer.optimizer = trainer._new_optimizer()
        trainer.optimizer.load_state_dict(state["optimizer"])
        trainer.occupancy = None if state["occupancy"] is None else OccupancyGrid.from_state_dict(state["occupancy"])
        trainer.step, trainer.train_seconds = int(state["step"]), float(state["train_seconds"])
        trainer.curve = [tuple(c) for c in state["curve"]]
        trainer.phase = state["phase"]
        trainer.generator.set_state(state["rng"])
        trainer.extra_stats = state["extra_stats"]
        trainer.meta = dict(state.get("meta") or {})
        if state.get("pose_delta") is not None and len(state["pose_delta"]) == len(views.views):
            trainer.pose_delta = state["pose_delta"].clone().requires_grad_(True)
            trainer.pose_optimizer = torch.optim.Adam([trainer.pose_delta], lr=saved.pose_lr)
            trainer.pose_optimizer.load_state_dict(state["pose_optimizer"])
        return trainer
