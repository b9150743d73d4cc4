"""The README says what is true (issue 17.12): its code runs, and the commands and options it shows exist.

* every ```python block runs to exit code 0 in a fresh interpreter (cwd: the repository root);
* every ```bash line that works on the shared data (it names ``../shared/data``) runs to exit code 0,
  block by block in one scratch folder, with ``$PHOTOGRAM_DATA`` (or ``../shared/data``) for the data;
  skipped, with the reason, when a dataset it names is absent (marked slow: real data);
* every ``photogram COMMAND [SUB]`` the README names exists, its ``--help`` exits 0, and every
  ``--option`` shown after it is an option of that command, with a value its parser accepts where the
  value is literal; options named on their own in the text belong to some command; options shown for
  a benchmark are in that benchmark's source;
* every command of the CLI, every package and module of ``src/photogram`` and every benchmark script is
  named in the README; ``make bench`` is described as the Makefile has it; links stay inside the
  repository and point at files that exist.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from photogram.cli import build_parser
from photogram.datasets.strecha import shared_data_dir

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
TEXT = README.read_text(encoding="utf-8")
PHOTOGRAM = Path(sys.executable).parent / "photogram"

_FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
BLOCKS = [(m.group(1), m.group(2), TEXT.count("\n", 0, m.start()) + 1) for m in _FENCE.finditer(TEXT)]
PROSE = _FENCE.sub("", TEXT)
SPANS = [s for s in re.findall(r"`([^`]+)`", PROSE)]
_INVOCATION = re.compile(r"(?:^|(?<=[\s(/]))photogram\s+([a-z][a-z-]*)")


def _bash_lines() -> list[tuple[str, int, str]]:
    """(block id, line number, command line without its comment) of every bash block line."""
    out = []
    for lang, body, start in BLOCKS:
        if lang != "bash":
            continue
        for k, line in enumerate(body.splitlines()):
            if line.strip() and not line.lstrip().startswith("#"):
                out.append((f"README.md:{start}", start + 1 + k, line))
    return out


def _parsers() -> dict[tuple[str, ...], argparse.ArgumentParser]:
    """Every command and sub-command parser of ``photogram``, by its words."""
    found: dict[tuple[str, ...], argparse.ArgumentParser] = {}

    def walk(parser: argparse.ArgumentParser, prefix: tuple[str, ...]) -> None:
        found[prefix] = parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, (*prefix, name))

    walk(build_parser(), ())
    return found


PARSERS = _parsers()


def _command_words(tokens: list[str]) -> tuple[tuple[str, ...], int]:
    """The longest command path that ``tokens`` (after ``photogram``) start with, and its length."""
    words: tuple[str, ...] = ()
    i = 0
    while i < len(tokens) and (*words, tokens[i]) in PARSERS:
        words = (*words, tokens[i])
        i += 1
    return words, i


def _invocations() -> list[tuple[str, list[str]]]:
    """(where, tokens after 'photogram') of every photogram command line of a bash block and every
    inline code span that is a photogram command."""
    found = []
    for _, lineno, line in _bash_lines():
        tokens = shlex.split(line, comments=True)
        for i, tok in enumerate(tokens):
            if tok == "photogram" or tok.endswith("/photogram"):
                found.append((f"README.md:{lineno}", tokens[i + 1:]))
                break
    for span in SPANS:
        for m in _INVOCATION.finditer(span):
            rest = span[m.start(1):]
            try:
                tokens = shlex.split(rest)
            except ValueError:
                tokens = rest.split()
            found.append((f"`{span}`", tokens))
    return found


INVOCATIONS = _invocations()
MENTIONED = sorted({_command_words(tokens)[0] for _, tokens in INVOCATIONS} - {()})


def _is_placeholder(value: str) -> bool:
    return bool(re.fullmatch(r"[A-Z][A-Z0-9_]*(\.\.\.)?", value)) or "…" in value or value.endswith("...")


def _option_problems(words: tuple[str, ...], tokens: list[str]) -> list[str]:
    parser = PARSERS[words]
    problems = []
    cleaned = [t.strip("[]()") for t in tokens]
    for i, tok in enumerate(cleaned):
        if not tok.startswith("--"):
            continue
        name, _, inline_value = tok.partition("=")
        action = parser._option_string_actions.get(name)
        if action is None:
            problems.append(f"photogram {' '.join(words)} has no option {name}")
            continue
        if action.nargs == 0:
            continue
        value = inline_value or (cleaned[i + 1] if i + 1 < len(cleaned) else "")
        if not value or value.startswith("-") or _is_placeholder(value) or value == "|":
            continue
        for alternative in value.split("|"):
            if action.choices is not None and alternative not in action.choices:
                problems.append(f"photogram {' '.join(words)} {name}: {alternative!r} is not one of {action.choices}")
            elif action.type is not None and callable(action.type):
                try:
                    action.type(alternative)
                except (argparse.ArgumentTypeError, TypeError, ValueError) as exc:
                    problems.append(f"photogram {' '.join(words)} {name} {alternative}: refused ({exc})")
    return problems


# ---------------------------------------------------------------------------------------------- python


PYTHON_BLOCKS = [(body, start) for lang, body, start in BLOCKS if lang == "python"]


def test_readme_has_code() -> None:
    assert PYTHON_BLOCKS, "the README shows no Python example"
    assert _bash_lines(), "the README shows no command lines"


@pytest.mark.parametrize("body,start", PYTHON_BLOCKS, ids=[f"README.md:{s}" for _, s in PYTHON_BLOCKS])
def test_python_block_runs(body: str, start: int) -> None:
    done = subprocess.run([sys.executable, "-c", body], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"README.md:{start}: the example failed:\n{done.stderr[-3000:]}"


# ---------------------------------------------------------------------------------------------- commands


def test_every_named_command_exists() -> None:
    unknown = []
    for where, tokens in INVOCATIONS:
        words, _ = _command_words(tokens)
        if not words:
            unknown.append(f"{where}: photogram {tokens[0] if tokens else ''} is not a command")
    assert unknown == []


def test_every_command_is_named() -> None:
    commands = {words for words in PARSERS if len(words) >= 1}
    named = set(MENTIONED)
    missing = sorted(" ".join(w) for w in commands if w not in named and not any(m[:len(w)] == w for m in named))
    assert missing == [], f"commands the README never names: {missing}"


def test_every_shown_option_is_accepted() -> None:
    problems = []
    for where, tokens in INVOCATIONS:
        words, n = _command_words(tokens)
        if words:
            problems += [f"{where}: {p}" for p in _option_problems(words, tokens[n:])]
    assert problems == []


def test_options_in_the_text_exist() -> None:
    """An option named on its own (`--dsp`) is an option of some command; one shown for a benchmark is
    in that benchmark's source."""
    every = {opt for parser in PARSERS.values() for opt in parser._option_string_actions}
    problems = []
    for span in SPANS:
        bench = re.search(r"benchmarks/([a-z_0-9]+\.py)", span)
        options = re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", span)
        if bench:
            source = (REPO / "benchmarks" / bench.group(1)).read_text(encoding="utf-8")
            problems += [f"`{span}`: {o} is not an option of benchmarks/{bench.group(1)}"
                         for o in options if f'"{o}"' not in source]
        elif _INVOCATION.search(span) or re.match(r"\s*(make|pip|python|\.venv/bin/(pip|python))\b", span):
            continue  # photogram commands are checked with their parser; other tools' options are theirs
        else:
            problems += [f"`{span}`: no photogram command has {o}" for o in options if o not in every]
    assert problems == []


_HELP_CHILD = """
import contextlib, io, json, sys
from photogram.cli import main
codes = {}
for words in json.loads(sys.argv[1]):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            code = main([*words, "--help"])
        except SystemExit as exc:
            code = exc.code
    codes[" ".join(words)] = [code or 0, out.getvalue()]
print(json.dumps(codes))
"""


def test_help_of_every_named_command() -> None:
    """`photogram --help` through the installed script; every named command's --help in one child."""
    assert PHOTOGRAM.exists(), f"{PHOTOGRAM}: the photogram script is not installed beside {sys.executable}"
    done = subprocess.run([str(PHOTOGRAM), "--help"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "usage: photogram" in done.stdout, done.stderr
    assert len(MENTIONED) >= 10, MENTIONED
    done = subprocess.run([sys.executable, "-c", _HELP_CHILD, json.dumps(MENTIONED)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    codes = json.loads(done.stdout)
    failed = [f"photogram {w} --help: exit {rc}" for w, (rc, out) in codes.items()
              if rc != 0 or f"usage: photogram {w}" not in out]
    assert failed == []
    assert len(codes) == len(MENTIONED)


# ---------------------------------------------------------------------------------------------- shared data


def _data_blocks() -> list[tuple[str, list[tuple[int, str]]]]:
    blocks: dict[str, list[tuple[int, str]]] = {}
    for where, lineno, line in _bash_lines():
        if "../shared/data/" in line:
            blocks.setdefault(where, []).append((lineno, line))
    return list(blocks.items())


DATA_BLOCKS = _data_blocks()


def test_there_are_examples_on_shared_data() -> None:
    assert len(DATA_BLOCKS) >= 1


@pytest.mark.slow  # real data, several seconds each (numba kernels compile on a cold cache)
@pytest.mark.parametrize("where,lines", DATA_BLOCKS, ids=[w for w, _ in DATA_BLOCKS])
def test_shared_data_example_runs(where: str, lines: list[tuple[int, str]], tmp_path: Path) -> None:
    data = shared_data_dir()
    for _, line in lines:
        for dataset in re.findall(r"\.\./shared/data/([\w.-]+)", line):
            if not (data / dataset).is_dir():
                pytest.skip(f"real dataset {dataset} not found under {data} (set PHOTOGRAM_DATA)")
    for lineno, line in lines:
        command = line.replace("../shared/data/", f"{data.resolve()}/")
        command = re.sub(r"(?<![\w/])\.venv/bin/", f"{PHOTOGRAM.parent}/", command)
        done = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True, timeout=120,
                              env={**os.environ, "PHOTOGRAM_PROGRESS": "0"})
        assert done.returncode == 0, f"README.md:{lineno}: {line}\nexit {done.returncode}\n{done.stderr[-3000:]}"
        if "--json" in shlex.split(line, comments=True):
            json.loads(done.stdout)


# ---------------------------------------------------------------------------------------------- inventory


def _what_is_here() -> str:
    start = TEXT.index("## What is here")
    return TEXT[start:TEXT.index("\n## ", start + 1)]


def test_every_package_and_module_is_listed() -> None:
    section = _what_is_here()
    root = REPO / "src" / "photogram"
    names = sorted(p.name for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists())
    names += sorted(p.stem for p in root.glob("*.py") if p.stem != "__init__")
    missing = [n for n in names if f"`photogram.{n}`" not in section]
    assert missing == [], f"not in 'What is here': {missing}"


def test_every_benchmark_is_named() -> None:
    missing = [p.name for p in sorted((REPO / "benchmarks").glob("*.py")) if p.name not in TEXT]
    assert missing == [], f"benchmarks the README never names: {missing}"
    named = set(re.findall(r"benchmarks/([a-z_0-9]+\.py)", TEXT))  # not the placeholder NAME.py
    absent = sorted(n for n in named if not (REPO / "benchmarks" / n).exists())
    assert absent == [], f"the README names benchmarks that do not exist: {absent}"


def test_make_bench_is_described_as_the_makefile_has_it() -> None:
    makefile = (REPO / "Makefile").read_text(encoding="utf-8")
    recipe = re.search(r"^bench:.*?\n((?:\t.*\n?)+)", makefile, re.M)
    assert recipe, "the Makefile has no bench target"
    ran = set(re.findall(r"benchmarks/(\w+\.py)", recipe.group(1)))
    at = TEXT.index("`make bench` runs")
    sentence = re.split(r"\.\s", TEXT[at:], maxsplit=1)[0]
    said = set(re.findall(r"`(\w+\.py)`", sentence))
    assert said == ran, f"README: `make bench` runs {sorted(said)}; the Makefile runs {sorted(ran)}"


def test_links_stay_in_the_repository() -> None:
    problems = []
    for target in re.findall(r"\]\(([^)\s]+)\)", TEXT):
        if re.match(r"[a-z]+://|#|mailto:", target):
            continue
        path = (REPO / target.split("#")[0]).resolve()
        if REPO not in path.parents and path != REPO:
            problems.append(f"{target}: outside the repository")
        elif not path.exists():
            problems.append(f"{target}: no such file")
    assert problems == []


def test_fast_subset_marker_exists() -> None:
    """The README's `-m 'not slow'` selects by a marker pytest knows."""
    assert "-m 'not slow'" in TEXT
    assert re.search(r'^\s*"slow:', (REPO / "pyproject.toml").read_text(encoding="utf-8"), re.M)


def test_quick_start_names_the_makefile_installs() -> None:
    """Each `pip install -e SPEC` of the Makefile is the one the quick start describes."""
    makefile = (REPO / "Makefile").read_text(encoding="utf-8")
    start = TEXT.index("## Quick start")
    quick_start = TEXT[start:TEXT.index("\n## ", start + 1)]
    specs = re.findall(r"pip install[^\n]*?-e\s+(\"[^\"]+\"|'[^']+'|\S+)", makefile)
    assert specs, "no pip install -e in the Makefile"
    missing = [spec for spec in specs if f"pip install -e {spec.strip(chr(39))}" not in quick_start.replace("'", '"')]
    assert missing == [], f"the quick start does not say the Makefile installs {missing}"
