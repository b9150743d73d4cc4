"""The project folder every pipeline stage reads from and writes to, and the atomic-write helpers.

Layout::

    root/
      database.db     COLMAP feature database (:class:`~photogram.io.colmap_db.ColmapDatabase`)
      sparse/<k>/     sparse models, k = 0, 1, ... (COLMAP's layout)
      logs/           run logs
      reports/        HTML reports and plots
      stages.json     stage records: per stage, the config hash it last completed with
      project.json    the image folder and the images (name -> bytes) the workspace belongs to
      .lock           held (POSIX record lock) by the one photogram process that works on it; its PID inside

A stage is resumable through its record: it calls ``ws.is_done(stage, h)`` with ``h = config_hash(config)``
and skips its work when true; otherwise it calls ``ws.mark_started(stage, h)``, does its work, and calls
``ws.mark_done(stage, h)`` last. A crash in between leaves the stage not done. ``stages.json`` is
rewritten atomically (temporary file, fsync, ``os.replace``) under a lock file, so concurrent processes
never see or leave a half-written record.

Every file artifact should be written through :func:`atomic_write_bytes`, :func:`atomic_write_text` or
:func:`atomic_writer`: the target either keeps its old content or gets the whole new content, never a
prefix, and no temporary file is left behind when the writer raises.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import enum
import hashlib
import json
import math
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from photogram.io.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text, atomic_writer
from photogram.io.colmap_db import ColmapDatabase

try:  # POSIX advisory locks; elsewhere the stage file is still written atomically, just not locked
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "STAGES_FILE_VERSION",
    "Workspace",
    "WorkspaceBusyError",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "atomic_writer",
    "config_hash",
    "is_workspace",
]

STAGES_FILE_VERSION = 1
"""Format version of ``stages.json``."""


# ---------------------------------------------------------------------------------------------- atomic writes


def _canonical(obj: Any, where: str) -> Any:
    """A JSON-able form of ``obj`` that is the same for equal configurations."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, enum.Enum):
        return _canonical(obj.value, where)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        if math.isnan(value) or math.isinf(value):
            return repr(value)  # "nan", "inf", "-inf": JSON has no such numbers
        if value.is_integer() and abs(value) < 2**53:
            return int(value)  # 1.0 and 1 configure the same thing
        return value
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _canonical(getattr(obj, f.name), f"{where}.{f.name}") for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        out = {}
        for key, value in obj.items():
            if not isinstance(key, (str, int, enum.Enum)):
                raise TypeError(f"config_hash: {where} has a key of type {type(key).__name__}; use str keys")
            k = str(_canonical(key, where))
            if k in out:
                raise TypeError(f"config_hash: {where} has two keys that both read {k!r}")
            out[k] = _canonical(value, f"{where}[{k!r}]")
        return out
    if isinstance(obj, (list, tuple)):
        return [_canonical(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, (set, frozenset)):
        items = [_canonical(v, where) for v in obj]
        return sorted(items, key=lambda v: json.dumps(v, sort_keys=True))
    if isinstance(obj, np.ndarray):
        return {"__ndarray__": _canonical(obj.tolist(), where), "shape": list(obj.shape)}
    raise TypeError(f"config_hash: cannot hash {where} of type {type(obj).__name__}")


def config_hash(obj: Any) -> str:
    """A stable hash of a configuration: sha256 hex of its canonical, key-sorted JSON.

    Accepts (nested) dataclasses, mappings with string keys, lists, tuples, sets, enums, paths, numpy
    scalars and arrays, and JSON scalars. Dataclasses hash like the dict of their fields, so the hash
    changes when a value changes and stays the same across runs, processes and Python versions
    (integral floats hash as the integer: ``1.0`` and ``1`` are the same setting).

    Raises:
        TypeError: a value of another type, named with its place in the object.
    """
    canonical = _canonical(obj, "config")
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------------------------------- workspace


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def is_workspace(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` is a photogram workspace folder (it holds the database)."""
    return (Path(path) / Workspace.DATABASE_NAME).is_file()


class Workspace:
    """The project folder: the COLMAP database, sparse models, logs, reports and stage records.

    ``Workspace(root)`` creates what is missing (the folders and an empty COLMAP database); an existing
    workspace is opened as it is. With ``readonly=True`` nothing is created or written and ``root`` must
    be an existing workspace; ``must_exist=True`` (the stage commands after the first) requires that too.

    Attributes:
        root: the folder.
        database_path, sparse_root, logs_dir, reports_dir, stages_path: the paths of the layout.
    Raises:
        PermissionError: ``root`` (or the folder it would be made in) is not writable.
        FileNotFoundError: ``readonly`` or ``must_exist``, and ``root`` is not a workspace.
        NotADirectoryError: ``root`` is a file.
    """

    DATABASE_NAME = "database.db"
    STAGES_NAME = "stages.json"
    PROJECT_NAME = "project.json"
    LOCK_NAME = ".lock"

    def __init__(self, root: str | os.PathLike[str], *, readonly: bool = False, must_exist: bool = False) -> None:
        self.root = Path(root)
        self.readonly = bool(readonly)
        self.database_path = self.root / self.DATABASE_NAME
        self.sparse_root = self.root / "sparse"
        self.logs_dir = self.root / "logs"
        self.reports_dir = self.root / "reports"
        self.stages_path = self.root / self.STAGES_NAME
        self._lock_path = self.root / ".stages.lock"
        self.project_path = self.root / self.PROJECT_NAME
        self._db: ColmapDatabase | None = None
        if self.root.exists() and not self.root.is_dir():
            raise NotADirectoryError(f"{self.root}: workspace path is a file, not a folder")
        if (self.readonly or must_exist) and not self.database_path.is_file():
            raise FileNotFoundError(f"{self.root}: not a photogram workspace (no {self.DATABASE_NAME}); make one "
                                    f"with `photogram reconstruct IMAGES -o {self.root}` (or `photogram features "
                                    f"IMAGES -o {self.root}`)")
        if self.readonly:
            return
        self._create()

    def _create(self) -> None:
        if not self.root.exists():
            parent = self.root.parent
            try:
                self.root.mkdir(parents=True, exist_ok=True)
            except PermissionError as exc:
                raise PermissionError(f"{self.root}: cannot create the workspace folder, {parent} is not "
                                      "writable") from exc
            except OSError as exc:
                raise OSError(f"{self.root}: cannot create the workspace folder: {exc}") from exc
        if not os.access(self.root, os.W_OK | os.X_OK):
            raise PermissionError(f"{self.root}: workspace folder is not writable (open it with readonly=True "
                                  "to read it)")
        try:
            for folder in (self.sparse_root, self.logs_dir, self.reports_dir):
                folder.mkdir(exist_ok=True)
        except PermissionError as exc:
            raise PermissionError(f"{self.root}: workspace folder is not writable: {exc}") from exc
        except OSError as exc:
            raise OSError(f"{self.root}: cannot create the workspace layout: {exc}") from exc
        # Create (or bring up to date) the COLMAP schema now, so that every later reader finds it.
        ColmapDatabase(self.database_path).close()

    def __repr__(self) -> str:
        return f"Workspace({str(self.root)!r}{', readonly' if self.readonly else ''})"

    # ------------------------------------------------------------------ database

    @property
    def db(self) -> ColmapDatabase:
        """The workspace's database connection, opened on first use and closed by :meth:`close`."""
        if self._db is None:
            self._db = ColmapDatabase(self.database_path, readonly=self.readonly)
        return self._db

    def open_database(self, *, readonly: bool | None = None) -> ColmapDatabase:
        """A new connection to the database (the caller closes it; use it as a context manager)."""
        return ColmapDatabase(self.database_path, readonly=self.readonly if readonly is None else readonly)

    def close(self) -> None:
        """Close the connection behind :attr:`db` (harmless if none is open)."""
        if self._db is not None:
            self._db.close()
            self._db = None

    def __enter__(self) -> Workspace:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ sparse models

    def model_indices(self) -> list[int]:
        """Indices k of the existing ``sparse/<k>/`` folders, ascending."""
        if not self.sparse_root.is_dir():
            return []
        return sorted(int(p.name) for p in self.sparse_root.iterdir()
                      if p.is_dir() and p.name.isdigit() and str(int(p.name)) == p.name)

    def next_model_index(self) -> int:
        """One more than the largest existing model index (0 when there is none)."""
        indices = self.model_indices()
        return indices[-1] + 1 if indices else 0

    def sparse_dir(self, k: int, *, create: bool = True) -> Path:
        """The folder ``sparse/<k>/`` of model k (created unless ``create`` is False or the workspace is read-only)."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise ValueError(f"model index must be a non-negative integer, got {k!r}")
        path = self.sparse_root / str(int(k))
        if create and not self.readonly:
            try:
                path.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise type(exc)(f"{path}: cannot create the model folder: {exc}") from exc
        return path

    # ------------------------------------------------------------------ stage records

    @contextlib.contextmanager
    def _stages_lock(self) -> Iterator[None]:
        if fcntl is None:
            yield
            return
        try:
            fd = os.open(self._lock_path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise type(exc)(f"{self._lock_path}: cannot lock the stage records: {exc}") from exc
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)  # releases the lock

    def _read_stages(self) -> dict[str, dict[str, Any]]:
        try:
            text = self.stages_path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return {}
        except OSError as exc:
            raise type(exc)(f"{self.stages_path}: cannot read the stage records: {exc}") from exc
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{self.stages_path}: stage records are not valid JSON ({exc}); delete the file to "
                             "rerun every stage") from exc
        if not isinstance(data, dict) or not isinstance(data.get("stages"), dict):
            raise ValueError(f"{self.stages_path}: not a photogram stage record (no 'stages' object)")
        version = data.get("version")
        if version != STAGES_FILE_VERSION:
            raise ValueError(f"{self.stages_path}: stage record version {version!r}, this photogram reads "
                             f"version {STAGES_FILE_VERSION}")
        for name, record in data["stages"].items():
            if not isinstance(record, dict) or not isinstance(record.get("config_hash"), str):
                raise ValueError(f"{self.stages_path}: stage {name!r} has a malformed record")
        return data["stages"]

    def _update_stages(self, stage: str, record: dict[str, Any] | None) -> None:
        if self.readonly:
            raise PermissionError(f"{self.root}: the workspace was opened read-only")
        if not isinstance(stage, str) or not stage:
            raise ValueError(f"stage name must be a non-empty string, got {stage!r}")
        with self._stages_lock():
            stages = self._read_stages()
            if record is None:
                stages.pop(stage, None)
            else:
                stages[stage] = record
            atomic_write_json(self.stages_path, {"version": STAGES_FILE_VERSION, "stages": stages})

    def stages(self) -> dict[str, dict[str, Any]]:
        """All stage records: ``{stage: {"config_hash", "done", "updated", "info"}}``."""
        return self._read_stages()

    def stage_record(self, stage: str) -> dict[str, Any] | None:
        """The record of one stage, or None if it never ran."""
        return self._read_stages().get(stage)

    def is_done(self, stage: str, config_hash: str) -> bool:
        """True when ``stage`` last completed with exactly this config hash."""
        record = self._read_stages().get(stage)
        return record is not None and record.get("done") is True and record["config_hash"] == config_hash

    def mark_started(self, stage: str, config_hash: str) -> None:
        """Record that ``stage`` is running with this config hash (it is not done until :meth:`mark_done`)."""
        self._update_stages(stage, {"config_hash": str(config_hash), "done": False, "updated": _now(), "info": {}})

    def mark_done(self, stage: str, config_hash: str, info: Mapping[str, Any] | None = None) -> None:
        """Record that ``stage`` completed with this config hash; ``info`` is a small JSON-able summary."""
        info_json = json.loads(json.dumps(dict(info or {}), allow_nan=False))
        self._update_stages(stage, {"config_hash": str(config_hash), "done": True, "updated": _now(),
                                    "info": info_json})

    def invalidate(self, stage: str) -> None:
        """Forget the record of ``stage`` so that it runs again."""
        self._update_stages(stage, None)

    # ------------------------------------------------------------------ the images it belongs to

    def image_source(self) -> dict[str, Any] | None:
        """The image folder and images this workspace was made from: ``{"image_dir": str, "images":
        {name: size in bytes}}``, or None for a new workspace (or one written before the record existed)."""
        try:
            data = json.loads(self.project_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{self.project_path}: unreadable project record ({exc}); delete it to record the "
                             "image folder again") from exc
        if not isinstance(data, dict) or not isinstance(data.get("image_dir"), str) \
                or not isinstance(data.get("images"), dict):
            raise ValueError(f"{self.project_path}: not a photogram project record; delete it to record the image "
                             "folder again")
        return data

    def record_image_source(self, image_dir: str | os.PathLike[str], images: Mapping[str, int]) -> None:
        """Record the image folder (absolute) and its images ``{name: size in bytes}`` (atomic write)."""
        if self.readonly:
            raise PermissionError(f"{self.root}: the workspace was opened read-only")
        atomic_write_json(self.project_path, {"version": 1, "image_dir": str(Path(image_dir).resolve()),
                                              "images": {str(k): int(v) for k, v in sorted(images.items())}})

    def reset(self) -> None:
        """Empty the workspace for another project (``--overwrite``): every database row, the models, the
        reports, the dense and radiance outputs, the stage and project records. The logs stay."""
        if self.readonly:
            raise PermissionError(f"{self.root}: the workspace was opened read-only")
        import shutil

        self.db.clear_all()
        for folder in (self.sparse_root, self.reports_dir, self.root / "dense", self.root / "radiance"):
            shutil.rmtree(folder, ignore_errors=True)
        for path in (self.stages_path, self.project_path, self.root / "report.html"):
            path.unlink(missing_ok=True)
        for folder in (self.sparse_root, self.reports_dir):
            folder.mkdir(exist_ok=True)

    # ------------------------------------------------------------------ one process at a time

    @contextlib.contextmanager
    def exclusive(self, command: str = "photogram") -> Iterator[None]:
        """Hold the workspace for this process while the block runs; another process that asks meanwhile
        gets a :class:`WorkspaceBusyError` naming this one.

        The lock is a POSIX record lock on ``.lock`` (``fcntl.lockf``): the kernel drops it when the process
        ends however it ends, so the lock of a killed run is simply taken over, and worker processes do
        not inherit it. The file holds the PID and the command for the message. Re-entrant within a process.
        """
        key = str(self.root.resolve())
        if fcntl is None or self.readonly or key in _HELD_LOCKS:
            yield
            return
        path = self.root / self.LOCK_NAME
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise type(exc)(f"{path}: cannot lock the workspace: {exc}") from exc
        try:
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.pread(fd, 4096, 0).decode("utf-8", "replace").strip() or "another process"
                raise WorkspaceBusyError(f"{self.root}: the workspace is in use by {holder}; wait for it to finish "
                                         "(or stop it) and run again, or use another workspace") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"process {os.getpid()} ({command}, since {_now()})\n".encode(), 0)
            _HELD_LOCKS.add(key)
            try:
                yield
            finally:
                _HELD_LOCKS.discard(key)
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, 0)
        finally:
            os.close(fd)  # releases the lock


_HELD_LOCKS: set[str] = set()


class WorkspaceBusyError(RuntimeError):
    """Another process holds the workspace (see :meth:`Workspace.exclusive`)."""
