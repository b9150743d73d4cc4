"""``photogram <command>``: the parser and :func:`main`, the one place where errors become exit codes.

Each command is a module of :mod:`photogram.commands` with ``register(commands)``: it adds its
sub-parser and turns its options into a library call (for the pipeline, through a
:class:`photogram.config.PipelineConfig`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
import traceback

# modules of photogram.commands, each with register(commands), in the order `photogram --help` lists them
COMMAND_MODULES: tuple[str, ...] = ("demo", "reconstruct", "evaluate", "config", "calibrate", "undistort",
                                    "homography", "mosaic", "report", "dense", "render", "georegister", "export",
                                    "radiance")


def build_parser() -> argparse.ArgumentParser:
    from photogram import __version__
    from photogram.commands.pipeline_options import use_config_defaults_formatter

    parser = argparse.ArgumentParser(prog="photogram", description="Photogrammetry from photographs, on the CPU.")
    parser.add_argument("--version", action="version", version=f"photogram {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"photogram.commands.{name}").register(commands)
    for action in commands._choices_actions:  # `photogram CMD --help` starts with what CMD does
        sub = commands.choices[action.dest]
        if sub.description is None:
            sub.description = action.help[:1].upper() + action.help[1:] + "."
        sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                         help="show the Python traceback of an error")
        use_config_defaults_formatter(sub)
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


def inside_native_callback(frame) -> bool:
    """Whether the interrupted Python frame (or one that called it) is numba's or llvmlite's code, which
    native code may have called back into (an exception raised there cannot propagate)."""
    while frame is not None:
        if frame.f_globals.get("__name__", "").partition(".")[0] in ("numba", "llvmlite"):
            return True
        frame = frame.f_back
    return False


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
        if inside_native_callback(frame):
            # raised inside numba's or llvmlite's ctypes callbacks (a kernel being compiled or loaded from
            # the cache) the KeyboardInterrupt cannot unwind through C and crashes the process: ask again
            # shortly, until the kernel is done
            threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
            return
        signal.signal(signal.SIGINT, again)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, first)
    try:
        yield
    finally:
        # after a first Ctrl-C, ``again`` stays: a second one while the process winds down (the message,
        # the pools' and threads' shutdown at exit) still exits at once with 130, not killed by SIGINT
        if signal.getsignal(signal.SIGINT) is not again:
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


def entry() -> None:
    """The ``photogram`` command (and ``python -m photogram.cli``): :func:`main`, then exit with its code.
    After a Ctrl-C (130) the process leaves at once, without the interpreter's finalisation: by then every
    stage has closed its workspace and pools, and a second Ctrl-C during a slow finalisation (numba and
    LLVM tearing down, seconds on a busy machine, with Python's own handlers reset) would otherwise kill
    it by SIGINT instead of the exit code 130 scripts test for."""
    code = main()
    if code == 130:
        import logging
        import multiprocessing
        import os

        for child in multiprocessing.active_children():  # nothing may outlive the run
            child.kill()
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    entry()
