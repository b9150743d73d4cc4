"""A video file as reconstruction input: sampled frames written once into the workspace.

A robot or drone camera usually records video. :func:`extract_video_frames` samples it with
:class:`photogram.io.images.VideoFrames` (by time, by count or by image motion) and writes the kept
frames as lossless PNG files ``frame_<index>.png`` (index: frame number in the file), each written
atomically, plus ``frames.json`` (the rule, and index and timestamp per frame) written last. A re-run
with the same rule finds ``frames.json`` and decodes nothing; a run that was interrupted writes the
frames again (identical bytes), so the folder never holds a partial frame.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from photogram.io.atomic import atomic_write_json
from photogram.io.images import VideoFrames, write_png

VIDEO_EXTENSIONS = frozenset({".mp4", ".mov", ".avi", ".mkv", ".m4v", ".webm", ".mpg", ".mpeg", ".wmv"})


def is_video_file(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` is a file with a video extension (case-insensitive)."""
    path = Path(path)
    return path.is_file() and path.suffix.lower() in VIDEO_EXTENSIONS


def extract_video_frames(video: str | os.PathLike[str], out_dir: str | os.PathLike[str],
                         every_seconds: float | None = None, every_n: int | None = None,
                         min_motion_px: float | None = None) -> list[Path]:
    """Write the sampled frames of ``video`` into ``out_dir``; returns their paths in time order.

    Args:
        video: a file OpenCV can decode.
        out_dir: folder for the frames (created).
        every_seconds, every_n, min_motion_px: the sampling rule of :class:`VideoFrames` (at most one;
            none keeps every frame).
    Raises:
        ValueError: the file is not a decodable video, or no frame could be read from it.
    """
    frames = VideoFrames(video, every_seconds=every_seconds, every_n=every_n, min_motion_px=min_motion_px)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rule = {"video": str(Path(video).resolve()), "size_bytes": Path(video).stat().st_size,
            "every_seconds": every_seconds, "every_n": every_n, "min_motion_px": min_motion_px}
    manifest = out / "frames.json"
    if manifest.is_file():
        try:
            record = json.loads(manifest.read_text())
            paths = [out / f["name"] for f in record["frames"]]
            if record.get("rule") == rule and all(p.is_file() for p in paths):
                return paths
        except (ValueError, KeyError, TypeError):
            pass  # unreadable manifest: extract again
    written = []
    for index, timestamp, image in frames:
        name = f"frame_{index:06d}.png"
        write_png(out / name, image, fsync=False)  # the manifest, written last, is synced
        written.append({"name": name, "index": int(index), "timestamp_s": float(timestamp)})
    if not written:
        raise ValueError(f"{video}: no frame could be decoded")
    atomic_write_json(manifest, {"rule": rule, "frames": written})
    return [out / f["name"] for f in written]
