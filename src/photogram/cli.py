"""``photogram <command>``: thin wrappers over the library. Only this module turns errors into exit codes."""

from __future__ import annotations

import argparse
import importlib
import sys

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
    fixed = getattr(args, "fix_intrinsics", False) or (getattr(args, "camera", None) is not None
                                                       and not getattr(args, "refine_intrinsics", False))
    mapper = dataclasses.replace(MapperOptions(), refine_focal=not fixed, refine_extra=not fixed,
                                 refine_principal_point=getattr(args, "refine_principal_point", False),
                                 max_reproj_error_px=getattr(args, "max_reproj_error", None)
                                 or MapperOptions.max_reproj_error_px, seed=getattr(args, "seed", 0))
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
        logging.getLogger("photogram").info("photogram %s", " ".join(sys.argv[1:]) or args.command)
    for noisy in ("numba", "matplotlib", "PIL"):
        logging.getLogger(noisy).setLevel(logging.WARNING)


def _cmd_reconstruct(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    if getattr(args, "given_matches", None) or getattr(args, "report_stages", False):
        if not args.given_matches:
            raise ValueError("--report-stages needs --given-matches DIR")
        from photogram.commands.given_matches import reconstruct_given_matches

        return reconstruct_given_matches(args)
    if args.images is None:
        raise ValueError("give the image folder (or --given-matches DIR)")

    from photogram.io.workspace import Workspace
    from photogram.pipeline import mapping_route, run_features, run_mapping, run_matching

    _logging(args, args.output)
    timings = {}
    from photogram.io.video import extract_video_frames, is_video_file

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
    with Workspace(args.output) as ws:
        start = time.perf_counter()
        report = run_features(ws, args.images, features, gps_accuracy=_gps_accuracy(args))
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

    _logging(args, args.output)
    with Workspace(args.output) as ws:
        report = run_features(ws, args.images, _configs(args)[0], gps_accuracy=_gps_accuracy(args))
    print(f"photogram features: {report.processed} images processed, {report.skipped} already done, "
          f"{len(report.failed)} skipped, {report.seconds:.1f} s")
    for name, reason in sorted(report.failed.items()):
        print(f"  skipped {name}: {reason}")
    return 0


def _cmd_match(args: argparse.Namespace) -> int:
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_matching

    _logging(args, args.workspace)
    with Workspace(args.workspace) as ws:
        report = run_matching(ws, _configs(args)[1])
    print(f"photogram match: {report.processed} pairs matched and verified, {report.skipped} already done, "
          f"{report.seconds:.1f} s")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from photogram.io.workspace import Workspace
    from photogram.pipeline import run_mapping

    _logging(args, args.workspace)
    with Workspace(args.workspace) as ws:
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

    parser = argparse.ArgumentParser(prog="photogram", description="Photogrammetry from photographs, on the CPU.")
    parser.add_argument("--version", action="version", version=f"photogram {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the embedded synthetic reconstruction demo")
    demo.add_argument("--two-view", action="store_true", help="the two-view geometry demo instead")
    demo.add_argument("--views", type=int, default=10, help="rendered views (default 10)")
    demo.add_argument("--workspace", default=None, help="keep the images and workspace here")
    demo.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    demo.add_argument("--points", type=int, default=500, help="number of matches (default 500)")
    demo.add_argument("--noise", type=float, default=0.5, help="pixel noise sigma (default 0.5)")
    demo.add_argument("--outliers", type=float, default=0.4, help="outlier fraction (default 0.4)")
    demo.set_defaults(func=_cmd_demo)

    def feature_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--camera", default=None, help="known intrinsics file (COLMAP camera line, OpenCV YAML, K)")
        p.add_argument("--camera-per-image", action="store_true", help="one camera per image instead of shared")
        p.add_argument("--max-image-size", type=int, default=1600, help="longest side for feature detection")
        p.add_argument("--max-features", type=int, default=8192, help="features per image")
        p.add_argument("--features", choices=("sift", "harris", "liop"), default="sift",
                       help="detector: SIFT, Harris corners with SIFT descriptors, or DoG keypoints with LIOP "
                            "descriptors (intensity order: suits thermal images)")
        p.add_argument("--dsp", action="store_true",
                       help="domain-size pooled SIFT descriptors (slower; more matches across wide baselines)")
        from photogram.thermal.options import add_thermal_arguments

        add_thermal_arguments(p)
        p.add_argument("--gps-accuracy", default=None, metavar="S|H,V|E,N,U",
                       help="GPS standard deviation in metres of the EXIF positions (pose priors): one value, "
                            "horizontal,vertical or east,north,up (default 2,2,4)")

    def verbosity_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--seed", type=int, default=0,
                       help="RANSAC seed (default 0): the same seed and input give byte-identical models")
        p.add_argument("--quiet", action="store_true", help="no progress bars or log")
        p.add_argument("--verbose", action="store_true", help="debug log (every image and pair)")

    def workers_option(p: argparse.ArgumentParser) -> None:
        p.add_argument("--workers", type=int, default=0,
                       help="feature extraction and matching processes (0: one per core)")
        p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run extraction and matching on this Dask scheduler (tcp://host:8786; the workers "
                            "need photogram and the same paths)")
        p.add_argument("--dask-local", type=int, default=None, metavar="N",
                       help="run extraction and matching on a local Dask cluster of N worker processes")

    def match_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--pairs", type=_pair_spec, default=None,
                       help="pair pattern: exhaustive, sequential[:W], gps:K[:RADIUS_M] (K nearest by GPS), "
                            "retrieval:K (visual words), or a '+' union such as gps:8+retrieval:5 (default: "
                            "exhaustive for a folder, sequential for a video)")
        p.add_argument("--window", type=int, default=10, help="sequential matching window")
        p.add_argument("--ratio", type=float, default=0.8, help="Lowe's ratio test threshold (default 0.8)")
        p.add_argument("--pairs-file", default=None, help="match only these image-name pairs (one pair per line)")
        p.add_argument("--guided-matching", action="store_true",
                       help="re-match unmatched keypoints inside the epipolar band of each verified pair")

    rec = commands.add_parser("reconstruct", help="features, matching, verification and incremental mapping")
    rec.add_argument("images", nargs="?",
                     help="folder of images, or a video file (frames sampled into WORKSPACE/images)")
    rec.add_argument("-o", "--output", required=True, help="workspace folder (created; re-runs resume)")
    video = rec.add_argument_group("video input (at most one rule; default --frame-motion 30)")
    video.add_argument("--frame-motion", type=float, default=30.0,
                       help="keep a frame when the median image motion since the last kept one exceeds this (px)")
    video.add_argument("--frame-every", type=float, default=None, help="keep one frame every this many seconds")
    video.add_argument("--frame-step", type=int, default=None, help="keep every n-th frame")
    rec.add_argument("--given-matches", default=None, help="use the matching*.txt files of this folder (course format)")
    rec.add_argument("--report-stages", action="store_true",
                     help="with --given-matches: the classical pipeline and its per-step error table")
    feature_options(rec)
    match_options(rec)
    workers_option(rec)
    rec.add_argument("--refine-intrinsics", action="store_true", help="refine a known camera in bundle adjustment")
    rec.add_argument("--refine-principal-point", action="store_true",
                     help="refine the principal point too (needs a well-spread, converging set of views)")
    rec.add_argument("--max-reproj-error", type=float, default=None, metavar="PX",
                     help="observations reprojecting further are dropped after each adjustment (default: the "
                          "mapper's 4 px, as COLMAP's; accurate features allow 1.5-2)")
    rec.add_argument("--no-gps-priors", action="store_true",
                     help="map without the EXIF GPS priors (the model is still georegistered to them by a Sim3)")
    rec.add_argument("--no-report", action="store_true", help="do not write WORKSPACE/report.html at the end")
    rec.add_argument("--intrinsics", choices=("auto", "unknown", "exif"), default="auto",
                     help="unknown: projective reconstruction + auto-calibration + self-calibrating BA; exif: EXIF (or "
                          "default) focal prior + self-calibrating BA; auto (default): by what the images carry")
    verbosity_options(rec)
    rec.add_argument("--dense", action="store_true", help="then depth maps, fused points and a mesh (photogram dense)")
    importlib.import_module("photogram.commands.dense").add_dense_options(rec)
    rec.set_defaults(func=_cmd_reconstruct)

    fe = commands.add_parser("features", help="stage 1: detect and describe features into a workspace")
    fe.add_argument("images", help="folder of images")
    fe.add_argument("-o", "--output", required=True, help="workspace folder")
    feature_options(fe)
    workers_option(fe)
    verbosity_options(fe)
    fe.set_defaults(func=_cmd_features)

    ma = commands.add_parser("match", help="stage 2: match and verify image pairs of a workspace")
    ma.add_argument("workspace")
    match_options(ma)
    workers_option(ma)
    verbosity_options(ma)
    ma.set_defaults(func=_cmd_match)

    mp = commands.add_parser("map", help="stage 3: incremental mapping of a workspace")
    mp.add_argument("workspace")
    mp.add_argument("--images", default=None, help="image folder for point colours (default: the features stage's)")
    mp.add_argument("--fix-intrinsics", action="store_true", help="keep the cameras' intrinsics fixed")
    mp.add_argument("--no-gps-priors", action="store_true", help="map without the EXIF GPS priors")
    verbosity_options(mp)
    mp.set_defaults(func=_cmd_map)

    ev = commands.add_parser("evaluate", help="compare a model with ground-truth cameras")
    ev.add_argument("workspace", help="workspace (or a model folder)")
    ev.add_argument("--gt", required=True,
                    help="strecha:DIR | middlebury:PAR | nerf:JSON | colmap:DIR | metashape:CAMERAS.xml")
    ev.add_argument("--model", type=int, default=0, help="model index in the workspace (default 0)")
    ev.add_argument("--json", action="store_true", help="print JSON")
    ev.set_defaults(func=_cmd_evaluate)
    for name in COMMAND_MODULES:
        importlib.import_module(f"photogram.commands.{name}").register(commands)
    return parser


def _pair_spec(text: str) -> str:
    from photogram.features.pairs import parse_pair_spec

    try:
        parse_pair_spec(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text


def _gps_accuracy(args: argparse.Namespace):
    from photogram.geo import parse_gps_accuracy

    return parse_gps_accuracy(getattr(args, "gps_accuracy", None))


def main(argv: list[str] | None = None) -> int:
    import contextlib

    args = build_parser().parse_args(argv)
    try:
        from photogram.executor import executor_from_options, use_executor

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
        print(f"photogram {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
