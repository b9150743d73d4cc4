"""``photogram reconstruct`` (every stage, :func:`photogram.pipeline.reconstruct`) and the stage commands
``features``, ``match`` and ``map``: options → :class:`photogram.config.PipelineConfig` → library call →
summary. ``reconstruct`` and ``features`` start from ``--config FILE`` or the defaults; ``match`` and
``map`` continue a workspace from its saved ``config.yaml``. The options given override either, and
the config a command ran with is saved back to ``WORKSPACE/config.yaml``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from photogram.commands._common import positive_float, positive_int, print_models, setup_logging
from photogram.commands.pipeline_options import (
    add_config_option,
    add_dense_options,
    add_feature_options,
    add_gcp_options,
    add_intrinsics_options,
    add_match_options,
    add_verbosity_options,
    add_workers_options,
    config_from_args,
)

__all__ = ["register"]


def register(commands) -> None:
    """Add ``reconstruct``, ``features``, ``match`` and ``map`` to the ``argparse`` sub-parsers ``commands``."""
    rec = commands.add_parser(
        "reconstruct", help="features, matching, verification and mapping (every stage, resumable)",
        usage="photogram reconstruct IMAGES -o WORKSPACE [options]\n"
              "       photogram reconstruct --given-matches DIR -o WORKSPACE [options]")
    rec.add_argument("images", nargs="?", metavar="IMAGES",
                     help="folder of images, or a video file (frames sampled into WORKSPACE/images); required "
                          "unless --given-matches")
    rec.add_argument("-o", "--output", required=True, metavar="WORKSPACE",
                     help="workspace folder (created; re-runs resume)")
    add_config_option(rec)
    video = rec.add_argument_group("video input (at most one rule; default --frame-motion 30)")
    rules = video.add_mutually_exclusive_group()
    rules.add_argument("--frame-motion", type=positive_float, default=30.0, metavar="PX",
                       help="keep a frame when the median image motion since the last kept one exceeds this "
                            "(default 30 px)")
    rules.add_argument("--frame-every", type=positive_float, default=None, metavar="S",
                       help="keep one frame every S seconds")
    rules.add_argument("--frame-step", type=positive_int, default=None, metavar="N", help="keep every N-th frame")
    rec.add_argument("--given-matches", default=None, metavar="DIR",
                     help="use the matching*.txt files of this folder (course format) instead of features")
    rec.add_argument("--report-stages", action="store_true",
                     help="with --given-matches: the classical pipeline and its per-step error table")
    add_feature_options(rec)
    add_match_options(rec)
    add_workers_options(rec)
    add_intrinsics_options(rec)
    add_gcp_options(rec)
    rec.add_argument("--no-report", action="store_true", default=None,
                     help="do not write WORKSPACE/report.html at the end")
    rec.add_argument("--intrinsics", choices=("auto", "unknown", "exif"), default=None,
                     help="unknown: projective reconstruction + auto-calibration + self-calibrating BA; exif: EXIF (or "
                          "default) focal prior + self-calibrating BA; auto (default): by what the images carry")
    add_verbosity_options(rec)
    rec.add_argument("--dense", action="store_true", default=None,
                     help="then depth maps, fused points and a mesh (photogram dense)")
    add_dense_options(rec)
    rec.set_defaults(func=_cmd_reconstruct)

    fe = commands.add_parser("features", help="stage 1: detect and describe features into a workspace")
    fe.add_argument("images", metavar="IMAGES", help="folder of images")
    fe.add_argument("-o", "--output", required=True, metavar="WORKSPACE", help="workspace folder (created)")
    add_config_option(fe)
    add_feature_options(fe)
    add_workers_options(fe)
    add_verbosity_options(fe)
    fe.set_defaults(func=_cmd_features)

    ma = commands.add_parser("match", help="stage 2: match and verify image pairs of a workspace")
    ma.add_argument("workspace", metavar="WORKSPACE", help="a workspace made by `photogram features`")
    add_config_option(ma)
    add_match_options(ma)
    add_workers_options(ma)
    add_verbosity_options(ma)
    ma.set_defaults(func=_cmd_match)

    mp = commands.add_parser("map", help="stage 3: mapping of a workspace (then georeferencing, when the "
                                         "images carry GPS)")
    mp.add_argument("workspace", metavar="WORKSPACE", help="a workspace made by `photogram features` and `match`")
    mp.add_argument("--images", default=None, metavar="DIR",
                    help="image folder for point colours (default: the one the features stage read)")
    add_config_option(mp)
    add_intrinsics_options(mp)
    add_gcp_options(mp)
    add_verbosity_options(mp)
    mp.set_defaults(func=_cmd_map)


def check_image_source(images: str) -> None:
    """An image folder or a video file, else an error before any workspace is made."""
    from photogram.io.video import is_video_file

    path = Path(images)
    if not path.exists():
        raise FileNotFoundError(f"{images}: no such image folder or video file")
    if not path.is_dir() and not is_video_file(images):
        raise ValueError(f"{images}: not a folder of images nor a video file")


def check_gcp_file(config) -> None:
    """Read the config's GCP file once, so that a malformed one fails (ValueError naming the file and
    line) before any stage runs."""
    if config.georeferencing.gcp_file:
        from photogram.georef import read_gcp_file

        read_gcp_file(config.georeferencing.gcp_file)


def print_georeference(summary: dict | None) -> None:
    """The control-point table of the georeferencing summary (nothing for GPS or none)."""
    if summary and summary.get("table"):
        print(f"  georeference: {summary.get('method')}")
        for line in summary["table"]:
            print("  " + line)


def workspace_config(workspace):
    """The config a workspace was made with: its ``config.yaml``; for a workspace from before that file,
    the defaults with the camera file its features stage recorded."""
    from photogram.config import PipelineConfig, read_workspace_config

    saved = read_workspace_config(workspace.root)
    if saved is not None:
        return saved
    info = (workspace.stage_record("features") or {}).get("info") or {}
    config = PipelineConfig()
    return config.override({"features.camera_file": info["camera_file"]}) if info.get("camera_file") else config


def _cmd_reconstruct(args: argparse.Namespace) -> int:
    if getattr(args, "given_matches", None) or getattr(args, "report_stages", False):
        if not args.given_matches:
            raise ValueError("--report-stages needs --given-matches DIR")
        from photogram.commands.given_matches import reconstruct_given_matches

        return reconstruct_given_matches(args)
    if args.images is None:
        raise ValueError("give the image folder (or --given-matches DIR)")

    from photogram.io.workspace import Workspace

    check_image_source(args.images)  # before the workspace is made: a mistyped path leaves nothing behind
    config = config_from_args(args)  # a bad --config file fails before the workspace is made, too
    check_gcp_file(config)  # and a malformed GCP file, before hours of matching
    setup_logging(args, args.output)
    from photogram._kernels import RECONSTRUCTION_GROUPS, warm_kernels

    warm_kernels(RECONSTRUCTION_GROUPS)  # compiled once, announced, before any worker starts (first run only)
    with Workspace(args.output) as ws, ws.exclusive("photogram reconstruct"):
        return _reconstruct_in(ws, args, config)


def _reconstruct_in(ws, args: argparse.Namespace, config) -> int:
    from photogram.io.video import extract_video_frames, is_video_file
    from photogram.pipeline import reconstruct

    images, video_seconds = args.images, None
    if is_video_file(args.images):  # frames sampled into the workspace, then matched in sequence
        start = time.perf_counter()
        rule = ({"every_seconds": args.frame_every} if args.frame_every else {"every_n": args.frame_step}
                if args.frame_step else {"min_motion_px": args.frame_motion})
        frames = extract_video_frames(args.images, Path(args.output) / "images", **rule)
        how = ", ".join(f"{k} {v}" for k, v in rule.items())
        print(f"photogram reconstruct: {len(frames)} frames of {args.images} ({how})")
        images = str(Path(args.output) / "images")
        from photogram.config import MatchConfig

        chosen = args.pairs is not None or args.pairs_file or config.matching.pairs != MatchConfig.pairs
        if not chosen:  # neither the options nor the --config file chose the pairs
            config = config.override({"matching.pairs": "sequential"})
        video_seconds = time.perf_counter() - start
    result = reconstruct(images, ws, config, overwrite=args.overwrite)
    if result.dense is not None:
        from photogram.commands.dense import print_dense_report

        print_dense_report(result.dense, f"{args.output}/dense/{config.dense.model}", result.mesh)
    if result.report_path is not None:
        print(f"photogram reconstruct: report {result.report_path}")
    elif result.report_error is not None:
        print(f"photogram reconstruct: warning: no report: {result.report_error}", file=sys.stderr)
    names = {i: r.name for i, r in ws.db.images().items()}
    print_models(result.models, result.mapping, args.output, names)
    print_georeference(result.georeference)
    for line in getattr(result.mapping, "lines", list)():  # the uncalibrated route's stages and recovered K
        print("  " + line)
    if result.thermal is not None:
        from photogram.thermal.stage import thermal_summary_lines

        for line in thermal_summary_lines(result.thermal):
            print("  " + line)
    for name, reason in sorted(result.features.failed.items()):
        print(f"  skipped {name}: {reason}")
    seconds = ({"video": video_seconds} if video_seconds is not None else {}) | result.seconds
    print("  time: " + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()))
    return 0 if result.models else 1


def _cmd_features(args: argparse.Namespace) -> int:
    from photogram.config import save_config
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features

    check_image_source(args.images)
    config = config_from_args(args)
    setup_logging(args, args.output)
    with Workspace(args.output) as ws, ws.exclusive("photogram features"):
        report = run_features(ws, config, args.images, overwrite=args.overwrite)
        save_config(ws.root, config)
    print(f"photogram features: {report.processed} images processed, {report.skipped} already done, "
          f"{len(report.failed)} skipped, {report.seconds:.1f} s")
    for name, reason in sorted(report.failed.items()):
        print(f"  skipped {name}: {reason}")
    return 0


def _continue_workspace(args: argparse.Namespace, stage: str, run):
    """Run one later stage on an existing workspace: its lock and log, the earlier stages checked, the
    workspace's config with the options given over it, ``run(workspace, config)``, the config saved back.
    Returns (the stage's report, image id -> name)."""
    from photogram.config import save_config
    from photogram.io.workspace import Workspace
    from photogram.pipeline import require_stages

    with Workspace(args.workspace, must_exist=True) as ws, ws.exclusive(f"photogram {args.command}"):
        setup_logging(args, args.workspace)
        require_stages(ws, stage)
        config = config_from_args(args, workspace_config(ws))
        report = run(ws, config)
        save_config(ws.root, config)
        return report, {i: r.name for i, r in ws.db.images().items()}


def _cmd_match(args: argparse.Namespace) -> int:
    from photogram.pipeline import run_matching

    report, _ = _continue_workspace(args, "matching", run_matching)
    print(f"photogram match: {report.processed} pairs matched and verified, {report.skipped} already done, "
          f"{report.seconds:.1f} s")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from photogram.pipeline import run_georeferencing, run_mapping

    georeference: dict = {}

    def mapping_and_georeferencing(ws, config):
        check_gcp_file(config)
        report = run_mapping(ws, config, images=args.images)
        if report.models:
            georeference.update(run_georeferencing(ws, config, models=report.models).summary)
        return report

    report, names = _continue_workspace(args, "mapping", mapping_and_georeferencing)
    print_models(report.models, report.mapping, args.workspace, names)
    print_georeference(georeference)
    for line in getattr(report.mapping, "lines", list)():  # the uncalibrated route's stages and recovered K
        print("  " + line)
    return 0 if report.models else 1
