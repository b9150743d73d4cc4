"""COLMAP sparse models: ``cameras``, ``images`` and ``points3D`` in text (``.txt``) and binary (``.bin``).

The layout is COLMAP's classic one (documented by COLMAP's ``scripts/python/read_write_model.py``):

- ``cameras``: ``CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]``; binary ``<uint32 id, int32 model_id, uint64 width,
  uint64 height, float64 params[P]>`` after a ``uint64`` count.
- ``images``: two lines per image, ``IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME`` (the pose is
  ``cam_from_world``) and ``POINTS2D[] as (X Y POINT3D_ID)`` with -1 for "no point"; binary
  ``<uint32 id, float64 q[4], float64 t[3], uint32 camera_id, NAME '\\0', uint64 n, n x (float64 x,
  float64 y, int64 point3D_id)>``.
- ``points3D``: ``POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID POINT2D_IDX)``; binary ``<uint64 id,
  float64 xyz[3], uint8 rgb[3], float64 error, uint64 track_length, track_length x (uint32 image_id,
  uint32 point2D_idx)>``.

Everything is little-endian.

COLMAP 3.12 and later (pycolmap 4.x) add ``rigs`` and ``frames`` files. What pycolmap 4.2.1 does, found
by testing: it still writes the composed ``cam_from_world`` of every image into ``images.txt/.bin``
(also for images of a multi-camera rig), so :func:`read_model` takes the poses from the images file and
ignores rigs and frames (photogram's model has no rigs). It reads a classic model without rigs and
frames (it makes one trivial rig per camera and one frame per image), but when a frames file *is*
present it takes the poses from the frames, not from the images file. :func:`write_model` therefore
writes trivial ``rigs`` (one per camera, ``rig_id = camera_id``) and ``frames`` (one per image,
``frame_id = image_id``, ``rig_from_world = cam_from_world``) files by default, so that a stale frames
file from an earlier model can never override the poses; ``rigs_and_frames=False`` writes the
classic three files only and removes any rigs/frames files of the written format.

COLMAP models list registered images only: :func:`write_model` skips images without a pose (and
raises if a 3D point is observed in one); every image read back is registered.
"""

from __future__ import annotations

import os
import shutil
import struct
import tempfile
import uuid
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from photogram.camera import Camera, camera_model
from photogram.geometry.rigid import Rigid3
from photogram.geometry.rotation import quat_from_rotmat, rotmat_from_quat
from photogram.io.limits import check_image_size
from photogram.scene.reconstruction import INVALID_POINT3D_ID, Image, Point3D, Reconstruction

__all__ = ["MODEL_FILES", "cameras_text", "detect_model_format", "read_model", "write_model"]

#: The three files of a classic COLMAP model (without extension).
MODEL_FILES = ("cameras", "images", "points3D")
_RIG_FILES = ("rigs", "frames")
_SENSOR_CAMERA = 0  # COLMAP SensorType::CAMERA

_POINT2D_DTYPE = np.dtype([("x", "<f8"), ("y", "<f8"), ("point3d_id", "<i8")])
_TRACK_DTYPE = np.dtype([("image_id", "<u4"), ("point2d_idx", "<u4")])
_U32_MAX = 2**32 - 1


# ============================================================================================ public API


def detect_model_format(folder: str | os.PathLike) -> str:
    """``"bin"`` or ``"txt"``: the format of the model in ``folder``, as COLMAP decides it (binary wins
    when both complete sets are present).

    Raises:
        FileNotFoundError: neither ``cameras/images/points3D.bin`` nor ``.txt`` are all present.
    """
    folder = Path(folder)
    for ext in ("bin", "txt"):
        if all((folder / f"{name}.{ext}").is_file() for name in MODEL_FILES):
            return ext
    raise FileNotFoundError(f"{folder}: no COLMAP model (needs cameras, images and points3D, all .bin or all .txt)")


def read_model(folder: str | os.PathLike) -> Reconstruction:
    """Read a COLMAP sparse model (text or binary, detected by :func:`detect_model_format`).

    Poses come from the images file; ``rigs``/``frames`` files, if any, are ignored (see the module
    docstring). The links between keypoints and tracks are checked both ways.

    Args:
        folder: the model folder (e.g. ``sparse/0``).
    Returns:
        The reconstruction; every image is registered.
    Raises:
        FileNotFoundError: no complete model in the folder.
        ValueError: malformed input, naming the file and the line (text) or the byte offset (binary);
            an unknown camera model; inconsistent ids or tracks.
    """
    folder = Path(folder)
    ext = detect_model_format(folder)
    paths = {name: folder / f"{name}.{ext}" for name in MODEL_FILES}
    if ext == "bin":
        cameras = _read_cameras_binary(paths["cameras"])
        images, image_where = _read_images_binary(paths["images"], cameras)
        points, point_where = _read_points3d_binary(paths["points3D"])
    else:
        cameras = _read_cameras_text(paths["cameras"])
        images, image_where = _read_images_text(paths["images"], cameras)
        points, point_where = _read_points3d_text(paths["points3D"])
    problem = _link_problem(images, points)
    if problem is not None:
        kind, item_id, message = problem
        where = (f"{paths['points3D']}{point_where[item_id]}" if kind == "point"
                 else f"{paths['images']}{image_where[item_id]}")
        raise ValueError(f"{where}: {message}")
    next_id = max(points, default=0) + 1
    return Reconstruction(cameras=cameras, images=images, points3d=points, _next_point3d_id=next_id)


def write_model(reconstruction: Reconstruction, folder: str | os.PathLike, binary: bool = True,
                rigs_and_frames: bool = True) -> None:
    """Write a reconstruction as a COLMAP sparse model, atomically.

    Only registered images are written (COLMAP models hold no unregistered images). Floats of text
    files are written with ``repr`` (shortest exact form), so text and binary both round-trip exactly.

    Atomicity: every file is first serialised in memory and written to a temporary name. A folder that
    does not exist yet is built as a hidden sibling and renamed into place in one step; in an existing
    folder each file is renamed over its old version (``os.replace``) once all are written, so a crash
    never leaves a truncated file (only a crash between the few renames could mix old and new files;
    a killed process may leave hidden ``.NAME.*.tmp`` files, which readers ignore). The folder then holds
    exactly one model: model files of the other format (``.txt`` when writing binary and vice versa) are
    removed after the new files are in place, since COLMAP would otherwise read a stale binary model
    first. Other files in the folder are left alone.

    Args:
        reconstruction: the model to write.
        folder: destination folder (created with its parents if missing).
        binary: ``.bin`` files (default) or ``.txt`` files.
        rigs_and_frames: also write trivial ``rigs`` and ``frames`` files (COLMAP >= 3.12 layout; older
            readers ignore them). With False, rigs/frames files of the written format are removed.
    Raises:
        ValueError: an inconsistent reconstruction (a track and a keypoint disagree, a point observed
            in an unregistered image, unknown camera id) or values the format cannot hold (ids out of
            range, an image name with a line break / NUL, non-finite values).
        OSError: the files cannot be written (the old model is left as it was).
    """
    folder = Path(folder)
    rec = reconstruction
    images = {i: rec.images[i] for i in rec.registered_image_ids()}
    for im in images.values():
        if im.camera_id not in rec.cameras:
            raise ValueError(f"write_model: image {im.image_id} ({im.name}) has unknown camera id {im.camera_id}")
    problem = _link_problem(images, rec.points3d, unregistered=set(rec.images) - set(images))
    if problem is not None:
        raise ValueError(f"write_model: inconsistent reconstruction: {problem[2]}")
    _check_writable(rec, images, binary)
    ext = "bin" if binary else "txt"
    if binary:
        contents = {"cameras": _cameras_binary(rec.cameras), "images": _images_binary(images),
                    "points3D": _points3d_binary(rec.points3d)}
        if rigs_and_frames:
            contents |= {"rigs": _rigs_binary(rec.cameras), "frames": _frames_binary(images)}
    else:
        contents = {"cameras": cameras_text(rec.cameras), "images": _images_text(images),
                    "points3D": _points3d_text(rec.points3d)}
        if rigs_and_frames:
            contents |= {"rigs": _rigs_text(rec.cameras), "frames": _frames_text(images)}
    other = "txt" if binary else "bin"
    stale = [f"{name}.{other}" for name in (*MODEL_FILES, *_RIG_FILES)]
    if not rigs_and_frames:
        stale += [f"{name}.{ext}" for name in _RIG_FILES]
    _write_files_atomically(folder, {f"{name}.{ext}": data for name, data in contents.items()}, stale)


# ============================================================================================ checks


def _link_problem(images: dict[int, Image], points: dict[int, Point3D],
                  unregistered: Iterable[int] = ()) -> tuple[str, int, str] | None:
    """The first disagreement between the tracks and the images' ``point3d_ids``, or None.

    Returns ``("point", point3d_id, message)`` or ``("image", image_id, message)``. Vectorised over
    observations (a loop over images only, plus the failure path).
    """
    pids = np.fromiter(points, dtype=np.int64, count=len(points))
    lengths = np.fromiter((p.track_length for p in points.values()), dtype=np.int64, count=len(points))
    if lengths.sum():
        t_img = np.concatenate([p.image_ids for p in points.values()])
        t_idx = np.concatenate([p.point2d_idxs for p in points.values()])
    else:
        t_img = t_idx = np.zeros(0, dtype=np.int64)
    t_pid = np.repeat(pids, lengths)
    image_ids = np.array(sorted(images), dtype=np.int64)
    pos = np.searchsorted(image_ids, t_img)
    known = (pos < len(image_ids)) & (image_ids[np.minimum(pos, max(len(image_ids) - 1, 0))] == t_img) \
        if len(image_ids) else np.zeros(len(t_img), dtype=bool)
    if not np.all(known):
        k = int(np.flatnonzero(~known)[0])
        unreg = set(unregistered)
        what = "an unregistered image" if int(t_img[k]) in unreg else "an unknown image"
        return ("point", int(t_pid[k]),
                f"point3D {t_pid[k]} is observed in {what} {t_img[k]}; COLMAP models hold registered images only")
    order = np.argsort(pos, kind="stable")
    bounds = np.searchsorted(pos[order], np.arange(len(image_ids) + 1))
    for k, image_id in enumerate(image_ids.tolist()):
        im = images[image_id]
        sel = order[bounds[k]:bounds[k + 1]]
        idx, pid = t_idx[sel], t_pid[sel]
        n = len(im.point3d_ids)
        bad = (idx < 0) | (idx >= n)
        if np.any(bad):
            j = int(np.flatnonzero(bad)[0])
            return ("point", int(pid[j]),
                    f"point3D {pid[j]}: point2D_idx {idx[j]} out of range for image {image_id} ({n} keypoints)")
        linked = im.point3d_ids[idx]
        bad = linked != pid
        if np.any(bad):
            j = int(np.flatnonzero(bad)[0])
            return ("point", int(pid[j]),
                    f"point3D {pid[j]} lists keypoint {idx[j]} of image {image_id}, which observes point3D "
                    f"{linked[j]} instead")
        if len(np.unique(idx)) != len(idx):
            dup = idx[np.flatnonzero(np.diff(np.sort(idx)) == 0)[0]]
            return ("image", image_id, f"keypoint {dup} of image {image_id} is listed twice in the tracks")
        valid = np.flatnonzero(im.point3d_ids != INVALID_POINT3D_ID)
        if len(valid) != len(idx):
            missing = valid[~np.isin(valid, idx)]
            j = int(missing[0])
            return ("image", image_id,
                    f"keypoint {j} of image {image_id} refers to point3D {im.point3d_ids[j]}, whose track does "
                    f"not list it (or that does not exist)")
    return None


def _check_writable(rec: Reconstruction, images: dict[int, Image], binary: bool) -> None:
    for cid, cam in rec.cameras.items():
        if not 0 < cid <= _U32_MAX:
            raise ValueError(f"write_model: camera id {cid} out of range (1..2^32-1)")
        if not np.all(np.isfinite(cam.params)):
            raise ValueError(f"write_model: camera {cid} has non-finite parameters")
    for iid, im in images.items():
        if not 0 < iid <= _U32_MAX:
            raise ValueError(f"write_model: image id {iid} out of range (1..2^32-1)")
        if any(c in im.name for c in "\n\r\0") or not im.name:
            raise ValueError(f"write_model: image {iid} name {im.name!r} is empty or holds a line break or NUL")
        if not binary and len(im.name.split()) != 1:
            raise ValueError(f"write_model: image {iid} name {im.name!r} holds whitespace, which COLMAP's text "
                             "reader cuts at (write binary=True)")
        pose = im.cam_from_world
        if not (np.all(np.isfinite(pose.rotation)) and np.all(np.isfinite(pose.translation))
                and np.all(np.isfinite(im.keypoints))):
            raise ValueError(f"write_model: image {iid} has a non-finite pose or keypoint")
        if len(im.keypoints) > _U32_MAX:
            raise ValueError(f"write_model: image {iid} has too many keypoints")
    if rec.points3d:
        pids = np.fromiter(rec.points3d, dtype=np.int64, count=len(rec.points3d))
        bad = (pids <= 0) | ~np.all(np.isfinite(np.array([p.xyz for p in rec.points3d.values()])), axis=1)
        if np.any(bad):
            pid = int(pids[np.flatnonzero(bad)[0]])
            raise ValueError(f"write_model: point3D {pid}: the id must be positive and the coordinates finite")


# ============================================================================================ atomic files


def _write_files_atomically(folder: Path, contents: dict[str, bytes | str], stale: list[str]) -> None:
    """Write ``contents`` (file name -> data) into ``folder`` without ever exposing a partial file."""
    folder = Path(os.path.abspath(folder))
    if not folder.exists():
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp_dir = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".tmp", dir=folder.parent))
        try:
            for name, data in contents.items():
                _write_synced(tmp_dir / name, data)
            os.rename(tmp_dir, folder)  # atomic
            return
        except OSError:
            shutil.rmtree(tmp_dir, ignore_errors=True)
            if not folder.is_dir():
                raise
            # another writer created the folder meanwhile: replace the files one by one below
        except BaseException:
            shutil.rmtree(tmp_dir, ignore_errors=True)
            raise
    if not folder.is_dir():
        raise NotADirectoryError(f"{folder} exists and is not a folder")
    token = uuid.uuid4().hex[:12]
    tmp_paths = {name: folder / f".{name}.{token}.tmp" for name in contents}
    try:
        for name, data in contents.items():
            _write_synced(tmp_paths[name], data)
        for name, tmp in tmp_paths.items():
            os.replace(tmp, folder / name)
    except BaseException:
        for tmp in tmp_paths.values():
            tmp.unlink(missing_ok=True)
        raise
    for name in stale:
        (folder / name).unlink(missing_ok=True)


def _write_synced(path: Path, data: bytes | str) -> None:
    raw = data.encode("utf-8") if isinstance(data, str) else data
    with open(path, "wb") as handle:
        handle.write(raw)
        handle.flush()
        os.fsync(handle.fileno())


# ============================================================================================ text


def _fmt(values: Iterable[object]) -> str:
    """Space-separated values; floats via str (== repr: shortest exact form)."""
    return " ".join(map(str, values))


def _interleave(*columns: list) -> list:
    out = [None] * (len(columns[0]) * len(columns))
    for k, col in enumerate(columns):
        out[k::len(columns)] = col
    return out


def cameras_text(cameras: dict[int, Camera]) -> str:
    """The text of a COLMAP ``cameras.txt`` for ``cameras`` (camera id -> Camera), ids in order."""
    lines = ["# Camera list with one line of data per camera:",
             "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]",
             f"# Number of cameras: {len(cameras)}"]
    for cid in sorted(cameras):
        cam = cameras[cid]
        lines.append(_fmt([cid, cam.model, cam.width, cam.height, *cam.params.tolist()]))
    return "\n".join(lines) + "\n"


def _image_quats(images: dict[int, Image]) -> np.ndarray:
    if not images:
        return np.zeros((0, 4))
    return quat_from_rotmat(np.array([im.cam_from_world.rotation for im in images.values()])).reshape(-1, 4)


def _images_text(images: dict[int, Image]) -> str:
    quats = _image_quats(images)
    n_obs = sum(im.num_points3d for im in images.values())
    mean_obs = n_obs / len(images) if images else 0
    lines = ["# Image list with two lines of data per image:",
             "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME",
             "#   POINTS2D[] as (X, Y, POINT3D_ID)",
             f"# Number of images: {len(images)}, mean observations per image: {mean_obs:g}"]
    for (iid, im), q in zip(images.items(), quats, strict=True):
        lines.append(_fmt([iid, *q.tolist(), *im.cam_from_world.translation.tolist(), im.camera_id, im.name]))
        kp = im.keypoints
        lines.append(_fmt(_interleave(kp[:, 0].tolist(), kp[:, 1].tolist(), im.point3d_ids.tolist())))
    return "\n".join(lines) + "\n"


def _points3d_text(points: dict[int, Point3D]) -> str:
    n_obs = sum(p.track_length for p in points.values())
    lines = ["# 3D point list with one line of data per point:",
             "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)",
             f"# Number of points: {len(points)}, mean track length: {n_obs / len(points) if points else 0:g}"]
    for pid, p in points.items():
        track = _interleave(p.image_ids.tolist(), p.point2d_idxs.tolist()) if p.track_length else []
        lines.append(_fmt([pid, *p.xyz.tolist(), *p.color.tolist(), float(p.error), *track]))
    return "\n".join(lines) + "\n"


def _rigs_text(cameras: dict[int, Camera]) -> str:
    lines = ["# Rig calib list with one line of data per calib:",
             "#   RIG_ID, NUM_SENSORS, REF_SENSOR_TYPE, REF_SENSOR_ID, SENSORS[] as (SENSOR_TYPE, SENSOR_ID, "
             "HAS_POSE, [QW, QX, QY, QZ, TX, TY, TZ])",
             f"# Number of rigs: {len(cameras)}"]
    lines += [f"{cid} 1 CAMERA {cid}" for cid in sorted(cameras)]
    return "\n".join(lines) + "\n"


def _frames_text(images: dict[int, Image]) -> str:
    quats = _image_quats(images)
    lines = ["# Frame list with one line of data per frame:",
             "#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, QX, QY, QZ, TX, TY, TZ], NUM_DATA_IDS, DATA_IDS[] as "
             "(SENSOR_TYPE, SENSOR_ID, DATA_ID)",
             f"# Number of frames: {len(images)}"]
    for (iid, im), q in zip(images.items(), quats, strict=True):
        lines.append(_fmt([iid, im.camera_id, *q.tolist(), *im.cam_from_world.translation.tolist(),
                           1, "CAMERA", im.camera_id, iid]))
    return "\n".join(lines) + "\n"


def _read_lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a UTF-8 text file ({e})") from None
    return [line.rstrip("\r") for line in text.split("\n")]


def _is_data(line: str) -> bool:
    s = line.strip()
    return bool(s) and not s.startswith("#")


def _line_error(path: Path, lineno: int, what: str, line: str, err: Exception | None = None) -> ValueError:
    detail = f" ({err})" if err is not None else ""
    shown = line if len(line) <= 120 else line[:117] + "..."
    return ValueError(f"{path}:{lineno}: {what}{detail}: {shown!r}")


def _parse_id(token: str, what: str) -> int:
    value = int(token)
    if value <= 0:
        raise ValueError(f"{what} must be positive, got {value}")
    return value


def _read_cameras_text(path: Path) -> dict[int, Camera]:
    cameras: dict[int, Camera] = {}
    for k, line in enumerate(_read_lines(path)):
        if not _is_data(line):
            continue
        tokens = line.split()
        try:
            if len(tokens) < 4:
                raise ValueError(f"expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[], got {len(tokens)} fields")
            cid = _parse_id(tokens[0], "camera id")
            width, height = check_image_size(int(tokens[2]), int(tokens[3]), "camera")
            cam = Camera(tokens[1], width, height, np.array(tokens[4:], dtype=np.float64), cid)
        except (ValueError, KeyError) as e:
            raise _line_error(path, k + 1, "malformed camera line", line, e) from None
        if cid in cameras:
            raise _line_error(path, k + 1, f"duplicate camera id {cid}", line)
        cameras[cid] = cam
    return cameras


def _read_images_text(path: Path, cameras: dict[int, Camera]) -> tuple[dict[int, Image], dict[int, str]]:
    lines = _read_lines(path)
    if lines and lines[-1] == "":
        lines.pop()  # the final newline
    images: dict[int, Image] = {}
    where: dict[int, str] = {}
    quats, trans, order = [], [], []
    k = 0
    while k < len(lines):
        line = lines[k]
        if not _is_data(line):
            k += 1
            continue
        tokens = line.split(maxsplit=9)
        try:
            if len(tokens) < 10:
                raise ValueError(f"expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got {len(tokens)} fields")
            iid = _parse_id(tokens[0], "image id")
            pose = np.array(tokens[1:8], dtype=np.float64)
            cid = int(tokens[8])
            name = tokens[9].strip()
            if not np.all(np.isfinite(pose)) or not np.any(pose[:4]):
                raise ValueError("the pose must be finite with a non-zero quaternion")
        except ValueError as e:
            raise _line_error(path, k + 1, "malformed image line", line, e) from None
        if iid in images:
            raise _line_error(path, k + 1, f"duplicate image id {iid}", line)
        if cid not in cameras:
            raise _line_error(path, k + 1, f"image {iid} refers to unknown camera id {cid}", line)
        if k + 1 >= len(lines):
            raise ValueError(f"{path}:{k + 1}: image {iid} has no POINTS2D line after it")
        points_line = lines[k + 1]
        try:
            values = _parse_numbers(points_line)
            if len(values) % 3:
                raise ValueError(f"{len(values)} values is not a multiple of 3 (X Y POINT3D_ID)")
            table = values.reshape(-1, 3)
            keypoints = table[:, :2].copy()
            try:
                point3d_ids = _as_ints(table[:, 2])
            except ValueError:  # exact parse of large or non-integer ids, for the message
                point3d_ids = np.array([int(v) for v in points_line.split()[2::3]], dtype=np.int64)
            if np.any((point3d_ids <= 0) & (point3d_ids != INVALID_POINT3D_ID)):
                raise ValueError("a POINT3D_ID must be positive or -1")
        except (ValueError, OverflowError) as e:
            raise _line_error(path, k + 2, f"malformed POINTS2D line of image {iid}", points_line, e) from None
        images[iid] = Image(iid, name, cid, None, keypoints, point3d_ids)
        where[iid] = f":{k + 1}"
        quats.append(pose[:4])
        trans.append(pose[4:])
        order.append(iid)
        k += 2
    _set_poses(images, order, quats, trans)
    return images, where


def _set_poses(images: dict[int, Image], order: list[int], quats: list, trans: list) -> None:
    if not order:
        return
    rotations = rotmat_from_quat(np.array(quats)).reshape(-1, 3, 3)
    for iid, R, t in zip(order, rotations, trans, strict=True):
        images[iid].cam_from_world = Rigid3(R, t)


def _parse_numbers(text: str) -> np.ndarray:
    """All whitespace-separated numbers of ``text`` as float64, in C; ValueError on anything else."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)  # numpy < 2.3 only warns on unparsable text
        try:
            return np.fromstring(text, dtype=np.float64, sep=" ")
        except DeprecationWarning as e:
            raise ValueError(str(e)) from None


def _as_ints(values: np.ndarray) -> np.ndarray:
    """float64 values that must be integers (exactly representable) -> int64; ValueError otherwise."""
    if not np.all((values == np.round(values)) & (np.abs(values) < 2.0**53)):
        raise ValueError("not an integer")
    return values.astype(np.int64)


def _read_points3d_text(path: Path) -> tuple[dict[int, Point3D], dict[int, str]]:
    """All lines parsed at once (one C number parser over the joined lines); when that fails, a
    line-by-line pass finds the offending line for the error message."""
    numbered = [(k + 1, line) for k, line in enumerate(_read_lines(path)) if _is_data(line)]
    texts = [line for _, line in numbered]
    counts = np.fromiter(map(len, map(str.split, texts)), dtype=np.int64, count=len(texts))
    try:
        if np.any(counts < 8) or np.any(counts % 2):
            raise ValueError("bad field count")
        flat = _parse_numbers(" ".join(texts))
        if len(flat) != counts.sum():
            raise ValueError("bad token")
        starts = np.cumsum(counts) - counts
        pids = _as_ints(flat[starts])
        xyz = flat[starts[:, None] + np.arange(1, 4)]
        rgb = _as_ints(flat[starts[:, None] + np.arange(4, 7)])
        errors = flat[starts + 7]
        track_tokens = np.ones(len(flat), dtype=bool)
        track_tokens[(starts[:, None] + np.arange(8)).ravel()] = False
        tracks = _as_ints(flat[track_tokens]).reshape(-1, 2)
        if (np.any(pids <= 0) or len(np.unique(pids)) != len(pids) or np.any((rgb < 0) | (rgb > 255))
                or not np.all(np.isfinite(xyz)) or np.any(tracks < 0)):
            raise ValueError("bad values")
    except ValueError:
        return _read_points3d_text_slowly(path, numbered)
    line_numbers = np.array([k for k, _ in numbered], dtype=np.int64)
    return _make_points(pids, xyz, rgb, errors, (counts - 8) // 2, tracks), _Locator(pids, line_numbers, ":{}")


def _read_points3d_text_slowly(path: Path, numbered: list[tuple[int, str]]
                               ) -> tuple[dict[int, Point3D], dict[int, str]]:
    """Line by line, exact integers of any size: names the first bad line."""
    points: dict[int, Point3D] = {}
    where: dict[int, str] = {}
    for lineno, line in numbered:
        tokens = line.split()
        try:
            if len(tokens) < 8 or len(tokens) % 2:
                raise ValueError(f"expected POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)*, "
                                 f"got {len(tokens)} fields")
            pid = _parse_id(tokens[0], "point3D id")
            xyz = np.array([float(v) for v in tokens[1:4]])
            rgb = [int(v) for v in tokens[4:7]]
            error = float(tokens[7])
            track = np.array([int(v) for v in tokens[8:]], dtype=np.int64).reshape(-1, 2)
            if not all(0 <= v <= 255 for v in rgb):
                raise ValueError("R G B must be in 0..255")
            if not np.all(np.isfinite(xyz)):
                raise ValueError("X Y Z must be finite")
            if np.any(track < 0):
                raise ValueError("IMAGE_ID and POINT2D_IDX must not be negative")
        except (ValueError, OverflowError) as e:
            raise _line_error(path, lineno, "malformed point3D line", line, e) from None
        if pid in points:
            raise _line_error(path, lineno, f"duplicate point3D id {pid}", line)
        points[pid] = Point3D(xyz, np.array(rgb, dtype=np.uint8), error, track[:, 0], track[:, 1])
        where[pid] = f":{lineno}"
    return points, where


class _Locator:
    """Where (line or byte offset) each id was read, formatted only when an error needs it."""

    def __init__(self, ids: np.ndarray, places: np.ndarray, fmt: str) -> None:
        self.ids, self.places, self.fmt = ids, places, fmt

    def __getitem__(self, item_id: int) -> str:
        k = np.flatnonzero(self.ids == item_id)
        return self.fmt.format(self.places[k[0]]) if len(k) else ""


def _make_points(pids: np.ndarray, xyz: np.ndarray, rgb: np.ndarray, errors: np.ndarray, lengths: np.ndarray,
                 tracks: np.ndarray) -> dict[int, Point3D]:
    """Point3D objects from flat arrays; ``tracks`` (sum(lengths), 2) holds (image_id, point2D_idx)."""
    xyz = np.array(xyz, dtype=np.float64)  # a writable copy (the input may view a read-only buffer)
    image_ids = tracks[:, 0].astype(np.int64)  # copies: each track is a writable slice of these
    idxs = tracks[:, 1].astype(np.int64)
    bounds = np.concatenate([[0], np.cumsum(lengths)]).tolist()
    colors = rgb.astype(np.uint8)
    return {pid: Point3D(x, c, e, image_ids[bounds[k]:bounds[k + 1]], idxs[bounds[k]:bounds[k + 1]])
            for k, (pid, x, c, e) in enumerate(zip(pids.tolist(), xyz, colors, errors.tolist(), strict=True))}


# ============================================================================================ binary


class _Buffer:
    """Sequential little-endian reads with byte-offset error messages."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.data = path.read_bytes()
        self.offset = 0

    def error(self, message: str, offset: int | None = None) -> ValueError:
        off = self.offset if offset is None else offset
        return ValueError(f"{self.path}: byte offset {off}: {message}")

    def _need(self, size: int, what: str) -> None:
        if self.offset + size > len(self.data):
            raise self.error(f"file truncated: {what} needs {size} bytes, {len(self.data) - self.offset} left")

    def unpack(self, fmt: struct.Struct, what: str) -> tuple:
        self._need(fmt.size, what)
        values = fmt.unpack_from(self.data, self.offset)
        self.offset += fmt.size
        return values

    def array(self, dtype: np.dtype, count: int, what: str) -> np.ndarray:
        size = dtype.itemsize * count
        self._need(size, what)
        out = np.frombuffer(self.data, dtype=dtype, count=count, offset=self.offset)
        self.offset += size
        return out

    def cstring(self, what: str) -> str:
        end = self.data.find(b"\0", self.offset)
        if end < 0:
            raise self.error(f"file truncated: {what} has no terminating NUL")
        raw = self.data[self.offset:end]
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise self.error(f"{what} is not UTF-8 ({e})") from None
        self.offset = end + 1
        return text

    def count(self, what: str, record_size: int) -> int:
        (n,) = self.unpack(_U64, what)
        if n * record_size > len(self.data) - self.offset:
            raise self.error(f"file truncated: {what} = {n} needs at least {n * record_size} more bytes, "
                             f"{len(self.data) - self.offset} left", self.offset - 8)
        return n

    def finish(self) -> None:
        if self.offset != len(self.data):
            raise self.error(f"{len(self.data) - self.offset} unexpected bytes after the last record")


_U64 = struct.Struct("<Q")
_CAMERA_HEAD = struct.Struct("<IiQQ")
_IMAGE_HEAD = struct.Struct("<I7dI")
_POINT_HEAD = struct.Struct("<Q3d3BdQ")
_POINT_HEAD_DTYPE = np.dtype([("id", "<u8"), ("xyz", "<f8", (3,)), ("rgb", "u1", (3,)), ("error", "<f8"),
                              ("track_length", "<u8")])


def _read_cameras_binary(path: Path) -> dict[int, Camera]:
    buf = _Buffer(path)
    n = buf.count("number of cameras", _CAMERA_HEAD.size)
    cameras: dict[int, Camera] = {}
    for _ in range(n):
        start = buf.offset
        cid, model_id, width, height = buf.unpack(_CAMERA_HEAD, "camera record")
        try:
            model = camera_model(model_id)
        except (ValueError, KeyError) as e:
            raise buf.error(f"camera {cid}: {e}", start) from None
        params = buf.array(np.dtype("<f8"), model.num_params, f"parameters of camera {cid}")
        try:
            if cid <= 0:
                raise ValueError(f"camera id must be positive, got {cid}")
            width, height = check_image_size(width, height, "camera")
            cam = Camera(model.name, width, height, params.astype(np.float64), cid)
        except ValueError as e:
            raise buf.error(f"camera {cid}: {e}", start) from None
        if cid in cameras:
            raise buf.error(f"duplicate camera id {cid}", start)
        cameras[cid] = cam
    buf.finish()
    return cameras


def _read_images_binary(path: Path, cameras: dict[int, Camera]) -> tuple[dict[int, Image], dict[int, str]]:
    buf = _Buffer(path)
    n = buf.count("number of images", _IMAGE_HEAD.size + 9)
    images: dict[int, Image] = {}
    where: dict[int, str] = {}
    quats, trans, order = [], [], []
    for _ in range(n):
        start = buf.offset
        iid, *pose, cid = buf.unpack(_IMAGE_HEAD, "image record")
        pose = np.array(pose)
        if iid <= 0:
            raise buf.error(f"image id must be positive, got {iid}", start)
        if iid in images:
            raise buf.error(f"duplicate image id {iid}", start)
        if cid not in cameras:
            raise buf.error(f"image {iid} refers to unknown camera id {cid}", start)
        if not np.all(np.isfinite(pose)) or not np.any(pose[:4]):
            raise buf.error(f"image {iid}: the pose must be finite with a non-zero quaternion", start)
        name = buf.cstring(f"name of image {iid}")
        num = buf.count(f"number of points2D of image {iid}", _POINT2D_DTYPE.itemsize)
        table = buf.array(_POINT2D_DTYPE, num, f"points2D of image {iid}")
        keypoints = np.stack([table["x"], table["y"]], axis=1)
        point3d_ids = table["point3d_id"].astype(np.int64)
        if np.any((point3d_ids <= 0) & (point3d_ids != INVALID_POINT3D_ID)):
            raise buf.error(f"image {iid}: a point3D_id must be positive or -1", start)
        images[iid] = Image(iid, name, cid, None, keypoints, point3d_ids)
        where[iid] = f": byte offset {start}"
        quats.append(pose[:4])
        trans.append(pose[4:])
        order.append(iid)
    buf.finish()
    _set_poses(images, order, quats, trans)
    return images, where


def _read_points3d_binary(path: Path) -> tuple[dict[int, Point3D], dict[int, str]]:
    """One pass over the records to find their bounds (the track lengths vary), then the headers and
    the tracks are each decoded in one call."""
    buf = _Buffer(path)
    n = buf.count("number of points3D", _POINT_HEAD.size)
    data, size, head = buf.data, len(buf.data), _POINT_HEAD.size
    track_length = struct.Struct("<Q").unpack_from
    offsets, heads, tracks = [], [], []
    off = buf.offset
    for _ in range(n):
        if off + head > size:
            raise buf.error(f"file truncated: point3D record needs {head} bytes, {size - off} left", off)
        (length,) = track_length(data, off + head - 8)
        end = off + head + 8 * length
        if end > size:
            raise buf.error(f"file truncated: the track of this point3D has {length} elements, "
                            f"{size - off - head} bytes left", off)
        offsets.append(off)
        heads.append(data[off:off + head])
        tracks.append(data[off + head:end])
        off = end
    buf.offset = off
    buf.finish()
    table = np.frombuffer(b"".join(heads), dtype=_POINT_HEAD_DTYPE)
    track = np.frombuffer(b"".join(tracks), dtype=_TRACK_DTYPE)
    pids = table["id"]
    offsets_arr = np.array(offsets, dtype=np.int64)
    bad = (pids == 0) | (pids > 2**63 - 1)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise buf.error(f"point3D id must be positive, got {pids[k]}", offsets[k])
    pids = pids.astype(np.int64)
    unique, first = np.unique(pids, return_index=True)
    if len(unique) != len(pids):
        dup = np.setdiff1d(np.arange(len(pids)), first)[0]
        raise buf.error(f"duplicate point3D id {pids[dup]}", offsets[dup])
    points = _make_points(pids, table["xyz"], table["rgb"], table["error"], table["track_length"].astype(np.int64),
                          np.stack([track["image_id"], track["point2d_idx"]], axis=1))
    return points, _Locator(pids, offsets_arr, ": byte offset {}")


def _cameras_binary(cameras: dict[int, Camera]) -> bytes:
    parts = [_U64.pack(len(cameras))]
    for cid in sorted(cameras):
        cam = cameras[cid]
        parts.append(_CAMERA_HEAD.pack(cid, cam.model_id, cam.width, cam.height))
        parts.append(cam.params.astype("<f8").tobytes())
    return b"".join(parts)


def _images_binary(images: dict[int, Image]) -> bytes:
    quats = _image_quats(images)
    parts = [_U64.pack(len(images))]
    for (iid, im), q in zip(images.items(), quats, strict=True):
        parts.append(_IMAGE_HEAD.pack(iid, *q.tolist(), *im.cam_from_world.translation.tolist(), im.camera_id))
        parts.append(im.name.encode("utf-8") + b"\0")
        table = np.empty(len(im.keypoints), dtype=_POINT2D_DTYPE)
        table["x"], table["y"] = im.keypoints[:, 0], im.keypoints[:, 1]
        table["point3d_id"] = im.point3d_ids
        parts.append(_U64.pack(len(table)))
        parts.append(table.tobytes())
    return b"".join(parts)


def _points3d_binary(points: dict[int, Point3D]) -> bytes:
    n = len(points)
    table = np.empty(n, dtype=_POINT_HEAD_DTYPE)
    values = list(points.values())
    if n:
        table["id"] = np.fromiter(points, dtype=np.int64, count=n)
        table["xyz"] = np.array([p.xyz for p in values])
        table["rgb"] = np.array([p.color for p in values])
        table["error"] = [float(p.error) for p in values]
    lengths = np.array([p.track_length for p in values], dtype=np.int64)
    table["track_length"] = lengths
    track = np.empty(int(lengths.sum()), dtype=_TRACK_DTYPE)
    if len(track):
        track["image_id"] = np.concatenate([p.image_ids for p in values])
        track["point2d_idx"] = np.concatenate([p.point2d_idxs for p in values])
    heads, tracks = table.tobytes(), track.tobytes()
    head = _POINT_HEAD.size
    bounds = (np.concatenate([[0], np.cumsum(lengths)]) * _TRACK_DTYPE.itemsize).tolist()
    parts = [_U64.pack(n)]
    for k in range(n):  # interleave each header with its track (C-level slices)
        parts.append(heads[k * head:(k + 1) * head])
        parts.append(tracks[bounds[k]:bounds[k + 1]])
    return b"".join(parts)


def _rigs_binary(cameras: dict[int, Camera]) -> bytes:
    rig = struct.Struct("<IIiI")  # rig_id, num_sensors, ref sensor type, ref sensor id
    return b"".join([_U64.pack(len(cameras)), *(rig.pack(cid, 1, _SENSOR_CAMERA, cid) for cid in sorted(cameras))])


def _frames_binary(images: dict[int, Image]) -> bytes:
    frame = struct.Struct("<II7dIiIQ")  # frame_id, rig_id, rig_from_world, 1 data id (type, sensor id, data id)
    quats = _image_quats(images)
    parts = [_U64.pack(len(images))]
    for (iid, im), q in zip(images.items(), quats, strict=True):
        parts.append(frame.pack(iid, im.camera_id, *q.tolist(), *im.cam_from_world.translation.tolist(),
                                1, _SENSOR_CAMERA, im.camera_id, iid))
    return b"".join(parts)
