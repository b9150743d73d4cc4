"""``photogram <command>``: thin wrappers over the library. Only this module turns errors into exit codes."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
import traceback

# modules of photogram.commands, each with register(commands); one line per command family
COMMAND_MODULES: tuple[str, ...] = ("calibrate", "undistort", "homography", "mosaic", "report", "dense",
                                    "georegister", "radiance")


def _cmd_demo(args: argparse.Namespace) -> int:
    from photogram.demo import run_demo, run_reconstruction_demo

    if not args.two_view:
        print(f"photogram demo: rendering a textured room from {args.views} cameras, then reconstructing it "
              "(features, matching, verification, incremental mapping, bundle adjustment)")
        evaluation, rec, seconds, root = run_reconstruction_demo(args.workspace, args.views, args.seed)
        print(f"  model: {len(rec.registered_image_ids())} images, {len(rec.points3d)} points, mean reprojection "
              f"error {rec.mean_reprojection_error():.3f} px" + (f"; workspace {root}" if root else ""))
        print("  against the ground truth:")
        print(evaluation.table())
        print("  time: " + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()))
        return 0
    print("photogram demo: synthetic two-view reconstruction (OPENCV camera with distortion, "
          f"{args.points} matches, {args.noise} px noise, {args.outliers:.0%} outliers, seed {args.seed})")
    # the first call compiles the numba kernels (cached on disk afterwards)
    report = run_demo(seed=args.seed, num_points=args.points, noise_px=args.noise, outlier_ratio=args.outliers)
    for line in report.lines():
        print("  " + line)
    return 0


def _configs(args: argparse.Namespace):
    """(FeatureConfig, MatchConfig, MapperOptions) from the command-line options present in ``args``."""
    import dataclasses

    from photogram.features.harris import HarrisOptions
    from photogram.features.matching import MatchingOptions
    from photogram.features.sift import SiftOptions
    from photogram.pipeline import FeatureConfig, MatchConfig
    from photogram.sfm.incremental import MapperOptions
    from photogram.thermal.options import thermal_preprocess_options

    size, count = getattr(args, "max_image_size", 1600), getattr(args, "max_features", 8192)
    dsp = getattr(args, "dsp", False)
    features = FeatureConfig(sift=SiftOptions(max_image_size=size, max_num_features=count, domain_size_pooling=dsp),
                             detector=getattr(args, "features", "sift"),
                             harris=HarrisOptions(max_image_size=size, max_num_features=count,
                                                  domain_size_pooling=dsp),
                             camera_file=getattr(args, "camera", None),
                             single_camera=not getattr(args, "camera_per_image", False),
                             num_workers=getattr(args, "workers", 0), thermal=thermal_preprocess_options(args))
    pairs_file = getattr(args, "pairs_file", None)
    matching = MatchConfig(pairs="file" if pairs_file else getattr(args, "pairs", None) or "exhaustive",
                           sequential_window=getattr(args, "window", 10), pairs_file=pairs_file,
                           num_workers=getattr(args, "workers", 0), guided=getattr(args, "guided_matching", False),
                           matching=MatchingOptions(ratio=getattr(args, "ratio", 0.8)), seed=getattr(args, "seed", 0))
    known = getattr(args, "camera", None) is not None or getattr(args, "known_camera", False)
    fixed = getattr(args, "fix_intrinsics", False) or (known and not getattr(args, "refine_intrinsics", False))
    max_error = getattr(args, "max_reproj_error", None)
    mapper = dataclasses.replace(MapperOptions(), refine_focal=not fixed, refine_extra=not fixed,
                                 refine_principal_point=getattr(args, "refine_principal_point", False),
                                 max_reproj_error_px=MapperOptions.max_reproj_error_px if max_error is None
                                 else max_error, seed=getattr(args, "seed", 0))
    return features, matching, mapper


def _print_models(models, mapping, where, names: dict[int, str] | None = None) -> None:
    """The final summary table: one row per model, then the unregistered images with the reason."""
    total = len(mapping.registered) + len(mapping.unregistered_reasons)
    print(f"\nphotogram: {len(models)} model(s) in {where}/sparse")
    if models:
        print(f"  {'model':>5} {'images':>9} {'points':>8} {'observations':>12} {'track length':>12} "
              f"{'reproj. error (px)':>18}")
    for k, rec in enumerate(models):
        print(f"  {k:>5} {len(rec.registered_image_ids()):>4}/{total:<4} {len(rec.points3d):>8} "
              f"{rec.num_observations:>12} {rec.mean_track_length():>12.2f} {rec.mean_reprojection_error():>18.3f}")
    names = names or {}
    for image_id, reason in sorted(mapping.unregistered_reasons.items()):
        print(f"  unregistered image {names.get(image_id, image_id)}: {reason}")


def _logging(args: argparse.Namespace, workspace: str | None = None) -> None:
    """Terminal log (INFO, DEBUG with --verbose, none with --quiet) and, for a workspace, every message at
    DEBUG level appended to ``WORKSPACE/logs/photogram.log``."""
    import logging
    from pathlib import Path

    from photogram.progress import set_progress

    root = logging.getLogger()
    root.setLevel(logging.DEBUG)
    for old in [h for h in root.handlers if h.name in ("photogram-console", "photogram-file")]:
        root.removeHandler(old)  # main() may run several times in one process (tests)
        old.close()
    if getattr(args, "quiet", False):
        set_progress(False)
    else:
        console = logging.StreamHandler()
        console.name = "photogram-console"
        console.setLevel(logging.DEBUG if getattr(args, "verbose", False) else logging.INFO)
        console.setFormatter(logging.Formatter("%(message)s"))
        root.addHandler(console)
    if workspace is not None:
        logs = Path(workspace) / "logs"
        try:
            logs.mkdir(parents=True, exist_ok=True)
            handler = logging.FileHandler(logs / "photogram.log", encoding="utf-8")
        except OSError as err:  # a read-only workspace still runs, without its log file
            print(f"photogram: warning: no log file in {logs}: {err}", file=sys.stderr)
            return
        handler.name = "photogram-file"
        handler.setLevel(logging.DEBUG)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        root.addHandler(handler)
        logging.getLogger("photogram").debug("photogram %s", " ".join(sys.argv[1:]) or args.command)
    for noisy in ("numba", "matplotlib", "PIL"):
        logging.getLogger(noisy).setLevel(logging.WARNING)


def _cmd_reconstruct(args: argparse.Namespace) -> int:
    if getattr(args, "given_matches", None) or getattr(args, "report_stages", False):
        if not args.given_matches:
            raise ValueError("--report-stages needs --given-matches DIR")
        from photogram.commands.given_matches import reconstruct_given_matches

        return reconstruct_given_matches(args)
    if args.images is None:
        raise ValueError("give the image folder (or --given-matches DIR)")

    from photogram.io.workspace import Workspace

    _check_image_source(args.images)  # before the workspace is made: a mistyped path leaves nothing behind
    _logging(args, args.output)
    from photogram._kernels import RECONSTRUCTION_GROUPS, warm_kernels

    warm_kernels(RECONSTRUCTION_GROUPS)  # compiled once, announced, before any worker starts (first run only)
    timings = {}
    with Workspace(args.output) as ws, ws.exclusive("photogram reconstruct"):
        return _reconstruct_in(ws, args, timings)


def _check_image_source(images: str) -> None:
    from pathlib import Path

    from photogram.io.video import is_video_file

    path = Path(images)
    if not path.exists():
        raise FileNotFoundError(f"{images}: no such image folder or video file")
    if not path.is_dir() and not is_video_file(images):
        raise ValueError(f"{images}: not a folder of images nor a video file")


def _reconstruct_in(ws, args: argparse.Namespace, timings: dict) -> int:
    import time
    from pathlib import Path

    from photogram.io.video import extract_video_frames, is_video_file
    from photogram.pipeline import mapping_route, run_features, run_mapping, run_matching

    if is_video_file(args.images):  # frames sampled into the workspace, then matched in sequence
        start = time.perf_counter()
        rule = ({"every_seconds": args.frame_every} if args.frame_every else {"every_n": args.frame_step}
                if args.frame_step else {"min_motion_px": args.frame_motion})
        frames = extract_video_frames(args.images, Path(args.output) / "images", **rule)
        how = ", ".join(f"{k} {v}" for k, v in rule.items())
        print(f"photogram reconstruct: {len(frames)} frames of {args.images} ({how})")
        args.images = str(Path(args.output) / "images")
        if args.pairs is None:
            args.pairs = "sequential"
        timings["video"] = time.perf_counter() - start
    features, matching, mapper = _configs(args)
    start = time.perf_counter()
    report = run_features(ws, args.images, features, gps_accuracy=args.gps_accuracy, overwrite=args.overwrite)
    timings["features"] = time.perf_counter() - start
    start = time.perf_counter()
    run_matching(ws, matching)
    timings["matching"] = time.perf_counter() - start
    start = time.perf_counter()
    _, route_mapper = mapping_route(ws, args.intrinsics, args.camera)
    models, mapping = run_mapping(ws, mapper, image_dir=args.images, mapper=route_mapper,
                                  gps_priors=not args.no_gps_priors)
    timings["mapping"] = time.perf_counter() - start
    thermal_lines: list[str] = []
    if features.thermal is not None and models:  # per-point temperatures, reports/thermal.json
        from photogram.thermal.stage import run_thermal_for_cli

        start = time.perf_counter()
        thermal_lines = run_thermal_for_cli(ws, args, models, features.thermal, report.failed)
        timings["thermal"] = time.perf_counter() - start
    names = {i: r.name for i, r in ws.db.images().items()}
    if getattr(args, "dense", False) and models:  # depth maps, fused points, mesh of model 0
        from photogram.commands.dense import dense_config, print_dense_report
        from photogram.dense.pipeline import run_dense

        start = time.perf_counter()
        dense_report = run_dense(args.output, dense_config(args), 0, args.images)
        timings["dense"] = time.perf_counter() - start
        print_dense_report(dense_report, f"{args.output}/dense/0")
    if not args.no_report:
        from photogram.report import write_report

        try:
            print(f"photogram reconstruct: report {write_report(args.output, image_dir=args.images)}")
        except (OSError, ValueError) as err:  # the model is written; a failed report loses nothing
            print(f"photogram reconstruct: warning: no report: {err}", file=sys.stderr)
    _print_models(models, mapping, args.output, names)
    for line in getattr(mapping, "lines", list)():  # the uncalibrated route's stages and recovered K
        print("  " + line)
    for line in thermal_lines:
        print("  " + line)
    for name, reason in sorted(report.failed.items()):
        print(f"  skipped {name}: {reason}")
    print("  time: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()))
    return 0 if models else 1


def _cmd_features(args: argparse.Namespace) -> int:
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_features

    _check_image_source(args.images)
    _logging(args, args.output)
    with Workspace(args.output) as ws, ws.exclusive("photogram features"):
        report = run_features(ws, args.images, _configs(args)[0], gps_accuracy=args.gps_accuracy,
                              overwrite=args.overwrite)
    print(f"photogram features: {report.processed} images processed, {report.skipped} already done, "
          f"{len(report.failed)} skipped, {report.seconds:.1f} s")
    for name, reason in sorted(report.failed.items()):
        print(f"  skipped {name}: {reason}")
    return 0


def _cmd_match(args: argparse.Namespace) -> int:
    from photogram.io.workspace import Workspace
    from photogram.pipeline import require_stages, run_matching

    with Workspace(args.workspace, must_exist=True) as ws, ws.exclusive("photogram match"):
        _logging(args, args.workspace)
        require_stages(ws, "matching")
        report = run_matching(ws, _configs(args)[1])
    print(f"photogram match: {report.processed} pairs matched and verified, {report.skipped} already done, "
          f"{report.seconds:.1f} s")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from photogram.io.workspace import Workspace
    from photogram.pipeline import require_stages, run_mapping

    with Workspace(args.workspace, must_exist=True) as ws, ws.exclusive("photogram map"):
        _logging(args, args.workspace)
        require_stages(ws, "mapping")
        features_info = (ws.stage_record("features") or {}).get("info") or {}
        args.known_camera = bool(features_info.get("camera_file"))
        models, mapping = run_mapping(ws, _configs(args)[2], image_dir=args.images,
                                      gps_priors=not args.no_gps_priors)
        names = {i: r.name for i, r in ws.db.images().items()}
    _print_models(models, mapping, args.workspace, names)
    return 0 if models else 1


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from photogram.evaluation import evaluate, read_ground_truth
    from photogram.io.atomic import atomic_write_text
    from photogram.io.colmap_model import read_model

    root = Path(args.workspace)
    in_workspace = (root / "sparse").is_dir()
    model = root / "sparse" / str(args.model) if in_workspace else root
    result = evaluate(read_model(model), read_ground_truth(args.gt))
    print(result.to_json() if args.json else f"photogram evaluate {model} against {args.gt}\n{result.table()}")
    if in_workspace and (root / "reports").is_dir():  # the report shows it
        import json

        doc = {"title": f"Evaluation against {args.gt} (model {args.model})", **json.loads(result.to_json()),
               "table": result.table().splitlines()}
        try:
            atomic_write_text(root / "reports" / "evaluation.json", json.dumps(doc, indent=1))
        except OSError as err:
            print(f"photogram evaluate: warning: could not write {root / 'reports' / 'evaluation.json'}: {err}",
                  file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    from photogram import __version__
    from photogram.commands._common import (
        float_range,
        int_range,
        nonnegative_float,
        nonnegative_int,
        positive_float,
        positive_int,
        unit_interval_float,
    )

    parser = argparse.ArgumentParser(prog="photogram", description="Photogrammetry from photographs, on the CPU.")
    parser.add_argument("--version", action="version", version=f"photogram {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = commands.add_parser("demo", help="run the embedded synthetic reconstruction demo")
    demo.add_argument("--two-view", action="store_true", help="the two-view geometry demo instead")
    demo.add_argument("--views", type=int_range(3, 200), default=10, help="rendered views, 3..200 (default 10)")
    demo.add_argument("--workspace", default=None, help="keep the images and workspace here (default: a temporary "
                                                        "folder, removed at the end)")
    demo.add_argument("--seed", type=nonnegative_int, default=0, help="random seed (default 0)")
    demo.add_argument("--points", type=int_range(8), default=500, help="two-view demo: number of matches (default "
                                                                        "500)")
    demo.add_argument("--noise", type=nonnegative_float, default=0.5, help="two-view demo: pixel noise sigma "
                                                                            "(default 0.5)")
    demo.add_argument("--outliers", type=float_range(0, 1, inclusive=(True, False)), default=0.4,
                      help="two-view demo: outlier fraction in [0, 1) (default 0.4)")
    demo.set_defaults(func=_cmd_demo)

    def feature_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--camera", default=None, metavar="FILE",
                       help="known intrinsics for every image: a COLMAP cameras.txt line, an OpenCV YAML/XML "
                            "calibration, an Agisoft Metashape calibration XML, a Strecha .camera, a Middlebury "
                            "_par.txt or a 3x3 K text file (a file with an image size is rescaled to the images)")
        p.add_argument("--camera-per-image", action="store_true", help="one camera per image instead of shared")
        p.add_argument("--max-image-size", type=nonnegative_int, default=1600, metavar="PX",
                       help="longest image side for feature detection, in pixels (default 1600; 0: full size)")
        p.add_argument("--max-features", type=positive_int, default=8192, metavar="N",
                       help="features per image at most (default 8192)")
        p.add_argument("--features", choices=("sift", "harris", "liop"), default="sift",
                       help="detector (default sift): SIFT, Harris corners with SIFT descriptors, or DoG keypoints "
                            "with LIOP descriptors (intensity order: suits thermal images)")
        p.add_argument("--dsp", action="store_true",
                       help="domain-size pooled SIFT descriptors (slower; more matches across wide baselines)")
        from photogram.thermal.options import add_thermal_arguments

        add_thermal_arguments(p)
        p.add_argument("--gps-accuracy", type=_gps_accuracy, default=None, metavar="S|H,V|E,N,U",
                       help="GPS standard deviation in metres of the EXIF positions (pose priors): one value, "
                            "horizontal,vertical or east,north,up (default 2,2,4)")
        p.add_argument("--overwrite", action="store_true",
                       help="the workspace belongs to another image folder: empty it and start this project")

    def verbosity_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--seed", type=nonnegative_int, default=0,
                       help="RANSAC seed (default 0): the same seed and input give byte-identical models")
        p.add_argument("--quiet", action="store_true", help="no progress bars or log")
        p.add_argument("--verbose", action="store_true", help="debug log (every image and pair)")

    def workers_option(p: argparse.ArgumentParser) -> None:
        p.add_argument("--workers", type=nonnegative_int, default=0, metavar="N",
                       help="feature extraction and matching processes (default 0: one per core)")
        p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run extraction and matching on this Dask scheduler (tcp://host:8786; the workers "
                            "need photogram and the same paths)")
        p.add_argument("--dask-local", type=positive_int, default=None, metavar="N",
                       help="run extraction and matching on a local Dask cluster of N worker processes")

    def match_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--pairs", type=_pair_spec, default=None,
                       help="pair pattern: exhaustive, sequential[:W], gps:K[:RADIUS_M] (K nearest by GPS), "
                            "retrieval:K (visual words), or a '+' union such as gps:8+retrieval:5 (default: "
                            "exhaustive for a folder, sequential for a video)")
        p.add_argument("--window", type=positive_int, default=10, metavar="W",
                       help="with --pairs sequential: each image is matched with the next W (default 10)")
        p.add_argument("--ratio", type=unit_interval_float(), default=0.8,
                       help="Lowe's ratio test threshold in (0, 1] (default 0.8; 1: no ratio test)")
        p.add_argument("--pairs-file", type=_existing_file, default=None, metavar="FILE",
                       help="match only these image-name pairs (one pair per line)")
        p.add_argument("--guided-matching", action="store_true",
                       help="re-match unmatched keypoints inside the epipolar band of each verified pair")

    def intrinsics_options(p: argparse.ArgumentParser) -> None:
        group = p.add_mutually_exclusive_group()
        group.add_argument("--refine-intrinsics", action="store_true",
                           help="refine focal length and distortion in bundle adjustment, also of a known camera "
                                "(default: refined, unless --camera gave them)")
        group.add_argument("--fix-intrinsics", action="store_true",
                           help="keep the cameras' intrinsics fixed (default with --camera)")
        p.add_argument("--refine-principal-point", action="store_true",
                       help="refine the principal point too (needs a well-spread, converging set of views)")
        p.add_argument("--max-reproj-error", type=positive_float, default=None, metavar="PX",
                       help="observations reprojecting further are dropped after each adjustment (default: the "
                            "mapper's 4 px, as COLMAP's; accurate features allow 1.5-2)")
        p.add_argument("--no-gps-priors", action="store_true",
                       help="map without the EXIF GPS priors (the model is still georegistered to them by a Sim3)")

    rec = commands.add_parser(
        "reconstruct", help="features, matching, verification and mapping (every stage, resumable)",
        usage="photogram reconstruct IMAGES -o WORKSPACE [options]\n"
              "       photogram reconstruct --given-matches DIR -o WORKSPACE [options]")
    rec.add_argument("images", nargs="?", metavar="IMAGES",
                     help="folder of images, or a video file (frames sampled into WORKSPACE/images); required "
                          "unless --given-matches")
    rec.add_argument("-o", "--output", required=True, metavar="WORKSPACE",
                     help="workspace folder (created; re-runs resume)")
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
    feature_options(rec)
    match_options(rec)
    workers_option(rec)
    intrinsics_options(rec)
    rec.add_argument("--no-report", action="store_true", help="do not write WORKSPACE/report.html at the end")
    rec.add_argument("--intrinsics", choices=("auto", "unknown", "exif"), default="auto",
                     help="unknown: projective reconstruction + auto-calibration + self-calibrating BA; exif: EXIF (or "
                          "default) focal prior + self-calibrating BA; auto (default): by what the images carry")
    verbosity_options(rec)
    rec.add_argument("--dense", action="store_true", help="then depth maps, fused points and a mesh (photogram dense)")
    importlib.import_module("photogram.commands.dense").add_dense_options(rec)
    rec.set_defaults(func=_cmd_reconstruct)

    fe = commands.add_parser("features", help="stage 1: detect and describe features into a workspace")
    fe.add_argument("images", metavar="IMAGES", help="folder of images")
    fe.add_argument("-o", "--output", required=True, metavar="WORKSPACE", help="workspace folder (created)")
    feature_options(fe)
    workers_option(fe)
    verbosity_options(fe)
    fe.set_defaults(func=_cmd_features)

    ma = commands.add_parser("match", help="stage 2: match and verify image pairs of a workspace")
    ma.add_argument("workspace", metavar="WORKSPACE", help="a workspace made by `photogram features`")
    match_options(ma)
    workers_option(ma)
    verbosity_options(ma)
    ma.set_defaults(func=_cmd_match)

    mp = commands.add_parser("map", help="stage 3: incremental mapping of a workspace")
    mp.add_argument("workspace", metavar="WORKSPACE", help="a workspace made by `photogram features` and `match`")
    mp.add_argument("--images", default=None, metavar="DIR",
                    help="image folder for point colours (default: the one the features stage read)")
    intrinsics_options(mp)
    verbosity_options(mp)
    mp.set_defaults(func=_cmd_map)

    ev = commands.add_parser("evaluate", help="compare a model with ground-truth cameras")
    ev.add_argument("workspace", metavar="WORKSPACE", help="workspace (or a model folder)")
    ev.add_argument("--gt", required=True,
                    help="strecha:DIR | middlebury:PAR | nerf:JSON | colmap:DIR | metashape:CAMERAS.xml")
    ev.add_argument("--model", type=nonnegative_int, default=0, help="model index in the workspace (default 0)")
    ev.add_argument("--json", action="store_true", help="print JSON")
    ev.set_defaults(func=_cmd_evaluate)
    for name in COMMAND_MODULES:
        importlib.import_module(f"photogram.commands.{name}").register(commands)
    for action in commands._choices_actions:  # `photogram CMD --help` starts with what CMD does
        sub = commands.choices[action.dest]
        if sub.description is None:
            sub.description = action.help[:1].upper() + action.help[1:] + "."
        sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                         help="show the Python traceback of an error")
    _plain_descriptions(parser)
    return parser


def _plain_text(text: str) -> str:
    """A docstring as terminal text: ``code`` and :role:`target` markup reduced to their words."""
    import re

    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    return re.sub(r"``([^`]+)``", r"\1", text)


def _plain_descriptions(parser: argparse.ArgumentParser) -> None:
    """Command descriptions come from module docstrings (reStructuredText); --help shows them as text."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                if sub.description:
                    sub.description = _plain_text(sub.description)
                _plain_descriptions(sub)


def _pair_spec(text: str) -> str:
    from photogram.features.pairs import parse_pair_spec

    try:
        parse_pair_spec(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text


def _existing_file(text: str) -> str:
    from pathlib import Path

    if not Path(text).is_file():
        raise argparse.ArgumentTypeError(f"{text}: {'not a file' if Path(text).exists() else 'no such file'}")
    return text


def _gps_accuracy(text: str):
    from photogram.geo import parse_gps_accuracy

    try:
        return parse_gps_accuracy(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


@contextlib.contextmanager
def _interrupts(command: str):
    """The first Ctrl-C stops the command (KeyboardInterrupt, caught in :func:`main`); a second one while
    it winds down exits at once instead of printing errors of the threads being stopped. Every image's
    features and every pair's matches are committed one transaction each, so either loses nothing."""
    import os
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def again(signum, frame):
        import multiprocessing

        for child in multiprocessing.active_children():  # worker processes must not outlive the run
            child.kill()
        os.write(2, f"\nphotogram {command}: stopped; the work committed so far is kept\n".encode())
        os._exit(130)

    def first(signum, frame):
        signal.signal(signal.SIGINT, again)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, first)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    debug = getattr(args, "debug", False)
    try:
        from photogram.executor import executor_from_options, use_executor

        with _interrupts(args.command):
            executor = executor_from_options(getattr(args, "scheduler", None), getattr(args, "dask_local", None))
            with executor or contextlib.nullcontext(), use_executor(executor):
                return int(args.func(args))
    except KeyboardInterrupt:
        # every image's features and every pair's matches are committed one transaction each: a re-run
        # with the same options resumes where this one stopped
        print(f"\nphotogram {args.command}: interrupted; the work done so far is kept, run the same command "
              "again to resume", file=sys.stderr)
        return 130
    except (ValueError, RuntimeError, OSError, KeyError) as err:
        if debug:
            traceback.print_exc()
        print(f"photogram {args.command}: error: {err}", file=sys.stderr)
        return 1
    except Exception as err:  # a bug: one line, and the traceback on request
        if debug:
            traceback.print_exc()
        print(f"photogram {args.command}: internal error: {type(err).__name__}: {err} (run again with --debug for "
              "the traceback, and please report it)", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
