"""``photogram radiance train|render``: a radiance field of a reconstruction, trained on the CPU.

* ``photogram radiance train WORKSPACE|transforms.json``: posed views of the workspace's largest model
  (our own poses) or of a nerfstudio/Blender ``transforms.json``; writes a checkpoint (resumable: run
  the same command again with a larger ``--time-budget``) and, for a workspace, the report data
  ``reports/radiance.json`` and renders ``reports/radiance_*.png``.
* ``photogram radiance render CHECKPOINT --transforms JSON|--workspace WS [--frames NAMES] -o DIR``:
  one PNG per frame (same file names) and depth maps, for any pose: a frame whose image file does not
  exist (a camera path) is rendered too, at the size of the file's ``w``/``h`` or of the other frames'
  images, scaled by ``--max-size`` as an image would be. Frames whose image exists are scored (PSNR,
  SSIM; ``DIR/metrics.json`` holds their mean and lists the others as "unscored"); ``--orbit N``
  renders an orbit (PNG frames and a GIF or MP4).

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
                       description="Render frames (PNG, depth maps) or an orbit video from a trained checkpoint. "
                                   "Any pose renders: frames whose image file exists are scored (PSNR/SSIM, "
                                   "OUTPUT/metrics.json with the mean over them); frames without one are "
                                   "rendered only and listed as \"unscored\".")
    r.add_argument("checkpoint", help="a checkpoint written by 'photogram radiance train'")
    src = r.add_mutually_exclusive_group(required=True)
    src.add_argument("--transforms", default=None,
                     help="cameras of a transforms.json (a camera path: image files optional)")
    src.add_argument("--workspace", default=None, help="cameras of a workspace model (the one trained on)")
    r.add_argument("--frames", default=None,
                   help="frames to render: r_20,r_21 or r_20..r_24 (default: every frame of the file, or every "
                        "registered image, with or without an image file)")
    r.add_argument("-o", "--output", required=True, help="output folder")
    r.add_argument("--max-size", type=int_range(8), default=None,
                   help="longest side, of frames with or without an image (default: the training size)")
    r.add_argument("--images", default=None,
                   help="with --workspace: the image folder to score against (default: the one recorded)")
    r.add_argument("--orbit", type=nonnegative_int, default=0, metavar="N",
                   help="also render an N-frame orbit (default 0: none)")
    r.add_argument("--video", choices=("gif", "mp4"), default="gif", help="orbit format (default gif)")
    r.add_argument("--no-depth", action="store_true", help="no depth maps")
    r.add_argument("--threads", type=positive_int, default=2, help="torch threads (default 2)")
    r.set_defaults(func=_cmd_render)


def _train_config(args):
    from photogram.radiance.options import TrainConfig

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
    from photogram.io.workspace import Workspace, is_workspace
    from photogram.progress import set_progress
    from photogram.radiance.stage import train_radiance

    if args.quiet:
        set_progress(False)
    source = Path(args.source)
    settings = {"max_size": args.max_size, "frames": args.frames, "eval_frames": args.eval_frames,
                "temperature_dir": args.temperature, "model": args.model_index}
    if is_workspace(source):  # the radiance stage of the workspace (its config section from these options)
        from photogram.config import PipelineConfig, RadianceConfig
        from photogram.pipeline import run_radiance

        config = PipelineConfig(radiance=RadianceConfig(train=_train_config(args), **settings))
        with Workspace(source) as ws:
            stage = run_radiance(ws, config, checkpoint=args.output, images=args.images, fresh=args.fresh)
        run, report = stage.run, stage.report_path
    else:
        out = Path(args.output) if args.output else source.parent / "radiance.pt"
        run = train_radiance(source, out, _train_config(args), image_dir=args.images, fresh=args.fresh, **settings)
        report = None
    trainer, result, evaluation = run.trainer, run.result, run.evaluation
    views, eval_views = trainer.views, trainer.eval_views
    print(f"photogram radiance train: {len(views.views)} views of {views.source} at "
          f"{views.views[0].camera.width}x{views.views[0].camera.height}, box from {views.box_from}"
          + (f", {len(eval_views.views)} held out" if eval_views else "") + f" ({run.load_seconds:.1f} s)")
    if run.resumed:
        print(f"  resuming {run.checkpoint}: step {run.start_step}, {run.start_seconds:.1f} s trained")
    print(f"  {result.steps} steps, {result.train_seconds:.1f} s training, last batch PSNR {result.train_psnr:.2f} dB"
          f" -> {run.checkpoint}")
    if evaluation is not None:
        print(f"  held-out views: PSNR {evaluation['psnr']:.2f} dB, SSIM {evaluation['ssim']:.4f}")
        for name, m in evaluation["per_view"].items():
            print(f"    {name}: PSNR {m['psnr']:.2f} dB, SSIM {m['ssim']:.4f}")
    if report is not None:
        print(f"  report data: {report}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    import numpy as np
    import torch

    from photogram.io.atomic import atomic_write_json
    from photogram.radiance.dataset import View, load_views, parse_names
    from photogram.radiance.fields import field_from_state
    from photogram.radiance.metrics import psnr, ssim
    from photogram.radiance.rays import SceneBox, orbit_poses
    from photogram.radiance.sampling import OccupancyGrid
    from photogram.radiance.stage import depth_image, write_rgb_png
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
    if args.images is not None and args.workspace is None:
        raise ValueError("--images is for --workspace (a transforms.json names its images)")
    source = args.transforms or args.workspace
    kw = {"image_dir": args.images} if args.workspace else {}
    views = load_views(source, names, max_size, require_images=False, **kw)  # any pose renders
    for note in views.notes:
        print(f"  note: {note}")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    metrics, unscored = {}, []
    bg = background.numpy()
    stats = state.get("extra_stats")
    for v in views.views:
        r = render_view(field, occupancy, v, box, background, state["delta"], stats)
        png = out / (Path(v.name).stem + ".png")
        write_rgb_png(png, r.rgb)
        if not args.no_depth:
            write_rgb_png(out / f"{Path(v.name).stem}_depth.png", depth_image(r.depth, r.opacity))
            np.save(out / f"{Path(v.name).stem}_depth.npy", r.depth.astype(np.float32))
        if r.extra is not None:
            np.save(out / f"{Path(v.name).stem}_temperature.npy", r.extra[..., 0].astype(np.float32))
        if not v.has_image:
            unscored.append(v.name)
            print(f"  {v.name}: rendered (no image to compare) -> {png}")
            continue
        ref = v.rgb(bg)
        metrics[v.name] = {"psnr": psnr(r.rgb, ref), "ssim": ssim(r.rgb, ref)}
        print(f"  {v.name}: PSNR {metrics[v.name]['psnr']:.2f} dB, SSIM {metrics[v.name]['ssim']:.4f} -> {png}")
    mean = None  # over the scored frames only
    if metrics:
        mean = {"psnr": float(np.mean([m["psnr"] for m in metrics.values()])),
                "ssim": float(np.mean([m["ssim"] for m in metrics.values()]))}
    atomic_write_json(out / "metrics.json", {"mean": mean, "per_view": metrics, "unscored": unscored,
                                             "checkpoint": str(args.checkpoint)})
    also = f" ({len(unscored)} more rendered without an image to compare)" if unscored else ""
    if metrics:
        print(f"photogram radiance render: {len(metrics)} views, PSNR {mean['psnr']:.2f} dB, SSIM {mean['ssim']:.4f}"
              f"{also} -> {out}")
    else:
        print(f"photogram radiance render: {len(unscored)} views rendered, none scored (no images to compare)"
              f" -> {out}")
    if args.orbit:
        ref_view = views.views[0]
        frames = []
        for i, pose in enumerate(orbit_poses([v.cam_from_world for v in views.views], box.centre, args.orbit)):
            r = render_view(field, occupancy, View(f"orbit_{i:03d}", ref_view.camera, pose),
                            box, background, state["delta"], stats)
            write_rgb_png(out / f"orbit_{i:03d}.png", r.rgb)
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
