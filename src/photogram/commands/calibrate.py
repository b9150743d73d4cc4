"""``photogram calibrate``: camera intrinsics, stereo pairs and hand–eye transforms from board views.

Three modes share the board options (``--pattern 9x6 --square 0.025 --board chessboard``):

* ``photogram calibrate IMAGES... -o camera.yaml``: one camera; writes ``camera.yaml`` (OpenCV) and
  ``camera.txt`` (COLMAP line), both readable by ``photogram reconstruct --camera``, a JSON report and
  pictures of the detected corners, the distortion field and the per-view errors;
* ``photogram calibrate --stereo LEFT RIGHT -o stereo.yaml``: a stereo pair; writes the stereo
  calibration (M1 D1 M2 D2 R T E F R1 R2 P1 P2 Q), one camera file pair per camera and the rectified
  images of a check pair;
* ``photogram calibrate --hand-eye IMAGES --poses robot.csv -o hand_eye.yaml``: the gripper-from-camera
  transform, every OpenCV method compared.

IMAGES, LEFT and RIGHT are image files, folders or glob patterns (quote them: ``"data/left*.jpg"``).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from photogram.commands._common import float_range, int_range, positive_float

__all__ = ["register"]


def register(commands) -> None:
    """Add the ``calibrate`` sub-command to the ``argparse`` sub-parsers ``commands``."""
    from photogram.calibration.hand_eye import HAND_EYE_METHODS
    from photogram.calibration.intrinsics import DISTORTION_MODELS

    p = commands.add_parser("calibrate", help="camera calibration from chessboard / circle-grid images",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("images", nargs="*", help="board images: files, folders or glob patterns")
    p.add_argument("-o", "--output", required=True,
                   help="output file (.yaml; a .txt COLMAP line, a _report.json and pictures are written beside it)")
    p.add_argument("--pattern", default="9x6", help="points per row x rows, e.g. 9x6 inner corners (default 9x6)")
    p.add_argument("--square", type=positive_float, default=1.0,
                   help="distance between neighbouring corners, in the unit of the results (e.g. 0.025 m; "
                        "default 1)")
    p.add_argument("--board", choices=("chessboard", "circles", "acircles"), default="chessboard",
                   help="target: chessboard corners, symmetric or asymmetric circle grid (default chessboard)")
    p.add_argument("--model", choices=tuple(DISTORTION_MODELS), default="k1-k2-p1-p2-k3",
                   help="lens distortion model (default k1-k2-p1-p2-k3)")
    p.add_argument("--fix-aspect-ratio", action="store_true", help="keep fx = fy")
    p.add_argument("--fix-principal-point", action="store_true", help="keep the principal point at the image centre")
    p.add_argument("--no-reject", action="store_true", help="keep every view (no bad-view rejection)")
    p.add_argument("--reject-factor", type=float_range(1, None, inclusive=False), default=3.0,
                   help="reject a view whose RMS error exceeds this times the median (and 1 px); default 3")
    p.add_argument("--min-views", type=int_range(2), default=3, help="fewer views with a board is an error (default 3)")
    p.add_argument("--no-plots", action="store_true", help="do not write the pictures")
    stereo = p.add_argument_group("stereo")
    stereo.add_argument("--stereo", nargs=2, metavar=("LEFT", "RIGHT"), help="calibrate a stereo pair")
    stereo.add_argument("--check-image", default=None,
                        help="left image whose rectified pair is written (name or index; default the first pair)")
    stereo.add_argument("--same-focal-length", action="store_true", help="one focal length for both cameras")
    stereo.add_argument("--fix-intrinsics", action="store_true",
                        help="keep each camera's own calibration, estimate only R, T")
    stereo.add_argument("--alpha", type=float_range(0, 1), default=0.0,
                        help="rectification: 0 valid pixels only .. 1 all pixels (default 0)")
    he = p.add_argument_group("hand-eye")
    he.add_argument("--hand-eye", action="store_true", help="hand-eye calibration (camera on a robot arm)")
    he.add_argument("--poses", default=None,
                    help="CSV of the robot's gripper-to-base poses: image, qw qx qy qz | rx ry rz | r11..r33, tx ty tz")
    he.add_argument("--camera", default=None, help="known intrinsics (else calibrated from the same images)")
    he.add_argument("--methods", default=",".join(HAND_EYE_METHODS),
                    help=f"comma-separated methods (default all: {','.join(HAND_EYE_METHODS)})")
    he.add_argument("--eye-to-hand", action="store_true", help="camera fixed, board on the gripper")
    p.set_defaults(func=_cmd_calibrate)


def _detect(inputs, board, label: str = ""):
    from photogram.calibration.chessboard import detect_boards

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        detections, skipped = detect_boards(inputs, board)
    for name, reason in skipped.items():
        print(f"photogram calibrate: warning: skipping {label}{name}: {reason}", file=sys.stderr)
    return detections, skipped


def _options(args):
    from photogram.calibration.intrinsics import CalibrationOptions

    return CalibrationOptions(model=args.model, fix_aspect_ratio=args.fix_aspect_ratio,
                              fix_principal_point=args.fix_principal_point, min_views=args.min_views,
                              reject_bad_views=not args.no_reject, reject_factor=args.reject_factor)


def _sibling(output: Path, suffix: str) -> Path:
    stem = output.stem if output.suffix.lower() in (".yaml", ".yml", ".txt", ".json") else output.name
    return output.with_name(stem + suffix)


def _calibration_entries(result, board) -> dict:
    import numpy as np

    return {"distortion_model": result.model, "board_kind": board.kind, "board_width": board.columns,
            "board_height": board.rows, "square_size": float(board.square_size), "flags": int(result.flags),
            "nframes": len(result.view_names), "avg_reprojection_error": float(result.rms),
            "per_view_reprojection_errors": np.asarray(result.per_view_errors, dtype=np.float64),
            "views": list(result.view_names), "rejected_views": list(result.rejected)}


def _result_json(result) -> dict:
    cam = result.camera
    return {"model": result.model, "camera_model": cam.model, "image_size": list(result.image_size),
            "params": cam.params.tolist(), "param_names": list(cam.param_names), "rms_px": result.rms,
            "K_opencv": result.K_opencv.tolist(), "dist_opencv": result.dist_opencv.tolist(),
            "per_view_errors_px": dict(zip(result.view_names, map(float, result.per_view_errors), strict=True)),
            "rejected": result.rejected, "skipped": result.skipped, "intrinsics_std": result.intrinsics_std}


def _write_camera(path_yaml: Path, camera, extra: dict, model: str) -> tuple[Path, Path]:
    from photogram.calibration.intrinsics import distortion_model
    from photogram.calibration.output import camera_file_paths, write_colmap_camera, write_opencv_yaml

    yaml_path, txt_path = camera_file_paths(path_yaml)
    write_opencv_yaml(yaml_path, camera, extra, dist_length=max(distortion_model(model).num_coeffs, 5))
    write_colmap_camera(txt_path, camera)
    return yaml_path, txt_path


def _cmd_mono(args, board) -> int:
    from photogram.calibration.intrinsics import calibrate_camera
    from photogram.io.atomic import atomic_write_json

    if not args.images:
        raise ValueError("give the board images (files, folders or glob patterns)")
    detections, skipped = _detect(args.images, board)
    result = calibrate_camera(detections, board, _options(args), skipped)
    output = Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    yaml_path, txt_path = _write_camera(output if output.suffix.lower() != ".txt" else output.with_suffix(".yaml"),
                                        result.camera, _calibration_entries(result, board), result.model)
    atomic_write_json(_sibling(output, "_report.json"), _result_json(result))
    print(f"photogram calibrate: {len(detections)} of {len(detections) + len(skipped)} images show the "
          f"{board.describe()}")
    for line in result.lines():
        print("  " + line)
    written = [yaml_path, txt_path, _sibling(output, "_report.json")]
    if not args.no_plots:
        written += _plots(detections, board, result, output)
    print("  wrote " + ", ".join(map(str, written)))
    return 0


def _plots(detections, board, result, output: Path) -> list[Path]:
    from photogram.calibration.plots import draw_corners_mosaic, draw_distortion_field, draw_view_errors

    return [draw_corners_mosaic(detections, board, result, _sibling(output, "_corners.png")),
            draw_distortion_field(result.camera, _sibling(output, "_distortion.png")),
            draw_view_errors(result, _sibling(output, "_view_errors.png"))]


def _cmd_stereo(args, board) -> int:
    import numpy as np

    from photogram.calibration.output import opencv_yaml_text
    from photogram.calibration.plots import write_png
    from photogram.calibration.stereo import StereoOptions, calibrate_stereo, rectified_pair_image, rectify_pair
    from photogram.io.atomic import atomic_write_json, atomic_write_text
    from photogram.io.images import read_image

    left, left_skipped = _detect([args.stereo[0]], board, "left ")
    right, right_skipped = _detect([args.stereo[1]], board, "right ")
    options = StereoOptions(calibration=_options(args), fix_intrinsics=args.fix_intrinsics,
                            same_focal_length=args.same_focal_length, alpha=args.alpha)
    st = calibrate_stereo(left, right, board, options, left_skipped, right_skipped)
    output = Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    stereo_yaml = output if output.suffix.lower() in (".yaml", ".yml") else _sibling(output, ".yaml")
    K1, _ = st.camera1.to_opencv()
    K2, _ = st.camera2.to_opencv()
    entries = {"image_width": st.image_size[0], "image_height": st.image_size[1], "M1": K1, "D1": st.dist1_opencv,
               "M2": K2, "D2": st.dist2_opencv, "R": st.cam2_from_cam1.rotation, "T": st.cam2_from_cam1.translation,
               "E": st.essential_matrix, "F": st.fundamental_matrix_opencv, "R1": st.R1, "R2": st.R2, "P1": st.P1,
               "P2": st.P2, "Q": st.Q, "rms": st.rms,
               "vertical_disparity_median": float(np.median(st.vertical_disparity)),
               "pairs": [f"{a} {b}" for a, b in st.pairs], "distortion_model": st.left.model,
               "pixel_convention": "opencv (top-left pixel centre at (0, 0))"}
    atomic_write_text(stereo_yaml, opencv_yaml_text(entries))
    written = [stereo_yaml]
    for tag, cam in (("_left", st.camera1), ("_right", st.camera2)):
        written += list(_write_camera(_sibling(output, tag + ".yaml"), cam, {"distortion_model": st.left.model},
                                      st.left.model))
    # the rectified check pair
    by_left = dict(st.pairs)
    check = args.check_image
    if check is None:
        pair = st.pairs[0]
    elif check.isdigit() and int(check) < len(st.pairs):
        pair = st.pairs[int(check)]
    elif Path(check).name in by_left:
        pair = (Path(check).name, by_left[Path(check).name])
    else:
        raise ValueError(f"--check-image {check!r} is not a used left image (or index); used: "
                         f"{', '.join(a for a, _ in st.pairs)}")
    paths = {d.name: d.path for d in (*left, *right)}
    rect1, rect2 = rectify_pair(st, read_image(paths[pair[0]]), read_image(paths[pair[1]]))
    written.append(write_png(_sibling(output, "_rectified_left.png"), rect1))
    written.append(write_png(_sibling(output, "_rectified_right.png"), rect2))
    written.append(write_png(_sibling(output, "_rectified_pair.png"), rectified_pair_image(rect1, rect2)))
    report = {"left": _result_json(st.left), "right": _result_json(st.right), "rms_px": st.rms,
              "camera1": {"model": st.camera1.model, "params": st.camera1.params.tolist()},
              "camera2": {"model": st.camera2.model, "params": st.camera2.params.tolist()},
              "cam2_from_cam1": {"R": st.cam2_from_cam1.rotation.tolist(), "t": st.cam2_from_cam1.translation.tolist()},
              "baseline": st.baseline, "pairs": st.pairs, "check_pair": list(pair),
              "vertical_disparity_px": {"median": float(np.median(st.vertical_disparity)),
                                        "p90": float(np.percentile(st.vertical_disparity, 90)),
                                        "max": float(st.vertical_disparity.max())}}
    atomic_write_json(_sibling(output, "_report.json"), report)
    written.append(_sibling(output, "_report.json"))
    print(f"photogram calibrate --stereo: {len(left)} left and {len(right)} right views with the {board.describe()}")
    for line in st.lines():
        print("  " + line)
    print("  wrote " + ", ".join(map(str, written)))
    return 0


def _cmd_hand_eye(args, board) -> int:
    import cv2
    import numpy as np

    from photogram.calibration.hand_eye import best_method, calibrate_hand_eye, read_robot_poses
    from photogram.calibration.intrinsics import calibrate_camera
    from photogram.calibration.output import opencv_yaml_text
    from photogram.camera.pixels import pixels_to_opencv
    from photogram.geometry.absolute_pose import refine_absolute_pose
    from photogram.geometry.rigid import Rigid3
    from photogram.io.atomic import atomic_write_json, atomic_write_text
    from photogram.io.camera_files import read_camera_file
    from photogram.robust.losses import RobustLoss

    if not args.poses:
        raise ValueError("--hand-eye needs --poses CSV (the robot's gripper-to-base pose of every image)")
    if not args.images:
        raise ValueError("--hand-eye needs the board images taken by the camera on the arm")
    robot = read_robot_poses(args.poses)
    detections, _ = _detect(args.images, board)
    if not detections:
        raise ValueError("no image shows the board")
    width, height = detections[0].image_size
    if args.camera:
        camera = read_camera_file(args.camera, width, height)
        intrinsics = None
    else:
        intrinsics = calibrate_camera(detections, board, _options(args))
        camera = intrinsics.camera
    K, dist = camera.to_opencv()
    obj = board.object_points()
    names, grippers, boards = [], [], []
    for det in detections:
        if det.name not in robot:
            print(f"photogram calibrate: warning: {det.name} has no robot pose in {args.poses}; skipped",
                  file=sys.stderr)
            continue
        ok, rvec, tvec = cv2.solvePnP(obj, pixels_to_opencv(det.corners), K, dist, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            print(f"photogram calibrate: warning: no board pose for {det.name}; skipped", file=sys.stderr)
            continue
        pose = refine_absolute_pose(Rigid3(cv2.Rodrigues(rvec)[0], tvec.ravel()), det.corners, obj, camera,
                                    loss=RobustLoss())
        names.append(det.name)
        grippers.append(robot[det.name])
        boards.append(pose)
    unused = sorted(set(robot) - {d.name for d in detections})
    if unused:
        print(f"photogram calibrate: note: {len(unused)} robot poses without a board image: {', '.join(unused[:5])}"
              + (" ..." if len(unused) > 5 else ""), file=sys.stderr)
    methods = [m.strip().lower() for m in args.methods.split(",") if m.strip()]
    results = calibrate_hand_eye(grippers, boards, methods, eye_to_hand=args.eye_to_hand)
    best = best_method(results)
    frame = "base_from_camera" if args.eye_to_hand else "gripper_from_camera"
    output = Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    out_yaml = output if output.suffix.lower() in (".yaml", ".yml") else _sibling(output, ".yaml")
    entries = {"method": best, "transform": frame, frame: results[best].gripper_from_camera.matrix4(),
               "views": names}
    for name, r in results.items():
        entries[f"{frame}_{name}"] = r.gripper_from_camera.matrix4()
    atomic_write_text(out_yaml, opencv_yaml_text(entries))
    report = {"best": best, "transform": frame, "views": names, "camera": {"model": camera.model,
                                                                           "params": camera.params.tolist()},
              "intrinsics_rms_px": intrinsics.rms if intrinsics else None,
              "methods": {name: {"matrix": r.gripper_from_camera.matrix4().tolist(),
                                 "target_rotation_rms_deg": r.target_rotation_rms_deg,
                                 "target_translation_rms": r.target_translation_rms,
                                 "axxb_rotation_rms_deg": r.axxb_rotation_rms_deg,
                                 "axxb_translation_rms": r.axxb_translation_rms} for name, r in results.items()}}
    atomic_write_json(_sibling(output, "_report.json"), report)
    print(f"photogram calibrate --hand-eye: {len(names)} views with board and robot pose; {frame}:")
    print(f"  {'method':<11}{'board rot. RMS (deg)':>22}{'board trans. RMS':>18}{'AX=XB rot. (deg)':>18}"
          f"{'AX=XB trans.':>14}")
    for name, r in results.items():
        print(f"  {name:<11}{r.target_rotation_rms_deg:>22.4f}{r.target_translation_rms:>18.6f}"
              f"{r.axxb_rotation_rms_deg:>18.4f}{r.axxb_translation_rms:>14.6f}"
              + ("   <- best" if name == best else ""))
    X = results[best].gripper_from_camera
    print(f"  {frame} ({best}): t = {np.array2string(X.translation, precision=5)}, "
          f"rotation {np.degrees(np.linalg.norm(cv2.Rodrigues(X.rotation)[0])):.3f} deg")
    print(f"  wrote {out_yaml}, {_sibling(output, '_report.json')}")
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from photogram.calibration.chessboard import Board

    board = Board.parse(args.pattern, args.square, args.board)
    if args.stereo and args.hand_eye:
        raise ValueError("choose one of --stereo and --hand-eye")
    if args.stereo:
        if args.images:
            raise ValueError(f"--stereo takes the LEFT and RIGHT images itself; unexpected {args.images}")
        return _cmd_stereo(args, board)
    if args.hand_eye:
        return _cmd_hand_eye(args, board)
    return _cmd_mono(args, board)

