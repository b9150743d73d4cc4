"""The command-line options of the pipeline stages, and the one function that turns them into a
:class:`photogram.config.PipelineConfig` (:func:`config_from_args`).

Every option defaults to "not given" (``None``): the defaults live in :mod:`photogram.config` only,
and the help text shows them through ``{=section.field}`` placeholders that
:class:`ConfigDefaultsFormatter` fills in when help is printed (so building the parser imports none of
the pipeline). An option given on the command line overrides the field at its dotted path; the base
is the ``--config`` YAML file when given, else the workspace's saved ``config.yaml`` for the commands
that continue a workspace, else the defaults.
"""

from __future__ import annotations

import argparse
import re
from typing import Any

from photogram.commands._common import (
    existing_file,
    float_range,
    int_range,
    nonnegative_int,
    pair_spec,
    positive_float,
    positive_int,
    unit_interval_float,
)

__all__ = ["ConfigDefaultsFormatter", "add_config_option", "add_dense_options", "add_feature_options",
           "add_gcp_options", "add_intrinsics_options", "add_match_options", "add_thermal_options",
           "add_verbosity_options", "add_workers_options", "config_from_args"]

_PLACEHOLDER = re.compile(r"\{=([a-z_.]+)\}")


def _default_text(path: str) -> str:
    """The default of the config field at ``path`` as help text (a section that is None by default, such
    as ``features.thermal``, shows its type's defaults)."""
    import dataclasses
    import typing

    from photogram.config import PipelineConfig, config_to_dict

    value: Any = PipelineConfig()
    for key in path.split("."):
        owner, value = value, getattr(value, key)
        if value is None and dataclasses.is_dataclass(owner):
            hint = typing.get_type_hints(type(owner))[key]
            section = next((a for a in typing.get_args(hint) if dataclasses.is_dataclass(a)), None)
            value = section() if section is not None else None
    value = config_to_dict(value)
    if isinstance(value, list):
        return ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


class ConfigDefaultsFormatter(argparse.HelpFormatter):
    """Help text with ``{=section.field}`` replaced by that field's default in :mod:`photogram.config`."""

    def _expand_help(self, action: argparse.Action) -> str:
        return _PLACEHOLDER.sub(lambda m: _default_text(m.group(1)), super()._expand_help(action))


class ConfigDefaultsRawFormatter(ConfigDefaultsFormatter, argparse.RawDescriptionHelpFormatter):
    """:class:`ConfigDefaultsFormatter` keeping the description's line breaks."""


def use_config_defaults_formatter(parser: argparse.ArgumentParser) -> None:
    """Give a (sub-)parser the placeholder-filling help formatter, keeping a raw description raw."""
    raw = issubclass(parser.formatter_class, argparse.RawDescriptionHelpFormatter)
    parser.formatter_class = ConfigDefaultsRawFormatter if raw else ConfigDefaultsFormatter


# ----------------------------------------------------------------------------------------- options


def add_config_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", type=existing_file, default=None, metavar="FILE",
                   help="settings from this YAML file (see `photogram config --defaults`; options given here "
                        "override it)")


def add_feature_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--camera", default=None, metavar="FILE",
                   help="known intrinsics for every image: a COLMAP cameras.txt line, an OpenCV YAML/XML "
                        "calibration, an Agisoft Metashape calibration XML, a Strecha .camera, a Middlebury "
                        "_par.txt or a 3x3 K text file (a file with an image size is rescaled to the images)")
    p.add_argument("--camera-per-image", action="store_true", default=None,
                   help="one camera per image instead of one per camera model, lens focal length and image size")
    p.add_argument("--sensor-width", type=positive_float, default=None, metavar="MM",
                   help="sensor width in mm along the long image side: the focal length in pixels is then the "
                        "EXIF focal length (mm) / MM x the long side, before the 35 mm equivalent, the focal-plane "
                        "tags and the built-in sensor table (for a camera missing from the table, or wrong tags)")
    p.add_argument("--max-image-size", type=nonnegative_int, default=None, metavar="PX",
                   help="longest image side for feature detection, in pixels (default {=features.sift.max_image_size}; "
                        "0: full size)")
    p.add_argument("--max-features", type=positive_int, default=None, metavar="N",
                   help="keypoint locations per image at most, the largest scales first, each with up to two "
                        "orientations (COLMAP's rule; default {=features.sift.max_num_features})")
    p.add_argument("--features", choices=("sift", "harris", "liop"), default=None,
                   help="detector (default {=features.detector}): SIFT, Harris corners with SIFT descriptors, or "
                        "DoG keypoints with LIOP descriptors (intensity order: suits thermal images)")
    p.add_argument("--dsp", action="store_true", default=None,
                   help="domain-size pooled SIFT descriptors (slower; more matches across wide baselines)")
    add_thermal_options(p)
    p.add_argument("--gps-accuracy", type=_gps_accuracy, default=None, metavar="S|H,V|E,N,U",
                   help="GPS standard deviation in metres of the EXIF positions (pose priors): one value, "
                        "horizontal,vertical or east,north,up (default {=georeferencing.gps_accuracy})")
    p.add_argument("--overwrite", action="store_true",
                   help="the workspace belongs to another image folder: empty it and start this project")


def add_thermal_options(p: argparse.ArgumentParser) -> None:
    """``--thermal``, ``--thermal-preprocess``, ``--thermal-scope``, ``--thermal-clip``, ``--thermal-linear``."""
    from photogram.thermal.preprocess import PREPROCESS_METHODS

    group = p.add_argument_group("thermal images (--thermal)")
    group.add_argument("--thermal", action="store_true", default=None,
                       help="thermal (infrared) images: contrast preprocessing for detection only, per-point "
                            "temperatures in the model (PLY scalar fields) and the consistency report")
    group.add_argument("--thermal-preprocess", choices=PREPROCESS_METHODS, default=None,
                       help="detection image of a thermal image (default {=features.thermal.method}; implies "
                            "--thermal)")
    group.add_argument("--thermal-scope", choices=("image", "sequence"), default=None,
                       help="min-max range per image or over the whole sequence (default {=features.thermal.scope})")
    group.add_argument("--thermal-clip", type=float_range(0, 50, inclusive=(True, False)), default=None,
                       help="percent clipped at each end of the value range before normalising (default "
                            "{=features.thermal.clip_percent})")
    group.add_argument("--thermal-linear", type=float_range(), nargs=2, metavar=("GAIN", "OFFSET"), default=None,
                       help="raw counts to degrees Celsius: T = GAIN * counts + OFFSET (default: keep raw counts)")


def add_verbosity_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=nonnegative_int, default=None,
                   help="RANSAC seed (default {=matching.seed}): the same seed and input give byte-identical models")
    p.add_argument("--quiet", action="store_true", help="no progress bars, only warnings in the log")
    p.add_argument("--verbose", action="store_true", help="debug log (every image and pair)")


def add_workers_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=nonnegative_int, default=None, metavar="N",
                   help="feature extraction and matching processes (default 0: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run extraction and matching on this Dask scheduler (tcp://host:8786; the workers "
                        "need photogram and the same paths)")
    p.add_argument("--dask-local", type=positive_int, default=None, metavar="N",
                   help="run extraction and matching on a local Dask cluster of N worker processes")


def add_match_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pairs", type=pair_spec, default=None,
                   help="pair pattern: exhaustive, sequential[:W], gps:K[:RADIUS_M] (K nearest by GPS), "
                        "retrieval:K (visual words), or a '+' union such as gps:8+retrieval:5 (default: "
                        "exhaustive for a folder, sequential for a video)")
    p.add_argument("--window", type=positive_int, default=None, metavar="W",
                   help="with --pairs sequential: each image is matched with the next W "
                        "(default {=matching.sequential_window})")
    p.add_argument("--ratio", type=unit_interval_float(), default=None,
                   help="Lowe's ratio test threshold in (0, 1] (default {=matching.matching.ratio}; 1: no ratio "
                        "test)")
    p.add_argument("--search", choices=("exact", "kdtree", "ivf"), default=None,
                   help="nearest-neighbour search of the descriptor matching: exact (brute force), kdtree "
                        "(FLANN randomised kd-trees, COLMAP's earlier CPU matcher) or ivf (an inverted file over "
                        "k-means cells, as COLMAP's default CPU matcher; about 2x faster than exact on 10 000 "
                        "descriptors per image); the approximate two may miss a few true nearest neighbours; "
                        "default {=matching.matching.search}")
    p.add_argument("--pairs-file", type=existing_file, default=None, metavar="FILE",
                   help="match only these image-name pairs (one pair per line)")
    p.add_argument("--guided-matching", action="store_true", default=None,
                   help="re-match unmatched keypoints inside the epipolar band of each verified pair")


def add_intrinsics_options(p: argparse.ArgumentParser) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--refine-intrinsics", action="store_true", default=None,
                       help="refine focal length and distortion in bundle adjustment, also of a known camera "
                            "(default: refined, unless --camera gave them)")
    group.add_argument("--fix-intrinsics", action="store_true", default=None,
                       help="keep the cameras' intrinsics fixed (default with --camera)")
    p.add_argument("--refine-principal-point", action="store_true", default=None,
                   help="refine the principal point too (needs a well-spread, converging set of views)")
    p.add_argument("--max-reproj-error", type=positive_float, default=None, metavar="PX",
                   help="observations reprojecting further are dropped after each adjustment (default: the "
                        "mapper's {=mapping.options.max_reproj_error_px} px, as COLMAP's; accurate features allow "
                        "1.5-2)")
    p.add_argument("--no-gps-priors", action="store_true", default=None,
                   help="map without the EXIF GPS priors (the model is still georegistered to them by a Sim3)")
    p.add_argument("--mapper", choices=("auto", "incremental", "global"), default=None,
                   help="incremental: one image at a time (COLMAP's); global: all rotations, then all positions, "
                        "then one adjustment (GLOMAP's; faster on large sets); auto: global when the images carry "
                        "GPS (a survey), else incremental; default {=mapping.mapper}")


def add_gcp_options(p: argparse.ArgumentParser) -> None:
    """Ground control points in bundle adjustment (``--gcp FILE`` and its settings)."""
    g = p.add_argument_group("ground control points (--gcp)")
    g.add_argument("--gcp", type=existing_file, default=None, metavar="FILE",
                   help="ground control points (OpenDroneMap gcp_list.txt or a Metashape markers XML): after mapping "
                        "the model is brought into their frame and adjusted with them; check points are reported "
                        "(reports/gcp.json)")
    g.add_argument("--gcp-sigma", type=_gcp_sigma, default=None, metavar="S|H,V|X,Y,Z",
                   help="standard deviation of the surveyed positions in metres: one value, horizontal,vertical or "
                        "x,y,z (default {=georeferencing.control_points.sigma_m})")
    g.add_argument("--gcp-fixed", action=argparse.BooleanOptionalAction, default=None,
                   help="hold the control points at their surveyed positions instead of weighting them (default: "
                        "weighted)")
    g.add_argument("--gcp-pixel-sigma", type=positive_float, default=None, metavar="PX",
                   help="standard deviation of their image measurements, pixels (default "
                        "{=georeferencing.control_points.pixel_sigma}; tie points count with 1 px)")
    g.add_argument("--checkpoints", type=_labels, default=None, metavar="LABELS",
                   help="comma-separated labels held out of the adjustment as check points (e.g. P2,P4,P6; '' for "
                        "none)")
    g.add_argument("--gcp-leave-one-out", action=argparse.BooleanOptionalAction, default=None,
                   help="also one adjustment per control point holding it out: each point's error as a check point "
                        "(default: off)")
    g.add_argument("--gcp-refine-intrinsics", choices=("mapping", "refine", "fixed"), default=None,
                   help="intrinsics in the control-point adjustment: as the mapping refined them, refined (focal "
                        "length and distortion) with the control points, or fixed (default "
                        "{=georeferencing.control_points.refine_intrinsics})")


def _gcp_sigma(text: str):
    from photogram.geo import parse_gps_accuracy

    try:
        return parse_gps_accuracy(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err).replace("GPS accuracy", "GCP sigma")
                                         .replace("east, north, up", "x, y, z")) from None


def _labels(text: str) -> tuple[str, ...]:
    """Comma-separated point labels ('' or spaces only: none)."""
    labels = [label.strip() for label in text.split(",")]
    if any(not label for label in labels) and text.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: give comma-separated point labels, e.g. P2,P4")
    return tuple(label for label in labels if label)


def add_dense_options(p: argparse.ArgumentParser) -> None:
    """The options of the dense stage (shared by ``dense`` and ``reconstruct --dense``)."""
    g = p.add_argument_group("dense")
    g.add_argument("--dense-size", type=int_range(16), default=None,
                   help="longest side of the depth maps (default {=dense.options.max_image_size})")
    g.add_argument("--dense-method", choices=("sweep", "patchmatch"), default=None,
                   help="depth maps by PatchMatch (slanted planes, per-pixel view selection, started from the "
                        "sweep at a coarse size; more accurate) or by a fronto-parallel plane sweep (a fast "
                        "preview, 5-6x faster) (default {=dense.options.method})")
    g.add_argument("--dense-neighbours", type=positive_int, default=None,
                   help="source views per depth map (default {=dense.options.neighbours.max_neighbours})")
    g.add_argument("--dense-window", type=positive_int, default=None,
                   help="NCC window half size of the plane sweep (default {=dense.options.sweep.window_radius}: 7x7)")
    g.add_argument("--min-consistent", type=positive_int, default=None,
                   help="source views that must agree with a fused pixel (default "
                        "{=dense.options.fusion.min_consistent})")
    g.add_argument("--mesh-method", choices=("auto", "poisson", "sdf"), default=None,
                   help="auto (default): screened Poisson when Open3D is installed (photogram[mesh]), else sdf")
    g.add_argument("--mesh-faces", type=nonnegative_int, default=None, metavar="N",
                   help="decimate the mesh to at most N faces (quadric error edge collapses) after dropping "
                        "small pieces, before texturing (default {=dense.options.mesh.max_faces}; 0: no "
                        "decimation)")
    g.add_argument("--no-mesh", action="store_true", default=None, help="stop after the fused points")
    g.add_argument("--no-texture", action="store_true", default=None,
                   help="mesh without texturing it (default: textured.obj/.mtl/.png and textured.glb from the "
                        "images at the depth maps' size; config dense.options.texture)")
    g.add_argument("--thermal-offsets", action="store_true", default=None,
                   help="thermal: remove the thermal stage's drift (per-image offsets and the camera's radial "
                        "fall-off, reports/thermal.json) from the values of the fused points and the float texture "
                        "(default: the values as measured in the files; config dense.options.thermal_offsets)")


def _gps_accuracy(text: str):
    from photogram.geo import parse_gps_accuracy

    try:
        return parse_gps_accuracy(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


# ----------------------------------------------------------------------------------------- to config


def config_updates(args: argparse.Namespace) -> dict[str, Any]:
    """{dotted config path: value} of the options given in ``args`` (absent options are left out)."""
    def given(name: str) -> Any:
        return getattr(args, name, None)

    updates: dict[str, Any] = {}

    def put(value: Any, *paths: str) -> None:
        if value is not None:
            for path in paths:
                updates[path] = value

    put(given("camera"), "features.camera_file")
    if given("camera_per_image"):
        updates["features.single_camera"] = False
    put(given("sensor_width"), "features.sensor_width_mm")
    put(given("max_image_size"), "features.sift.max_image_size", "features.harris.max_image_size")
    put(given("max_features"), "features.sift.max_num_features", "features.harris.max_num_features")
    put(given("features"), "features.detector")
    put(given("dsp"), "features.sift.domain_size_pooling", "features.harris.domain_size_pooling")
    if given("thermal") or given("thermal_preprocess"):
        updates["features.thermal"] = {}  # on, from the base's settings or the defaults
    put(given("thermal_preprocess"), "features.thermal.method")
    put(given("thermal_scope"), "features.thermal.scope")
    put(given("thermal_clip"), "features.thermal.clip_percent")
    put(None if given("thermal_linear") is None else tuple(given("thermal_linear")), "thermal.linear")
    put(given("gps_accuracy"), "georeferencing.gps_accuracy")
    put(given("workers"), "features.num_workers", "matching.num_workers", "dense.options.num_workers")
    if given("pairs_file"):
        updates["matching.pairs"] = "file"
        updates["matching.pairs_file"] = given("pairs_file")
    else:
        put(given("pairs"), "matching.pairs")
    put(given("window"), "matching.sequential_window")
    put(given("ratio"), "matching.matching.ratio")
    put(given("search"), "matching.matching.search")
    put(given("guided_matching"), "matching.guided")
    put(given("seed"), "matching.seed", "mapping.options.seed")
    if given("refine_intrinsics"):
        updates["mapping.refine_intrinsics"] = "refine"
    if given("fix_intrinsics"):
        updates["mapping.refine_intrinsics"] = "fixed"
    put(given("refine_principal_point"), "mapping.options.refine_principal_point")
    put(given("max_reproj_error"), "mapping.options.max_reproj_error_px")
    put(given("intrinsics"), "mapping.intrinsics")
    put(given("mapper"), "mapping.mapper")
    if given("no_gps_priors"):
        updates["georeferencing.gps_priors"] = False
    if given("gcp"):
        from pathlib import Path

        updates["georeferencing.gcp_file"] = str(Path(given("gcp")).resolve())  # a later `map` runs elsewhere
    put(given("gcp_sigma"), "georeferencing.control_points.sigma_m")
    put(given("gcp_fixed"), "georeferencing.control_points.fixed")
    put(given("gcp_pixel_sigma"), "georeferencing.control_points.pixel_sigma")
    put(given("checkpoints"), "georeferencing.control_points.checkpoints")
    put(given("gcp_leave_one_out"), "georeferencing.control_points.leave_one_out")
    put(given("gcp_refine_intrinsics"), "georeferencing.control_points.refine_intrinsics")
    put(given("dense"), "dense.enabled")
    put(given("dense_size"), "dense.options.max_image_size")
    put(given("dense_method"), "dense.options.method")
    put(given("dense_neighbours"), "dense.options.neighbours.max_neighbours")
    put(given("dense_window"), "dense.options.sweep.window_radius")
    put(given("min_consistent"), "dense.options.fusion.min_consistent")
    put(given("mesh_method"), "dense.options.mesh.method")
    put(given("mesh_faces"), "dense.options.mesh.max_faces")
    if given("no_mesh"):
        updates["dense.options.make_mesh"] = False
    if given("no_texture"):
        updates["dense.options.texture"] = False
    if given("thermal_offsets"):
        updates["dense.options.thermal_offsets"] = True
    if given("no_report"):
        updates["report"] = False
    return updates


def config_from_args(args: argparse.Namespace, base=None):
    """The :class:`~photogram.config.PipelineConfig` of the parsed options: ``--config FILE`` over
    ``base`` (default: the defaults), then every option given on the command line."""
    from photogram.config import PipelineConfig, load_config

    config = base if base is not None else PipelineConfig()
    if getattr(args, "config", None):
        config = load_config(args.config, base=config)
    updates = config_updates(args)
    if config.features.thermal is None and "features.thermal" not in updates:  # thermal settings without --thermal
        updates = {k: v for k, v in updates.items() if not k.startswith("features.thermal.")}
    return config.override(updates)
