"""Bad options and failures of ``mosaic``, ``orthophoto``, ``report`` and ``view`` end with one clear line and
a non-zero exit code, before any work where the problem is in the options (issue 17), and the shared
argparse types of photogram.commands._common give messages in the option's own name."""

from __future__ import annotations

import argparse
import socket

import numpy as np
import pytest

from photogram.cli import build_parser, main
from photogram.commands import _common
from photogram.io.images import write_image


def _parse_error(argv: list[str], capsys) -> str:
    """Run the CLI on ``argv``, expect argparse to refuse it (exit 2) and return the error line."""
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


# ---------------------------------------------------------------------------------------- _common helpers


def _refuses(parse, text: str) -> str:
    with pytest.raises(argparse.ArgumentTypeError) as err:
        parse(text)
    return str(err.value)


def test_number_types_accept_their_range_and_reject_the_rest() -> None:
    assert _common.positive_int("3") == 3 and _common.nonnegative_int("0") == 0
    assert _refuses(_common.positive_int, "0") == "must be an integer >= 1, got 0"
    assert _refuses(_common.nonnegative_int, "-1") == "must be an integer >= 0, got -1"
    assert _refuses(_common.positive_int, "2.5") == "must be an integer, got '2.5'"
    assert _common.positive_float("1e-3") == 1e-3 and _common.nonnegative_float("0") == 0.0
    assert _refuses(_common.positive_float, "0") == "must be a number > 0, got 0"
    assert _refuses(_common.positive_float, "-1") == "must be a number > 0, got -1"
    assert _refuses(_common.negative_float, "0") == "must be a number < 0, got 0"
    for bad in ("nan", "inf", "-inf", "NaN"):
        assert "must be a finite number" in _refuses(_common.positive_float, bad)
        assert "must be a finite number" in _refuses(_common.float_range(), bad)
    assert _refuses(_common.positive_float, "abc") == "must be a number, got 'abc'"
    ratio = _common.unit_interval_float()  # (0, 1]
    assert ratio("1") == 1.0 and ratio("0.5") == 0.5
    assert _refuses(ratio, "2") == "must be in (0, 1], got 2"
    assert _refuses(ratio, "0") == "must be in (0, 1], got 0"
    closed = _common.unit_interval_float(inclusive=True)
    assert closed("0") == 0.0 and closed("1") == 1.0
    half_open = _common.float_range(-1, 1, inclusive=(True, False))
    assert half_open("-1") == -1.0 and _refuses(half_open, "1") == "must be in [-1, 1), got 1"
    assert _common.int_range(2, 4)("4") == 4 and _refuses(_common.int_range(2, 4), "5") == \
        "must be an integer in 2..4, got 5"
    with pytest.raises(ValueError, match="empty"):
        _common.float_range(1, 0)
    with pytest.raises(ValueError, match="empty"):
        _common.int_range(3, 2)


def test_port_number_and_paths() -> None:
    assert _common.port_number("0") == 0 and _common.port_number("65535") == 65535
    assert _refuses(_common.port_number, "70000") == "must be a port number in 0..65535, got 70000"
    assert _refuses(_common.port_number, "-1") == "must be a port number in 0..65535, got -1"
    supported = _common.supported_image_extensions()
    assert {".png", ".jpg", ".tif"} <= set(supported) and ".xyz" not in supported


def test_path_types(tmp_path) -> None:
    assert _common.image_output_path(str(tmp_path / "m.png")) == str(tmp_path / "m.png")
    message = _refuses(_common.image_output_path, str(tmp_path / "m.xyz"))
    assert "OpenCV cannot write .xyz images" in message and ".png" in message and ".jpg" in message
    assert "no file extension" in _refuses(_common.image_output_path, str(tmp_path / "mosaic"))
    assert "does not exist" in _refuses(_common.image_output_path, str(tmp_path / "missing" / "m.png"))
    assert "does not exist" in _refuses(_common.output_file, str(tmp_path / "missing" / "r.json"))
    assert "is a folder" in _refuses(_common.output_file, str(tmp_path))
    assert _common.existing_folder(str(tmp_path)) == str(tmp_path)
    assert "no such folder" in _refuses(_common.existing_folder, str(tmp_path / "nope"))


# ---------------------------------------------------------------------------------------- mosaic, orthophoto


def test_mosaic_refuses_an_unwritable_extension_before_any_work(tmp_path, capsys) -> None:
    # the images do not even exist: the output is checked at parse time, before they are read
    line = _parse_error(["mosaic", str(tmp_path / "a.png"), str(tmp_path / "b.png"), "-o", str(tmp_path / "m.xyz")],
                        capsys)
    assert line.startswith("photogram mosaic: error: argument -o/--output:")
    assert "OpenCV cannot write .xyz images; give one of .png, .jpg" in line
    assert not list(tmp_path.iterdir())
    line = _parse_error(["mosaic", "a.png", "b.png", "-o", str(tmp_path / "no" / "m.png")], capsys)
    assert "folder" in line and "does not exist" in line


def test_orthophoto_refuses_an_unwritable_extension_and_bad_numbers(tmp_path, capsys) -> None:
    base = ["orthophoto", str(tmp_path), "--images", str(tmp_path)]
    line = _parse_error([*base, "-o", str(tmp_path / "o.xyz")], capsys)
    assert "argument -o/--output:" in line and "cannot write .xyz" in line and ".tif" in line
    out = ["-o", str(tmp_path / "o.png")]
    assert _parse_error([*base, *out, "--gsd", "-1"], capsys).endswith("argument --gsd: must be a number > 0, got -1")
    assert "argument --gsd: must be a finite number, got nan" in _parse_error([*base, *out, "--gsd", "nan"], capsys)
    assert "argument --model-index: must be an integer >= 0" in _parse_error([*base, *out, "--model-index", "-2"],
                                                                            capsys)
    assert "argument --plane-threshold: must be a number > 0" in _parse_error(
        [*base, *out, "--plane-threshold", "0"], capsys)
    assert "argument --images:" in _parse_error(["orthophoto", str(tmp_path), "--images", str(tmp_path / "x"), *out],
                                                capsys)


@pytest.mark.parametrize(("option", "value", "message"), [
    ("--reference", "-1", "must be an integer >= 0, got -1"),
    ("--bands", "0", "must be an integer >= 1, got 0"),
    ("--max-error", "0", "must be a number > 0, got 0"),
    ("--max-error", "inf", "must be a finite number, got inf"),
    ("--min-inliers", "0", "must be an integer >= 1, got 0"),
    ("--max-image-size", "-5", "must be an integer >= 0, got -5"),
    ("--max-features", "many", "must be an integer, got 'many'"),
    ("--scale", "-0.5", "must be a number > 0, got -0.5"),
])
def test_mosaic_numbers_are_checked_at_parse_time(tmp_path, capsys, option, value, message) -> None:
    line = _parse_error(["mosaic", "a.png", "b.png", "-o", str(tmp_path / "m.png"), option, value], capsys)
    assert line == f"photogram mosaic: error: argument {option}: {message}"


def test_mosaic_runtime_errors_are_one_line_with_exit_code_1(tmp_path, capsys) -> None:
    assert main(["mosaic", str(tmp_path / "a.png"), str(tmp_path / "b.png"), "-o", str(tmp_path / "m.png")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("photogram mosaic: error:") and "a.png: no such image or folder" in err
    assert len(err.strip().splitlines()) == 1


def test_an_image_opencv_cannot_encode_is_a_value_error_naming_the_file(tmp_path) -> None:
    with pytest.raises(ValueError, match=r"x\.jpg: OpenCV cannot encode"):
        write_image(str(tmp_path / "x.jpg"), np.zeros((4, 4, 5), np.uint8))  # the writer of mosaic -o
    assert not (tmp_path / "x.jpg").exists()


# ---------------------------------------------------------------------------------------- report, view


@pytest.mark.parametrize("port", ["70000", "-1", "http"])
def test_view_port_is_checked_at_parse_time(tmp_path, capsys, port) -> None:
    line = _parse_error(["view", str(tmp_path), "--port", port, "--no-browser"], capsys)
    assert line.startswith("photogram view: error: argument --port: must be")


def test_report_options_are_checked_at_parse_time(tmp_path, capsys) -> None:
    line = _parse_error(["report", str(tmp_path), "--max-points", "0"], capsys)
    assert line == "photogram report: error: argument --max-points: must be an integer >= 1, got 0"
    assert "argument workspace:" in _parse_error(["report", str(tmp_path / "nope")], capsys)
    assert "argument -o/--output:" in _parse_error(["report", str(tmp_path), "-o", str(tmp_path / "a" / "r.html")],
                                                   capsys)


def test_view_on_a_port_in_use_names_the_port_and_the_way_out(tmp_path, capsys) -> None:
    (tmp_path / "report.html").write_bytes(b"the good page")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        assert main(["view", str(tmp_path), "--port", str(port), "--no-browser"]) == 1
    err = capsys.readouterr().err.strip()
    assert err == (f"photogram view: error: port {port} is in use; choose another with --port N, "
                   "or --port 0 for any free one")
    assert (tmp_path / "report.html").read_bytes() == b"the good page"  # nothing was done


def test_view_of_an_unreadable_database_fails_and_keeps_the_page(tmp_path, capsys) -> None:
    (tmp_path / "database.db").write_bytes(np.random.default_rng(0).bytes(8192))
    (tmp_path / "report.html").write_bytes(b"the good page")
    assert main(["view", str(tmp_path), "--port", "0", "--no-browser"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("photogram view: error:") and "the database is unreadable" in err
    assert "database.db" in err and "photogram reconstruct" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / "report.html").read_bytes() == b"the good page"


# ---------------------------------------------------------------------------------------- help texts


def _subparser(name: str) -> argparse.ArgumentParser:
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices[name]


@pytest.mark.parametrize("name", ["mosaic", "orthophoto", "report", "view"])
def test_every_option_has_help_with_its_default(name) -> None:
    parser = _subparser(name)
    text = parser.format_help()
    assert "``" not in text
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{name} {action.dest}: no help text"
        assert "``" not in action.help
        takes_value = action.nargs != 0  # not a flag such as --quiet
        shown = action.default not in (None, False, argparse.SUPPRESS)
        if action.option_strings and takes_value and shown and not action.required:
            assert "default" in action.help, f"{name} {action.option_strings[0]}: the help does not show its default"
            assert str(action.default) in action.help % {"default": action.default}
