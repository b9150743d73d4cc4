"""What a report shows, gathered from a workspace (database, models, stage records, reports/*.json).

Everything is read, nothing is recomputed, so a report of a failed or partial run still shows what
exists (features and matches without a model, a model without ground truth, ...). Each optional part
that cannot be read (a stage record, a report document, a dense cloud) is recorded in
:attr:`ReportData.problems` with the reason instead of failing.

A database or a model that exists but cannot be read is different: a page built without it would say
"0 models" and give a wrong cause, so it is recorded in :attr:`ReportData.unreadable` with the file,
the problem and how to recover, and :func:`photogram.report.write_report` refuses to write a page
(:class:`UnreadableWorkspaceError`).
"""

from __future__ import annotations

import json
import logging
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from photogram.io.workspace import Workspace
from photogram.scene.reconstruction import Reconstruction

logger = logging.getLogger(__name__)


class UnreadableWorkspaceError(ValueError):
    """The workspace's database or one of its models exists but cannot be read (the message names the
    file, the problem and how to recover); no report is written."""


@dataclass
class ImageRow:
    """One image of the per-image table."""

    image_id: int
    name: str
    camera_id: int
    features: int = 0
    matches: int = 0  # putative matches summed over the image's pairs
    inliers: int = 0  # verified inlier matches summed over the image's pairs
    verified_pairs: int = 0
    model: int | None = None  # index of the model holding it
    order: int | None = None  # registration order in that model (1-based)
    observations: int = 0
    reprojection_error_px: float | None = None
    reason: str | None = None  # why it is not registered


@dataclass
class ReportData:
    """The content of a workspace's report.

    Attributes:
        root: workspace folder.
        images: per-image rows, by image id.
        pair_inliers: (I, I) symmetric matrix of verified inliers, rows in ``sorted(images)`` order.
        models: the sparse models (largest first) as read from ``sparse/<k>/``.
        mapping: ``reports/mapping.json`` (seconds and peak memory per stage, unregistered reasons...).
        stages: ``stages.json`` records.
        sections: other ``reports/<name>.json`` documents by name (evaluation, classical, thermal,
            dense, radiance, ...), shown when present.
        pictures: PNG/JPEG files under ``reports/`` (shown in the section their name starts with).
        problems: optional parts that could not be read, and why (the page lists them).
        unreadable: the database or models that exist but cannot be read: one message each, naming the
            file, the problem and the recovery. A report of such a workspace would be wrong, so
            :func:`photogram.report.write_report` raises :class:`UnreadableWorkspaceError` instead.
    """

    root: Path
    images: dict[int, ImageRow] = field(default_factory=dict)
    pair_inliers: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))
    models: list[Reconstruction] = field(default_factory=list)
    mapping: dict[str, Any] = field(default_factory=dict)
    stages: dict[str, Any] = field(default_factory=dict)
    sections: dict[str, Any] = field(default_factory=dict)
    pictures: list[Path] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    unreadable: list[str] = field(default_factory=list)

    @property
    def num_registered(self) -> int:
        return sum(1 for row in self.images.values() if row.model is not None)

    def summary(self) -> dict[str, Any]:
        """The headline figures: images, points, observations, track length, reprojection error."""
        model = self.models[0] if self.models else None
        errors = model.reprojection_errors() if model is not None and model.points3d else np.zeros(0)
        return {
            "images": len(self.images),
            "registered (largest model)": len(model.registered_image_ids()) if model is not None else 0,
            "models": len(self.models),
            "points": len(model.points3d) if model is not None else 0,
            "observations": len(errors),
            "mean track length": model.mean_track_length() if model is not None and model.points3d else 0.0,
            "mean reprojection error (px)": float(np.mean(errors)) if len(errors) else None,
            "verified pairs": int(np.count_nonzero(np.triu(self.pair_inliers, 1))),
        }


def _read_json(path: Path, problems: list[str]) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        problems.append(f"{path.name}: unreadable ({err})")
        return None


def _database_part(ws: Workspace, data: ReportData) -> None:
    db = ws.db
    records = db.images()
    for image_id, record in records.items():
        data.images[image_id] = ImageRow(image_id, record.name, record.camera_id,
                                         features=db.num_keypoints(image_id) if db.has_keypoints(image_id) else 0)
    order = sorted(data.images)
    index = {image_id: k for k, image_id in enumerate(order)}
    data.pair_inliers = np.zeros((len(order), len(order)), dtype=np.int64)
    for (a, b), count in db.num_matches_per_pair().items():
        for i in (a, b):
            if i in data.images:
                data.images[i].matches += int(count)
    for (a, b), geometry in db.all_two_view_geometries().items():
        n = int(geometry.num_inliers)
        if n <= 0 or a not in index or b not in index:
            continue
        data.pair_inliers[index[a], index[b]] = data.pair_inliers[index[b], index[a]] = n
        for i in (a, b):
            data.images[i].inliers += n
            data.images[i].verified_pairs += 1


def _model_indices(root: Path) -> list[int]:
    """Indices k of the ``sparse/<k>/`` folders, ascending (as :meth:`Workspace.model_indices`)."""
    sparse = root / "sparse"
    if not sparse.is_dir():
        return []
    return sorted(int(p.name) for p in sparse.iterdir()
                  if p.is_dir() and p.name.isdigit() and str(int(p.name)) == p.name)


def _models_part(root: Path, data: ReportData) -> None:
    from photogram.io.colmap_model import read_model

    for k in _model_indices(root):
        try:
            data.models.append(read_model(root / "sparse" / str(k)))
        except (OSError, ValueError) as err:
            data.unreadable.append(f"model sparse/{k} is unreadable: {_one_line(err)}; re-run `photogram map "
                                   f"{root}` to rebuild the models from the database")
    by_name = {row.name: row for row in data.images.values()}
    order = data.mapping.get("registration_order", {})
    for k, model in enumerate(data.models):
        position = {name: n + 1 for n, name in enumerate(order.get(str(k), []))}
        counts, sums, slot = np.zeros(0), np.zeros(0), {}
        if model.points3d:
            arrays = model.to_arrays()
            errors = model.reprojection_errors()  # in the order of arrays.obs_image
            counts = np.bincount(arrays.obs_image, minlength=len(arrays.image_ids))
            sums = np.bincount(arrays.obs_image, weights=errors, minlength=len(arrays.image_ids))
            slot = {int(i): n for n, i in enumerate(arrays.image_ids)}
        for image_id in model.registered_image_ids():
            image = model.images[image_id]
            row = by_name.get(image.name) or data.images.setdefault(
                image_id, ImageRow(image_id, image.name, image.camera_id))
            row.model, row.order = k, position.get(image.name)
            n = slot.get(int(image_id))
            if n is not None and counts[n]:
                row.observations = int(counts[n])
                row.reprojection_error_px = float(sums[n] / counts[n])
    for name, reason in (data.mapping.get("unregistered") or {}).items():
        if name in by_name and by_name[name].model is None:
            by_name[name].reason = reason


def gather_report_data(workspace: str | Path) -> ReportData:
    """Read everything a report shows from ``workspace`` (see :class:`ReportData`).

    A database or model that exists but cannot be read is recorded in :attr:`ReportData.unreadable`
    (not raised: the caller decides; :func:`photogram.report.write_report` raises).

    Raises:
        FileNotFoundError: ``workspace`` is not a folder.
    """
    root = Path(workspace)
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such workspace folder")
    data = ReportData(root)
    reports = root / "reports"
    if (reports / "mapping.json").is_file():
        data.mapping = _read_json(reports / "mapping.json", data.problems) or {}
    if (root / "stages.json").is_file():
        data.stages = (_read_json(root / "stages.json", data.problems) or {}).get("stages", {})
    database = root / Workspace.DATABASE_NAME
    database_error: Exception | None = None
    if database.is_file():
        try:
            with Workspace(root, readonly=True) as ws:
                _database_part(ws, data)
        except (OSError, ValueError, sqlite3.Error) as err:
            database_error = err
            data.images.clear()  # a part read before the failure would show wrong counts
            data.pair_inliers = np.zeros((0, 0), dtype=np.int64)
    else:
        data.problems.append("no database.db: the features stage has not run")
    _models_part(root, data)
    if database_error is not None:
        text = _one_line(database_error)
        if str(database) not in text:
            text = f"{database}: {text}"
        if data.models and not data.unreadable:
            recovery = ("the models in sparse/ are intact — move database.db aside and re-run "
                        "`photogram reconstruct` to rebuild it")
        else:
            recovery = "move database.db aside and re-run `photogram reconstruct` to rebuild it"
        data.unreadable.insert(0, f"the database is unreadable: {text}; {recovery}")
    if reports.is_dir():
        for path in sorted(reports.glob("*.json")):
            if path.stem != "mapping":
                section = _read_json(path, data.problems)
                if section is not None:
                    data.sections[path.stem] = section
        data.pictures = sorted(p for p in reports.rglob("*") if p.suffix.lower() in (".png", ".jpg", ".jpeg"))
    if not data.models and data.images and not data.unreadable:
        data.problems.append(_why_no_model(data))
    return data


def _one_line(err: BaseException) -> str:
    """The message of ``err`` on one line."""
    return " ".join(str(err).split()) or type(err).__name__


def _why_no_model(data: ReportData) -> str:
    """The most likely reason that no model exists, from what the stages left."""
    if not any(row.features for row in data.images.values()):
        return "no model: no image has features"
    if "matching" not in data.stages or not data.stages["matching"].get("done"):
        return "no model: the matching stage has not finished"
    if not np.any(data.pair_inliers):
        return "no model: no image pair passed geometric verification (no verified pairs)"
    if "mapping" not in data.stages:
        return "no model: the mapping stage has not run"
    return "no model: the mapper found no initial pair it could reconstruct"
