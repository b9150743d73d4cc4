"""``photogram radiance train|render``: a radiance field of a reconstruction, trained on the CPU.

* ``photogram radiance train WORKSPACE|transforms.json``: posed views of the workspace's largest model
  (our own poses) or of a nerfstudio/Blender ``transforms.json``; writes a checkpoint (resumable: run
  the same command again with a larger ``--time-budget``) and, for a workspace, the report data
  ``reports/radiance.json`` and renders ``reports/radiance_*.png``.
* ``photogram radiance render CHECKPOINT --transforms JSON --frames NAMES -o DIR``: one PNG per frame
  (same file names), depth maps, PSNR/SSIM where the frame's image exists; ``--orbit N`` renders an
  orbit (PNG frames and a GIF or MP4).

Needs the optional extra: ``pip install 'photogram[radiance]'``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from photogram.commands._common import int_range, nonnegative_int, positive_float, positive_int

__all__ = ["register"]


def register(commands) -> None:
    """Add ``radiance train`` and ``radiance render`` to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("radiance", help="radiance field (NeRF): train on posed views, render novel views",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="radiance_command", required=True, metavar="{train,render}",
                           help="train: fit a field; render: novel views from a checkpoint")

    t = sub.add_parser("train", help="train a radiance field on a workspace model or a transforms.json",
                       description="Train a radiance field on a workspace model or a transforms.json; the "
                                   "checkpoint is written atomically and a re-run resumes from it.")
    t.add_argument("source", help="a workspace folder (its model with the most images) or a transforms.json")
    t.add_argument("-o", "--output", default=None,
                   help="checkpoint file (default WORKSPACE/radiance/checkpoint.pt, or radiance.pt beside the json)")
    t.add_argument("--frames", default=None, help="training frames: r_0,r_1 or r_0..r_19 (default: all)")
    t.add_argument("--eval-frames", default=None, help="held-out frames for PSNR/SSIM and the curve")
    t.add_argument("--max-size", type=int_range(8), default=400, help="longest image side for training (default 400)")
    t.add_argument("--model", choices=("grid", "mlp"), default="grid", help="grid (fast, default) or mlp (NeRF)")
    t.add_argument("--time-budget", type=positive_float, default=None, metavar="S",
                   help="training seconds (default: by steps)")
    t.add_argument("--steps", type=positive_int, default=20000, help="maximum steps (default 20000)")
    t.add_argument("--batch-rays", type=positive_int, default=4096, metavar="N",
                   help="rays per training step (default 4096)")
    t.add_argument("--resolution", default="64,128", metavar="COARSE,FINE",
                   help="grid vertices along the longest box axis, coarse then fine (default 64,128)")
    t.add_argument("--lr", type=positive_float, default=None, help="initial learning rate (grid 0.1, mlp 5e-4)")
    t.add_argument("--background", choices=("white", "black", "random"), default="random",
                   help="training background behind images with alpha (default random)")
    t.add_argument("--render-background", choices=("white", "black"), default="white",
                   help="background of the evaluation renders behind images with alpha (default white)")
    t.add_argument("--threads", type=positive_int, default=2, help="torch threads (default 2)")
    t.add_argument("--eval-every", type=positive_float, default=None, metavar="S",
                   help="evaluate the held-out frames every S training seconds (the PSNR curve)")
    t.add_argument("--images", default=None, help="workspace mode: the image folder (default: the one recorded)")
    t.add_argument("--model-index", type=nonnegative_int, default=None,
                   help="workspace mode: model k (default: the largest)")
    t.add_argument("--temperature", default=None, metavar="DIR",
                   help="per-pixel temperature images (same stems as the images) for a temperature channel")
    t.add_argument("--refine-poses", action="store_true",
                   help="optimise a rigid correction of every training camera with the field (estimated poses)")
    t.add_argument("--eval-pose-steps", type=nonnegative_int, default=0, metavar="N",
                   help="fit the held-out cameras to their images for N steps before scoring them (default 0: "
                        "off)")
    t.add_argument("--fresh", action="store_true", help="start over even when the checkpoint exists")
    t.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the ray sampling and the initial field (default 0)")
    t.add_argument("--quiet", action="store_true", help="no progress bar")
    t.set_defaults(func=_cmd_train)

    r = sub.add_parser("render", help="render frames or an orbit from a checkpoint",
                       description="Render frames (PNG, depth maps, PSNR/SSIM against the images) or an orbit "
                                   "video from a trained checkpoint.")
    r.add_argument("checkpoint", help="a checkpoint written by 'photogram radiance train'")
    src = r.add_mutually_exclusive_group(required=True)
    src.add_argument("--transforms", default=None, help="cameras of a transforms.json")
    src.add_argument("--workspace", default=None, help="cameras of a workspace model (the one trained on)")
    r.add_argument("--frames", default=None, help="frames to render: r_20,r_21 or r_20..r_24 (default: all)")
    r.add_argument("-o", "--output", required=True, help="output folder")
    r.add_argument("--max-size", type=int_range(8), default=None, help="longest side (default: the training size)")
    r.add_argument("--orbit", type=nonnegative_int, default=0, metavar="N",
                   help="also render an N-frame orbit (default 0: none)")
    r.add_argument("--video", choices=("gif", "mp4"), default="gif", help="orbit format (default gif)")
    r.add_argument("--no-depth", action="store_true", help="no depth maps")
    r.add_argument("--threads", type=positive_int, default=2, help="torch threads (default 2)")
    r.set_defaults(func=_cmd_render)


def _is_workspace(path: Path) -> bool:
    return path.is_dir() and (path / "database.db").is_file()


def _train_config(args):
    from photogram.radiance.train import TrainConfig

    try:
        coarse, fine = (int(v) for v in args.resolution.split(","))
    except ValueError:
        raise ValueError(f"--resolution {args.resolution!r}: give COARSE,FINE, e.g. 64,128") from None
    return TrainConfig(model=args.model, time_budget_s=args.time_budget, max_steps=args.steps,
                       batch_rays=args.batch_rays, lr=args.lr, background=args.background,
                       render_background=args.render_background, seed=args.seed, threads=args.threads,
                       eval_every_s=args.eval_every, coarse_resolution=coarse, fine_resolution=fine,
                       refine_poses=args.refine_poses, eval_pose_steps=args.eval_pose_steps)


def _cmd_train(args: argparse.Namespace) -> int:
    import time

    from photogram.progress import set_progress
    from photogram.radiance.dataset import load_views, parse_names
    from photogram.radiance.train import Trainer

    if args.quiet:
        set_progress(False)
    source = Path(args.source)
    workspace = _is_workspace(source)
    if source.is_dir() and not workspace:
        raise FileNotFoundError(f"{source}: not a photogram workspace (no database.db) and not a transforms.json")
    out = Path(args.output) if args.output else (source / "radiance" / "checkpoint.pt" if workspace
                                                 else source.parent / "radiance.pt")
    kw = {"model": args.model_index, "image_dir": args.images} if workspace else {}
    t0 = time.perf_counter()
    train_names = parse_names(args.frames)
    eval_names = parse_names(args.eval_frames)
    views = load_views(source, train_names, args.max_size, temperature_dir=args.temperature, **kw)
    if eval_names:
        overlap = set(eval_names) & set(views.names())
        if overlap and train_names is None:  # "all" frames for training means all but the held-out ones
            views = views.subset([n for n in views.names() if n not in overlap])
        eval_views = load_views(source, eval_names, args.max_size, temperature_dir=args.temperature, **kw)
        eval_views.box = views.box
    else:
        eval_views = None
    print(f"photogram radiance train: {len(views.views)} views of {views.source} at "
          f"{views.views[0].camera.width}x{views.views[0].camera.height}, box from {views.box_from}"
          + (f", {len(eval_views.views)} held out" if eval_views else "") + f" ({time.perf_counter() - t0:.1f} s)")
    config = _train_config(args)
    if out.is_file() and not args.fresh:
        trainer = Trainer.resume(out, views, eval_views, config)
        print(f"  resuming {out}: step {trainer.step}, {trainer.train_seconds:.1f} s trained")
    else:
        trainer = Trainer(views, config, eval_views)
    trainer.meta["max_size"] = args.max_size
    result = trainer.run(out)
    print(f"  {result.steps} steps, {result.train_seconds:.1f} s training, last batch PSNR {result.train_psnr:.2f} dB"
          f" -> {out}")
    evaluation = trainer.evaluate() if eval_views is not None else None
    if evaluation is not None:
        print(f"  held-out views: PSNR {evaluation['psnr']:.2f} dB, SSIM {evaluation['ssim']:.4f}")
        for name, m in evaluation["per_view"].items():
            print(f"    {name}: PSNR {m['psnr']:.2f} dB, SSIM {m['ssim']:.4f}")
    if workspace:
        report = write_report(source / "reports", trainer, evaluation)
        print(f"  report data: {report}")
    return 0


def write_report(folder: Path, trainer, evaluation: dict | None, name: str = "radiance") -> Path:
    """``folder/<name>.json`` (figures and the PSNR curve) and ``folder/<name>_*.png`` (render | image |
    depth of up to 3 held-out views, or of training views without held-out ones)."""
    import numpy as np

    from photogram.io.atomic import atomic_write_json
    from photogram.radiance.train import background_color, evaluate_views

    folder.mkdir(parents=True, exist_ok=True)
    if evaluation is None:
        subset = trainer.views.subset(trainer.views.names()[:2])
        evaluation = evaluate_views(trainer.field, trainer.occupancy, subset,
                                    background_color(trainer.config.render_background), trainer.delta,
                                    trainer.extra_stats)
        which = "training views (no held-out views given)"
    else:
        which = "held-out views"
    doc = {"title": "Radiance field", "model": trainer.config.model, "views": len(trainer.views.views),
           "evaluated on": which, "psnr": round(evaluation["psnr"], 3), "ssim": round(evaluation["ssim"], 4),
           "train_seconds": round(trainer.train_seconds, 1), "steps": trainer.step,
           "scene box from": trainer.views.box_from}
    if trainer.curve:
        doc["curve"] = {"x": [c[0] for c in trainer.curve], "psnr": [round(c[1], 3) for c in trainer.curve],
                        "xlabel": "training time (s)", "ylabel": "PSNR (dB)"}
    bg = background_color(trainer.config.render_background).numpy()
    by_name = {v.name: v for v in trainer.views.views}
    if trainer.eval_views is not None:
        by_name.update({v.name: v for v in trainer.eval_views.views})
    for view_name, r in list(evaluation["renders"].items())[:3]:
        ref = by_name[view_name].rgb(bg)
        depth = _depth_image(r.depth, r.opacity)
        panel = np.concatenate([r.rgb, ref, np.repeat(depth[..., None], 3, axis=2)], axis=1)
        _write_png(folder / f"{name}_{Path(view_name).stem}.png", panel)
    atomic_write_json(folder / f"{name}.json", doc)
    return folder / f"{name}.json"


def _depth_image(depth, opacity=None):
    """Depth (H, W) -> [0, 1] grey, near bright; black where empty (or less than half opaque)."""
    import numpy as np

    valid = depth > 0
    if opacity is not None:
        valid &= opacity >= 0.5
    if not valid.any():
        return np.zeros_like(depth)
    lo, hi = np.percentile(depth[valid], [1, 99])
    out = 1.0 - np.clip((depth - lo) / max(hi - lo, 1e-9), 0, 1) * 0.8
    return np.where(valid, out, 0.0)


def _write_png(path: Path, rgb, sixteen_bit: bool = False) -> None:
    import cv2
    import numpy as np

    from photogram.io.atomic import atomic_write_bytes

    img = np.asarray(rgb)
    if img.ndim == 3:
        img = img[..., ::-1]
    img = (np.clip(img, 0, 1) * (65535 if sixteen_bit else 255) + 0.5).astype(np.uint16 if sixteen_bit else np.uint8)
    ok, data = cv2.imencode(".png", img)
    if not ok:
        raise ValueError(f"{path}: PNG encoding failed")
    atomic_write_bytes(path, data.tobytes())


def _cmd_render(args: argparse.Namespace) -> int:
    import numpy as np
    import torch

    from photogram.io.atomic import atomic_write_json
    from photogram.radiance.dataset import View, load_views, parse_names
    from photogram.radiance.fields import field_from_state
    from photogram.radiance.metrics import psnr, ssim
    from photogram.radiance.rays import SceneBox, orbit_poses
    from photogram.radiance.sampling import OccupancyGrid
    from photogram.radiance.train import background_color, load_checkpoint, render_view

    torch.set_num_threads(max(1, args.threads))
    state = load_checkpoint(args.checkpoint)
    field = field_from_state(state["field"])
    if hasattr(field, "eval"):
        field.eval()
    occupancy = None if state["occupancy"] is None else OccupancyGrid.from_state_dict(state["occupancy"])
    box = SceneBox(np.array(state["box"]["lo"]), np.array(state["box"]["hi"]))
    background = background_color(state["config"]["render_background"])
    max_size = args.max_size or (state.get("meta") or {}).get("max_size")
    names = parse_names(args.frames)
    source = args.transforms or args.workspace
    views = load_views(source, names, max_size)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    metrics = {}
    bg = background.numpy()
    stats = state.get("extra_stats")
    for v in views.views:
        r = render_view(field, occupancy, v, box, background, state["delta"], stats)
        _write_png(out / (Path(v.name).stem + ".png"), r.rgb)
        if not args.no_depth:
            _write_png(out / f"{Path(v.name).stem}_depth.png", _depth_image(r.depth, r.opacity))
            np.save(out / f"{Path(v.name).stem}_depth.npy", r.depth.astype(np.float32))
        if r.extra is not None:
            np.save(out / f"{Path(v.name).stem}_temperature.npy", r.extra[..., 0].astype(np.float32))
        ref = v.rgb(bg)
        metrics[v.name] = {"psnr": psnr(r.rgb, ref), "ssim": ssim(r.rgb, ref)}
        print(f"  {v.name}: PSNR {metrics[v.name]['psnr']:.2f} dB, SSIM {metrics[v.name]['ssim']:.4f}"
              f" -> {out / (Path(v.name).stem + '.png')}")
    if metrics:
        mean = {"psnr": float(np.mean([m["psnr"] for m in metrics.values()])),
                "ssim": float(np.mean([m["ssim"] for m in metrics.values()]))}
        atomic_write_json(out / "metrics.json", {"mean": mean, "per_view": metrics, "checkpoint": str(args.checkpoint)})
        print(f"photogram radiance render: {len(metrics)} views, PSNR {mean['psnr']:.2f} dB, SSIM {mean['ssim']:.4f}"
              f" -> {out}")
    if args.orbit:
        ref_view = views.views[0]
        frames = []
        for i, pose in enumerate(orbit_poses([v.cam_from_world for v in views.views], box.centre, args.orbit)):
            r = render_view(field, occupancy, View(f"orbit_{i:03d}", ref_view.camera, pose,
                                                   np.zeros((1, 1, 3), np.float32)),
                            box, background, state["delta"], stats)
            _write_png(out / f"orbit_{i:03d}.png", r.rgb)
            frames.append((np.clip(r.rgb, 0, 1) * 255 + 0.5).astype(np.uint8))
        video = out / f"orbit.{args.video}"
        _write_video(video, frames)
        print(f"  orbit: {len(frames)} frames -> {video}")
    return 0


def _write_video(path: Path, frames: list) -> None:
    """An orbit as a GIF (Pillow) or an MP4 (OpenCV's mp4v)."""
    if path.suffix == ".gif":
        import io

        from PIL import Image

        from photogram.io.atomic import atomic_write_bytes

        images = [Image.fromarray(f) for f in frames]
        buf = io.BytesIO()
        images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=80, loop=0)
        atomic_write_bytes(path, buf.getvalue())
        return
    import cv2

    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 12, (w, h))
    if not writer.isOpened():
        raise ValueError(f"{path}: OpenCV cannot write MP4 here; use --video gif")
    for f in frames:
        writer.write(f[..., ::-1])
    writer.release()
