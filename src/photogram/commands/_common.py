"""Shared helpers of the sub-commands: argparse types that validate numbers and paths at parse time, the
log set-up (:func:`setup_logging`) and the model summary (:func:`print_models`).

Every helper here is an argparse ``type=`` callable (or a factory of one): it takes the option's text
and returns the parsed value, or raises :class:`argparse.ArgumentTypeError` with a message that argparse
prefixes with the option's name, so that a bad value stops the command before any work with one line::

    photogram mosaic: error: argument --scale: must be a number > 0, got -1

Numbers reject ``nan`` and ``inf``. Use them as::

    p.add_argument("--ratio", type=float_range(0, 1, inclusive=(False, True)), default=0.8, ...)
    p.add_argument("--max-points", type=positive_int, default=1_000_000, ...)
    p.add_argument("--port", type=port_number, default=8765, ...)
    p.add_argument("-o", "--output", type=image_output_path, required=True, ...)
    p.add_argument("--report", type=output_file, default=None, ...)

The module imports nothing heavy at import time (``photogram --help`` stays fast); OpenCV is imported
only when :func:`image_output_path` checks a value.
"""

from __future__ import annotations

import argparse
import functools
import math
from collections.abc import Callable
from pathlib import Path

__all__ = [
    "existing_file",
    "existing_folder",
    "float_range",
    "image_output_path",
    "int_range",
    "negative_float",
    "nonnegative_float",
    "nonnegative_int",
    "output_file",
    "pair_spec",
    "port_number",
    "positive_float",
    "positive_int",
    "print_models",
    "setup_logging",
    "supported_image_extensions",
    "unit_interval_float",
]


def _fmt(value: float) -> str:
    """A bound as people write it: 1 rather than 1.0, 0.5 as 0.5."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _parse_int(text: str) -> int:
    try:
        return int(str(text).strip(), 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None


def _parse_float(text: str) -> float:
    try:
        value = float(str(text).strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def int_range(lo: int | None = None, hi: int | None = None, *, what: str = "an integer") -> Callable[[str], int]:
    """An argparse type for an integer in ``lo..hi`` (both inclusive; None: unbounded on that side).

    Args:
        lo: the smallest value allowed, or None.
        hi: the largest value allowed, or None.
        what: how the message names the value ("an integer", "a port number", ...).
    Returns:
        ``parse(text) -> int``; raises :class:`argparse.ArgumentTypeError` with e.g.
        ``must be an integer >= 1, got 0`` or ``must be an integer in 0..65535, got 70000``.
    """
    if lo is not None and hi is not None and lo > hi:
        raise ValueError(f"int_range: empty range {lo}..{hi}")
    if lo is not None and hi is not None:
        rule = f"{what} in {lo}..{hi}"
    elif lo is not None:
        rule = f"{what} >= {lo}"
    elif hi is not None:
        rule = f"{what} <= {hi}"
    else:
        rule = what

    def parse(text: str) -> int:
        value = _parse_int(text)
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"must be {rule}, got {value}")
        return value

    parse.__name__ = f"int_range({lo}, {hi})"
    parse.__doc__ = f"Parse {rule}."
    return parse


def float_range(lo: float | None = None, hi: float | None = None, *,
                inclusive: bool | tuple[bool, bool] = True) -> Callable[[str], float]:
    """An argparse type for a finite float between ``lo`` and ``hi`` (None: unbounded on that side).

    Args:
        lo: the lower bound, or None.
        hi: the upper bound, or None.
        inclusive: whether each bound is allowed: one bool for both, or ``(lo_inclusive, hi_inclusive)``.
    Returns:
        ``parse(text) -> float``; raises :class:`argparse.ArgumentTypeError` with e.g.
        ``must be in (0, 1], got 2``, ``must be a number > 0, got -1`` or ``must be a finite number, got nan``.
    """
    lo_in, hi_in = (inclusive, inclusive) if isinstance(inclusive, bool) else (bool(inclusive[0]), bool(inclusive[1]))
    for name, bound in (("lo", lo), ("hi", hi)):
        if bound is not None and not math.isfinite(bound):
            raise ValueError(f"float_range: {name} must be finite or None, got {bound}")
    if lo is not None and hi is not None and (lo > hi or (lo == hi and not (lo_in and hi_in))):
        raise ValueError(f"float_range: empty interval between {lo} and {hi}")
    if lo is not None and hi is not None:
        rule = f"in {'[' if lo_in else '('}{_fmt(lo)}, {_fmt(hi)}{']' if hi_in else ')'}"
    elif lo is not None:
        rule = f"a number {'>=' if lo_in else '>'} {_fmt(lo)}"
    elif hi is not None:
        rule = f"a number {'<=' if hi_in else '<'} {_fmt(hi)}"
    else:
        rule = "a finite number"

    def parse(text: str) -> float:
        value = _parse_float(text)
        below = lo is not None and (value < lo if lo_in else value <= lo)
        above = hi is not None and (value > hi if hi_in else value >= hi)
        if below or above:
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text.strip() if isinstance(text, str) else text}")
        return value

    parse.__name__ = f"float_range({lo}, {hi})"
    parse.__doc__ = f"Parse a float {rule}."
    return parse


def unit_interval_float(lo: float = 0.0, hi: float = 1.0,
                        inclusive: bool | tuple[bool, bool] = (False, True)) -> Callable[[str], float]:
    """An argparse type for a fraction or ratio, by default in (0, 1]: :func:`float_range` with these
    defaults (e.g. a ratio test threshold: ``unit_interval_float()``; a probability in [0, 1]:
    ``unit_interval_float(inclusive=True)``)."""
    return float_range(lo, hi, inclusive=inclusive)


positive_int = int_range(1)
positive_int.__name__ = "positive_int"
positive_int.__doc__ = "argparse type: an integer >= 1."
nonnegative_int = int_range(0)
nonnegative_int.__name__ = "nonnegative_int"
nonnegative_int.__doc__ = "argparse type: an integer >= 0."
positive_float = float_range(0.0, None, inclusive=False)
positive_float.__name__ = "positive_float"
positive_float.__doc__ = "argparse type: a finite number > 0."
nonnegative_float = float_range(0.0, None, inclusive=True)
nonnegative_float.__name__ = "nonnegative_float"
nonnegative_float.__doc__ = "argparse type: a finite number >= 0."
negative_float = float_range(None, 0.0, inclusive=False)
negative_float.__name__ = "negative_float"
negative_float.__doc__ = "argparse type: a finite number < 0."
port_number = int_range(0, 65535, what="a port number")
port_number.__name__ = "port_number"
port_number.__doc__ = "argparse type: a TCP port, 0..65535 (0: the system picks a free one)."

# Extensions OpenCV may write; which ones this build writes is probed (supported_image_extensions).
_CANDIDATE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".jpe", ".tif", ".tiff", ".bmp", ".dib", ".webp", ".jp2",
                         ".avif", ".pbm", ".pgm", ".ppm", ".pnm", ".pxm", ".sr", ".ras", ".exr", ".hdr", ".pic")


@functools.lru_cache(maxsize=1)
def supported_image_extensions() -> tuple[str, ...]:
    """The file extensions (lower case, with the dot) this OpenCV build can write an 8-bit grey and an
    8-bit colour image to: ``cv2.haveImageWriter`` and a trial encoding of a tiny image of each kind."""
    import cv2
    import numpy as np

    grey = np.zeros((4, 4), np.uint8)
    colour = np.zeros((4, 4, 3), np.uint8)
    found = []
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)  # the failed trials log errors
    try:
        for ext in _CANDIDATE_EXTENSIONS:
            try:
                if cv2.haveImageWriter("x" + ext) and all(cv2.imencode(ext, image)[0] for image in (grey, colour)):
                    found.append(ext)
            except cv2.error:
                continue
    finally:
        cv2.utils.logging.setLogLevel(level)
    return tuple(found)


def image_output_path(text: str) -> str:
    """argparse type: a path to write an 8-bit image to, checked before any work is done.

    The extension must be one OpenCV writes (:func:`supported_image_extensions`; the message lists
    them) and the folder must exist. Returns the text unchanged.
    """
    path = Path(text)
    supported = supported_image_extensions()
    ext = path.suffix.lower()
    if not ext:
        raise argparse.ArgumentTypeError(f"{text}: no file extension; give one of {', '.join(supported)}")
    if ext not in supported:
        raise argparse.ArgumentTypeError(f"{text}: OpenCV cannot write {ext} images; give one of "
                                         f"{', '.join(supported)}")
    output_file(text)
    return text


def output_file(text: str) -> str:
    """argparse type: a file to write (e.g. a JSON report), checked before any work is done: its folder
    must exist and the path must not be a folder. Returns the text unchanged."""
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a folder; give a file name")
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: folder {path.parent} does not exist")
    return text


def existing_folder(text: str) -> str:
    """argparse type: a folder that must exist (an image folder, a workspace to read). Returns the text."""
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: {'not a folder' if path.exists() else 'no such folder'}")
    return text


def existing_file(text: str) -> str:
    """argparse type: a file that must exist (a pairs list, a config file). Returns the text."""
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text}: {'not a file' if path.exists() else 'no such file'}")
    return text


def pair_spec(text: str) -> str:
    """argparse type: a pair pattern (:func:`photogram.features.pairs.parse_pair_spec`). Returns the text."""
    from photogram.features.pairs import parse_pair_spec

    try:
        parse_pair_spec(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text


def setup_logging(args: argparse.Namespace, workspace: str | None = None) -> None:
    """Terminal log (INFO, DEBUG with --verbose, warnings only with --quiet) and, for a workspace, every
    message at DEBUG level appended to ``WORKSPACE/logs/photogram.log``. Skipped items (an unreadable
    image, a recomputed cache file) are logger warnings, so the terminal shows them in every mode."""
    import logging
    import sys

    from photogram.progress import set_progress

    root = logging.getLogger()
    root.setLevel(logging.DEBUG)
    for old in [h for h in root.handlers if h.name in ("photogram-console", "photogram-file")]:
        root.removeHandler(old)  # main() may run several times in one process (tests)
        old.close()
    quiet = getattr(args, "quiet", False)
    if quiet:
        set_progress(False)
    console = logging.StreamHandler()  # --quiet still shows warnings (an image skipped, a file recomputed)
    console.name = "photogram-console"
    console.setLevel(logging.WARNING if quiet else logging.DEBUG if getattr(args, "verbose", False) else logging.INFO)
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


def print_models(models, mapping, where, names: dict[int, str] | None = None) -> None:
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
