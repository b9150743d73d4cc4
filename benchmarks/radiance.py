"""Radiance field on nerf-synthetic lego: the fast voxel grid against the classic NeRF MLP, same budget.

Train on r_0 … r_19 at 200×200 (downscaled from 800×800, composited on white), evaluate on the held-out
r_20 … r_24 with the given poses; print held-out PSNR against training time (the curve) for both
models. Target: PSNR ≥ 24 dB within 10 minutes of training on the 2-core machine.

With ``--workspace WS`` (a photogram reconstruction of the lego views), also the "our own poses"
check: the same training on the registered views with the reconstruction's poses, evaluated on the
registered held-out views with the reconstruction's poses, beside training with the given poses on the
same views.

    .venv/bin/python benchmarks/radiance.py [--budget 600] [--threads 2] [--workspace WS]

The last line: ``RESULT psnr=… ssim=… train_seconds=… mlp_psnr=…`` (more keys may follow).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from photogram.datasets.strecha import shared_data_dir


def _train(train, test, config, label):
    from photogram.radiance.train import Trainer

    t0 = time.perf_counter()
    trainer = Trainer(train, config, test)
    result = trainer.run()
    ev = trainer.evaluate()
    print(f"{label}: {result.steps} steps, {result.train_seconds:.1f} s training ({time.perf_counter() - t0:.0f} s "
          f"wall with evaluations): held-out PSNR {ev['psnr']:.2f} dB, SSIM {ev['ssim']:.4f}", flush=True)
    return trainer, result, ev


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--budget", type=float, default=600.0, help="training seconds per model (default 600)")
    ap.add_argument("--mlp-budget", type=float, default=None, help="MLP training seconds (default: --budget)")
    ap.add_argument("--eval-every", type=float, default=60.0, help="grid curve: seconds between evaluations")
    ap.add_argument("--mlp-eval-every", type=float, default=None,
                    help="MLP curve: seconds between evaluations (default: half the budget; its renders are slow)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-size", type=int, default=200)
    ap.add_argument("--skip-mlp", action="store_true")
    ap.add_argument("--workspace", default=None, help="a photogram reconstruction of the lego views (our poses)")
    ap.add_argument("--poses-budget", type=float, default=None, help="seconds per run of the poses check")
    ap.add_argument("--poses-steps", type=int, default=None,
                    help="poses check: this many steps per run instead of a time budget (fair on a loaded machine)")
    ap.add_argument("--eval-pose-steps", type=int, default=0,
                    help="poses check: test-time pose optimisation steps of the held-out views (both runs)")
    ap.add_argument("--refine-poses", action="store_true", help="poses check: refine the training cameras too")
    ap.add_argument("--report", default=None, metavar="DIR", help="write radiance.json and radiance_*.png here")
    args = ap.parse_args(argv)

    import torch

    from photogram.radiance.dataset import load_transforms_views, load_workspace_views, parse_names
    from photogram.radiance.train import TrainConfig

    lego = shared_data_dir() / "nerf-synthetic-lego-subset" / "lego"
    transforms = lego / "transforms_train.json"
    if not transforms.is_file():
        print(f"lego not found under {lego} (set PHOTOGRAM_DATA)")
        return 1
    torch.set_num_threads(args.threads)
    train = load_transforms_views(transforms, parse_names("r_0..r_19"), args.max_size)
    test = load_transforms_views(transforms, parse_names("r_20..r_24"), args.max_size)
    print(f"lego: {len(train.views)} training views, {len(test.views)} held out, {args.max_size}x{args.max_size}; "
          f"scene box from {train.box_from}; torch {torch.__version__}, {args.threads} threads", flush=True)

    grid_cfg = TrainConfig(model="grid", time_budget_s=args.budget, max_steps=10**7, threads=args.threads,
                           eval_every_s=args.eval_every)
    grid, grid_res, grid_ev = _train(train, test, grid_cfg, "voxel grid")
    mlp_res = mlp_ev = None
    if not args.skip_mlp:
        budget = args.mlp_budget or args.budget
        mlp_cfg = TrainConfig(model="mlp", time_budget_s=budget, max_steps=10**7, threads=args.threads,
                              batch_rays=1024, eval_every_s=args.mlp_eval_every or budget / 2)
        _, mlp_res, mlp_ev = _train(train, test, mlp_cfg, "NeRF MLP (8 x 128)")

    print("\nheld-out PSNR against training time (r_20..r_24, 200x200):")
    print(f"  {'model':<10} {'seconds':>8} {'PSNR dB':>8} {'SSIM':>7}")
    for label, res in (("grid", grid_res), ("mlp", mlp_res)):
        for s, p, q in (res.curve if res else []):
            print(f"  {label:<10} {s:>8.1f} {p:>8.2f} {q:>7.4f}")

    extra = {}
    if args.workspace:
        ws_train = load_workspace_views(args.workspace, None, args.max_size)
        held = set(parse_names("r_20..r_24"))
        ours_train = ws_train.subset([n for n in ws_train.names() if n not in held])
        ours_test = ws_train.subset([n for n in ws_train.names() if n in held])
        ours_test.box = ours_train.box
        budget = args.poses_budget or args.budget
        cfg = dataclasses.replace(grid_cfg, time_budget_s=budget if args.poses_steps is None else 1e9,
                                  max_steps=args.poses_steps or 10**7, eval_every_s=None,
                                  refine_poses=args.refine_poses, eval_pose_steps=args.eval_pose_steps)
        print(f"\nour poses: {len(ours_train.views)} registered training views "
              f"({', '.join(ours_train.names())}), held out {', '.join(ours_test.names())}; box from "
              f"{ours_train.box_from}", flush=True)
        _, _, ours_ev = _train(ours_train, ours_test, cfg, "our poses")
        given_train = load_transforms_views(transforms, ours_train.names(), args.max_size)
        given_test = load_transforms_views(transforms, ours_test.names(), args.max_size)
        _, _, given_ev = _train(given_train, given_test, cfg, "given poses, same views")
        extra = {"ours_psnr": ours_ev["psnr"], "given_psnr": given_ev["psnr"],
                 "poses_gap_db": given_ev["psnr"] - ours_ev["psnr"]}
        print(f"our poses {ours_ev['psnr']:.2f} dB vs given poses {given_ev['psnr']:.2f} dB on the same views "
              f"(gap {extra['poses_gap_db']:.2f} dB, target <= 1 dB)")

    if args.report:
        from photogram.radiance.stage import write_radiance_report

        path = write_radiance_report(Path(args.report), grid, grid_ev)
        print(f"report data: {path}")
    result = {"psnr": grid_ev["psnr"], "ssim": grid_ev["ssim"], "train_seconds": grid_res.train_seconds,
              "mlp_psnr": mlp_ev["psnr"] if mlp_ev else float("nan"),
              "mlp_ssim": mlp_ev["ssim"] if mlp_ev else float("nan"), **extra}
    print("RESULT " + " ".join(f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}" for k, v in result.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
