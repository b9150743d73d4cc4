"""Interruption and determinism (issue 13): kill `photogram reconstruct` in each stage, resume, compare.

A run is started in a subprocess and killed (SIGINT, then SIGKILL on a second run) while it is in the
features, the matching or the mapping stage; a last run resumes. It must skip the work already done
(read off the counters it logs), leave a database that passes ``PRAGMA integrity_check``, and end with
model files byte-identical to an uninterrupted run's. Two uninterrupted runs with the same seed give
byte-identical model files; another seed gives a model within the pipeline's accuracy bounds.
"""

from __future__ import annotations

import json
import re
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
from photogram.evaluation import GroundTruthCamera, evaluate
from photogram.io.colmap_model import read_model
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at

pytestmark = pytest.mark.slow

MODEL_FILES = ("cameras.bin", "images.bin", "points3D.bin", "points3D.ply")
CAMERA = Camera("PINHOLE", 480, 360, [390.0, 390.0, 240.0, 180.0])


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """Ten rendered views, the camera file and the true poses."""
    root = tmp_path_factory.mktemp("interrupt")
    images = root / "images"
    images.mkdir()
    patches = box_room_scene(np.random.default_rng(11))
    truth = {}
    for k, angle in enumerate(np.linspace(-0.5, 0.5, 10)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        pose = look_at(center, np.array([0.2, 0.6, 2.0]))
        cv2.imwrite(str(images / f"v{k:02d}.png"), render(patches, CAMERA, pose))
        truth[f"v{k:02d}.png"] = GroundTruthCamera(pose, 390.0)
    (root / "camera.txt").write_text("1 PINHOLE 480 360 390 390 240 180\n")
    return root, truth


def _command(root: Path, workspace: Path, *extra: str) -> list[str]:
    # one process: the stages run long enough (a few seconds each) to be caught in the act
    return [sys.executable, "-m", "photogram.cli", "reconstruct", str(root / "images"), "-o", str(workspace),
            "--camera", str(root / "camera.txt"), "--workers", "1", "--no-report", "--quiet", *extra]


def _run(root: Path, workspace: Path, *extra: str) -> subprocess.CompletedProcess:
    run = subprocess.run(_command(root, workspace, *extra), capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return run


def _counts(workspace: Path) -> tuple[int, int]:
    """(images with keypoints, verified pairs) in the database, read without disturbing the writer."""
    db = workspace / "database.db"
    if not db.is_file():
        return 0, 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=0.2) as con:
            images = con.execute("SELECT COUNT(*) FROM keypoints").fetchone()[0]
            pairs = con.execute("SELECT COUNT(*) FROM two_view_geometries").fetchone()[0]
        return int(images), int(pairs)
    except sqlite3.Error:
        return 0, 0


def _stage_done(workspace: Path, stage: str) -> bool:
    try:
        return bool(json.loads((workspace / "stages.json").read_text())["stages"][stage]["done"])
    except (OSError, ValueError, KeyError):
        return False


def _in_stage(workspace: Path, stage: str) -> bool:
    images, pairs = _counts(workspace)
    if stage == "features":
        return 2 <= images < 10
    if stage == "matching":
        return _stage_done(workspace, "features") and 3 <= pairs < 45
    return _stage_done(workspace, "matching") and not _stage_done(workspace, "mapping")


def _interrupt(root: Path, workspace: Path, stage: str, sig: int) -> tuple[int, int]:
    """Start a run, send ``sig`` once it is inside ``stage``; returns the counts at that moment."""
    proc = subprocess.Popen(_command(root, workspace), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    try:
        while not _in_stage(workspace, stage):
            if proc.poll() is not None:
                pytest.fail(f"the run ended before it could be interrupted in {stage}: {proc.stderr.read()}")
            if time.monotonic() > deadline:
                pytest.fail(f"the run never reached {stage}")
            time.sleep(0.02)
        if stage == "mapping":
            time.sleep(0.3)
        counts = _counts(workspace)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    if sig == signal.SIGINT:
        assert proc.returncode in (130, 1, -signal.SIGINT), err
        if proc.returncode == 130:
            assert "interrupted" in err and "resume" in err
    else:
        assert proc.returncode == -signal.SIGKILL
    return counts


def _last_counter(workspace: Path, stage: str) -> tuple[int, int]:
    """(items done by the last run, items it found already done), from the workspace log."""
    pattern = {"features": r"features: (\d+) images described, (\d+) already done",
               "matching": r"matching: (\d+) pairs matched and verified, (\d+) already done"}[stage]
    found = re.findall(pattern, (workspace / "logs" / "photogram.log").read_text(encoding="utf-8"))
    assert found, f"no {stage} counter in the log"
    return int(found[-1][0]), int(found[-1][1])


def _assert_same_model_files(workspace: Path, reference: Path) -> None:
    for name in MODEL_FILES:
        ours, theirs = workspace / "sparse" / "0" / name, reference / "sparse" / "0" / name
        assert ours.read_bytes() == theirs.read_bytes(), f"{name} differs from the uninterrupted run's"


@pytest.fixture(scope="module")
def reference(scene, tmp_path_factory):
    root, _ = scene
    workspace = tmp_path_factory.mktemp("reference") / "ws"
    _run(root, workspace)
    return workspace


def test_killed_run_resumes_to_the_same_model(scene, reference, tmp_path) -> None:
    """One workspace through the stages: in each, SIGINT, then SIGKILL, then on to the next."""
    root, _ = scene
    workspace = tmp_path / "ws"
    for stage in ("features", "matching", "mapping"):
        done_at_sigint = _interrupt(root, workspace, stage, signal.SIGINT)
        done_at_sigkill = _interrupt(root, workspace, stage, signal.SIGKILL)
        with sqlite3.connect(workspace / "database.db") as con:
            assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        if stage == "features":
            assert done_at_sigkill[0] >= done_at_sigint[0] >= 2
            first_skipped = done_at_sigkill[0]
        if stage == "matching":  # the run that was killed here had to finish the features first
            described, skipped = _last_counter(workspace, "features")
            assert skipped >= first_skipped and described + skipped == 10
            assert done_at_sigkill[1] >= done_at_sigint[1] >= 3
            pairs_skipped = done_at_sigkill[1]
    _run(root, workspace)
    verified, skipped = _last_counter(workspace, "matching")
    assert (verified, skipped) == (0, 45)  # the runs killed in mapping had finished the matching
    assert _last_counter(workspace, "features") == (0, 10)  # and nothing was redone after
    with sqlite3.connect(workspace / "database.db") as con:
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    log = (workspace / "logs" / "photogram.log").read_text(encoding="utf-8")
    resumed = [tuple(map(int, m)) for m in re.findall(r"matching: (\d+) pairs matched and verified, (\d+) already done",
                                                      log)]
    assert any(done >= pairs_skipped for _, done in resumed)  # matching resumed, not restarted
    _assert_same_model_files(workspace, reference)


def test_same_seed_same_bytes_other_seed_same_accuracy(scene, reference, tmp_path) -> None:
    root, truth = scene
    again = tmp_path / "again"
    _run(root, again)
    _assert_same_model_files(again, reference)
    other = tmp_path / "seed7"
    _run(root, other, "--seed", "7")
    for workspace in (reference, other):
        result = evaluate(read_model(workspace / "sparse" / "0"), truth)
        assert result.num_registered == 10
        assert result.relative_rotation_error_median_deg <= 0.1
