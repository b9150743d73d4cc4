"""The course matching format: parsing, line-level errors, keypoints/matches and the workspace import."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from photogram.io.given_matches import (
    import_given_matches,
    read_given_matches,
    read_matching_file,
    verify_given_matches,
)
from photogram.io.workspace import Workspace

K_TEXT = "100 0 40\n0 100 30\n0 0 1\n"


@pytest.fixture()
def small_folder(tmp_path):
    """Three 80x60 images, K, and two matching files: a track 1-2-3, a pair 1-2, a pair 2-3."""
    for k in (1, 2, 3):
        cv2.imwrite(str(tmp_path / f"{k}.png"), np.zeros((60, 80, 3), np.uint8))
    (tmp_path / "calibration.txt").write_text(K_TEXT)
    (tmp_path / "matching1.txt").write_text(
        "nFeatures: 5\n"
        "3 255 0 0 10.5 20.25 2 11.5 21.0 3 12.0 22.0 \n"
        "2 0 255 0 30 40 2 31 41\n")
    (tmp_path / "matching2.txt").write_text(
        "nFeatures: 4\n"
        "2 255 0 0 11.5 21.0 3 12.0 22.0\n"   # the same track seen from image 2
        "2 0 0 255 50 50 3 51 52\n")
    return tmp_path


def test_read_matching_file(small_folder) -> None:
    mf = read_matching_file(small_folder / "matching1.txt")
    assert mf.image_id == 1 and mf.num_features == 5 and mf.num_lines == 2
    np.testing.assert_array_equal(mf.line_numbers, [2, 3])
    np.testing.assert_allclose(mf.points, [[10.5, 20.25], [30, 40]])
    np.testing.assert_array_equal(mf.colors, [[255, 0, 0], [0, 255, 0]])
    np.testing.assert_array_equal(mf.match_feature, [0, 0, 1])
    np.testing.assert_array_equal(mf.match_image, [2, 3, 2])
    np.testing.assert_allclose(mf.match_points, [[11.5, 21], [12, 22], [31, 41]])


def test_read_given_matches_builds_keypoints_and_track_matches(small_folder) -> None:
    g = read_given_matches(small_folder)
    assert g.image_names == {1: "1.png", 2: "2.png", 3: "3.png"} and g.image_sizes[1] == (80, 60)
    assert g.camera.model == "PINHOLE" and g.camera.params.tolist() == [100, 100, 40, 30]
    # distinct (u, v) per image: the track's point of image 2 appears in both files once
    np.testing.assert_allclose(g.keypoints[2], [[11.5, 21.0], [31, 41], [50, 50]])
    np.testing.assert_allclose(g.keypoints[3], [[12, 22], [51, 52]])
    kp = {k: {tuple(p): i for i, p in enumerate(v)} for k, v in g.keypoints.items()}

    def pair(i, pi, j, pj):
        return [kp[i][pi], kp[j][pj]]

    assert sorted(g.matches[(1, 2)].tolist()) == sorted([pair(1, (10.5, 20.25), 2, (11.5, 21.0)),
                                                         pair(1, (30, 40), 2, (31, 41))])
    assert g.matches[(1, 3)].tolist() == [pair(1, (10.5, 20.25), 3, (12, 22))]
    # the 2-3 match of the track (from both files, once) and the 2-3 pair of matching2
    assert sorted(g.matches[(2, 3)].tolist()) == sorted([pair(2, (11.5, 21.0), 3, (12, 22)),
                                                         pair(2, (50, 50), 3, (51, 52))])
    np.testing.assert_array_equal(g.colors[3][kp[3][(51, 52)]], [0, 0, 255])
    assert g.num_matches == 5


@pytest.mark.parametrize("line, message", [
    ("3 255 0 0 10 20 2 11 21", r"n = 3 needs 6 \+ 3·\(n−1\) = 12 fields"),
    ("x 255 0 0 10 20 2 11 21", "the number of images n .* must be an integer"),
    ("0 255 0 0 10 20", "the number of images n must be at least 1, got 0"),
    ("2 256 0 0 10 20 2 11 21", "colour must be integers in 0..255"),
    ("2 1.5 0 0 10 20 2 11 21", "R must be an integer"),
    ("2 255 0 0 10 nan 2 11 21", "v must be finite"),
    ("2 255 0 0 10 abc 2 11 21", "v 'abc' is not a number"),
    ("2 255 0 0 10 20 1 11 21", "image id 1 is this file's own image"),
    ("3 255 0 0 10 20 2 11 21 2 12 22", "image id 2 appears twice"),
    ("2 255 0 0 10 20 9 11 21", r"image id 9 outside 1..3"),
    ("2 255 0 0 10 20 2 81 21", r"point \(81.0, 21.0\) in image 2 lies outside the 80x60 image"),
    ("2 255 0 0 10 20 2.0 11 21", "image id of match 1 must be an integer"),
])
def test_malformed_lines_are_rejected_with_file_and_line(small_folder, line, message) -> None:
    path = small_folder / "matching1.txt"
    path.write_text("nFeatures: 9\n2 0 255 0 30 40 2 31 41\n\n" + line + "\n2 0 255 0 30 40 3 31 41\n")
    with pytest.raises(ValueError, match=f"{path}:4: {message}"):
        read_given_matches(small_folder)


def test_header_checks(small_folder) -> None:
    path = small_folder / "matching1.txt"
    path.write_text("nFeatures: many\n2 0 255 0 30 40 2 31 41\n")
    with pytest.raises(ValueError, match=f"{path}:1: nFeatures must be an integer"):
        read_matching_file(path)
    path.write_text("nFeatures: 1\n2 0 255 0 30 40 2 31 41\n2 0 255 0 31 40 2 32 41\n")
    with pytest.raises(ValueError, match=f"{path}:3: the header announces nFeatures: 1 but the file has 2"):
        read_matching_file(path)
    path.write_text("2 0 255 0 30 40 2 31 41\n")  # no header: accepted
    assert read_matching_file(path).num_features is None
    with pytest.raises(ValueError, match="cannot tell the image id"):
        read_matching_file(small_folder / "calibration.txt")


def test_missing_files_are_named(small_folder) -> None:
    (small_folder / "2.png").unlink()
    with pytest.raises(FileNotFoundError, match=r"refer to image 2, but there is no 2\.png"):
        read_given_matches(small_folder)
    (small_folder / "3.png").unlink()
    with pytest.raises(ValueError, match=r"matching1.txt:2: image id 2 outside 1..1"):
        read_given_matches(small_folder)
    for k in (2, 3):
        cv2.imwrite(str(small_folder / f"{k}.png"), np.zeros((60, 80, 3), np.uint8))
    (small_folder / "calibration.txt").unlink()
    with pytest.raises(FileNotFoundError, match=r"calibration\.txt"):
        read_given_matches(small_folder)
    with pytest.raises(FileNotFoundError, match=r"no matching<i>\.txt"):
        read_given_matches(small_folder / "..")


def test_import_into_the_workspace_is_resumable(small_folder, tmp_path) -> None:
    with Workspace(tmp_path / "ws") as ws:
        g = import_given_matches(ws, small_folder)
        db = ws.db
        assert sorted(db.image_ids()) == [1, 2, 3] and db.num_cameras() == 1
        np.testing.assert_allclose(db.read_keypoints(2)[:, :2], g.keypoints[2], atol=1e-5)
        for pair, m in g.matches.items():
            np.testing.assert_array_equal(db.read_matches(*pair), m)
        assert ws.stage_record("features")["info"]["image_dir"] == str(small_folder.resolve())
        import_given_matches(ws, small_folder)  # nothing written twice
        assert sorted(db.image_ids()) == [1, 2, 3]
        db.integrity_check()
        assert verify_given_matches(ws) == 3  # too few matches for a model, but a geometry per pair
        assert verify_given_matches(ws) == 0
    other = tmp_path / "other"
    other.mkdir()
    for k in (1, 2):
        cv2.imwrite(str(other / f"{k}.png"), np.zeros((60, 80, 3), np.uint8))
    (other / "calibration.txt").write_text(K_TEXT)
    (other / "matching1.txt").write_text("2 0 0 0 1 1 2 2 2\n")
    with Workspace(tmp_path / "ws") as ws, pytest.raises(ValueError, match="already holds 3 images"):
        import_given_matches(ws, other)
