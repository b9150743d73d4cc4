"""Given matches in the course format of WPI RBE549 (``matching<i>.txt``) and their import into a workspace.

Format (``../shared/data/rbe549-unity-hall/SOURCE.md``): ``matching<i>.txt`` holds the features of
image i that are matched in images with other ids. Line 1 is ``nFeatures: <N>`` (the number of
features detected in image i; only the matched ones are listed, so the file has at most N feature
lines; the header may be missing). Each feature line is::

    n  R G B  u_i v_i  j1 u_j1 v_j1  j2 u_j2 v_j2  ...

with ``n`` the number of images the feature appears in, image i included (so ``n - 1`` triplets
follow), ``R G B`` its colour (integers 0-255) and (u, v) pixel coordinates (x right, y down, origin
top-left, sub-pixel). Image ids are 1-based; image k is the file ``<k>.<ext>`` beside the matching files,
and ``calibration.txt`` (a 3x3 K) is the camera.

Each line is a track: every two of its observations form a match (outliers included: the course data
contain wrong matches on purpose). Keypoints are the distinct (u, v) of each image over all files
(the same feature of image j appears in ``matching<j>.txt`` and in the lines of lower-id files that match
it). The coordinates are used as they are, in the same frame as K (which ``read_camera_file`` takes as
COLMAP convention), so the two stay consistent.

Every malformed line raises ``ValueError`` with ``file:line`` and what is wrong.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.camera import Camera

__all__ = [
    "GivenMatches",
    "MatchingFile",
    "import_given_matches",
    "read_given_matches",
    "read_matching_file",
    "verify_given_matches",
]

_FILE_RE = re.compile(r"matching(\d+)\.txt$", re.IGNORECASE)


@dataclass
class MatchingFile:
    """One parsed ``matching<i>.txt``.

    Attributes:
        path: the file.
        image_id: i.
        num_features: N of the ``nFeatures:`` header (None without a header).
        line_numbers: (F,) 1-based line number of each feature line.
        colors: (F, 3) uint8 RGB of each feature.
        points: (F, 2) float64 (u, v) of each feature in image i.
        match_feature: (M,) int64 index of the feature line of each match triplet.
        match_image: (M,) int64 other image id of each triplet.
        match_points: (M, 2) float64 (u, v) in that image.
    """

    path: Path
    image_id: int
    num_features: int | None
    line_numbers: np.ndarray
    colors: np.ndarray
    points: np.ndarray
    match_feature: np.ndarray
    match_image: np.ndarray
    match_points: np.ndarray

    @property
    def num_lines(self) -> int:
        return len(self.line_numbers)


def _image_id_from_name(path: Path) -> int | None:
    m = _FILE_RE.search(path.name)
    return int(m.group(1)) if m else None


def _finite_float(token: str, where: str, what: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise ValueError(f"{where}: {what} {token!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{where}: {what} must be finite, got {token!r}")
    return value


def _integer(token: str, where: str, what: str) -> int:
    if not re.fullmatch(r"[+-]?\d{1,18}", token):  # 18 digits: beyond any count, within int64
        shown = token if len(token) <= 40 else token[:37] + "..."
        raise ValueError(f"{where}: {what} must be an integer of at most 18 digits, got {shown!r}")
    return int(token)


def read_matching_file(path: str | os.PathLike, image_id: int | None = None, num_images: int | None = None,
                       image_size: tuple[int, int] | None = None) -> MatchingFile:
    """Parse one ``matching<i>.txt`` (see the module docstring), checking every line.

    Args:
        path: the file.
        image_id: i (default: the number in the file name).
        num_images: when given, image ids must be in 1..num_images.
        image_size: (width, height): when given, coordinates must lie in [0, width] x [0, height].
    Returns:
        a :class:`MatchingFile`.
    Raises:
        ValueError: ``file:line: problem`` for a bad header, a count n < 1, a field count other than
            6 + 3(n - 1), a non-integer or out-of-range colour or image id, an image id equal to i or
            repeated in the line, a non-finite or out-of-image coordinate, more feature lines than the
            header announces; a file name without i and no ``image_id``.
    """
    path = Path(path)
    if image_id is None:
        image_id = _image_id_from_name(path)
        if image_id is None:
            raise ValueError(f"{path}: cannot tell the image id from the file name (expected matching<i>.txt)")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file") from None
    num_features = None
    lines_f, colors, points = [], [], []
    m_feature, m_image, m_points = [], [], []
    first = True
    for line_no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        where = f"{path}:{line_no}"
        if first:
            first = False
            if line.lower().startswith("nfeatures"):
                m = re.fullmatch(r"nFeatures\s*:?\s*(\S+)", line, flags=re.IGNORECASE)
                if not m:
                    raise ValueError(f"{where}: header must be 'nFeatures: <N>', got {line!r}")
                num_features = _integer(m.group(1), where, "nFeatures")
                if num_features < 0:
                    raise ValueError(f"{where}: nFeatures must be non-negative, got {num_features}")
                continue
        tokens = line.split()
        n = _integer(tokens[0], where, "the number of images n (first field)")
        if n < 1:
            raise ValueError(f"{where}: the number of images n must be at least 1, got {n}")
        expected = 6 + 3 * (n - 1)
        if len(tokens) != expected:
            raise ValueError(f"{where}: n = {n} needs 6 + 3·(n−1) = {expected} fields "
                             f"(n R G B u v, then image id u v per other image), got {len(tokens)}")
        rgb = [_integer(t, where, c) for t, c in zip(tokens[1:4], ("R", "G", "B"), strict=True)]
        if any(not 0 <= c <= 255 for c in rgb):
            raise ValueError(f"{where}: colour must be integers in 0..255, got {tokens[1:4]}")
        uv = [_finite_float(t, where, c) for t, c in zip(tokens[4:6], ("u", "v"), strict=True)]
        seen = {image_id}
        triplets = []
        for k in range(n - 1):
            j_tok, u_tok, v_tok = tokens[6 + 3 * k: 9 + 3 * k]
            j = _integer(j_tok, where, f"image id of match {k + 1}")
            if j in seen:
                raise ValueError(f"{where}: image id {j} " + ("is this file's own image" if j == image_id else
                                                              "appears twice in the line"))
            if j < 1 or (num_images is not None and j > num_images):
                raise ValueError(f"{where}: image id {j} outside 1..{num_images if num_images else 'N'}")
            seen.add(j)
            triplets.append((j, _finite_float(u_tok, where, f"u of image {j}"),
                             _finite_float(v_tok, where, f"v of image {j}")))
        if image_size is not None:
            w, h = image_size
            for j, u, v in [(image_id, *uv), *triplets]:
                if not (0.0 <= u <= w and 0.0 <= v <= h):
                    raise ValueError(f"{where}: point ({u}, {v}) in image {j} lies outside the {w}x{h} image")
        feature = len(lines_f)
        lines_f.append(line_no)
        colors.append(rgb)
        points.append(uv)
        for j, u, v in triplets:
            m_feature.append(feature)
            m_image.append(j)
            m_points.append((u, v))
    if num_features is not None and len(lines_f) > num_features:
        raise ValueError(f"{path}:{lines_f[num_features]}: the header announces nFeatures: {num_features} but the "
                         f"file has {len(lines_f)} feature lines")
    return MatchingFile(path, int(image_id), num_features, np.array(lines_f, dtype=np.int64),
                        np.array(colors, dtype=np.uint8).reshape(-1, 3),
                        np.array(points, dtype=np.float64).reshape(-1, 2),
                        np.array(m_feature, dtype=np.int64), np.array(m_image, dtype=np.int64),
                        np.array(m_points, dtype=np.float64).reshape(-1, 2))


@dataclass
class GivenMatches:
    """The images, camera, keypoints and matches of a given-matches folder.

    Attributes:
        folder: the folder.
        image_names: {image id: file name}.
        image_sizes: {image id: (width, height)}.
        camera: the camera (from ``calibration.txt`` or the file given).
        keypoints: {image id: (K, 2) float64 distinct keypoints, pixels}.
        colors: {image id: (K, 3) uint8 RGB of each keypoint}.
        matches: {(i, j) with i < j: (M, 2) int64 unique keypoint index pairs (outliers included)}.
        files: the parsed matching files, by image id.
    """

    folder: Path
    image_names: dict[int, str]
    image_sizes: dict[int, tuple[int, int]]
    camera: Camera
    keypoints: dict[int, np.ndarray]
    colors: dict[int, np.ndarray]
    matches: dict[tuple[int, int], np.ndarray]
    files: dict[int, MatchingFile] = field(default_factory=dict)

    @property
    def num_matches(self) -> int:
        return int(sum(len(m) for m in self.matches.values()))


def _image_file(folder: Path, image_id: int) -> Path:
    from photogram.io.images import IMAGE_EXTENSIONS

    found = sorted(p for p in folder.glob(f"{image_id}.*") if p.suffix.lower() in IMAGE_EXTENSIONS)
    if not found:
        raise FileNotFoundError(f"{folder}: the matching files refer to image {image_id}, but there is no "
                                f"{image_id}.png / {image_id}.jpg (or another image type) in the folder")
    return found[0]


def read_given_matches(folder: str | os.PathLike, camera_file: str | os.PathLike | None = None) -> GivenMatches:
    """Read a given-matches folder: ``matching<i>.txt`` files, the images ``<k>.<ext>`` and ``calibration.txt``.

    Args:
        folder: the folder.
        camera_file: the camera (default ``folder/calibration.txt``; any format of ``read_camera_file``).
    Returns:
        a :class:`GivenMatches`.
    Raises:
        FileNotFoundError: no matching files, a missing image or camera file.
        ValueError: a malformed line (``file:line``), images of different sizes.
    """
    from photogram.io.camera_files import read_camera_file
    from photogram.io.images import image_size

    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: not a folder")
    paths = sorted((p for p in folder.iterdir() if _FILE_RE.fullmatch(p.name)), key=_image_id_from_name)
    if not paths:
        raise FileNotFoundError(f"{folder}: no matching<i>.txt files")
    # the images present (<k>.<ext>) bound the ids; every id a line refers to must have its image
    from photogram.io.images import IMAGE_EXTENSIONS

    present = sorted({int(p.stem) for p in folder.iterdir()
                      if p.stem.isdigit() and p.suffix.lower() in IMAGE_EXTENSIONS and p.is_file()})
    if not present:
        raise FileNotFoundError(f"{folder}: no images named by their id (1.png, 2.png, ...) beside the matching files")
    num_images = max(present)
    size = image_size(_image_file(folder, present[0]))
    files = {}
    for p in paths:
        mf = read_matching_file(p, num_images=num_images, image_size=size)
        files[mf.image_id] = mf
    ids = sorted(set(files) | {int(j) for mf in files.values() for j in np.unique(mf.match_image)})
    image_files = {k: _image_file(folder, k) for k in ids}
    sizes = {k: image_size(path) for k, path in image_files.items()}
    if len(set(sizes.values())) != 1:
        raise ValueError(f"{folder}: the images have different sizes {sorted(set(sizes.values()))}; the given "
                         "matches share one camera")
    camera_path = Path(camera_file) if camera_file is not None else folder / "calibration.txt"
    if not camera_path.is_file():
        raise FileNotFoundError(f"{camera_path}: no camera file (calibration.txt with the 3x3 K)")
    camera = read_camera_file(camera_path, *size)

    # observations: per image, every (u, v) with its colour, then distinct keypoints
    obs_img, obs_uv, obs_rgb, obs_line = [], [], [], []
    line_offset = 0
    for i, mf in files.items():
        lines = line_offset + np.arange(mf.num_lines)
        obs_img.append(np.full(mf.num_lines, i))
        obs_uv.append(mf.points)
        obs_rgb.append(mf.colors)
        obs_line.append(lines)
        obs_img.append(mf.match_image)
        obs_uv.append(mf.match_points)
        obs_rgb.append(mf.colors[mf.match_feature])
        obs_line.append(lines[mf.match_feature])
        line_offset += mf.num_lines
    obs_img = np.concatenate(obs_img)
    obs_uv = np.concatenate(obs_uv)
    obs_rgb = np.concatenate(obs_rgb)
    obs_line = np.concatenate(obs_line)
    obs_kp = np.empty(len(obs_img), dtype=np.int64)
    keypoints, colors = {}, {}
    for k in ids:
        sel = np.flatnonzero(obs_img == k)
        uniq, first, inverse = np.unique(obs_uv[sel], axis=0, return_index=True, return_inverse=True)
        keypoints[k] = uniq
        colors[k] = obs_rgb[sel[first]]
        obs_kp[sel] = inverse.ravel()
    # a (lines, images) table of keypoint indices, -1 where the track has no observation
    table = np.full((line_offset, len(ids)), -1, dtype=np.int64)
    column = {k: c for c, k in enumerate(ids)}
    table[obs_line, np.array([column[int(k)] for k in obs_img])] = obs_kp
    matches = {}
    for a, b in itertools.combinations(range(len(ids)), 2):
        both = (table[:, a] >= 0) & (table[:, b] >= 0)
        if np.any(both):
            matches[(ids[a], ids[b])] = np.unique(table[both][:, [a, b]], axis=0)
    return GivenMatches(folder, {k: image_files[k].name for k in ids}, sizes, camera, keypoints, colors, matches, files)


def _fingerprint(given: GivenMatches) -> dict:
    return {"folder": str(given.folder.resolve()),
            "files": {p.path.name: [p.path.stat().st_size, p.path.stat().st_mtime_ns] for p in given.files.values()},
            "camera": [given.camera.model, given.camera.width, given.camera.height, given.camera.params.tolist()]}


def import_given_matches(workspace, folder: str | os.PathLike,
                         camera_file: str | os.PathLike | None = None) -> GivenMatches:
    """Read a given-matches folder and write its camera, images, keypoints and matches (outliers
    included) into the workspace database; resumable (a second call with the same files writes nothing).

    The "features" stage record names the folder as the image folder (for point colours and
    undistortion) and a "given_matches" record marks the import done.

    Args:
        workspace: a :class:`~photogram.io.workspace.Workspace`.
        folder: the given-matches folder (see :func:`read_given_matches`).
        camera_file: the camera (default ``calibration.txt``).
    Returns:
        the :class:`GivenMatches`.
    Raises:
        ValueError: the workspace already holds images from something else; malformed input.
    """
    from photogram.io.workspace import config_hash

    given = read_given_matches(folder, camera_file)
    digest = config_hash(_fingerprint(given))
    if workspace.is_done("given_matches", digest):
        return given
    db = workspace.db
    if db.num_images():
        raise ValueError(f"{workspace.root}: the workspace already holds {db.num_images()} images that are not "
                         f"these given matches; import into a new workspace")
    with db.transaction():
        camera_id = db.add_camera(given.camera, prior_focal_length=True)
        for image_id, name in given.image_names.items():
            db.add_image(name, camera_id, image_id=image_id)
            db.add_keypoints(image_id, given.keypoints[image_id])
        for (i, j), m in given.matches.items():
            db.add_matches(i, j, m)
    workspace.mark_done("features", digest, {"images": len(given.image_names), "image_dir": str(given.folder.resolve()),
                                             "source": "given matches"})
    workspace.mark_done("given_matches", digest, {"images": len(given.image_names), "pairs": len(given.matches),
                                                  "matches": given.num_matches})
    return given


def verify_given_matches(workspace, options=None, rng: np.random.Generator | None = None) -> int:
    """Two-view verification of the imported matches (E, F and H with
    :func:`photogram.geometry.two_view.estimate_two_view_geometry`), stored as the pairs' two-view
    geometries so that the incremental mapper (:func:`photogram.pipeline.run_mapping`) can use them.
    Resumable: pairs that already have a geometry are skipped.

    Args:
        workspace: the workspace, after :func:`import_given_matches`.
        options: :class:`~photogram.geometry.two_view.TwoViewGeometryOptions` (default: the matching
            stage's, 4 px).
        rng: seeded generator (default seed 0).
    Returns:
        the number of pairs verified now.
    """
    from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry

    options = options or TwoViewGeometryOptions(max_error=4.0)
    rng = rng if rng is not None else np.random.default_rng(0)
    db = workspace.db
    cameras = db.cameras()
    images = db.images()
    done = 0
    for (i, j), m in sorted(db.all_matches().items()):
        if db.has_two_view_geometry(i, j):
            continue
        k1, k2 = db.read_keypoints(i)[:, :2].astype(np.float64), db.read_keypoints(j)[:, :2].astype(np.float64)
        geometry = estimate_two_view_geometry(k1, k2, m, cameras[images[i].camera_id], cameras[images[j].camera_id],
                                              options, rng)
        db.add_two_view_geometry(i, j, geometry)
        done += 1
    return done
