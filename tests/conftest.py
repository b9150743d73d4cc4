"""Session-wide fixtures shared by tests in several folders."""

from __future__ import annotations

import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from photogram.datasets.strecha import shared_data_dir

FOUNTAIN_SIZE = 700  # --max-image-size of the shared fountain-P11 reconstruction


@dataclass(frozen=True)
class FountainWorkspace:
    """A finished ``photogram reconstruct`` workspace of Strecha fountain-P11 (read it through :meth:`copy`).

    Attributes:
        images: the scene's image folder.
        path: the workspace (features, matches, ``sparse/0``), never to be written by a test.
        options: the ``photogram reconstruct IMAGES -o WORKSPACE`` options that made it; a run with
            them (and later stages' options) on a copy resumes it: features, matching, mapping found done.
        stdout: what that run printed.
    """

    images: Path
    path: Path
    options: tuple[str, ...]
    stdout: str

    def copy(self, destination: Path) -> Path:
        """A copy of the workspace at ``destination`` (the tests' own to change)."""
        shutil.copytree(self.path, destination)
        return destination


@pytest.fixture(scope="session")
def fountain_workspace(tmp_path_factory) -> FountainWorkspace:
    """fountain-P11 (11 views, 3072x2048) reconstructed once per session by ``photogram reconstruct`` at
    700 px with no intrinsics given (the uncalibrated route), without the report. The dense test
    (tests/real/test_dense_real.py) and the browser report test (tests/report/test_report_browser.py)
    each used to reconstruct it themselves (at 600 px uncalibrated and at 700 px with the ground-truth
    camera); they now work on copies of this one."""
    images = shared_data_dir() / "strecha-fountain-P11" / "images"
    if not images.is_dir():
        pytest.skip(f"real dataset strecha-fountain-P11 not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
    path = tmp_path_factory.mktemp("fountain-shared") / "ws"
    options = ("--max-image-size", str(FOUNTAIN_SIZE), "--no-report")
    run = subprocess.run([sys.executable, "-m", "photogram.cli", "reconstruct", str(images), "-o", str(path), *options,
                          "--quiet"], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    return FountainWorkspace(images, path, options, run.stdout)
