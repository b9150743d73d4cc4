"""Progress bars: on when asked, off with --quiet, and never in the way of the values."""

from __future__ import annotations

from photogram.progress import ProgressBar, progress, set_progress


def test_bars_write_to_stderr_only_when_enabled(capsys) -> None:
    try:
        set_progress(True)
        assert list(progress(range(5), total=5, desc="features", unit="img")) == [0, 1, 2, 3, 4]
        with ProgressBar(3, desc="mapping") as bar:
            bar.update(2)
            bar.set_postfix(points=10)
        err = capsys.readouterr().err
        assert "features" in err and "mapping" in err
        set_progress(False)
        assert list(progress(iter("ab"))) == ["a", "b"]
        with ProgressBar(3, desc="quiet") as bar:
            bar.update()
        captured = capsys.readouterr()
        assert captured.err == "" and captured.out == ""
    finally:
        set_progress(None)
