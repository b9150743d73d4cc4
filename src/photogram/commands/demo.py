"""``photogram demo``: the embedded synthetic reconstruction (a rendered textured room), or with
``--two-view`` the two-view geometry demo."""

from __future__ import annotations

import argparse

from photogram.commands._common import float_range, int_range, nonnegative_float, nonnegative_int

__all__ = ["register"]


def register(commands) -> None:
    """Add ``demo`` to the ``argparse`` sub-parsers ``commands``."""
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
