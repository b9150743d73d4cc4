"""``photogram reconstruct --given-matches DIR [--report-stages] -o WORKSPACE``.

Not a command of its own: ``cli._cmd_reconstruct`` hands over to :func:`reconstruct_given_matches` when
``--given-matches`` is given. The folder's matches (course format, :mod:`photogram.io.given_matches`)
and ``calibration.txt`` (or ``--camera``) are imported into the workspace database; then

* with ``--report-stages``: the classical textbook pipeline (:mod:`photogram.sfm.classical`) runs and
  its per-image error table (linear / nonlinear triangulation, linear / nonlinear PnP, bundle
  adjustment) is printed and written to ``reports/classical.json``;
* without: the pairs are verified (two-view geometries) and the incremental mapper runs, as for
  matches of detected features.
"""

from __future__ import annotations

import argparse
import logging

__all__ = ["reconstruct_given_matches"]


def reconstruct_given_matches(args: argparse.Namespace) -> int:
    """Handler of ``reconstruct --given-matches`` (see the module docstring); returns the exit code."""
    from photogram.io.given_matches import import_given_matches, verify_given_matches
    from photogram.io.workspace import Workspace
    from photogram.sfm.classical import ClassicalOptions, run_classical

    if not getattr(args, "quiet", False):
        logging.basicConfig(level=logging.INFO, format="%(message)s")
    if args.images is not None:
        raise ValueError(f"--given-matches reads the images from its own folder; unexpected image folder {args.images}")
    with Workspace(args.output) as ws:
        given = import_given_matches(ws, args.given_matches, camera_file=args.camera)
        print(f"photogram reconstruct: {len(given.image_names)} images, {given.num_matches} given matches in "
              f"{len(given.matches)} pairs (outliers included) from {args.given_matches}")
        if args.report_stages:
            _, report = run_classical(ws, ClassicalOptions(), image_dir=given.folder)
            print("\nclassical pipeline: F by normalised 8-point RANSAC, E from F and K, four pose candidates "
                  f"and cheirality (initial pair {report.initial_pair[0]}-{report.initial_pair[1]}, candidate "
                  f"{report.chosen_candidate}: {[c['in_front'] for c in report.pose_candidates]} points in front), "
                  "linear + nonlinear triangulation, linear PnP in RANSAC + nonlinear PnP per image, bundle adjustment")
            print(report.table())
            final = report.final
            print(f"\nmodel: {final['images']}/{len(given.image_names)} images, {final['points']} points, "
                  f"{final['observations']} observations, mean reprojection error "
                  f"{final['mean_reprojection_error_px']:.3f} px; {ws.root}/sparse/0, {ws.reports_dir}/classical.json")
            for image_id, reason in sorted(report.unregistered.items()):
                print(f"  unregistered image {image_id}: {reason}")
            return 0 if final["images"] == len(given.image_names) else 1
        from photogram.commands._common import print_models
        from photogram.commands.pipeline_options import config_from_args
        from photogram.pipeline import run_georeferencing, run_mapping

        verify_given_matches(ws)
        config = config_from_args(args)
        if config.mapping.refine_intrinsics == "auto":  # the given camera is known: fixed by default
            config = config.override({"mapping.refine_intrinsics": "fixed"})
        report = run_mapping(ws, config, images=given.folder)
        if report.models:
            run_georeferencing(ws, config, models=report.models)
    print_models(report.models, report.mapping, args.output)
    return 0 if report.models else 1
