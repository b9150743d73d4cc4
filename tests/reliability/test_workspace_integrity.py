"""Nothing silently wrong with a workspace (issue 17, findings 1, 4, 5, 6, 7, 8): the database file alone
is the database, a workspace knows its images, one process at a time, results of a model that changed are
dropped, options are checked before any work, and a second Ctrl-C never prints a traceback.

Everything goes through the command line on rendered images of the demo's textured room (480x360).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.cli import main
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at

CAMERA = Camera("PINHOLE", 480, 360, [390.0, 390.0, 240.0, 180.0])
TARGET = np.array([0.2, 0.6, 2.0])
FAST = ["--max-features", "1000", "--workers", "1", "--quiet", "--no-report"]


def _views(folder: Path, names: list[str], seed: int = 4, spread: float = 0.4) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    patches = box_room_scene(np.random.default_rng(seed))
    for name, angle in zip(names, np.linspace(-spread, spread, len(names)), strict=True):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        cv2.imwrite(str(folder / name), render(patches, CAMERA, look_at(center, TARGET)))


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """(image folder, camera file, a reconstructed workspace) of five views; tests copy the workspace."""
    root = tmp_path_factory.mktemp("integrity")
    images = root / "images"
    _views(images, [f"v{k}.png" for k in range(5)])
    camera = root / "camera.txt"
    camera.write_text("1 PINHOLE 480 360 390 390 240 180\n")
    assert main(["reconstruct", str(images), "-o", str(root / "ws"), "--camera", str(camera), *FAST]) == 0
    return images, camera, root / "ws"


def _copy(workspace: Path, where: Path) -> Path:
    shutil.copytree(workspace, where, ignore=shutil.ignore_patterns(".lock"))
    return where


def _count(db: Path, table: str) -> int:
    with sqlite3.connect(db) as conn:
        return conn.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]


def _registered(workspace: Path, k: int = 0) -> set[str]:
    from photogram.io.colmap_model import read_model

    model = read_model(workspace / "sparse" / str(k))
    return {model.images[i].name for i in model.registered_image_ids()}


# ------------------------------------------------------------------------------------------ 1. the .db alone


def test_database_file_alone_holds_every_row(project, tmp_path) -> None:
    _, _, workspace = project
    alone = tmp_path / "copy.db"
    shutil.copy(workspace / "database.db", alone)  # without database.db-wal / -shm
    assert not (tmp_path / "copy.db-wal").exists()
    assert _count(alone, "images") == 5
    assert _count(alone, "keypoints") == 5
    assert _count(alone, "descriptors") == 5
    assert _count(alone, "matches") == 10  # exhaustive over 5 images
    assert _count(alone, "two_view_geometries") == 10
    pycolmap = pytest.importorskip("pycolmap")
    db = pycolmap.Database.open(str(alone)) if hasattr(pycolmap.Database, "open") else pycolmap.Database(str(alone))
    try:
        assert db.num_images() == 5
        with sqlite3.connect(workspace / "database.db") as conn:
            keypoints = conn.execute("SELECT SUM(rows) FROM keypoints").fetchone()[0]
        assert db.num_keypoints() == keypoints > 0
        assert db.num_matched_image_pairs() == 10
    finally:
        db.close()


def test_a_reader_closing_last_still_leaves_a_whole_database_file(tmp_path) -> None:
    from photogram.io.colmap_db import ColmapDatabase

    path = tmp_path / "database.db"
    writer = ColmapDatabase(path)
    reader = ColmapDatabase(path, readonly=True)
    reader.images()
    writer.add_image("a.png", writer.add_camera(CAMERA))
    writer.close()
    reader.close()  # SQLite only checkpoints on the last close, and a read-only one cannot
    shutil.copy(path, tmp_path / "copy.db")
    assert _count(tmp_path / "copy.db", "images") == 1


# ------------------------------------------------------------------------------- 4. results of an old model


def test_evaluation_goes_when_the_model_it_describes_goes(project, tmp_path, capsys) -> None:
    images, camera, workspace = project
    ws = _copy(workspace, tmp_path / "ws")
    truth = shutil.copytree(ws / "sparse" / "0", tmp_path / "truth")
    assert main(["evaluate", str(ws), "--gt", f"colmap:{truth}"]) == 0
    assert (ws / "reports" / "evaluation.json").is_file()
    # the same model again (same images, options and seed): the evaluation still describes it
    assert main(["map", str(ws), "--quiet"]) == 0
    assert (ws / "reports" / "evaluation.json").is_file()
    # a re-run that ends with no model: the evaluation and the page must not show the old figures
    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(images / "v0.png", one / "v0.png")
    capsys.readouterr()
    assert main(["reconstruct", str(one), "-o", str(ws), "--camera", str(camera), "--overwrite",
                 "--max-features", "1000", "--workers", "1", "--quiet"]) == 1
    assert not (ws / "reports" / "evaluation.json").exists()
    page = (ws / "report.html").read_text(encoding="utf-8")
    assert "Evaluation against" not in page


# --------------------------------------------------------------------------- 6. the images it belongs to


def test_another_folder_is_refused_unless_overwrite(project, tmp_path, capsys) -> None:
    images, _camera, workspace = project
    ws = _copy(workspace, tmp_path / "ws")
    other = tmp_path / "other"
    _views(other, ["w0.png", "w1.png", "w2.png", "w3.png"], seed=7)
    before = (ws / "sparse" / "0" / "images.bin").read_bytes()
    capsys.readouterr()
    assert main(["reconstruct", str(other), "-o", str(ws), *FAST]) == 1
    err = capsys.readouterr().err
    assert f"is the workspace of {images.resolve()}" in err and "--overwrite" in err
    assert (ws / "sparse" / "0" / "images.bin").read_bytes() == before  # nothing was touched
    assert _count(ws / "database.db", "images") == 5
    assert main(["reconstruct", str(other), "-o", str(ws), "--overwrite", *FAST]) == 0
    assert _registered(ws) == {"w0.png", "w1.png", "w2.png", "w3.png"}
    with sqlite3.connect(ws / "database.db") as conn:
        names = {r[0] for r in conn.execute("SELECT name FROM images")}
        first_camera = conn.execute("SELECT MIN(camera_id) FROM cameras").fetchone()[0]
    assert names == {"w0.png", "w1.png", "w2.png", "w3.png"}
    assert first_camera == 1  # a fresh project: ids start again
    assert json.loads((ws / "project.json").read_text())["image_dir"] == str(other.resolve())


def test_moved_folder_with_the_same_images_is_accepted(project, tmp_path) -> None:
    images, camera, workspace = project
    ws = _copy(workspace, tmp_path / "ws")
    moved = shutil.copytree(images, tmp_path / "moved")
    assert main(["reconstruct", str(moved), "-o", str(ws), "--camera", str(camera), *FAST]) == 0
    assert len(_registered(ws)) == 5


def test_removed_image_leaves_the_database_and_the_model(project, tmp_path, caplog) -> None:
    images, camera, workspace = project
    ws = _copy(workspace, tmp_path / "ws")
    fewer = shutil.copytree(images, tmp_path / "fewer")
    (fewer / "v4.png").unlink()
    with caplog.at_level("WARNING"):
        assert main(["reconstruct", str(fewer), "-o", str(ws), "--camera", str(camera), *FAST]) == 0
    assert "1 image(s) no longer in" in caplog.text and "v4.png" in caplog.text
    assert "v4.png" not in _registered(ws) and len(_registered(ws)) == 4
    assert _count(ws / "database.db", "images") == 4
    assert _count(ws / "database.db", "matches") == 6  # no pair of the removed image is left


def test_stage_commands_refuse_a_folder_that_is_not_a_workspace(project, tmp_path, capsys) -> None:
    _, _, _workspace = project
    missing = tmp_path / "mistyped"
    for command in (["match", str(missing)], ["map", str(missing)]):
        assert main(command) == 1
        assert "not a photogram workspace" in capsys.readouterr().err
        assert not missing.exists()  # nothing is created for a mistyped path
    assert main(["reconstruct", str(tmp_path / "no-such-folder"), "-o", str(missing)]) == 1
    assert "no such image folder" in capsys.readouterr().err
    assert not missing.exists()


def test_map_before_match_says_which_stage_is_missing(project, tmp_path, capsys) -> None:
    images, _, _ = project
    ws = tmp_path / "ws"
    assert main(["features", str(images), "-o", str(ws), "--max-features", "500", "--workers", "1", "--quiet"]) == 0
    capsys.readouterr()
    assert main(["map", str(ws), "--quiet"]) == 1
    assert f"run `photogram match {ws}` first" in capsys.readouterr().err
    empty = tmp_path / "empty"
    (empty / "sparse").mkdir(parents=True)
    sqlite3.connect(empty / "database.db").close()
    assert main(["match", str(empty), "--quiet"]) == 1
    assert "no features yet" in capsys.readouterr().err


# ------------------------------------------------------------------------------------- 7. one at a time


def test_second_process_is_refused_and_a_killed_ones_lock_is_taken_over(project, tmp_path, capsys) -> None:
    _, _, workspace = project
    ws = _copy(workspace, tmp_path / "ws")
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom photogram.io.workspace import Workspace\n"
         f"with Workspace({str(ws)!r}).exclusive('photogram map'):\n    print('held', flush=True)\n"
         "    time.sleep(120)\n"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(["map", str(ws), "--quiet"]) == 1
        err = capsys.readouterr().err
        assert f"in use by process {holder.pid} (photogram map" in err
    finally:
        holder.kill()  # SIGKILL: no clean-up runs, the lock file stays behind
        holder.wait()
    assert (ws / ".lock").exists()
    assert main(["map", str(ws), "--quiet"]) == 0


# ------------------------------------------------------------------------------ 5. options, at parse time

BAD_OPTIONS = [
    (["--ratio", "0"], "argument --ratio: must be in (0, 1], got 0"),
    (["--ratio", "-1"], "argument --ratio: must be in (0, 1]"),
    (["--ratio", "nan"], "argument --ratio: must be a finite number"),
    (["--ratio", "2"], "argument --ratio: must be in (0, 1], got 2"),
    (["--window", "-1"], "argument --window: must be an integer >= 1"),
    (["--pairs", "sequential:0"], "argument --pairs: pair pattern 'sequential:0'"),
    (["--pairs", "sequential:-2"], "argument --pairs: pair pattern 'sequential:-2'"),
    (["--pairs", "sequential:abc"], "argument --pairs: pair pattern 'sequential:abc'"),
    (["--pairs", "gps:8:-5"], "argument --pairs: pair pattern 'gps:8:-5'"),
    (["--pairs", "exhaustive:3"], "argument --pairs: pair pattern 'exhaustive:3': expected exhaustive"),
    (["--max-features", "0"], "argument --max-features: must be an integer >= 1"),
    (["--max-features", "-1"], "argument --max-features: must be an integer >= 1"),
    (["--workers", "-3"], "argument --workers: must be an integer >= 0"),
    (["--max-image-size", "-5"], "argument --max-image-size: must be an integer >= 0"),
    (["--max-reproj-error", "0"], "argument --max-reproj-error: must be a number > 0"),
    (["--frame-step", "0"], "argument --frame-step: must be an integer >= 1"),
    (["--frame-step", "2", "--frame-every", "1"], "not allowed with argument"),
    (["--gps-accuracy", "0"], "argument --gps-accuracy: GPS accuracy '0'"),
    (["--seed", "-1"], "argument --seed: must be an integer >= 0"),
    (["--thermal-clip", "60"], "argument --thermal-clip: must be in [0, 50)"),
    (["--fix-intrinsics", "--refine-intrinsics"], "not allowed with argument"),
]


@pytest.mark.parametrize("options,message", BAD_OPTIONS, ids=[" ".join(o) for o, _ in BAD_OPTIONS])
def test_numeric_options_are_checked_before_any_work(tmp_path, capsys, options, message) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["reconstruct", str(tmp_path), "-o", str(tmp_path / "ws"), *options])
    assert stop.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "ws").exists()


def test_max_image_size_zero_means_full_size_and_help_says_so(capsys) -> None:
    from photogram.cli import build_parser
    from photogram.commands.pipeline_options import config_from_args

    args = build_parser().parse_args(["reconstruct", "IMAGES", "-o", "WS", "--max-image-size", "0"])
    assert config_from_args(args).features.sift.max_image_size == 0
    with pytest.raises(SystemExit):
        main(["reconstruct", "--help"])
    assert "0: full size" in capsys.readouterr().out


# ------------------------------------------------------------------------------------- 8. no tracebacks


def test_internal_errors_are_one_line_and_debug_shows_the_traceback(tmp_path, capsys, monkeypatch) -> None:
    import photogram.pipeline

    def broken(*args, **kwargs):
        raise ZeroDivisionError("division by zero")

    images = tmp_path / "images"
    _views(images, ["a.png", "b.png"])
    monkeypatch.setattr(photogram.pipeline, "run_features", broken)  # a bug in a stage, not bad input
    assert main(["reconstruct", str(images), "-o", str(tmp_path / "ws"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "internal error: ZeroDivisionError: division by zero" in err and "--debug" in err
    assert "Traceback" not in err
    assert main(["reconstruct", str(images), "-o", str(tmp_path / "ws"), "--quiet", "--debug"]) == 2
    assert "Traceback (most recent call last)" in capsys.readouterr().err


def test_ctrl_c_inside_numba_code_waits_until_it_returns() -> None:
    """Numba's and llvmlite's Python code runs as callbacks of native code while a kernel compiles or loads
    from the cache; a KeyboardInterrupt raised there cannot unwind through C (a cold-cache run stopped at that
    moment crashed with signal 11). The first Ctrl-C's handler defers it until that code has returned."""
    from photogram.cli import _interrupts, inside_native_callback

    kernel_code = {"__name__": "numba.core.fake_compiler"}
    exec("import os, signal, sys, time\n"
         "def compile_kernel(seconds):\n"
         "    os.kill(os.getpid(), signal.SIGINT)\n"
         "    start = time.monotonic()\n"
         "    while time.monotonic() - start < seconds:\n"
         "        pass\n"
         "    return 'compiled'\n"
         "def frame():\n"
         "    return sys._getframe()\n", kernel_code)
    assert inside_native_callback(kernel_code["frame"]()) and not inside_native_callback(sys._getframe())
    returned = []
    with pytest.raises(KeyboardInterrupt), _interrupts("test"):
        returned.append(kernel_code["compile_kernel"](0.3))  # not interrupted inside
        time.sleep(2.0)  # the deferred interrupt arrives here
    assert returned == ["compiled"]


def test_a_second_ctrl_c_stops_at_once_without_a_traceback(project, tmp_path) -> None:
    _images, camera, _ = project
    many = tmp_path / "images"
    _views(many, [f"v{k:02d}.png" for k in range(12)], spread=0.5)
    run = subprocess.Popen([sys.executable, "-m", "photogram.cli", "reconstruct", str(many), "-o", str(tmp_path / "ws"),
                            "--camera", str(camera), "--workers", "2", "--max-features", "1500"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True,
                           env={**os.environ, "PYTHONUNBUFFERED": "1"})
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (tmp_path / "ws" / "database.db").exists():
        time.sleep(0.2)
    time.sleep(3)  # inside the features or matching stage, with worker processes and progress threads
    # Ctrl-C in a terminal signals the whole foreground process group: the run and its workers
    os.killpg(run.pid, signal.SIGINT)
    time.sleep(0.3)
    if run.poll() is None:
        os.killpg(run.pid, signal.SIGINT)
    _, err = run.communicate(timeout=60)  # returns once no process of the run holds the pipe
    assert run.returncode == 130, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert "work" in err and "kept" in err
    with sqlite3.connect(tmp_path / "ws" / "database.db") as conn:  # what was committed is intact
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
