"""Training a radiance field on a workspace model or a ``transforms.json``, and its report data: the work
of the radiance stage (:func:`photogram.pipeline.run_radiance`) and of ``photogram radiance train``.

:func:`train_radiance` loads the posed views (:func:`~photogram.radiance.dataset.load_views`), resumes
the checkpoint when one exists (unless ``fresh``), trains (:class:`~photogram.radiance.train.Trainer`)
and evaluates the held-out views; :func:`write_radiance_report` writes ``<name>.json`` (figures and the
PSNR curve) and ``<name>_*.png`` (render | image | depth panels) into a folder.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["RadianceRun", "depth_image", "train_radiance", "write_radiance_report", "write_rgb_png"]


@dataclass
class RadianceRun:
    """What :func:`train_radiance` did.

    Attributes:
        trainer: the :class:`~photogram.radiance.train.Trainer` (field, views, curve).
        result: its :class:`~photogram.radiance.train.TrainResult` (steps, seconds, last PSNR).
        evaluation: PSNR / SSIM of the held-out views (None without held-out views).
        checkpoint: where the checkpoint was written.
        resumed: the run continued a checkpoint, at ``start_step`` after ``start_seconds`` of training.
        load_seconds: time spent loading the views.
    """

    trainer: object
    result: object
    evaluation: dict | None
    checkpoint: Path
    resumed: bool
    load_seconds: float
    start_step: int = 0
    start_seconds: float = 0.0


def train_radiance(source: str | os.PathLike, checkpoint: str | os.PathLike, config=None, max_size: int = 400,
                   frames: str | None = None, eval_frames: str | None = None,
                   temperature_dir: str | os.PathLike | None = None, model: int | None = None,
                   image_dir: str | os.PathLike | None = None, fresh: bool = False) -> RadianceRun:
    """Train (or continue training) a radiance field.

    Args:
        source: a workspace folder (its model ``model``, default the largest) or a ``transforms.json``.
        checkpoint: the checkpoint file (written atomically; resumed from when it exists).
        config: :class:`photogram.radiance.options.TrainConfig` (default: the defaults).
        max_size: longest image side for training.
        frames, eval_frames: training and held-out frames ("r_0,r_1" or "r_0..r_19"; None: all / none);
            frames in both are held out.
        temperature_dir: per-pixel temperature images for a temperature channel.
        model, image_dir: workspace only: the model index and the image folder (default: the recorded one).
        fresh: start over even when the checkpoint exists.
    """
    from photogram.io.workspace import is_workspace
    from photogram.radiance.dataset import load_views, parse_names
    from photogram.radiance.options import TrainConfig
    from photogram.radiance.train import Trainer

    config = config or TrainConfig()
    source, checkpoint = Path(source), Path(checkpoint)
    if source.is_dir() and not is_workspace(source):
        raise FileNotFoundError(f"{source}: not a photogram workspace (no database.db) and not a transforms.json")
    kw = {"model": model, "image_dir": image_dir} if source.is_dir() else {}
    start = time.perf_counter()
    train_names, eval_names = parse_names(frames), parse_names(eval_frames)
    views = load_views(source, train_names, max_size, temperature_dir=temperature_dir, **kw)
    eval_views = None
    if eval_names:
        overlap = set(eval_names) & set(views.names())
        if overlap and train_names is None:  # "all" frames for training means all but the held-out ones
            views = views.subset([n for n in views.names() if n not in overlap])
        eval_views = load_views(source, eval_names, max_size, temperature_dir=temperature_dir, **kw)
        eval_views.box = views.box
    load_seconds = time.perf_counter() - start
    resumed = checkpoint.is_file() and not fresh
    trainer = Trainer.resume(checkpoint, views, eval_views, config) if resumed else Trainer(views, config, eval_views)
    start_step, start_seconds = trainer.step, trainer.train_seconds
    trainer.meta["max_size"] = max_size
    result = trainer.run(checkpoint)
    evaluation = trainer.evaluate() if eval_views is not None else None
    return RadianceRun(trainer, result, evaluation, checkpoint, resumed, load_seconds, start_step, start_seconds)


def write_radiance_report(folder: str | os.PathLike, trainer, evaluation: dict | None, name: str = "radiance") -> Path:
    """``folder/<name>.json`` (figures and the PSNR curve) and ``folder/<name>_*.png`` (render | image |
    depth of up to 3 held-out views, or of training views without held-out ones); returns the JSON path."""
    from photogram.io.atomic import atomic_write_json
    from photogram.radiance.train import background_color, evaluate_views

    folder = Path(folder)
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
        depth = depth_image(r.depth, r.opacity)
        panel = np.concatenate([r.rgb, ref, np.repeat(depth[..., None], 3, axis=2)], axis=1)
        write_rgb_png(folder / f"{name}_{Path(view_name).stem}.png", panel)
    atomic_write_json(folder / f"{name}.json", doc)
    return folder / f"{name}.json"


def depth_image(depth: np.ndarray, opacity: np.ndarray | None = None) -> np.ndarray:
    """Depth (H, W) -> [0, 1] grey, near bright; black where empty (or less than half opaque)."""
    valid = depth > 0
    if opacity is not None:
        valid &= opacity >= 0.5
    if not valid.any():
        return np.zeros_like(depth)
    lo, hi = np.percentile(depth[valid], [1, 99])
    out = 1.0 - np.clip((depth - lo) / max(hi - lo, 1e-9), 0, 1) * 0.8
    return np.where(valid, out, 0.0)


def write_rgb_png(path: str | os.PathLike, rgb: np.ndarray, sixteen_bit: bool = False) -> None:
    """An RGB (or grey) image of [0, 1] floats as an 8- or 16-bit PNG (:func:`photogram.io.images.write_png`)."""
    from photogram.io.images import write_png

    img = np.asarray(rgb)
    if img.ndim == 3:
        img = img[..., ::-1]  # OpenCV's channel order
    write_png(path, (np.clip(img, 0, 1) * (65535 if sixteen_bit else 255) + 0.5).astype(
        np.uint16 if sixteen_bit else np.uint8))
