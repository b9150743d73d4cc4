"""Training on a synthetic sphere: the loss falls, a checkpoint resumes exactly, the temperature channel."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

import torch

from photogram.radiance.dataset import ViewSet, view_rays, visual_hull
from photogram.radiance.train import (
    TrainConfig,
    Trainer,
    apply_pose_delta,
    corrected_pose,
    evaluate_views,
    load_checkpoint,
    render_view,
)

from .synthetic import sphere_views

FAST = TrainConfig(model="grid", max_steps=150, batch_rays=512, coarse_resolution=20, fine_resolution=32,
                   threads=1, seed=3, occupancy_every=8)


def _losses(trainer: Trainer, steps: int) -> list[float]:
    out = []
    for _ in range(steps):
        trainer._phase_changes()
        if trainer.occupancy is None or trainer.step % trainer.config.occupancy_every == 0:
            trainer._update_occupancy()
        trainer._set_lr()
        out.append(trainer.train_step())
        trainer.step += 1
    return out


def test_grid_overfits_a_synthetic_scene() -> None:
    views = sphere_views()
    trainer = Trainer(views, FAST)
    assert trainer.hull_fraction is not None and 0.01 < trainer.hull_fraction < 0.5
    losses = _losses(trainer, 150)
    assert np.mean(losses[-10:]) < 0.25 * np.mean(losses[:5])
    assert trainer.phase == "pruned"
    ev = evaluate_views(trainer.field, trainer.occupancy, sphere_views(count=3, offset=0.5),
                        torch.ones(3), trainer.delta)
    assert ev["psnr"] > 24.0, ev["psnr"]  # novel views between the training ones
    # a held-out camera knocked off by 1.5 degrees and 3 cm: test-time pose optimisation recovers it
    held = sphere_views(count=3, offset=0.5)
    bumped = [dataclasses.replace(v, cam_from_world=corrected_pose(
        v.cam_from_world, torch.tensor([0.02, -0.015, 0.01, 0.02, 0.0, -0.02]), 1.0)) for v in held.views]
    trainer.eval_views = ViewSet(bumped, held.box, "bumped")
    off = evaluate_views(trainer.field, trainer.occupancy, trainer.eval_views, torch.ones(3), trainer.delta)["psnr"]
    trainer.config = dataclasses.replace(trainer.config, eval_pose_steps=60, pose_lr=2e-3)
    fixed = trainer.evaluate()["psnr"]
    assert fixed > off + 1.0, (off, fixed)  # measured: 22.7 -> 24.6 dB
    r = ev["renders"]["v_0.png"]
    centre_depth = r.depth[16, 16]  # camera z of the sphere's front at the image centre (2.0; soft after 150 steps)
    assert centre_depth == pytest.approx(2.5 - 0.5, abs=0.35)


def test_mlp_loss_falls() -> None:
    cfg = dataclasses.replace(FAST, model="mlp", mlp_depth=4, mlp_width=48, max_steps=100, batch_rays=256,
                              mlp_samples=64, lr=2e-3)
    views = sphere_views(count=4, size=16)
    trainer = Trainer(views, cfg)
    before = evaluate_views(trainer.field, trainer.occupancy, views, torch.ones(3), trainer.delta)["psnr"]
    _losses(trainer, 100)
    after = evaluate_views(trainer.field, trainer.occupancy, views, torch.ones(3), trainer.delta)["psnr"]
    print(f"MLP training-view PSNR {before:.2f} -> {after:.2f} dB")
    assert after > before + 3.0, (before, after)


def test_checkpoint_resumes_exactly(tmp_path) -> None:
    views = sphere_views(count=6, size=24)
    cfg = dataclasses.replace(FAST, max_steps=40)
    straight = Trainer(views, cfg)
    straight.run()
    half = Trainer(views, dataclasses.replace(cfg, max_steps=40))
    half.config = dataclasses.replace(cfg, max_steps=40)
    # stop after 25 steps (a crash, a time budget spent): save, then resume in a new trainer
    _losses(half, 25)
    path = tmp_path / "ckpt.pt"
    half.save(path)
    assert load_checkpoint(path)["step"] == 25
    resumed = Trainer.resume(path, views, config=cfg)
    assert resumed.step == 25 and resumed.phase == half.phase
    resumed.run()
    assert resumed.step == straight.step == 40
    a, b = straight.field.state_dict(), resumed.field.state_dict()
    assert torch.equal(a["index_map"], b["index_map"])
    torch.testing.assert_close(a["table"], b["table"], rtol=1e-5, atol=1e-6)


def test_pose_correction_of_rays_and_of_the_camera_agree() -> None:
    views = sphere_views(count=2, size=8)
    v, box = views.views[0], views.box
    delta = torch.tensor([0.01, -0.02, 0.03, 0.05, -0.01, 0.02], dtype=torch.float64)
    o, d, _ = view_rays(v, box)
    o2, d2 = apply_pose_delta(o.double(), d.double(), delta.expand(len(o), 6))
    o3, d3, _ = view_rays(dataclasses.replace(v, cam_from_world=corrected_pose(v.cam_from_world, delta, box.scale)),
                          box)
    torch.testing.assert_close(o3.double(), o2, atol=1e-5, rtol=0)
    torch.testing.assert_close(d3.double(), d2, atol=1e-5, rtol=0)


def test_bad_checkpoint_is_a_clear_error(tmp_path) -> None:
    bad = tmp_path / "x.pt"
    torch.save({"hello": 1}, bad)
    with pytest.raises(ValueError, match="not a photogram radiance checkpoint"):
        load_checkpoint(bad)
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "missing.pt")


def test_temperature_channel_is_rendered_beside_colour() -> None:
    views = sphere_views(temperature=True)
    trainer = Trainer(views, dataclasses.replace(FAST, extra_weight=1.0))
    assert trainer.extra_stats is not None
    _losses(trainer, 150)
    ev = evaluate_views(trainer.field, trainer.occupancy, views.subset(["v_1.png"]), torch.ones(3), trainer.delta,
                        trainer.extra_stats)
    r = ev["renders"]["v_1.png"]
    truth = views.views[1].temperature
    inside = views.views[1].alpha > 0.5
    inside &= r.opacity > 0.5
    err = np.abs(r.extra[..., 0] - truth)[inside]
    spread = truth[inside].std()
    assert spread > 1.0 and np.median(err) < 0.25 * spread  # 20 + 10 z: a few degrees of range, fitted


def test_depth_map_of_an_analytic_ball() -> None:
    views = sphere_views()
    box = views.box
    lo, hi = (torch.tensor(b, dtype=torch.float32) for b in box.unit_bounds())

    class Ball:  # an opaque ball of radius 0.5 (world) at the origin
        def __init__(self):
            self.lo, self.hi = lo, hi

        def density(self, x):
            return (x.norm(dim=1) < 0.5 / box.scale).float() * 1e4

        def __call__(self, x, d):
            return self.density(x), torch.full((len(x), 3), 0.5), None

    r = render_view(Ball(), None, views.views[0], box, torch.ones(3), 0.002)
    assert r.depth[16, 16] == pytest.approx(2.0, abs=0.01)  # camera at 2.5 on the axis: z of the front is 2.0
    assert r.opacity[16, 16] == pytest.approx(1.0)
    assert r.opacity[0, 0] == 0.0 and r.depth[0, 0] == 0.0  # a corner ray misses: empty, zero depth
    np.testing.assert_allclose(r.rgb[0, 0], 1.0)  # the white background


def test_visual_hull_contains_the_sphere() -> None:
    views = sphere_views()
    lo, hi = (np.asarray(b) for b in views.box.unit_bounds())
    hull = visual_hull(views, lo, hi, (16, 16, 16))
    axes = [lo[i] + (np.arange(16) + 0.5) * (hi[i] - lo[i]) / 16 for i in range(3)]
    c = np.stack(np.meshgrid(*axes, indexing="ij"), -1) * views.box.scale + views.box.centre
    inside = np.linalg.norm(c, axis=-1) < 0.5
    assert hull[inside].all()  # conservative: never carves the object
    assert hull.mean() < 0.3  # but carves most of the box
