"""The options of radiance-field training, importable without torch (the pipeline's configuration holds
them; :mod:`photogram.radiance.train` uses them)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BACKGROUNDS", "TrainConfig"]

#: background colours of rendered views, RGB in [0, 1]
BACKGROUNDS = {"white": (1.0, 1.0, 1.0), "black": (0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class TrainConfig:
    """Training options (documented defaults; the fast voxel grid unless ``model="mlp"``).

    Attributes:
        model: "grid" (the fast default) or "mlp" (classic NeRF).
        time_budget_s: stop when the training time reaches this (None: only ``max_steps``).
        max_steps: stop after this many steps.
        batch_rays: rays per step.
        lr: initial learning rate (grid values: 0.1; MLP: 5e-4); decays exponentially to
            ``lr * lr_final_ratio`` at the end of the run.
        background: "white", "black" or "random" (a random colour per ray, for images with alpha: the
            field must then make empty space transparent). Rendering uses ``render_background``.
        render_background: the background of rendered and evaluated views ("white" or "black").
        seed: random seed (batches, jitter).
        threads: torch threads (torch.set_num_threads).
        coarse_resolution, fine_resolution: grid vertices along the longest axis of the scene box
            (coarse) and of the occupied box (fine).
        refine_at, prune_at: fractions of the run at which the grid is refined, then pruned.
        sh_degree: view dependence of the grid colour (0: none, 1, 2).
        step_voxels: sample spacing along rays in voxels (grid; DVGO takes 0.5, 0.75 is cheaper on a CPU).
        tv_weight: weight of the total-variation prior on the grid (0: off), on ``tv_samples`` vertices.
        occupancy_every: steps between occupancy-grid refreshes.
        occupancy_threshold: a cell is empty when one step through it is less opaque than this.
        carve: start from the visual hull of the views that have alpha (:func:`~.dataset.visual_hull`).
        mlp_depth, mlp_width: the MLP's trunk (NeRF: 8 × 256).
        mlp_samples: samples across the scene box along its longest axis (MLP).
        extra_weight: loss weight of the temperature channel (standardised) when present.
        refine_poses: optimise a rigid correction of every training camera with the field (for
            estimated poses; the first camera stays fixed: it holds the gauge), Adam at ``pose_lr``.
        eval_pose_steps: before evaluating held-out views, optimise their camera corrections this many
            steps with the field frozen (test-time pose optimisation, the protocol for estimated poses,
            as in BARF, Lin et al. 2021); 0: off.
        checkpoint_every_s: seconds of training between checkpoints (when a path is given).
        eval_every_s: seconds of training between evaluations of the held-out views (the curve).
    """

    model: str = "grid"
    time_budget_s: float | None = None
    max_steps: int = 20000
    batch_rays: int = 4096
    lr: float | None = None
    lr_final_ratio: float = 0.1
    background: str = "random"
    render_background: str = "white"
    seed: int = 0
    threads: int = 2
    coarse_resolution: int = 64
    fine_resolution: int = 128
    refine_at: float = 0.1
    prune_at: float = 0.4
    sh_degree: int = 1
    step_voxels: float = 0.75
    tv_weight: float = 0.0
    tv_samples: int = 16384
    occupancy_every: int = 16
    occupancy_threshold: float = 1e-3
    carve: bool = True
    mlp_depth: int = 8
    mlp_width: int = 128
    mlp_samples: int = 192
    extra_weight: float = 0.1
    refine_poses: bool = False
    pose_lr: float = 5e-4
    eval_pose_steps: int = 0
    checkpoint_every_s: float = 60.0
    eval_every_s: float | None = None

    def __post_init__(self) -> None:
        if self.model not in ("grid", "mlp"):
            raise ValueError(f"unknown radiance model {self.model!r}; use grid or mlp")
        if self.background not in ("white", "black", "random"):
            raise ValueError(f"background must be white, black or random, got {self.background!r}")
        if self.render_background not in BACKGROUNDS:
            raise ValueError(f"render_background must be white or black, got {self.render_background!r}")
        if self.time_budget_s is not None and not self.time_budget_s > 0:
            raise ValueError(f"time budget must be positive, got {self.time_budget_s}")
        if self.max_steps < 1 or self.batch_rays < 1:
            raise ValueError("max_steps and batch_rays must be positive")

    @property
    def learning_rate(self) -> float:
        return self.lr if self.lr is not None else (0.1 if self.model == "grid" else 5e-4)
