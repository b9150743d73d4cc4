"""Georegistration: a similarity (Sim3) from a model's frame to GPS positions or ground control points.

- :func:`robust_sim3`: RANSAC over 3-point Umeyama fits with per-axis σ-normalised residuals, then
  least-squares refits on the inliers (Umeyama 1991; Fischler & Bolles 1981), so a GPS outlier does
  not tilt the model.
- :func:`align_to_priors` / :func:`priors_constrain`: the alignment the incremental mapper does before
  its bundle adjustments with GPS priors (the prior residuals of :mod:`photogram.ba.priors`).
- :func:`georegister_to_gcps`: triangulate the control points from their image measurements, fit the
  Sim3, and give leave-one-out check-point errors (:func:`photogram.evaluation.control_point_errors`).
- :func:`read_gcp_file`: OpenDroneMap ``gcp_list.txt`` (first line the CRS, then
  ``X Y Z pixel_x pixel_y image_name [gcp_name]``), or a Metashape cameras/markers XML export
  (:func:`photogram.io.metashape.read_metashape_cameras`).
- :func:`prior_residuals` and :func:`write_georeference`: per-image GPS residuals with outlier flags,
  camera centres in ENU, WGS84 and UTM, written beside a model.

Pixel coordinates in GCP files follow photogram's (COLMAP) convention, the centre of the top-left
pixel at (0.5, 0.5); ODM's files use the same convention for their pixel measurements.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.geo import LocalFrame, PositionPriors
from photogram.geometry.rigid import Sim3, umeyama
from photogram.scene.reconstruction import Reconstruction

logger = logging.getLogger(__name__)

#: A GPS prior whose Mahalanobis distance to its camera exceeds this is reported as an outlier.
OUTLIER_SIGMAS = 5.0


def camera_centres(reconstruction: Reconstruction, image_ids) -> np.ndarray:
    """(N, 3) centres of the given registered images."""
    return np.array([reconstruction.images[int(i)].cam_from_world.projection_center()
                     for i in image_ids]).reshape(-1, 3)


def transform_reconstruction(reconstruction: Reconstruction, world_from_model: Sim3) -> None:
    """Map the model by ``world_from_model`` in place: poses (image projections unchanged) and points."""
    for image in reconstruction.images.values():
        if image.registered:
            image.cam_from_world = world_from_model.transform_pose(image.cam_from_world)
    if reconstruction.points3d:
        ids = list(reconstruction.points3d)
        xyz = world_from_model.apply(np.array([reconstruction.points3d[i].xyz for i in ids]))
        for i, x in zip(ids, xyz, strict=True):
            reconstruction.points3d[i].xyz = x


def robust_sim3(source: np.ndarray, target: np.ndarray, sigmas: np.ndarray | None = None, threshold: float = 3.0,
                iterations: int = 300, rng: np.random.Generator | None = None) -> tuple[Sim3, np.ndarray]:
    """Robust similarity ``target ≈ s R source + t``.

    Args:
        source: (N, 3) points (model frame), N ≥ 3, not collinear.
        target: (N, 3) their positions in the target frame (metres).
        sigmas: (N, 3) or (3,) per-axis standard deviations of ``target`` (default 1).
        threshold: a point is an inlier when its σ-normalised residual norm is below this.
        iterations: RANSAC samples.
        rng: sample generator (default seed 0).
    Returns:
        (target_from_source, (N,) inlier mask).
    Raises:
        ValueError: fewer than 3 points, or no non-degenerate sample.
    """
    src = np.asarray(source, dtype=np.float64).reshape(-1, 3)
    dst = np.asarray(target, dtype=np.float64).reshape(-1, 3)
    n = len(src)
    if n < 3 or len(dst) != n:
        raise ValueError(f"robust_sim3 needs at least 3 point pairs of equal count, got {n} and {len(dst)}")
    sig = np.broadcast_to(np.ones(3) if sigmas is None else np.asarray(sigmas, dtype=np.float64), (n, 3))
    rng = rng if rng is not None else np.random.default_rng(0)

    def scores(sim: Sim3) -> np.ndarray:
        return np.linalg.norm((sim.apply(src) - dst) / sig, axis=1)

    best, best_cost = None, np.inf
    if n == 3:
        best = umeyama(src, dst)
    else:
        for _ in range(iterations):
            sample = rng.choice(n, 3, replace=False)
            try:
                sim = umeyama(src[sample], dst[sample])
            except ValueError:
                continue
            cost = np.minimum(scores(sim), threshold).sum()  # MSAC: truncated residuals
            if cost < best_cost:
                best, best_cost = sim, cost
    if best is None:
        raise ValueError("robust_sim3: every sample was degenerate (collinear or coincident points)")
    inliers = scores(best) < threshold
    for _ in range(5):  # least-squares refits on the inliers
        if inliers.sum() < 3:
            break
        try:
            refit = umeyama(src[inliers], dst[inliers])
        except ValueError:
            break
        new = scores(refit) < threshold
        best = refit
        if np.array_equal(new, inliers):
            break
        inliers = new
    return best, scores(best) < threshold


def priors_constrain(centres: np.ndarray, sigmas: np.ndarray, min_images: int = 4, min_spread: float = 3.0) -> bool:
    """True when (N, 3) prior centres fix a similarity: at least ``min_images``, and spread in a
    second direction by more than ``min_spread`` times their median horizontal σ (not one straight
    line, around which the roll would be free)."""
    c = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    if len(c) < min_images:
        return False
    spread = np.linalg.svd(c - c.mean(axis=0), compute_uv=False) / np.sqrt(len(c))
    return bool(spread[1] > min_spread * float(np.median(np.asarray(sigmas).reshape(-1, 3)[:, :2])))


def align_to_priors(reconstruction: Reconstruction, priors: PositionPriors, threshold: float = 3.0) -> Sim3 | None:
    """Map the model onto its GPS priors by :func:`robust_sim3` when they constrain it
    (:func:`priors_constrain`); returns the transform applied, or None (model left as it is)."""
    ids = np.array(reconstruction.registered_image_ids(), dtype=np.int64)
    index = priors.lookup(ids)
    has = index >= 0
    if not priors_constrain(priors.centers[index[has]], priors.sigmas[index[has]]):
        return None
    sim, _ = robust_sim3(camera_centres(reconstruction, ids[has]), priors.centers[index[has]],
                          priors.sigmas[index[has]], threshold)
    transform_reconstruction(reconstruction, sim)
    return sim


def priors_apply(reconstruction: Reconstruction, priors: PositionPriors | None) -> bool:
    """True when the model's registered images with priors constrain a similarity (the mapper then
    adjusts it with the priors, in the priors' frame)."""
    if priors is None or not len(priors):
        return False
    index = priors.lookup(reconstruction.registered_image_ids())
    index = index[index >= 0]
    return priors_constrain(priors.centers[index], priors.sigmas[index])


@dataclass
class PriorResiduals:
    """GPS residuals of a georeferenced model.

    Attributes:
        names: (Q,) image names with a prior (registered only).
        residuals: (Q, 3) camera centre − prior (metres, east, north, up).
        mahalanobis: (Q,) ‖L (C − C̄)‖ in σ units.
        weights: (Q,) the robust loss's weight ρ'(s) at each prior (1: fully trusted).
        outliers: names with ``mahalanobis`` > :data:`OUTLIER_SIGMAS`.
    """

    names: list[str]
    residuals: np.ndarray
    mahalanobis: np.ndarray
    weights: np.ndarray
    outliers: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"images": [{"name": n, "residual_m": self.residuals[k].tolist(),
                            "mahalanobis": float(self.mahalanobis[k]), "robust_weight": float(self.weights[k]),
                            "outlier": n in self.outliers} for k, n in enumerate(self.names)],
                "rmse_m": float(np.sqrt(np.mean(np.sum(self.residuals ** 2, axis=1)))) if len(self.names) else None,
                "outliers": self.outliers, "outlier_threshold_sigma": OUTLIER_SIGMAS}


def prior_residuals(reconstruction: Reconstruction, priors: PositionPriors, loss=None) -> PriorResiduals:
    """Residuals of the registered images' priors (see :class:`PriorResiduals`); ``loss`` is the
    :class:`~photogram.robust.losses.RobustLoss` on the squared Mahalanobis distance."""
    ids = np.array(reconstruction.registered_image_ids(), dtype=np.int64)
    index = priors.lookup(ids)
    ids, index = ids[index >= 0], index[index >= 0]
    residuals = camera_centres(reconstruction, ids) - priors.centers[index]
    whitened = np.linalg.solve(np.linalg.cholesky(priors.covariances[index]), residuals[:, :, None])[:, :, 0]
    maha = np.linalg.norm(whitened, axis=1)
    weights = loss.evaluate(maha ** 2)[1] if loss is not None else np.ones(len(ids))
    names = [reconstruction.images[int(i)].name for i in ids]
    outliers = [n for n, m in zip(names, maha, strict=True) if m > OUTLIER_SIGMAS]
    return PriorResiduals(names, residuals, maha, np.asarray(weights, dtype=np.float64), outliers)


def write_georeference(folder: str | Path, reconstruction: Reconstruction, frame: LocalFrame | None,
                       how: str, residuals: PriorResiduals | None = None, extra: dict | None = None) -> Path:
    """Write ``georeference.json`` (the frame, how the model was georeferenced, GPS residuals and
    outliers) and ``cameras_geo.csv`` (name, ENU x y z, then latitude, longitude, height and UTM
    easting, northing when ``frame`` is known) beside a model in the local metric frame."""
    from photogram.io.atomic import atomic_write_text

    folder = Path(folder)
    ids = reconstruction.registered_image_ids()
    centres = camera_centres(reconstruction, ids)
    header = "name,x_m,y_m,z_m"
    rows = [[reconstruction.images[i].name, *c] for i, c in zip(ids, centres, strict=True)]
    doc: dict = {"georeferenced_by": how, "frame": "local ENU metres" if frame is not None else "target frame",
                 **({"origin_wgs84": frame.to_dict()} if frame is not None else {})}
    if frame is not None and len(ids):
        geo = frame.wgs84_from_enu(centres)
        utm, epsg = frame.utm_from_enu(centres)
        header += ",latitude_deg,longitude_deg,height_m,utm_easting_m,utm_northing_m"
        rows = [[*r, *g, *u[:2]] for r, g, u in zip(rows, geo, utm, strict=True)]
        doc["utm_epsg"] = epsg
    if residuals is not None:
        doc["gps_residuals"] = residuals.to_dict()
    doc.update(extra or {})
    text = header + "\n" + "\n".join(f"{r[0]}," + ",".join(f"{v:.9f}" if abs(v) < 1000 else f"{v:.4f}"
                                                               for v in r[1:]) for r in rows) + "\n"
    atomic_write_text(folder / "cameras_geo.csv", text)
    atomic_write_text(folder / "georeference.json", json.dumps(doc, indent=1))
    return folder / "georeference.json"


# ------------------------------------------------------------------------------- control points


@dataclass
class GroundControl:
    """Control points: label -> (3,) world position, label -> {image name -> (2,) pixel}, and the CRS
    text of the file (None when unknown)."""

    references: dict[str, np.ndarray]
    measurements: dict[str, dict[str, np.ndarray]]
    crs: str | None = None


def read_gcp_file(path: str | Path) -> GroundControl:
    """Read ground control points: an OpenDroneMap ``gcp_list.txt`` or a Metashape XML export.

    ODM format: line 1 the CRS (``EPSG:32632``, a PROJ string or ``WGS84``), then one measurement per
    line ``X Y Z px py image_name [gcp_name]`` (``#`` comments); points without a name are named by
    their coordinates. Raises ValueError naming the file and line on malformed input.
    """
    path = Path(path)
    if path.suffix.lower() == ".xml":
        from photogram.io.metashape import read_metashape_cameras

        doc = read_metashape_cameras(path)
        refs = {m.label: m.reference for m in doc.markers.values() if m.reference is not None}
        return GroundControl(refs, {m.label: dict(m.measurements) for m in doc.markers.values()
                                    if m.reference is not None}, None)
    lines = path.read_text().splitlines()
    if not lines:
        raise ValueError(f"{path}: empty GCP file")
    crs = lines[0].strip()
    refs: dict[str, np.ndarray] = {}
    meas: dict[str, dict[str, np.ndarray]] = {}
    for line_no, line in enumerate(lines[1:], start=2):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        parts = text.split()
        if len(parts) < 6:
            raise ValueError(f"{path}:{line_no}: expected 'X Y Z px py image [name]', got {line!r}")
        try:
            xyz = np.array([float(v) for v in parts[:3]])
            uv = np.array([float(v) for v in parts[3:5]])
        except ValueError:
            raise ValueError(f"{path}:{line_no}: non-numeric coordinates in {line!r}") from None
        label = parts[6] if len(parts) > 6 else f"{xyz[0]:.3f}_{xyz[1]:.3f}_{xyz[2]:.3f}"
        if label in refs and not np.allclose(refs[label], xyz, atol=1e-6):
            raise ValueError(f"{path}:{line_no}: control point {label!r} has two different positions")
        refs[label] = xyz
        meas.setdefault(label, {})[parts[5]] = uv
    return GroundControl(refs, meas, crs)


def georegister_to_gcps(reconstruction: Reconstruction, gcps: GroundControl, apply: bool = True):
    """Sim3 of the model onto surveyed control points, with leave-one-out check-point errors.

    The control points are triangulated with the model's cameras from their image measurements, the
    similarity is fitted to all of them (Umeyama) and each point's error is also measured when it is
    left out of the fit (:func:`photogram.evaluation.control_point_errors`).

    Returns:
        (world_from_model Sim3, :class:`photogram.evaluation.ControlPointErrors`); with ``apply`` the
        model is mapped into the control points' frame.
    """
    from photogram.evaluation import control_point_errors

    check = control_point_errors(reconstruction, gcps.references, gcps.measurements)
    sim = umeyama(check.model_xyz, check.survey_xyz)
    if apply:
        transform_reconstruction(reconstruction, sim)
    return sim, check


def georeference_models(models: list[Reconstruction], priors: PositionPriors,
                        adjusted_with_priors: bool) -> list[tuple[str, PriorResiduals | None]]:
    """Bring every model into the priors' metric frame and measure its GPS residuals.

    A model the mapper adjusted with the priors is already there; another one (a mapper without
    priors, or ``adjusted_with_priors`` False) is mapped by a robust Sim3 (:func:`align_to_priors`).
    GPS outliers (:data:`OUTLIER_SIGMAS`) are logged as warnings naming the images.

    Returns:
        Per model, (how it was georeferenced, its :class:`PriorResiduals` or None when it could not be).
    """
    out = []
    for k, rec in enumerate(models):
        if adjusted_with_priors and priors_apply(rec, priors):
            how = "GPS priors in bundle adjustment (robust loss)"
        elif align_to_priors(rec, priors) is not None:
            how = "Sim3 to GPS (robust)"
        else:
            out.append(("not georeferenced: fewer than 4 registered images with GPS, or all on one line", None))
            continue
        residuals = prior_residuals(rec, priors, priors.loss)
        for name in residuals.outliers:
            j = residuals.names.index(name)
            logger.warning("model %d: GPS of %s is an outlier: %.1f m from its camera (%.1f sigma, robust weight "
                           "%.3f)", k, name, float(np.linalg.norm(residuals.residuals[j])),
                           float(residuals.mahalanobis[j]), float(residuals.weights[j]))
        out.append((how, residuals))
    return out


def georeference_summary(georeferenced: list[tuple[str, PriorResiduals | None]], frame: LocalFrame | None) -> dict:
    """The report section (``reports/georeference.json``) of :func:`georeference_models`' result:
    how model 0 was georeferenced, its GPS residual RMSE and the GPS outliers (largest model first)."""
    doc: dict = {"title": "Georeference (GPS)"}
    if not georeferenced:
        return {**doc, "method": "no model"}
    how, residuals = georeferenced[0]
    doc["method"] = how
    if frame is not None:
        doc["origin"] = f"{frame.latitude:.7f}, {frame.longitude:.7f}, {frame.height:.2f} m (WGS84), UTM EPSG:" \
                        f"{frame.to_dict()['utm_epsg']}"
    if residuals is not None:
        summary = residuals.to_dict()
        doc.update({"images_with_gps": len(residuals.names), "gps_residual_rmse_m": summary["rmse_m"],
                    "gps_outliers": ", ".join(f"{n} ({residuals.mahalanobis[residuals.names.index(n)]:.0f} sigma)"
                                              for n in residuals.outliers) or "none"})
    return doc
