"""Calibration targets (chessboards and circle grids) and their detection with sub-pixel refinement.

A :class:`Board` describes the planar target: the grid of inner chessboard corners or circle
centres, their spacing (``square_size``, in the length unit the calibration should report, e.g.
metres) and their positions in the board frame (z = 0), in the order OpenCV's detectors return them.

:func:`detect_board` finds the board in one image:

* chessboards: ``cv2.findChessboardCorners`` (adaptive threshold, normalised image, fast check so
  images without a board are rejected quickly), then ``cv2.cornerSubPix`` with a window sized from
  the detected grid (see :func:`subpixel_window`); when the classic detector fails, the
  sector-based ``cv2.findChessboardCornersSB`` (Duda & Frese, BMVC 2018), whose corners are
  sub-pixel accurate already, is tried;
* symmetric / asymmetric circle grids: ``cv2.findCirclesGrid`` (blob centres, no refinement).

Corners are returned in photogram's pixel convention (COLMAP: the centre of the top-left pixel is
(0.5, 0.5)); the ±0.5 shift to and from OpenCV goes through :mod:`photogram.camera.pixels`.

References: Bouguet, Camera Calibration Toolbox for Matlab; OpenCV ``samples/cpp/calibration.cpp``;
Zhang, "A flexible new technique for camera calibration", PAMI 2000.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.camera.pixels import pixels_from_opencv
from photogram.io.images import ImageReadError, read_image, to_gray_u8

__all__ = [
    "BOARD_KINDS",
    "Board",
    "BoardDetection",
    "detect_board",
    "detect_boards",
    "expand_image_inputs",
    "subpixel_window",
]

logger = logging.getLogger(__name__)

#: Supported target kinds: chessboard (inner corners), symmetric and asymmetric circle grids.
BOARD_KINDS = ("chessboard", "circles", "acircles")

_CHESSBOARD_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 1e-4)
#: Largest sub-pixel half window (OpenCV's calibration sample uses 11 for every image).
MAX_SUBPIX_HALF_WINDOW = 11
MIN_SUBPIX_HALF_WINDOW = 2


@dataclass(frozen=True)
class Board:
    """A planar calibration target.

    Attributes:
        kind: "chessboard" (inner corners), "circles" (symmetric grid) or "acircles" (asymmetric grid).
        columns, rows: points per row and number of rows (OpenCV's ``patternSize`` =
            (columns, rows); for a chessboard, inner corners: a board of 10x7 squares is 9x6).
        square_size: distance between neighbouring corners (chessboard, symmetric grid) or between
            neighbouring centres of one row divided by two (asymmetric grid, OpenCV's convention),
            in the length unit of the results (metres for ``0.025``). Must be positive.
    """

    kind: str
    columns: int
    rows: int
    square_size: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in BOARD_KINDS:
            raise ValueError(f"unknown board kind {self.kind!r}; use one of {', '.join(BOARD_KINDS)}")
        if int(self.columns) != self.columns or int(self.rows) != self.rows or self.columns < 2 or self.rows < 2:
            raise ValueError(f"board pattern must be at least 2x2 points, got {self.columns}x{self.rows}")
        if not (np.isfinite(self.square_size) and self.square_size > 0):
            raise ValueError(f"board square size must be positive, got {self.square_size}")

    @classmethod
    def parse(cls, pattern: str, square_size: float = 1.0, kind: str = "chessboard") -> Board:
        """A board from a pattern string ``"COLUMNSxROWS"`` such as ``"9x6"`` (inner corners).

        Raises:
            ValueError: a pattern that is not two integers separated by 'x'.
        """
        match = re.fullmatch(r"\s*(\d+)\s*[xX*,]\s*(\d+)\s*", str(pattern))
        if not match:
            raise ValueError(f"board pattern must be COLUMNSxROWS, e.g. 9x6 (inner corners), got {pattern!r}")
        return cls(kind, int(match.group(1)), int(match.group(2)), float(square_size))

    @property
    def pattern_size(self) -> tuple[int, int]:
        """OpenCV's ``patternSize`` (columns, rows)."""
        return int(self.columns), int(self.rows)

    @property
    def num_points(self) -> int:
        return int(self.columns * self.rows)

    def object_points(self) -> np.ndarray:
        """(N, 3) float64 positions of the points in the board frame (z = 0), N = columns·rows, in
        the detectors' order: row by row, x along a row. Asymmetric grids follow OpenCV's layout
        ``((2 j + i mod 2) s, i s, 0)`` for row i, column j."""
        i, j = np.mgrid[0:self.rows, 0:self.columns]
        i, j = i.ravel().astype(np.float64), j.ravel().astype(np.float64)
        x = 2 * j + (i % 2) if self.kind == "acircles" else j
        return np.column_stack([x, i, np.zeros_like(x)]) * float(self.square_size)

    def describe(self) -> str:
        return f"{self.kind} {self.columns}x{self.rows}, spacing {self.square_size:g}"


@dataclass
class BoardDetection:
    """The board found in one image.

    Attributes:
        name: image name (file name; used to pair views, poses and reports).
        image_size: (width, height) of the image in pixels.
        corners: (N, 2) float64 corner / centre positions in pixels, photogram (COLMAP) convention, in
            the order of :meth:`Board.object_points`.
        method: "classic", "sb" (sector-based detector) or "circles".
        subpixel_half_window: the ``cornerSubPix`` half window used (None without refinement).
        path: the image file, when read from one.
    """

    name: str
    image_size: tuple[int, int]
    corners: np.ndarray
    method: str
    subpixel_half_window: int | None = None
    path: Path | None = None


def subpixel_window(corners_cv: np.ndarray, board: Board) -> int:
    """Half size w of the ``cornerSubPix`` search window ((2w+1)² pixels) for a detected grid.

    The window must not reach the neighbouring corners, or the gradient-orthogonality estimate mixes
    two corners (a far, small board with OpenCV's fixed 11-pixel window gives errors above 1 px, e.g.
    ``left02.jpg`` of OpenCV's samples). w is 0.4 of the shortest grid spacing, clipped to
    [MIN_SUBPIX_HALF_WINDOW, MAX_SUBPIX_HALF_WINDOW].

    Args:
        corners_cv: (N, 2) detected corners (any pixel convention), row by row.
        board: the board (its pattern size gives the grid layout).
    Returns:
        the half window w in pixels.
    """
    grid = np.asarray(corners_cv, dtype=np.float64).reshape(board.rows, board.columns, 2)
    along_rows = np.linalg.norm(np.diff(grid, axis=1), axis=2).min()
    along_cols = np.linalg.norm(np.diff(grid, axis=0), axis=2).min()
    spacing = float(min(along_rows, along_cols))
    return int(np.clip(np.floor(0.4 * spacing), MIN_SUBPIX_HALF_WINDOW, MAX_SUBPIX_HALF_WINDOW))


def detect_board(image: np.ndarray, board: Board, *, name: str = "", refine: bool = True,
                 fallback_sb: bool = True) -> BoardDetection | None:
    """Find the board in one image.

    Args:
        image: (H, W) gray or (H, W, 3|4) BGR(A) image, any dtype (scaled to 8 bits for detection).
        board: the target.
        name: the image's name, stored in the result.
        refine: sub-pixel refinement of chessboard corners (``cv2.cornerSubPix`` with the window of
            :func:`subpixel_window`).
        fallback_sb: try ``cv2.findChessboardCornersSB`` when the classic chessboard detector fails.
    Returns:
        a :class:`BoardDetection` with corners in photogram pixels, or None when the whole board is
        not found (a partly visible board counts as not found).
    Raises:
        ValueError: an image that is not 2-D gray or 3-D colour.
    """
    image = np.asarray(image)
    if image.ndim not in (2, 3) or image.size == 0:
        raise ValueError(f"{name or 'image'}: expected an (H, W) or (H, W, C) image, got shape {image.shape}")
    gray = to_gray_u8(image)
    size = (int(gray.shape[1]), int(gray.shape[0]))
    pattern = board.pattern_size
    if board.kind != "chessboard":
        flags = cv2.CALIB_CB_SYMMETRIC_GRID if board.kind == "circles" else cv2.CALIB_CB_ASYMMETRIC_GRID
        found, centres = cv2.findCirclesGrid(gray, pattern, flags=flags)
        if not found or centres is None or len(centres) != board.num_points:
            return None
        return BoardDetection(name, size, pixels_from_opencv(centres.reshape(-1, 2)), "circles")
    found, corners = cv2.findChessboardCorners(gray, pattern, flags=_CHESSBOARD_FLAGS)
    if found and corners is not None and len(corners) == board.num_points:
        window = None
        if refine:
            window = subpixel_window(corners.reshape(-1, 2), board)
            corners = cv2.cornerSubPix(gray, corners, (window, window), (-1, -1), _SUBPIX_CRITERIA)
        return BoardDetection(name, size, pixels_from_opencv(corners.reshape(-1, 2).astype(np.float64)),
                              "classic", window)
    if fallback_sb:
        found, corners = cv2.findChessboardCornersSB(gray, pattern, flags=cv2.CALIB_CB_NORMALIZE_IMAGE)
        if found and corners is not None and len(corners) == board.num_points:
            return BoardDetection(name, size, pixels_from_opencv(corners.reshape(-1, 2).astype(np.float64)), "sb")
    return None


def expand_image_inputs(inputs: Iterable[str | os.PathLike]) -> list[Path]:
    """Image files from files, folders (their images, sorted) and glob patterns, in order, unique."""
    from glob import glob

    from photogram.io.images import IMAGE_EXTENSIONS, list_images

    out: list[Path] = []
    for item in inputs:
        path = Path(item)
        if path.is_dir():
            out.extend(list_images(path))
        elif path.is_file():
            out.append(path)
        elif any(c in str(item) for c in "*?["):
            matches = sorted(Path(p) for p in glob(str(item)) if Path(p).suffix.lower() in IMAGE_EXTENSIONS)
            if not matches:
                raise FileNotFoundError(f"{item}: no image matches the pattern")
            out.extend(matches)
        else:
            raise FileNotFoundError(f"{item}: no such image file or folder")
    seen: set[Path] = set()
    unique = []
    for p in out:
        key = p.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique


def detect_boards(inputs: Sequence[str | os.PathLike] | str | os.PathLike, board: Board, *,
                  refine: bool = True) -> tuple[list[BoardDetection], dict[str, str]]:
    """Detect the board in every image of ``inputs`` (files, folders or glob patterns).

    Images that cannot be read, show no (complete) board, or differ in size from the most common size
    of the views with a board are skipped with a ``UserWarning`` naming the image and the reason.

    Args:
        inputs: image files, folders of images, or glob patterns (e.g. ``"data/left*.jpg"``).
        board: the target.
        refine: sub-pixel refinement of chessboard corners.
    Returns:
        (detections in input order, {image name: why it was skipped}).
    Raises:
        FileNotFoundError: an input that is neither a file, a folder nor a matching pattern.
        ValueError: no image at all in the inputs.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    paths = expand_image_inputs(inputs)
    if not paths:
        raise ValueError(f"no images in {', '.join(map(str, inputs))}")
    detections: list[BoardDetection] = []
    skipped: dict[str, str] = {}
    names: set[str] = set()
    for path in paths:
        name = path.name if path.name not in names else str(path)
        names.add(name)
        try:
            image = read_image(path)
        except (ImageReadError, OSError) as err:
            skipped[name] = f"unreadable: {err}"
            logger.warning(f"calibration: skipping {path}: unreadable ({err})")
            continue
        found = detect_board(image, board, name=name, refine=refine)
        if found is None:
            skipped[name] = f"no complete {board.describe()} found"
            logger.warning(f"calibration: skipping {path}: no complete {board.describe()} found")
            continue
        found.path = path
        detections.append(found)
    if detections:  # one camera: keep the most common image size (the first one on a tie)
        sizes = [d.image_size for d in detections]
        size = max(dict.fromkeys(sizes), key=sizes.count)
        for det in [d for d in detections if d.image_size != size]:
            skipped[det.name] = (f"image size {det.image_size[0]}x{det.image_size[1]} differs from the "
                                 f"{size[0]}x{size[1]} of the other views")
            logger.warning(f"calibration: skipping {det.path}: {skipped[det.name]}")
        detections = [d for d in detections if d.image_size == size]
    return detections, skipped
