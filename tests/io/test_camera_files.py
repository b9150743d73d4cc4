"""Tests of photogram.io.camera_files: every supported camera-file format, on the real files of
../shared/data (skipped when absent) and on files written here, including each malformed case."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.datasets.strecha import shared_data_dir
from photogram.io.camera_files import (
    parse_colmap_camera_line,
    read_calibration_matrix,
    read_camera_file,
    read_colmap_cameras_txt,
    read_k_camera,
    read_metashape_calibration,
    read_middlebury_par,
    read_opencv_camera,
    read_strecha_camera_file,
)

DATA = shared_data_dir()
STRECHA_K = np.array([[2759.48, 0, 1520.69], [0, 2764.16, 1006.81], [0, 0, 1]])


def _data_file(*parts: str) -> Path:
    path = DATA.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"real data file {path} not present (see ../shared/data/INDEX.md)")
    return path


def _write_fs(path: Path, entries: dict) -> Path:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for key, value in entries.items():
        fs.write(key, value)
    fs.release()
    return path


# ------------------------------------------------------------------------------------- real data


def test_opencv_calibration_sample_output():
    path = _data_file("opencv-chessboard-stereo", "left_intrinsics.yml")
    camera = read_camera_file(path)
    assert (camera.model, camera.width, camera.height) == ("FULL_OPENCV", 640, 480)
    K_file = np.array([[535.91573396163199, 0, 342.28315473308373], [0, 535.91573396163199, 235.57082909788173],
                       [0, 0, 1]])
    np.testing.assert_allclose(camera.principal_point, K_file[:2, 2] + 0.5)  # OpenCV -> COLMAP pixels
    K_back, dist = camera.to_opencv()
    np.testing.assert_allclose(K_back, K_file)
    np.testing.assert_allclose(dist[:5], [-0.26637260909660682, -0.038588898922304653, 1.7831947042852964e-03,
                                          -2.8122100441115472e-04, 0.23839153080878486])


def test_opencv_stereo_intrinsics_first_and_second_camera():
    path = _data_file("opencv-chessboard-stereo", "intrinsics.yml")
    with pytest.raises(ValueError, match="no image size"):
        read_camera_file(path)
    left = read_camera_file(path, 640, 480)
    assert left.model == "OPENCV"  # D1 = (k1, k2, 0, 0, 0): k3 = 0, so the 4-term model
    np.testing.assert_allclose(left.params[:4], [534.80326845051309, 534.80326845051309,
                                                 335.68643204394891 + 0.5, 240.66183054066337 + 0.5])
    np.testing.assert_allclose(left.extra_params, [0.29589439552724328, -1.0354662043042675, 0, 0])
    right = read_opencv_camera(path, 640, 480, matrix_key="M2")
    np.testing.assert_allclose(right.principal_point, [334.55744527912015 + 0.5, 242.05324573376600 + 0.5])
    np.testing.assert_allclose(right.extra_params[:2], [-0.16916358306948096, -0.11214173641213163])


def test_opencv_files_without_a_camera():
    for name in ("calibration.yml", "stereo_calib.xml"):
        with pytest.raises(ValueError, match="no camera matrix"):
            read_camera_file(_data_file("opencv-chessboard-stereo", name))


def test_strecha_camera_and_k_txt_agree():
    camera = read_camera_file(_data_file("strecha-fountain-P11", "gt_dense_cameras", "0000.jpg.camera"))
    assert (camera.model, camera.width, camera.height) == ("PINHOLE", 3072, 2048)
    np.testing.assert_allclose(camera.calibration_matrix(), STRECHA_K)
    k_txt = _data_file("strecha-fountain-P11", "images", "K.txt")  # CRLF, no final newline
    np.testing.assert_allclose(read_calibration_matrix(k_txt), STRECHA_K)
    assert read_camera_file(k_txt, 3072, 2048) == camera
    small = read_camera_file(_data_file("strecha-fountain-P11", "gt_dense_cameras", "0000.jpg.camera"), 768, 512)
    np.testing.assert_allclose(small.calibration_matrix(), np.diag([0.25, 0.25, 1]) @ STRECHA_K)


def test_rbe549_calibration_txt():
    path = _data_file("rbe549-unity-hall", "calibration.txt")
    camera = read_camera_file(path, 800, 600)
    np.testing.assert_allclose(camera.params, [531.122155322710, 531.541737503901, 407.192550839899,
                                               313.308715048366])
    assert read_k_camera(path, 800, 600) == camera
    with pytest.raises(ValueError, match="pass width and height"):
        read_camera_file(path)


def test_leuven_k_file_with_image_names_first():
    path = _data_file("opencv-leuven-two-view", "essential_mat_data.txt")
    camera = read_camera_file(path, 751, 563)
    np.testing.assert_allclose(camera.params, [651.4462353114224, 653.7348054191838, 376.27522319223914,
                                               280.1106539526218])


def test_middlebury_temple_ring():
    path = _data_file("middlebury-templeRing-subset", "templeRing", "templeR_par.txt")
    cameras = read_middlebury_par(path)
    assert len(cameras) == 47 and next(iter(cameras)) == "templeR0001.png"
    K, R, t = cameras["templeR0013.png"]
    np.testing.assert_allclose(K, [[1520.4, 0, 302.32], [0, 1525.9, 246.87], [0, 0, 1]])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    # the centre of the documented bounding box of the object projects into every image (P = K [R | t])
    centre = (np.array([-0.023121, -0.038009, -0.091940]) + np.array([0.078626, 0.121636, -0.017395])) / 2
    for K, R, t in cameras.values():
        x = K @ (R @ centre + t)
        assert x[2] > 0 and 0 < x[0] / x[2] < 640 and 0 < x[1] / x[2] < 480
    camera = read_camera_file(path)  # the size is read from the images beside the file
    assert (camera.model, camera.width, camera.height) == ("PINHOLE", 640, 480)
    np.testing.assert_allclose(camera.params, [1520.4, 1525.9, 302.32, 246.87])


def test_metashape_thermitage_tir_calibration():
    path = _data_file("thermitage-DUNR-TIR", "Camera Calibration", "DUNR-GeoCamCal-TIR.xml")
    camera = read_camera_file(path)
    assert (camera.model, camera.width, camera.height) == ("OPENCV", 640, 512)
    np.testing.assert_allclose(camera.params[:4], [767.12843123113532, 767.12843123113532,
                                                   320 - 7.4152602539158226, 256 + 1.7547809346120151])
    # OpenCV (p1, p2) = Metashape (p2, p1)
    np.testing.assert_allclose(camera.extra_params, [-0.043157826393665291, 0.36841123977261653,
                                                     9.3220444877214486e-05, -0.00063888289217806245])
    with pytest.raises(ValueError, match="not a Metashape calibration"):
        read_camera_file(_data_file("thermitage-DUNR-TIR", "Geometric Control", "DUNR-ImgCoords-TIR.xml"))


def test_image_is_not_a_camera_file():
    with pytest.raises(ValueError, match="binary content"):
        read_camera_file(_data_file("strecha-fountain-P11", "images", "0000.jpg"))


# ------------------------------------------------------------------------------------------ COLMAP


def test_colmap_cameras_txt(tmp_path):
    path = tmp_path / "cameras.txt"
    path.write_text("# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                    "\n3 SIMPLE_RADIAL 3072 2304 2559.69 1536 1152 -0.0218531\n")
    camera = read_camera_file(path)
    assert (camera.model, camera.width, camera.height, camera.camera_id) == ("SIMPLE_RADIAL", 3072, 2304, 3)
    np.testing.assert_allclose(camera.params, [2559.69, 1536, 1152, -0.0218531])  # COLMAP pixels, unchanged
    half = read_camera_file(path, 1536, 1152)
    np.testing.assert_allclose(half.params, [2559.69 / 2, 768, 576, -0.0218531])


def test_colmap_line_round_trip_every_model():
    for model, params in [("SIMPLE_PINHOLE", [500, 320, 240]), ("PINHOLE", [500, 510, 320, 240]),
                          ("RADIAL", [500, 320, 240, 0.1, -0.01]),
                          ("OPENCV", [500, 510, 320, 240, 0.1, -0.01, 0.001, -0.002]),
                          ("OPENCV_FISHEYE", [500, 510, 320, 240, 0.1, -0.01, 0.001, -0.002]),
                          ("FULL_OPENCV", [500, 510, 320, 240, 0.1, -0.01, 0.001, -0.002, 0.01, 0.02, 0.03, 0.04])]:
        line = f"7 {model} 640 480 " + " ".join(repr(float(p)) for p in params)
        camera = parse_colmap_camera_line(line)
        assert camera == Camera(model, 640, 480, params, camera_id=7)


def test_colmap_several_cameras(tmp_path):
    path = tmp_path / "cameras.txt"
    path.write_text("1 PINHOLE 640 480 500 500 320 240\n2 SIMPLE_PINHOLE 800 600 700 400 300\n")
    assert sorted(read_colmap_cameras_txt(path)) == [1, 2]
    with pytest.raises(ValueError, match="choose one with camera_id"):
        read_camera_file(path)
    assert read_camera_file(path, camera_id=2).model == "SIMPLE_PINHOLE"
    with pytest.raises(ValueError, match="no camera with id 5"):
        read_camera_file(path, camera_id=5)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("1 PINHOLE 640 480 500 500 320\n", r":1: camera model PINHOLE takes 4 parameters"),
        ("# c\n1 FANCY_MODEL 640 480 500 500 320 240\n", r":2: unknown camera model"),
        ("1 PINHOLE 640 480 500 abc 320 240\n", r":1: PINHOLE parameters: 'abc' is not a number"),
        ("1 PINHOLE 640.5 480 500 500 320 240\n", r":1: CAMERA_ID, WIDTH and HEIGHT must be integers"),
        ("1 PINHOLE 0 480 500 500 320 240\n", r":1: camera width must be a positive integer"),
        ("1 PINHOLE 640 480 500 nan 320 240\n", r":1: PINHOLE parameters: values must be finite"),
        ("1 PINHOLE 640 480 500 500 320 240\n1 PINHOLE 640 480 500 500 320 240\n", r":2: camera id 1 appears twice"),
    ],
)
def test_colmap_malformed(tmp_path, content, message):
    path = tmp_path / "cameras.txt"
    path.write_text(content)
    with pytest.raises(ValueError, match=message) as info:
        read_camera_file(path)
    assert str(path) in str(info.value)


# ------------------------------------------------------------------------------------------ OpenCV


@pytest.mark.parametrize("suffix", [".yml", ".xml"])
@pytest.mark.parametrize(
    ("model", "params"),
    [
        ("PINHOLE", [500, 505, 320.5, 240.5]),
        ("OPENCV", [500, 505, 320.5, 240.5, 0.1, -0.02, 0.001, -0.002]),
        ("FULL_OPENCV", [500, 505, 320.5, 240.5, 0.1, -0.02, 0.001, -0.002, 0.01, 0.002, 0.003, 0.004]),
    ],
)
def test_opencv_round_trip(tmp_path, suffix, model, params):
    camera = Camera(model, 640, 480, params)
    K, dist = camera.to_opencv()
    path = _write_fs(tmp_path / f"calib{suffix}", {"image_width": 640, "image_height": 480, "camera_matrix": K,
                                                 "distortion_coefficients": dist.reshape(-1, 1)})
    back = read_camera_file(path)
    assert back.model == model
    np.testing.assert_allclose(back.params, camera.params, rtol=1e-12, atol=1e-12)


def test_opencv_fisheye_needs_the_model(tmp_path):
    camera = Camera("OPENCV_FISHEYE", 640, 480, [300, 300, 320, 240, 0.1, 0.01, -0.001, 0.0005])
    K, D = camera.to_opencv()
    path = _write_fs(tmp_path / "fisheye.yml", {"K": K, "D": D, "image_width": 640, "image_height": 480})
    assert read_camera_file(path).model == "OPENCV"  # 4 coefficients: indistinguishable without a hint
    back = read_camera_file(path, model="OPENCV_FISHEYE")
    np.testing.assert_allclose(back.params, camera.params)


def test_opencv_tutorial_key_names_and_image_size_key(tmp_path):
    K = np.array([[600.0, 0, 399.5], [0, 600.0, 299.5], [0, 0, 1]])
    tut = _write_fs(tmp_path / "out_camera_data.xml", {"image_Width": 800, "image_Height": 600, "Camera_Matrix": K,
                                                      "Distortion_Coefficients": np.zeros((5, 1))})
    camera = read_camera_file(tut)
    assert (camera.model, camera.width, camera.height) == ("PINHOLE", 800, 600)  # all-zero distortion
    np.testing.assert_allclose(camera.principal_point, [400.0, 300.0])
    sized = _write_fs(tmp_path / "sized.yaml", {"cameraMatrix": K, "distCoeffs": np.zeros(4),
                                                "imageSize": np.array([[800, 600]], dtype=np.float64)})
    assert (read_camera_file(sized).width, read_camera_file(sized).height) == (800, 600)
    no_size = _write_fs(tmp_path / "nosize.yml", {"camera_matrix": K})
    with pytest.raises(ValueError, match="no image size"):
        read_camera_file(no_size)
    assert read_camera_file(no_size, 800, 600).width == 800


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("%YAML:1.0\nfoo: [1, 2\n", "not a valid OpenCV FileStorage file"),
        ("%YAML:1.0\nimage_width: 640\nimage_height: 480\nfocal: 3\n", r"no camera matrix .*'focal'"),
        ("%YAML:1.0\ncamera_matrix: [1, 0, 2, 0, 1, 3]\nimage_width: 640\nimage_height: 480\n",
         "'camera_matrix' must be a 3x3 matrix, got 6 values"),
        ("%YAML:1.0\ncamera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\nimage_width: 640.5\nimage_height: 480\n",
         "image size must be positive integers"),
        ("%YAML:1.0\ncamera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndist: [0.1, 0.2, 0.3]\n"
         "image_width: 640\nimage_height: 480\n", "0, 4, 5, 8, 12 or 14 coefficients"),
        ("%YAML:1.0\ncamera_matrix: [500, 3, 320, 0, 500, 240, 0, 0, 1]\nimage_width: 640\nimage_height: 480\n",
         "skew"),
        ("%YAML:1.0\ncamera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\nimage_width: 640\nimage_height: abc\n",
         "must be numbers"),
    ],
)
def test_opencv_malformed(tmp_path, content, message):
    path = tmp_path / "bad.yml"
    path.write_text(content)
    with pytest.raises(ValueError, match=message) as info:
        read_camera_file(path)
    assert str(path) in str(info.value)


def test_opencv_thin_prism_terms_are_refused(tmp_path):
    dist = np.zeros(12)
    dist[8] = 0.01  # s1
    path = _write_fs(tmp_path / "prism.yml", {"camera_matrix": np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]),
                                              "distortion_coefficients": dist, "image_width": 640,
                                              "image_height": 480})
    with pytest.raises(ValueError, match="cannot represent") as info:
        read_camera_file(path)
    assert str(path) in str(info.value)


def test_unknown_key_and_xml(tmp_path):
    path = _write_fs(tmp_path / "c.yml", {"camera_matrix": np.eye(3) * 500})
    with pytest.raises(ValueError, match="no key 'M9'"):
        read_opencv_camera(path, 10, 10, matrix_key="M9")
    other = tmp_path / "other.xml"
    other.write_text('<?xml version="1.0"?>\n<scene><camera/></scene>\n')
    with pytest.raises(ValueError, match="neither an OpenCV FileStorage"):
        read_camera_file(other)


# --------------------------------------------------------------------------------------- Metashape


def _metashape_xml(path: Path, **fields) -> Path:
    body = "".join(f"  <{k}>{v}</{k}>\n" for k, v in fields.items())
    path.write_text(f'<?xml version="1.0" encoding="UTF-8"?>\n<calibration>\n{body}</calibration>\n')
    return path


def test_metashape_distortion_matches_its_formula(tmp_path):
    ms = {"f": 1000.0, "cx": 12.5, "cy": -7.25, "b1": 3.0, "k1": -0.1, "k2": 0.05, "k3": 0.01,
          "p1": 0.002, "p2": -0.001}
    path = _metashape_xml(tmp_path / "cal.xml", projection="frame", width=1200, height=800, **ms)
    camera = read_metashape_calibration(path)
    assert camera.model == "FULL_OPENCV"
    xyz = np.array([[0.1, -0.2, 1.0], [-0.3, 0.25, 1.5], [0.0, 0.0, 2.0], [0.35, 0.3, 1.0]])
    x, y = xyz[:, 0] / xyz[:, 2], xyz[:, 1] / xyz[:, 2]
    r2 = x**2 + y**2
    radial = 1 + ms["k1"] * r2 + ms["k2"] * r2**2 + ms["k3"] * r2**3
    xd = x * radial + ms["p1"] * (r2 + 2 * x**2) + 2 * ms["p2"] * x * y  # Metashape manual, frame camera
    yd = y * radial + ms["p2"] * (r2 + 2 * y**2) + 2 * ms["p1"] * x * y
    u = 1200 / 2 + ms["cx"] + xd * (ms["f"] + ms["b1"])
    v = 800 / 2 + ms["cy"] + yd * ms["f"]
    np.testing.assert_allclose(camera.project(xyz), np.column_stack([u, v]), atol=1e-9)


def test_metashape_simple_and_resolution_element(tmp_path):
    path = tmp_path / "r.xml"
    path.write_text('<calibration type="frame" class="adjusted"><resolution width="640" height="512"/>'
                    "<f>773.7</f></calibration>")
    camera = read_camera_file(path)
    assert (camera.model, camera.width, camera.height) == ("PINHOLE", 640, 512)
    np.testing.assert_allclose(camera.params, [773.7, 773.7, 320, 256])


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"projection": "fisheye", "width": 640, "height": 480, "f": 500}, "projection 'fisheye' is not supported"),
        ({"width": 640, "height": 480}, "<f> is missing"),
        ({"width": 640, "height": 480, "f": "abc"}, "<f> must be a number"),
        ({"width": 640, "height": 480, "f": 500, "b2": 0.5}, r"no photogram camera model equivalent.*b2"),
        ({"width": 640, "height": 480, "f": 500, "k4": 0.01}, r"equivalent.*k4"),
        ({"width": 640, "height": 480, "f": -5}, "must be positive"),
        ({"height": 480, "f": 500}, "<width> is missing"),
    ],
)
def test_metashape_malformed(tmp_path, fields, message):
    path = _metashape_xml(tmp_path / "bad.xml", **fields)
    with pytest.raises(ValueError, match=message) as info:
        read_camera_file(path)
    assert str(path) in str(info.value)


def test_metashape_invalid_xml(tmp_path):
    path = tmp_path / "broken.xml"
    path.write_text("<calibration><f>500</f>")
    with pytest.raises(ValueError, match="invalid XML"):
        read_camera_file(path)


# ------------------------------------------------------------------------------------------- K file


def test_k_file_variants(tmp_path):
    variants = {
        "spaces.txt": "2759.48 0 1520.69\n0 2764.16 1006.81\n0 0 1\n",
        "crlf_comment.txt": "# K of the fountain\r\n2759.48\t0\t1520.69\r\n0 2764.16 1006.81\r\n\r\n0 0 1",
        "commas.txt": "[[2759.48, 0, 1520.69],\n [0, 2764.16, 1006.81],\n [0, 0, 1]]\n",
        "one_line.txt": "2759.48 0 1520.69 0 2764.16 1006.81 0 0 1\n",
    }
    for name, text in variants.items():
        path = tmp_path / name
        path.write_text(text)
        np.testing.assert_allclose(read_calibration_matrix(path), STRECHA_K, err_msg=name)
        np.testing.assert_allclose(read_camera_file(path, 3072, 2048).calibration_matrix(), STRECHA_K)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1 0 2\n0 1\n0 0 1\n", r":2: row 2 of K must have 3 numbers, got 2"),
        ("1 0 2\n0 x 3\n0 0 1\n", r":2: row 2 of K: 'x' is not a number"),
        ("1 0 2\n0 1 3\n0 0 1\n0 0 1\n", r":4: a K file holds 3 rows of 3 numbers, found 4"),
        ("1 0 2\n0 1 3\n", "a K file holds 3 rows of 3 numbers, found 2"),
        ("500 2 320\n0 500 240\n0 0 1\n", "skew"),
        ("-500 0 320\n0 500 240\n0 0 1\n", "focal lengths must be positive"),
        ("500 0 320\n0 500 240\n0 0 0\n", r"K\[2, 2\] != 0"),
    ],
)
def test_k_file_malformed(tmp_path, text, message):
    path = tmp_path / "K.txt"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        read_camera_file(path, 640, 480)
    assert str(path) in str(info.value)


def test_k_file_single_focal_model(tmp_path):
    path = tmp_path / "K.txt"
    path.write_text("500 0 320\n0 500 240\n0 0 1\n")
    assert read_k_camera(path, 640, 480, model="SIMPLE_PINHOLE").model == "SIMPLE_PINHOLE"
    path.write_text("500 0 320\n0 510 240\n0 0 1\n")
    with pytest.raises(ValueError, match=str(path)):
        read_k_camera(path, 640, 480, model="SIMPLE_PINHOLE")


# ----------------------------------------------------------------------------------------- Strecha


def _strecha_text(radial="0 0 0", size="3072 2048") -> str:
    return ("2759.48 0 1520.69\n0 2764.16 1006.81\n0 0 1\n" + radial + "\n"
            "0.450927 -0.0945642 -0.887537\n-0.892535 -0.0401974 -0.449183\n0.00679989 0.994707 -0.102528\n"
            "-7.28137 -7.57667 0.204446\n" + size + "\n")


def test_strecha_written(tmp_path):
    path = tmp_path / "0000.jpg.camera"
    path.write_text(_strecha_text())
    np.testing.assert_allclose(read_camera_file(path).calibration_matrix(), STRECHA_K)
    plain = tmp_path / "strecha.txt"  # 26 numbers without the .camera extension
    plain.write_text(_strecha_text())
    assert read_camera_file(plain) == read_strecha_camera_file(path)


def test_strecha_malformed(tmp_path):
    path = tmp_path / "a.camera"
    path.write_text(_strecha_text(size="3072"))
    with pytest.raises(ValueError, match="26 numbers, found 25"):
        read_camera_file(path)
    path.write_text(_strecha_text(radial="0.1 0 0"))
    with pytest.raises(ValueError, match="non-zero Strecha radial terms"):
        read_camera_file(path)
    path.write_text(_strecha_text().replace("0.450927", "zero"))
    with pytest.raises(ValueError, match="non-numeric"):
        read_camera_file(path)


# -------------------------------------------------------------------------------------- Middlebury

_PAR_LINE = ("{name} 1520.4 0 302.32 0 1525.9 246.87 0 0 1 "
             "1 0 0 0 -1 0 0 0 -1 0.01 0.02 0.5\n")


def test_middlebury_written(tmp_path):
    path = tmp_path / "temple_par.txt"
    path.write_text("2\n" + _PAR_LINE.format(name="a.png") + _PAR_LINE.format(name="b.png"))
    cameras = read_middlebury_par(path)
    assert list(cameras) == ["a.png", "b.png"]
    _, R, t = cameras["b.png"]
    np.testing.assert_allclose(R, np.diag([1.0, -1.0, -1.0]))
    np.testing.assert_allclose(t, [0.01, 0.02, 0.5])
    with pytest.raises(ValueError, match="none of its images is beside it"):
        read_camera_file(path)
    assert read_camera_file(path, 640, 480).params.tolist() == [1520.4, 1525.9, 302.32, 246.87]
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((480, 640), np.uint8))
    assert (read_camera_file(path).width, read_camera_file(path).height) == (640, 480)
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((48, 64), np.uint8))  # a K for 640x480 on 64x48 images
    with pytest.raises(ValueError, match=r"principal point \(302.32, 246.87\) lies outside the 64x48 images"):
        read_camera_file(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("two\n" + _PAR_LINE.format(name="a.png"), r":1: the first line .* number of images"),
        ("1\n" + _PAR_LINE.format(name="a.png").replace(" 0.5\n", "\n"), r":2: expected .* \(22 fields\), got 21"),
        ("1\n" + _PAR_LINE.format(name="a.png").replace("1525.9", "1525,9"), r":2: camera of a.png: '1525,9'"),
        ("1\n" + _PAR_LINE.format(name="a.png").replace("1 0 0 0 -1", "2 0 0 0 -1"), r":2: the rotation of a.png"),
        ("1\n" + _PAR_LINE.format(name="a.png").replace("0 0 -1 0.01", "0 0 1 0.01"), r":2: the rotation of a.png"),
        ("3\n" + _PAR_LINE.format(name="a.png") + _PAR_LINE.format(name="b.png"),
         r":1: .* announces 3 images but holds 2"),
        ("2\n" + _PAR_LINE.format(name="a.png") + _PAR_LINE.format(name="a.png"), r":3: image a.png appears twice"),
    ],
)
def test_middlebury_malformed(tmp_path, text, message):
    path = tmp_path / "x_par.txt"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        read_middlebury_par(path)
    assert str(path) in str(info.value)


def test_middlebury_different_k_needs_the_per_image_reader(tmp_path):
    path = tmp_path / "x_par.txt"
    path.write_text("2\n" + _PAR_LINE.format(name="a.png") + _PAR_LINE.format(name="b.png").replace("1520.4", "1500"))
    with pytest.raises(ValueError, match="different K"):
        read_camera_file(path, 640, 480)


# --------------------------------------------------------------------------------- general errors


def test_general_errors(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("  \n")
    with pytest.raises(ValueError, match="empty file"):
        read_camera_file(empty)
    comments = tmp_path / "comments.txt"
    comments.write_text("# nothing\n# here\n")
    with pytest.raises(ValueError, match="only comments"):
        read_camera_file(comments)
    words = tmp_path / "words.txt"
    words.write_text("focal length is 500\nprincipal point 320 240\nimage 640 480\nand more\n")
    with pytest.raises(ValueError, match=r":1: unrecognised camera file"):
        read_camera_file(words)
    with pytest.raises(FileNotFoundError):
        read_camera_file(tmp_path / "missing.txt")
    k = tmp_path / "K.txt"
    k.write_text("500 0 320\n0 500 240\n0 0 1\n")
    with pytest.raises(ValueError, match="both width and height"):
        read_camera_file(k, width=640)


def test_size_that_does_not_fit(tmp_path):
    path = tmp_path / "cameras.txt"
    path.write_text("1 PINHOLE 640 480 500 500 320 240\n")
    assert read_camera_file(path, 320, 240).params.tolist() == [250, 250, 160, 120]
    assert read_camera_file(path, 641, 481).width == 641  # within rounding of one uniform scale
    with pytest.raises(ValueError, match="different aspect ratio"):
        read_camera_file(path, 480, 640)


# ------------------------------------------------------------------------------- image size checks

_K_3072 = "2759.48 0 1520.69\n0 2764.16 1006.81\n0 0 1\n"  # the fountain K, for 3072x2048 images


def test_k_for_another_resolution_is_refused_with_the_size_it_is_for(tmp_path):
    path = tmp_path / "K.txt"
    path.write_text(_K_3072)
    with pytest.raises(ValueError) as info:
        read_camera_file(path, 384, 256)  # the fountain images reduced 8 times
    message = str(info.value)
    assert message.startswith(f"{path}: principal point (1520.69, 1006.81) lies outside the 384x256 images")
    assert "this K is for images of about 3041x2014 px" in message
    assert "about 0.1267" in message and "COLMAP cameras.txt line" in message  # same aspect: the scale, a fix
    with pytest.raises(ValueError, match=r"about 3041x2014 px, of another aspect ratio \(1.51, the images' is 1"):
        read_camera_file(path, 300, 300)
    with pytest.raises(ValueError, match=r"lies outside the 384x256 images; this K is for images of about"):
        read_k_camera(path, 384, 256)
    path.write_text("500 0 -20\n0 500 240\n0 0 1\n")
    with pytest.raises(ValueError, match=r"\(-20, 240\) lies outside the 640x480 images; this K cannot be"):
        read_camera_file(path, 640, 480)


def test_principal_point_off_centre_or_on_the_border_is_accepted(tmp_path, recwarn):
    path = tmp_path / "K.txt"
    for cx, cy in [(330.0, 250.0), (0.0, 240.0), (640.0, 480.0)]:
        path.write_text(f"500 0 {cx}\n0 500 {cy}\n0 0 1\n")
        np.testing.assert_allclose(read_camera_file(path, 640, 480).principal_point, [cx, cy])
    path.write_text("500 0 330\n0 500 250\n0 0 1\n")
    recwarn.clear()
    read_camera_file(path, 640, 480)
    assert not recwarn.list  # near the centre: no warning
    path.write_text(_K_3072)  # the reverse mistake: a K for 3072 px on 6144 px images; inside, but far off
    with pytest.warns(UserWarning, match=r"far from the centre of the 6144x4096 images; .* about 3041x2014 px"):
        camera = read_camera_file(path, 6144, 4096)
    assert camera.width == 6144


def test_sized_files_whose_principal_point_is_outside_their_own_size(tmp_path):
    colmap = tmp_path / "cameras.txt"
    colmap.write_text("1 PINHOLE 384 256 345 345 1520.69 1006.81\n")
    with pytest.raises(ValueError, match=r"cameras.txt: principal point \(1520.69, 1006.81\) lies outside the "
                                         r"384x256 images the file states"):
        read_camera_file(colmap, 384, 256)
    with pytest.raises(ValueError, match="lies outside the 384x256 images the file states"):
        read_camera_file(colmap)  # without a size from the images too
    strecha = tmp_path / "a.camera"
    strecha.write_text(_strecha_text(size="384 256"))
    with pytest.raises(ValueError, match=r"a.camera: principal point .* outside the 384x256 images the file"):
        read_camera_file(strecha)
    metashape = _metashape_xml(tmp_path / "cal.xml", width=640, height=480, f=500, cx=330, cy=0)
    with pytest.raises(ValueError, match=r"cal.xml: principal point \(650, 240\) lies outside the 640x480"):
        read_camera_file(metashape, 640, 480)
    K = np.array([[2759.48, 0, 1520.19], [0, 2764.16, 1006.31], [0, 0, 1]])  # OpenCV pixels (-0.5)
    sized = _write_fs(tmp_path / "sized.yml", {"camera_matrix": K, "image_width": 384, "image_height": 256})
    with pytest.raises(ValueError, match=r"sized.yml: principal point \(1520.69, 1006.81\) lies outside the "
                                         "384x256 images the file states"):
        read_camera_file(sized, 384, 256)
    no_size = _write_fs(tmp_path / "nosize.yml", {"camera_matrix": K})
    with pytest.raises(ValueError, match=r"nosize.yml: .* outside the 384x256 images; this K is for images of"):
        read_camera_file(no_size, 384, 256)
    right = _write_fs(tmp_path / "right.yml", {"camera_matrix": K, "image_width": 3072, "image_height": 2048})
    np.testing.assert_allclose(read_camera_file(right, 384, 256).params,
                               np.array([2759.48, 2764.16, 1520.69, 1006.81]) / 8)


def test_colmap_line_for_another_resolution_is_rescaled_or_refused(tmp_path):
    path = tmp_path / "cameras.txt"
    path.write_text("1 PINHOLE 3072 2048 2759.48 2764.16 1520.69 1006.81\n")
    camera = read_camera_file(path, 384, 256)
    assert (camera.width, camera.height) == (384, 256)
    np.testing.assert_allclose(camera.params, np.array([2759.48, 2764.16, 1520.69, 1006.81]) / 8)
    with pytest.raises(ValueError, match=r"cameras.txt: the camera is calibrated for 3072x2048 images, which "
                                         r"cannot be rescaled uniformly to the 384x288 images"):
        read_camera_file(path, 384, 288)
