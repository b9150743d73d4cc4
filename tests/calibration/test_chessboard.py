"""Board geometry and detection: rendered boards with known corners, board-less images, bad input."""

from __future__ import annotations

import logging

import cv2
import numpy as np
import pytest

from photogram.calibration.chessboard import Board, detect_board, detect_boards, expand_image_inputs, subpixel_window
from photogram.calibration.synthetic import projected_corners


def test_board_parse_and_object_points() -> None:
    board = Board.parse("9x6", 0.025)
    assert board.pattern_size == (9, 6) and board.num_points == 54
    obj = board.object_points()
    assert obj.shape == (54, 3) and np.all(obj[:, 2] == 0)
    # row by row, x along a row, spacing 0.025
    np.testing.assert_allclose(obj[1] - obj[0], [0.025, 0, 0])
    np.testing.assert_allclose(obj[9] - obj[0], [0, 0.025, 0])
    # asymmetric circle grid: odd rows shifted by one spacing (OpenCV's layout)
    acirc = Board.parse("4x11", 0.02, kind="acircles").object_points()
    np.testing.assert_allclose(acirc[4], [0.02, 0.02, 0.0])
    np.testing.assert_allclose(acirc[1] - acirc[0], [0.04, 0.0, 0.0])


@pytest.mark.parametrize("pattern", ["9", "9x", "axb", "1x6", ""])
def test_board_parse_rejects_bad_patterns(pattern: str) -> None:
    with pytest.raises(ValueError, match="pattern"):
        Board.parse(pattern)


def test_board_rejects_bad_square_and_kind() -> None:
    with pytest.raises(ValueError, match="square size"):
        Board("chessboard", 9, 6, 0.0)
    with pytest.raises(ValueError, match="unknown board kind"):
        Board("charuco", 9, 6, 1.0)


def test_detection_matches_the_true_corners(rendered_views) -> None:
    """Detected sub-pixel corners of rendered views lie within 0.5 px (median 0.1 px) of the projected truth (photogram
    pixel convention on both sides: the ±0.5 shift is applied once)."""
    errors = []
    for det, pose in zip(rendered_views.detections, rendered_views.poses, strict=True):
        truth = projected_corners(rendered_views.board, rendered_views.camera, pose)
        errors.append(np.linalg.norm(det.corners - truth, axis=1))
        assert det.method == "classic" and det.subpixel_half_window is not None
    errors = np.concatenate(errors)
    assert np.median(errors) < 0.1 and errors.max() < 0.5


def test_subpixel_refinement_improves_on_the_detector(rendered_views) -> None:
    det = rendered_views.detections[0]
    raw = detect_board(rendered_views.images[0], rendered_views.board, refine=False)
    truth = projected_corners(rendered_views.board, rendered_views.camera, rendered_views.poses[0])
    assert np.mean(np.linalg.norm(det.corners - truth, axis=1)) < np.mean(np.linalg.norm(raw.corners - truth, axis=1))


def test_subpixel_window_stays_inside_the_grid_spacing() -> None:
    board = Board.parse("9x6")
    grid = np.stack(np.meshgrid(np.arange(9) * 12.0, np.arange(6) * 12.0), axis=-1).reshape(-1, 2)
    assert subpixel_window(grid, board) == 4  # 0.4 x 12 px
    assert subpixel_window(grid * 10, board) == 11  # capped as OpenCV's sample
    assert subpixel_window(grid / 10, board) == 2


def test_no_board_gives_none_and_bad_images_raise() -> None:
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 255, size=(480, 640), dtype=np.uint8)
    board = Board.parse("9x6")
    assert detect_board(noise, board) is None
    assert detect_board(np.zeros((480, 640, 3), np.uint8), board) is None
    with pytest.raises(ValueError, match="image"):
        detect_board(np.zeros((4, 4, 4, 4)), board)


def test_detect_boards_skips_images_without_a_board_with_a_warning(rendered_views, tmp_path, caplog) -> None:
    for k in range(3):
        cv2.imwrite(str(tmp_path / f"view{k}.png"), rendered_views.images[k])
    cv2.imwrite(str(tmp_path / "wall.png"), np.full((480, 640), 128, np.uint8))
    cv2.imwrite(str(tmp_path / "small.png"), cv2.resize(rendered_views.images[3], (320, 240)))
    (tmp_path / "broken.png").write_bytes(b"not a png")
    with caplog.at_level(logging.WARNING, logger="photogram.calibration"):
        detections, skipped = detect_boards(tmp_path, rendered_views.board)
    messages = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(messages) == 3 and any("wall.png: no complete chessboard" in m for m in messages)
    assert [d.name for d in detections] == ["view0.png", "view1.png", "view2.png"]
    assert set(skipped) == {"wall.png", "small.png", "broken.png"}
    assert "differs" in skipped["small.png"] and "unreadable" in skipped["broken.png"]


def test_expand_image_inputs(tmp_path) -> None:
    for name in ("a1.png", "a2.png", "b1.png"):
        cv2.imwrite(str(tmp_path / name), np.zeros((4, 4), np.uint8))
    (tmp_path / "notes.txt").write_text("x")
    assert [p.name for p in expand_image_inputs([str(tmp_path / "a*.png")])] == ["a1.png", "a2.png"]
    assert [p.name for p in expand_image_inputs([tmp_path, tmp_path / "a1.png"])] == ["a1.png", "a2.png", "b1.png"]
    with pytest.raises(FileNotFoundError, match="no such image"):
        expand_image_inputs([tmp_path / "missing.png"])
    with pytest.raises(FileNotFoundError, match="no image matches"):
        expand_image_inputs([str(tmp_path / "z*.png")])


def test_circle_grid_detection() -> None:
    """A symmetric circle grid drawn with known centres is found in order (no sub-pixel step needed)."""
    board = Board.parse("5x4", 1.0, kind="circles")
    image = np.full((480, 640), 255, np.uint8)
    centres = board.object_points()[:, :2] * 60 + [160, 120]
    for x, y in centres:
        cv2.circle(image, (int(x), int(y)), 15, 0, -1, cv2.LINE_AA)
    det = detect_board(image, board)
    assert det is not None and det.method == "circles"
    np.testing.assert_allclose(det.corners - 0.5, centres, atol=0.2)  # photogram -> OpenCV pixels


def test_asymmetric_circle_grid_detection() -> None:
    board = Board.parse("4x11", 1.0, kind="acircles")
    image = np.full((600, 800), 255, np.uint8)
    centres = board.object_points()[:, :2] * 22 + [250, 70]
    for x, y in centres:
        cv2.circle(image, (int(x), int(y)), 8, 0, -1, cv2.LINE_AA)
    det = detect_board(image, board)
    assert det is not None
    np.testing.assert_allclose(det.corners - 0.5, centres, atol=0.3)
