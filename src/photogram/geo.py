"""Geographic frames and GPS position priors for aerial work.

- :class:`LocalFrame`: a local east-north-up (ENU) frame in metres, tangent to the WGS84 ellipsoid at
  an origin; conversions WGS84 (latitude, longitude, ellipsoidal height) ↔ ENU ↔ UTM go through pyproj
  (EPSG:4979 → EPSG:4978 geocentric, then the ENU rotation; UTM zones EPSG:326xx / 327xx). The ENU
  rotation is the textbook one (e.g. Hofmann-Wellenhof et al., "GNSS", §10.2.2):
  ``enu = R(φ0, λ0) (X_ecef − X0_ecef)`` with rows e = (−sin λ, cos λ, 0),
  n = (−sin φ cos λ, −sin φ sin λ, cos φ), u = (cos φ cos λ, cos φ sin λ, sin φ).
- GPS priors: :func:`store_gps_priors` writes each image's EXIF GPS position into the workspace
  database's ``pose_priors`` table the way COLMAP does (WGS84 ``position`` = (latitude, longitude,
  altitude), coordinate system WGS84), with the ``position_covariance`` in metres² on the local east,
  north and up axes (``--gps-accuracy``); :func:`read_position_priors` reads them back as ENU centres.

EXIF altitude is usually above mean sea level, not the ellipsoid; the difference (the geoid
undulation, tens of metres) is one constant offset over a survey, so it moves the whole local frame
vertically and changes nothing inside it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from photogram.robust.losses import RobustLoss

logger = logging.getLogger(__name__)

#: Default GPS accuracy (1 σ, metres) on the east, north and up axes: a consumer drone's GNSS.
DEFAULT_GPS_ACCURACY = (2.0, 2.0, 4.0)
#: Vertical σ (metres) given to a GPS fix without altitude: the prior then says nothing vertically.
NO_ALTITUDE_SIGMA = 1.0e4


def _transformer(source: str, target: str):
    try:
        from pyproj import Transformer
    except ImportError as err:  # pragma: no cover - pyproj is a dependency
        raise ImportError("photogram.geo needs pyproj (pip install pyproj)") from err
    return Transformer.from_crs(source, target, always_xy=True)


def utm_epsg(latitude: float, longitude: float) -> int:
    """EPSG code of the WGS84 / UTM zone containing (latitude, longitude) degrees (326zz north,
    327zz south; the Norway and Svalbard exceptions are not applied)."""
    zone = math.floor((float(longitude) + 180.0) / 6.0) % 60 + 1
    return (32600 if latitude >= 0 else 32700) + zone


@dataclass(frozen=True)
class LocalFrame:
    """A local ENU frame (metres) with its origin at (latitude, longitude) degrees and ellipsoidal
    ``height`` metres on WGS84."""

    latitude: float
    longitude: float
    height: float = 0.0

    @classmethod
    def around(cls, wgs84: np.ndarray) -> LocalFrame:
        """A frame at the median of (N, 3) (latitude, longitude, height) positions (NaN heights ignored)."""
        p = np.asarray(wgs84, dtype=np.float64).reshape(-1, 3)
        if not len(p):
            raise ValueError("LocalFrame.around: no position")
        heights = p[np.isfinite(p[:, 2]), 2]
        return cls(float(np.median(p[:, 0])), float(np.median(p[:, 1])),
                   float(np.median(heights)) if heights.size else 0.0)

    def rotation(self) -> np.ndarray:
        """(3, 3) ``enu_from_ecef`` rotation at the origin."""
        phi, lam = np.radians(self.latitude), np.radians(self.longitude)
        sp, cp, sl, cl = np.sin(phi), np.cos(phi), np.sin(lam), np.cos(lam)
        return np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])

    def _origin_ecef(self) -> np.ndarray:
        x, y, z = _transformer("EPSG:4979", "EPSG:4978").transform(self.longitude, self.latitude, self.height)
        return np.array([x, y, z])

    def enu_from_wgs84(self, wgs84: np.ndarray) -> np.ndarray:
        """(N, 3) ENU metres of (N, 3) (latitude°, longitude°, ellipsoidal height m)."""
        p = np.asarray(wgs84, dtype=np.float64)
        single = p.ndim == 1
        p = p.reshape(-1, 3)
        x, y, z = _transformer("EPSG:4979", "EPSG:4978").transform(p[:, 1], p[:, 0], p[:, 2])
        enu = (np.column_stack([x, y, z]) - self._origin_ecef()) @ self.rotation().T
        return enu[0] if single else enu

    def wgs84_from_enu(self, enu: np.ndarray) -> np.ndarray:
        """(N, 3) (latitude°, longitude°, ellipsoidal height m) of (N, 3) ENU metres."""
        e = np.asarray(enu, dtype=np.float64)
        single = e.ndim == 1
        ecef = e.reshape(-1, 3) @ self.rotation() + self._origin_ecef()
        lon, lat, h = _transformer("EPSG:4978", "EPSG:4979").transform(ecef[:, 0], ecef[:, 1], ecef[:, 2])
        out = np.column_stack([lat, lon, h])
        return out[0] if single else out

    def utm_from_enu(self, enu: np.ndarray, epsg: int | None = None) -> tuple[np.ndarray, int]:
        """((N, 3) UTM easting, northing (m) and ellipsoidal height (m), the EPSG code used; the
        origin's zone unless ``epsg`` is given)."""
        epsg = epsg or utm_epsg(self.latitude, self.longitude)
        geo = self.wgs84_from_enu(np.asarray(enu, dtype=np.float64).reshape(-1, 3))
        east, north = _transformer("EPSG:4326", f"EPSG:{epsg}").transform(geo[:, 1], geo[:, 0])
        return np.column_stack([east, north, geo[:, 2]]), int(epsg)

    def enu_from_utm(self, utm: np.ndarray, epsg: int | None = None) -> np.ndarray:
        """(N, 3) ENU metres of (N, 3) UTM easting, northing (m) and ellipsoidal height (m) of zone
        ``epsg`` (default the origin's), the inverse of :meth:`utm_from_enu`: one pyproj call from the
        3D UTM CRS to geocentric, then the ENU rotation."""
        from pyproj import CRS, Transformer

        epsg = epsg or utm_epsg(self.latitude, self.longitude)
        p = np.asarray(utm, dtype=np.float64).reshape(-1, 3)
        to_ecef = Transformer.from_crs(CRS.from_epsg(int(epsg)).to_3d(), "EPSG:4978", always_xy=True)
        x, y, z = to_ecef.transform(p[:, 0], p[:, 1], p[:, 2])
        return (np.column_stack([x, y, z]) - self._origin_ecef()) @ self.rotation().T

    def to_dict(self) -> dict:
        return {"latitude": self.latitude, "longitude": self.longitude, "height": self.height,
                "utm_epsg": utm_epsg(self.latitude, self.longitude)}


def parse_gps_accuracy(text: str | Sequence[float] | None) -> tuple[float, float, float]:
    """(σ_east, σ_north, σ_up) metres from "S" (all axes), "H,V" (horizontal, vertical) or "E,N,U"."""
    if text is None:
        return DEFAULT_GPS_ACCURACY
    values = [float(v) for v in text.replace(" ", "").split(",")] if isinstance(text, str) else [float(v) for v in text]
    if len(values) == 1:
        values = values * 3
    elif len(values) == 2:
        values = [values[0], values[0], values[1]]
    if len(values) != 3 or not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"GPS accuracy {text!r}: give one, two (horizontal, vertical) or three (east, north, up) "
                         "positive numbers of metres, e.g. 2,4")
    return tuple(values)  # type: ignore[return-value]


@dataclass
class PositionPriors:
    """Camera-centre priors in a local metric frame.

    Attributes:
        image_ids: (Q,) images with a prior.
        centers: (Q, 3) prior centres (metres, ENU of ``frame``; or the database's cartesian frame).
        covariances: (Q, 3, 3) their covariances (metres²).
        frame: the local ENU frame of WGS84 priors (None for cartesian priors).
        loss: robust loss on each prior's squared Mahalanobis distance (scale in σ): Cauchy at 3 σ,
            so a GPS outlier tens of σ off pulls with a weight near 1 / (1 + (d / 3)²).
        attitudes: image id -> :class:`photogram.attitude.Attitude` of the images whose metadata (XMP)
            gives one, in the ENU ``frame`` (empty: none); see :func:`attach_attitudes`.
    """

    image_ids: np.ndarray
    centers: np.ndarray
    covariances: np.ndarray
    frame: LocalFrame | None = None
    loss: RobustLoss = field(default_factory=lambda: RobustLoss("cauchy", 3.0))
    attitudes: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.image_ids = np.asarray(self.image_ids, dtype=np.int64).reshape(-1)
        self.centers = np.asarray(self.centers, dtype=np.float64).reshape(-1, 3)
        self.covariances = np.asarray(self.covariances, dtype=np.float64).reshape(-1, 3, 3)
        if not len(self.image_ids) == len(self.centers) == len(self.covariances):
            raise ValueError("PositionPriors: image_ids, centers and covariances must have the same length")

    def __len__(self) -> int:
        return len(self.image_ids)

    def lookup(self, image_ids: np.ndarray) -> np.ndarray:
        """(N,) index into the priors of each image id, −1 where it has none."""
        index = {int(i): k for k, i in enumerate(self.image_ids)}
        return np.array([index.get(int(i), -1) for i in np.asarray(image_ids).reshape(-1)], dtype=np.int64)

    @property
    def sigmas(self) -> np.ndarray:
        """(Q, 3) per-axis standard deviations (metres)."""
        return np.sqrt(np.einsum("qii->qi", self.covariances))


def attach_attitudes(priors: PositionPriors | None, exifs: dict[int, object]) -> PositionPriors | None:
    """``priors`` with the XMP attitude (:func:`photogram.attitude.attitude_from_exif`) of the images of
    ``exifs`` (image id -> :class:`~photogram.io.images.ExifInfo`) that have one; only for WGS84 priors
    (the attitude is in their ENU frame)."""
    from photogram.attitude import attitude_from_exif

    if priors is None or priors.frame is None:
        return priors
    found = {int(i): a for i, a in ((i, attitude_from_exif(e)) for i, e in exifs.items()) if a is not None}
    priors.attitudes = found
    return priors


def gps_from_exif(paths: Sequence[str | Path]) -> dict[str, tuple[float, float, float]]:
    """EXIF GPS (latitude°, longitude°, altitude m or NaN) by file name, for the files that have it
    (files without GPS or without readable EXIF are left out)."""
    from photogram.io.images import ImageReadError, read_exif

    out = {}
    for path in paths:
        try:
            exif = read_exif(path)
        except (OSError, ImageReadError):
            continue
        fix = gps_fix(exif)
        if fix is not None:
            out[Path(path).name] = fix
    return out


def gps_fix(exif) -> tuple[float, float, float] | None:
    """(latitude°, longitude°, altitude m or NaN) of an :class:`~photogram.io.images.ExifInfo`, or None
    without a GPS fix."""
    if not exif.has_gps:
        return None
    alt = exif.gps_altitude if exif.gps_altitude is not None else float("nan")
    return float(exif.gps_latitude), float(exif.gps_longitude), float(alt)


def store_gps_priors(db, source, accuracy: Sequence[float] = DEFAULT_GPS_ACCURACY) -> int:
    """Write the EXIF GPS position of every image of the database that has one as its pose prior
    (WGS84, covariance diag(σ²) in metres² on east, north, up; a fix without altitude gets
    σ_up = :data:`NO_ALTITUDE_SIGMA`). Existing priors are replaced; images without GPS get none.

    Args:
        db: the workspace database.
        source: image name -> (latitude°, longitude°, altitude m or NaN), as the metadata stage read
            them (:meth:`photogram.pipeline.ImageMetadata.gps`), or the image folder (its files' EXIF
            is read, :func:`gps_from_exif`).
        accuracy: σ east, north, up in metres.
    Returns:
        The number of images with a GPS prior.
    """
    from photogram.io.colmap_db import PosePrior, PosePriorCoordinateSystem

    images = db.images()
    if isinstance(source, (str, Path)):
        gps = gps_from_exif([Path(source) / r.name for r in images.values()])
    else:
        gps = {name: fix for name, fix in source.items() if name in {r.name for r in images.values()}}
    sx, sy, sz = (float(s) for s in accuracy)
    with db.transaction():
        for image_id, record in images.items():
            fix = gps.get(record.name)
            if fix is None:
                continue
            up = sz if math.isfinite(fix[2]) else NO_ALTITUDE_SIGMA
            db.add_pose_prior(image_id, PosePrior(np.array(fix), np.diag([sx * sx, sy * sy, up * up]),
                                                  coordinate_system=PosePriorCoordinateSystem.WGS84), replace=True)
    if gps and len(gps) < len(images):
        logger.info("GPS priors: %d of %d images have EXIF GPS; the others are mapped without a prior", len(gps),
                    len(images))
    return len(gps)


def read_position_priors(db, frame: LocalFrame | None = None) -> PositionPriors | None:
    """The database's position priors as local metric centres, or None when there are none.

    WGS84 priors are converted to the ENU ``frame`` (default: at their median position); cartesian
    (or undefined) priors are used as they are. Priors without a finite covariance get
    :data:`DEFAULT_GPS_ACCURACY`; a missing altitude gets the frame's height with σ_up =
    :data:`NO_ALTITUDE_SIGMA`. Mixed WGS84 and cartesian priors are an error.
    """
    from photogram.io.colmap_db import PosePriorCoordinateSystem

    priors = {i: p for i, p in db.pose_priors().items() if np.all(np.isfinite(p.position[:2]))}
    if not priors:
        return None
    ids = np.array(sorted(priors), dtype=np.int64)
    position = np.array([priors[int(i)].position for i in ids])
    cov = np.array([priors[int(i)].position_covariance for i in ids])
    systems = {priors[int(i)].coordinate_system for i in ids}
    wgs = systems == {PosePriorCoordinateSystem.WGS84}
    if not wgs and PosePriorCoordinateSystem.WGS84 in systems:
        raise ValueError(f"{db.path}: pose priors mix WGS84 and cartesian positions")
    if wgs:
        frame = frame or LocalFrame.around(position)
        no_alt = ~np.isfinite(position[:, 2])
        position[no_alt, 2] = frame.height
        centers = frame.enu_from_wgs84(position)
    else:
        frame, no_alt = None, ~np.isfinite(position[:, 2])
        centers = position.copy()
        centers[no_alt, 2] = np.median(position[~no_alt, 2]) if (~no_alt).any() else 0.0
    bad = ~np.all(np.isfinite(cov.reshape(len(ids), 9)), axis=1)
    cov[bad] = np.diag(np.square(DEFAULT_GPS_ACCURACY))
    cov[no_alt, 2, :] = 0.0
    cov[no_alt, :, 2] = 0.0
    cov[no_alt, 2, 2] = NO_ALTITUDE_SIGMA ** 2
    return PositionPriors(ids, centers, cov, frame)
