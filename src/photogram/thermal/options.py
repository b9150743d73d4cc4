"""Command-line options of thermal reconstruction (``photogram reconstruct --thermal``), kept here so
that ``cli.py`` only calls :func:`add_thermal_arguments` and :func:`thermal_preprocess_options`."""

from __future__ import annotations

import argparse

from photogram.commands._common import float_range
from photogram.thermal.preprocess import PREPROCESS_METHODS, PreprocessOptions

__all__ = ["add_thermal_arguments", "radiometric_calibration", "thermal_preprocess_options"]

DEFAULT_METHOD = "clahe"


def add_thermal_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--thermal``, ``--thermal-preprocess``, ``--thermal-scope``, ``--thermal-clip`` and
    ``--thermal-linear`` to a sub-command's parser."""
    group = p.add_argument_group("thermal images (--thermal)")
    group.add_argument("--thermal", action="store_true",
                       help="thermal (infrared) images: contrast preprocessing for detection only, per-point "
                            "temperatures in the model (PLY scalar fields) and the consistency report")
    group.add_argument("--thermal-preprocess", choices=PREPROCESS_METHODS, default=None,
                       help=f"detection image of a thermal image (default {DEFAULT_METHOD}; implies --thermal)")
    group.add_argument("--thermal-scope", choices=("image", "sequence"), default="image",
                       help="min-max range per image (default) or over the whole sequence")
    group.add_argument("--thermal-clip", type=float_range(0, 50, inclusive=(True, False)), default=0.5,
                       help="percent clipped at each end of the value range before normalising (default 0.5)")
    group.add_argument("--thermal-linear", type=float_range(), nargs=2, metavar=("GAIN", "OFFSET"), default=None,
                       help="raw counts to degrees Celsius: T = GAIN * counts + OFFSET (default: keep raw counts)")


def thermal_preprocess_options(args: argparse.Namespace) -> PreprocessOptions | None:
    """The :class:`PreprocessOptions` of the parsed options, or None when thermal mode is off."""
    method = getattr(args, "thermal_preprocess", None)
    if not (getattr(args, "thermal", False) or method):
        return None
    return PreprocessOptions(method=method or DEFAULT_METHOD, scope=getattr(args, "thermal_scope", "image"),
                             clip_percent=getattr(args, "thermal_clip", 0.5))


def radiometric_calibration(args: argparse.Namespace):
    """The :class:`photogram.thermal.radiometric.RadiometricCalibration` of ``--thermal-linear``
    (None: raw values kept)."""
    from photogram.thermal.radiometric import RadiometricCalibration

    linear = getattr(args, "thermal_linear", None)
    return RadiometricCalibration.linear(*linear) if linear else None
