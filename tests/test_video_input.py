"""A video file as input: frames sampled into the workspace, matched in sequence, reconstructed."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.cli import main
from photogram.io.colmap_model import read_model
from photogram.io.video import extract_video_frames
from photogram.io.workspace import Workspace
from photogram.scene.render import box_room_scene, render
from photogram.scene.synthetic import look_at


@pytest.fixture(scope="module")
def room_video(tmp_path_factory):
    """A 2 s, 15 fps MJPEG video of the demo room from a camera moving along an arc."""
    path = tmp_path_factory.mktemp("video") / "walk.avi"
    patches = box_room_scene(np.random.default_rng(3))
    camera = Camera("PINHOLE", 480, 360, [390.0, 390.0, 240.0, 180.0])
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 15, (480, 360))
    assert writer.isOpened(), "OpenCV cannot write MJPEG AVI here"
    for angle in np.linspace(-0.45, 0.45, 30):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6, 1.6 - 4.5 * np.cos(angle)])
        writer.write(render(patches, camera, look_at(center, np.array([0.2, 0.6, 2.0]))))
    writer.release()
    return path


def test_frames_by_step_are_written_once(room_video, tmp_path) -> None:
    frames = extract_video_frames(room_video, tmp_path / "frames", every_n=5)
    assert [p.name for p in frames] == [f"frame_{i:06d}.png" for i in range(0, 30, 5)]
    manifest = json.loads((tmp_path / "frames" / "frames.json").read_text())
    assert [f["index"] for f in manifest["frames"]] == list(range(0, 30, 5))
    stamp = frames[0].stat().st_mtime_ns
    again = extract_video_frames(room_video, tmp_path / "frames", every_n=5)  # same rule: nothing decoded
    assert again == frames and frames[0].stat().st_mtime_ns == stamp
    other = extract_video_frames(room_video, tmp_path / "frames", every_n=10)
    assert [p.name for p in other] == [f"frame_{i:06d}.png" for i in range(0, 30, 10)]


def test_not_a_video_is_a_clear_error(tmp_path) -> None:
    bad = tmp_path / "clip.mp4"
    bad.write_bytes(b"\x00" * 64)
    with pytest.raises(ValueError, match=r"clip\.mp4"):
        extract_video_frames(bad, tmp_path / "frames")


def test_reconstruct_from_a_video(room_video, tmp_path, capsys) -> None:
    camera = tmp_path / "camera.txt"
    camera.write_text("1 PINHOLE 480 360 390 390 240 180\n")
    code = main(["reconstruct", str(room_video), "-o", str(tmp_path / "ws"), "--camera", str(camera),
                 "--frame-step", "3", "--window", "4", "--max-image-size", "480", "--quiet"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "10 frames of" in out
    model = read_model(tmp_path / "ws" / "sparse" / "0")
    assert len(model.registered_image_ids()) == 10
    assert model.mean_reprojection_error() < 1.0
    with Workspace(tmp_path / "ws") as ws:  # sequential pairs, window 4: 9 + 8 + 7 + 6, not all 45
        assert len(ws.db.all_two_view_geometries()) == 30
