"""COLMAP's SQLite feature database, read and written without COLMAP (schema of COLMAP 4.2 / pycolmap 4.2.1).

The file this module writes is the one ``colmap feature_extractor`` / ``exhaustive_matcher`` write:
``pycolmap.Database.open(path)`` opens it without changing its schema, and COLMAP's mapper runs on it.
The schema is copied table for table and column for column from what pycolmap 4.2.1 creates
(``PRAGMA user_version`` 4020100):

============================  =====================================================================
table                         columns (blob layouts)
============================  =====================================================================
``rigs``                      rig_id, ref_sensor_id, ref_sensor_type
``rig_sensors``               rig_id, sensor_id, sensor_type, sensor_from_rig (7 float64: qw qx qy qz tx ty tz)
``cameras``                   camera_id, model (COLMAP id), width, height, params (P float64),
                              prior_focal_length (0/1)
``frames``                    frame_id, rig_id
``frame_data``                frame_id, data_id (the image id), sensor_id (the camera id), sensor_type (0)
``images``                    image_id (0 <= id < 2^31 - 1), name (unique), camera_id
``pose_priors``               pose_prior_id, corr_data_id (image id), corr_sensor_id (camera id),
                              corr_sensor_type, position (3 float64), position_covariance (9 float64,
                              column-major), gravity (3 float64), coordinate_system (-1, 0 WGS84, 1 cartesian)
``keypoints``                 image_id, rows, cols, data (rows x cols float32; cols 2: x y, 4: x y scale
                              orientation, 6: x y a11 a12 a21 a22)
``descriptors``               image_id, type (0 SIFT), rows, cols, data (rows x cols uint8)
``matches``                   pair_id, rows, cols (2), data (rows x 2 uint32)
``two_view_geometries``       pair_id, rows, cols, data (inlier matches, uint32), config, F, E, H (3x3 float64,
                              row-major), qvec (w x y z float64), tvec (3 float64) of cam2_from_cam1,
                              camera1, camera2 (optional camera snapshots; written as NULL here)
============================  =====================================================================

Conventions (COLMAP's): ``pair_id = image_id1 * 2147483647 + image_id2`` with ``image_id1 < image_id2``;
a pair written or read in the other order has its match columns swapped (and its two-view geometry
inverted). Every image gets a frame in the trivial rig of its camera (one rig per camera, the camera
its reference sensor), as COLMAP's feature extractor does; COLMAP 3.12+ needs these rows to map.

What a round trip through the database loses:

- keypoints are stored as float32 (about 1e-7 relative, 3e-5 px on a 500 px coordinate);
- SIFT descriptors are stored as COLMAP stores them: ``uint8 = min(255, round(512 * d))`` (COLMAP's
  ``FeatureDescriptorsToUnsignedByte``; halves round away from zero, negatives become 0). Reading
  divides by 512, so a value in [0, 255/512] comes back within 1/1024 and larger values are clipped to
  255/512 ~ 0.498. L2-normalised SIFT (clipped at 0.2) and RootSIFT descriptors lie well inside that
  range, so only the quantisation error of at most 1/1024 per entry remains;
- two-view geometries keep config, inliers, E, F, H and cam2_from_cam1 but not ``tri_angle`` or the
  per-model inlier counts (COLMAP has no column for them): they read back as 0.

A :class:`ColmapDatabase` holds one SQLite connection; use it from one thread. Every write method runs
in a transaction; group many writes into one with :meth:`ColmapDatabase.transaction` (faster, and all
or nothing). The journal is WAL, as COLMAP's, with ``synchronous=NORMAL``: a crash loses at most the
last transactions, never the database.
"""

from __future__ import annotations

import contextlib
import enum
import logging
import os
import sqlite3
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.camera import CAMERA_MODELS_BY_ID, Camera
from photogram.geometry.rigid import Rigid3
from photogram.scene.two_view_geometry import TwoViewConfiguration, TwoViewGeometry

__all__ = [
    "MAX_NUM_IMAGES",
    "SCHEMA_USER_VERSION",
    "ColmapDatabase",
    "DescriptorType",
    "FrameRecord",
    "ImageRecord",
    "PosePrior",
    "PosePriorCoordinateSystem",
    "RigRecord",
    "SensorType",
    "image_ids_from_pair_id",
    "pair_id_from_image_ids",
    "should_swap_image_pair",
    "sift_descriptors_from_uint8",
    "sift_descriptors_to_uint8",
]

MAX_NUM_IMAGES = 2147483647
"""COLMAP's ``kMaxNumImages`` (2^31 - 1): image ids lie in [0, MAX_NUM_IMAGES) and pair ids use it as base."""

SCHEMA_USER_VERSION = 4020100
"""``PRAGMA user_version`` that pycolmap 4.2.1 stamps on the databases it creates (COLMAP 4.2.1)."""


class SensorType(enum.IntEnum):
    """COLMAP ``SensorType``."""

    INVALID = -1
    CAMERA = 0
    IMU = 1


class DescriptorType(enum.IntEnum):
    """COLMAP ``FeatureExtractorType``, the ``descriptors.type`` column."""

    UNDEFINED = -1
    SIFT = 0
    ALIKED_N16ROT = 1
    ALIKED_N32 = 2
    LOMA_B = 3
    LOMA_B128 = 4


class PosePriorCoordinateSystem(enum.IntEnum):
    """COLMAP ``PosePrior::CoordinateSystem``."""

    UNDEFINED = -1
    WGS84 = 0
    CARTESIAN = 1


# ---------------------------------------------------------------------------------------------- schema

# (table, body): the stored schema text is "CREATE TABLE <table><body>", exactly as pycolmap 4.2.1 stores it.
_TABLES: tuple[tuple[str, str], ...] = (
    ("rigs",
     "   (rig_id               INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
     "    ref_sensor_id        INTEGER                             NOT NULL,"
     "    ref_sensor_type      INTEGER                             NOT NULL)"),
    ("rig_sensors",
     "   (rig_id               INTEGER                             NOT NULL,"
     "    sensor_id            INTEGER                             NOT NULL,"
     "    sensor_type          INTEGER                             NOT NULL,"
     "    sensor_from_rig      BLOB,"
     "FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE)"),
    ("cameras",
     "   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
     "    model                INTEGER                             NOT NULL,"
     "    width                INTEGER                             NOT NULL,"
     "    height               INTEGER                             NOT NULL,"
     "    params               BLOB,"
     "    prior_focal_length   INTEGER                             NOT NULL)"),
    ("frames",
     "   (frame_id             INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
     "    rig_id               INTEGER                             NOT NULL,"
     "    FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE)"),
    ("frame_data",
     "   (frame_id             INTEGER                             NOT NULL,"
     "    data_id              INTEGER                             NOT NULL,"
     "    sensor_id            INTEGER                             NOT NULL,"
     "    sensor_type          INTEGER                             NOT NULL,"
     "    FOREIGN KEY(frame_id) REFERENCES frames(frame_id) ON DELETE CASCADE)"),
    ("images",
     "   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
     "    name       TEXT                                NOT NULL UNIQUE,"
     "    camera_id  INTEGER                             NOT NULL,"
     f"    CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < {MAX_NUM_IMAGES}),"
     "    FOREIGN KEY(camera_id) REFERENCES cameras(camera_id))"),
    ("pose_priors",
     "   (pose_prior_id              INTEGER  PRIMARY KEY  NOT NULL,"
     "    corr_data_id               INTEGER               NOT NULL,"
     "    corr_sensor_id             INTEGER               NOT NULL,"
     "    corr_sensor_type           INTEGER               NOT NULL,"
     "    position                   BLOB,"
     "    position_covariance        BLOB,"
     "    gravity                    BLOB,"
     "    coordinate_system          INTEGER               NOT NULL)"),
    ("keypoints",
     "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
     "    rows      INTEGER               NOT NULL,"
     "    cols      INTEGER               NOT NULL,"
     "    data      BLOB,"
     "    FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE)"),
    ("descriptors",
     "   (image_id      INTEGER  PRIMARY KEY  NOT NULL,"
     "    type          INTEGER               NOT NULL,"
     "    rows          INTEGER               NOT NULL,"
     "    cols          INTEGER               NOT NULL,"
     "    data          BLOB,"
     "    FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE)"),
    ("matches",
     "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
     "    rows     INTEGER               NOT NULL,"
     "    cols     INTEGER               NOT NULL,"
     "    data     BLOB)"),
    ("two_view_geometries",
     "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
     "    rows     INTEGER               NOT NULL,"
     "    cols     INTEGER               NOT NULL,"
     "    data     BLOB,"
     "    config   INTEGER               NOT NULL,"
     "    F        BLOB,"
     "    E        BLOB,"
     "    H        BLOB,"
     "    qvec     BLOB,"
     "    tvec     BLOB,"
     "    camera1  BLOB,"
     "    camera2  BLOB)"),
)

# (index, table it follows, body): stored as "CREATE UNIQUE INDEX <index><body>".
_INDEXES: tuple[tuple[str, str, str], ...] = (
    ("rig_ref_sensor_assignment", "rigs", " ON    rigs(ref_sensor_id, ref_sensor_type)"),
    ("rig_sensor_assignment", "rig_sensors", " ON    rig_sensors(sensor_id, sensor_type)"),
    ("frame_sensor_assignment", "frame_data", " ON    frame_data(data_id, sensor_type)"),
    ("index_name", "images", " ON images(name)"),
    ("pose_prior_data_assignment", "pose_priors", " ON    pose_priors(corr_data_id, corr_sensor_id, corr_sensor_type)"),
)

# Columns of every table, in order (checked when an existing database is opened).
_COLUMNS: dict[str, tuple[str, ...]] = {
    "rigs": ("rig_id", "ref_sensor_id", "ref_sensor_type"),
    "rig_sensors": ("rig_id", "sensor_id", "sensor_type", "sensor_from_rig"),
    "cameras": ("camera_id", "model", "width", "height", "params", "prior_focal_length"),
    "frames": ("frame_id", "rig_id"),
    "frame_data": ("frame_id", "data_id", "sensor_id", "sensor_type"),
    "images": ("image_id", "name", "camera_id"),
    "pose_priors": ("pose_prior_id", "corr_data_id", "corr_sensor_id", "corr_sensor_type", "position",
                    "position_covariance", "gravity", "coordinate_system"),
    "keypoints": ("image_id", "rows", "cols", "data"),
    "descriptors": ("image_id", "type", "rows", "cols", "data"),
    "matches": ("pair_id", "rows", "cols", "data"),
    "two_view_geometries": ("pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec", "tvec",
                            "camera1", "camera2"),
}

# Columns that older COLMAP databases lack and that are added on open, as COLMAP's UpdateSchema does.
_ADDABLE_COLUMNS: dict[tuple[str, str], str] = {
    ("descriptors", "type"): "INTEGER NOT NULL DEFAULT 0",
    **{("two_view_geometries", c): "BLOB" for c in ("F", "E", "H", "qvec", "tvec", "camera1", "camera2")},
}

_TABLE_NAMES = tuple(name for name, _ in _TABLES)


# ---------------------------------------------------------------------------------------------- helpers


def _check_image_id(image_id: object, name: str = "image_id") -> int:
    try:
        value = int(image_id)  # type: ignore[call-overload]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an integer, got {image_id!r}") from None
    if value != image_id or not 0 <= value < MAX_NUM_IMAGES:
        raise ValueError(f"{name} must be an integer in [0, {MAX_NUM_IMAGES}), got {image_id!r}")
    return value


def pair_id_from_image_ids(image_id1: int | np.ndarray, image_id2: int | np.ndarray) -> int | np.ndarray:
    """COLMAP's pair id of two images: ``min * 2147483647 + max`` (the order of the arguments does not matter).

    Args:
        image_id1, image_id2: image ids in [0, 2^31 - 1), scalars or arrays of the same shape.
    Returns:
        an int for scalars, an int64 array for arrays.
    Raises:
        ValueError: an id out of range, or the two ids equal.
    """
    if np.ndim(image_id1) == 0 and np.ndim(image_id2) == 0:
        a, b = _check_image_id(image_id1, "image_id1"), _check_image_id(image_id2, "image_id2")
        if a == b:
            raise ValueError(f"a pair needs two different images, got image id {a} twice")
        return min(a, b) * MAX_NUM_IMAGES + max(a, b)
    a = np.asarray(image_id1, dtype=np.int64)
    b = np.asarray(image_id2, dtype=np.int64)
    if a.shape != b.shape:
        raise ValueError(f"image id arrays must have the same shape, got {a.shape} and {b.shape}")
    if np.any((a < 0) | (a >= MAX_NUM_IMAGES) | (b < 0) | (b >= MAX_NUM_IMAGES)):
        raise ValueError(f"image ids must lie in [0, {MAX_NUM_IMAGES})")
    if np.any(a == b):
        raise ValueError("a pair needs two different images")
    return np.minimum(a, b) * MAX_NUM_IMAGES + np.maximum(a, b)


def image_ids_from_pair_id(pair_id: int | np.ndarray) -> tuple[int, int] | tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`pair_id_from_image_ids`: ``(image_id1, image_id2)`` with ``image_id1 < image_id2``."""
    if np.ndim(pair_id) == 0:
        p = int(pair_id)
        if p < 0:
            raise ValueError(f"pair id must be non-negative, got {pair_id!r}")
        id2 = p % MAX_NUM_IMAGES
        return (p - id2) // MAX_NUM_IMAGES, id2
    p = np.asarray(pair_id, dtype=np.int64)
    id2 = p % MAX_NUM_IMAGES
    return (p - id2) // MAX_NUM_IMAGES, id2


def should_swap_image_pair(image_id1: int, image_id2: int) -> bool:
    """True when the pair is stored the other way round (``image_id1 > image_id2``), as in COLMAP."""
    return int(image_id1) > int(image_id2)


def sift_descriptors_to_uint8(descriptors: np.ndarray) -> np.ndarray:
    """Float SIFT descriptors -> COLMAP's uint8 storage: ``min(255, max(0, round(512 * d)))``.

    COLMAP's ``FeatureDescriptorsToUnsignedByte``: the product is taken in float32 and rounded half
    away from zero (``std::round``), then clamped to [0, 255].

    Args:
        descriptors: (N, D) float descriptors, entries normally in [0, 0.5).
    Returns:
        (N, D) uint8.
    """
    d = np.asarray(descriptors)
    if d.ndim != 2:
        raise ValueError(f"descriptors must have shape (N, D), got {d.shape}")
    if not np.issubdtype(d.dtype, np.floating):
        raise ValueError(f"float descriptors expected, got dtype {d.dtype}")
    scaled = (np.float32(512.0) * d.astype(np.float32)).astype(np.float64)  # exact: 512 is a power of two
    rounded = np.floor(np.abs(scaled) + 0.5) * np.sign(scaled)  # round half away from zero, exact in float64
    rounded = np.nan_to_num(rounded, nan=0.0)
    return np.clip(rounded, 0, 255).astype(np.uint8)


def sift_descriptors_from_uint8(descriptors: np.ndarray) -> np.ndarray:
    """COLMAP's uint8 SIFT descriptors -> float32 ``d / 512`` (the inverse of the scaling, not of the rounding)."""
    d = np.asarray(descriptors)
    if d.ndim != 2 or d.dtype != np.uint8:
        raise ValueError(f"uint8 descriptors of shape (N, D) expected, got {d.dtype} {d.shape}")
    return d.astype(np.float32) / np.float32(512.0)


def _keypoints_from_affine(kp: np.ndarray) -> np.ndarray:
    """(N, 6) x y a11 a12 a21 a22 -> (N, 4) x y scale orientation (COLMAP ComputeScale / ComputeOrientation)."""
    a11, a12, a21, a22 = kp[:, 2], kp[:, 3], kp[:, 4], kp[:, 5]
    scale = 0.5 * (np.hypot(a11, a21) + np.hypot(a12, a22))
    orientation = np.arctan2(a21, a11)
    return np.column_stack([kp[:, 0], kp[:, 1], scale, orientation])


def _matrix_blob(matrix: np.ndarray | None, what: str) -> bytes | None:
    if matrix is None:
        return None
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (3, 3):
        raise ValueError(f"{what} must have shape (3, 3), got {m.shape}")
    return np.ascontiguousarray(m, dtype="<f8").tobytes()  # row-major, as COLMAP stores it


def _rigid_from_blob(blob: bytes | None) -> Rigid3 | None:
    if not blob:
        return None
    v = np.frombuffer(blob, dtype="<f8")
    if v.shape != (7,):
        raise ValueError(f"a rigid transform blob has 7 float64 (56 bytes), got {len(blob)} bytes")
    if not np.any(v[:4]):
        return None
    return Rigid3.from_quat(v[:4], v[4:])


# ---------------------------------------------------------------------------------------------- records


@dataclass(frozen=True)
class ImageRecord:
    """A row of ``images`` with its frame.

    Attributes:
        image_id, name, camera_id: the row.
        frame_id: the frame holding the image, or None (a database from before COLMAP 3.12).
    """

    image_id: int
    name: str
    camera_id: int
    frame_id: int | None = None


@dataclass(frozen=True)
class RigRecord:
    """A rig: its reference sensor and the other sensors with their ``sensor_from_rig`` (None if unknown).

    Sensors are ``(SensorType, sensor id)`` pairs; a camera's sensor id is its camera id.
    """

    rig_id: int
    ref_sensor: tuple[SensorType, int]
    sensors: dict[tuple[SensorType, int], Rigid3 | None] = field(default_factory=dict)


@dataclass(frozen=True)
class FrameRecord:
    """A frame: its rig and its data, ``(SensorType, sensor id, data id)``; an image's data id is its image id."""

    frame_id: int
    rig_id: int
    data: tuple[tuple[SensorType, int, int], ...] = ()


@dataclass
class PosePrior:
    """A position prior of an image (COLMAP ``PosePrior``).

    Attributes:
        position: (3,) position (metres in a cartesian frame, or lat/lon/alt for WGS84); NaN if unknown.
        position_covariance: (3, 3) covariance of the position; NaN if unknown.
        gravity: (3,) gravity direction in the camera frame; NaN if unknown.
        coordinate_system: frame of the position.
    """

    position: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    position_covariance: np.ndarray = field(default_factory=lambda: np.full((3, 3), np.nan))
    gravity: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    coordinate_system: PosePriorCoordinateSystem = PosePriorCoordinateSystem.UNDEFINED

    def __post_init__(self) -> None:
        self.position = np.array(self.position, dtype=np.float64).reshape(3)
        self.position_covariance = np.array(self.position_covariance, dtype=np.float64).reshape(3, 3)
        self.gravity = np.array(self.gravity, dtype=np.float64).reshape(3)
        self.coordinate_system = PosePriorCoordinateSystem(int(self.coordinate_system))


# ---------------------------------------------------------------------------------------------- database


class ColmapDatabase:
    """A COLMAP feature database (SQLite), opened or created at ``path``.

    ``ColmapDatabase(path)`` (or :meth:`open`) creates the COLMAP schema in a new or empty file and
    brings an older COLMAP database up to the current columns (as COLMAP itself does when it opens one).
    Use it as a context manager, or call :meth:`close`.

    Args:
        path: the database file.
        readonly: open without writing anything (the file must exist and hold the current schema).
        timeout: seconds to wait for another process's write lock before giving up.
    Raises:
        ValueError: the file is not a SQLite database, or holds tables that are not COLMAP's.
        FileNotFoundError: the folder does not exist (or the file, when ``readonly``).
        PermissionError: the file or its folder is not writable (not ``readonly``).
    """

    def __init__(self, path: str | os.PathLike[str], *, readonly: bool = False, timeout: float = 60.0) -> None:
        self.path = Path(path)
        self.readonly = bool(readonly)
        self._depth = 0
        self._conn: sqlite3.Connection | None = None
        if self.path.is_dir():
            raise IsADirectoryError(f"{self.path}: is a folder, not a COLMAP database file")
        if self.readonly:
            if not self.path.is_file():
                raise FileNotFoundError(f"{self.path}: no such COLMAP database")
        else:
            folder = self.path.parent
            if not folder.is_dir():
                raise FileNotFoundError(f"{self.path}: cannot create the database, folder {folder} does not exist")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise PermissionError(f"{self.path}: folder {folder} is not writable (SQLite needs to write its "
                                      "journal beside the database)")
            if self.path.exists() and not os.access(self.path, os.W_OK):
                raise PermissionError(f"{self.path}: database file is not writable (open it with readonly=True)")
        try:
            if self.readonly:
                conn = self._connect_readonly(timeout)
            else:
                conn = sqlite3.connect(str(self.path), timeout=timeout, isolation_level=None)
        except sqlite3.Error as exc:
            raise OSError(f"{self.path}: cannot open the database: {exc}") from exc
        self._conn = conn
        try:
            self._setup()
        except BaseException:
            conn.close()
            self._conn = None
            raise

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, readonly: bool = False, timeout: float = 60.0) -> ColmapDatabase:
        """Open (and create if new) the database at ``path``; see the class."""
        return cls(path, readonly=readonly, timeout=timeout)

    # ------------------------------------------------------------------ opening, schema

    def _connect_readonly(self, timeout: float) -> sqlite3.Connection:
        uri = self.path.resolve().as_uri()
        conn = sqlite3.connect(f"{uri}?mode=ro", uri=True, timeout=timeout, isolation_level=None)
        try:
            conn.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
            return conn
        except sqlite3.OperationalError:
            # A WAL database needs its -shm file, which a read-only folder cannot hold. With no -wal file
            # there is nothing beyond the main file to read, so open it as immutable instead.
            conn.close()
            if Path(f"{self.path}-wal").exists():
                raise
        except sqlite3.DatabaseError:
            return conn  # not a database: reported by _setup
        return sqlite3.connect(f"{uri}?mode=ro&immutable=1", uri=True, timeout=timeout, isolation_level=None)

    def _setup(self) -> None:
        conn = self._connection()
        try:
            tables = {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        except sqlite3.OperationalError as exc:
            kind = PermissionError if "readonly" in str(exc) or "permission" in str(exc).lower() else OSError
            raise kind(f"{self.path}: cannot read the database: {exc}") from exc
        except sqlite3.DatabaseError as exc:
            raise ValueError(f"{self.path}: not a COLMAP database (SQLite cannot read it: {exc})") from exc
        tables.discard("sqlite_sequence")
        if tables and not {"cameras", "images"} <= tables:
            raise ValueError(f"{self.path}: not a COLMAP database (it has tables {sorted(tables)} but no "
                             "'cameras' and 'images' tables)")
        with self._sql_errors("configuring the connection"):
            if not self.readonly:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.execute("PRAGMA synchronous=NORMAL")
            conn.execute("PRAGMA temp_store=MEMORY")
            conn.execute("PRAGMA foreign_keys=ON")
        if not self.readonly:
            self._create_or_update_schema()
        self._check_schema()

    def _schema_is_current(self) -> bool:
        conn = self._connection()
        names = {row[0] for row in conn.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'index')")}
        if not names >= set(_TABLE_NAMES) | {index for index, _, _ in _INDEXES}:
            return False
        if any(column not in self._table_columns(table) for table, column in _ADDABLE_COLUMNS):
            return False
        return conn.execute("PRAGMA user_version").fetchone()[0] >= SCHEMA_USER_VERSION

    def _create_or_update_schema(self) -> None:
        conn = self._connection()
        with self._sql_errors("reading the schema"):
            if self._schema_is_current():
                return  # no write lock needed (another process may be writing right now)
        with self.transaction():  # re-checked under the lock: IF NOT EXISTS and the column test make it idempotent
            with self._sql_errors("creating the COLMAP schema"):
                index_by_table: dict[str, list[tuple[str, str]]] = {}
                for index, table, body in _INDEXES:
                    index_by_table.setdefault(table, []).append((index, body))
                for table, body in _TABLES:
                    conn.execute(f"CREATE TABLE IF NOT EXISTS {table}{body}")
                    for index, ibody in index_by_table.get(table, []):
                        conn.execute(f"CREATE UNIQUE INDEX IF NOT EXISTS {index}{ibody}")
                for (table, column), decl in _ADDABLE_COLUMNS.items():
                    if column not in self._table_columns(table):
                        conn.execute(f"ALTER TABLE {table} ADD COLUMN {column} {decl}")
                (version,) = conn.execute("PRAGMA user_version").fetchone()
                if version < SCHEMA_USER_VERSION:
                    conn.execute(f"PRAGMA user_version = {SCHEMA_USER_VERSION}")

    def _table_columns(self, table: str) -> list[str]:
        return [row[1] for row in self._connection().execute(f"PRAGMA table_info({table})")]

    def _check_schema(self) -> None:
        with self._sql_errors("reading the schema"):
            for table, columns in _COLUMNS.items():
                have = self._table_columns(table)
                if not have:
                    raise ValueError(f"{self.path}: not a current COLMAP database: table '{table}' is missing "
                                     "(open it once writable, or with pycolmap.Database.open, to upgrade it)")
                missing = [c for c in columns if c not in have]
                if missing:
                    raise ValueError(f"{self.path}: table '{table}' lacks columns {missing}; it was written by an "
                                     "older COLMAP (open it once with pycolmap >= 3.13 / COLMAP >= 3.13 to upgrade)")

    def _connection(self) -> sqlite3.Connection:
        if self._conn is None:
            raise ValueError(f"{self.path}: the database is closed")
        return self._conn

    @contextlib.contextmanager
    def _sql_errors(self, what: str) -> Iterator[None]:
        """Turn SQLite errors into errors that name the file and what was being done."""
        try:
            yield
        except sqlite3.IntegrityError as exc:
            raise ValueError(f"{self.path}: {what}: {exc}") from exc
        except sqlite3.OperationalError as exc:
            msg = str(exc)
            if "readonly" in msg:
                raise PermissionError(f"{self.path}: {what}: {msg}") from exc
            if any(s in msg for s in ("locked", "busy", "disk", "I/O", "unable to open", "full")):
                raise OSError(f"{self.path}: {what}: {msg}") from exc
            raise ValueError(f"{self.path}: {what}: {msg}") from exc
        except sqlite3.DatabaseError as exc:
            raise ValueError(f"{self.path}: not a COLMAP database or a corrupt one ({what}): {exc}") from exc

    def close(self) -> None:
        """Close the connection (uncommitted work is rolled back). Closing twice is harmless.

        A writable connection first checkpoints the write-ahead log into the main file, so that
        ``database.db`` alone is the whole database once photogram has closed it (copied, sent, opened
        by COLMAP). SQLite does that by itself only when the last connection closes, and not when that
        last one is read-only, which left every row in ``database.db-wal``.
        """
        if self._conn is not None:
            if not self.readonly:
                self._checkpoint()
            self._conn.close()
            self._conn = None
            self._depth = 0

    def _checkpoint(self) -> None:
        """Copy the write-ahead log into the database file and truncate the log (best effort: a reader in
        another process that holds an old snapshot leaves the rest for the next checkpoint)."""
        conn = self._connection()
        try:
            if conn.in_transaction:
                conn.rollback()  # uncommitted work is dropped on close in any case
            conn.execute("PRAGMA busy_timeout = 2000")  # never hang on a reader of another process
            busy, _, _ = conn.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()
            if busy:
                conn.execute("PRAGMA wal_checkpoint(PASSIVE)")
        except sqlite3.Error as exc:  # the log is still valid; SQLite replays it on the next open
            logging.getLogger(__name__).debug("%s: WAL checkpoint skipped: %s", self.path, exc)

    def __enter__(self) -> ColmapDatabase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._conn is None else ("read-only" if self.readonly else "open")
        return f"ColmapDatabase({str(self.path)!r}, {state})"

    @contextlib.contextmanager
    def transaction(self) -> Iterator[ColmapDatabase]:
        """All writes inside the block commit together, or not at all if the block raises.

        Nested blocks are savepoints: an exception caught inside an inner block undoes only that block.
        """
        conn = self._connection()
        depth = self._depth
        savepoint = f"photogram_sp{depth}"
        with self._sql_errors("starting a transaction"):
            conn.execute("BEGIN IMMEDIATE" if depth == 0 else f"SAVEPOINT {savepoint}")
        self._depth = depth + 1
        try:
            yield self
        except BaseException:
            self._depth = depth
            self._rollback(conn, depth, savepoint)
            raise
        self._depth = depth
        try:
            with self._sql_errors("committing"):
                conn.execute("COMMIT" if depth == 0 else f"RELEASE {savepoint}")
        except BaseException:
            self._rollback(conn, depth, savepoint)
            raise

    def _rollback(self, conn: sqlite3.Connection, depth: int, savepoint: str) -> None:
        if self._conn is None or not conn.in_transaction:
            return  # closed, or SQLite already rolled the transaction back itself
        try:
            if depth == 0:
                conn.execute("ROLLBACK")
            else:
                conn.execute(f"ROLLBACK TO {savepoint}")
                conn.execute(f"RELEASE {savepoint}")
        except sqlite3.Error:
            pass  # the original error is the one worth raising

    def _execute(self, sql: str, params: tuple | list = (), what: str = "") -> sqlite3.Cursor:
        with self._sql_errors(what or sql.split("(")[0].strip()):
            return self._connection().execute(sql, params)

    def _scalar(self, sql: str, params: tuple | list = ()) -> object:
        row = self._execute(sql, params).fetchone()
        return None if row is None else row[0]

    def _check_writable(self) -> None:
        if self.readonly:
            raise PermissionError(f"{self.path}: the database was opened read-only")

    # ------------------------------------------------------------------ counts, checks

    def counts(self) -> dict[str, int]:
        """Row and feature counts, named as COLMAP names them (``num_keypoints`` sums over images, etc.)."""
        def count(table: str) -> int:
            return int(self._scalar(f"SELECT COUNT(*) FROM {table}"))

        def total(table: str) -> int:
            return int(self._scalar(f"SELECT COALESCE(SUM(rows), 0) FROM {table}"))

        return {
            "num_rigs": count("rigs"),
            "num_cameras": count("cameras"),
            "num_frames": count("frames"),
            "num_images": count("images"),
            "num_pose_priors": count("pose_priors"),
            "num_keypoints": total("keypoints"),
            "num_descriptors": total("descriptors"),
            "num_matches": total("matches"),
            "num_matched_image_pairs": count("matches"),
            "num_inlier_matches": total("two_view_geometries"),
            "num_verified_image_pairs": count("two_view_geometries"),
        }

    def num_cameras(self) -> int:
        return int(self._scalar("SELECT COUNT(*) FROM cameras"))

    def num_images(self) -> int:
        return int(self._scalar("SELECT COUNT(*) FROM images"))

    def integrity_check(self) -> None:
        """Run SQLite's ``PRAGMA integrity_check``; raise ValueError naming the file if it is not "ok"."""
        rows = [r[0] for r in self._execute("PRAGMA integrity_check", what="checking integrity").fetchall()]
        if rows != ["ok"]:
            raise ValueError(f"{self.path}: database is corrupt: {'; '.join(map(str, rows[:5]))}")

    def clear(self, *tables: str) -> None:
        """Delete every row of the named tables (e.g. ``"matches", "two_view_geometries"``) in one transaction."""
        self._check_writable()
        unknown = [t for t in tables if t not in _TABLE_NAMES]
        if unknown:
            raise ValueError(f"unknown COLMAP tables {unknown}; the tables are {list(_TABLE_NAMES)}")
        with self.transaction():
            for table in tables:
                self._execute(f"DELETE FROM {table}")

    def clear_all(self) -> None:
        """Delete every row of every table and restart the ids at 1 (an empty database, schema kept)."""
        self._check_writable()
        with self.transaction():
            for table in reversed(_TABLE_NAMES):  # referring rows before the rows they refer to
                self._execute(f"DELETE FROM {table}")
            if self._scalar("SELECT 1 FROM sqlite_master WHERE name='sqlite_sequence'") is not None:
                self._execute("DELETE FROM sqlite_sequence")

    # ------------------------------------------------------------------ cameras and rigs

    def add_camera(self, camera: Camera, *, camera_id: int | None = None, prior_focal_length: bool = False,
                   rig: bool = True) -> int:
        """Write a camera; returns its id.

        Args:
            camera: the camera (its own ``camera_id`` is ignored).
            camera_id: the id to use; None lets SQLite choose the next one.
            prior_focal_length: COLMAP's flag that the focal length is trusted (from EXIF or calibration).
            rig: also write the camera's trivial rig (the camera as reference sensor), as COLMAP does.
        """
        self._check_writable()
        params = np.ascontiguousarray(camera.params, dtype="<f8").tobytes()
        with self.transaction():
            cur = self._execute(
                "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) "
                "VALUES(?, ?, ?, ?, ?, ?)",
                (None if camera_id is None else int(camera_id), camera.model_id, camera.width, camera.height, params,
                 int(bool(prior_focal_length))),
                what=f"writing camera {camera_id if camera_id is not None else '(new)'}")
            new_id = int(cur.lastrowid)
            if rig:
                self._execute("INSERT INTO rigs(rig_id, ref_sensor_id, ref_sensor_type) VALUES(NULL, ?, ?)",
                              (new_id, int(SensorType.CAMERA)), what=f"writing the rig of camera {new_id}")
        return new_id

    def update_camera(self, camera: Camera, *, prior_focal_length: bool | None = None) -> None:
        """Overwrite the model, size and parameters of camera ``camera.camera_id`` (the flag too, if given)."""
        self._check_writable()
        params = np.ascontiguousarray(camera.params, dtype="<f8").tobytes()
        with self.transaction():
            if not self.has_camera(camera.camera_id):
                raise KeyError(f"{self.path}: no camera {camera.camera_id} to update")
            self._execute("UPDATE cameras SET model=?, width=?, height=?, params=? WHERE camera_id=?",
                          (camera.model_id, camera.width, camera.height, params, camera.camera_id))
            if prior_focal_length is not None:
                self._execute("UPDATE cameras SET prior_focal_length=? WHERE camera_id=?",
                              (int(bool(prior_focal_length)), camera.camera_id))

    def has_camera(self, camera_id: int) -> bool:
        return self._scalar("SELECT 1 FROM cameras WHERE camera_id=?", (int(camera_id),)) is not None

    def _camera_from_row(self, row: tuple) -> Camera:
        camera_id, model_id, width, height, params = row[:5]
        model = CAMERA_MODELS_BY_ID.get(int(model_id))
        if model is None:
            raise ValueError(f"{self.path}: camera {camera_id} has COLMAP model id {model_id}, which photogram "
                             f"does not implement (known ids: {sorted(CAMERA_MODELS_BY_ID)})")
        blob = params or b""
        if len(blob) != 8 * model.num_params:
            raise ValueError(f"{self.path}: camera {camera_id} ({model.name}) has a {len(blob)}-byte params blob, "
                             f"expected {model.num_params} float64")
        return Camera(model.name, int(width), int(height), np.frombuffer(blob, dtype="<f8").copy(),
                      camera_id=int(camera_id))

    def read_camera(self, camera_id: int) -> Camera:
        """The camera with this id (``camera_id`` set). Raises KeyError if absent."""
        row = self._execute("SELECT camera_id, model, width, height, params FROM cameras WHERE camera_id=?",
                            (int(camera_id),)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: no camera {camera_id}")
        return self._camera_from_row(row)

    def cameras(self) -> dict[int, Camera]:
        """All cameras by id."""
        rows = self._execute("SELECT camera_id, model, width, height, params FROM cameras ORDER BY camera_id")
        return {int(r[0]): self._camera_from_row(r) for r in rows.fetchall()}

    def prior_focal_length(self, camera_id: int) -> bool:
        """COLMAP's ``prior_focal_length`` flag of a camera."""
        value = self._scalar("SELECT prior_focal_length FROM cameras WHERE camera_id=?", (int(camera_id),))
        if value is None:
            raise KeyError(f"{self.path}: no camera {camera_id}")
        return bool(value)

    def rigs(self) -> dict[int, RigRecord]:
        """All rigs by id, with their non-reference sensors."""
        out: dict[int, RigRecord] = {}
        for rig_id, ref_id, ref_type in self._execute(
                "SELECT rig_id, ref_sensor_id, ref_sensor_type FROM rigs ORDER BY rig_id").fetchall():
            out[int(rig_id)] = RigRecord(int(rig_id), (SensorType(int(ref_type)), int(ref_id)), {})
        for rig_id, sensor_id, sensor_type, blob in self._execute(
                "SELECT rig_id, sensor_id, sensor_type, sensor_from_rig FROM rig_sensors").fetchall():
            rig = out.get(int(rig_id))
            if rig is None:
                raise ValueError(f"{self.path}: rig_sensors refers to a missing rig {rig_id}")
            try:
                pose = _rigid_from_blob(blob)
            except ValueError as exc:
                raise ValueError(f"{self.path}: rig {rig_id}, sensor {sensor_id}: {exc}") from exc
            rig.sensors[(SensorType(int(sensor_type)), int(sensor_id))] = pose
        return out

    def _rig_of_camera(self, camera_id: int) -> int | None:
        sensor = (int(camera_id), int(SensorType.CAMERA))
        rig = self._scalar("SELECT rig_id FROM rig_sensors WHERE sensor_id=? AND sensor_type=?", sensor)
        if rig is None:
            rig = self._scalar("SELECT rig_id FROM rigs WHERE ref_sensor_id=? AND ref_sensor_type=?", sensor)
        return None if rig is None else int(rig)

    def _ensure_rig(self, camera_id: int) -> int:
        rig = self._rig_of_camera(camera_id)
        if rig is None:
            cur = self._execute("INSERT INTO rigs(rig_id, ref_sensor_id, ref_sensor_type) VALUES(NULL, ?, ?)",
                                (int(camera_id), int(SensorType.CAMERA)), what=f"writing the rig of camera {camera_id}")
            rig = int(cur.lastrowid)
        return rig

    # ------------------------------------------------------------------ images and frames

    def add_image(self, name: str, camera_id: int, *, image_id: int | None = None, frame: bool = True) -> int:
        """Write an image; returns its id.

        Args:
            name: the image's path relative to the image folder (unique in the database).
            camera_id: an existing camera.
            image_id: the id to use; None lets SQLite choose the next one.
            frame: also write the image's frame in its camera's rig (created if the camera has none), as
                COLMAP's feature extractor does; the mapper of COLMAP 3.12+ only sees images with frames.
        Raises:
            ValueError: the name is taken, or the camera does not exist.
        """
        self._check_writable()
        if not isinstance(name, str) or not name:
            raise ValueError(f"image name must be a non-empty string, got {name!r}")
        if image_id is not None:
            image_id = _check_image_id(image_id)
        with self.transaction():
            if not self.has_camera(camera_id):
                raise ValueError(f"{self.path}: cannot add image {name!r}: camera {camera_id} does not exist")
            if self._scalar("SELECT 1 FROM images WHERE name=?", (name,)) is not None:
                raise ValueError(f"{self.path}: an image named {name!r} already exists")
            cur = self._execute("INSERT INTO images(image_id, name, camera_id) VALUES(?, ?, ?)",
                                (image_id, name, int(camera_id)), what=f"writing image {name!r}")
            new_id = int(cur.lastrowid)
            if frame:
                self._add_frame(new_id, int(camera_id))
        return new_id

    def delete_images(self, image_ids) -> None:
        """Delete images and everything that refers to them, in one transaction: keypoints, descriptors,
        the matches and two-view geometries of every pair with one of them, pose priors, and their frames.
        Cameras stay (COLMAP keeps unused cameras too). Unknown ids are ignored.
        """
        self._check_writable()
        ids = sorted({_check_image_id(i) for i in image_ids})
        if not ids:
            return
        marks = ",".join("?" * len(ids))
        camera = int(SensorType.CAMERA)
        with self.transaction():
            for table in ("matches", "two_view_geometries"):
                self._execute(f"DELETE FROM {table} WHERE pair_id / {MAX_NUM_IMAGES} IN ({marks}) "
                              f"OR pair_id % {MAX_NUM_IMAGES} IN ({marks})", (*ids, *ids),
                              what=f"deleting the pairs of images {ids}")
            self._execute(f"DELETE FROM pose_priors WHERE corr_sensor_type=? AND corr_data_id IN ({marks})",
                          (camera, *ids), what=f"deleting the pose priors of images {ids}")
            frames = [r[0] for r in self._execute(
                f"SELECT frame_id FROM frame_data WHERE sensor_type=? AND data_id IN ({marks})", (camera, *ids))]
            self._execute(f"DELETE FROM frame_data WHERE sensor_type=? AND data_id IN ({marks})", (camera, *ids))
            for frame_id in frames:  # a frame left without data (a one-camera rig) goes too
                if self._scalar("SELECT 1 FROM frame_data WHERE frame_id=?", (frame_id,)) is None:
                    self._execute("DELETE FROM frames WHERE frame_id=?", (frame_id,))
            for table in ("keypoints", "descriptors", "images"):
                self._execute(f"DELETE FROM {table} WHERE image_id IN ({marks})", ids,
                              what=f"deleting images {ids}")

    def _add_frame(self, image_id: int, camera_id: int) -> int:
        rig = self._ensure_rig(camera_id)
        cur = self._execute("INSERT INTO frames(frame_id, rig_id) VALUES(NULL, ?)", (rig,),
                            what=f"writing the frame of image {image_id}")
        frame_id = int(cur.lastrowid)
        self._execute("INSERT INTO frame_data(frame_id, data_id, sensor_id, sensor_type) VALUES(?, ?, ?, ?)",
                      (frame_id, image_id, camera_id, int(SensorType.CAMERA)),
                      what=f"writing the frame of image {image_id}")
        return frame_id

    def ensure_frames(self) -> int:
        """Give every image without a frame (databases from before COLMAP 3.12) a frame in its camera's rig.

        Returns:
            the number of frames written.
        """
        self._check_writable()
        with self.transaction():
            rows = self._execute(
                "SELECT images.image_id, images.camera_id FROM images LEFT JOIN frame_data ON "
                "images.image_id = frame_data.data_id AND frame_data.sensor_type = ? "
                "WHERE frame_data.frame_id IS NULL ORDER BY images.image_id", (int(SensorType.CAMERA),)).fetchall()
            for image_id, camera_id in rows:
                self._add_frame(int(image_id), int(camera_id))
        return len(rows)

    _IMAGE_SELECT = ("SELECT images.image_id, images.name, images.camera_id, frame_data.frame_id FROM images "
                     "LEFT JOIN frame_data ON images.image_id = frame_data.data_id AND frame_data.sensor_type = 0")

    @staticmethod
    def _image_from_row(row: tuple) -> ImageRecord:
        return ImageRecord(int(row[0]), str(row[1]), int(row[2]), None if row[3] is None else int(row[3]))

    def read_image(self, image_id: int) -> ImageRecord:
        """The image with this id. Raises KeyError if absent."""
        row = self._execute(self._IMAGE_SELECT + " WHERE images.image_id=?", (int(image_id),)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: no image {image_id}")
        return self._image_from_row(row)

    def image_id(self, name: str) -> int:
        """The id of the image with this name. Raises KeyError if absent."""
        value = self._scalar("SELECT image_id FROM images WHERE name=?", (name,))
        if value is None:
            raise KeyError(f"{self.path}: no image named {name!r}")
        return int(value)

    def images(self) -> dict[int, ImageRecord]:
        """All images by id."""
        rows = self._execute(self._IMAGE_SELECT + " ORDER BY images.image_id").fetchall()
        return {int(r[0]): self._image_from_row(r) for r in rows}

    def image_ids(self) -> list[int]:
        """All image ids, ascending."""
        return [int(r[0]) for r in self._execute("SELECT image_id FROM images ORDER BY image_id").fetchall()]

    def has_image(self, image_id: int) -> bool:
        return self._scalar("SELECT 1 FROM images WHERE image_id=?", (int(image_id),)) is not None

    def frames(self) -> dict[int, FrameRecord]:
        """All frames by id, with their data."""
        data: dict[int, list[tuple[SensorType, int, int]]] = {}
        for frame_id, data_id, sensor_id, sensor_type in self._execute(
                "SELECT frame_id, data_id, sensor_id, sensor_type FROM frame_data ORDER BY frame_id, data_id"):
            data.setdefault(int(frame_id), []).append((SensorType(int(sensor_type)), int(sensor_id), int(data_id)))
        return {int(fid): FrameRecord(int(fid), int(rid), tuple(data.get(int(fid), ())))
                for fid, rid in self._execute("SELECT frame_id, rig_id FROM frames ORDER BY frame_id").fetchall()}

    # ------------------------------------------------------------------ pose priors

    def add_pose_prior(self, image_id: int, prior: PosePrior, *, replace: bool = False) -> int:
        """Write the pose prior of an image; returns its ``pose_prior_id``.

        Raises:
            ValueError: the image does not exist, or already has a prior and ``replace`` is False.
        """
        self._check_writable()
        image_id = _check_image_id(image_id)
        with self.transaction():
            camera_id = self._scalar("SELECT camera_id FROM images WHERE image_id=?", (image_id,))
            if camera_id is None:
                raise ValueError(f"{self.path}: cannot add a pose prior: image {image_id} does not exist")
            key = (image_id, int(camera_id), int(SensorType.CAMERA))
            where = "corr_data_id=? AND corr_sensor_id=? AND corr_sensor_type=?"
            if self._scalar(f"SELECT 1 FROM pose_priors WHERE {where}", key) is not None:
                if not replace:
                    raise ValueError(f"{self.path}: image {image_id} already has a pose prior (pass replace=True)")
                self._execute(f"DELETE FROM pose_priors WHERE {where}", key)
            cur = self._execute(
                "INSERT INTO pose_priors(pose_prior_id, corr_data_id, corr_sensor_id, corr_sensor_type, position, "
                "position_covariance, gravity, coordinate_system) VALUES(NULL, ?, ?, ?, ?, ?, ?, ?)",
                (*key, np.asarray(prior.position, dtype="<f8").tobytes(),
                 np.asarray(prior.position_covariance, dtype="<f8").ravel(order="F").tobytes(),  # Eigen column-major
                 np.asarray(prior.gravity, dtype="<f8").tobytes(), int(prior.coordinate_system)),
                what=f"writing the pose prior of image {image_id}")
        return int(cur.lastrowid)

    def _prior_from_row(self, row: tuple) -> PosePrior:
        image_id, position, covariance, gravity, system = row

        def vec(blob: bytes | None, n: int, what: str) -> np.ndarray:
            if not blob:
                return np.full(n, np.nan)
            if len(blob) != 8 * n:
                raise ValueError(f"{self.path}: pose prior of image {image_id}: {what} blob has {len(blob)} bytes, "
                                 f"expected {n} float64")
            return np.frombuffer(blob, dtype="<f8").copy()

        return PosePrior(vec(position, 3, "position"), vec(covariance, 9, "covariance").reshape(3, 3, order="F"),
                         vec(gravity, 3, "gravity"), PosePriorCoordinateSystem(int(system)))

    _PRIOR_SELECT = ("SELECT corr_data_id, position, position_covariance, gravity, coordinate_system FROM pose_priors "
                     "WHERE corr_sensor_type = 0")

    def read_pose_prior(self, image_id: int) -> PosePrior:
        """The pose prior of an image. Raises KeyError if it has none."""
        row = self._execute(self._PRIOR_SELECT + " AND corr_data_id=?", (int(image_id),)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: image {image_id} has no pose prior")
        return self._prior_from_row(row)

    def pose_priors(self) -> dict[int, PosePrior]:
        """All pose priors of images, by image id."""
        return {int(r[0]): self._prior_from_row(r) for r in self._execute(self._PRIOR_SELECT).fetchall()}

    # ------------------------------------------------------------------ keypoints

    def add_keypoints(self, image_id: int, keypoints: np.ndarray, *, replace: bool = False) -> None:
        """Write the keypoints of an image (stored as float32, as COLMAP does).

        Args:
            image_id: an existing image.
            keypoints: (N, 2) x y, (N, 4) x y scale orientation (radians) or (N, 6) x y a11 a12 a21 a22, in
                COLMAP pixels (centre of the top-left pixel at (0.5, 0.5)).
            replace: overwrite existing keypoints (otherwise existing ones are an error).
        """
        self._check_writable()
        image_id = _check_image_id(image_id)
        kp = np.asarray(keypoints)
        if kp.ndim != 2 or kp.shape[1] not in (2, 4, 6):
            raise ValueError(f"keypoints must have shape (N, 2), (N, 4) or (N, 6), got {kp.shape}")
        blob = np.ascontiguousarray(kp, dtype="<f4").tobytes()
        self._write_feature_row("keypoints", image_id, replace, ("rows", "cols", "data"),
                                (kp.shape[0], kp.shape[1], blob))

    def _write_feature_row(self, table: str, image_id: int, replace: bool, columns: tuple[str, ...],
                           values: tuple) -> None:
        with self.transaction():
            if not self.has_image(image_id):
                raise ValueError(f"{self.path}: cannot write {table}: image {image_id} does not exist")
            verb = "INSERT OR REPLACE" if replace else "INSERT"
            if not replace and self._scalar(f"SELECT 1 FROM {table} WHERE image_id=?", (image_id,)) is not None:
                raise ValueError(f"{self.path}: image {image_id} already has {table} (pass replace=True)")
            cols = ", ".join(("image_id", *columns))
            marks = ", ".join("?" * (len(columns) + 1))
            self._execute(f"{verb} INTO {table}({cols}) VALUES({marks})", (image_id, *values),
                          what=f"writing {table} of image {image_id}")

    def _decode(self, blob: bytes | None, dtype: str, rows: int, cols: int, what: str) -> np.ndarray:
        blob = blob or b""
        expected = int(rows) * int(cols) * np.dtype(dtype).itemsize
        if len(blob) != expected:
            raise ValueError(f"{self.path}: {what}: blob has {len(blob)} bytes, expected {rows} x {cols} "
                             f"{np.dtype(dtype).name} ({expected} bytes)")
        return np.frombuffer(blob, dtype=dtype).reshape(int(rows), int(cols))

    def _keypoints_from_row(self, image_id: int, rows: int, cols: int, blob: bytes | None, raw: bool) -> np.ndarray:
        if cols not in (2, 4, 6) and not (rows == 0 and cols == 0):
            raise ValueError(f"{self.path}: keypoints of image {image_id} have {cols} columns (expected 2, 4 or 6)")
        kp = self._decode(blob, "<f4", rows, cols, f"keypoints of image {image_id}")
        if raw:
            return kp.astype(np.float32)
        if rows == 0:
            return np.zeros((0, 4 if cols != 2 else 2))
        kp = kp.astype(np.float64)
        return _keypoints_from_affine(kp) if cols == 6 else kp

    def read_keypoints(self, image_id: int, *, raw: bool = False) -> np.ndarray:
        """The keypoints of an image.

        Returns:
            float64 (N, 2) x y, or (N, 4) x y scale orientation (affine (N, 6) keypoints written by COLMAP are
            converted with COLMAP's ``ComputeScale`` / ``ComputeOrientation``); with ``raw`` the float32 array
            as stored.
        Raises:
            KeyError: the image has no keypoints.
        """
        row = self._execute("SELECT rows, cols, data FROM keypoints WHERE image_id=?", (int(image_id),)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: image {image_id} has no keypoints")
        return self._keypoints_from_row(int(image_id), *row, raw=raw)

    def all_keypoints(self, *, raw: bool = False) -> dict[int, np.ndarray]:
        """The keypoints of every image that has them, by image id (one query)."""
        rows = self._execute("SELECT image_id, rows, cols, data FROM keypoints ORDER BY image_id").fetchall()
        return {int(r[0]): self._keypoints_from_row(int(r[0]), r[1], r[2], r[3], raw=raw) for r in rows}

    def has_keypoints(self, image_id: int) -> bool:
        return self._scalar("SELECT 1 FROM keypoints WHERE image_id=?", (int(image_id),)) is not None

    def num_keypoints(self, image_id: int) -> int:
        """Number of keypoints of an image (0 if it has none), without reading them."""
        value = self._scalar("SELECT rows FROM keypoints WHERE image_id=?", (int(image_id),))
        return 0 if value is None else int(value)

    # ------------------------------------------------------------------ descriptors

    def add_descriptors(self, image_id: int, descriptors: np.ndarray, *,
                        descriptor_type: DescriptorType = DescriptorType.SIFT, replace: bool = False) -> None:
        """Write the descriptors of an image.

        Args:
            image_id: an existing image.
            descriptors: (N, D). uint8 is stored as given. Float SIFT descriptors (entries in [0, 0.5)) are
                converted with :func:`sift_descriptors_to_uint8`, COLMAP's rule; float descriptors of other
                types are stored as their float32 bytes ((N, 4 D) uint8), as pycolmap's
                ``FeatureDescriptors.from_float`` does.
            descriptor_type: the ``type`` column.
            replace: overwrite existing descriptors.
        """
        self._check_writable()
        image_id = _check_image_id(image_id)
        descriptor_type = DescriptorType(int(descriptor_type))
        d = np.asarray(descriptors)
        if d.ndim != 2:
            raise ValueError(f"descriptors must have shape (N, D), got {d.shape}")
        if d.dtype == np.uint8:
            data = np.ascontiguousarray(d)
        elif np.issubdtype(d.dtype, np.floating):
            if descriptor_type == DescriptorType.SIFT:
                data = sift_descriptors_to_uint8(d)
            else:
                data = np.ascontiguousarray(d, dtype="<f4").view(np.uint8).reshape(d.shape[0], 4 * d.shape[1])
        else:
            raise ValueError(f"descriptors must be uint8 or float, got dtype {d.dtype}")
        self._write_feature_row("descriptors", image_id, replace, ("type", "rows", "cols", "data"),
                                (int(descriptor_type), data.shape[0], data.shape[1], data.tobytes()))

    def _descriptors_from_row(self, image_id: int, dtype: int, rows: int, cols: int, blob: bytes | None,
                              raw: bool) -> np.ndarray:
        d = self._decode(blob, "u1", rows, cols, f"descriptors of image {image_id}")
        if raw:
            return d.copy()
        if int(dtype) == DescriptorType.SIFT:
            return sift_descriptors_from_uint8(d)
        if cols % 4:
            raise ValueError(f"{self.path}: descriptors of image {image_id} (type {dtype}) have {cols} byte columns, "
                             "not a whole number of float32")
        return d.view("<f4").astype(np.float32)

    def read_descriptors(self, image_id: int, *, raw: bool = False) -> np.ndarray:
        """The descriptors of an image.

        Returns:
            float32 (N, D): SIFT descriptors as ``uint8 / 512`` (see the module notes on the quantisation),
            other types reinterpreted as float32; with ``raw`` the uint8 array as stored.
        Raises:
            KeyError: the image has no descriptors.
        """
        row = self._execute("SELECT type, rows, cols, data FROM descriptors WHERE image_id=?",
                            (int(image_id),)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: image {image_id} has no descriptors")
        return self._descriptors_from_row(int(image_id), *row, raw=raw)

    def descriptor_type(self, image_id: int) -> DescriptorType:
        """The ``type`` of an image's descriptors."""
        value = self._scalar("SELECT type FROM descriptors WHERE image_id=?", (int(image_id),))
        if value is None:
            raise KeyError(f"{self.path}: image {image_id} has no descriptors")
        return DescriptorType(int(value))

    def all_descriptors(self, *, raw: bool = False) -> dict[int, np.ndarray]:
        """The descriptors of every image that has them, by image id (one query)."""
        rows = self._execute("SELECT image_id, type, rows, cols, data FROM descriptors ORDER BY image_id").fetchall()
        return {int(r[0]): self._descriptors_from_row(int(r[0]), r[1], r[2], r[3], r[4], raw=raw) for r in rows}

    def has_descriptors(self, image_id: int) -> bool:
        return self._scalar("SELECT 1 FROM descriptors WHERE image_id=?", (int(image_id),)) is not None

    # ------------------------------------------------------------------ matches

    def _match_blob(self, image_id1: int, image_id2: int, matches: np.ndarray, what: str) -> tuple[int, np.ndarray]:
        m = np.asarray(matches)
        if m.size == 0:
            m = m.reshape(0, 2)
        if m.ndim != 2 or m.shape[1] != 2:
            raise ValueError(f"{what} must have shape (M, 2), got {m.shape}")
        if m.dtype.kind not in "iu":
            raise ValueError(f"{what} must be integer keypoint indices, got dtype {m.dtype}")
        if m.size and (m.min() < 0 or m.max() > np.iinfo(np.uint32).max):
            raise ValueError(f"{what} must be keypoint indices in [0, 2^32), got range [{m.min()}, {m.max()}]")
        for col, image_id in ((0, image_id1), (1, image_id2)):
            n = self._scalar("SELECT rows FROM keypoints WHERE image_id=?", (image_id,))
            if n is not None and m.size and int(m[:, col].max()) >= int(n):
                raise ValueError(f"{self.path}: {what} of pair ({image_id1}, {image_id2}) index keypoint "
                                 f"{int(m[:, col].max())} of image {image_id}, which has {n} keypoints")
        if should_swap_image_pair(image_id1, image_id2):
            m = m[:, ::-1]
        return int(pair_id_from_image_ids(image_id1, image_id2)), np.ascontiguousarray(m, dtype="<u4")

    def add_matches(self, image_id1: int, image_id2: int, matches: np.ndarray, *, replace: bool = False) -> None:
        """Write the putative matches of a pair.

        Args:
            image_id1, image_id2: two different existing images, in either order.
            matches: (M, 2) integer keypoint indices (in image 1, in image 2), stored as uint32; swapped when
                ``image_id1 > image_id2``, as COLMAP does.
            replace: overwrite the pair's existing matches.
        """
        self._check_writable()
        with self.transaction():
            pair_id, m = self._match_blob(image_id1, image_id2, matches, "matches")
            for image_id in (image_id1, image_id2):
                if not self.has_image(image_id):
                    raise ValueError(f"{self.path}: cannot write matches: image {image_id} does not exist")
            if not replace and self._scalar("SELECT 1 FROM matches WHERE pair_id=?", (pair_id,)) is not None:
                raise ValueError(f"{self.path}: pair ({image_id1}, {image_id2}) already has matches "
                                 "(pass replace=True)")
            self._execute(f"{'INSERT OR REPLACE' if replace else 'INSERT'} INTO matches(pair_id, rows, cols, data) "
                          "VALUES(?, ?, ?, ?)", (pair_id, m.shape[0], 2, m.tobytes()),
                          what=f"writing matches of pair ({image_id1}, {image_id2})")

    def _matches_from_row(self, pair_id: int, rows: int, cols: int, blob: bytes | None, what: str) -> np.ndarray:
        if rows == 0:
            return np.zeros((0, 2), dtype=np.int64)
        if cols != 2:
            raise ValueError(f"{self.path}: {what} of pair {image_ids_from_pair_id(pair_id)} have {cols} columns, "
                             "expected 2")
        return self._decode(blob, "<u4", rows, cols, f"{what} of pair {image_ids_from_pair_id(pair_id)}").astype(
            np.int64)

    def read_matches(self, image_id1: int, image_id2: int) -> np.ndarray:
        """(M, 2) int64 matches of a pair, columns in the order of the arguments. KeyError if the pair has none."""
        pair_id = pair_id_from_image_ids(image_id1, image_id2)
        row = self._execute("SELECT rows, cols, data FROM matches WHERE pair_id=?", (pair_id,)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: pair ({image_id1}, {image_id2}) has no matches")
        m = self._matches_from_row(pair_id, *row, what="matches")
        return m[:, ::-1].copy() if should_swap_image_pair(image_id1, image_id2) else m

    def all_matches(self) -> dict[tuple[int, int], np.ndarray]:
        """Matches of every matched pair (including pairs with zero matches), keyed ``(id1, id2)`` with id1 < id2."""
        rows = self._execute("SELECT pair_id, rows, cols, data FROM matches ORDER BY pair_id").fetchall()
        return {image_ids_from_pair_id(int(r[0])): self._matches_from_row(int(r[0]), r[1], r[2], r[3], "matches")
                for r in rows}

    def num_matches_per_pair(self) -> dict[tuple[int, int], int]:
        """Number of matches of every matched pair, without reading them."""
        rows = self._execute("SELECT pair_id, rows FROM matches ORDER BY pair_id").fetchall()
        return {image_ids_from_pair_id(int(p)): int(n) for p, n in rows}

    def has_matches(self, image_id1: int, image_id2: int) -> bool:
        """True when the pair has a matches row (it was matched, possibly with zero matches)."""
        pair_id = pair_id_from_image_ids(image_id1, image_id2)
        return self._scalar("SELECT 1 FROM matches WHERE pair_id=?", (pair_id,)) is not None

    def pairs_with_matches(self, min_num_matches: int = 0) -> list[tuple[int, int]]:
        """Pairs ``(id1, id2)``, id1 < id2, ascending, with a matches row of at least ``min_num_matches`` rows."""
        rows = self._execute("SELECT pair_id FROM matches WHERE rows >= ? ORDER BY pair_id",
                             (int(min_num_matches),)).fetchall()
        return [image_ids_from_pair_id(int(r[0])) for r in rows]

    def delete_matches(self, image_id1: int, image_id2: int) -> None:
        """Delete the matches of a pair (nothing happens if it has none)."""
        self._check_writable()
        with self.transaction():
            self._execute("DELETE FROM matches WHERE pair_id=?", (pair_id_from_image_ids(image_id1, image_id2),))

    # ------------------------------------------------------------------ two-view geometries

    def add_two_view_geometry(self, image_id1: int, image_id2: int, geometry: TwoViewGeometry, *,
                              replace: bool = False) -> None:
        """Write the verified geometry of a pair (inverted first when ``image_id1 > image_id2``, as COLMAP does).

        ``tri_angle`` and the per-model inlier counts are not stored (COLMAP has no column for them).
        """
        self._check_writable()
        if should_swap_image_pair(image_id1, image_id2):
            geometry = geometry.inverted()
            image_id1, image_id2 = image_id2, image_id1
        with self.transaction():
            pair_id, inliers = self._match_blob(image_id1, image_id2, geometry.inlier_matches, "inlier matches")
            for image_id in (image_id1, image_id2):
                if not self.has_image(image_id):
                    raise ValueError(f"{self.path}: cannot write a two-view geometry: image {image_id} does not exist")
            if not replace and self._scalar("SELECT 1 FROM two_view_geometries WHERE pair_id=?",
                                            (pair_id,)) is not None:
                raise ValueError(f"{self.path}: pair ({image_id1}, {image_id2}) already has a two-view geometry "
                                 "(pass replace=True)")
            pose = geometry.cam2_from_cam1
            qvec = None if pose is None else np.asarray(pose.quat, dtype="<f8").tobytes()
            tvec = None if pose is None else np.asarray(pose.translation, dtype="<f8").tobytes()
            self._execute(
                f"{'INSERT OR REPLACE' if replace else 'INSERT'} INTO two_view_geometries(pair_id, rows, cols, data, "
                "config, F, E, H, qvec, tvec, camera1, camera2) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, NULL, NULL)",
                (pair_id, inliers.shape[0], 2, inliers.tobytes(), int(geometry.config),
                 _matrix_blob(geometry.F, "F"), _matrix_blob(geometry.E, "E"), _matrix_blob(geometry.H, "H"),
                 qvec, tvec),
                what=f"writing the two-view geometry of pair ({image_id1}, {image_id2})")

    def _geometry_from_row(self, row: tuple) -> TwoViewGeometry:
        pair_id, rows, cols, data, config, F, E, H, qvec, tvec = row
        pair = image_ids_from_pair_id(int(pair_id))
        try:
            configuration = TwoViewConfiguration(int(config))
        except ValueError:
            raise ValueError(f"{self.path}: pair {pair} has two-view configuration {config}, which photogram does "
                             "not know (COLMAP's CALIBRATED_RIG is 9)") from None

        def matrix(blob: bytes | None, name: str) -> np.ndarray | None:
            if not blob:
                return None
            m = self._decode(blob, "<f8", 3, 3, f"{name} of pair {pair}").astype(np.float64)
            return None if not np.any(m) else m  # older COLMAP writes zeros for models it did not estimate

        pose = None
        if qvec:
            q = self._decode(qvec, "<f8", 1, 4, f"qvec of pair {pair}")[0]
            t = self._decode(tvec, "<f8", 1, 3, f"tvec of pair {pair}")[0] if tvec else np.zeros(3)
            if np.any(q):
                pose = Rigid3.from_quat(q, t)
        return TwoViewGeometry(config=configuration,
                               inlier_matches=self._matches_from_row(int(pair_id), rows, cols, data, "inlier matches"),
                               E=matrix(E, "E"), F=matrix(F, "F"), H=matrix(H, "H"), cam2_from_cam1=pose)

    _GEOMETRY_SELECT = "SELECT pair_id, rows, cols, data, config, F, E, H, qvec, tvec FROM two_view_geometries"

    def read_two_view_geometry(self, image_id1: int, image_id2: int) -> TwoViewGeometry:
        """The verified geometry of a pair, seen from ``image_id1`` to ``image_id2``. KeyError if absent."""
        pair_id = pair_id_from_image_ids(image_id1, image_id2)
        row = self._execute(self._GEOMETRY_SELECT + " WHERE pair_id=?", (pair_id,)).fetchone()
        if row is None:
            raise KeyError(f"{self.path}: pair ({image_id1}, {image_id2}) has no two-view geometry")
        geometry = self._geometry_from_row(row)
        return geometry.inverted() if should_swap_image_pair(image_id1, image_id2) else geometry

    def all_two_view_geometries(self) -> dict[tuple[int, int], TwoViewGeometry]:
        """Every verified pair, keyed ``(id1, id2)`` with id1 < id2 (one query)."""
        rows = self._execute(self._GEOMETRY_SELECT + " ORDER BY pair_id").fetchall()
        return {image_ids_from_pair_id(int(r[0])): self._geometry_from_row(r) for r in rows}

    def num_inliers_per_pair(self) -> dict[tuple[int, int], int]:
        """Number of inlier matches of every verified pair, without reading them."""
        rows = self._execute("SELECT pair_id, rows FROM two_view_geometries ORDER BY pair_id").fetchall()
        return {image_ids_from_pair_id(int(p)): int(n) for p, n in rows}

    def has_two_view_geometry(self, image_id1: int, image_id2: int) -> bool:
        pair_id = pair_id_from_image_ids(image_id1, image_id2)
        return self._scalar("SELECT 1 FROM two_view_geometries WHERE pair_id=?", (pair_id,)) is not None

    def pairs_with_two_view_geometry(self, min_num_inliers: int = 0) -> list[tuple[int, int]]:
        """Verified pairs ``(id1, id2)``, id1 < id2, ascending, with at least ``min_num_inliers`` inliers."""
        rows = self._execute("SELECT pair_id FROM two_view_geometries WHERE rows >= ? ORDER BY pair_id",
                             (int(min_num_inliers),)).fetchall()
        return [image_ids_from_pair_id(int(r[0])) for r in rows]

    def delete_two_view_geometry(self, image_id1: int, image_id2: int) -> None:
        """Delete the verified geometry of a pair (nothing happens if it has none)."""
        self._check_writable()
        with self.transaction():
            self._execute("DELETE FROM two_view_geometries WHERE pair_id=?",
                          (pair_id_from_image_ids(image_id1, image_id2),))
