"""Every file parser of photogram with a valid sample file, and byte-level mutations of it (issue 13).

A parser passes on a mutated file when it returns a result or raises a ``ValueError`` (photogram's
error family: ``FileFormatError``, ``ImageReadError``...) whose message names the file; any other
exception (IndexError, struct.error, UnicodeDecodeError, sqlite3.DatabaseError, ...) is an unhandled
crash. Used by tests/reliability/test_fuzz.py (hypothesis, CI) and benchmarks/fuzz.py (long run).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from photogram.camera import Camera
from photogram.io.bal import read_bal
from photogram.io.camera_files import (
    read_camera_file,
    read_colmap_cameras_txt,
    read_middlebury_par,
    read_opencv_camera,
    read_strecha_camera_file,
)
from photogram.io.colmap_db import ColmapDatabase
from photogram.io.colmap_model import read_model, write_model
from photogram.io.given_matches import read_matching_file
from photogram.io.ply import read_ply, write_ply
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.synthetic import look_at


@dataclass(frozen=True)
class Target:
    """A parser: ``make(folder)`` writes a valid sample and returns the file to mutate; ``parse(path)``
    reads what the mutation left (``path`` is that file)."""

    name: str
    make: Callable[[Path], Path]
    parse: Callable[[Path], object]


def _small_model() -> Reconstruction:
    rng = np.random.default_rng(0)
    rec = Reconstruction()
    cam = rec.add_camera(Camera("SIMPLE_RADIAL", 640, 480, [500.0, 320.0, 240.0, 0.01]))
    for k in range(3):
        pose = look_at(np.array([k - 1.0, 0.0, -4.0]), np.zeros(3))
        rec.add_image(Image(k + 1, f"im{k}.png", cam, pose, rng.uniform(0, 480, (6, 2))))
    for n in range(5):
        rec.add_point3d(rng.normal(size=3), np.array([1, 2, 3]), np.array([n, n, n]))
    return rec


def _model(binary: bool, which: str) -> Callable[[Path], Path]:
    def make(folder: Path) -> Path:
        write_model(_small_model(), folder / "model", binary=binary)
        return folder / "model" / which
    return make


def _bal(folder: Path) -> Path:
    path = folder / "problem.txt"
    lines = ["2 3 4", "0 0 0.1 0.2", "1 0 -0.3 0.4", "0 1 0.5 -0.6", "1 2 0.7 0.8"]
    lines += [str(v) for v in np.linspace(0.01, 0.9, 18)] + [str(v) for v in np.linspace(-1, 1, 9)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _matching(folder: Path) -> Path:
    path = folder / "matching1.txt"
    path.write_text("nFeatures: 3\n2 255 0 0 10.5 20.25 2 30.0 40.5\n3 0 255 0 11 21 2 31 41 3 51 61\n"
                    "2 0 0 255 12.5 22.5 4 32 42\n")
    return path


def _strecha(folder: Path) -> Path:
    path = folder / "0000.jpg.camera"
    world_from_cam = look_at(np.array([-7.8, 1.4, 1.0]), np.zeros(3)).inverse()  # Strecha stores R, C
    rows = [[2759.48, 0, 1520.69], [0, 2764.16, 1006.81], [0, 0, 1], [0, 0, 0],
            *world_from_cam.rotation.tolist(), world_from_cam.translation.tolist(), [3072, 2048]]
    path.write_text("".join(" ".join(repr(float(v)) if i < 8 else str(int(v)) for v in row) + "\n"
                            for i, row in enumerate(rows)))
    return path


def _par(folder: Path) -> Path:
    path = folder / "templeR_par.txt"
    row = "1520.4 0 302.3 0 1525.9 246.9 0 0 1 1 0 0 0 1 0 0 0 1 0.01 0.02 0.6"
    path.write_text(f"2\ntemple0001.png {row}\ntemple0002.png {row}\n")
    return path


def _transforms(folder: Path) -> Path:
    path = folder / "transforms.json"
    frame = [[1, 0, 0, 0.1], [0, 1, 0, 0.2], [0, 0, 1, 4.0], [0, 0, 0, 1]]
    path.write_text(json.dumps({"camera_angle_x": 0.69, "frames": [
        {"file_path": "./train/r_0", "transform_matrix": frame},
        {"file_path": "./train/r_1", "transform_matrix": frame}]}))
    return path


def _yaml(folder: Path) -> Path:
    path = folder / "camera.yaml"
    path.write_text("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                    "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                    "   data: [ 0.01, -0.02, 0., 0., 0. ]\n")
    return path


def _cameras_txt(folder: Path) -> Path:
    path = folder / "cameras.txt"
    path.write_text("# Camera list\n1 PINHOLE 640 480 500 500 320 240\n2 SIMPLE_RADIAL 800 600 700 400 300 0.01\n")
    return path


def _ply(binary: bool) -> Callable[[Path], Path]:
    def make(folder: Path) -> Path:
        path = folder / "cloud.ply"
        rng = np.random.default_rng(1)
        write_ply(path, rng.normal(size=(6, 3)), rng.integers(0, 255, (6, 3)).astype(np.uint8), binary=binary)
        return path
    return make


def _database(folder: Path) -> Path:
    path = folder / "database.db"
    with ColmapDatabase(path) as db:
        cam = db.add_camera(Camera("PINHOLE", 64, 48, [50.0, 50.0, 32.0, 24.0]))
        for k in range(2):
            image = db.add_image(f"im{k}.png", cam)
            db.add_keypoints(image, np.random.default_rng(k).uniform(0, 40, (8, 4)))
            db.add_descriptors(image, np.random.default_rng(k).random((8, 128)).astype(np.float32))
        db.add_matches(1, 2, np.array([[0, 1], [2, 3]]))
    return path


def _read_database(path: Path) -> object:
    with ColmapDatabase(path, readonly=True) as db:
        out = [db.cameras(), db.images()]
        for image_id in db.image_ids():
            out += [db.read_keypoints(image_id), db.read_descriptors(image_id)]
        out.append(db.all_matches())
        out.append(db.all_two_view_geometries())
        return out


def _read_model_folder(path: Path) -> object:
    return read_model(path.parent)


TARGETS: list[Target] = [
    Target("colmap-text-cameras", _model(False, "cameras.txt"), _read_model_folder),
    Target("colmap-text-images", _model(False, "images.txt"), _read_model_folder),
    Target("colmap-text-points3D", _model(False, "points3D.txt"), _read_model_folder),
    Target("colmap-binary-cameras", _model(True, "cameras.bin"), _read_model_folder),
    Target("colmap-binary-images", _model(True, "images.bin"), _read_model_folder),
    Target("colmap-binary-points3D", _model(True, "points3D.bin"), _read_model_folder),
    Target("workspace-database", _database, _read_database),
    Target("bal", _bal, read_bal),
    Target("course-matching", _matching, lambda p: read_matching_file(p)),
    Target("strecha-camera", _strecha, lambda p: read_strecha_camera_file(p)),
    Target("middlebury-par", _par, read_middlebury_par),
    Target("nerf-transforms", _transforms, lambda p: __import__("photogram.evaluation").evaluation
           .read_nerf_transforms(p, width=800)),
    Target("opencv-yaml", _yaml, lambda p: read_opencv_camera(p)),
    Target("colmap-cameras-txt", _cameras_txt, read_colmap_cameras_txt),
    Target("camera-file", _yaml, lambda p: read_camera_file(p, 640, 480)),
    Target("ply-ascii", _ply(False), read_ply),
    Target("ply-binary", _ply(True), read_ply),
]


def mutate(data: bytes, choices: list[int]) -> bytes:
    """A deterministic mutation of ``data`` driven by the integers in ``choices``: truncation, byte
    flips, insertions of random or structural bytes, line deletions and duplications, digit changes."""
    out = bytearray(data)
    it = iter(choices)

    def pick(n: int) -> int:
        return next(it, 0) % max(n, 1)

    for _ in range(1 + pick(4)):
        kind = pick(8)
        pos = pick(len(out) + 1)
        if kind == 0:
            out = out[:pos]  # truncation
        elif kind == 1 and out:
            out[min(pos, len(out) - 1)] ^= 1 << pick(8)  # bit flip
        elif kind == 2:
            out[pos:pos] = bytes(pick(256) for _ in range(1 + pick(8)))  # random bytes
        elif kind == 3:
            token = [b" ", b"\n", b"-1", b"nan", b"1e308", b"99999999999", b"\xff\xfe", b"#", b"{", b"]", b"\x00"]
            out[pos:pos] = token[pick(len(token))]
        elif kind == 4:
            lines = out.split(b"\n")
            if lines:
                del lines[pick(len(lines))]
            out = bytearray(b"\n".join(lines))
        elif kind == 5:
            lines = out.split(b"\n")
            if lines:
                k = pick(len(lines))
                lines.insert(k, lines[k])
            out = bytearray(b"\n".join(lines))
        elif kind == 6 and out:
            digits = [i for i, b in enumerate(out) if 48 <= b <= 57]
            if digits:
                out[digits[pick(len(digits))]] = 48 + pick(10)
        elif kind == 7 and out:
            del out[min(pos, len(out) - 1):min(pos, len(out) - 1) + 1 + pick(16)]  # a deletion
    return bytes(out)


def run_one(target: Target, folder: Path, choices: list[int]) -> str | None:
    """Mutate ``target``'s sample in ``folder`` and parse it; None when the parser behaved (a result, or
    a ValueError naming the file), else a description of the unhandled exception."""
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    path = target.make(folder)
    return _parse_bytes(target, path, mutate(path.read_bytes(), choices))


def run_bytes(target: Target, folder: Path, data: bytes) -> str | None:
    """Like :func:`run_one` with the file's content given: ``data`` replaces ``target``'s sample."""
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    return _parse_bytes(target, target.make(folder), data)


def _parse_bytes(target: Target, path: Path, data: bytes) -> str | None:
    path.write_bytes(data)
    try:
        target.parse(path)
    except ValueError as err:
        names = {path.name, str(path), path.parent.name}
        if not any(n in str(err) for n in names):
            return f"{target.name}: ValueError without the file name: {err!r}"
    except Exception as err:
        return f"{target.name}: unhandled {type(err).__name__}: {err}"
    return None


@dataclass(frozen=True)
class Regression:
    """An input that once hung, crashed or leaked another exception: ``data`` is the whole file given
    to ``target``; ``message`` is a part of the ValueError it must now raise (None: it must parse)."""

    target: str
    data: bytes
    message: str | None
    note: str


_STRECHA_LINES = [b"2759.48 0.0 1520.69", b"0.0 2764.16 1006.81", b"0.0 0.0 1.0", b"0.0 0.0 0.0",
                  b"-0.12716431598536546 0.17385114628898174 0.976527017380462",
                  b"-0.0 0.9845196782518894 -0.17527408004264702",
                  b"-0.9918816646858506 -0.022288608498587402 -0.1251957714590336",
                  b"-7.799999999999999 1.4 1.0", b"3072 2048"]


def _strecha_with(line: int, text: bytes) -> bytes:
    lines = list(_STRECHA_LINES)
    lines[line] = text
    return b"\n".join(lines) + b"\n"


_PLY_HEAD = (b"ply\nformat {fmt} 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
             b"element face 1\nproperty list {count} int vertex_indices\nend_header\n")


def _ply(fmt: bytes, count: bytes, body: bytes) -> bytes:
    return _PLY_HEAD.replace(b"{fmt}", fmt).replace(b"{count}", count) + body


REGRESSIONS: list[Regression] = [
    Regression("strecha-camera", _strecha_with(4, b"-0.1271e30816431598536546 0.17385114628898174 0.976527017380462"),
               "not finite",
               "issue 17: benchmarks/fuzz.py seed 9 input 1636 (of 3000) HUNG: the exponent made R[0, 0] = -inf, "
               "R Rᵀ - I held NaN so the orthonormality test (NaN > 1e-4 is False) let it through, and "
               "LAPACK's SVD in project_to_so3 loops forever on inf"),
    Regression("strecha-camera", _strecha_with(5, b"nan 0.9845196782518894 -0.17527408004264702"), "not finite",
               "NaN in R: LinAlgError (a ValueError without the file name) from the SVD"),
    Regression("strecha-camera", _strecha_with(4, b"1e308 1e308 -1e308"), "not orthonormal",
               "finite entries whose products overflow to inf - inf = NaN in R Rᵀ"),
    Regression("strecha-camera", _strecha_with(8, b"nan 2048"), "not finite",
               "int(NaN) raised a ValueError without the file name"),
    Regression("strecha-camera", _strecha_with(8, b"3072 99999999999"), "image height",
               "an image size that no width x height array could hold"),
    Regression("strecha-camera", _strecha_with(8, b"3072.5 2048"), "image width", "a fractional width"),
    Regression("ply-ascii", _ply(b"ascii", b"char", b"0 0 0\n-1 0 0 0\n"), "negative",
               "a negative list length gave an IndexError"),
    Regression("ply-ascii", _ply(b"ascii", b"uint", b"0 0 0\n99999999999 0 0 0\n"), "more than",
               "a list length beyond the file"),
    Regression("ply-binary", _ply(b"binary_little_endian", b"char", b"\0" * 12 + b"\xff"), "negative",
               "a negative list length: numpy's dtype error without the file name"),
    Regression("ply-binary", _ply(b"binary_little_endian", b"uint", b"\0" * 12 + b"\xff\xff\xff\xff"),
               "more than", "a list length of 2^32 - 1: numpy's dtype error without the file name"),
    Regression("ply-binary", _PLY_HEAD.replace(b"element face 1", b"element face 99999999999999999999")
               .replace(b"{fmt}", b"binary_little_endian").replace(b"{count}", b"uchar") + b"\0" * 12,
               "element count", "a count beyond int64: OverflowError"),
    Regression("course-matching", b"nFeatures: 3\n2 255 0 0 10.5 20.25 " + b"9" * 5000 + b" 30.0 40.5\n",
               "at most 18 digits", "a 5000-digit image id: Python's int() digit limit named no file"),
    Regression("colmap-text-cameras", b"1 PINHOLE 99999999999 480 500 500 320 240\n", "image width",
               "a camera no width x height image could match"),
]


def check_regression(case: Regression, folder: Path) -> str | None:
    """None when ``case`` now behaves: it parses (``message`` None) or raises a ValueError that names
    the file and contains ``message``; else what went wrong."""
    target = next(t for t in TARGETS if t.name == case.target)
    problem = run_bytes(target, folder, case.data)
    if problem:
        return f"{problem} ({case.note})"
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    path = target.make(folder)
    path.write_bytes(case.data)
    try:
        target.parse(path)
    except ValueError as err:
        if case.message is None or case.message not in str(err):
            return f"{case.target}: expected {case.message!r} in the error, got {err} ({case.note})"
        return None
    if case.message is not None:
        return f"{case.target}: parsed without the expected error {case.message!r} ({case.note})"
    return None


def check_regressions(folder: Path) -> list[str]:
    """:func:`check_regression` of every case in :data:`REGRESSIONS` (for a child process with a timeout)."""
    return [p for k, case in enumerate(REGRESSIONS) if (p := check_regression(case, folder / f"case{k}"))]
