"""``photogram config WORKSPACE``: the settings a workspace was made with (its ``config.yaml``), as YAML;
``photogram config --defaults``: every setting at its default, a file to start ``--config`` from."""

from __future__ import annotations

import argparse

__all__ = ["register"]


def register(commands) -> None:
    """Add ``config`` to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("config", help="print the settings of a workspace (or the defaults) as YAML")
    p.add_argument("workspace", nargs="?", metavar="WORKSPACE", help="a workspace made by `photogram reconstruct`")
    p.add_argument("--defaults", action="store_true", help="print the default settings instead")
    p.set_defaults(func=_cmd_config)


def _cmd_config(args: argparse.Namespace) -> int:
    from pathlib import Path

    from photogram.config import CONFIG_FILE, PipelineConfig, dump_config, load_config

    if args.defaults:
        print(dump_config(PipelineConfig()), end="")
        return 0
    if args.workspace is None:
        raise ValueError("give a WORKSPACE, or --defaults")
    path = Path(args.workspace) / CONFIG_FILE
    if not Path(args.workspace).is_dir():
        raise FileNotFoundError(f"{args.workspace}: no such workspace")
    if not path.is_file():
        raise FileNotFoundError(f"{args.workspace}: no {CONFIG_FILE} (a workspace from before the file, or not a "
                                "workspace); run `photogram reconstruct` on it to write one")
    print(dump_config(load_config(path)), end="")  # checked, and in the current layout
    return 0
