"""Every command's ``--help`` says what each option does, in plain text, with its default (issue 17.12)."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest

from photogram.cli import build_parser, main


def _commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()):
    """(command words, parser) of every command and sub-command, depth first."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from _commands(sub, (*prefix, name))


COMMANDS = list(_commands(build_parser()))


def _problems(words: tuple[str, ...], parser: argparse.ArgumentParser) -> list[str]:
    where = "photogram " + " ".join(words)
    found = []
    if not parser.description:
        found.append(f"{where}: no description")
    if "``" in (parser.description or "") or "``" in (parser.epilog or ""):
        found.append(f"{where}: reStructuredText backticks in the description")
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            continue
        name = "/".join(action.option_strings) or action.dest
        text = action.help or ""
        if isinstance(action, argparse._SubParsersAction):
            continue  # each sub-command has its own help line (checked as a command)
        if not text.strip() or text == argparse.SUPPRESS:
            found.append(f"{where} {name}: no help text")
        if "``" in text:
            found.append(f"{where} {name}: reStructuredText backticks in the help")
        flag = isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction, argparse._CountAction))
        if action.option_strings and not flag and action.default not in (None, argparse.SUPPRESS) \
                and "default" not in text.lower():
            found.append(f"{where} {name}: the help does not say the default ({action.default!r})")
    return found


def test_every_command_is_checked() -> None:
    names = {" ".join(words) for words, _ in COMMANDS}
    assert {"reconstruct", "features", "match", "map", "evaluate", "dense", "mesh", "report", "view",
            "calibrate", "undistort", "radiance train"} <= names


@pytest.mark.parametrize("words,parser", COMMANDS, ids=[" ".join(w) for w, _ in COMMANDS])
def test_help_text_of_every_option(words, parser) -> None:
    assert _problems(words, parser) == []
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as stop:
        main([*words, "--help"])
    assert stop.value.code == 0
    assert out.getvalue().startswith("usage: photogram " + " ".join(words))
