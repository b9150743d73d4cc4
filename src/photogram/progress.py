"""Progress bars for long stages (tqdm), one switch for the whole process.

Bars go to stderr with rate and ETA. They are off when ``set_progress(False)`` was called (``--quiet``),
when ``PHOTOGRAM_PROGRESS=0`` is set, or when stderr is not a terminal (logs and CI stay clean);
``PHOTOGRAM_PROGRESS=1`` forces them on.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")
_ENABLED: bool | None = None  # None: decide from the environment and the terminal


def set_progress(enabled: bool | None) -> None:
    """Turn the bars on or off for this process (None: back to the automatic choice)."""
    global _ENABLED
    _ENABLED = enabled


def progress_enabled() -> bool:
    """Whether bars are shown now (see the module docstring for the rules)."""
    if _ENABLED is not None:
        return _ENABLED
    env = os.environ.get("PHOTOGRAM_PROGRESS")
    if env is not None:
        return env.strip() not in ("", "0", "false", "no")
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def progress(iterable: Iterable[T], total: int | None = None, desc: str = "", unit: str = "it") -> Iterator[T]:
    """``iterable`` wrapped in a tqdm bar (or passed through when bars are off)."""
    if not progress_enabled():
        yield from iterable
        return
    with tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
              leave=False) as bar:
        yield from bar


class ProgressBar:
    """A bar updated by hand (``update(n)``, ``set_postfix(...)``) for loops that are not iterables,
    e.g. images registered by the mapper; a no-op when bars are off."""

    def __init__(self, total: int | None, desc: str = "", unit: str = "it") -> None:
        self._bar = (tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, leave=False)
                     if progress_enabled() else None)

    def update(self, n: int = 1) -> None:
        if self._bar is not None:
            self._bar.update(n)

    def set_postfix(self, **values) -> None:
        if self._bar is not None:
            self._bar.set_postfix(values, refresh=False)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
