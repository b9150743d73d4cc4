"""Ground control points inside bundle adjustment, with check points (Metashape's markers).

The model (control points as weighted or fixed observations of extra points, as Agisoft Metashape's
markers in "Optimize cameras"; Triggs et al., "Bundle adjustment — a modern synthesis", 2000, §9 on the
gauge and fixing it by control):

- each control point k is an extra 3D point X_k of the adjustment; its image measurements x_kj are
  observations of it, with the reprojection residuals of :mod:`photogram.ba.residuals` whitened by
  the measurement σ in pixels: r = (π_j(R_j X_k + t_j) − x_kj) / σ_px (tie points keep σ = 1 px);
- its surveyed position X̄_k enters as a point prior r = L (X_k − X̄_k), LᵀL = Σ⁻¹ with
  Σ = diag(σ_x², σ_y², σ_z²) in metres (:func:`photogram.ba.priors.point_prior_terms`; ∂r/∂X = L), or
  X_k = X̄_k is held fixed;
- check points do not enter: afterwards they are triangulated from their measurements with the
  adjusted cameras and compared with their surveyed positions.

Before the adjustment the model is brought into the control points' frame by the Sim3 (Umeyama) of
the control points triangulated with the model's cameras; the adjustment then works in a local frame
centred on the control points (world − origin, so that a survey or UTM offset costs no precision and
does not loosen the solver's relative tolerances) and the model is written back in the survey frame.
With at least 3 non-collinear control points the priors fix the 7-dof gauge; with fewer the
adjustment is not possible and :func:`adjust_with_control_points` falls back to the Sim3 alone.

Leave-one-out (``ControlPointOptions.leave_one_out``): one adjustment per control point holding it
out, each from the same mapped model, each point's error as a check point.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

logger = logging.getLogger(__name__)

REFINE_INTRINSICS = ("mapping", "refine", "fixed")


# --------------------------------------------------------------------------------------- options


@dataclass(frozen=True)
class ControlPointOptions:
    """How ground control points enter the adjustment (``georeferencing.control_points``).

    Attributes:
        sigma_m: standard deviation of the surveyed positions, metres (x, y, z of the GCP file's frame:
            east, north, up for a projected CRS).
        pixel_sigma: standard deviation of the image measurements of the control points, pixels (the
            tie points' observations count with 1 px).
        fixed: hold the control points at their surveyed positions (``sigma_m`` unused).
        checkpoints: labels of the points held out as check points (their measurements do not enter
            the adjustment; they are triangulated afterwards and compared with the survey).
        leave_one_out: also run one adjustment per control point holding it out, and report each
            point's error as a check point.
        refine_intrinsics: "mapping" (the intrinsic groups the mapping's adjustments refined), "refine"
            (focal length and distortion refined with the control points, the principal point as the
            mapping) or "fixed".
        max_iterations: of each adjustment.
    """

    sigma_m: tuple[float, float, float] = (0.01, 0.01, 0.02)
    pixel_sigma: float = 1.0
    fixed: bool = False
    checkpoints: tuple[str, ...] = ()
    leave_one_out: bool = False
    refine_intrinsics: str = "mapping"
    max_iterations: int = 50

    def check(self) -> None:
        if len(self.sigma_m) != 3 or not all(s > 0 for s in self.sigma_m):
            raise ValueError(f"control_points.sigma_m must be three positive values (metres), got {list(self.sigma_m)}")
        if not self.pixel_sigma > 0:
            raise ValueError(f"control_points.pixel_sigma must be positive (pixels), got {self.pixel_sigma}")
        if self.refine_intrinsics not in REFINE_INTRINSICS:
            raise ValueError(f"control_points.refine_intrinsics: {self.refine_intrinsics!r} is not one of "
                             f"{', '.join(REFINE_INTRINSICS)}")
        if self.max_iterations < 1:
            raise ValueError(f"control_points.max_iterations must be at least 1, got {self.max_iterations}")

    def __post_init__(self) -> None:
        self.check()


# ---------------------------------------------------------------------------------------- report


@dataclass
class ControlPointReport:
    """What the control-point adjustment did, in the control points' frame (metres).

    Attributes:
        method: how the model was georeferenced ("control points in bundle adjustment (...)", a
            Sim3 fallback, or "not georeferenced: ...").
        labels: (K,) the points used (measured in >= 2 registered images).
        roles: (K,) "control" or "check" ("sim3" in the fallback: every point fitted).
        num_views: (K,) registered images measuring each point (measurements that entered or would).
        reprojection_error_px: (K,) mean reprojection error of each point's measurements (pixels), at
            the adjusted point (control) or the triangulated one (check).
        residual_m: (K, 3) adjusted or triangulated position − surveyed position (control points: the
            fit; check points: independent errors).
        leave_one_out: label -> (3,) error of that control point when its adjustment held it out.
        sim3_leave_one_out: label -> (3,) its error when the Sim3 of the other control points,
            triangulated in the mapped model, is used instead (the method without the adjustment).
        world_from_model: the initial Sim3 (survey frame from the mapped model's frame).
        summary: the main adjustment's :class:`~photogram.ba.solver.BundleSummary` (None: none ran).
        warnings: bad or unused input, one line each, naming the point, image or line.
        skipped: label -> why the point is not used.
        options: the options used.
    """

    method: str
    labels: list[str] = field(default_factory=list)
    roles: list[str] = field(default_factory=list)
    num_views: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    reprojection_error_px: np.ndarray = field(default_factory=lambda: np.zeros(0))
    residual_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    leave_one_out: dict[str, np.ndarray] = field(default_factory=dict)
    sim3_leave_one_out: dict[str, np.ndarray] = field(default_factory=dict)
    world_from_model: object = None
    summary: object = None
    warnings: list[str] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    options: ControlPointOptions = field(default_factory=ControlPointOptions)

    @property
    def adjusted(self) -> bool:
        """True when the control points entered a bundle adjustment."""
        return self.summary is not None

    def _rows(self, role: str) -> np.ndarray:
        return np.array([k for k, r in enumerate(self.roles) if r == role], dtype=np.int64)

    def rmse(self, role: str = "check") -> tuple[np.ndarray, float]:
        """((3,) RMSE per axis, total RMSE) of the residuals of the points of ``role``, metres (NaN
        when there is none)."""
        return _rmse(self.residual_m[self._rows(role)])

    def leave_one_out_rmse(self, sim3: bool = False) -> tuple[np.ndarray, float]:
        """(per axis, total) RMSE of the leave-one-out errors (of the adjustment, or ``sim3``)."""
        errors = self.sim3_leave_one_out if sim3 else self.leave_one_out
        return _rmse(np.array(list(errors.values())).reshape(-1, 3))

    def table(self) -> list[str]:
        """The per-point table and the RMSE lines, as text lines."""
        lines = [f"  {'point':<8} {'role':<7} {'views':>5} {'reproj px':>9} {'dX m':>8} {'dY m':>8} {'dZ m':>8} "
                 f"{'|d| m':>8}"]
        for k, label in enumerate(self.labels):
            d = self.residual_m[k]
            lines.append(f"  {label:<8} {self.roles[k]:<7} {int(self.num_views[k]):>5} "
                         f"{self.reprojection_error_px[k]:>9.2f} {d[0]:>8.4f} {d[1]:>8.4f} {d[2]:>8.4f} "
                         f"{np.linalg.norm(d):>8.4f}")
        for role, what in (("control", "control points (fit)"), ("check", "check points"),
                           ("sim3", "points (Sim3 fit)")):
            if len(self._rows(role)):
                axes, total = self.rmse(role)
                lines.append(f"  RMSE {what}: x {axes[0]:.4f}, y {axes[1]:.4f}, z {axes[2]:.4f}, total {total:.4f} m")
        for name, errors, sim3 in (("in bundle adjustment", self.leave_one_out, False),
                                   ("Sim3 only (no adjustment)", self.sim3_leave_one_out, True)):
            if errors:
                axes, total = self.leave_one_out_rmse(sim3)
                lines.append(f"  leave-one-out RMSE, {name}: x {axes[0]:.4f}, y {axes[1]:.4f}, z {axes[2]:.4f}, "
                             f"total {total:.4f} m ({len(errors)} points)")
        return lines

    def to_dict(self) -> dict:
        """A JSON report section (``reports/gcp.json``; a table of points, the RMSEs, warnings)."""
        def vec(d) -> dict:
            d = np.asarray(d, dtype=np.float64)
            return {"dx_m": float(d[0]), "dy_m": float(d[1]), "dz_m": float(d[2]), "norm_m": float(np.linalg.norm(d))}

        doc: dict = {"title": "Ground control points", "method": self.method,
                     "control_points": int(sum(r == "control" for r in self.roles)),
                     "check_points": int(sum(r == "check" for r in self.roles)),
                     "sigma_m": list(self.options.sigma_m), "pixel_sigma": self.options.pixel_sigma,
                     "fixed": self.options.fixed}
        for role in ("check", "control", "sim3"):
            if len(self._rows(role)):
                axes, total = self.rmse(role)
                doc[f"{role}_rmse_m"] = total
                doc.update({f"{role}_rmse_{a}_m": float(v) for a, v in zip("xyz", axes, strict=True)})
        if self.leave_one_out:
            doc["leave_one_out_rmse_m"] = self.leave_one_out_rmse()[1]
        if self.sim3_leave_one_out:
            doc["sim3_leave_one_out_rmse_m"] = self.leave_one_out_rmse(sim3=True)[1]
        doc["points"] = [{"label": label, "role": self.roles[k], "views": int(self.num_views[k]),
                          "reprojection_px": float(self.reprojection_error_px[k]), **vec(self.residual_m[k])}
                         for k, label in enumerate(self.labels)]
        if self.leave_one_out:
            doc["leave_one_out"] = [{"label": label, **vec(d), **({"sim3_norm_m": float(np.linalg.norm(
                self.sim3_leave_one_out[label]))} if label in self.sim3_leave_one_out else {})}
                for label, d in self.leave_one_out.items()]
        doc["table"] = self.table()
        if self.warnings:
            doc["warnings"] = list(self.warnings)
        if self.skipped:
            doc["skipped"] = dict(self.skipped)
        if self.world_from_model is not None:
            sim = self.world_from_model
            doc["world_from_model"] = {"scale": sim.scale, "rotation": sim.rotation.tolist(),
                                       "translation": sim.translation.tolist()}
        if self.summary is not None:
            doc["bundle_adjustment"] = str(self.summary)
        return doc


def _rmse(d: np.ndarray) -> tuple[np.ndarray, float]:
    d = np.asarray(d, dtype=np.float64).reshape(-1, 3)
    if not len(d):
        return np.full(3, np.nan), float("nan")
    return np.sqrt(np.mean(d ** 2, axis=0)), float(np.sqrt(np.mean(np.sum(d ** 2, axis=1))))


# ----------------------------------------------------------------------------------- measurements


@dataclass
class _Marks:
    """The usable measurements: labels (K,), survey (K, 3), and per measurement (N,) its point (index
    into labels), its image (index into the model arrays' images) and its pixel (N, 2)."""

    labels: list[str]
    survey: np.ndarray
    point: np.ndarray
    image: np.ndarray
    pixels: np.ndarray

    def views(self) -> np.ndarray:
        return np.bincount(self.point, minlength=len(self.labels))


def _gather(reconstruction, image_ids: np.ndarray, gcps) -> tuple[_Marks, list[str], dict[str, str]]:
    """The measurements of ``gcps`` in the registered images (matched by name or name without
    extension); warnings for images not in the model, and points measured in fewer than 2."""
    index = {int(i): k for k, i in enumerate(image_ids)}
    by_key: dict[str, int] = {}
    for image_id, im in reconstruction.images.items():
        if int(image_id) in index:
            by_key[im.name] = index[int(image_id)]
            by_key.setdefault(Path(im.name).stem, index[int(image_id)])
    known = {im.name for im in reconstruction.images.values()} | {Path(im.name).stem
                                                                   for im in reconstruction.images.values()}
    warnings, skipped = [], {}
    labels, survey, point, image, pixels = [], [], [], [], []
    for label, reference in gcps.references.items():
        seen: dict[int, np.ndarray] = {}
        for key, xy in gcps.measurements.get(label, {}).items():
            if key not in by_key:
                why = "is not registered in the model" if key in known else "is not an image of the model"
                warnings.append(f"control point {label}: image {key} {why}; its measurement is not used")
                continue
            xy = np.asarray(xy, dtype=np.float64).reshape(2)
            if not np.all(np.isfinite(xy)):
                warnings.append(f"control point {label}: non-finite measurement in image {key}; not used")
                continue
            seen[by_key[key]] = xy
        if len(seen) < 2:
            skipped[label] = f"measured in {len(seen)} registered image(s); 2 needed"
            warnings.append(f"control point {label}: {skipped[label]}; not used")
            continue
        k = len(labels)
        labels.append(label)
        survey.append(np.asarray(reference, dtype=np.float64).reshape(3))
        point += [k] * len(seen)
        image += list(seen)
        pixels += list(seen.values())
    marks = _Marks(labels, np.array(survey).reshape(-1, 3), np.array(point, dtype=np.int64),
                   np.array(image, dtype=np.int64), np.array(pixels).reshape(-1, 2))
    return marks, warnings, skipped


def _image_cameras(cameras, image_camera: np.ndarray) -> list:
    return [cameras[int(c)] for c in image_camera]


def _triangulate(cameras, image_camera, rotations, translations, marks: _Marks, rows: np.ndarray) -> np.ndarray:
    """(len(rows), 3) the points ``rows`` of ``marks`` triangulated from their measurements (NaN on failure)."""
    from photogram.geometry.triangulation import triangulate_points

    rows = np.asarray(rows, dtype=np.int64)
    if not len(rows):
        return np.zeros((0, 3))
    local = np.full(len(marks.labels), -1, dtype=np.int64)
    local[rows] = np.arange(len(rows))
    use = local[marks.point] >= 0
    views = np.unique(marks.image[use])  # only the images that measure them
    view_of = np.full(len(rotations), -1, dtype=np.int64)
    view_of[views] = np.arange(len(views))
    pixels = np.full((len(rows), len(views), 2), np.nan)
    pixels[local[marks.point[use]], view_of[marks.image[use]]] = marks.pixels[use]
    P = np.concatenate([rotations[views], translations[views][:, :, None]], axis=2)
    return triangulate_points(_image_cameras(cameras, image_camera[views]), P, pixels)


def _reprojection(cameras, image_camera, rotations, translations, marks: _Marks, xyz: np.ndarray) -> np.ndarray:
    """(K,) mean reprojection error (pixels) of each point's measurements at positions ``xyz`` (K, 3)."""
    p = np.einsum("nij,nj->ni", rotations[marks.image], xyz[marks.point]) + translations[marks.image]
    err = np.full(len(marks.point), np.nan)
    cam = image_camera[marks.image]
    for c in np.unique(cam):  # a loop over cameras, not measurements
        sel = cam == c
        err[sel] = np.linalg.norm(cameras[int(c)].img_from_cam(p[sel]) - marks.pixels[sel], axis=1)
    total = np.bincount(marks.point, weights=np.nan_to_num(err, nan=0.0), minlength=len(marks.labels))
    return total / np.maximum(marks.views(), 1)


def fixes_gauge(survey: np.ndarray, options: ControlPointOptions) -> bool:
    """True when control points at ``survey`` (n, 3) fix a similarity: at least 3, not on one line
    (their spread across the best line exceeds 3 σ, or a relative 1e-6 when fixed)."""
    survey = np.asarray(survey, dtype=np.float64).reshape(-1, 3)
    if len(survey) < 3:
        return False
    spread = np.linalg.svd(survey - survey.mean(axis=0), compute_uv=False) / np.sqrt(len(survey))
    tolerance = 1e-6 * spread[0] if options.fixed else 3.0 * max(options.sigma_m)
    return bool(spread[1] > max(tolerance, 1e-12))


# ------------------------------------------------------------------------------------- adjustment


@dataclass
class _Model:
    """A model as flat arrays (the adjustment's state): its cameras, the images' camera index and
    poses, the tie points and their observations (from :meth:`Reconstruction.to_arrays`)."""

    cameras: list
    image_camera: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    points: np.ndarray
    obs_image: np.ndarray
    obs_point: np.ndarray
    observations: np.ndarray

    def moved(self, sim) -> _Model:
        """The model mapped by the Sim3 ``sim`` (new_world_from_world): X' = s R X + t, and poses whose
        projections are unchanged (R' = R_c Rᵀ, t' = s t_c − R' t)."""
        R = self.rotations @ sim.rotation.T
        t = sim.scale * self.translations - np.einsum("nij,j->ni", R, sim.translation)
        return _Model(self.cameras, self.image_camera, R, t, sim.apply(self.points) if len(self.points) else
                      self.points.copy(), self.obs_image, self.obs_point, self.observations)


def _adjust(model: _Model, marks: _Marks, control: np.ndarray, start: np.ndarray, prior: np.ndarray,
            options: ControlPointOptions, ba_options, fixed_groups: set[str]):
    """One adjustment of ``model`` with the control points ``control`` (indices into ``marks``) as
    extra points starting at ``start`` (n, 3) with priors at ``prior`` (n, 3) (or fixed there).
    Returns (the solved BundleProblem; its points beyond the model's are the control points, the
    BundleSummary)."""
    from photogram.ba.problem import BundleProblem
    from photogram.ba.solver import bundle_adjust

    local = np.full(len(marks.labels), -1, dtype=np.int64)
    local[control] = np.arange(len(control))
    use = local[marks.point] >= 0
    P0, M0 = len(model.points), len(model.observations)
    problem = BundleProblem(
        model.cameras, model.image_camera, model.rotations, model.translations,
        np.vstack([model.points, prior if options.fixed else start]),
        np.concatenate([model.obs_image, marks.image[use]]),
        np.concatenate([model.obs_point, P0 + local[marks.point[use]]]),
        np.vstack([model.observations, marks.pixels[use]]),
        fixed_intrinsics=[set(fixed_groups) for _ in model.cameras],
        observation_sigma=np.concatenate([np.ones(M0), np.full(int(use.sum()), options.pixel_sigma)]))
    gcp = P0 + np.arange(len(control))
    if options.fixed:
        problem.fixed_points[gcp] = True
    else:
        problem.add_point_priors(gcp, prior, np.diag(np.square(np.asarray(options.sigma_m, dtype=np.float64))))
    summary = bundle_adjust(problem, ba_options)
    return problem, summary


def _fixed_groups(options: ControlPointOptions, refine_focal: bool, refine_principal_point: bool,
                  refine_extra: bool) -> set[str]:
    if options.refine_intrinsics == "fixed":
        refine_focal = refine_principal_point = refine_extra = False
    elif options.refine_intrinsics == "refine":
        refine_focal = refine_extra = True
    return {g for g, refine in (("focal", refine_focal), ("principal_point", refine_principal_point),
                                ("extra", refine_extra)) if not refine}


def adjust_with_control_points(reconstruction, gcps, options: ControlPointOptions | None = None, ba_options=None,
                               refine_focal: bool = False, refine_principal_point: bool = False,
                               refine_extra: bool = False) -> ControlPointReport:
    """Georeference a model by its ground control points inside bundle adjustment, in place.

    The control points (all usable points but ``options.checkpoints``) are triangulated with the
    model's cameras, the model is mapped onto them by a Sim3 (Umeyama), then adjusted with them as
    extra points with priors (or fixed); the check points are triangulated with the adjusted cameras
    and compared with the survey (see the module docstring). With fewer than 3 non-collinear control
    points the model is only mapped by the Sim3 of all usable points (a warning says so), or left as
    it is when even that is not possible; bad input (images not in the model, points measured in
    fewer than 2 registered images, unknown check-point labels) gives warnings naming it.

    Args:
        reconstruction: the model (any frame); its poses, points and cameras are updated, and it ends
            in the control points' frame (metres).
        gcps: :class:`photogram.georef.GroundControl` (``read_gcp_file``).
        options: :class:`ControlPointOptions`.
        ba_options: :class:`~photogram.ba.solver.BundleOptions` of the adjustments (its
            ``max_iterations`` is replaced by ``options.max_iterations``); default Cauchy loss of 1 px.
        refine_focal, refine_principal_point, refine_extra: the intrinsic groups the mapping refined
            (used as they are with ``options.refine_intrinsics`` "mapping").
    Returns:
        :class:`ControlPointReport` (residuals in the survey's units).
    """
    import dataclasses

    from photogram.ba.reconstruction import write_back
    from photogram.ba.solver import BundleOptions
    from photogram.geometry.rigid import Sim3, umeyama
    from photogram.robust.losses import RobustLoss

    options = options or ControlPointOptions()
    ba_options = ba_options or BundleOptions(loss=RobustLoss("cauchy", 1.0))
    ba_options = dataclasses.replace(ba_options, max_iterations=options.max_iterations)
    fixed_groups = _fixed_groups(options, refine_focal, refine_principal_point, refine_extra)
    a = reconstruction.to_arrays()
    marks, warnings, skipped = _gather(reconstruction, a.image_ids, gcps)
    for label in options.checkpoints:
        if label not in gcps.references:
            warnings.append(f"check point {label} is not in the GCP file (labels: {', '.join(gcps.references)})")
    for line in warnings:
        logger.warning("%s", line)
    model = _Model([c.copy() for c in a.cameras], a.image_camera, a.rotations, a.translations, a.points, a.obs_image,
                   a.obs_point, a.observations)
    check_set = set(options.checkpoints)
    roles = ["check" if label in check_set else "control" for label in marks.labels]
    control = np.array([k for k, r in enumerate(roles) if r == "control"], dtype=np.int64)
    check = np.array([k for k, r in enumerate(roles) if r == "check"], dtype=np.int64)
    everything = np.arange(len(marks.labels))
    triangulated = _triangulate(model.cameras, model.image_camera, model.rotations, model.translations, marks,
                                everything)
    failed = ~np.all(np.isfinite(triangulated), axis=1)
    for k in np.flatnonzero(failed):
        skipped[marks.labels[k]] = "triangulation failed"
        warnings.append(f"control point {marks.labels[k]}: its triangulation failed; not used")
    control, check = control[~failed[control]], check[~failed[check]]
    report = ControlPointReport("", warnings=warnings, skipped=skipped, options=options)
    sim3_loo = _sim3_leave_one_out(triangulated, marks.survey, control)
    report.sim3_leave_one_out = {marks.labels[k]: d for k, d in sim3_loo.items()}

    if not fixes_gauge(marks.survey[control], options):
        names = ", ".join(marks.labels[k] for k in control) or "none"
        return _fallback(reconstruction, a, model, marks, np.concatenate([control, check]), triangulated, report,
                         f"the adjustment needs at least 3 non-collinear control points to fix the gauge, got "
                         f"{len(control)} ({names}{', on one line' if len(control) >= 3 else ''})")

    origin = marks.survey[control].mean(axis=0)
    local_survey = marks.survey - origin
    sim = umeyama(triangulated[control], local_survey[control])
    start = model.moved(sim)
    problem, summary = _adjust(start, marks, control, sim.apply(triangulated[control]), local_survey[control],
                               options, ba_options, fixed_groups)
    if not (np.isfinite(summary.final_cost) and summary.final_cost <= summary.initial_cost):
        return _fallback(reconstruction, a, model, marks, np.concatenate([control, check]), triangulated, report,
                         f"the control-point adjustment failed ({summary})")
    P0 = len(model.points)
    adjusted = _Model(problem.cameras, model.image_camera, problem.rotations, problem.translations,
                      problem.points[:P0], model.obs_image, model.obs_point, model.observations)
    xyz = np.full((len(marks.labels), 3), np.nan)
    xyz[control] = problem.points[P0:]
    xyz[check] = _triangulate(adjusted.cameras, adjusted.image_camera, adjusted.rotations, adjusted.translations,
                              marks, check)
    for k in check[~np.all(np.isfinite(xyz[check]), axis=1)]:
        skipped[marks.labels[k]] = "its triangulation with the adjusted cameras failed"
        report.warnings.append(f"check point {marks.labels[k]}: {skipped[marks.labels[k]]}; not checked")
    check = check[np.all(np.isfinite(xyz[check]), axis=1)]
    used = np.sort(np.concatenate([control, check]))
    _fill_report(report, marks, roles, used, xyz, local_survey, adjusted)
    kind = "fixed" if options.fixed else ("weighted, sigma " + "/".join(f"{s:g}" for s in options.sigma_m) + " m")
    report.method = (f"control points in bundle adjustment ({len(control)} {kind}, measurements sigma "
                     f"{options.pixel_sigma:g} px; {len(check)} check points)")
    report.world_from_model = Sim3(1.0, np.eye(3), origin) * sim
    report.summary = summary
    if options.leave_one_out:
        for k in control:
            others = control[control != k]
            if not fixes_gauge(marks.survey[others], options):
                report.warnings.append(f"leave-one-out: without {marks.labels[k]} the other control points do not "
                                       "fix the gauge; not checked")
                continue
            sim_k = umeyama(triangulated[others], local_survey[others])
            problem_k, _ = _adjust(model.moved(sim_k), marks, others, sim_k.apply(triangulated[others]),
                                   local_survey[others], options, ba_options, fixed_groups)
            X = _triangulate(problem_k.cameras, model.image_camera, problem_k.rotations, problem_k.translations, marks,
                             np.array([k]))[0]
            if np.all(np.isfinite(X)):
                report.leave_one_out[marks.labels[k]] = X - local_survey[k]
            else:
                report.warnings.append(f"leave-one-out: {marks.labels[k]} could not be triangulated; not checked")
    # the model, back in the survey frame
    shift = Sim3(1.0, np.eye(3), origin)
    final = adjusted.moved(shift)
    write_back(reconstruction, a, final)
    return report


def _sim3_leave_one_out(triangulated: np.ndarray, survey: np.ndarray, control: np.ndarray) -> dict[int, np.ndarray]:
    """Each control point's error under the Sim3 of the other control points (none below 4 points)."""
    from photogram.geometry.rigid import umeyama

    out = {}
    if len(control) < 4:
        return out
    for k in control:
        others = control[control != k]
        try:
            out[int(k)] = umeyama(triangulated[others], survey[others]).apply(triangulated[k][None])[0] - survey[k]
        except ValueError:
            continue
    return out


def _fill_report(report: ControlPointReport, marks: _Marks, roles: list[str], used: np.ndarray, xyz: np.ndarray,
                 survey: np.ndarray, model: _Model) -> None:
    reproj = _reprojection(model.cameras, model.image_camera, model.rotations, model.translations, marks,
                           np.nan_to_num(xyz))
    report.labels = [marks.labels[k] for k in used]
    report.roles = [roles[k] for k in used]
    report.num_views = marks.views()[used]
    report.reprojection_error_px = reproj[used]
    report.residual_m = xyz[used] - survey[used]


def _fallback(reconstruction, a, model: _Model, marks: _Marks, points: np.ndarray, triangulated: np.ndarray,
              report: ControlPointReport, why: str) -> ControlPointReport:
    """No adjustment (``why``): the Sim3 of every usable point (control and check) is applied, with
    each point's leave-one-out error when there are 4 or more; without 3 usable points the model is
    left as it is."""
    from photogram.ba.reconstruction import write_back
    from photogram.geometry.rigid import umeyama

    points = np.sort(np.asarray(points, dtype=np.int64))
    report.warnings.append(f"{why}; falling back to a Sim3 onto the {len(points)} usable control and check points")
    logger.warning("%s", report.warnings[-1])
    try:
        sim = umeyama(triangulated[points], marks.survey[points])
    except ValueError as err:
        report.method = f"not georeferenced: {why}; no Sim3 either ({err})"
        report.warnings.append(report.method)
        return report
    moved = model.moved(sim)
    loo = _sim3_leave_one_out(triangulated, marks.survey, points)
    xyz = sim.apply(triangulated)
    _fill_report(report, marks, ["sim3"] * len(marks.labels), points, xyz, marks.survey, moved)
    if loo:  # the independent figures: each point's error when left out of the Sim3
        report.residual_m = np.array([loo[int(k)] for k in points])
        report.method = f"Sim3 to control and check points (fallback: {why}); residuals leave-one-out"
    else:
        report.method = f"Sim3 to control and check points (fallback: {why}); residuals of the fit"
    report.world_from_model = sim
    write_back(reconstruction, a, moved)
    return report

