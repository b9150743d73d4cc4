"""Known camera intrinsics from files: ``photogram reconstruct --camera FILE``.

:func:`read_camera_file` recognises the format from the content (and the extension where that is
the only clue) and returns one :class:`~photogram.camera.Camera` in photogram's pixel convention
(COLMAP: the centre of the top-left pixel is (0.5, 0.5)):

============================  ===================================================  ===================
format                        recognised by                                        pixel convention
============================  ===================================================  ===================
COLMAP ``cameras.txt``        ``CAMERA_ID MODEL WIDTH HEIGHT PARAMS...`` lines     COLMAP (as is)
OpenCV FileStorage YAML/XML   ``%YAML`` / ``<opencv_storage>``                     OpenCV (+0.5 px)
Agisoft Metashape XML         ``<calibration>`` root                               COLMAP (as is)
Strecha ``.camera``           26 numbers (K, radial, R, C, width, height)          assumed COLMAP
Middlebury ``*_par.txt``      a count line, then ``name.png`` + 21 numbers         assumed COLMAP
3x3 K text file               3 rows of 3 numbers (needs width and height)         assumed COLMAP
============================  ===================================================  ===================

Pixel conventions. OpenCV files are shifted by +0.5 px in :meth:`Camera.from_opencv`, the one
place that does so. The Strecha, Middlebury and plain-K files (RBE549 ``calibration.txt``, Strecha
``K.txt``, OpenCV's Leuven ``essential_mat_data.txt``) do not say where the pixel centres are; their
K is taken as it is, i.e. as COLMAP convention, the same choice as :mod:`photogram.datasets.strecha`.
The half-pixel question cannot be settled from the ground-truth checks in ``shared/data/INDEX.md``
(median epipolar distances 0.27 px Strecha, 0.10 px templeRing): shifting both images of a pair by
the same 0.5 px leaves those distances unchanged to far below their noise, so either reading passes.
Metashape documents its image frame with the top-left pixel centre at (0.5, 0.5), which is COLMAP's.

Image size checks. A camera is only good for images of the size it was calibrated for. Formats that
state a size (COLMAP, Metashape, Strecha, OpenCV files with ``image_width``/``image_height``) are
rescaled to the images when these are a uniformly resized copy (:meth:`Camera.rescaled`) and refused
when the aspect ratio differs. A plain K (and a Middlebury K, or an OpenCV file without a size) has no
size in it, so nothing can be rescaled; its principal point is the one clue: when it lies outside the
images, (0, 0)..(width, height) in COLMAP pixels, the K is for another resolution (a K for 3072 px
images used on 400 px ones) and is refused, naming the size it looks made for (about twice the
principal point). The K is not rescaled then even when the aspect ratio agrees: a principal point is
only roughly central, so the scale it suggests is a guess; the message suggests it and a camera file
that states its size. A principal point that is off-centre but inside the images is accepted, and so
is one on the border. A file with a size whose own principal point lies outside that size is refused
too (it cannot be a camera of those images).

Malformed content raises ``ValueError`` naming the file and, for line-based formats, the line.
"""

from __future__ import annotations

import math
import os
import re
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from photogram.camera import Camera, camera_model
from photogram.io.opencv_storage import read_opencv_storage, storage_numbers
from photogram.io.strecha import read_strecha_camera

__all__ = [
    "fit_to_size",
    "parse_colmap_camera_line",
    "read_calibration_matrix",
    "read_camera_file",
    "read_colmap_cameras_txt",
    "read_k_camera",
    "read_metashape_calibration",
    "read_middlebury_par",
    "read_opencv_camera",
    "read_strecha_camera_file",
]

PathLike = str | os.PathLike

_NUMBER_SEPARATORS = re.compile(r"[,;\[\]]")


def _read_text(path: Path) -> str:
    data = path.read_bytes()
    if not data.strip():
        raise ValueError(f"{path}: empty file, no camera in it")
    if b"\x00" in data[:4096]:
        raise ValueError(f"{path}: binary content, not a text camera file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _data_lines(text: str) -> list[tuple[int, str]]:
    """(1-based line number, stripped text) of the lines that are neither empty nor '#' comments."""
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if line and not line.startswith("#"):
            out.append((number, line))
    return out


def _floats(tokens: list[str], where: str, what: str) -> np.ndarray:
    """Parse numbers; ``where`` is "file:line" for the error message."""
    try:
        values = np.array([float(t) for t in tokens], dtype=np.float64)
    except ValueError:
        bad = next(t for t in tokens if not _is_number(t))
        raise ValueError(f"{where}: {what}: {bad!r} is not a number") from None
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{where}: {what}: values must be finite, got {tokens}")
    return values


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _check_size_args(width: int | None, height: int | None, path: Path) -> None:
    if (width is None) != (height is None):
        raise ValueError(f"{path}: give both width and height or neither (got width={width}, height={height})")


def fit_to_size(camera: Camera, width: int | None, height: int | None, path: Path) -> Camera:
    """``camera`` for images of ``width`` x ``height``: itself when the sizes agree, rescaled when the
    images are a uniformly resized copy (the size after :meth:`Camera.rescaled`'s rounding matches)."""
    _check_size_args(width, height, path)
    if width is None or (width == camera.width and height == camera.height):
        return camera
    for scale in (width / camera.width, height / camera.height):
        if (math.floor(scale * camera.width + 0.5), math.floor(scale * camera.height + 0.5)) == (width, height):
            return camera.rescaled(scale)
    raise ValueError(
        f"{path}: the camera is calibrated for {camera.width}x{camera.height} images, which cannot be "
        f"rescaled uniformly to the {width}x{height} images given (different aspect ratio)"
    )


def _principal_point_inside(camera: Camera) -> bool:
    """Whether the principal point lies in the image, (0, 0)..(width, height) in COLMAP pixels (the
    image's outer edges; the border counts as inside)."""
    cx, cy = camera.principal_point
    return bool(0.0 <= cx <= camera.width and 0.0 <= cy <= camera.height)


def _check_principal_point(camera: Camera, path: Path, declared: bool) -> None:
    """Refuse a camera whose principal point lies outside its image.

    Args:
        camera: the camera, with the image size it is used for.
        declared: True when the size is the file's own (the file contradicts itself); False when the
            size came from the images (a size-less K: it is a K for another resolution).
    Raises:
        ValueError: naming the file, the principal point and the size, and for a size-less K the image
            size the K looks made for (about twice the principal point) and what to do.
    """
    cx, cy = (float(v) for v in camera.principal_point)
    w, h = camera.width, camera.height
    if _principal_point_inside(camera):
        if not declared and not (w / 4 <= cx <= 3 * w / 4 and h / 4 <= cy <= 3 * h / 4):
            warnings.warn(f"{path}: principal point ({cx:.6g}, {cy:.6g}) is far from the centre of the {w}x{h} "
                          f"images; if this K is for images of about {2 * cx:.0f}x{2 * cy:.0f} px, the cameras "
                          "will be wrong", UserWarning, stacklevel=3)
        return
    where = f"{path}: principal point ({cx:.6g}, {cy:.6g}) lies outside the {w}x{h} images"
    if declared:
        raise ValueError(f"{where} the file states it is for (a camera's principal point lies in its image)")
    if cx <= 0.0 or cy <= 0.0:
        raise ValueError(f"{where}; this K cannot be a camera of these images (a principal point is near the "
                         "image centre)")
    guess_w, guess_h = 2.0 * cx, 2.0 * cy
    message = f"{where}; this K is for images of about {guess_w:.0f}x{guess_h:.0f} px"
    if abs((guess_w / guess_h) / (w / h) - 1.0) < 0.05:
        scale = 0.5 * (w / guess_w + h / guess_h)
        message += (f". A K file holds no image size, so it is not rescaled: if these images are a resized "
                    f"copy, multiply fx, fy, cx, cy by the resize factor (about {scale:.4g} here), or give a "
                    "camera file that states its size (a COLMAP cameras.txt line 'ID MODEL WIDTH HEIGHT "
                    "PARAMS...' is rescaled to the images)")
    else:
        message += f", of another aspect ratio ({guess_w / guess_h:.3g}, the images' is {w / h:.3g})"
    raise ValueError(message)


def _camera_from_k(K: np.ndarray, width: int, height: int, path: Path, model: str = "PINHOLE") -> Camera:
    try:
        camera = Camera.from_calibration_matrix(K, width, height, model=model)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    if not (camera.focal_length_x > 0 and camera.focal_length_y > 0):
        raise ValueError(f"{path}: focal lengths must be positive, got fx={camera.focal_length_x}, "
                         f"fy={camera.focal_length_y}")
    return camera


# ------------------------------------------------------------------------------------------ COLMAP


def parse_colmap_camera_line(line: str, source: str = "<string>", line_no: int | None = None) -> Camera:
    """One line of a COLMAP ``cameras.txt``: ``CAMERA_ID MODEL WIDTH HEIGHT PARAMS...``.

    The parameters are in COLMAP's order and pixel convention and are used unchanged.

    Args:
        line: the line (e.g. ``"1 PINHOLE 3072 2048 2759.48 2764.16 1520.69 1006.81"``).
        source, line_no: where the line came from, for error messages.
    Returns:
        the Camera, with ``camera_id`` from the line.
    Raises:
        ValueError: "source:line_no: problem" for a short line, a non-integer id or size, an unknown
            model, a wrong number of parameters or non-finite parameters.
    """
    where = f"{source}:{line_no}" if line_no is not None else source
    tokens = line.split()
    if len(tokens) < 5:
        raise ValueError(f"{where}: a COLMAP camera line is 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS...', got {line!r}")
    try:
        camera_id, width, height = int(tokens[0]), int(tokens[2]), int(tokens[3])
    except ValueError:
        raise ValueError(f"{where}: CAMERA_ID, WIDTH and HEIGHT must be integers, got {tokens[:4]}") from None
    try:
        model_cls = camera_model(tokens[1])
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None
    params = _floats(tokens[4:], where, f"{model_cls.name} parameters")
    if params.size != model_cls.num_params:
        raise ValueError(f"{where}: camera model {model_cls.name} takes {model_cls.num_params} parameters "
                         f"({', '.join(model_cls.param_names)}), the line has {params.size}")
    try:
        return Camera(model_cls.name, width, height, params, camera_id)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None


def read_colmap_cameras_txt(path: PathLike) -> dict[int, Camera]:
    """All cameras of a COLMAP ``cameras.txt`` (lines starting with '#' are comments), by camera id.

    Raises:
        ValueError: naming the file and line, for a malformed line or a repeated camera id, or when the
            file holds no camera.
    """
    path = Path(path)
    cameras: dict[int, Camera] = {}
    for line_no, line in _data_lines(_read_text(path)):
        camera = parse_colmap_camera_line(line, str(path), line_no)
        if camera.camera_id in cameras:
            raise ValueError(f"{path}:{line_no}: camera id {camera.camera_id} appears twice")
        cameras[camera.camera_id] = camera
    if not cameras:
        raise ValueError(f"{path}: no camera line in the file")
    return cameras


# ------------------------------------------------------------------------------------------ OpenCV

_MATRIX_KEYS = ("camera_matrix", "cameramatrix", "k", "m1", "m", "mtx", "intrinsic", "intrinsics",
                "intrinsic_matrix", "m2")
_DIST_KEYS = ("distortion_coefficients", "distcoeffs", "dist_coeffs", "distortion", "dist", "d", "d1", "d2")
_WIDTH_KEYS = ("image_width", "imagewidth", "width", "img_width", "image_w")
_HEIGHT_KEYS = ("image_height", "imageheight", "height", "img_height", "image_h")
_SIZE_KEYS = ("image_size", "imagesize", "size", "resolution")


def read_opencv_camera(
    path: PathLike,
    width: int | None = None,
    height: int | None = None,
    *,
    matrix_key: str | None = None,
    dist_key: str | None = None,
    model: str | None = None,
) -> Camera:
    """A camera from an OpenCV FileStorage file (YAML ``%YAML:1.0`` or XML ``<opencv_storage>``).

    Keys are matched case-insensitively. The camera matrix is the first of ``camera_matrix`` (OpenCV's
    ``calibration`` sample, ``left_intrinsics.yml``), ``Camera_Matrix`` (the calibration tutorial),
    ``cameraMatrix``, ``K``, ``M1`` (``stereo_calib``'s ``intrinsics.yml``: the first/left camera), ``M``,
    ``mtx``, ``intrinsic(s)``; the distortion vector the first of ``distortion_coefficients``,
    ``distCoeffs``, ``dist_coeffs``, ``distortion``, ``dist``, ``D`` (``D1`` goes with ``M1``, ``D2``
    with ``M2``). The image size comes from ``image_width``/``image_height`` (``image_Width`` ...),
    ``width``/``height`` or ``image_size``/``imageSize`` ([w, h]), else from the arguments.

    The principal point is moved from OpenCV's pixel convention (top-left pixel centre at (0, 0)) to
    photogram's by :meth:`Camera.from_opencv` (+0.5 px). With ``model=None`` the model follows the
    distortion vector: none or all zeros -> PINHOLE; (k1, k2, p1, p2) or 5 values with k3 = 0 ->
    OPENCV; 5, 8, 12 or 14 values -> FULL_OPENCV (thin-prism and tilt terms must be zero). A
    ``cv2.fisheye`` calibration needs ``model="OPENCV_FISHEYE"`` (its D has 4 values too).

    Args:
        path: the .yml / .yaml / .xml file.
        width, height: the size of the images the camera is for. Required when the file has none;
            when the file has one and they differ, the camera is rescaled if the aspect ratio agrees
            (see :func:`read_camera_file`).
        matrix_key, dist_key: take these keys instead of searching (e.g. "M2", "D2").
        model: the photogram model to build; None chooses as above.
    Raises:
        ValueError: naming the file: unparsable content (with OpenCV's parser message and line), no
            camera matrix, a matrix that is not 3x3, a bad distortion vector, no image size.
    """
    path = Path(path)
    _check_size_args(width, height, path)
    values = read_opencv_storage(path, _read_text(path))
    keys = {str(k).lower(): k for k in values}

    def find(candidates: tuple[str, ...], explicit: str | None) -> str | None:
        if explicit is not None:
            if explicit.lower() not in keys:
                raise ValueError(f"{path}: no key {explicit!r}; the file has {sorted(map(str, keys.values()))}")
            return keys[explicit.lower()]
        return next((keys[c] for c in candidates if c in keys), None)

    k_name = find(_MATRIX_KEYS, matrix_key)
    if k_name is None:
        raise ValueError(f"{path}: no camera matrix (looked for {', '.join(_MATRIX_KEYS)}); "
                         f"the file has keys {sorted(map(str, keys.values()))}")
    K = storage_numbers(values[k_name])
    if K is None or K.size != 9:
        raise ValueError(f"{path}: '{k_name}' must be a 3x3 matrix, got "
                         f"{'no numbers' if K is None else f'{K.size} values'}")
    K = K.reshape(3, 3)
    if dist_key is None and str(k_name)[-1:].isdigit() and f"d{str(k_name)[-1]}" in keys:
        d_name = keys[f"d{str(k_name)[-1]}"]
    else:
        d_name = find(_DIST_KEYS, dist_key)
    dist = np.zeros(0)
    if d_name is not None:
        numbers = storage_numbers(values[d_name])
        if numbers is None:
            raise ValueError(f"{path}: '{d_name}' must be a vector of numbers")
        dist = numbers.ravel()
    file_w = file_h = None
    w_name, h_name = find(_WIDTH_KEYS, None), find(_HEIGHT_KEYS, None)
    if w_name is not None and h_name is not None:
        w_val, h_val = storage_numbers(values[w_name]), storage_numbers(values[h_name])
        if w_val is None or h_val is None or w_val.size != 1 or h_val.size != 1:
            raise ValueError(f"{path}: '{w_name}' and '{h_name}' must be numbers")
        file_w, file_h = w_val[0], h_val[0]
    else:
        s_name = find(_SIZE_KEYS, None)
        if s_name is not None:
            size = storage_numbers(values[s_name])
            if size is None or size.size != 2:
                raise ValueError(f"{path}: '{s_name}' must be [width, height]")
            file_w, file_h = size.ravel()
    declared = file_w is not None
    if file_w is None:
        if width is None:
            raise ValueError(f"{path}: the file gives no image size (image_width / image_height); "
                             "pass width and height")
        file_w, file_h = width, height
    if not (float(file_w).is_integer() and float(file_h).is_integer() and file_w > 0 and file_h > 0):
        raise ValueError(f"{path}: image size must be positive integers, got {file_w} x {file_h}")
    if not np.all(np.isfinite(dist)):
        raise ValueError(f"{path}: distortion coefficients must be finite, got {dist.tolist()}")
    if model is None:
        if dist.size and not np.any(dist):
            dist = np.zeros(0)
        elif dist.size == 5 and dist[4] == 0.0:
            dist = dist[:4]
    try:
        camera = Camera.from_opencv(K, dist, int(file_w), int(file_h), model=model)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    if not (camera.focal_length_x > 0 and camera.focal_length_y > 0):
        raise ValueError(f"{path}: focal lengths must be positive")
    _check_principal_point(camera, path, declared)
    return fit_to_size(camera, width, height, path)


# --------------------------------------------------------------------------------------- Metashape


def read_metashape_calibration(path: PathLike, width: int | None = None, height: int | None = None) -> Camera:
    """A camera from an Agisoft Metashape / PhotoScan calibration XML (``<calibration>`` root, frame).

    Metashape's frame model (manual, appendix "Camera models"): with x = X/Z, y = Y/Z, r² = x² + y²,
    ``x' = x(1 + k1 r² + k2 r⁴ + k3 r⁶ + k4 r⁸) + p1 (r² + 2x²) + 2 p2 x y`` (and y' with p1, p2
    swapped), ``u = W/2 + cx + x' (f + b1) + y' b2``, ``v = H/2 + cy + y' f``, the top-left pixel
    centre at (0.5, 0.5). So, in COLMAP terms: fx = f + b1, fy = f, principal point
    (W/2 + cx, H/2 + cy), and OpenCV's tangential terms are Metashape's swapped
    (p1_opencv = p2, p2_opencv = p1). The result is PINHOLE (no distortion), OPENCV (k1, k2, p1, p2)
    or FULL_OPENCV (k3 non-zero).

    Checked on the Thermitage DUNR TIR calibration (the 45 images of ``benchmarks/thermal.py``,
    re-mapped with each reading): a self-calibrating bundle adjustment started from this reading moves
    OpenCV's (p1, p2) to (4.4e-4, −7.1e-4), next to the swapped values (9.3e-5, −6.4e-4) and far from
    the unswapped (−6.4e-4, 9.3e-5); with the camera held fixed the two readings differ by 0.002° in
    relative rotation and 0.2 mm at the check points (the tangential terms move the corners < 0.4 px).

    Raises:
        ValueError: naming the file: invalid XML, not a ``<calibration>``, a projection other than
            "frame", a missing or non-numeric width/height/f, or non-zero terms with no photogram
            equivalent (b2 skew, k4, p3, p4).
    """
    path = Path(path)
    try:
        root = ET.fromstring(_read_text(path).lstrip())
    except ET.ParseError as err:
        raise ValueError(f"{path}: invalid XML: {err}") from None
    if root.tag != "calibration":
        raise ValueError(f"{path}: not a Metashape calibration file (root element <{root.tag}>, "
                         "expected <calibration>)")
    projection = (root.findtext("projection") or root.get("type") or "frame").strip()
    if projection != "frame":
        raise ValueError(f"{path}: Metashape projection {projection!r} is not supported (only 'frame')")

    def number(tag: str, default: float | None = None) -> float:
        text = root.findtext(tag)
        if text is None:
            if default is None:
                raise ValueError(f"{path}: <{tag}> is missing")
            return default
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{path}: <{tag}> must be a number, got {text.strip()!r}") from None
        if not math.isfinite(value):
            raise ValueError(f"{path}: <{tag}> must be finite, got {text.strip()!r}")
        return value

    resolution = root.find("resolution")
    if root.find("width") is None and resolution is not None:
        file_w, file_h = float(resolution.get("width", "nan")), float(resolution.get("height", "nan"))
    else:
        file_w, file_h = number("width"), number("height")
    if not (file_w.is_integer() and file_h.is_integer() and file_w > 0 and file_h > 0):
        raise ValueError(f"{path}: image size must be positive integers, got {file_w} x {file_h}")
    f = number("f")
    if f <= 0:
        raise ValueError(f"{path}: focal length <f> must be positive, got {f}")
    unsupported = {tag: number(tag, 0.0) for tag in ("b2", "k4", "p3", "p4")}
    bad = {tag: v for tag, v in unsupported.items() if v != 0.0}
    if bad:
        raise ValueError(f"{path}: Metashape terms with no photogram camera model equivalent are non-zero: {bad}")
    fx, fy = f + number("b1", 0.0), f
    cx, cy = file_w / 2 + number("cx", 0.0), file_h / 2 + number("cy", 0.0)
    k1, k2, k3 = number("k1", 0.0), number("k2", 0.0), number("k3", 0.0)
    p1, p2 = number("p2", 0.0), number("p1", 0.0)  # OpenCV order
    if k3 != 0.0:
        model, extra = "FULL_OPENCV", [k1, k2, p1, p2, k3, 0.0, 0.0, 0.0]
    elif any((k1, k2, p1, p2)):
        model, extra = "OPENCV", [k1, k2, p1, p2]
    else:
        model, extra = "PINHOLE", []
    camera = Camera(model, int(file_w), int(file_h), [fx, fy, cx, cy, *extra])
    _check_principal_point(camera, path, declared=True)
    return fit_to_size(camera, width, height, path)


# ----------------------------------------------------------------------------------- K, Strecha, par


def _is_file_name_line(line: str) -> bool:
    return len(line.split()) == 1 and not _is_number(line) and bool(re.search(r"\.[A-Za-z0-9]{2,5}$", line))


def _k_from_lines(lines: list[tuple[int, str]], path: Path) -> np.ndarray:
    while lines and _is_file_name_line(lines[0][1]):  # OpenCV's essential_mat_data.txt names its images first
        lines = lines[1:]
    rows = [(n, _NUMBER_SEPARATORS.sub(" ", line).split()) for n, line in lines]
    rows = [(n, tokens) for n, tokens in rows if tokens]
    if len(rows) == 1 and len(rows[0][1]) == 9:
        return _floats(rows[0][1], f"{path}:{rows[0][0]}", "K").reshape(3, 3)
    if len(rows) != 3:
        where = f"{path}:{rows[3][0]}" if len(rows) > 3 else str(path)
        raise ValueError(f"{where}: a K file holds 3 rows of 3 numbers, found {len(rows)} non-empty lines")
    K = np.empty((3, 3))
    for i, (n, tokens) in enumerate(rows):
        if len(tokens) != 3:
            raise ValueError(f"{path}:{n}: row {i + 1} of K must have 3 numbers, got {len(tokens)}: "
                             f"{' '.join(tokens)!r}")
        K[i] = _floats(tokens, f"{path}:{n}", f"row {i + 1} of K")
    return K


def read_calibration_matrix(path: PathLike) -> np.ndarray:
    """A 3x3 calibration matrix from a text file: 3 rows of 3 numbers (or one row of 9).

    Separators may be spaces, tabs, commas or semicolons, brackets are ignored, lines starting with
    '#' are comments, CRLF line ends are fine, and leading lines holding just a file name are skipped
    (RBE549 ``calibration.txt``, Strecha ``images/K.txt``, OpenCV's ``essential_mat_data.txt``, which
    names its two images first). The matrix is returned as written (K[2, 2] not normalised).

    Raises:
        ValueError: naming the file and line: a row without 3 numbers, a non-number, a wrong number
            of rows.
    """
    path = Path(path)
    return _k_from_lines(_data_lines(_read_text(path)), path)


def read_k_camera(path: PathLike, width: int, height: int, model: str = "PINHOLE") -> Camera:
    """A camera from a 3x3 K text file (:func:`read_calibration_matrix`) and the image size.

    K is taken as COLMAP convention, unchanged (see the module docstring). Use
    ``Camera.from_opencv(K, None, width, height)`` instead when the K is known to come from OpenCV.

    Raises:
        ValueError: naming the file: malformed K (see :func:`read_calibration_matrix`), skew, not upper
            triangular, non-positive focal length; fx != fy for a single-focal ``model``.
    """
    path = Path(path)
    if width is None or height is None:
        raise ValueError(f"{path}: a 3x3 K file has no image size; pass width and height")
    camera = _camera_from_k(read_calibration_matrix(path), width, height, path, model)
    _check_principal_point(camera, path, declared=False)
    return camera


def read_strecha_camera_file(path: PathLike, width: int | None = None, height: int | None = None) -> Camera:
    """The intrinsics of a Strecha ``.camera`` file (:func:`photogram.io.strecha.read_strecha_camera`).

    K is taken as COLMAP convention (see the module docstring). The published files have zero radial
    terms; non-zero ones are refused because the format does not define their formula.

    Raises:
        ValueError: naming the file: not 26 numbers, a rotation that is not orthonormal, non-zero radial
            terms, bad K.
    """
    path = Path(path)
    gt = read_strecha_camera(path)
    if np.any(gt.radial != 0.0):
        raise ValueError(f"{path}: non-zero Strecha radial terms {gt.radial.tolist()} are not supported "
                         "(the format does not define the distortion formula)")
    camera = _camera_from_k(gt.calibration_matrix, gt.width, gt.height, path)
    _check_principal_point(camera, path, declared=True)
    return fit_to_size(camera, width, height, path)


def read_middlebury_par(path: PathLike) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """A Middlebury multi-view ``*_par.txt`` file (templeRing, dinoRing, ...).

    Line 1 is the number of images; each further line is
    ``imgname.png k11 k12 k13 k21 k22 k23 k31 k32 k33 r11 r12 r13 r21 r22 r23 r31 r32 r33 t1 t2 t3``
    with projection ``P = K [R | t]``: R, t are world-to-camera (``cam_from_world``). K is returned as
    written and is taken as COLMAP convention by :func:`read_camera_file` (see the module docstring).

    Returns:
        {image name: (K (3, 3), R (3, 3), t (3,))} in file order.
    Raises:
        ValueError: naming the file and line: a bad count line, a line without 22 fields, a
            non-number, R not a rotation (orthonormal to 1e-4, det +1), a repeated image name, or a
            count that does not match the lines.
    """
    path = Path(path)
    lines = _data_lines(_read_text(path))
    if not lines:
        raise ValueError(f"{path}: only comments, no cameras in the file")
    count_line, count_text = lines[0]
    try:
        count = int(count_text)
    except ValueError:
        raise ValueError(f"{path}:{count_line}: the first line of a Middlebury _par.txt file is the number of "
                         f"images, got {count_text!r}") from None
    out: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for line_no, line in lines[1:]:
        tokens = line.split()
        if len(tokens) != 22:
            raise ValueError(f"{path}:{line_no}: expected 'imgname k(9) R(9) t(3)' (22 fields), got {len(tokens)}")
        name = tokens[0]
        values = _floats(tokens[1:], f"{path}:{line_no}", f"camera of {name}")
        K, R, t = values[:9].reshape(3, 3), values[9:18].reshape(3, 3), values[18:21].copy()
        if not np.abs(R @ R.T - np.eye(3)).max() <= 1e-4 or not np.linalg.det(R) >= 0:  # NaN fails too
            raise ValueError(f"{path}:{line_no}: the rotation of {name} is not a rotation matrix")
        if name in out:
            raise ValueError(f"{path}:{line_no}: image {name} appears twice")
        out[name] = (K, R, t)
    if len(out) != count:
        raise ValueError(f"{path}:{count_line}: the file announces {count} images but holds {len(out)}")
    return out


def _middlebury_camera(path: Path, width: int | None, height: int | None) -> Camera:
    from photogram.io.images import ImageReadError, image_size

    cameras = read_middlebury_par(path)
    Ks = [K for K, _, _ in cameras.values()]
    if not all(np.array_equal(K, Ks[0]) for K in Ks):
        raise ValueError(f"{path}: the images have different K; use read_middlebury_par for per-image cameras")
    if width is None:
        for name in cameras:
            image_path = path.parent / name
            if image_path.is_file():
                try:
                    width, height = image_size(image_path)
                except (ImageReadError, OSError):
                    continue
                break
        else:
            raise ValueError(f"{path}: a _par.txt file has no image size and none of its images is beside it; "
                             "pass width and height")
    camera = _camera_from_k(Ks[0], width, height, path)
    _check_principal_point(camera, path, declared=False)
    return camera


# ------------------------------------------------------------------------------------------ dispatch


def read_camera_file(
    path: PathLike,
    width: int | None = None,
    height: int | None = None,
    *,
    camera_id: int | None = None,
    model: str | None = None,
) -> Camera:
    """Known intrinsics from any supported camera file (see the module docstring for the formats).

    Args:
        path: the file.
        width, height: the size of the images the camera will be used for. Needed by a 3x3 K file
            (and a Middlebury _par.txt whose images are not beside it); for formats that carry a size,
            the camera is returned rescaled (:meth:`Camera.rescaled`) when the images are a uniformly
            resized copy of the calibrated size, and a different aspect ratio is an error.
        camera_id: which camera of a COLMAP cameras.txt with several.
        model: for OpenCV files, the model to build (e.g. "OPENCV_FISHEYE", see
            :func:`read_opencv_camera`); for a K file the pinhole model (default "PINHOLE").
    Returns:
        the Camera, in photogram's (COLMAP) pixel convention.
    Raises:
        FileNotFoundError: no such file.
        ValueError: naming the file (and line): unknown format, malformed content, several cameras
            without ``camera_id``, a missing image size, a size that does not fit, a principal point
            outside the images (for a size-less K: "this K is for images of about WxH px", see the
            module docstring).
    Warns:
        UserWarning: a size-less K whose principal point is inside the images but outside their middle
            half (it may be a K for smaller images).
    """
    path = Path(path)
    _check_size_args(width, height, path)
    text = _read_text(path)
    head = text.lstrip()[:512]
    suffix = path.suffix.lower()
    if head.startswith("%YAML") or "<opencv_storage" in head or suffix in (".yml", ".yaml"):
        return read_opencv_camera(path, width, height, model=model)
    if head.startswith("<") or suffix == ".xml":
        if re.search(r"<calibration[\s>]", head):
            return read_metashape_calibration(path, width, height)
        raise ValueError(f"{path}: XML that is neither an OpenCV FileStorage (<opencv_storage>) nor a "
                         "Metashape calibration (<calibration>)")
    lines = _data_lines(text)
    if not lines:
        raise ValueError(f"{path}: only comments, no camera in the file")
    first_no, first = lines[0]
    tokens = first.split()
    if suffix == ".camera":
        return read_strecha_camera_file(path, width, height)
    if len(tokens) >= 5 and re.fullmatch(r"\d+", tokens[0]) and re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", tokens[1]):
        cameras = read_colmap_cameras_txt(path)
        if camera_id is None:
            if len(cameras) > 1:
                raise ValueError(f"{path}: {len(cameras)} cameras (ids {sorted(cameras)}); choose one with camera_id")
            camera = next(iter(cameras.values()))
        elif camera_id in cameras:
            camera = cameras[camera_id]
        else:
            raise ValueError(f"{path}: no camera with id {camera_id} (ids {sorted(cameras)})")
        _check_principal_point(camera, path, declared=True)
        return fit_to_size(camera, width, height, path)
    if (len(tokens) == 1 and re.fullmatch(r"\d+", tokens[0]) and len(lines) > 1
            and not _is_number(lines[1][1].split()[0])):
        return _middlebury_camera(path, width, height)
    k_lines = [(n, line) for n, line in lines if not _is_file_name_line(line)]
    numbers = _NUMBER_SEPARATORS.sub(" ", " ".join(line for _, line in k_lines)).split()
    if len(numbers) == 26 and all(_is_number(t) for t in numbers):
        return read_strecha_camera_file(path, width, height)
    if len(k_lines) <= 3 or len(numbers) == 9 or all(_is_number(t) for t in numbers):
        K = _k_from_lines(lines, path)  # raises naming the bad line
        if width is None:
            raise ValueError(f"{path}: a 3x3 K file has no image size; pass width and height")
        camera = _camera_from_k(K, width, height, path, model or "PINHOLE")
        _check_principal_point(camera, path, declared=False)
        return camera
    raise ValueError(
        f"{path}:{first_no}: unrecognised camera file; expected a COLMAP cameras.txt line, an OpenCV "
        "YAML/XML, a Metashape calibration XML, a Strecha .camera file, a Middlebury _par.txt or a 3x3 K"
    )
