"""Evaluation of a reconstruction against ground-truth cameras.

Camera centres are aligned to the truth by a similarity (Umeyama), then: centre errors (RMSE, median),
absolute rotation errors after the alignment, relative rotation errors of every pair of registered
images (alignment-free), focal length errors. Ground truth readers: Strecha ``.camera`` folders,
Middlebury ``_par.txt``, nerfstudio/Blender ``transforms.json`` (OpenGL camera-to-world), COLMAP models,
Metashape cameras exports.

Image sizes. A focal length in pixels is only comparable at one image size, and a model is often
made from downscaled copies of the ground truth's images. :func:`evaluate` compares the model camera's
size (``Camera.width``/``height``) with the ground truth's, image by image:

- same size: compared as they are;
- a uniformly resized copy (the size rounds the same way as :meth:`Camera.rescaled`): the ground-truth
  focal length is rescaled to the model's size, and :attr:`Evaluation.notes` says so ("ground truth
  3072x2048 rescaled to 384x256");
- another aspect ratio: ``ValueError`` (a crop or another camera; nothing safe to compare);
- only the width known (a ``transforms.json`` with ``w`` but no ``h`` and no image beside it): rescaled
  by the widths, with a note;
- no size known (a Middlebury ``_par.txt`` or a COLMAP-less ``transforms.json`` whose images are not
  beside it): the ground-truth principal point, when known, must lie in the model's images (else
  ``ValueError``: the ground truth is for other images, about twice its principal point in size), and
  the focal lengths are compared unscaled, with a note.

Where each reader finds the size: Strecha ``.camera`` and COLMAP cameras hold it; Metashape sensors'
``calibration/resolution`` (or ``resolution``); Middlebury from the first listed image found beside the
``_par.txt``; ``transforms.json`` from ``w``/``h``, else from the first frame's image file.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from photogram.geometry.rigid import Rigid3, umeyama
from photogram.geometry.rotation import relative_rotation_error_deg
from photogram.scene.reconstruction import Reconstruction


@dataclass
class GroundTruthCamera:
    """cam_from_world and (optionally) the focal length in pixels with what is known of its images.

    Attributes:
        cam_from_world: the pose.
        focal_length: focal length in pixels of images of ``width`` x ``height`` (None: unknown).
        width, height: the image size the intrinsics are for (None: unknown).
        principal_point: (cx, cy) in pixels (COLMAP convention) when known, for a sanity check where
            the size is unknown.
        source: the file the camera comes from, for error messages.
    """

    cam_from_world: Rigid3
    focal_length: float | None = None
    width: int | None = None
    height: int | None = None
    principal_point: tuple[float, float] | None = None
    source: str | None = None


@dataclass
class Evaluation:
    """Figures of a reconstruction against ground truth (angles in degrees, distances in GT units)."""

    num_images_gt: int
    num_registered: int
    num_evaluated: int
    centre_rmse: float
    centre_median: float
    rotation_error_median_deg: float
    relative_rotation_error_median_deg: float
    relative_rotation_error_max_deg: float
    focal_error_median_rel: float | None
    scale: float
    notes: list[str] = field(default_factory=list)

    def table(self) -> str:
        rows = [("images registered / ground truth", f"{self.num_registered} / {self.num_images_gt}"),
                ("evaluated (in both)", f"{self.num_evaluated}"),
                ("camera centre RMSE after Sim3", f"{self.centre_rmse:.6g}"),
                ("camera centre error, median", f"{self.centre_median:.6g}"),
                ("rotation error after Sim3, median", f"{self.rotation_error_median_deg:.4f} deg"),
                ("relative rotation error, median", f"{self.relative_rotation_error_median_deg:.4f} deg"),
                ("relative rotation error, max", f"{self.relative_rotation_error_max_deg:.4f} deg")]
        if self.focal_error_median_rel is not None:
            rows.append(("focal length error, median", f"{100 * self.focal_error_median_rel:.3f} %"))
        width = max(len(r[0]) for r in rows)
        return "\n".join([f"  {name:<{width}}  {value}" for name, value in rows] + [f"  note: {n}" for n in self.notes])

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def evaluate(reconstruction: Reconstruction, truth: dict[str, GroundTruthCamera]) -> Evaluation:
    """Compare the registered images (matched by file name, or by the name without its extension when
    the ground truth is keyed so, e.g. Metashape camera labels) with the ground truth.

    Ground-truth focal lengths are brought to the model's image size first (see the module docstring);
    what was done is listed in :attr:`Evaluation.notes`.

    Raises:
        ValueError: fewer than 3 registered images have ground truth (no similarity alignment); the
            ground truth is for images of another aspect ratio than the model's, or (size unknown) its
            principal point lies outside the model's images; the message names the ground-truth file.
    """
    names = {im.name: image_id for image_id, im in reconstruction.images.items() if im.registered}
    num_truth = len(truth)
    truth = _truth_by_image_name(names, truth)
    common = sorted(set(names) & set(truth))
    if len(common) < 3:
        raise ValueError(f"evaluation needs at least 3 registered images with ground truth, found {len(common)}")
    poses = [reconstruction.images[names[n]].cam_from_world for n in common]
    gt = [truth[n].cam_from_world for n in common]
    centers = np.stack([p.projection_center() for p in poses])
    gt_centers = np.stack([p.projection_center() for p in gt])
    sim = umeyama(centers, gt_centers)
    errors = np.linalg.norm(sim.apply(centers) - gt_centers, axis=1)
    aligned = [sim.transform_pose(p) for p in poses]
    rotation_errors = [relative_rotation_error_deg(a.rotation, b.rotation) for a, b in zip(aligned, gt, strict=True)]
    relative = [relative_rotation_error_deg((poses[j] * poses[i].inverse()).rotation,
                                            (gt[j] * gt[i].inverse()).rotation)
                for i, j in itertools.combinations(range(len(common)), 2)]
    focal_errors = []
    notes: list[str] = []
    for n in common:
        if truth[n].focal_length:
            camera = reconstruction.cameras[reconstruction.images[names[n]].camera_id]
            f_true, note = _truth_focal_at_model_size(n, truth[n], camera.width, camera.height)
            if note and note not in notes:
                notes.append(note)
            focal_errors.append(abs(camera.focal_length - f_true) / f_true)
    return Evaluation(num_truth, len(names), len(common), float(np.sqrt(np.mean(errors**2))), float(np.median(errors)),
                      float(np.median(rotation_errors)), float(np.median(relative)), float(np.max(relative)),
                      float(np.median(focal_errors)) if focal_errors else None, float(sim.scale), notes)


def _truth_focal_at_model_size(name: str, gt: GroundTruthCamera, width: int, height: int) -> tuple[float, str | None]:
    """The ground-truth focal length of image ``name`` for the model's ``width`` x ``height`` images,
    and a note saying what was done (None when the sizes agree).

    Raises:
        ValueError: another aspect ratio, or (size unknown) a principal point outside the model's images.
    """
    source = gt.source or "ground truth"
    f_true = float(gt.focal_length)
    gw, gh = gt.width, gt.height
    if gw is not None and gh is not None:
        if (gw, gh) == (width, height):
            return f_true, None
        for scale in (width / gw, height / gh):  # the rounding of Camera.rescaled (a uniformly resized copy)
            if (math.floor(scale * gw + 0.5), math.floor(scale * gh + 0.5)) == (width, height):
                sx, sy = width / gw, height / gh
                return f_true * 0.5 * (sx + sy), f"ground truth {gw}x{gh} rescaled to {width}x{height}"
        raise ValueError(
            f"{source}: the ground truth of {name} is for {gw}x{gh} images, the model's camera for {width}x{height}: "
            f"another aspect ratio ({gw / gh:.4g} vs {width / height:.4g}), so its intrinsics cannot be rescaled to "
            "the model; evaluate a model made from these images or uniformly resized copies of them")
    if gw is not None:
        if gw == width:
            return f_true, None
        return f_true * width / gw, f"ground truth width {gw} rescaled to {width} (its height is unknown)"
    if gt.principal_point is not None:
        cx, cy = gt.principal_point
        if not (0.0 <= cx <= width and 0.0 <= cy <= height):
            raise ValueError(
                f"{source}: the ground-truth principal point ({cx:.6g}, {cy:.6g}) of {name} lies outside the "
                f"model's {width}x{height} images: the ground truth is for other images (about "
                f"{2 * cx:.0f}x{2 * cy:.0f} px) and gives no size to rescale by; put its images beside it or "
                "evaluate a model of images of its size")
        return f_true, ("ground truth image size unknown: focal lengths compared unscaled (its principal point "
                        "lies in the model's images)")
    return f_true, "ground truth image size unknown: focal lengths compared unscaled"


def _truth_by_image_name(names, truth: dict[str, GroundTruthCamera]) -> dict[str, GroundTruthCamera]:
    """``truth`` keyed by the image names of ``names``: an exact name, else the name without its
    extension (Metashape labels); names with no ground truth are left out."""
    out = dict(truth)
    for name in names:
        if name not in truth and Path(name).stem in truth:
            out[name] = truth[Path(name).stem]
    return out


def read_ground_truth(spec: str) -> dict[str, GroundTruthCamera]:
    """Ground truth from ``kind:path``: ``strecha:DIR`` (``*.camera``), ``middlebury:PAR``,
    ``nerf:transforms.json``, ``colmap:MODEL_DIR`` or ``metashape:CAMERAS.xml`` (a Metashape cameras
    export, keyed by camera label, i.e. the image name without its extension).

    The focal length is the mean of fx and fy where the format has both (as :attr:`Camera.focal_length`
    of the model's cameras), with the image size it is for where known (see the module docstring)."""
    kind, _, path = spec.partition(":")
    if not path:
        raise ValueError(f"ground truth {spec!r}: use kind:path with kind strecha, middlebury, nerf, colmap or "
                         "metashape")
    p = Path(path)
    if kind == "metashape":
        from photogram.io.metashape import read_metashape_cameras

        doc = read_metashape_cameras(p)
        sizes = _metashape_calibration_sizes(p)
        return {label: GroundTruthCamera(pose, doc.focal_length.get(label), *sizes.get(label, (None, None)),
                                         source=str(p))
                for label, pose in doc.cam_from_world.items()}
    if kind == "strecha":
        from photogram.io.strecha import read_strecha_camera

        files = sorted(p.glob("*.camera"))
        if not files:
            raise ValueError(f"{p}: no .camera files")
        out = {}
        for f in files:
            cam = read_strecha_camera(f)
            K = cam.calibration_matrix
            out[f.name[: -len(".camera")]] = GroundTruthCamera(cam.cam_from_world, _mean_focal(K), int(cam.width),
                                                               int(cam.height), (float(K[0, 2]), float(K[1, 2])),
                                                               str(f))
        return out
    if kind == "middlebury":
        from photogram.io.camera_files import read_middlebury_par

        cameras = read_middlebury_par(p)
        width, height = _size_of_first_image([p.parent / name for name in cameras])
        return {name: GroundTruthCamera(Rigid3(R, t), _mean_focal(K), width, height,
                                        (float(K[0, 2]), float(K[1, 2])), str(p))
                for name, (K, R, t) in cameras.items()}
    if kind == "nerf":
        return read_nerf_transforms(p)
    if kind == "colmap":
        from photogram.io.colmap_model import read_model

        rec = read_model(p)
        out = {}
        for im in rec.images.values():
            if im.registered:
                cam = rec.cameras[im.camera_id]
                out[im.name] = GroundTruthCamera(im.cam_from_world, cam.focal_length, cam.width, cam.height,
                                                 tuple(float(v) for v in cam.principal_point), str(p))
        return out
    raise ValueError(f"unknown ground-truth kind {kind!r}; use strecha, middlebury, nerf, colmap or metashape")


def _mean_focal(K: np.ndarray) -> float:
    """(fx + fy) / 2 of a 3x3 K: the figure :attr:`Camera.focal_length` gives for the model's cameras."""
    return float(0.5 * (K[0, 0] + K[1, 1]))


def _size_of_first_image(paths: list[Path]) -> tuple[int | None, int | None]:
    """(width, height) of the first readable image of ``paths``; (None, None) when none is."""
    from photogram.io.images import ImageReadError, image_size

    for path in paths:
        try:
            if path.is_file():
                return image_size(path)
        except (ImageReadError, OSError, ValueError):  # unreadable, or a name the file system refuses
            continue
    return None, None


def _metashape_calibration_sizes(path: Path) -> dict[str, tuple[int, int]]:
    """camera label -> (width, height) of its sensor's calibration (``calibration/resolution``, else the
    sensor's ``resolution``), the size its focal length is for; cameras of sensors without one are left out."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:  # read_metashape_cameras has read it already; kept for safety
        raise ValueError(f"{path}: invalid XML: {err}") from None
    sizes: dict[str, tuple[int, int]] = {}
    for sensor in root.iter("sensor"):
        node = sensor.find("calibration/resolution")
        node = node if node is not None else sensor.find("resolution")
        try:
            w, h = int(node.get("width")), int(node.get("height"))  # type: ignore[union-attr,arg-type]
        except (AttributeError, TypeError, ValueError):
            continue
        if w > 0 and h > 0:
            sizes[sensor.get("id")] = (w, h)
    return {camera.get("label"): sizes[camera.get("sensor_id")] for camera in root.iter("camera")
            if camera.get("label") is not None and camera.get("sensor_id") in sizes}


def read_nerf_transforms(path: Path, width: int | None = None) -> dict[str, GroundTruthCamera]:
    """Cameras of a nerfstudio/Blender ``transforms.json`` (OpenGL camera-to-world matrices), keyed by
    image file name (``file_path`` + ``.png`` when it has no extension). The focal length comes from
    ``camera_angle_x`` (f = W / (2 tan(angle / 2))) when the width is known: ``width``, else ``w``, else
    that of the first frame's image beside the file (``h``, or that image, gives the height). The poses
    go through the one OpenGL→OpenCV converter, :func:`photogram.radiance.rays.cam_from_world_from_opengl`."""
    from photogram.radiance.rays import cam_from_world_from_opengl

    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a text file (byte {err.start} is not UTF-8)") from None
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not valid JSON at line {err.lineno}, column {err.colno}: {err.msg}") from None
    if not isinstance(data, dict) or not isinstance(data.get("frames"), list):
        raise ValueError(f"{path}: a transforms.json is an object with a list of 'frames'")
    w = width or data.get("w")
    h = data.get("h") if isinstance(data.get("h"), int) and not isinstance(data.get("h"), bool) else None
    angle = data.get("camera_angle_x")
    if w is None or h is None:  # the size of the images themselves, when they are beside the file
        image_paths = []
        for frame in data["frames"][:1]:
            if isinstance(frame, dict) and isinstance(frame.get("file_path"), str) and frame["file_path"].strip():
                image = path.parent / frame["file_path"]
                image_paths.append(image if image.suffix else image.parent / (image.name + ".png"))
        found_w, found_h = _size_of_first_image(image_paths)
        if found_w is not None and (w is None or w == found_w):
            w, h = found_w, h or found_h
    focal = None
    if w and angle is not None:
        if not isinstance(angle, (int, float)) or isinstance(angle, bool) or not 0 < angle < np.pi:
            raise ValueError(f"{path}: camera_angle_x must be an angle in (0, pi) radians, got {angle!r}")
        if not isinstance(w, (int, float)) or isinstance(w, bool) or w <= 0:
            raise ValueError(f"{path}: w must be a positive image width, got {w!r}")
        focal = 0.5 * w / np.tan(0.5 * angle)
    out = {}
    for k, frame in enumerate(data["frames"]):
        try:
            name = Path(str(frame["file_path"])).name
            matrix = np.asarray(frame["transform_matrix"], dtype=np.float64)
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"{path}: frame {k}: needs 'file_path' and a 4x4 numeric 'transform_matrix' "
                             f"({type(err).__name__}: {err})") from None
        if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
            raise ValueError(f"{path}: frame {k}: transform_matrix must be a finite 4x4 matrix, got shape "
                             f"{matrix.shape}")
        try:
            cam_from_world = cam_from_world_from_opengl(matrix)
        except ValueError as err:
            raise ValueError(f"{path}: frame {k}: {err}") from None
        if not Path(name).suffix:
            name += ".png"
        size = (int(w), int(h) if h else None) if isinstance(w, (int, float)) and focal is not None else (None, None)
        out[name] = GroundTruthCamera(cam_from_world, focal, *size, source=str(path))
    return out


# ------------------------------------------------------------------------------ control points


@dataclass
class ControlPointErrors:
    """Surveyed control points triangulated in a model and checked leave-one-out.

    Attributes:
        labels: (K,) marker labels triangulated (seen in >= 2 registered images).
        num_views: (K,) registered images measuring each.
        reprojection_error_px: (K,) mean reprojection error of each triangulated marker (pixels).
        model_xyz: (K, 3) triangulated positions in the model frame.
        survey_xyz: (K, 3) surveyed positions (world units, e.g. metres).
        loo_error: (K, 3) world-frame error vector of each point when the Sim3 is fitted to the
            other K − 1 (a check point), in world units.
        fit_residual: (K, 3) residuals of the Sim3 fitted to all K points.
        scale: world units per model unit of the all-points Sim3.
        skipped: label -> why a marker was not used.
    """

    labels: list[str]
    num_views: np.ndarray
    reprojection_error_px: np.ndarray
    model_xyz: np.ndarray
    survey_xyz: np.ndarray
    loo_error: np.ndarray
    fit_residual: np.ndarray
    scale: float
    skipped: dict[str, str]

    @property
    def loo_norm(self) -> np.ndarray:
        """(K,) check-point error lengths (world units)."""
        return np.linalg.norm(self.loo_error, axis=1)

    @property
    def loo_rmse(self) -> float:
        """RMS of the check-point error lengths (world units)."""
        return float(np.sqrt(np.mean(self.loo_norm ** 2))) if len(self.labels) else float("nan")

    def table(self, unit: str = "m") -> str:
        rows = [f"  {'point':<6} {'views':>5} {'reproj px':>9} {'dX':>8} {'dY':>8} {'dZ':>8} {'|d| ' + unit:>8}"]
        for k, label in enumerate(self.labels):
            d = self.loo_error[k]
            rows.append(f"  {label:<6} {int(self.num_views[k]):>5} {self.reprojection_error_px[k]:>9.2f} "
                        f"{d[0]:>8.4f} {d[1]:>8.4f} {d[2]:>8.4f} {np.linalg.norm(d):>8.4f}")
        rows.append(f"  check-point RMSE (leave-one-out) {self.loo_rmse:.4f} {unit}; all-points Sim3 residual RMSE "
                    f"{float(np.sqrt(np.mean(np.sum(self.fit_residual ** 2, axis=1)))):.4f} {unit}")
        for label, why in self.skipped.items():
            rows.append(f"  {label}: not used ({why})")
        return "\n".join(rows)

    def to_dict(self) -> dict:
        return {"points": [{"label": label, "views": int(self.num_views[k]),
                            "reprojection_error_px": float(self.reprojection_error_px[k]),
                            "model_xyz": self.model_xyz[k].tolist(), "survey_xyz": self.survey_xyz[k].tolist(),
                            "checkpoint_error": self.loo_error[k].tolist(),
                            "checkpoint_error_norm": float(self.loo_norm[k])} for k, label in enumerate(self.labels)],
                "checkpoint_rmse": self.loo_rmse, "scale": self.scale, "skipped": self.skipped}


def control_point_errors(reconstruction: Reconstruction, references: dict[str, np.ndarray],
                         measurements: dict[str, dict[str, np.ndarray]]) -> ControlPointErrors:
    """Triangulate surveyed control points from their image measurements with the model's cameras,
    align the model to the survey by a similarity (Umeyama) and give each point's error when it is
    left out of the alignment (leave-one-out check points).

    Args:
        reconstruction: the model; images are matched to the measurement keys by name or by name
            without extension.
        references: label -> (3,) surveyed world position.
        measurements: label -> {image name or stem -> (2,) pixel (COLMAP convention)}.
    Returns:
        :class:`ControlPointErrors` (world units of ``references``).
    Raises:
        ValueError: fewer than 4 points can be triangulated (a leave-one-out Sim3 needs 3).
    """
    from photogram.geometry.triangulation import triangulate_points

    by_key = {}
    for image_id, im in reconstruction.images.items():
        if im.registered:
            by_key[im.name] = image_id
            by_key.setdefault(Path(im.name).stem, image_id)
    labels, views, reproj, model_xyz, survey_xyz, skipped = [], [], [], [], [], {}
    for label, ref in references.items():
        seen = [(by_key[key], np.asarray(xy, dtype=np.float64)) for key, xy in measurements.get(label, {}).items()
                if key in by_key]
        if len(seen) < 2:
            skipped[label] = f"measured in {len(seen)} registered image(s); 2 needed"
            continue
        cams = [reconstruction.cameras[reconstruction.images[i].camera_id] for i, _ in seen]
        poses = [reconstruction.images[i].cam_from_world for i, _ in seen]
        pixels = np.stack([xy for _, xy in seen])[None]
        X = triangulate_points(cams, poses, pixels)[0]
        if not np.all(np.isfinite(X)):
            skipped[label] = "triangulation failed"
            continue
        err = [np.linalg.norm(c.img_from_cam(p.apply(X[None]))[0] - xy) for c, p, (_, xy) in zip(cams, poses, seen,
                                                                                                   strict=True)]
        labels.append(label)
        views.append(len(seen))
        reproj.append(float(np.mean(err)))
        model_xyz.append(X)
        survey_xyz.append(np.asarray(ref, dtype=np.float64))
    if len(labels) < 4:
        raise ValueError(f"control points: {len(labels)} triangulated ({', '.join(labels) or 'none'}); "
                         "leave-one-out needs at least 4")
    M, S = np.array(model_xyz), np.array(survey_xyz)
    loo = np.empty_like(S)
    for k in range(len(labels)):
        others = np.arange(len(labels)) != k
        loo[k] = umeyama(M[others], S[others]).apply(M[k][None])[0] - S[k]
    sim = umeyama(M, S)
    return ControlPointErrors(labels, np.array(views), np.array(reproj), M, S, loo, sim.apply(M) - S,
                              float(sim.scale), skipped)
