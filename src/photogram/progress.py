"""Progress bars for long stages (tqdm), one switch for the whole process.

Bars go to stderr with rate and ETA. They are off when ``set_progress(False)`` was called (``--quiet``),
when ``PHOTOGRAM_PROGRESS=0`` is set, or when stderr is not a terminal (logs and CI stay clean);
``PHOTOGRAM_PROGRESS=1`` forces them on.

:func:`notice` is for the one-line messages a user must see even without bars (e.g. "compiling kernels,
first run only"): through the log when the CLI configured logging, else on stderr. A
:class:`ProgressBar` with ``heartbeat`` keeps a long step from looking hung: the bar redraws its elapsed
time every second, and without bars a status line is printed every ``heartbeat`` seconds.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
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


def _silenced() -> bool:
    """Bars switched off on purpose (``set_progress(False)``, ``PHOTOGRAM_PROGRESS=0``), not just no terminal."""
    if _ENABLED is not None:
        return not _ENABLED
    env = os.environ.get("PHOTOGRAM_PROGRESS")
    return env is not None and env.strip() in ("", "0", "false", "no")


def notice(message: str) -> None:
    """A one-line message for the user: logged at INFO (``photogram.progress``) when logging is set up
    (the CLI's console handler shows it, ``--quiet`` sends it to the log file only), else printed to stderr."""
    log = logging.getLogger(__name__)
    if log.hasHandlers():
        log.info(message)
    else:
        print(f"photogram: {message}", file=sys.stderr, flush=True)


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
    e.g. images registered by the mapper; a no-op when bars are off.

    ``heartbeat`` (seconds, None: off): while open, the bar redraws every second (its elapsed time moves
    while one step takes long); without bars, ``desc: n/total (elapsed)`` goes to stderr every
    ``heartbeat`` seconds."""

    def __init__(self, total: int | None, desc: str = "", unit: str = "it", heartbeat: float | None = None) -> None:
        self._bar = (tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, leave=False)
                     if progress_enabled() else None)
        self._desc, self._total, self._n = desc, total, 0
        self._stop = threading.Event()
        self._thread = None
        if heartbeat is not None and heartbeat > 0:
            self._thread = threading.Thread(target=self._beat, args=(float(heartbeat),), daemon=True)
            self._thread.start()

    def _beat(self, heartbeat: float) -> None:
        start = time.perf_counter()
        interval = 1.0 if self._bar is not None else heartbeat
        while not self._stop.wait(interval):
            bar = self._bar
            if bar is not None:
                bar.refresh()
            elif not _silenced():
                of = f"/{self._total}" if self._total is not None else ""
                print(f"  {self._desc}: {self._n}{of} ({time.perf_counter() - start:.0f} s)",
                      file=sys.stderr, flush=True)

    def update(self, n: int = 1) -> None:
        self._n += n
        if self._bar is not None:
            self._bar.update(n)

    def set_postfix(self, **values) -> None:
        if self._bar is not None:
            self._bar.set_postfix(values, refresh=False)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
